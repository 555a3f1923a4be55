"""Stability cases: degenerate triangles, slivers (aspect 1e6) and watertight meshes."""
import math

import numpy as np

from ...raster import scanline
from .references import (
    _edges, _nonfinite_count, _pixels, _result, _scene, _tempdir, _unlit, _write_obj,
    capture, draw_counts, drawn_alone, exact_cover, kernel_draw, render_buffers,
)


# ----------------------------------------------------------------------------- degenerate

#: Degenerate window-space triangles: zero area exactly in float64.
DEGENERATE = {
    "point": [(10.5, 7.5)] * 3,
    "repeated vertex": [(3.5, 2.5), (3.5, 2.5), (20.25, 13.5)],
    "repeated vertex, other order": [(20.25, 13.5), (3.5, 2.5), (3.5, 2.5)],
    "collinear through centres": [(0.5, 0.5), (6.5, 4.5), (30.5, 20.5)],
    "collinear, middle vertex last": [(0.5, 0.5), (30.5, 20.5), (6.5, 4.5)],
    "horizontal on a centre row": [(-4.0, 9.5), (12.5, 9.5), (40.0, 9.5)],
    "vertical on a centre column": [(7.5, -3.0), (7.5, 11.0), (7.5, 40.0)],
    "sloped 1/3 through centres": [(1.5, 0.5), (4.5, 9.5), (10.5, 27.5)],
    "collinear, huge coordinates": [(-1e9 + 0.5, -1e9 + 0.5), (0.5, 0.5), (1e9 + 0.5, 1e9 + 0.5)],
    "collinear, tiny spacing": [(12.5, 12.5), (12.5 + 2.0 ** -40, 12.5 + 2.0 ** -40),
                                (12.5 + 2.0 ** -39, 12.5 + 2.0 ** -39)],
    "repeated, on the image edge": [(0.0, 0.0), (0.0, 0.0), (40.0, 30.0)],
}


def degenerate_kernel():
    """Exactly degenerate triangles in window space drawn by the raster kernel, unlit
    and gouraud (whose setup divides by the area), with and without the depth test."""
    width, height = 40, 30
    drawn = nonfinite = 0
    bad = []
    for label, tri in DEGENERATE.items():
        xy = np.asarray(tri, dtype=np.float64)
        for gouraud in (False, True):
            for zbuf in (False, True):
                attrs = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]) \
                    if gouraud else None
                colour, depth, counts = kernel_draw(xy, [[0, 1, 2]], width, height,
                                                    attrs=attrs, zbuf=zbuf)
                n = int(np.count_nonzero(colour.any(axis=2))) + int(counts[0])
                n += int(np.count_nonzero(np.isfinite(depth))) if zbuf else 0
                bad_here = _nonfinite_count(colour)
                drawn += n
                nonfinite += bad_here
                if n or bad_here:
                    bad.append(f"{label} (gouraud={gouraud}, zbuffer={zbuf}): {n} pixels "
                               f"or depths written, {bad_here} non-finite")
    figure = f"{drawn} pixels drawn, {nonfinite} NaN/inf over {len(DEGENERATE) * 4} draws"
    return _result("degenerate triangles (kernel)",
                   "nothing drawn, no NaN in the colour buffer", figure,
                   drawn == 0 and nonfinite == 0, bad)


