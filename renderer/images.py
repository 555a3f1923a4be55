"""Writing rendered images to disk and comparing images, in one place.

``scanline render`` validates its output path and image size with
:func:`check_output_path` and :func:`check_image_size` before it renders anything,
turns the float colour buffer into 8-bit pixels with :func:`downsample` and
:func:`to_uint8`, and writes them with :func:`write_image`. ``scanline diff`` and the
golden-image tests read images back with :func:`read_image`, measure them with
:func:`compare`, print :func:`format_diff` and save :func:`diff_image`; because the
tests, CI and the command share these functions, an image that "agrees" in one agrees
in all of them.

Every failure caused by input (a path, a size, an unreadable file, two images of
different sizes) is an :class:`~renderer.errors.OutputError` whose message is one line
naming the file. Passing arrays of the wrong shape or dtype is a programming error and
raises ``ValueError``.

Images here are ``(H, W, 3)`` ``uint8`` arrays: row 0 is the top of the image, channels
are R, G, B.
"""
import functools
import io
import math
import os
import stat
import struct
import tempfile
import warnings
from dataclasses import dataclass

import numpy as np
from PIL import Image

from renderer.errors import OutputError

#: Buffer bytes per sample the renderer needs: float64 depth (8) + float32 RGB colour
#: (12) + slack for per-sample bookkeeping (8).
BYTES_PER_SAMPLE = 28

#: Extra keyword arguments handed to Pillow's ``save`` per format.
SAVE_OPTIONS = {"JPEG": {"quality": 95}}

#: Extensions named first (in this order) when an unknown one is reported.
_COMMON_EXTENSIONS = (".bmp", ".jpg", ".png", ".tga", ".tif")

#: Amplification of the difference in the heat colour of :func:`diff_image`.
_HEAT_GAIN = 8


# --------------------------------------------------------------------------- paths


@functools.lru_cache(maxsize=None)
def _writable_formats():
    """Map each lower-case extension to the Pillow format that can write RGB to it.

    A format counts as writable when Pillow registers a save handler for it *and* saving
    a 1x1 RGB image with it succeeds: this drops stub formats whose handler is not
    installed (BUFR, GRIB, HDF5, WMF) and those that cannot hold RGB (XBM, MSP, ...).

    Returns
    -------
    dict of str to str
        ``{".png": "PNG", ".jpg": "JPEG", ...}``.
    """
    Image.init()
    usable = {fmt: _probe(fmt) for fmt in Image.SAVE}
    return {
        ext.lower(): fmt
        for ext, fmt in Image.registered_extensions().items()
        if usable.get(fmt, False)
    }


def _probe(fmt):
    """Whether Pillow can save an RGB image in format ``fmt``."""
    try:
        with warnings.catch_warnings():  # e.g. "IM image format is deprecated"
            warnings.simplefilter("ignore")
            Image.new("RGB", (1, 1)).save(io.BytesIO(), format=fmt, **SAVE_OPTIONS.get(fmt, {}))
    except Exception:  # any failure means "cannot write RGB in this format"
        return False
    return True


@functools.lru_cache(maxsize=None)
def _format_for(ext):
    """The Pillow format that writes RGB to lower-case extension ``ext``, or None.

    The same answer as ``_writable_formats().get(ext)``, found without loading every
    Pillow plugin when the extension is one of the core formats (PNG, JPEG, BMP, GIF,
    PPM), which ``Image.preinit`` registers: that saves about 0.1 s of start-up.
    """
    Image.preinit()
    fmt = Image.EXTENSION.get(ext)
    if fmt is None:
        return _writable_formats().get(ext)
    return fmt if fmt in Image.SAVE and _probe(fmt) else None


def _known_extensions_text():
    """The ``(known: ...)`` part of an unknown-format message."""
    known = _writable_formats()
    shown = [ext for ext in _COMMON_EXTENSIONS if ext in known]
    if len(shown) < len(known):
        shown.append("...")
    return ", ".join(shown)


