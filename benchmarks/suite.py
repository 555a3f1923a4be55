"""The benchmark suite behind ``scanline bench``: what is measured, and how.

Every scene is measured in a fresh Python process of its own (``python -m
renderer.benchmarks.suite measure SCENE ...``, see :func:`measure`), so
that its peak memory is its own and a scene that fails cannot take the others with it.
In that process:

1. the scene is loaded (a scene that does not load is *skipped*, with the one-line
   reason) and rendered once, which compiles or loads its kernels (``first_render_s``);
2. ``frames`` warm frames are rendered with a ``renderer.pipeline.RenderStats`` each:
   the median frame time, triangles in / median, pixels shaded / median, and the median
   of each stage (geometry, setup, raster and shade, output);
3. peak memory, two figures: ``peak_rss_mb``, ``resource.getrusage(RUSAGE_SELF)
   .ru_maxrss`` after those frames, the high-water mark of the whole process (the
   interpreter, NumPy, Numba and LLVM, the kernels, the scene and every render buffer;
   ``baseline_rss_mb`` is the same figure before the scene was loaded); and
   ``tracemalloc_peak_mb``, the peak of what ``tracemalloc`` sees during one more warm
   render: Python objects and NumPy buffers, those the compiled kernels allocate
   included (Numba's runtime allocates through Python's allocator), with the render's
   workspace dropped first so that its scratch arrays count (renderer/workspace.py);
4. unless told not to, the same scene with ``benchmarks.opengl.GLRenderer`` (Mesa
   llvmpipe): its median frame over the same number of frames (``GLRenderer.render``'s
   ``last_seconds``: clear, draw and glFinish, no upload or shader compile; ours is the
   whole ``renderer.render`` call) into an RGBA8 framebuffer, what a GL user renders
   into (an RGBA32F one is slower and would flatter us), the ratio ours / llvmpipe,
   and the PSNR of the two images (``renderer.images.compare``; GL's image for it is
   drawn once more into an RGBA32F framebuffer, so that both images round by our rule).

A scene whose first render compiled kernels (Numba's compile events) rather than loading
them from the cache is measured again in another fresh process, since compiling raises
the peak memory. The parent process (:func:`run_scenes`, :func:`kernels`, :func:`startup`,
:func:`scaling`) collects the workers' JSON; ``cli/bench.py`` prints it. Medians
throughout, because the machines are shared.
"""
import argparse
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]   # the checkout, or the installed renderer/

EXAMPLES = ROOT / "scenes"
HERE = Path(__file__).resolve().parent / "scenes"

DEFAULT_FRAMES = 7
QUICK_FRAMES = 3
STAGES = ("geometry", "setup", "raster and shade", "output")

#: The default set besides the example scenes: (name, path, what it stresses).
BENCHMARK_SCENES = (
    ("heavy", EXAMPLES / "heavy.yaml", "104k triangles, Phong, two lights"),
    ("fill_textured", HERE / "fill_textured.yaml", "fill-bound: a trilinear-textured plane"),
    ("many_small", HERE / "many_small.yaml", "1M triangles, most under 4 pixels"),
    ("clipping", HERE / "clipping.yaml", "inside a tunnel: 65k triangles cross near"),
    ("marble", HERE / "marble.yaml", "procedural marble filling the frame"),
)

#: The heavy scene again, with every output beyond colour (renderer/outputs.py), measured
#: beside its colour-only row (not with --quick): (name, path, outputs).
OUTPUT_SCENES = (("heavy +outputs", EXAMPLES / "heavy.yaml",
                  ("color", "linear", "depth", "normal", "object_id", "uv", "alpha")),)

KERNEL_SCENES = (("flat", HERE / "kernels_flat.yaml"),
                 ("every feature", HERE / "kernels_full.yaml"))
