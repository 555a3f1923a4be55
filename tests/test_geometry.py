"""The geometry stage: clipping in clip space, frustum and backface culling, to_screen."""
import math

import numpy as np
import pytest

from renderer import geometry, shading, transforms
from renderer.geometry import (CULL_BACK, CULL_FRONT, CULL_NONE, STAT_BACKFACE,
                               STAT_CLIPPED, STAT_CLIPPED_AWAY, STAT_DEGENERATE, STAT_DRAWN,
                               STAT_FROM_CLIP, STAT_FRUSTUM, STAT_IN)
from renderer.tolerances import GUARD_BAND

G = GUARD_BAND
clip_and_cull = geometry.clip_kernel(False)

# Plane k as an inside-positive function of a clip-space vertex, in the order the brief
# names them; written from SCENE_FORMAT.md / tolerances.py, not from geometry.py.
PLANES = {
    "near": lambda c: c[..., 2] + c[..., 3],
    "far": lambda c: c[..., 3] - c[..., 2],
    "left": lambda c: c[..., 0] + G * c[..., 3],
    "right": lambda c: G * c[..., 3] - c[..., 0],
    "bottom": lambda c: c[..., 1] + G * c[..., 3],
    "top": lambda c: G * c[..., 3] - c[..., 1],
}

# A fixed linear attribute function of clip coordinates: attrs = c @ LIN.T + OFF.
LIN = np.array([[0.3, -0.7, 0.2, 0.5], [1.1, 0.4, -0.6, 0.05], [-0.2, 0.9, 0.8, -0.3]])
OFF = np.array([0.25, -0.5, 1.0])


def lin_attrs(clip):
    return clip @ LIN.T + OFF


def run(clip, faces, attrs=None, cull=CULL_NONE, face_mat=None, n_mat=1):
    clip = np.ascontiguousarray(clip, dtype=np.float64).reshape(-1, 4)
    faces = np.ascontiguousarray(faces, dtype=np.int32).reshape(-1, 3)
    nv, nf = clip.shape[0], faces.shape[0]
    if attrs is None:
        attrs = np.zeros((nv, 0))
    attrs = np.ascontiguousarray(attrs, dtype=np.float64)
    materials = np.zeros((n_mat, shading.MAT_SIZE))
    materials[:, shading.MAT_MODE] = shading.UNLIT
    materials[:, shading.MAT_DIFFUSE:shading.MAT_DIFFUSE + 3] = 0.5
    if face_mat is None:
        face_mat = np.zeros(nf, np.int32)
    out = clip_and_cull(clip, attrs, faces, np.asarray(face_mat, np.int32),
                        np.arange(nf, dtype=np.int64), np.ascontiguousarray(clip[:, :3]),
                        materials, cull, np.zeros(3), np.array([0.0, 0.0, 1.0]), False,
                        np.zeros(3), np.zeros((0, 6)), np.zeros((0, 9)))
    tris, tri_colour, tri_mat, new_clip, new_attrs, stats = out
    return dict(tris=tris, tri_mat=tri_mat, new_clip=new_clip, new_attrs=new_attrs,
                stats=stats, verts=np.concatenate([clip, new_clip]),
                attrs=np.concatenate([attrs, new_attrs]), nv=nv)


def ndc_area2(v):
    """Twice the signed NDC area of each triangle (v : (T, 3, 4))."""
    x, y = v[..., 0] / v[..., 3], v[..., 1] / v[..., 3]
    return (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])


def inside_vertex(rng, w):
    return np.array([rng.uniform(-0.5, 0.5) * w, rng.uniform(-0.5, 0.5) * w,
                     rng.uniform(-0.5, 0.5) * w, w])


def outside_vertex(rng, plane, w):
    """A vertex outside ``plane`` (by half the band again) and inside the others."""
    c = inside_vertex(rng, w)
    far_out = rng.uniform(1.2, 2.0)
    axis, sign, limit = {"near": (2, -1, 1.0), "far": (2, 1, 1.0), "left": (0, -1, G),
                         "right": (0, 1, G), "bottom": (1, -1, G), "top": (1, 1, G)}[plane]
    c[axis] = sign * far_out * limit * w
    return c


