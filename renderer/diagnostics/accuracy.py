"""Error against run time: how much accuracy each quality knob buys per millisecond.

For a scene, every setting that trades quality for time is rendered as overrides of the
scene (one knob at a time, the other knobs as the scene sets them):

- ``render.samples`` 1, 2, 3, 4, 8 (ordered supersampling, box-filtered);
- ``filter`` nearest, bilinear, trilinear of every material's image ``texture``
  (skipped when the scene has no image texture);
- ``render.perspective_correct`` true and false;
- ``shading`` phong_map against phong for every phong (or phong_map) material
  (skipped when the scene has none);
- precision: not a knob, reported, not rendered: the kernels compute in float64 and
  store float32 samples (the stability case ``precision_samples`` compares float64 ones).

Each setting gets the median time of ``frames`` warm renders (after one that compiles;
settings that render the same configuration, such as the scene's own sample count under
every knob, are rendered and timed once, and the timing goes in rounds over all of them,
see :func:`measure`) and its error against a reference: the scene at ``reference_samples`` samples with the
best settings (trilinear, perspective-correct, phong), or, where one exists, an analytic
image (:func:`analytic_reference`): the exact pixel coverage of an unlit plane; the
exact box-filtered image of an unlit plane with an image texture (its texels as
piecewise-constant cells, integrated through the perspective mapping:
:func:`textured_plane_image`); or the closed-form image of a Lambertian sphere under an
orthographic camera. With an analytic reference the supersampled reference is measured
against it too (knob ``reference``).

Errors are on the 0-255 scale of the 8-bit images: RMSE over all channels, PSNR, the
maximum channel difference and the fraction of pixels with a channel off by more than
2/255 (``images.compare`` with tolerance 2).
"""
import csv
import json
import math
import os
import statistics
import textwrap
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from .. import images, textures, transforms, variants
from ..kinds import TEXTURE_FILTERS
from ..pipeline import render
from ..tolerances import EXACT_GEOMETRY_RTOL

SAMPLES = (1, 2, 3, 4, 8)
FILTERS = tuple(TEXTURE_FILTERS)
SHADINGS = ("phong_map", "phong")
BUDGETS = (1, 2, 4, 8)
#: Pixels with a channel off by more than this (of 255) count in ``over``.
TOLERANCE = 2
#: Points per pixel side at which an analytic sphere is averaged for a box-filtered pixel.
ANALYTIC_SUBSAMPLES = 16
PRECISION_NOTE = ("not a knob: float64 arithmetic, float32 samples "
                  "(scanline stability compares float64 samples)")
TEXTURED_LABEL = "analytic: textured plane (texels box-filtered exactly)"


@dataclass
class Row:
    """One measured setting (or a knob that is reported but not measured: ``note``)."""

    scene: str
    knob: str
    setting: str
    time_ms: float | None = None
    rmse: float | None = None
    psnr: float | None = None
    max_error: int | None = None
    over: float | None = None       # fraction of pixels off by more than TOLERANCE/255
    reference: str = ""             # "supersampled xS" or "analytic: ..."
    overrides: list = field(default_factory=list)
    note: str = ""

    @property
    def measured(self):
        return self.time_ms is not None and self.rmse is not None


# ----------------------------------------------------------------------------- knobs


def _texture_override(scene, filter_name):
    """Overrides that set the filter of every material's image ``texture``."""
    out, seen = [], set()
    for index, obj in enumerate(scene.objects):
        m = obj.material
        t = getattr(m, "texture", None)
        if t is None or variants.is_procedural(t):
            continue
        prefix = f"materials.{m.name}" if m.name is not None else f"objects[{index}].material"
        if prefix in seen:
            continue
        seen.add(prefix)
        key = m._given_as.get("texture", "texture")
        # The whole mapping, so the short form (a path) and `diffuse: path` work too; the
        # image path relative to the scene's folder, as the scene names it.
        image = os.path.relpath(t.image, scene.base_dir).replace(os.sep, "/")
        value = {"image": image, "filter": filter_name, "wrap": t.wrap,
                 "scale": [float(x) for x in t.scale]}
        out.append(f"{prefix}.{key}={json.dumps(value)}")
    return out


def _shading_override(scene, shading):
    out, seen = [], set()
    for index, obj in enumerate(scene.objects):
        m = obj.material
        if m.shading not in SHADINGS:
            continue
        prefix = f"materials.{m.name}" if m.name is not None else f"objects[{index}].material"
        if prefix not in seen:
            seen.add(prefix)
            out.append(f"{prefix}.shading={shading}")
    return out


def knobs(scene):
    """The knobs of a scene: a list of (knob, [(setting, overrides)]), and notes:
    a list of (knob, text) for knobs reported but not rendered."""
    out = [("samples", [(str(s), [f"render.samples={s}"]) for s in SAMPLES])]
    notes = []
    if _texture_override(scene, "nearest"):
        out.append(("filter", [(f, _texture_override(scene, f)) for f in FILTERS]))
    else:
        notes.append(("filter", "skipped (no image texture)"))
    out.append(("perspective_correct",
                [(v, [f"render.perspective_correct={v}"]) for v in ("true", "false")]))
    if _shading_override(scene, "phong"):
        out.append(("shading", [(s, _shading_override(scene, s)) for s in SHADINGS]))
    else:
        notes.append(("shading", "skipped (no phong material)"))
    notes.append(("precision", PRECISION_NOTE))
    return out, notes


def reference_overrides(scene, samples):
    """The converged reference: ``samples`` samples, trilinear, perspective-correct, phong."""
    return ([f"render.samples={samples}", "render.perspective_correct=true"]
            + _texture_override(scene, "trilinear") + _shading_override(scene, "phong"))


# --------------------------------------------------------------------------- metrics


def errors(reference, image):
    """(RMSE, PSNR, max, fraction over TOLERANCE) of uint8 ``image`` against ``reference``."""
    d = images.compare(reference, image, tolerance=TOLERANCE)
    diff = reference.astype(np.float64) - image.astype(np.float64)
    rmse = float(np.sqrt(np.mean(diff * diff))) if diff.size else 0.0
    return rmse, d.psnr, d.max_abs, d.fraction


def timed(scene, frames, threads=None):
    """(median seconds of ``frames`` warm renders, image); one render first compiles."""
    image = render(scene, threads=threads)
    times = []
    for _ in range(max(1, frames)):
        t0 = time.perf_counter()
        image = render(scene, threads=threads)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), image


# ------------------------------------------------------------------ analytic references


