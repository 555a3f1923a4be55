"""Outputs beyond colour: linear colour, depth, normal, object_id, uv and alpha.

``renderer.render(scene, outputs=("color", "depth", ...))`` returns a dict name -> array
(SCENE_FORMAT.md, "Outputs"); this module computes every output but ``color``, and only
when asked: a render that asks for none never calls it, so none of its kernels compiles.

depth, normal, object_id and uv come from the surface a ``samples: 1`` render shows at
each pixel centre, whatever ``samples`` is, so they never blend across an edge:

1. **geometry at the pixel grid.** The colour render's clip-space vertices, vertex codes
   and drawing order are reused as they are (they do not depend on the window size);
   the faces are culled and clipped again (geometry.cull_and_clip, the same code on the
   same numbers, so the same triangles in the same order) with an attribute row of the
   outputs' own (:func:`output_attributes`: unit world normal, the mesh's UV, world
   position, and the tangent and object-space position when normal or bump maps need
   them), so that vertices made by clipping get those attributes too; then to window
   space at width x height.
2. **visibility** (renderer/raster/visibility.py): the colour kernel's fill rule and
   depth test at each pixel centre, the index of the visible triangle.
3. **the deferred pass** (:func:`deferred_kernel`), compiled, a share of the rows per
   thread: per pixel, the visible triangle's three window-space vertices and their
   attributes, evaluated at the pixel centre as planes over the screen through its
   screen-space barycentric weights (perspective-correct: every attribute times q, the
   plane divided by the q plane: the true surface's value whatever
   ``perspective_correct`` says). Depth is the eye depth
   -z_eye: for a perspective (or OpenCV) camera w = -z_eye, so depth = 1 / q, q = 1/w
   the screen-linear plane (exact to float64 rounding); for an orthographic one from
   z/w, which is linear in z_eye. The normal: the interpolated vertex normal made unit
   (phong, gouraud, unlit, phong_map, matcap alike), the face normal for ``flat``, and
   for per-pixel modes after the material's normal or bump map (scanline._mapped_normal,
   the colour kernel's own function). object_id: the object of the triangle's material
   row (one row per object).

``alpha`` is the covered fraction of the pixel's s x s samples (the visibility kernel at
the sample grid, ids only, on the colour render's own triangles), each sample weighted
by the opacity of the material it sees (``getattr(material, "opacity", 1.0)``: the
front-most surface's, not a composite of the layers behind it). ``linear`` is the box
mean of the colour samples, before any exposure, tone map, clamp or encoding.
"""
import functools
import time

import numpy as np
from numba import njit

from . import geometry, shading
from .raster import resolve, scanline, visibility
from .raster.scanline import plane_gradient, sort_by_y
from .kinds import OUTPUT_NAMES
from .shading import FLAT, MAT_MODE, MATCAP, PHONG, PHONG_MAP
from .tolerances import MIN_SCREEN_AREA

#: Every output name, in the contract's order (SCENE_FORMAT.md, "Outputs").
NAMES = OUTPUT_NAMES

#: What each output is: dtype and channels (1: an (H, W) array).
KINDS = {"color": (np.uint8, 3), "linear": (np.float32, 3), "depth": (np.float32, 1),
         "normal": (np.float32, 3), "object_id": (np.int32, 1), "uv": (np.float32, 2),
         "alpha": (np.float32, 1)}

#: Columns of the outputs' attribute row: unit world normal, UV, world position; the
#: tangent (4) and the object-space position (3) follow when the maps need them.
COL_NORMAL, COL_UV, COL_POS, BASE_COLUMNS = 0, 3, 5, 8


def check_names(outputs):
    """The requested output names as a tuple, each once, in the order given; ValueError
    naming an unknown one (the CLI checks names itself, with the flag in its message)."""
    if isinstance(outputs, str):
        outputs = (outputs,)
    names = []
    for name in outputs:
        if name not in KINDS:
            raise ValueError(f"unknown output {name!r} (known: {', '.join(NAMES)})")
        if name not in names:
            names.append(name)
    return tuple(names)


