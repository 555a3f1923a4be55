"""Pictures of the outputs beyond colour, for people to look at, and a sheet of them.

The files ``scanline render --aov`` writes are data (SCENE_FORMAT.md, "Outputs"); these
are views of the same arrays as 8-bit RGB images: depth as grey, near bright and far
dark over the image's own range (linear in 1 / depth); normals as round(255 (n + 1) / 2) like a normal PNG;
object ids in distinct colours; uv as red and green (the fractional parts); alpha as
grey. Where no surface is, every view is black. :func:`sheet` sets views side by side
with their names above them. The renderer never imports this module; the outputs
picture of the README (scenes/gallery/make_outputs_sheet.py) and the tests do.
"""
import numpy as np
from PIL import Image, ImageDraw


def depth_picture(depth):
    """(H, W) depth -> (H, W, 3) uint8 grey, linear in 1 / depth (as a perspective
    image's disparity): the nearest 255, the farthest 48, none 0."""
    d = np.asarray(depth, np.float64)
    hit = np.isfinite(d) & (d > 0)
    grey = np.zeros(d.shape)
    if hit.any():
        inv = 1.0 / d[hit]
        lo, hi = inv.min(), inv.max()
        span = hi - lo if hi > lo else 1.0
        grey[hit] = 48.0 + 207.0 * (inv - lo) / span
    return np.repeat(np.round(grey).astype(np.uint8)[:, :, None], 3, axis=2)


def normal_picture(normal):
    """(H, W, 3) unit normals -> their PNG encoding, black where the normal is 0."""
    n = np.nan_to_num(np.asarray(normal, np.float64))
    out = np.floor(255.0 * (np.clip(n, -1, 1) + 1.0) / 2.0 + 0.5).astype(np.uint8)
    out[~np.any(n != 0, axis=2)] = 0
    return out


def id_picture(object_id):
    """(H, W) object indices -> one colour each (hues a golden angle apart), -1 black."""
    ids = np.asarray(object_id)
    k = np.arange(max(int(ids.max()) + 1, 1))
    hue = (k * 0.618033988749895) % 1.0
    # A hue wheel at full saturation, value 0.9.
    rgb = np.clip(np.abs(((hue[:, None] * 6.0 + [0.0, 4.0, 2.0]) % 6.0) - 3.0) - 1.0, 0, 1)
    palette = np.round(255 * 0.9 * rgb).astype(np.uint8)
    out = np.zeros(ids.shape + (3,), np.uint8)
    hit = ids >= 0
    out[hit] = palette[ids[hit]]
    return out


def uv_picture(uv):
    """(H, W, 2) texture coordinates -> red u and green v (fractional parts), none 0."""
    t = np.asarray(uv, np.float64)
    hit = np.all(np.isfinite(t), axis=2)
    out = np.zeros(t.shape[:2] + (3,), np.uint8)
    out[hit, :2] = np.round(255 * (t[hit] % 1.0)).astype(np.uint8)
    return out


def alpha_picture(alpha):
    """(H, W) coverage in [0, 1] -> grey."""
    a = np.clip(np.nan_to_num(np.asarray(alpha, np.float64)), 0, 1)
    return np.repeat(np.round(255 * a).astype(np.uint8)[:, :, None], 3, axis=2)


#: The view of each output that has one.
PICTURES = {"color": np.asarray, "linear": lambda c: np.floor(
                255 * np.clip(np.nan_to_num(c), 0, 1) + 0.5).astype(np.uint8),
            "depth": depth_picture, "normal": normal_picture, "object_id": id_picture,
            "uv": uv_picture, "alpha": alpha_picture}


def sheet(outputs, names=None, label=True, gap=4):
    """The views of ``outputs`` (a dict name -> array, as renderer.render returns it)
    side by side, in the order of ``names`` (default: the dict's), each with its name
    above it; (H', W', 3) uint8."""
    names = list(outputs) if names is None else list(names)
    views = [PICTURES[name](outputs[name]) for name in names]
    h, w = views[0].shape[:2]
    top = 14 if label else 0
    out = np.full((h + top, len(views) * w + (len(views) - 1) * gap, 3), 255, np.uint8)
    for k, view in enumerate(views):
        out[top:, k * (w + gap):k * (w + gap) + w] = view
    if label:
        picture = Image.fromarray(out)
        draw = ImageDraw.Draw(picture)
        for k, name in enumerate(names):
            draw.text((k * (w + gap) + 2, 1), name, fill=(0, 0, 0))
        out = np.asarray(picture).copy()
    return out
