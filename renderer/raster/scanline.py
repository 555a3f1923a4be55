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

from .. import shading
from ..shading import GOURAUD, MAT_MODE, PHONG
from ..tolerances import BAND_ROWS, MIN_SCREEN_AREA

# Per-thread counters, by index.
COUNT_FRAGMENTS, COUNT_SHADED = 0, 1

_MAX_INTERP = 16


@njit(cache=True)
def _kind(mode):
    """0: one colour per triangle (unlit, flat); 1: colours interpolated (gouraud);
    2: lit per pixel (phong)."""
    if mode == GOURAUD:
        return 1
    if mode == PHONG:
        return 2
    return 0


@njit(cache=True)
def first_centre_at_or_after(v):
    """The smallest integer n with n + 0.5 >= v: the first pixel row (or column) whose
    centre is not before coordinate v. ceil(v - 0.5) up to its rounding, then made exact
    by comparing with the centre itself (n + 0.5 is exact)."""
    n = int(math.ceil(v - 0.5))
    if n - 0.5 >= v:
        n -= 1
    elif n + 0.5 < v:
        n += 1
    return n


@njit(cache=True)
def edge_value(px, py, qx, qy, x, y):
    """The edge function of the edge from P (top) to Q (below it) at (x, y): positive to
    its right on screen (y down), zero on it. The exact arbiter of a span's ends."""
    return (x - px) * (qy - py) - (y - py) * (qx - px)


@njit(cache=True, nogil=True)
def clear_bands(bands, colour, depth, background, zbuffer):
    """Clear the rows of each band in ``bands``: colour to ``background`` (3,) float64,
    depth (when ``zbuffer``) to +inf. Run by each thread on its own bands before it
    draws them, so clearing is parallel and leaves the rows in cache."""
    height, width = colour.shape[0], colour.shape[1]
    for b in bands:
        for j in range(b * BAND_ROWS, min((b + 1) * BAND_ROWS, height)):
            for i in range(width):
                colour[j, i, 0] = background[0]
                colour[j, i, 1] = background[1]
                colour[j, i, 2] = background[2]
                if zbuffer:
                    depth[j, i] = np.inf


