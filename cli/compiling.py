"""Saying when kernels compile, and how long compiling took.

Numba fires its ``numba:compile`` event only when it compiles a function, never when it
loads one from the on-disk cache, so a listener on it (:class:`CompileWatch`) knows
exactly when a render pays for compiling: ``scanline render`` then says so once on
standard error ("compiling kernels for this scene, first use: about N s") and
``--stats`` prints the compile time apart from the stages it fell in.

The "about N s" is an estimate from :data:`SECONDS`, figures measured on a 2-core
machine (docs/benchmarks.md, "First image"): the shared kernels (vertex, face, binning
and resolve stages) and a raster kernel variant, whose own time grows with the features
it compiles in. The raster kernel compiles in a child process while this one compiles
the rest (renderer/precompile.py), so with a child the estimate is the longer of the two.
"""
import sys
import time

#: Measured compile seconds (2 cores, 2026-12-17): the stages this process compiles when
#: none is cached; a raster kernel whose callees are cached already; its callees when
#: they are not; and what each feature adds to a raster kernel.
SECONDS = {
    "shared": 5.5,
    "raster": 3.5,
    "raster callees": 5.5,
    "features": {"textured": 1.5, "has_specular_map": 0.5, "has_normal_map": 1.0,
                 "has_bump_map": 1.5, "need_lod": 1.0, "procedural": 2.0,
                 "has_light_map": 1.0, "has_pixel": 0.5},
}


def _cached(function):
    """Whether Numba's cache holds an index for the dispatcher ``function``."""
    from renderer import precompile

    return precompile._cached(function)


def estimate(variant, child):
    """Seconds the first render of ``variant`` will spend compiling, from SECONDS; 0
    when its kernels are cached. ``child``: the raster kernel compiles in a child."""
    from renderer import geometry, shading
    from renderer.raster import scanline

    shared = 0.0 if _cached(geometry.project_and_code) else SECONDS["shared"]
    raster = 0.0
    if not _cached(scanline.raster_kernel(variant)):
        raster = SECONDS["raster"] + sum(
            seconds for name, seconds in SECONDS["features"].items()
            if getattr(variant, name))
        if not _cached(shading.light_span):
            raster += SECONDS["raster callees"]
    return max(shared, raster) if child else shared + raster


class CompileWatch:
    """A listener on Numba's compile events while it is installed (``with``):

    - ``seconds``: the wall time spent compiling in this process (outermost compiles
      only, since a kernel compiles its callees inside its own compile), plus the time
      spent waiting for a compiling child (:meth:`waited`);
    - ``intervals``: those (start, end) perf_counter times;
    - ``on_first()``, called once, at the first compile (or :meth:`announce`).
    """

    def __init__(self, on_first=None):
        self.intervals = []
        self.count = 0
        self._depth = 0
        self._start = None
        self._on_first = on_first
        self._listener = None

    @property
    def seconds(self):
        return sum(end - start for start, end in self.intervals)

    def announce(self):
        """Call on_first now, if it was not called yet."""
        if self._on_first is not None:
            callback, self._on_first = self._on_first, None
            callback()

    def waited(self, start, end):
        """A wait of [start, end) for a child that compiled."""
        self.intervals.append((start, end))

    def __enter__(self):
        from numba.core import event

        watch = self

        class Listener(event.Listener):
            def on_start(self, _event):
                # Numba compiles under one global lock: the events of threads never
                # interleave, so a depth counter finds the outermost compile.
                if watch._depth == 0:
                    watch._start = time.perf_counter()
                    watch.announce()
                watch._depth += 1
                watch.count += 1

            def on_end(self, _event):
                watch._depth -= 1
                if watch._depth == 0:
                    watch.intervals.append((watch._start, time.perf_counter()))

        self._listener = Listener()
        event.register("numba:compile", self._listener)
        return self

    def __exit__(self, *exc):
        from numba.core import event

        event.unregister("numba:compile", self._listener)
        return False


def split_stages(seconds, start, intervals):
    """The stage times of a RenderStats (``seconds``, in the order the stages ran from
    ``start``, back to back) with the compile time inside each taken out, and the
    compile time first, as a new dict. A part of a stage ("outputs: depth", timed
    inside "outputs") is kept as it was: where in its stage it ran is not known."""
    out = {"compile": sum(end - begin for begin, end in intervals)}
    at = start
    for name, length in seconds.items():
        if ": " in name:
            out[name] = length
            continue
        lo, hi = at, at + length
        inside = sum(max(0.0, min(hi, end) - max(lo, begin)) for begin, end in intervals)
        out[name] = max(0.0, length - inside)
        at = hi
    return out


def say_compiling(seconds):
    """The one stderr line of a render that compiles."""
    print(f"compiling kernels for this scene, first use: about {max(1, round(seconds))} s",
          file=sys.stderr, flush=True)