def is_original(v, clip):
    return np.any(np.all(clip == v, axis=1))


# ------------------------------------------------------------------------ clipping


@pytest.mark.parametrize("plane", list(PLANES))
@pytest.mark.parametrize("n_out", [1, 2])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_clip_against_one_plane(plane, n_out, seed):
    rng = np.random.default_rng(seed)
    w = rng.uniform(0.5, 3.0, 3)
    verts = [outside_vertex(rng, plane, w[k]) if k < n_out else inside_vertex(rng, w[k])
             for k in range(3)]
    clip = np.array(verts)
    r = run(clip, [[0, 1, 2]], attrs=lin_attrs(clip))
    st = r["stats"]
    assert st[STAT_IN] == 1 and st[STAT_CLIPPED] == 1 and st[STAT_FRUSTUM] == 0
    # One vertex out: a quad (two triangles); two out: a triangle.
    assert len(r["tris"]) == (2 if n_out == 1 else 1)
    assert st[STAT_FROM_CLIP] == len(r["tris"]) == st[STAT_DRAWN]
    used = np.unique(r["tris"])
    v = r["verts"][used]
    scale = np.abs(clip).max()
    # Every output vertex satisfies every plane.
    for name, dist in PLANES.items():
        assert np.all(dist(v) >= -1e-12 * scale), name
    # Vertices inside stay; new vertices lie on the clipping plane, on an edge from an
    # inside vertex to an outside one.
    for k in range(n_out, 3):
        assert any(np.array_equal(x, clip[k]) for x in v)
    n_new = 0
    for x in v:
        if is_original(x, clip):
            assert not any(np.array_equal(x, clip[k]) for k in range(n_out))
            continue
        n_new += 1
        assert abs(PLANES[plane](x)) <= 1e-12 * scale
        on_edge = False
        for i in range(n_out, 3):
            for o in range(n_out):
                d = clip[o] - clip[i]
                t = (x - clip[i]) @ d / (d @ d)
                if -1e-12 <= t <= 1 + 1e-12 and np.abs(clip[i] + t * d - x).max() <= 1e-12 * scale:
                    on_edge = True
        assert on_edge
    assert n_new == 2
    # Attributes interpolated linearly in clip space.
    np.testing.assert_allclose(r["attrs"][used], lin_attrs(v), rtol=0, atol=1e-12 * scale)


def test_clipped_area_guard_band_plane():
    # NDC (w = 1) triangle reaching x = 1.5 G: the part beyond x = G is a similar triangle
    # scaled by 1/3, so 8/9 of the area remains.
    clip = np.array([[0, 0, 0, 1], [1.5 * G, 0, 0, 1], [0, 0.75 * G, 0, 1]], dtype=np.float64)
    r = run(clip, [[0, 1, 2]])
    area = 0.5 * ndc_area2(r["verts"][r["tris"]]).sum()
    total = 0.5 * 1.5 * G * 0.75 * G
    assert area == pytest.approx(total * 8 / 9, rel=1e-12)


def test_clipped_area_near_plane():
    # z = -3 + 2x + 2y over the triangle (0,0),(2,0),(0,2) (w = 1); z >= -1 keeps x + y >= 1:
    # area 2 - 1/2.
    clip = np.array([[0, 0, -3, 1], [2, 0, 1, 1], [0, 2, 1, 1]], dtype=np.float64)
    r = run(clip, [[0, 1, 2]])
    assert r["stats"][STAT_CLIPPED] == 1
    area = 0.5 * ndc_area2(r["verts"][r["tris"]]).sum()
    assert area == pytest.approx(1.5, rel=1e-12)
    assert np.all(PLANES["near"](r["verts"][r["tris"]]) >= -1e-12)


