"""Golden-image tests: each example scene against its checked-in PNG.

Compared through renderer.images.compare, the same code as ``scanline diff``; the limits
and the command that regenerates the goldens are in tests/golden_scenes.py.
"""
import pytest

from renderer import images

from golden_scenes import GOLDEN, HARD_LIMIT, MAX_FRACTION, TOLERANCE, render_scene, scene_paths


@pytest.mark.parametrize("path", scene_paths(), ids=lambda p: p.stem)
def test_scene_matches_golden(path, tmp_path):
    golden = GOLDEN / f"{path.stem}.png"
    assert golden.exists(), f"no golden for {path.name}: run python tests/golden_scenes.py {path.stem}"
    image = render_scene(path)
    expected = images.read_image(golden)
    result = images.compare(image, expected, tolerance=TOLERANCE, max_fraction=MAX_FRACTION)
    if not (result.agree and result.max_abs <= HARD_LIMIT):
        images.write_image(image, tmp_path / f"{path.stem}.png")
        images.write_image(images.diff_image(image, expected, TOLERANCE),
                           tmp_path / f"{path.stem}-diff.png")
    assert result.agree, "\n".join(images.format_diff(result) + [f"images in {tmp_path}"])
    assert result.max_abs <= HARD_LIMIT, "\n".join(images.format_diff(result))


def test_every_scene_has_a_golden_and_no_golden_is_orphaned():
    scenes = {p.stem for p in scene_paths()}
    goldens = {p.stem for p in GOLDEN.glob("*.png")}
    assert scenes == goldens