@njit(cache=True, nogil=True)
def output_attributes(pos, nrm, uvs, tangents, opos, t_col, o_col, lo, hi, out):
    """The outputs' attribute rows [lo, hi) of ``out`` (V, A): unit normal, UV, world
    position; the tangent at column ``t_col`` and the object-space position at ``o_col``
    where those are >= 0."""
    for i in range(lo, hi):
        out[i, 0], out[i, 1], out[i, 2] = shading.normalize3(nrm[i, 0], nrm[i, 1], nrm[i, 2])
        out[i, 3], out[i, 4] = uvs[i, 0], uvs[i, 1]
        out[i, 5], out[i, 6], out[i, 7] = pos[i, 0], pos[i, 1], pos[i, 2]
        if t_col >= 0:
            for k in range(4):
                out[i, t_col + k] = tangents[i, k]
        if o_col >= 0:
            out[i, o_col], out[i, o_col + 1], out[i, o_col + 2] = (opos[i, 0], opos[i, 1],
                                                                   opos[i, 2])


@njit(cache=True, forceinline=True)
def _value(plane, r, lb, lc, w):
    """Column ``r`` of a triangle's planes (see the deferred kernel) at the point whose
    weights of vertices b and c are lb and lc, times w = 1/q: perspective-correct."""
    return (plane[0, r] + plane[1, r] * lb + plane[2, r] * lc) * w


@njit(cache=True, forceinline=True)
def _gradient(plane, r, e1x, e1y, e2x, e2y, inv):
    """The screen gradient (d/dx, d/dy) of column ``r`` of a triangle's planes."""
    fa = plane[0, r]
    return plane_gradient(fa, fa + plane[1, r], fa + plane[2, r], e1x, e1y, e2x, e2y, inv)


