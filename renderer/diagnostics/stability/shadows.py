"""Stability cases: shadow maps (renderer/shadows.py) in their stiff corners, each
against the exact shadow by ray casting (diagnostics/accuracy/shadowing.py): a light
exactly edge-on to a plane, an occluder touching its receiver, a point light inside a
closed mesh, a 1e4-unit scene with a small occluder.
"""
import numpy as np

from ... import pipeline
from ..accuracy import shadowing
from .references import _result, _scene

#: Fraction of the pixels facing a light whose shadowing must agree with the ray.
SHADOW_AGREEMENT = 0.999
WHITE = {"shading": "phong", "diffuse": [1.0, 1.0, 1.0]}


def _ground_scene(name, light, extra, eye=(0, 5, 3), target=(0, 0, 0), ground=6.0,
                  size=(160, 120), far=100.0):
    data = {"image": {"width": size[0], "height": size[1]},
            "camera": {"eye": list(eye), "target": list(target), "fov": 50, "far": far},
            "lights": [{"type": "ambient", "color": [0.1] * 3},
                       dict(light, color=[0.8] * 3)],
            "objects": [{"primitive": {"type": "plane", "size": ground}, "material": WHITE}]
            + extra}
    return _scene(data, name)


def _finite(scene):
    image = pipeline.render(scene)
    return image, bool(np.all(np.isfinite(image)))


def shadow_edge_on():
    """a directional light exactly edge-on to the ground (along it) shadows what the ray
    says, renders finite, and the edge-on ground (N.L = 0) stays as dark as unshadowed"""
    cube = {"primitive": {"type": "cube", "size": 1.0}, "transform": {"translate": [0, 0.5, 0]},
            "material": WHITE}
    light = {"type": "directional", "direction": [1.0, 0.0, 0.0], "shadow": True}
    scene = _ground_scene("shadow_edge_on", light, [cube], eye=(-3, 3, 3))
    image, finite = _finite(scene)
    (row,) = shadowing.shadow_agreement(scene)
    plain = _ground_scene("shadow_edge_on", dict(light, shadow=False), [cube], eye=(-3, 3, 3))
    same = np.array_equal(image, pipeline.render(plain))
    ok = finite and row["agree"] >= SHADOW_AGREEMENT and same
    return _result("shadow edge-on", "light along the ground: the map agrees with the "
                   f"ray at >= {SHADOW_AGREEMENT:.1%} of lit-facing pixels, same image",
                   f"agree {row['agree']:.5f} of {row['pixels']} px, finite {finite}, "
                   f"image unchanged {same}", ok)


def shadow_contact():
    """a cube standing on the ground under a low sun: dark right at its foot (no
    peter-panning), lit right beside it on the lit side (no acne), and the map agrees
    with the ray"""
    from ... import shadows
    cube = {"primitive": {"type": "cube", "size": 1.0}, "transform": {"translate": [0, 0.5, 0]},
            "material": WHITE}
    light = {"type": "directional", "direction": [-1.0, -0.5, 0.0],
             "shadow": {"resolution": 2048, "filter": "none"}}
    scene = _ground_scene("shadow_contact", light, [cube], eye=(-3, 3, 3), size=(240, 180))
    (row,) = shadowing.shadow_agreement(scene)
    full = pipeline._gather(scene)
    from ... import transforms
    cam = scene.camera
    mvp = transforms.projection_matrix(cam, 4 / 3) @ transforms.look_at(cam.eye, cam.target,
                                                                        cam.up)
    table = shadows.build(scene, full[0], full[5], full[6], mvp)
    texel = (table[1][0, shadows.SF_RIGHT] - table[1][0, shadows.SF_LEFT]) / 2048
    # Ground points 2 texels from the foot: on the shadow side (-x) and the lit side.
    zs = np.linspace(-0.45, 0.45, 19)
    dark_side = np.stack([np.full_like(zs, -0.5 - 2 * texel), 0 * zs, zs], axis=1)
    lit_side = np.stack([np.full_like(zs, 0.5 + 2 * texel), 0 * zs, zs], axis=1)
    up = np.tile([0.0, 1.0, 0.0], (zs.shape[0], 1))
    ndl = np.full(zs.shape[0], 0.5 / np.sqrt(1.25))
    dark = np.empty(zs.shape[0])
    lit = np.empty(zs.shape[0])
    shadows.visibility_many(table, 0, dark_side, up, ndl, dark)
    shadows.visibility_many(table, 0, lit_side, up, ndl, lit)
    ok = row["agree"] >= SHADOW_AGREEMENT and np.all(dark == 0.0) and np.all(lit == 1.0)
    return _result("shadow contact", "2 texels from a cube's foot: shadowed on the dark "
                   "side, lit on the lit side; agreement with the ray",
                   f"agree {row['agree']:.5f}, dark side lit fraction max {dark.max():g}, "
                   f"lit side min {lit.min():g} (texel {texel:.4f})", ok)


def shadow_light_inside():
    """a point light inside a closed box lights only the box's inside: every point
    outside it facing the light is in shadow, every inner wall is lit (defined so: the
    box's walls hide the light from everything outside)"""
    box = {"primitive": {"type": "cube", "size": 2.0}, "inside_out": True, "material": WHITE}
    ball = {"primitive": {"type": "sphere", "radius": 0.5},
            "transform": {"translate": [2.0, 0, 1.5]}, "material": WHITE}
    data = {"image": {"width": 96, "height": 72},
            "camera": {"eye": [0, 0, 6], "target": [0, 0, 0], "fov": 50},
            "lights": [{"type": "ambient", "color": [0.1] * 3},
                       {"type": "point", "position": [0.3, -0.2, 0.1], "shadow": True}],
            "objects": [box, ball], "render": {"cull": "none"}}
    (outside,) = shadowing.shadow_agreement(_scene(data, "shadow_light_inside"))
    data["camera"] = {"eye": [0, 0, 0.5], "target": [0, 0, -1], "fov": 60}
    (inside,) = shadowing.shadow_agreement(_scene(data, "shadow_light_inside"))
    ok = (outside["pixels"] > 0 and not outside["exact"].any()
          and np.all(outside["mapped"] == 0.0) and inside["exact"].all()
          and np.all(inside["mapped"] == 1.0))
    return _result("shadow light inside", "light inside a closed box: outside all dark, "
                   "inner walls all lit",
                   f"outside {outside['pixels']} px, max lit {outside['mapped'].max():g}; "
                   f"inside {inside['pixels']} px, min lit {inside['mapped'].min():g}", ok)


def shadow_large_scene():
    """a 1e4-unit ground with a sphere of radius 1 on it, seen from close by: the map
    fitted to the view keeps the small shadow (the offsets are in texels, not scene
    units) and agrees with the ray"""
    ball = {"primitive": {"type": "sphere", "radius": 1.0},
            "transform": {"translate": [0, 1.0, 0]}, "material": WHITE}
    light = {"type": "directional", "direction": [-0.5, -1.0, -0.3], "shadow": True}
    scene = _ground_scene("shadow_large_scene", light, [ball], eye=(2, 6, 6), ground=2e4,
                          far=60.0)
    (row,) = shadowing.shadow_agreement(scene)
    shadowed = int(np.count_nonzero(~row["exact"]))
    ok = row["agree"] >= SHADOW_AGREEMENT and shadowed > 100
    return _result("shadow large scene", "1e4-unit scene, 1-unit occluder: agreement "
                   f">= {SHADOW_AGREEMENT:.1%}, its shadow seen",
                   f"agree {row['agree']:.5f}, {shadowed} px in the exact shadow", ok)
