"""renderer/diagnostics/accuracy/ and ``scanline accuracy``: error against run time."""
import json
import math

import numpy as np
import pytest
from PIL import Image

from renderer.diagnostics import accuracy as acc
from renderer import images
from renderer.pipeline import render
from renderer.scene import scene_from_dict

from conftest import SCENES, invoke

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
    return acc.measure("tiny", lambda o: scene_from_dict(TINY, base_dir=SCENES, overrides=o),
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
    assert notes == {"precision": "not a knob: float64 arithmetic, float32 samples (scanline stability compares float64 samples)"}
    # The reference settings themselves (2 samples) match it exactly.
    assert next(r for r in tiny_rows if r.setting == "2").rmse == 0
    lines = acc.format_table(tiny_rows)
    assert lines[0].split()[:3] == ["scene", "knob", "setting"]
    assert len(lines) == 2 + len(tiny_rows)
    assert len(acc.format_budgets(tiny_rows)) == 1 + len(acc.BUDGETS)


def test_a_configuration_is_rendered_and_timed_once(tiny_rows):
    # The scene's own settings (1 sample, trilinear, perspective-correct, phong) appear
    # under every knob: one configuration, one image, one time.
    own = {("samples", "1"), ("filter", "trilinear"), ("perspective_correct", "true"),
           ("shading", "phong")}
    same = [r for r in tiny_rows if (r.knob, r.setting) in own]
    assert len(same) == 4
    assert len({r.time_ms for r in same}) == 1 and len({r.rmse for r in same}) == 1
    assert len({r.time_ms for r in tiny_rows if r.measured}) > 4


def test_filter_override_reaches_every_textured_material():
    scene = scene_from_dict(TINY, base_dir=_scenes(), overrides=acc._texture_override(
        scene_from_dict(TINY, base_dir=_scenes()), "nearest"))
    assert scene.objects[1].material.texture.filter == "nearest"
    knobs, notes = acc.knobs(quad_scene())
    assert [k for k, _ in knobs] == ["samples", "perspective_correct"]
    assert {k for k, _ in notes} == {"filter", "shading", "precision"}


def _scenes():
    return SCENES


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
        pixels = np.asarray(img)
    # One panel per scene, 400 rows each, and each panel draws every knob's line in its
    # colour and the Pareto front in amber (accuracy.plot's legend), on white.
    knobs = {r.knob for r in tiny_rows if r.measured}
    assert knobs
    for panel in (pixels[:400], pixels[400:]):
        colours = {tuple(c) for c in np.unique(panel.reshape(-1, 3), axis=0)}
        for knob in knobs:
            assert tuple(acc.KNOB_COLOURS[knob]) in colours, knob
        assert (255, 200, 60) in colours                      # the Pareto front
        assert (panel == 255).all(axis=2).mean() > 0.5        # mostly background


def test_command_writes_table_csv_json_plot(tmp_path):
    scene = tmp_path / "quad.yaml"
    scene.write_text(
        "image: {width: 32, height: 24, background: [1, 1, 1]}\n"
        "camera: {projection: orthographic, eye: [0, 0, 5], target: [0, 0, 0], height: 3}\n"
        "objects:\n"
        "  - primitive: {type: plane, size: 1.5}\n"
        "    material: {shading: unlit, diffuse: [0, 0, 1]}\n"
        "    transform: {rotate: [90, 0, 30]}\n")
    res = invoke("accuracy", scene, "--frames", "1", "--reference-samples", "2",
                 "--csv", tmp_path / "a.csv", "--json", tmp_path / "a.json",
                 "--plot", tmp_path / "a.png")
    assert res.exit_code == 0, res.output
    assert "best setting per time budget" in res.output
    assert "analytic: plane coverage" in (tmp_path / "a.csv").read_text()
    data = json.loads((tmp_path / "a.json").read_text())
    assert data["rows"][0]["knob"] == "reference"
    assert (tmp_path / "a.png").stat().st_size > 0
    bad = invoke("accuracy", tmp_path / "missing.yaml")
    assert bad.exit_code == 2 and "error:" in bad.output


# ------------------------------------------------------------------ the textured plane


def textured_scene(overrides=(), texture="textures/checker_npot.png", wrap="repeat",
                   scale=(2.0, 2.0), filter="nearest", width=64, height=48, base_dir=None):
    """One unlit plane with an image texture, tilted away from a perspective camera,
    wholly inside the image (its edges cross pixels)."""
    data = {
        "image": {"width": width, "height": height, "background": [0.2, 0.3, 0.5]},
        "camera": {"eye": [0, 1.2, 3], "target": [0, 0, -1], "fov": 55},
        "objects": [{"primitive": {"type": "plane", "size": 3},
                     "material": {"shading": "unlit", "diffuse": [1, 0.9, 0.8],
                                  "texture": {"image": texture, "filter": filter,
                                              "wrap": wrap, "scale": list(scale)}},
                     "transform": {"rotate": [0, 25, 0], "translate": [0, 0, -1.5]}}],
    }
    return scene_from_dict(data, base_dir=base_dir or _scenes(), overrides=list(overrides))


def test_constant_texture_is_the_flat_plane_coverage():
    # A 1 x 1 texture is one colour everywhere: the ideal image is the untextured plane's
    # exact coverage with that colour (two independent computations of the coverage).
    textured = textured_scene(texture="textures/1x1.png", scale=(3.7, -1.3), wrap="mirror")
    exact, label = acc.analytic_reference(textured)
    assert label == acc.TEXTURED_LABEL
    texel = np.asarray(Image.open(_scenes() / "textures/1x1.png").convert("RGB"),
                       dtype=np.float32)[0, 0] / np.float32(255)
    colour = [float(c) for c in np.float64(texel) * [1, 0.9, 0.8]]
    flat = textured_scene(["objects[0].material.texture=null",
                           f"objects[0].material.diffuse={json.dumps(colour)}"])
    coverage, flat_label = acc.analytic_reference(flat)
    assert flat_label == "analytic: plane coverage"
    assert np.abs(exact - coverage).max() < 1e-9
    cov = acc.integrate_textured_plane(textured)["coverage"]
    assert ((cov > 0) & (cov < 1)).sum() > 50          # the edges cross pixels


def test_fronto_parallel_texels_on_pixel_edges_are_exact(tmp_path):
    # 6 x 6 texels, 4 x 4 pixels each, the plane's edges on pixel edges: every pixel is
    # one texel (or background), and the renderer's nearest filter agrees to the level.
    rng = np.random.default_rng(7)
    texels = rng.integers(0, 256, (6, 6, 3), dtype=np.uint8)
    Image.fromarray(texels, "RGB").save(tmp_path / "t.png")
    data = {
        "image": {"width": 32, "height": 32, "background": [0, 0.5, 1]},
        "camera": {"projection": "orthographic", "eye": [0, 0, 5], "target": [0, 0, 0],
                   "height": 2.0},
        "objects": [{"primitive": {"type": "plane", "size": 1.5},
                     "material": {"shading": "unlit", "diffuse": [1, 1, 1],
                                  "texture": {"image": "t.png", "filter": "nearest"}},
                     "transform": {"rotate": [90, 0, 0]}}],
    }
    scene = scene_from_dict(data, base_dir=tmp_path)
    exact = acc.textured_plane_image(scene)
    expected = np.tile(np.array([0, 0.5, 1.0]), (32, 32, 1))
    # The file's first row is the top one, and the plane's v runs up the screen.
    expected[4:28, 4:28] = np.repeat(np.repeat(texels / 255.0, 4, axis=0), 4, axis=1)
    assert np.abs(exact - expected).max() < 1e-6       # texels are float32 values / 255
    assert np.array_equal(acc.reference_pixels(exact), images.to_uint8(expected))
    assert np.array_equal(render(scene), images.to_uint8(expected))
    # Texels of a quarter the size (scale 2, repeat): still whole pixels, two per texel.
    scene = scene_from_dict(data, base_dir=tmp_path, overrides=[
        'objects[0].material.texture={"image": "t.png", "filter": "nearest", "scale": [2, 2]}'])
    half = np.repeat(np.repeat(np.tile(texels / 255.0, (2, 2, 1)), 2, axis=0), 2, axis=1)
    assert np.abs(acc.textured_plane_image(scene)[4:28, 4:28] - half).max() < 1e-6


@pytest.mark.parametrize("wrap, scale", [("repeat", (2.0, 2.0)), ("mirror", (2.3, -1.7)),
                                         ("clamp", (1.6, 1.3))])
def test_texel_cells_tile_each_pixel(wrap, scale):
    # The pieces of a pixel in the texel cells add up to its coverage, and the coverage
    # to the plane's area on screen (the plane is wholly inside the image).
    scene = textured_scene(texture="textures/grid_uv.png", wrap=wrap, scale=scale)
    out = acc.integrate_textured_plane(scene)
    assert np.abs(out["cells"] - out["coverage"]).max() < 1e-9
    outline = acc._textured_plane(scene)["outline"]
    assert out["coverage"].sum() == pytest.approx(acc.polygon_area(outline), rel=1e-12)
    assert out["pieces"] > 64 * 48                     # many pixels cut by texel edges


def test_textured_integral_against_point_sampling_converges():
    # Brute force: n x n points per pixel, each the texel under it. Its error against the
    # exact integral falls as n doubles, and so does the difference of n and 2n points.
    scene = textured_scene(texture="textures/checker.png", scale=(3, 3))
    exact = acc.textured_plane_image(scene)
    sampled = {n: acc.textured_plane_sampled(scene, n) for n in (4, 8, 16, 32)}
    err = {n: np.sqrt(np.mean((img - exact) ** 2)) for n, img in sampled.items()}
    step = {n: np.sqrt(np.mean((sampled[2 * n] - sampled[n]) ** 2)) for n in (4, 8, 16)}
    assert err[32] < err[16] < err[8] < err[4]
    assert step[16] < step[8] < step[4]
    assert err[32] < 0.25 * err[8] and err[32] * 255 < 0.25    # well under a level
    assert np.abs(sampled[32] - exact).max() < 0.02


def test_renderer_converges_to_the_textured_plane():
    exact = acc.reference_pixels(acc.textured_plane_image(textured_scene()))
    # Nearest reads the ideal's own signal: supersampling converges to it.
    near = [acc.errors(exact, render(textured_scene([f"render.samples={s}"])))[0]
            for s in (1, 2, 4, 8)]
    assert near[0] > near[1] > near[2] > near[3] and near[3] < 0.2 * near[0]
    # Trilinear blurs the magnified texel edges (bilinear at level 0), so it converges
    # to a little above zero, but it falls with the samples too.
    tri = [acc.errors(exact, render(textured_scene([f"render.samples={s}"],
                                                   filter="trilinear")))[0]
           for s in (1, 2, 4, 8)]
    assert tri[0] > tri[1] > tri[2] > tri[3]


def test_measure_uses_the_textured_plane_reference():
    rows = acc.measure("plane", lambda o: textured_scene(o, width=48, height=32), frames=1,
                       reference_samples=2)
    assert rows[0].knob == "reference" and rows[0].reference == acc.TEXTURED_LABEL
    assert {r.setting for r in rows if r.knob == "filter"} == set(acc.FILTERS)
    assert all(r.reference == acc.TEXTURED_LABEL for r in rows)
    assert all(r.rmse > 0 for r in rows if r.measured)


def test_textured_plane_only_where_it_applies():
    assert acc.textured_plane_image(textured_scene()) is not None
    lit = textured_scene(["lights=[{type: directional, direction: [0, -1, 0]}]",
                          "objects[0].material.shading=phong"])
    assert acc.textured_plane_image(lit) is None
    procedural = textured_scene(["objects[0].material.texture={procedural: checker}"])
    assert acc.textured_plane_image(procedural) is None
    behind = textured_scene(["camera.eye=[0, 0.5, -1.5]", "camera.target=[0, 0, -5]"])
    assert acc.textured_plane_image(behind) is None    # crosses the near plane
    assert acc.textured_plane_image(scene_from_dict(TINY, base_dir=_scenes())) is None
    # Too much work for the exact integral: None, and the supersampled reference stands.
    assert acc.textured_plane_image(textured_scene(), max_pieces=10) is None
    # Back-facing and culled: the background alone.
    below = textured_scene(["objects[0].transform.rotate=[180, 25, 0]"])
    assert np.allclose(acc.textured_plane_image(below), [0.2, 0.3, 0.5])
