"""Shadow maps: building them with the project's own kernels, and looking them up.

A light with ``shadow`` (SCENE_FORMAT.md, "Shadows") gets depth maps seen from it:

- a directional light one orthographic map, its view along the light and its window
  fitted to what can cast onto the visible scene: the light-space bounds of the casters,
  intersected with those of the receivers and of the camera's view volume (a caster
  outside the receivers' or the view's shadow column shades nothing anyone sees);
  its depth range is the casters';
- a point light a cube of six 90-degree perspective faces (+x, -x, +y, -y, +z, -z),
  near and far fitted to the scene's bounds.

Each map is drawn by the visibility kernel (renderer/raster/visibility.py, depth only,
no triangle ids, no shading code compiled in) after the geometry stage
(renderer/geometry.py: project, classify and clip with the light's view-projection, no
culling, since open meshes and single-sided planes must cast from either side). Casters
are the opaque objects: a transparent material (opacity below 1 and no alpha cut) casts
no shadow, and with alpha-cut materials the visibility kernel's alpha test drops their
cut-away fragments (``cut``). Map texels hold the linear depth along the light's axis (+inf where nothing
is drawn). ``_draw`` is the one place that calls the visibility kernel.

The lookup, ``visibility(shadow, light, p, n, ndl)``, is a compiled device function the
lighting calls (renderer/shading.py) make per light when the variant has shadows
(Variant.has_shadow; a scene without shadows compiles and runs none of it). It returns
the lit fraction in [0, 1] of point p with unit normal n for one light. Acne and
peter-panning are kept off by *receiver-plane depth*: each map texel is compared not with
p's depth but with the depth the receiver's tangent plane (normal n) has under that
texel's centre, so a flat receiver compares with exactly its own drawn depth whatever the
filter footprint; what is left (curved surfaces between vertices, the map's rasterisation)
is covered by a small offset, in texels of the map at p (so it scales with the map, not
the scene: a small occluder in a 1e4-unit scene keeps its shadow): ``bias`` texels plus
``slope_bias`` texels times tan(incidence) (at most MAX_TAN), so the offset stays a
texel or two, well under the contact gap that would show as peter-panning.

Filters: ``none`` compares the one texel under p; ``pcf`` with kernel k averages k x k
taps one texel apart centred on p, each bilinear-weighted over its four texels (as a GL
``sampler2DShadow`` with LINEAR filtering): the (k + 1)^2 texels under the taps, with
separable weights. Off an orthographic map a point is lit; on a cube face the texels are
clamped to the face.

The tables travel to the kernels as ``shadow = (lights, faces, texels)``:
- ``lights`` (Nd + Np, SL_SIZE): one row per directional light, then per point light
  (the order of shading.light_tables), SL_* columns;
- ``faces``  (F, SF_SIZE): one row per map face, SF_* columns;
- ``texels`` float64: every face's depths in tiles of TILE x TILE texels (the tiles row
  by row, each tile row by row; a face's side padded to whole tiles): texels near each
  other on the map are near each other in memory, so the lookups of neighbouring pixels
  (whose texels lie along any direction on the map) mostly hit the cache. Stored row by
  row, a 2048 x 2048 map made a lookup a cache miss (100 ns a pixel on the heavy scene).
"""
import math

import numpy as np
from numba import njit

from . import transforms
from .tolerances import (MIN_SCENE_LENGTH, POINT_SHADOW_NEAR, SHADOW_DEPTH_PAD,
                         SHADOW_MIN_EXTENT, SHADOW_MIN_WINDOW_FRACTION)

# Light rows.
SL_FACE0, SL_NFACES, SL_BIAS, SL_SLOPE, SL_KERNEL, SL_PCF, SL_X, SL_Y, SL_Z = range(9)
SL_SIZE = 9
# Face rows: the world-to-light-eye matrix (3 x 4, row-major), the projection's
# parameters (orthographic: x, y window in eye space; perspective: none), the texels.
SF_VIEW = 0          # 12 columns
SF_OFFSET = 12       # first texel in ``texels``
SF_RES = 13          # texels a side
SF_ORTHO = 14        # 1 orthographic, 0 perspective (90 degrees, square)
SF_LEFT, SF_RIGHT, SF_BOTTOM, SF_TOP = 15, 16, 17, 18   # orthographic window (eye space)
SF_SIZE = 19

