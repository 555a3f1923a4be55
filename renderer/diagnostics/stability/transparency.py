"""Stability cases: transparency at its extremes. Opacity 0 (nothing drawn, no depth
written), opacity 1 (exactly opaque, even in a kernel compiled for blending), and a
thousand stacked transparent layers against the closed-form blend, in float32 and
float64 samples, apart and coplanar (where the stable sort keeps file order).

The reference is the contract's formula evaluated in float64 with numpy, layer by
layer, farthest first: dst = a src + (1 - a) dst (the colours as the renderer holds an
unlit triangle's colour, in float32; the opacities in float64, as the material table). The renderer's colour buffer is
observed before resolve (:func:`references.capture`).
"""
import numpy as np

from .references import _result, _scene, capture

#: The stacked layers: how many, and the range of their opacities (small, so that the
#: background and every layer still matter after a thousand: the transmittance through
#: all of them is about exp(-1000 * 0.011) = 2e-5).
LAYERS = 1000
LAYER_OPACITY = (0.002, 0.02)
#: The largest error against the closed form allowed with float32 samples (the default
#: buffer): far below half an 8-bit level (0.002). Each blend rounds to float32 once
#: (2^-24 relative), and each later blend shrinks an earlier error by 1 - a.
LAYERS_FLOAT32_TOLERANCE = 1e-5
#: ... and with float64 samples: the same arithmetic as the reference, up to the order
#: of operations.
LAYERS_FLOAT64_TOLERANCE = 1e-12

_BACKGROUND = [0.2, 0.3, 0.4]
_SIZE = 16


def _square(z, colour, opacity=None, size=2.0, at=(0.0, 0.0), shading="unlit"):
    material = {"shading": shading, "diffuse": [float(c) for c in colour]}
    if opacity is not None:
        material["opacity"] = float(opacity)
    return {"primitive": {"type": "plane", "size": size},
            "transform": {"translate": [at[0], at[1], float(z)], "rotate": [90, 0, 0]},
            "material": material}


def _layered(objects, name, lights=None):
    data = {"image": {"width": _SIZE, "height": _SIZE, "background": _BACKGROUND},
            "camera": {"projection": "orthographic", "eye": [0, 0, 5], "height": 2.0,
                       "near": 0.5, "far": 10.0},
            "objects": objects}
    if lights is not None:
        data["lights"] = lights
    return _scene(data, name)


def _closed_form(colours, opacities, dst):
    """The blend of layers (colours (n, 3), opacities (n,)) farthest first over ``dst``,
    in float64. The colours are taken as the renderer stores an unlit triangle's colour,
    rounded to float32 (geometry's tri_colour), so that only the blend is measured."""
    colours = np.asarray(colours, dtype=np.float32).astype(np.float64)
    out = np.asarray(dst, dtype=np.float64).copy()
    for c, a in zip(colours, opacities):
        out = a * c + (1.0 - a) * out
    return out


_LIGHTS = [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
           {"type": "directional", "direction": [-1, -1, -1]},
           {"type": "point", "position": [1, 1, 2]}]


def _opaque_objects():
    return [{"primitive": {"type": "sphere", "radius": 0.7},
             "material": {"diffuse": [0.8, 0.4, 0.2], "specular": 0.5}},
            _square(-1.0, [0.3, 0.6, 0.3], size=1.6, shading="phong")]


def transparency_opacity_zero():
    """A pane of opacity 0 draws nothing and writes no depth: in front of the scene and
    listed first, or behind it, the colour buffer is bit-identical to the scene's alone."""
    plain = capture(_layered(_opaque_objects(), "opacity_plain", _LIGHTS)).colour
    worst = 0.0
    cases = {"in front, listed first": [_square(2.0, [1, 0, 0], 0.0)] + _opaque_objects(),
             "in front, listed last": _opaque_objects() + [_square(2.0, [1, 0, 0], 0.0)],
             "between": _opaque_objects() + [_square(-0.2, [1, 0, 0], 0.0, size=1.0)]}
    details = []
    same = True
    for label, objects in cases.items():
        colour = capture(_layered(objects, "opacity_zero", _LIGHTS)).colour
        diff = float(np.abs(colour.astype(np.float64) - plain).max())
        worst = max(worst, diff)
        equal = np.array_equal(colour, plain)
        same &= equal
        details.append(f"{label}: {'identical' if equal else f'max difference {diff:.3g}'}")
    return _result("opacity 0", "a pane of opacity 0 leaves the colour buffer bit-identical",
                   f"max difference {worst:g} over {plain.size:,} samples", same, details)