#: The largest width and height each format's file can hold (Pillow raises after the
#: render otherwise): TGA, GIF and the JPEG library store 16-bit sizes, WebP 14-bit.
MAX_SIDE = {"TGA": 65535, "GIF": 65535, "JPEG": 65500, "WEBP": 16383}


def check_output_path(path, size=None):
    """Check, before rendering, that an image can be written to ``path``.

    Parameters
    ----------
    path : str or os.PathLike
        The output file. Its folder must exist and be writable, and its extension
        (case-insensitive) must name a format Pillow can write RGB images in.
    size : (width, height), optional
        The image's size, checked against the format's largest (:data:`MAX_SIDE`).

    Returns
    -------
    str
        The Pillow format name, e.g. ``"PNG"`` or ``"JPEG"``.

    Raises
    ------
    OutputError
        ``out/x.png: folder 'out' does not exist``,
        ``x.pnx: unknown image format '.pnx' (known: .bmp, .jpg, .png, .tga, .tif, ...)``
        and similar one-line messages naming the path.
    """
    name = os.fspath(path)
    shown_folder = _check_place(name)
    ext = os.path.splitext(name)[1]
    if not ext:
        raise OutputError(
            f"{name}: no file extension to choose the image format by "
            f"(known: {_known_extensions_text()})"
        )
    fmt = _format_for(ext.lower())
    if fmt is None:
        raise OutputError(
            f"{name}: unknown image format '{ext}' (known: {_known_extensions_text()})"
        )
    if not os.access(shown_folder, os.W_OK | os.X_OK):
        raise OutputError(f"{name}: folder '{shown_folder}' is not writable")
    limit = MAX_SIDE.get(fmt)
    if size is not None and limit is not None and max(size) > limit:
        raise OutputError(f"{name}: {fmt} holds images up to {limit} pixels a side, "
                          f"this one is {size[0]}x{size[1]}")
    return fmt


def _check_place(name):
    """The checks of a file's place (its folder exists and is one, the name is not a
    folder and fits); returns the folder, "." for a bare name."""
    folder = os.path.dirname(name)
    shown_folder = folder or "."
    if folder and not os.path.exists(folder):
        raise OutputError(f"{name}: folder '{folder}' does not exist")
    if not os.path.isdir(shown_folder):
        raise OutputError(f"{name}: '{folder}' is not a folder")
    if os.path.isdir(name):
        raise OutputError(f"{name}: is a folder, not an image file")
    try:
        longest = os.pathconf(shown_folder, "PC_NAME_MAX")
    except (OSError, ValueError):
        longest = 255
    if len(os.fsencode(os.path.basename(name))) > longest:
        raise OutputError(f"{_cut(name)}: the file name is longer than this folder allows "
                          f"({longest} bytes)")
    return shown_folder


def _cut(name, most=120):
    """A path for a message, its middle cut when it is long."""
    return name if len(name) <= most else name[: most // 2] + "..." + name[-most // 2:]


# --------------------------------------------------------------------------- memory


def _available_memory():
    """Bytes of memory available to a new allocation, or None when unknown.

    Reads ``MemAvailable`` from ``/proc/meminfo``; falls back to
    ``os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")``.
    """
    try:
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    value, unit = line.split()[1:3]
                    if unit.lower() == "kb":
                        return int(value) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        pages = os.sysconf("SC_AVPHYS_PAGES")
        page_size = os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, OSError, ValueError):
        return None
    if pages <= 0 or page_size <= 0:
        return None
    return pages * page_size


def memory_shortfall(needed):
    """None when ``needed`` bytes fit in the memory available now, else the reason,
    ``needs 52.4 GB; this machine has 23.4 GB available``, for a one-line error."""
    available = _available_memory()
    if available is None or needed <= available:
        return None
    return f"needs {format_bytes(needed)}; this machine has {format_bytes(available)} available"