STARTUP_SCENE = EXAMPLES / "shading_modes.yaml"     # 640x480
#: After STARTUP_SCENE's cold start: a scene of another variant, whose first image then
#: compiles its own raster kernel with the shared kernels (and callees) cached.
STARTUP_VARIANT_SCENE = EXAMPLES / "textures_maps.yaml"
STARTUP_RUNS = 5
RESOLUTIONS = ((640, 480), (1280, 720), (1920, 1080), (3840, 2160))
#: The memory target's render: the heavy scene at 8K (one warm frame is enough for the peak).
HUGE_SIZE = (7680, 4320)
HUGE_SCENE = EXAMPLES / "heavy.yaml"
RESOLUTION_SCENE = EXAMPLES / "heavy.yaml"
# The many_small torus (1920x1080) with (segments, rings): 2 * segments * rings triangles.
TRIANGLE_STEPS = ((32, 16), (100, 50), (316, 158), (1000, 500), (2000, 1000))
TRIANGLE_SCENE = HERE / "many_small.yaml"
#: --full: every example scene again at this size, beside llvmpipe (the fill-rate target
#: is set at 1920x1080; most example scenes are drawn at 640x480).
EXAMPLE_SIZE = (1920, 1080)
#: A ratio counts toward the example scenes' target only where llvmpipe draws the same
#: image, its PSNR against ours at least this (the GL reference draws no shadows, for one).
SAME_IMAGE_PSNR_DB = 30.0

#: Targets printed beside the figures (never asserted): key -> (text, test).
TARGETS = {
    "heavy_vs_gl": ("heavy scene at most 0.7x llvmpipe", lambda x: x <= 0.7),
    "fill_vs_gl": ("fill-bound at most 1.0x llvmpipe", lambda x: x <= 1.0),
    "many_small_tps": ("many small triangles at least 20M triangles/s", lambda x: x >= 20e6),
    "startup_warm": ("640x480 process, warm cache, under 0.5 s", lambda x: x < 0.5),
    "startup_variant": ("first image of a new variant, shared kernels cached, under 4 s",
                        lambda x: x < 4.0),
    "startup_cold": ("640x480 process, empty cache, under 8 s", lambda x: x < 8.0),
    "examples_vs_gl": ("example scenes at 1920x1080 at most 1.0x llvmpipe (the worst)",
                       lambda x: x <= 1.0),
    "heavy_memory": ("heavy scene peak memory under 500 MB", lambda x: x < 500.0),
    "huge_memory": ("7680x4320 render peak memory under 3 GB", lambda x: x < 3000.0),
}

MB = 1e6


def default_scenes(quick=False):
    """(name, path) of the scenes ``scanline bench`` runs without SCENE arguments: the
    benchmark scenes, then every example scene (``quick``: the example scenes only)."""
    chosen = [] if quick else [(name, path) for name, path, _ in BENCHMARK_SCENES]
    seen = {path.resolve() for _, path in chosen}
    for path in sorted(EXAMPLES.glob("*.yaml")):
        if path.resolve() not in seen:
            chosen.append((path.stem, path))
    return chosen


def display_path(path):
    """``path`` relative to the project (or the working folder) where it lies inside."""
    path = Path(path)
    for base in (ROOT, Path.cwd()):
        try:
            return str(path.resolve().relative_to(base.resolve()))
        except ValueError:
            pass
    return str(path)


def default_threads():
    from renderer import pipeline

    return pipeline.default_threads()


def load_average():
    """The 1-minute load average (None where the system has none): on a shared machine,
    above the core count means other processes slowed these figures."""
    try:
        return os.getloadavg()[0]
    except (AttributeError, OSError):
        return None


# --------------------------------------------------------------------- one scene, measured


def _maxrss_bytes():
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak if sys.platform == "darwin" else peak * 1024   # Linux reports KiB


def _one_line(err):
    text = str(err).strip().splitlines()
    return f"{type(err).__name__}: {text[0] if text else ''}".rstrip(": ")