def clip_polygon(poly, x0, y0, x1, y1):
    """Sutherland-Hodgman: the convex-or-not polygon (N, 2) clipped to a rectangle."""
    pts = [tuple(p) for p in poly]
    for axis, bound, keep_low in ((0, x0, False), (0, x1, True), (1, y0, False),
                                  (1, y1, True)):
        if not pts:
            break

        def inside(p):
            return p[axis] <= bound if keep_low else p[axis] >= bound

        out = []
        for k in range(len(pts)):
            cur, prev = pts[k], pts[k - 1]
            cin, pin = inside(cur), inside(prev)
            if cin != pin:
                t = (bound - prev[axis]) / (cur[axis] - prev[axis])
                out.append((prev[0] + t * (cur[0] - prev[0]), prev[1] + t * (cur[1] - prev[1])))
            if cin:
                out.append(cur)
        pts = out
    return np.array(pts, dtype=np.float64).reshape(-1, 2)


def polygon_area(poly):
    """Signed area (shoelace) of a polygon (N, 2): positive counter-clockwise in x-right,
    y-up axes."""
    if len(poly) < 3:
        return 0.0
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def convex_hull(points):
    """Counter-clockwise convex hull (Andrew's monotone chain) of (N, 2) points."""
    pts = sorted(set(map(tuple, np.asarray(points, dtype=np.float64))))
    if len(pts) <= 2:
        return np.array(pts).reshape(-1, 2)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def pixel_coverage(poly, width, height):
    """Exact fraction of each pixel square [i, i+1] x [j, j+1] inside the convex polygon
    ``poly`` (N, 2) in pixel units: (height, width) float64.

    Pixels whose four corners are all inside are 1; pixels separated from the polygon by
    one of its edges or by its bounding box are 0; the rest (the boundary) are clipped
    with Sutherland-Hodgman and measured.
    """
    cov = np.zeros((height, width))
    poly = np.asarray(poly, dtype=np.float64)
    if len(poly) < 3 or abs(polygon_area(poly)) == 0.0:
        return cov
    if polygon_area(poly) < 0:
        poly = poly[::-1]
    lo = np.maximum(np.floor(poly.min(axis=0)).astype(int), 0)
    hi = np.minimum(np.ceil(poly.max(axis=0)).astype(int), [width, height])
    if hi[0] <= lo[0] or hi[1] <= lo[1]:
        return cov
    ii, jj = np.meshgrid(np.arange(lo[0], hi[0]), np.arange(lo[1], hi[1]))
    corners = [(ii, jj), (ii + 1, jj), (ii, jj + 1), (ii + 1, jj + 1)]
    all_in = np.ones(ii.shape, bool)
    outside = np.zeros(ii.shape, bool)
    for k in range(len(poly)):
        a, b = poly[k], poly[(k + 1) % len(poly)]
        sides = [(b[0] - a[0]) * (cy - a[1]) - (b[1] - a[1]) * (cx - a[0]) for cx, cy in corners]
        all_in &= np.all([s >= 0 for s in sides], axis=0)
        outside |= np.all([s <= 0 for s in sides], axis=0)
    block = np.where(all_in, 1.0, 0.0)
    for j, i in zip(*np.nonzero(~all_in & ~outside)):
        x, y = ii[j, i], jj[j, i]
        block[j, i] = abs(polygon_area(clip_polygon(poly, x, y, x + 1, y + 1)))
    cov[lo[1]:hi[1], lo[0]:hi[0]] = block
    return cov


def _screen(scene, points):
    """World points (N, 3) to pixel coordinates (N, 2) and clip w (N,), as the pipeline."""
    cam = scene.camera
    width, height = scene.image.width, scene.image.height
    view = transforms.look_at(cam.eye, cam.target, cam.up)
    proj = transforms.projection_matrix(cam, width / height)
    h = np.c_[points, np.ones(len(points))] @ (proj @ view).T
    w = h[:, 3]
    x = (h[:, 0] / w + 1.0) * 0.5 * width
    y = (1.0 - h[:, 1] / w) * 0.5 * height
    return np.c_[x, y], w, h[:, 2] / w


def _world(obj):
    t = obj.transform
    model = transforms.model_matrix(t.translate, t.rotate, t.scale)
    p = np.asarray(obj.mesh.positions, dtype=np.float64)
    return (np.c_[p, np.ones(len(p))] @ model.T)[:, :3], model


def _has_maps(material):
    return any(getattr(material, k, None) is not None
               for k in ("texture", "specular_map", "normal_map", "bump_map", "matcap"))


def _analytic_plane(scene):
    """Coverage image of one unlit, untextured plane, or None when the scene is not one."""
    if len(scene.objects) != 1:
        return None
    obj = scene.objects[0]
    (mode, colour), = variants.effective_modes(scene)
    if obj.primitive is None or obj.primitive[0] != "plane" or mode != "unlit" \
            or _has_maps(obj.material):
        return None
    colour = obj.material.diffuse if colour is None else colour
    world, _ = _world(obj)
    xy, w, z = _screen(scene, world)
    if np.any(w <= 0) or np.any(np.abs(z) > 1):
        return None   # partly behind the camera or clipped by near/far: not handled
    # Facing: the first face's winding on screen (y down: clockwise on screen is CCW in NDC).
    f = obj.mesh.faces[0]
    front = polygon_area(xy[f] * [1, -1]) > 0
    if obj.inside_out:
        front = not front
    cull = scene.render.cull
    hull = convex_hull(xy)
    if (cull == "back" and not front) or (cull == "front" and front):
        hull = hull[:0]
    cov = pixel_coverage(hull, scene.image.width, scene.image.height)[..., None]
    bg = np.asarray(scene.image.background, dtype=np.float64)
    return bg * (1.0 - cov) + np.asarray(colour, dtype=np.float64) * cov, "analytic: plane coverage"


def sphere_image(scene, subsamples=1):
    """Closed-form image (H, W, 3) float64 of a Lambertian sphere scene, averaged over
    ``subsamples`` x ``subsamples`` ordered points per pixel (1: the pixel centres), each
    point clamped to [0, 1] as the renderer clamps samples; None when the scene is not
    one diffuse sphere under an orthographic camera with ambient and one directional
    light (no point lights, no specular, no maps, uniform scale)."""
    if len(scene.objects) != 1 or scene.camera.projection != "orthographic":
        return None
    obj = scene.objects[0]
    m = obj.material
    kinds = [light.type for light in scene.lights]
    scale = np.asarray(obj.transform.scale, dtype=np.float64)
    if (obj.primitive is None or obj.primitive[0] != "sphere" or obj.inside_out
            or m.shading not in ("phong", "gouraud", "phong_map") or _has_maps(m)
            or np.max(m.specular) > 0 or kinds.count("directional") != 1
            or "point" in kinds or not np.allclose(np.abs(scale), abs(scale[0]))):
        return None
    ambient = sum((l.color for l in scene.lights if l.type == "ambient"), np.zeros(3))
    light = next(l for l in scene.lights if l.type == "directional")
    L = -np.asarray(light.direction, dtype=np.float64)
    L /= np.linalg.norm(L)
    centre = np.asarray(obj.transform.translate, dtype=np.float64)
    radius = obj.primitive[1]["radius"] * abs(scale[0])
    cam = scene.camera
    width, height = scene.image.width, scene.image.height
    view = transforms.look_at(cam.eye, cam.target, cam.up)
    proj = transforms.projection_matrix(cam, width / height)
    inv = np.linalg.inv(proj @ view)
    s = int(subsamples)
    xs = (np.arange(width * s) + 0.5) / (width * s) * 2.0 - 1.0
    ys = 1.0 - (np.arange(height * s) + 0.5) / (height * s) * 2.0
    X, Y = np.meshgrid(xs, ys)

    def unproject(zndc):
        p = np.stack([X, Y, np.full_like(X, zndc), np.ones_like(X)], -1) @ inv.T
        return p[..., :3] / p[..., 3:]

    o = unproject(-1.0)
    d = unproject(1.0) - o
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    oc = o - centre
    b = np.sum(oc * d, -1)
    disc = b * b - (np.sum(oc * oc, -1) - radius * radius)
    hit = disc >= 0
    t = -b - np.sqrt(np.where(hit, disc, 0.0))
    n = (o + t[..., None] * d - centre) / radius
    ndl = np.maximum(n @ L, 0.0)
    lit = ambient * m.ambient + light.color * m.diffuse * ndl[..., None]
    bg = np.asarray(scene.image.background, dtype=np.float64)
    img = np.clip(np.where(hit[..., None], lit, bg), 0.0, 1.0)
    return img.reshape(height, s, width, s, 3).mean(axis=(1, 3))