def format_bytes(count):
    """``1240000000000`` -> ``"1.2 TB"`` (decimal units, one decimal)."""
    if count < 1000:
        return f"{int(count)} B"
    value = float(count)
    for unit in ("kB", "MB", "GB", "TB", "PB"):
        value /= 1000.0
        if value < 999.95 or unit == "PB":
            return f"{value:.1f} {unit}"


def image_buffer_bytes(width, height, samples=1, bytes_per_sample=BYTES_PER_SAMPLE):
    """Bytes of buffers a render of this size needs.

    Parameters
    ----------
    width, height : int
        Final image size in pixels.
    samples : int
        Samples per pixel (``s * s`` for an ``s`` x supersampled render).
    bytes_per_sample : int
        Render-buffer bytes per sample.

    Returns
    -------
    int
        ``width * height * (samples * bytes_per_sample + 3)``: the per-sample buffers
        plus the final 8-bit RGB image.
    """
    pixels = int(width) * int(height)
    return pixels * (int(samples) * int(bytes_per_sample) + 3)


def check_image_size(width, height, samples=1, bytes_per_sample=BYTES_PER_SAMPLE):
    """Refuse, before rendering, an image whose buffers cannot fit in memory.

    Parameters
    ----------
    width, height : int
        Final image size in pixels; both must be at least 1.
    samples : int
        Samples per pixel, at least 1.
    bytes_per_sample : int
        Render-buffer bytes per sample (default :data:`BYTES_PER_SAMPLE`).

    Raises
    ------
    OutputError
        ``image 200000x200000 at 1 sample needs 1.2 TB of buffers; this machine has
        23.4 GB available``. When the available memory cannot be read the memory check
        is skipped.
    """
    if int(width) < 1 or int(height) < 1:
        raise OutputError(f"image {width}x{height}: width and height must be at least 1")
    if int(samples) < 1:
        raise OutputError(f"image {width}x{height}: samples must be at least 1, got {samples}")
    needed = image_buffer_bytes(width, height, samples, bytes_per_sample)
    available = _available_memory()
    if available is None or needed <= available:
        return
    plural = "" if int(samples) == 1 else "s"
    raise OutputError(
        f"image {width}x{height} at {samples} sample{plural} needs "
        f"{format_bytes(needed)} of buffers; this machine has "
        f"{format_bytes(available)} available"
    )


# --------------------------------------------------------------------------- writing


def _check_rgb8(array, what="image"):
    """Raise ValueError unless ``array`` is an (H, W, 3) uint8 array."""
    if not isinstance(array, np.ndarray) or array.dtype != np.uint8:
        raise ValueError(f"{what} must be a uint8 numpy array, got {type(array).__name__} "
                         f"{getattr(array, 'dtype', '')}".rstrip())
    if array.ndim != 3 or array.shape[2] != 3:
        raise ValueError(f"{what} must have shape (H, W, 3), got {array.shape}")


def _umask():
    """The process umask, read without changing it where the OS allows."""
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _reason(exc):
    """The human part of an exception, without ``[Errno N]`` noise."""
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    return str(exc) or type(exc).__name__


def encode_image(array, path):
    """The bytes of an 8-bit RGB image in the format named by ``path``'s extension (the
    file itself is not touched): what :func:`write_image` writes, and what a worker
    process sends back to the client that writes it.

    Raises
    ------
    OutputError
        An extension Pillow cannot write (:func:`check_output_path`), or an encoder error.
    ValueError
        ``array`` is not an (H, W, 3) uint8 array.
    """
    _check_rgb8(array)
    name = os.fspath(path)
    fmt = check_output_path(name)
    buffer = io.BytesIO()
    try:
        Image.fromarray(np.ascontiguousarray(array)).save(buffer, format=fmt,
                                                           **SAVE_OPTIONS.get(fmt, {}))
    except (OSError, ValueError, OverflowError, struct.error) as exc:  # an encoder's limits
        raise OutputError(f"{name}: cannot write image: {_reason(exc)}") from exc
    return buffer.getvalue()


