"""renderer/accuracy.py and ``scanline accuracy``: error against run time."""
import json
import math

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from renderer import accuracy as acc
from renderer import images
from renderer.pipeline import render
from renderer.scene import scene_from_dict

TINY = {
    "image": {"width": 64, "height": 48, "background": [0.1, 0.1, 0.15]},
    "camera": {"eye": [0, 0.5, 4], "target": [0, 0, 0], "fov": 50},
    "lights": [{"type": "ambient", "color": [0.15, 0.15, 0.15]},
               {"type": "directional", "direction": [-1, -1, -1], "color": [0.9, 0.9, 0.9]}],
    "objects": [
        {"primitive": {"type": "sphere", "radius": 0.8, "segments": 16, "rings": 8},
         "material": {"shading": "phong", "diffuse": [0.8, 0.4, 0.2], "specular": 0.5},
         "transform": {"translate": [-0.9, 0, 0]}},
        {"primitive": {"type": "plane", "size": 1.5},
         "material": {"shading": "unlit", "diffuse": [1, 1, 1],
                      "texture": {"image": "textures/checker.png", "scale": [4, 4]}},
         "transform": {"translate": [0.9, 0, 0], "rotate": [60, 0, 0]}},
    ],
}


def quad_scene(overrides=(), rotate=20.0):
    """One unlit quad, rotated in the image plane, under an orthographic camera."""
    data = {
        "image": {"width": 64, "height": 48, "background": [1, 1, 1]},
        "camera": {"projection": "orthographic", "eye": [0, 0, 5], "target": [0, 0, 0],
                   "height": 3.0},
        "objects": [{"primitive": {"type": "plane", "size": 1.7},
                     "material": {"shading": "unlit", "diffuse": [0.8, 0.1, 0.1]},
                     "transform": {"rotate": [90, 0, rotate], "translate": [0.13, 0.07, 0]}}],
    }
    return scene_from_dict(data, overrides=overrides)


def sphere_scene(overrides=()):
    data = {
        "image": {"width": 64, "height": 48, "background": [0.05, 0.05, 0.05]},
        "camera": {"projection": "orthographic", "eye": [0, 0, 5], "target": [0, 0, 0],
                   "height": 3.0},
        "lights": [{"type": "ambient", "color": [0.2, 0.2, 0.2]},
                   {"type": "directional", "direction": [-1, -0.5, -1], "color": [0.9, 0.9, 0.8]}],
        "objects": [{"primitive": {"type": "sphere", "radius": 1.2, "segments": 96, "rings": 48},
                     "material": {"shading": "phong", "diffuse": [0.7, 0.5, 0.3]},
                     "transform": {"translate": [0.1, -0.05, 0]}}],
    }
    return scene_from_dict(data, overrides=overrides)


@pytest.fixture(scope="module")
def tiny_rows(tmp_path_factory):
    import renderer.scene as scene_module
    from pathlib import Path

    base = Path(scene_module.__file__).resolve().parents[1] / "scenes"
    return acc.measure("tiny", lambda o: scene_from_dict(TINY, base_dir=base, overrides=o),
                       frames=1, reference_samples=2)


def test_table_has_a_row_per_setting(tiny_rows):
    measured = [(r.knob, r.setting) for r in tiny_rows if r.measured]
    expected = ([("samples", str(s)) for s in acc.SAMPLES]
                + [("filter", f) for f in acc.FILTERS]
                + [("perspective_correct", v) for v in ("true", "false")]
                + [("shading", s) for s in acc.SHADINGS])
    assert measured == expected
    for r in tiny_rows:
        if r.measured:
            assert r.time_ms > 0
            assert math.isfinite(r.rmse) and r.max_error >= 0 and 0 <= r.over <= 1
            assert math.isfinite(r.psnr) or r.rmse == 0
    notes = {r.knob: r.note for r in tiny_rows if not r.measured}
    assert notes == {"precision": "not offered (kernels are float64)"}
    # The reference settings themselves (2 samples) match it exactly.
    assert next(r for r in tiny_rows if r.setting == "2").rmse == 0
    lines = acc.format_table(tiny_rows)
    assert lines[0].split()[:3] == ["scene", "knob", "setting"]
    assert len(lines) == 2 + len(tiny_rows)
    assert len(acc.format_budgets(tiny_rows)) == 1 + len(acc.BUDGETS)


def test_filter_override_reaches_every_textured_material():
    scene = scene_from_dict(TINY, base_dir=_scenes(), overrides=acc._texture_override(
        scene_from_dict(TINY, base_dir=_scenes()), "nearest"))
    assert scene.objects[1].material.texture.filter == "nearest"
    knobs, notes = acc.knobs(quad_scene())
    assert [k for k, _ in knobs] == ["samples", "perspective_correct"]
    assert {k for k, _ in notes} == {"filter", "shading", "precision"}


def _scenes():
    from pathlib import Path
    import renderer.scene as scene_module
    return Path(scene_module.__file__).resolve().parents[1] / "scenes"


def test_polygon_coverage_is_exact():
    # A unit square offset by a quarter pixel covers 4 pixels by 9/16, 3/16, 3/16, 1/16.
    square = np.array([[1.25, 1.25], [3.25, 1.25], [3.25, 3.25], [1.25, 3.25]])
    cov = acc.pixel_coverage(square, 5, 5)
    assert cov.sum() == pytest.approx(4.0)
    assert cov[1, 1] == pytest.approx(9 / 16) and cov[2, 2] == 1.0 and cov[3, 3] == pytest.approx(1 / 16)
    tri = np.array([[0.3, 0.2], [7.9, 1.1], [2.2, 6.7]])
    assert acc.pixel_coverage(tri, 8, 8).sum() == pytest.approx(abs(acc.polygon_area(tri)))
    assert acc.pixel_coverage(tri[::-1], 8, 8).sum() == pytest.approx(abs(acc.polygon_area(tri)))


