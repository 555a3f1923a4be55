"""renderer.scene: appending with ``--set``, settings a material's shading ignores, and
image files that cannot be read, each reported on one line naming the file and the key."""
import pathlib

import pytest
from click.testing import CliRunner

from cli.main import main
from renderer import textures
from renderer.errors import SceneError
from renderer.scene import load_scene, scene_from_dict

SPHERE = "objects:\n  - primitive: {type: sphere}\n"


def write(tmp_path, text, name="scene.yaml"):
    path = pathlib.Path(tmp_path) / name
    path.write_text(text)
    return path


def error(path, overrides=()):
    """The one-line message of the SceneError that loading ``path`` raises."""
    with pytest.raises(SceneError) as info:
        load_scene(path, overrides)
    message = str(info.value)
    assert "\n" not in message and "\r" not in message
    return message


def png(path, size=8):
    from PIL import Image

    Image.new("RGB", (size, size), (200, 100, 50)).save(path)
    return path


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


# --- --set [+] ------------------------------------------------------------------------


def test_append_a_light_and_an_object(tmp_path):
    path = write(tmp_path, "lights: [{type: ambient}]\n" + SPHERE)
    s = load_scene(path, ["lights[+]={type: point, position: [0, 3, 0]}",
                          "objects[+]={primitive: {type: cube}}",
                          "objects[+].primitive.type=torus",
                          "objects[2].transform.translate=[1, 0, 0]"])
    assert [light.type for light in s.lights] == ["ambient", "point"]
    assert list(s.lights[1].position) == [0.0, 3.0, 0.0]
    assert [obj.primitive[0] for obj in s.objects] == ["sphere", "cube", "torus"]
    assert [obj.key for obj in s.objects] == ["objects[0]", "objects[1]", "objects[2]"]
    assert list(s.objects[2].transform.translate) == [1.0, 0.0, 0.0]


def test_append_creates_the_list_and_keeps_the_callers_data(tmp_path):
    data = {"objects": [{"primitive": {"type": "sphere"}}]}
    s = scene_from_dict(data, overrides=["lights[+]={type: ambient, color: [1, 1, 1]}"])
    assert [light.type for light in s.lights] == ["ambient"] and s.lights_given
    s = scene_from_dict(data, overrides=["objects[+]={primitive: {type: cube}}"])
    assert len(s.objects) == 2
    assert data == {"objects": [{"primitive": {"type": "sphere"}}]}


def test_appended_entries_are_validated_with_their_index(tmp_path):
    path = write(tmp_path, SPHERE)
    assert error(path, ["objects[+]={primitive: {type: sphear}}"]) == (
        f"{path}: objects[1].primitive.type: unknown primitive 'sphear'; did you mean 'sphere'? "
        "known types: box, cube, cylinder, plane, sphere, torus, torus_knot")
    assert error(path, ["lights[+]={type: spot}"]) == (
        f"{path}: lights[0].type: must be one of ambient, directional, point, got 'spot'")


@pytest.mark.parametrize("override, message", [
    ("camera[+]=1", "--set: camera[+]: camera is {'fov': 30}, not a list; [+] appends to a list"),
    ("camera.fov[+]=1", "--set: camera.fov[+]: camera.fov is 30, not a list; [+] appends to a list"),
    ("objects[0][+]=1", "--set: objects[0][+]: objects[0] is {'primitive': {'type': 'sphere'}}, "
                        "not a list; [+] appends to a list"),
    ("lights[++]=1", "--set: lights[++]: not a key path; expected names and [index] joined by "
                     "dots, e.g. objects[0].material.diffuse"),
    ("lights[+=1", "--set: lights[+: not a key path; expected names and [index] joined by "
                   "dots, e.g. objects[0].material.diffuse"),
])
def test_bad_appends_are_one_line(tmp_path, override, message):
    path = write(tmp_path, "camera: {fov: 30}\n" + SPHERE)
    assert error(path, [override]) == message


def test_append_on_the_command_line_and_in_its_help(tmp_path):
    path = write(tmp_path, SPHERE)
    result = run("validate", path, "--set", "lights[+]={type: point, position: [0, 3, 0]}")
    assert result.exit_code == 0, result.output
    assert "lights: 1 point" in result.output
    result = run("validate", path, "--set", "camera.fov=30", "--set", "camera[+]={fov: 10}")
    assert result.exit_code == 2
    assert result.output.strip().splitlines() == [
        "error: --set: camera[+]: camera is {'fov': 30}, not a list; [+] appends to a list"]
    assert "[+] appends to a list" in " ".join(run("render", "--help").output.split())


# --- settings the shading ignores -----------------------------------------------------


