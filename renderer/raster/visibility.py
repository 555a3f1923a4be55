"""The visibility kernel: which triangle each pixel centre sees, and at what depth.

A depth-only variant of the raster kernel (renderer/raster/scanline.py): the same
triangle setup, edge walking, fill rule and depth test (the same stage functions, so
the same arithmetic and the same bits), and nothing else compiled in: no attribute is
interpolated, nothing is lit or textured. It draws

- the depth buffer, z/w at every pixel centre (+inf where nothing is drawn), the
  nearest surface's with a z-buffer, the last drawn surface's in the painter's order;
- with ``ids``, the index (into ``tris``) of the triangle that set it (-1 where none).

Shadow maps are its depth buffer seen from a light; the output buffers beyond colour
(depth, normal, object_id, uv) are computed from its triangle indices at each pixel
centre, so that they never blend across an edge. Because it runs the colour kernel's
own depth test on the same window coordinates, a ``samples: 1`` colour render and this
kernel agree on the visible triangle at every pixel.

Three compile-time flags, closure constants as in renderer/variants.py: ``zbuffer`` (the
depth test), ``ids`` (the triangle index buffer) and ``alpha_test`` (below). Each
variant compiles once per machine into Numba's cache; the four without the alpha test
are exactly what they were before it existed.

The alpha test (SCENE_FORMAT.md, Transparency: alpha-cut fragments write depth and cast
shadows) is for shadow maps of scenes with ``alpha_cutoff`` materials, and for any
buffer that must see through the holes of a cut-out. Only its variant interpolates the
texture coordinates and fetches alpha: for a triangle whose material (a row of
renderer/shading.py's material table) has a cutoff, a pixel centre's opacity, the
material's times its alpha map's (renderer/textures.py Texture.alpha, sampled with the
same filter, level of detail and wrap as the colour kernel samples it), is compared
with the cutoff, and a fragment below it writes nothing. The texture coordinates arrive
divided by w with q = 1/w in ``screen`` (perspective-correct, as the colour kernel's
attributes do) and are interpolated with the colour kernel's arithmetic, so the same
window coordinates give the same cut. Transparent (blended) materials cast no shadow
and write no depth: this variant skips their triangles too (callers drawing shadow maps
had better leave them out of ``tris``, which costs nothing).
"""
import functools
from typing import NamedTuple

import numpy as np
from numba import njit

from .. import textures
from ..kinds import TEX_IMAGE
from ..shading import (MAT_ALPHA_CUTOFF, MAT_ALPHA_MAP, MAT_ALPHA_MAP_KIND, MAT_BLEND,
                       MAT_OPACITY)
from ..tolerances import BAND_ROWS, MIN_SCREEN_AREA
from . import bands as banding
from .scanline import edge_setup, first_centre_at_or_after, plane_gradient, sort_by_y, span_ends


class AlphaTest(NamedTuple):
    """What the alpha-test variant of :func:`draw` reads besides the triangles.

    suv       : (N, 2) float64 texture coordinates of each window-space vertex, times its
                q = 1/w (screen[:, 3]), as geometry.screen_vertices writes a
                perspective-correct attribute (an orthographic view has q = 1)
    tri_mat   : (T,) int32 the material row of each triangle
    materials : (M, shading.MAT_SIZE) float64 the material table (opacity, cutoff, blend,
                the alpha map's kind and index)
    pack      : the TexturePack arrays (texels, levels, textures, scales) holding the
                alpha maps (TexturePack.arrays)
    """

    suv: np.ndarray
    tri_mat: np.ndarray
    materials: np.ndarray
    pack: tuple


