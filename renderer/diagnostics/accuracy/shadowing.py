"""The exact shadow: ray casting against the scene's triangles, and how the shadow maps
compare with it.

For every pixel centre of a ``samples: 1`` render that sees a surface, the point seen
there (the camera ray through the centre meets the visible triangle, found by the
visibility kernel) is in a light's shadow when a segment from it toward the light (to the
light's position for a point light, without end for a directional one) crosses a caster
triangle (an opaque object's: renderer/shadows.casts_shadow) past a start offset of
RAY_START times the scene's size (so that the point's own surface does not count). The
segments are tested exactly (Moller-Trumbore in float64) against the triangles binned in
the light's view: for a directional light a grid over its orthographic window (a segment
is then a point of the grid, and only the triangles of its cell are tested); for a point
light a grid over each of the six cube faces of its direction space, a triangle that
crosses the plane of a face sitting in every cell of that face.

The comparison (:func:`shadow_agreement`) asks the renderer's own lookup
(renderer/shadows.visibility, the one the kernels call) at the same points with the
triangle's geometric normal, and counts the pixels facing the light where the map's lit
fraction, rounded, says what the ray says.
"""
import numpy as np
from numba import njit

from ... import geometry, pipeline, shading, shadows, transforms
from ...raster import visibility as vis_kernel
from ...tolerances import MIN_NORM, SHADOW_FACING, SHADOW_GRID_PAD, SHADOW_RAY_START

#: Where a shadow ray starts, as a fraction of the scene's size past the surface point.
RAY_START = SHADOW_RAY_START
#: Cells a side of the grid that bins the triangles per light face.
GRID = 96
#: Pixels count as facing a light where the geometric N.L exceeds this: a face exactly
#: edge-on to the light (N.L = 0 up to the rounding of its unprojected vertices) gets no
#: diffuse light whatever its shadow says, and its ray grazes its own surface.
FACING = SHADOW_FACING


@njit(cache=True, nogil=True)
def _ray_hits(ox, oy, oz, dx, dy, dz, t_min, t_max, tris, cand, lo, hi):
    """Whether the segment o + t d, t_min < t < t_max, crosses one of the triangles
    cand[lo:hi] of ``tris`` (T, 9) (Moller and Trumbore, double-sided)."""
    for c in range(lo, hi):
        t = cand[c]
        ax, ay, az = tris[t, 0], tris[t, 1], tris[t, 2]
        e1x, e1y, e1z = tris[t, 3] - ax, tris[t, 4] - ay, tris[t, 5] - az
        e2x, e2y, e2z = tris[t, 6] - ax, tris[t, 7] - ay, tris[t, 8] - az
        px = dy * e2z - dz * e2y
        py = dz * e2x - dx * e2z
        pz = dx * e2y - dy * e2x
        det = e1x * px + e1y * py + e1z * pz
        if det == 0.0:
            continue
        inv = 1.0 / det
        sx, sy, sz = ox - ax, oy - ay, oz - az
        u = (sx * px + sy * py + sz * pz) * inv
        if u < 0.0 or u > 1.0:
            continue
        qx = sy * e1z - sz * e1y
        qy = sz * e1x - sx * e1z
        qz = sx * e1y - sy * e1x
        v = (dx * qx + dy * qy + dz * qz) * inv
        if v < 0.0 or u + v > 1.0:
            continue
        tt = (e2x * qx + e2y * qy + e2z * qz) * inv
        if t_min < tt < t_max:
            return True
    return False


@njit(cache=True)
def _face_coords(view, ortho, window, x, y, z):
    """(a, b, d): a point's coordinates on a light face's grid plane, in [0, 1] across
    the face when inside it, and its depth along the face's axis."""
    ex = view[0, 0] * x + view[0, 1] * y + view[0, 2] * z + view[0, 3]
    ey = view[1, 0] * x + view[1, 1] * y + view[1, 2] * z + view[1, 3]
    ez = view[2, 0] * x + view[2, 1] * y + view[2, 2] * z + view[2, 3]
    d = -ez
    if ortho:
        return ((ex - window[0]) / (window[1] - window[0]),
                (ey - window[2]) / (window[3] - window[2]), d)
    if d <= 0.0:
        return 0.0, 0.0, d
    return (ex / d + 1.0) * 0.5, (ey / d + 1.0) * 0.5, d


