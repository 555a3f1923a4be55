"""The exact sign of an edge function: which side of an edge a pixel centre lies on.

The fill rule decides a pixel centre lying exactly on an edge; a float64 edge function
(x - px)(qy - py) - (y - py)(qx - px) can round a centre a hair off the edge onto it, or
onto the wrong side. ``edge_sign`` returns the sign of the exact value for float64
inputs, like Shewchuk's orient2d ("Adaptive Precision Floating-Point Arithmetic and Fast
Robust Geometric Predicates", 1997): the float64 value where its error bound proves its
sign, and otherwise an exact expansion sum of the error-free products (Dekker's split
and two-product, Knuth's two-sum). The exact path runs only for centres within rounding
of an edge. Exact wherever the products neither underflow nor overflow: coordinates of
magnitude 1e-100 to 1e100 (or 0), far beyond any screen.
"""
import numpy as np
from numba import njit

_SPLITTER = 134217729.0            # 2^27 + 1, Dekker's split of a float64
_EPS = 1.1102230246251565e-16      # 2^-53
_ERRBOUND = (3.0 + 16.0 * _EPS) * _EPS  # Shewchuk's ccwerrboundA


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _two_sum(a, b):
    x = a + b
    bv = x - a
    av = x - bv
    return x, (a - av) + (b - bv)


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _split(a):
    c = _SPLITTER * a
    big = c - a
    hi = c - big
    return hi, a - hi


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _two_product(a, b):
    x = a * b
    ahi, alo = _split(a)
    bhi, blo = _split(b)
    err = x - ahi * bhi - alo * bhi - ahi * blo
    return x, alo * blo - err


@njit(cache=True)
def _exact_sign(px, py, qx, qy, x, y):
    """Sign of (x - px)(qy - py) - (y - py)(qx - px) expanded, x qy - x py - px qy
    - y qx + y px + py qx, summed exactly."""
    terms = np.empty(12)
    terms[0], terms[1] = _two_product(x, qy)
    terms[2], terms[3] = _two_product(-x, py)
    terms[4], terms[5] = _two_product(-px, qy)
    terms[6], terms[7] = _two_product(-y, qx)
    terms[8], terms[9] = _two_product(y, px)
    terms[10], terms[11] = _two_product(py, qx)
    expansion = np.zeros(24)
    n = 0
    for k in range(12):
        # Shewchuk's GROW-EXPANSION: add one term, keeping every rounding error.
        q = terms[k]
        m = 0
        for i in range(n):
            q, h = _two_sum(q, expansion[i])
            if h != 0.0:
                expansion[m] = h
                m += 1
        expansion[m] = q
        n = m + 1
    for i in range(n - 1, -1, -1):  # the largest component carries the sign
        if expansion[i] > 0.0:
            return 1
        if expansion[i] < 0.0:
            return -1
    return 0


@njit(cache=True, forceinline=True)
def edge_sign(px, py, qx, qy, x, y):
    """Exact sign (-1, 0, 1) of (x - px)(qy - py) - (y - py)(qx - px): positive to the
    right of the edge from P to Q on screen (y down), zero on it."""
    left = (x - px) * (qy - py)
    right = (y - py) * (qx - px)
    det = left - right
    bound = _ERRBOUND * (abs(left) + abs(right))
    if det > bound:
        return 1
    if -det > bound:
        return -1
    return _exact_sign(px, py, qx, qy, x, y)
