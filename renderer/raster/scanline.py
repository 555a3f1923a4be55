"""Per-triangle scanline kernels: edge walking, spans, depth test and shading.

One triangle is drawn as the classic scanline rasteriser draws it:

1. sort its vertices by y (a on top, c at the bottom, b in between);
2. walk the long edge a-c and the short edges a-b then b-c one scanline at a time, with
   the per-scanline slopes dx/dy of the left and right edges (dx_L, dx_R);
3. fill each span between them from left to right, stepping every interpolant by its
   per-pixel increment d/dx.

Pixel centres sit at (i + 0.5, j + 0.5). The fill rule is the top-left rule: a scanline
j is covered when y_top <= j + 0.5 < y_bottom, a pixel when x_L <= i + 0.5 < x_R. The
walked x of an edge is within rounding of the true edge, so the pixels at the ends of a
span are settled by the edge's own edge function, evaluated at their centres: a centre
exactly on an edge shared by two triangles is on the left edge of one (in) and the right
edge of the other (out), whatever the rounding of the slopes, so a closed mesh has no
cracks and no pixel drawn twice.

Interpolants are planes over the screen: f(x, y) = f_a + df/dx (x - x_a) + df/dy (y - y_a)
with gradients from the triangle's three vertices. Depth is z/w (NDC depth, linear in
screen space). Attributes arrive divided by w, together with q = 1/w, and are divided back
per pixel: perspective-correct interpolation (Heckbert and Moreton, "Interpolation for
polygon texture mapping and shading", 1991). With ``perspective_correct: false`` they
arrive undivided and are used as interpolated (affine).

The scene's choices (the shading kinds present, perspective or affine, z-buffer or
painter) are closure constants of the kernel, so each scene gets one compiled with exactly
the branches it uses (see renderer/variants.py).
"""
import functools
import math

import numpy as np
from numba import njit

from .. import procedural, shading, textures
from ..shading import (GOURAUD, MAT_BUMP_MAP, MAT_BUMP_STRENGTH, MAT_LIGHT_MAP,
                       MAT_LIGHT_MAP_S, MAT_MODE, MAT_NORMAL_MAP, MAT_NORMAL_MATRIX,
                       MAT_NORMAL_SPACE, MAT_SPECULAR_MAP, MAT_TEXTURE, MATCAP, NORMAL_TANGENT,
                       PHONG, PHONG_MAP)
from ..tolerances import BAND_ROWS, MIN_NORMAL_LENGTH, MIN_SCREEN_AREA
from .predicates import edge_sign

# Per-thread counters, by index.
COUNT_FRAGMENTS, COUNT_SHADED = 0, 1

_MAX_INTERP = 32
#: Spans at least this long are interpolated a pass per interpolant and lit by
#: shading.light_span (vectorised); shorter ones pixel by pixel. Both give the same bits.
_SPAN_VECTOR_MIN = 16


@njit(cache=True)
def _kind(mode):
    """0: one colour per triangle (unlit, flat); 1: colours interpolated (gouraud);
    2: shaded per pixel (phong, phong_map, matcap)."""
    if mode == GOURAUD:
        return 1
    if mode == PHONG or mode == PHONG_MAP or mode == MATCAP:
        return 2
    return 0


@njit(cache=True)
def first_centre_at_or_after(v):
    """The smallest integer n with n + 0.5 >= v: the first pixel row (or column) whose
    centre is not before coordinate v. ceil(v - 0.5) up to its rounding, then made exact
    by comparing with the centre itself (n + 0.5 is exact)."""
    n = np.ceil(v - 0.5)   # a float: one conversion to int at the end, not a round trip
    if n - 0.5 >= v:
        n -= 1.0
    elif n + 0.5 < v:
        n += 1.0
    return int(n)


@njit(cache=True, nogil=True)
def clear_band(b, colour, depth, background, zbuffer):
    """Clear the rows of band b: colour to ``background`` (3,) float64, depth (when
    ``zbuffer``) to +inf. The raster kernel clears each band just before it draws it,
    so the clearing is parallel and the band's rows (0.6 MB at 1920 wide) are still in
    the core's cache when its triangles test and write them."""
    height, width = colour.shape[0], colour.shape[1]
    r, g, bl = background[0], background[1], background[2]
    for j in range(b * BAND_ROWS, min((b + 1) * BAND_ROWS, height)):
        row = colour[j]
        for i in range(width):
            row[i, 0] = r
            row[i, 1] = g
            row[i, 2] = bl
        if zbuffer:
            drow = depth[j]
            for i in range(width):
                drow[i] = np.inf