@njit(cache=True)
def _bin(tris, view, ortho, window, grid, counts, fill, start, cand):
    """Count (``fill`` False) or place (True) each triangle in the grid cells its bounds
    on the face cover; a perspective face's triangle crossing the face's plane goes in
    every cell."""
    for t in range(tris.shape[0]):
        a_lo = b_lo = 1e300
        a_hi = b_hi = -1e300
        behind = False
        front = False
        for k in range(3):
            a, b, d = _face_coords(view, ortho, window, tris[t, 3 * k], tris[t, 3 * k + 1],
                                   tris[t, 3 * k + 2])
            if not ortho and d <= 0.0:
                behind = True
                continue
            front = True
            a_lo, a_hi = min(a_lo, a), max(a_hi, a)
            b_lo, b_hi = min(b_lo, b), max(b_hi, b)
        if not front:
            continue
        if behind:
            i0, i1, j0, j1 = 0, grid - 1, 0, grid - 1
        else:
            if a_hi < 0.0 or b_hi < 0.0 or a_lo > 1.0 or b_lo > 1.0:
                continue
            i0 = min(max(int(a_lo * grid), 0), grid - 1)
            i1 = min(max(int(a_hi * grid), 0), grid - 1)
            j0 = min(max(int(b_lo * grid), 0), grid - 1)
            j1 = min(max(int(b_hi * grid), 0), grid - 1)
        for j in range(j0, j1 + 1):
            for i in range(i0, i1 + 1):
                cell = j * grid + i
                if fill:
                    cand[start[cell] + counts[cell]] = t
                counts[cell] += 1


def _grid(tris, view, ortho, window):
    """The triangles binned on one light face: (start (G*G + 1,), candidates)."""
    counts = np.zeros(GRID * GRID, np.int64)
    empty = np.zeros(0, np.int64)
    _bin(tris, view, ortho, window, GRID, counts, False, empty, np.zeros(0, np.int64))
    start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    cand = np.zeros(start[-1], np.int64)
    counts[:] = 0
    _bin(tris, view, ortho, window, GRID, counts, True, start, cand)
    return start, cand


@njit(cache=True, nogil=True)
def _cast(points, lx, ly, lz, point_light, t_min, tris, views, orthos, windows, starts,
          cands, out):
    """out[i]: whether points[i] sees the light (no caster on its segment)."""
    grid = GRID
    for i in range(points.shape[0]):
        x, y, z = points[i, 0], points[i, 1], points[i, 2]
        if point_light:
            dx, dy, dz = lx - x, ly - y, lz - z
            dist = np.sqrt(dx * dx + dy * dy + dz * dz)
            if dist == 0.0:
                out[i] = True
                continue
            dx, dy, dz = dx / dist, dy / dist, dz / dist
            t_max = dist - t_min
            f = shadows._cube_face(-dx, -dy, -dz)
        else:
            dx, dy, dz = lx, ly, lz
            t_max = np.inf
            f = 0
        a, b, _ = _face_coords(views[f], orthos[f], windows[f], x, y, z)
        if not (0.0 <= a <= 1.0 and 0.0 <= b <= 1.0):
            out[i] = True   # off a directional light's window: no caster above it
            continue
        cell = min(int(b * grid), grid - 1) * grid + min(int(a * grid), grid - 1)
        lo = starts[f, cell]
        hi = starts[f, cell + 1]
        out[i] = not _ray_hits(x, y, z, dx, dy, dz, t_min, t_max, tris, cands[f], lo, hi)


def caster_triangles(scene):
    """(T, 9) float64: the caster triangles' world vertices, and the scene's gathered
    world positions (for its size)."""
    pos, _, _, _, _, faces, face_mat = pipeline._gather(scene)
    cast = np.array([shadows.casts_shadow(o.material) for o in scene.objects], dtype=bool)
    faces = faces[cast[face_mat]]
    return np.ascontiguousarray(pos[faces].reshape(-1, 9)), pos