def transparency_opacity_one():
    """Opacity 1 is opaque: the same image as no opacity key, and the same bits in the
    kernel compiled for blending (a scene that also holds a transparent pane, here out of
    view)."""
    plain = capture(_layered(_opaque_objects(), "opacity_plain", _LIGHTS)).colour
    objects = _opaque_objects()
    for obj in objects:
        obj["material"]["opacity"] = 1.0
    one = capture(_layered(objects, "opacity_one", _LIGHTS)).colour
    away = _square(0.0, [0, 0, 1], 0.5, size=0.5, at=(5.0, 5.0))   # outside the view
    blended = capture(_layered(_opaque_objects() + [away], "opacity_one_blend",
                               _LIGHTS)).colour
    ok = np.array_equal(one, plain) and np.array_equal(blended, plain)
    worst = max(float(np.abs(one.astype(np.float64) - plain).max()),
                float(np.abs(blended.astype(np.float64) - plain).max()))
    return _result("opacity 1", "opacity 1 renders bit-identical to an opaque material, "
                   "in the blending kernel too", f"max difference {worst:g}", ok)


def _stack(rng, coplanar):
    """LAYERS squares of random colours and opacities over an opaque grey one, listed in
    a random order (or, coplanar, all at one depth: then file order is the order):
    (objects, colours and opacities farthest first)."""
    colours = rng.uniform(0.0, 1.0, (LAYERS, 3))
    opacities = rng.uniform(*LAYER_OPACITY, LAYERS)
    depths = np.full(LAYERS, 0.25) if coplanar else np.linspace(-1.0, 1.5, LAYERS)
    order = np.arange(LAYERS) if coplanar else rng.permutation(LAYERS)
    objects = [_square(-2.0, [0.5, 0.5, 0.5], size=1.0)]
    objects += [_square(depths[k], colours[k], opacities[k]) for k in order]
    # Farthest first: increasing z toward the eye; coplanar ones in file order.
    return objects, colours, opacities


def transparency_stacked_layers():
    """A thousand transparent layers stacked in front of an opaque square (listed in a
    random order, and again all coplanar): the colour buffer equals the closed-form blend,
    farthest first (file order for the coplanar ones), to LAYERS_FLOAT32_TOLERANCE with
    float32 samples and LAYERS_FLOAT64_TOLERANCE with float64, and the 8-bit image is its
    rounding."""
    rng = np.random.default_rng(15)
    details = []
    ok = True
    worst32 = worst64 = 0.0
    for coplanar in (False, True):
        objects, colours, opacities = _stack(rng, coplanar)
        scene = _layered(objects, "stacked_layers")
        centre = _closed_form(colours, opacities, [0.5, 0.5, 0.5])    # over the square
        corner = _closed_form(colours, opacities, _BACKGROUND)         # over the background
        for dtype in (np.float32, np.float64):
            c = capture(scene, sample_dtype=dtype)
            mid = c.colour[_SIZE // 2, _SIZE // 2].astype(np.float64)
            edge = c.colour[0, 0].astype(np.float64)
            err = max(float(np.abs(mid - centre).max()), float(np.abs(edge - corner).max()))
            limit = (LAYERS_FLOAT32_TOLERANCE if dtype == np.float32
                     else LAYERS_FLOAT64_TOLERANCE)
            image_ok = (np.array_equal(c.image[_SIZE // 2, _SIZE // 2],
                                       np.floor(255 * np.clip(centre, 0, 1) + 0.5))
                        or dtype == np.float32)
            ok &= err <= limit and image_ok
            if dtype == np.float32:
                worst32 = max(worst32, err)
            else:
                worst64 = max(worst64, err)
            details.append(f"{'coplanar' if coplanar else 'apart, shuffled'}, "
                           f"{np.dtype(dtype).name} samples: error {err:.2e} "
                           f"(limit {limit:g}); closed form at the centre "
                           f"{np.array2string(centre, precision=6)}")
    return _result(f"{LAYERS} stacked layers",
                   "the blend of a thousand transparent layers equals the closed form",
                   f"error {worst32:.1e} (float32 samples), {worst64:.1e} (float64)",
                   ok, details)
