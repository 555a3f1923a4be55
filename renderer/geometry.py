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

from . import shading, threadpool, variants
from .shading import MAT_DIFFUSE, MAT_MODE, FLAT, GOURAUD, MATCAP, PHONG, PHONG_MAP, UNLIT
from .raster.scanline import unit_vector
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

# UNSIGNED_INDICES: the hot loops index with unsigned integers (``range(np.uint64(lo),
# ...)``, ``np.uint64(faces[f, 0])``) where the index is known to be in range (a mesh's
# face indices are checked when it is loaded). Numba wraps a signed index that is
# negative (``a[-1]``), which costs every signed gather a test and an add that LLVM
# cannot remove when the loop starts at an argument: classify_faces is 1.6 times
# faster without them, project_and_code 1.15. The same values either way.


@njit(cache=True, forceinline=True)
def _plane_distance(x, y, z, w, k, g):
    """Signed distance-like value of clip-space vertex (x, y, z, w) to plane k (>= 0
    inside).

    Planes 0..5: near z >= -w, far z <= w, x >= -g w, x <= g w, y >= -g w, y <= g w.
    """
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


@njit(cache=True, forceinline=True)
def _onto_plane(work, i, k, g):
    """Put new vertex i exactly on plane k, the coordinate the plane bounds set from w.

    Interpolated, that coordinate is the difference of two large terms when the edge's
    ends are far out (a triangle of 1e18 across the view): its rounding error, relative
    to those ends, can exceed the whole view, and the clipped polygon lose half of it.
    On the plane by construction, the later planes clip it as inside, and it stays the
    same function of the edge's two ends (shared edges stay watertight)."""
    w = work[i, 3]
    if k == 0:
        work[i, 2] = -w
    elif k == 1:
        work[i, 2] = w
    elif k == 2:
        work[i, 0] = -g * w
    elif k == 3:
        work[i, 0] = g * w
    elif k == 4:
        work[i, 1] = -g * w
    else:
        work[i, 1] = g * w


@njit(cache=True)
def _outcode(c, g):
    code = 0
    for k in range(6):
        if _plane_distance(c[0], c[1], c[2], c[3], k, g) < 0.0:
            code |= 1 << k
    return code


@njit(cache=True, nogil=True)
def vertex_attributes(pos, nrm, uvs, tangents, opos, vert_mat, materials, eye, view_dir,
                      ortho, ambient, dirlights, ptlights, col_d, col_s, uv, obj, normal, wpos,
                      tangent, lo, hi, out, shadow=None):
    """Per-vertex attributes that the rasteriser interpolates, in the variant's Layout.

    pos, nrm : (V, 3) float64 world positions and world normals
    uvs      : (V, 2) float64 texture coordinates (zeros where a mesh has none)
    tangents : (V, 4) float64 world tangents and handedness (unused unless ``tangent``)
    opos     : (V, 3) float64 object-space positions (unused unless ``obj``)
    vert_mat : (V,) int32 material row of each vertex
    col_d ... tangent : slot offsets of the Layout (-1 absent)
    Fills the rows [lo, hi) of ``out`` (V, Layout.size) float64: a ``gouraud`` vertex
    gets its lit colour (D and S apart when ``col_s`` is present, else D + S), a
    per-pixel vertex its unit normal, position and tangent; every vertex its UVs and
    object-space position; slots a vertex does not use are zeros. ``shadow``: the
    shadow tables (renderer/shadows.py) that gouraud vertices are lit through, or None
    (no shadows: the branch is pruned at compile time).
    """
    size = out.shape[1]
    if size == 0:
        return
    # One row view per run of vertices with one material, not one per vertex: a view
    # updates the table's reference count, which the threads would contend for.
    last = vert_mat[lo] if hi > lo else 0
    mat = materials[last]
    for i in range(np.uint64(lo), np.uint64(hi)):   # unsigned: see UNSIGNED_INDICES
        for k in range(size):
            out[i, k] = 0.0
        if vert_mat[i] != last:
            last = vert_mat[i]
            mat = materials[last]
        mode = int(mat[MAT_MODE])
        if uv >= 0:
            out[i, uv] = uvs[i, 0]
            out[i, uv + 1] = uvs[i, 1]
        if obj >= 0:
            out[i, obj], out[i, obj + 1], out[i, obj + 2] = opos[i, 0], opos[i, 1], opos[i, 2]
        if (mode == PHONG or mode == PHONG_MAP or mode == MATCAP) and normal >= 0:
            nx, ny, nz = shading.normalize3(nrm[i, 0], nrm[i, 1], nrm[i, 2])
            out[i, normal], out[i, normal + 1], out[i, normal + 2] = nx, ny, nz
            if wpos >= 0:
                out[i, wpos], out[i, wpos + 1], out[i, wpos + 2] = pos[i, 0], pos[i, 1], pos[i, 2]
            if tangent >= 0:
                for k in range(4):
                    out[i, tangent + k] = tangents[i, k]
    if col_d < 0:
        return
    # Gouraud vertices are lit a block at a time by shading.light_span, the raster
    # kernel's lighting of a long span (light_terms' operations in its order, so the same
    # bits), which LLVM vectorises: one run of vertices of one material at a time.
    table = np.empty((_LIT_ROWS, _LIT_BLOCK))
    start = lo
    while start < hi:
        last = vert_mat[start]
        end = start + 1
        while end < hi and vert_mat[end] == last:
            end += 1
        mat = materials[last]
        if int(mat[MAT_MODE]) == GOURAUD:
            for first in range(start, end, _LIT_BLOCK):
                n = min(_LIT_BLOCK, end - first)
                _light_vertices(pos, nrm, first, n, table, mat, eye, view_dir, ortho,
                                ambient, dirlights, ptlights, col_d, col_s, out, shadow)
        start = end