def measure(path, frames=DEFAULT_FRAMES, threads=None, overrides=(), gl=True, outputs=()):
    """Measure one scene in this process (see the module's docstring); returns a dict
    that ``json.dumps`` takes. ``status`` is "ok", or "skipped" with ``reason`` when the
    scene does not load; GL's figures are under ``gl`` (``gl.error`` where GL failed).
    ``outputs``: render these outputs beyond colour too, every frame."""
    wanted = tuple(outputs) or None
    import tracemalloc

    import renderer
    from renderer.benchmarks.warm import warm_frames
    from renderer import images, pipeline
    from renderer.errors import ScanlineError

    baseline = _maxrss_bytes()
    result = {"path": display_path(path), "overrides": list(overrides), "status": "ok",
              "reason": None, "frames": frames,
              "threads": threads or pipeline.default_threads()}
    try:
        scene = renderer.load_scene(path, overrides=list(overrides))
    except (ScanlineError, OSError, ValueError) as err:
        result.update(status="skipped", reason=str(err).strip().splitlines()[0])
        return result
    width, height, samples = scene.image.width, scene.image.height, scene.render.samples
    result.update(width=width, height=height, samples=samples)

    with _compile_recorder() as compiles:
        start = time.perf_counter()
        ours = renderer.render(scene, threads=threads, outputs=wanted)   # compile or load
        result["first_render_s"] = time.perf_counter() - start
    # Whether Numba compiled (rather than loaded from its cache) anything: compiling
    # raises the process's peak memory (LLVM), so run_scenes measures such a scene again.
    result["compiled"] = None if compiles is None else bool(compiles.buffer)
    run = warm_frames(scene, frames, threads, first=False, outputs=wanted)
    times, counts, ours, median = run.times, run.counts, run.image, run.median
    result.update(
        times_s=times, median_s=median, min_s=min(times),
        triangles=counts.get("triangles in", 0), counts=counts,
        stages_s=run.stages,
        triangles_per_s=counts.get("triangles in", 0) / median,
        pixels_per_s=width * height * samples * samples / median,
        shaded_pixels_per_s=counts.get("pixels shaded", 0) / median,
        peak_rss_mb=_maxrss_bytes() / MB, baseline_rss_mb=baseline / MB,
    )
    from renderer import workspace

    workspace.release()   # so that the scratch arrays are allocated, and seen, again
    tracemalloc.start()
    try:
        renderer.render(scene, threads=threads, outputs=wanted)
        result["tracemalloc_peak_mb"] = tracemalloc.get_traced_memory()[1] / MB
    finally:
        tracemalloc.stop()

    if gl:
        result["gl"] = _measure_gl(scene, ours, frames, threads, images)
    return result


def _compile_recorder():
    """A recorder of Numba's compile events (numba.core.event), or a null context that
    gives None where this Numba has no event API."""
    import contextlib

    try:
        from numba.core import event
        return event.install_recorder("numba:compile")
    except (ImportError, AttributeError):
        return contextlib.nullcontext(None)


def _measure_gl(scene, ours, frames, threads, images):
    """GL's median frame, ours / GL and the PSNR, or {"error": why}."""
    try:
        from renderer.benchmarks.opengl import GLRenderer
    except Exception as err:   # noqa: BLE001 - any import failure is a reason to show
        return {"error": _one_line(err)}
    gl = GLRenderer(threads=threads)
    try:
        ok, reason = gl.available()
        if not ok:
            return {"error": reason, "unavailable": True}
        theirs = gl.render(scene, repeats=1)                       # RGBA32F: the image
        gl.render(scene, repeats=max(1, frames), dtype="f1")        # RGBA8: the timing
        out = {"renderer": str(gl.info.get("GL_RENDERER", "")), "median_s": gl.last_seconds,
               "times_s": list(gl.last_times), "framebuffer": "RGBA8"}
        diff = images.compare(ours, theirs)
        out["psnr"] = None if math.isinf(diff.psnr) else diff.psnr   # JSON has no inf
        out["identical"] = diff.max_abs == 0
        out["max_abs"] = int(diff.max_abs)
        return out
    except Exception as err:   # noqa: BLE001 - GL's failure is a note, not the end
        return {"error": _one_line(err)}
    finally:
        try:
            gl.close()
        except Exception:   # noqa: BLE001
            pass


