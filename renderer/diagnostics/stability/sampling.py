"""Stability cases: texture sampling at extreme coordinates and levels of detail, 1 x 1
textures, and float32 samples against float64 ones.
"""
import math

import numpy as np

from ... import textures
from .references import (
    _finite, _nonfinite_count, _result, _scene, _tempdir, _write_obj, render_buffers,
)


# ----------------------------------------------------------------------------- textures

_FILTERS = ("nearest", "bilinear", "trilinear")
_WRAPS = ("repeat", "mirror", "clamp")


def _texture_table(images):
    """Every image under every filter and wrap, packed: (pack arrays, index by
    (image index, filter, wrap))."""
    found, index = [], {}
    for k, image in enumerate(images):
        for f in _FILTERS:
            for w in _WRAPS:
                index[k, f, w] = len(found)
                found.append(textures.make_texture(image, f, w, name=f"image {k}"))
    return textures.pack(found).arrays, index


def _sample(arrays, t, u, v, d=(0.0, 0.0, 0.0, 0.0)):
    return np.array(textures.sample(*arrays, t, float(u), float(v), *map(float, d)))


def _frac(x):
    return x - math.floor(x)


def _wrapped(x, wrap):
    """Where wrap mode ``wrap`` sends coordinate x (GL's rule, float64)."""
    if wrap == "repeat":
        return _frac(x)
    if wrap == "mirror":
        return _frac(x) if math.floor(x) % 2 == 0 else 1.0 - _frac(x)
    return min(max(x, 0.0), 1.0)


#: Integer parts added to fractional texture coordinates (up to 1e6, negative too).
UV_OFFSETS = (0.0, 1.0, 7.0, -1.0, -2.0, -1000.0, 65536.0, 999999.0, -1e6, 1e6)


def texture_large_uv(n=12, seed=5):
    """u, v up to 1e6 and negative: the sampler at u, v against itself at the
    coordinates the wrap mode sends them to (repeat: the fractional part; mirror: it or
    one minus it; clamp: [0, 1]) for nearest, bilinear and trilinear (a fixed level of
    detail between levels 1 and 2), on a 16 x 16 and a 5 x 3 image. Allowed: 8 ulp of
    max(|u|, |v|, 1) times the size, the rounding that u itself carries (u W - 1/2 is
    rounded at that ulp); nearest must pick the same texel. And a textured quad through
    the pipeline with its UVs moved by 1e6, -1e6, ... against the same quad at 0."""
    rng = np.random.default_rng(seed)
    images = [rng.random((16, 16, 3)).astype(np.float32), rng.random((3, 5, 3)).astype(np.float32)]
    arrays, index = _texture_table(images)
    worst = 0.0          # error over the allowed rounding
    derivs = (3.0 / 16, 0.5 / 16, 0.2 / 16, 2.5 / 16)
    details = []
    for _ in range(n):
        fu, fv = rng.random(2)
        for ou, ov in zip(UV_OFFSETS, np.roll(UV_OFFSETS, 3)):
            u, v = ou + fu, ov + fv
            for (k, f, w), t in index.items():
                d = derivs if f == "trilinear" else (0.0, 0.0, 0.0, 0.0)
                got = _sample(arrays, t, u, v, d)
                want = _sample(arrays, t, _wrapped(u, w), _wrapped(v, w), d)
                size = max(images[k].shape[:2])
                allowed = 8.0 * float(np.spacing(max(abs(u), abs(v), 1.0) * size))
                if f == "nearest":
                    allowed = 0.0
                err = float(np.abs(got - want).max())
                ratio = err / allowed if allowed else (math.inf if err else 0.0)
                worst = max(worst, ratio)
                if ratio > 1.0 and len(details) < 6:
                    details.append(f"{images[k].shape[1]}x{images[k].shape[0]} {f} {w} at "
                                   f"({u!r}, {v!r}): {got.tolist()} vs {want.tolist()} "
                                   f"(allowed {allowed:.2g})")
    pipe_err, pipe_details = _large_uv_pipeline(rng)
    details += pipe_details
    passed = worst <= 1.0 and pipe_err <= 1e-4
    figure = (f"sampler: worst {worst:.2f} of the allowed rounding; pipeline max diff "
              f"{pipe_err:.2g} (<= 1e-4); {n * len(UV_OFFSETS) * len(index)} samples")
    return _result("textures: u, v to +-1e6", "sample like their fractional part", figure,
                   passed, details)


