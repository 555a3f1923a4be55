"""Per-vertex tangent frames for tangent-space normal mapping.

Lengyel's method (E. Lengyel, "Computing Tangent Space Basis Vectors for an Arbitrary
Mesh", Terathon Software, 2001; also "Mathematics for 3D Game Programming and Computer
Graphics", section 7.8): for a triangle with corners P0, P1, P2 and texture coordinates
(u_k, v_k), with E1 = P1 - P0, E2 = P2 - P0 and (s1, t1), (s2, t2) their UV deltas,

    T = dP/du = ( t2 E1 - t1 E2) / (s1 t2 - s2 t1)
    B = dP/dv = (-s2 E1 + s1 E2) / (s1 t2 - s2 t1)

Each face adds its T and B to its three vertices; at each vertex T is made orthogonal to
the (unit) vertex normal N by Gram-Schmidt, T' = normalize(T - N (N.T)), and the
handedness w = sign((N x T') . B) says whether the bitangent is N x T' (w = +1) or its
opposite (mirrored UVs, w = -1); a shader takes B' = w (N x T').

Vertices are per corner (a UV seam is two vertices), so seams keep separate frames.
"""
import numpy as np

from .tolerances import MIN_NORMAL_LENGTH, MIN_TANGENT_FRACTION, MIN_UV_SINE


def _unit(vectors, min_length):
    """Rows of ``vectors`` (n, 3) normalised; (unit rows, lengths, usable mask)."""
    length = np.linalg.norm(vectors, axis=1)
    usable = np.isfinite(length) & (length > min_length)
    unit = np.zeros_like(vectors)
    unit[usable] = vectors[usable] / length[usable, None]
    return unit, length, usable


def _perpendicular(normals):
    """A unit vector perpendicular to each unit row of ``normals`` (zero rows: +x).

    The coordinate axis least aligned with the normal, minus its normal component.
    """
    axis = np.argmin(np.abs(normals), axis=1)
    pick = np.zeros_like(normals)
    pick[np.arange(len(normals)), axis] = 1.0
    pick -= normals * np.einsum("ij,ij->i", normals, pick)[:, None]
    unit, _, usable = _unit(pick, 0.0)
    unit[~usable] = (1.0, 0.0, 0.0)
    return unit


def _accumulate(faces, per_face, n_vertices):
    """Sum (F, k) per-face rows onto each face's three vertices: (V, k) float64."""
    corners = faces.ravel()
    per_corner = np.repeat(per_face, 3, axis=0)
    return np.stack([np.bincount(corners, weights=per_corner[:, k], minlength=n_vertices)
                     for k in range(per_face.shape[1])], axis=1).reshape(n_vertices, -1)


def vertex_tangents(positions, normals, uvs, faces):
    """Per-vertex tangent frames (Lengyel), for tangent-space normal maps.

    Parameters
    ----------
    positions : (V, 3) float, vertex positions (any units)
    normals   : (V, 3) float, vertex normals (need not be unit length)
    uvs       : (V, 2) float, texture coordinates, u right and v up in the image
    faces     : (F, 3) int, vertex indices per triangle

    Returns
    -------
    numpy.ndarray, shape (V, 4), dtype float64
        (tx, ty, tz, w): the unit tangent, perpendicular to the normal, pointing along
        increasing u, and w = +1 or -1, the handedness: the bitangent (direction of
        increasing v) is w * cross(n, t). Faces with degenerate UVs contribute nothing; a
        vertex with no usable tangent (no faces, only degenerate ones, tangents that
        cancel or are parallel to the normal) gets some unit vector perpendicular to its
        normal and w = +1.

    Raises
    ------
    ValueError
        Arrays of the wrong shape, or face indices out of range.
    """
    positions = np.asarray(positions, dtype=np.float64)
    normals = np.asarray(normals, dtype=np.float64)
    uvs = np.asarray(uvs, dtype=np.float64)
    faces = np.asarray(faces)
    n_vertices = positions.shape[0] if positions.ndim == 2 else -1
    if positions.shape != (n_vertices, 3) or normals.shape != (n_vertices, 3) \
            or uvs.shape != (n_vertices, 2):
        raise ValueError(f"expected positions (V, 3), normals (V, 3) and uvs (V, 2), got "
                         f"{positions.shape}, {normals.shape} and {uvs.shape}")
    faces = faces.reshape(-1, 3) if faces.size == 0 else faces
    if faces.ndim != 2 or faces.shape[1] != 3 or not np.issubdtype(faces.dtype, np.integer):
        raise ValueError(f"expected integer faces (F, 3), got {faces.dtype} {faces.shape}")
    faces = faces.astype(np.int64)
    if faces.size and (faces.min() < 0 or faces.max() >= n_vertices):
        raise ValueError(f"face indices must be in [0, {n_vertices}), got "
                         f"[{faces.min()}, {faces.max()}]")

    # Per face: dP/du (sdir) and dP/dv (tdir).
    p0, p1, p2 = positions[faces[:, 0]], positions[faces[:, 1]], positions[faces[:, 2]]
    w0, w1, w2 = uvs[faces[:, 0]], uvs[faces[:, 1]], uvs[faces[:, 2]]
    e1, e2 = p1 - p0, p2 - p0
    d1, d2 = w1 - w0, w2 - w0
    s1, t1, s2, t2 = d1[:, 0], d1[:, 1], d2[:, 0], d2[:, 1]
    det = s1 * t2 - s2 * t1
    scale = np.linalg.norm(d1, axis=1) * np.linalg.norm(d2, axis=1)
    good = np.isfinite(det) & (np.abs(det) > MIN_UV_SINE * scale) & (scale > 0.0)
    inv = np.zeros_like(det)
    inv[good] = 1.0 / det[good]
    sdir = (t2[:, None] * e1 - t1[:, None] * e2) * inv[:, None]
    tdir = (s1[:, None] * e2 - s2[:, None] * e1) * inv[:, None]
    finite = np.all(np.isfinite(sdir), axis=1) & np.all(np.isfinite(tdir), axis=1)
    keep = good & finite
    sdir[~keep] = 0.0
    tdir[~keep] = 0.0

    # Accumulate to the three corners of each face.
    tangent = _accumulate(faces, sdir, n_vertices)
    bitangent = _accumulate(faces, tdir, n_vertices)
    magnitude = _accumulate(faces, np.linalg.norm(sdir, axis=1)[:, None], n_vertices)[:, 0]

    # Gram-Schmidt against the unit normal.
    n, _, has_normal = _unit(normals, MIN_NORMAL_LENGTH)
    ortho = tangent - n * np.einsum("ij,ij->i", n, tangent)[:, None]
    t_unit, t_length, _ = _unit(ortho, 0.0)
    usable = (t_length > MIN_TANGENT_FRACTION * magnitude) & (magnitude > 0.0) \
        & np.isfinite(t_length)
    fallback = _perpendicular(n)
    # No normal at all: the accumulated tangent itself if there is one, else +x.
    fallback[~has_normal] = (1.0, 0.0, 0.0)
    t_unit[~usable] = fallback[~usable]

    handed = np.einsum("ij,ij->i", np.cross(n, t_unit), bitangent)
    w = np.where(usable & (handed < 0.0), -1.0, 1.0)
    out = np.empty((n_vertices, 4), dtype=np.float64)
    out[:, :3] = t_unit
    out[:, 3] = w
    return out
