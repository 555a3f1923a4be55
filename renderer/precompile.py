"""Compiling a scene's raster kernel in a second process while this one compiles the rest.

With an empty kernel cache, a first render spends most of its time compiling: the raster
kernel variant alone is over half of it, and Numba compiles one function at a time in
a process (its compiler holds a lock). So ``scanline render`` starts a child process
that compiles the scene's raster kernel variant into the on-disk cache, while the
parent compiles and runs the geometry stage; the parent waits for the child just before
it rasterises, and loads the kernel from the cache. If the child fails, or there is no
second core or no writable cache, nothing changes: the parent compiles the kernel itself.

The child compiles by calling the kernel on arrays of exactly the types the pipeline
passes (:func:`raster_arguments`), and no bands, so it draws nothing; the test suite
checks that the parent then finds the kernel in the cache instead of compiling it.
"""
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

#: The parent gives up waiting for the child after this many seconds (and compiles the
#: kernel itself).
WAIT_SECONDS = 600

_pending = {}

#: (start, end) perf_counter times of each wait for a child in this process: compile time
#: (``scanline render --stats`` reports it apart from the stages).
waits = []


def raster_arguments(variant, sample_dtype=np.float32):
    """Arguments for scanline.raster_kernel(variant) with the types pipeline._render
    gives it, and no bands: a call compiles the kernel and draws nothing."""
    from . import procedural, shading, shadows, textures

    lay = variant.layout()
    f64 = np.float64
    return (np.zeros(0, np.int64), np.zeros(1, np.int64), np.zeros(0, np.int32),
            np.zeros((0, 4), f64), np.zeros((0, lay.size), f64), np.zeros((0, 3), np.int32),
            np.zeros((0, 6), np.float32), np.zeros(0, np.int32),
            np.zeros((1, shading.MAT_SIZE), f64),
            np.zeros((1, 1, 3), np.uint8 if variant.bytes_out else sample_dtype),
            np.zeros((1, 1), f64), 1, True, np.zeros(3, f64), np.zeros(4, f64),
            np.zeros(3, f64),
            np.zeros(3, f64), False, np.identity(3), np.zeros(3, f64), np.zeros((0, 6), f64),
            np.zeros((0, 9), f64), *textures.pack([]).arrays,
            np.zeros((0, procedural.PARAMS_SIZE), f64), np.zeros(2, np.int64),
            *shadows.empty_tables())


def _cached(kernel):
    """Whether Numba's cache holds an index for ``kernel`` (then a child would only load
    it). Also False where the kernel cannot be cached at all (see start)."""
    path = kernel.stats.cache_path
    if not path:
        return False
    name = kernel.py_func.__qualname__
    return any(Path(path).glob(f"*.{name}-*.nbi"))


def _can_cache(kernel):
    path = kernel.stats.cache_path
    return bool(path) and os.access(path if os.path.isdir(path) else os.path.dirname(path),
                                    os.W_OK)


def _cores():
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (
        os.cpu_count() or 1)


#: The JSON reports of the children :func:`start` ran with ``report`` (functions
#: compiled, seconds), as :func:`wait` read them.
reports = []


def start(variant, report=False):
    """Start compiling ``variant``'s raster kernel in a child process, unless it is cached
    already, cannot be cached, or there is no second core. Returns whether a child was
    started; :func:`wait` (which the pipeline calls before it rasterises) joins it, and
    with ``report`` keeps the child's report in :data:`reports`."""
    from .raster import scanline

    if variant in _pending or _cores() < 2:
        return False
    kernel = scanline.raster_kernel(variant)
    if _cached(kernel) or not _can_cache(kernel):
        return False
    root = Path(__file__).resolve().parents[1]
    try:
        child = subprocess.Popen(
            [sys.executable, "-m", "renderer.precompile", json.dumps(list(variant))],
            cwd=root, stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE if report else subprocess.DEVNULL,
            stderr=subprocess.DEVNULL, text=True)
    except OSError:
        return False
    _pending[variant] = child
    return True


def wait(variant):
    """Join the child compiling ``variant``'s raster kernel, if one was started; the
    kernel is then in the cache (or, if the child failed, compiles on first call)."""
    child = _pending.pop(variant, None)
    if child is None:
        return
    start = time.perf_counter()
    try:
        out, _ = child.communicate(timeout=WAIT_SECONDS)
    except subprocess.TimeoutExpired:
        child.kill()
        child.wait()
        out = None
    waits.append((start, time.perf_counter()))
    if out and child.returncode == 0:
        reports.append(json.loads(out.strip().splitlines()[-1]))


def stop():
    """End every child still compiling (the parent is stopping: Ctrl-C, SIGTERM), so
    that none is left orphaned; their half-written cache entries are Numba's to ignore."""
    while _pending:
        _, child = _pending.popitem()
        if child.poll() is None:
            child.kill()
        child.wait()


def spawn(key, module, argv):
    """Start ``python -m MODULE ARGV...`` (a compile job of ``scanline compile``) with
    its output captured; kept with the children :func:`stop` ends."""
    root = Path(__file__).resolve().parents[1]
    child = subprocess.Popen([sys.executable, "-m", module, *argv], cwd=root,
                             stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    _pending[key] = child
    return child


def finish(key):
    """Wait for the job :func:`spawn` started under ``key``: (exit status, stdout,
    stderr)."""
    child = _pending[key]
    out, err = child.communicate()
    _pending.pop(key, None)
    return child.returncode, out, err


def compiled_functions(call):
    """Run ``call()``; the number of functions Numba compiled meanwhile (its compile
    events, callees included: none when everything loaded from the cache)."""
    from numba.core import event

    with event.install_recorder("numba:compile") as recorded:
        call()
    return sum(1 for _, ev in recorded.buffer if ev.is_start)


def main(argv=None):
    """The child: compile the raster kernel of the variant given as a JSON list; prints
    a JSON line with the functions compiled and the seconds."""
    from . import variants
    from .raster import scanline

    argv = sys.argv[1:] if argv is None else argv
    start = time.perf_counter()
    variant = variants.Variant(*json.loads(argv[0]))
    kernel = scanline.raster_kernel(variant)
    compiled = compiled_functions(lambda: kernel(*raster_arguments(variant)))
    print(json.dumps({"compiled": compiled, "seconds": time.perf_counter() - start}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
