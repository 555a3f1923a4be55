"""renderer.scene: the scene YAML contract (SCENE_FORMAT.md), its defaults, overrides and
the one-line error messages for bad input."""
import math
import pathlib
from types import SimpleNamespace

import numpy as np
import pytest

from renderer import meshes
from renderer.errors import MeshError, SceneError
from renderer.scene import (
    BumpMapSpec,
    Camera,
    ImageSpec,
    Material,
    NormalMapSpec,
    RenderSettings,
    TextureSpec,
    Transform,
    describe,
    load_scene,
    scene_from_dict,
)

TRIANGLE_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
TEXTURED_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n"
SPHERE = "objects:\n  - primitive: {type: sphere}\n"


def write(directory, name, text):
    path = pathlib.Path(directory) / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def png(directory, *names):
    """Tiny 2 x 2 RGB PNGs ``names`` in ``directory``."""
    from PIL import Image

    for name in names:
        path = pathlib.Path(directory) / name
        path.parent.mkdir(parents=True, exist_ok=True)
        Image.new("RGB", (2, 2), (128, 128, 255)).save(path)


def scene(tmp_path, text, overrides=()):
    return load_scene(write(tmp_path, "scene.yaml", text), overrides)


def error(tmp_path, text, overrides=()):
    """The message of the SceneError that loading ``text`` raises; always one line."""
    with pytest.raises(SceneError) as info:
        scene(tmp_path, text, overrides)
    message = str(info.value)
    assert "\n" not in message and "\r" not in message
    return message


def src(tmp_path):
    return str(tmp_path / "scene.yaml")


def vec(*values):
    return np.array(values, dtype=np.float64)


def assert_vec(actual, *expected):
    assert isinstance(actual, np.ndarray) and actual.dtype == np.float64
    assert actual.shape == (len(expected),)
    np.testing.assert_array_equal(actual, vec(*expected))


@pytest.fixture
def box(monkeypatch):
    """A test-only primitive in the real registry, with one parameter of each kind."""
    from renderer.params import Param  # the one parameter class of primitives and patterns
    built = []

    def build(**params):
        built.append(params)
        return meshes.Mesh(
            positions=np.eye(3), normals=np.tile([0.0, 0.0, 1.0], (3, 1)), uvs=None,
            faces=np.array([[0, 1, 2]], dtype=np.int32), name="testbox",
        )

    spec = SimpleNamespace(
        params={
            "size": Param(default=1.0, kind="float", min=0.0, max=10.0),
            "steps": Param(default=4, kind="int", min=1, max=None),
            "offset": Param(default=(0.0, 0.0, 0.0), kind="vec3", min=None, max=5.0),
        },
        build=build,
        triangles=lambda **params: 1,
    )
    monkeypatch.setitem(meshes.PRIMITIVES, "testbox", spec)
    return built


# --- defaults ---------------------------------------------------------------------


def test_every_default(tmp_path):
    s = scene(tmp_path, SPHERE)
    assert s.source == src(tmp_path)
    assert s.base_dir == tmp_path
    assert (s.image.width, s.image.height) == (640, 480)
    assert_vec(s.image.background, 0, 0, 0)
    c = s.camera
    assert c.projection == "perspective"
    assert_vec(c.eye, 0, 0, 5)
    assert_vec(c.target, 0, 0, 0)
    assert_vec(c.up, 0, 1, 0)
    assert (c.fov, c.height, c.near, c.far) == (60.0, 2.0, 0.1, 100.0)
    assert s.render == RenderSettings("zbuffer", "back", True, 1)
    assert s.materials == {}
    (obj,) = s.objects
    assert obj.key == "objects[0]"
    assert obj.mesh_path is None
    m = obj.material
    assert (m.name, m.shading, m.shininess, m.texture) == (None, "phong", 32.0, None)
    assert_vec(m.diffuse, 0.8, 0.8, 0.8)
    assert_vec(m.ambient, 0.8, 0.8, 0.8)
    assert_vec(m.specular, 0, 0, 0)
    assert_vec(obj.transform.translate, 0, 0, 0)
    assert_vec(obj.transform.rotate, 0, 0, 0)
    assert_vec(obj.transform.scale, 1, 1, 1)


def test_dataclass_defaults_match_the_contract():
    assert ImageSpec().width == 640 and Camera().fov == 60.0
    assert_vec(Material().ambient, 0.8, 0.8, 0.8)
    assert_vec(Transform().scale, 1, 1, 1)


def test_every_key_given(tmp_path):
    write(tmp_path, "tri.obj", TEXTURED_OBJ)
    png(tmp_path, "checker.png")  # the loader decodes every image it names
    s = scene(tmp_path, """
image: {width: 320, height: 200.0, background: [0.1, 0.2, 0.3]}
camera:
  projection: orthographic
  eye: [1, 2, 3]
  target: [0, 1, 0]
  up: [0, 0, 1]
  fov: 45
  height: 4
  near: 0.5
  far: 50
render: {visibility: painter, cull: none, perspective_correct: false, samples: 3}
objects:
  - mesh: tri.obj
    material:
      shading: flat
      diffuse: [1, 0, 0]
      ambient: [0, 1, 0]
      specular: [0.1, 0.2, 0.3]
      shininess: 8
      texture: {image: checker.png, filter: nearest, wrap: mirror, scale: [4, 2]}
    transform: {translate: [1, 2, 3], rotate: [0, 30, 0], scale: [1, 2, 3]}
""")
    assert (s.image.width, s.image.height) == (320, 200)
    assert isinstance(s.image.height, int)
    assert_vec(s.image.background, 0.1, 0.2, 0.3)
    c = s.camera
    assert c.projection == "orthographic"
    assert_vec(c.eye, 1, 2, 3)
    assert_vec(c.target, 0, 1, 0)
    assert_vec(c.up, 0, 0, 1)
    assert (c.fov, c.height, c.near, c.far) == (45.0, 4.0, 0.5, 50.0)
    assert s.render == RenderSettings("painter", "none", False, 3)
    (obj,) = s.objects
    m = obj.material
    assert (m.shading, m.shininess) == ("flat", 8.0)
    assert_vec(m.diffuse, 1, 0, 0)
    assert_vec(m.ambient, 0, 1, 0)
    assert_vec(m.specular, 0.1, 0.2, 0.3)
    t = m.texture
    assert (t.image, t.filter, t.wrap) == (tmp_path / "checker.png", "nearest", "mirror")
    assert_vec(t.scale, 4, 2)
    assert_vec(obj.transform.translate, 1, 2, 3)
    assert_vec(obj.transform.rotate, 0, 30, 0)
    assert_vec(obj.transform.scale, 1, 2, 3)


