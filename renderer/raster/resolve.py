"""Resolve: the sample buffer becomes 8-bit pixels.

Each pixel is the box filter (mean) of its s x s samples, each sample first clamped to
[0, 1], written as floor(255 * c + 0.5) (SCENE_FORMAT.md: "The pixel is clamp(colour,
0, 1), written to 8 bits as round(255 * c)"). NaN samples count as 0. The same rule as
``renderer.images.to_uint8`` of ``renderer.images.downsample`` without its float32
intermediate, in one compiled pass.
"""
import numpy as np
from numba import njit


def resolve(colour, s):
    """colour : (H * s, W * s, 3) float32 samples -> (H, W, 3) uint8 pixels."""
    out = np.empty((colour.shape[0] // s, colour.shape[1] // s, 3), np.uint8)
    resolve_rows(colour, s, out, 0, out.shape[0])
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
            v = np.float64(flat_in[lo + k])
            v = min(max(v, 0.0), 1.0) if v == v else 0.0
            flat_out[lo + k] = np.uint8(np.floor(255.0 * v + 0.5))
        return
    scale = 1.0 / (s * s)
    for j in range(j0, j1):
        for i in range(w):
            for c in range(3):
                acc = 0.0
                for dj in range(s):
                    for di in range(s):
                        v = np.float64(colour[j * s + dj, i * s + di, c])
                        if not v > 0.0:        # also NaN
                            v = 0.0
                        elif v > 1.0:
                            v = 1.0
                        acc += v
                out[j, i, c] = np.uint8(np.floor(255.0 * (acc * scale) + 0.5))