@pytest.mark.parametrize("shading", ["unlit", "flat", "gouraud"])
@pytest.mark.parametrize("key, value, noun", [
    ("normal_map", "n.png", "normal maps"),
    ("bump_map", "{procedural: noise}", "bump maps"),
])
def test_a_normal_or_bump_map_without_per_pixel_shading_is_an_error(tmp_path, shading, key,
                                                                    value, noun):
    png(tmp_path / "n.png")
    path = write(tmp_path, f"{SPHERE}    material: {{shading: {shading}, {key}: {value}}}\n")
    assert error(path) == (
        f"{path}: objects[0].material.{key}: has no effect with shading {shading}: {noun} act "
        "on per-pixel normals only (shading phong, phong_map or matcap)")


@pytest.mark.parametrize("shading", ["phong", "phong_map"])
def test_a_normal_map_with_per_pixel_shading_is_fine(tmp_path, shading):
    png(tmp_path / "n.png")
    path = write(tmp_path, f"{SPHERE}    material: {{shading: {shading}, normal_map: n.png}}\n")
    assert load_scene(path).warnings == []


def test_named_materials_are_checked_at_their_own_key(tmp_path):
    path = write(tmp_path, "materials: {m: {shading: flat, bump_map: {procedural: noise}}}\n"
                           "objects: [{primitive: {type: sphere}, material: m}]\n")
    assert error(path).startswith(f"{path}: materials.m.bump_map: has no effect with shading flat")


def test_an_override_that_makes_a_map_useless_is_an_error(tmp_path):
    png(tmp_path / "n.png")
    path = write(tmp_path, f"{SPHERE}    material: {{normal_map: n.png}}\n")
    assert load_scene(path).warnings == []
    assert error(path, ["objects[0].material.shading=gouraud"]).startswith(
        f"{path}: objects[0].material.normal_map: has no effect with shading gouraud")


UNLIT = "it draws the diffuse colour (times the texture) unlit"
MATCAP = "its colour is the matcap image's (times the texture)"


@pytest.mark.parametrize("material, warnings", [
    ("{shading: unlit, specular: 0.5, shininess: 8}",
     [("specular", "unlit", UNLIT), ("shininess", "unlit", UNLIT)]),
    ("{shading: unlit, ambient: [1, 0, 0], specular_map: t.png}",
     [("ambient", "unlit", UNLIT), ("specular_map", "unlit", UNLIT)]),
    ("{shading: matcap, matcap: t.png, diffuse: [1, 0, 0], specular: [1, 1, 1]}",
     [("diffuse", "matcap", MATCAP), ("specular", "matcap", MATCAP)]),
    ("{shading: phong, phong_map_size: 64}",
     [("phong_map_size", "phong", "only shading phong_map makes a phong map")]),
    ("{shading: unlit, specular: t.png}", [("specular", "unlit", UNLIT)]),
])
def test_settings_the_shading_ignores_are_warnings(tmp_path, capsys, material, warnings):
    png(tmp_path / "t.png")
    path = write(tmp_path, f"{SPHERE}    material: {material}\n")
    s = load_scene(path)
    expected = [f"{path}: objects[0].material.{key}: has no effect with shading {shading}: {why}"
                for key, shading, why in warnings]
    assert s.warnings == expected
    assert capsys.readouterr().err.splitlines() == [f"warning: {line}" for line in expected]
    load_scene(path, warn=False)
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("material", [
    "{shading: unlit, diffuse: [1, 0, 0], texture: t.png}",
    "{shading: matcap, matcap: t.png, diffuse: t.png}",   # a texture given as diffuse is used
    "{shading: flat, specular: 0.5, shininess: 8, ambient: [0.1, 0.1, 0.1]}",
    "{shading: gouraud, specular_map: t.png}",
    "{shading: phong_map, phong_map_size: 64, specular: 1}",
    "{shading: unlit, normal_map: null, bump_map: null}",
])
def test_settings_the_shading_uses_say_nothing(tmp_path, capsys, material):
    png(tmp_path / "t.png")
    path = write(tmp_path, f"{SPHERE}    material: {material}\n")
    assert load_scene(path).warnings == []
    assert capsys.readouterr().err == ""


def test_scene_from_dict_lists_warnings_without_printing(capsys):
    s = scene_from_dict({"objects": [{"primitive": {"type": "sphere"},
                                      "material": {"shading": "unlit", "shininess": 4}}]},
                        source="s.yaml")
    assert s.warnings == [f"s.yaml: objects[0].material.shininess: has no effect with shading "
                          f"unlit: {UNLIT}"]
    assert capsys.readouterr().err == ""