def write_bytes(data, path):
    """Write ``data`` to ``path`` atomically.

    The bytes go to a temporary file in the target's folder, flushed and fsync'd, then
    moved onto ``path`` with ``os.replace``: readers see either the old file or the
    complete new one. On any failure, an interrupt included, the temporary file is
    removed and an existing ``path`` is left as it was. The new file gets the mode of
    the file it replaces, or ``0o666`` minus the umask.

    Raises
    ------
    OutputError
        ``out.png: cannot write image: <reason>`` (disk full, permissions, no folder).
    """
    name = os.fspath(path)
    folder = os.path.dirname(name) or "."
    ext = os.path.splitext(name)[1]
    try:
        mode = stat.S_IMODE(os.stat(name).st_mode)
    except OSError:
        mode = 0o666 & ~_umask()
    try:
        tmp = tempfile.NamedTemporaryFile(   # a short name: any name that fits, fits here
            dir=folder, delete=False, suffix=ext[:16], prefix=f".{os.path.basename(name)[:64]}."
        )
    except OSError as exc:
        raise OutputError(f"{name}: cannot write image: {_reason(exc)}") from exc
    try:
        with tmp:
            tmp.write(data)
            tmp.flush()
            os.fsync(tmp.fileno())
        os.chmod(tmp.name, mode)
        os.replace(tmp.name, name)
    except BaseException as exc:
        try:
            tmp.close()
        except Exception:  # already failing; the unlink below matters more
            pass
        try:
            os.unlink(tmp.name)
        except OSError:
            pass
        if isinstance(exc, (OSError, ValueError)):
            raise OutputError(f"{name}: cannot write image: {_reason(exc)}") from exc
        raise
    _fsync_folder(folder)


def write_image(array, path):
    """Write an 8-bit RGB image atomically, in the format named by the extension
    (:func:`encode_image`, then :func:`write_bytes`).

    Parameters
    ----------
    array : numpy.ndarray, shape (H, W, 3), dtype uint8
        The image, row 0 at the top.
    path : str or os.PathLike
        Output file; ``.jpg`` is written at quality 95.

    Raises
    ------
    OutputError
        The path fails :func:`check_output_path`, or writing fails (disk full,
        permissions, an encoder error): ``out.png: cannot write image: <reason>``.
    ValueError
        ``array`` is not an (H, W, 3) uint8 array.
    """
    write_bytes(encode_image(array, path), path)


# ------------------------------------------------------------ outputs beyond colour
# SCENE_FORMAT.md, "Outputs": .npy holds any output as it is; .exr the float ones
# (OpenEXR, 32-bit float channels: depth as Z, three-channel outputs as R, G, B, uv as
# R, G, alpha as A); .png depth as 16 bits of round(depth * depth_scale), normal as 8
# bits of round(255 (n + 1) / 2), object_id as 16 bits of id + 1, alpha as 8 bits; color
# goes to any image format, as -o does.

#: The outputs each file kind can hold ("image": any format Pillow writes).
OUTPUT_FILES = {
    ".npy": ("color", "linear", "depth", "normal", "object_id", "uv", "alpha"),
    ".exr": ("linear", "depth", "normal", "uv", "alpha"),
    ".png": ("color", "depth", "normal", "object_id", "alpha"),
}

#: OpenEXR channel names of each float output.
EXR_CHANNELS = {"depth": ("Z",), "linear": ("R", "G", "B"), "normal": ("R", "G", "B"),
                "uv": ("R", "G"), "alpha": ("A",)}

#: The PNG bit depth of each output a .png can hold.
PNG_BITS = {"color": 8, "depth": 16, "normal": 8, "object_id": 16, "alpha": 8}