def run_worker(path, frames=DEFAULT_FRAMES, threads=None, overrides=(), gl=True,
               cache_dir=None, timeout=3600, outputs=()):
    """:func:`measure` in a fresh process; ``cache_dir``: its NUMBA_CACHE_DIR (an empty
    folder times a cold compile). Returns the dict, with status "failed" and the last
    line the process wrote where it did not finish."""
    with tempfile.TemporaryDirectory(prefix="scanline-bench-") as tmp:
        out = Path(tmp) / "result.json"
        # -m from the project folder: benchmarks.opengl imports as it does in the tests.
        command = [sys.executable, "-m", "renderer.benchmarks.suite", "measure",
                   str(Path(path).resolve()), "--frames", str(frames), "--out", str(out)]
        if threads:
            command += ["--threads", str(threads)]
        for item in overrides:
            command += ["--set", item]
        if not gl:
            command.append("--no-gl")
        if outputs:
            command += ["--outputs", ",".join(outputs)]
        env = dict(os.environ)
        if cache_dir is not None:
            env["NUMBA_CACHE_DIR"] = str(cache_dir)
        base = {"path": display_path(path), "overrides": list(overrides), "frames": frames,
                "status": "failed"}
        try:
            done = subprocess.run(command, cwd=ROOT, env=env, capture_output=True,
                                  text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return {**base, "reason": f"timed out after {timeout} s"}
        if done.returncode != 0 or not out.exists():
            lines = [line for line in (done.stderr or done.stdout).splitlines() if line.strip()]
            return {**base, "reason": lines[-1].strip() if lines
                    else f"exit status {done.returncode}"}
        result = json.loads(out.read_text())
        result["path"] = base["path"]
        if result.get("reason"):   # name the scene as it was given, not the worker's path
            result["reason"] = result["reason"].replace(str(Path(path).resolve()), base["path"])
        return result


def gl_status(threads=None):
    """(ok, "llvmpipe (...)" or the reason GL cannot start), checked in this process."""
    try:
        from renderer.benchmarks.opengl import GLRenderer
    except Exception as err:   # noqa: BLE001
        return False, f"benchmarks.opengl does not import: {_one_line(err)}"
    gl = GLRenderer(threads=threads)
    try:
        return gl.available()
    except Exception as err:   # noqa: BLE001
        return False, _one_line(err)
    finally:
        try:
            gl.close()
        except Exception:   # noqa: BLE001
            pass


def run_scenes(scenes, frames, threads, gl, progress=None):
    """Measure each (name, path) in its own process; ``progress(i, n, name, result)`` is
    called before (result None) and after each. Returns the list of result dicts. An
    item (name, path, outputs) renders those outputs too (OUTPUT_SCENES), without GL."""
    results = []
    for index, (name, path, *rest) in enumerate(scenes, 1):
        outputs = rest[0] if rest else ()
        use_gl = gl and not outputs
        if progress:
            progress(index, len(scenes), name, None)
        result = run_worker(path, frames, threads, gl=use_gl, outputs=outputs)
        if result.get("compiled"):
            # Its kernels were compiled in that process, not loaded: measure it again,
            # with them cached, so that its peak memory is the scene's and not LLVM's.
            first = result["first_render_s"]
            result = run_worker(path, frames, threads, gl=use_gl, outputs=outputs)
            result["compiled_first_render_s"] = first
        result["name"] = name
        results.append(result)
        if progress:
            progress(index, len(scenes), name, result)
    return results


# ------------------------------------------------------------------------ --full sections


def kernels(frames, threads, progress=None):
    """The flat scene against the same geometry with every feature on: warm frame time
    and the first render in a process with an empty Numba cache (everything compiles:
    its compile time is first render - warm median)."""
    out = []
    for name, path in KERNEL_SCENES:
        if progress:
            progress(f"kernels: {name} ({path.name}), empty cache")
        with tempfile.TemporaryDirectory(prefix="scanline-bench-cache-") as cache:
            result = run_worker(path, frames, threads, gl=False, cache_dir=cache)
        result["name"] = name
        if result["status"] == "ok":
            result["compile_s"] = max(0.0, result["first_render_s"] - result["median_s"])
        out.append(result)
    return out


def _process_seconds(scene, cache_dir, output, write_bytecode=False):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir))
    if write_bytecode:     # Python's default, whatever this process was started with
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "renderer.cli.main", "render", str(scene), "-o",
                           str(output)], cwd=ROOT, env=env, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        lines = done.stderr.strip().splitlines() or [f"exit status {done.returncode}"]
        raise RuntimeError(lines[-1])
    return seconds


