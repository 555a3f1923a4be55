"""The one exception type that user-facing errors travel in.

Every error caused by input (a scene file, a mesh, an output path, an image size) is a
``ScanlineError`` whose message is one line that names the file and the key path or line,
for example ``teapot.yaml: camera.fov: must be between 0 and 180, got 270``. The command
line prints that line and exits with status 2; anything else is a bug.
"""


class ScanlineError(Exception):
    """Bad input: the message is one line naming the file and the key or line."""


class SceneError(ScanlineError):
    """A scene file (or an override) that cannot be rendered as written."""

    def __init__(self, source, where, message):
        self.source = str(source) if source is not None else "<scene>"
        self.where = where
        self.message = message
        shown = self.source if len(self.source) <= 160 else (   # a name of hundreds of bytes
            self.source[:60] + "..." + self.source[-60:])
        text = f"{shown}: {where}: {message}" if where else f"{shown}: {message}"
        super().__init__(text)


class MeshError(ScanlineError):
    """A mesh file that cannot be used (no faces, NaN coordinates, unreadable)."""


class OutputError(ScanlineError):
    """An output path or image size that cannot be written."""
