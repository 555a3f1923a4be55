"""Fill rate by stage: where the raster kernel's time per pixel goes.

    python -m renderer.benchmarks.fill [--frames 15] [--threads 1] [--width 1920]

A ladder of scenes, each the one before plus one stage of per-pixel work, all a ground
plane filling the frame (benchmarks/scenes/fill_plain.yaml's camera and plane): an unlit
plane drawn by the painter's algorithm (span setup and the colour write), the same with
the z-buffer (the depth test), gouraud (interpolating three colour rows and 1/q), phong
with one directional light and no specular (the normal and view vector made unit, the
diffuse term), its specular term, a point light (fill_plain itself), then the nearest,
bilinear and trilinear texture of fill_textured.yaml. The raster stage's median time
per shaded pixel of each rung, and its difference from the rung before, is that stage's
cost in ns per pixel (on one thread by default, so the figure is a core's).

The resolve stage (float32 samples to 8-bit pixels) is timed on the same frames, and the
bytes each pixel moves in memory are set against this machine's memory bandwidth
(a large NumPy copy on one thread). Medians, because these machines are shared.
"""
import argparse
import statistics
import time
from pathlib import Path

import numpy as np

import renderer
from renderer.benchmarks.warm import warm_frames

HERE = Path(__file__).resolve().parent / "scenes"

_AMBIENT = "{type: ambient, color: [0.1, 0.1, 0.1]}"
_SUN = "{type: directional, direction: [-0.3, -1, -0.5], color: [0.8, 0.8, 0.75]}"
_POINT = "{type: point, position: [2, 3, 2], color: [0.6, 0.6, 0.7]}"
_TEXTURE = ("{image: ../../scenes/textures/checker.png, filter: %s, scale: [80, 80]}")

#: (label, the stage it adds, overrides of fill_plain.yaml)
LADDER = (
    ("unlit, painter", "span setup, colour write",
     ["render.visibility=painter", "objects[0].material.shading=unlit"]),
    ("unlit, z-buffer", "depth test", ["objects[0].material.shading=unlit"]),
    ("gouraud", "interpolation (3 rows, 1/q)",
     ["objects[0].material.shading=gouraud", f"lights=[{_AMBIENT}, {_SUN}]"]),
    ("phong, sun, diffuse", "unit normal and view, diffuse",
     ["objects[0].material.specular=0", f"lights=[{_AMBIENT}, {_SUN}]"]),
    ("phong, sun", "specular term", [f"lights=[{_AMBIENT}, {_SUN}]"]),
    ("phong, sun + point", "a point light", []),
    ("+ nearest texture", "texel fetch, nearest",
     ["objects[0].material.texture=" + _TEXTURE % "nearest"]),
    ("+ bilinear texture", "bilinear filter",
     ["objects[0].material.texture=" + _TEXTURE % "bilinear"]),
    ("+ trilinear texture", "level of detail, two levels",
     ["objects[0].material.texture=" + _TEXTURE % "trilinear"]),
)


def memory_bandwidth(megabytes=256, repeats=7):
    """A one-thread NumPy copy's bandwidth in GB/s (bytes read plus bytes written)."""
    src = np.ones(megabytes * 2 ** 20 // 8)
    dst = np.empty_like(src)
    np.copyto(dst, src)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        np.copyto(dst, src)
        times.append(time.perf_counter() - start)
    return 2 * src.nbytes / statistics.median(times) / 1e9


def bytes_per_pixel(zbuffer):
    """Bytes of memory traffic per pixel of a frame, by what each pass touches: the
    clear (float32 RGB sample and float64 depth written), the raster (the sample written,
    the depth read and written), the resolve (the sample read, 3 bytes written)."""
    depth = 8 if zbuffer else 0
    return (12 + depth) + (12 + 2 * depth) + (12 + 3)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=15)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--width", type=int, default=1920, help="height: 9/16 of it")
    args = parser.parse_args(argv)
    size = [f"image.width={args.width}", f"image.height={args.width * 9 // 16}"]
    print(f"fill rate by stage: {args.width}x{args.width * 9 // 16}, threads {args.threads}, "
          f"median of {args.frames} warm frames")
    print(f"{'rung':22s} {'adds':30s} {'raster ms':>9s} {'ns/px':>6s} {'+ns/px':>6s} "
          f"{'resolve ns/px':>13s}")
    before = None
    for label, adds, overrides in LADDER:
        scene = renderer.load_scene(HERE / "fill_plain.yaml", size + list(overrides))
        run = warm_frames(scene, args.frames, args.threads)
        shaded = run.counts["pixels shaded"]
        raster = run.stages["raster and shade"]
        ns = 1e9 * raster / shaded
        pixels = scene.image.width * scene.image.height
        resolve = 1e9 * run.stages["output"] / pixels
        step = "" if before is None else f"{ns - before:+6.2f}"
        print(f"{label:22s} {adds:30s} {1000 * raster:9.2f} {ns:6.2f} {step:>6s} "
              f"{resolve:13.2f}", flush=True)
        before = ns
    bandwidth = memory_bandwidth()
    for zbuffer in (False, True):
        b = bytes_per_pixel(zbuffer)
        print(f"memory: {b} bytes a pixel ({'z-buffer' if zbuffer else 'painter'}), "
              f"at {bandwidth:.1f} GB/s (one thread's copy) {b / bandwidth:.2f} ns/px")


if __name__ == "__main__":
    main()