@functools.lru_cache(maxsize=None)
def visibility_kernel(zbuffer, ids, alpha_test=False):
    """The band kernel of the visibility pass, compiled with the depth test (``zbuffer``),
    the triangle index buffer (``ids``) and the alpha test (``alpha_test``) on or off.

    kernel(bands, band_start, band_tris, screen, tris, depth, tri_ids, clear
           [, suv, tri_mat, materials, texels, levels, tex_table, tex_scales])
        bands      : (B,) int64, the bands this call draws
        band_start, band_tris : renderer/raster/bands.py's band lists
        screen     : (N, 4) float64 window-space vertices (x, y, z/w, 1/w)
        tris       : (T, 3) int32 vertex indices
        depth      : (H, W) float64 depth buffer (z/w)
        tri_ids    : (H, W) int32 triangle index buffer (unused without ``ids``)
        clear      : clear each band first (depth to +inf, indices to -1)
        suv ... tex_scales : with ``alpha_test`` only (see AlphaTest; omitted otherwise)
    """
    ZBUF = bool(zbuffer)
    IDS = bool(ids)
    ALPHA = bool(alpha_test)

    def visibility_bands(bands, band_start, band_tris, screen, tris, depth, tri_ids, clear,
                         suv=None, tri_mat=None, materials=None, texels=None, levels=None,
                         tex_table=None, tex_scales=None):
        height = depth.shape[0]
        width = depth.shape[1]
        dflat = depth.reshape(-1)
        iflat = tri_ids.reshape(-1)
        for b in bands:
            y0 = b * BAND_ROWS
            y1 = min(y0 + BAND_ROWS, height)
            if clear:
                for k in range(y0 * width, y1 * width):
                    dflat[k] = np.inf
                    if IDS:
                        iflat[k] = -1
            for s in range(band_start[b], band_start[b + 1]):
                # -------- triangle setup: the depth plane only
                t = band_tris[s]
                i0, i1, i2 = tris[t, 0], tris[t, 1], tris[t, 2]
                ia, ib, ic = sort_by_y(i0, screen[i0, 1], i1, screen[i1, 1], i2,
                                       screen[i2, 1])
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
                za = screen[ia, 2]
                dzdx, dzdy = plane_gradient(za, screen[ib, 2], screen[ic, 2], bx - ax,
                                            by - ay, cx - ax, cy - ay, 1.0 / area2)
                # -------- the alpha test's setup: the material, and for a cut one with
                # an alpha map the planes of q, u q and v q (the colour kernel's).
                cut = False
                opacity = 1.0
                cutoff = -1.0
                aid = -1
                qa = dqdx = dqdy = ua = dudx_q = dudy_q = va = dvdx_q = dvdy_q = 0.0
                if ALPHA:
                    m = tri_mat[t]
                    if materials[m, MAT_BLEND] != 0.0:
                        continue   # transparent: no depth, no shadow
                    cutoff = materials[m, MAT_ALPHA_CUTOFF]
                    opacity = materials[m, MAT_OPACITY]
                    if cutoff >= 0.0:
                        if int(materials[m, MAT_ALPHA_MAP_KIND]) == TEX_IMAGE:
                            cut = True
                            aid = int(materials[m, MAT_ALPHA_MAP])
                            e1x, e1y, e2x, e2y = bx - ax, by - ay, cx - ax, cy - ay
                            inv = 1.0 / area2
                            qa = screen[ia, 3]
                            dqdx, dqdy = plane_gradient(qa, screen[ib, 3], screen[ic, 3],
                                                        e1x, e1y, e2x, e2y, inv)
                            ua = suv[ia, 0]
                            dudx_q, dudy_q = plane_gradient(ua, suv[ib, 0], suv[ic, 0],
                                                            e1x, e1y, e2x, e2y, inv)
                            va = suv[ia, 1]
                            dvdx_q, dvdy_q = plane_gradient(va, suv[ib, 1], suv[ic, 1],
                                                            e1x, e1y, e2x, e2y, inv)
                        elif opacity < cutoff:
                            continue   # a constant opacity below the cutoff: all cut
                # -------- edge walking, as the colour kernel walks them
                long_left = area2 > 0.0
                s_ac, x_ac, j_mid, s_ab, x_ab, s_bc, x_bc = edge_setup(ax, ay, bx, by, cx,
                                                                       cy, j_first, j_end)
                for j in range(j_first, j_end):
                    if j < j_mid:
                        x_short = x_ab
                        x_ab += s_ab
                        spx, spy, sqx, sqy = ax, ay, bx, by
                    else:
                        x_short = x_bc
                        x_bc += s_bc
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
                    yc = j + 0.5
                    i_first, i_end = span_ends(xl, xr, lpx, lpy, lqx, lqy, rpx, rpy, rqx,
                                               rqy, yc, ax, width)
                    # -------- depth test: scanline.depth_test's arithmetic
                    z0 = za + dzdy * (yc - ay)
                    d0 = j * width
                    dy0 = yc - ay
                    q0 = qa + dqdy * dy0
                    u0 = ua + dudy_q * dy0
                    v0 = va + dvdy_q * dy0
                    for i in range(i_first, i_end):
                        dx = i + 0.5 - ax
                        z = z0 + dzdx * dx
                        if ZBUF and z >= dflat[d0 + i]:
                            continue
                        if ALPHA and cut:
                            # The colour kernel's perspective_w, attribute and
                            # uv_derivatives, then the alpha map's texel.
                            w = 1.0 / (q0 + dqdx * dx)
                            u = (u0 + dudx_q * dx) * w
                            v = (v0 + dvdx_q * dx) * w
                            a, _, _ = textures.sample(
                                texels, levels, tex_table, tex_scales, aid, u, v,
                                (dudx_q - u * dqdx) * w, (dvdx_q - v * dqdx) * w,
                                (dudy_q - u * dqdy) * w, (dvdy_q - v * dqdy) * w)
                            if opacity * a < cutoff:
                                continue
                        dflat[d0 + i] = z
                        if IDS:
                            iflat[d0 + i] = t

    visibility_bands.__name__ = visibility_bands.__qualname__ = (
        f"visibility_bands_{int(ZBUF)}{int(IDS)}" + ("a" if ALPHA else ""))
    return njit(cache=True, nogil=True, error_model="numpy")(visibility_bands)