def lit_by_ray(scene, light, points, tris=None, size=None):
    """(N,) bool: whether each world point (N, 3) sees ``light`` (exact, by ray casting
    against the scene's caster triangles)."""
    if tris is None:
        tris, pos = caster_triangles(scene)
        size = shadows.scene_size(pos)
    points = np.ascontiguousarray(points, dtype=np.float64)
    out = np.ones(points.shape[0], dtype=np.bool_)
    if tris.shape[0] == 0 or points.shape[0] == 0:
        return out
    corners = tris.reshape(-1, 3)
    if light.type == "directional":
        d = transforms.unit(np.asarray(light.direction, dtype=np.float64))
        lo, hi = corners.min(axis=0), corners.max(axis=0)
        centre = (lo + hi) / 2
        helper = np.array([0.0, 1.0, 0.0]) if abs(d[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
        view = transforms.look_at(centre - d, centre, helper)
        ls = corners @ view[:3, :3].T + view[:3, 3]
        pad = SHADOW_GRID_PAD * max(float(np.ptp(ls[:, :2])), MIN_NORM)
        window = np.array([ls[:, 0].min() - pad, ls[:, 0].max() + pad,
                           ls[:, 1].min() - pad, ls[:, 1].max() + pad])
        views, orthos, windows = [view], [True], [window]
        toward = -d
        point_light = False
    else:
        q = np.asarray(light.position, dtype=np.float64)
        views = [transforms.look_at(q, q + np.array(axis, float), np.array(up, float))
                 for axis, up in shadows.CUBE_FACES]
        orthos, windows = [False] * 6, [np.zeros(4)] * 6
        toward = q
        point_light = True
    grids = [_grid(tris, v, o, w) for v, o, w in zip(views, orthos, windows)]
    width = max(g[1].shape[0] for g in grids)
    starts = np.stack([g[0] for g in grids])
    cands = np.zeros((len(grids), max(width, 1)), np.int64)
    for k, g in enumerate(grids):
        cands[k, :g[1].shape[0]] = g[1]
    _cast(points, toward[0], toward[1], toward[2], point_light, RAY_START * size, tris,
          np.array(views), np.array(orthos), np.array(windows), starts, cands, out)
    return out


def surface_points(scene):
    """The surface seen at each pixel centre of a ``samples: 1`` render: (mask (H, W)
    bool, points (N, 3) world, normals (N, 3) unit geometric normals facing the camera),
    the points in row-major order of the mask."""
    width, height = scene.image.width, scene.image.height
    cam = scene.camera
    view = transforms.look_at(cam.eye, cam.target, cam.up)
    mvp = transforms.projection_matrix(cam, width / height) @ view
    pos, _, _, _, _, faces, face_mat = pipeline._gather(scene)
    nv = pos.shape[0]
    clip = np.empty((nv, 4))
    codes = np.empty(nv, np.int32)
    ndc = np.empty((nv, 2))
    geometry.project_and_code(pos, mvp, 0, nv, clip, codes, ndc)
    z3 = np.zeros(3)
    tris, _, _, new_clip, _, _ = geometry.cull_and_clip(
        clip, np.zeros((nv, 0)), faces, face_mat, np.arange(faces.shape[0], dtype=np.int64),
        pos, np.zeros((max(len(scene.objects), 1), shading.MAT_SIZE)),
        geometry.CULL_MODES[scene.render.cull], z3, z3, False, z3, np.zeros((0, 6)),
        np.zeros((0, 9)), False, has_const=False, order_is_faces=True)
    all_clip = np.concatenate([clip, new_clip])
    screen = np.empty((all_clip.shape[0], 4))
    geometry.screen_vertices(all_clip, np.zeros((all_clip.shape[0], 0)), width, height,
                             False, 0, all_clip.shape[0], screen,
                             np.zeros((all_clip.shape[0], 0)))
    depth, ids = vis_kernel.draw(screen, tris, width, height, zbuffer=True, ids=True)
    mask = ids >= 0
    jj, ii = np.nonzero(mask)
    inv = np.linalg.inv(mvp)
    ndc_pts = np.stack([(ii + 0.5) / width * 2 - 1, 1 - (jj + 0.5) / height * 2,
                        depth[mask], np.ones(ii.shape[0])], axis=1)
    world = ndc_pts @ inv.T
    points = world[:, :3] / world[:, 3:4]
    hom = all_clip @ inv.T
    verts = hom[:, :3] / hom[:, 3:4]
    t = tris[ids[mask]]
    n = np.cross(verts[t[:, 1]] - verts[t[:, 0]], verts[t[:, 2]] - verts[t[:, 0]])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), MIN_NORM)
    if cam.projection == "orthographic":
        toward = np.broadcast_to(transforms.unit(cam.eye - cam.target), points.shape)
    else:
        toward = np.asarray(cam.eye, dtype=np.float64) - points
    n *= np.where(np.sum(n * toward, axis=1) < 0, -1.0, 1.0)[:, None]
    return mask, points, n


def _toward_light(light, points):
    if light.type == "directional":
        return np.broadcast_to(-transforms.unit(np.asarray(light.direction, float)),
                               points.shape)
    d = np.asarray(light.position, dtype=np.float64) - points
    return d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), MIN_NORM)


