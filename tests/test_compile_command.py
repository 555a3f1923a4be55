"""``scanline compile`` fills the kernel cache ahead of time, and ``scanline render``
says on stderr when it compiles (cli/compile.py, cli/compiling.py)."""
import os
import subprocess
import sys

from conftest import ROOT, SCENES

SCENE = SCENES / "painter.yaml"


def scanline(*args, cache):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    return subprocess.run([sys.executable, "-m", "renderer.cli.main", *map(str, args)],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=900)


def test_compile_fills_the_cache_so_that_a_render_compiles_nothing(tmp_path):
    cache = tmp_path / "cache"
    done = scanline("compile", SCENE, cache=cache)
    assert done.returncode == 0, done.stderr
    assert "functions compiled" in done.stdout and "1 scenes (1 variants)" in done.stdout
    assert "bytecode of the package's" in done.stdout
    assert any(cache.rglob("*raster_bands_*.nbi"))
    render = scanline("render", SCENE, "-o", tmp_path / "a.png", "--stats", cache=cache)
    assert render.returncode == 0, render.stderr
    assert "compiling kernels" not in render.stderr
    assert "time compile: 0.0 ms" in render.stdout
    # Another variant (a depth buffer instead of the painter's order) is not in the
    # cache: its render compiles, says so on one line, and counts the time apart.
    other = scanline("render", SCENE, "-o", tmp_path / "b.png", "--stats",
                     "--set", "render.visibility=zbuffer", cache=cache)
    assert other.returncode == 0, other.stderr
    lines = other.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(
        "compiling kernels for this scene, first use: about "), other.stderr
    compile_ms = [float(line.split()[2]) for line in other.stdout.splitlines()
                  if line.startswith("time compile:")]
    assert compile_ms and compile_ms[0] > 100
    stages = {line.split(":")[0]: float(line.split()[-2]) for line in other.stdout.splitlines()
              if line.startswith("time ")}
    # The stages' times no longer hold the compile time they contained.
    assert stages["time raster and shade"] < compile_ms[0]


def test_the_packages_bytecode_is_written(tmp_path, monkeypatch):
    """Where imports write no bytecode (PYTHONDONTWRITEBYTECODE), `scanline compile`
    does, for every module of the package (here under a prefix, not in the tree)."""
    import importlib.util
    from pathlib import Path

    from renderer import pipeline
    from renderer.cli import compile as compile_cli, main

    monkeypatch.setattr(sys, "pycache_prefix", str(tmp_path))
    modules = compile_cli.write_bytecode()
    assert modules > 50
    for module in (pipeline, main, compile_cli):
        pyc = Path(importlib.util.cache_from_source(module.__file__))
        assert tmp_path in pyc.parents and pyc.is_file(), pyc


def test_a_bad_scene_is_one_line_and_status_2(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("camera: {fov: 270}\nobjects: [{primitive: {type: cube}}]\n")
    for path, words in ((bad, "camera.fov"), (tmp_path / "missing.yaml", "missing.yaml")):
        done = scanline("compile", SCENE, path, cache=tmp_path / "cache")
        lines = done.stderr.strip().splitlines()
        assert done.returncode == 2 and len(lines) == 1, done.stderr
        assert lines[0].startswith("error: ") and words in lines[0]
        assert done.stdout == ""
    assert not any((tmp_path / "cache").rglob("*.nbc"))


def test_the_variant_with_the_most_features_compiles_first():
    """Its raster kernel's stages (compiled beside the shared kernels) are most of what
    the other variants share; compiled later, side by side, they would compile twice."""
    from renderer import variants
    from renderer.cli.compile import compile_order

    plain = variants.Variant(True, False, False, False, True, True)
    textured = plain._replace(has_pixel=True, textured=True, need_lod=True, image_maps=True)
    mapped = textured._replace(has_normal_map=True, need_tangent=True)
    groups = {plain: ["a.yaml"], mapped: ["c.yaml"], textured: ["b.yaml"]}
    assert compile_order(groups) == [mapped, textured, plain]
    same = plain._replace(zbuffer=False, perspective_correct=False)
    assert compile_order({plain: ["a"], same._replace(has_const=False): ["b"]})[0] == plain
