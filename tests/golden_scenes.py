"""The golden images: every example scene, rendered, against its checked-in PNG.

Regenerate them (after a change that is meant to change images, and after looking at
the new ones) with:

    python tests/golden_scenes.py            # every scene in scenes/
    python tests/golden_scenes.py heavy      # only scenes/heavy.yaml

The comparison is renderer.images.compare, the code behind ``scanline diff``, with the
limits below: images may differ by one 8-bit level (libm's pow and the like may round
differently on another CPU) in at most 0.1 % of pixels, and by nothing more anywhere.
"""
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "scenes"
GOLDEN = Path(__file__).resolve().parent / "golden"

TOLERANCE = 1          # largest per-channel difference, in 8-bit levels
MAX_FRACTION = 0.001   # fraction of pixels allowed to differ by up to TOLERANCE
HARD_LIMIT = 1         # no pixel may differ by more than this, whatever the fraction


def scene_paths():
    return sorted(SCENES.glob("*.yaml"))


def render_scene(path):
    """The scene's image: frame 0 of an animated one."""
    import renderer
    from renderer import animation

    return renderer.render(animation.scene_at(renderer.load_scene(path), 0))


def main(names):
    from renderer import images

    GOLDEN.mkdir(exist_ok=True)
    paths = [SCENES / f"{n}.yaml" for n in names] if names else scene_paths()
    for path in paths:
        out = GOLDEN / f"{path.stem}.png"
        images.write_image(render_scene(path), out)
        print(f"wrote {out.relative_to(ROOT)}")


if __name__ == "__main__":
    main(sys.argv[1:])
