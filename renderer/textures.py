"""Image textures: decoding, box-filtered mipmaps, and compiled samplers for the kernels.

Texture space is SCENE_FORMAT.md's (OpenGL's): u runs left to right, v bottom to top,
v = 0 is the image's last row, and texel (i, j) of a W x H level has its centre at
((i + 0.5) / W, (j + 0.5) / H). Texel values are the file's 8-bit values / 255 (16-bit
grey / 65535), with no sRGB decoding unless asked (below); alpha is dropped, unless the
scene asks for it (below).

Texel selection follows the OpenGL 4.6 core specification, section 8.14.2 ("Coordinate
Wrapping and Texel Selection"), and level-of-detail selection section 8.14.1:

- nearest : i = wrap(floor(u W)), j = wrap(floor(v H));
- bilinear: x = u W - 1/2, i0 = floor(x), alpha = frac(x) (likewise y, j0, beta); the
  four texels (i0, j0), (i0 + 1, j0), (i0, j0 + 1), (i0 + 1, j0 + 1) are wrapped
  independently and blended with weights (1 - alpha)(1 - beta), alpha (1 - beta), ...;
- trilinear (GL_LINEAR_MIPMAP_LINEAR): rho = max(|(W du/dx, H dv/dx)|, |(W du/dy, H
  dv/dy)|) with the level-0 size, lambda = log2(rho); lambda <= 0 magnifies (bilinear at
  level 0, GL_LINEAR magnification); otherwise d = min(lambda, q) with q the last level,
  bilinear at floor(d) and floor(d) + 1 (clamped to q) blended by frac(d).

Wrap modes are GL_REPEAT, GL_CLAMP_TO_EDGE and GL_MIRRORED_REPEAT, applied to integer
texel indices. Coordinates are worked in float64 and never reduced "mod 1" before the
floor: u = 1e6 + f selects exactly the texels and weights that f does.

With ``image.color_space: srgb`` a colour texture (``texture``, ``matcap``) is decoded
from sRGB to linear (:func:`srgb_to_linear`) right after reading, before any filtering:
its mipmaps are built from linear texels. Normal, bump and specular maps are data and
are never decoded; an alpha channel, where there is one, is never decoded. The cache
keeps the two decodings of one file apart.

Alpha (a colour texture with ``alpha: true``): the texture becomes two of the pack, the
colour premultiplied by alpha (r a, g a, b a; after the sRGB decoding, in linear light)
and its alpha map (a in all three channels, so that it is filtered by the very
samplers, levels and weights of the colour). The kernels divide the filtered colour by
the filtered alpha: a filtered texel is then the alpha-weighted mean of the texels it
covers, so that the colour of fully transparent texels (often black or white in a
file, never seen) does not bleed into the edge of a cut-out or a pane (no dark fringe
around a leaf, magnified or minified), and mipmaps of colour and alpha are box filters
of the same texels. At a texel centre (nearest, or bilinear at the centre) it is that
texel's colour and alpha. Textures without alpha are unchanged (three channels, shared
with every other use of the file).

Textures travel to the kernels as one :class:`TexturePack` of four flat arrays (see
:func:`pack`), which every compiled function takes explicitly, in this order:

- ``texels``  : (N, 3) float32, every level of every texture, each level row-major with
  its rows bottom to top (row j is the texel row centred at v = (j + 0.5) / h);
- ``levels``  : (L, 3) int64 per level: [offset of its first texel in ``texels``, w, h];
- ``textures``: (T, 4) int64 per texture: [its first row in ``levels``, number of
  levels, WRAP_*, FILTER_*];
- ``scales``  : (T, 2) float64 per texture: the factors u and v are multiplied by.

The one entry point the kernels call is :func:`sample`; bump mapping uses
:func:`sample_height_gradient`. Both run per pixel: scalar float64 arithmetic, no
allocation, no Python objects.
"""
import math
import os
import pathlib
import threading
import warnings
from dataclasses import dataclass

import numpy as np
from numba import njit
from PIL import Image

from . import fastlog
from .colour import decode as srgb_decode
from .errors import ScanlineError
from .kinds import (FILTER_BILINEAR, FILTER_NEAREST, FILTER_TRILINEAR, TEXTURE_FILTERS,  # noqa: F401
                    TEXTURE_WRAPS, WRAP_CLAMP, WRAP_MIRROR, WRAP_REPEAT)
from .tolerances import MAX_LOD_RHO2, MIN_LOD_RHO2

# Wrap modes and filters: their registries are renderer.kinds' (TEXTURE_WRAPS,
# TEXTURE_FILTERS), under this module's names for the kernels and callers.
WRAP_MODES = TEXTURE_WRAPS
FILTER_MODES = TEXTURE_FILTERS

# Column layouts of the pack's tables.
LEVEL_OFFSET, LEVEL_WIDTH, LEVEL_HEIGHT = 0, 1, 2
TEX_FIRST_LEVEL, TEX_N_LEVELS, TEX_WRAP, TEX_FILTER = 0, 1, 2, 3

#: The level of detail returned when rho is 0 (or not a number): "infinitely magnified",
#: a large negative number instead of log2(0) = -inf, so no NaN can follow from it.
LOD_MIN = -1e30
#: Texel-space coordinates at least this large (in magnitude) are reduced by the wrap
#: period with fmod, which is exact, before the floor; below it float64's floor is
#: exact and its integer fits int64. Every float64 at or above 2**52 is an integer.
COORD_REDUCE = 2.0 ** 52
#: Largest value of a 16-bit grey texel (I;16 and I images): its texel value is v / this.
GREY16_MAX = 65535.0
#: Largest value of an 8-bit channel: the texel value is v / this.
CHANNEL8_MAX = 255.0


class TextureError(ScanlineError):
    """An image file that cannot be used as a texture. The message is one line naming the
    file: ``checker.png: not an image Pillow can read``. ``path`` and ``message`` are kept
    so that the scene loader can re-raise it with the key it came from."""

    def __init__(self, path, message):
        self.path = str(path)
        self.message = message
        super().__init__(f"{self.path}: {message}")


# --------------------------------------------------------------------------- decoding


def _reason(exc):
    """The human part of an exception, without ``[Errno N]`` noise."""
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    return str(exc) or type(exc).__name__


