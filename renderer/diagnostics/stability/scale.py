"""Stability cases: huge and tiny triangles, and a world scaled by 1e7 and 1e-7."""
import math

import numpy as np

from ... import transforms
from .references import (
    _nonfinite_count, _pixels, _result, _scene, _tempdir, _unlit, _write_obj, draw_counts,
    drawn_alone, exact_cover, kernel_draw, render_buffers,
)


# ----------------------------------------------------------------------------- scale


def _huge_triangles(rng, n, width, height):
    """Window-space triangles with vertices about 1e9 pixels away whose edges cross the
    image: wedges from a far apex through two on-screen points, plus hand-made ones
    with edges through rows, columns and diagonals of pixel centres."""
    out = [
        np.array([[-1e9, -1e9], [3e9, -1e9], [-1e9, 3e9]]),                     # covers all
        np.array([[-1e9 + 0.5, 10.5], [1e9 + 0.5, 10.5], [0.5, 1e9]]),          # flat top on row
        np.array([[-1e9 + 0.5, 30.5], [0.5, -1e9], [1e9 + 0.5, 30.5]]),         # flat bottom
        np.array([[20.5, -1e9], [20.5, 1e9], [1e9, 3.0]]),          # left edge on a column
        np.array([[0.5 - 1e9, 0.5 - 1e9], [0.5 + 1e9, 0.5 + 1e9], [-1e9, 1e9]]),  # diagonal
    ]
    for _ in range(n):
        p1 = rng.uniform([0, 0], [width, height])
        p2 = rng.uniform([0, 0], [width, height])
        theta = rng.uniform(0, 2 * np.pi)
        apex = 0.5 * (p1 + p2) + rng.uniform(3e8, 1e9) * np.array([math.cos(theta),
                                                                   math.sin(theta)])
        out.append(np.array([apex, 2 * p1 - apex, 2 * p2 - apex]))
    more = []
    for tri in out:
        more += [tri, tri[[0, 2, 1]]]
    return more


def huge_triangles_kernel(n=20, seed=11):
    """Triangles with vertices at 1e9 pixels through the kernel (its scissor), against
    their exact coverage; gouraud with one colour at every vertex gives that colour."""
    width, height = 64, 48
    rng = np.random.default_rng(seed)
    tris = _huge_triangles(rng, n, width, height)
    wrong = pixels = off_colour = 0
    details = []
    rgb = np.array([0.25, 0.5, 0.75])
    for tri in tris:
        drawn = next(drawn_alone(tri, [[0, 1, 2]], width, height))
        ref = exact_cover(tri, width, height)
        bad = int((drawn != ref).sum())
        wrong += bad
        pixels += int(ref.sum())
        colour, _, _ = kernel_draw(tri, [[0, 1, 2]], width, height,
                                   attrs=np.tile(rgb, (3, 1)))
        shown = colour[ref]
        off_colour += int((~np.isfinite(shown) | (np.abs(shown - rgb) > 1e-7)).any(axis=1).sum())
        if bad and len(details) < 6:
            details.append(f"triangle {tri.tolist()}: drawn != exact cover at "
                           f"{_pixels(drawn != ref)}")
    figure = f"{wrong} pixels differ, {off_colour} off colour; {len(tris)} triangles, {pixels} px"
    return _result("huge triangles (1e9 px), kernel", "drawn = exact cover, colour exact",
                   figure, wrong == 0 and off_colour == 0, details)


def _project(scene, points):
    """Window coordinates (float64) of world points, as the pipeline maps them."""
    cam = scene.camera
    w, h = scene.image.width, scene.image.height
    m = transforms.projection_matrix(cam, w / h) @ transforms.look_at(cam.eye, cam.target,
                                                                      cam.up)
    c = np.c_[np.asarray(points, dtype=np.float64), np.ones(len(points))] @ m.T
    return np.c_[(c[:, 0] / c[:, 3] + 1.0) * 0.5 * w, (1.0 - c[:, 1] / c[:, 3]) * 0.5 * h]


def _near_line(a, b, width, height, margin):
    px, py = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    d = b - a
    return np.abs(d[0] * (py - a[1]) - d[1] * (px - a[0])) / np.hypot(*d) < margin