def startup(scene=STARTUP_SCENE, runs=STARTUP_RUNS, progress=None,
            variant_scene=STARTUP_VARIANT_SCENE):
    """Wall time of whole ``scanline render`` processes on a 640x480 scene (start to
    image written): first with an empty Numba cache, then ``variant_scene`` (another
    kernel variant: its raster kernel compiles, the shared kernels load), then ``runs``
    times ``scene`` with the cache filled (the median).

    The first process writes the bytecode of the modules it imports, as a first run
    does by Python's default, even where this one runs with PYTHONDONTWRITEBYTECODE:
    "warm" is then warm for Python too, as in an installed copy (pip writes bytecode)
    or after `scanline compile`; without it, a checkout compiles the package's sources
    in every process, some 70 ms of CPU more (docs/benchmarks.md, "Warm start")."""
    result = {"path": display_path(scene), "runs": runs,
              "variant_path": display_path(variant_scene)}
    try:
        with tempfile.TemporaryDirectory(prefix="scanline-bench-start-") as tmp:
            cache, image = Path(tmp) / "numba-cache", Path(tmp) / "first.png"
            if progress:
                progress(f"start-up: {Path(scene).name}, empty cache")
            result["cold_s"] = _process_seconds(scene, cache, image, write_bytecode=True)
            if progress:
                progress(f"start-up: {Path(variant_scene).name}, shared kernels cached")
            result["variant_s"] = _process_seconds(variant_scene, cache, image)
            if progress:
                progress(f"start-up: {Path(scene).name}, warm cache x{runs}")
            warm = [_process_seconds(scene, cache, image) for _ in range(runs)]
    except RuntimeError as err:
        result.update(status="failed", reason=str(err))
        return result
    result.update(status="ok", warm_times_s=warm, warm_s=statistics.median(warm))
    return result


def huge(threads, progress=None):
    """The heavy scene at HUGE_SIZE in a worker of its own, one warm frame, no OpenGL:
    its peak memory is the 8K memory target's figure."""
    width, height = HUGE_SIZE
    if progress:
        progress(f"memory: {HUGE_SCENE.name} at {width}x{height}")
    result = run_worker(HUGE_SCENE, 1, threads, gl=False,
                        overrides=(f"image.width={width}", f"image.height={height}"))
    result.update(name=f"heavy {width}x{height}")
    return result


def examples_at(size=EXAMPLE_SIZE, frames=DEFAULT_FRAMES, threads=None, gl=True,
                progress=None, scenes=None):
    """Every example scene (or the (name, path) ``scenes``) drawn at ``size`` instead of
    its own, each in its own process beside llvmpipe, as run_scenes measures them."""
    width, height = size
    chosen = scenes or [(path.stem, path) for path in sorted(EXAMPLES.glob("*.yaml"))]
    sets = (f"image.width={width}", f"image.height={height}")
    out = []
    for index, (name, path) in enumerate(chosen, 1):
        if progress:
            progress(f"example scenes at {width}x{height}: [{index}/{len(chosen)}] {name}")
        result = run_worker(path, frames, threads, overrides=sets, gl=gl)
        result["name"] = name
        out.append(result)
    return out


def same_image(result):
    """Whether llvmpipe drew ``result``'s scene as we did (identical, or a PSNR of at
    least SAME_IMAGE_PSNR_DB), so that the ratio of the times compares the same work."""
    gl = result.get("gl") or {}
    if result.get("status") != "ok" or not gl.get("median_s"):
        return False
    return bool(gl.get("identical")) or (gl.get("psnr") or 0.0) >= SAME_IMAGE_PSNR_DB


def worst_ratio(results):
    """(ours / GL, name) of the slowest of ``results`` against llvmpipe, counting only
    those GL drew the same (:func:`same_image`); (None, None) where there is none."""
    ratios = [(r["median_s"] / r["gl"]["median_s"], r.get("name")) for r in results
              if same_image(r)]
    return max(ratios) if ratios else (None, None)


def fit_exponent(sizes, seconds):
    """The least-squares slope of log(seconds) against log(size): time ~ size^slope."""
    points = [(math.log(s), math.log(t)) for s, t in zip(sizes, seconds) if s > 0 and t > 0]
    if len(points) < 2:
        return None
    mx = sum(x for x, _ in points) / len(points)
    my = sum(y for _, y in points) / len(points)
    sxx = sum((x - mx) ** 2 for x, _ in points)
    return sum((x - mx) * (y - my) for x, y in points) / sxx if sxx else None


