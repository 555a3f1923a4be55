"""The OpenCV camera (``camera.projection: opencv`` with K, R, t; SCENE_FORMAT.md, "The
OpenCV camera"): points land where OpenCV's formula puts them, the same view given both
ways renders the same image, bad K and R are one-line errors, and OpenGL agrees.
"""
import math

import numpy as np
import pytest

from conftest import assert_agrees_with_gl, render_dict, write_file
from renderer import transforms
from renderer.errors import SceneError
from renderer.scene import scene_from_dict

WIDTH, HEIGHT = 320, 240
#: Skewed, off-centre, fx != fy: every term of u = (fx x + s y) / z + cx, v = fy y / z + cy.
K = [[420.0, 6.5, 171.3], [0.0, 396.0, 108.8], [0.0, 0.0, 1.0]]


def rotation(axis, degrees):
    """Rodrigues' rotation matrix about ``axis``."""
    k = np.asarray(axis, dtype=np.float64)
    k = k / np.linalg.norm(k)
    a = math.radians(degrees)
    cross = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.identity(3) + math.sin(a) * cross + (1 - math.cos(a)) * cross @ cross


R = rotation([0.3, -1.0, 0.4], 37.0)
T = np.array([0.4, -0.2, 3.0])


def opencv_camera(K=K, R=R, t=T, **extra):
    return {"projection": "opencv", "K": [list(row) for row in K],
            "R": np.asarray(R).tolist(), "t": np.asarray(t).tolist(), **extra}


def project(K, p):
    """OpenCV's pinhole projection of camera-space points (N, 3): (N, 2) u, v."""
    K = np.asarray(K)
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    return np.stack([(K[0, 0] * x + K[0, 1] * y) / z + K[0, 2], K[1, 1] * y / z + K[1, 2]], 1)


#: Marker centres in camera space (x right, y down, z forward), spread over the image
#: and over depth.
MARKERS = np.array([[0.0, 0.0, 2.0], [-0.9, -0.55, 3.5], [1.3, 0.9, 5.0], [-1.1, 0.8, 4.2],
                    [0.5, -0.5, 2.6], [1.5, -0.2, 6.0]])


def marker_obj(half=0.035):
    """An OBJ of one square per marker, facing the camera (constant camera z), with side
    2 * half * z in camera space (the same size on screen at every depth), in world
    coordinates: x_world = R^T (x_cam - t)."""
    lines, n = [], 0
    for c in MARKERS:
        a = half * c[2]
        for dx, dy in ((-a, -a), (a, -a), (a, a), (-a, a)):
            p = R.T @ (c + [dx, dy, 0.0] - T)
            lines.append("v " + " ".join(repr(float(x)) for x in p))
        lines.append(f"f {n + 1} {n + 2} {n + 3} {n + 4}")
        n += 4
    return "\n".join(lines) + "\n"


def test_markers_land_where_the_formula_says(tmp_path):
    """The coverage-weighted centroid of each marker's pixels is its centre's projection
    (an affine image of a square at one depth keeps its centroid) within 0.25 px, in
    OpenCV's pixel coordinates: pixel i's centre is u = i."""
    write_file(tmp_path, "markers.obj", marker_obj())
    image = render_dict({
        "image": {"width": WIDTH, "height": HEIGHT},
        "camera": opencv_camera(near=0.5, far=20),
        "lights": [],
        "render": {"samples": 4, "cull": "none"},
        "objects": [{"mesh": "markers.obj",
                     "material": {"shading": "unlit", "diffuse": [1, 1, 1]}}],
    }, base_dir=tmp_path)
    weight = image[:, :, 0].astype(np.float64) / 255.0
    expected = project(K, MARKERS)
    assert np.all((expected > 30) & (expected < [WIDTH - 30, HEIGHT - 30]))
    jj, ii = np.mgrid[0:HEIGHT, 0:WIDTH]
    for (u, v) in expected:
        near = (np.abs(ii - u) < 25) & (np.abs(jj - v) < 25)
        w = weight * near
        assert w.sum() > 50, f"no marker drawn near ({u:.2f}, {v:.2f})"
        got = np.array([(w * ii).sum() / w.sum(), (w * jj).sum() / w.sum()])
        assert np.all(np.abs(got - (u, v)) < 0.25), f"marker at {got}, expected ({u}, {v})"


def test_the_projection_maps_to_u_plus_half():
    """The matrices themselves: clip -> NDC -> window of a camera-space point gives
    x_w = u + 0.5, y_w = v + 0.5, and the depth runs -1 at near to 1 at far."""
    view = transforms.opencv_view(R, T)
    proj = transforms.opencv_projection(K, WIDTH, HEIGHT, 0.5, 20.0)
    world = (R.T @ (MARKERS - T).T).T
    clip = (proj @ view @ np.c_[world, np.ones(len(world))].T).T
    assert np.allclose(clip[:, 3], MARKERS[:, 2])
    window = transforms.to_window(clip[:, :2] / clip[:, 3:], WIDTH, HEIGHT)
    assert np.allclose(window, project(K, MARKERS) + 0.5, atol=1e-9)
    for z, ndc in ((0.5, -1.0), (20.0, 1.0)):
        p = np.r_[R.T @ ([0, 0, z] - T), 1.0]
        c = proj @ view @ p
        assert c[2] / c[3] == pytest.approx(ndc)