#: The slope of a receiver's plane (depth per unit across the light) is clamped to
#: this: past it (86 degrees from the light), the plane is nearly edge-on to the light
#: and its N.L (so its diffuse light) nearly zero anyway.
MAX_SLOPE = 16.0
#: tan(incidence) in the offset is clamped to this.
MAX_TAN = 8.0
#: Texels of margin around a fitted orthographic window, so that PCF taps at its edge
#: stay on the map.
WINDOW_MARGIN_TEXELS = 2.0

#: The side of a tile of the texel layout (see the module docstring).
TILE = 8

#: The cube's faces: the axis each looks along, and its up vector.
CUBE_FACES = (((1, 0, 0), (0, -1, 0)), ((-1, 0, 0), (0, -1, 0)), ((0, 1, 0), (0, 0, 1)),
              ((0, -1, 0), (0, 0, -1)), ((0, 0, 1), (0, -1, 0)), ((0, 0, -1), (0, -1, 0)))


def casts_shadow(material):
    """Whether a material's surfaces cast shadows: opaque, or cut by alpha (the cut-away
    fragments cast none where the visibility kernel tests alpha); a transparent one
    (opacity below 1 without alpha_cutoff) casts none."""
    opacity = getattr(material, "opacity", 1.0)
    return opacity >= 1.0 or getattr(material, "alpha_cutoff", None) is not None


def shadowed(scene):
    """Whether any light of the scene casts shadows."""
    return any(getattr(light, "shadow", None) is not None for light in scene.lights)


def empty_tables():
    """The shadow tables of a scene without shadows (the kernels' argument types)."""
    return (np.zeros((0, SL_SIZE)), np.zeros((0, SF_SIZE)), np.zeros(0))


def scene_size(pos):
    """The diagonal of the bounding box of world positions ``pos`` (at least MIN_SCENE_LENGTH)."""
    if pos.shape[0] == 0:
        return 1.0
    return max(float(np.linalg.norm(pos.max(axis=0) - pos.min(axis=0))), MIN_SCENE_LENGTH)


def build(scene, pos, faces, face_obj, mvp, pool=None, threads=1, empty=None, cut=None):
    """The shadow tables (lights, faces, texels) of ``scene``, whose objects' world
    positions are ``pos`` (V, 3) and faces ``faces`` (F, 3) int32 (of object
    ``face_obj`` (F,)); ``mvp`` is the camera's view-projection (for the view volume).
    ``empty(name, shape, dtype)`` gives the texel and depth buffers (a Workspace's, so
    that they are reused from frame to frame; np.empty's by default). ``cut``: None, or
    (uvs (V, 2), the material table, the TexturePack arrays) when some material is cut
    by alpha (_draw's alpha test)."""
    if empty is None:
        def empty(name, shape, dtype):
            return np.empty(shape, dtype)
    lights = [light for light in scene.lights if light.type == "directional"]
    lights += [light for light in scene.lights if light.type == "point"]
    table = np.zeros((len(lights), SL_SIZE))
    cast = np.array([casts_shadow(obj.material) for obj in scene.objects], dtype=bool)
    caster_faces = np.ascontiguousarray(faces[cast[face_obj]]) if faces.shape[0] else faces
    if cut is not None:
        caster_mat = np.ascontiguousarray(face_obj[cast[face_obj]], dtype=np.int32)
        cut = (caster_mat,) + tuple(cut)
    used = np.unique(caster_faces) if caster_faces.shape[0] else np.zeros(0, np.int64)
    face_rows, faces_made = [], []
    for row, light in zip(table, lights):
        spec = light.shadow
        if spec is None or used.shape[0] == 0:
            continue
        if light.type == "directional":
            made = [_directional_face(light, spec, pos, pos[used], mvp)]
        else:
            made = _cube_faces(light, spec, pos)
        if made[0] is None:
            continue
        row[SL_FACE0] = len(face_rows)
        row[SL_NFACES] = len(made)
        row[SL_BIAS] = spec.bias
        row[SL_SLOPE] = spec.slope_bias
        row[SL_KERNEL] = spec.kernel
        row[SL_PCF] = 1.0 if spec.filter == "pcf" else 0.0
        if light.type == "point":
            row[SL_X:SL_Z + 1] = light.position
        face_rows += [frow for _, _, frow in made]
        faces_made += made
    if not face_rows:
        return table, np.zeros((0, SF_SIZE)), np.zeros(0)
    sizes = [tiled_size(int(frow[SF_RES])) for frow in face_rows]
    texels = empty("shadow texels", sum(sizes), np.float64)
    offset = 0
    for (view, proj, frow), n in zip(faces_made, sizes):
        res = int(frow[SF_RES])
        frow[SF_OFFSET] = offset
        depth = _draw(proj @ view, pos, caster_faces, res, pool, threads,
                      lambda name, shape, dtype: empty("shadow " + name, shape, dtype), cut)
        _linear_depth(depth, proj[2, 2], proj[2, 3], frow[SF_ORTHO] == 1.0,
                      texels[offset:offset + n])
        offset += n
    return table, np.array(face_rows), texels


