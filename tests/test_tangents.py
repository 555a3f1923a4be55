"""Per-vertex tangent frames (Lengyel's method): directions, handedness, seams,
degenerate UVs and the perpendicular fallback, checked against hand-derived frames."""
import math

import numpy as np
import pytest

from renderer.tangents import vertex_tangents

# A unit quad in the XY plane facing +z, as two triangles (counter-clockwise).
QUAD_P = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=np.float64)
QUAD_N = np.tile([0.0, 0.0, 1.0], (4, 1))
QUAD_F = np.array([[0, 1, 2], [0, 2, 3]])


def bitangent(frames, normals):
    n = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    return frames[:, 3:4] * np.cross(n, frames[:, :3])


def test_quad_with_u_along_x_and_v_along_y():
    frames = vertex_tangents(QUAD_P, QUAD_N, QUAD_P[:, :2], QUAD_F)
    assert frames.shape == (4, 4) and frames.dtype == np.float64
    np.testing.assert_allclose(frames, np.tile([1.0, 0.0, 0.0, 1.0], (4, 1)), atol=1e-15)
    np.testing.assert_allclose(bitangent(frames, QUAD_N), np.tile([0, 1.0, 0], (4, 1)),
                               atol=1e-15)


def test_mirrored_u_gives_negative_handedness():
    uvs = QUAD_P[:, :2].copy()
    uvs[:, 0] = 1.0 - uvs[:, 0]  # u runs along -x; v still along +y
    frames = vertex_tangents(QUAD_P, QUAD_N, uvs, QUAD_F)
    np.testing.assert_allclose(frames, np.tile([-1.0, 0.0, 0.0, -1.0], (4, 1)), atol=1e-15)
    # The bitangent w (n x t) still points along increasing v.
    np.testing.assert_allclose(bitangent(frames, QUAD_N), np.tile([0, 1.0, 0], (4, 1)),
                               atol=1e-15)


def test_mirrored_v_gives_negative_handedness():
    uvs = QUAD_P[:, :2].copy()
    uvs[:, 1] = 1.0 - uvs[:, 1]
    frames = vertex_tangents(QUAD_P, QUAD_N, uvs, QUAD_F)
    np.testing.assert_allclose(frames, np.tile([1.0, 0.0, 0.0, -1.0], (4, 1)), atol=1e-15)


def test_rotated_and_scaled_uvs():
    """u along (1, 1)/sqrt2 of the quad, v along (-1, 1)/sqrt2, UVs stretched 3x in u."""
    c = s = 1 / math.sqrt(2)
    uvs = np.stack([(QUAD_P[:, 0] * c + QUAD_P[:, 1] * s) * 3.0,
                    -QUAD_P[:, 0] * s + QUAD_P[:, 1] * c], axis=1)
    frames = vertex_tangents(QUAD_P, QUAD_N, uvs, QUAD_F)
    np.testing.assert_allclose(frames, np.tile([c, s, 0.0, 1.0], (4, 1)), atol=1e-12)


def test_gram_schmidt_against_a_tilted_normal():
    normals = np.tile([0.0, 0.6, 0.8], (4, 1)) * 5.0  # not unit length on purpose
    frames = vertex_tangents(QUAD_P, normals, QUAD_P[:, :2], QUAD_F)
    np.testing.assert_allclose(frames, np.tile([1.0, 0.0, 0.0, 1.0], (4, 1)), atol=1e-15)
    normals = np.tile([0.6, 0.0, 0.8], (4, 1))  # tilted toward +x: t loses its n part
    frames = vertex_tangents(QUAD_P, normals, QUAD_P[:, :2], QUAD_F)
    np.testing.assert_allclose(frames, np.tile([0.8, 0.0, -0.6, 1.0], (4, 1)), atol=1e-15)