def test_texture_defaults_and_short_form(tmp_path):
    png(tmp_path, "t.png")
    s = scene(tmp_path, "objects:\n  - primitive: {type: sphere}\n    material: {texture: t.png}\n"
                        "  - primitive: {type: sphere}\n    material: {texture: {image: t.png}}\n")
    for obj in s.objects:
        t = obj.material.texture
        assert (t.image, t.filter, t.wrap) == (tmp_path / "t.png", "trilinear", "repeat")
        assert_vec(t.scale, 1, 1)


# --- materials --------------------------------------------------------------------


def test_named_and_inline_materials(tmp_path):
    s = scene(tmp_path, """
materials:
  shiny: {shading: gouraud, diffuse: [0.8, 0.2, 0.2], specular: 0.5, shininess: 64}
  unused: {shading: unlit}
objects:
  - {primitive: {type: sphere}, material: shiny}
  - {primitive: {type: sphere}, material: shiny}
  - {primitive: {type: sphere}, material: {shading: flat, diffuse: [0, 0, 1]}}
""")
    assert list(s.materials) == ["shiny", "unused"]
    shiny = s.materials["shiny"]
    assert (shiny.name, shiny.shading, shiny.shininess) == ("shiny", "gouraud", 64.0)
    assert s.materials["unused"].name == "unused"
    assert s.objects[0].material is shiny and s.objects[1].material is shiny
    inline = s.objects[2].material
    assert (inline.name, inline.shading) == (None, "flat")
    assert_vec(inline.diffuse, 0, 0, 1)


def test_ambient_defaults_to_diffuse(tmp_path):
    s = scene(tmp_path, """
objects:
  - {primitive: {type: sphere}, material: {diffuse: [0.2, 0.4, 0.6]}}
  - {primitive: {type: sphere}, material: {diffuse: [0.2, 0.4, 0.6], ambient: [0.1, 0, 0]}}
""")
    assert_vec(s.objects[0].material.ambient, 0.2, 0.4, 0.6)
    assert_vec(s.objects[1].material.ambient, 0.1, 0, 0)


def test_specular_scalar_is_broadcast(tmp_path):
    s = scene(tmp_path, """
objects:
  - {primitive: {type: sphere}, material: {specular: 0.5}}
  - {primitive: {type: sphere}, material: {specular: [0.1, 0.2, 0.3]}}
""")
    assert_vec(s.objects[0].material.specular, 0.5, 0.5, 0.5)
    assert_vec(s.objects[1].material.specular, 0.1, 0.2, 0.3)


def test_scale_scalar_is_broadcast(tmp_path):
    s = scene(tmp_path, "objects: [{primitive: {type: sphere}, transform: {scale: 2}}]")
    assert_vec(s.objects[0].transform.scale, 2, 2, 2)


# --- lights -----------------------------------------------------------------------


def test_headlight_without_lights_key(tmp_path):
    s = scene(tmp_path, SPHERE)
    assert s.lights_given is False
    ambient, directional = s.lights
    assert ambient.type == "ambient" and ambient.direction is None
    assert_vec(ambient.color, 0.1, 0.1, 0.1)
    assert directional.type == "directional"
    assert_vec(directional.color, 0.9, 0.9, 0.9)
    assert_vec(directional.direction, 0, 0, -5)


def test_headlight_follows_the_overridden_camera(tmp_path):
    s = scene(tmp_path, "camera: {target: [1, 0, 0]}\n" + SPHERE, ["camera.eye=[1, 5, 5]"])
    assert_vec(s.lights[1].direction, 0, -5, -5)


def test_empty_lights_means_no_light(tmp_path):
    s = scene(tmp_path, "lights: []\n" + SPHERE)
    assert s.lights == [] and s.lights_given is True
    assert "no lights: lit materials render black" in describe(s)


def test_each_light_type_with_defaults(tmp_path):
    s = scene(tmp_path, """
lights:
  - {type: ambient}
  - {type: directional, direction: [-1, -1, -1], color: [0.5, 0.5, 0.5]}
  - {type: point, position: [2, 4, 3]}
  - {type: point, position: [0, 1, 0], attenuation: [1, 0.1, 0.01]}
""" + SPHERE)
    assert s.lights_given is True
    ambient, directional, point, attenuated = s.lights
    assert [light.type for light in s.lights] == ["ambient", "directional", "point", "point"]
    assert_vec(ambient.color, 1, 1, 1)
    assert_vec(directional.direction, -1, -1, -1)
    assert_vec(directional.color, 0.5, 0.5, 0.5)
    assert directional.position is None
    assert_vec(point.position, 2, 4, 3)
    assert point.direction is None
    assert_vec(point.attenuation, 1, 0, 0)
    assert_vec(attenuated.attenuation, 1, 0.1, 0.01)


# --- meshes, primitives and paths -------------------------------------------------


def test_paths_are_relative_to_the_scene_file(tmp_path, monkeypatch):
    folder = tmp_path / "scenes"
    write(folder, "meshes/tri.obj", TEXTURED_OBJ)
    png(folder, "textures/t.png")
    write(folder, "scene.yaml",
          "objects: [{mesh: meshes/tri.obj, material: {texture: textures/t.png}}]")
    monkeypatch.chdir(tmp_path)
    s = load_scene("scenes/scene.yaml")
    assert s.source == str(pathlib.Path("scenes/scene.yaml"))
    (obj,) = s.objects
    assert obj.mesh_path.resolve() == (folder / "meshes/tri.obj").resolve()
    assert obj.material.texture.image.resolve() == (folder / "textures/t.png").resolve()
    assert obj.primitive is None
    assert isinstance(obj.mesh, meshes.Mesh) and len(obj.mesh.faces) == 1


def test_scene_from_dict_resolves_against_base_dir(tmp_path):
    write(tmp_path, "tri.obj", TRIANGLE_OBJ)
    s = scene_from_dict({"objects": [{"mesh": "tri.obj"}]}, source="mem", base_dir=tmp_path)
    assert s.source == "mem" and s.objects[0].mesh_path == tmp_path / "tri.obj"