def huge_triangles_pipeline():
    """World triangles whose vertices land about 1e9 pixels off screen (clipped at the
    guard band) against the well-scaled quads covering the same band of the screen:
    the same image, but for pixel centres within 1e-4 pixels of an edge."""
    camera = {"eye": [0.0, 0.0, 5.0], "target": [0.0, 0.0, 0.0], "fov": 60}
    bands_ = (((-1e8, 0.05), (0.3, 0.41), (-0.2, -0.37)),      # a band across the screen
              ((0.07, 1.2e8), (-0.45, 0.3), (0.62, -0.2)),     # a band down the screen
              ((-9e7, -8e7), (1.1, -0.9), (-0.8, 1.0)))        # a diagonal one
    differ = ambiguous = covered = 0
    details = []
    with _tempdir() as tmp:
        for k, (apex, p1, p2) in enumerate(bands_):
            a, p1, p2 = (np.array([x, y, 0.0]) for x, y in (apex, p1, p2))
            b, c = 2 * p1 - a, 2 * p2 - a
            # The same two lines, cut at |x| or |y| = 6 (just off screen), as two triangles.
            axis = 0 if abs(a[0]) > abs(a[1]) else 1

            def on(p, q, at):
                return p + (at - p[axis]) / (q[axis] - p[axis]) * (q - p)

            l1, r1, l2, r2 = on(a, b, -6.0), on(a, b, 6.0), on(a, c, -6.0), on(a, c, 6.0)
            _write_obj(tmp / f"huge{k}.obj", [a, b, c], [(0, 1, 2)])
            _write_obj(tmp / f"small{k}.obj", [l1, r1, r2, l2], [(0, 1, 2), (0, 2, 3)])
            images = []
            for mesh in (f"huge{k}.obj", f"small{k}.obj"):
                data = {"image": {"width": 64, "height": 48}, "camera": camera,
                        "render": {"cull": "none"},
                        "objects": [{"mesh": mesh, "material": _unlit((1, 1, 1))}]}
                scene = _scene(data, "huge", tmp)
                colour, image = render_buffers(scene)
                images.append(image)
            screen = _project(scene, [a, b, c])
            unsure = (_near_line(screen[0], screen[1], 64, 48, 1e-4)
                      | _near_line(screen[0], screen[2], 64, 48, 1e-4))
            bad = np.any(images[0] != images[1], axis=2)
            differ += int((bad & ~unsure).sum())
            ambiguous += int(unsure.sum())
            covered += int((images[1].max(axis=2) > 0).sum())
            if (bad & ~unsure).any():
                details.append(f"band {k} (apex {apex}): differs from the well-scaled quads "
                               f"at {_pixels(bad & ~unsure)}")
    figure = (f"{differ} pixels differ ({ambiguous} ambiguous excluded); 3 bands, "
              f"{covered} px covered")
    return _result("huge triangles (1e9 px), pipeline", "same image as the well-scaled quads",
                   figure, differ == 0, details)


def _rosette(centre, radius, n=6, phase=0.3):
    angles = phase + 2 * np.pi * np.arange(n) / n
    rim = np.asarray(centre) + radius * np.c_[np.cos(angles), np.sin(angles)]
    xy = np.vstack([centre, rim])
    tris = np.array([[0, 1 + k, 1 + (k + 1) % n] for k in range(n)])
    return xy, tris


TINY = 1e-6


def tiny_triangles():
    """Triangles 1e-6 pixels across: alone, against their exact coverage (a tiny
    triangle around a pixel centre covers it); closed rosettes of them around a point,
    drawing the same pixels as the well-scaled rosette (radius 0.3) around it; and a
    sphere 1e-6 pixels across through the pipeline, drawing the same image as one 0.3
    pixels across."""
    width, height = 64, 48
    details = []
    wrong = 0
    singles = [
        np.array([[40.5 - TINY, 20.5 - TINY / 2], [40.5 + TINY, 20.5 - TINY / 2],
                  [40.5, 20.5 + TINY]]),
        np.array([[12.5 - TINY / 2, 30.5 - TINY / 3], [12.5 + TINY / 2, 30.5 - TINY / 3],
                  [12.5, 30.5 + 2 * TINY / 3]]),
        np.array([[5.5, 5.5], [5.5 + TINY, 5.5], [5.5, 5.5 + TINY]]),      # vertex on a centre
        np.array([[33.3, 9.7], [33.3 + TINY, 9.7], [33.3, 9.7 + TINY]]),   # no centre inside
    ]
    for tri in singles:
        for t in (tri, tri[[0, 2, 1]]):
            drawn = next(drawn_alone(t, [[0, 1, 2]], width, height))
            ref = exact_cover(t, width, height)
            if (drawn != ref).any():
                wrong += int((drawn != ref).sum())
                details.append(f"triangle {t.tolist()}: exact cover {_pixels(ref)}, drawn "
                               f"{_pixels(drawn)}")
    centres = [(10.5, 7.5), (20.5 + 3e-7, 11.5 - 2e-7), (30.3, 15.8), (50.5, 40.5)]
    for centre in centres:
        counts = []
        for radius in (TINY, 0.3):
            xy, tris = _rosette(centre, radius)
            counts.append(draw_counts(xy, tris, width, height))
        if not np.array_equal(counts[0], counts[1]):
            wrong += int((counts[0] != counts[1]).sum())
            details.append(f"rosette at {centre}: radius 1e-6 draws {_pixels(counts[0] > 0)} "
                           f"(max {counts[0].max()}), radius 0.3 draws {_pixels(counts[1] > 0)}")
    # A sphere through the pipeline, its centre on the ray of pixel centre (31.5, 23.5).
    per_unit = 47 / (2 * 5 * math.tan(math.radians(30)))
    for rotate in ([0.0, 0.0, 0.0], [17.0, 23.0, 5.0]):
        images = []
        for pixels_across in (TINY, 0.3):
            data = {"image": {"width": 63, "height": 47},
                    "camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "fov": 60},
                    "objects": [{"primitive": {"type": "sphere",
                                               "radius": pixels_across / 2 / per_unit},
                                 "transform": {"rotate": rotate},
                                 "material": _unlit((1, 1, 1))}]}
            images.append(render_buffers(_scene(data, "tiny_sphere"))[1])
        if not np.array_equal(images[0], images[1]):
            wrong += int(np.any(images[0] != images[1], axis=2).sum())
            details.append(f"sphere (rotate {rotate}): 1e-6 px across draws "
                           f"{_pixels(images[0].max(axis=2) > 0)}, 0.3 px across draws "
                           f"{_pixels(images[1].max(axis=2) > 0)}")
    figure = f"{wrong} pixels differ; {len(singles) * 2} triangles, 4 rosettes, 2 spheres"
    return _result("tiny triangles (1e-6 px)", "exact cover; same image as well-scaled",
                   figure, wrong == 0, details)


