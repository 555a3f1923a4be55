"""What ``scanline render`` says: one line on success, a reason when nothing is drawn;
how it ends on a signal."""
import re
import signal
import subprocess
import sys
import time

import pytest
from click.testing import CliRunner

from conftest import SCENES
from renderer.cli.main import main

BALL = """\
image: {width: 64, height: 48}
camera: {eye: [0, 0, 5], target: [0, 0, 0]}
objects:
  - primitive: {type: sphere, radius: 1}
    material: {shading: gouraud}
"""


def render(tmp_path, *extra, scene=BALL):
    path = tmp_path / "ball.yaml"
    path.write_text(scene)
    result = CliRunner().invoke(
        main, ["render", str(path), "-o", str(tmp_path / "ball.png"), *extra])
    assert result.exit_code == 0, result.output + result.stderr
    return result


def test_success_is_one_line_naming_output_size_and_time(tmp_path):
    render(tmp_path, "--quiet")   # kernels in the cache: a first compile is said on stderr
    result = render(tmp_path)
    lines = result.stdout.strip().splitlines()
    assert len(lines) == 1
    assert re.fullmatch(r"wrote .*ball\.png \(64x48, \d+\.\d\d s\)", lines[0]), lines
    assert result.stderr == ""


def test_quiet_prints_nothing(tmp_path):
    result = render(tmp_path, "--quiet")
    assert result.stdout == "" and result.stderr == ""
    assert (tmp_path / "ball.png").stat().st_size > 0


@pytest.mark.parametrize("sets, words", [
    # The camera looks away from the ball: the frustum culls everything.
    (["camera.target=[0, 0, 10]"], "outside the view volume: is the camera looking away"),
    # The eye inside the ball: the faces it sees are back faces.
    (["camera.eye=[0, 0, 0.2]"], "culled as back faces"),
    # A ball far smaller than a pixel, between pixel centres.
    (["objects[0].primitive.radius=0.0001", "camera.target=[0.003, 0.003, 0]"],
     "none covers a pixel centre"),
])
def test_nothing_drawn_says_why_on_stderr(tmp_path, sets, words):
    extra = [a for s in sets for a in ("--set", s)]
    result = render(tmp_path, "--quiet", *extra)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("warning: ") and "nothing drawn" in lines[0]
    assert words in lines[0]


def test_a_drawn_scene_gives_no_warning(tmp_path):
    assert render(tmp_path, "--quiet").stderr == ""


def test_the_memory_check_counts_every_sample_of_a_supersampled_image(tmp_path, monkeypatch):
    """render.samples is per axis: 4 renders 16 samples a pixel, and the check before
    rendering must count all 16 (it once counted 4)."""
    from renderer import images, pipeline, variants
    from renderer.scene import scene_from_dict

    scene = scene_from_dict({"image": {"width": 100, "height": 100}, "render": {"samples": 4},
                             "objects": [{"primitive": {"type": "sphere"}}]})
    per_sample = pipeline.buffer_bytes_per_sample(variants.variant_for(scene))
    needed = images.image_buffer_bytes(100, 100, 16, per_sample)
    # Enough for 4 samples a pixel, not for 16.
    monkeypatch.setattr(images, "_available_memory",
                        lambda: images.image_buffer_bytes(100, 100, 4, per_sample) + 1)
    path = tmp_path / "ball.yaml"
    path.write_text("image: {width: 100, height: 100}\nrender: {samples: 4}\n"
                    "objects:\n  - primitive: {type: sphere}\n")
    result = CliRunner().invoke(main, ["render", str(path), "-o", str(tmp_path / "b.png")])
    assert result.exit_code == 2, result.output
    assert "at 16 samples" in result.output and images.format_bytes(needed) in result.output
    assert not (tmp_path / "b.png").exists()


@pytest.mark.parametrize("ext, limit", [(".tga", 65535), (".jpg", 65500), (".webp", 16383)])
def test_a_size_the_format_cannot_hold_is_refused_before_rendering(tmp_path, ext, limit):
    path = tmp_path / "wide.yaml"
    path.write_text(f"image: {{width: {limit + 1}, height: 2}}\n"
                    "objects:\n  - primitive: {type: sphere}\n")
    result = CliRunner().invoke(main, ["render", str(path), "-o", str(tmp_path / f"w{ext}")])
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and f"holds images up to {limit} pixels a side" in lines[0]
    assert list(tmp_path.iterdir()) == [path]


def test_usage_errors_are_one_line_exit_2(tmp_path):
    for args in (["diff", "a.png", "b.png", "--max-fraction", "nan"], ["render"],
                 ["render", "x.yaml", "-o", "x.png", "--threads", "0"]):
        result = CliRunner().invoke(main, args)
        assert result.exit_code == 2, result.output
        lines = result.output.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), result.output
        assert "--help" in lines[0]


@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_stops_a_render_within_a_second_and_keeps_the_old_image(
        tmp_path, signum, status):
    """Interrupted inside the raster kernels (a 4K marble at 2x2 samples, several
    seconds of them): the threads stop between bands, the temporary file is removed, the
    previous image stays, and the exit status says which signal (it once took 4.8 s and
    exited 1)."""
    scene = SCENES.parent / "benchmarks" / "scenes" / "marble.yaml"
    sets = ["--set", "image.width=3840", "--set", "image.height=2160",
            "--set", "render.samples=2"]
    out = tmp_path / "marble.png"
    command = [sys.executable, "-m", "renderer.cli.main", "render", str(scene), "-o",
               str(out), "--quiet", *sets]
    warm = subprocess.run(command + ["--set", "render.samples=1"], capture_output=True,
                          text=True, timeout=900)           # the kernels in the cache
    assert warm.returncode == 0, warm.stderr
    before = out.read_bytes()
    proc = subprocess.Popen(command + ["--stats"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    time.sleep(2.5)        # start-up and geometry done: inside the raster stage
    assert proc.poll() is None, "the render ended before the signal"
    proc.send_signal(signum)
    asked = time.monotonic()
    stdout, stderr = proc.communicate(timeout=60)
    assert time.monotonic() - asked < 1.0, "took longer than a second to stop"
    assert proc.returncode == status, stderr
    assert "Traceback" not in stderr and "time raster" not in stdout
    assert out.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["marble.png"]


def _children(pid):
    """The pids whose parent is ``pid`` (Linux /proc)."""
    from pathlib import Path

    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def test_a_signal_during_the_first_compile_leaves_no_compiling_child(tmp_path):
    """With an empty cache, render compiles its raster kernel in a child process; a
    SIGTERM to the parent then ends the child too (it was once left orphaned)."""
    import os
    from pathlib import Path

    if not Path("/proc/self/stat").exists() or len(os.sched_getaffinity(0)) < 2:
        pytest.skip("needs Linux's /proc and two cores (the child is started only then)")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    scene = SCENES / "orthographic.yaml"
    proc = subprocess.Popen([sys.executable, "-m", "renderer.cli.main", "render", str(scene),
                             "-o", str(tmp_path / "o.png")], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    children = []
    while not children and proc.poll() is None and time.monotonic() < deadline:
        children = _children(proc.pid)
        time.sleep(0.05)
    assert children, "no compiling child was started"
    proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 143, stderr
    time.sleep(0.2)
    assert not [c for c in children if Path(f"/proc/{c}").exists()], "the child outlived us"
    assert not (tmp_path / "o.png").exists()
