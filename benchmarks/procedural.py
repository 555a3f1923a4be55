"""Procedural texture benchmark: marble filling a 1920x1080 frame beside a flat colour.

    python -m renderer.benchmarks.procedural [--frames 7] [--threads N]

benchmarks/scenes/marble.yaml (a wall of marble, 6 octaves of Perlin turbulence per
pixel, Phong lit) is rendered warm several times, then the same scene with the texture
removed (``--set objects[0].material.texture=null``), and the median frame times, pixels
per second and the cost of the pattern per pixel are printed. Medians: shared machines.
"""
import argparse
import sys
from pathlib import Path

import renderer
from renderer import pipeline
from renderer.benchmarks.warm import warm_frames

ROOT = Path(__file__).resolve().parents[1]   # the checkout, or the installed renderer/

SCENE = Path(__file__).resolve().parent / "scenes" / "marble.yaml"


def median_frame(overrides, frames, threads):
    scene = renderer.load_scene(SCENE, overrides)
    run = warm_frames(scene, frames, threads)
    return run.median, run.stages["raster and shade"], scene


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=7)
    parser.add_argument("--threads", type=int, default=None)
    args = parser.parse_args()
    marble, marble_raster, scene = median_frame([], args.frames, args.threads)
    flat, flat_raster, _ = median_frame(["objects[0].material.texture=null"], args.frames,
                                        args.threads)
    pixels = scene.image.width * scene.image.height
    threads = args.threads or pipeline.default_threads()
    print(f"1920x1080, median of {args.frames} warm frames, threads={threads}")
    print(f"  marble      {1000 * marble:7.1f} ms   {pixels / marble / 1e6:6.1f} Mpx/s   "
          f"(raster and shade {1000 * marble_raster:.1f} ms)")
    print(f"  flat colour {1000 * flat:7.1f} ms   {pixels / flat / 1e6:6.1f} Mpx/s   "
          f"(raster and shade {1000 * flat_raster:.1f} ms)")
    print(f"  marble costs {1e9 * (marble_raster - flat_raster) * threads / pixels:.0f} ns "
          f"per pixel per thread ({marble / flat:.2f}x the flat frame)")


if __name__ == "__main__":
    main()