# ------------------------------------------------------------- the textured plane
#
# The ideal image of one unlit plane with an image texture (textured_plane_image).
#
# The signal: the texture as nearest filtering reads it, piecewise-constant texels. In
# the texel lattice s = su W u, t = sv H v (W x H texels at level 0, su, sv the
# texture's scale, (u, v) the plane's texture coordinates) the cell [i, i + 1) x
# [j, j + 1) has the colour of texel (wrap(i), wrap(j)) times the material colour,
# clamped to [0, 1] (renderer/textures.py's texel centres, v up, wrap rules). Not the
# bilinear reconstruction: a checker's ideal has sharp edges, and so bilinear and
# trilinear filtering, which blur them over a texel where the texture is magnified,
# are charged for it.
#
# The pixel: the box filter of that signal over the pixel square [x, x + 1] x [y, y + 1],
# through the exact perspective mapping, and the background where the plane does not
# cover the square (its edges blended by coverage, as _analytic_plane does). Screen to
# lattice is a homography (the plane's (u, v) are affine in its world position), so the
# preimage of a lattice line is a screen line and of a cell a convex quadrilateral; the
# value is sum over cells of colour x area(square and cell preimage), plus background x
# (1 - area(square and plane outline)).
#
# The integral is exact (float64 rounding, about 1e-12 of a pixel, is its only error),
# all of it on screen: each pixel square is clipped to the plane's outline; cut into
# strips along the rows of cells its footprint meets (clipped by the preimages of the
# lines t = j, two half-planes); and each strip's area below each column line s = i it
# crosses is measured (one more half-plane), a piece's area the difference of two such
# areas. No Jacobian enters: areas are measured where the pixel is a square. Runs of
# equal texel columns (rows) are one cell, so checker.png (256 x 256 texels, 8 x 8
# squares) costs what an 8 x 8 texel image does. textured_plane_sampled is the brute-force
# check (points per pixel), whose error falls as the points grow.

#: Pixel-cell pieces beyond which the textured plane gives up (returns None, and the
#: supersampled reference stands): a detailed texture minified to the horizon.
TEXTURED_MAX_PIECES = 4_000_000
#: Pieces clipped per numpy batch (a few hundred bytes of temporaries a piece).
_PIECE_BATCH = 1 << 17


def clip_batch(poly, count, a, b, c):
    """Sutherland-Hodgman for a batch: each polygon of ``poly`` (N, K, 2), its first
    ``count[n]`` vertices in use, clipped to the half-plane a x + b y <= c (a, b, c
    scalars or (N,) arrays). A convex polygon stays convex. Returns (poly (N, K', 2),
    count (N,)); unused vertices repeat the first one, so a shoelace over all K' rows
    is the polygon's (and a polygon clipped away has count 0 and area 0)."""
    n, k = poly.shape[:2]
    a, b, c = (np.broadcast_to(np.asarray(v, dtype=np.float64), (n,))[:, None]
               for v in (a, b, c))
    idx = np.arange(k)
    used = idx[None, :] < count[:, None]
    prev = np.roll(poly, 1, axis=1)        # vertex k - 1, and for k = 0 vertex count - 1:
    prev[:, 0] = poly[np.arange(n), np.maximum(count, 1) - 1]
    d_cur = a * poly[..., 0] + b * poly[..., 1] - c
    d_prev = a * prev[..., 0] + b * prev[..., 1] - c
    cur_in, prev_in = d_cur <= 0, d_prev <= 0
    cross = used & (cur_in != prev_in)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(cross, d_prev / np.where(cross, d_prev - d_cur, 1.0), 0.0)
    inter = prev + t[..., None] * (poly - prev)
    cand = np.stack([inter, poly], axis=2).reshape(n, 2 * k, 2)
    keep = np.stack([cross, used & cur_in], axis=2).reshape(n, 2 * k)
    new_count = keep.sum(axis=1)
    width = max(int(new_count.max(initial=0)), 1)
    rows, cols = np.nonzero(keep)
    out = np.zeros((n, width, 2))
    out[rows, (np.cumsum(keep, axis=1) - 1)[rows, cols]] = cand[rows, cols]
    pad = np.arange(width)[None, :] >= new_count[:, None]
    out = np.where(pad[..., None], out[:, :1], out)
    return out, new_count


def batch_areas(poly):
    """Unsigned shoelace areas (N,) of polygons (N, K, 2) padded with their first vertex."""
    p = poly - poly[:, :1]          # local coordinates: no cancellation of large ones
    x, y = p[..., 0], p[..., 1]
    return 0.5 * np.abs(np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y,
                               axis=1))


def _homography(h, pts):
    """Points (..., 2) through the 3 x 3 homography ``h``."""
    x, y = pts[..., 0], pts[..., 1]
    w = h[2, 0] * x + h[2, 1] * y + h[2, 2]
    return np.stack([(h[0, 0] * x + h[0, 1] * y + h[0, 2]) / w,
                     (h[1, 0] * x + h[1, 1] * y + h[1, 2]) / w], axis=-1)


def _group_starts(change):
    """Indices where a run of equal columns (rows) starts, from ``change[k]``: whether
    column k + 1 differs from column k."""
    return np.r_[0, 1 + np.flatnonzero(change)].astype(np.float64)


