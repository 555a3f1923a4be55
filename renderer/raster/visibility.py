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

Two compile-time flags, closure constants as in renderer/variants.py: ``zbuffer`` (the
depth test) and ``ids`` (the triangle index buffer). Each of the four variants compiles
once per machine into Numba's cache.
"""
import functools

import numpy as np
from numba import njit

from ..tolerances import BAND_ROWS, MIN_SCREEN_AREA
from . import bands as banding
from .scanline import edge_setup, first_centre_at_or_after, plane_gradient, sort_by_y, span_ends


@functools.lru_cache(maxsize=None)
def visibility_kernel(zbuffer, ids):
    """The band kernel of the visibility pass, compiled with the depth test (``zbuffer``)
    and the triangle index buffer (``ids``) on or off.

    kernel(bands, band_start, band_tris, screen, tris, depth, tri_ids, clear)
        bands      : (B,) int64, the bands this call draws
        band_start, band_tris : renderer/raster/bands.py's band lists
        screen     : (N, 4) float64 window-space vertices (x, y, z/w, 1/w)
        tris       : (T, 3) int32 vertex indices
        depth      : (H, W) float64 depth buffer (z/w)
        tri_ids    : (H, W) int32 triangle index buffer (unused without ``ids``)
        clear      : clear each band first (depth to +inf, indices to -1)
    """
    ZBUF = bool(zbuffer)
    IDS = bool(ids)

    def visibility_bands(bands, band_start, band_tris, screen, tris, depth, tri_ids, clear):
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
                    for i in range(i_first, i_end):
                        z = z0 + dzdx * (i + 0.5 - ax)
                        if ZBUF and z >= dflat[d0 + i]:
                            continue
                        dflat[d0 + i] = z
                        if IDS:
                            iflat[d0 + i] = t

    visibility_bands.__name__ = visibility_bands.__qualname__ = (
        f"visibility_bands_{int(ZBUF)}{int(IDS)}")
    return njit(cache=True, nogil=True, error_model="numpy")(visibility_bands)


def draw(screen, tris, width, height, zbuffer=True, ids=True, pool=None, threads=1,
         empty=None):
    """The visibility pass over a whole image: (depth, tri_ids).

    screen : (N, 4) float64 window-space vertices for a ``width`` x ``height`` image
    tris   : (T, 3) int32, in drawing order (the painter's order without ``zbuffer``)
    pool, threads : a ThreadPoolExecutor and how many threads share the bands, or None
    empty  : empty(name, shape, dtype) for the buffers and band lists (a Workspace's, so
             that a render's next pass reuses them); new arrays by default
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
    kernel = visibility_kernel(zbuffer, ids)
    n_bands = band_start.shape[0] - 1
    workers = max(1, min(threads if pool is not None else 1, n_bands))

    def run(k):
        kernel(np.arange(k, n_bands, workers, dtype=np.int64), band_start, band_tris,
               screen, tris, depth, tri_ids, True)

    if workers == 1:
        run(0)
    else:
        list(pool.map(run, range(workers)))
    return depth, (tri_ids if ids else None)