def _face_row(view, res, ortho, window=(0.0, 0.0, 0.0, 0.0)):
    row = np.zeros(SF_SIZE)
    row[SF_VIEW:SF_VIEW + 12] = view[:3, :].ravel()
    row[SF_RES] = res
    row[SF_ORTHO] = 1.0 if ortho else 0.0
    row[SF_LEFT:SF_TOP + 1] = window
    return row


def _bounds(points):
    return points.min(axis=0), points.max(axis=0)


def _view_volume_corners(mvp):
    """The eight corners of the camera's view volume in world space."""
    corners = np.array([[x, y, z, 1.0] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    world = corners @ np.linalg.inv(mvp).T
    return world[:, :3] / world[:, 3:4]


def _directional_face(light, spec, pos, casters, mvp):
    """(view, projection, face row) of a directional light's orthographic map, or None
    when no caster can shade anything the camera sees."""
    direction = transforms.unit(np.asarray(light.direction, dtype=np.float64))
    lo, hi = _bounds(pos)
    centre = (lo + hi) / 2
    radius = max(float(np.linalg.norm(hi - lo)) / 2, MIN_SCENE_LENGTH)
    helper = np.array([0.0, 1.0, 0.0]) if abs(direction[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    view = transforms.look_at(centre - 2 * radius * direction, centre, helper)

    def light_space(points):
        return points @ view[:3, :3].T + view[:3, 3]

    cast = light_space(casters)
    c_lo, c_hi = _bounds(cast)
    r_lo, r_hi = _bounds(light_space(pos))
    window_lo = np.maximum(c_lo[:2], r_lo[:2])
    window_hi = np.minimum(c_hi[:2], r_hi[:2])
    corners = _view_volume_corners(mvp)
    if np.all(np.isfinite(corners)):
        v_lo, v_hi = _bounds(light_space(corners))
        window_lo = np.maximum(window_lo, v_lo[:2])
        window_hi = np.minimum(window_hi, v_hi[:2])
    if np.any(window_hi < window_lo):
        return None
    extent = max(float((window_hi - window_lo).max()), radius * SHADOW_MIN_EXTENT)
    margin = extent * WINDOW_MARGIN_TEXELS / spec.resolution
    window_lo = window_lo - margin
    window_hi = np.maximum(window_hi, window_lo + extent * SHADOW_MIN_WINDOW_FRACTION) + margin
    # Depth range: the casters', a little wider (depth is z_eye negated).
    near = -c_hi[2]
    far = -c_lo[2]
    pad = max(far - near, radius) * SHADOW_DEPTH_PAD
    near, far = near - pad, far + pad
    proj = np.zeros((4, 4))
    proj[0, 0] = 2 / (window_hi[0] - window_lo[0])
    proj[1, 1] = 2 / (window_hi[1] - window_lo[1])
    proj[2, 2] = -2 / (far - near)
    proj[0, 3] = -(window_hi[0] + window_lo[0]) / (window_hi[0] - window_lo[0])
    proj[1, 3] = -(window_hi[1] + window_lo[1]) / (window_hi[1] - window_lo[1])
    proj[2, 3] = -(far + near) / (far - near)
    proj[3, 3] = 1.0
    window = (window_lo[0], window_hi[0], window_lo[1], window_hi[1])
    return view, proj, _face_row(view, spec.resolution, True, window)


def _cube_faces(light, spec, pos):
    """(view, projection, face row) of each of a point light's six cube faces."""
    q = np.asarray(light.position, dtype=np.float64)
    lo, hi = _bounds(pos)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
    far = float(np.linalg.norm(corners - q, axis=1).max()) * 1.01
    far = max(far, MIN_SCENE_LENGTH)
    near = far * POINT_SHADOW_NEAR
    proj = transforms.perspective(90.0, 1.0, near, far)
    out = []
    for axis, up in CUBE_FACES:
        view = transforms.look_at(q, q + np.array(axis, dtype=np.float64),
                                  np.array(up, dtype=np.float64))
        out.append((view, proj, _face_row(view, spec.resolution, False)))
    return out


def tiled_size(res):
    """Texels a face of side ``res`` takes in the tiled layout (padded to whole tiles)."""
    side = -(-res // TILE) * TILE
    return side * side


@njit(cache=True, forceinline=True)
def _texel_index(i, j, res):
    """Where texel (column i, row j) of a face of side ``res`` sits in its tiled layout."""
    tiles = (res + TILE - 1) // TILE
    return (((j // TILE) * tiles + i // TILE) * (TILE * TILE) + (j % TILE) * TILE
            + i % TILE)


@njit(cache=True, nogil=True, error_model="numpy")
def _linear_depth(depth, a, b, ortho, out):
    """out (tiled_size(res),) = a map's z/w (res, res) as linear depth along the light's
    axis (-z_eye), +inf where nothing was drawn (and in the padding), in the tiled
    layout; a, b are the projection's z row (orthographic z_ndc = a z_eye + b;
    perspective z_ndc = (a z_eye + b) / -z_eye)."""
    res = depth.shape[0]
    out[:] = np.inf
    for j in range(res):
        for i in range(res):
            z = depth[j, i]
            k = _texel_index(i, j, res)
            if not np.isfinite(z):
                out[k] = np.inf
            elif ortho:
                out[k] = (b - z) / a
            else:
                out[k] = b / (z + a)


def _draw(light_mvp, pos, faces, res, pool, threads, empty=None, cut=None):
    """The (res, res) z/w depth map of ``faces`` seen through ``light_mvp``: the geometry
    stage (no culling) then the visibility kernel, depth only. The one place shadow maps
    are drawn. ``cut``: None, or (face materials (F,) int32, uvs (V, 2), the material
    table, the TexturePack arrays) for a scene with alpha-cut materials: the texture
    coordinates go through clipping and the visibility kernel's alpha test
    (visibility.AlphaTest) drops the cut-away fragments, so that they cast nothing."""
    from . import geometry, shading
    from .raster import visibility

    nv = pos.shape[0]
    clip = np.empty((nv, 4))
    codes = np.empty(nv, np.int32)
    ndc = np.empty((nv, 2))
    geometry.run_chunks(pool, threads, nv, lambda lo, hi: geometry.project_and_code(
        pos, light_mvp, lo, hi, clip, codes, ndc))
    nf = faces.shape[0]
    if cut is None:
        attrs = np.zeros((nv, 0))
        face_mat = np.zeros(nf, np.int32)
        materials = np.zeros((1, shading.MAT_SIZE))
    else:
        face_mat, uvs, materials, pack = cut
        attrs = np.ascontiguousarray(uvs, dtype=np.float64)
    zeros3 = np.zeros(3)
    tris, _, tri_mat, new_clip, new_attrs, _ = geometry.cull_and_clip(
        clip, attrs, faces, face_mat, np.arange(nf, dtype=np.int64), pos, materials,
        geometry.CULL_NONE, zeros3, zeros3, False, zeros3, np.zeros((0, 6)),
        np.zeros((0, 9)), False, pool, threads, codes, ndc, has_const=False,
        order_is_faces=True)
    na = attrs.shape[1]
    screen = np.empty((nv, 4))
    sattrs = np.empty((nv, na))
    # Perspective-correct: the alpha test reads u q and v q (an orthographic map has q = 1).
    geometry.run_chunks(pool, threads, nv, lambda lo, hi: geometry.screen_vertices(
        clip, attrs, res, res, True, lo, hi, screen, sattrs))
    nk = new_clip.shape[0]
    if nk:
        new_screen = np.empty((nk, 4))
        new_sattrs = np.empty((nk, na))
        geometry.screen_vertices(new_clip, new_attrs, res, res, True, 0, nk, new_screen,
                                 new_sattrs)
        screen = np.concatenate([screen, new_screen])
        sattrs = np.concatenate([sattrs, new_sattrs])
    alpha = None
    if cut is not None:
        alpha = visibility.AlphaTest(np.ascontiguousarray(sattrs), tri_mat, materials, pack)
    depth, _ = visibility.draw(screen, tris, res, res, zbuffer=True, ids=False, pool=pool,
                               threads=threads, empty=empty, alpha=alpha)
    return depth


# ------------------------------------------------------------------ the lookup


@njit(cache=True, forceinline=True, error_model="numpy")
def _clamp(x, lo, hi):
    return min(max(x, lo), hi)


@njit(cache=True, forceinline=True, error_model="numpy")
def _cube_face(dx, dy, dz):
    """The cube face (CUBE_FACES order) whose axis is the major one of (dx, dy, dz)."""
    ax, ay, az = abs(dx), abs(dy), abs(dz)
    if ax >= ay and ax >= az:
        return 0 if dx >= 0.0 else 1
    if ay >= az:
        return 2 if dy >= 0.0 else 3
    return 4 if dz >= 0.0 else 5


@njit(cache=True, forceinline=True, error_model="numpy")
def _plane_depth(ortho, i, j, u, v, sx, sy, res, d, gx, gy, npe, mx, my, mz):
    """The depth of the receiver's tangent plane (through p, at depth d, eye-space normal
    m) under the centre of texel (i, j); p sits at texel coordinates (u, v), a texel
    spans (sx, sy) world units there. Orthographic: the plane's slopes (gx, gy), linear.
    Perspective: where the ray from the light through the texel centre meets the plane
    (n . q = n . p, ``npe``), held within MAX_SLOPE times the texel centre's distance
    from p across the light."""
    dx = (i + 0.5 - u) * sx          # the texel centre's offset from p, eye x and y
    dy = -(j + 0.5 - v) * sy         # (rows run down, eye y up)
    if ortho:
        return d + gx * dx + gy * dy
    a = (i + 0.5) * 2.0 / res - 1.0
    b = 1.0 - (j + 0.5) * 2.0 / res
    den = mx * a + my * b - mz
    s = npe / den if den != 0.0 else math.inf
    reach = MAX_SLOPE * (abs(dx) + abs(dy))
    if not s == s:
        return d
    return _clamp(s, d - reach, d + reach)


@njit(inline="always", error_model="numpy")
def visibility(shadow, light, px, py, pz, nx, ny, nz, ndl):
    """The lit fraction in [0, 1] of point p (unit normal n, N.L = ``ndl`` > 0) for row
    ``light`` of the shadow tables ``shadow`` = (lights, faces, texels); 1 for a light
    without a shadow map. See the module docstring for the receiver plane, the offset
    and the filters. Inlined into its callers in Numba's IR, as ``_lookup``."""
    lights, faces, texels = shadow
    return _lookup(lights, faces, texels, light, px, py, pz, nx, ny, nz, ndl)


@njit(cache=True, nogil=True, error_model="numpy")
def visibility_span(shadow, light, span, n, rp, rn, rt, rs):
    """visibility() for the n pixels of a span (shading.light_span's rows: position rp,
    normal rn, N.L or 0 in rt): row rs gets each pixel's lit fraction (1 where N.L <= 0)
    and row rt is multiplied by it, as light_terms multiplies its N.L. One call per
    span and light: the tables' arrays are taken once here, not once a pixel (a call
    that takes arrays updates their reference counts, atomics the threads contend for)."""
    lights, faces, texels = shadow
    for k in range(n):
        d = span[rt, k]
        lit = 1.0
        if d > 0.0:
            lit = _lookup(lights, faces, texels, light, span[rp, k], span[rp + 1, k],
                          span[rp + 2, k], span[rn, k], span[rn + 1, k], span[rn + 2, k], d)
        span[rs, k] = lit
        span[rt, k] = d * lit


@njit(inline="always", error_model="numpy")
def _lookup(lights, faces, texels, light, px, py, pz, nx, ny, nz, ndl):
    """visibility()'s body, inlined into its callers in Numba's IR (no call, so no
    reference counting of the tables per pixel)."""
    nfaces = int(lights[light, SL_NFACES])
    if nfaces == 0:
        return 1.0
    f = int(lights[light, SL_FACE0])
    if nfaces == 6:
        f += _cube_face(px - lights[light, SL_X], py - lights[light, SL_Y],
                        pz - lights[light, SL_Z])
    # p and n in the face's eye space (looking down -z; depth d = -z).
    ex = faces[f, 0] * px + faces[f, 1] * py + faces[f, 2] * pz + faces[f, 3]
    ey = faces[f, 4] * px + faces[f, 5] * py + faces[f, 6] * pz + faces[f, 7]
    ez = faces[f, 8] * px + faces[f, 9] * py + faces[f, 10] * pz + faces[f, 11]
    mx = faces[f, 0] * nx + faces[f, 1] * ny + faces[f, 2] * nz
    my = faces[f, 4] * nx + faces[f, 5] * ny + faces[f, 6] * nz
    mz = faces[f, 8] * nx + faces[f, 9] * ny + faces[f, 10] * nz
    d = -ez
    res = int(faces[f, SF_RES])
    base = int(faces[f, SF_OFFSET])
    ortho = faces[f, SF_ORTHO] == 1.0
    if ortho:
        left, right = faces[f, SF_LEFT], faces[f, SF_RIGHT]
        bottom, top = faces[f, SF_BOTTOM], faces[f, SF_TOP]
        sx = (right - left) / res   # world units per texel, across and down
        sy = (top - bottom) / res
        u = (ex - left) / sx        # texel coordinates: column, row (row 0 at the top)
        v = (top - ey) / sy
        # The receiver plane: depth per unit across, along eye x and y.
        inv = 1.0 / mz if mz != 0.0 else 0.0
        gx = _clamp(mx * inv, -MAX_SLOPE, MAX_SLOPE)
        gy = _clamp(my * inv, -MAX_SLOPE, MAX_SLOPE)
        texel = max(sx, sy)
    else:
        if not d > 0.0:
            return 1.0
        sx = sy = 2.0 * d / res     # world units per texel at depth d
        u = (ex / d + 1.0) * 0.5 * res
        v = (1.0 - ey / d) * 0.5 * res
        npe = mx * ex + my * ey + mz * ez   # n . p, in eye space (the light at 0)
        gx = gy = 0.0
        texel = sx
    # The offset: bias + slope_bias tan(incidence) texels, tan clamped.
    tangent = math.sqrt(max(1.0 - ndl * ndl, 0.0)) / ndl if ndl > 0.0 else MAX_TAN
    offset = texel * (lights[light, SL_BIAS]
                      + lights[light, SL_SLOPE] * min(tangent, MAX_TAN))
    # Depth of the receiver plane under texel (i, j) (_plane_depth), less the offset.
    if lights[light, SL_PCF] == 0.0:
        i = int(math.floor(u))
        j = int(math.floor(v))
        if not ortho:
            i = min(max(i, 0), res - 1)
            j = min(max(j, 0), res - 1)
        elif i < 0 or j < 0 or i >= res or j >= res:
            return 1.0
        plane = _plane_depth(ortho, i, j, u, v, sx, sy, res, d, gx, gy, npe, mx, my,
                             mz) - offset
        return 1.0 if texels[base + _texel_index(i, j, res)] >= plane else 0.0
    k = int(lights[light, SL_KERNEL])
    # The taps sit at u + t, t = -(k-1)/2 .. (k-1)/2; tap t's bilinear footprint starts
    # at column floor(u + t - 0.5). Together: columns i0 .. i0 + k with weights
    # 1 - fu, 1, ..., 1, fu (rows likewise), over k^2 taps.
    x0 = u - 0.5 * (k - 1) - 0.5
    y0 = v - 0.5 * (k - 1) - 0.5
    i0 = int(math.floor(x0))
    j0 = int(math.floor(y0))
    fu = x0 - i0
    fv = y0 - j0
    lit = 0.0
    total = 0.0   # the weights' sum (k^2 up to rounding): all lit is exactly 1
    for b in range(k + 1):
        wy = (1.0 - fv) if b == 0 else (fv if b == k else 1.0)
        j = j0 + b
        jj = min(max(j, 0), res - 1)
        for a in range(k + 1):
            wx = (1.0 - fu) if a == 0 else (fu if a == k else 1.0)
            w = wx * wy
            total += w
            i = i0 + a
            if ortho and (i < 0 or j < 0 or i >= res or j >= res):
                lit += w
                continue
            ii = min(max(i, 0), res - 1)
            plane = _plane_depth(ortho, i, j, u, v, sx, sy, res, d, gx, gy, npe, mx, my,
                                 mz) - offset
            if texels[base + _texel_index(ii, jj, res)] >= plane:
                lit += w
    return lit / total


@njit(cache=True, nogil=True)
def visibility_many(shadow, light, points, normals, ndls, out):
    """visibility() at many points (tests and diagnostics): out[i] for points[i],
    normals[i], ndls[i]."""
    for i in range(points.shape[0]):
        out[i] = visibility(shadow, light, points[i, 0], points[i, 1], points[i, 2],
                            normals[i, 0], normals[i, 1], normals[i, 2], ndls[i])
