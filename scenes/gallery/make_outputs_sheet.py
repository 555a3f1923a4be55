"""The README's picture of the outputs beyond colour: scenes/outputs.yaml rendered with
every output, shown side by side (renderer/sheets.py), written to
scenes/gallery/outputs/outputs.png. Rerun it after the scene or the outputs change:

    python scenes/gallery/make_outputs_sheet.py

Half size (240 x 160 a view), 3 x 3 samples, so the colour and alpha are smooth at the
edges while depth, normals and ids are not blended there.
"""
import pathlib
import sys

import renderer
from renderer import images, sheets

GALLERY = pathlib.Path(__file__).resolve().parent
SCENE = GALLERY.parent / "outputs.yaml"
OUT = GALLERY / "outputs" / "outputs.png"
NAMES = ("color", "depth", "normal", "object_id", "alpha")


def main():
    scene = renderer.load_scene(SCENE, ["image.width=240", "image.height=160",
                                        "render.samples=3"])
    found = renderer.render(scene, outputs=NAMES)
    OUT.parent.mkdir(exist_ok=True)
    images.write_image(sheets.sheet(found, NAMES), OUT)
    print(f"wrote {OUT.relative_to(GALLERY.parent.parent)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
