"""The example-scene gallery (scenes/README.md, scenes/gallery/) covers every scene.

A scene added without a thumbnail and a row, or a golden re-rendered at another size
without new thumbnails, fails here; ``python scenes/gallery/make_gallery.py`` fixes both.
"""
import pathlib
import re

import pytest
from PIL import Image

ROOT = pathlib.Path(__file__).resolve().parent.parent
SCENES = ROOT / "scenes"
GALLERY = SCENES / "gallery"
GOLDEN = ROOT / "tests" / "golden"
README = SCENES / "README.md"
FIX = "run: python scenes/gallery/make_gallery.py"

NAMES = sorted(path.stem for path in SCENES.glob("*.yaml"))


def _rows():
    """The table rows of scenes/README.md that show thumbnails."""
    return [line for line in README.read_text(encoding="utf-8").splitlines()
            if line.startswith("|") and "gallery/" in line]


def test_there_are_scenes():
    assert NAMES, "no scenes/*.yaml found"


def test_gallery_page_exists():
    assert README.is_file(), f"scenes/README.md is missing; {FIX}"


@pytest.mark.parametrize("name", NAMES)
def test_scene_has_thumbnail(name):
    thumb = GALLERY / f"{name}.png"
    assert thumb.is_file(), f"scenes/gallery/{name}.png is missing; {FIX}"
    with Image.open(thumb) as image:
        assert 200 <= image.width <= 320, f"{name}.png is {image.width} px wide, not ~240"


@pytest.mark.parametrize("name", NAMES)
def test_scene_has_a_cell_in_the_gallery(name):
    cells = [c for row in _rows() for c in row.strip("|").split(" | ")]
    mine = [c for c in cells if f"gallery/{name}.png" in c]
    assert len(mine) == 1, f"scenes/README.md shows {name} {len(mine)} times; {FIX}"
    assert f"{name}.yaml" in mine[0], f"the cell of {name} does not name {name}.yaml"
    caption = re.sub(r"<[^>]*>|\[`[^`]*`\]\([^)]*\)|`[^`]*\.yaml`", "", mine[0]).strip()
    assert caption, f"the cell of {name} has no line on what it shows"


def test_gallery_is_three_columns():
    rows = _rows()
    assert rows, f"scenes/README.md has no thumbnail table; {FIX}"
    for row in rows:
        # Cells hold no '|' of their own: 3 columns are 4 bars.
        assert row.count("|") == 4, f"not a 3-column row: {row[:80]}"


def test_no_thumbnail_without_a_scene():
    stray = sorted(p.stem for p in GALLERY.glob("*.png") if p.stem not in NAMES)
    assert not stray, f"thumbnails of no scene: {stray}; {FIX}"


@pytest.mark.parametrize("name", NAMES)
def test_thumbnail_keeps_the_golden_aspect(name):
    golden = GOLDEN / f"{name}.png"
    thumb = GALLERY / f"{name}.png"
    if not golden.is_file():
        pytest.fail(f"tests/golden/{name}.png is missing (python tests/golden_scenes.py {name})")
    if not thumb.is_file():
        pytest.fail(f"scenes/gallery/{name}.png is missing; {FIX}")
    with Image.open(golden) as g, Image.open(thumb) as t:
        # The thumbnail's height is rounded to a whole pixel: within half a pixel of
        # the golden's aspect at the thumbnail's width.
        expected = t.width * g.height / g.width
        assert abs(t.height - expected) <= 0.5 + 1e-9, (
            f"{name}: thumbnail {t.size} does not keep the golden's aspect {g.size}; {FIX}")