def test_each_obj_file_is_loaded_once(tmp_path, monkeypatch):
    write(tmp_path, "tri.obj", TRIANGLE_OBJ)
    calls = []
    real = meshes.load_obj

    def counting(path):
        calls.append(path)
        return real(path)

    monkeypatch.setattr(meshes, "load_obj", counting)
    s = scene(tmp_path, "objects: [{mesh: tri.obj}, {mesh: ./tri.obj}, {mesh: tri.obj}]")
    assert len(calls) == 1
    assert s.objects[0].mesh is s.objects[2].mesh


def test_mesh_error_names_the_object(tmp_path, monkeypatch):
    write(tmp_path, "tri.obj", TRIANGLE_OBJ)

    def broken(path):
        raise MeshError(f"{path.name}: no faces")

    monkeypatch.setattr(meshes, "load_obj", broken)
    assert error(tmp_path, "objects: [{primitive: {type: sphere}}, {mesh: tri.obj}]") == (
        f"{src(tmp_path)}: objects[1].mesh: tri.obj: no faces")


def test_real_primitive_gets_its_defaults(tmp_path):
    s = scene(tmp_path, SPHERE)
    spec = meshes.PRIMITIVES["sphere"]
    kind, params = s.objects[0].primitive
    assert kind == "sphere"
    assert set(params) == set(spec.params)
    for name, param in spec.params.items():
        assert np.array_equal(params[name], param.default)
    assert isinstance(s.objects[0].mesh, meshes.Mesh) and len(s.objects[0].mesh.faces) > 0


def test_primitive_parameters_are_checked_and_filled(tmp_path, box):
    s = scene(tmp_path, "objects: [{primitive: {type: testbox, size: 2, offset: [1, 2, 3]}}]")
    kind, params = s.objects[0].primitive
    assert kind == "testbox"
    assert params["size"] == 2.0 and isinstance(params["size"], float)
    assert params["steps"] == 4
    assert_vec(params["offset"], 1, 2, 3)
    assert box == [params]
    kind, params = scene(tmp_path, "objects: [{primitive: {type: testbox}}]").objects[0].primitive
    assert params["size"] == 1.0 and params["steps"] == 4
    assert_vec(params["offset"], 0, 0, 0)


@pytest.mark.parametrize("given, message", [
    ("size: 11", "objects[0].primitive.size: must be between 0.0 and 10.0, got 11"),
    ("size: -1", "objects[0].primitive.size: must be between 0.0 and 10.0, got -1"),
    ("steps: 0", "objects[0].primitive.steps: must be >= 1, got 0"),
    ("steps: 1.5", "objects[0].primitive.steps: expected an integer, got 1.5"),
    ("offset: [0, 6, 0]", "objects[0].primitive.offset: components must be <= 5.0, got [0, 6, 0]"),
    ("sise: 1", "objects[0].primitive.sise: unknown key; did you mean 'size'?"),
    ("colour: 1", "objects[0].primitive.colour: unknown key; a testbox primitive takes type, size, steps, offset"),
])
def test_bad_primitive_parameter(tmp_path, box, given, message):
    text = f"objects: [{{primitive: {{type: testbox, {given}}}}}]"
    assert error(tmp_path, text) == f"{src(tmp_path)}: {message}"


def test_unknown_primitive(tmp_path):
    known = ", ".join(sorted(meshes.PRIMITIVES))
    assert error(tmp_path, "objects: [{primitive: {type: zzqqx}}]") == (
        f"{src(tmp_path)}: objects[0].primitive.type: unknown primitive 'zzqqx'; known types: {known}")


def test_misspelt_primitive_gets_a_suggestion(tmp_path):
    message = error(tmp_path, "objects: [{primitive: {type: sphree}}]")
    assert message.startswith(
        f"{src(tmp_path)}: objects[0].primitive.type: unknown primitive 'sphree'; did you mean 'sphere'? known types: ")


def test_missing_mesh_file(tmp_path):
    write(tmp_path, "tri.obj", TRIANGLE_OBJ)
    assert error(tmp_path, "objects: [{mesh: tri.obj}, {mesh: meshes/x.obj}]") == (
        f"{src(tmp_path)}: objects[1].mesh: file not found: meshes/x.obj")


def test_missing_texture_file(tmp_path):
    assert error(tmp_path, "objects: [{primitive: {type: sphere}, material: {texture: {image: t.png}}}]") == (
        f"{src(tmp_path)}: objects[0].material.texture.image: file not found: t.png")


def test_mesh_and_primitive_are_exclusive(tmp_path):
    write(tmp_path, "tri.obj", TRIANGLE_OBJ)
    prefix = f"{src(tmp_path)}: objects[0]: needs exactly one of 'mesh' (a mesh file) or 'primitive', got "
    assert error(tmp_path, "objects: [{mesh: tri.obj, primitive: {type: sphere}}]") == prefix + "both"
    assert error(tmp_path, "objects: [{material: {}}]") == prefix + "neither"


# --- overrides --------------------------------------------------------------------


def test_override_forms(tmp_path):
    s = scene(tmp_path, "camera: {fov: 30}\n" + SPHERE, [
        "camera.fov=45",
        "objects[0].material.diffuse=[1,0,0]",
        "render.samples=2",
        "image.background = [0, 0.5, 1]",
        "lights=[]",
    ])
    assert s.camera.fov == 45.0
    assert_vec(s.objects[0].material.diffuse, 1, 0, 0)
    assert_vec(s.objects[0].material.ambient, 1, 0, 0)
    assert s.render.samples == 2
    assert_vec(s.image.background, 0, 0.5, 1)
    assert s.lights == [] and s.lights_given


def test_override_replaces_a_list_item_and_later_wins(tmp_path):
    s = scene(tmp_path, SPHERE + "  - primitive: {type: sphere}\n", [
        "objects[1]={primitive: {type: sphere}, material: {shading: unlit}}",
        "camera.fov=10", "camera.fov=20",
    ])
    assert s.objects[1].material.shading == "unlit" and s.camera.fov == 20.0


def test_overrides_are_validated_like_the_file(tmp_path):
    assert error(tmp_path, SPHERE, ["camera.fov=270"]) == (
        f"{src(tmp_path)}: camera.fov: must be between 0 and 180, got 270")
    assert error(tmp_path, SPHERE, ["objects[0].materal={}"]) == (
        f"{src(tmp_path)}: objects[0].materal: unknown key; did you mean 'material'?")


