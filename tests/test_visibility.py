"""The visibility kernel (renderer/raster/visibility.py): the triangle each pixel centre
sees and its depth, by the colour kernel's fill rule and depth test."""
import numpy as np
import pytest

from renderer.raster import visibility


def _screen(points):
    """(N, 4) window-space vertices from (x, y, z) rows (1/w = 1)."""
    p = np.asarray(points, dtype=np.float64)
    return np.column_stack([p, np.ones(len(p))])


def _inside(tri, x, y):
    """Reference coverage: the pixel centres strictly inside a triangle (no centre of
    these tests lies on an edge except the shared diagonal, tested apart)."""
    (ax, ay), (bx, by), (cx, cy) = tri
    d1 = (bx - ax) * (y - ay) - (by - ay) * (x - ax)
    d2 = (cx - bx) * (y - by) - (cy - by) * (x - bx)
    d3 = (ax - cx) * (y - cy) - (ay - cy) * (x - cx)
    return ((d1 > 0) & (d2 > 0) & (d3 > 0)) | ((d1 < 0) & (d2 < 0) & (d3 < 0))


def test_ids_and_depth_of_two_overlapping_triangles():
    # Triangle 0 far (z 0.5), triangle 1 near (z -0.25), overlapping in the middle.
    screen = _screen([(3.3, 2.1, 0.5), (40.7, 5.2, 0.5), (10.1, 37.9, 0.5),
                      (20.2, 10.4, -0.25), (60.9, 30.3, -0.25), (15.6, 45.8, -0.25)])
    tris = np.array([[0, 1, 2], [3, 4, 5]], np.int32)
    w, h = 64, 48
    y, x = np.mgrid[0:h, 0:w] + 0.5
    in0 = _inside(screen[:3, :2], x, y)
    in1 = _inside(screen[3:, :2], x, y)
    for zbuffer in (True, False):
        depth, ids = visibility.draw(screen, tris, w, h, zbuffer=zbuffer)
        # Either way the near triangle is drawn last, so it shows where both cover.
        expect = np.where(in1, 1, np.where(in0, 0, -1))
        assert np.array_equal(ids, expect)
        assert np.array_equal(depth, np.where(in1, -0.25, np.where(in0, 0.5, np.inf)))
    # Drawn in the other order, the z-buffer still shows the near one; the painter's
    # order shows the last drawn (the far one).
    depth, ids = visibility.draw(screen, tris[::-1].copy(), w, h, zbuffer=True)
    assert np.array_equal(ids, np.where(in1, 0, np.where(in0, 1, -1)))
    depth, ids = visibility.draw(screen, tris[::-1].copy(), w, h, zbuffer=False)
    assert np.array_equal(ids, np.where(in0, 1, np.where(in1, 0, -1)))


def test_a_split_quad_covers_every_centre_once():
    # A quad split along a diagonal through pixel centres: every centre inside the quad
    # belongs to exactly one of the two triangles (top-left rule), none to both.
    screen = _screen([(2.5, 2.5, 0), (30.5, 2.5, 0), (30.5, 30.5, 0), (2.5, 30.5, 0)])
    for tris in ([[0, 1, 2], [0, 2, 3]], [[0, 2, 1], [0, 3, 2]]):
        _, ids = visibility.draw(screen, np.array(tris, np.int32), 40, 40)
        # Rows and columns 3..30 have centres 3.5..30.5: the top and left edges (at 2.5)
        # are out of reach, the bottom and right ones (30.5) are out by the rule.
        inside = np.zeros((40, 40), bool)
        inside[3:30, 3:30] = True
        inside[2, 2:30] = True     # top edge y = 2.5: centres on it are in (top rule)
        inside[2:30, 2] = True     # left edge x = 2.5: in (left rule)
        assert np.array_equal(ids >= 0, inside)


def test_a_sloped_depth_plane_is_the_plane_at_each_centre():
    screen = _screen([(-5, -5, 0.1), (80, -5, 0.9), (-5, 80, -0.3)])
    depth, ids = visibility.draw(screen, np.array([[0, 1, 2]], np.int32), 32, 24,
                                 ids=False)
    assert ids is None
    y, x = np.mgrid[0:24, 0:32] + 0.5
    plane = 0.1 + (x + 5) * 0.8 / 85 + (y + 5) * (-0.4) / 85
    assert np.allclose(depth, plane, rtol=0, atol=1e-15)