def check_output_file(name, path, size=None):
    """Check, before rendering, that output ``name`` (renderer.outputs.NAMES) can be
    written to ``path``: its place as for any image, and a file kind that holds it.
    Returns the kind: ".npy", ".exr", ".png" or a Pillow format name (color only).

    Raises OutputError in one line naming the path and the output, e.g.
    ``ids.jpg: a .jpg file cannot hold object_id (it can go to .npy, .png)``.
    """
    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    if name == "color" and ext not in (".npy", ".exr"):
        check_output_path(path, size)
        return ext if ext == ".png" else _format_for(ext)
    if ext not in OUTPUT_FILES or name not in OUTPUT_FILES[ext]:
        holders = [e for e, held in OUTPUT_FILES.items() if name in held]
        what = f"a {ext} file" if ext else "a file without an extension"
        raise OutputError(f"{path}: {what} cannot hold {name} (it can go to "
                          f"{', '.join(holders)})")
    folder = _check_place(path)
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"{path}: folder '{folder}' is not writable")
    return ext


def encode_output(name, array, path, depth_scale=1000.0):
    """The bytes of output ``name``'s ``array`` in the file kind of ``path`` (see
    :func:`check_output_file`), the file itself untouched: what :func:`write_output`
    writes."""
    kind = check_output_file(name, path)
    path = os.fspath(path)
    array = np.asarray(array)
    if kind == ".npy":
        buffer = io.BytesIO()
        np.save(buffer, array, allow_pickle=False)
        return buffer.getvalue()
    if kind == ".exr":
        return _encode_exr(name, array, path)
    if name == "color":
        return encode_image(array, path)
    if name == "depth":
        scaled = np.asarray(array, np.float64) * float(depth_scale)
        ok = np.isfinite(scaled) & (scaled >= 0) & (scaled < 65535.5)
        pixels = np.where(ok, np.floor(np.where(ok, scaled, 0) + 0.5), 0).astype(np.uint16)
    elif name == "normal":
        unit = np.nan_to_num(np.asarray(array, np.float64))
        pixels = np.floor(255.0 * (np.clip(unit, -1, 1) + 1.0) / 2.0 + 0.5).astype(np.uint8)
    elif name == "object_id":
        if array.size and int(array.max()) >= 65535:
            raise OutputError(f"{path}: a 16-bit PNG holds object_id up to 65534, this "
                              f"image has {int(array.max())}")
        pixels = (array.astype(np.int64) + 1).clip(0, 65535).astype(np.uint16)
    else:   # alpha
        alpha = np.clip(np.nan_to_num(np.asarray(array, np.float64)), 0, 1)
        pixels = np.floor(255.0 * alpha + 0.5).astype(np.uint8)
    buffer = io.BytesIO()
    try:
        Image.fromarray(np.ascontiguousarray(pixels)).save(buffer, format="PNG")
    except (OSError, ValueError) as exc:
        raise OutputError(f"{path}: cannot write image: {_reason(exc)}") from exc
    return buffer.getvalue()


def _encode_exr(name, array, path):
    """An OpenEXR file of a float output (32-bit float channels, ZIP compressed), as
    bytes: written by the OpenEXR library to a temporary file, then read."""
    import OpenEXR

    data = np.ascontiguousarray(array, dtype=np.float32)
    names = EXR_CHANNELS[name]
    planes = [data] if data.ndim == 2 else [data[:, :, k] for k in range(data.shape[2])]
    channels = {c: np.ascontiguousarray(plane) for c, plane in zip(names, planes)}
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with tempfile.TemporaryDirectory() as folder:
        tmp = os.path.join(folder, "output.exr")
        try:
            OpenEXR.File(header, channels).write(tmp)
            with open(tmp, "rb") as written:
                return written.read()
        except (OSError, RuntimeError, ValueError, TypeError) as exc:
            raise OutputError(f"{path}: cannot write image: {_reason(exc)}") from exc


def write_output(name, array, path, depth_scale=1000.0):
    """Write output ``name`` atomically to ``path`` (:func:`encode_output`, then
    :func:`write_bytes`)."""
    write_bytes(encode_output(name, array, path, depth_scale), path)