def test_clip_against_two_planes_at_once():
    # A corner cut by both the right and the top guard planes and the near plane.
    clip = np.array([[0, 0, 0, 1], [2 * G, 0, 0, 1], [0, 2 * G, -3, 1]], dtype=np.float64)
    r = run(clip, [[0, 1, 2]], attrs=lin_attrs(clip))
    v = r["verts"][np.unique(r["tris"])]
    for name, dist in PLANES.items():
        assert np.all(dist(v) >= -1e-12), name
    np.testing.assert_allclose(r["attrs"][np.unique(r["tris"])], lin_attrs(v), atol=1e-12)


# ------------------------------------------------------------------------ frustum culling


@pytest.mark.parametrize("plane", ["near", "far", "left", "right", "bottom", "top"])
def test_triangle_wholly_outside_one_frustum_plane_is_culled(plane):
    # Outside the real plane (|x| > w etc.) yet inside the guard band: still culled.
    axis, sign = {"near": (2, -1), "far": (2, 1), "left": (0, -1), "right": (0, 1),
                  "bottom": (1, -1), "top": (1, 1)}[plane]
    clip = np.array([[-0.3, -0.3, 0.1, 1], [0.4, -0.2, 0.2, 1.5], [0.0, 0.5, -0.2, 2]])
    for k, mult in enumerate((1.2, 1.5, 1.9)):
        clip[k, axis] = sign * mult * clip[k, 3]
    r = run(clip, [[0, 1, 2]])
    assert r["stats"][STAT_FRUSTUM] == 1
    assert len(r["tris"]) == 0 and len(r["new_clip"]) == 0
    assert r["stats"][STAT_CLIPPED] == 0


def test_triangle_overhanging_viewport_inside_guard_band_is_not_clipped():
    clip = np.array([[-0.5, -0.5, 0, 1], [3.0, -0.2, 0.3, 1], [0.2, 3.5, -0.3, 1]])
    assert G > 3.5
    r = run(clip, [[0, 1, 2]])
    st = r["stats"]
    assert st[STAT_CLIPPED] == 0 and st[STAT_FRUSTUM] == 0 and st[STAT_DRAWN] == 1
    assert len(r["new_clip"]) == 0
    assert sorted(r["tris"][0]) == [0, 1, 2]


def test_triangle_outside_two_planes_but_not_one_is_kept():
    # Each vertex is outside some real plane, but no plane has all three outside.
    clip = np.array([[1.5, 0, 0, 1], [0, 1.5, 0, 1], [-1.5, -1.5, 0, 1]])
    r = run(clip, [[0, 1, 2]])
    assert r["stats"][STAT_FRUSTUM] == 0 and r["stats"][STAT_DRAWN] == 1


# ------------------------------------------------------------------------ backface culling


CCW = np.array([[0, 0, 0, 1], [0.5, 0, 0, 1], [0, 0.5, 0, 1]], dtype=np.float64)


@pytest.mark.parametrize("cull, keep_ccw, keep_cw", [
    (CULL_BACK, True, False), (CULL_FRONT, False, True), (CULL_NONE, True, True)])
def test_backface_culling_by_ndc_winding(cull, keep_ccw, keep_cw):
    for faces, keep in (([0, 1, 2], keep_ccw), ([0, 2, 1], keep_cw)):
        r = run(CCW, [faces], cull=cull)
        assert len(r["tris"]) == int(keep)
        assert r["stats"][STAT_BACKFACE] == int(not keep)


@pytest.mark.parametrize("cull, keep_ccw, keep_cw", [
    (CULL_BACK, True, False), (CULL_FRONT, False, True), (CULL_NONE, True, True)])
