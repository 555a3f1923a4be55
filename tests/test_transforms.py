"""renderer.transforms against the OpenGL man-page formulas and hand-computed values."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from renderer import transforms


def apply(m, p):
    """Homogeneous transform of a 3-point, with the divide."""
    h = m @ np.append(np.asarray(p, dtype=np.float64), 1.0)
    return h[:3] / h[3]


def rodrigues(axis, degrees):
    """Rotation by ``degrees`` about a unit axis (right-handed), built independently."""
    k = np.asarray(axis, dtype=np.float64)
    k = k / np.linalg.norm(k)
    a = math.radians(degrees)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    r = np.identity(3) + math.sin(a) * kx + (1 - math.cos(a)) * kx @ kx
    m = np.identity(4)
    m[:3, :3] = r
    return m


# ------------------------------------------------------------------------ look_at


@pytest.mark.parametrize("eye, target, up", [
    ((1.0, 2.0, 3.0), (4.0, -1.0, 0.5), (0.0, 1.0, 0.0)),
    ((0.0, 0.0, 5.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    ((-2.0, 7.0, 1.0), (0.0, 0.0, 0.0), (0.3, 0.2, 1.0)),
])
def test_look_at_matches_glulookat_man_page(eye, target, up):
    eye, target, up = (np.array(v) for v in (eye, target, up))
    # gluLookAt: F = target - eye, f = F/|F|, UP' = up/|up|, s = f x UP', u = (s/|s|) x f,
    # M = [s; u; -f] (rows), then glTranslate(-eye).
    f = (target - eye) / np.linalg.norm(target - eye)
    s = np.cross(f, up / np.linalg.norm(up))
    u = np.cross(s / np.linalg.norm(s), f)
    rot = np.identity(4)
    rot[0, :3] = s / np.linalg.norm(s)
    rot[1, :3] = u
    rot[2, :3] = -f
    trans = np.identity(4)
    trans[:3, 3] = -eye
    np.testing.assert_allclose(transforms.look_at(eye, target, up), rot @ trans,
                               rtol=0, atol=1e-12)


def test_look_at_geometric_properties():
    eye, target, up = np.array([1.0, 2.0, 3.0]), np.array([4.0, -1.0, 0.5]), np.array([0, 1.0, 0])
    v = transforms.look_at(eye, target, up)
    # The eye goes to the origin, the target onto the -z axis at its distance.
    np.testing.assert_allclose(apply(v, eye), 0.0, atol=1e-12)
    np.testing.assert_allclose(apply(v, target), [0, 0, -np.linalg.norm(target - eye)],
                               atol=1e-12)
    # Rigid: the rotation part is orthonormal with determinant +1 (right-handed).
    r = v[:3, :3]
    np.testing.assert_allclose(r @ r.T, np.identity(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)
    # World up ends up in the upper half of the image plane, with no x component.
    up_eye = r @ up
    assert up_eye[1] > 0
    assert abs(up_eye[0]) < 1e-12
    np.testing.assert_array_equal(v[3], [0, 0, 0, 1])


# ------------------------------------------------------------------------ perspective


@pytest.mark.parametrize("fov, aspect, near, far", [
    (60.0, 4 / 3, 0.1, 100.0), (90.0, 1.0, 1.0, 10.0), (35.0, 0.5, 2.5, 7.0)])
def test_perspective_matches_gluperspective_man_page(fov, aspect, near, far):
    f = 1.0 / math.tan(math.radians(fov) / 2)   # cotangent(fovy / 2)
    expect = np.array([
        [f / aspect, 0, 0, 0],
        [0, f, 0, 0],
        [0, 0, (far + near) / (near - far), 2 * far * near / (near - far)],
        [0, 0, -1, 0],
    ])
    np.testing.assert_allclose(transforms.perspective(fov, aspect, near, far), expect,
                               rtol=1e-14, atol=0)


@pytest.mark.parametrize("fov, aspect, near, far", [
    (60.0, 4 / 3, 0.1, 100.0), (90.0, 1.0, 1.0, 10.0), (35.0, 0.5, 2.5, 7.0)])
def test_perspective_frustum_corners(fov, aspect, near, far):
    p = transforms.perspective(fov, aspect, near, far)
    for d, z_ndc in ((near, -1.0), (far, 1.0)):
        top = d * math.tan(math.radians(fov) / 2)
        right = top * aspect
        assert apply(p, (0, 0, -d))[2] == pytest.approx(z_ndc, abs=1e-12)
        np.testing.assert_allclose(apply(p, (right, top, -d)), [1, 1, z_ndc], atol=1e-12)
        np.testing.assert_allclose(apply(p, (-right, -top, -d)), [-1, -1, z_ndc], atol=1e-12)
    # Depth is monotonic: farther points get larger NDC z.
    zs = [apply(p, (0, 0, -d))[2] for d in np.linspace(near, far, 20)]
    assert np.all(np.diff(zs) > 0)
    # w is the eye-space distance along the view axis.
    assert (p @ np.array([0.3, -0.2, -4.0, 1.0]))[3] == pytest.approx(4.0)


# ------------------------------------------------------------------------ orthographic


@pytest.mark.parametrize("height, aspect, near, far", [
    (2.0, 1.0, 0.1, 100.0), (5.0, 16 / 9, 1.0, 3.0), (0.5, 0.25, 2.0, 40.0)])
def test_orthographic_matches_glortho_man_page(height, aspect, near, far):
    t = height / 2
    r = t * aspect
    left, right, bottom, top = -r, r, -t, t
    expect = np.array([
        [2 / (right - left), 0, 0, -(right + left) / (right - left)],
        [0, 2 / (top - bottom), 0, -(top + bottom) / (top - bottom)],
        [0, 0, -2 / (far - near), -(far + near) / (far - near)],
        [0, 0, 0, 1],
    ])
    m = transforms.orthographic(height, aspect, near, far)
    np.testing.assert_allclose(m, expect, rtol=1e-14, atol=1e-15)
    # Near plane to -1, far to +1, box corners to the NDC corners.
    np.testing.assert_allclose(apply(m, (r, t, -near)), [1, 1, -1], atol=1e-12)
    np.testing.assert_allclose(apply(m, (-r, -t, -far)), [-1, -1, 1], atol=1e-12)


def test_projection_matrix_picks_the_camera_projection():
    cam = SimpleNamespace(projection="orthographic", fov=60.0, height=3.0, near=0.5, far=9.0)
    np.testing.assert_array_equal(transforms.projection_matrix(cam, 1.5),
                                  transforms.orthographic(3.0, 1.5, 0.5, 9.0))
    cam.projection = "perspective"
    np.testing.assert_array_equal(transforms.projection_matrix(cam, 1.5),
                                  transforms.perspective(60.0, 1.5, 0.5, 9.0))


# ------------------------------------------------------------------------ model matrix


def test_rotations_are_right_handed_by_hand():
    m = transforms.model_matrix((0, 0, 0), (90, 0, 0), 1.0)
    np.testing.assert_allclose(apply(m, (0, 1, 0)), (0, 0, 1), atol=1e-12)   # y -> z
    m = transforms.model_matrix((0, 0, 0), (0, 90, 0), 1.0)
    np.testing.assert_allclose(apply(m, (0, 0, 1)), (1, 0, 0), atol=1e-12)   # z -> x
    m = transforms.model_matrix((0, 0, 0), (0, 0, 90), 1.0)
    np.testing.assert_allclose(apply(m, (1, 0, 0)), (0, 1, 0), atol=1e-12)   # x -> y


def test_model_matrix_order_by_hand():
    # p = (1, 1, 1); S [2, 3, 4] -> (2, 3, 4); Rx 90: (x, -z, y) = (2, -4, 3);
    # Ry 90: (z, y, -x) = (3, -4, -2); Rz 90: (-y, x, z) = (4, 3, -2); T -> (5, 5, 1).
    m = transforms.model_matrix((1, 2, 3), (90, 90, 90), (2, 3, 4))
    np.testing.assert_allclose(apply(m, (1, 1, 1)), (5, 5, 1), atol=1e-12)
    # x first, then y: Rx90 then Ry90 takes y to x (the reverse order would give z).
    m = transforms.model_matrix((0, 0, 0), (90, 90, 0), 1.0)
    np.testing.assert_allclose(apply(m, (0, 1, 0)), (1, 0, 0), atol=1e-12)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_model_matrix_is_t_rz_ry_rx_s(seed):
    rng = np.random.default_rng(seed)
    t = rng.uniform(-5, 5, 3)
    rot = rng.uniform(-180, 180, 3)
    s = rng.uniform(0.2, 3, 3)
    tm = np.identity(4)
    tm[:3, 3] = t
    sm = np.diag([s[0], s[1], s[2], 1.0])
    expect = (tm @ rodrigues((0, 0, 1), rot[2]) @ rodrigues((0, 1, 0), rot[1])
              @ rodrigues((1, 0, 0), rot[0]) @ sm)
    np.testing.assert_allclose(transforms.model_matrix(t, rot, s), expect, atol=1e-12)
    # A scalar scale is uniform.
    np.testing.assert_allclose(transforms.model_matrix(t, rot, 2.5),
                               transforms.model_matrix(t, rot, (2.5, 2.5, 2.5)), atol=0)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_normal_matrix_keeps_normals_perpendicular(seed):
    rng = np.random.default_rng(seed)
    m = transforms.model_matrix(rng.uniform(-3, 3, 3), rng.uniform(-180, 180, 3),
                                (0.25, 3.0, 1.5))          # strongly non-uniform
    nm = transforms.normal_matrix(m)
    worst_naive = 0.0
    for _ in range(20):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        # Two tangents of the plane with normal n.
        t1 = np.cross(n, rng.normal(size=3))
        t2 = np.cross(n, t1)
        n_world = nm @ n
        n_world /= np.linalg.norm(n_world)
        for t in (t1, t2):
            tw = m[:3, :3] @ t
            tw /= np.linalg.norm(tw)
            assert abs(n_world @ tw) < 1e-12
            naive = m[:3, :3] @ n
            worst_naive = max(worst_naive, abs(naive @ tw) / np.linalg.norm(naive))
    assert worst_naive > 1e-3   # the plain model matrix would not do (the test bites)


def test_normal_matrix_of_a_rotation_is_the_rotation():
    m = transforms.model_matrix((4, 5, 6), (10, 20, 30), 1.0)
    np.testing.assert_allclose(transforms.normal_matrix(m), m[:3, :3], atol=1e-12)


# ------------------------------------------------------------------------ window


@pytest.mark.parametrize("width, height", [(640, 480), (7, 3), (1, 1)])
def test_to_window_maps_ndc_corners(width, height):
    ndc = np.array([[-1, 1], [1, 1], [-1, -1], [1, -1], [0, 0]], dtype=np.float64)
    got = transforms.to_window(ndc, width, height)
    expect = [[0, 0], [width, 0], [0, height], [width, height], [width / 2, height / 2]]
    np.testing.assert_allclose(got, expect, atol=1e-12)


def test_to_window_row_zero_is_the_top():
    # NDC y up: a point higher in NDC gets a smaller row.
    got = transforms.to_window(np.array([[0.0, 0.5], [0.0, -0.5]]), 100, 100)
    assert got[0, 1] < got[1, 1]
    np.testing.assert_allclose(got[:, 1], [25, 75])
    # The pixel centre (i + 0.5, j + 0.5) of pixel (0, 0) comes from the top-left.
    centre = transforms.to_window(np.array([[-1 + 1 / 10, 1 - 1 / 8]]), 10, 8)
    np.testing.assert_allclose(centre, [[0.5, 0.5]], atol=1e-12)
