"""The geometry stage: vertices to clip space, frustum and backface culling, clipping.

Everything per vertex and per triangle runs in compiled loops; Python only concatenates
the objects of a scene (one call per object, never per triangle).

Clipping happens in homogeneous clip space, before the divide (Sutherland-Hodgman), against
the near and far planes and a guard band |x|, |y| <= GUARD_BAND * w (see tolerances.py):
a triangle crossing one of those planes is cut into a convex polygon whose new vertices
interpolate every attribute linearly in clip space, and the polygon is emitted as a fan.
An intersection is always computed from the inside vertex toward the outside one, so two
triangles sharing a clipped edge get bit-identical new vertices and stay watertight.
Frustum culling uses the real view volume: a triangle whose three vertices lie outside one
of its six planes is dropped.
"""
import functools

import numpy as np
from numba import njit

from . import shading
from .shading import MAT_DIFFUSE, MAT_MODE, FLAT, GOURAUD, MATCAP, PHONG, PHONG_MAP, UNLIT
from .tolerances import GUARD_BAND

# Culling modes.
CULL_NONE, CULL_BACK, CULL_FRONT = 0, 1, 2
CULL_MODES = {"none": CULL_NONE, "back": CULL_BACK, "front": CULL_FRONT}

# Counters filled by clip_and_cull, by index.
STAT_IN, STAT_FRUSTUM, STAT_BACKFACE, STAT_CLIPPED, STAT_FROM_CLIP, STAT_CLIPPED_AWAY, \
    STAT_DEGENERATE, STAT_DRAWN = range(8)
STAT_NAMES = ("triangles in", "frustum culled", "backface culled", "clipped",
              "made by clipping", "clipped away", "degenerate", "drawn")

_MAX_POLY = 16  # a triangle clipped by 6 planes has at most 9 vertices


@njit(cache=True)
def _plane_distance(c, k, g):
    """Signed distance-like value of clip-space vertex c to plane k (>= 0 inside).

    Planes 0..5: near z >= -w, far z <= w, x >= -g w, x <= g w, y >= -g w, y <= g w.
    """
    x, y, z, w = c[0], c[1], c[2], c[3]
    if k == 0:
        return z + w
    if k == 1:
        return w - z
    if k == 2:
        return x + g * w
    if k == 3:
        return g * w - x
    if k == 4:
        return y + g * w
    return g * w - y


@njit(cache=True)
def _outcode(c, g):
    code = 0
    for k in range(6):
        if _plane_distance(c, k, g) < 0.0:
            code |= 1 << k
    return code


