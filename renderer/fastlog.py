"""log2 in straight-line arithmetic, for loops that LLVM can vectorise.

``math.log2`` compiles to a call into libm, which keeps a loop scalar and costs a
function call a pixel: trilinear filtering takes one a pixel, about a sixth of a textured
frame. :func:`log2` is the same function written out: the exponent from the bits, the
mantissa m reduced to [sqrt(1/2), sqrt(2)), and log(m) = 2 atanh(s) with
s = (m - 1) / (m + 1), |s| <= 0.1716, by its odd series to s^19. The truncation error is
below 2e-16 and the rounding error a few units in the last place: within 1e-15 of libm's
log2 over all normal numbers (tests/test_fastlog.py), and exact where log2 is an integer
(m = 1 gives s = 0), as the level-of-detail tests ask.
"""
import llvmlite.ir as ir
from numba import njit, types
from numba.extending import intrinsic

_MANTISSA = (1 << 52) - 1
_ONE_BITS = 1023 << 52
_SQRT2 = 1.4142135623730951
_INV_LN2 = 1.4426950408889634


@intrinsic
def _bits(typingctx, x):
    """The IEEE 754 bits of float64 x, as an int64 (a bit cast, no conversion)."""
    if x != types.float64:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def _from_bits(typingctx, b):
    """The float64 whose IEEE 754 bits are int64 b."""
    if b != types.int64:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


@njit(cache=True, forceinline=True, error_model="numpy")
def log2(x):
    """log2(x) for a positive normal float64 x (callers keep x in [1e-300, 1e300]);
    zero, subnormal, negative, inf and NaN inputs give unspecified finite results."""
    b = _bits(x)
    e = ((b >> 52) & 0x7FF) - 1023
    m = _from_bits((b & _MANTISSA) | _ONE_BITS)   # x = m 2^e, m in [1, 2)
    big = m > _SQRT2
    m = 0.5 * m if big else m
    e = e + 1 if big else e
    s = (m - 1.0) / (m + 1.0)
    z = s * s
    p = 1.0 / 19.0
    p = p * z + 1.0 / 17.0
    p = p * z + 1.0 / 15.0
    p = p * z + 1.0 / 13.0
    p = p * z + 1.0 / 11.0
    p = p * z + 1.0 / 9.0
    p = p * z + 1.0 / 7.0
    p = p * z + 1.0 / 5.0
    p = p * z + 1.0 / 3.0
    # log(m) = 2 s (1 + z p); 2 s is exact, and e is added last, exactly when it is 0.
    t = 2.0 * s
    return float(e) + (t + t * (z * p)) * _INV_LN2