def test_validate_and_render_report_the_same(tmp_path):
    path = write(tmp_path, "image: {width: 8, height: 8}\n" + SPHERE
                 + "    material: {shading: unlit, shininess: 4}\n")
    warning = (f"warning: {path}: objects[0].material.shininess: has no effect with shading "
               f"unlit: {UNLIT}")
    result = run("validate", path)
    assert result.exit_code == 0 and warning in result.output.splitlines()
    bad = run("validate", path, "--set", "objects[0].material.bump_map={procedural: noise}")
    assert bad.exit_code == 2
    assert bad.output.strip().splitlines() == [
        f"error: {path}: objects[0].material.bump_map: has no effect with shading unlit: bump "
        "maps act on per-pixel normals only (shading phong, phong_map or matcap)"]


SCENES = sorted((pathlib.Path(__file__).resolve().parents[1] / "scenes").glob("*.yaml")) + sorted(
    (pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "scenes").glob("*.yaml"))


@pytest.mark.parametrize("path", SCENES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_example_scenes_load_without_warnings(path):
    assert load_scene(path, warn=False).warnings == []


# --- files that cannot be read --------------------------------------------------------


def broken_images(folder):
    """{name: the reason the loader gives} for a garbage file and a truncated PNG."""
    (folder / "garbage.png").write_bytes(b"\x89PNX not an image at all" * 4)
    data = png(folder / "good.png", size=64).read_bytes()
    (folder / "truncated.png").write_bytes(data[: len(data) // 2])
    return {"garbage.png": "not an image Pillow can read",
            "truncated.png": "image file is truncated"}


@pytest.fixture(autouse=True)
def _fresh_texture_cache():
    textures.clear_cache()
    yield
    textures.clear_cache()


@pytest.mark.parametrize("name", ["garbage.png", "truncated.png"])
@pytest.mark.parametrize("material, key", [
    ("{texture: {image: NAME}}", "texture.image"),
    ("{texture: NAME}", "texture"),
    ("{diffuse: NAME}", "diffuse"),
    ("{specular: {image: NAME, wrap: clamp}}", "specular.image"),
    ("{specular_map: NAME}", "specular_map"),
    ("{normal_map: {image: NAME, space: object}}", "normal_map.image"),
    ("{bump_map: {image: NAME, strength: 2}}", "bump_map.image"),
    ("{shading: matcap, matcap: NAME}", "matcap"),
])
def test_an_unreadable_image_names_the_key(tmp_path, name, material, key):
    reasons = broken_images(tmp_path)
    path = write(tmp_path, f"{SPHERE}    material: {material.replace('NAME', name)}\n")
    message = error(path)
    assert message.startswith(f"{path}: objects[0].material.{key}: cannot read '{name}': ")
    assert reasons[name] in message


def test_a_missing_image_keeps_its_message(tmp_path):
    path = write(tmp_path, f"{SPHERE}    material: {{texture: {{image: x.png}}}}\n")
    assert error(path) == f"{path}: objects[0].material.texture.image: file not found: x.png"


def test_a_good_image_is_decoded_once_for_load_and_render(tmp_path, monkeypatch):
    png(tmp_path / "good.png")
    path = write(tmp_path, "image: {width: 8, height: 8}\n" + SPHERE
                 + "    material: {texture: good.png, shading: unlit}\n")
    decoded = []
    real = textures.load_image
    monkeypatch.setattr(textures, "load_image", lambda p: decoded.append(p) or real(p))
    s = load_scene(path)
    assert len(decoded) == 1
    textures.load_texture(s.objects[0].material.texture.image)  # as the pipeline does
    assert len(decoded) == 1


@pytest.mark.parametrize("name", ["garbage.png", "truncated.png"])
def test_the_command_line_reports_an_unreadable_image_on_one_line(tmp_path, name):
    reasons = broken_images(tmp_path)
    path = write(tmp_path, "image: {width: 8, height: 8}\nmaterials: {wall: {texture: "
                 f"{{image: {name}}}}}}}\nobjects: [{{primitive: {{type: plane}}, material: wall}}]\n")
    for args in (["validate", path], ["render", path, "-o", tmp_path / "out.png"]):
        result = run(*args)
        assert result.exit_code == 2, result.output
        lines = result.output.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(
            f"error: {path}: materials.wall.texture.image: cannot read '{name}': ")
        assert reasons[name] in lines[0]
    assert not (tmp_path / "out.png").exists()


@pytest.mark.parametrize("content, fragment", [
    (b"\x00\x01\x02 garbage", "objects[0].mesh: "),
    (b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2", "objects[0].mesh: "),
])
def test_an_unreadable_mesh_names_the_key(tmp_path, content, fragment):
    (tmp_path / "m.obj").write_bytes(content)
    path = write(tmp_path, "objects: [{mesh: m.obj}]\n")
    result = run("validate", path)
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {path}: {fragment}")