def test_overrides_do_not_modify_the_callers_data(tmp_path):
    data = {"camera": {"fov": 30}, "objects": [{"primitive": {"type": "sphere"}}]}
    s = scene_from_dict(data, overrides=["camera.fov=45", "objects[0].material.shading=flat"])
    assert s.camera.fov == 45.0 and s.objects[0].material.shading == "flat"
    assert data == {"camera": {"fov": 30}, "objects": [{"primitive": {"type": "sphere"}}]}


@pytest.mark.parametrize("override, message", [
    ("objects[3].mesh=x.obj", "--set: objects[3].mesh: index 3 out of range: objects has 1 entry"),
    ("lights[0].color=[1,1,1]", "--set: lights[0].color: index 0 out of range: lights has 0 entries"),
    ("camera.fov.x=1", "--set: camera.fov.x: camera.fov is 30, not a mapping"),
    ("camera[0]=1", "--set: camera[0]: camera is {'fov': 30}, not a list"),
    ("objects[0].material.diffuse=[1,0,0]",
     "--set: objects[0].material.diffuse: objects[0].material is 'shiny', not a mapping"),
    ("camera.fov", "--set: camera.fov: expected key.path=value, e.g. camera.fov=45"),
    ("camera..fov=1", "--set: camera..fov: not a key path; expected names and [index] joined by dots, "
                      "e.g. objects[0].material.diffuse"),
    ("objects[x].mesh=a", "--set: objects[x].mesh: not a key path; expected names and [index] joined by dots, "
                          "e.g. objects[0].material.diffuse"),
    ("camera.eye=[1, 2", "--set: camera.eye: cannot parse the value: did not find expected ',' or ']'"),
])
def test_bad_override(tmp_path, override, message):
    text = "camera: {fov: 30}\nmaterials: {shiny: {}}\nobjects: [{primitive: {type: sphere}, material: shiny}]"
    got = error(tmp_path, text, [override])
    if "cannot parse" in message:  # the C and the pure-Python YAML parsers word it differently
        assert got.startswith("--set: camera.eye: cannot parse the value: ")
    else:
        assert got == message


# --- bad input: the file ----------------------------------------------------------


def test_yaml_syntax_error_names_the_line(tmp_path):
    message = error(tmp_path, "camera:\n  fov: 45\n  near: a: b\n" + SPHERE)
    assert message in (
        f"{src(tmp_path)}: line 3: mapping values are not allowed in this context",  # C parser
        f"{src(tmp_path)}: line 3: mapping values are not allowed here",  # pure Python
    )


def test_duplicate_key_is_an_error(tmp_path):
    assert error(tmp_path, "camera: {fov: 30}\ncamera: {fov: 40}\n" + SPHERE) == (
        f"{src(tmp_path)}: line 2: duplicate key 'camera'")


def test_file_errors(tmp_path):
    assert error(tmp_path, "") == f"{src(tmp_path)}: empty scene; a scene needs at least 'objects'"
    assert error(tmp_path, "# only a comment\n") == f"{src(tmp_path)}: empty scene; a scene needs at least 'objects'"
    assert error(tmp_path, "- 1\n- 2\n") == f"{src(tmp_path)}: expected a mapping of scene keys, got [1, 2]"
    with pytest.raises(SceneError) as info:
        load_scene(tmp_path / "absent.yaml")
    assert str(info.value) == f"{tmp_path / 'absent.yaml'}: file not found"


def test_objects_are_required_and_non_empty(tmp_path):
    assert error(tmp_path, "objects: []") == (
        f"{src(tmp_path)}: objects: must be a non-empty list; a scene needs at least one object")
    assert error(tmp_path, "camera: {fov: 30}") == (
        f"{src(tmp_path)}: objects: required key is missing; a scene needs at least one object")
    assert error(tmp_path, "objects: {mesh: a.obj}") == (
        f"{src(tmp_path)}: objects: expected a list of objects, got {{'mesh': 'a.obj'}}")


# --- bad input: values ------------------------------------------------------------


def test_fov_out_of_range_verbatim(tmp_path):
    assert error(tmp_path, "camera: {fov: 270}\n" + SPHERE) == (
        f"{src(tmp_path)}: camera.fov: must be between 0 and 180, got 270")


def test_unknown_key_with_suggestion(tmp_path):
    text = "objects:\n  - primitive: {type: sphere}\n  - primitive: {type: sphere}\n" \
           "  - {primitive: {type: sphere}, materal: {}}\n"
    assert error(tmp_path, text) == f"{src(tmp_path)}: objects[2].materal: unknown key; did you mean 'material'?"


def test_unknown_key_without_suggestion(tmp_path):
    assert error(tmp_path, "xyzzy: 1\n" + SPHERE) == (
        f"{src(tmp_path)}: xyzzy: unknown key; expected one of image, camera, lights, materials, objects, render, animation")