class _Axis:
    """One axis of the texel lattice: the cell boundaries (where the colour may change)
    on the whole line, for n texels with wrap mode ``wrap``. Cell m is
    [bound(m), bound(m + 1)); ``index(x)`` is the cell holding x."""

    def __init__(self, starts, n, wrap):
        self.n, self.wrap = n, wrap
        if wrap == "clamp":   # texel 0 before the first inner boundary, n - 1 after the last
            self.period = None
            self.bounds = np.r_[-np.inf, starts[1:], np.inf]
        else:
            if wrap == "mirror":   # period 2n, the second half reversed
                starts = np.union1d(starts, np.r_[n, 2 * n - starts[1:]])
            self.period = float(n if wrap == "repeat" else 2 * n)
            self.base = np.asarray(starts, dtype=np.float64)

    def index(self, x):
        if self.period is None:
            return np.searchsorted(self.bounds, x, side="right") - 1
        q = np.floor(x / self.period)
        k = np.searchsorted(self.base, x - q * self.period, side="right") - 1
        return q.astype(np.int64) * len(self.base) + k

    def bound(self, m):
        if self.period is None:
            return self.bounds[np.clip(m, 0, len(self.bounds) - 1)]
        q, k = np.divmod(m, len(self.base))
        return q * self.period + self.base[k]

    def texel(self, x):
        """The wrapped texel index of lattice coordinate x (textures.wrap_index's rule)."""
        i = np.floor(x).astype(np.int64)
        if self.wrap == "clamp":
            return np.clip(i, 0, self.n - 1)
        q, r = np.divmod(i, self.n)
        return np.where(q % 2 != 0, self.n - 1 - r, r) if self.wrap == "mirror" else r


def _pad(poly, width):
    """Polygons (N, K, 2) padded to ``width`` vertices with their first vertex."""
    if poly.shape[1] >= width:
        return poly
    return np.concatenate([poly, np.repeat(poly[:, :1], width - poly.shape[1], axis=1)], axis=1)


def _clip_where(need, poly, count, a, b, c):
    """:func:`clip_batch` of the rows where ``need``; the others kept as they are."""
    sel = np.flatnonzero(need)
    if len(sel) == 0:
        return poly, count
    a, b, c = (v[sel] if np.ndim(v) else v for v in (a, b, c))
    clipped, n = clip_batch(poly[sel], count[sel], a, b, c)
    width = max(poly.shape[1], clipped.shape[1])
    poly, count = _pad(poly, width), count.copy()
    poly[sel], count[sel] = _pad(clipped, width), n
    return poly, count


def _lattice_line(to_lattice, sign, coord, value):
    """The half-plane coord <= value (coord 0: s, 1: t) on screen, as (a, b, c) of
    a x + b y <= c: with s = (r0 . p) / (r2 . p), t = (r1 . p) / (r2 . p), p = (x, y, 1),
    and ``sign`` that of r2 . p over the plane, coord <= value is
    sign (r_coord - value r2) . p <= 0: the image of a lattice line is a line."""
    n = sign * (to_lattice[coord][None, :] - np.asarray(value)[:, None] * to_lattice[2][None, :])
    return n[:, 0], n[:, 1], -n[:, 2]


def _cells(lo, hi, axis):
    """The cells of ``axis`` that the ranges [lo, hi] (N,) meet, one row each: (owner
    (P,), the cell's lower and upper end within [lo, hi] (P,) each, and whether it is
    the owner's last cell (P,))."""
    m0 = axis.index(lo)
    cells = axis.index(hi) - m0 + 1
    owner = np.repeat(np.arange(len(lo)), cells)
    first = np.cumsum(cells) - cells
    k = np.arange(len(owner)) - np.repeat(first, cells)
    m = m0[owner] + k
    lo, hi = lo[owner], hi[owner]
    return (owner, np.maximum(axis.bound(m), lo), np.minimum(axis.bound(m + 1), hi),
            k == cells[owner] - 1)


def _strips(poly, count, lo, hi, setup):
    """Each screen polygon cut into the rows of texel cells its t range [lo, hi] meets:
    (owner, poly, count, texel row) per strip. A strip is clipped only at the cell ends
    inside [lo, hi] (a polygon in one row of cells is not clipped at all)."""
    owner, a, b, _ = _cells(lo, hi, setup["t"])
    row = setup["t"].texel(0.5 * (a + b))
    poly, count = poly[owner], count[owner]
    lo, hi = lo[owner], hi[owner]
    m, sign = setup["to_lattice"], setup["sign"]
    ga, gb, gc = _lattice_line(m, -sign, 1, a)                  # t >= a
    poly, count = _clip_where(a > lo, poly, count, ga, gb, gc)
    la, lb, lc = _lattice_line(m, sign, 1, b)                   # t <= b
    poly, count = _clip_where(b < hi, poly, count, la, lb, lc)
    return owner, poly, count, row


def _pieces(poly, count, lo, hi, setup):
    """The screen areas of each strip in the texel cells its s range [lo, hi] meets:
    (owner, area, texel column) per piece. One clip per cell boundary inside the range:
    A(x), the area of the strip where s <= x, at each boundary, and a piece's area the
    difference of A at its two ends (A(hi) the strip's own area)."""
    owner, a, b, last = _cells(lo, hi, setup["s"])
    col = setup["s"].texel(0.5 * (a + b))
    inner = np.flatnonzero(~last)
    full = batch_areas(poly)
    upto = full[owner]                       # A at each piece's upper end
    if len(inner):
        la, lb, lc = _lattice_line(setup["to_lattice"], setup["sign"], 0, b[inner])
        clipped, n = clip_batch(poly[owner[inner]], count[owner[inner]], la, lb, lc)
        upto[inner] = np.where(n > 0, batch_areas(clipped), 0.0)
    below = np.r_[0.0, upto[:-1]]
    below[np.r_[True, owner[1:] != owner[:-1]]] = 0.0     # A at each owner's first lower end
    return owner, upto - below, col


def _batches(sizes, limit):
    """Slices of consecutive items whose sizes sum to about ``limit`` at most (an item
    larger than ``limit`` makes a batch of its own)."""
    if len(sizes) == 0:
        return []
    group = (np.cumsum(sizes) - sizes) // limit
    cuts = np.r_[0, np.flatnonzero(np.diff(group)) + 1, len(sizes)]
    return [slice(int(i), int(j)) for i, j in zip(cuts[:-1], cuts[1:])]


