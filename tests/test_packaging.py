"""The distribution: one top-level import package, and a wheel that works on its own.

The command line, the benchmarks and the example scenes keep their folders at the top
of the repository and install inside ``renderer`` (pyproject.toml's package-dir). These
tests build the wheel as pip would, install it into a folder of its own and run the
diagnostic commands from there, from another working folder: so a package folder missing
from pyproject's list, or a module that finds its files through ``sys.path`` edits or
the checkout, fails here and not on a user's machine.
"""
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from conftest import ROOT

#: Where each installed package's source folder is in the repository.
SOURCE_FOLDERS = {"renderer": ROOT / "renderer", "renderer/cli": ROOT / "cli",
                  "renderer/benchmarks": ROOT / "benchmarks"}


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    out = tmp_path_factory.mktemp("wheel")
    done = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", str(ROOT),
                           "-w", str(out)], capture_output=True, text=True)
    if done.returncode != 0 and "Could not find a version" in done.stderr:
        pytest.skip("no package index to build the wheel's build environment from")
    assert done.returncode == 0, done.stderr
    (path,) = out.glob("scanline-*.whl")
    return path


def test_one_top_level_package(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    tops = {n.split("/")[0] for n in names if not n.split("/")[0].endswith(".dist-info")}
    assert tops == {"renderer"}


def _package_folders():
    """(installed name, source folder) of every package folder (one with __init__.py)."""
    for installed, top in SOURCE_FOLDERS.items():
        for init in top.rglob("__init__.py"):
            relative = init.parent.relative_to(top).as_posix()
            yield (installed if relative == "." else f"{installed}/{relative}"), init.parent


def test_every_package_folder_is_in_the_wheel(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    for installed, folder in _package_folders():
        for source in folder.glob("*.py"):
            assert f"{installed}/{source.name}" in names, f"{installed}/{source.name}"
    # The scenes that `scanline bench` measures, and the assets they name.
    for data in ("renderer/benchmarks/scenes/fill_textured.yaml", "renderer/scenes/heavy.yaml",
                 "renderer/scenes/textures/checker.png", "renderer/scenes/meshes/house.obj"):
        assert data in names


def test_the_installed_wheel_runs_without_the_checkout(wheel, tmp_path):
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target",
                    str(target), str(wheel)], check=True, capture_output=True)
    env = dict(os.environ, PYTHONPATH=str(target))
    work = tmp_path / "elsewhere"
    work.mkdir()
    probe = ("import renderer, renderer.cli.main, renderer.benchmarks.suite as suite, "
             "renderer.diagnostics.stability, renderer.diagnostics.accuracy; "
             "print(renderer.__file__); print(suite.EXAMPLES.is_dir())")
    done = subprocess.run([sys.executable, "-c", probe], cwd=work, env=env,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    where, examples = done.stdout.split()
    assert Path(where).is_relative_to(target)
    assert examples == "True"
    for command in ("stability", "accuracy", "bench"):
        done = subprocess.run([sys.executable, "-m", "renderer.cli.main", command, "--help"],
                              cwd=work, env=env, capture_output=True, text=True)
        assert done.returncode == 0 and "Usage:" in done.stdout, done.stderr