def _picture_to_float(picture, alpha=False):
    """A loaded Pillow image as an (H, W, 3) float32 array in [0, 1], row 0 at the top
    ((H, W, 4) with its alpha channel last when ``alpha``).

    16-bit and 32-bit integer grey (``I;16*``, ``I``) are divided by 65535 (values
    outside 0..65535 clipped), replicated to three channels (alpha 1); every other mode
    goes through Pillow's ``convert("RGB")`` (L/LA grey replicated, P through its
    palette, alpha dropped without compositing), or ``convert("RGBA")`` with ``alpha``
    (an image without alpha has alpha 1), and is divided by 255.
    """
    mode = picture.mode
    channels = 4 if alpha else 3
    if mode.startswith("I;16") or mode == "I":
        grey = np.asarray(picture).astype(np.float32)
        grey = np.clip(grey, 0.0, GREY16_MAX) / np.float32(GREY16_MAX)
        out = np.repeat(grey[:, :, None], channels, axis=2)
        if alpha:
            out[:, :, 3] = 1.0
        return out
    if mode == "P" and "transparency" in picture.info:
        picture = picture.convert("RGBA")  # the documented route for palette alpha
    if mode == "PA":
        picture = picture.convert("RGBA")
    if alpha and picture.mode != "RGBA":
        picture = picture.convert("RGBA")
    if not alpha and picture.mode != "RGB":
        picture = picture.convert("RGB")
    return np.asarray(picture, dtype=np.uint8).astype(np.float32) / np.float32(CHANNEL8_MAX)


#: Textures larger than this on a side are read reduced by a whole factor (box
#: filtered, Pillow's reduce) to fit: a 9000x9000 image becomes 4500x4500. Larger
#: than any texture a render needs here, and it bounds a texture's memory (with its
#: mipmaps, under 1.1 GB) whatever file a scene names.
MAX_TEXTURE_SIDE = 8192