def _world_scene(k, offset=0.0):
    """A lit scene (phong, gouraud, flat; ambient, directional and point lights) with
    every length multiplied by k and then moved by ``offset`` along x."""
    o = np.array([offset, 0.0, 0.0])

    def at(p):
        return list(map(float, k * np.asarray(p, dtype=np.float64) + o))

    def obj(primitive, translate, scale, material, rotate=(0, 0, 0)):
        return {"primitive": primitive, "material": material,
                "transform": {"translate": at(translate), "rotate": list(rotate),
                              "scale": [k * s for s in scale]}}

    return {
        "image": {"width": 64, "height": 48},
        "camera": {"eye": at([2.5, 1.8, 4.2]), "target": at([0.0, 0.2, 0.0]), "fov": 50,
                   "near": 0.1 * k, "far": 50.0 * k},
        "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
                   {"type": "directional", "direction": [-1.0, -2.0, -1.5],
                    "color": [0.6, 0.6, 0.6]},
                   {"type": "point", "position": at([2.0, 3.0, 2.0]),
                    "color": [0.8, 0.8, 0.8], "attenuation": [1.0, 0.0, 0.0]}],
        "objects": [
            obj({"type": "sphere"}, [0, 0.2, 0], [1, 1, 1],
                {"shading": "phong", "specular": 0.5, "shininess": 40}),
            obj({"type": "box"}, [-1.5, -0.3, 0.5], [0.8, 0.8, 0.8],
                {"shading": "gouraud", "diffuse": [0.9, 0.4, 0.2], "specular": 0.3}),
            obj({"type": "plane", "size": 6.0}, [0, -0.8, 0], [1, 1, 1],
                {"shading": "flat", "diffuse": [0.3, 0.7, 0.3]}),
            obj({"type": "torus"}, [1.5, -0.2, -0.5], [0.7, 0.7, 0.7],
                {"shading": "phong", "diffuse": [0.2, 0.4, 0.9], "specular": 0.8}, (60, 0, 20)),
        ],
    }


#: Tolerance of the world-scale comparison: 8-bit levels per channel, and the fraction
#: of pixels allowed to differ at all (pixels whose centre lies on an edge to rounding).
WORLD_SCALE_LEVELS = 1
WORLD_SCALE_FRACTION = 0.002


def world_scale():
    """The same scene with every length (objects, camera, near/far, lights) times 1e7
    and 1e-7, and moved 1e7 along x, against the scene at scale 1."""
    _, base = render_buffers(_scene(_world_scene(1.0), "world"))
    details = []
    worst_level, worst_fraction = 0, 0.0
    nonfinite = 0
    for label, k, offset in (("x 1e7", 1e7, 0.0), ("x 1e-7", 1e-7, 0.0),
                             ("moved 1e7", 1.0, 1e7)):
        colour, image = render_buffers(_scene(_world_scene(k, offset), "world"))
        nonfinite += _nonfinite_count(colour)
        diff = np.abs(image.astype(int) - base.astype(int))
        level = int(diff.max())
        fraction = float(np.any(diff > 0, axis=2).mean())
        worst_level = max(worst_level, level)
        worst_fraction = max(worst_fraction, fraction)
        over = np.any(diff > WORLD_SCALE_LEVELS, axis=2)
        details.append(f"{label}: max difference {level} levels, {fraction:.4%} of pixels "
                       f"differ, {int(over.sum())} over {WORLD_SCALE_LEVELS} at {_pixels(over)}")
    passed = (worst_level <= WORLD_SCALE_LEVELS and worst_fraction <= WORLD_SCALE_FRACTION
              and nonfinite == 0)
    figure = (f"max {worst_level} levels, {worst_fraction:.3%} px differ, {nonfinite} NaN "
              f"(allowed {WORLD_SCALE_LEVELS}, {WORLD_SCALE_FRACTION:.1%})")
    return _result("world scale 1e7, 1e-7, offset 1e7", "same image as scale 1", figure,
                   passed, details)