@functools.lru_cache(maxsize=None)
def deferred_kernel(flags):
    """The deferred pass compiled with ``flags`` (variants.OutputFlags) as constants:
    NORMAL and UV (whether those outputs are asked for; depth and object_id always are),
    and the maps the normal passes through (NORMAL_MAP, BUMP_MAP, TANGENT, as the
    colour kernel's _mapped_normal takes them).

    kernel(ids, zw, screen, attrs, tris, tri_mat, materials, has_uv, persp, proj22,
           proj23, proj32, t_col, o_col, texels, levels, tex_table, tex_scales, proc,
           j0, j1, depth, normal, uv, object_id)
        ids, zw  : (H, W) the visibility pass's triangle index and z/w
        screen   : (N, 4) window-space vertices at the pixel grid;  attrs : (N, A)
        tris     : (T, 3) int32;  tri_mat : (T,) int32 (the object index)
        has_uv   : (objects,) bool, whether each object's mesh has UVs
        persp, proj22, proj23, proj32 : the projection (depth from q or from z/w)
        j0, j1   : the rows this call fills of depth (H, W) float32, normal (H, W, 3),
                   uv (H, W, 2), object_id (H, W) int32
    """
    NORMAL, UV = bool(flags.normal), bool(flags.uv)
    NORMAL_MAP, BUMP_MAP, TANGENT = (bool(flags.normal_map), bool(flags.bump_map),
                                     bool(flags.tangent))
    MAPS = NORMAL and (NORMAL_MAP or BUMP_MAP)

    def deferred(ids, zw, screen, attrs, tris, tri_mat, materials, has_uv, persp, proj22,
                 proj23, proj32, t_col, o_col, texels, levels, tex_table, tex_scales, proc,
                 j0, j1, depth, normal, uv, object_id):
        width = ids.shape[1]
        nan = np.float32(np.nan)
        # The planes of the current triangle, set when the visible triangle changes
        # (runs of pixels see one): row 0 the value at vertex a, rows 1 and 2 its
        # differences to b and c; column 0 q, column 1 + c attribute column c times q.
        # Every plane at a centre is f_a + (f_b - f_a) lb + (f_c - f_a) lc, lb and lc
        # the weights of b and c there (the raster kernel's planes, in that form).
        lo = 0 if NORMAL else COL_UV
        hi = attrs.shape[1] if NORMAL else (COL_UV + 2 if UV else COL_UV)
        plane = np.zeros((3, 1 + attrs.shape[1]))
        last = -1
        m = mode = 0
        ia = ib = ic = 0
        ax = ay = e1x = e1y = e2x = e2y = inv = 0.0
        fnx = fny = fnz = 0.0
        uv_ok = False
        for j in range(j0, j1):
            for i in range(width):
                t = ids[j, i]
                if t < 0:
                    depth[j, i] = np.inf
                    object_id[j, i] = -1
                    if NORMAL:
                        normal[j, i, 0] = 0.0
                        normal[j, i, 1] = 0.0
                        normal[j, i, 2] = 0.0
                    if UV:
                        uv[j, i, 0] = nan
                        uv[j, i, 1] = nan
                    continue
                if t != last:   # -------- a new triangle: its planes
                    last = t
                    m = tri_mat[t]
                    mode = int(materials[m, MAT_MODE])
                    uv_ok = has_uv[m]
                    i0, i1, i2 = tris[t, 0], tris[t, 1], tris[t, 2]
                    ia, ib, ic = sort_by_y(i0, screen[i0, 1], i1, screen[i1, 1], i2,
                                           screen[i2, 1])
                    ax, ay = screen[ia, 0], screen[ia, 1]
                    e1x, e1y = screen[ib, 0] - ax, screen[ib, 1] - ay
                    e2x, e2y = screen[ic, 0] - ax, screen[ic, 1] - ay
                    area2 = e1x * e2y - e2x * e1y
                    inv = 1.0 / area2 if abs(area2) >= MIN_SCREEN_AREA else 0.0
                    qa, qb, qc = screen[ia, 3], screen[ib, 3], screen[ic, 3]
                    plane[0, 0] = qa
                    plane[1, 0] = qb - qa
                    plane[2, 0] = qc - qa
                    for c in range(lo, hi):
                        va = attrs[ia, c] * qa
                        plane[0, 1 + c] = va
                        plane[1, 1 + c] = attrs[ib, c] * qb - va
                        plane[2, 1 + c] = attrs[ic, c] * qc - va
                    if NORMAL and mode == FLAT:   # the face normal, as flat shading's
                        p = COL_POS
                        bx_ = attrs[i1, p] - attrs[i0, p]
                        by_ = attrs[i1, p + 1] - attrs[i0, p + 1]
                        bz_ = attrs[i1, p + 2] - attrs[i0, p + 2]
                        cx_ = attrs[i2, p] - attrs[i0, p]
                        cy_ = attrs[i2, p + 1] - attrs[i0, p + 1]
                        cz_ = attrs[i2, p + 2] - attrs[i0, p + 2]
                        fnx, fny, fnz = shading.normalize3(by_ * cz_ - bz_ * cy_,
                                                           bz_ * cx_ - bx_ * cz_,
                                                           bx_ * cy_ - by_ * cx_)
                object_id[j, i] = m
                dx, dy = i + 0.5 - ax, j + 0.5 - ay
                lb = (dx * e2y - dy * e2x) * inv
                lc = (dy * e1x - dx * e1y) * inv
                q = plane[0, 0] + plane[1, 0] * lb + plane[2, 0] * lc
                w = 1.0 / q
                if persp:
                    depth[j, i] = -w / proj32          # w = proj32 z_eye
                else:
                    depth[j, i] = (proj23 - zw[j, i]) / proj22
                u = v = 0.0
                if UV or MAPS:
                    u = _value(plane, 1 + COL_UV, lb, lc, w)
                    v = _value(plane, 2 + COL_UV, lb, lc, w)
                if UV:
                    uv[j, i, 0] = u if uv_ok else nan
                    uv[j, i, 1] = v if uv_ok else nan
                if not NORMAL:
                    continue
                if mode == FLAT:
                    nx, ny, nz = fnx, fny, fnz
                else:
                    nx, ny, nz = shading.normalize3(
                        _value(plane, 1 + COL_NORMAL, lb, lc, w),
                        _value(plane, 2 + COL_NORMAL, lb, lc, w),
                        _value(plane, 3 + COL_NORMAL, lb, lc, w))
                    if MAPS and (mode == PHONG or mode == PHONG_MAP or mode == MATCAP):
                        tx = ty = tz = hand = 0.0
                        if TANGENT:
                            tx = _value(plane, 1 + t_col, lb, lc, w)
                            ty = _value(plane, 2 + t_col, lb, lc, w)
                            tz = _value(plane, 3 + t_col, lb, lc, w)
                            hand = _value(plane, 4 + t_col, lb, lc, w)
                        ox = oy = oz = 0.0
                        if o_col >= 0:
                            ox = _value(plane, 1 + o_col, lb, lc, w)
                            oy = _value(plane, 2 + o_col, lb, lc, w)
                            oz = _value(plane, 3 + o_col, lb, lc, w)
                        # d(u)/dx = (dU/dx - u dq/dx) / q, at the pixel scale (the
                        # colour kernel's uv_derivatives, there at the sample scale).
                        qx, qy = _gradient(plane, 0, e1x, e1y, e2x, e2y, inv)
                        du_x, du_y = _gradient(plane, 1 + COL_UV, e1x, e1y, e2x, e2y, inv)
                        dv_x, dv_y = _gradient(plane, 2 + COL_UV, e1x, e1y, e2x, e2y, inv)
                        nx, ny, nz = scanline._mapped_normal(
                            nx, ny, nz, tx, ty, tz, hand, materials[m], u, v,
                            (du_x - u * qx) * w, (dv_x - v * qx) * w,
                            (du_y - u * qy) * w, (dv_y - v * qy) * w, ox, oy, oz, texels,
                            levels, tex_table, tex_scales, proc, NORMAL_MAP, BUMP_MAP,
                            TANGENT)
                normal[j, i, 0], normal[j, i, 1], normal[j, i, 2] = nx, ny, nz

    deferred.__name__ = deferred.__qualname__ = "deferred_" + "".join(
        str(int(bool(f))) for f in flags)
    return njit(cache=True, nogil=True, error_model="numpy")(deferred)


