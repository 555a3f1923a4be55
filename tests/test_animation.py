"""Animation: keyed values, the orbit, frame ranges and videos."""
import math

import numpy as np
import pytest
from PIL import Image

import renderer
from conftest import invoke
from renderer import animation, images
from renderer.errors import SceneError
from renderer.scene import load_scene

SPIN = """\
image: {width: 48, height: 36}
camera: {eye: [0, 1, 4], target: [0, 0, 0], fov: 50}
objects:
  - primitive: {type: cube, size: 1.2}
    material: {shading: phong, diffuse: [0.8, 0.4, 0.2], specular: 0.4}
animation:
  frames: 10
  fps: 5
  orbit: {degrees: 90}
  keys:
    objects[0].transform.rotate: {0: [0, 0, 0], 8: [0, 80, 20]}
    camera.fov: {2: 40, 6: 60}
"""


@pytest.fixture
def spin(tmp_path):
    path = tmp_path / "spin.yaml"
    path.write_text(SPIN)
    return path


def test_values_are_linear_between_key_frames_and_held_outside():
    points = [(2, [0.0, 10.0]), (6, [4.0, 30.0])]
    assert animation.value_at(points, 0) == [0.0, 10.0]
    assert animation.value_at(points, 2) == [0.0, 10.0]
    assert animation.value_at(points, 3) == [1.0, 15.0]
    assert animation.value_at(points, 5) == [3.0, 25.0]
    assert animation.value_at(points, 9) == [4.0, 30.0]
    # Integers at both ends give an integer, rounded.
    assert animation.value_at([(0, 1), (4, 4)], 1) == 2
    assert isinstance(animation.value_at([(0, 1), (4, 4)], 1), int)
    assert animation.value_at([(0, 1.0), (4, 4)], 1) == 1.75


def test_the_orbit_turns_right_handed_about_up():
    # Seen from above (+y), +90 degrees takes the eye on +z to +x: counter-clockwise
    # in the x-z plane seen from +y is z -> x.
    eye = animation.orbit_eye([0, 2, 5], [0, 0, 0], [0, 1, 0], 90)
    assert np.allclose(eye, [5, 2, 0])
    # About a tilted up through a target off the origin the distance is kept.
    eye = animation.orbit_eye([1, 2, 3], [1, 0, 0], [1, 1, 0], 37)
    assert math.isclose(np.linalg.norm(eye - [1, 0, 0]), np.linalg.norm([0, 2, 3]))


def test_a_frame_is_the_scene_with_its_values_given_by_set(spin):
    scene = load_scene(spin)
    frame = animation.scene_at(scene, 4)
    assert frame.animation is None
    eye = animation.orbit_eye([0, 1, 4], [0, 0, 0], [0, 1, 0], 4 / 10 * 90)
    still = load_scene(spin, ["objects[0].transform.rotate=[0, 40, 10]", "camera.fov=50",
                              "animation={frames: 1}"])
    assert np.allclose(frame.camera.eye, eye)
    assert frame.camera.fov == 50.0
    direct = renderer.render(load_scene(spin, [
        "objects[0].transform.rotate=[0, 40, 10]", "camera.fov=50",
        "camera.eye=[" + ", ".join(repr(float(c)) for c in eye) + "]", "animation={frames: 1}"]))
    assert np.array_equal(renderer.render(frame), direct)
    assert not np.array_equal(renderer.render(frame), renderer.render(still))  # the orbit
    # The frames share the meshes: a keyed transform does not rebuild the cube.
    assert animation.scene_at(scene, 7).objects[0].mesh is frame.objects[0].mesh


def test_frames_differ_as_keyed(spin):
    scene = load_scene(spin)
    first, last = (renderer.render(animation.scene_at(scene, f)) for f in (0, 9))
    assert (first != last).any(axis=2).mean() > 0.05


@pytest.mark.parametrize("keys, message", [
    ("{camera.fov: {0: 30, 5: 200}}",
     "camera.fov: must be between 0 and 180, got 200 (at frame 5 of animation.keys)"),
    ("{camera.fov: {0: nope}}", "animation.keys.camera.fov[0]: expected a number"),
    ("{camera.eye: {0: [0, 0, 4], 3: [1, 2]}}", "3 numbers like the other frames"),
    ("{'objects[+].primitive.type': {0: 1}}", "[+] appends with --set"),
    ("{'camera..fov': {0: 1}}", "not a key path"),
    ("{camera.fov: {-1: 30}}", "must be between 0 and 1000000"),
])
def test_bad_keys_are_one_line_errors_naming_the_key(tmp_path, keys, message):
    path = tmp_path / "bad.yaml"
    path.write_text(SPIN.split("animation:")[0] + f"animation: {{frames: 8, keys: {keys}}}\n")
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def test_frame_templates_and_ranges(spin, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    result = invoke("render", spin, "-o", out / "f_{frame:04d}.png")
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in out.iterdir()) == [f"f_{k:04d}.png" for k in range(10)]
    scene = load_scene(spin)
    assert np.array_equal(images.read_image(out / "f_0003.png"),
                          renderer.render(animation.scene_at(scene, 3)))
    part = tmp_path / "part"
    part.mkdir()
    assert invoke("render", spin, "-o", part / "{scene}_{frame}.png", "--frames", "2:9:3"
               ).exit_code == 0
    assert sorted(p.name for p in part.iterdir()) == ["spin_2.png", "spin_5.png", "spin_8.png"]


def test_an_animation_without_frame_in_the_name_is_an_error(spin, tmp_path):
    result = invoke("render", spin, "-o", tmp_path / "one.png")
    assert result.exit_code == 2 and "would both be written to" in result.output
    assert not (tmp_path / "one.png").exists()


def test_a_gif_holds_every_frame(spin, tmp_path):
    assert invoke("render", spin, "-o", tmp_path / "spin.gif").exit_code == 0
    with Image.open(tmp_path / "spin.gif") as gif:
        assert gif.n_frames == 10
        assert gif.info["duration"] == 200            # 5 fps
        gif.seek(3)
        frame = np.asarray(gif.convert("RGB"), dtype=np.int32)
    want = renderer.render(animation.scene_at(load_scene(spin), 3)).astype(np.int32)
    assert np.abs(frame - want).mean() < 4            # a 256-colour palette per frame


def test_an_mp4_through_ffmpeg(spin, tmp_path):
    import imageio.v3 as iio

    assert invoke("render", spin, "-o", tmp_path / "spin.mp4", "--set", "image.width=64",
               "--set", "image.height=48").exit_code == 0
    video = iio.imread(tmp_path / "spin.mp4", plugin="FFMPEG")
    assert video.shape == (10, 48, 64, 3)
    meta = iio.immeta(tmp_path / "spin.mp4", plugin="FFMPEG")
    assert meta["fps"] == 5
    want = renderer.render(animation.scene_at(load_scene(spin, ["image.width=64",
                                                                "image.height=48"]), 6))
    assert np.abs(video[6].astype(np.int32) - want).mean() < 6   # lossy H.264


def test_a_scene_without_animation_is_frame_zero(tmp_path):
    path = tmp_path / "still.yaml"
    path.write_text(SPIN.split("animation:")[0])
    result = invoke("render", path, "-o", tmp_path / "s_{frame}.png", "--frames", "0:5")
    assert result.exit_code == 0, result.output
    assert [p.name for p in tmp_path.glob("*.png")] == ["s_0.png"]
