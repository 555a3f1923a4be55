"""Compare our images with OpenGL's (moderngl on Mesa llvmpipe, headless), scene by scene.

    python -m renderer.benchmarks.compare_gl [SCENE ...] [--out DIR] [--tolerance 2] [--repeats 3]

Renders each scene (default: every scenes/*.yaml) with ``renderer.render`` and with
``benchmarks.opengl.GLRenderer`` and prints one row per scene: size, PSNR, the largest
channel difference, the fraction of pixels differing by more than ``--tolerance``/255
(``renderer.images.compare``), whether the pair passes the bar of tests/test_opengl.py
(PSNR >= 40 dB and at most 0.5% of pixels over 8/255), and GL's frame time (median of
``--repeats`` frames: clear, draw, glFinish). For each scene it writes
``OUT/<scene>.png``: ours | OpenGL | the difference picture of ``images.diff_image``
(red to yellow: over the tolerance; faint blue: within it).

Needs moderngl (pip install moderngl) and Mesa's EGL and llvmpipe (Debian: libegl1
libegl-mesa0 libgl1-mesa-dri). Where OpenGL cannot start, it says why and exits 0.
"""
import argparse
import math
import sys
import tempfile
from pathlib import Path

import numpy as np

import renderer
from renderer import images
from renderer.errors import ScanlineError
from renderer.benchmarks.opengl import GLRenderer

ROOT = Path(__file__).resolve().parents[1]   # the checkout, or the installed renderer/

# The agreement bar of tests/test_opengl.py.
MIN_PSNR = 40.0
EDGE_TOLERANCE = 8
MAX_EDGE_FRACTION = 0.005


def _maps(material):
    """The TextureSpecs a material samples at its UVs (not a matcap: that is looked up
    bilinear whatever its filter, in both renderers)."""
    maps = [material.texture, material.specular_map,
            material.normal_map.texture if material.normal_map else None]
    return [m for m in maps if m is not None]


def notes(scene):
    """Where OpenGL is known to differ from ours for this scene (benchmarks/opengl.py,
    "Known differences")."""
    out = []
    materials = [obj.material for obj in scene.objects]
    if any(m.filter == "trilinear" for mat in materials for m in _maps(mat)):
        out.append("trilinear: GL's lambda per 2x2 quad, approximate log2")
    if any(mat.bump_map is not None and mat.bump_map.texture.filter == "nearest"
           for mat in materials):
        out.append("nearest bump map: ours samples heights bilinear")
    if not scene.render.perspective_correct:
        out.append("affine: llvmpipe differs on clipped triangles")
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="*", help="scene files (default: scenes/*.yaml)")
    parser.add_argument("--out", help="folder for the side-by-side images (default: a new "
                                      "temporary folder)")
    parser.add_argument("--tolerance", type=int, default=2,
                        help="per-channel difference (of 255) a pixel may have before it "
                             "counts as over (default 2)")
    parser.add_argument("--repeats", type=int, default=3,
                        help="timed GL frames per scene (default 3)")
    args = parser.parse_args(argv)

    gl = GLRenderer()
    ok, reason = gl.available()
    if not ok:
        print(f"OpenGL reference unavailable: {reason}")
        return 0
    print(f"OpenGL: {gl.info.get('GL_RENDERER')}, {gl.info.get('GL_VERSION')}")

    paths = [Path(p) for p in args.scenes] or sorted((ROOT / "scenes").glob("*.yaml"))
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="compare_gl-"))
    out.mkdir(parents=True, exist_ok=True)

    header = (f"{'scene':<20} {'size':>11} {'PSNR dB':>8} {'max':>4} "
              f"{'>' + str(args.tolerance) + '/255':>9} {'bar':>5} {'GL ms':>8}  notes")
    print(header)
    print("-" * len(header))
    failed = False
    for path in paths:
        name = path.stem
        try:
            scene = renderer.load_scene(path)
        except ScanlineError as err:
            print(f"{name:<20} {err}")
            failed = True
            continue
        try:
            theirs = gl.render(scene, repeats=args.repeats)
        except NotImplementedError as err:  # what the GL reference does not draw
            print(f"{name:<20} skipped: {err}")
            continue
        ours = renderer.render(scene)
        d = images.compare(ours, theirs, tolerance=args.tolerance)
        edge = images.compare(ours, theirs, tolerance=EDGE_TOLERANCE,
                              max_fraction=MAX_EDGE_FRACTION)
        passes = d.psnr >= MIN_PSNR and edge.agree
        psnr = "inf" if math.isinf(d.psnr) else f"{d.psnr:.2f}"
        size = f"{scene.image.width}x{scene.image.height}"
        if scene.render.samples > 1:
            size += f"x{scene.render.samples}"
        print(f"{name:<20} {size:>11} {psnr:>8} {d.max_abs:>4} {100 * d.fraction:>8.3f}% "
              f"{'ok' if passes else 'FAIL':>5} {1000 * gl.last_seconds:>8.1f}  "
              f"{', '.join(notes(scene))}")
        picture = np.concatenate(
            [ours, theirs, images.diff_image(ours, theirs, tolerance=args.tolerance)], axis=1)
        images.write_image(picture, out / f"{name}.png")
    print(f"\nimages (ours | OpenGL | difference): {out}")
    gl.close()
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