@pytest.mark.parametrize("text, message", [
    ("camera: {fov: wide}", "camera.fov: expected a number, got 'wide'"),
    ("camera: {fov: .nan}", "camera.fov: must be finite, got nan"),
    ("camera: {fov: 0}", "camera.fov: must be between 0 and 180, got 0"),
    ("camera: {fov: 180}", "camera.fov: must be between 0 and 180, got 180"),
    ("camera: {projection: fisheye}", "camera.projection: must be one of perspective, orthographic, opencv, got 'fisheye'"),
    ("camera: {height: 0}", "camera.height: must be > 0, got 0"),
    ("camera: {near: 0}", "camera.near: must be > 0, got 0"),
    ("camera: {near: 5, far: 5}", "camera.far: must be greater than near (5), got 5"),
    ("camera: {far: 0.05}", "camera.far: must be greater than near (0.1), got 0.05"),
    ("camera: {eye: [1, 2, 3], target: [1, 2, 3]}", "camera.target: must differ from eye, got [1, 2, 3]"),
    ("camera: {up: [0, 0, 2]}",
     "camera.up: must not be parallel to the view direction (target - eye = [0, 0, -5]), got [0, 0, 2]"),
    ("camera: {up: [0, 0, 0]}", "camera.up: must be non-zero, got [0, 0, 0]"),
    ("camera: {eye: [.inf, 0, 0]}", "camera.eye: must be finite, got [inf, 0, 0]"),
    ("camera: {eye: [0, 0]}", "camera.eye: expected a list of 3 numbers, got [0, 0]"),
    ("camera: {eye: [0, 0, true]}", "camera.eye: expected a list of 3 numbers, got [0, 0, true]"),
    ("camera: null", "camera: expected a mapping, got null"),
    ("image: {width: 0}", "image.width: must be between 1 and 65536, got 0"),
    ("image: {height: 65537}", "image.height: must be between 1 and 65536, got 65537"),
    ("image: {width: 2.5}", "image.width: expected an integer, got 2.5"),
    ("image: {width: true}", "image.width: expected an integer, got true"),
    ("image: {background: [-0.1, 0, 0]}", "image.background: components must be >= 0, got [-0.1, 0, 0]"),
    ("render: {cull: both}", "render.cull: must be one of back, front, none, got 'both'"),
    ("render: {visibility: raytrace}", "render.visibility: must be one of zbuffer, painter, got 'raytrace'"),
    ("render: {samples: 17}", "render.samples: must be between 1 and 16, got 17"),
    ("render: {samples: 0}", "render.samples: must be between 1 and 16, got 0"),
    ("render: {perspective_correct: 1}", "render.perspective_correct: expected true or false, got 1"),
    ("render: {perspective_corect: true}", "render.perspective_corect: unknown key; did you mean 'perspective_correct'?"),
    ("lights: [{color: [1, 1, 1]}]", "lights[0].type: required key is missing; one of ambient, directional, point"),
    ("lights: [{type: spot}]", "lights[0].type: must be one of ambient, directional, point, got 'spot'"),
    ("lights: [{type: ambient, direction: [0, 0, 1]}]",
     "lights[0].direction: unknown key; an ambient light takes type, color"),
    ("lights: [{type: directional}]",
     "lights[0].direction: required key is missing; a directional light needs a direction"),
    ("lights: [{type: directional, direction: [0, 0, 0]}]", "lights[0].direction: must be non-zero, got [0, 0, 0]"),
    ("lights: [{type: point}]", "lights[0].position: required key is missing; a point light needs a position"),
    ("lights: [{type: point, position: [0, 1, 0], attenuation: [0, 0, 0]}]",
     "lights[0].attenuation: must not be all zero, got [0, 0, 0]"),
    ("lights: [{type: point, position: [0, 1, 0], attenuation: [1, -1, 0]}]",
     "lights[0].attenuation: components must be >= 0, got [1, -1, 0]"),
    ("lights: [{type: point, position: [0, 1, 0], direction: [0, 0, 1]}]",
     "lights[0].direction: unknown key; a point light takes type, color, position, attenuation, shadow"),
    ("lights: {type: ambient}", "lights: expected a list of lights, got {'type': 'ambient'}"),
    ("materials: {m: {shading: toon}}",
     "materials.m.shading: must be one of unlit, flat, gouraud, phong, phong_map, matcap, got 'toon'"),
    ("materials: {m: {shininess: -1}}", "materials.m.shininess: must be >= 0, got -1"),
    ("materials: {m: {specular: -0.5}}", "materials.m.specular: must be >= 0, got -0.5"),
    ("materials: {m: {diffuse: [1, 0, -1]}}", "materials.m.diffuse: components must be >= 0, got [1, 0, -1]"),
    ("materials: [shiny]", "materials: expected a mapping of material names to materials, got ['shiny']"),
])
def test_bad_value(tmp_path, text, message):
    assert error(tmp_path, text + "\n" + SPHERE) == f"{src(tmp_path)}: {message}"


@pytest.mark.parametrize("transform, message", [
    ("{translate: [.nan, 0, 0]}", "objects[0].transform.translate: must be finite, got [nan, 0, 0]"),
    ("{rotate: [0, -.inf, 0]}", "objects[0].transform.rotate: must be finite, got [0, -inf, 0]"),
    ("{scale: .inf}", "objects[0].transform.scale: must be finite, got inf"),
    ("{scale: 0}", "objects[0].transform.scale: must be non-zero, got 0"),
    ("{scale: [1, 0, 1]}", "objects[0].transform.scale: components must be non-zero, got [1, 0, 1]"),
    ("{rotate: 30}", "objects[0].transform.rotate: expected a list of 3 numbers, got 30"),
    ("{move: [1, 0, 0]}", "objects[0].transform.move: unknown key; expected one of translate, rotate, scale"),
])
def test_bad_transform(tmp_path, transform, message):
    text = f"objects: [{{primitive: {{type: sphere}}, transform: {transform}}}]"
    assert error(tmp_path, text) == f"{src(tmp_path)}: {message}"


def test_unknown_material_name(tmp_path):
    base = "objects: [{primitive: {type: sphere}, material: shinny}]\n"
    assert error(tmp_path, base + "materials: {shiny: {}, matte: {}}") == (
        f"{src(tmp_path)}: objects[0].material: unknown material 'shinny'; "
        "did you mean 'shiny'? known materials: shiny, matte")
    assert error(tmp_path, base + "materials: {matte: {}}") == (
        f"{src(tmp_path)}: objects[0].material: unknown material 'shinny'; known materials: matte")
    assert error(tmp_path, base) == (
        f"{src(tmp_path)}: objects[0].material: unknown material 'shinny'; the scene defines no materials")


def test_integral_float_is_an_integer(tmp_path):
    s = scene(tmp_path, "image: {width: 100.0}\nrender: {samples: 2.0}\n" + SPHERE)
    assert s.image.width == 100 and type(s.image.width) is int
    assert s.render.samples == 2 and type(s.render.samples) is int


def test_large_values_stay_one_line(tmp_path):
    message = error(tmp_path, "camera: {fov: \"" + "x\\n" * 200 + "\"}\n" + SPHERE)
    assert message.startswith(f"{src(tmp_path)}: camera.fov: expected a number, got 'x\\nx")
    assert message.endswith("...") and len(message) < len(src(tmp_path)) + 120


# --- describe ---------------------------------------------------------------------


def test_describe(tmp_path):
    write(tmp_path, "meshes/tri.obj", TRIANGLE_OBJ)
    png(tmp_path, "t.png")
    s = scene(tmp_path, """
lights: [{type: ambient}, {type: point, position: [0, 1, 0]}, {type: point, position: [1, 1, 0]}]
materials: {shiny: {shading: gouraud}}
render: {samples: 2}
objects:
  - {mesh: meshes/tri.obj, material: shiny}
  - {primitive: {type: sphere}, material: {shading: unlit, texture: t.png}}
""")
    triangles = len(s.objects[1].mesh.faces)
    assert describe(s) == [
        "image: 640 x 480",
        "camera: perspective, fov 60 degrees",
        "lights: 1 ambient, 2 point",
        "objects[0]: mesh meshes/tri.obj, 1 triangle, gouraud shading (material shiny), no texture",
        f"objects[1]: primitive sphere, {triangles} triangles, unlit shading, texture t.png (trilinear, repeat)",
        "render: zbuffer, cull back, perspective-correct, 2x2 samples per pixel",
    ]


