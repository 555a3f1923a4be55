"""Hostile input: every scene file, however made, loads or fails with one line (exit 2),
in bounded time and memory. The hostile files are built here, at run time, small."""
import os
import time
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from renderer.cli.main import main
from renderer.errors import SceneError
from renderer.scene import accepted_keys, load_scene
from renderer.scene.loading import MAX_DEPTH, MAX_EXPANDED_NODES, MAX_SCENE_BYTES

SPHERE = "objects:\n  - primitive: {type: sphere}\n"


def one_line_error(tmp_path, text, *args):
    """Run `scanline validate` on ``text`` (or a path): (exit code, the one line)."""
    if isinstance(text, (str, bytes)):
        path = tmp_path / "hostile.yaml"
        path.write_bytes(text.encode() if isinstance(text, str) else text)
    else:
        path = text
    start = time.monotonic()
    result = CliRunner().invoke(main, ["validate", str(path), *args])
    assert time.monotonic() - start < 10, "took too long"
    lines = result.output.strip().splitlines()
    assert result.exit_code == 2, result.output[:500]
    assert len(lines) == 1 and lines[0].startswith("error: "), result.output[:500]
    assert len(lines[0]) < 400
    return lines[0]


def test_alias_expansion_is_capped_before_it_is_built(tmp_path):
    # objects: a list whose items are aliases of aliases, 10^9 spheres once expanded, in
    # a file of 600 bytes: refused from the graph, never built or formatted.
    levels = ", ".join(f"&a{k} [{', '.join([f'*a{k - 1}'] * 10)}]" for k in range(1, 10))
    text = f"render: {{samples: 1}}\nobjects: [&a0 {{primitive: {{type: sphere}}}}, {levels}]\n"
    assert len(text) < 700
    line = one_line_error(tmp_path, text)
    assert f"expand to more than {MAX_EXPANDED_NODES:,} values" in line
    assert "hostile.yaml: line 2" in line


def test_a_recursive_alias(tmp_path):
    line = one_line_error(tmp_path, "objects: &a [*a]\n")
    assert "recursive alias" in line


def test_deep_nesting(tmp_path):
    line = one_line_error(tmp_path, "objects: " + "[" * 500 + "]" * 500 + "\n")
    assert f"nested more than {MAX_DEPTH} levels deep" in line


def test_an_integer_of_5000_digits(tmp_path):
    line = one_line_error(tmp_path, "image: {width: " + "9" * 5000 + "}\n" + SPHERE)
    assert "a value of 5,000 characters" in line
    line = one_line_error(tmp_path, "image: {width: " + "9" * 4000 + "}\n" + SPHERE)
    assert "image.width: must be between 1 and 65536, got an integer of 4000 digits" in line


def test_only_regular_files_and_a_size_cap(tmp_path):
    line = one_line_error(tmp_path, Path("/dev/zero"))
    assert "not a regular file" in line
    big = tmp_path / "big.yaml"
    with open(big, "wb") as handle:
        handle.write(SPHERE.encode())
        handle.truncate(MAX_SCENE_BYTES + 1)
    line = one_line_error(tmp_path, big)
    assert "larger than 16 MB" in line
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    assert "not a regular file" in one_line_error(tmp_path, fifo)


def test_long_names_and_bytes_that_are_not_utf8(tmp_path):
    line = one_line_error(tmp_path, tmp_path / ("a" * 300 + ".yaml"))
    assert "File name too long" in line
    scene = tmp_path / "ok.yaml"
    scene.write_text(SPHERE)
    line = one_line_error(tmp_path, scene, "--set", "camera.fov=\udcff")
    assert "--set: not UTF-8 text" in line
    line = one_line_error(tmp_path, b"objects: [{primitive: {type: \xff\xfe}}]\n")
    assert "hostile.yaml" in line
    result = CliRunner().invoke(main, ["render", str(scene), "-o",
                                       str(tmp_path / ("b" * 300 + ".png"))])
    assert result.exit_code == 2 and "file name is longer than this folder allows" in result.output


def test_error_messages_cut_what_they_quote(tmp_path):
    # A shared list of 10^5 numbers a million times over is still quoted in a line.
    text = ("image: {background: &v [" + ", ".join(["1"] * 1000) + "]}\n" + SPHERE)
    line = one_line_error(tmp_path, text)
    assert "image.background" in line and line.endswith("...")


# ---------------------------------------------------------------------- fuzzing

_KEYS = sorted({key for keys in accepted_keys().values() for key in keys}
               | {"image", "camera", "lights", "materials", "objects", "render", "animation",
                  "type", "primitive", "material", "mesh", "procedural"})
_WORDS = st.sampled_from(_KEYS + ["sphere", "cube", "phong", "flat", "zbuffer", "x", ""])
_SCALARS = (st.integers(-10**6, 10**6) | st.floats(allow_nan=True, allow_infinity=True)
            | st.booleans() | st.none() | _WORDS | st.text(max_size=12))


def _values(children):
    shared = st.lists(children, min_size=1, max_size=3).flatmap(
        lambda items: st.integers(1, 6).map(lambda k: [items] * k))   # aliases once dumped
    return (st.lists(children, max_size=4)
            | st.dictionaries(_WORDS, children, max_size=5)
            | shared)


_TREES = st.recursive(_SCALARS, _values, max_leaves=40)
_SCENES = st.dictionaries(_WORDS, _TREES, max_size=7)