def _textured_plane(scene):
    """What the textured-plane integral needs of a scene that is one unlit plane (a
    mesh whose UVs are affine in its position and cover their convex hull: the plane
    primitive, any subdivision) with an image texture and no other map, wholly in front
    of the camera and between near and far; None for any other scene. A dict:
    ``to_lattice``, the homography from pixel coordinates (x right, y down, pixel (i, j)
    the square [i, i + 1] x [j, j + 1]) to the texel lattice (s, t); ``sign``, that of
    its denominator over the plane; ``outline``, the plane on screen (positive shoelace
    area); ``colours`` (H, W, 3), the texels (rows bottom to top) times the material
    colour, clamped; ``s`` and ``t``, the lattice axes (:class:`_Axis`); ``culled``."""
    if len(scene.objects) != 1:
        return None
    obj = scene.objects[0]
    m = obj.material
    (mode, colour), = variants.effective_modes(scene)
    tex = m.texture
    if (mode != "unlit" or tex is None or variants.is_procedural(tex) or obj.mesh.uvs is None
            or any(getattr(m, k, None) is not None
                   for k in ("specular_map", "normal_map", "bump_map", "matcap"))):
        return None
    world, _ = _world(obj)
    xy, w, z = _screen(scene, world)
    if np.any(w <= 0) or np.any(np.abs(z) > 1):
        return None   # partly behind the camera or clipped by near/far: not handled
    # World position as an affine function of (u, v): world = [u, v, 1] @ F, exactly
    # (a plane whose UVs are affine in position: the plane primitive, or such a mesh).
    uvs = np.asarray(obj.mesh.uvs, dtype=np.float64)
    uv1 = np.c_[uvs, np.ones(len(uvs))]
    F, _, rank, _ = np.linalg.lstsq(uv1, world, rcond=None)
    if rank < 3 or np.max(np.abs(uv1 @ F - world)) > EXACT_GEOMETRY_RTOL * (1.0 + np.max(np.abs(world))):
        return None
    # The region of UV space the mesh covers must be its convex hull, traced one way.
    faces = np.asarray(obj.mesh.faces)
    e1, e2 = uvs[faces[:, 1]] - uvs[faces[:, 0]], uvs[faces[:, 2]] - uvs[faces[:, 0]]
    signed = 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    hull = convex_hull(uvs)
    if not (np.all(signed > 0) or np.all(signed < 0)) \
            or abs(np.abs(signed).sum() - polygon_area(hull)) > EXACT_GEOMETRY_RTOL * polygon_area(hull):
        return None
    texels = textures.load_image(tex.image).astype(np.float64)   # rows bottom to top
    th, tw = texels.shape[:2]
    su, sv = (float(x) for x in tex.scale)
    if su == 0 or sv == 0:
        return None
    cam = scene.camera
    width, height = scene.image.width, scene.image.height
    mvp = transforms.projection_matrix(cam, width / height) @ transforms.look_at(
        cam.eye, cam.target, cam.up)
    C = mvp[:, :3] @ F.T
    C[:, 2] += mvp[:, 3]
    G = np.array([0.5 * width * (C[0] + C[3]), 0.5 * height * (C[3] - C[1]), C[3]])
    to_screen = G @ np.linalg.inv(np.diag([tw * su, th * sv, 1.0]))
    outline = _homography(G, hull)
    if polygon_area(outline) < 0:
        outline = outline[::-1]
    to_lattice = np.linalg.inv(to_screen)
    denominators = np.c_[outline, np.ones(len(outline))] @ to_lattice[2]
    if not (np.all(denominators > 0) or np.all(denominators < 0)):
        return None
    f = faces[0]
    front = polygon_area(xy[f] * [1, -1]) > 0
    if obj.inside_out:
        front = not front
    cull = scene.render.cull
    base = np.asarray(m.diffuse if colour is None else colour, dtype=np.float64)
    return {
        "to_lattice": to_lattice, "outline": outline,
        "sign": float(np.sign(denominators[0])),
        "colours": np.clip(texels * base, 0.0, 1.0),
        "s": _Axis(_group_starts(np.any(texels[:, 1:] != texels[:, :-1], axis=(0, 2))),
                   tw, tex.wrap),
        "t": _Axis(_group_starts(np.any(texels[1:] != texels[:-1], axis=(1, 2))),
                   th, tex.wrap),
        "culled": (cull == "back" and not front) or (cull == "front" and front),
    }


def _plane_pixels(setup, width, height):
    """The pixels the plane's outline touches: their indices (N,) into the image and
    their squares clipped to the outline on screen, (poly (N, K, 2), count (N,)). Only
    the pixels on the outline are clipped: those whose corners are all inside are kept
    whole, those with every corner outside one edge dropped."""
    outline = setup["outline"]
    lo = np.maximum(np.floor(outline.min(axis=0)).astype(int), 0)
    hi = np.minimum(np.ceil(outline.max(axis=0)).astype(int), [width, height])
    if setup["culled"] or hi[0] <= lo[0] or hi[1] <= lo[1]:
        return np.zeros(0, int), np.zeros((0, 4, 2)), np.zeros(0, int)
    jj, ii = np.mgrid[lo[1]:hi[1], lo[0]:hi[0]]
    ii, jj = ii.ravel().astype(np.float64), jj.ravel().astype(np.float64)
    poly = np.stack([np.c_[ii, jj], np.c_[ii + 1, jj], np.c_[ii + 1, jj + 1],
                     np.c_[ii, jj + 1]], axis=1)
    count = np.full(len(ii), 4)
    edges = []
    inside = np.ones(len(ii), bool)
    outside = np.zeros(len(ii), bool)
    for k in range(len(outline)):
        (ax, ay), (bx, by) = outline[k], outline[(k + 1) % len(outline)]
        # Inside: left of a -> b in these (positive-area) axes, cross(b - a, p - a) >= 0,
        # that is (by - ay) x + (ax - bx) y <= (by - ay) ax + (ax - bx) ay.
        edge = (by - ay, ax - bx, (by - ay) * ax + (ax - bx) * ay)
        d = edge[0] * poly[..., 0] + edge[1] * poly[..., 1] - edge[2]
        inside &= np.all(d <= 0, axis=1)
        outside |= np.all(d >= 0, axis=1)
        edges.append(edge)
    keep = ~outside | inside
    poly, count, index = poly[keep], count[keep], (jj * width + ii).astype(int)[keep]
    edge_pixels = ~inside[keep]
    for a, b, c in edges:
        poly, count = _clip_where(edge_pixels, poly, count, a, b, c)
    keep = count > 0
    return index[keep], poly[keep], count[keep]


