"""Thumbnails of the example scenes and the gallery page that shows them.

For every ``scenes/NAME.yaml`` this reads the golden render ``tests/golden/NAME.png``
(the test suite keeps it up to date with the renderer), scales it to ``WIDTH`` pixels
wide with Lanczos resampling, keeping its aspect ratio, writes it to
``scenes/gallery/NAME.png`` and writes ``scenes/README.md``: a table of ``COLUMNS``
columns, each cell the thumbnail, the scene's file name and one line on what it shows.

Rerun it after the goldens change or a scene is added (``tests/test_gallery.py`` fails
until then):

    python scenes/gallery/make_gallery.py

A scene missing from ``CAPTIONS`` gets the first sentence of its file's opening
comment; give it a caption here instead. Needs Pillow only (no rendering).
"""
from __future__ import annotations

import pathlib
import re
import sys

from PIL import Image

GALLERY = pathlib.Path(__file__).resolve().parent
SCENES = GALLERY.parent
ROOT = SCENES.parent
GOLDEN = ROOT / "tests" / "golden"
README = SCENES / "README.md"

#: Thumbnail width in pixels; the height keeps the golden's aspect ratio.
WIDTH = 240
#: Thumbnails per table row.
COLUMNS = 3

#: One line per scene on what it shows.
CAPTIONS = {
    "accuracy_textured_plane": "an unlit checkerboard to the horizon, measured against "
                               "its exact image by `scanline accuracy`",
    "heavy": "the benchmark: 1920x1080, a 104,000-triangle torus knot, Phong, two lights",
    "shadows": "shadow maps: a sun (one orthographic map) and a point light (a cube of "
               "six), shadowing flat faces, gouraud vertices and phong pixels",
    "shadows_point": "a lamp's cube of six shadow maps, hard-edged, shadows cast every way",
    "color_srgb": "sRGB output and sRGB colour textures, a bright sun tone mapped (Reinhard)",
    "mixed_lights": "ambient, directional and two coloured point lights, one attenuated; "
                    "Reinhard's tone map keeps the brightest light from clipping",
    "near_clip": "the camera inside an inside-out torus, a cube crossing the near plane",
    "opencv_camera": "a calibrated OpenCV camera (K, R, t), its principal point off centre",
    "obj_mesh": "an OBJ file written by the project: polygons, negative indices, groups, "
                "flat shading",
    "orthographic": "the orthographic projection, lit by the default headlight",
    "outputs": "a scene for the outputs beyond colour: depth, normals, object ids, alpha "
               "(`--aov`)",
    "painter": "the painter's algorithm and its classic error on crossing boards",
    "procedural_bump": "a sphere bumped by procedural noise beside a smooth one",
    "procedural_marble": "the `marble` pattern on a torus knot",
    "procedural_noise": "Perlin noise at scales 1, 4 and 16",
    "procedural_octaves": "fractal noise with 1, 2, 4 and 6 octaves",
    "procedural_stripes": "`stripes` of three widths and `smooth_stripes`",
    "procedural_terrain": "a terrain mesh from Perlin heights (`meshes/make_terrain.py`)",
    "procedural_turbulence": "turbulence beside plain noise",
    "procedural_wood": "the `wood` pattern's rings on a cylinder and a box",
    "shading_modes": "unlit, flat, gouraud and phong side by side",
    "supersampling": "4x4 supersampling of thin spokes and near-horizontal edges",
    "textures_affine": "affine (screen-linear) texture interpolation: the checker warps",
    "textures_filters": "nearest, bilinear and trilinear on a grazing checker",
    "textures_maps": "bricks plain, with a tangent-space normal map, with a bump map",
    "textures_mesh": "textured meshes (phong and gouraud) on a grazing ground",
    "textures_npot": "a non-power-of-two texture with trilinear mipmaps",
    "turntable": "an animation: the eye orbits the knot over 48 frames (frame 0 shown)",
    "textures_perspective": "perspective-correct texture interpolation",
    "textures_phong_map": "phong, phong_map and matcap side by side",
    "textures_specular": "a specular map on a wall and a sphere",
    "textures_wrap": "repeat, clamp and mirror with a UV grid tiled 3x3",
    "transparency_glass": "coloured glass panes (opacity 0.45) blended over a brick wall "
                          "and a ball, a tilted pane in front",
    "transparency_leaves": "leaves cut out by texture alpha (alpha_cutoff 0.5), crossing "
                           "leaves and a magnified one",
    "zbuffer": "the painter's scene with a z-buffer: the boards intersect cleanly",
}