def scaling(frames, threads, progress=None):
    """Frame time against resolution (the heavy scene) and against triangle count (the
    many_small torus at 1920x1080), each with its fitted exponent."""
    out = {}
    rows = []
    for width, height in RESOLUTIONS:
        if progress:
            progress(f"scaling: {RESOLUTION_SCENE.name} at {width}x{height}")
        result = run_worker(RESOLUTION_SCENE, frames, threads, gl=False,
                            overrides=(f"image.width={width}", f"image.height={height}"))
        result.update(size=width * height, label=f"{width}x{height}")
        rows.append(result)
    out["resolution"] = {"scene": display_path(RESOLUTION_SCENE), "size": "pixels",
                         "points": rows, "exponent": _exponent(rows)}
    rows = []
    for segments, rings in TRIANGLE_STEPS:
        if progress:
            progress(f"scaling: torus {segments}x{rings} ({2 * segments * rings:,} triangles)")
        result = run_worker(TRIANGLE_SCENE, frames, threads, gl=False,
                            overrides=(f"objects[0].primitive.segments={segments}",
                                       f"objects[0].primitive.rings={rings}"))
        result.update(size=2 * segments * rings, label=f"{2 * segments * rings:,}")
        rows.append(result)
    out["triangles"] = {"scene": display_path(TRIANGLE_SCENE), "size": "triangles",
                        "points": rows, "exponent": _exponent(rows)}
    return out


def _exponent(rows):
    ok = [r for r in rows if r.get("status") == "ok"]
    return fit_exponent([r["size"] for r in ok], [r["median_s"] for r in ok])


def targets(results, startup_result=None, huge_result=None, examples=None):
    """Each target: {key, text, value, unit, met} (value None where not measured);
    ``examples``: the rows of :func:`examples_at` (the worst one's name is ``scene``)."""
    by_name = {r.get("name"): r for r in results if r.get("status") == "ok"}

    def ratio(name):
        gl = (by_name.get(name) or {}).get("gl") or {}
        return by_name[name]["median_s"] / gl["median_s"] if gl.get("median_s") else None

    worst = worst_ratio(examples or [])
    values = {
        "heavy_vs_gl": (ratio("heavy") if "heavy" in by_name else None, "x"),
        "fill_vs_gl": (ratio("fill_textured") if "fill_textured" in by_name else None, "x"),
        "many_small_tps": ((by_name["many_small"]["triangles_per_s"]
                            if "many_small" in by_name else None), "triangles/s"),
        "startup_warm": ((startup_result or {}).get("warm_s"), "s"),
        "startup_variant": ((startup_result or {}).get("variant_s"), "s"),
        "startup_cold": ((startup_result or {}).get("cold_s"), "s"),
        "heavy_memory": ((by_name["heavy"]["peak_rss_mb"] if "heavy" in by_name else None),
                         "MB"),
        "examples_vs_gl": (worst[0], "x"),
        "huge_memory": (((huge_result or {}).get("peak_rss_mb")
                         if (huge_result or {}).get("status") == "ok" else None), "MB"),
    }
    out = []
    for key, (text, test) in TARGETS.items():
        value, unit = values[key]
        out.append({"key": key, "text": text, "value": value, "unit": unit,
                    "met": None if value is None else bool(test(value))})
        if key == "examples_vs_gl" and value is not None:
            out[-1]["scene"] = worst[1]
    return out


# ------------------------------------------------------------------------------- worker


def main(argv=None):
    parser = argparse.ArgumentParser(description="Measure one scene (run by scanline bench).")
    sub = parser.add_subparsers(dest="command", required=True)
    one = sub.add_parser("measure", help="measure one scene; write the JSON to --out")
    one.add_argument("scene")
    one.add_argument("--frames", type=int, default=DEFAULT_FRAMES)
    one.add_argument("--threads", type=int, default=None)
    one.add_argument("--set", dest="sets", action="append", default=[])
    one.add_argument("--no-gl", action="store_true")
    one.add_argument("--out", required=True)
    one.add_argument("--outputs", default="", help="outputs beyond colour, comma-separated")
    args = parser.parse_args(argv)
    result = measure(args.scene, args.frames, args.threads, args.sets, gl=not args.no_gl,
                     outputs=[n for n in args.outputs.split(",") if n])
    Path(args.out).write_text(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
