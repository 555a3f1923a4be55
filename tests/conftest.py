"""Fixtures and helpers shared by the test files.

Plain helpers and constants are imported by name (``from conftest import ROOT, model``):
pytest puts this folder on sys.path, the way tests/golden_scenes.py is imported. Fixtures
(``gl``) are found by pytest itself.

- ROOT, SCENES, DATA, MODELS: the repository root, its example scenes, the test data and
  the real-world models (``../shared/models`` from the root, never copied into the
  repository: see model()).
- render_dict(data, ...): a scene dict validated and rendered, the tiny render helper.
- write_file(directory, name, content): a text or bytes file written into a folder made
  on the way (temporary scenes, meshes).
- invoke(*args): the click command line run in-process (CliRunner), arguments as str.
- erode(mask, steps), fine_detail(image, mask): image measures for tests that check
  where an image changes and how (a normal map adds pixel-scale detail, and so on).
- gl: the OpenGL reference renderer (renderer.benchmarks.opengl), one per session,
  skipped with its reason where EGL/llvmpipe cannot start; assert_agrees_with_gl: the
  bar our images meet against it (tests/test_opengl.py says why these numbers).

A whole run in parallel (the README's `python -m pytest -q`: pytest-xdist's workers,
``-n auto`` in pyproject.toml) first fills the kernel cache with ``scanline compile``
(pytest_sessionstart, in the controller, before the workers start): every example
scene's kernels compile once, on every core, instead of once in each worker that meets
them first. A run of chosen tests skips it.
"""
import os
import subprocess
import sys
import time
from pathlib import Path

# Numba's LLVM at -O1, as the ``scanline`` command runs it (cli/main.py, _llvm_opt_level):
# the kernels compile faster to the same bits. Set before anything imports Numba; the
# command lines the tests start inherit it.
os.environ.setdefault("NUMBA_OPT", "1")

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "scenes"
DATA = Path(__file__).resolve().parent / "data"
MODELS = ROOT.parent / "shared" / "models"

# Our images against OpenGL's (tests/test_opengl.py's module docstring gives the reasons).
GL_MIN_PSNR = 40.0
GL_EDGE_TOLERANCE = 8          # of 255
GL_MAX_EDGE_FRACTION = 0.005   # of the pixels


def pytest_sessionstart(session):
    config = session.config
    if (hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None)
            or config.args_source != pytest.Config.ArgsSource.TESTPATHS):
        return
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "renderer.cli.main", "compile"], cwd=ROOT,
                          capture_output=True, text=True)
    lines = (done.stdout if done.returncode == 0 else done.stderr).strip().splitlines()
    config.pluginmanager.get_plugin("terminalreporter").write_line(
        f"kernel cache filled by `scanline compile` in {time.perf_counter() - start:.0f} s: "
        + (lines[-1] if lines else f"exit status {done.returncode}"))


def model(*parts):
    """Path of a shared real-world model file, or skip the test when it is absent."""
    path = MODELS.joinpath(*parts)
    if not path.is_file():
        pytest.skip(f"real-world model {'/'.join(parts)} not found under ../shared/models "
                    f"(relative to the project root, {MODELS} here)")
    return path


def unit(v):
    """v scaled to unit length along its last axis (float64)."""
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def erode(mask, steps=1):
    """The mask shrunk by ``steps`` pixels (4-neighbourhood; outside the image is off)."""
    m = mask.copy()
    for _ in range(steps):
        p = np.pad(m, 1)
        m = m & p[:-2, 1:-1] & p[2:, 1:-1] & p[1:-1, :-2] & p[1:-1, 2:]
    return m


def fine_detail(image, mask):
    """RMS of the luminance's discrete Laplacian over ``mask``: the energy of detail at
    the scale of a pixel."""
    lum = image.astype(np.float64).mean(axis=2)
    p = np.pad(lum, 1, mode="edge")
    lap = 4 * lum - p[:-2, 1:-1] - p[2:, 1:-1] - p[1:-1, :-2] - p[1:-1, 2:]
    return float(np.sqrt((lap[mask] ** 2).mean()))


def render_dict(data, threads=1, source="<test>", base_dir="."):
    """Validate a scene dict and render it: (H, W, 3) uint8."""
    from renderer import pipeline
    from renderer.scene import scene_from_dict
    return pipeline.render(scene_from_dict(data, source=source, base_dir=base_dir),
                           threads=threads)


def write_file(directory, name, content):
    """Write ``content`` (str or bytes) to ``directory / name``, making the folders on
    the way; returns the path."""
    path = Path(directory) / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(content.encode() if isinstance(content, str) else content)
    return path


def invoke(*args):
    """Run the ``scanline`` command line in-process; every argument is passed as str."""
    from click.testing import CliRunner

    from renderer.cli.main import main
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture(scope="session")
def gl():
    """The OpenGL reference (moderngl, llvmpipe through EGL), or a skip saying why not."""
    from renderer.benchmarks.opengl import GLRenderer
    r = GLRenderer()
    ok, reason = r.available()
    if not ok:
        pytest.skip(f"OpenGL reference unavailable: {reason}")
    yield r
    r.close()


def assert_agrees_with_gl(ours, theirs, name, tmp_path, min_psnr=GL_MIN_PSNR,
                          tolerance=GL_EDGE_TOLERANCE, max_fraction=GL_MAX_EDGE_FRACTION):
    """The bar: PSNR >= 40 dB and at most 0.5% of pixels over 8/255; ours, GL's and their
    difference are written side by side to tmp_path for a look when it fails. Returns
    the comparison (renderer.images.compare)."""
    from renderer import images
    assert theirs.shape == ours.shape
    d = images.compare(ours, theirs, tolerance=tolerance, max_fraction=max_fraction)
    picture = Path(tmp_path) / f"{name}.png"
    images.write_image(np.concatenate(
        [ours, theirs, images.diff_image(ours, theirs, tolerance)], axis=1), picture)
    why = f"{name}: " + "; ".join(images.format_diff(d)) + f" (ours | GL | diff: {picture})"
    assert d.psnr >= min_psnr, why
    assert d.agree, why
    return d