def test_describe_headlight_and_orthographic(tmp_path):
    lines = describe(scene(tmp_path, "camera: {projection: orthographic, height: 3}\n" + SPHERE))
    assert lines[1] == "camera: orthographic, height 3"
    assert lines[2] == "lights: headlight (1 ambient, 1 directional)"


def test_validated_numbers_are_finite_floats(tmp_path):
    s = scene(tmp_path, "camera: {fov: 45, near: 1, far: 10}\n" + SPHERE)
    assert all(isinstance(x, float) and math.isfinite(x) for x in (s.camera.fov, s.camera.near, s.camera.far))


def test_exponent_numbers_without_a_dot_are_numbers(tmp_path):
    """YAML 1.1 would read 1e-3 as text; scenes read it as the number YAML 1.2 means."""
    loaded = scene(tmp_path, "camera: {near: 1e-3, far: 1e6}\nobjects:\n"
                   "  - primitive: {type: sphere}\n")
    assert loaded.camera.near == 1e-3
    assert loaded.camera.far == 1e6


# --- material maps and shading modes (extensions) ---------------------------------


MAPS = ("t.png", "s.png", "n.png", "h.png", "m.png")


def material_scene(tmp_path, material, overrides=()):
    """A scene of one sphere with the inline material ``material`` (YAML flow text)."""
    png(tmp_path, *MAPS)
    return scene(tmp_path, f"objects: [{{primitive: {{type: sphere}}, material: {material}}}]",
                 overrides).objects[0].material


def material_error(tmp_path, material):
    png(tmp_path, *MAPS)
    message = error(tmp_path, f"materials: {{m: {material}}}\n" + SPHERE)
    prefix = f"{src(tmp_path)}: "
    assert message.startswith(prefix)
    return message[len(prefix):]


def assert_texture(texture, image, filter, wrap, *scale):
    assert isinstance(texture, TextureSpec)
    assert (texture.image, texture.filter, texture.wrap) == (image, filter, wrap)
    assert_vec(texture.scale, *scale)


def test_new_material_fields_default_to_none():
    m = Material()
    assert (m.specular_map, m.normal_map, m.bump_map, m.matcap) == (None, None, None, None)
    assert m.phong_map_size == 256


def test_a_material_without_maps(tmp_path):
    m = material_scene(tmp_path, "{}")
    assert (m.texture, m.specular_map, m.normal_map, m.bump_map, m.matcap) == (None,) * 5
    assert m.phong_map_size == 256 and m.shading == "phong"


def test_specular_map_short_and_long_forms(tmp_path):
    m = material_scene(tmp_path, "{specular: 0.5, specular_map: s.png}")
    assert_texture(m.specular_map, tmp_path / "s.png", "trilinear", "repeat", 1, 1)
    assert_vec(m.specular, 0.5, 0.5, 0.5)
    m = material_scene(tmp_path, "{specular_map: {image: s.png, filter: nearest, wrap: clamp, scale: 2}}")
    assert_texture(m.specular_map, tmp_path / "s.png", "nearest", "clamp", 2, 2)
    assert material_scene(tmp_path, "{specular_map: null}").specular_map is None


def test_normal_map_short_and_long_forms(tmp_path):
    m = material_scene(tmp_path, "{normal_map: n.png}")
    assert isinstance(m.normal_map, NormalMapSpec) and m.normal_map.space == "tangent"
    assert_texture(m.normal_map.texture, tmp_path / "n.png", "bilinear", "repeat", 1, 1)
    m = material_scene(tmp_path, "{normal_map: {image: n.png}}")
    assert m.normal_map.space == "tangent"
    assert_texture(m.normal_map.texture, tmp_path / "n.png", "bilinear", "repeat", 1, 1)
    m = material_scene(tmp_path, "{normal_map: {image: n.png, space: object, filter: trilinear, "
                                 "wrap: mirror, scale: [2, 3]}}")
    assert m.normal_map.space == "object"
    assert_texture(m.normal_map.texture, tmp_path / "n.png", "trilinear", "mirror", 2, 3)
    assert m.bump_map is None


def test_bump_map_short_and_long_forms(tmp_path):
    m = material_scene(tmp_path, "{bump_map: h.png}")
    assert isinstance(m.bump_map, BumpMapSpec) and m.bump_map.strength == 1.0
    assert_texture(m.bump_map.texture, tmp_path / "h.png", "bilinear", "repeat", 1, 1)
    m = material_scene(tmp_path, "{bump_map: {image: h.png, strength: 2, filter: bilinear, wrap: clamp, scale: 4}}")
    assert m.bump_map.strength == 2.0 and isinstance(m.bump_map.strength, float)
    assert_texture(m.bump_map.texture, tmp_path / "h.png", "bilinear", "clamp", 4, 4)
    assert material_scene(tmp_path, "{bump_map: {image: h.png, strength: 0}}").bump_map.strength == 0.0
    assert m.normal_map is None


def test_bump_map_filter_other_than_bilinear_is_an_error(tmp_path):
    with pytest.raises(SceneError) as err:
        material_scene(tmp_path, "{bump_map: {image: h.png, filter: nearest}}")
    assert str(err.value).endswith("material.bump_map.filter: a bump map is sampled bilinear "
                                   "(its gradient needs continuous heights), got 'nearest'")


def test_matcap_takes_only_an_image(tmp_path):
    with pytest.raises(SceneError) as err:
        material_scene(tmp_path, "{shading: matcap, matcap: {image: m.png, wrap: repeat}}")
    assert str(err.value).endswith("material.matcap.wrap: a matcap takes only an image: it "
                                   "is sampled bilinear with clamping at the view-space normal")


def test_a_null_normal_map_does_not_conflict_with_a_bump_map(tmp_path):
    m = material_scene(tmp_path, "{normal_map: null, bump_map: h.png}")
    assert m.normal_map is None and m.bump_map is not None


