"""Stability cases: depth precision, triangles through the eye plane, the camera
inside a mesh.
"""
import numpy as np

from ... import pipeline, transforms
from .references import (
    _boundary, _nonfinite_count, _pixels, _result, _scene, _tempdir, _unlit, _write_obj,
    raycast, render_buffers,
)


# ----------------------------------------------------------------------------- depth

DEPTH_RATIOS = (1e2, 1e3, 1e4, 1e5, 1e6, 1e7)
DEPTH_GAPS = (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7)
#: The relative depth gap at which parallel surfaces must never swap.
DEPTH_GAP_REQUIRED = 1e-3
#: Smaller gaps, to report where z-fighting sets in (not asserted).
DEPTH_ONSET_GAPS = (1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13, 1e-14)


def _planes_scene(ratio, gap, near_first, far=1000.0):
    """Two parallel planes tilted 30 degrees about y, filling the view, at depths d and
    d (1 + gap) along the axis with d = far / 2 (where z/w resolves depth worst); near
    plane red, far plane green, unlit, z-buffer."""
    d = 0.5 * far
    size = 4.0 * d

    def plane(depth, colour):
        return {"primitive": {"type": "plane"},
                "transform": {"translate": [0.0, 0.0, -depth], "rotate": [90.0, 30.0, 0.0],
                              "scale": [size, 1.0, size]},
                "material": _unlit(colour)}

    objects = [plane(d, (1, 0, 0)), plane(d * (1.0 + gap), (0, 1, 0))]
    if not near_first:
        objects.reverse()
    return _scene({
        "image": {"width": 64, "height": 48},
        "camera": {"eye": [0, 0, 0], "target": [0, 0, -1], "fov": 60,
                   "near": far / ratio, "far": far},
        "render": {"cull": "none"},
        "objects": objects,
    }, "depth")


def depth_fighting(ratio, gap):
    """Fraction of pixels where the farther plane shows (the worse of both draw orders)."""
    worst = 0.0
    for near_first in (True, False):
        image = pipeline.render(_planes_scene(ratio, gap, near_first), threads=1)
        red = (image[..., 0] == 255) & (image[..., 1] == 0)
        worst = max(worst, float(1.0 - red.mean()))
    return worst


def depth_precision():
    """Near/far ratios 1e2 .. 1e7, two parallel planes at relative depth gaps 1e-2 ..
    1e-7, both draw orders: with a gap of 1e-3 (and more) the nearer plane wins on
    every pixel; the figure is the z-fighting fraction against the gap."""
    table = {r: [depth_fighting(r, g) for g in DEPTH_GAPS] for r in DEPTH_RATIOS}
    required = [i for i, g in enumerate(DEPTH_GAPS) if g >= DEPTH_GAP_REQUIRED]
    swapped = max(table[r][i] for r in DEPTH_RATIOS for i in required)
    worst = [max(table[r][i] for r in DEPTH_RATIOS) for i in range(len(DEPTH_GAPS))]
    figure = ("z-fight fraction by gap (worst ratio): "
              + ", ".join(f"{g:.0e}: {f:.3g}" for g, f in zip(DEPTH_GAPS, worst)))
    details = ["far/near  " + "  ".join(f"gap {g:.0e}" for g in DEPTH_GAPS)]
    for r in DEPTH_RATIOS:
        details.append(f"{r:8.0e}  " + "  ".join(f"{f:9.4f}" for f in table[r]))
    onset = []
    for r in DEPTH_RATIOS:
        fighting = [g for g in DEPTH_ONSET_GAPS if depth_fighting(r, g) > 0.0]
        onset.append(f"{r:.0e}: {max(fighting):.0e}" if fighting else f"{r:.0e}: none")
    details.append("largest gap with z-fighting (down to 1e-14), by far/near: "
                   + ", ".join(onset))
    return _result("depth: near/far 1e2..1e7, parallel planes",
                   "gap 1e-3: the nearer plane wins on every pixel", figure, swapped == 0.0,
                   details)


# ----------------------------------------------------------------------------- the eye


def _world_triangles(scene):
    """(K, 3, 3) world-space triangles of every object and (K, 3) their unlit colours."""
    tris, colours = [], []
    for obj in scene.objects:
        t = obj.transform
        model = transforms.model_matrix(t.translate, t.rotate, t.scale)
        pos = obj.mesh.positions @ model[:3, :3].T + model[:3, 3]
        tris.append(pos[obj.mesh.faces])
        colours.append(np.repeat(obj.material.diffuse[None, :], len(obj.mesh.faces), 0))
    return np.concatenate(tris), np.concatenate(colours)


def _to8(colour):
    return np.floor(255.0 * np.clip(colour, 0.0, 1.0) + 0.5).astype(np.uint8)