def test_uv_seam_keeps_separate_tangents():
    """Two quads side by side sharing the edge x = 1 by position but not by vertex: the
    left one mapped u along +x, the right one mirrored (u along -x). Each side's copy of
    the seam vertices keeps its own side's frame."""
    left = QUAD_P
    right = QUAD_P + [1.0, 0.0, 0.0]
    positions = np.concatenate([left, right])
    normals = np.tile([0.0, 0.0, 1.0], (8, 1))
    uv_left = left[:, :2]
    uv_right = np.stack([1.0 - (right[:, 0] - 1.0), right[:, 1]], axis=1)
    uvs = np.concatenate([uv_left, uv_right])
    faces = np.concatenate([QUAD_F, QUAD_F + 4])
    frames = vertex_tangents(positions, normals, uvs, faces)
    # Vertices 1, 2 (left) and 4, 7 (right) sit on the seam at the same positions.
    np.testing.assert_array_equal(positions[[1, 2]], positions[[4, 7]])
    np.testing.assert_allclose(frames[:4], np.tile([1.0, 0, 0, 1.0], (4, 1)), atol=1e-15)
    np.testing.assert_allclose(frames[4:], np.tile([-1.0, 0, 0, -1.0], (4, 1)), atol=1e-15)
    # Welded (one vertex per position) the seam frames would mix; they do not here.
    assert not np.allclose(frames[1], frames[4])


@pytest.mark.parametrize("wobble", [0.0, 1e-14, 1e-13])
def test_degenerate_uv_triangle_contributes_nothing(wobble):
    """A third triangle with its UVs on a line (or within rounding of one) shares vertex 2
    with the quad; its wild (or infinite) dP/du must not disturb the quad's frames."""
    positions = np.concatenate([QUAD_P, [[2.0, 5.0, 3.0], [-4.0, 1.0, 7.0]]])
    normals = np.tile([0.0, 0.0, 1.0], (6, 1))
    # (1, 1), (1.5, 1.5 + wobble), (2, 2)
    uvs = np.concatenate([QUAD_P[:, :2], [[1.5, 1.5 + wobble], [2.0, 2.0]]])
    faces = np.concatenate([QUAD_F, [[2, 4, 5]]])
    frames = vertex_tangents(positions, normals, uvs, faces)
    np.testing.assert_allclose(frames[:4], np.tile([1.0, 0, 0, 1.0], (4, 1)), atol=1e-15)
    # Vertices 4 and 5 have no usable tangent: a unit vector perpendicular to n, w = 1.
    for k in (4, 5):
        assert np.linalg.norm(frames[k, :3]) == pytest.approx(1.0, abs=1e-15)
        assert abs(frames[k, :3] @ normals[k]) < 1e-15
        assert frames[k, 3] == 1.0


def test_vertices_without_faces_get_a_perpendicular_fallback():
    normals = np.array([[0, 0, 1.0], [1.0, 0, 0], [0.3, -0.4, 0.5], [0, 0, 0], [1, 1, 1.0]])
    positions = np.zeros((5, 3))
    uvs = np.zeros((5, 2))
    frames = vertex_tangents(positions, normals, uvs, np.zeros((0, 3), dtype=np.int64))
    assert np.all(np.isfinite(frames))
    np.testing.assert_allclose(np.linalg.norm(frames[:, :3], axis=1), 1.0, atol=1e-15)
    unit_n = normals[[0, 1, 2, 4]] / np.linalg.norm(normals[[0, 1, 2, 4]], axis=1)[:, None]
    np.testing.assert_allclose(np.einsum("ij,ij->i", frames[[0, 1, 2, 4], :3], unit_n), 0.0,
                               atol=1e-15)
    np.testing.assert_array_equal(frames[:, 3], 1.0)


