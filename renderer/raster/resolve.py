"""Resolve: the sample buffer becomes 8-bit pixels (and, for other outputs, linear colour).

Version 1's rule (``resolve_rows``): each pixel is the box filter (mean) of its s x s
samples, each sample first clamped to [0, 1], written as floor(255 * c + 0.5)
(SCENE_FORMAT.md: "The pixel is clamp(colour, 0, 1), written to 8 bits as round(255 *
c)"). NaN samples count as 0. The same rule as ``renderer.images.to_uint8`` of
``renderer.images.downsample`` without its float32 intermediate, in one compiled pass.
A scene with the version 1 colour settings (``color_space: linear``, ``tonemap: clamp``,
``exposure: 0``) runs this and nothing else; with one sample a pixel and nothing else
reading the samples (``Variant.bytes_out``), the raster kernel applies the same rule,
``byte_of``, to each pixel it writes, and no resolve pass runs at all.

The colour pipeline of version 2 (``mapped_kernel``, SCENE_FORMAT.md "Colour"): each
pixel is the mean of its samples in linear light (``linear_rows``: NaN and negative
samples as 0, no upper clamp), then per pixel: times 2^exposure, tone mapped (clamp:
nothing; reinhard: c / (1 + c)), clamped to [0, 1], encoded (srgb: 12.92 c for c <=
0.0031308, else 1.055 c^(1/2.4) - 0.055) and written as floor(255 c' + 0.5); the sRGB
byte is found among the 255 linear values where it steps (``srgb_search``), which gives
the formula's byte without a power per channel. So the
8-bit image is a function of the resolved linear colour (the ``linear`` output) pixel
by pixel; version 1's rule clamps samples before averaging instead, which differs only
at pixels whose samples straddle 1, with samples > 1. Which of the steps run is fixed at
compile time (``Variant.srgb``, ``reinhard``, ``exposed``), the exposure factor is an
argument.
"""
import functools

import numpy as np
from numba import njit

from ..colour import decode as srgb_decode, encode as srgb_encode

#: Linear values are capped here before the tone map, so that an infinite sample (a
#: float32 overflow) maps to white rather than inf / inf = NaN.
MAX_LINEAR = 1e300