def _write_png(path, texels):
    """An (h, w, 3) texel array in [0, 1], rows bottom to top, as an 8-bit PNG."""
    from PIL import Image

    rgb = np.floor(np.asarray(texels)[::-1] * 255.0 + 0.5).astype(np.uint8)
    Image.fromarray(rgb, "RGB").save(path)


def _large_uv_pipeline(rng):
    base = np.array([[0.2, 0.1], [1.7, 0.3], [1.5, 1.9], [0.1, 1.4]])
    quad = [(-1.0, -0.8, 0.0), (1.1, -0.9, 0.0), (0.9, 1.0, 0.0), (-1.2, 0.8, 0.0)]
    buffers = {}
    details = []
    with _tempdir() as tmp:
        _write_png(tmp / "t.png", 0.2 + 0.7 * rng.random((16, 16, 3)))
        for offset in ((0.0, 0.0), (1e6, -1e6), (-1e6 + 3.0, 12345.0), (65536.0, 65536.0)):
            name = f"quad_{len(buffers)}.obj"
            _write_obj(tmp / name, quad, [(0, 1, 2), (0, 2, 3)], uvs=base + offset)
            for filt in _FILTERS:
                data = {"image": {"width": 64, "height": 48},
                        "camera": {"eye": [0.6, -1.8, 2.2], "target": [0, 0, 0], "fov": 55},
                        "render": {"cull": "none"},
                        "objects": [{"mesh": name, "material": {
                            "shading": "unlit", "diffuse": [1, 1, 1],
                            "texture": {"image": "t.png", "filter": filt}}}]}
                buffers[offset, filt] = render_buffers(_scene(data, "large_uv", tmp))[0]
    worst = 0.0
    for (offset, filt), colour in buffers.items():
        err = float(np.abs(colour - buffers[(0.0, 0.0), filt]).max()) if _finite(colour) \
            else math.inf
        worst = max(worst, err)
        if err > 1e-4:
            details.append(f"quad UVs moved by {offset}, {filt}: differs by {err:.3g}")
    return worst, details


def texture_lod_extremes():
    """Level of detail for rho from 1e-300 to 1e300 (magnification to grazing angles):
    finite, and the trilinear sample finite and inside the texels' range; through the
    pipeline, a textured plane at a grazing angle (rho to the horizon) and under a camera
    1e-4 above it (rho ~ 1e-5): finite colours inside the texels' range."""
    rng = np.random.default_rng(9)
    image = (0.2 + 0.7 * rng.random((16, 16, 3))).astype(np.float32)
    arrays, index = _texture_table([image])
    t = index[0, "trilinear", "repeat"]
    lo, hi = float(image.min()), float(image.max())
    details = []
    bad = 0
    for e in (-300, -200, -160, -100, -10, -1, 0, 1, 10, 100, 160, 200, 300):
        rho = 10.0 ** e
        for d in ((rho / 16, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, rho / 16),
                  (rho / 16 / 3, rho / 16 / 2, -rho / 16 / 5, rho / 16)):
            lam = float(textures.lod(*arrays, t, *d))
            colour = _sample(arrays, t, 0.37, 0.61, d)
            ok = math.isfinite(lam) and _finite(colour) and bool(
                np.all((colour >= lo - 1e-7) & (colour <= hi + 1e-7)))
            if not ok:
                bad += 1
                if len(details) < 6:
                    details.append(f"rho {rho:g} (derivatives {d}): lambda {lam}, expected "
                                   f"log2(rho) = {math.log2(max(map(abs, d)) * 16):.4g}; "
                                   f"sample {colour.tolist()}")
    nonfinite = outside = 0
    with _tempdir() as tmp:
        _write_png(tmp / "t.png", image)
        texels = np.floor(image * 255.0 + 0.5) / 255.0
        lo8, hi8 = texels.min(axis=(0, 1)), texels.max(axis=(0, 1))
        views = (("grazing", [0.0, 0.02, 40.0], [0.0, 0.0, -60.0], 200.0, 200.0),
                 ("magnified", [0.013, 1e-4, 0.021], [0.0, 0.0, 0.0], 1.0, 1.0))
        for label, eye, target, size, scale in views:
            data = {"image": {"width": 64, "height": 48},
                    "camera": {"eye": eye, "target": target, "fov": 60,
                               "near": min(1e-5, 1e-5 * size), "far": 1000.0},
                    "render": {"cull": "none"},
                    "objects": [{"primitive": {"type": "plane", "size": size},
                                 "material": {"shading": "unlit", "diffuse": [1, 1, 1],
                                              "texture": {"image": "t.png",
                                                          "scale": [scale, scale]}}}]}
            colour, _ = render_buffers(_scene(data, "lod", tmp))
            covered = colour.max(axis=2) > 0
            nonfinite += _nonfinite_count(colour)
            shown = colour[covered]
            out = int(np.any((shown < lo8 - 1e-6) | (shown > hi8 + 1e-6), axis=1).sum())
            outside += out
            if out or not covered.any():
                details.append(f"{label}: {out} of {int(covered.sum())} covered pixels "
                               f"outside the texels' range")
    figure = (f"{bad} of 39 lod/sample checks bad; renders: {nonfinite} NaN, {outside} px "
              f"out of range")
    return _result("textures: lod, rho 1e-300 .. 1e300", "lambda and colours finite, in range",
                   figure, bad == 0 and nonfinite == 0 and outside == 0, details)


