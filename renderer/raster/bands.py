"""Binning triangles into bands of BAND_ROWS rows, the unit of parallel raster work.

Each band lists the triangles whose scanlines reach into it, in drawing order, so a band
rendered alone produces exactly the pixels it would in a single-threaded render; threads
take bands in turn and write disjoint rows.
"""
import math

import numpy as np
from numba import njit

from .. import threadpool
from ..tolerances import BAND_ROWS


def bin_triangles(screen, tris, height, pool=None, parts=1, empty=None):
    """Band lists of the triangles, in drawing order.

    screen : (N, 4) float64 window-space vertices (y in column 1)
    tris   : (T, 3) int32
    pool, parts : threads to share the work (a threadpool.Pool and how many), or None;
                  fewer than threadpool.MIN_SHARE triangles a share are binned in this
                  thread
    empty  : empty(name, shape, dtype) for the arrays (a Workspace's); np.empty's if None
    Returns band_start (NB + 1,) int64 and band_tris (S,) int32, band b's triangles
    being band_tris[band_start[b]:band_start[b + 1]]. The lists do not depend on the
    number of threads: each thread fills whole bands, from every triangle in order.
    """
    nb = (height + BAND_ROWS - 1) // BAND_ROWS
    nt = tris.shape[0]
    if empty is None:
        def empty(name, shape, dtype):
            return np.empty(shape, dtype)
    first = empty("band_first", nt, np.int32)
    last = empty("band_last", nt, np.int32)
    counts = np.zeros(nb + 1, np.int64)
    parts = max(1, min(threadpool.parts(parts, nt) if pool is not None else 1, nb))
    tri_cuts = [nt * k // parts for k in range(parts + 1)]
    band_cuts = [nb * k // parts for k in range(parts + 1)]

    def run(work):
        if parts == 1:
            work(0)
        else:
            pool.map(work, range(parts))

    run(lambda k: band_spans(screen, tris, height, tri_cuts[k], tri_cuts[k + 1], first, last))
    run(lambda k: count_bands(first, last, band_cuts[k], band_cuts[k + 1], counts))
    np.cumsum(counts, out=counts)
    band_tris = empty("band_tris", counts[nb], np.int32)
    run(lambda k: fill_bands(first, last, band_cuts[k], band_cuts[k + 1], counts, band_tris))
    return counts, band_tris


@njit(cache=True, nogil=True)
def band_spans(screen, tris, height, lo, hi, first, last):
    """first[t], last[t]: the first and last band that the scanlines of triangle t reach
    (last < first when it covers no scanline), for t in [lo, hi)."""
    # Unsigned indices (see geometry.UNSIGNED_INDICES): no negative-index wrap.
    for t in range(np.uint64(lo), np.uint64(hi)):
        a, b, c = np.uint64(tris[t, 0]), np.uint64(tris[t, 1]), np.uint64(tris[t, 2])
        y_min = min(screen[a, 1], screen[b, 1], screen[c, 1])
        y_max = max(screen[a, 1], screen[b, 1], screen[c, 1])
        r0 = max(int(math.ceil(y_min - 0.5)), 0)
        r1 = min(int(math.ceil(y_max - 0.5)), height)  # exclusive
        if r0 >= r1:
            first[t] = 0
            last[t] = -1
        else:
            first[t] = r0 // BAND_ROWS
            last[t] = (r1 - 1) // BAND_ROWS


@njit(cache=True, nogil=True)
def count_bands(first, last, b_lo, b_hi, counts):
    """counts[b + 1] = the number of triangles reaching band b, for b in [b_lo, b_hi)."""
    for t in range(first.shape[0]):
        f, l = max(first[t], b_lo), min(last[t], b_hi - 1)
        for b in range(f, l + 1):
            counts[b + 1] += 1


@njit(cache=True, nogil=True)
def fill_bands(first, last, b_lo, b_hi, start, band_tris):
    """Write the lists of the bands [b_lo, b_hi) at their offsets ``start``, in order."""
    if b_hi <= b_lo:
        return
    fill = start[b_lo:b_hi].copy()
    for t in range(first.shape[0]):
        f, l = max(first[t], b_lo), min(last[t], b_hi - 1)
        for b in range(f, l + 1):
            band_tris[fill[b - b_lo]] = t
            fill[b - b_lo] += 1