def test_phong_map_shading(tmp_path):
    m = material_scene(tmp_path, "{shading: phong_map}")
    assert (m.shading, m.phong_map_size) == ("phong_map", 256)
    m = material_scene(tmp_path, "{shading: phong_map, phong_map_size: 512.0}")
    assert m.phong_map_size == 512 and type(m.phong_map_size) is int
    assert material_scene(tmp_path, "{shading: phong_map, phong_map_size: 16}").phong_map_size == 16
    assert material_scene(tmp_path, "{shading: phong_map, phong_map_size: 4096}").phong_map_size == 4096


def test_matcap_shading(tmp_path):
    m = material_scene(tmp_path, "{shading: matcap, matcap: m.png}")
    assert m.shading == "matcap"
    assert_texture(m.matcap, tmp_path / "m.png", "bilinear", "clamp", 1, 1)  # as sampled
    m = material_scene(tmp_path, "{shading: matcap, matcap: {image: m.png}}")
    assert_texture(m.matcap, tmp_path / "m.png", "bilinear", "clamp", 1, 1)
    assert material_scene(tmp_path, "{matcap: null}").matcap is None


def test_a_texture_diffuse_is_the_texture(tmp_path):
    for form in ("t.png", "{image: t.png}"):
        m = material_scene(tmp_path, f"{{diffuse: {form}}}")
        assert_texture(m.texture, tmp_path / "t.png", "trilinear", "repeat", 1, 1)
        assert_vec(m.diffuse, 1, 1, 1)
        assert_vec(m.ambient, 1, 1, 1)  # ambient defaults to diffuse: the texture multiplies both
    m = material_scene(tmp_path, "{diffuse: {image: t.png, filter: nearest, scale: 3}, ambient: [0.1, 0, 0]}")
    assert_texture(m.texture, tmp_path / "t.png", "nearest", "repeat", 3, 3)
    assert_vec(m.ambient, 0.1, 0, 0)


def test_a_texture_specular_is_the_specular_map(tmp_path):
    for form in ("s.png", "{image: s.png}"):
        m = material_scene(tmp_path, f"{{specular: {form}, shininess: 8}}")
        assert_texture(m.specular_map, tmp_path / "s.png", "trilinear", "repeat", 1, 1)
        assert_vec(m.specular, 1, 1, 1)
        assert m.texture is None


def test_a_texture_diffuse_by_override(tmp_path):
    m = material_scene(tmp_path, "{diffuse: [1, 0, 0]}", ["objects[0].material.diffuse=t.png"])
    assert m.texture.image == tmp_path / "t.png"
    assert_vec(m.diffuse, 1, 1, 1)


@pytest.mark.parametrize("material, message", [
    ("{diffuse: t.png, texture: t.png}",
     "materials.m.diffuse: a texture here and a texture key give the same map; give one of them"),
    ("{texture: {image: t.png}, diffuse: {image: t.png}}",
     "materials.m.diffuse: a texture here and a texture key give the same map; give one of them"),
    ("{specular: s.png, specular_map: s.png}",
     "materials.m.specular: a texture here and a specular_map key give the same map; give one of them"),
    ("{specular_map: s.png, specular: {image: s.png}}",
     "materials.m.specular: a texture here and a specular_map key give the same map; give one of them"),
    ("{ambient: t.png}", "materials.m.ambient: a texture here is not supported; "
                         "a texture on diffuse or 'texture' multiplies ambient too"),
    ("{ambient: {image: t.png}}", "materials.m.ambient: a texture here is not supported; "
                                  "a texture on diffuse or 'texture' multiplies ambient too"),
    ("{normal_map: n.png, bump_map: h.png}",
     "materials.m.bump_map: a material takes a normal_map or a bump_map, not both"),
    ("{bump_map: h.png, normal_map: {image: n.png}}",
     "materials.m.normal_map: a material takes a normal_map or a bump_map, not both"),
    ("{shading: matcap}", "materials.m.matcap: required when shading is matcap"),
    ("{shading: matcap, matcap: null}", "materials.m.matcap: required when shading is matcap"),
    ("{matcap: m.png}", "materials.m.matcap: only used when shading is matcap, got shading phong"),
    ("{shading: phong_map, matcap: m.png}",
     "materials.m.matcap: only used when shading is matcap, got shading phong_map"),
    ("{shading: matcap, matcap: missing.png}", "materials.m.matcap: file not found: missing.png"),
    ("{phong_map_size: 8}", "materials.m.phong_map_size: must be between 16 and 4096, got 8"),
    ("{phong_map_size: 4097}", "materials.m.phong_map_size: must be between 16 and 4096, got 4097"),
    ("{phong_map_size: 256.5}", "materials.m.phong_map_size: expected an integer, got 256.5"),
    ("{phong_map_size: big}", "materials.m.phong_map_size: expected an integer, got 'big'"),
    ("{specular_map: 5}", "materials.m.specular_map: expected an image path or a texture mapping, got 5"),
    ("{specular_map: missing.png}", "materials.m.specular_map: file not found: missing.png"),
    ("{specular_map: {image: s.png, filter: cubic}}",
     "materials.m.specular_map.filter: must be one of nearest, bilinear, trilinear, got 'cubic'"),
    ("{normal_map: 5}", "materials.m.normal_map: expected an image path or a normal map mapping, got 5"),
    ("{normal_map: missing.png}", "materials.m.normal_map: file not found: missing.png"),
    ("{normal_map: {space: tangent}}", "materials.m.normal_map.image: required key is missing"),
    ("{normal_map: {image: n.png, space: world}}",
     "materials.m.normal_map.space: must be one of tangent, object, got 'world'"),
    ("{normal_map: {image: n.png, spcae: object}}",
     "materials.m.normal_map.spcae: unknown key; did you mean 'space'?"),
    ("{normal_map: {image: n.png, strength: 2}}",
     "materials.m.normal_map.strength: unknown key; expected one of image, space, filter, wrap, scale"),
    ("{normal_map: {image: n.png, wrap: tile}}",
     "materials.m.normal_map.wrap: must be one of repeat, clamp, mirror, got 'tile'"),
    ("{bump_map: [h.png]}", "materials.m.bump_map: expected an image path or a bump map mapping, got ['h.png']"),
    ("{bump_map: {strength: 2}}", "materials.m.bump_map.image: required key is missing"),
    ("{bump_map: {image: h.png, strength: -1}}", "materials.m.bump_map.strength: must be >= 0, got -1"),
    ("{bump_map: {image: h.png, strength: .inf}}", "materials.m.bump_map.strength: must be finite, got inf"),
    ("{bump_map: {image: h.png, invert: true}}",
     "materials.m.bump_map.invert: unknown key; expected one of image, strength, filter, wrap, scale"),
    ("{diffuse: missing.png}", "materials.m.diffuse: file not found: missing.png"),
    ("{diffuse: {filter: nearest}}", "materials.m.diffuse.image: required key is missing"),
    ("{diffuse: {image: t.png, wrp: clamp}}", "materials.m.diffuse.wrp: unknown key; did you mean 'wrap'?"),
    ("{diffuse: 0.5}", "materials.m.diffuse: expected a list of 3 numbers, got 0.5"),
    ("{specular: {image: missing.png}}", "materials.m.specular.image: file not found: missing.png"),
    ("{normalmap: n.png}", "materials.m.normalmap: unknown key; did you mean 'normal_map'?"),
    ("{bumpmap: h.png}", "materials.m.bumpmap: unknown key; did you mean 'bump_map'?"),
])
def test_bad_material_map(tmp_path, material, message):
    assert material_error(tmp_path, material) == message