def test_quad_error_falls_with_samples():
    scene = quad_scene()
    exact, label = acc.analytic_reference(scene)
    assert label.startswith("analytic: plane")
    ref = images.to_uint8(exact)
    rmse = {s: acc.errors(ref, render(quad_scene([f"render.samples={s}"])))[0]
            for s in (1, 2, 4, 8)}
    assert rmse[4] < rmse[1]
    assert rmse[8] < rmse[2] < rmse[1]
    # The covered area matches the quad's projected area (1.7^2 world units).
    cov = (exact[..., 1] - 1.0) / (0.1 - 1.0)
    assert cov.sum() == pytest.approx(1.7 ** 2 * (48 / 3.0) ** 2, rel=1e-9)


def test_sphere_closed_form_inside_the_silhouette():
    scene = sphere_scene()
    exact = acc.sphere_image(scene, subsamples=1)
    image = render(scene).astype(int)
    ref = images.to_uint8(exact).astype(int)
    # Pixel centres well inside the silhouette (radius 1.2 world = 19.2 px).
    px = 48 / 3.0
    j, i = np.mgrid[0:48, 0:64]
    cx, cy = 32 + 0.1 * px, 24 + 0.05 * px
    inside = np.hypot(i + 0.5 - cx, j + 0.5 - cy) < 0.8 * 1.2 * px
    assert inside.sum() > 500
    assert np.abs(image - ref)[inside].max() <= 1
    # And as an accuracy reference it is found and is a (box-filtered) image.
    found = acc.analytic_reference(scene)
    assert found is not None and found[1].startswith("analytic: Lambertian sphere")
    assert acc.sphere_image(sphere_scene(["objects[0].material.specular=0.5"])) is None


def test_analytic_reference_row():
    rows = acc.measure("quad", quad_scene, frames=1, reference_samples=4)
    ref = rows[0]
    assert ref.knob == "reference" and ref.reference.startswith("analytic")
    assert 0 < ref.rmse < next(r for r in rows if r.setting == "1").rmse


def test_pareto_front_on_hand_made_points():
    points = [(1, 10), (2, 5), (2, 7), (3, 5), (4, 1), (5, 2), (0.5, 20), (4, 1)]
    # (2, 7) is beaten by (2, 5); (3, 5) by (2, 5); (5, 2) by (4, 1); the two (4, 1) tie:
    # neither beats the other, both stay.
    assert acc.pareto_front(points) == [6, 0, 1, 4, 7]
    assert acc.pareto_front([]) == []
    assert acc.pareto_front([(1, 1)]) == [0]


def test_best_per_budget():
    rows = [acc.Row("s", "k", name, time_ms=t, rmse=e, psnr=1.0, max_error=1, over=0.0)
            for name, t, e in (("a", 1.0, 9.0), ("b", 1.9, 4.0), ("c", 3.5, 2.0),
                               ("d", 9.0, 0.5), ("e", 2.0, 8.0))]
    picks = acc.best_per_budget(rows)["s"]
    assert [(b, r.setting) for b, _, r in picks] == [(1, "a"), (2, "b"), (4, "c"), (8, "c")]


def test_plot_is_written_with_the_right_size(tmp_path, tiny_rows):
    out = tmp_path / "plot.png"
    two = tiny_rows + [acc.Row(**{**r.__dict__, "scene": "other"}) for r in tiny_rows]
    size = acc.plot(two, out, width=900, panel_height=400)
    assert size == (900, 800)
    with Image.open(out) as img:
        assert img.size == (900, 800) and img.mode == "RGB"
        assert len(np.unique(np.asarray(img).reshape(-1, 3), axis=0)) > 5   # something drawn


def test_command_writes_table_csv_json_plot(tmp_path):
    from cli.main import main

    scene = tmp_path / "quad.yaml"
    scene.write_text(
        "image: {width: 32, height: 24, background: [1, 1, 1]}\n"
        "camera: {projection: orthographic, eye: [0, 0, 5], target: [0, 0, 0], height: 3}\n"
        "objects:\n"
        "  - primitive: {type: plane, size: 1.5}\n"
        "    material: {shading: unlit, diffuse: [0, 0, 1]}\n"
        "    transform: {rotate: [90, 0, 30]}\n")
    res = CliRunner().invoke(main, [
        "accuracy", str(scene), "--frames", "1", "--reference-samples", "2",
        "--csv", str(tmp_path / "a.csv"), "--json", str(tmp_path / "a.json"),
        "--plot", str(tmp_path / "a.png")])
    assert res.exit_code == 0, res.output
    assert "best setting per time budget" in res.output
    assert "analytic: plane coverage" in (tmp_path / "a.csv").read_text()
    data = json.loads((tmp_path / "a.json").read_text())
    assert data["rows"][0]["knob"] == "reference"
    assert (tmp_path / "a.png").stat().st_size > 0
    bad = CliRunner().invoke(main, ["accuracy", str(tmp_path / "missing.yaml")])
    assert bad.exit_code == 2 and "error:" in bad.output