@njit(cache=True)
def _mapped_normal(nx, ny, nz, tx, ty, tz, hand, mat, u, v, dudx, dvdx, dudy, dvdy, ox, oy,
                   oz, texels, levels, tex_table, tex_scales, proc, normal_map, bump_map,
                   tangent):
    """The shading normal after a material's normal map or bump map (if it has one).

    n : unit interpolated normal;  t, hand : the interpolated tangent and handedness
    (zero without ``tangent``). Tangent space: n' = T m_x + B m_y + N m_z with
    m = 2 texel - 1 and B = handedness * N x T, T made orthogonal to N (Gram-Schmidt). Object space:
    n' = (normal matrix) m. Bump map: n' = N - strength (dh/du T + dh/dv B), h the map's
    luminance (Blinn, "Simulation of wrinkled surfaces", 1978). A procedural bump map
    (index -2 - row) is a height field over object space: its gradient g goes to world
    space by the normal matrix and n' = N - strength (g - (g.N) N), its surface part.
    """
    nm = int(mat[MAT_NORMAL_MAP]) if normal_map else -1
    bm = int(mat[MAT_BUMP_MAP]) if bump_map else -1
    if nm == -1 and bm == -1:
        return nx, ny, nz
    if nm == -1 and bm <= -2:
        gx, gy, gz = procedural.height_gradient_at(proc, -2 - bm, ox, oy, oz)
        o = MAT_NORMAL_MATRIX
        wx = mat[o] * gx + mat[o + 1] * gy + mat[o + 2] * gz
        wy = mat[o + 3] * gx + mat[o + 4] * gy + mat[o + 5] * gz
        wz = mat[o + 6] * gx + mat[o + 7] * gy + mat[o + 8] * gz
        d = wx * nx + wy * ny + wz * nz
        k = mat[MAT_BUMP_STRENGTH]
        return shading.normalize3(nx - k * (wx - d * nx), ny - k * (wy - d * ny),
                                  nz - k * (wz - d * nz))
    bx = by = bz = 0.0
    if tangent:
        d = tx * nx + ty * ny + tz * nz
        tx, ty, tz = shading.normalize3(tx - d * nx, ty - d * ny, tz - d * nz)
        sign = 1.0 if hand >= 0.0 else -1.0
        bx = sign * (ny * tz - nz * ty)
        by = sign * (nz * tx - nx * tz)
        bz = sign * (nx * ty - ny * tx)
    if nm >= 0:
        r, g, b = textures.sample(texels, levels, tex_table, tex_scales, nm, u, v, dudx,
                                  dvdx, dudy, dvdy)
        mx, my, mz = 2.0 * r - 1.0, 2.0 * g - 1.0, 2.0 * b - 1.0
        if int(mat[MAT_NORMAL_SPACE]) == NORMAL_TANGENT:
            return shading.normalize3(tx * mx + bx * my + nx * mz,
                                      ty * mx + by * my + ny * mz,
                                      tz * mx + bz * my + nz * mz)
        o = MAT_NORMAL_MATRIX
        return shading.normalize3(mat[o] * mx + mat[o + 1] * my + mat[o + 2] * mz,
                                  mat[o + 3] * mx + mat[o + 4] * my + mat[o + 5] * mz,
                                  mat[o + 6] * mx + mat[o + 7] * my + mat[o + 8] * mz)
    hu, hv = textures.sample_height_gradient(texels, levels, tex_table, tex_scales, bm, u, v)
    k = mat[MAT_BUMP_STRENGTH]
    return shading.normalize3(nx - k * (hu * tx + hv * bx), ny - k * (hu * ty + hv * by),
                              nz - k * (hu * tz + hv * bz))


