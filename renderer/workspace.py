"""Scratch arrays kept from one render to the next.

A 1920x1080 frame of a million triangles writes about 150 MB of per-vertex, per-face and
per-pixel scratch arrays. Fresh from the allocator, every page of them is a fault and a
page cleared by the kernel on first touch, serialised in part between the threads: 10 to
15 ms a frame on this class of machine, as much as a whole stage. A render therefore
takes its scratch arrays from a :class:`Workspace`, and the workspace is kept for the
next render (at most KEEP_WORKSPACES of them, each at most KEEP_BYTES), as an OpenGL
context keeps its framebuffer. Nothing a render returns lives in a workspace.

Thread safety: a workspace serves one render at a time; :func:`borrowed` hands each
concurrent render its own.
"""
import contextlib
import math
import threading

import numpy as np

#: A workspace larger than this is dropped after its render instead of kept: an 8K
#: frame's buffers are not held on to between renders.
KEEP_BYTES = 512 * 2 ** 20
#: How many idle workspaces are kept (one per render running at the same time).
KEEP_WORKSPACES = 2


class Workspace:
    """Named scratch buffers, grown as needed and reused. ``empty(name, shape, dtype)``
    is np.empty's contract (contents undefined) for an array that lives until the next
    call with the same name."""

    def __init__(self):
        self._buffers = {}

    def empty(self, name, shape, dtype=np.float64):
        return self._kept(name, shape, dtype, np.empty)

    def _kept(self, key, shape, dtype, make):
        """The kept buffer ``key`` (made by ``make``, np.empty or np.zeros, when missing
        or too small) viewed as ``shape`` of ``dtype``."""
        dtype = np.dtype(dtype)
        # Plain integer arithmetic: a render asks for twenty of these, and numpy's
        # helpers on a shape tuple cost microseconds each.
        shape = ((int(shape),) if not isinstance(shape, tuple)
                 else tuple(int(n) for n in shape))
        size = math.prod(shape) * dtype.itemsize
        buf = self._buffers.get(key)
        if buf is None or buf.shape[0] < size:
            # Some headroom, so that a count that grows a little (more triangles in view
            # next frame) does not reallocate every time.
            buf = make(size + size // 8 + 64, np.uint8)
            self._buffers[key] = buf
        return buf[:size].view(dtype).reshape(shape)

    def iota(self, n):
        """0, 1, ..., n - 1 as int64 (kept, like the buffers, and never written)."""
        key = "iota"
        buf = self._buffers.get(key)
        if buf is None or buf.shape[0] < 8 * n:
            buf = np.arange(n + n // 8, dtype=np.int64).view(np.uint8)
            self._buffers[key] = buf
        return buf[:8 * n].view(np.int64)

    def zeros(self, name, shape, dtype=np.float64):
        """Zeros of ``shape``, kept like the buffers; the caller never writes them (an
        array that a pass takes but, in this scene's variant, never reads: tangents
        without normal maps, object positions without patterns)."""
        return self._kept(("zeros", name), shape, dtype, np.zeros)

    @property
    def nbytes(self):
        return sum(b.nbytes for b in self._buffers.values())


_idle = []
_lock = threading.Lock()


@contextlib.contextmanager
def borrowed():
    """A workspace for one render: an idle one if there is one, else a new one; kept
    for the next render afterwards unless it is larger than KEEP_BYTES."""
    with _lock:
        ws = _idle.pop() if _idle else Workspace()
    try:
        yield ws
    finally:
        if ws.nbytes <= KEEP_BYTES:
            with _lock:
                _idle.append(ws)
                del _idle[:-KEEP_WORKSPACES]


def release():
    """Drop every idle workspace (their memory goes back to the allocator)."""
    with _lock:
        _idle.clear()