def test_backface_culling_of_clipped_triangles(cull, keep_ccw, keep_cw):
    # CCW in NDC, crossing the near plane; its clipped pieces keep the winding.
    clip = np.array([[-0.5, -0.5, -3, 1], [0.5, -0.5, 0.5, 1], [0, 0.5, 0.5, 1]])
    for faces, keep, sign in (([0, 1, 2], keep_ccw, 1), ([0, 2, 1], keep_cw, -1)):
        r = run(clip, [faces], cull=cull)
        assert r["stats"][STAT_CLIPPED] == 1
        assert (len(r["tris"]) > 0) == keep
        assert r["stats"][STAT_BACKFACE] == int(not keep)
        if keep:
            assert np.all(sign * ndc_area2(r["verts"][r["tris"]]) > 0)


def test_backface_culling_with_a_real_camera():
    # A world triangle wound counter-clockwise as seen from the eye is a front face.
    view = transforms.look_at((1, 2, 6), (0, 0, 0), (0, 1, 0))
    proj = transforms.perspective(50, 1.3, 0.1, 50)
    eye = np.array([1.0, 2.0, 6.0])
    p = np.array([[-1.0, -1, 0], [1, -1, 0], [0, 1, 0.5]])
    normal = np.cross(p[1] - p[0], p[2] - p[0])
    assert normal @ (eye - p.mean(axis=0)) > 0          # faces the eye
    clip = (proj @ view @ np.c_[p, np.ones(3)].T).T
    assert len(run(clip, [[0, 1, 2]], cull=CULL_BACK)["tris"]) == 1
    assert len(run(clip, [[0, 2, 1]], cull=CULL_BACK)["tris"]) == 0
    assert len(run(clip, [[0, 1, 2]], cull=CULL_FRONT)["tris"]) == 0


# ------------------------------------------------------------------------ shared edges


@pytest.mark.parametrize("plane", ["near", "right", "top"])
def test_shared_clipped_edge_gets_bit_identical_vertices(plane):
    rng = np.random.default_rng(7)
    for trial in range(40):
        w = rng.uniform(0.5, 3.0, 4)
        a = inside_vertex(rng, w[0])
        b = outside_vertex(rng, plane, w[1])
        # c and d on opposite sides of a-b, both inside.
        c = inside_vertex(rng, w[2])
        d = inside_vertex(rng, w[3])
        clip = np.array([a, b, c, d])
        attrs = np.ascontiguousarray(lin_attrs(clip) + rng.normal(size=(4, 3)))
        r = run(clip, [[0, 1, 2], [1, 0, 3]], attrs=attrs, face_mat=[0, 1], n_mat=2)
        new = r["new_clip"]
        scale = np.abs(clip).max()
        found = {0: [], 1: []}
        # New vertices by polygon: tri_mat tells which face each fan triangle came from.
        for face in (0, 1):
            idx = np.unique(r["tris"][r["tri_mat"] == face]) - r["nv"]
            for k in idx[idx >= 0]:
                x = new[k]
                if is_original(x, clip):
                    continue      # polygons carry copies of their inside vertices
                dab = b - a
                t = (x - a) @ dab / (dab @ dab)
                if np.abs(a + t * dab - x).max() <= 1e-9 * scale:
                    found[face].append(k)
        assert len(found[0]) == 1 and len(found[1]) == 1, trial
        k0, k1 = found[0][0], found[1][0]
        assert new[k0].tobytes() == new[k1].tobytes(), trial
        assert r["new_attrs"][k0].tobytes() == r["new_attrs"][k1].tobytes(), trial


# ------------------------------------------------------------------------ behind the eye


@pytest.mark.parametrize("eye_pts", [
    [[0, 0, -5], [1, 0, -5], [0.5, 1, 2]],        # one vertex behind the eye
    [[0, 0, -5], [1, 0, 3], [0.5, 1, 2]],         # two behind
    [[-3, -1, 1], [3, -1, -4], [0, 3, 0.05]],     # straddling the eye plane widely
])
def test_vertex_behind_the_eye_gives_only_w_positive(eye_pts):
    near = 0.1
    proj = transforms.perspective(60, 1.0, near, 100)
    p = np.asarray(eye_pts, dtype=np.float64)
    clip = (proj @ np.c_[p, np.ones(3)].T).T
    assert np.any(clip[:, 3] < 0)
    r = run(clip, [[0, 1, 2]], attrs=lin_attrs(clip))
    assert len(r["tris"]) >= 1
    v = r["verts"][r["tris"]].reshape(-1, 4)
    assert np.all(v[:, 3] > 0)
    assert np.all(v[:, 3] >= near * (1 - 1e-9))     # nothing nearer than the near plane
    np.testing.assert_allclose(r["attrs"][r["tris"]].reshape(-1, 3), lin_attrs(v), atol=1e-9)


