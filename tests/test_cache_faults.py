"""A kernel cache that cannot be written, or holds a corrupt file, never breaks a run."""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT, SCENES
from renderer import images, kernel_cache

SCENE = SCENES / "orthographic.yaml"


def _read_only(paths, command):
    """``command`` in a mount namespace of its own where ``paths`` are read-only (bind
    mounts): a read-only install and home, as a locked-down machine has them, which
    file modes cannot give a root process."""
    import shlex

    mounts = " && ".join(f"mount --bind {shlex.quote(str(p))} {shlex.quote(str(p))} && "
                         f"mount -o remount,bind,ro {shlex.quote(str(p))}" for p in paths)
    return ["unshare", "--mount", "sh", "-c",
            f"{mounts} && exec {' '.join(shlex.quote(str(c)) for c in command)}"]


def test_no_writable_cache_compiles_in_memory_and_says_so(tmp_path):
    home = tmp_path / "home"
    home.mkdir()
    out = tmp_path / "out"
    out.mkdir()
    package = Path(kernel_cache.PACKAGE)
    locked = [package, home]
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "XDG_CACHE_HOME")}
    env["HOME"] = str(home)
    probe = subprocess.run(_read_only(locked, ["touch", package / "probe"]), env=env,
                           capture_output=True, text=True)
    if "Read-only file system" not in probe.stderr:
        pytest.skip(f"cannot make a read-only mount here (unshare: {probe.stderr.strip()})")
    for args in (["validate", SCENE], ["render", SCENE, "-o", out / "o.png"]):
        done = subprocess.run(_read_only(locked, [sys.executable, "-m", "renderer.cli.main",
                                                  *args]),
                              env=env, capture_output=True, text=True, cwd=out, timeout=600)
        assert done.returncode == 0, done.stderr
        notes = [l for l in done.stderr.splitlines() if l.startswith("scanline: ")]
        assert len(notes) == 1 and "no writable kernel cache" in notes[0], done.stderr
        assert "Traceback" not in done.stderr
    assert np.array_equal(images.read_image(out / "o.png"),
                          images.read_image(ROOT / "tests" / "golden" / "orthographic.png"))
    assert not (home / ".cache").exists()


def test_recovering_leaves_other_errors_alone():
    def fails():
        raise ValueError("not the cache")

    with pytest.raises(ValueError, match="not the cache"):
        kernel_cache.recovering(fails)


def _seed(cache):
    """Copy the kernels cached in the package's own __pycache__ folders (where this run
    keeps them: the session's `scanline compile` filled them) into ``cache``, laid out
    as Numba lays out a NUMBA_CACHE_DIR, with the marker of the sources they were
    compiled from. Nothing to copy (another cache in use): the render compiles them."""
    import shutil

    package = Path(kernel_cache.PACKAGE)
    cache.mkdir(parents=True, exist_ok=True)
    for folder in kernel_cache.source_folders():
        files = sorted((folder / "__pycache__").glob("*.nb[ic]"))
        if files:
            into = cache / kernel_cache._numba_subpath(folder)
            into.mkdir(parents=True, exist_ok=True)
            for path in files:
                shutil.copy2(path, into)
    for name in (kernel_cache.MARKER, kernel_cache.STAMP):
        if (package / "__pycache__" / name).exists():
            shutil.copy2(package / "__pycache__" / name, cache / name)


@pytest.fixture(scope="module")
def compiled(tmp_path_factory):
    """A cache folder of its own holding this scene's compiled kernels and the image
    they drew, for the tests of this module (each damages a copy of its own): the run's
    cached kernels copied in, and whatever is missing compiled."""
    folder = tmp_path_factory.mktemp("compiled")
    _seed(folder / "cache")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(folder / "cache"))
    done = subprocess.run([sys.executable, "-m", "renderer.cli.main", "render", str(SCENE),
                           "-o", str(folder / "first.png"), "--quiet"], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return folder


def _cached_copy(tmp_path, compiled):
    """A private cache folder holding this scene's compiled kernels (and first.png)."""
    import shutil

    cache = tmp_path / "cache"
    shutil.copytree(compiled / "cache", cache)
    shutil.copy(compiled / "first.png", tmp_path / "first.png")
    return cache, dict(os.environ, NUMBA_CACHE_DIR=str(cache))


@pytest.mark.parametrize("damage", ["garbage", "truncated", "empty index"])
def test_a_corrupt_cache_file_is_dropped_and_the_run_goes_on(tmp_path, damage, compiled):
    cache, env = _cached_copy(tmp_path, compiled)
    data = sorted(cache.rglob("*band_spans*.nbc"))
    index = sorted(cache.rglob("*band_spans*.nbi"))
    assert data and index
    if damage == "garbage":
        data[0].write_bytes(os.urandom(200))
    elif damage == "truncated":
        data[0].write_bytes(data[0].read_bytes()[:50])
    else:
        index[0].write_bytes(b"")
    args = [sys.executable, "-m", "renderer.cli.main", "render", str(SCENE), "-o",
            str(tmp_path / "again.png"), "--quiet"]
    done = subprocess.run(args, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "could not be read" in lines[0], done.stderr
    assert np.array_equal(images.read_image(tmp_path / "again.png"),
                          images.read_image(tmp_path / "first.png"))
    # Mended: the next run says nothing.
    done = subprocess.run(args, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0 and done.stderr == ""


