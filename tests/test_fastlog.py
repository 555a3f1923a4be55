"""renderer.fastlog.log2 against libm's, and the span level of detail against sample()."""
import math

import numpy as np
import pytest
from numba import njit

from renderer import fastlog
from renderer import textures as tx


@njit(cache=True)
def _fast_all(xs, out):
    for i in range(xs.size):
        out[i] = fastlog.log2(xs[i])


def fast(xs):
    out = np.empty_like(xs)
    _fast_all(xs, out)
    return out


def test_log2_is_within_1e_15_of_the_exact_value_over_the_normal_range():
    rng = np.random.default_rng(5)
    xs = np.concatenate([np.exp(rng.uniform(-690.0, 690.0, 200_000)),
                         rng.uniform(0.5, 2.0, 100_000),          # around e = 0, the mantissa
                         np.nextafter(math.sqrt(2.0), [0.0, 3.0]),  # the reduction's edge
                         [1e-300, 1e300, 2.2250738585072014e-308, 1.7976931348623157e308]])
    exact = np.log2(xs.astype(np.longdouble))
    err = np.abs(fast(xs) - exact) / np.maximum(1.0, np.abs(exact))
    # Relative to max(1, |log2 x|): a few units in the last place of the result.
    assert float(err.max()) < 1e-15
    # Near x = 1 the result is small and the error is relative to it.
    near = rng.uniform(0.9, 1.1, 10_000)
    rel = np.abs(fast(near) - np.log2(near.astype(np.longdouble))) / np.abs(
        np.log2(near.astype(np.longdouble)))
    assert float(rel.max()) < 1e-13


def test_log2_is_exact_at_powers_of_two():
    e = np.arange(-1022.0, 1024.0)
    assert np.array_equal(fast(2.0 ** e), e)


def test_log2_agrees_with_libm_to_the_last_bits_typically():
    rng = np.random.default_rng(8)
    xs = np.exp(rng.uniform(-50.0, 50.0, 100_000))
    diff = np.abs(fast(xs) - np.log2(xs))
    ulp = np.spacing(np.abs(np.log2(xs)))
    assert float(np.max(diff / ulp)) <= 4.0


# ----------------------------------------------------------------- lod_span against sample


@njit(cache=True)
def _by_span(span, n, texels, levels, textures, scales, t, out):
    tx.lod_span(span, n, 2, 6, textures, levels, scales, t)
    for k in range(n):
        r, g, b = tx.sample_level(texels, levels, textures, scales, t, span[0, k],
                                  span[1, k], int(span[6, k]), span[7, k])
        out[0, k], out[1, k], out[2, k] = r, g, b


@njit(cache=True)
def _by_pixel(span, n, texels, levels, textures, scales, t, out):
    for k in range(n):
        r, g, b = tx.sample(texels, levels, textures, scales, t, span[0, k], span[1, k],
                            span[2, k], span[3, k], span[4, k], span[5, k])
        out[0, k], out[1, k], out[2, k] = r, g, b


@pytest.mark.parametrize("shape", [(64, 64), (256, 32), (1, 8), (37, 5)])
@pytest.mark.parametrize("wrap", ["repeat", "clamp", "mirror"])
def test_lod_span_then_sample_level_gives_sample_bits(shape, wrap):
    """The kernels' long spans take the level of detail a span at a time and the taps
    per pixel; short spans call sample(). Both must give the same bits, extreme
    derivatives (zero, NaN, inf, subnormal, beyond rho^2's range) included."""
    rng = np.random.default_rng(sum(shape))
    image = rng.random(shape + (3,)).astype(np.float32)
    pack = tx.pack([tx.make_texture(image, filter="trilinear", wrap=wrap, scale=(3.0, 0.7))])
    n = 3000
    span = np.zeros((8, n))
    span[0] = rng.normal(0.0, 5.0, n)
    span[1] = rng.normal(0.0, 5.0, n)
    span[2:6] = rng.normal(0.0, 1.0, (4, n)) * np.exp(rng.uniform(-12.0, 3.0, (4, n)))
    span[2, :10] = [0.0, math.nan, math.inf, 1e-200, 1e200, 1e-160, 1e160, -0.0, 5e-324,
                    1e-310]
    span[3:6, :10] = 0.0
    arrays = pack.arrays + (0,)
    want = np.zeros((3, n))
    got = np.zeros((3, n))
    _by_pixel(span, n, *arrays, want)
    _by_span(span, n, *arrays, got)
    assert np.array_equal(want.view(np.int64), got.view(np.int64))
    # The levels used span the pyramid: the test reaches blends, level 0 and the last.
    levels = span[6]
    assert levels.min() == 0 and levels.max() == pack.textures[0, tx.TEX_N_LEVELS] - 1
    assert np.count_nonzero((span[7] > 0.0) & (span[7] < 1.0)) > n // 4