def read_output(path):
    """An output file read back as an array: .npy as saved; .exr as float32, (H, W) for
    one channel, else its channels in R, G, B order; .png as its integers (uint8 or
    uint16, (H, W) grey or (H, W, 3))."""
    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    try:
        if ext == ".npy":
            return np.load(path, allow_pickle=False)
        if ext == ".exr":
            import OpenEXR

            with OpenEXR.File(path, separate_channels=True) as exr:
                found = exr.channels()
                order = [c for c in ("R", "G", "B", "A", "Z") if c in found]
                planes = [np.array(found[c].pixels, dtype=np.float32) for c in order]
            return planes[0] if len(planes) == 1 else np.stack(planes, axis=2)
        with Image.open(path) as picture:
            return np.array(picture)
    except (OSError, ValueError, RuntimeError) as exc:
        raise OutputError(f"{path}: cannot read output: {_reason(exc)}") from exc


def _fsync_folder(folder):
    """Make the rename durable where the OS supports syncing a directory."""
    try:
        handle = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(handle)
    except OSError:
        pass
    finally:
        os.close(handle)


# --------------------------------------------------------------------------- reading


def _to_rgb_array(picture):
    """A loaded Pillow image as an (H, W, 3) uint8 array.

    16-bit and 32-bit integer grey (``I;16*``, ``I``) are scaled from 0..65535 to 0..255
    (Pillow's own conversion would clip them at 255); every other mode goes through
    Pillow's ``convert("RGB")``, which drops alpha without compositing.
    """
    if picture.mode.startswith("I;16") or picture.mode == "I":
        grey = np.asarray(picture).astype(np.float64)
        grey = np.floor(np.clip(grey, 0, 65535) / 257.0 + 0.5).astype(np.uint8)
        return np.repeat(grey[:, :, None], 3, axis=2)
    if picture.mode != "RGB":
        picture = picture.convert("RGB")
    return np.array(picture, dtype=np.uint8)


def read_image(path):
    """Read an image file as 8-bit RGB.

    Parameters
    ----------
    path : str or os.PathLike
        Any image Pillow can open; for animations the first frame is read.

    Returns
    -------
    numpy.ndarray, shape (H, W, 3), dtype uint8
        RGB pixels, row 0 at the top. RGBA, LA and P lose their alpha (not composited);
        L, 1, CMYK, ... are converted by Pillow; 16-bit grey is scaled to 8 bits.

    Raises
    ------
    OutputError
        ``x.png: no such file``, ``x.png: not an image Pillow can read``,
        ``x.png: cannot read image: <reason>``.
    """
    name = os.fspath(path)
    try:
        picture = Image.open(name)
    except FileNotFoundError as exc:
        raise OutputError(f"{name}: no such file") from exc
    except IsADirectoryError as exc:
        raise OutputError(f"{name}: is a folder, not an image file") from exc
    except Image.UnidentifiedImageError as exc:
        raise OutputError(f"{name}: not an image Pillow can read") from exc
    except Exception as exc:  # permissions, decompression bombs, plugin parse errors
        raise OutputError(f"{name}: cannot read image: {_reason(exc)}") from exc
    with picture:
        try:
            picture.load()
            return _to_rgb_array(picture)
        except Exception as exc:  # truncated or corrupt data, unsupported mode
            raise OutputError(f"{name}: cannot read image: {_reason(exc)}") from exc


# --------------------------------------------------------------------------- comparing


@dataclass
class ImageDiff:
    """How two 8-bit RGB images differ.

    Attributes
    ----------
    max_abs : int
        Largest absolute difference over all pixels and channels, 0..255.
    mean_abs : float
        Mean absolute difference over all pixels and channels.
    psnr : float
        ``10 log10(255^2 / MSE)`` in dB, MSE over all channels; ``math.inf`` when the
        images are identical.
    over : int
        Pixels whose largest channel difference exceeds ``tolerance``.
    total : int
        Pixel count ``H * W``.
    fraction : float
        ``over / total`` (0.0 for an empty image).
    tolerance : int
        Per-channel difference allowed without counting a pixel as over.
    max_fraction : float
        Largest ``fraction`` with which the images still agree.
    agree : bool
        ``fraction <= max_fraction``.
    """

    max_abs: int
    mean_abs: float
    psnr: float
    over: int
    total: int
    fraction: float
    tolerance: int
    max_fraction: float
    agree: bool