@njit(cache=True, forceinline=True, no_cpython_wrapper=True, error_model="numpy")
def _unit_rows(table, row, n):
    """Rows row..row + 2 of ``table`` made unit length column by column: the raster
    kernel's unit_vector (shading.normalize3's operations, branch-free, so LLVM
    vectorises the loop), the same compiled function."""
    for k in range(n):
        unit_vector(table, row, k)


# The table of _light_vertices: rows of a block of vertices (see shading.light_span).
_LIT_BLOCK = 64
_LIT_N, _LIT_P, _LIT_V, _LIT_D, _LIT_T, _LIT_S = 0, 3, 6, 9, 15, 19
_LIT_ROWS = 20


@njit(cache=True, forceinline=True, no_cpython_wrapper=True, error_model="numpy")
def _light_vertices(pos, nrm, first, n, table, mat, eye, view_dir, ortho, ambient,
                    dirlights, ptlights, col_d, col_s, out, shadow):
    """The lit colour of the Gouraud vertices first..first + n - 1 (one material,
    ``mat``) into ``out``'s colour slots: the unit normal, the position and the unit
    view vector into ``table``'s rows (as shading.normalize3 and view_vector make
    them), then shading.light_span."""
    for k in range(n):
        i = np.uint64(first + k)
        table[_LIT_N, k] = nrm[i, 0]
        table[_LIT_N + 1, k] = nrm[i, 1]
        table[_LIT_N + 2, k] = nrm[i, 2]
        table[_LIT_P, k] = pos[i, 0]
        table[_LIT_P + 1, k] = pos[i, 1]
        table[_LIT_P + 2, k] = pos[i, 2]
    _unit_rows(table, np.int64(_LIT_N), n)   # int64, not literals: one compile
    if ortho:
        for k in range(n):
            table[_LIT_V, k] = view_dir[0]
            table[_LIT_V + 1, k] = view_dir[1]
            table[_LIT_V + 2, k] = view_dir[2]
    else:
        ex, ey, ez = eye[0], eye[1], eye[2]
        for k in range(n):
            table[_LIT_V, k] = ex - table[_LIT_P, k]
            table[_LIT_V + 1, k] = ey - table[_LIT_P + 1, k]
            table[_LIT_V + 2, k] = ez - table[_LIT_P + 2, k]
        _unit_rows(table, np.int64(_LIT_V), n)
    # The rows as int64 and need_pos as a bool, not the literals that the constants are
    # to Numba: this call then has the raster kernel's types, and the two share one
    # compiled light_span (1.2 s of compiling each).
    shading.light_span(table, n, np.int64(_LIT_N), np.int64(_LIT_P), np.int64(_LIT_V),
                       np.int64(_LIT_D), np.int64(_LIT_T), mat, ambient, dirlights,
                       ptlights, n > 0, shadow, np.int64(_LIT_S))
    for k in range(n):
        i = np.uint64(first + k)
        dr, dg, db = table[_LIT_D, k], table[_LIT_D + 1, k], table[_LIT_D + 2, k]
        sr, sg, sb = table[_LIT_D + 3, k], table[_LIT_D + 4, k], table[_LIT_D + 5, k]
        if col_s >= 0:
            out[i, col_d], out[i, col_d + 1], out[i, col_d + 2] = dr, dg, db
            out[i, col_s], out[i, col_s + 1], out[i, col_s + 2] = sr, sg, sb
        else:
            out[i, col_d], out[i, col_d + 1], out[i, col_d + 2] = dr + sr, dg + sg, db + sb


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
def _face_colour(p0, p1, p2, mat, eye, view_dir, ortho, ambient, dirlights, ptlights,
                 shadow=None):
    """Flat shading: one evaluation at the centroid with the face normal; (D, S); shadowed
    through ``shadow`` (renderer/shadows.py's tables) unless it is None."""
    cx = (p0[0] + p1[0] + p2[0]) / 3.0
    cy = (p0[1] + p1[1] + p2[1]) / 3.0
    cz = (p0[2] + p1[2] + p2[2]) / 3.0
    ax, ay, az = p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]
    bx, by, bz = p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]
    nx, ny, nz = shading.normalize3(ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)
    vx, vy, vz = shading.view_vector(cx, cy, cz, eye, view_dir, ortho)
    return shading.light_terms(cx, cy, cz, nx, ny, nz, vx, vy, vz, mat, ambient, dirlights,
                               ptlights, shadow)