def texture_1x1():
    """1 x 1 textures sample to their texel everywhere (any u, v including 1e300, inf
    and NaN, any derivatives, every filter and wrap); 1 x 7 and 7 x 1 ones stay in
    their range; a phong sphere textured 1 x 1 equals the untextured sphere whose
    diffuse and ambient are the texel (float buffers within 1e-6)."""
    texel = np.array([[[0.3, 0.6, 0.9]]], np.float32)
    rng = np.random.default_rng(13)
    thin = [(0.2 + 0.7 * rng.random((1, 7, 3))).astype(np.float32),
            (0.2 + 0.7 * rng.random((7, 1, 3))).astype(np.float32)]
    arrays, index = _texture_table([texel] + thin)
    coords = (0.0, 0.25, 1.0, -1.0, 1e6 + 0.3, -1e6 - 0.7, 1e300, -1e300, math.inf,
              -math.inf, math.nan)
    derivs = ((0.0, 0.0, 0.0, 0.0), (1e-300, 0.0, 0.0, 1e-300), (0.3, 0.1, 0.0, 2.0),
              (1e6, 0.0, 0.0, 1e6), (1e300, 1e300, 1e300, 1e300))
    worst = 0.0
    bad = 0
    details = []
    for (k, f, w), t in index.items():
        image = ([texel] + thin)[k]
        lo, hi = image.min(axis=(0, 1)), image.max(axis=(0, 1))
        pairs = list(zip(coords, coords)) + list(zip(coords, coords[3:] + coords[:3]))
        for u, v in pairs:
            for d in derivs:
                got = _sample(arrays, t, u, v, d)
                if k == 0:
                    err = float(np.abs(got - texel[0, 0]).max()) if _finite(got) else math.inf
                    worst = max(worst, err)
                    wrong = not err <= 1e-12
                else:
                    wrong = not (_finite(got) and np.all(got >= lo - 1e-7)
                                 and np.all(got <= hi + 1e-7))
                if wrong:
                    bad += 1
                    if len(details) < 6:
                        details.append(f"{image.shape[1]}x{image.shape[0]} {f} {w} at "
                                       f"({u}, {v}), derivatives {d}: {got.tolist()}")
    pipe = 0.0
    with _tempdir() as tmp:
        _write_png(tmp / "one.png", np.array([[[0.8, 0.4, 0.2]]]))
        c = np.array([204, 102, 51], np.float32) / np.float32(255.0)   # the loaded texel
        lights = [{"type": "ambient", "color": [0.2, 0.2, 0.2]},
                  {"type": "point", "position": [2.0, 2.0, 3.0]}]
        base = {"image": {"width": 48, "height": 40},
                "camera": {"eye": [0.5, 0.8, 3.0], "target": [0, 0, 0], "fov": 50},
                "lights": lights}
        plain = dict(base, objects=[{"primitive": {"type": "sphere"}, "material": {
            "shading": "phong", "diffuse": c.astype(float).tolist(), "specular": 0.5}}])
        ref, _ = render_buffers(_scene(plain, "tex1x1", tmp))
        for f in _FILTERS:
            data = dict(base, objects=[{"primitive": {"type": "sphere"}, "material": {
                "shading": "phong", "diffuse": [1, 1, 1], "specular": 0.5,
                "texture": {"image": "one.png", "filter": f}}}])
            colour, _ = render_buffers(_scene(data, "tex1x1", tmp))
            err = float(np.abs(colour - ref).max()) if _finite(colour) else math.inf
            pipe = max(pipe, err)
            if err > 1e-6:
                details.append(f"sphere with a 1x1 {f} texture: differs by {err:.3g}")
    figure = (f"1x1 max error {worst:.2g}, {bad} bad samples of "
              f"{len(index) * 2 * len(coords) * len(derivs)}; sphere {pipe:.2g} (<= 1e-6)")
    return _result("textures: 1x1 (and 1xN)", "samples = the texel; sphere = untextured",
                   figure, bad == 0 and pipe <= 1e-6, details)