def resolve(colour, s):
    """colour : (H * s, W * s, 3) float32 samples -> (H, W, 3) uint8 pixels (version 1)."""
    out = np.empty((colour.shape[0] // s, colour.shape[1] // s, 3), np.uint8)
    resolve_rows(colour, s, out, 0, out.shape[0])
    return out


def resolve_linear(colour, s):
    """colour : (H * s, W * s, 3) float32 samples -> (H, W, 3) float32, the resolved
    linear colour: each pixel the mean of its samples (NaN and negatives as 0), before
    exposure, tone map and encoding (the contract's ``linear`` output)."""
    out = np.empty((colour.shape[0] // s, colour.shape[1] // s, 3), np.float32)
    linear_rows(colour, s, out, 0, out.shape[0])
    return out


def resolve_mapped(colour, s, srgb=False, reinhard=False, exposure=0.0):
    """colour : (H * s, W * s, 3) float32 samples -> (H, W, 3) uint8 pixels through the
    version 2 colour pipeline (see the module docstring)."""
    out = np.empty((colour.shape[0] // s, colour.shape[1] // s, 3), np.uint8)
    mapped_kernel(bool(srgb), bool(reinhard))(colour, s, 2.0 ** exposure, out, 0,
                                              out.shape[0])
    return out


@njit(cache=True, nogil=True)
def resolve_rows(colour, s, out, j0, j1):
    """Resolve the output rows [j0, j1) of ``out`` (H, W, 3) uint8 from ``colour``."""
    w = out.shape[1]
    if s == 1:
        # One sample a pixel: no box filter. The rows are one contiguous run of floats in
        # both arrays; read as flat vectors, the loop has no index arithmetic and no
        # negative-index checks, and LLVM vectorises it (NaN -> 0 and the clamp are
        # selects). 255 c + 0.5 is exact in float64 for a float32 c, so the rounding is
        # that of the rule.
        flat_in = colour.reshape(-1)
        flat_out = out.reshape(-1)
        lo = np.uint64(j0 * w * 3)
        n = np.uint64(max(j1 - j0, 0) * w * 3)
        for k in range(n):
            flat_out[lo + k] = byte_of(np.float64(flat_in[lo + k]))
        return
    scale = 1.0 / (s * s)
    flat_in = colour.reshape(-1)
    flat_out = out.reshape(-1)
    row = np.uint64(colour.shape[1] * 3)
    tmp, sums = _scratch(s)
    for j in range(j0, j1):
        for i0 in range(0, w, RESOLVE_BLOCK):
            nb = min(RESOLVE_BLOCK, w - i0)
            _block_sums(flat_in, row, s, j, i0, nb, tmp, sums, True)
            o = np.uint64((j * w + i0) * 3)
            for q in range(3 * nb):
                flat_out[o + np.uint64(q)] = np.uint8(np.floor(255.0 * (sums[q] * scale) + 0.5))


@njit(cache=True, forceinline=True)
def byte_of(v):
    """Version 1's rule for one sample as the buffer holds it (``v``: its float32 or
    float64 value, as float64): clamped to [0, 1], NaN as 0, written as
    floor(255 v + 0.5). The raster kernel of a Variant with bytes_out writes its pixels
    through this too, from the float32 a sample buffer would have held."""
    v = min(max(v, 0.0), 1.0) if v == v else 0.0
    return np.uint8(np.floor(255.0 * v + 0.5))


def pixel_rule(srgb=False, reinhard=False, exposure=0.0):
    """The colour rule of an image, as the raster kernel of a bytes_out variant takes it
    (``pixel_byte``): (4,) float64 [version 2 pipeline (0 or 1: any of the three steps
    asked for, as Variant.maps_colour), 2^exposure, sRGB (0 or 1), Reinhard (0 or 1)].
    An argument, not a compile-time flag, so that a change of colour space, tone map or
    exposure never compiles the raster kernel again."""
    maps = bool(srgb or reinhard or exposure != 0.0)
    return np.array([float(maps), 2.0 ** exposure, float(srgb), float(reinhard)])


@njit(cache=True, forceinline=True)
def pixel_byte(x, rule):
    """The 8-bit value of one channel of a pixel whose one sample is ``x``, as the
    float32 sample buffer and its resolve would give it: ``x`` rounded to float32, then
    version 1's rule (``byte_of``) or, with ``maps``, version 2's: NaN and negatives as
    0, times ``scale`` (2^exposure), tone mapped, clamped, encoded, rounded. ``rule``
    is (maps, scale, srgb, reinhard), a pixel_rule read once by the kernel."""
    maps, scale, srgb, reinhard = rule
    v = np.float64(np.float32(x))
    if not maps:
        return byte_of(v)
    v = v if v > 0.0 else 0.0             # NaN -> 0 too
    return _to_byte(v * scale, srgb, reinhard)


#: The box filter runs over this many pixels of a row at a time (see _block_sums): their
#: s sample rows, as float64, fit in the core's L1 cache (24 kB at s = 4).
RESOLVE_BLOCK = 64


@njit(cache=True, forceinline=True)
def _scratch(s):
    """The scratch of _block_sums for s x s samples a pixel: (samples, sums)."""
    return np.empty(s * s * 3 * RESOLVE_BLOCK), np.empty(3 * RESOLVE_BLOCK)


@njit(cache=True, forceinline=True)
def _block_sums(flat_in, row, s, j, i0, nb, tmp, sums, clamp):
    """sums[3 i + c]: the sum of channel c over the s x s samples of pixel (j, i0 + i),
    for the nb pixels from i0 (``row`` floats a sample row), added row by row and along
    each row, the order of the rule's (so the bits do not depend on how the loops are
    written): with ``clamp`` each sample clamped to [0, 1] (NaN as 0), without it NaN
    and negative samples as 0 and no upper clamp.

    Two passes: the block's s sample rows converted and clamped into ``tmp`` (runs of
    contiguous floats, no branches: LLVM vectorises it), then each pixel's sums from
    ``tmp`` (twice as fast as converting and clamping inside the sums). ``clamp`` is a
    constant where it is called, so the other rule is compiled away."""
    count = np.uint64(nb * s * 3)
    step = np.uint64(s * 3)
    for dj in range(np.uint64(s)):   # unsigned indices throughout: no negative-index wrap
        src = (np.uint64(j) * np.uint64(s) + dj) * row + np.uint64(i0) * step
        dst = dj * count
        for q in range(count):
            v = np.float64(flat_in[src + q])
            if clamp:
                tmp[dst + q] = min(max(v, 0.0), 1.0) if v == v else 0.0
            else:
                tmp[dst + q] = v if v > 0.0 else 0.0          # NaN -> 0 too
    for i in range(np.uint64(nb)):
        r = g = b = 0.0
        for dj in range(np.uint64(s)):
            q = dj * count + i * step
            for di in range(s):
                r += tmp[q]
                g += tmp[q + np.uint64(1)]
                b += tmp[q + np.uint64(2)]
                q += np.uint64(3)
        sums[np.uint64(3) * i] = r
        sums[np.uint64(3) * i + np.uint64(1)] = g
        sums[np.uint64(3) * i + np.uint64(2)] = b


@njit(cache=True, nogil=True)
def linear_rows(colour, s, out, j0, j1):
    """The rows [j0, j1) of ``out`` (H, W, 3) float32: each pixel's resolved linear
    colour (see ``resolve_linear``)."""
    if s == 1:     # flat vectors, as resolve_rows
        flat_in = colour.reshape(-1)
        flat_out = out.reshape(-1)
        lo = np.uint64(j0 * out.shape[1] * 3)
        n = np.uint64(max(j1 - j0, 0) * out.shape[1] * 3)
        for k in range(n):
            v = flat_in[lo + k]
            flat_out[lo + k] = v if v > 0.0 else 0.0
        return
    flat_in = colour.reshape(-1)
    row = np.uint64(colour.shape[1] * 3)
    n = s * s
    w = out.shape[1]
    tmp, sums = _scratch(s)
    for j in range(j0, j1):
        for i0 in range(0, w, RESOLVE_BLOCK):
            nb = min(RESOLVE_BLOCK, w - i0)
            _block_sums(flat_in, row, s, j, i0, nb, tmp, sums, False)
            for i in range(nb):
                out[j, i0 + i, 0] = sums[3 * i] / n
                out[j, i0 + i, 1] = sums[3 * i + 1] / n
                out[j, i0 + i, 2] = sums[3 * i + 2] / n


def srgb_byte(c):
    """The contract's sRGB pixel of linear values c in [0, 1]: floor(255 encode(c) + 0.5)."""
    return np.floor(255.0 * srgb_encode(c) + 0.5).astype(np.int64)


def _srgb_thresholds():
    """T (258,) float64: T[k] for k in 1..255 is the least linear value whose sRGB pixel
    (``srgb_byte``) is at least k, found from the inverse of the encoding and then
    stepped float by float until the byte changes there; T[0] = -inf, T[256] = T[257] =
    inf. A pixel is the number of T[1..255] at or below its value."""
    k = np.arange(1, 256)
    e = (k - 0.5) / 255.0
    t = srgb_decode(e)
    for direction, wrong in ((-np.inf, lambda b: b >= k), (np.inf, lambda b: b < k)):
        step = wrong(srgb_byte(t))
        while step.any():
            t[step] = np.nextafter(t[step], direction)
            step = wrong(srgb_byte(t))
    return np.concatenate([[-np.inf], t, [np.inf, np.inf]])


#: Buckets of the sRGB table, uniform in sqrt(c): 1024 of them are narrower than the
#: closest two thresholds (0.0028 apart in sqrt(c)), so a bucket holds at most one.
SRGB_BUCKETS = 1024


def _srgb_buckets(T):
    """L (SRGB_BUCKETS + 1,) int64: L[i] counts the thresholds below the start of bucket
    i (c with int(sqrt(c) * SRGB_BUCKETS) = i), less a margin for the rounding of the
    square root, so that a pixel is L[i] plus at most two more thresholds' tests."""
    start = (np.arange(SRGB_BUCKETS + 1) / SRGB_BUCKETS) ** 2 * (1.0 - 1e-9)
    return np.searchsorted(T[1:256], start, side="left").astype(np.int64)


#: The sRGB pixel's tables (see srgb_search), constants of the kernels: where a power
#: per channel took 40 times the rest of the resolve at 1080p, a square root, one
#: bucket and two comparisons give the formula's byte (tests/test_colour.py checks
#: every threshold and its neighbours).
SRGB_THRESHOLDS = _srgb_thresholds()
SRGB_START = _srgb_buckets(SRGB_THRESHOLDS)
#: Per bucket, the first and second thresholds past its count: three loads at one index.
SRGB_NEXT = SRGB_THRESHOLDS[SRGB_START + 1]
SRGB_AFTER = SRGB_THRESHOLDS[SRGB_START + 2]


@njit(cache=True, forceinline=True)
def srgb_search(c):
    """The sRGB pixel of a linear value c in [0, 1]: floor(255 encode(c) + 0.5), as the
    number of SRGB_THRESHOLDS[1..255] at or below c (the count below c's bucket, then
    the at most two thresholds the bucket and its margin hold)."""
    i = np.int64(np.sqrt(c) * SRGB_BUCKETS)
    return SRGB_START[i] + (c >= SRGB_NEXT[i]) + (c >= SRGB_AFTER[i])


@functools.lru_cache(maxsize=None)
def mapped_kernel(srgb, reinhard):
    """The compiled resolve of the version 2 colour pipeline for one choice of encoding
    and tone map (closure constants: a scene compiles only the steps it uses).

    The kernel is ``(colour, s, scale, out, j0, j1)``: the rows [j0, j1) of ``out``
    (H, W, 3) uint8 from the float32 samples ``colour``, ``scale`` = 2^exposure."""
    SRGB, REINHARD = srgb, reinhard

    def resolve_mapped_rows(colour, s, scale, out, j0, j1):
        w = out.shape[1]
        flat_out = out.reshape(-1)
        if s == 1:
            # As resolve_rows: flat vectors, a loop LLVM can vectorise.
            flat_in = colour.reshape(-1)
            lo = np.uint64(j0 * w * 3)
            n = np.uint64(max(j1 - j0, 0) * w * 3)
            for k in range(n):
                v = np.float64(flat_in[lo + k])
                v = v if v > 0.0 else 0.0             # NaN -> 0 too
                flat_out[lo + k] = _to_byte(v * scale, SRGB, REINHARD)
            return
        flat_in = colour.reshape(-1)
        row = np.uint64(colour.shape[1] * 3)
        n = s * s
        tmp, sums = _scratch(s)
        for j in range(j0, j1):
            for i0 in range(0, w, RESOLVE_BLOCK):
                nb = min(RESOLVE_BLOCK, w - i0)
                _block_sums(flat_in, row, s, j, i0, nb, tmp, sums, False)
                o = np.uint64((j * w + i0) * 3)
                for q in range(3 * nb):
                    flat_out[o + np.uint64(q)] = _to_byte((sums[q] / n) * scale, SRGB,
                                                          REINHARD)

    # Each variant its own name (as the raster kernel's; see scanline.raster_kernel).
    name = f"resolve_mapped_rows_{int(srgb)}{int(reinhard)}"
    resolve_mapped_rows.__name__ = resolve_mapped_rows.__qualname__ = name
    return njit(cache=True, nogil=True, error_model="numpy")(resolve_mapped_rows)


@njit(cache=True, forceinline=True)
def _to_byte(v, srgb, reinhard):
    """An exposed linear value >= 0: tone mapped, clamped, encoded, rounded to 8 bits."""
    v = min(v, MAX_LINEAR)
    if reinhard:
        v = v / (1.0 + v)
    v = min(v, 1.0)
    if srgb:
        return np.uint8(srgb_search(v))
    return np.uint8(np.floor(255.0 * v + 0.5))