def integrate_textured_plane(scene, max_pieces=TEXTURED_MAX_PIECES):
    """The exact integral behind :func:`textured_plane_image`: a dict with ``image``
    (H, W, 3), ``coverage`` (H, W), the part of each pixel the plane covers (the area
    of its square clipped to the outline), ``cells`` (H, W), the sum of the areas of its
    pieces in the texel cells (equal to ``coverage`` but for rounding: the check that
    the cells tile the footprint), and ``pieces``, their number; or None."""
    setup = _textured_plane(scene)
    if setup is None:
        return None
    width, height = scene.image.width, scene.image.height
    bg = np.asarray(scene.image.background, dtype=np.float64)
    index, poly, count = _plane_pixels(setup, width, height)
    coverage = batch_areas(poly)
    colours = setup["colours"]
    total = np.zeros((len(index), 3))
    cells = np.zeros(len(index))
    pieces = 0
    t = _homography(setup["to_lattice"], poly)[..., 1]
    t_lo, t_hi = t.min(axis=1), t.max(axis=1)
    for part in _batches(setup["t"].index(t_hi) - setup["t"].index(t_lo) + 1, _PIECE_BATCH):
        owner, strip, n_strip, row = _strips(poly[part], count[part], t_lo[part], t_hi[part],
                                             setup)
        live = n_strip > 0
        owner, strip, n_strip, row = owner[live] + part.start, strip[live], n_strip[live], row[live]
        s = _homography(setup["to_lattice"], strip)[..., 0]
        s_lo, s_hi = s.min(axis=1), s.max(axis=1)
        s_cells = setup["s"].index(s_hi) - setup["s"].index(s_lo) + 1
        pieces += int(s_cells.sum())
        if pieces > max_pieces:
            return None
        for sub in _batches(s_cells, _PIECE_BATCH):
            who, area, col = _pieces(strip[sub], n_strip[sub], s_lo[sub], s_hi[sub], setup)
            pixel = owner[sub][who]
            colour = colours[row[sub][who], col]
            cells += np.bincount(pixel, area, minlength=len(index))
            for ch in range(3):
                total[:, ch] += np.bincount(pixel, area * colour[:, ch], minlength=len(index))
    img = np.broadcast_to(bg, (height * width, 3)).copy()
    img[index] = bg * (1.0 - coverage[:, None]) + total

    def plane(values):
        out = np.zeros(height * width)
        out[index] = values
        return out.reshape(height, width)

    return {"image": img.reshape(height, width, 3), "coverage": plane(coverage),
            "cells": plane(cells), "pieces": pieces}


def textured_plane_image(scene, max_pieces=TEXTURED_MAX_PIECES):
    """The exact box-filtered image (H, W, 3) float64 of a scene that is one unlit plane
    with an image texture (see the comment above: piecewise-constant texels, exact
    perspective, the plane's edges blended with the background by coverage), or None
    when the scene is not one (or the integral would take more than ``max_pieces``
    pixel-cell pieces)."""
    out = integrate_textured_plane(scene, max_pieces)
    return None if out is None else out["image"]


def textured_plane_sampled(scene, points):
    """The same image by brute force, for checking: ``points`` x ``points`` ordered
    points per pixel, each the colour of the texel under it (nearest, exact perspective)
    or the background, averaged. Its error against :func:`textured_plane_image` falls
    like 1/points (edges cut through the pixels' points). None when not one textured
    plane."""
    setup = _textured_plane(scene)
    if setup is None:
        return None
    width, height = scene.image.width, scene.image.height
    bg = np.asarray(scene.image.background, dtype=np.float64)
    out = np.zeros((height, width, 3))
    offsets = (np.arange(points) + 0.5) / points
    jj, ii = np.mgrid[0:height, 0:width].astype(np.float64)
    outline = setup["outline"]
    for oy in offsets:
        for ox in offsets:
            x, y = ii + ox, jj + oy
            inside = np.ones(x.shape, bool)
            for k in range(len(outline)):
                (ax, ay), (bx, by) = outline[k], outline[(k + 1) % len(outline)]
                inside &= (bx - ax) * (y - ay) - (by - ay) * (x - ax) >= 0
            inside &= not setup["culled"]
            st = _homography(setup["to_lattice"], np.stack([x, y], -1))
            colour = setup["colours"][setup["t"].texel(st[..., 1]), setup["s"].texel(st[..., 0])]
            out += np.where(inside[..., None], colour, bg)
    return out / (points * points)


def reference_pixels(exact):
    """An analytic float image as 8-bit pixels, the way the renderer makes its own:
    through its float32 colour buffer, then ``images.to_uint8``. Only ties move: a value
    exactly halfway between two levels (a background of 0.7 is 178.5 of 255) rounds the
    renderer's way (down, 0.7 being 0.69999999 in float32) rather than up, and float64
    noise of 1e-16 just under a tie no longer pushes it down. Either would charge every
    setting a level over the whole background that no setting can remove."""
    return images.to_uint8(np.asarray(exact, dtype=np.float32))


def analytic_reference(scene):
    """(float image (H, W, 3) in 0..1, description), or None when no analytic answer."""
    plane = _analytic_plane(scene)
    if plane is not None:
        return plane
    textured = textured_plane_image(scene)
    if textured is not None:
        return textured, TEXTURED_LABEL
    sphere = sphere_image(scene, ANALYTIC_SUBSAMPLES)
    if sphere is not None:
        return sphere, f"analytic: Lambertian sphere ({ANALYTIC_SUBSAMPLES}x{ANALYTIC_SUBSAMPLES} points/pixel)"
    return None


# ---------------------------------------------------------------------------- measure


def configuration(scene):
    """What the knobs can change in a scene: samples, perspective correction, and each
    object's shading and texture filter. Settings of one configuration render the same
    image (the scene's own samples, filter and shading each appear under every knob),
    so :func:`measure` renders and times each configuration once."""
    return (scene.render.samples, scene.render.perspective_correct,
            tuple((obj.material.shading, getattr(obj.material.texture, "filter", None))
                  for obj in scene.objects))


def measure(name, make_scene, frames=3, reference_samples=8, threads=None, log=None):
    """Rows for one scene. ``make_scene(overrides)`` returns the Scene with the given
    "key.path=value" overrides (e.g. ``lambda o: load_scene(path, o)``); ``log(text)``
    hears progress.

    Every distinct :func:`configuration` is rendered once (which compiles its kernels
    and gives the image that is measured), then timed in ``frames`` rounds, each round
    rendering every configuration once: on a shared machine a change of load then falls
    on all settings alike instead of on the few measured while it lasts, and a setting
    listed under two knobs gets one time."""
    log = log or (lambda text: None)
    base = make_scene([])
    settings, notes = knobs(base)
    ref_over = reference_overrides(base, reference_samples)
    exact = analytic_reference(base)
    jobs = [(knob, setting, over) for knob, values in settings for setting, over in values]
    if exact is not None:   # the supersampled reference is measured too: time it
        jobs.insert(0, ("reference", f"samples {reference_samples}", ref_over))
        reference, label = reference_pixels(exact[0]), exact[1]
    configs, keys = {}, []
    for knob, setting, over in jobs:
        scene = make_scene(over)
        key = configuration(scene)
        if key not in configs:
            log(f"{name}: {knob} = {setting}")
            configs[key] = (scene, render(scene, threads=threads), [])
        keys.append(key)
    if exact is None:
        scene = make_scene(ref_over)
        key = configuration(scene)
        log(f"{name}: reference ({reference_samples}x{reference_samples} samples)")
        reference = configs[key][1] if key in configs else render(scene, threads=threads)
        label = f"supersampled {reference_samples}x{reference_samples}"
    for k in range(max(1, frames)):
        log(f"{name}: timing, round {k + 1} of {max(1, frames)}")
        for scene, _, times in configs.values():
            t0 = time.perf_counter()
            render(scene, threads=threads)
            times.append(time.perf_counter() - t0)
    rows = []
    for (knob, setting, over), key in zip(jobs, keys):
        _, image, times = configs[key]
        rows.append(Row(name, knob, setting, 1000 * statistics.median(times),
                        *errors(reference, image), reference=label, overrides=over))
    for knob, text in notes:
        rows.append(Row(name, knob, "-", reference=label, note=text))
    return rows