@njit(cache=True, forceinline=True)
def _light_map(nx, ny, nz, mat, view_rot, texels, levels, tex_table, tex_scales):
    """D and S of a phong map or matcap: one lookup at the view-space normal.

    The map is indexed like a sphere map: (u, v) = (0.5 + 0.5 n_x, 0.5 + 0.5 n_y) with
    n in view space (x right, y up, z toward the viewer); see renderer/lightmaps.py.
    Sampled bilinear from level 0 with clamping, whatever the map's filter: a phong map's D
    and S are two textures of one size, so the weights and addresses serve both.
    """
    vx = view_rot[0, 0] * nx + view_rot[0, 1] * ny + view_rot[0, 2] * nz
    vy = view_rot[1, 0] * nx + view_rot[1, 1] * ny + view_rot[1, 2] * nz
    tid = int(mat[MAT_LIGHT_MAP])
    sid = int(mat[MAT_LIGHT_MAP_S])
    row = tex_table[tid, textures.TEX_FIRST_LEVEL]
    base = levels[row, textures.LEVEL_OFFSET]
    width = levels[row, textures.LEVEL_WIDTH]
    height = levels[row, textures.LEVEL_HEIGHT]
    x = min(max((0.5 + 0.5 * vx) * width - 0.5, 0.0), width - 1.0)
    y = min(max((0.5 + 0.5 * vy) * height - 0.5, 0.0), height - 1.0)
    i0 = min(int(x), width - 2) if width > 1 else 0
    j0 = min(int(y), height - 2) if height > 1 else 0
    a = x - i0
    c = y - j0
    i1 = min(i0 + 1, width - 1)
    j1 = min(j0 + 1, height - 1)
    w00, w10, w01, w11 = (1 - a) * (1 - c), a * (1 - c), (1 - a) * c, a * c
    k00, k10 = j0 * width + i0, j0 * width + i1
    k01, k11 = j1 * width + i0, j1 * width + i1
    dr = (w00 * texels[base + k00, 0] + w10 * texels[base + k10, 0]
          + w01 * texels[base + k01, 0] + w11 * texels[base + k11, 0])
    dg = (w00 * texels[base + k00, 1] + w10 * texels[base + k10, 1]
          + w01 * texels[base + k01, 1] + w11 * texels[base + k11, 1])
    db = (w00 * texels[base + k00, 2] + w10 * texels[base + k10, 2]
          + w01 * texels[base + k01, 2] + w11 * texels[base + k11, 2])
    sr = sg = sb = 0.0
    if sid >= 0:
        base = levels[tex_table[sid, textures.TEX_FIRST_LEVEL], textures.LEVEL_OFFSET]
        sr = (w00 * texels[base + k00, 0] + w10 * texels[base + k10, 0]
              + w01 * texels[base + k01, 0] + w11 * texels[base + k11, 0])
        sg = (w00 * texels[base + k00, 1] + w10 * texels[base + k10, 1]
              + w01 * texels[base + k01, 1] + w11 * texels[base + k11, 1])
        sb = (w00 * texels[base + k00, 2] + w10 * texels[base + k10, 2]
              + w01 * texels[base + k01, 2] + w11 * texels[base + k11, 2])
    return dr, dg, db, sr, sg, sb