def test_triangle_wholly_behind_the_eye_is_culled():
    proj = transforms.perspective(60, 1.0, 0.1, 100)
    p = np.array([[0, 0, 5], [1, 0, 5], [0, 1, 3]], dtype=np.float64)
    clip = (proj @ np.c_[p, np.ones(3)].T).T
    r = run(clip, [[0, 1, 2]])
    assert len(r["tris"]) == 0 and r["stats"][STAT_FRUSTUM] == 1


# ------------------------------------------------------------------------ degenerate


@pytest.mark.parametrize("clip", [
    [[0.1, 0.2, 0, 1], [0.1, 0.2, 0, 1], [0.5, -0.3, 0.2, 1]],          # repeated vertex
    [[0, 0, 0, 1], [0.25, 0.25, 0.1, 1], [0.5, 0.5, 0.3, 1]],           # collinear
    [[0.25, 0.125, 0.5, 1], [0.5, 0.25, 1.0, 2], [1.0, 0.5, 2.0, 4]],   # on one eye ray
    [[0, 0, -3, 1], [0.25, 0.25, 0, 1], [0.5, 0.5, 0.5, 1]],            # collinear, clipped
])
@pytest.mark.parametrize("cull", [CULL_NONE, CULL_BACK])
def test_degenerate_triangles_are_counted_not_emitted(clip, cull):
    clip = np.array(clip, dtype=np.float64)
    r = run(clip, [[0, 1, 2]], cull=cull)
    assert len(r["tris"]) == 0
    assert r["stats"][STAT_DEGENERATE] == 1
    assert r["stats"][STAT_BACKFACE] == 0 and r["stats"][STAT_DRAWN] == 0


def test_stats_add_up():
    rng = np.random.default_rng(3)
    clip = np.c_[rng.uniform(-6, 6, (300, 3)), rng.uniform(-1, 2, 300)]
    faces = rng.integers(0, 300, (400, 3))
    r = run(clip, faces, cull=CULL_BACK)
    st = r["stats"]
    assert st[STAT_IN] == 400
    as_is = st[STAT_DRAWN] - st[STAT_FROM_CLIP]
    assert as_is == np.count_nonzero(r["tris"][:, 0] < r["nv"])
    # Each clipped polygon is a fan around its first new vertex.
    polygons = len(np.unique(r["tris"][r["tris"][:, 0] >= r["nv"], 0]))
    assert 0 < polygons <= st[STAT_CLIPPED]
    # Every face ends in exactly one way.
    assert st[STAT_IN] == (st[STAT_FRUSTUM] + st[STAT_BACKFACE] + st[STAT_DEGENERATE]
                           + st[STAT_CLIPPED_AWAY] + as_is + polygons)
    v = r["verts"][r["tris"]].reshape(-1, 4)
    assert np.all(v[:, 3] > 0)
    for name, dist in PLANES.items():
        assert np.all(dist(v) >= -1e-9 * np.abs(v).max()), name


# ------------------------------------------------------------------------ to_screen