def _compare_to_raycast(scene, image):
    """(pixels differing from the ray-cast reference away from its colour boundaries,
    pixels differing on them, the reference 8-bit image)."""
    tris, colours = _world_triangles(scene)
    ref = _to8(raycast(scene.camera, scene.image.width, scene.image.height, tris, colours,
                       scene.image.background))
    differ = np.any(ref != image, axis=2)
    edge = _boundary(ref)
    return differ & ~edge, differ & edge, ref


def _lit(data, point):
    """The scene ``data`` with every material phong and specular, lit by an ambient, a
    directional and a point light at ``point``."""
    lit = dict(data)
    lit["objects"] = [dict(o, material={"shading": "phong", "specular": 0.5,
                                        "diffuse": o["material"]["diffuse"]})
                      for o in data["objects"]]
    lit["lights"] = [{"type": "ambient", "color": [0.3, 0.3, 0.3]},
                     {"type": "directional", "direction": [0.3, -1.0, -0.4]},
                     {"type": "point", "position": list(point), "attenuation": [1, 0.1, 0.01]}]
    return lit


#: Triangles meeting the eye's plane (w = 0) or lying behind it (w < 0), with the eye at
#: (0, 1, 0) looking down -z, near 0.5: {name: (vertices, unlit colour)}.
EYE_TRIANGLES = {
    "vertex at the eye": ([(0.0, 1.0, 0.0), (-2.0, 2.0, -6.0), (2.0, 2.5, -6.0)], (1.0, 0.2, 0.2)),
    "vertex on the eye plane, off axis": ([(3.0, 1.0, 0.0), (-1.0, 0.7, -3.0), (0.5, 0.5, -3.0)],
                                          (0.2, 1.0, 0.2)),
    "crossing the eye plane": ([(-1.5, 0.6, 3.0), (1.5, 0.6, 3.0), (0.2, 1.4, -4.0)],
                               (0.2, 0.2, 1.0)),
    "two vertices on the near plane": ([(-0.3, 1.1, -0.5), (0.25, 1.15, -0.5), (0.1, 1.5, -2.0)],
                                       (1.0, 1.0, 0.2)),
    "behind the eye": ([(-1.0, 0.5, 2.0), (1.0, 0.5, 2.0), (0.0, 1.8, 2.0)], (1.0, 0.2, 1.0)),
}
#: Triangles that must draw nothing: behind the eye (their naive projection lands on
#: the screen), or all three vertices in the eye's plane.
BEHIND_TRIANGLES = [
    [(-1.0, 0.5, 2.0), (1.0, 0.5, 2.0), (0.0, 1.8, 2.0)],
    [(-3.0, -2.0, 0.5), (3.0, -2.0, 0.5), (0.0, 3.0, 0.01)],
    [(-1.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 2.0, 0.0)],          # w = 0 at every vertex
    [(0.0, 1.0, 0.0), (1.0, 0.0, 1e-300), (-1.0, 0.0, 1e-300)],      # the eye and w < 0 by a hair
]


def eye_plane():
    """A ground plane reaching behind the eye (a row of vertices at w = 0, rows at
    w < 0) and the EYE_TRIANGLES, unlit, against the ray-cast reference; the same scene
    lit (phong, all light types) must be finite and cover the same pixels; triangles
    behind the eye or in its plane alone draw nothing."""
    details = []
    with _tempdir() as tmp:
        objects = [{"primitive": {"type": "plane", "size": 100.0, "subdivisions": 10},
                    "material": _unlit((0.6, 0.6, 0.6))}]
        for k, (label, (verts, colour)) in enumerate(EYE_TRIANGLES.items()):
            _write_obj(tmp / f"eye{k}.obj", verts, [(0, 1, 2)])
            objects.append({"mesh": f"eye{k}.obj", "material": _unlit(colour)})
        camera = {"eye": [0.0, 1.0, 0.0], "target": [0.0, 1.0, -1.0], "fov": 60,
                  "near": 0.5, "far": 100.0}
        data = {"image": {"width": 64, "height": 48}, "camera": camera,
                "render": {"cull": "none"}, "objects": objects}
        scene = _scene(data, "eye_plane", tmp)
        colour, image = render_buffers(scene)
        off, on, ref = _compare_to_raycast(scene, image)
        behind = EYE_TRIANGLES["behind the eye"][1]
        behind_drawn = int(np.all(image == _to8(np.array(behind)), axis=2).sum())
        lit_colour, _ = render_buffers(_scene(_lit(data, (0.5, 3.0, -2.0)), "eye_plane_lit",
                                              tmp))
        nonfinite = _nonfinite_count(colour, lit_colour)
        coverage_diff = int(((lit_colour.max(axis=2) > 0) != (colour.max(axis=2) > 0)).sum())
        # Alone, behind or in the eye's plane: nothing.
        for k, verts in enumerate(BEHIND_TRIANGLES):
            _write_obj(tmp / f"behind{k}.obj", verts, [(0, 1, 2)])
        alone = dict(data, objects=[{"mesh": f"behind{k}.obj", "material": _unlit((1, 1, 1))}
                                    for k in range(len(BEHIND_TRIANGLES))])
        alone_colour, _ = render_buffers(_scene(alone, "behind", tmp))
        alone_lit, _ = render_buffers(_scene(_lit(alone, (0.0, 1.0, 1.0)), "behind_lit", tmp))
        behind_only = int((alone_colour.max(axis=2) != 0).sum())
        nonfinite += _nonfinite_count(alone_colour, alone_lit)
    if off.any():
        details.append(f"differs from the ray-cast reference at {_pixels(off)}")
    if coverage_diff:
        details.append(f"the lit scene covers {coverage_diff} pixels differently")
    passed = (not off.any() and behind_drawn == 0 and behind_only == 0 and nonfinite == 0
              and coverage_diff == 0)
    figure = (f"{int(off.sum())} off-edge / {int(on.sum())} edge pixels differ from ray cast, "
              f"{behind_drawn + behind_only} behind drawn, {nonfinite} NaN")
    return _result("eye: w = 0, w < 0, near plane",
                   "= ray cast (but at edges), none behind, no NaN", figure, passed, details)


