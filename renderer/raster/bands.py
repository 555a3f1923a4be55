"""Binning triangles into bands of BAND_ROWS rows, the unit of parallel raster work.

Each band lists the triangles whose scanlines reach into it, in drawing order, so a band
rendered alone produces exactly the pixels it would in a single-threaded render; threads
take bands in turn and write disjoint rows.
"""
import math

import numpy as np
from numba import njit

from ..tolerances import BAND_ROWS


@njit(cache=True)
def bin_triangles(screen, tris, height):
    """Band lists of the triangles, in drawing order.

    screen : (N, 4) float64 window-space vertices (y in column 1)
    tris   : (T, 3) int32
    Returns band_start (NB + 1,) int64 and band_tris (S,) int32, band b's triangles
    being band_tris[band_start[b]:band_start[b + 1]].
    """
    nb = (height + BAND_ROWS - 1) // BAND_ROWS
    nt = tris.shape[0]
    first = np.empty(nt, np.int64)
    last = np.empty(nt, np.int64)
    counts = np.zeros(nb + 1, np.int64)
    for t in range(nt):
        y_min = min(screen[tris[t, 0], 1], screen[tris[t, 1], 1], screen[tris[t, 2], 1])
        y_max = max(screen[tris[t, 0], 1], screen[tris[t, 1], 1], screen[tris[t, 2], 1])
        r0 = max(int(math.ceil(y_min - 0.5)), 0)
        r1 = min(int(math.ceil(y_max - 0.5)), height)  # exclusive
        if r0 >= r1:
            first[t] = 0
            last[t] = -1
            continue
        first[t] = r0 // BAND_ROWS
        last[t] = (r1 - 1) // BAND_ROWS
        for b in range(first[t], last[t] + 1):
            counts[b + 1] += 1
    for b in range(nb):
        counts[b + 1] += counts[b]
    band_tris = np.empty(counts[nb], np.int32)
    fill = counts[:nb].copy()
    for t in range(nt):
        for b in range(first[t], last[t] + 1):
            band_tris[fill[b]] = t
            fill[b] += 1
    return counts, band_tris
