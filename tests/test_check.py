"""``scanline check``: golden images for CI, with HTML and JUnit reports."""
from xml.etree import ElementTree

import numpy as np

import renderer
from conftest import invoke
from renderer import images
from renderer.scene import load_scene

BALL = """\
image: {width: 40, height: 30}
camera: {eye: [0, 0, 4], target: [0, 0, 0]}
objects:
  - primitive: {type: sphere, radius: %s}
    material: {shading: gouraud, diffuse: [0.2, 0.6, 0.9]}
"""


def setup(tmp_path):
    """Three scenes: a golden that agrees, one that differs by a few pixels, none."""
    golden = tmp_path / "golden"
    golden.mkdir()
    paths = []
    for name, radius in (("same", 1.0), ("moved", 1.0), ("new", 0.8)):
        path = tmp_path / f"{name}.yaml"
        path.write_text(BALL % radius)
        paths.append(path)
    images.write_image(renderer.render(load_scene(paths[0])), golden / "same.png")
    changed = renderer.render(load_scene(paths[1])).copy()
    changed[10:13, 5:9] = [255, 0, 0]          # 12 pixels off by up to 255
    images.write_image(changed, golden / "moved.png")
    return paths, golden


def test_one_line_per_image_and_exit_status(tmp_path):
    paths, golden = setup(tmp_path)
    result = invoke("check", *paths, "--golden", golden)
    assert result.exit_code == 1, result.output
    lines = result.output.strip().splitlines()
    assert lines[0].startswith("OK       same:")
    assert lines[1].startswith("DIFFERS  moved: max difference 255, 12 pixels over 0")
    assert lines[2].startswith("MISSING  new: no golden image")
    assert lines[3].startswith("1 of 3 images agree")
    # The one that agrees alone: exit 0.
    assert invoke("check", paths[0], "--golden", golden).exit_code == 0


def test_tolerance_and_max_fraction_are_diffs(tmp_path):
    paths, golden = setup(tmp_path)
    # 12 of 1200 pixels differ: 1% of the image.
    assert invoke("check", paths[1], "--golden", golden, "--max-fraction", "0.009").exit_code == 1
    assert invoke("check", paths[1], "--golden", golden, "--max-fraction", "0.01").exit_code == 0
    assert invoke("check", paths[1], "--golden", golden, "--tolerance", "255").exit_code == 0


def test_junit_report(tmp_path):
    paths, golden = setup(tmp_path)
    invoke("check", *paths, "--golden", golden, "--junit", tmp_path / "report.xml")
    suite = ElementTree.parse(tmp_path / "report.xml").getroot()
    assert suite.tag == "testsuite"
    assert (suite.get("tests"), suite.get("failures"), suite.get("errors")) == ("3", "2", "0")
    cases = {c.get("name"): c for c in suite.findall("testcase")}
    assert cases["same"].find("failure") is None
    assert cases["moved"].find("failure").get("type") == "differs"
    assert cases["new"].find("failure").get("type") == "missing"


def test_html_report_shows_expected_actual_and_difference(tmp_path):
    paths, golden = setup(tmp_path)
    report = tmp_path / "report"
    result = invoke("check", *paths, "--golden", golden, "--report", report)
    assert result.exit_code == 1
    page = (report / "index.html").read_text()
    assert "1 of 3 agree" in page
    assert page.count("<tr class='differs'>") == 1 and page.count("<tr class='missing'>") == 1
    # The differing scene's three images, the difference marking exactly the changed pixels.
    expected = images.read_image(report / "001_expected.png")
    actual = images.read_image(report / "001_actual.png")
    diff = images.read_image(report / "001_difference.png")
    assert np.array_equal(expected, images.read_image(golden / "moved.png"))
    assert np.array_equal(actual, renderer.render(load_scene(paths[1])))
    assert np.array_equal(diff, images.diff_image(expected, actual))
    for name in ("001_expected.png", "001_actual.png", "001_difference.png", "002_actual.png"):
        assert f"src='{name}'" in page


def test_update_writes_missing_and_differing_goldens(tmp_path):
    paths, golden = setup(tmp_path)
    result = invoke("check", *paths, "--golden", golden, "--update")
    assert result.exit_code == 0, result.output
    assert "UPDATED  moved" in result.output and "UPDATED  new" in result.output
    assert invoke("check", *paths, "--golden", golden).exit_code == 0
    for path in paths:
        assert np.array_equal(images.read_image(golden / f"{path.stem}.png"),
                              renderer.render(load_scene(path)))


def test_bad_input_is_exit_2(tmp_path):
    paths, golden = setup(tmp_path)
    result = invoke("check", *paths, "--golden", tmp_path / "absent")
    assert result.exit_code == 2 and "no such folder of golden images" in result.output
    bad = tmp_path / "bad.yaml"
    bad.write_text("objects: [{primitive: {type: sphere}, materal: {}}]\n")
    result = invoke("check", bad, "--golden", golden)
    assert result.exit_code == 2 and "materal" in result.output


def test_check_on_workers_agrees_with_one_process(tmp_path):
    paths, golden = setup(tmp_path)
    local = invoke("check", *paths, "--golden", golden)
    dask = invoke("check", *paths, "--golden", golden, "--workers", "2")
    assert dask.exit_code == local.exit_code == 1
    strip = lambda out: [l.split("(")[0] for l in out.strip().splitlines()]  # noqa: E731
    assert strip(dask.output) == strip(local.output)