@pytest.mark.parametrize("perspective_correct", [True, False])
def test_to_screen(perspective_correct):
    rng = np.random.default_rng(5)
    clip = np.c_[rng.uniform(-2, 2, (20, 3)), rng.uniform(0.2, 3, 20)]
    clip[3, 3] = -1.0
    clip[4, 3] = 0.0
    attrs = rng.normal(size=(20, 3))
    screen, sattrs = geometry.to_screen(clip, attrs, 64, 48, perspective_correct)
    ok = clip[:, 3] > 0
    w = clip[ok, 3]
    np.testing.assert_allclose(screen[ok, :2],
                               transforms.to_window(clip[ok, :2] / w[:, None], 64, 48),
                               rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(screen[ok, 2], clip[ok, 2] / w, rtol=1e-13)
    np.testing.assert_allclose(screen[ok, 3], 1 / w, rtol=1e-13)
    expect = attrs[ok] / w[:, None] if perspective_correct else attrs[ok]
    np.testing.assert_allclose(sattrs[ok], expect, rtol=1e-13)
    assert np.all(screen[~ok] == 0)


# ------------------------------------------------------------------------ threads


@pytest.mark.parametrize("parts", [2, 3, 7])
@pytest.mark.parametrize("cull", [CULL_NONE, CULL_BACK])
def test_threaded_cull_and_clip_equals_one_thread(parts, cull):
    from concurrent.futures import ThreadPoolExecutor
    rng = np.random.default_rng(parts * 10 + cull)
    nv, nf = 300, 500
    w = rng.uniform(-0.3, 3.0, nv)              # some vertices behind the eye
    clip = np.c_[rng.uniform(-6, 6, (nv, 3)) * np.abs(w)[:, None], w]
    clip[:40, :3] = rng.uniform(-0.5, 0.5, (40, 3)) * np.abs(w[:40, None])  # inside
    faces = rng.integers(0, nv, (nf, 3)).astype(np.int32)
    attrs = lin_attrs(clip)
    order = rng.permutation(nf).astype(np.int64)
    materials = np.zeros((2, shading.MAT_SIZE))
    materials[:, shading.MAT_MODE] = [shading.UNLIT, shading.FLAT]
    materials[:, shading.MAT_DIFFUSE:shading.MAT_DIFFUSE + 3] = [[0.5, 0.2, 0.1], [0.3, 0.6, 0.9]]
    face_mat = rng.integers(0, 2, nf).astype(np.int32)
    args = (clip, attrs, faces, face_mat, order, np.ascontiguousarray(clip[:, :3]), materials,
            cull, np.zeros(3), np.array([0.0, 0.0, 1.0]), False, np.full(3, 0.1),
            np.array([[0.0, 0.0, 1.0, 1.0, 1.0, 1.0]]), np.zeros((0, 9)), True)
    one = geometry.cull_and_clip(*args)
    assert one[5][STAT_CLIPPED] > 50 and one[5][STAT_DRAWN] > 50   # the case is exercised
    with ThreadPoolExecutor(2) as pool:
        many = geometry.cull_and_clip(*args, pool=pool, parts=parts)
    for a, b in zip(one, many):
        np.testing.assert_array_equal(a, b)
    # In face order, the per-piece counts come from classification instead of a pass.
    in_order = args[:4] + (np.arange(nf, dtype=np.int64),) + args[5:]
    one = geometry.cull_and_clip(*in_order)
    with ThreadPoolExecutor(2) as pool:
        many = geometry.cull_and_clip(*in_order, pool=pool, parts=parts, order_is_faces=True)
    for a, b in zip(one, many):
        np.testing.assert_array_equal(a, b)


def test_vertex_codes_are_the_outcodes():
    rng = np.random.default_rng(3)
    w = rng.uniform(-1, 3, 2000)
    clip = np.c_[rng.uniform(-6, 6, (2000, 3)) * np.abs(w)[:, None], w]
    clip[:20, 3] = 0.0
    clip[20:40, 0] = G * clip[20:40, 3]                 # exactly on a guard plane
    clip[40:60, 2] = -clip[40:60, 3]                    # exactly on near
    codes, ndc = np.empty(2000, np.int32), np.empty((2000, 2))
    geometry.vertex_codes(clip, 0, 2000, codes, ndc)
    for i in range(2000):
        want = geometry._outcode(clip[i], 1.0) | (geometry._outcode(clip[i], G) << 8)
        if clip[i, 3] <= 0:
            want |= 1 | (1 << 8)
        assert codes[i] == want, i
    front = clip[:, 3] > 0
    np.testing.assert_array_equal(ndc[front], clip[front, :2] / clip[front, 3:])
    assert np.all(ndc[~front] == 0)


def unit_as_normalize3(vec):
    """shading.normalize3's operations in its order, in Python floats."""
    x, y, z = (float(c) for c in vec)
    length = math.sqrt(x * x + y * y + z * z)
    if length < 1e-20:
        return 0.0, 0.0, 0.0
    inv = 1.0 / length
    return x * inv, y * inv, z * inv


@pytest.mark.parametrize("ortho", [False, True])
@pytest.mark.parametrize("split", [False, True])
def test_gouraud_vertices_are_lit_as_light_terms_lights_them(ortho, split):
    """vertex_attributes lights Gouraud vertices a block at a time (shading.light_span,
    vectorised): each vertex's colour is light_terms' to the bit, across blocks and runs
    of materials (a Phong run between two Gouraud runs of other materials), a zero
    normal, a vertex at a point light, and a share [lo, hi) that starts mid-block."""
    from test_shading import material_row, unit
    rng = np.random.default_rng(7 + 2 * ortho + split)
    nv = 300
    pos = rng.normal(size=(nv, 3)) * 2
    nrm = rng.normal(size=(nv, 3))
    nrm[17] = 0.0                                   # no normal
    uvs = np.zeros((nv, 2))
    tans = np.zeros((nv, 4))
    opos = np.zeros((nv, 3))
    vert_mat = np.zeros(nv, np.int32)
    vert_mat[100:150] = 1                           # a Phong run
    vert_mat[150:] = 2
    materials = np.array([
        material_row(rng.uniform(0, 1, 3), rng.uniform(0, 1, 3), [0.6] * 3, 24.0,
                     mode=shading.GOURAUD),
        material_row([0.5] * 3, [0.5] * 3, [0.5] * 3, 8.0, mode=shading.PHONG),
        material_row(rng.uniform(0, 1, 3), rng.uniform(0, 1, 3), [0.3, 0.2, 0.1], 7.5,
                     mode=shading.GOURAUD)])
    ambient = rng.uniform(0, 0.3, 3)
    dirl = np.array([[*unit(rng.normal(size=3)), *rng.uniform(0, 1, 3)] for _ in range(2)])
    ptl = np.array([[*(rng.normal(size=3) * 2), *rng.uniform(0, 1, 3),
                     *rng.uniform(0.1, 1, 3)]])
    pos[40] = ptl[0, :3]                            # the light at the vertex
    eye = np.array([0.5, 4.0, 6.0])
    view_dir = unit([0.1, 0.6, 0.8])
    col_d, col_s, size = (0, 3, 6) if split else (0, -1, 3)
    out = np.full((nv, size), np.nan)
    lo, hi = 9, nv
    geometry.vertex_attributes(pos, nrm, uvs, tans, opos, vert_mat, materials, eye,
                               view_dir, ortho, ambient, dirl, ptl, col_d, col_s, -1, -1,
                               -1, -1, -1, lo, hi, out)
    assert np.isnan(out[:lo]).all()
    for i in range(lo, hi):
        if vert_mat[i] == 1:
            np.testing.assert_array_equal(out[i], 0.0)   # Phong: nothing to interpolate here
            continue
        n = unit_as_normalize3(nrm[i])
        v = view_dir if ortho else unit_as_normalize3(eye - pos[i])
        d_s = np.array(shading.light_terms(*pos[i], *n, *v, materials[vert_mat[i]], ambient,
                                           dirl, ptl))
        want = d_s if split else d_s[:3] + d_s[3:]
        np.testing.assert_array_equal(out[i], want, err_msg=f"vertex {i}")