@njit(cache=True)
def vertex_attributes(pos, nrm, uvs, tangents, opos, vert_mat, materials, eye, view_dir,
                      ortho, ambient, dirlights, ptlights, col_d, col_s, uv, obj, normal, wpos,
                      tangent, size):
    """Per-vertex attributes that the rasteriser interpolates, in the variant's Layout.

    pos, nrm : (V, 3) float64 world positions and world normals
    uvs      : (V, 2) float64 texture coordinates (zeros where a mesh has none)
    tangents : (V, 4) float64 world tangents and handedness (unused unless ``tangent``)
    opos     : (V, 3) float64 object-space positions (unused unless ``obj``)
    vert_mat : (V,) int32 material row of each vertex
    col_d ... tangent : slot offsets of the Layout (-1 absent); size : slots per vertex
    Returns (V, size) float64: a ``gouraud`` vertex gets its lit colour (D and S apart
    when ``col_s`` is present, else D + S), a per-pixel vertex its unit normal, position
    and tangent; every vertex its UVs and object-space position.
    """
    nv = pos.shape[0]
    out = np.zeros((nv, size))
    if size == 0:
        return out
    for i in range(nv):
        mat = materials[vert_mat[i]]
        mode = int(mat[MAT_MODE])
        if uv >= 0:
            out[i, uv] = uvs[i, 0]
            out[i, uv + 1] = uvs[i, 1]
        if obj >= 0:
            out[i, obj], out[i, obj + 1], out[i, obj + 2] = opos[i, 0], opos[i, 1], opos[i, 2]
        if mode == GOURAUD and col_d >= 0:
            px, py, pz = pos[i, 0], pos[i, 1], pos[i, 2]
            nx, ny, nz = shading.normalize3(nrm[i, 0], nrm[i, 1], nrm[i, 2])
            vx, vy, vz = shading.view_vector(px, py, pz, eye, view_dir, ortho)
            dr, dg, db, sr, sg, sb = shading.light_terms(
                px, py, pz, nx, ny, nz, vx, vy, vz, mat, ambient, dirlights, ptlights)
            if col_s >= 0:
                out[i, col_d], out[i, col_d + 1], out[i, col_d + 2] = dr, dg, db
                out[i, col_s], out[i, col_s + 1], out[i, col_s + 2] = sr, sg, sb
            else:
                out[i, col_d], out[i, col_d + 1], out[i, col_d + 2] = dr + sr, dg + sg, db + sb
        elif (mode == PHONG or mode == PHONG_MAP or mode == MATCAP) and normal >= 0:
            nx, ny, nz = shading.normalize3(nrm[i, 0], nrm[i, 1], nrm[i, 2])
            out[i, normal], out[i, normal + 1], out[i, normal + 2] = nx, ny, nz
            if wpos >= 0:
                out[i, wpos], out[i, wpos + 1], out[i, wpos + 2] = pos[i, 0], pos[i, 1], pos[i, 2]
            if tangent >= 0:
                for k in range(4):
                    out[i, tangent + k] = tangents[i, k]
    return out


@njit(cache=True)
def _ndc_area2(c0, c1, c2):
    """Twice the signed area of a clip-space triangle after the divide (CCW > 0)."""
    x0, y0 = c0[0] / c0[3], c0[1] / c0[3]
    x1, y1 = c1[0] / c1[3], c1[1] / c1[3]
    x2, y2 = c2[0] / c2[3], c2[1] / c2[3]
    return (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)


@njit(cache=True)
def _keep(area2, cull):
    if area2 == 0.0:
        return False
    if cull == CULL_BACK:
        return area2 > 0.0
    if cull == CULL_FRONT:
        return area2 < 0.0
    return True


@njit(cache=True)
def _face_colour(p0, p1, p2, mat, eye, view_dir, ortho, ambient, dirlights, ptlights):
    """Flat shading: one evaluation at the centroid with the face normal; (D, S)."""
    cx = (p0[0] + p1[0] + p2[0]) / 3.0
    cy = (p0[1] + p1[1] + p2[1]) / 3.0
    cz = (p0[2] + p1[2] + p2[2]) / 3.0
    ax, ay, az = p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]
    bx, by, bz = p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]
    nx, ny, nz = shading.normalize3(ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)
    vx, vy, vz = shading.view_vector(cx, cy, cz, eye, view_dir, ortho)
    return shading.light_terms(cx, cy, cz, nx, ny, nz, vx, vy, vz, mat, ambient, dirlights,
                               ptlights)


