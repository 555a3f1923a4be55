"""The sRGB transfer functions (IEC 61966-2-1), written once, in float64 numpy.

``decode`` turns colour textures of a ``color_space: srgb`` scene into linear light
(renderer/textures.py); ``encode`` is the output's encoding, which the compiled resolve
stage (renderer/raster/resolve.py) turns into a table of byte thresholds and the OpenGL
reference applies as it is.
"""
import numpy as np


def encode(c):
    """Linear values in [0, 1] to sRGB: 12.92 c for c <= 0.0031308, else
    1.055 c^(1/2.4) - 0.055."""
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1.0 / 2.4) - 0.055)


def decode(e):
    """sRGB values in [0, 1] to linear: e / 12.92 for e <= 0.04045, else
    ((e + 0.055) / 1.055)^2.4."""
    e = np.asarray(e, dtype=np.float64)
    return np.where(e <= 0.04045, e / 12.92, ((e + 0.055) / 1.055) ** 2.4)