def degenerate_pipeline():
    """World-space degenerate faces (zero area, collinear, repeated vertices) in an OBJ
    mesh, lit flat, gouraud and phong by every light type, perspective: the rounding of
    the projection must not turn them into drawn slivers or NaN."""
    vertices = [
        (0.0, 0.0, 0.0), (0.5, 0.5, 0.0), (1.0, 1.0, 0.0),          # collinear, exact
        (0.1, 0.2, 0.3), (0.2, 0.4, 0.6), (0.3, 0.6, 0.9),          # collinear, decimal
        (-0.7, 0.3, 0.1), (-0.7, 0.3, 0.1), (0.4, -0.6, 0.2),       # repeated vertex
        (0.25, -0.25, 0.5), (0.25, -0.25, 0.5), (0.25, -0.25, 0.5),  # a point
        (-1.0, -0.9, -0.5), (0.0, 0.0, 0.0), (1.0, 0.9, 0.5),        # through the origin
        (-0.3, 0.8, 0.0), (-0.3, -0.8, 0.0), (-0.3, 0.1, 0.0),       # vertical
    ]
    faces = [(3 * k, 3 * k + 1, 3 * k + 2) for k in range(len(vertices) // 3)]
    faces += [(b, a, c) for a, b, c in faces]     # both windings
    drawn = nonfinite = 0
    details = []
    with _tempdir() as tmp:
        _write_obj(tmp / "degenerate.obj", vertices, faces)
        for mode in ("flat", "gouraud", "phong"):
            for cull in ("back", "none"):
                data = {
                    "image": {"width": 48, "height": 40, "background": [0.0, 0.0, 0.0]},
                    "camera": {"eye": [0.3, 0.2, 3.0], "target": [0.0, 0.0, 0.0],
                               "fov": 50},
                    "lights": [{"type": "ambient", "color": [0.2, 0.2, 0.2]},
                               {"type": "directional", "direction": [-1, -1, -1]},
                               {"type": "point", "position": [0.5, 0.5, 1.0]}],
                    "render": {"cull": cull},
                    "objects": [{"mesh": "degenerate.obj",
                                 "material": {"shading": mode, "specular": 0.5}}],
                }
                colour, image = render_buffers(_scene(data, "degenerate", tmp))
                n = int(np.count_nonzero(colour.any(axis=2)))
                m = _nonfinite_count(colour)
                drawn += n
                nonfinite += m
                if n or m:
                    details.append(f"{mode}, cull {cull}: {n} pixels drawn at "
                                   f"{_pixels(colour.any(axis=2))}, {m} non-finite")
    figure = f"{drawn} pixels drawn, {nonfinite} NaN/inf over 6 renders of {len(faces)} faces"
    return _result("degenerate triangles (pipeline)",
                   "nothing drawn, no NaN in the colour buffer", figure,
                   drawn == 0 and nonfinite == 0, details)


# ----------------------------------------------------------------------------- slivers

SLIVER_ASPECT = 1e6


def _slivers(rng, n, width, height):
    """``n`` random slivers of aspect SLIVER_ASPECT (longest edge over the altitude on
    it), plus hand-made ones lying on rows and columns of pixel centres and on a
    diagonal through centres, in both windings."""
    out = []
    for _ in range(n):
        c = rng.uniform([4, 4], [width - 4, height - 4])
        theta = rng.uniform(0, np.pi)
        length = rng.uniform(15, 60)
        d = np.array([math.cos(theta), math.sin(theta)])
        normal = np.array([-d[1], d[0]])
        a, b = c - 0.5 * length * d, c + 0.5 * length * d
        apex = c + rng.uniform(-0.45, 0.45) * length * d + (length / SLIVER_ASPECT) * normal
        out.append(np.array([a, b, apex]))
    w = 40.0 / SLIVER_ASPECT
    for row in (5.5, 17.5):
        out.append(np.array([[1.5, row], [41.5, row], [20.0, row + w]]))   # flat top on centres
        out.append(np.array([[1.5, row], [41.5, row], [20.0, row - w]]))   # flat bottom
    for col in (6.5, 33.5):
        out.append(np.array([[col, 0.5], [col, 40.5], [col + w, 17.0]]))   # left edge on centres
        out.append(np.array([[col, 0.5], [col, 40.5], [col - w, 17.0]]))   # right edge
    out.append(np.array([[2.5, 3.5], [40.5, 41.5], [21.5 + w, 22.5 - w]]))  # diagonal
    out.append(np.array([[2.5, 3.5], [40.5, 41.5], [21.5 - w, 22.5 + w]]))
    more = []
    for tri in out:
        more += [tri, tri[[0, 2, 1]]]
    return more


def sliver_coverage(n=120, seed=1):
    """Slivers of aspect 1e6 drawn alone by the kernel against their exact coverage."""
    width, height = 64, 48
    rng = np.random.default_rng(seed)
    tris = _slivers(rng, n, width, height)
    outside = wrong = drawn = 0
    details = []
    for k, tri in enumerate(tris):
        mask = next(drawn_alone(tri, [[0, 1, 2]], width, height))
        ref = exact_cover(tri, width, height)
        closed = exact_cover(tri, width, height, closed=True)
        drawn += int(mask.sum())
        out_here = int((mask & ~closed).sum())
        wrong_here = int((mask != ref).sum())
        outside += out_here
        wrong += wrong_here
        if wrong_here and len(details) < 6:
            details.append(f"sliver {k} {tri.tolist()}: drawn != exact top-left cover at "
                           f"{_pixels(mask != ref)} ({out_here} outside the closed cover)")
    figure = (f"{outside} pixels outside, {wrong} differing from exact cover; "
              f"{len(tris)} slivers, {drawn} pixels")
    return _result("slivers, aspect 1e6", "drawn = exact top-left cover, nothing outside",
                   figure, outside == 0 and wrong == 0, details)


def _fan(apex, rim_start, rim_end, n):
    """A fan of n slivers from ``apex`` to n + 1 points evenly spaced from rim_start to
    rim_end (the rim is a row or a column: its points are exactly collinear)."""
    apex = np.asarray(apex, dtype=np.float64)
    t = np.linspace(0.0, 1.0, n + 1)
    rim = np.asarray(rim_start) + t[:, None] * (np.asarray(rim_end) - np.asarray(rim_start))
    if rim_start[1] == rim_end[1]:
        rim[:, 1] = rim_start[1]
    else:
        rim[:, 0] = rim_start[0]
    xy = np.vstack([apex, rim])
    tris = np.array([[0, 1 + k, 2 + k] for k in range(n)], dtype=np.int32)
    return xy, tris


#: Fans of aspect-1e6 slivers: (label, apex, rim start, rim end, slivers). Far apexes
#: with rims on a row or column of pixel centres (the rim a flat top, flat bottom, left
#: or right edge of the union), and apexes on a pixel centre with far rims.
SLIVER_FANS = (
    ("apex far above, rim on row 40.5", (31.7, -2000.0), (-3.0, 40.5), (67.0, 40.5), 35000),
    ("apex far below, rim on row 7.5", (30.2, 2050.0), (-3.0, 7.5), (67.0, 7.5), 35000),
    ("apex far left, rim on column 50.5", (-2000.0, 20.3), (50.5, -3.0), (50.5, 51.0), 27000),
    ("apex far right, rim on column 9.5", (2100.0, 27.9), (9.5, -3.0), (9.5, 51.0), 27000),
    ("apex on centre (32.5, 24.5), wedge up", (32.5, 24.5), (-967.5, -1e4), (1032.5, -1e4),
     200000),
    ("apex on centre (32.5, 24.5), wedge right", (32.5, 24.5), (1e4, -975.5), (1e4, 1024.5),
     200000),
)


def sliver_fans():
    """Each fan drawn in one kernel call (unlit, painter's): the pixels drawn must be the
    union's exact cover and the fragments as many (so none drawn twice)."""
    width, height = 64, 48
    cracks = doubles = outside = covered = slivers = 0
    details = []
    for label, apex, r0, r1, n in SLIVER_FANS:
        xy, tris = _fan(apex, r0, r1, n)
        colour, _, counts = kernel_draw(xy, tris, width, height)
        drawn = colour[..., 0] != 0.0
        union = exact_cover([xy[0], xy[1], xy[-1]], width, height)
        crack = int((union & ~drawn).sum())
        out = int((drawn & ~union).sum())
        double = int(counts[scanline.COUNT_FRAGMENTS]) - int(drawn.sum())
        cracks += crack
        outside += out
        doubles += double
        covered += int(union.sum())
        slivers += n
        if crack or out or double:
            details.append(f"{label}: {crack} cracks at {_pixels(union & ~drawn)}, {out} "
                           f"outside at {_pixels(drawn & ~union)}, {double} extra fragments")
    figure = (f"{cracks} cracks, {doubles} extra draws, {outside} outside; "
              f"{slivers} slivers over {covered} pixels")
    return _result("sliver fans, aspect 1e6", "a fan covers its union exactly once", figure,
                   cracks == 0 and doubles == 0 and outside == 0, details)


# ----------------------------------------------------------------------------- watertight


def _directions(rng, n):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _mesh_view(primitive, direction, cull, distance, size=64):
    up = [0.0, 1.0, 0.0] if abs(direction[1]) < 0.9 else [1.0, 0.0, 0.0]
    data = {
        "image": {"width": size, "height": size},
        "camera": {"eye": list(map(float, distance * direction)),
                   "target": [0.0, 0.0, 0.0], "up": up, "fov": 50},
        "render": {"cull": cull, "visibility": "painter"},
        "objects": [{"primitive": primitive, "material": _unlit((1, 1, 1))}],
    }
    return capture(_scene(data, "watertight"))


def _silhouette(g):
    """Pixel centres inside the closed cover of some projected triangle (float64), and
    those within 1e-6 pixels of an edge of one (ambiguous, not judged)."""
    w, h = g.width, g.height
    px, py = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    inside = np.zeros((h, w), bool)
    near = np.zeros((h, w), bool)
    for tri in g.tris:
        p = g.screen[tri, :2]
        (x0, y0), (x1, y1), (x2, y2) = p
        area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
        if area == 0:
            continue
        s = 1.0 if area > 0 else -1.0
        here = np.ones((h, w), bool)
        close = np.zeros((h, w), bool)
        for (ax, ay), (bx, by) in _edges(p):
            d = s * ((bx - ax) * (py - ay) - (by - ay) * (px - ax)) / math.hypot(bx - ax,
                                                                                  by - ay)
            here &= d >= -1e-6
            close |= np.abs(d) < 1e-6
        inside |= here
        near |= here & close
    return inside, near


def _watertight(primitive, views, seed, convex, distance):
    rng = np.random.default_rng(seed)
    bad_pixels = judged = 0
    details = []
    for direction in _directions(rng, views):
        counts = {}
        for cull in ("back", "front", "none"):
            g = _mesh_view(primitive, direction, cull, distance)
            counts[cull] = draw_counts(g.screen, g.tris, g.width, g.height)
            if cull == "none":
                silhouette, ambiguous = _silhouette(g)
        front, back, both = counts["back"], counts["front"], counts["none"]
        judge = ~ambiguous
        ok = (both == front + back) & ((front > 0) == silhouette)
        if convex:
            ok &= np.where(silhouette, (front == 1) & (back == 1), (front == 0) & (back == 0))
        else:
            ok &= (front == back) & ((front >= 1) == silhouette)
        bad = judge & ~ok
        bad_pixels += int(bad.sum())
        judged += int((judge & silhouette).sum())
        if bad.any() and len(details) < 6:
            r, c = _pixels(bad, 1)[0]
            details.append(f"view from {np.round(direction, 4).tolist()}: {int(bad.sum())} "
                           f"bad pixels, first ({r}, {c}): front {front[r, c]}, back "
                           f"{back[r, c]}, none {both[r, c]}, in silhouette {silhouette[r, c]}")
    return bad_pixels, judged, details


def watertight_sphere(views=5, seed=3):
    """A UV sphere seen from random directions, every triangle drawn alone by the
    kernel: each pixel of the silhouette (the float64 union of the projected triangles)
    is drawn by exactly one triangle with cull back, one with cull front and two with
    cull none; no pixel outside it is drawn."""
    bad, judged, details = _watertight({"type": "sphere", "segments": 24, "rings": 12},
                                       views, seed, True, 3.0)
    figure = f"{bad} bad pixels; {views} views, {judged} silhouette pixels"
    return _result("watertight sphere, random views",
                   "silhouette: 1 front draw (cull back), 2 draws (cull none)", figure,
                   bad == 0, details)


def watertight_torus(views=5, seed=4):
    """A torus seen from random directions: a ray may enter it twice, so the property
    is that every silhouette pixel is drawn as often by front faces (cull back) as by
    back faces (cull front), at least once, and cull none draws the sum."""
    bad, judged, details = _watertight({"type": "torus", "minor_radius": 0.35,
                                        "segments": 32, "rings": 16}, views, seed, False, 3.6)
    figure = f"{bad} bad pixels; {views} views, {judged} silhouette pixels"
    return _result("watertight torus, random views",
                   "silhouette: front draws = back draws >= 1, none = sum", figure,
                   bad == 0, details)