@functools.lru_cache(maxsize=None)
def clip_kernel(HAS_FLAT):
    """``clip_and_cull`` compiled with HAS_FLAT (some material is ``flat``, so face
    lighting is compiled in) as a constant; see renderer/variants.py."""

    def clip_and_cull(clip, attrs, faces, face_mat, order, pos, materials, cull,
                      eye, view_dir, ortho, ambient, dirlights, ptlights):
        """Cull and clip every face; returns the triangles that reach the rasteriser.

        clip      : (V, 4) float64 clip-space vertices;  attrs : (V, A) float64 attributes
        faces     : (F, 3) int32;  face_mat : (F,) int32;  order : (F,) int64 drawing order
        pos       : (V, 3) float64 world positions (for flat shading)
        cull      : CULL_NONE | CULL_BACK | CULL_FRONT (screen-space winding, CCW is front)

        Returns tris (T, 3) int32 indexing the vertex list ``clip`` followed by ``new_clip``,
        tri_colour (T, 6) float32 (the light D and S of flat triangles, the colour of unlit
        ones in D), tri_mat (T,) int32,
        new_clip (K, 4), new_attrs (K, A) and the STAT_* counters (8,) int64.
        """
        nf = faces.shape[0]
        nv = clip.shape[0]
        na = attrs.shape[1]
        stats = np.zeros(8, np.int64)
        stats[STAT_IN] = nf
        # Pass 1: classify. 0 culled, 1 drawn as is, 2 needs clipping.
        cls = np.zeros(nf, np.int8)
        n_keep = 0
        n_clip = 0
        for f in range(nf):
            i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
            f0 = _outcode(clip[i0], 1.0)
            f1 = _outcode(clip[i1], 1.0)
            f2 = _outcode(clip[i2], 1.0)
            if (f0 & f1 & f2) != 0:
                stats[STAT_FRUSTUM] += 1
                continue
            g0 = _outcode(clip[i0], GUARD_BAND)
            g1 = _outcode(clip[i1], GUARD_BAND)
            g2 = _outcode(clip[i2], GUARD_BAND)
            if (g0 | g1 | g2) != 0:
                cls[f] = 2
                n_clip += 1
                continue
            area2 = _ndc_area2(clip[i0], clip[i1], clip[i2])
            if area2 == 0.0:
                stats[STAT_DEGENERATE] += 1
            elif not _keep(area2, cull):
                stats[STAT_BACKFACE] += 1
            else:
                cls[f] = 1
                n_keep += 1
        stats[STAT_CLIPPED] = n_clip

        cap = n_keep + n_clip * (_MAX_POLY - 2)
        tris = np.zeros((cap, 3), np.int32)
        tri_colour = np.zeros((cap, 6), np.float32)
        tri_mat = np.zeros(cap, np.int32)
        new_clip = np.zeros((n_clip * _MAX_POLY, 4))
        new_attrs = np.zeros((n_clip * _MAX_POLY, na))
        poly = np.zeros((_MAX_POLY, 4 + na))
        work = np.zeros((_MAX_POLY, 4 + na))
        nt = 0
        nk = 0
        # Pass 2: emit in drawing order.
        for oi in range(nf):
            f = order[oi]
            if cls[f] == 0:
                continue
            i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
            m = face_mat[f]
            mode = int(materials[m, MAT_MODE])
            cr = cg = cb = sr = sg = sb = 0.0
            if HAS_FLAT and mode == FLAT:
                cr, cg, cb, sr, sg, sb = _face_colour(pos[i0], pos[i1], pos[i2], materials[m],
                                                      eye, view_dir, ortho, ambient,
                                                      dirlights, ptlights)
            elif mode == UNLIT:
                cr = materials[m, MAT_DIFFUSE]
                cg = materials[m, MAT_DIFFUSE + 1]
                cb = materials[m, MAT_DIFFUSE + 2]
            if cls[f] == 1:
                tris[nt, 0], tris[nt, 1], tris[nt, 2] = i0, i1, i2
                tri_colour[nt, 0], tri_colour[nt, 1], tri_colour[nt, 2] = cr, cg, cb
                tri_colour[nt, 3], tri_colour[nt, 4], tri_colour[nt, 5] = sr, sg, sb
                tri_mat[nt] = m
                nt += 1
                continue
            # Sutherland-Hodgman against the planes that some vertex is outside of.
            n = 3
            for c, vi in enumerate((i0, i1, i2)):
                poly[c, :4] = clip[vi]
                poly[c, 4:] = attrs[vi]
            mask = (_outcode(clip[i0], GUARD_BAND) | _outcode(clip[i1], GUARD_BAND)
                    | _outcode(clip[i2], GUARD_BAND))
            for k in range(6):
                if n == 0:
                    break
                if (mask >> k) & 1 == 0:
                    continue
                g = GUARD_BAND
                nn = 0
                for a in range(n):
                    b = a + 1 if a + 1 < n else 0
                    da = _plane_distance(poly[a], k, g)
                    db = _plane_distance(poly[b], k, g)
                    if da >= 0.0:
                        work[nn] = poly[a]
                        nn += 1
                    if (da >= 0.0) != (db >= 0.0):
                        # From the inside vertex toward the outside one, whatever the order.
                        if da >= 0.0:
                            t = da / (da - db)
                            work[nn] = poly[a] + t * (poly[b] - poly[a])
                        else:
                            t = db / (db - da)
                            work[nn] = poly[b] + t * (poly[a] - poly[b])
                        nn += 1
                n = nn
                poly[:n] = work[:n]
            if n < 3:
                stats[STAT_CLIPPED_AWAY] += 1
                continue
            # Winding of the whole clipped polygon (shoelace), for backface culling.
            area2 = 0.0
            for a in range(n):
                b = a + 1 if a + 1 < n else 0
                xa, ya = poly[a, 0] / poly[a, 3], poly[a, 1] / poly[a, 3]
                xb, yb = poly[b, 0] / poly[b, 3], poly[b, 1] / poly[b, 3]
                area2 += xa * yb - xb * ya
            if area2 == 0.0:
                stats[STAT_DEGENERATE] += 1
                continue
            if not _keep(area2, cull):
                stats[STAT_BACKFACE] += 1
                continue
            base = nk
            for a in range(n):
                new_clip[nk] = poly[a, :4]
                new_attrs[nk] = poly[a, 4:]
                nk += 1
            for a in range(1, n - 1):
                tris[nt, 0] = nv + base
                tris[nt, 1] = nv + base + a
                tris[nt, 2] = nv + base + a + 1
                tri_colour[nt, 0], tri_colour[nt, 1], tri_colour[nt, 2] = cr, cg, cb
                tri_colour[nt, 3], tri_colour[nt, 4], tri_colour[nt, 5] = sr, sg, sb
                tri_mat[nt] = m
                nt += 1
                stats[STAT_FROM_CLIP] += 1
        stats[STAT_DRAWN] = nt
        return tris[:nt], tri_colour[:nt], tri_mat[:nt], new_clip[:nk], new_attrs[:nk], stats

    # A name per variant, so cached variants never share a symbol (see raster_kernel).
    clip_and_cull.__name__ = clip_and_cull.__qualname__ = (
        "clip_and_cull_flat" if HAS_FLAT else "clip_and_cull")
    return njit(cache=True)(clip_and_cull)


def to_screen(clip, attrs, width, height, perspective_correct):
    """Perspective divide and viewport transform of every vertex (numpy, vectorised).

    clip : (N, 4) float64, attrs : (N, A) float64, width/height of the raster buffer.
    Returns screen (N, 4) float64 with columns x_w, y_w (row 0 at the top), z/w (NDC
    depth, screen-linear) and q = 1/w, and the attributes to interpolate on screen:
    a * q (perspective-correct: divided back by the interpolated q per pixel) or a itself
    (affine). Vertices with w <= 0 belong to no drawn triangle; they get zeros.
    """
    w = clip[:, 3]
    ok = w > 0.0
    q = np.where(ok, 1.0 / np.where(ok, w, 1.0), 0.0)
    screen = np.empty((clip.shape[0], 4))
    screen[:, 0] = (clip[:, 0] * q + 1.0) * 0.5 * width
    screen[:, 1] = (1.0 - clip[:, 1] * q) * 0.5 * height
    screen[:, 2] = clip[:, 2] * q
    screen[:, 3] = q
    screen[~ok] = 0.0
    sattrs = attrs * q[:, None] if perspective_correct else attrs.copy()
    return screen, np.ascontiguousarray(sattrs)