def _reduced(picture):
    """``picture`` reduced by a whole factor on each side (the mean of factor x factor
    blocks) to fit MAX_TEXTURE_SIDE, unless a JPEG draft already decoded it that small."""
    width, height = picture.size
    factor = -(-max(width, height) // MAX_TEXTURE_SIDE)
    if factor <= 1:
        return picture
    if picture.mode not in ("L", "RGB", "RGBA", "I", "F", "I;16"):
        picture = picture.convert("RGBA" if "A" in picture.getbands() else "RGB")
    return picture.reduce(factor)


def load_image(path, alpha=False):
    """Decode an image file into texel values (with ``alpha``, its alpha channel too).

    Parameters
    ----------
    path : str or os.PathLike
        PNG, JPEG, TGA (RLE too; Pillow honours its origin bit), BMP, or anything else
        Pillow reads; for an animation the first frame. Modes RGB, RGBA (alpha dropped),
        L and LA (grey replicated), P (through the palette), I;16 (/ 65535). The EXIF
        orientation tag is not applied (the stored pixel order is used, as OpenGL
        loaders do).

    Returns
    -------
    numpy.ndarray, shape (H, W, 3), dtype float32, C-contiguous
        ((H, W, 4), alpha last, with ``alpha``). Values in [0, 1] (value / 255). Rows are stored bottom to top: row j is the texel
        row centred at v = (j + 0.5) / H, so row 0 is the image's last (bottom) row.

    Raises
    ------
    TextureError
        ``x.png: no such file``, ``x.png: is a folder, not an image file``,
        ``x.png: not an image Pillow can read``, ``x.png: cannot read image: <reason>``,
        ``x.png: image has no pixels``.
    """
    name = os.fspath(path)
    try:
        with warnings.catch_warnings():
            # Pillow's warning of a possible decompression bomb: the size is checked
            # against memory below, and a large image read reduced.
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            picture = Image.open(name)
    except FileNotFoundError as exc:
        raise TextureError(name, "no such file") from exc
    except IsADirectoryError as exc:
        raise TextureError(name, "is a folder, not an image file") from exc
    except Image.UnidentifiedImageError as exc:
        raise TextureError(name, "not an image Pillow can read") from exc
    except Exception as exc:  # permissions, decompression bombs, plugin parse errors
        raise TextureError(name, f"cannot read image: {_reason(exc)}") from exc
    from .images import memory_shortfall   # here: images is no part of any kernel

    with picture:
        width, height = picture.size
        factor = -(-max(width, height) // MAX_TEXTURE_SIDE)
        # Decoding costs a byte a channel, the float texels and their mipmaps 16 more
        # (twice that with alpha: the premultiplied colour and the alpha map).
        short = memory_shortfall(
            width * height * (len(picture.getbands())
                              + 16 * 3 * (2 if alpha else 1) // factor ** 2))
        if short:
            raise TextureError(name, f"a {width}x{height} image: decoding it {short}")
        try:
            if factor > 1:   # JPEG decodes straight at the reduced size; others reduce
                picture.draft(picture.mode, (width // factor, height // factor))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", Image.DecompressionBombWarning)
                picture.load()
            if factor > 1:
                picture = _reduced(picture)
            rgb = _picture_to_float(picture, alpha)
        except Exception as exc:  # truncated or corrupt data, unsupported mode
            raise TextureError(name, f"cannot read image: {_reason(exc)}") from exc
    if rgb.shape[0] == 0 or rgb.shape[1] == 0:
        raise TextureError(name, "image has no pixels")
    return np.ascontiguousarray(rgb[::-1])


def srgb_to_linear(texels):
    """sRGB-encoded texel values in [0, 1] decoded to linear light (IEC 61966-2-1):
    c / 12.92 for c <= 0.04045, else ((c + 0.055) / 1.055)^2.4; computed in float64 and
    returned as float32 of the same shape. Only the first three channels are decoded;
    a fourth (alpha) is kept as it is."""
    texels = np.asarray(texels)
    c = texels[..., :3].astype(np.float64)
    linear = srgb_decode(c)
    out = texels.astype(np.float32, copy=True)
    out[..., :3] = linear
    return np.ascontiguousarray(out)


# --------------------------------------------------------------------------- mipmaps


def _box_taps(n):
    """Exact box-filter taps from n texels to m = max(1, n // 2) along one axis.

    Output texel k covers input coordinates [k n / m, (k + 1) n / m); input texel i
    covers [i, i + 1). In units of 1/m both ends are integers, so the overlaps are exact
    integers and the weights overlap / n exact rationals (summing to 1 per output).

    Returns (index (m, T) int64, weight (m, T) float64); taps past the end have weight 0.
    """
    m = max(1, n // 2)
    k = np.arange(m, dtype=np.int64)
    start = k * n                       # output k's interval, in units of 1/m
    stop = start + n
    taps = n // m + 2                   # an output spans n/m <= 3 inputs: at most 4 touched
    index = (start // m)[:, None] + np.arange(taps, dtype=np.int64)[None, :]
    lo = np.maximum(index * m, start[:, None])
    hi = np.minimum((index + 1) * m, stop[:, None])
    weight = np.clip(hi - lo, 0, None).astype(np.float64) / n
    return np.minimum(index, n - 1), weight


def _downsample(level, axis):
    """``level`` (h, w, 3) float64 box-filtered to half size (at least 1) along ``axis``."""
    n = level.shape[axis]
    if n == 1:
        return level
    if n % 2 == 0:
        # Each output is the mean of two inputs: the taps below give weights 1/2, 1/2
        # (and two of 0), so this is the same sum to the bit, without their (m, 4)
        # gather, which took four times the level's memory (2.5 GB at 4500 x 4500).
        first = level[0::2] if axis == 0 else level[:, 0::2]
        second = level[1::2] if axis == 0 else level[:, 1::2]
        return first * 0.5 + second * 0.5
    index, weight = _box_taps(n)
    taken = np.take(level, index, axis=axis)       # the axis becomes (m, T)
    shape = [1] * taken.ndim
    shape[axis], shape[axis + 1] = weight.shape
    return (taken * weight.reshape(shape)).sum(axis=axis + 1)


def _level0(image):
    """``image`` checked and converted to a level: (h, w, 3) float32, C-contiguous."""
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] != 3 or image.shape[0] < 1 or image.shape[1] < 1:
        raise ValueError(f"expected an (h, w, 3) array with h, w >= 1, got shape {image.shape}")
    return np.ascontiguousarray(image, dtype=np.float32)


def build_mipmaps(level0):
    """The box-filtered mipmap pyramid of a texture, level 0 first, down to 1 x 1.

    Level k + 1 of a w x h level k is max(1, w // 2) x max(1, h // 2) (OpenGL's sizes,
    floor(w / 2^k)); each of its texels is the area-weighted mean of the texels of
    level k it covers, with exact area weights for odd sizes (5 wide to 2 wide: each
    output covers 2.5 inputs), so every level has level 0's mean. The chain is computed
    in float64 from level 0 and each level rounded once to float32.

    Parameters
    ----------
    level0 : numpy.ndarray, shape (h, w, 3), float
        Rows bottom to top, as :func:`load_image` returns.

    Returns
    -------
    list of numpy.ndarray, shape (h_k, w_k, 3), dtype float32, C-contiguous
        floor(log2(max(w, h))) + 1 levels.
    """
    levels = [_level0(level0)]
    current = np.asarray(level0, dtype=np.float64)
    while current.shape[0] > 1 or current.shape[1] > 1:
        current = _downsample(_downsample(current, 0), 1)
        levels.append(np.ascontiguousarray(current, dtype=np.float32))
    return levels


# --------------------------------------------------------------------------- textures


@dataclass
class Texture:
    """One texture ready to pack.

    levels : list of (h_k, w_k, 3) float32 arrays, rows bottom to top; one level for
             nearest and bilinear, the full pyramid (:func:`build_mipmaps`) for trilinear
    wrap   : WRAP_* ;  filter : FILTER_*
    scale  : (2,) float64, the factors u and v are multiplied by before sampling
    name   : where it came from (the image path), for messages
    alpha  : None, or the alpha map of a texture with alpha: a Texture of the same
             sizes, wrap, filter and scale whose three channels hold alpha; ``levels``
             then hold the colour premultiplied by it (see the module docstring)
    """

    levels: list
    wrap: int
    filter: int
    scale: np.ndarray
    name: str
    alpha: "Texture | None" = None


def premultiplied(rgba):
    """(colour premultiplied by alpha (h, w, 3), alpha in three channels (h, w, 3)),
    float32, from an (h, w, 4) array of straight (unassociated) colour and alpha."""
    rgba = np.asarray(rgba, dtype=np.float32)
    a = rgba[:, :, 3:4]
    return (np.ascontiguousarray(rgba[:, :, :3] * a),
            np.ascontiguousarray(np.repeat(a, 3, axis=2)))


def _alpha_pair(colour_levels, alpha_levels, wrap, filt, scale, name):
    """The Texture of a premultiplied colour and its alpha map (see Texture.alpha)."""
    alpha = Texture(levels=list(alpha_levels), wrap=wrap, filter=filt, scale=scale,
                    name=f"{name} (alpha)")
    return Texture(levels=list(colour_levels), wrap=wrap, filter=filt, scale=scale,
                   name=name, alpha=alpha)


def _mode(value, registry, what, name):
    """A filter or wrap name (or its value) from ``registry`` as its integer value."""
    if isinstance(value, str) and value in registry:
        return registry[value]
    if not isinstance(value, (bool, np.bool_)) and isinstance(value, (int, np.integer)) \
            and int(value) in registry.values():
        return int(value)
    choices = ", ".join(registry)
    raise TextureError(name, f"{what}: must be one of {choices}, got {value!r}")


def _scale(value, name):
    """``scale`` (a number or two) as a (2,) float64 array of finite numbers."""
    try:
        scale = np.broadcast_to(np.asarray(value, dtype=np.float64), (2,)).copy()
    except (TypeError, ValueError):
        raise TextureError(name, f"scale: expected a number or [su, sv], got {value!r}") from None
    if not np.all(np.isfinite(scale)):
        raise TextureError(name, f"scale: must be finite numbers, got {value!r}")
    return scale


def make_texture(image, filter="trilinear", wrap="repeat", scale=(1.0, 1.0), name="<array>"):
    """A :class:`Texture` from an (h, w, 3) array of texel values (rows bottom to top).

    ``filter`` and ``wrap`` are names from FILTER_MODES and WRAP_MODES (or their values);
    ``scale`` a number or (su, sv). Mipmaps are built only for trilinear filtering.
    """
    filt = _mode(filter, FILTER_MODES, "filter", name)
    wrap_mode = _mode(wrap, WRAP_MODES, "wrap", name)
    build = build_mipmaps if filt == FILTER_TRILINEAR else (lambda level: [_level0(level)])
    image = np.asarray(image)
    if image.ndim == 3 and image.shape[2] == 4:   # colour and alpha: see Texture.alpha
        colour, alpha = premultiplied(image)
        return _alpha_pair(build(colour), build(alpha), wrap_mode, filt,
                           _scale(scale, name), str(name))
    return Texture(levels=build(image), wrap=wrap_mode, filter=filt,
                   scale=_scale(scale, name), name=str(name))


# Decoded images and pyramids, keyed by (resolved path, mtime_ns, size, need_mips,
# srgb): an sRGB-decoded file is an entry of its own, never shared with its data
# reading. An entry's arrays are read-only, so textures sharing them cannot alter one
# another.
_CACHE = {}
_CACHE_LOCK = threading.Lock()


def clear_cache():
    """Forget every decoded image and pyramid (for tests and long-running processes)."""
    with _CACHE_LOCK:
        _CACHE.clear()


#: Decoded images that arrived with a scene rather than from a file here: a worker of a
#: cluster with no shared filesystem gets the client's (see :func:`ship`), by path.
_SHIPPED = {}


def ship(paths, alpha=()):
    """{path: level 0} of the image files ``paths``, decoded here (through the cache), to
    send with a scene to a process that may not have the files: :func:`receive` there.
    Those also in ``alpha`` (textures with ``alpha: true``) go with their alpha channel,
    (h, w, 4), which serves their uses without alpha too."""
    alpha = {os.fspath(p) for p in alpha}
    return {os.fspath(p): (load_image(p, alpha=True) if os.fspath(p) in alpha
                           else _cached_levels(p, False)[0]) for p in paths}


def receive(shipped):
    """Take images sent by :func:`ship`: later loads of those paths use them, not files."""
    with _CACHE_LOCK:
        _SHIPPED.update(shipped)


def _source_key(name):
    """(cache key prefix, shipped level 0 or None) of image ``name``: a shipped copy is
    keyed by itself, a file by (resolved path, modification time, size)."""
    shipped = _SHIPPED.get(name)
    if shipped is not None:
        key = ("shipped", name, id(shipped))
        if shipped.shape[2] == 4:   # shipped with alpha (see ship): the colour
            shipped = np.ascontiguousarray(shipped[:, :, :3])
        return key, shipped
    try:
        resolved = str(pathlib.Path(name).resolve())
        info = os.stat(resolved)
    except FileNotFoundError as exc:
        raise TextureError(name, "no such file") from exc
    except OSError as exc:
        raise TextureError(name, f"cannot read image: {_reason(exc)}") from exc
    return (resolved, info.st_mtime_ns, info.st_size), None


def _cached_levels(path, need_mips, srgb=False):
    """The levels of the image at ``path``: level 0 alone, or the pyramid, decoded once
    per (resolved path, modification time, size, srgb); with ``srgb`` level 0 is the
    data reading's (itself cached) decoded to linear, and the pyramid is built from it."""
    name = os.fspath(path)
    prefix, shipped = _source_key(name)
    key = prefix + (bool(need_mips), bool(srgb))
    with _CACHE_LOCK:
        hit = _CACHE.get(key)
        other = _CACHE.get(prefix + (not need_mips, bool(srgb)))
    if hit is not None:
        return hit
    # The other flavour of the same reading saves the decode: its level 0 is this one's.
    if other is not None:
        level0 = other[0]
    elif srgb:
        level0 = srgb_to_linear(_cached_levels(name, False)[0])
    elif shipped is not None:
        level0 = shipped
    else:
        level0 = load_image(name)
    levels = tuple(build_mipmaps(level0)) if need_mips else (level0,)
    for level in levels:
        level.setflags(write=False)
    with _CACHE_LOCK:
        if shipped is None:
            # Entries for older versions of this file are dead: drop them.
            for old in [k for k in _CACHE if k[0] == prefix[0] and k[1:3] != prefix[1:3]]:
                del _CACHE[old]
        _CACHE[key] = levels
    return levels


def _cached_alpha_levels(path, need_mips, srgb=False):
    """(premultiplied colour levels, alpha levels) of the image at ``path`` (see
    Texture.alpha), decoded with its alpha channel once per (resolved path, modification
    time, size, srgb), as :func:`_cached_levels` keeps the colour alone; with ``srgb``
    the colour is decoded to linear before it is premultiplied (alpha never is)."""
    name = os.fspath(path)
    prefix, _ = _source_key(name)
    key = prefix + (bool(need_mips), bool(srgb), "alpha")
    with _CACHE_LOCK:
        hit = _CACHE.get(key)
    if hit is not None:
        return hit
    shipped = _SHIPPED.get(name)
    if shipped is not None and shipped.shape[2] == 4:
        rgba = shipped
    else:
        rgba = load_image(name, alpha=True)
    if srgb:
        rgba = srgb_to_linear(rgba)
    colour, alpha = premultiplied(rgba)
    build = build_mipmaps if need_mips else (lambda level: [level])
    hit = (tuple(build(colour)), tuple(build(alpha)))
    for levels in hit:
        for level in levels:
            level.setflags(write=False)
    with _CACHE_LOCK:
        _CACHE[key] = hit
    return hit


def has_alpha(path):
    """Whether the image file at ``path`` has an alpha channel (or a palette
    transparency) for ``alpha: true`` to read; False when it cannot be opened."""
    try:
        with Image.open(os.fspath(path)) as picture:
            return "A" in picture.getbands() or "transparency" in picture.info
    except Exception:   # noqa: BLE001 - the decode itself reports unreadable files
        return False


def preload(path):
    """Decode the image at ``path`` into the cache (level 0), so that a render of it later
    decodes nothing, and so that the scene loader finds an unreadable file while it can
    still name the key; raises TextureError (see :func:`load_image`)."""
    _cached_levels(path, False)


def load_texture(path, filter="trilinear", wrap="repeat", scale=(1, 1), srgb=False,
                 alpha=False):
    """Load an image file as a :class:`Texture`; ``srgb``: a colour texture of an srgb
    scene, its texels decoded from sRGB to linear before filtering and mipmapping;
    ``alpha``: its colour premultiplied by its alpha, with its alpha map (see
    Texture.alpha).

    Parameters
    ----------
    path : str or os.PathLike
        The image (see :func:`load_image`).
    filter : {"nearest", "bilinear", "trilinear"}
        Trilinear builds the mipmap pyramid; the others keep level 0 only.
    wrap : {"repeat", "clamp", "mirror"}
    scale : number or (2,) numbers
        u and v are multiplied by these before sampling (``scale: [4, 4]`` repeats the
        image four times across the UV square).

    The decoded image (and its pyramid) is cached in-process by (resolved path,
    modification time, size, whether mipmaps are needed, srgb): a scene that uses one image
    twice decodes it once. The level arrays are shared and read-only.

    Raises
    ------
    TextureError
        The file cannot be read (see :func:`load_image`), or an unknown filter or wrap
        name, or a scale that is not finite.
    """
    name = os.fspath(path)
    filt = _mode(filter, FILTER_MODES, "filter", name)
    wrap_mode = _mode(wrap, WRAP_MODES, "wrap", name)
    scale = _scale(scale, name)
    if alpha:
        colour, alphas = _cached_alpha_levels(name, filt == FILTER_TRILINEAR, srgb)
        return _alpha_pair(colour, alphas, wrap_mode, filt, scale, name)
    levels = _cached_levels(name, filt == FILTER_TRILINEAR, srgb)
    return Texture(levels=list(levels), wrap=wrap_mode, filter=filt, scale=scale, name=name)


# --------------------------------------------------------------------------- packing


@dataclass
class TexturePack:
    """Every texture of a scene as the four flat arrays the kernels take.

    texels   : (N, 3) float32, all levels of all textures, each row-major, rows bottom to top
    levels   : (L, 3) int64 [offset into texels, width, height] per level
    textures : (T, 4) int64 [first row in levels, number of levels, WRAP_*, FILTER_*]
    scales   : (T, 2) float64 [su, sv] per texture

    Texture t of the scene is row t of ``textures``. With no textures the arrays have
    zero rows but the same dtypes and ndim, so kernels compile to one signature.
    """

    texels: np.ndarray
    levels: np.ndarray
    textures: np.ndarray
    scales: np.ndarray

    @property
    def arrays(self):
        """(texels, levels, textures, scales), in the order the compiled functions take."""
        return self.texels, self.levels, self.textures, self.scales

    def __len__(self):
        return self.textures.shape[0]


def pack(textures):
    """Concatenate :class:`Texture` objects into one :class:`TexturePack` (order kept)."""
    textures = list(textures)
    blocks, level_rows, texture_rows, scale_rows = [], [], [], []
    offset = 0
    for tex in textures:
        if not tex.levels:
            raise ValueError(f"texture {tex.name!r} has no levels")
        texture_rows.append((len(level_rows), len(tex.levels), int(tex.wrap), int(tex.filter)))
        scale_rows.append(np.asarray(tex.scale, dtype=np.float64).reshape(2))
        for level in tex.levels:
            h, w = level.shape[0], level.shape[1]
            blocks.append(np.asarray(level, dtype=np.float32).reshape(h * w, 3))
            level_rows.append((offset, w, h))
            offset += h * w
    texels = np.concatenate(blocks) if blocks else np.zeros((0, 3), dtype=np.float32)
    return TexturePack(
        texels=np.ascontiguousarray(texels, dtype=np.float32),
        levels=np.array(level_rows, dtype=np.int64).reshape(-1, 3),
        textures=np.array(texture_rows, dtype=np.int64).reshape(-1, 4),
        scales=np.array(scale_rows, dtype=np.float64).reshape(-1, 2),
    )


# --------------------------------------------------------------------------- device functions
#
# Per-pixel code. Two rules keep it cheap under Numba: the private helpers are
# ``forceinline`` (LLVM's alwaysinline), so a public function compiles to one body with
# no calls and no error paths; and the arrays are read on one straight path (no array
# read only inside an ``if``), so Numba's reference-count pruning removes every
# incref/decref of them. Either one broken costs four atomic reference-count updates a
# call, more than a bilinear sample itself.
#
# Helpers only compiled code calls are also ``no_cpython_wrapper``: each is still compiled
# and cached as a library of its own before LLVM inlines it, and a Python wrapper nothing
# calls only adds to that compile (issue 16). The public ones the tests call from Python
# keep their wrapper.


@njit(cache=True, forceinline=True)
def wrap_index(i, n, mode):
    """Integer texel index i wrapped into [0, n) by WRAP_* ``mode``.

    repeat: i mod n (floored, so -1 -> n - 1); clamp: to [0, n - 1] (GL_CLAMP_TO_EDGE);
    mirror: GL_MIRRORED_REPEAT, period 2n, k = i mod 2n and k in [n, 2n) -> 2n - 1 - k
    (computed as r = i mod n, reversed to n - 1 - r when floor(i / n) is odd).
    Indices already in [0, n) return at once, with no division; a side that is a power
    of two wraps by a mask (r = i & (n - 1), and floor(i / n) is odd where bit n of i is
    set, in two's complement for negative i too): a 64-bit integer division costs more
    than the rest of a nearest sample.
    """
    if 0 <= i < n:  # every mode leaves [0, n) as it is
        return i
    if n <= 0:  # no texels (never so in a pack)
        return 0
    if mode == WRAP_CLAMP:
        return 0 if i < 0 else n - 1
    if n & (n - 1) == 0:
        r = i & (n - 1)
        if mode == WRAP_MIRROR and i & n != 0:
            return n - 1 - r
        return r
    q = i // n  # floored: i = q n + r with r in [0, n)
    r = i - q * n
    if mode == WRAP_MIRROR and q % 2 != 0:  # odd periods run backwards
        return n - 1 - r
    return r


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _reduce(x, n, mode):
    """Texel-space coordinate x (float64) made safe to floor into an int64 without
    changing the texels or weights it selects under WRAP_* ``mode`` for size n.

    clamp: limited to [-1, n + 1]; repeat and mirror: if |x| >= COORD_REDUCE, reduced
    by the wrap period (n, 2n) with fmod, which is exact. NaN and inf give 0.
    """
    if x != x:
        return 0.0
    if mode == WRAP_CLAMP:
        return min(max(x, -1.0), n + 1.0)
    if abs(x) < COORD_REDUCE:
        return x
    period = float(n) if mode == WRAP_REPEAT else 2.0 * n
    r = np.fmod(x, period)
    if r != r:
        return 0.0
    return r


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _nearest_axis(x, n, mode):
    """The wrapped texel index floor(x) of texel-space coordinate x = u n (nearest)."""
    return wrap_index(np.int64(math.floor(_reduce(x, n, mode))), n, mode)


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _linear_axis(x, n, mode):
    """Bilinear taps along one axis at x = u n - 1/2: (i0, i0 + 1) wrapped
    independently, and the weight alpha = frac(x) of the second."""
    x = _reduce(x, n, mode)
    f = math.floor(x)
    i = np.int64(f)
    i0, i1 = _wrap_pair(i, n, mode)
    return i0, i1, x - f


@njit(cache=True, forceinline=True)
def _wrap_pair(i, n, mode):
    """(wrap_index(i, n, mode), wrap_index(i + 1, n, mode)), without the integer
    divisions where they can be spared: a repeated coordinate (a scaled texture) is
    outside [0, n) almost always, and two 64-bit divisions a tap cost more than the rest
    of a bilinear sample. Repeat: i mod n is i & (n - 1) when n is a power of two (two's
    complement gives the floored remainder for negative i too), and (i + 1) mod n
    follows from i mod n with no second division."""
    if 0 <= i and i + 1 < n:
        return i, i + 1
    if mode == WRAP_REPEAT and n > 0:
        if n & (n - 1) == 0:
            m = n - 1
            return i & m, (i + 1) & m
        r = wrap_index(i, n, mode)
        return r, (r + 1 if r + 1 < n else 0)
    return wrap_index(i, n, mode), wrap_index(i + 1, n, mode)


@njit(cache=True, forceinline=True)
def fetch(texels, levels, level_row, i, j):
    """Texel (i, j) of the level in row ``level_row`` of ``levels``; i, j already wrapped.

    i : column (u direction), j : row counted from the bottom (v direction).
    Returns (r, g, b) float64.
    """
    k = levels[level_row, LEVEL_OFFSET] + j * levels[level_row, LEVEL_WIDTH] + i
    return float(texels[k, 0]), float(texels[k, 1]), float(texels[k, 2])


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _filter_level(texels, levels, row, mode, linear, u, v):
    """Nearest (``linear`` False) or bilinear sample of the level in row ``row`` of
    ``levels`` at scaled (u, v), wrap ``mode``. Returns (r, g, b) float64.

    The four taps are always read (nearest: one texel with weights 1, 0, 0, 0, which
    gives that texel exactly) so that the arrays are used on one straight path: Numba
    then prunes their reference counting, which costs more than the extra reads.
    """
    w = levels[row, LEVEL_WIDTH]
    h = levels[row, LEVEL_HEIGHT]
    if linear:
        i0, i1, a = _linear_axis(u * w - 0.5, w, mode)
        j0, j1, b = _linear_axis(v * h - 0.5, h, mode)
    else:
        i0 = _nearest_axis(u * w, w, mode)
        j0 = _nearest_axis(v * h, h, mode)
        i1, j1, a, b = i0, j0, 0.0, 0.0
    r00, g00, b00 = fetch(texels, levels, row, i0, j0)
    r10, g10, b10 = fetch(texels, levels, row, i1, j0)
    r01, g01, b01 = fetch(texels, levels, row, i0, j1)
    r11, g11, b11 = fetch(texels, levels, row, i1, j1)
    w00 = (1.0 - a) * (1.0 - b)
    w10 = a * (1.0 - b)
    w01 = (1.0 - a) * b
    w11 = a * b
    return (w00 * r00 + w10 * r10 + w01 * r01 + w11 * r11,
            w00 * g00 + w10 * g10 + w01 * g01 + w11 * g11,
            w00 * b00 + w10 * b10 + w01 * b01 + w11 * b11)


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _level_row(textures, t, level):
    """Row in ``levels`` of mip level ``level`` of texture t (clamped to its levels)."""
    last = textures[t, TEX_N_LEVELS] - 1
    return textures[t, TEX_FIRST_LEVEL] + max(min(level, last), 0)


@njit(cache=True)
def sample_nearest(texels, levels, textures, scales, t, level, u, v):
    """Nearest texel of mip ``level`` of texture t at (u, v), already scaled.

    i = wrap(floor(u W)), j = wrap(floor(v H)) (GL 4.6 section 8.14.2); ``level`` is
    clamped to the texture's levels. Returns (r, g, b) float64.
    """
    return _filter_level(texels, levels, _level_row(textures, t, level),
                         textures[t, TEX_WRAP], False, u, v)


@njit(cache=True)
def sample_bilinear(texels, levels, textures, scales, t, level, u, v):
    """Bilinear sample of mip ``level`` of texture t at (u, v), already scaled.

    x = u W - 1/2, i0 = floor(x), alpha = frac(x) (likewise y, j0, beta); the four texels
    wrapped independently (GL 4.6 section 8.14.2). At a texel centre it returns that
    texel exactly. ``level`` is clamped to the texture's levels. Returns (r, g, b) float64.
    """
    return _filter_level(texels, levels, _level_row(textures, t, level),
                         textures[t, TEX_WRAP], True, u, v)


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _rho2(w, h, dudx, dvdx, dudy, dvdy):
    """rho^2: the larger squared footprint length, in texels of a w x h level 0."""
    ax = w * dudx
    ay = h * dvdx
    bx = w * dudy
    by = h * dvdy
    return max(ax * ax + ay * ay, bx * bx + by * by)


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _rho2_in_range(rho2):
    """Whether lambda = log2(rho^2) / 2 may be taken from rho^2 (no overflow or
    underflow in forming it, and not NaN)."""
    return MIN_LOD_RHO2 < rho2 < MAX_LOD_RHO2


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _lambda(w, h, dudx, dvdx, dudy, dvdy):
    """lambda = log2(rho) for a w x h level 0 and derivatives of scaled coordinates;
    LOD_MIN where rho is 0 or NaN. rho^2 is used where it neither overflows nor
    underflows (log2(rho) = log2(rho^2) / 2); beyond that, hypot, which does neither."""
    rho2 = _rho2(w, h, dudx, dvdx, dudy, dvdy)
    if _rho2_in_range(rho2):
        return 0.5 * fastlog.log2(rho2)
    rho = max(math.hypot(w * dudx, h * dvdx), math.hypot(w * dudy, h * dvdy))
    if rho > 0.0:
        return math.log2(rho)
    return LOD_MIN


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _lod_inputs(levels, textures, scales, t):
    """What the level of detail of texture t takes besides the derivatives: its number
    of levels, its scale (su, sv) and the size (w0, h0) of its level 0, as floats."""
    first = textures[t, TEX_FIRST_LEVEL]
    return (textures[t, TEX_N_LEVELS], scales[t, 0], scales[t, 1],
            float(levels[first, LEVEL_WIDTH]), float(levels[first, LEVEL_HEIGHT]))


@njit(cache=True)
def lod(texels, levels, textures, scales, t, dudx, dvdx, dudy, dvdy):
    """Level of detail lambda = log2(rho) of texture t (GL 4.6 section 8.14.1).

    The derivatives are those of the unscaled (u, v) per pixel (the caller's
    interpolants); the texture's scale is applied here. rho = max(sqrt((W du/dx)^2 +
    (H dv/dx)^2), sqrt((W du/dy)^2 + (H dv/dy)^2)) with W, H of level 0. rho = 0 (or NaN
    derivatives) gives LOD_MIN, never NaN; infinite derivatives give +inf.
    """
    _, su, sv, w0, h0 = _lod_inputs(levels, textures, scales, t)
    return _lambda(w0, h0, dudx * su, dvdx * sv, dudy * su, dvdy * sv)


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _mip_levels(lam, count):
    """GL_LINEAR_MIPMAP_LINEAR's choice for lambda ``lam`` and ``count`` levels: (lower
    level, weight of the next one). lambda <= 0 magnifies: (0, 0); lambda >= the last
    level q: (q, 0). Without branches (d is clamped to [0, q] first), so that a loop over
    a span's pixels vectorises; lambda is never NaN (see _lambda)."""
    d = max(min(lam, float(count - 1)), 0.0)
    fd = math.floor(d)
    return np.int64(fd), d - fd


@njit(cache=True, forceinline=True)
def sample(texels, levels, textures, scales, t, u, v, dudx, dvdx, dudy, dvdy):
    """The colour of texture t at (u, v), the kernels' entry point (long spans call
    sample_level with a level of detail of their own, see lod_span).

    u, v          : float64 texture coordinates as interpolated (unscaled)
    dudx ... dvdy : their derivatives per pixel (screen x and y), used by trilinear
                    filtering alone
    The texture's scale multiplies (u, v) and the derivatives; then nearest and bilinear
    sample level 0, and trilinear selects lambda (see :func:`lod`): lambda <= 0 samples
    level 0 bilinear, else d = min(lambda, q), bilinear at floor(d) and min(floor(d) + 1,
    q) blended by frac(d) (GL_LINEAR_MIPMAP_LINEAR). Returns (r, g, b) float64.
    """
    count, su, sv, w0, h0 = _lod_inputs(levels, textures, scales, t)
    lo = 0
    frac = 0.0
    if textures[t, TEX_FILTER] == FILTER_TRILINEAR:
        lo, frac = _mip_levels(_lambda(w0, h0, dudx * su, dvdx * sv, dudy * su, dvdy * sv),
                               count)
    return sample_level(texels, levels, textures, scales, t, u, v, lo, frac)


@njit(cache=True, forceinline=True)
def sample_level(texels, levels, textures, scales, t, u, v, lo, frac):
    """The colour of texture t at (u, v) from mip level ``lo`` blended with the next by
    weight ``frac`` (trilinear; see :func:`sample`), or from level 0 (nearest, bilinear:
    lo 0 and frac 0). Returns (r, g, b) float64."""
    first = textures[t, TEX_FIRST_LEVEL]
    mode = textures[t, TEX_WRAP]
    linear = textures[t, TEX_FILTER] != FILTER_NEAREST
    us = u * scales[t, 0]
    vs = v * scales[t, 1]
    # One level, or two blended; a loop rather than a branch keeps the arrays on one
    # straight path (see _filter_level).
    r = 0.0
    g = 0.0
    b = 0.0
    for tap in range(2 if frac > 0.0 else 1):
        weight = frac if tap == 1 else 1.0 - frac
        cr, cg, cb = _filter_level(texels, levels, first + lo + tap, mode, linear, us, vs)
        r += weight * cr
        g += weight * cg
        b += weight * cb
    return r, g, b


@njit(cache=True, forceinline=True, error_model="numpy")
def lod_span(span, n, rd, rl, textures, levels, scales, t):
    """The mip level and blend weight of trilinear texture t for the n pixels of a span:
    sample()'s _mip_levels(_lambda(...)) to the same bits, in a pass with no branches and
    no calls, which LLVM vectorises (fastlog.log2 is arithmetic).

    ``span`` is a (rows, width) float64 scratch table: pixel k's derivatives du/dx, dv/dx,
    du/dy, dv/dy are in rows rd..rd+3; its level goes to row rl (as a float) and the
    weight of the next level to row rl + 1, for :func:`sample_level`. A pixel whose rho^2
    is outside the range where it serves (see _lambda) is redone pixel by pixel.
    """
    count, su, sv, w0, h0 = _lod_inputs(levels, textures, scales, t)
    outside = 0
    for k in range(n):
        rho2 = _rho2(w0, h0, span[rd, k] * su, span[rd + 1, k] * sv,
                     span[rd + 2, k] * su, span[rd + 3, k] * sv)
        ok = _rho2_in_range(rho2)
        outside += 0 if ok else 1
        lo, frac = _mip_levels(0.5 * fastlog.log2(rho2 if ok else 1.0), count)
        span[rl, k] = lo
        span[rl + 1, k] = frac
    if outside:
        for k in range(n):
            lo, frac = _mip_levels(_lambda(w0, h0, span[rd, k] * su, span[rd + 1, k] * sv,
                                           span[rd + 2, k] * su, span[rd + 3, k] * sv),
                                   count)
            span[rl, k] = lo
            span[rl + 1, k] = frac


@njit(cache=True, forceinline=True)
def span_sampled(levels, textures, t):
    """Whether :func:`sample_span` serves image texture t: it has texels (any size: the
    wraps of _wrap_float are exact for every side)."""
    first = textures[t, TEX_FIRST_LEVEL]
    return levels[first, LEVEL_WIDTH] > 0 and levels[first, LEVEL_HEIGHT] > 0


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _wrap_float(f, n, inv, mode, exact):
    """wrap_index of the integer-valued float f (|f| < 2**52) for a side n (inv = 1 / n)
    in float arithmetic, exactly: the same texel, with no branch, so that a loop over a
    span's pixels vectorises. ``mode`` is a constant where it is called (see
    _texel_addresses). The floors are np.floor's, a float: math.floor's is an int64,
    whose conversions AVX2 cannot do four at a time.

    q = floor(f inv) is floor(f / n) where n is a power of two (f inv only moves the
    exponent: ``exact``, a constant where it is called); for another n, 1 / n is rounded
    and q may be one off (|f / n| < 2**51 keeps the error under one), so r = f - n q
    (exact: integers under 2**53) is put back into [0, n) by one step either way, with
    q, by selects."""
    if mode == WRAP_CLAMP:
        return min(max(f, 0.0), n - 1.0)
    q = np.floor(f * inv)
    r = f - n * q
    if not exact:
        over = r >= n
        r = r - n if over else r
        q = q + 1.0 if over else q
        under = r < 0.0
        r = r + n if under else r
        q = q - 1.0 if under else q
    if mode == WRAP_MIRROR:
        return n - 1.0 - r if q - 2.0 * np.floor(0.5 * q) != 0.0 else r
    return r


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _reduce_span(x, n, mode):
    """_reduce without its fmod: NaN gives 0, clamp limits to [-1, n + 1]; a repeated or
    mirrored |x| >= COORD_REDUCE is left as it is, for the caller to redo (see
    :func:`sample_span`)."""
    x = 0.0 if x != x else x
    if mode == WRAP_CLAMP:
        return min(max(x, -1.0), n + 1.0)
    return x


@njit(cache=True, forceinline=True, no_cpython_wrapper=True, error_model="numpy")
def _texel_addresses(span, n, ruv, rs, levels, row, linear, su, sv, mode, exact):
    """sample_span's first pass, at the level in row ``row`` of ``levels``: each pixel's
    four texel addresses into rows rs..rs + 3 and its weights alpha, beta into rows
    rs + 4, rs + 5 (_filter_level's); returns the number of pixels too far out for it.
    ``exact``: the level's sides are powers of two (see _wrap_float)."""
    off = float(levels[row, LEVEL_OFFSET])
    w = float(levels[row, LEVEL_WIDTH])
    h = float(levels[row, LEVEL_HEIGHT])
    inv_w = 1.0 / w
    inv_h = 1.0 / h
    outside = 0
    for k in range(n):
        us = span[ruv, k] * su
        vs = span[ruv + 1, k] * sv
        x = _reduce_span(us * w - 0.5 if linear else us * w, w, mode)
        y = _reduce_span(vs * h - 0.5 if linear else vs * h, h, mode)
        outside += 0 if (abs(x) < COORD_REDUCE and abs(y) < COORD_REDUCE) else 1
        fx = np.floor(x)
        fy = np.floor(y)
        i0 = _wrap_float(fx, w, inv_w, mode, exact)
        j0 = _wrap_float(fy, h, inv_h, mode, exact)
        i1 = _wrap_float(fx + 1.0, w, inv_w, mode, exact) if linear else i0
        j1 = _wrap_float(fy + 1.0, h, inv_h, mode, exact) if linear else j0
        span[rs, k] = off + j0 * w + i0
        span[rs + 1, k] = off + j0 * w + i1
        span[rs + 2, k] = off + j1 * w + i0
        span[rs + 3, k] = off + j1 * w + i1
        span[rs + 4, k] = x - fx if linear else 0.0
        span[rs + 5, k] = y - fy if linear else 0.0
    return outside


@njit(cache=True, forceinline=True, error_model="numpy")
def sample_span(span, n, ruv, rl, trilinear, rout, rs, texels, levels, textures, scales,
                t):
    """sample_level of image texture t (see :func:`span_sampled`) for the n pixels of a
    span, to the same bits, in passes that have no calls and few branches: per level, one
    pass finds each pixel's four texel addresses and weights (as floats: exact integers),
    one fetches and blends them.

    ``span`` is a (rows, width) float64 scratch table: (u, v) in rows ruv, ruv + 1; with
    ``trilinear`` the level and next-level weight of :func:`lod_span` in rows rl, rl + 1
    (else level 0 alone, as :func:`sample` takes it for nearest and bilinear); the colour
    goes to rows rout..rout + 2; rows rs..rs + 5 are scratch (the four addresses, alpha,
    beta). The passes serve a span whose pixels share one level (trilinear: most spans of
    a chunk's length, a level changes slowly along a row); a span over two or more
    levels, or with a coordinate too large for the floor (repeat and mirror beyond
    COORD_REDUCE, which sample_level reduces with fmod), is done by sample_level pixel by
    pixel.
    """
    first = textures[t, TEX_FIRST_LEVEL]
    count = textures[t, TEX_N_LEVELS]
    mode = textures[t, TEX_WRAP]
    linear = textures[t, TEX_FILTER] != FILTER_NEAREST
    su = scales[t, 0]
    sv = scales[t, 1]
    level = 0
    taps = 1
    uniform = True
    if trilinear:
        low = span[rl, 0]
        high = low
        blend = 0.0
        for k in range(n):
            low = min(low, span[rl, k])
            high = max(high, span[rl, k])
            blend = max(blend, span[rl + 1, k])
        uniform = low == high
        level = np.int64(low)
        taps = 2 if blend > 0.0 else 1
    outside = 0 if uniform else 1
    for tap in range(taps if uniform else 0):
        # Pass 1: the four texels' addresses and the weights, at one level, with the
        # wrap mode a constant of the loop.
        row = first + min(level + tap, count - 1)
        w = levels[row, LEVEL_WIDTH]
        h = levels[row, LEVEL_HEIGHT]
        pow2 = w & (w - 1) == 0 and h & (h - 1) == 0
        if mode == WRAP_CLAMP:
            outside += _texel_addresses(span, n, ruv, rs, levels, row, linear, su, sv,
                                        WRAP_CLAMP, True)
        elif mode == WRAP_REPEAT and pow2:
            outside += _texel_addresses(span, n, ruv, rs, levels, row, linear, su, sv,
                                        WRAP_REPEAT, True)
        elif mode == WRAP_REPEAT:
            outside += _texel_addresses(span, n, ruv, rs, levels, row, linear, su, sv,
                                        WRAP_REPEAT, False)
        elif pow2:
            outside += _texel_addresses(span, n, ruv, rs, levels, row, linear, su, sv,
                                        WRAP_MIRROR, True)
        else:
            outside += _texel_addresses(span, n, ruv, rs, levels, row, linear, su, sv,
                                        WRAP_MIRROR, False)
        if outside:
            break
        # Pass 2: the four texels blended (_filter_level), and the level weighted into
        # the colour as sample_level sums it (tap 1 only where its weight is not 0).
        for k in range(n):
            a = span[rs + 4, k]
            b = span[rs + 5, k]
            w00 = (1.0 - a) * (1.0 - b)
            w10 = a * (1.0 - b)
            w01 = (1.0 - a) * b
            w11 = a * b
            k00 = np.int64(span[rs, k])
            k10 = np.int64(span[rs + 1, k])
            k01 = np.int64(span[rs + 2, k])
            k11 = np.int64(span[rs + 3, k])
            frac = span[rl + 1, k] if trilinear else 0.0
            weight = frac if tap == 1 else 1.0 - frac
            for c in range(3):
                value = (w00 * float(texels[k00, c]) + w10 * float(texels[k10, c])
                         + w01 * float(texels[k01, c]) + w11 * float(texels[k11, c]))
                if tap == 0:
                    span[rout + c, k] = 0.0 + weight * value
                elif frac > 0.0:
                    span[rout + c, k] += weight * value
    if outside:
        for k in range(n):
            lo = np.int64(span[rl, k]) if trilinear else 0
            frac = span[rl + 1, k] if trilinear else 0.0
            r, g, b = sample_level(texels, levels, textures, scales, t, span[ruv, k],
                                   span[ruv + 1, k], lo, frac)
            span[rout, k] = r
            span[rout + 1, k] = g
            span[rout + 2, k] = b


@njit(cache=True)
def sample_height_gradient(texels, levels, textures, scales, t, u, v):
    """Gradient (dh/du, dh/dv) of texture t's luminance h, for bump maps.

    h is the mean of r, g and b (the grey value of a grey image) of level-0 bilinear
    samples. Central differences one texel apart in the scaled coordinates
    s = (su u, sv v): dh/ds_u = (h(s_u + 1/W) - h(s_u - 1/W)) W / 2, likewise v with H;
    then the chain rule, dh/du = su dh/ds_u and dh/dv = sv dh/ds_v. Units: height
    (texel value, 0..1) per unit of the unscaled u and v. Returns a float64 pair.
    """
    first = textures[t, TEX_FIRST_LEVEL]
    mode = textures[t, TEX_WRAP]
    su = scales[t, 0]
    sv = scales[t, 1]
    w = float(levels[first, LEVEL_WIDTH])
    h = float(levels[first, LEVEL_HEIGHT])
    us = u * su
    vs = v * sv
    du = 1.0 / max(w, 1.0)
    dv = 1.0 / max(h, 1.0)
    linear = bool(True)   # a bool, not a literal: sample_level's compiled _filter_level
    r1, g1, b1 = _filter_level(texels, levels, first, mode, linear, us + du, vs)
    r0, g0, b0 = _filter_level(texels, levels, first, mode, linear, us - du, vs)
    r3, g3, b3 = _filter_level(texels, levels, first, mode, linear, us, vs + dv)
    r2, g2, b2 = _filter_level(texels, levels, first, mode, linear, us, vs - dv)
    dhdu = ((r1 + g1 + b1) - (r0 + g0 + b0)) * (w / 6.0)
    dhdv = ((r3 + g3 + b3) - (r2 + g2 + b2)) * (h / 6.0)
    return dhdu * su, dhdv * sv