def test_tangent_parallel_to_the_normal_falls_back():
    """dP/du along +z with the normal +z: nothing left after Gram-Schmidt."""
    positions = np.array([[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])
    normals = np.tile([0.0, 0.0, 1.0], (3, 1))
    uvs = np.array([[0, 0], [1.0, 0], [0, 1.0]])
    frames = vertex_tangents(positions, normals, uvs, [[0, 1, 2]])
    np.testing.assert_allclose(np.linalg.norm(frames[:, :3], axis=1), 1.0, atol=1e-15)
    np.testing.assert_allclose(frames[:, :3] @ [0, 0, 1.0], 0.0, atol=1e-15)
    np.testing.assert_array_equal(frames[:, 3], 1.0)


def uv_sphere(n_lon=24, n_lat=12):
    """A UV sphere with per-corner vertices: a (n_lat + 1) x (n_lon + 1) grid, the column
    u = 1 duplicating u = 0 (the seam) and the pole rows one vertex per column.
    u = lon / 2 pi (around +z, from +x toward +y), v = 1 - lat / pi from the south pole."""
    lat = np.linspace(0.0, math.pi, n_lat + 1)        # 0 at the north pole (+z)
    lon = np.linspace(0.0, 2 * math.pi, n_lon + 1)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    positions = np.stack([np.sin(la) * np.cos(lo), np.sin(la) * np.sin(lo), np.cos(la)],
                         axis=2).reshape(-1, 3)
    uvs = np.stack([lo / (2 * math.pi), 1.0 - la / math.pi], axis=2).reshape(-1, 2)
    faces = []
    for r in range(n_lat):
        for c in range(n_lon):
            a = r * (n_lon + 1) + c
            b, d, e = a + 1, a + n_lon + 1, a + n_lon + 2
            faces += [[a, d, e], [a, e, b]]
    return positions, positions.copy(), uvs, np.array(faces), la.ravel(), lo.ravel()


def test_sphere_tangents_are_unit_perpendicular_and_point_east():
    positions, normals, uvs, faces, lat, lon = uv_sphere()
    frames = vertex_tangents(positions, normals, uvs, faces)
    assert np.all(np.isfinite(frames))
    np.testing.assert_allclose(np.linalg.norm(frames[:, :3], axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.einsum("ij,ij->i", frames[:, :3], normals), 0.0, atol=1e-12)
    assert set(np.unique(frames[:, 3])) <= {-1.0, 1.0}
    # Away from the poles t follows dP/du, east = (-sin lon, cos lon, 0), up to the
    # facets: each face's dP/du is along its chords, so allow half a facet's longitude
    # (the seam columns see faces on one side only). v increases northward, so
    # b = n x t points north: right-handed, w = +1.
    body = (lat > 1e-9) & (lat < math.pi - 1e-9)
    east = np.stack([-np.sin(lon), np.cos(lon), np.zeros_like(lon)], axis=1)
    angle = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", frames[:, :3], east), -1, 1)))
    assert angle[body].max() < 0.5 * 360 / 24
    np.testing.assert_array_equal(frames[body, 3], 1.0)
    # The seam columns (u = 0 and u = 1 at the same positions) are separate vertices,
    # each with the frame of its own side's faces (mirror images of one another, equal
    # only on the equator, where the faces are symmetric).
    seam0 = np.arange(0, len(positions), 24 + 1)[1:-1]
    np.testing.assert_allclose(positions[seam0], positions[seam0 + 24], atol=1e-15)
    assert np.linalg.norm(frames[seam0, :3] - frames[seam0 + 24, :3], axis=1).max() > 0.1
    # Mirror images exactly: the u = 1 side's faces are the u = 0 side's reflected in
    # the seam's meridian plane y = 0 (M = diag(1, -1, 1)) with u running the other way,
    # so t' = -M t = (-t_x, t_y, -t_z); equal (t = east = +y) on the equator only.
    np.testing.assert_allclose(frames[seam0 + 24, :3], frames[seam0, :3] * [-1, 1, -1],
                               atol=1e-12)
    equator = np.abs(positions[seam0, 2]) < 1e-9
    assert equator.sum() == 1
    np.testing.assert_allclose(frames[seam0[equator], :3], [[0, 1, 0]], atol=1e-12)
    differ = np.linalg.norm(frames[seam0, :3] - frames[seam0 + 24, :3], axis=1)
    assert (differ[~equator] > 0.01).all()


def test_fine_sphere_tangents_converge_to_east():
    positions, normals, uvs, faces, lat, lon = uv_sphere(96, 48)
    frames = vertex_tangents(positions, normals, uvs, faces)
    body = (lat > 1e-9) & (lat < math.pi - 1e-9)
    east = np.stack([-np.sin(lon), np.cos(lon), np.zeros_like(lon)], axis=1)
    angle = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", frames[:, :3], east), -1, 1)))
    assert angle[body].max() < 0.5 * 360 / 96
    np.testing.assert_allclose(np.einsum("ij,ij->i", frames[:, :3], normals), 0.0, atol=1e-12)


def test_bad_shapes_raise_value_error():
    with pytest.raises(ValueError):
        vertex_tangents(QUAD_P, QUAD_N[:3], QUAD_P[:, :2], QUAD_F)
    with pytest.raises(ValueError):
        vertex_tangents(QUAD_P, QUAD_N, QUAD_P, QUAD_F)
    with pytest.raises(ValueError):
        vertex_tangents(QUAD_P, QUAD_N, QUAD_P[:, :2], QUAD_F + 2)
    with pytest.raises(ValueError):
        vertex_tangents(QUAD_P, QUAD_N, QUAD_P[:, :2], QUAD_F.astype(float))