@functools.lru_cache(maxsize=None)
def raster_kernel(HAS_VCOLOR, HAS_PIXEL, NEED_POS, PERSP, ZBUF):
    """The band kernel of one variant, compiled with its flags as constants.

    The flags are closure constants: Numba folds them and prunes the branches they switch
    off, and keys its on-disk cache on their values, so each variant compiles once per
    machine (renderer/variants.py names the flags). The kernel is one function, the
    triangle loop included, so that nothing but constants is closed over.
    """

    def raster_bands(bands, band_start, band_tris, screen, sattrs, tris, tri_colour,
                     tri_mat, materials, colour, depth, eye, view_dir, ortho, ambient,
                     dirlights, ptlights, counts):
        """Draw the triangles of each band in ``bands``, in their listed (drawing) order.

        bands      : (B,) int64 band indices (band b = rows [b * BAND_ROWS, (b+1) * BAND_ROWS))
        band_start : (NB + 1,) int64 offsets into band_tris;  band_tris : (S,) int32
        screen     : (N, 4) float64 x_w, y_w, z/w, q = 1/w per vertex
        sattrs     : (N, A) float64 attributes times q (perspective) or as they are (affine)
        tris       : (T, 3) int32;  tri_colour : (T, 3) float32;  tri_mat : (T,) int32
        colour     : (H, W, 3) float32, written;  depth : (H, W) float64 (unused without ZBUF)
        counts     : (2,) int64 COUNT_* totals, added to
        """
        height = colour.shape[0]
        width = colour.shape[1]
        # Interpolant 0 is depth, 1 is q = 1/w, then the attributes a triangle's kind uses.
        fa = np.zeros(_MAX_INTERP)
        dfdx = np.zeros(_MAX_INTERP)
        dfdy = np.zeros(_MAX_INTERP)
        cur = np.zeros(_MAX_INTERP)
        fragments = 0
        shaded = 0
        for b in bands:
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

                mat = materials[tri_mat[t]]
                kind = _kind(int(mat[MAT_MODE]))
                # Triangle setup: the plane gradients of every interpolant it uses.
                inv = 1.0 / area2
                e1x, e1y = bx - ax, by - ay
                e2x, e2y = cx - ax, cy - ay
                n_used = 1
                if kind != 0:
                    n_used = 2 + (3 if kind == 1 else sattrs.shape[1])
                for k in range(n_used):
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

                cr, cg, cb = tri_colour[t, 0], tri_colour[t, 1], tri_colour[t, 2]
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
                    # The walked x is within rounding of the edge; the edge functions
                    # settle the end pixels exactly: a centre on a left edge is in
                    # (value >= 0), one on a right edge is out (value < 0 is in).
                    yc = j + 0.5
                    # Both edge functions are monotonic in x along the row, so the steps
                    # end; the estimates are clamped to the image first (the scissor).
                    i_first = min(max(first_centre_at_or_after(max(xl, -1.0)), 0), width)
                    while i_first > 0 and edge_value(lpx, lpy, lqx, lqy, i_first - 0.5,
                                                     yc) >= 0.0:
                        i_first -= 1
                    while i_first < width and edge_value(lpx, lpy, lqx, lqy, i_first + 0.5,
                                                         yc) < 0.0:
                        i_first += 1
                    i_end = min(max(first_centre_at_or_after(min(xr, width + 1.0)), 0), width)
                    while i_end > i_first and edge_value(rpx, rpy, rqx, rqy, i_end - 0.5,
                                                         yc) >= 0.0:
                        i_end -= 1
                    while i_end < width and edge_value(rpx, rpy, rqx, rqy, i_end + 0.5,
                                                       yc) < 0.0:
                        i_end += 1
                    if i_first >= i_end:
                        continue
                    # The span: interpolants at its first pixel centre, then d/dx steps.
                    dx0 = i_first + 0.5 - ax
                    dy0 = j + 0.5 - ay
                    for k in range(n_used):
                        cur[k] = fa[k] + dfdx[k] * dx0 + dfdy[k] * dy0
                    for i in range(i_first, i_end):
                        fragments += 1
                        visible = True
                        if ZBUF:
                            if cur[0] >= depth[j, i]:
                                visible = False
                            else:
                                depth[j, i] = cur[0]
                        if visible:
                            shaded += 1
                            if kind == 0:
                                colour[j, i, 0] = cr
                                colour[j, i, 1] = cg
                                colour[j, i, 2] = cb
                            else:
                                w = 1.0 / cur[1] if PERSP else 1.0
                                if HAS_VCOLOR and kind == 1:
                                    colour[j, i, 0] = cur[2] * w
                                    colour[j, i, 1] = cur[3] * w
                                    colour[j, i, 2] = cur[4] * w
                                elif HAS_PIXEL and kind == 2:
                                    nx, ny, nz = shading.normalize3(cur[2] * w, cur[3] * w,
                                                                    cur[4] * w)
                                    px = py = pz = 0.0
                                    if NEED_POS:
                                        px, py, pz = cur[5] * w, cur[6] * w, cur[7] * w
                                    vx, vy, vz = shading.view_vector(px, py, pz, eye,
                                                                     view_dir, ortho)
                                    dr, dg, db, sr, sg, sb = shading.light_terms(
                                        px, py, pz, nx, ny, nz, vx, vy, vz, mat, ambient,
                                        dirlights, ptlights)
                                    colour[j, i, 0] = dr + sr
                                    colour[j, i, 1] = dg + sg
                                    colour[j, i, 2] = db + sb
                        for k in range(n_used):
                            cur[k] += dfdx[k]
        counts[COUNT_FRAGMENTS] += fragments
        counts[COUNT_SHADED] += shaded

    return njit(cache=True, nogil=True)(raster_bands)