@functools.lru_cache(maxsize=None)
def raster_kernel(variant):
    """The band kernel of one ``Variant``, compiled with its flags as constants.

    The flags and the attribute layout are closure constants: Numba folds them and prunes
    the branches they switch off, and keys its on-disk cache on their values, so each
    variant compiles once per machine (renderer/variants.py names the flags). The kernel
    is one function, the triangle loop included, so that nothing but constants is closed
    over.
    """
    lay = variant.layout()
    HAS_VCOLOR = variant.has_vcolor
    HAS_PIXEL = variant.has_pixel
    NEED_POS = variant.need_pos
    PERSP = variant.perspective_correct
    ZBUF = variant.zbuffer
    TEXTURED = variant.textured
    SPEC_MAP = variant.has_specular_map
    BUMPY = variant.has_normal_map or variant.has_bump_map
    NORMAL_MAP = variant.has_normal_map
    BUMP_MAP = variant.has_bump_map
    TANGENT = variant.need_tangent
    LIGHT_MAP = variant.has_light_map
    NEED_UV = variant.need_uv
    NEED_LOD = variant.need_lod
    PROCEDURAL = variant.procedural
    O_D, O_S, O_UV, O_N, O_P, O_T = lay.col_d, lay.col_s, lay.uv, lay.normal, lay.pos, lay.tangent
    O_OBJ = lay.obj
    HAS_S = lay.col_s >= 0
    R0_LO, R0_HI = lay.const_range
    R1_LO, R1_HI = lay.vcolor_range
    R2_LO, R2_HI = lay.pixel_range
    # Scratch rows past the attribute slots: x - x_a of the pixel centre, w = 1/q, the
    # texture-coordinate derivatives, the unit view vector.
    S_DX = lay.size
    S_W = S_DX + 1
    S_DUDX, S_DVDX, S_DUDY, S_DVDY = S_W + 1, S_W + 2, S_W + 3, S_W + 4
    S_VX, S_VY, S_VZ = S_W + 5, S_W + 6, S_W + 7
    S_D = S_VZ + 1   # D and S of span lighting (6 rows), then its 4 scratch rows
    S_T = S_D + 6
    S_LOD = S_T + 4  # the texture's mip level and blend weight: textures.lod_span
    S_ROWS = S_LOD + 2

    def raster_bands(bands, band_start, band_tris, screen, sattrs, tris, tri_colour,
                     tri_mat, materials, colour, depth, clear, background, eye, view_dir,
                     ortho, view_rot, ambient, dirlights, ptlights, texels, levels, tex_table,
                     tex_scales, proc, counts):
        """Draw the triangles of each band in ``bands``, in their listed (drawing) order,
        after clearing the band if ``clear`` (see clear_band).

        bands      : (B,) int64 band indices (band b = rows [b * BAND_ROWS, (b+1) * BAND_ROWS))
        band_start : (NB + 1,) int64 offsets into band_tris;  band_tris : (S,) int32
        screen     : (N, 4) float64 x_w, y_w, z/w, q = 1/w per vertex
        sattrs     : (N, A) float64 attributes (the variant's Layout) times q
                     (perspective) or as they are (affine)
        tris       : (T, 3) int32;  tri_colour : (T, 6) float32 D and S;  tri_mat : (T,) int32
        colour     : (H, W, 3) float32, written;  depth : (H, W) float64 (unused without ZBUF)
        clear      : clear each band's rows first (else draw over what the buffers hold)
        background : (3,) float64, the colour the rows are cleared to
        view_rot   : (3, 3) float64 world to view rotation (for phong maps and matcaps)
        texels, levels, tex_table, tex_scales : the scene's TexturePack arrays
        proc       : (P, procedural.PARAMS_SIZE) float64 procedural texture rows; a map
                     column of a material holds an image index >= 0, or -2 - row for a
                     procedural texture, or -1 for none
        counts     : (2,) int64 COUNT_* totals, added to
        """
        height = colour.shape[0]
        width = colour.shape[1]
        # Interpolant 0 is depth, 1 is q = 1/w, 2 + k is attribute slot k.
        fa = np.zeros(_MAX_INTERP)
        dfdx = np.zeros(_MAX_INTERP)
        dfdy = np.zeros(_MAX_INTERP)
        cur = np.zeros(_MAX_INTERP)
        # The scratch rows of one span: attribute slot a in row a, then S_* rows.
        span = np.zeros((S_ROWS, width))
        vis = np.ones(width, np.bool_)
        dflat = depth.reshape(-1)
        fragments = 0
        shaded = 0
        # The material row is re-taken only when the material changes: a row view updates
        # the table's reference count, an atomic the threads would contend for.
        last_mat = 0
        mat = materials[0]
        for b in bands:
            if clear:
                clear_band(b, colour, depth, background, ZBUF)
            y0 = b * BAND_ROWS
            y1 = min(y0 + BAND_ROWS, height)
            for s in range(band_start[b], band_start[b + 1]):
                t = band_tris[s]
                ia, ib, ic = tris[t, 0], tris[t, 1], tris[t, 2]
                # Sort by y: a on top, c at the bottom.
                if screen[ib, 1] < screen[ia, 1]:
                    ia, ib = ib, ia
                if screen[ic, 1] < screen[ib, 1]:
                    ib, ic = ic, ib
                    if screen[ib, 1] < screen[ia, 1]:
                        ia, ib = ib, ia
                ax, ay = screen[ia, 0], screen[ia, 1]
                bx, by = screen[ib, 0], screen[ib, 1]
                cx, cy = screen[ic, 0], screen[ic, 1]
                area2 = (bx - ax) * (cy - ay) - (cx - ax) * (by - ay)
                if abs(area2) < MIN_SCREEN_AREA:
                    continue
                j_first = max(first_centre_at_or_after(ay), y0)
                j_end = min(first_centre_at_or_after(cy), y1)
                if j_first >= j_end:
                    continue

                if tri_mat[t] != last_mat:
                    last_mat = tri_mat[t]
                    mat = materials[last_mat]
                mode = int(mat[MAT_MODE])
                kind = _kind(mode)
                if kind == 0:
                    lo, hi = R0_LO, R0_HI
                elif kind == 1:
                    lo, hi = R1_LO, R1_HI
                else:
                    lo, hi = R2_LO, R2_HI
                has_uv = NEED_UV and lo <= O_UV < hi
                has_obj = PROCEDURAL and lo <= O_OBJ < hi
                tex_id = int(mat[MAT_TEXTURE]) if TEXTURED else -1
                # A trilinear image texture, whose level of detail long spans take a
                # span at a time.
                lod_span = (NEED_LOD and tex_id >= 0 and tex_table[tex_id, textures.TEX_FILTER]
                            == textures.FILTER_TRILINEAR)
                spec_id = int(mat[MAT_SPECULAR_MAP]) if SPEC_MAP else -1
                bumpy_mat = BUMPY and ((NORMAL_MAP and int(mat[MAT_NORMAL_MAP]) != -1)
                                       or (BUMP_MAP and int(mat[MAT_BUMP_MAP]) != -1))
                # Triangle setup: the plane gradients of every interpolant it uses.
                inv = 1.0 / area2
                e1x, e1y = bx - ax, by - ay
                e2x, e2y = cx - ax, cy - ay
                for k in range(2 + hi):
                    if 2 <= k < 2 + lo:
                        continue
                    if k == 0:
                        va, vb, vc = screen[ia, 2], screen[ib, 2], screen[ic, 2]
                    elif k == 1:
                        va, vb, vc = screen[ia, 3], screen[ib, 3], screen[ic, 3]
                    else:
                        va, vb, vc = sattrs[ia, k - 2], sattrs[ib, k - 2], sattrs[ic, k - 2]
                    fa[k] = va
                    dfdx[k] = ((vb - va) * e2y - (vc - va) * e1y) * inv
                    dfdy[k] = ((vc - va) * e1x - (vb - va) * e2x) * inv

                # Edges: the long one a-c, the short ones a-b (upper) and b-c (lower),
                # each started at its first scanline in these rows, then stepped by dx/dy.
                long_left = area2 > 0.0
                s_ac = e2x / e2y
                x_ac = ax + (j_first + 0.5 - ay) * s_ac
                j_mid = first_centre_at_or_after(by)
                s_ab = 0.0
                x_ab = 0.0
                if j_first < j_mid:
                    s_ab = e1x / e1y
                    x_ab = ax + (j_first + 0.5 - ay) * s_ab
                s_bc = 0.0
                x_bc = 0.0
                j_low = max(j_mid, j_first)
                if j_low < j_end:
                    s_bc = (cx - bx) / (cy - by)
                    x_bc = bx + (j_low + 0.5 - by) * s_bc

                for j in range(j_first, j_end):
                    if j < j_mid:
                        x_short = x_ab
                        x_ab += s_ab
                    else:
                        x_short = x_bc
                        x_bc += s_bc
                    # The edges of this row, top vertex first: long a-c, short a-b or b-c.
                    if j < j_mid:
                        spx, spy, sqx, sqy = ax, ay, bx, by
                    else:
                        spx, spy, sqx, sqy = bx, by, cx, cy
                    if long_left:
                        xl, xr = x_ac, x_short
                        lpx, lpy, lqx, lqy = ax, ay, cx, cy
                        rpx, rpy, rqx, rqy = spx, spy, sqx, sqy
                    else:
                        xl, xr = x_short, x_ac
                        lpx, lpy, lqx, lqy = spx, spy, sqx, sqy
                        rpx, rpy, rqx, rqy = ax, ay, cx, cy
                    x_ac += s_ac
                    # The walked x is within rounding of the edge; the exact signs of
                    # the edge functions settle the end pixels: a centre on a left edge
                    # is in (sign >= 0), one on a right edge is out (sign < 0 is in).
                    # Both are monotonic in x along the row, so the steps end; the
                    # estimates are clamped to the image first (the scissor).
                    yc = j + 0.5
                    if xl != xl:  # NaN from a slope of a near-horizontal needle: the
                        xl = ax   # edge functions below find the true end either way
                    if xr != xr:
                        xr = ax
                    i_first = min(max(first_centre_at_or_after(max(xl, -1.0)), 0), width)
                    while i_first > 0 and edge_sign(lpx, lpy, lqx, lqy, i_first - 0.5,
                                                    yc) >= 0:
                        i_first -= 1
                    while i_first < width and edge_sign(lpx, lpy, lqx, lqy, i_first + 0.5,
                                                        yc) < 0:
                        i_first += 1
                    i_end = min(max(first_centre_at_or_after(min(xr, width + 1.0)), 0), width)
                    while i_end > i_first and edge_sign(rpx, rpy, rqx, rqy, i_end - 0.5,
                                                        yc) >= 0:
                        i_end -= 1
                    while i_end < width and edge_sign(rpx, rpy, rqx, rqy, i_end + 0.5,
                                                      yc) < 0:
                        i_end += 1
                    if i_first >= i_end:
                        continue
                    # The span, in two passes. First, with no branches, so that LLVM
                    # vectorises it: the depth test, and every interpolant the triangle
                    # uses at every pixel centre, as the plane f_row + df/dx (x - x_a),
                    # divided by q, into a row of the scratch table; the normal made unit,
                    # the view vector, the texture-coordinate derivatives.
                    n = i_end - i_first
                    fragments += n
                    long_span = n >= _SPAN_VECTOR_MIN
                    dy0 = yc - ay
                    for k in range(2 + hi):
                        cur[k] = fa[k] + dfdy[k] * dy0
                    need_w = PERSP and (kind != 0 or has_uv or has_obj)
                    lit = HAS_PIXEL and kind == 2
                    view = lit and not (LIGHT_MAP and (mode == PHONG_MAP or mode == MATCAP))
                    # Lit a span at a time (the same arithmetic, vectorised) unless the
                    # normal comes from a map per pixel.
                    span_lit = view and long_span and not bumpy_mat
                    if not long_span:
                        # A short span: the same values, one pixel at a time (a pass per
                        # interpolant costs more than it saves here), hidden pixels skipped.
                        d0 = j * width + i_first
                        for k in range(n):
                            dx = (i_first + k) + 0.5 - ax
                            if ZBUF:
                                z = cur[0] + dfdx[0] * dx
                                old = dflat[d0 + k]
                                ok = not z >= old
                                vis[k] = ok
                                dflat[d0 + k] = z if ok else old
                                if not ok:
                                    continue
                            w = 1.0 / (cur[1] + dfdx[1] * dx) if need_w else 1.0
                            span[S_W, k] = w
                            for a in range(lo, hi):
                                span[a, k] = (cur[2 + a] + dfdx[2 + a] * dx) * w
                            if has_uv and NEED_LOD:
                                iu = 2 + O_UV
                                if PERSP:
                                    u = span[O_UV, k]
                                    v = span[O_UV + 1, k]
                                    span[S_DUDX, k] = (dfdx[iu] - u * dfdx[1]) * w
                                    span[S_DVDX, k] = (dfdx[iu + 1] - v * dfdx[1]) * w
                                    span[S_DUDY, k] = (dfdy[iu] - u * dfdy[1]) * w
                                    span[S_DVDY, k] = (dfdy[iu + 1] - v * dfdy[1]) * w
                                else:
                                    span[S_DUDX, k] = dfdx[iu]
                                    span[S_DVDX, k] = dfdx[iu + 1]
                                    span[S_DUDY, k] = dfdy[iu]
                                    span[S_DVDY, k] = dfdy[iu + 1]
                            if lit:
                                x, y, z = shading.normalize3(span[O_N, k], span[O_N + 1, k],
                                                             span[O_N + 2, k])
                                span[O_N, k] = x
                                span[O_N + 1, k] = y
                                span[O_N + 2, k] = z
                            if view:
                                px = py = pz = 0.0
                                if NEED_POS:
                                    px, py, pz = span[O_P, k], span[O_P + 1, k], span[O_P + 2, k]
                                x, y, z = shading.view_vector(px, py, pz, eye, view_dir, ortho)
                                span[S_VX, k] = x
                                span[S_VY, k] = y
                                span[S_VZ, k] = z
                    else:
                        for k in range(n):
                            span[S_DX, k] = (i_first + k) + 0.5 - ax
                        if ZBUF:
                            zrow = cur[0]
                            dz = dfdx[0]
                            d0 = j * width + i_first
                            for k in range(n):
                                z = zrow + dz * span[S_DX, k]
                                old = dflat[d0 + k]
                                ok = not z >= old
                                vis[k] = ok
                                dflat[d0 + k] = z if ok else old
                        if need_w:
                            qrow = cur[1]
                            dq = dfdx[1]
                            for k in range(n):
                                span[S_W, k] = 1.0 / (qrow + dq * span[S_DX, k])
                        else:
                            for k in range(n):
                                span[S_W, k] = 1.0
                        for a in range(lo, hi):
                            arow = cur[2 + a]
                            da = dfdx[2 + a]
                            for k in range(n):
                                span[a, k] = (arow + da * span[S_DX, k]) * span[S_W, k]
                        if has_uv and NEED_LOD:
                            # u = U / q with U = u q and q screen-linear, so by the quotient
                            # rule du/dx = (dU/dx - u dq/dx) / q, exactly.
                            iu = 2 + O_UV
                            if PERSP:
                                dux, dvx = dfdx[iu], dfdx[iu + 1]
                                duy, dvy = dfdy[iu], dfdy[iu + 1]
                                dqx, dqy = dfdx[1], dfdy[1]
                                for k in range(n):
                                    w = span[S_W, k]
                                    u = span[O_UV, k]
                                    v = span[O_UV + 1, k]
                                    span[S_DUDX, k] = (dux - u * dqx) * w
                                    span[S_DVDX, k] = (dvx - v * dqx) * w
                                    span[S_DUDY, k] = (duy - u * dqy) * w
                                    span[S_DVDY, k] = (dvy - v * dqy) * w
                            else:
                                for k in range(n):
                                    span[S_DUDX, k] = dfdx[iu]
                                    span[S_DVDX, k] = dfdx[iu + 1]
                                    span[S_DUDY, k] = dfdy[iu]
                                    span[S_DVDY, k] = dfdy[iu + 1]
                        if lit:
                            for k in range(n):  # shading.normalize3, without its branch
                                x = span[O_N, k]
                                y = span[O_N + 1, k]
                                z = span[O_N + 2, k]
                                length = math.sqrt(x * x + y * y + z * z)
                                inv = 1.0 / length
                                small = length < MIN_NORMAL_LENGTH
                                span[O_N, k] = 0.0 if small else x * inv
                                span[O_N + 1, k] = 0.0 if small else y * inv
                                span[O_N + 2, k] = 0.0 if small else z * inv
                            if view:
                                if ortho:
                                    for k in range(n):
                                        span[S_VX, k] = view_dir[0]
                                        span[S_VY, k] = view_dir[1]
                                        span[S_VZ, k] = view_dir[2]
                                else:
                                    ex, ey, ez = eye[0], eye[1], eye[2]
                                    for k in range(n):  # shading.view_vector
                                        x = ex
                                        y = ey
                                        z = ez
                                        if NEED_POS:
                                            x = ex - span[O_P, k]
                                            y = ey - span[O_P + 1, k]
                                            z = ez - span[O_P + 2, k]
                                        length = math.sqrt(x * x + y * y + z * z)
                                        inv = 1.0 / length
                                        small = length < MIN_NORMAL_LENGTH
                                        span[S_VX, k] = 0.0 if small else x * inv
                                        span[S_VY, k] = 0.0 if small else y * inv
                                        span[S_VZ, k] = 0.0 if small else z * inv
                                if span_lit:
                                    shading.light_span(span, n, O_N, O_P, S_VX, S_D, S_T, mat,
                                                       ambient, dirlights, ptlights, NEED_POS)
                        if NEED_LOD and lod_span:
                            textures.lod_span(span, n, S_DUDX, S_LOD, tex_table, levels,
                                              tex_scales, tex_id)
                    # Second, per visible pixel: lighting, texel fetches, the colour.
                    for k in range(n):
                        if ZBUF and not vis[k]:
                            continue
                        i = i_first + k
                        shaded += 1
                        ox = oy = oz = 0.0
                        if has_obj:
                            ox = span[O_OBJ, k]
                            oy = span[O_OBJ + 1, k]
                            oz = span[O_OBJ + 2, k]
                        u = v = 0.0
                        dudx = dvdx = dudy = dvdy = 0.0
                        if has_uv:
                            u = span[O_UV, k]
                            v = span[O_UV + 1, k]
                            if NEED_LOD:
                                dudx = span[S_DUDX, k]
                                dvdx = span[S_DVDX, k]
                                dudy = span[S_DUDY, k]
                                dvdy = span[S_DVDY, k]
                        # The light D (multiplied by the texture) and S of this pixel.
                        if kind == 0:
                            dr, dg, db = tri_colour[t, 0], tri_colour[t, 1], tri_colour[t, 2]
                            sr, sg, sb = tri_colour[t, 3], tri_colour[t, 4], tri_colour[t, 5]
                        elif HAS_VCOLOR and kind == 1:
                            dr = span[O_D, k]
                            dg = span[O_D + 1, k]
                            db = span[O_D + 2, k]
                            sr = sg = sb = 0.0
                            if HAS_S:
                                sr = span[O_S, k]
                                sg = span[O_S + 1, k]
                                sb = span[O_S + 2, k]
                        else:
                            dr = dg = db = sr = sg = sb = 0.0
                            if HAS_PIXEL and span_lit:
                                dr, dg, db = span[S_D, k], span[S_D + 1, k], span[S_D + 2, k]
                                sr, sg, sb = span[S_D + 3, k], span[S_D + 4, k], span[S_D + 5, k]
                            elif HAS_PIXEL:
                                nx = span[O_N, k]
                                ny = span[O_N + 1, k]
                                nz = span[O_N + 2, k]
                                if BUMPY:
                                    tx = ty = tz = hand = 0.0
                                    if TANGENT:
                                        tx = span[O_T, k]
                                        ty = span[O_T + 1, k]
                                        tz = span[O_T + 2, k]
                                        hand = span[O_T + 3, k]
                                    nx, ny, nz = _mapped_normal(
                                        nx, ny, nz, tx, ty, tz, hand, mat, u, v, dudx, dvdx,
                                        dudy, dvdy, ox, oy, oz, texels, levels, tex_table,
                                        tex_scales, proc, NORMAL_MAP, BUMP_MAP, TANGENT)
                                if LIGHT_MAP and (mode == PHONG_MAP or mode == MATCAP):
                                    dr, dg, db, sr, sg, sb = _light_map(
                                        nx, ny, nz, mat, view_rot, texels, levels,
                                        tex_table, tex_scales)
                                else:
                                    px = py = pz = 0.0
                                    if NEED_POS:
                                        px = span[O_P, k]
                                        py = span[O_P + 1, k]
                                        pz = span[O_P + 2, k]
                                    dr, dg, db, sr, sg, sb = shading.light_terms(
                                        px, py, pz, nx, ny, nz, span[S_VX, k], span[S_VY, k],
                                        span[S_VZ, k], mat, ambient, dirlights, ptlights)
                        if TEXTURED and tex_id != -1:
                            if NEED_LOD and lod_span and long_span:
                                tr, tg, tb = textures.sample_level(
                                    texels, levels, tex_table, tex_scales, tex_id, u, v,
                                    int(span[S_LOD, k]), span[S_LOD + 1, k])
                            elif tex_id >= 0:
                                tr, tg, tb = textures.sample(texels, levels, tex_table,
                                                             tex_scales, tex_id, u, v,
                                                             dudx, dvdx, dudy, dvdy)
                            elif PROCEDURAL:
                                tr, tg, tb = procedural.evaluate_at(proc, -2 - tex_id, ox,
                                                                 oy, oz)
                            else:
                                tr = tg = tb = 1.0
                            dr *= tr
                            dg *= tg
                            db *= tb
                        if SPEC_MAP and spec_id != -1:
                            if spec_id >= 0:
                                kr, kg, kb = textures.sample(texels, levels, tex_table,
                                                             tex_scales, spec_id, u, v,
                                                             dudx, dvdx, dudy, dvdy)
                            elif PROCEDURAL:
                                kr, kg, kb = procedural.evaluate_at(proc, -2 - spec_id, ox,
                                                                 oy, oz)
                            else:
                                kr = kg = kb = 1.0
                            sr *= kr
                            sg *= kg
                            sb *= kb
                        colour[j, i, 0] = dr + sr
                        colour[j, i, 1] = dg + sg
                        colour[j, i, 2] = db + sb
        counts[COUNT_FRAGMENTS] += fragments
        counts[COUNT_SHADED] += shaded

    # Each variant gets its own name: Numba names compiled functions by qualname and a
    # per-process counter, so two variants compiled in different processes could share
    # a symbol, and loaded from the disk cache into one process, bind to each other's
    # environment. error_model numpy: a division by zero gives inf, never an exception.
    raster_bands.__name__ = raster_bands.__qualname__ = "raster_bands_" + variant_key(variant)
    return njit(cache=True, nogil=True, error_model="numpy")(raster_bands)


def variant_key(variant):
    """A short name for a variant: its flags as bits, in hexadecimal."""
    return format(sum(1 << k for k, flag in enumerate(variant) if flag), "x")
