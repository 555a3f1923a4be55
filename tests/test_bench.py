"""`scanline bench`: the JSON has every figure, the table prints (one tiny scene, no GL)."""
import json

import pytest

from renderer.cli.bench import load_suite

from conftest import invoke

TINY = """\
image: {width: 48, height: 32}
lights:
  - {type: ambient, color: [0.1, 0.1, 0.1]}
  - {type: directional, direction: [0, 0, -1], color: [0.9, 0.9, 0.9]}
objects:
  - primitive: {type: sphere, radius: 1, segments: 16, rings: 8}
    material: {shading: gouraud}
"""


@pytest.fixture
def tiny(tmp_path):
    path = tmp_path / "tiny.yaml"
    path.write_text(TINY)
    return path


def bench(*args):
    return invoke("bench", *args)


def test_json_has_the_figures(tiny):
    result = bench(tiny, "--frames", 2, "--no-gl", "--json")
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)          # progress goes to stderr, not here
    assert report["frames"] == 2 and report["threads"] >= 1
    assert report["gl"]["available"] is False
    [scene] = report["scenes"]
    assert scene["status"] == "ok", scene
    assert (scene["width"], scene["height"]) == (48, 32)
    assert len(scene["times_s"]) == 2
    for key in ("median_s", "first_render_s", "triangles", "triangles_per_s",
                "shaded_pixels_per_s", "peak_rss_mb", "tracemalloc_peak_mb"):
        assert scene[key] > 0, key
    assert scene["triangles"] == 2 * 16 * 7
    assert set(scene["stages_s"]) >= {"geometry", "setup", "raster and shade", "output"}
    assert all(seconds > 0 for seconds in scene["stages_s"].values())
    assert "gl" not in scene
    assert [t["key"] for t in report["targets"]]
    assert "[1/1] tiny" in result.stderr


def test_table_prints(tiny, tmp_path):
    broken = tmp_path / "broken.yaml"
    broken.write_text(TINY.replace("shading: gouraud", "shading: glossy"))
    result = bench(broken, tiny, "--frames", 2, "--no-gl")
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    head = next(line for line in lines if line.startswith("scene "))
    for column in ("size", "triangles", "ms", "ns/px", "Mtri/s", "Mpx/s", "RSS MB",
                   "heap MB", "raster", "GL ms", "GL ns/px", "ours/GL", "PSNR"):
        assert column in head
    row = next(line for line in lines if line.startswith("tiny "))
    cells = row.split()
    assert cells[1] == "48x32" and cells[2] == "224"
    assert cells[-4:] == ["-", "-", "-", "-"]     # no GL: its columns show "-"
    median_ms = float(cells[3])     # printed to 0.1 ms: ns/px agrees within that rounding
    assert abs(float(cells[4]) - 1e6 * median_ms / (48 * 32)) <= 1e6 * 0.05 / (48 * 32) + 0.1
    assert len(row) <= len(head)                  # aligned under the header
    assert "threads" in lines[0]
    skipped = next(line for line in lines if line.startswith("broken "))
    assert "skipped: " in skipped and "objects[0].material.shading" in skipped


def test_fitted_exponent():
    fit_exponent = load_suite().fit_exponent     # benchmarks/ as the command finds it

    assert fit_exponent([1e3, 1e4, 1e5], [0.002, 0.02, 0.2]) == pytest.approx(1.0)
    assert fit_exponent([1, 4, 16], [1.0, 2.0, 4.0]) == pytest.approx(0.5)
    assert fit_exponent([10], [1.0]) is None


def test_huge_memory_target_reads_the_8k_worker():
    targets = load_suite().targets
    by_key = lambda t: {x["key"]: x for x in t}["huge_memory"]

    assert by_key(targets([], None, {"status": "ok", "peak_rss_mb": 935.0}))["met"] is True
    assert by_key(targets([], None, {"status": "ok", "peak_rss_mb": 3100.0}))["met"] is False
    assert by_key(targets([], None, {"status": "failed", "reason": "x"}))["value"] is None
    assert by_key(targets([]))["value"] is None


def test_llvmpipe_is_timed_on_an_rgba8_framebuffer(gl, tiny, monkeypatch):
    """The timed frames draw into RGBA8 (what a GL user renders into; RGBA32F is slower
    and flattered us); the image compared is drawn into RGBA32F, rounded by our rule."""
    import renderer
    from renderer import images
    from renderer.benchmarks.opengl import GLRenderer

    calls = []
    real = GLRenderer.render

    def render(self, scene, repeats=1, dtype="f4"):
        image = real(self, scene, repeats=repeats, dtype=dtype)
        calls.append((dtype, repeats, self.last_seconds))
        return image

    monkeypatch.setattr(GLRenderer, "render", render)
    scene = renderer.load_scene(tiny)
    out = load_suite()._measure_gl(scene, renderer.render(scene), 3, None, images)
    assert out["framebuffer"] == "RGBA8"
    assert out["psnr"] is None or out["psnr"] > 40
    timed = [c for c in calls if c[0] == "f1"]
    assert len(timed) == 1 and timed[0][1] == 3
    assert out["median_s"] == timed[0][2]
    assert [c[0] for c in calls if c[0] != "f1"] == ["f4"]