def _check_pair(a, b):
    """Validate two images for comparison; return ``|a - b|`` as (H, W, 3) int16."""
    _check_rgb8(a, "first image")
    _check_rgb8(b, "second image")
    if a.shape != b.shape:
        raise OutputError(
            f"images differ in size: {a.shape[1]}x{a.shape[0]} vs {b.shape[1]}x{b.shape[0]}"
        )
    return np.abs(a.astype(np.int16) - b.astype(np.int16))


def _check_tolerance(tolerance):
    if int(tolerance) != tolerance or not 0 <= tolerance <= 255:
        raise ValueError(f"tolerance must be an integer in 0..255, got {tolerance!r}")
    return int(tolerance)


def compare(a, b, tolerance=0, max_fraction=0.0):
    """Measure how far image ``b`` is from image ``a``.

    Parameters
    ----------
    a, b : numpy.ndarray, shape (H, W, 3), dtype uint8
        Reference and candidate.
    tolerance : int
        A pixel is *over* when some channel differs by more than this (0..255).
    max_fraction : float
        The images agree when at most this fraction of pixels is over (0..1).

    Returns
    -------
    ImageDiff

    Raises
    ------
    OutputError
        ``images differ in size: 640x480 vs 320x240`` (width x height of a, then b).
    ValueError
        Arrays that are not (H, W, 3) uint8, or limits out of range.
    """
    tolerance = _check_tolerance(tolerance)
    max_fraction = float(max_fraction)
    if not 0.0 <= max_fraction <= 1.0:
        raise ValueError(f"max_fraction must be in 0..1, got {max_fraction!r}")
    diff = _check_pair(a, b)
    total = int(a.shape[0] * a.shape[1])
    if diff.size == 0:
        max_abs, mean_abs, mse, over = 0, 0.0, 0.0, 0
    else:
        max_abs = int(diff.max())
        mean_abs = float(diff.mean(dtype=np.float64))
        mse = float(np.mean(np.square(diff, dtype=np.float64)))
        over = int(np.count_nonzero(diff.max(axis=2) > tolerance))
    psnr = math.inf if mse == 0.0 else 10.0 * math.log10(255.0 ** 2 / mse)
    fraction = over / total if total else 0.0
    return ImageDiff(
        max_abs=max_abs,
        mean_abs=mean_abs,
        psnr=psnr,
        over=over,
        total=total,
        fraction=fraction,
        tolerance=tolerance,
        max_fraction=max_fraction,
        agree=fraction <= max_fraction,
    )


def diff_image(a, b, tolerance=0):
    """A picture of where two images differ.

    The reference ``a`` is shown dimmed in grey (``0.25 *`` its Rec. 709 luma, at most
    64). Pixels over the tolerance are painted in a heat colour ``(255, G, 0)`` with
    ``G = min(255, 8 * d)``, ``d`` the pixel's largest channel difference: red for a
    1-level difference, yellow from 32 levels on. Pixels that differ but stay within the
    tolerance get a faint blue tint ``(g, g, g + 64)``. Hence a pixel is over the
    tolerance exactly when its red channel is 255.

    Parameters
    ----------
    a, b : numpy.ndarray, shape (H, W, 3), dtype uint8
        Reference and candidate, same shape.
    tolerance : int
        As in :func:`compare`.

    Returns
    -------
    numpy.ndarray, shape (H, W, 3), dtype uint8

    Raises
    ------
    OutputError
        The images differ in size.
    """
    tolerance = _check_tolerance(tolerance)
    diff = _check_pair(a, b).max(axis=2)
    luma = a.astype(np.float64) @ np.array([0.2126, 0.7152, 0.0722])
    grey = np.floor(0.25 * luma + 0.5).astype(np.uint8)
    out = np.repeat(grey[:, :, None], 3, axis=2)
    faint = (diff > 0) & (diff <= tolerance)
    out[faint, 2] = grey[faint] + 64
    hot = diff > tolerance
    out[hot, 0] = 255
    out[hot, 1] = np.minimum(255, _HEAT_GAIN * diff[hot]).astype(np.uint8)
    out[hot, 2] = 0
    return out