def scene_names():
    """The stems of ``scenes/*.yaml``, sorted."""
    return sorted(path.stem for path in SCENES.glob("*.yaml"))


def thumbnail_size(size):
    """(width, height) of the thumbnail of an image of ``size``: WIDTH wide, aspect kept."""
    width, height = size
    return WIDTH, max(1, round(height * WIDTH / width))


def caption(name):
    """The scene's line in the gallery: CAPTIONS, else its opening comment's first sentence."""
    if name in CAPTIONS:
        return CAPTIONS[name]
    lines = []
    for line in (SCENES / f"{name}.yaml").read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        lines.append(line.lstrip("#").strip())
    text = " ".join(lines)
    first = re.split(r"(?<=[.:])\s", text, maxsplit=1)[0].rstrip(".:")
    return first or "(no caption yet: add one to scenes/gallery/make_gallery.py)"


def make_thumbnail(name):
    """Write ``scenes/gallery/NAME.png`` from the golden; return its (width, height)."""
    golden = GOLDEN / f"{name}.png"
    with Image.open(golden) as image:
        small = image.convert("RGB").resize(thumbnail_size(image.size), Image.LANCZOS)
    small.save(GALLERY / f"{name}.png", optimize=True)
    return small.size


def cell(name, size):
    width, height = size
    return (f'<img src="gallery/{name}.png" width="{width}" height="{height}" '
            f'alt="{name}"><br>[`{name}.yaml`]({name}.yaml)<br>{caption(name)}')


def readme(cells):
    """The text of scenes/README.md for the table cells, in order."""
    rows = ["| " + " | ".join([" "] * COLUMNS) + " |",
            "|" + "---|" * COLUMNS]
    for start in range(0, len(cells), COLUMNS):
        row = cells[start:start + COLUMNS]
        row += [" "] * (COLUMNS - len(row))
        rows.append("| " + " | ".join(row) + " |")
    return "\n".join([
        "# Example scenes",
        "",
        "Every scene file in this folder, rendered: each thumbnail is the scene's golden",
        "image (`tests/golden/NAME.png`, what the golden-image tests compare renders with)",
        f"scaled to {WIDTH} pixels wide. Render one at full size with",
        "`scanline render scenes/NAME.yaml -o NAME.png`; the scene format is described in",
        "[`docs/scene-format.md`](../docs/scene-format.md).",
        "",
        "This page and the thumbnails in `gallery/` are written by",
        "`python scenes/gallery/make_gallery.py`; rerun it after the goldens change or a",
        "scene is added (`tests/test_gallery.py` checks that every scene is here).",
        "",
        *rows,
        "",
    ])


def main(argv=None):
    names = scene_names()
    missing = [name for name in names if not (GOLDEN / f"{name}.png").is_file()]
    if missing:
        print("no golden image for: " + ", ".join(missing)
              + " (render them with: python tests/golden_scenes.py NAME)", file=sys.stderr)
        return 1
    cells = [cell(name, make_thumbnail(name)) for name in names]
    stale = sorted(p.stem for p in GALLERY.glob("*.png") if p.stem not in names)
    for stem in stale:
        (GALLERY / f"{stem}.png").unlink()
    README.write_text(readme(cells), encoding="utf-8")
    print(f"{len(names)} thumbnails in {GALLERY.relative_to(ROOT)}, "
          f"table in {README.relative_to(ROOT)}"
          + (f"; removed {', '.join(stale)}" if stale else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