# Bits of a vertex code (see vertex_codes): the frustum outcode in the low byte, the
# guard-band outcode in the next one.
FRUSTUM_BITS = 0x3F
GUARD_SHIFT = 8

# Per-chunk counters of classify_faces, by index.
CLS_FRUSTUM, CLS_DEGENERATE, CLS_BACKFACE, CLS_KEEP, CLS_CLIP = range(5)


@njit(cache=True, nogil=True)
def project_vertices(pos, mvp, lo, hi, clip):
    """clip[lo:hi] = mvp times pos[lo:hi] (homogeneous, w = 1 in): one row at a time, so
    equal input rows give bit-equal output rows (watertight seams)."""
    for i in range(lo, hi):
        x, y, z = pos[i, 0], pos[i, 1], pos[i, 2]
        for r in range(4):
            clip[i, r] = mvp[r, 0] * x + mvp[r, 1] * y + mvp[r, 2] * z + mvp[r, 3]


@njit(cache=True, forceinline=True)
def _code(x, y, z, w):
    """The vertex code of clip-space (x, y, z, w), see vertex_codes."""
    g = GUARD_BAND
    near = 1 if z + w < 0.0 else 0
    far = 2 if w - z < 0.0 else 0
    code = (near | far | (4 if x + w < 0.0 else 0) | (8 if w - x < 0.0 else 0)
            | (16 if y + w < 0.0 else 0) | (32 if w - y < 0.0 else 0))
    guard = (near | far | (4 if x + g * w < 0.0 else 0) | (8 if g * w - x < 0.0 else 0)
             | (16 if y + g * w < 0.0 else 0) | (32 if g * w - y < 0.0 else 0))
    code |= guard << GUARD_SHIFT
    if not w > 0.0:
        code |= 1 | (1 << GUARD_SHIFT)
    return code


@njit(cache=True, forceinline=True)
def _store_code(x, y, z, w, i, codes, ndc):
    """Vertex i's code (see _code) into codes[i], and its NDC x, y into ndc[i] (zeros
    when w <= 0, so that no face divides by its w)."""
    codes[i] = _code(x, y, z, w)
    if w > 0.0:
        ndc[i, 0] = x / w
        ndc[i, 1] = y / w
    else:
        ndc[i, 0] = 0.0
        ndc[i, 1] = 0.0