# ------------------------------------------------------------- sample_span against sample


@njit(cache=True)
def _texels_by_span(span, n, trilinear, texels, levels, textures, scales, t, out):
    if trilinear:
        tx.lod_span(span, n, 2, 6, textures, levels, scales, t)
    tx.sample_span(span, n, 0, 6, trilinear, 8, 11, texels, levels, textures, scales, t)
    for c in range(3):
        for k in range(n):
            out[c, k] = span[8 + c, k]


def _by_spans_of(length, span, trilinear, arrays):
    """sample_span over the columns of ``span`` in spans of ``length`` pixels."""
    n = span.shape[1]
    got = np.zeros((3, n))
    for first in range(0, n, length):
        part = np.ascontiguousarray(span[:, first:first + length])
        out = np.zeros((3, part.shape[1]))
        _texels_by_span(part, part.shape[1], trilinear, *arrays, out)
        got[:, first:first + length] = out
    return got


# Sides such as 49, 98 and 103, where (k n) * fl(1 / n) falls below k for most k, put a
# float floor of f / n one off (_wrap_float's correction); 37, 5, 3, 7 do not.
@pytest.mark.parametrize("shape", [(64, 64), (256, 32), (1, 8), (2, 1), (37, 5), (3, 7),
                                   (49, 103), (98, 6)])
@pytest.mark.parametrize("wrap", ["repeat", "clamp", "mirror"])
@pytest.mark.parametrize("filter", ["nearest", "bilinear", "trilinear"])
def test_sample_span_gives_sample_bits(shape, wrap, filter):
    """The kernels' long spans fetch and blend the colour texture's texels a span at a
    time (textures.sample_span, any size); short spans call sample(). Both must give
    the same bits, at coordinates far out (1e6, 2**52 and beyond, which sample reduces
    with fmod), negative, NaN and inf included, in every wrap mode and filter."""
    rng = np.random.default_rng(sum(shape) + len(wrap) + len(filter))
    image = rng.random(shape + (3,)).astype(np.float32)
    pack = tx.pack([tx.make_texture(image, filter=filter, wrap=wrap, scale=(3.0, 0.7))])
    assert tx.span_sampled(pack.levels, pack.textures, 0)
    n = 2000
    span = np.zeros((17, n))
    span[0] = rng.normal(0.0, 5.0, n)
    span[1] = rng.normal(0.0, 5.0, n)
    span[0, :200] *= 1e6
    # Coordinates on the texel grid, multiples of the side included (where a rounded 1/n
    # puts floor(f / n) one off), far out too.
    grid = rng.integers(-3 * 10**6, 3 * 10**6, 200) / np.array(shape[::-1] * 100)[:200]
    span[0, 200:400] = grid / 3.0
    span[1, 200:400] = grid[::-1] / 0.7
    span[2:6] = rng.normal(0.0, 1.0, (4, n)) * np.exp(rng.uniform(-12.0, 3.0, (4, n)))
    arrays = pack.arrays + (0,)
    want = np.zeros((3, n))
    _by_pixel(span, n, *arrays, want)
    trilinear = filter == "trilinear"
    # Spans of 128 pixels as the kernel draws them: most without a far-out coordinate,
    # then spans with one (NaN, inf, 2**52 and beyond: redone pixel by pixel).
    got = _by_spans_of(128, span, trilinear, arrays)
    assert np.array_equal(want.view(np.int64), got.view(np.int64))
    # Spans whose pixels share one level (the derivatives alike across each span, as
    # along a row of a ground plane), which sample_span does in passes, level by level.
    same = span.copy()
    for first in range(0, n, 128):
        same[2:6, first:first + 128] = span[2:6, first:first + 1]
    want = np.zeros((3, n))
    _by_pixel(same, n, *arrays, want)
    got = _by_spans_of(128, same, trilinear, arrays)
    assert np.array_equal(want.view(np.int64), got.view(np.int64))
    for far in (math.nan, math.inf, -math.inf, 2.0 ** 52, -3.0 * 2.0 ** 53, 1e300):
        part = span[:, :128].copy()
        part[0, 5] = far
        part[1, 9] = far
        want_part = np.zeros((3, 128))
        _by_pixel(part, 128, *arrays, want_part)
        out = np.zeros((3, 128))
        _texels_by_span(part, 128, trilinear, *arrays, out)
        assert np.array_equal(want_part.view(np.int64), out.view(np.int64)), far


def test_sample_span_serves_every_texture_with_texels():
    for shape, served in (((64, 32), True), ((1, 1), True), ((37, 5), True),
                          ((64, 48), True)):
        pack = tx.pack([tx.make_texture(np.zeros(shape + (3,), np.float32))])
        assert tx.span_sampled(pack.levels, pack.textures, 0) == served, shape
