"""The raster stage: fill rule, depth, interpolation, banding, resolve.

The kernels are driven directly with hand-made window-space vertices, so that every
expected value is computed here from the contract (SCENE_FORMAT.md: pixel centres at
(i + 0.5, j + 0.5), top-left rule), not taken from the implementation.
"""
import math
from pathlib import Path

import numpy as np
import pytest

from renderer import pipeline, procedural, shading, shadows, textures, transforms, variants
from renderer.scene import scene_from_dict
from renderer.raster import bands, resolve, scanline
from renderer.tolerances import BAND_ROWS

ROOT = Path(__file__).resolve().parents[1]
Q = 1.0 / 256.0    # vertex coordinates are multiples of Q: edge functions exact in float64


# ------------------------------------------------------------------------ helpers


def material_rows(mode, n=1):
    m = np.zeros((n, shading.MAT_SIZE))
    m[:, shading.MAT_MODE] = mode
    return m


def all_bands(n_tris, height):
    """Band lists naming every triangle in every band, in order (no binning)."""
    nb = (height + BAND_ROWS - 1) // BAND_ROWS
    start = np.arange(nb + 1, dtype=np.int64) * n_tris
    return start, np.tile(np.arange(n_tris, dtype=np.int32), nb)


def draw(xy, tris, width, height, *, z=None, colours=None, zbuf=False, persp=True,
         mode=shading.UNLIT, attrs=None, q=None, buffer=None, depth=None, band_lists=None,
         band_order=None):
    """Run the raster kernel over all bands; returns (colour, depth, counts)."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    n = xy.shape[0]
    screen = np.zeros((n, 4))
    screen[:, :2] = xy
    screen[:, 2] = 0.5 if z is None else z
    screen[:, 3] = 1.0 if q is None else q
    tris = np.ascontiguousarray(tris, dtype=np.int32).reshape(-1, 3)
    nt = tris.shape[0]
    if colours is None:
        colours = np.ones((nt, 3))
    tri_colour = np.zeros((nt, 6), np.float32)  # D and S; these tests draw D alone
    tri_colour[:, :3] = np.asarray(colours, dtype=np.float32).reshape(nt, 3)
    vcolor = mode == shading.GOURAUD
    sattrs = np.zeros((n, 3 if vcolor else 0)) if attrs is None else np.ascontiguousarray(attrs)
    if buffer is None:
        buffer = np.zeros((height, width, 3), np.float32)
    if depth is None:
        depth = np.full((height, width), np.inf) if zbuf else np.zeros((1, 1))
    start, lists = band_lists if band_lists is not None else all_bands(nt, height)
    nb = start.shape[0] - 1
    order = np.arange(nb, dtype=np.int64) if band_order is None else band_order
    counts = np.zeros(2, np.int64)
    variant = variants.Variant(has_flat=False, has_vcolor=vcolor, has_pixel=False,
                               need_pos=False, perspective_correct=persp, zbuffer=zbuf)
    assert variant.n_attr == sattrs.shape[1]
    kernel = scanline.raster_kernel(variant)
    no_textures = textures.pack([]).arrays
    kernel(order, start, lists, screen, sattrs, tris, tri_colour, np.zeros(nt, np.int32),
           material_rows(mode), buffer, depth, buffer.shape[0], False, np.zeros(3),
           np.zeros(4), np.zeros(3),
           np.array([0.0, 0.0, 1.0]), False,
           np.identity(3), np.zeros(3), np.zeros((0, 6)), np.zeros((0, 9)), *no_textures,
           np.zeros((0, procedural.PARAMS_SIZE)), counts, *shadows.empty_tables())
    return buffer, depth, counts


def edge_values(tri, width, height):
    """Per edge: the edge function at every pixel centre (interior > 0), and whether the
    edge is a left edge or a top edge. Float64, exact for coordinates in multiples of Q."""
    (x0, y0), (x1, y1), (x2, y2) = tri
    px, py = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    s = 1.0 if area > 0 else -1.0
    out = []
    for (ax, ay), (bx, by) in (((x0, y0), (x1, y1)), ((x1, y1), (x2, y2)), ((x2, y2), (x0, y0))):
        e = s * ((bx - ax) * (py - ay) - (by - ay) * (px - ax))
        left = s * (ay - by) > 0              # interior lies at larger x (y grows down)
        top = ay == by and s * (bx - ax) > 0  # horizontal, interior below it
        out.append((e, left or top))
    return area, out


def reference_cover(tri, width, height):
    """Pixel centres inside the triangle under the top-left rule."""
    area, edges = edge_values(tri, width, height)
    if area == 0:
        return np.zeros((height, width), bool)
    inside = np.ones((height, width), bool)
    for e, top_left in edges:
        inside &= (e > 0) | ((e == 0) & top_left)
    return inside


def closed_cover(tri, width, height):
    area, edges = edge_values(tri, width, height)
    inside = np.ones((height, width), bool)
    for e, _ in edges:
        inside &= e >= 0
    return inside


def on_segment(a, b, width, height):
    (ax, ay), (bx, by) = a, b
    px, py = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    e = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
    return ((e == 0) & (px >= min(ax, bx)) & (px <= max(ax, bx))
            & (py >= min(ay, by)) & (py <= max(ay, by)))


def quantize(v):
    return np.round(np.asarray(v) / Q) * Q


def draw_each(xy, tris, width, height):
    """The pixels of each triangle drawn alone (unlit, painter, no z-buffer)."""
    return [draw(xy, tris[t:t + 1], width, height)[0][..., 0] == 1.0 for t in range(len(tris))]


def check_tiling(xy, tris, width, height, check):
    """``watertight``: the union is drawn exactly once; ``top_left``: each triangle drawn
    alone covers exactly the reference pixel centres."""
    drawn = draw_each(xy, tris, width, height)
    if check == "top_left":
        for t, tri in enumerate(tris):
            pts = xy[tri]
            ref = reference_cover(pts, width, height)
            bad = np.argwhere(drawn[t] != ref)
            assert len(bad) == 0, (
                f"triangle {t} {pts.tolist()}: pixels (row, col) {bad[:5].tolist()} "
                f"drawn={drawn[t][tuple(bad[0])]} expected={ref[tuple(bad[0])]}")
        return
    total = np.sum(drawn, axis=0)
    closed = np.zeros((height, width), bool)
    for tri in tris:
        closed |= closed_cover(xy[tri], width, height)
    # Edges used by one triangle only are the union's boundary.
    uses = {}
    for tri in tris:
        for a, b in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
            key = (min(a, b), max(a, b))
            uses[key] = uses.get(key, 0) + 1
    boundary = np.zeros((height, width), bool)
    for (a, b), n in uses.items():
        if n == 1:
            boundary |= on_segment(xy[a], xy[b], width, height)
    interior = closed & ~boundary
    assert interior.sum() > 200
    assert total.max() <= 1, f"double draws at {np.argwhere(total > 1)[:5].tolist()}"
    assert np.all(total[interior] == 1), \
        f"cracks at {np.argwhere(interior & (total == 0))[:5].tolist()}"
    assert np.all(total[~closed] == 0)


# ------------------------------------------------------------------------ (a) fill rule


@pytest.mark.parametrize("check", ["watertight", "top_left"])
@pytest.mark.parametrize("seed", range(6))
def test_fan_fill_rule(seed, check):
    rng = np.random.default_rng(seed)
    width, height = 40, 36
    n = int(rng.integers(7, 14))
    centre = quantize(rng.uniform([8, 8], [32, 28]))
    if seed % 2 == 0:
        centre = np.floor(centre) + 0.5           # the shared vertex on a pixel centre
    angles = np.sort((np.arange(n) + rng.uniform(-0.3, 0.3, n)) * 2 * np.pi / n)
    radii = rng.uniform(6, 22, n)
    rim = quantize(centre + radii[:, None] * np.c_[np.cos(angles), np.sin(angles)])
    snap = rng.random(n) < 0.4
    rim[snap] = np.floor(rim[snap]) + 0.5         # rim vertices on pixel centres
    if seed == 5:                                 # axis-aligned spokes through centres
        rim[np.argmin(np.abs(angles))] = centre + [9, 0]
        rim[np.argmin(np.abs(angles - np.pi / 2))] = centre + [0, 7]
        rim[np.argmin(np.abs(angles - np.pi))] = centre + [-8, 0]
    xy = np.vstack([centre, rim])
    tris = np.array([[0, 1 + k, 1 + (k + 1) % n] for k in range(n)])
    flip = rng.random(n) < 0.5                    # both windings
    tris[flip] = tris[flip][:, [0, 2, 1]]
    check_tiling(xy, tris, width, height, check)


@pytest.mark.parametrize("check", ["watertight", "top_left"])
@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("snapped", [False, True])
def test_grid_fill_rule(seed, snapped, check):
    rng = np.random.default_rng(100 + seed)
    width, height = 44, 40
    if snapped:
        # Vertices on pixel centres, cells of unequal sides: edges with slopes dx/dy of
        # 1/3, 2/3, 3/2 ... pass through pixel centres (ties on every kind of edge).
        xs = np.cumsum(np.r_[-2, rng.choice([2, 3, 4, 6], 10)]) + 0.5
        ys = np.cumsum(np.r_[-1, rng.choice([3, 6, 9, 2], 9)]) + 0.5
        gx, gy = np.meshgrid(xs, ys)
    else:
        step = 5.5
        gx, gy = np.meshgrid(np.arange(-2, 48, step), np.arange(-3, 44, step))
        gx = quantize(gx + rng.uniform(-1.5, 1.5, gx.shape))
        gy = quantize(gy + rng.uniform(-1.5, 1.5, gy.shape))
        snap = rng.random(gx.shape) < 0.3
        gx[snap] = np.floor(gx[snap]) + 0.5
        gy[snap] = np.floor(gy[snap]) + 0.5
    rows, cols = gx.shape
    xy = np.c_[gx.ravel(), gy.ravel()]
    tris = []
    for r in range(rows - 1):
        for c in range(cols - 1):
            a, b, d, e = r * cols + c, r * cols + c + 1, (r + 1) * cols + c, (r + 1) * cols + c + 1
            if rng.random() < 0.5:
                tris += [[a, b, e], [a, e, d]]
            else:
                tris += [[a, b, d], [b, e, d]]
    tris = np.array(tris)
    # The jittered grid must not fold (all triangles wound alike before flipping).
    p = xy[tris]
    area = ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
            - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))
    assert np.all(area > 0)
    flip = rng.random(len(tris)) < 0.5
    tris[flip] = tris[flip][:, [0, 2, 1]]
    assert xy[:, 0].min() < 0 and xy[:, 1].min() < 0      # overhangs the image: scissor
    check_tiling(xy, tris, width, height, check)


def test_fill_rule_ties_by_hand():
    # A square of two triangles with corners on pixel centres: centres on the left and top
    # sides are in, on the right and bottom sides out; the diagonal's centres go to one.
    xy = np.array([[2.5, 1.5], [6.5, 1.5], [6.5, 5.5], [2.5, 5.5]])
    tris = np.array([[0, 1, 2], [0, 2, 3]])
    width, height = 10, 8
    both = np.zeros((height, width), int)
    for t in range(2):
        both += draw(xy, tris[t:t + 1], width, height)[0][..., 0] == 1.0
    expect = np.zeros((height, width), int)
    expect[1:5, 2:6] = 1          # rows 1..4 (y 1.5 .. 4.5), columns 2..5 (x 2.5 .. 5.5)
    np.testing.assert_array_equal(both, expect)


def test_fill_rule_tie_on_a_shared_sloped_edge():
    # Two triangles sharing the edge (4.5, 1.5)-(-1.5, 10.5) (dx/dy = -2/3), which passes
    # through the pixel centres (2.5, 4.5) and (0.5, 7.5). The edge is the right edge of
    # the upper-left triangle and the left edge of the lower-right one, so by the top-left
    # rule those two centres belong to the lower-right triangle only.
    xy = np.array([[-1.5, 1.5], [4.5, 1.5], [-1.5, 10.5], [4.5, 10.5]])
    width, height = 8, 12
    upper_left = draw(xy, [[0, 1, 2]], width, height)[0][..., 0] == 1.0
    lower_right = draw(xy, [[1, 3, 2]], width, height)[0][..., 0] == 1.0
    for row, col in ((4, 2), (7, 0)):
        assert not upper_left[row, col], f"centre ({col + 0.5}, {row + 0.5}) is on its right edge"
        assert lower_right[row, col], f"centre ({col + 0.5}, {row + 0.5}) is on its left edge"


# ------------------------------------------------------------------------ (b) depth order


TWO = np.array([[2.25, 3.5], [30.5, 6.75], [12.0, 29.25],        # triangle 0
                [5.5, 26.0], [9.75, 2.5], [29.0, 24.5]])         # triangle 1


@pytest.mark.parametrize("order", [[0, 1], [1, 0]])
def test_zbuffer_nearer_wins_in_both_orders(order):
    width, height = 32, 32
    z = np.array([0.2, 0.3, 0.25, 0.6, 0.7, 0.65])    # triangle 0 nearer everywhere
    tris = np.array([[0, 1, 2], [3, 4, 5]])[order]
    colours = np.array([[1, 0, 0], [0, 1, 0]], np.float32)[order]
    img, depth, _ = draw(TWO, tris, width, height, z=z, colours=colours, zbuf=True)
    m0 = reference_cover(TWO[:3], width, height)
    m1 = reference_cover(TWO[3:], width, height)
    assert (m0 & m1).sum() > 30
    assert np.all(img[m0][:, 0] == 1) and np.all(img[m0][:, 1] == 0)
    assert np.all(img[m1 & ~m0][:, 1] == 1)
    # The depth buffer holds the nearer plane z(x, y) (screen-linear z/w) at each centre.
    px, py = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    for m, k in ((m0, 0), (m1 & ~m0, 3)):
        a = np.c_[TWO[k:k + 3], np.ones(3)]
        coef = np.linalg.solve(a, z[k:k + 3])
        plane = coef[0] * px + coef[1] * py + coef[2]
        np.testing.assert_allclose(depth[m], plane[m], rtol=0, atol=1e-12)
    assert np.all(np.isinf(depth[~(m0 | m1)]))


@pytest.mark.parametrize("order", [[0, 1], [1, 0]])
def test_painter_last_drawn_wins(order):
    width, height = 32, 32
    z = np.array([0.2, 0.3, 0.25, 0.6, 0.7, 0.65])
    tris = np.array([[0, 1, 2], [3, 4, 5]])[order]
    colours = np.array([[1, 0, 0], [0, 1, 0]], np.float32)[order]
    img, _, _ = draw(TWO, tris, width, height, z=z, colours=colours, zbuf=False)
    m0 = reference_cover(TWO[:3], width, height)
    m1 = reference_cover(TWO[3:], width, height)
    last = [m0, m1][order[1]]
    channel = order[1]
    assert np.all(img[last][:, channel] == 1) and np.all(img[last][:, 1 - channel] == 0)


def render(data, threads=1):
    return pipeline.render(scene_from_dict(data), threads=threads)


def test_zbuffer_through_the_pipeline_both_object_orders():
    # Two planes facing the camera: a small red one in front of a wide blue one.
    near = {"primitive": {"type": "plane", "size": 2.0},
            "material": {"shading": "unlit", "diffuse": [1, 0, 0]},
            "transform": {"rotate": [90, 0, 0], "translate": [0, 0, 0.5]}}
    far = {"primitive": {"type": "plane", "size": 10.0},
           "material": {"shading": "unlit", "diffuse": [0, 0, 1]},
           "transform": {"rotate": [90, 0, 0], "translate": [0, 0, -1]}}
    images = []
    for objects in ([near, far], [far, near]):
        for visibility in ("zbuffer", "painter"):
            images.append(render({"image": {"width": 32, "height": 32}, "lights": [],
                                  "objects": objects, "render": {"visibility": visibility}}))
    for img in images:
        assert tuple(img[16, 16]) == (255, 0, 0)     # the near plane covers the centre
        assert tuple(img[16, 1]) == (0, 0, 255)      # the far plane shows beside it
    for img in images[1:]:
        np.testing.assert_array_equal(img, images[0])


# ------------------------------------------------------------------------ (c) interpolation


def perspective_quad():
    """An eye-space quad receding from the camera (at the origin, looking down -z)."""
    p = np.array([[-1.5, -1.0, -2.0], [1.5, -1.0, -2.0], [1.5, 1.0, -8.0], [-1.5, 1.0, -8.0]])
    return p, np.array([[0, 1, 2], [0, 2, 3]])


LINEAR = np.array([[0.1, 0.2, -0.05, 0.5], [-0.15, 0.05, 0.02, 0.6], [0.05, -0.1, -0.08, 0.3]])


def attribute(p):
    return np.c_[p, np.ones(len(p))] @ LINEAR.T


def quad_screen(width, height, fov=60.0):
    p, tris = perspective_quad()
    proj = transforms.perspective(fov, width / height, 0.5, 50.0)
    clip = (proj @ np.c_[p, np.ones(4)].T).T
    w = clip[:, 3]
    xy = transforms.to_window(clip[:, :2] / w[:, None], width, height)
    return p, tris, xy, clip[:, 2] / w, 1.0 / w


@pytest.mark.parametrize("persp", [True, False])
def test_interpolation_perspective_correct_and_affine(persp):
    width, height, fov = 48, 40, 60.0
    p, tris, xy, z, q = quad_screen(width, height, fov)
    a = attribute(p)
    sattrs = a * q[:, None] if persp else a.copy()
    buf = np.full((height, width, 3), -1.0, np.float32)
    img, _, _ = draw(xy, tris, width, height, z=z, q=q, mode=shading.GOURAUD,
                     attrs=np.ascontiguousarray(sattrs), persp=persp, buffer=buf)
    covers = [reference_cover(xy[t], width, height) for t in tris]
    cover = covers[0] | covers[1]
    assert cover.sum() > 300
    assert np.all((img[..., 0] != -1) == cover)
    px, py = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    # Analytic: intersect the eye ray through each pixel centre with the quad's plane.
    t_half = math.tan(math.radians(fov) / 2)
    d = np.stack([(2 * px / width - 1) * t_half * width / height,
                  (1 - 2 * py / height) * t_half, -np.ones_like(px)], axis=-1)
    n = np.cross(p[1] - p[0], p[2] - p[0])
    hit = d * ((n @ p[0]) / (d @ n))[..., None]
    exact = attribute(hit.reshape(-1, 3)).reshape(height, width, 3)
    # Screen-linear: the plane through the three window-space vertex values.
    affine = np.zeros_like(exact)
    for t, m in zip(tris, covers):
        coef = np.linalg.solve(np.c_[xy[t], np.ones(3)], a[t])      # (3, 3)
        val = np.stack([px, py, np.ones_like(px)], axis=-1) @ coef
        affine[m] = val[m]
    expect = exact if persp else affine
    np.testing.assert_allclose(img[cover], expect[cover], rtol=1e-6, atol=0)
    # The two interpolations really differ here (the test tells them apart).
    assert np.abs(exact[cover] - affine[cover]).max() > 0.02


def test_pipeline_gouraud_perspective_flag_changes_the_image():
    # Whole pipeline: a receding floor with vertex colours (gouraud, a point light) looks
    # different with perspective_correct false.
    imgs = [render({
        "image": {"width": 40, "height": 32},
        "camera": {"eye": [0, 1, 5], "target": [0, -1, -2]},
        "lights": [{"type": "point", "position": [0, 0.5, 2]}],
        "objects": [{"primitive": {"type": "plane", "size": 8.0},
                     "material": {"shading": "gouraud", "diffuse": [0.9, 0.7, 0.5]},
                     "transform": {"translate": [0, -1, -2]}}],
        "render": {"perspective_correct": pc}}) for pc in (True, False)]
    assert np.abs(imgs[0].astype(int) - imgs[1].astype(int)).max() >= 3


# ------------------------------------------------------------------------ (d) banding


def random_triangles(rng, n, width, height):
    # Mostly small triangles (some off the image) plus ten large ones across many bands.
    centre = rng.uniform([0, -5], [width, height + 5], (n, 2))
    xy = np.repeat(centre, 3, axis=0) + rng.normal(scale=6, size=(3 * n, 2))
    xy[:30] = rng.uniform([-20, -20], [width + 20, height + 20], (30, 2))
    return quantize(xy), np.arange(3 * n).reshape(n, 3)


@pytest.mark.parametrize("seed", [0, 1])
def test_bin_triangles_lists_touched_bands_in_order(seed):
    rng = np.random.default_rng(seed)
    width, height = 50, 5 * BAND_ROWS + 7          # a last, partial band
    xy, tris = random_triangles(rng, 200, width, height)
    screen = np.c_[xy, np.zeros((len(xy), 2))]
    start, lists = bands.bin_triangles(screen, tris.astype(np.int32), height)
    nb = (height + BAND_ROWS - 1) // BAND_ROWS
    assert len(start) == nb + 1 and start[0] == 0 and start[-1] == len(lists)
    y = xy[tris][:, :, 1]
    rows = np.arange(height) + 0.5
    # Scanline j is touched when y_min <= j + 0.5 < y_max (the top-left rule in y).
    touched = (y.min(axis=1)[:, None] <= rows) & (rows < y.max(axis=1)[:, None])
    for b in range(nb):
        want = np.flatnonzero(touched[:, b * BAND_ROWS:(b + 1) * BAND_ROWS].any(axis=1))
        got = lists[start[b]:start[b + 1]]
        np.testing.assert_array_equal(got, want)     # all of them, in drawing order


@pytest.mark.parametrize("zbuf", [False, True])
def test_binned_bands_render_like_one_pass(zbuf):
    rng = np.random.default_rng(11)
    width, height = 45, 4 * BAND_ROWS + 3
    xy, tris = random_triangles(rng, 150, width, height)
    z = rng.uniform(-0.9, 0.9, len(xy))
    colours = rng.uniform(0, 1, (len(tris), 3))
    screen = np.c_[xy, z, np.ones(len(xy))]
    binned = bands.bin_triangles(screen, tris.astype(np.int32), height)
    nb = binned[0].shape[0] - 1
    ref, ref_depth, ref_counts = draw(xy, tris, width, height, z=z, colours=colours, zbuf=zbuf)
    got, got_depth, got_counts = draw(xy, tris, width, height, z=z, colours=colours, zbuf=zbuf,
                                      band_lists=binned,
                                      band_order=np.arange(nb)[::-1].astype(np.int64))
    np.testing.assert_array_equal(got, ref)
    np.testing.assert_array_equal(got_counts, ref_counts)
    assert (ref.sum(axis=2) > 0).sum() > 0.5 * width * height


def busy_scene(visibility):
    """Overlapping shapes of every shading kind across all bands, a point light."""
    return {
        "image": {"width": 61, "height": 6 * BAND_ROWS + 5, "background": [0.1, 0.2, 0.3]},
        "camera": {"eye": [0.5, 1.0, 4.0], "fov": 50},
        "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
                   {"type": "directional", "direction": [-1, -1, -1]},
                   {"type": "point", "position": [1, 2, 3], "color": [0.8, 0.8, 0.6],
                    "attenuation": [1, 0.1, 0.02]}],
        "objects": [
            {"primitive": {"type": "torus_knot", "segments": 120, "tube_segments": 8},
             "material": {"shading": "phong", "diffuse": [0.7, 0.5, 0.3], "specular": 0.4,
                          "shininess": 10}},
            {"primitive": {"type": "sphere", "radius": 0.8, "segments": 16, "rings": 8},
             "material": {"shading": "gouraud", "diffuse": [0.2, 0.6, 0.9]},
             "transform": {"translate": [0.4, -0.3, 0.2]}},
            {"primitive": {"type": "cube", "size": 0.9},
             "material": {"shading": "flat", "diffuse": [0.9, 0.9, 0.2]},
             "transform": {"translate": [-0.8, 0.5, -0.5], "rotate": [20, 30, 10]}},
            {"primitive": {"type": "plane", "size": 6},
             "material": {"shading": "unlit", "diffuse": [0.3, 0.3, 0.3]},
             "transform": {"translate": [0, -1.2, 0]}},
        ],
        "render": {"visibility": visibility, "cull": "none"},
    }


@pytest.mark.parametrize("visibility", ["zbuffer", "painter"])
def test_threads_give_bit_identical_images(visibility):
    scene = busy_scene(visibility)
    one = render(scene, threads=1)
    two = render(scene, threads=2)
    np.testing.assert_array_equal(one, two)
    assert len(np.unique(one.reshape(-1, 3), axis=0)) > 50     # a busy image


# ------------------------------------------------------------------------ (e) resolve


def resolve_reference(colour, s):
    c = np.nan_to_num(colour.astype(np.float64), nan=0.0, posinf=1.0, neginf=0.0)
    c = np.clip(c, 0.0, 1.0)
    h, w = c.shape[0] // s, c.shape[1] // s
    mean = c.reshape(h, s, w, s, 3).mean(axis=(1, 3))
    return np.floor(255.0 * mean + 0.5).astype(np.uint8)


def boundary_values():
    """For every k, the float32 values nearest to (k + 0.5) / 255 and their neighbours."""
    vals = []
    for k in range(255):
        c = np.float32((k + 0.5) / 255.0)
        vals += [np.nextafter(c, np.float32(-1)), c, np.nextafter(c, np.float32(2))]
    return np.array(vals, np.float32)


def test_resolve_single_sample_boundaries():
    vals = boundary_values()
    extra = np.array([np.nan, -np.nan, np.inf, -np.inf, -0.0, 0.0, 1.0, 0.5, -0.25, 1.75,
                      np.float32(1e-30), np.nextafter(np.float32(1), np.float32(2))],
                     np.float32)
    flat = np.concatenate([vals, extra])
    flat = np.concatenate([flat, np.zeros((-len(flat)) % 3, np.float32)])
    colour = flat.reshape(1, -1, 3)
    got = resolve.resolve(colour, 1)
    np.testing.assert_array_equal(got, resolve_reference(colour, 1))
    # The boundaries bite: the value just below (k + 0.5) / 255 rounds to k, just above to
    # k + 1, whatever float32 rounding would have done.
    k = np.repeat(np.arange(255), 3).reshape(-1, 3)
    exact = 255.0 * vals.astype(np.float64).reshape(-1, 3)
    np.testing.assert_array_equal(got.reshape(-1, 3)[:255] == k + 1, exact >= k + 0.5)   # 0.5 itself: half up
    # 255 * 0.5 = 127.5 exactly: rounds half up.
    assert resolve.resolve(np.full((1, 1, 3), 0.5, np.float32), 1)[0, 0, 0] == 128
    assert np.all(resolve.resolve(np.full((1, 1, 3), np.nan, np.float32), 1) == 0)


RULES = {   # resolve.pixel_rule arguments: version 1's, and version 2's colour steps
    "version 1": dict(),
    "srgb": dict(srgb=True),
    "reinhard, exposure -1": dict(reinhard=True, exposure=-1.0),
    "srgb, reinhard, exposure 0.5": dict(srgb=True, reinhard=True, exposure=0.5),
    "exposure 1 alone": dict(exposure=1.0),
}


@pytest.mark.parametrize("name", list(RULES))
def test_a_pixel_written_as_bytes_is_the_resolve_of_its_float32_sample(name):
    """resolve.pixel_byte (what a bytes_out kernel writes) against the resolve of a
    float32 sample buffer holding the same values, at every rounding boundary, for
    float64 values a float32 buffer would round, and for NaN, infinities, negatives."""
    rng = np.random.default_rng(7)
    half = (np.arange(255) + 0.5) / 255.0     # float64 boundaries, which float32 moves
    values = np.concatenate([
        boundary_values().astype(np.float64), half, np.nextafter(half, -1.0),
        np.nextafter(half, 2.0), rng.uniform(-0.5, 3.0, 3000),
        [np.nan, np.inf, -np.inf, -0.0, 0.0, 1.0, 0.5, 1e300, -1e-30, 1e-45]])
    values = np.concatenate([values, np.zeros((-len(values)) % 3)])
    with np.errstate(over="ignore"):          # 1e300 is inf in float32, as in the buffer
        samples = values.astype(np.float32).reshape(1, -1, 3)
    kwargs = RULES[name]
    if kwargs:
        want = resolve.resolve_mapped(samples, 1, kwargs.get("srgb", False),
                                      kwargs.get("reinhard", False), kwargs.get("exposure", 0.0))
    else:
        want = resolve.resolve(samples, 1)
    rule = resolve.pixel_rule(**kwargs)
    as_tuple = (rule[0] != 0.0, rule[1], rule[2] != 0.0, rule[3] != 0.0)
    got = np.array([resolve.pixel_byte(v, as_tuple) for v in values], np.uint8)
    np.testing.assert_array_equal(got, want.reshape(-1))


@pytest.mark.parametrize("name, sets", [
    ("shading_modes", []),                      # unlit, flat, gouraud, phong
    ("painter", []),                            # painter's order: the last write is kept
    ("color_srgb", []),                         # sRGB encoding
    ("mixed_lights", []),                       # reinhard and an exposure
    ("shading_modes", ["image.color_space=srgb", "image.exposure=-0.5"]),
])
def test_the_kernels_own_pixels_are_the_resolve_of_the_sample_buffer(name, sets):
    """A bytes_out variant (one sample a pixel, nothing blended, no outputs) writes the
    8-bit image in the raster kernel; the same scene drawn into a float32 sample buffer
    and resolved (asked for with sample_dtype) gives the same bits, at 1 and 2 threads."""
    import renderer

    path = ROOT / "scenes" / f"{name}.yaml"
    scene = renderer.load_scene(path, ["image.width=160", "image.height=120", *sets])
    assert variants.variant_for(scene).bytes_out
    resolved = pipeline.render(scene, threads=2, sample_dtype=np.float32)
    assert len(np.unique(resolved.reshape(-1, 3), axis=0)) > 20      # a real picture
    for threads in (1, 2):
        np.testing.assert_array_equal(pipeline.render(scene, threads=threads), resolved)


@pytest.mark.parametrize("name, sets", [
    ("supersampling", []),                                   # 4 x 4 samples, z-buffered
    ("supersampling", ["render.samples=2", "image.height=37"]),  # a short last band
    ("supersampling", ["render.samples=4", "image.color_space=srgb"]),   # mapped colour
    ("painter", ["render.samples=2"]),                       # no z-buffer
    ("transparency_glass", []),                              # blended: one sample
    ("transparency_glass", ["render.samples=2", "image.tonemap=reinhard"]),
])
def test_band_buffers_give_the_pixels_of_the_whole_sample_buffer(name, sets):
    """Resolved band by band with nothing else reading the samples, the threads draw
    into band buffers of their own (pipeline._render, ``banded``); the same scene drawn
    into the whole sample buffer (asked for with sample_dtype) gives the same bits, at
    1 and 2 threads."""
    import renderer

    path = ROOT / "scenes" / f"{name}.yaml"
    scene = renderer.load_scene(path, ["image.width=160", "image.height=120", *sets])
    variant = variants.variant_for(scene)
    assert not variant.bytes_out
    assert BAND_ROWS % scene.render.samples == 0       # resolved band by band
    whole = pipeline.render(scene, threads=2, sample_dtype=np.float32)
    assert len(np.unique(whole.reshape(-1, 3), axis=0)) > 20      # a real picture
    for threads in (1, 2):
        np.testing.assert_array_equal(pipeline.render(scene, threads=threads), whole)


@pytest.mark.parametrize("s", [1, 2, 3, 4])
def test_resolve_matches_float64_reference(s):
    rng = np.random.default_rng(s)
    h, w = 9, 7
    colour = rng.uniform(-0.3, 1.3, (h * s, w * s, 3)).astype(np.float32)
    picks = rng.integers(0, colour.size, colour.size // 3)
    colour.reshape(-1)[picks] = rng.choice(boundary_values(), len(picks))
    colour.reshape(-1)[rng.integers(0, colour.size, 20)] = np.nan
    colour.reshape(-1)[rng.integers(0, colour.size, 5)] = np.inf
    colour[0:s, 0:s, :] = 0.5                      # a mean of exactly 127.5
    got = resolve.resolve(colour, s)
    ref = resolve_reference(colour, s)
    assert got.shape == (h, w, 3) and got.dtype == np.uint8
    if s in (1, 2, 4):
        # Sums of s*s float32 values in [0, 1] and the mean are exact in float64 here.
        np.testing.assert_array_equal(got, ref)
    else:
        # 1/9 is inexact: allow a difference only where the mean lies within 1e-9 of a
        # rounding boundary.
        mean = np.clip(np.nan_to_num(colour.astype(np.float64), nan=0, posinf=1), 0, 1)
        mean = 255 * mean.reshape(h, s, w, s, 3).mean(axis=(1, 3))
        near = np.abs(mean - np.floor(mean) - 0.5) < 1e-9
        assert np.all((got == ref) | near)
        assert np.all(np.abs(got.astype(int) - ref) <= 1)
    assert got[0, 0, 0] == 128