@njit(cache=True, nogil=True)
def project_and_code(pos, mvp, lo, hi, clip, codes, ndc):
    """project_vertices then vertex_codes, one vertex at a time in registers (one pass
    over memory, the same numbers)."""
    for i in range(np.uint64(lo), np.uint64(hi)):   # unsigned: see UNSIGNED_INDICES
        px, py, pz = pos[i, 0], pos[i, 1], pos[i, 2]
        x = mvp[0, 0] * px + mvp[0, 1] * py + mvp[0, 2] * pz + mvp[0, 3]
        y = mvp[1, 0] * px + mvp[1, 1] * py + mvp[1, 2] * pz + mvp[1, 3]
        z = mvp[2, 0] * px + mvp[2, 1] * py + mvp[2, 2] * pz + mvp[2, 3]
        w = mvp[3, 0] * px + mvp[3, 1] * py + mvp[3, 2] * pz + mvp[3, 3]
        clip[i, 0], clip[i, 1], clip[i, 2], clip[i, 3] = x, y, z, w
        _store_code(x, y, z, w, i, codes, ndc)


@njit(cache=True, nogil=True)
def vertex_codes(clip, lo, hi, codes, ndc):
    """Per vertex, once (not once per face that uses it): the outcodes against the frustum
    (bits 0-5) and the guard band (bits 8-13), as _outcode gives them, and the NDC x, y
    of the vertices in front of the eye (zeros elsewhere). A vertex with w <= 0 is marked
    outside near in both, whatever rounding says, so no face divides by its w. Scalars
    only: a row view would update the shared array's reference count, which threads
    contend for."""
    for i in range(lo, hi):
        x, y, z, w = clip[i, 0], clip[i, 1], clip[i, 2], clip[i, 3]
        _store_code(x, y, z, w, i, codes, ndc)


@njit(cache=True, nogil=True)
def classify_faces(faces, codes, ndc, cull, lo, hi, cls, counts):
    """cls[f] for the faces [lo, hi): 0 culled, 1 drawn as is, 2 needs clipping; adds the
    outcomes to counts (CLS_* indices). Each face only reads its vertices' codes.

    The outcomes are counted in locals and added to ``counts`` once: the threads' rows
    of counts share a cache line, and an increment per face there would bounce it
    between the cores (it made this pass twice as slow per face on two threads)."""
    n_frustum = n_clip = n_degenerate = n_backface = n_keep = 0
    for f in range(np.uint64(lo), np.uint64(hi)):   # unsigned: see UNSIGNED_INDICES
        i0, i1, i2 = np.uint64(faces[f, 0]), np.uint64(faces[f, 1]), np.uint64(faces[f, 2])
        c0, c1, c2 = codes[i0], codes[i1], codes[i2]
        cls[f] = 0
        if (c0 & c1 & c2 & FRUSTUM_BITS) != 0:
            n_frustum += 1
            continue
        if ((c0 | c1 | c2) >> GUARD_SHIFT) != 0:
            cls[f] = 2
            n_clip += 1
            continue
        x0, y0 = ndc[i0, 0], ndc[i0, 1]
        area2 = ((ndc[i1, 0] - x0) * (ndc[i2, 1] - y0)
                 - (ndc[i2, 0] - x0) * (ndc[i1, 1] - y0))
        if area2 == 0.0:
            n_degenerate += 1
        elif not _keep(area2, cull):
            n_backface += 1
        else:
            cls[f] = 1
            n_keep += 1
    counts[CLS_FRUSTUM] += n_frustum
    counts[CLS_CLIP] += n_clip
    counts[CLS_DEGENERATE] += n_degenerate
    counts[CLS_BACKFACE] += n_backface
    counts[CLS_KEEP] += n_keep