def _precision_scenes(tmp):
    """(label, scene) pairs for precision_samples: one scene with each kind of shading, a
    trilinear texture and a procedural one (one kernel variant to compile per sample
    type), and the same scene supersampled."""
    _write_png(tmp / "grad.png", np.linspace(0, 1, 8 * 8 * 3).reshape(8, 8, 3))
    lights = [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
              {"type": "directional", "direction": [-1, -1, -1], "color": [0.8, 0.8, 0.7]},
              {"type": "point", "position": [1.5, 1.0, 2.0], "color": [0.5, 0.5, 0.6]}]
    objects = [
        ({"type": "sphere", "radius": 0.6}, [-1.2, 0.6, 0],
         {"shading": "phong", "specular": 0.6, "shininess": 40}),
        ({"type": "torus", "major_radius": 0.5, "minor_radius": 0.2}, [0.2, 0.7, 0],
         {"shading": "gouraud", "specular": 0.4}),
        ({"type": "cube", "size": 0.8}, [1.3, 0.5, 0], {"shading": "flat"}),
        ({"type": "plane", "size": 4.0}, [0, -0.4, 0],
         {"shading": "phong", "texture": {"image": "grad.png", "filter": "trilinear",
                                          "scale": [6, 6]}}),
        ({"type": "sphere", "radius": 0.5}, [0, -0.1, 0.8],
         {"shading": "phong", "texture": {"procedural": "marble"}}),
    ]
    data = {"image": {"width": 96, "height": 64},
            "camera": {"eye": [0.4, 1.6, 4.0], "target": [0, 0.1, 0], "fov": 50},
            "lights": lights,
            "objects": [{"primitive": prim, "transform": {"translate": at}, "material": mat}
                        for prim, at, mat in objects]}
    sampled = dict(data, render={"samples": 3})
    return [("every shading", _scene(data, "precision", tmp)),
            ("every shading, 3x3 samples", _scene(sampled, "precision", tmp))]


def precision_samples():
    """Single against double precision: the kernels compute in float64 and store each
    colour sample as float32. With a float64 sample buffer instead, every float32 sample
    is exactly the float64 one rounded to float32 (so within 2^-24 relative) and the
    8-bit images differ by at most 1 level (only where 255 c lies within about 1e-5 of a
    rounding boundary)."""
    not_rounded = 0
    worst_level = 0
    differing = 0
    pixels = 0
    details = []
    with _tempdir() as tmp:
        for label, scene in _precision_scenes(tmp):
            c32, img32 = render_buffers(scene)
            c64, img64 = render_buffers(scene, np.float64)
            if np.mean(np.any(img32 != img32[0, 0], axis=2)) < 0.05:
                not_rounded += 1     # a scene that shows nothing would prove nothing
                details.append(f"{label}: the object covers under 5% of the image")
            bad = int(np.sum(c32 != c64.astype(np.float32)))
            level = int(np.abs(img32.astype(int) - img64.astype(int)).max())
            not_rounded += bad
            worst_level = max(worst_level, level)
            differing += int(np.any(img32 != img64, axis=2).sum())
            pixels += img32.shape[0] * img32.shape[1]
            if bad or level > 1:
                details.append(f"{label}: {bad} float32 samples are not the float64 ones "
                               f"rounded, 8-bit images differ by up to {level}")
    figure = (f"{not_rounded} samples not the rounded float64 ones; 8-bit: max "
              f"{worst_level} level (allowed 1), {differing} of {pixels} px differ; 2 scenes")
    return _result("precision: float32 samples vs float64", "float32 = rounded float64; "
                   "images within 1 level", figure, not_rounded == 0 and worst_level <= 1,
                   details)