def _room(eye, target, near):
    """Six unlit inward-facing walls of the box [-1, 1]^3, each its own colour."""
    walls = [((0, -1, 0), (0, 0, 0)), ((0, 1, 0), (180, 0, 0)), ((0, 0, -1), (90, 0, 0)),
             ((0, 0, 1), (-90, 0, 0)), ((-1, 0, 0), (0, 0, -90)), ((1, 0, 0), (0, 0, 90))]
    colours = [(0.2, 0.2, 0.2), (1, 1, 1), (1, 0.2, 0.2), (0.2, 1, 0.2), (0.2, 0.2, 1),
               (1, 1, 0.2)]
    return {"image": {"width": 64, "height": 48},
            "camera": {"eye": list(eye), "target": list(target), "fov": 70, "near": near,
                       "far": 20.0},
            "objects": [{"primitive": {"type": "plane", "size": 2.0, "subdivisions": 3},
                         "transform": {"translate": list(t), "rotate": list(r)},
                         "material": _unlit(c)} for (t, r), c in zip(walls, colours)]}


def camera_inside():
    """The camera inside closed meshes: a sphere seen from inside is all back faces
    (cull back: nothing; inside_out or cull none: every pixel, one colour); a room of
    six walls with the camera 0.03 from one wall and near 0.05 (the wall crosses the
    near plane) equals the ray-cast reference; lit versions are finite."""
    details = []
    wrong = 0
    base = {"image": {"width": 64, "height": 48},
            "camera": {"eye": [0.1, -0.2, 0.3], "target": [1.0, 0.5, -2.0], "fov": 90,
                       "near": 0.05, "far": 50.0},
            "objects": [{"primitive": {"type": "sphere", "radius": 5.0},
                         "material": _unlit((0.4, 0.8, 1.0))}]}
    expect_full = _to8(np.array([0.4, 0.8, 1.0]))
    cases = (("sphere, cull back", {"cull": "back"}, False, False),
             ("sphere inside_out, cull back", {"cull": "back"}, True, True),
             ("sphere, cull none", {"cull": "none"}, False, True),
             ("sphere inside_out, cull front", {"cull": "front"}, True, False))
    nonfinite = 0
    for label, render, inside_out, full in cases:
        data = dict(base, render=render,
                    objects=[dict(base["objects"][0], inside_out=inside_out)])
        colour, image = render_buffers(_scene(data, "inside"))
        lit, _ = render_buffers(_scene(_lit(data, (0.1, -0.2, 0.3)), "inside_lit"))
        nonfinite += _nonfinite_count(colour, lit)
        expected = np.broadcast_to(expect_full if full else np.zeros(3, np.uint8), image.shape)
        bad = int(np.any(image != expected, axis=2).sum())
        wrong += bad
        if bad:
            details.append(f"{label}: {bad} pixels not {'the sphere' if full else 'background'}"
                           f" at {_pixels(np.any(image != expected, axis=2))}")
    room = _room((0.3, -0.2, -0.97), (-0.6, 0.1, -1.5), 0.05)
    scene = _scene(room, "room")
    colour, image = render_buffers(scene)
    off, on, _ = _compare_to_raycast(scene, image)
    nonfinite += _nonfinite_count(colour)
    if off.any():
        details.append(f"room: differs from the ray-cast reference at {_pixels(off)}")
    figure = (f"{wrong} wrong sphere pixels, room {int(off.sum())} off-edge / {int(on.sum())} "
              f"edge pixels differ, {nonfinite} NaN")
    return _result("camera inside a mesh", "expected coverage, room = ray cast, no NaN",
                   figure, wrong == 0 and not off.any() and nonfinite == 0, details)
