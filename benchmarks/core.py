"""Core benchmark: the heavy scene warm, and time to first image cold and warm.

    python -m renderer.benchmarks.core [--frames 7] [--threads N] [--scene scenes/heavy.yaml]

Warm: the heavy scene (1920x1080, 104k-triangle torus knot, Phong, two lights) is
rendered once to compile (or load) its kernels, then ``--frames`` more times; the
median frame time, triangles per second, pixels per second and the median time of each
stage are printed. Cold: a whole ``scanline render`` process on a 640x480 scene, first
with an empty Numba cache (everything compiles) and then with that cache warm; the
median of several warm-cache runs is printed. Medians, because the machines are shared.
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import renderer
from renderer import pipeline
from renderer.benchmarks.warm import warm_frames

ROOT = Path(__file__).resolve().parents[1]   # the checkout, or the installed renderer/


def warm(scene_path, frames, threads):
    scene = renderer.load_scene(scene_path)
    run = warm_frames(scene, frames, threads)
    return scene, run.times, run.stages, run.counts


def process_time(scene_path, cache_dir, out):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir))
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "renderer.cli.main", "render", str(scene_path), "-o", str(out)],
                   check=True, env=env, cwd=ROOT)
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default=str(ROOT / "scenes" / "heavy.yaml"))
    parser.add_argument("--small", default=str(ROOT / "scenes" / "shading_modes.yaml"))
    parser.add_argument("--frames", type=int, default=7)
    parser.add_argument("--warm-runs", type=int, default=5)
    parser.add_argument("--threads", type=int, default=None)
    args = parser.parse_args()

    scene, times, stages, counts = warm(args.scene, args.frames, args.threads)
    median = statistics.median(times)
    pixels = scene.image.width * scene.image.height
    print(f"heavy scene: {Path(args.scene).name} {scene.image.width}x{scene.image.height}, "
          f"{counts['triangles in']:,} triangles, threads={args.threads or pipeline.default_threads()}")
    print(f"  frame time median {1000 * median:.1f} ms  (min {1000 * min(times):.1f}, "
          f"max {1000 * max(times):.1f}, {len(times)} frames)")
    print(f"  triangles/s {counts['triangles in'] / median / 1e6:.2f} M   "
          f"pixels/s {pixels / median / 1e6:.1f} M   "
          f"shaded pixels/s {counts['pixels shaded'] / median / 1e6:.1f} M")
    print("  stages (median): " + ", ".join(f"{k} {1000 * v:.1f} ms" for k, v in stages.items()))

    with tempfile.TemporaryDirectory() as tmp:
        cache, out = Path(tmp) / "numba-cache", Path(tmp) / "first.png"
        cold = process_time(args.small, cache, out)
        warm_runs = [process_time(args.small, cache, out) for _ in range(args.warm_runs)]
    print(f"first image, whole `scanline render` process, {Path(args.small).name}:")
    print(f"  empty cache {cold:.2f} s   warm cache median {statistics.median(warm_runs):.2f} s "
          f"(min {min(warm_runs):.2f}, {len(warm_runs)} runs)")


if __name__ == "__main__":
    main()