@njit(cache=True, nogil=True)
def coverage(ids, tri_mat, opacity, s, out, j0, j1):
    """alpha rows [j0, j1) of ``out`` (H, W) float32: the mean over each pixel's s x s
    samples of the opacity of the object each sample sees (0 where none)."""
    width = out.shape[1]
    scale = 1.0 / (s * s)
    for j in range(j0, j1):
        for i in range(width):
            acc = 0.0
            for dj in range(s):
                for di in range(s):
                    t = ids[j * s + dj, i * s + di]
                    if t >= 0:
                        acc += opacity[tri_mat[t]]
            out[j, i] = acc * scale


def _rows(pool, threads, height, work):
    """work(j0, j1) over shares of the rows, in ``pool``'s threads when given."""
    geometry.run_chunks(pool, threads, height, work)


def compute(names, scene, flags, proj, clip, codes, ndc, order, gathered, opos, materials,
            pack, proc, colour, samples, screen, tris, tri_mat, cull, eye, view_dir, ortho,
            ambient, dirlights, ptlights, zbuffer, pool, threads, seconds=None, empty=None,
            alpha_test=False):
    """Every output in ``names`` but ``color``: a dict name -> array; the time of each
    part goes into ``seconds`` (a dict) when given. ``empty(name, shape, dtype)`` gives
    the scratch arrays (a Workspace's: renderer/workspace.py); the returned arrays are
    always new.

    Called by pipeline._render with the colour render's own arrays: ``clip``, ``codes``,
    ``ndc`` and ``order`` (the drawing order), ``gathered`` (_gather's pos, nrm, uvs,
    tans, vert_mat, faces, face_mat), ``colour`` (the sample buffer), and ``screen``,
    ``tris`` and ``tri_mat`` at the sample grid; ``flags`` is variants.OutputFlags.
    With ``alpha_test`` (the scene has a material with alpha_cutoff) the visibility
    passes discard what the colour kernel's alpha test discards, so a leaf's cut-away
    texels are neither in its object_id, depth and normal nor in its alpha; a
    transparent surface stays the visible one there (see _cut_pass).
    """
    width, height = scene.image.width, scene.image.height
    s = samples
    out = {}
    if empty is None:
        empty = geometry._fresh

    def scratch(prefix):   # names of their own, apart from the colour render's
        return lambda name, shape, dtype=np.float64: empty(f"{prefix} {name}", shape, dtype)

    clock = [time.perf_counter()]

    def lap(name):
        now = time.perf_counter()
        if seconds is not None:
            seconds[f"outputs: {name}"] = seconds.get(f"outputs: {name}", 0.0) + now - clock[0]
        clock[0] = now

    if "linear" in names:
        linear = np.empty((height, width, 3), np.float32)
        _rows(pool, threads, height, lambda j0, j1: resolve.linear_rows(colour, s, linear, j0, j1))
        out["linear"] = linear
        lap("linear")
    need_pixels = any(n in names for n in ("depth", "normal", "object_id", "uv"))
    ids = None
    if need_pixels or ("alpha" in names and s == 1):
        pscreen, ptris, ptri_mat, pattrs = _pixel_geometry(
            flags, width, height, clip, codes, ndc, order, gathered, opos, materials,
            cull, eye, view_dir, ortho, ambient, dirlights, ptlights, zbuffer, pool,
            threads, scratch("outputs"))
        lap("geometry")
        zw, ids = visibility.draw(pscreen, ptris, width, height, zbuffer=zbuffer,
                                  pool=pool, threads=threads, empty=scratch("outputs"),
                                  alpha=_cut_pass(alpha_test, pscreen, pattrs, ptri_mat,
                                                  materials, pack))
        lap("visibility")
    if need_pixels:
        depth = np.empty((height, width), np.float32)
        object_id = np.empty((height, width), np.int32)
        normal = np.empty((height, width, 3) if flags.normal else (1, 1, 3), np.float32)
        uv = np.empty((height, width, 2) if flags.uv else (1, 1, 2), np.float32)
        has_uv = np.array([obj.mesh.uvs is not None for obj in scene.objects], np.bool_)
        persp = bool(proj[3, 3] == 0.0)
        t_col, o_col = _extra_columns(flags)
        kernel = deferred_kernel(flags)

        def run(j0, j1):
            kernel(ids, zw, pscreen, pattrs, ptris, ptri_mat, materials, has_uv, persp,
                   proj[2, 2], proj[2, 3], proj[3, 2], t_col, o_col, *pack.arrays, proc,
                   j0, j1, depth, normal, uv, object_id)

        _rows(pool, threads, height, run)
        for name, array in (("depth", depth), ("normal", normal),
                            ("object_id", object_id), ("uv", uv)):
            if name in names:
                out[name] = array
        lap("deferred")
    if "alpha" in names:
        opacity = np.array([float(getattr(obj.material, "opacity", 1.0))
                            for obj in scene.objects], np.float64)
        if s == 1:
            sample_ids, sample_mat = ids, ptri_mat
        elif not alpha_test:   # the colour render's own triangles at the sample grid
            _, sample_ids = visibility.draw(screen, tris, width * s, height * s,
                                            zbuffer=zbuffer, pool=pool, threads=threads,
                                            empty=scratch("outputs samples"))
            sample_mat = tri_mat
        else:   # the same triangles with texture coordinates, for the alpha test
            sscreen, stris, sample_mat, sattrs = _pixel_geometry(
                flags, width * s, height * s, clip, codes, ndc, order, gathered, opos,
                materials, cull, eye, view_dir, ortho, ambient, dirlights, ptlights,
                zbuffer, pool, threads, scratch("outputs samples"))
            _, sample_ids = visibility.draw(
                sscreen, stris, width * s, height * s, zbuffer=zbuffer, pool=pool,
                threads=threads, empty=scratch("outputs samples"),
                alpha=_cut_pass(True, sscreen, sattrs, sample_mat, materials, pack))
        alpha = np.empty((height, width), np.float32)
        _rows(pool, threads, height,
              lambda j0, j1: coverage(sample_ids, sample_mat, opacity, s, alpha, j0, j1))
        out["alpha"] = alpha
        lap("alpha")
    return out