@pytest.mark.parametrize("threads", [1, 2])
def test_threads_give_the_same_buffers(threads):
    from concurrent.futures import ThreadPoolExecutor
    rng = np.random.default_rng(3)
    pts = np.column_stack([rng.uniform(-10, 110, 300), rng.uniform(-10, 90, 300),
                           rng.uniform(-1, 1, 300)])
    screen = _screen(pts)
    tris = np.arange(300, dtype=np.int32).reshape(-1, 3)
    one = visibility.draw(screen, tris, 100, 80)
    with ThreadPoolExecutor(threads) as pool:
        many = visibility.draw(screen, tris, 100, 80, pool=pool, threads=threads)
    assert np.array_equal(one[0], many[0]) and np.array_equal(one[1], many[1])
    assert (one[1] >= 0).mean() > 0.5


# ------------------------------------------------------------------ the alpha test


def _alpha_setup(alphas, cutoff, opacity=1.0, blend=False, filter="nearest"):
    """Two triangles covering a 32 x 8 image, uv across it (q = 1: orthographic), one
    material with an alpha texture of one row of texels ``alphas``."""
    from renderer import shading, textures

    rgba = np.ones((1, len(alphas), 4))
    rgba[0, :, 3] = alphas
    tex = textures.make_texture(rgba, filter, "clamp")
    pack = textures.pack([tex, tex.alpha])
    table = shading.material_table([])
    table[0, shading.MAT_ALPHA_CUTOFF] = -1.0 if cutoff is None else cutoff
    table[0, shading.MAT_OPACITY] = opacity
    table[0, shading.MAT_BLEND] = 1.0 if blend else 0.0
    table[0, shading.MAT_ALPHA_MAP_KIND] = 1   # kinds.TEX_IMAGE
    table[0, shading.MAT_ALPHA_MAP] = 1
    screen = _screen([(0, 0, 0.5), (32, 0, 0.5), (32, 8, 0.5), (0, 8, 0.5)])
    suv = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float64)
    tris = np.array([[0, 1, 2], [0, 2, 3]], np.int32)
    alpha = visibility.AlphaTest(suv, np.zeros(2, np.int32), table, pack.arrays)
    return screen, tris, alpha


def test_alpha_test_cuts_below_the_cutoff_and_keeps_the_rest():
    from renderer.kinds import TEX_IMAGE

    assert TEX_IMAGE == 1
    screen, tris, alpha = _alpha_setup([0.0, 0.3, 0.6, 1.0], cutoff=0.5)
    depth, ids = visibility.draw(screen, tris, 32, 8, alpha=alpha)
    kept = np.isfinite(depth)
    # Texel k covers columns 8k .. 8k + 7: the first two are cut, the last two kept.
    assert not kept[:, :16].any() and kept[:, 16:].all()
    assert (ids[:, :16] == -1).all() and (ids[:, 16:] >= 0).all()
    # Opacity scales alpha: 0.6 * 0.8 < 0.5 cuts the third texel too.
    screen, tris, alpha = _alpha_setup([0.0, 0.3, 0.6, 1.0], cutoff=0.5, opacity=0.8)
    depth, _ = visibility.draw(screen, tris, 32, 8, ids=False, alpha=alpha)
    assert not np.isfinite(depth[:, :24]).any() and np.isfinite(depth[:, 24:]).all()
    # Without the alpha test the same triangles cover everything.
    depth, _ = visibility.draw(screen, tris, 32, 8, ids=False)
    assert np.isfinite(depth).all()


def test_alpha_test_skips_transparent_triangles_and_keeps_uncut_ones():
    screen, tris, alpha = _alpha_setup([0.0, 1.0], cutoff=None, blend=True)
    depth, _ = visibility.draw(screen, tris, 32, 8, ids=False, alpha=alpha)
    assert not np.isfinite(depth).any()              # transparent: no depth, no shadow
    screen, tris, alpha = _alpha_setup([0.0, 1.0], cutoff=None, blend=False)
    depth, _ = visibility.draw(screen, tris, 32, 8, ids=False, alpha=alpha)
    assert np.isfinite(depth).all()                  # opaque, no cutoff: all drawn


def test_alpha_test_magnified_bilinear_cuts_at_the_interpolated_alpha():
    # Alpha 1 then 0, bilinear and clamped: it falls linearly from u = 1/4 to 3/4, so
    # 0.5 is crossed at u = 1/2: columns 0..15 kept, 16..31 cut.
    screen, tris, alpha = _alpha_setup([1.0, 0.0], cutoff=0.5, filter="bilinear")
    depth, _ = visibility.draw(screen, tris, 32, 8, ids=False, alpha=alpha)
    kept = np.isfinite(depth)
    assert kept[:, :16].all() and not kept[:, 16:].any()
