"""Many images in one run: several scenes, templates, --resume, failures, and Dask.

The Dask tests start real clusters on 127.0.0.1 (a LocalCluster of processes, and a
``dask scheduler`` with two ``dask worker`` processes) and compare their images with the
same scenes rendered in this process, bit for bit.
"""
import dataclasses
import os
import shutil
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

import renderer
from conftest import ROOT, invoke
from renderer import batch, images, textures
from renderer.scene import load_scene


BALL = """\
image: {width: 48, height: 32}
camera: {eye: [0, 0, 4], target: [0, 0, 0]}
objects:
  - primitive: {type: sphere, radius: %s}
    material: {shading: phong, diffuse: [0.9, 0.4, 0.2], specular: 0.3}
"""

TEXTURED = """\
image: {width: 48, height: 32}
camera: {eye: [0, 0, 3], target: [0, 0, 0]}
objects:
  - primitive: {type: plane, size: 2}
    transform: {rotate: [90, 0, 0]}
    material: {shading: unlit, texture: {image: checker.png, filter: bilinear}}
"""


def scenes(tmp_path, count=3):
    paths = []
    for k in range(count):
        path = tmp_path / f"ball{k}.yaml"
        path.write_text(BALL % (0.5 + 0.25 * k))
        paths.append(path)
    return paths


def textured(tmp_path):
    shutil.copy(ROOT / "scenes" / "textures" / "checker.png", tmp_path / "checker.png")
    path = tmp_path / "plane.yaml"
    path.write_text(TEXTURED)
    return path


def expected(path):
    return renderer.render(load_scene(path))


# ---------------------------------------------------------------------- one process


def test_several_scenes_in_one_command_match_single_renders(tmp_path):
    paths = scenes(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    result = invoke("render", *paths, "-o", out / "{scene}.png", "--quiet")
    assert result.exit_code == 0, result.output
    for path in paths:
        assert np.array_equal(images.read_image(out / f"{path.stem}.png"), expected(path))


def test_a_folder_output_names_each_image_by_its_scene(tmp_path):
    paths = scenes(tmp_path, 2)
    out = tmp_path / "out"
    out.mkdir()
    result = invoke("render", *paths, "-o", f"{out}/")
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in out.iterdir()) == ["ball0.png", "ball1.png"]
    assert "rendered 2 of 2 images" in result.output


def test_one_scene_into_a_folder(tmp_path):
    (path,) = scenes(tmp_path, 1)
    out = tmp_path / "out"
    out.mkdir()
    result = invoke("render", path, "-o", out, "--quiet")
    assert result.exit_code == 0, result.output
    assert np.array_equal(images.read_image(out / "ball0.png"), expected(path))


def test_two_images_on_one_file_is_an_error_before_rendering(tmp_path):
    paths = scenes(tmp_path, 2)
    result = invoke("render", *paths, "-o", tmp_path / "same.png")
    assert result.exit_code == 2
    assert "would both be written to" in result.output and "{scene}" in result.output
    assert not (tmp_path / "same.png").exists()


def test_an_unknown_template_field_is_an_error(tmp_path):
    result = invoke("render", *scenes(tmp_path, 2), "-o", tmp_path / "{name}.png")
    assert result.exit_code == 2 and "unknown field {name}" in result.output


@pytest.mark.parametrize("text, frames", [("3", range(3, 4)), ("2:8", range(2, 8)),
                                          ("0:10:3", range(0, 10, 3)), (":4", range(0, 4))])
def test_frame_ranges(text, frames):
    from renderer.cli.batch import parse_frames

    assert parse_frames(text) == frames