def _cut_pass(alpha_test, screen, attrs, tri_mat, materials, pack):
    """The visibility pass's AlphaTest for a scene with alpha-cut materials, or None.

    The texture coordinates go in times q, as the colour kernel interpolates them. The
    material table is a copy with no material marked transparent: the alpha-test
    variant skips transparent triangles (as a shadow map must), but in the outputs a
    transparent surface is still the one a pixel shows.
    """
    if not alpha_test:
        return None
    suv = np.ascontiguousarray(attrs[:, COL_UV:COL_UV + 2] * screen[:, 3:4])
    table = materials.copy()
    table[:, shading.MAT_BLEND] = 0.0
    return visibility.AlphaTest(suv, tri_mat, table, pack.arrays)


def _extra_columns(flags):
    """The columns of the tangent and the object-space position (-1: not carried)."""
    t_col = BASE_COLUMNS if flags.tangent else -1
    o_col = BASE_COLUMNS + (4 if flags.tangent else 0) if flags.object_position else -1
    return t_col, o_col


def _pixel_geometry(flags, width, height, clip, codes, ndc, order, gathered, opos,
                    materials, cull, eye, view_dir, ortho, ambient, dirlights, ptlights,
                    zbuffer, pool, threads, empty):
    """The colour render's triangles again, with the outputs' attributes, at the pixel
    grid: (screen (N, 4), tris (T, 3), tri_mat (T,), attrs (N, A))."""
    pos, nrm, uvs, tans, _, faces, face_mat = gathered
    nv = pos.shape[0]
    t_col, o_col = _extra_columns(flags)
    size = BASE_COLUMNS + (4 if t_col >= 0 else 0) + (3 if o_col >= 0 else 0)
    attrs = empty("attrs", (nv, size))
    geometry.run_chunks(pool, threads, nv, lambda lo, hi: output_attributes(
        pos, nrm, uvs, tans, opos, t_col, o_col, lo, hi, attrs))
    tris, _, tri_mat, new_clip, new_attrs, _ = geometry.cull_and_clip(
        clip, attrs, faces, face_mat, order, pos, materials, cull, eye, view_dir, ortho,
        ambient, dirlights, ptlights, False, pool, threads, codes, ndc, False, zbuffer,
        empty)
    if new_clip.shape[0]:
        clip = np.concatenate([clip, new_clip])
        attrs = np.concatenate([attrs, new_attrs])
    screen = empty("screen", (clip.shape[0], 4))
    unused = np.empty((clip.shape[0], 0))
    geometry.run_chunks(pool, threads, clip.shape[0], lambda lo, hi: geometry.screen_vertices(
        clip, unused, width, height, False, lo, hi, screen, unused))
    return screen, tris, tri_mat, attrs