def look_at_as_opencv(eye, target, up, fov, width, height):
    """K, R, t of the camera gluLookAt and gluPerspective give: R's rows are the look-at
    basis with y and z negated, and a centred K with fx = fy = height / (2 tan(fov / 2))."""
    view = transforms.look_at(eye, target, up)
    flip = np.array([1.0, -1.0, -1.0])
    R_ = view[:3, :3] * flip[:, None]
    t_ = view[:3, 3] * flip
    f = height / (2.0 * math.tan(math.radians(fov) / 2.0))
    K_ = [[f, 0.0, width / 2 - 0.5], [0.0, f, height / 2 - 0.5], [0.0, 0.0, 1.0]]
    return K_, R_, t_


def test_the_same_view_both_ways_renders_the_same_image():
    """A look-at camera and its K, R, t give identical images. The view matrix is the
    same to the bit (R and t are its rows, y and z negated, which is exact), and so is
    the projection here (2 fx / W and f / aspect round alike for this size; where they
    did not, an ulp would move an edge pixel at most); the eye -R^T t and the view
    direction differ from the given ones in the last bit (2e-16, 6e-17), which moves
    lighting by far less than half a level."""
    eye, target, up, fov = [2.5, 1.8, 4.0], [0.2, 0.3, 0.0], [0.0, 1.0, 0.1], 48.0
    K_, R_, t_ = look_at_as_opencv(eye, target, up, fov, WIDTH, HEIGHT)
    scene = {
        "image": {"width": WIDTH, "height": HEIGHT, "background": [0.1, 0.1, 0.15]},
        "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
                   {"type": "directional", "direction": [-1, -2, -1]},
                   {"type": "point", "position": [2, 3, 2], "color": [0.6, 0.5, 0.4]}],
        "objects": [
            {"primitive": {"type": "sphere", "radius": 0.8},
             "material": {"shading": "phong", "diffuse": [0.8, 0.3, 0.2], "specular": 0.6}},
            {"primitive": {"type": "torus", "major_radius": 0.7, "minor_radius": 0.2},
             "material": {"shading": "gouraud", "diffuse": [0.2, 0.6, 0.8], "specular": 0.3},
             "transform": {"translate": [1.2, -0.2, -0.6], "rotate": [70, 0, 0]}},
            {"primitive": {"type": "plane", "size": 6},
             "material": {"shading": "flat", "diffuse": [0.6, 0.6, 0.6]},
             "transform": {"translate": [0, -0.8, 0]}}],
    }
    a = render_dict({**scene, "camera": {"eye": eye, "target": target, "up": up, "fov": fov}})
    b = render_dict({**scene, "camera": opencv_camera(K_, R_, t_)})
    assert a.std() > 10                        # a picture, not a blank
    assert np.array_equal(a, b)


def test_the_headlight_shines_along_the_optical_axis():
    """No lights key: the headlight's direction is the camera's +z, R^T (0, 0, 1), so a
    sphere in front of the camera is brightest at the middle of its disc."""
    image = render_dict({
        "image": {"width": 160, "height": 120},
        "camera": opencv_camera([[150, 0, 79.5], [0, 150, 59.5], [0, 0, 1]],
                                rotation([1, 0, 0], 180), [0, 0, 4]),
        "objects": [{"primitive": {"type": "sphere", "radius": 1, "segments": 64,
                                   "rings": 32}}]})
    grey = image[:, :, 0].astype(int)
    jj, ii = np.nonzero(grey >= grey.max() - 3)      # the brightest plateau
    assert abs(ii.mean() - 79.5) <= 1.5 and abs(jj.mean() - 59.5) <= 1.5
    assert grey[0, 0] == 0


def error(camera, **extra):
    with pytest.raises(SceneError) as info:
        scene_from_dict({"camera": camera, "objects": [{"primitive": {"type": "cube"}}],
                         **extra}, source="cam.yaml")
    message = str(info.value)
    assert "\n" not in message and message.startswith("cam.yaml: ")
    return message


@pytest.mark.parametrize("key, value, expected", [
    ("eye", [0, 0, 5], "camera.eye: cannot be given with camera.K"),
    ("target", [0, 0, 0], "camera.target: cannot be given with camera.K"),
    ("up", [0, 1, 0], "camera.up: cannot be given with camera.K"),
    ("fov", 45, "camera.fov: cannot be given with camera.K"),
    ("height", 2, "camera.height: cannot be given with camera.K"),
])
def test_look_at_keys_with_K_are_errors_naming_both(key, value, expected):
    assert expected in error(opencv_camera(**{key: value}))


