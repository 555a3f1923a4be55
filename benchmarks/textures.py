"""Texture benchmarks: the cost of texturing, and what a phong map saves against phong.

    python -m renderer.benchmarks.textures [--frames 7] [--threads N]

Prints, for each scene, the median warm frame time (after one render that compiles or
loads the kernels), pixels per second and the time of each stage:

- scenes/heavy.yaml, untextured: its figure must not regress against the core's;
- benchmarks/scenes/fill_textured.yaml: 1920x1080, a trilinear-textured ground plane
  filling the frame, Phong lit; beside fill_plain.yaml, the same without the texture;
- benchmarks/scenes/heavy_phong_dir.yaml against heavy_phong_map.yaml: the same knot and
  directional lights, Phong against a 256x256 phong map: the time each takes and the
  phong map's error against Phong (PSNR, max and mean abs difference, share of pixels
  over 2/255), through renderer.images.compare.
Medians, because these machines are shared.
"""
import argparse
import sys
from pathlib import Path

import renderer
from renderer import images, pipeline
from renderer.benchmarks.warm import warm_frames

ROOT = Path(__file__).resolve().parents[1]   # the checkout, or the installed renderer/

HERE = Path(__file__).resolve().parent / "scenes"


def timed(path, frames, threads, overrides=(), label=None):
    scene = renderer.load_scene(path, overrides)
    run = warm_frames(scene, frames, threads)
    pixels = scene.image.width * scene.image.height
    print(f"{label or Path(path).name:24s} {1000 * run.median:8.1f} ms  "
          f"{pixels / run.median / 1e6:7.1f} Mpx/s   "
          + ", ".join(f"{k} {1000 * v:.1f}" for k, v in run.stages.items()))
    return run.median, run.image


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=7)
    parser.add_argument("--threads", type=int, default=None)
    args = parser.parse_args()
    print(f"median of {args.frames} warm frames, threads={args.threads or pipeline.default_threads()}")
    timed(ROOT / "scenes" / "heavy.yaml", args.frames, args.threads)
    textured, _ = timed(HERE / "fill_textured.yaml", args.frames, args.threads)
    plain, _ = timed(HERE / "fill_plain.yaml", args.frames, args.threads)
    print(f"  texturing costs {1000 * (textured - plain):.1f} ms a frame ({textured / plain:.2f}x)")
    phong, reference = timed(HERE / "heavy_phong_dir.yaml", args.frames, args.threads)
    fast, approx = timed(HERE / "heavy_phong_map.yaml", args.frames, args.threads)
    report(phong, fast, approx, reference)
    # The map's cost does not grow with the lights; Phong's does. Eight directional lights:
    lights = ["lights=[{type: ambient, color: [0.05, 0.05, 0.05]}"] + [
        f"{{type: directional, direction: [{x}, {y}, -1], color: [0.12, 0.11, 0.1]}}"
        for x in (-1, 1) for y in (-1, 0, 1, 0.5)]
    many = [", ".join(lights) + "]"]
    phong8, reference8 = timed(HERE / "heavy_phong_dir.yaml", args.frames, args.threads, many,
                               "phong, 8 lights")
    fast8, approx8 = timed(HERE / "heavy_phong_map.yaml", args.frames, args.threads, many,
                           "phong map, 8 lights")
    report(phong8, fast8, approx8, reference8)


def report(phong, fast, approx, reference):
    d = images.compare(approx, reference, tolerance=2)
    print(f"  phong map: {phong / fast:.2f}x the speed of phong ({1000 * (phong - fast):.1f} ms "
          f"saved); error against phong: PSNR {d.psnr:.1f} dB, max {d.max_abs}, "
          f"mean {d.mean_abs:.3f}, {100 * d.fraction:.2f}% of pixels over 2/255")


if __name__ == "__main__":
    main()