# --- maps need texture coordinates ------------------------------------------------


def uv_error(tmp_path, material, mesh="plain.obj"):
    """The error of a scene whose objects[2] is ``mesh`` with ``material`` (YAML flow)."""
    write(tmp_path, "plain.obj", TRIANGLE_OBJ)
    png(tmp_path, *MAPS)
    text = (f"materials: {{named: {{texture: t.png}}}}\n"
            f"objects:\n  - primitive: {{type: sphere}}\n  - primitive: {{type: cube}}\n"
            f"  - {{mesh: {mesh}, material: {material}}}\n")
    message = error(tmp_path, text)
    prefix = f"{src(tmp_path)}: "
    assert message.startswith(prefix)
    return message[len(prefix):]


@pytest.mark.parametrize("material, key", [
    ("{texture: t.png}", "texture"),
    ("{diffuse: t.png}", "diffuse"),
    ("{specular_map: s.png}", "specular_map"),
    ("{specular: {image: s.png}}", "specular"),
    ("{normal_map: n.png}", "normal_map"),
    ("{normal_map: {image: n.png, space: object}}", "normal_map"),
    ("{bump_map: h.png}", "bump_map"),
    ("{bump_map: h.png, specular_map: s.png, texture: t.png}", "texture"),
    ("{bump_map: h.png, specular: s.png}", "specular"),
    ("{normal_map: n.png, shading: matcap, matcap: m.png}", "normal_map"),
    ("named", "texture"),
])
def test_a_map_needs_texture_coordinates(tmp_path, material, key):
    assert uv_error(tmp_path, material) == (
        f"objects[2].material.{key}: the mesh has no texture coordinates (vt lines)")


def test_meshes_and_primitives_with_texture_coordinates_take_maps(tmp_path):
    write(tmp_path, "uv.obj", TEXTURED_OBJ)
    write(tmp_path, "plain.obj", TRIANGLE_OBJ)
    png(tmp_path, *MAPS)
    every = "{texture: t.png, specular_map: s.png, bump_map: h.png}"
    s = scene(tmp_path, f"""
materials: {{named: {every}}}
objects:
  - {{mesh: uv.obj, material: named}}
  - {{mesh: uv.obj, material: {{diffuse: t.png, specular: s.png, normal_map: n.png}}}}
  - {{primitive: {{type: sphere}}, material: named}}
  - {{primitive: {{type: cube}}, material: {{normal_map: {{image: n.png, space: object}}}}}}
  - {{mesh: plain.obj, material: {{shading: matcap, matcap: m.png}}}}
  - {{mesh: plain.obj}}
""")
    assert s.objects[0].mesh.uvs is not None and s.objects[4].mesh.uvs is None
    assert s.objects[4].material.matcap is not None  # a matcap is indexed by the normal


def test_a_primitive_without_texture_coordinates(tmp_path, box):
    png(tmp_path, "t.png")
    assert error(tmp_path, "objects: [{primitive: {type: testbox}, material: {texture: t.png}}]") == (
        f"{src(tmp_path)}: objects[0].material.texture: the primitive has no texture coordinates")


def test_a_non_obj_mesh_without_texture_coordinates(tmp_path):
    pytest.importorskip("trimesh")
    write(tmp_path, "plain.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
          "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
          "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    png(tmp_path, "h.png")
    assert error(tmp_path, "objects: [{mesh: plain.ply, material: {bump_map: h.png}}]") == (
        f"{src(tmp_path)}: objects[0].material.bump_map: the mesh has no texture coordinates")


def test_describe_names_each_map(tmp_path):
    write(tmp_path, "uv.obj", TEXTURED_OBJ)
    png(tmp_path, *MAPS)
    png(tmp_path, "textures/checker.png")
    s = scene(tmp_path, """
objects:
  - {mesh: uv.obj, material: {texture: {image: textures/checker.png, scale: [4, 4]}, specular_map: s.png}}
  - {mesh: uv.obj, material: {normal_map: n.png}}
  - {mesh: uv.obj, material: {bump_map: {image: h.png, strength: 2, wrap: clamp, scale: [0.5, 2]}}}
  - {mesh: uv.obj, material: {shading: phong_map}}
  - {mesh: uv.obj, material: {shading: phong_map, phong_map_size: 64, diffuse: t.png}}
  - {mesh: uv.obj, material: {shading: matcap, matcap: m.png}}
  - {mesh: uv.obj, material: {normal_map: {image: n.png, space: object, filter: nearest}}}
  - {mesh: uv.obj, material: {phong_map_size: 64}}
""")
    head = "mesh uv.obj, 1 triangle"
    assert describe(s)[3:-1] == [
        f"objects[0]: {head}, phong shading, texture textures/checker.png (trilinear, repeat, scale 4x4), "
        "specular map s.png (trilinear, repeat)",
        f"objects[1]: {head}, phong shading, normal map n.png (tangent space, bilinear, repeat)",
        f"objects[2]: {head}, phong shading, bump map h.png (strength 2, bilinear, clamp, scale 0.5x2)",
        f"objects[3]: {head}, phong_map shading, phong map 256x256",
        f"objects[4]: {head}, phong_map shading, texture t.png (trilinear, repeat), phong map 64x64",
        f"objects[5]: {head}, matcap shading, matcap m.png (bilinear, clamp)",
        f"objects[6]: {head}, phong shading, normal map n.png (object space, nearest, repeat)",
        f"objects[7]: {head}, phong shading, no texture",
    ]