def draw(screen, tris, width, height, zbuffer=True, ids=True, pool=None, threads=1,
         empty=None, alpha=None):
    """The visibility pass over a whole image: (depth, tri_ids).

    screen : (N, 4) float64 window-space vertices for a ``width`` x ``height`` image
    tris   : (T, 3) int32, in drawing order (the painter's order without ``zbuffer``)
    pool, threads : a ThreadPoolExecutor and how many threads share the bands, or None
    empty  : empty(name, shape, dtype) for the buffers and band lists (a Workspace's, so
             that a render's next pass reuses them); new arrays by default
    alpha  : None, or an :class:`AlphaTest`: the alpha-test variant, where fragments of
             alpha-cut materials below their cutoff write nothing and transparent
             triangles are skipped (see the module docstring)
    Returns depth (H, W) float64 z/w (+inf where nothing is drawn) and tri_ids (H, W)
    int32 (-1 where nothing is drawn), or None without ``ids``.
    """
    screen = np.ascontiguousarray(screen, dtype=np.float64)
    tris = np.ascontiguousarray(tris, dtype=np.int32)
    if empty is None:
        def empty(name, shape, dtype):
            return np.empty(shape, dtype)
    band_start, band_tris = banding.bin_triangles(screen, tris, height, pool, threads,
                                                  empty)
    depth = empty("visibility depth", (height, width), np.float64)
    tri_ids = empty("visibility ids", (height, width) if ids else (1, 1), np.int32)
    kernel = visibility_kernel(zbuffer, ids, alpha is not None)
    n_bands = band_start.shape[0] - 1
    workers = max(1, min(threads if pool is not None else 1, n_bands))
    extra = ()
    if alpha is not None:
        extra = (np.ascontiguousarray(alpha.suv, dtype=np.float64),
                 np.ascontiguousarray(alpha.tri_mat, dtype=np.int32),
                 np.ascontiguousarray(alpha.materials, dtype=np.float64), *alpha.pack)

    def run(k):
        kernel(np.arange(k, n_bands, workers, dtype=np.int64), band_start, band_tris,
               screen, tris, depth, tri_ids, True, *extra)

    if workers == 1:
        run(0)
    else:
        list(pool.map(run, range(workers)))
    return depth, (tri_ids if ids else None)