def _percent(fraction):
    """``0.00123`` -> ``"0.123%"``; a non-zero fraction never prints as 0.000%."""
    if 0.0 < fraction < 0.000005:
        return "<0.001%"
    return f"{100.0 * fraction:.3f}%"


def format_diff(d):
    """The report ``scanline diff`` prints, one string per line.

    Parameters
    ----------
    d : ImageDiff

    Returns
    -------
    list of str
        Five lines: max abs, mean abs, PSNR (``inf (identical)`` for equal images),
        pixels over tolerance, and the verdict ``agree: ...`` or ``differ: ...`` naming
        the tolerance and the allowed fraction.
    """
    psnr = "inf (identical)" if math.isinf(d.psnr) else f"{d.psnr:.2f} dB"
    verdict = "agree" if d.agree else "differ"
    relation = "<=" if d.agree else ">"
    return [
        f"max abs difference:   {d.max_abs}",
        f"mean abs difference:  {d.mean_abs:.4f}",
        f"PSNR:                 {psnr}",
        f"pixels over tolerance {d.tolerance}: {d.over} of {d.total} ({_percent(d.fraction)})",
        f"{verdict}: {_percent(d.fraction)} of pixels over tolerance {d.tolerance} "
        f"{relation} limit {_percent(d.max_fraction)}",
    ]


# --------------------------------------------------------------------------- colour


def to_uint8(colour):
    """Float colour to 8-bit pixels by the contract's rule.

    ``clamp(c, 0, 1)`` then ``floor(255 * c + 0.5)`` (round half up); NaN becomes 0,
    +inf 255, -inf 0. The arithmetic is done in float64, where ``255 * c`` is exact for
    float32 input, so the result depends only on the stored value, not on its dtype.

    Parameters
    ----------
    colour : numpy.ndarray, shape (H, W, 3), float
        Linear display colour, nominally 0..1.

    Returns
    -------
    numpy.ndarray, shape (H, W, 3), dtype uint8
    """
    c = np.asarray(colour, dtype=np.float64)
    c = np.nan_to_num(c, nan=0.0, posinf=1.0, neginf=0.0)
    c = np.clip(c, 0.0, 1.0)
    return np.floor(255.0 * c + 0.5).astype(np.uint8)


def downsample(colour, s):
    """Box-filter a supersampled colour buffer down to the image size.

    Each output pixel is the mean of its ``s x s`` block of samples, each sample first
    clamped to [0, 1] (NaN counted as 0, as in :func:`to_uint8`). Accumulated in float64.

    Parameters
    ----------
    colour : numpy.ndarray, shape (H * s, W * s, 3), float32
        Sample colours.
    s : int
        Samples per pixel along each axis, at least 1.

    Returns
    -------
    numpy.ndarray, shape (H, W, 3), dtype float32

    Raises
    ------
    ValueError
        ``s`` is not a positive integer, or the buffer is not (H * s, W * s, 3).
    """
    if int(s) != s or s < 1:
        raise ValueError(f"s must be a positive integer, got {s!r}")
    s = int(s)
    c = np.asarray(colour)
    if c.ndim != 3 or c.shape[2] != 3 or c.shape[0] % s or c.shape[1] % s:
        raise ValueError(f"colour must have shape (H*{s}, W*{s}, 3), got {c.shape}")
    c = np.clip(np.nan_to_num(c, nan=0.0, posinf=1.0, neginf=0.0), 0.0, 1.0)
    if s == 1:
        return c.astype(np.float32)
    h, w = c.shape[0] // s, c.shape[1] // s
    blocks = c.reshape(h, s, w, s, 3)
    return blocks.mean(axis=(1, 3), dtype=np.float64).astype(np.float32)