def test_resume_renders_only_what_is_missing_or_unreadable(tmp_path):
    paths = scenes(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    assert invoke("render", *paths, "-o", out / "{scene}.png").exit_code == 0
    (out / "ball0.png").unlink()
    (out / "ball1.png").write_bytes(b"not a png")
    kept = (out / "ball2.png").stat().st_mtime_ns
    time.sleep(0.01)
    result = invoke("render", *paths, "-o", out / "{scene}.png", "--resume")
    assert result.exit_code == 0, result.output
    assert "rendered 2 of 2 images" in result.output and "1 already there" in result.output
    assert (out / "ball2.png").stat().st_mtime_ns == kept
    for path in paths:
        assert np.array_equal(images.read_image(out / f"{path.stem}.png"), expected(path))


def test_a_failing_image_is_reported_and_the_others_finish(tmp_path):
    good = scenes(tmp_path, 2)
    plane = textured(tmp_path)
    loaded = [(p.stem, load_scene(p)) for p in [good[0], plane, good[1]]]
    (tmp_path / "checker.png").unlink()     # read at render time: this image fails
    textures.clear_cache()
    from renderer.cli import batch as cli_batch

    out = tmp_path / "out"
    out.mkdir()
    status = cli_batch.run(loaded, str(out / "{scene}.png"), quiet=True)
    assert status == 1
    assert sorted(p.name for p in out.iterdir()) == ["ball0.png", "ball1.png"]
    assert not any(p.name.startswith(".") for p in out.iterdir())   # no temporary left


def test_render_many_yields_every_image_and_raises_for_failures(tmp_path):
    paths = scenes(tmp_path, 2)
    got = {(r.name, r.frame): r.image for r in batch.render_many(paths)}
    assert set(got) == {("ball0", 0), ("ball1", 0)}
    for path in paths:
        assert np.array_equal(got[(path.stem, 0)], expected(path))
    plane = textured(tmp_path)
    scene = load_scene(plane)
    (tmp_path / "checker.png").unlink()
    textures.clear_cache()
    with pytest.raises(batch.RenderFailed, match="1 of 2 images failed: plane frame 0"):
        list(batch.render_many([paths[0], scene]))


# ---------------------------------------------------------------------- Dask


def test_local_cluster_images_are_bit_identical(tmp_path):
    paths = scenes(tmp_path) + [textured(tmp_path)]
    out = tmp_path / "out"
    out.mkdir()
    result = invoke("render", *paths, "-o", out / "{scene}.png", "--workers", "2")
    assert result.exit_code == 0, result.output
    assert "2 Dask workers at tcp://127.0.0.1:" in result.output
    for path in paths:
        assert np.array_equal(images.read_image(out / f"{path.stem}.png"), expected(path))


def test_workers_render_from_shipped_images_not_files(tmp_path):
    """A worker needs no file of the scene: its images arrive with the job."""
    import distributed

    plane = textured(tmp_path)
    scene = load_scene(plane)
    want = renderer.render(scene)
    # Point the scene at a file that exists nowhere; ship the image under that name.
    (material,) = {id(o.material): o.material for o in scene.objects}.values()
    nowhere = str(tmp_path / "nowhere" / "checker.png")
    moved = dataclasses.replace(material, texture=dataclasses.replace(material.texture,
                                                                     image=nowhere))
    scene = dataclasses.replace(scene, objects=[dataclasses.replace(scene.objects[0],
                                                                    material=moved)])
    shipped = {nowhere: textures.ship([tmp_path / "checker.png"])[str(tmp_path / "checker.png")]}
    light, meshes = batch._split_meshes(scene)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        result = client.submit(batch._render_on_worker, batch.Job("plane", 0, light),
                               meshes, shipped, {}).result()
    assert result.error is None, result.error
    assert np.array_equal(result.data, want)


def test_a_killed_worker_loses_no_frame(tmp_path):
    paths = scenes(tmp_path, 8)
    # Big enough (about a tenth of a second each) that the killed worker still holds
    # jobs when the first image arrives.
    jobs = [batch.Job(p.stem, 0, load_scene(p, ["image.width=480", "image.height=320",
                                                  "render.samples=3"])) for p in paths]
    run_on = batch.DaskExecutor(workers=2)
    try:
        pids = run_on.client.run(os.getpid)
        results = []
        for result in run_on.map(jobs):
            results.append(result)
            if len(results) == 1:    # kill one worker mid-run
                os.kill(next(iter(pids.values())), signal.SIGKILL)
    finally:
        run_on.close()
    assert sorted(r.job.name for r in results) == sorted(p.stem for p in paths)
    assert all(r.error is None for r in results), [r.error for r in results]
    for r, job in zip(sorted(results, key=lambda r: r.job.name), jobs):
        assert np.array_equal(r.data, renderer.render(job.scene))


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def dask_cluster(tmp_path):
    """A ``dask scheduler`` and two ``dask worker`` processes on 127.0.0.1."""
    import distributed

    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    procs = [subprocess.Popen(dask + ["--host", "127.0.0.1", "--port", str(port),
                                      "--no-dashboard"], cwd=tmp_path,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(2):
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "distributed.cli.dask_worker", address,
                 "--host", "127.0.0.1", "--nthreads", "1", "--no-dashboard"],
                cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        with distributed.Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for proc in reversed(procs):
            proc.terminate()
        for proc in procs:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()


def test_scheduler_and_workers_images_are_bit_identical(tmp_path, dask_cluster):
    paths = scenes(tmp_path, 3) + [textured(tmp_path)]
    out = tmp_path / "out"
    out.mkdir()
    result = invoke("render", *paths, "-o", out / "{scene}.png", "--scheduler", dask_cluster)
    assert result.exit_code == 0, result.output
    assert f"2 Dask workers at {dask_cluster}" in result.output
    for path in paths:
        assert np.array_equal(images.read_image(out / f"{path.stem}.png"), expected(path))


# ---------------------------------------------------------------------- the terminal


def _command(paths, out, *extra):
    return [sys.executable, "-m", "renderer.cli.main", "render", *map(str, paths), "-o",
            str(out / "{scene}.png"), *extra]


def test_a_progress_bar_on_a_terminal_and_none_elsewhere(tmp_path):
    import pty

    paths = scenes(tmp_path, 4)
    out = tmp_path / "out"
    out.mkdir()
    plain = subprocess.run(_command(paths, out), capture_output=True, text=True)
    assert plain.returncode == 0 and plain.stderr == ""
    leader, follower = pty.openpty()
    done = subprocess.run(_command(paths, out), stdout=subprocess.PIPE, stderr=follower,
                          text=True)
    os.close(follower)
    shown = b""
    while True:
        try:
            chunk = os.read(leader, 4096)
        except OSError:
            break
        if not chunk:
            break
        shown += chunk
    os.close(leader)
    assert done.returncode == 0
    assert b"rendering" in shown and b"4/4" in shown and b"images/s" in shown
    quiet = subprocess.run(_command(paths, out, "--quiet"), capture_output=True, text=True)
    assert quiet.stdout == quiet.stderr == ""


def test_ctrl_c_stops_promptly_and_keeps_finished_images(tmp_path):
    paths = []
    for k in range(40):
        path = tmp_path / f"big{k:02d}.yaml"
        path.write_text((BALL % 1.0).replace("{width: 48, height: 32}",
                                             "{width: 640, height: 480}")
                        + "render: {samples: 3}\n")
        paths.append(path)
    out = tmp_path / "out"
    out.mkdir()
    proc = subprocess.Popen(_command(paths, out), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    def finished():   # not the hidden temporary file of an image being written
        return [p for p in out.glob("*.png") if not p.name.startswith(".")]

    deadline = time.monotonic() + 120
    while not finished() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert finished(), "no image before the deadline"
    proc.send_signal(signal.SIGINT)
    asked = time.monotonic()
    _, stderr = proc.communicate(timeout=60)
    assert time.monotonic() - asked < 2.0
    assert proc.returncode == 130, stderr
    assert "interrupted" in stderr and "Traceback" not in stderr
    written = sorted(out.iterdir())
    assert 0 < len(written) < 40
    assert not [p for p in written if p.name.startswith(".")]      # no temporary file
    for p in written:
        images.read_image(p)                                        # each one complete