# ------------------------------------------------------------------------ analysis


def pareto_front(points):
    """Indices of the points (time, error) that no other point beats in both (at least as
    good in both and better in one), sorted by time then error."""
    pts = [(float(t), float(e)) for t, e in points]
    front = []
    for k, (t, e) in enumerate(pts):
        beaten = any(t2 <= t and e2 <= e and (t2 < t or e2 < e)
                     for j, (t2, e2) in enumerate(pts) if j != k)
        if not beaten:
            front.append(k)
    return sorted(front, key=lambda k: pts[k])


def best_per_budget(rows, budgets=BUDGETS):
    """Per scene: [(budget factor, time limit ms, best Row)] where the best is the
    lowest-RMSE measured setting (the reference row excluded) within factor x the
    fastest setting's time."""
    out = {}
    for scene in dict.fromkeys(r.scene for r in rows):
        mine = [r for r in rows if r.scene == scene and r.measured and r.knob != "reference"]
        if not mine:
            continue
        fastest = min(r.time_ms for r in mine)
        picks = []
        for b in budgets:
            within = [r for r in mine if r.time_ms <= b * fastest]
            picks.append((b, b * fastest, min(within, key=lambda r: (r.rmse, r.time_ms))))
        out[scene] = picks
    return out


# -------------------------------------------------------------------------- output

HEADS = ("scene", "knob", "setting", "time ms", "RMSE", "PSNR", "max", ">2/255")


def _fmt(value, fmt):
    if value is None:
        return "-"
    if isinstance(value, float) and math.isinf(value):
        return "inf"
    return format(value, fmt)


def table_cells(row):
    if not row.measured:
        return [row.scene, row.knob, row.setting, row.note]
    return [row.scene, row.knob, row.setting, _fmt(row.time_ms, ".1f"), _fmt(row.rmse, ".3f"),
            _fmt(row.psnr, ".2f"), _fmt(row.max_error, "d"), _fmt(100 * row.over, ".2f") + "%"]


def format_table(rows):
    """The table as aligned lines (a knob that is not measured prints its note)."""
    cells = [table_cells(r) for r in rows]
    widths = [len(h) for h in HEADS]
    for c in cells:
        if len(c) == len(HEADS):
            widths = [max(w, len(x)) for w, x in zip(widths, c)]
        else:
            widths[:3] = [max(w, len(x)) for w, x in zip(widths[:3], c[:3])]

    def line(c):
        if len(c) < len(HEADS):   # a note in place of the numbers
            return "  ".join([x.ljust(w) for x, w in zip(c[:3], widths)] + [c[3]]).rstrip()
        parts = [x.ljust(w) if k < 3 else x.rjust(w) for k, (x, w) in enumerate(zip(c, widths))]
        return "  ".join(parts).rstrip()

    return [line(list(HEADS)), "  ".join("-" * w for w in widths)] + [line(c) for c in cells]


def format_budgets(rows, budgets=BUDGETS):
    lines = []
    for scene, picks in best_per_budget(rows, budgets).items():
        lines.append(f"{scene}: best setting per time budget")
        for b, limit, r in picks:
            lines.append(f"  <= {b}x fastest ({limit:.1f} ms): {r.knob} = {r.setting} "
                         f"({r.time_ms:.1f} ms, RMSE {r.rmse:.3f}, PSNR {_fmt(r.psnr, '.2f')})")
    return lines


def _plain(row):
    d = asdict(row)
    if d["psnr"] is not None and math.isinf(d["psnr"]):
        d["psnr"] = None     # JSON has no infinity; null means identical images
    return d


CSV_FIELDS = ("scene", "knob", "setting", "time_ms", "rmse", "psnr", "max_error", "over",
              "reference", "note", "overrides")


def write_csv(rows, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_FIELDS)
        for r in rows:
            d = asdict(r)
            d["overrides"] = " ; ".join(r.overrides)
            w.writerow(["" if d[k] is None else (f"{d[k]:.6g}" if isinstance(d[k], float)
                                                  else d[k]) for k in CSV_FIELDS])


def write_json(rows, path):
    with open(path, "w") as f:
        json.dump({"tolerance": TOLERANCE, "rows": [_plain(r) for r in rows],
                   "budgets": {s: [{"budget": b, "limit_ms": lim, "knob": r.knob,
                                    "setting": r.setting, "time_ms": r.time_ms, "rmse": r.rmse}
                                   for b, lim, r in picks]
                               for s, picks in best_per_budget(rows).items()}},
                  f, indent=2)
        f.write("\n")


# ---------------------------------------------------------------------------- plot

KNOB_COLOURS = {"samples": (31, 119, 180), "filter": (44, 160, 44),
                "perspective_correct": (214, 39, 40), "shading": (148, 103, 189),
                "reference": (127, 127, 127)}
_EXTRA_COLOURS = [(255, 127, 14), (140, 86, 75), (227, 119, 194), (23, 190, 207)]
#: RMSE drawn for identical images when no other point sets the floor (log axes have no
#: zero): points equal to the reference sit on the bottom line, labelled "0".
RMSE_FLOOR = 0.01


def _log_ticks(lo, hi):
    """Tick values 1, 2, 5 x 10^k within [lo, hi] (fewer when the range is wide)."""
    ticks = []
    for k in range(math.floor(math.log10(lo)) - 1, math.ceil(math.log10(hi)) + 1):
        for m in (1, 2, 5):
            v = m * 10.0 ** k
            if lo <= v <= hi:
                ticks.append(v)
    if len(ticks) > 8:
        ticks = [t for t in ticks if round(t / 10 ** math.floor(math.log10(t)), 6) == 1]
    elif len(ticks) < 5:   # a narrow range: 3 x 10^k too
        ticks = sorted(ticks + [3 * 10.0 ** k for k in range(math.floor(math.log10(lo)) - 1,
                                                              math.ceil(math.log10(hi)) + 1)
                                if lo <= 3 * 10.0 ** k <= hi])
    return ticks


def _tick_text(v):
    return f"{v:g}" if v >= 0.01 else f"{v:.0e}"


