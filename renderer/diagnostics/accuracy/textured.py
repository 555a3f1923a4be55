"""The exact box-filtered image of an unlit plane with an image texture
(:func:`textured_plane_image`), and its brute-force check (:func:`textured_plane_sampled`).
"""
import numpy as np

from ... import textures, transforms, variants
from ...tolerances import EXACT_GEOMETRY_RTOL
from .references import _screen, _world, convex_hull, polygon_area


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