@pytest.mark.parametrize("K_, expected", [
    ([[500, 0, 160], [0.5, 500, 120], [0, 0, 1]], "camera.K[1][0]: must be 0"),
    ([[500, 0, 160], [0, 500, 120], [3, 0, 1]], "camera.K[2][0]: must be 0"),
    ([[500, 0, 160], [0, 500, 120], [0, 1, 1]], "camera.K[2][1]: must be 0"),
    ([[500, 0, 160], [0, 500, 120], [0, 0, 2]], "camera.K[2][2]: must be 1"),
    ([[0, 0, 160], [0, 500, 120], [0, 0, 1]], "camera.K[0][0]: fx must be > 0, got 0"),
    ([[500, 0, 160], [0, -500, 120], [0, 0, 1]], "camera.K[1][1]: fy must be > 0, got -500"),
    ([[500, 0, 160], [0, 500, 120]], "camera.K: expected a list of 3 rows of 3 numbers"),
    ([[500, 0, 160], [0, 500], [0, 0, 1]], "camera.K[1]: expected a row of 3 numbers"),
    ([[500, 0, ".nan"], [0, 500, 120], [0, 0, 1]], "camera.K[0]: expected a row of 3 numbers"),
    ([[500, 0, float("inf")], [0, 500, 120], [0, 0, 1]], "camera.K: must be finite"),
])
def test_bad_K_says_what_is_wrong(K_, expected):
    assert expected in error(opencv_camera(K=K_))


def test_bad_R_says_what_is_wrong():
    sheared = [[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]
    assert "camera.R: must be a rotation (orthonormal rows)" in error(opencv_camera(R=sheared))
    mirror = [[1, 0, 0], [0, 1, 0], [0, 0, -1]]
    assert "camera.R: must be a rotation, got a reflection (det -1)" in error(
        opencv_camera(R=mirror))
    # Six printed decimals are within the tolerance.
    printed = np.round(R, 6)
    scene_from_dict({"camera": opencv_camera(R=printed),
                     "objects": [{"primitive": {"type": "cube"}}]})


def test_opencv_keys_need_projection_opencv_and_K():
    assert "camera.K: only used with projection opencv, got projection perspective" in error(
        {"K": K})
    assert "camera.t: only used with projection opencv, got projection orthographic" in error(
        {"projection": "orthographic", "t": [0, 0, 1]})
    assert "camera.K: required key is missing; projection opencv needs K" in error(
        {"projection": "opencv", "t": [0, 0, 1]})
    assert "camera.eye: cannot be given with projection opencv" in error(
        {"projection": "opencv", "eye": [0, 0, 1]})


def test_R_and_t_default_to_the_world_frame():
    scene = scene_from_dict({"camera": {"projection": "opencv", "K": K},
                             "objects": [{"primitive": {"type": "cube"}}]})
    cam = scene.camera
    assert np.array_equal(cam.R, np.identity(3)) and np.array_equal(cam.t, np.zeros(3))
    view, _, eye, view_dir = transforms.camera_matrices(cam, WIDTH, HEIGHT)
    assert np.array_equal(eye, np.zeros(3)) and np.allclose(view_dir, [0, 0, -1])
    assert np.array_equal(view, np.diag([1.0, -1.0, -1.0, 1.0]))


def test_an_orbit_with_an_opencv_camera_is_an_error():
    message = error(opencv_camera(), animation={"frames": 4, "orbit": {"degrees": 90}})
    assert "animation.orbit: turns the eye about camera.target" in message
    # Keys still work: t moves the camera.
    scene_from_dict({"camera": opencv_camera(), "objects": [{"primitive": {"type": "cube"}}],
                     "animation": {"frames": 4, "keys": {"camera.t": {0: [0, 0, 3],
                                                                      3: [0, 0, 4]}}}})


def test_agrees_with_opengl(gl, tmp_path):
    """The skewed, off-centre camera through the same matrices in OpenGL (llvmpipe)."""
    scene = scene_from_dict({
        "image": {"width": WIDTH, "height": HEIGHT},
        "camera": opencv_camera(near=0.5, far=20),
        "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
                   {"type": "directional", "direction": [-1, -2, -1]}],
        "objects": [
            {"primitive": {"type": "torus_knot"},
             "material": {"shading": "phong", "diffuse": [0.8, 0.5, 0.2], "specular": 0.4},
             "transform": {"scale": 0.6}}]})
    from renderer import pipeline
    ours = pipeline.render(scene)
    assert ours.std() > 10
    assert_agrees_with_gl(ours, gl.render(scene), "opencv_camera", tmp_path)