def shadow_agreement(scene, surface=None, casters=None):
    """Per shadowed light (in scene order): a dict with ``light`` (its index in
    scene.lights), ``pixels`` (pixels seeing a surface that faces the light: N.L >
    FACING), ``agree``
    (the fraction of those where the shadow map's lit fraction >= 0.5 exactly when the
    ray sees the light), ``rmse`` (of the lit fraction against the exact 0 or 1),
    ``exact`` (N,) bool and ``mapped`` (N,) float of those pixels."""
    mask, points, normals = surface if surface is not None else surface_points(scene)
    tris, pos = casters if casters is not None else caster_triangles(scene)
    size = shadows.scene_size(pos)
    cam = scene.camera
    width, height = scene.image.width, scene.image.height
    mvp = (transforms.projection_matrix(cam, width / height)
           @ transforms.look_at(cam.eye, cam.target, cam.up))
    full = pipeline._gather(scene)
    table = shadows.build(scene, full[0], full[5], full[6], mvp)
    order = [k for k, l in enumerate(scene.lights) if l.type == "directional"]
    order += [k for k, l in enumerate(scene.lights) if l.type == "point"]
    out = []
    for row, index in enumerate(order):
        light = scene.lights[index]
        if getattr(light, "shadow", None) is None:
            continue
        toward = _toward_light(light, points)
        ndl = np.sum(normals * toward, axis=1)
        facing = ndl > FACING
        p = np.ascontiguousarray(points[facing])
        exact = lit_by_ray(scene, light, p, tris, size)
        mapped = np.empty(p.shape[0])
        shadows.visibility_many(table, row, p, np.ascontiguousarray(normals[facing]),
                                np.ascontiguousarray(ndl[facing]), mapped)
        agree = float(np.mean((mapped >= 0.5) == exact)) if p.shape[0] else 1.0
        rmse = float(np.sqrt(np.mean((mapped - exact) ** 2))) if p.shape[0] else 0.0
        out.append({"light": index, "pixels": int(p.shape[0]), "agree": agree,
                    "rmse": rmse, "exact": exact, "mapped": mapped})
    return out


#: The resolutions and filters of :func:`agreement_table`.
TABLE_RESOLUTIONS = (256, 512, 1024, 2048, 4096)
TABLE_FILTERS = (("none", 1), ("pcf", 3))


def agreement_table(paths, resolutions=TABLE_RESOLUTIONS, filters=TABLE_FILTERS):
    """Rows (scene, light index, light type, filter, resolution, pixels, agreement,
    RMSE of the lit fraction) for every shadowed light of each scene file, each light
    set to each resolution and filter (its bias as the scene gives it)."""
    import json
    import pathlib

    import renderer

    rows = []
    for path in paths:
        base = renderer.load_scene(path)
        surface = surface_points(base)
        casters = caster_triangles(base)
        for name, kernel in filters:
            for res in resolutions:
                sets = []
                for k, light in enumerate(base.lights):
                    spec = getattr(light, "shadow", None)
                    if spec is None:
                        continue
                    value = {"resolution": min(res, 4096 if light.type == "point" else 8192),
                             "bias": spec.bias, "slope_bias": spec.slope_bias,
                             "filter": name, "kernel": kernel}
                    sets.append(f"lights[{k}].shadow={json.dumps(value)}")
                scene = renderer.load_scene(path, sets)
                for r in shadow_agreement(scene, surface, casters):
                    label = name if name == "none" else f"{name} {kernel}x{kernel}"
                    rows.append((pathlib.Path(path).stem, r["light"],
                                 scene.lights[r["light"]].type, label, res, r["pixels"],
                                 r["agree"], r["rmse"]))
    return rows


def main(argv=None):
    """``python -m renderer.diagnostics.accuracy.shadowing SCENE...``: the agreement of
    each shadowed light's map with the ray-cast shadow, per resolution and filter."""
    import sys

    paths = sys.argv[1:] if argv is None else argv
    print("| scene | light | filter | resolution | pixels | agree | RMSE (lit fraction) |")
    print("|---|---|---|---:|---:|---:|---:|")
    for scene, k, kind, filt, res, pixels, agree, rmse in agreement_table(paths):
        print(f"| {scene} | {k} ({kind}) | {filt} | {res} | {pixels} | "
              f"{100 * agree:.3f}% | {rmse:.4f} |")


if __name__ == "__main__":
    main()
