"""edge_sign: the exact sign of the edge function, against rational arithmetic."""
from fractions import Fraction

import numpy as np
from hypothesis import assume, given, settings, strategies as st

from renderer.raster.predicates import edge_sign


def exact(px, py, qx, qy, x, y):
    f = [Fraction(v) for v in (px, py, qx, qy, x, y)]
    value = (f[4] - f[0]) * (f[3] - f[1]) - (f[5] - f[1]) * (f[2] - f[0])
    return (value > 0) - (value < 0)


# Screen coordinates: zero, or magnitudes where products neither underflow nor overflow
# (the predicate's documented domain, |coordinate| in [1e-100, 1e100]).
coord = st.one_of(st.just(0.0),
                  st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False).filter(
                      lambda v: v == 0.0 or abs(v) >= 1e-100))


@settings(max_examples=400, deadline=None)
@given(coord, coord, coord, coord, coord, coord)
def test_random_points(px, py, qx, qy, x, y):
    assert edge_sign(px, py, qx, qy, x, y) == exact(px, py, qx, qy, x, y)


@settings(max_examples=400, deadline=None)
@given(coord, coord, coord, coord, st.floats(0, 1), st.integers(-3, 3))
def test_points_within_rounding_of_the_edge(px, py, qx, qy, t, ulps):
    """Points on the edge's line up to a few ulps: where float64 evaluation fails."""
    x = px + t * (qx - px)
    y = py + t * (qy - py)
    for _ in range(abs(ulps)):
        y = float(np.nextafter(y, np.inf if ulps > 0 else -np.inf))
    assume(all(v == 0.0 or abs(v) >= 1e-100 for v in (x, y)))
    assert edge_sign(px, py, qx, qy, x, y) == exact(px, py, qx, qy, x, y)


def test_the_sliver_that_float64_gets_wrong():
    # From the stability suite: the centre (2.5, 2.5) is just outside this edge.
    p, q = (-1.4127823165969295, 4.722641343745401), (2.5000044452826873, 2.500007825564633)
    assert edge_sign(*p, *q, 2.5, 2.5) == exact(*p, *q, 2.5, 2.5)
    assert edge_sign(0.5, 0.5, 2.5, 4.5, 1.5, 2.5) == 0  # exactly on the edge