@settings(max_examples=300, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=_SCENES, mutate=st.integers(0, 3))
def test_fuzzed_scenes_load_or_fail_in_one_line(tmp_path, data, mutate):
    text = yaml.safe_dump(data, default_flow_style=bool(mutate & 1), sort_keys=False)
    if mutate & 2:   # and a broken tail: YAML that does not parse
        text = text[: len(text) // 2] + "\n  - [&x *y"
    path = tmp_path / "fuzz.yaml"
    path.write_text(text)
    try:
        scene = load_scene(path, warn=False)
    except SceneError as err:
        message = str(err)
        assert "\n" not in message and message.startswith(str(path)), message
        assert len(message) < 600
    else:
        assert scene.objects and scene.image.width >= 1


# ---------------------------------------------------------------------- sizes


def test_a_tessellation_too_large_for_memory_is_refused_before_building(tmp_path):
    line = one_line_error(tmp_path, "objects: [{primitive: {type: torus_knot, segments: "
                                    "100000, tube_segments: 1024}}]\n")
    assert "objects[0].primitive: 204,800,000 triangles: needs 52.4 GB" in line


def test_primitive_triangle_estimates_bound_what_is_built():
    from renderer.meshes import PRIMITIVES

    for kind, spec in PRIMITIVES.items():
        params = {name: p.default for name, p in spec.params.items()}
        for name in ("segments", "rings", "subdivisions", "tube_segments"):
            if name in params:
                params[name] = 37
        built = len(spec.build(**params).faces)
        assert built <= spec.triangles(**params) <= 1.1 * built + 12, kind


def _flat_png(path, side):
    from PIL import Image

    Image.new("RGB", (side, side), (200, 100, 50)).save(path)


def test_a_huge_texture_is_read_reduced_in_bounded_memory(tmp_path):
    """A 9000 x 9000 PNG (a few hundred kB) on a 64 x 48 render: read at 4500 x 4500, the
    whole render within 2 GB (it peaked at 11.2 GB when the texture was read whole)."""
    import subprocess
    import sys

    from renderer import textures

    _flat_png(tmp_path / "huge.png", 9000)
    assert textures.load_image(tmp_path / "huge.png").shape == (4500, 4500, 3)
    scene = tmp_path / "huge.yaml"
    scene.write_text("image: {width: 64, height: 48}\nobjects:\n  - primitive: {type: plane, size: 4}\n"
                     "    transform: {rotate: [90, 0, 0]}\n"
                     "    material: {shading: unlit, texture: {image: huge.png}}\n")
    probe = ("import resource, sys, renderer; from renderer import images; "
             "images.write_image(renderer.render(renderer.load_scene(sys.argv[1])), "
             "sys.argv[2]); print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")
    done = subprocess.run([sys.executable, "-c", probe, str(scene), str(tmp_path / "o.png")],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    peak_mb = int(done.stdout.split()[-1]) / 1024
    assert peak_mb < 2000, f"peak {peak_mb:.0f} MB"
    from renderer import images

    image = images.read_image(tmp_path / "o.png")
    # The texture's colour times the default diffuse 0.8, over a third of the image.
    assert (image == [160, 80, 40]).all(axis=2).mean() > 0.3


@pytest.mark.parametrize("node, where", [
    ("lights: [{type: directional, direction: [0, 0, -1], color: [1e308, 1, 1]}]", "lights[0].color"),
    ("materials: {m: {diffuse: [1, 1e308, 1]}}", "materials.m.diffuse"),
    ("materials: {m: {specular: 1e308}}", "materials.m.specular"),
])
def test_colours_whose_products_overflow_are_refused(tmp_path, node, where):
    """A light and a diffuse of 1e308 rendered black (inf times a zero term is NaN)."""
    line = one_line_error(tmp_path, node + "\n" + SPHERE)
    assert f"{where}: " in line and "at most 1e6" in line


@pytest.mark.parametrize("size", [1e3, 1e9, 1e18, 1e30])
def test_huge_but_finite_geometry_renders_right(size):
    """A triangle far larger than the view covers all of it: the guard-band clip puts new
    vertices exactly on its planes (at 1e18 their rounding once lost half the view)."""
    import tempfile

    import renderer
    from renderer.scene import scene_from_dict

    obj = f"v {-size!r} {-size!r} 0\nv {size!r} {-size!r} 0\nv 0 {size!r} 0\nf 1 2 3\n"
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "tri.obj").write_text(obj)
        scene = scene_from_dict({
            "image": {"width": 64, "height": 48}, "render": {"cull": "none"},
            "objects": [{"mesh": "tri.obj", "material": {"shading": "unlit",
                                                         "diffuse": [1, 0.5, 0.25]}}]},
            base_dir=tmp)
        image = renderer.render(scene)
    assert (image == [255, 128, 64]).all()


def test_a_mesh_file_too_large_for_memory_is_refused_before_reading(tmp_path, monkeypatch):
    from renderer import images

    mesh = tmp_path / "big.obj"
    mesh.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n" * 1000)    # 28 kB
    monkeypatch.setattr(images, "_available_memory", lambda: 100_000)  # 100 kB free
    line = one_line_error(tmp_path, "objects: [{mesh: big.obj}]\n")
    assert "objects[0].mesh: big.obj: reading this 32.0 kB file needs 1.0 MB" in line
    assert "this machine has 100.0 kB available" in line
    fifo = tmp_path / "pipe.obj"
    os.mkfifo(fifo)
    assert "objects[0].mesh: not a file: pipe.obj" in one_line_error(
        tmp_path, "objects: [{mesh: pipe.obj}]\n")
    from renderer import meshes
    from renderer.errors import MeshError

    with pytest.raises(MeshError, match="pipe.obj: not a regular file"):
        meshes.load_mesh(fifo)       # the API, without the loader's check, does not block