def test_fill_ladder_adds_one_stage_a_rung():
    """benchmarks/fill.py's rungs load, and each differs from fill_plain.yaml in what it
    says it adds: the painter's unlit plane, the z-buffer, ..., the three filters."""
    import renderer
    from renderer import variants
    from renderer.benchmarks import fill

    scenes = [renderer.load_scene(fill.HERE / "fill_plain.yaml", overrides)
              for _, _, overrides in fill.LADDER]
    flags = [variants.variant_for(scene) for scene in scenes]
    assert not flags[0].zbuffer and all(v.zbuffer for v in flags[1:])
    assert [v.has_pixel for v in flags] == [False, False, False] + [True] * 6
    assert [len(s.lights) for s in scenes[2:6]] == [2, 2, 2, 3]
    filters = [s.objects[0].material.texture for s in scenes]
    assert filters[:6] == [None] * 6
    assert [t.filter for t in filters[6:]] == ["nearest", "bilinear", "trilinear"]
    assert fill.bytes_per_pixel(False) == 39 and fill.bytes_per_pixel(True) == 63


def test_the_frame_harness_times_each_stage_of_both_sides(tiny, capsys):
    """benchmarks/frame.py against itself: every frame's stages recorded on each side."""
    import sys

    from renderer.benchmarks import frame

    found = frame.main([str(tiny), "--rounds", "2", "--frames", "3", "--against",
                        sys.executable])
    for side in ("this", "against"):
        stages = found[side][str(tiny.resolve())]
        assert {"total", "geometry", "setup", "raster and shade", "output"} <= set(stages)
        assert all(len(v) == 2 * 3 for v in stages.values())
        assert all(0.0 <= s < stages["total"][k] for name, v in stages.items()
                   if name != "total" for k, s in enumerate(v))
    assert "this / against" in capsys.readouterr().out


def test_example_scenes_are_measured_again_at_the_target_size(tiny):
    """--full's example-scene rows: each scene drawn at EXAMPLE_SIZE (here a small one)
    in its own process, whatever size the file gives."""
    suite = load_suite()
    [row] = suite.examples_at((64, 40), frames=2, gl=False, scenes=[("tiny", tiny)])
    assert row["status"] == "ok", row
    assert (row["name"], row["width"], row["height"]) == ("tiny", 64, 40)
    assert row["overrides"] == ["image.width=64", "image.height=40"]
    assert suite.same_image(row) is False            # no GL: not counted in the target
    assert suite.EXAMPLE_SIZE == (1920, 1080)


def test_the_example_target_is_the_worst_ratio_where_gl_draws_the_same_image():
    suite = load_suite()

    def row(name, ours, gl, psnr, identical=False):
        return {"name": name, "status": "ok", "median_s": ours, "width": 1920,
                "height": 1080, "triangles": 2,
                "gl": {"median_s": gl, "psnr": psnr, "identical": identical}}

    rows = [row("a", 0.010, 0.010, 50.0), row("b", 0.030, 0.010, 41.0),
            row("shadows", 0.200, 0.010, 23.0),          # GL draws no shadows: left out
            row("same", 0.020, 0.010, None, identical=True),
            {"name": "broken", "status": "failed", "reason": "x"}]
    assert suite.worst_ratio(rows) == (pytest.approx(3.0), "b")
    [target] = [t for t in suite.targets([], examples=rows) if t["key"] == "examples_vs_gl"]
    assert target["value"] == pytest.approx(3.0) and target["met"] is False
    assert target["scene"] == "b"
    rows[1]["median_s"] = 0.005
    [target] = [t for t in suite.targets([], examples=rows) if t["key"] == "examples_vs_gl"]
    assert target["value"] == pytest.approx(2.0) and target["scene"] == "same"

    from renderer.cli.bench import example_lines, target_lines
    lines = example_lines(rows, (1920, 1080), suite.same_image)
    assert "1920x1080" in lines[0]
    assert any(line.lstrip().startswith("shadows") and "not in the target" in line
               for line in lines)
    assert not any(line.lstrip().startswith("a ") and "not in the target" in line
                   for line in lines)
    assert any("missed (same)" in line for line in target_lines([target]))