@functools.lru_cache(maxsize=None)
def emit_kernel(flags):
    """``emit_triangles`` compiled with a variant's GeometryFlags (renderer/variants.py)
    as constants: HAS_FLAT (some material is ``flat``, so face lighting is compiled in)
    and HAS_CONST (some is flat or unlit, so triangles carry a colour)."""
    HAS_FLAT, HAS_CONST = bool(flags.has_flat), bool(flags.has_const)

    def emit_triangles(clip, attrs, faces, face_mat, order, cls, codes, lo, hi, pos,
                       materials, cull, eye, view_dir, ortho, ambient, dirlights, ptlights,
                       tris, tri_colour, tri_mat, new_clip, new_attrs, nt, nk, stats,
                       shadow=None):
        """Emit the classified faces order[lo:hi] in drawing order, clipping those with
        cls 2: triangles from row ``nt`` of tris (T, 3) int32 (indexing the vertex list
        ``clip`` followed by ``new_clip``), tri_colour (T, 6) float32 (the light D and S
        of flat triangles, the colour of unlit ones in D) and tri_mat (T,) int32, the
        vertices made by clipping from row ``nk`` of new_clip (K, 4) and new_attrs (K, A).
        Adds to the STAT_* counters ``stats``; returns the rows written (triangles,
        vertices). ``shadow``: the shadow tables flat faces are lit through (None: none,
        and Numba compiles this kernel without them).
        """
        nv = clip.shape[0]
        na = attrs.shape[1]
        poly = np.zeros((_MAX_POLY, 4 + na))
        work = np.zeros((_MAX_POLY, 4 + na))
        t_first, k_first = nt, nk
        # Counted in locals, added to ``stats`` once (see classify_faces).
        n_away = n_degenerate = n_backface = n_made = 0
        for oi in range(np.uint64(lo), np.uint64(hi)):   # unsigned: see UNSIGNED_INDICES
            f = np.uint64(order[oi])
            kind = cls[f]
            if kind == 0:
                continue
            i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
            m = face_mat[f]
            mode = int(materials[m, MAT_MODE])
            cr = cg = cb = sr = sg = sb = 0.0
            if HAS_FLAT and mode == FLAT:
                cr, cg, cb, sr, sg, sb = _face_colour(pos[i0], pos[i1], pos[i2], materials[m],
                                                      eye, view_dir, ortho, ambient,
                                                      dirlights, ptlights, shadow)
            elif mode == UNLIT:
                cr = materials[m, MAT_DIFFUSE]
                cg = materials[m, MAT_DIFFUSE + 1]
                cb = materials[m, MAT_DIFFUSE + 2]
            if kind == 1:
                tris[nt, 0], tris[nt, 1], tris[nt, 2] = i0, i1, i2
                if HAS_CONST:
                    tri_colour[nt, 0], tri_colour[nt, 1], tri_colour[nt, 2] = cr, cg, cb
                    tri_colour[nt, 3], tri_colour[nt, 4], tri_colour[nt, 5] = sr, sg, sb
                tri_mat[nt] = m
                nt += 1
                continue
            # Sutherland-Hodgman against the planes that some vertex is outside of.
            # Element loops, no array expressions: they would allocate per vertex (and
            # take seconds to compile, with their shape-mismatch messages).
            n = 3
            for c in range(3):
                vi = i0 if c == 0 else (i1 if c == 1 else i2)
                for e in range(4):
                    poly[c, e] = clip[vi, e]
                for e in range(na):
                    poly[c, 4 + e] = attrs[vi, e]
            mask = (codes[i0] | codes[i1] | codes[i2]) >> GUARD_SHIFT
            for k in range(6):
                if n == 0:
                    break
                if (mask >> k) & 1 == 0:
                    continue
                nn = 0
                for a in range(n):
                    b = a + 1 if a + 1 < n else 0
                    da = _plane_distance(poly[a, 0], poly[a, 1], poly[a, 2], poly[a, 3],
                                         k, GUARD_BAND)
                    db = _plane_distance(poly[b, 0], poly[b, 1], poly[b, 2], poly[b, 3],
                                         k, GUARD_BAND)
                    if da >= 0.0:
                        for e in range(4 + na):
                            work[nn, e] = poly[a, e]
                        nn += 1
                    if (da >= 0.0) != (db >= 0.0):
                        # From the inside vertex toward the outside one, whatever the order.
                        p_in, p_out = (a, b) if da >= 0.0 else (b, a)
                        d_in, d_out = (da, db) if da >= 0.0 else (db, da)
                        t = d_in / (d_in - d_out)
                        for e in range(4 + na):
                            work[nn, e] = poly[p_in, e] + t * (poly[p_out, e] - poly[p_in, e])
                        _onto_plane(work, nn, k, GUARD_BAND)
                        nn += 1
                n = nn
                for a in range(n):
                    for e in range(4 + na):
                        poly[a, e] = work[a, e]
            if n < 3:
                n_away += 1
                continue
            # Winding of the whole clipped polygon (shoelace), for backface culling.
            area2 = 0.0
            for a in range(n):
                b = a + 1 if a + 1 < n else 0
                xa, ya = poly[a, 0] / poly[a, 3], poly[a, 1] / poly[a, 3]
                xb, yb = poly[b, 0] / poly[b, 3], poly[b, 1] / poly[b, 3]
                area2 += xa * yb - xb * ya
            if area2 == 0.0:
                n_degenerate += 1
                continue
            if not _keep(area2, cull):
                n_backface += 1
                continue
            base = nk
            for a in range(n):
                for e in range(4):
                    new_clip[nk, e] = poly[a, e]
                for e in range(na):
                    new_attrs[nk, e] = poly[a, 4 + e]
                nk += 1
            for a in range(1, n - 1):
                tris[nt, 0] = nv + base
                tris[nt, 1] = nv + base + a
                tris[nt, 2] = nv + base + a + 1
                if HAS_CONST:
                    tri_colour[nt, 0], tri_colour[nt, 1], tri_colour[nt, 2] = cr, cg, cb
                    tri_colour[nt, 3], tri_colour[nt, 4], tri_colour[nt, 5] = sr, sg, sb
                tri_mat[nt] = m
                nt += 1
                n_made += 1
        stats[STAT_CLIPPED_AWAY] += n_away
        stats[STAT_DEGENERATE] += n_degenerate
        stats[STAT_BACKFACE] += n_backface
        stats[STAT_FROM_CLIP] += n_made
        stats[STAT_DRAWN] += nt - t_first
        return nt - t_first, nk - k_first

    # A name per variant, so cached variants never share a symbol (see raster_kernel).
    emit_triangles.__name__ = emit_triangles.__qualname__ = (
        "emit_triangles" + ("_flat" if HAS_FLAT else "") + ("" if HAS_CONST else "_lit"))
    return njit(cache=True, nogil=True)(emit_triangles)


