"""Write leaf.png, the example scenes' texture with alpha, next to this script.

Run it from anywhere:  python scenes/textures/make_leaf.py

It needs numpy and Pillow only and is deterministic (no random element): running it
twice writes the same bytes.

leaf.png, 128 x 128 RGBA: one leaf, stem at the bottom centre, tip at the top, filling
the square's height. Its outline is a pointed oval (two circular arcs meeting at the tip
and at the base) with a row of shallow teeth; a midrib and side veins are drawn lighter
than the blade, whose green darkens toward the edge. Alpha is 1 inside and 0 outside,
with a ramp one texel wide across the outline (alpha = 0.5 exactly on it), taken from
the signed distance to the outline, so that a renderer that filters alpha bilinearly
and cuts at 0.5 draws the outline smooth when the texture is magnified. The colour of
the transparent texels is white on purpose: a renderer that filters colour without
weighting it by alpha shows a pale fringe around the leaf (scanline filters the
premultiplied colour, so shows none).
"""
import pathlib

import numpy as np
from PIL import Image

HERE = pathlib.Path(__file__).resolve().parent
SIZE = 128


def leaf(size=SIZE):
    """The (size, size, 4) RGBA leaf in [0, 1], row 0 at the top."""
    # Texel centres in leaf coordinates: x across in [-1, 1], y up from the stem (y = -1)
    # to the tip (y = 1).
    c = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    x, y = np.meshgrid(c, -c)
    texel = 2.0 / size
    # Blade: the intersection of two discs of radius r centred at (+-d, 0) passing
    # through (0, +-0.92); its half-width is 0.42 at y = 0. The signed distance (> 0
    # inside) of the intersection is the smaller of the two discs' distances.
    half_height, half_width = 0.92, 0.42
    r = (half_height ** 2 + half_width ** 2) / (2.0 * half_width)
    d = r - half_width
    inside_left = r - np.hypot(x + d, y)
    inside_right = r - np.hypot(x - d, y)
    dist = np.minimum(inside_left, inside_right)
    # Teeth: a shallow wave along the outline, by the angle about the leaf's centre.
    angle = np.arctan2(y, x)
    dist -= 0.018 * (1.0 + np.sin(26.0 * angle)) * np.clip(np.abs(y) < 0.8, 0, 1)
    # Stem: a thin rod from the base down to the bottom edge.
    stem = np.where((y < -0.8) & (y > -1.0), 0.025 - np.abs(x), -1.0)
    dist = np.maximum(dist, stem)
    alpha = np.clip(0.5 + dist / texel, 0.0, 1.0)

    # Colour: the blade's green darkening toward the edge, the veins lighter.
    depth = np.clip(dist / 0.35, 0.0, 1.0)
    base = np.array([0.10, 0.32, 0.06]) + depth[..., None] * np.array([0.12, 0.22, 0.05])
    rib = np.exp(-(x / 0.018) ** 2) * (y > -0.95)
    veins = np.zeros_like(x)
    for start in np.linspace(-0.7, 0.55, 7):   # side veins leave the rib at 40 degrees up
        along = y - start - 0.85 * np.abs(x)
        veins = np.maximum(veins, np.exp(-(along / 0.02) ** 2) * (np.abs(x) < 0.4))
    light = np.clip(np.maximum(rib, 0.7 * veins), 0.0, 1.0)[..., None]
    rgb = base * (1.0 - light) + np.array([0.55, 0.72, 0.30]) * light
    rgb = np.where(alpha[..., None] > 0.0, rgb, 1.0)   # transparent texels: white
    return np.concatenate([rgb, alpha[..., None]], axis=2)


def save(name, rgba):
    data = np.clip(np.rint(rgba * 255.0), 0, 255).astype(np.uint8)
    Image.fromarray(data, "RGBA").save(HERE / name, optimize=True)
    size = (HERE / name).stat().st_size
    print(f"{name:20s} {data.shape[1]:4d} x {data.shape[0]:<4d} {size / 1024:7.1f} KB")


if __name__ == "__main__":
    save("leaf.png", leaf())