def plot(rows, path, width=1000, panel_height=420):
    """Error-against-time plot, one panel per scene: log time (ms) on x, log RMSE on y,
    a polyline and marker colour per knob, the Pareto front as a thick amber step line,
    tick labels and a legend. Written with Pillow; returns the image size."""
    from PIL import Image, ImageDraw, ImageFont

    scenes = list(dict.fromkeys(r.scene for r in rows if r.measured))
    knob_names = list(dict.fromkeys(r.knob for r in rows if r.measured))
    colours = dict(KNOB_COLOURS)
    for k, name in enumerate(n for n in knob_names if n not in colours):
        colours[name] = _EXTRA_COLOURS[k % len(_EXTRA_COLOURS)]
    height = max(1, len(scenes)) * panel_height
    img = Image.new("RGB", (width, height), "white")
    draw = ImageDraw.Draw(img)
    font = ImageFont.load_default()
    left, right, top, bottom = 80, 260, 34, 52
    for p, scene in enumerate(scenes):
        y_off = p * panel_height
        pts = [r for r in rows if r.scene == scene and r.measured]
        ts = [r.time_ms for r in pts]
        positive = [r.rmse for r in pts if r.rmse > 0]
        floor = min(positive) / 4 if positive else RMSE_FLOOR
        es = [max(r.rmse, floor) for r in pts]
        tlo, thi = min(ts) / 1.25, max(ts) * 1.6
        elo, ehi = floor / 1.3, max(es) * 1.5
        if thi / tlo < 3:
            mid = math.sqrt(tlo * thi)
            tlo, thi = mid / 1.8, mid * 1.8
        if ehi / elo < 3:
            mid = math.sqrt(elo * ehi)
            elo, ehi = mid / 1.8, mid * 1.8
        x0, x1 = left, width - right
        y0, y1 = y_off + top, y_off + panel_height - bottom

        def X(t):
            return x0 + (math.log(t) - math.log(tlo)) / (math.log(thi) - math.log(tlo)) * (x1 - x0)

        def Y(e):
            e = max(e, floor)
            return y1 - (math.log(e) - math.log(elo)) / (math.log(ehi) - math.log(elo)) * (y1 - y0)

        draw.text((x0, y_off + 4), f"{scene}: error against run time", fill="black", font=font)
        for t in _log_ticks(tlo, thi):
            draw.line([(X(t), y0), (X(t), y1)], fill=(228, 228, 228))
            draw.line([(X(t), y1), (X(t), y1 + 5)], fill="black")
            text = _tick_text(t)
            draw.text((X(t) - 3 * len(text), y1 + 8), text, fill="black", font=font)
        zero = any(r.rmse == 0 for r in pts)
        if zero:
            draw.line([(x0, Y(floor)), (x1, Y(floor))], fill=(200, 200, 200))
            draw.text((x0 - 9 - 6, Y(floor) - 6), "0", fill="black", font=font)
        for e in _log_ticks(elo, ehi):
            if zero and e < floor * 2.5:
                continue
            draw.line([(x0, Y(e)), (x1, Y(e))], fill=(228, 228, 228))
            draw.line([(x0 - 5, Y(e)), (x0, Y(e))], fill="black")
            text = _tick_text(e)
            draw.text((x0 - 9 - 6 * len(text), Y(e) - 6), text, fill="black", font=font)
        draw.rectangle([x0, y0, x1, y1], outline="black")
        draw.text(((x0 + x1) // 2 - 70, y1 + 26), "median time per frame (ms, log)",
                  fill="black", font=font)
        draw.text((6, y0 - 13), "RMSE (0-255, log)", fill="black", font=font)
        placed = []   # label boxes already drawn, to keep labels apart
        # Pareto front: a thick step line (the error holds until a slower point improves
        # it), drawn under the knob lines.
        front = [pts[k] for k in pareto_front([(r.time_ms, r.rmse) for r in pts])]
        step = []
        for k, r in enumerate(front):
            if k:
                step.append((X(r.time_ms), Y(front[k - 1].rmse)))
            step.append((X(r.time_ms), Y(r.rmse)))
        if step:
            step.append((x1, step[-1][1]))
            draw.line(step, fill=(255, 200, 60), width=9, joint="curve")
        marks = []
        for knob in knob_names:
            mine = sorted((r for r in pts if r.knob == knob), key=lambda r: r.time_ms)
            if not mine:
                continue
            c = colours[knob]
            xy = [(X(r.time_ms), Y(r.rmse)) for r in mine]
            if len(xy) > 1:
                draw.line(xy, fill=c, width=3)
            for (x, y), r in zip(xy, mine):
                draw.ellipse([x - 5, y - 5, x + 5, y + 5], fill=c, outline="black")
                marks.append((x, y, r.setting + (" (= ref)" if r.rmse == 0 else ""), c))
        # Labels keep off the points too (a label under a neighbour's point loses letters).
        placed += [(x - 6, y - 6, x + 6, y + 6) for x, y, _, _ in marks]
        for x, y, text, c in marks:
            _label(draw, font, placed, x, y, text, c, (x0, y0, x1, y1))
        # Legend, right of the axes.
        lx, ly = x1 + 16, y0 + 4
        draw.text((lx, ly), "knob (points: settings)", fill="black", font=font)
        ly += 18
        for knob in knob_names:
            if not any(r.knob == knob for r in pts):
                continue
            c = colours[knob]
            draw.line([(lx, ly + 6), (lx + 26, ly + 6)], fill=c, width=2)
            draw.ellipse([lx + 8, ly + 1, lx + 18, ly + 11], fill=c, outline="black")
            draw.text((lx + 34, ly), knob, fill="black", font=font)
            ly += 18
        draw.line([(lx, ly + 6), (lx + 26, ly + 6)], fill=(255, 200, 60), width=9)
        draw.text((lx + 34, ly), "Pareto front", fill="black", font=font)
        ly += 18
        ref = next((r.reference for r in pts if r.knob != "reference"), "")
        lines = ["error against the reference:"] + textwrap.wrap(ref, 40) + [""]
        for r in rows:
            if r.scene == scene and not r.measured:
                lines += textwrap.wrap(f"{r.knob}: {r.note}", 40, subsequent_indent="  ")
        for k, text in enumerate(lines):
            draw.text((lx, ly + 8 + 14 * k), text, fill=(90, 90, 90), font=font)
        if p:
            draw.line([(0, y_off), (width, y_off)], fill=(160, 160, 160))
    img.save(path)
    return img.size


def _label(draw, font, placed, x, y, text, colour, frame):
    """Draw ``text`` beside the point (x, y) where it overlaps no label in ``placed``
    (trying right, then above and below at growing distances), and record its box."""
    w, h = draw.textlength(text, font=font), 11
    for dy in (-12, 2, -24, 14, -36, 26, -48, 38):
        for dx in (7, -7 - w):
            box = (x + dx, y + dy, x + dx + w, y + dy + h)
            inside = frame[0] <= box[0] and box[2] <= frame[2] + 40 and frame[1] <= box[1] \
                and box[3] <= frame[3]
            if inside and not any(box[0] < b[2] and b[0] < box[2] and box[1] < b[3]
                                  and b[1] < box[3] for b in placed):
                placed.append(box)
                draw.text(box[:2], text, fill=colour, font=font)
                return
    draw.text((x + 7, y - 12), text, fill=colour, font=font)