def chunks(n, parts):
    """[lo, hi) ranges splitting range(n) into ``parts`` nearly equal pieces."""
    parts = max(1, min(parts, n))
    edges = [n * k // parts for k in range(parts + 1)]
    return list(zip(edges[:-1], edges[1:]))


def _fresh(name, shape, dtype):
    """np.empty with a Workspace.empty signature: a new array each call."""
    return np.empty(shape, dtype)


def shares(pool, parts, n, min_share=None):
    """How many chunks ``n`` items of work take: one without a pool, else ``parts`` at
    most and none smaller than ``min_share`` items (None: threadpool.MIN_SHARE, for
    per-vertex and per-face passes: a small scene's run in this thread, where a round
    trip to the pool would cost more than the work)."""
    return 1 if pool is None else threadpool.parts(parts, n, min_share)


def run_chunks(pool, parts, n, work, min_share=1):
    """work(lo, hi) over chunks of range(n): in ``pool``'s threads when given (the
    kernels release the GIL), in ``parts`` chunks of at least ``min_share`` items (see
    ``shares``: None for per-vertex work; 1, the default: always ``parts``, for work
    such as rows of pixels), else in this thread. Each chunk writes only its own rows, so the result does not depend on the
    number of chunks."""
    pieces = chunks(n, shares(pool, parts, n, min_share))
    if len(pieces) == 1:
        work(*pieces[0])
        return
    pool.map(lambda piece: work(*piece), pieces)


def cull_and_clip(clip, attrs, faces, face_mat, order, pos, materials, cull, eye, view_dir,
                  ortho, ambient, dirlights, ptlights, has_flat, pool=None, parts=1,
                  codes=None, ndc=None, has_const=True, order_is_faces=False, empty=None,
                  shadow=None):
    """Cull and clip every face; returns the triangles that reach the rasteriser.

    clip      : (V, 4) float64 clip-space vertices;  attrs : (V, A) float64 attributes
    faces     : (F, 3) int32;  face_mat : (F,) int32;  order : (F,) int64 drawing order
    pos       : (V, 3) float64 world positions (for flat shading)
    cull      : CULL_NONE | CULL_BACK | CULL_FRONT (NDC winding, CCW is front)
    pool, parts : threads for the per-vertex and per-face passes (see run_chunks)
    codes, ndc  : the vertices' vertex_codes when already computed
    has_flat, has_const : the variant's GeometryFlags (Variant.geometry(), see
                  renderer/variants.py), the constants emit_kernel is built with;
                  has_const: some material is flat or unlit, so triangles need
                  tri_colour (else it comes back with no rows and is never written)
    order_is_faces : ``order`` is 0, 1, 2, ... (the z-buffer's): no pass to count it
    empty       : empty(name, shape, dtype) for the scratch and result arrays (a
                  Workspace's, see renderer/workspace.py); np.empty's by default
    shadow      : the shadow tables (renderer/shadows.py) flat faces are lit through,
                  or None for none

    Returns tris (T, 3) int32 indexing the vertex list ``clip`` followed by ``new_clip``,
    tri_colour (T, 6) float32 (the light D and S of flat triangles, the colour of unlit
    ones in D), tri_mat (T,) int32, new_clip (K, 4), new_attrs (K, A) and the STAT_*
    counters (8,) int64.
    """
    nv, nf = clip.shape[0], faces.shape[0]
    if empty is None:
        empty = _fresh
    if codes is None:
        codes = np.empty(nv, np.int32)
        ndc = np.empty((nv, 2))
        run_chunks(pool, parts, nv, lambda lo, hi: vertex_codes(clip, lo, hi, codes, ndc),
                   None)
    cls = empty("cls", nf, np.int8)
    pieces = chunks(nf, shares(pool, parts, nf))
    counts = np.zeros((len(pieces), 5), np.int64)

    def each_piece(work):
        if len(pieces) <= 1:
            for k in range(len(pieces)):
                work(k)
        else:
            pool.map(work, range(len(pieces)))

    def classify(k):
        classify_faces(faces, codes, ndc, cull, *pieces[k], cls, counts[k])

    each_piece(classify)
    total = counts.sum(axis=0)
    stats = np.zeros((len(pieces), 8), np.int64)
    stats[0, STAT_IN] = nf
    stats[0, STAT_FRUSTUM] = total[CLS_FRUSTUM]
    stats[0, STAT_DEGENERATE] = total[CLS_DEGENERATE]
    stats[0, STAT_BACKFACE] = total[CLS_BACKFACE]
    stats[0, STAT_CLIPPED] = total[CLS_CLIP]

    # Emit in drawing order, a piece of ``order`` per thread: each piece writes from the
    # row its predecessors can at most fill, then the pieces are closed up in order.
    if order_is_faces:   # the pieces of the order are those of the faces: counted already
        keep, clipped = counts[:, CLS_KEEP], counts[:, CLS_CLIP]
    else:
        kinds = np.zeros((len(pieces), 3), np.int64)
        each_piece(lambda k: count_kinds(order, cls, *pieces[k], kinds[k]))
        keep, clipped = kinds[:, 1], kinds[:, 2]
    t_cap = keep + clipped * (_MAX_POLY - 2)
    k_cap = clipped * _MAX_POLY
    t_off = np.concatenate([[0], np.cumsum(t_cap)])
    k_off = np.concatenate([[0], np.cumsum(k_cap)])
    tris = empty("tris", (t_off[-1], 3), np.int32)
    tri_colour = empty("tri_colour", (t_off[-1] if has_const else 0, 6), np.float32)
    tri_mat = empty("tri_mat", t_off[-1], np.int32)
    new_clip = empty("new_clip", (k_off[-1], 4), np.float64)
    new_attrs = empty("new_attrs", (k_off[-1], attrs.shape[1]), np.float64)
    written = np.zeros((len(pieces), 2), np.int64)
    emit = emit_kernel(variants.GeometryFlags(has_flat=bool(has_flat),
                                              has_const=bool(has_const)))

    def emit_piece(k):
        written[k] = emit(clip, attrs, faces, face_mat, order, cls, codes, *pieces[k], pos,
                          materials, cull, eye, view_dir, ortho, ambient, dirlights,
                          ptlights, tris, tri_colour, tri_mat, new_clip, new_attrs,
                          t_off[k], k_off[k], stats[k], shadow)

    each_piece(emit_piece)
    stats = stats.sum(axis=0)
    if k_off[-1] == 0:   # nothing clipped: every piece filled exactly its rows
        return tris, tri_colour, tri_mat, new_clip, new_attrs, stats
    keep_t = np.concatenate([np.arange(t_off[k], t_off[k] + written[k, 0])
                             for k in range(len(pieces))])
    keep_k = np.concatenate([np.arange(k_off[k], k_off[k] + written[k, 1])
                             for k in range(len(pieces))])
    # A new vertex's index moves down by the unused rows of the pieces before it (only
    # the kept vertices' entries are read).
    shift = empty("clip shift", new_clip.shape[0] + 1, np.int64)
    shift[keep_k] = keep_k - np.arange(keep_k.shape[0])

    def kept(name, a, rows):
        """a[rows] into a buffer of ``empty``'s (not fresh pages each frame)."""
        out = empty(name, (rows.shape[0],) + a.shape[1:], a.dtype)
        return np.take(a, rows, axis=0, out=out, mode="clip")   # "raise" copies twice

    tris = kept("tris kept", tris, keep_t)
    made = tris >= nv
    tris[made] -= shift[tris[made] - nv].astype(np.int32)
    return (tris, kept("tri_colour kept", tri_colour, keep_t) if has_const else tri_colour,
            kept("tri_mat kept", tri_mat, keep_t), kept("new_clip kept", new_clip, keep_k),
            kept("new_attrs kept", new_attrs, keep_k), stats)


@njit(cache=True, nogil=True)
def count_kinds(order, cls, lo, hi, out):
    """out[c] += the number of faces order[lo:hi] with cls c (0, 1, 2), counted in locals
    (see classify_faces)."""
    n1 = n2 = 0
    for oi in range(lo, hi):
        c = cls[order[oi]]
        n1 += 1 if c == 1 else 0
        n2 += 1 if c == 2 else 0
    out[0] += (hi - lo) - n1 - n2
    out[1] += n1
    out[2] += n2


@functools.lru_cache(maxsize=None)
def clip_kernel(HAS_FLAT):
    """``cull_and_clip`` with HAS_FLAT bound, in one thread: the whole geometry stage
    after clip space for a list of faces (tests and tools call it this way)."""

    def clip_and_cull(clip, attrs, faces, face_mat, order, pos, materials, cull, eye,
                      view_dir, ortho, ambient, dirlights, ptlights):
        return cull_and_clip(clip, attrs, faces, face_mat, order, pos, materials, cull, eye,
                             view_dir, ortho, ambient, dirlights, ptlights, HAS_FLAT)

    return clip_and_cull


@njit(cache=True, nogil=True)
def screen_vertices(clip, attrs, width, height, perspective_correct, lo, hi, screen, sattrs):
    """to_screen for the rows [lo, hi), into ``screen`` and ``sattrs`` (same formulas,
    same rounding)."""
    na = attrs.shape[1]
    for i in range(np.uint64(lo), np.uint64(hi)):   # unsigned: see UNSIGNED_INDICES
        w = clip[i, 3]
        if w > 0.0:
            q = 1.0 / w
            screen[i, 0] = (clip[i, 0] * q + 1.0) * 0.5 * width
            screen[i, 1] = (1.0 - clip[i, 1] * q) * 0.5 * height
            screen[i, 2] = clip[i, 2] * q
            screen[i, 3] = q
            for k in range(na):
                sattrs[i, k] = attrs[i, k] * q if perspective_correct else attrs[i, k]
        else:
            for k in range(4):
                screen[i, k] = 0.0
            for k in range(na):
                sattrs[i, k] = 0.0 if perspective_correct else attrs[i, k]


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
