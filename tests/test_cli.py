"""The command line: exit statuses, one-line errors, atomic output, diff's verdicts."""
import subprocess
import sys

import numpy as np
import pytest
from click.testing import CliRunner

from renderer.cli.main import main
from renderer import images

SMALL = """\
image: {width: 64, height: 48}
objects:
  - primitive: {type: sphere, radius: 1}
    material: {shading: gouraud}
"""


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "ball.yaml"
    path.write_text(SMALL)
    return path


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def assert_one_line_error(result, *fragments):
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1, result.output
    assert lines[0].startswith("error: ")
    assert "Traceback" not in result.output
    for fragment in fragments:
        assert fragment in lines[0]


def test_render_writes_the_image(scene_file, tmp_path):
    out = tmp_path / "ball.png"
    result = run("render", scene_file, "-o", out)
    assert result.exit_code == 0, result.output
    image = images.read_image(out)
    assert image.shape == (48, 64, 3)
    # the sphere is lit in the middle and the background is black at the corner
    assert image[24, 32].max() > 100
    assert image[0, 0].max() == 0


def test_size_and_samples_options_override_the_scene(scene_file, tmp_path):
    out = tmp_path / "big.png"
    result = run("render", scene_file, "-o", out, "--width", 40, "--height", 30,
                 "--samples", 2, "--set", "image.background=[1,0,0]")
    assert result.exit_code == 0, result.output
    image = images.read_image(out)
    assert image.shape == (30, 40, 3)
    assert tuple(image[0, 0]) == (255, 0, 0)


def test_stats_lists_counts_and_stage_times(scene_file, tmp_path):
    result = run("render", scene_file, "-o", tmp_path / "x.png", "--stats")
    assert result.exit_code == 0, result.output
    for name in ("triangles in", "frustum culled", "backface culled", "clipped", "drawn",
                 "pixels shaded", "time geometry", "time raster and shade", "time total"):
        assert name in result.output
    drawn = int(next(l for l in result.output.splitlines() if l.startswith("drawn:"))
                .split(":")[1].replace(",", ""))
    culled = int(next(l for l in result.output.splitlines()
                      if l.startswith("backface culled:")).split(":")[1].replace(",", ""))
    assert drawn > 0 and culled > 0


def test_threads_give_the_same_image(scene_file, tmp_path):
    run("render", scene_file, "-o", tmp_path / "one.png", "--threads", 1)
    run("render", scene_file, "-o", tmp_path / "two.png", "--threads", 2)
    assert np.array_equal(images.read_image(tmp_path / "one.png"),
                          images.read_image(tmp_path / "two.png"))


@pytest.mark.parametrize("text, fragments", [
    ("camera: {fov: 270}\nobjects: [{primitive: {type: cube}}]\n",
     ["camera.fov: must be between 0 and 180, got 270"]),
    ("objects:\n  - primitive: {type: cube}\n    materal: {}\n",
     ["objects[0].materal: unknown key; did you mean 'material'?"]),
    ("image: {width: [1, 2]}\nobjects: [{primitive: {type: cube}}]\n", ["image.width"]),
    ("objects:\n  - mesh: missing.obj\n", ["objects[0].mesh", "missing.obj"]),
    ("camera: {eye: [.nan, 0, 5]}\nobjects: [{primitive: {type: cube}}]\n",
     ["camera.eye", "finite"]),
    ("objects: [\n", ["line"]),
])
def test_bad_scenes_fail_with_one_line_and_status_2(tmp_path, text, fragments):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    out = tmp_path / "bad.png"
    result = run("render", path, "-o", out)
    assert_one_line_error(result, "bad.yaml", *fragments)
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [path]  # nothing half-written


def test_mesh_without_faces_is_an_error(tmp_path):
    (tmp_path / "empty.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    path = tmp_path / "s.yaml"
    path.write_text("objects: [{mesh: empty.obj}]\n")
    assert_one_line_error(run("validate", path), "s.yaml", "objects[0].mesh", "no faces")


def test_bad_override_is_an_error(scene_file, tmp_path):
    result = run("render", scene_file, "-o", tmp_path / "x.png", "--set", "camera.fov=wide")
    assert_one_line_error(result, "camera.fov")


@pytest.mark.parametrize("output, fragment", [
    ("no-such-folder/x.png", "does not exist"),
    ("x.pnx", "unknown image format"),
])
def test_bad_output_paths_fail_before_rendering(scene_file, tmp_path, output, fragment):
    result = run("render", scene_file, "-o", tmp_path / output)
    assert_one_line_error(result, fragment)


def test_image_too_large_for_memory_fails_with_the_figure(scene_file, tmp_path):
    result = run("render", scene_file, "-o", tmp_path / "x.png", "--width", 60000,
                 "--height", 60000, "--samples", 16)
    assert_one_line_error(result, "needs", "B")
    assert not (tmp_path / "x.png").exists()


def test_failed_render_keeps_the_previous_image(scene_file, tmp_path, monkeypatch):
    out = tmp_path / "keep.png"
    assert run("render", scene_file, "-o", out).exit_code == 0
    before = out.read_bytes()

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr("PIL.Image.Image.save", broken)
    result = run("render", scene_file, "-o", out, "--set", "image.background=[1,1,1]")
    assert_one_line_error(result, "disk full")
    assert out.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ball.yaml", "keep.png"]


def test_validate_prints_what_the_scene_uses_and_the_stages(scene_file):
    result = run("validate", scene_file)
    assert result.exit_code == 0, result.output
    assert "sphere" in result.output
    assert "gouraud" in result.output
    assert "z-buffer" in result.output
    assert "per-pixel lighting" not in result.output  # no phong material: no such stage


def test_validate_says_when_there_is_no_light(tmp_path):
    path = tmp_path / "dark.yaml"
    path.write_text("lights: []\nobjects: [{primitive: {type: cube}}]\n")
    result = run("validate", path)
    assert result.exit_code == 0
    assert "render black" in result.output


def test_diff_exit_status_follows_the_limits(tmp_path):
    a = np.zeros((10, 10, 3), np.uint8)
    b = a.copy()
    b[0, 0] = 3
    images.write_image(a, tmp_path / "a.png")
    images.write_image(b, tmp_path / "b.png")
    same = run("diff", tmp_path / "a.png", tmp_path / "a.png")
    assert same.exit_code == 0 and "inf" in same.output
    differ = run("diff", tmp_path / "a.png", tmp_path / "b.png", "-o", tmp_path / "d.png")
    assert differ.exit_code == 1
    assert "max abs" in differ.output.lower()
    assert images.read_image(tmp_path / "d.png").shape == (10, 10, 3)
    assert run("diff", tmp_path / "a.png", tmp_path / "b.png", "--tolerance", 3).exit_code == 0
    assert run("diff", tmp_path / "a.png", tmp_path / "b.png",
               "--max-fraction", 0.01).exit_code == 0
    missing = run("diff", tmp_path / "a.png", tmp_path / "nope.png")
    assert_one_line_error(missing, "nope.png")


@pytest.mark.parametrize("args", [["--version"], ["render", "--version"],
                                  ["validate", "--version"], ["diff", "--version"]])
def test_version_everywhere(args):
    result = run(*args)
    assert result.exit_code == 0
    assert "0.1.0" in result.output


@pytest.mark.parametrize("args", [["--help"], ["render", "--help"], ["validate", "--help"],
                                  ["diff", "--help"]])
def test_help_everywhere(args):
    result = run(*args)
    assert result.exit_code == 0
    assert "Usage" in result.output


def test_console_script_error_has_no_traceback(tmp_path):
    path = tmp_path / "t.yaml"
    path.write_text("camera: {fov: 270}\nobjects: [{primitive: {type: cube}}]\n")
    proc = subprocess.run([sys.executable, "-m", "renderer.cli.main", "render", str(path), "-o",
                           str(tmp_path / "t.png")], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"error: {path}: camera.fov: must be between 0 and 180, got 270"
    assert proc.stdout == ""


@pytest.mark.parametrize("args, status, stream, text", [
    (["--version"], 0, "stdout", "scanline, version"),
    (["validate", "no_such.yaml"], 2, "stderr", "error: no_such.yaml: file not found"),
    (["nonsense"], 2, "stderr", "No such command"),
])
def test_console_entry_point_keeps_status_and_output(args, status, stream, text):
    # cli.main.run ends the process with os._exit after the command: its status and
    # everything it printed must survive that.
    proc = subprocess.run([sys.executable, "-c", "import sys; from renderer.cli.main import run; "
                           "run(sys.argv[1:])", *args], capture_output=True, text=True)
    assert proc.returncode == status
    assert text in getattr(proc, stream)
