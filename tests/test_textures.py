"""Image textures: decoding and orientation, texel addressing and wrap modes as in the
OpenGL 4.6 specification (section 8.14), box-filtered mipmaps, level-of-detail selection,
trilinear blending and the flat pack the kernels read. Expected values are worked out
here by hand (or from the specification's formulas evaluated in float64)."""
import math
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit, typeof
from PIL import Image

from renderer import textures as tx
from renderer.errors import ScanlineError

REPEAT, CLAMP, MIRROR = tx.WRAP_REPEAT, tx.WRAP_CLAMP, tx.WRAP_MIRROR
NEAREST, BILINEAR, TRILINEAR = tx.FILTER_NEAREST, tx.FILTER_BILINEAR, tx.FILTER_TRILINEAR
WRAPS = ["repeat", "clamp", "mirror"]


def grid_image(w, h):
    """A (h, w, 3) level whose texel (i, j) is (i / 16, j / 16, (i + 7 j) / 64): every
    texel distinct, rows bottom to top like load_image's."""
    j, i = np.mgrid[0:h, 0:w]
    return np.stack([i / 16.0, j / 16.0, (i + 7 * j) / 64.0], axis=2).astype(np.float32)


def packed(image, filter="bilinear", wrap="repeat", scale=(1.0, 1.0)):
    """The pack arrays of one texture made from ``image``."""
    return tx.pack([tx.make_texture(image, filter=filter, wrap=wrap, scale=scale)]).arrays


def texel(image, i, j):
    return tuple(float(c) for c in image[j, i])


def assert_colour(actual, expected, tol=1e-12):
    np.testing.assert_allclose(np.array(actual), np.array(expected, dtype=np.float64),
                               rtol=0, atol=tol)


# --------------------------------------------------------------------------- load_image


def write(tmp_path, name, picture, **options):
    path = tmp_path / name
    picture.save(path, **options)
    return path


TOP_LEFT, TOP_RIGHT = (255, 0, 0), (0, 255, 0)
BOTTOM_LEFT, BOTTOM_RIGHT = (0, 0, 255), (255, 255, 255)


def file_mode(path):
    """The Pillow mode a file opens in (the file closed again)."""
    with Image.open(path) as picture:
        return picture.mode


def two_by_two():
    """Image rows top to bottom: red green / blue white."""
    return Image.fromarray(np.array([[TOP_LEFT, TOP_RIGHT], [BOTTOM_LEFT, BOTTOM_RIGHT]],
                                    dtype=np.uint8), "RGB")


@pytest.mark.parametrize("name, options", [
    ("a.png", {}),
    ("a.bmp", {}),
    ("a.tga", {}),
    ("rle.tga", {"compression": "tga_rle"}),
    ("top.tga", {"orientation": 1}),
    ("top_rle.tga", {"orientation": 1, "compression": "tga_rle"}),
])
def test_load_image_row_zero_is_the_bottom_row(tmp_path, name, options):
    path = write(tmp_path, name, two_by_two(), **options)
    if name.startswith("top"):
        assert path.read_bytes()[17] & 0x20, "the TGA should have its origin at the top"
    elif name.endswith(".tga"):
        assert not path.read_bytes()[17] & 0x20, "the TGA should have its origin at the bottom"
    image = tx.load_image(path)
    assert image.shape == (2, 2, 3) and image.dtype == np.float32
    assert image.flags.c_contiguous
    expected = np.array([[BOTTOM_LEFT, BOTTOM_RIGHT], [TOP_LEFT, TOP_RIGHT]]) / 255.0
    np.testing.assert_array_equal(image, expected.astype(np.float32))


def test_load_image_orientation_in_texture_space(tmp_path):
    """u left to right, v bottom to top: (0.25, 0.25) is the bottom-left texel."""
    arrays = tx.pack([tx.load_texture(write(tmp_path, "a.png", two_by_two()),
                                      filter="nearest")]).arrays
    for (u, v), rgb in [((0.25, 0.25), BOTTOM_LEFT), ((0.75, 0.25), BOTTOM_RIGHT),
                        ((0.25, 0.75), TOP_LEFT), ((0.75, 0.75), TOP_RIGHT)]:
        assert_colour(tx.sample(*arrays, 0, u, v, 0.0, 0.0, 0.0, 0.0),
                      np.array(rgb) / 255.0, 1e-7)


def test_load_image_jpeg(tmp_path):
    flat = Image.new("RGB", (16, 8), (200, 100, 50))
    image = tx.load_image(write(tmp_path, "a.jpg", flat, quality=95))
    assert image.shape == (8, 16, 3)
    np.testing.assert_allclose(image, np.broadcast_to([200 / 255, 100 / 255, 50 / 255],
                                                      image.shape), atol=3 / 255)


def test_load_image_values_are_value_over_255_without_srgb_decoding(tmp_path):
    ramp = np.arange(256, dtype=np.uint8).reshape(16, 16)
    rgb = np.stack([ramp, 255 - ramp, ramp // 2], axis=2)
    image = tx.load_image(write(tmp_path, "ramp.png", Image.fromarray(rgb, "RGB")))
    expected = (rgb[::-1].astype(np.float32) / np.float32(255)).astype(np.float32)
    np.testing.assert_array_equal(image, expected)
    assert image[15, 1, 0] == np.float32(1 / 255)
    assert image.max() == 1.0 and image.min() == 0.0


def test_load_image_greyscale_is_replicated(tmp_path):
    grey = np.array([[10, 20, 30], [40, 50, 60]], dtype=np.uint8)
    for mode, picture in [("L", Image.fromarray(grey, "L")),
                          ("LA", Image.fromarray(np.stack([grey, 255 - grey], 2), "LA"))]:
        image = tx.load_image(write(tmp_path, f"{mode}.png", picture))
        assert file_mode(tmp_path / f"{mode}.png") == mode
        expected = np.repeat(grey[::-1, :, None], 3, axis=2) / np.float32(255)
        np.testing.assert_array_equal(image, expected.astype(np.float32))


def test_load_image_palette_goes_through_the_palette(tmp_path):
    picture = Image.new("P", (2, 1))
    picture.putpalette([0, 0, 0, 12, 34, 56, 200, 150, 100] + [0] * (3 * 253))
    picture.putpixel((0, 0), 1)
    picture.putpixel((1, 0), 2)
    path = write(tmp_path, "p.png", picture)
    assert file_mode(path) == "P"
    image = tx.load_image(path)
    np.testing.assert_array_equal(image[0], np.array([[12, 34, 56], [200, 150, 100]],
                                                     dtype=np.float32) / np.float32(255))


def test_load_image_palette_with_transparency(tmp_path):
    picture = Image.new("P", (2, 1))
    picture.putpalette([10, 20, 30, 40, 50, 60] + [0] * (3 * 254))
    picture.putpixel((1, 0), 1)
    path = write(tmp_path, "pt.png", picture, transparency=0)
    image = tx.load_image(path)
    np.testing.assert_array_equal(image[0] * 255, [[10, 20, 30], [40, 50, 60]])


def test_load_image_rgba_drops_alpha_without_compositing(tmp_path):
    rgba = np.array([[[10, 20, 30, 0], [40, 50, 60, 128]]], dtype=np.uint8)
    image = tx.load_image(write(tmp_path, "a.png", Image.fromarray(rgba, "RGBA")))
    assert image.shape == (1, 2, 3)
    np.testing.assert_array_equal(image[0] * 255, [[10, 20, 30], [40, 50, 60]])


def test_load_image_16_bit_grey_is_scaled_by_65535(tmp_path):
    values = np.array([[0, 1, 32768], [65535, 257, 1000]], dtype=np.uint16)
    path = write(tmp_path, "g16.png", Image.fromarray(values))
    assert file_mode(path).startswith("I")
    image = tx.load_image(path)
    expected = values[::-1].astype(np.float64) / 65535.0
    np.testing.assert_allclose(image[:, :, 0], expected, rtol=0, atol=1e-7)
    np.testing.assert_array_equal(image[:, :, 0], image[:, :, 1])
    np.testing.assert_array_equal(image[:, :, 0], image[:, :, 2])
    assert image[0, 0, 0] == 1.0  # 65535, bottom-left after the flip


@pytest.mark.parametrize("make, fragment", [
    (lambda d: d / "missing.png", "no such file"),
    (lambda d: (d / "junk.png").write_bytes(b"not an image at all") and d / "junk.png",
     "not an image Pillow can read"),
    (lambda d: d, "is a folder"),
])
def test_load_image_errors_are_one_line_naming_the_file(tmp_path, make, fragment):
    path = make(tmp_path)
    with pytest.raises(tx.TextureError) as info:
        tx.load_image(path)
    message = str(info.value)
    assert isinstance(info.value, ScanlineError)
    assert message.startswith(f"{os.fspath(path)}: ") and fragment in message
    assert "\n" not in message


def test_load_image_truncated_file(tmp_path):
    path = write(tmp_path, "big.png", Image.fromarray(
        np.random.default_rng(1).integers(0, 255, (64, 64, 3), dtype=np.uint8)))
    path.write_bytes(path.read_bytes()[:200])
    with pytest.raises(tx.TextureError, match="cannot read image"):
        tx.load_image(path)


# --------------------------------------------------------------------------- wrap_index


WRAP_TABLE = {
    # n = 4
    REPEAT: {-9: 3, -5: 3, -4: 0, -1: 3, 0: 0, 3: 3, 4: 0, 5: 1, 7: 3, 8: 0, 1001: 1},
    CLAMP: {-9: 0, -1: 0, 0: 0, 2: 2, 3: 3, 4: 3, 1001: 3},
    # period 8: 0 1 2 3 3 2 1 0 | 0 1 2 3 ...; -1 -> 0, -2 -> 1, ..., -5 -> 3, -8 -> 0
    MIRROR: {-9: 0, -8: 0, -5: 3, -4: 3, -3: 2, -2: 1, -1: 0, 0: 0, 3: 3, 4: 3, 5: 2,
             7: 0, 8: 0, 11: 3, 12: 3, 1001: 1},
}


@pytest.mark.parametrize("mode", [REPEAT, CLAMP, MIRROR])
def test_wrap_index_against_a_hand_table(mode):
    for i, expected in WRAP_TABLE[mode].items():
        assert tx.wrap_index(i, 4, mode) == expected, (mode, i)


def test_wrap_index_of_size_one():
    for mode in (REPEAT, CLAMP, MIRROR):
        for i in (-7, -1, 0, 1, 6):
            assert tx.wrap_index(i, 1, mode) == 0


@given(st.integers(-10**12, 10**12), st.integers(1, 50))
def test_wrap_index_is_in_range_and_has_its_period(i, n):
    assert 0 <= tx.wrap_index(i, n, REPEAT) < n
    assert tx.wrap_index(i + 3 * n, n, REPEAT) == tx.wrap_index(i, n, REPEAT)
    assert tx.wrap_index(i + 2 * n, n, MIRROR) == tx.wrap_index(i, n, MIRROR)
    assert tx.wrap_index(-1 - i, n, MIRROR) == tx.wrap_index(i, n, MIRROR)
    assert tx.wrap_index(i, n, CLAMP) == min(max(i, 0), n - 1)


def _wrap_reference(i, n, mode):
    """The wrap rules in Python's floored integer arithmetic."""
    if mode == CLAMP:
        return min(max(i, 0), n - 1)
    r = i % n
    return n - 1 - r if mode == MIRROR and (i // n) % 2 else r


@given(st.integers(-2**40, 2**40), st.sampled_from([1, 2, 4, 8, 256, 1024, 2**20, 3, 5, 100]))
def test_wrap_index_masks_of_a_power_of_two_agree_with_floored_division(i, n):
    """A power-of-two side wraps by a mask (no division): the same texel as the floored
    quotient and remainder, negative indices and both periods of mirror included."""
    for mode in (REPEAT, CLAMP, MIRROR):
        for k in (i, -i, i * n, -n - 1, 2 * n - 1, -2 * n):
            assert tx.wrap_index(k, n, mode) == _wrap_reference(k, n, mode), (k, n, mode)


@given(st.integers(-10**12, 10**12),
       st.one_of(st.integers(1, 50), st.sampled_from([1, 2, 4, 64, 256, 1024, 2**20])))
def test_wrap_pair_is_wrap_index_of_i_and_i_plus_1(i, n):
    """The bilinear taps' shortcut (a mask for powers of two, one division otherwise)
    selects the texels wrap_index does."""
    for mode in (REPEAT, CLAMP, MIRROR):
        for k in (i, -1, 0, n - 2, n - 1, n, -n, i * n):
            assert tx._wrap_pair(k, n, mode) == (tx.wrap_index(k, n, mode),
                                                tx.wrap_index(k + 1, n, mode)), (k, n, mode)


# --------------------------------------------------------------------------- addressing


W4, H2 = 4, 2
IMAGE42 = grid_image(W4, H2)


@pytest.mark.parametrize("wrap", WRAPS)
def test_texel_centres(wrap):
    """At the centre of texel (i, j) nearest and bilinear both return that texel exactly."""
    for filt in ("nearest", "bilinear"):
        arrays = packed(IMAGE42, filter=filt, wrap=wrap)
        for j in range(H2):
            for i in range(W4):
                u, v = (i + 0.5) / W4, (j + 0.5) / H2
                assert tx.sample(*arrays, 0, u, v, 0.0, 0.0, 0.0, 0.0) \
                    == texel(IMAGE42, i, j), (filt, i, j)


@pytest.mark.parametrize("wrap, left_edge, right_edge", [
    # texel column selected by nearest at u = 0 and at u = 1, and the pair bilinear
    # averages at u = 0 and u = 1 (x = -0.5 and x = W - 0.5)
    ("repeat", 0, 0),
    ("clamp", 0, W4 - 1),
    ("mirror", 0, W4 - 1),
])
def test_texel_edges_nearest(wrap, left_edge, right_edge):
    arrays = packed(IMAGE42, filter="nearest", wrap=wrap)
    v = 0.25  # row 0
    # Interior edges belong to the texel on their right: floor(u W) = i at u = i / W.
    for i in range(1, W4):
        assert tx.sample_nearest(*arrays, 0, 0, i / W4, v) == texel(IMAGE42, i, 0)
    assert tx.sample_nearest(*arrays, 0, 0, 0.0, v) == texel(IMAGE42, left_edge, 0)
    assert tx.sample_nearest(*arrays, 0, 0, 1.0, v) == texel(IMAGE42, right_edge, 0)
    # Just inside the borders.
    assert tx.sample_nearest(*arrays, 0, 0, 1.0 - 1e-9, v) == texel(IMAGE42, W4 - 1, 0)
    outside_left = {"repeat": W4 - 1, "clamp": 0, "mirror": 0}[wrap]
    assert tx.sample_nearest(*arrays, 0, 0, -1e-9, v) == texel(IMAGE42, outside_left, 0)


@pytest.mark.parametrize("wrap, pair_at_0, pair_at_1", [
    ("repeat", (W4 - 1, 0), (W4 - 1, 0)),
    ("clamp", (0, 0), (W4 - 1, W4 - 1)),
    ("mirror", (0, 0), (W4 - 1, W4 - 1)),
])
def test_texel_edges_bilinear_are_the_mean_of_the_two_texels(wrap, pair_at_0, pair_at_1):
    arrays = packed(IMAGE42, filter="bilinear", wrap=wrap)
    v = 0.25  # exactly on row 0's centre: only u blends

    def mean(a, b):
        return tuple((np.array(texel(IMAGE42, a, 0)) + np.array(texel(IMAGE42, b, 0))) / 2)

    for i in range(1, W4):  # halfway between centres i - 1 and i
        assert_colour(tx.sample_bilinear(*arrays, 0, 0, i / W4, v), mean(i - 1, i))
    assert_colour(tx.sample_bilinear(*arrays, 0, 0, 0.0, v), mean(*pair_at_0))
    assert_colour(tx.sample_bilinear(*arrays, 0, 0, 1.0, v), mean(*pair_at_1))


@pytest.mark.parametrize("wrap", WRAPS)
def test_bilinear_in_v_between_rows(wrap):
    arrays = packed(IMAGE42, filter="bilinear", wrap=wrap)
    u = 2.5 / W4  # column 2's centre
    halfway = (np.array(texel(IMAGE42, 2, 0)) + np.array(texel(IMAGE42, 2, 1))) / 2
    assert_colour(tx.sample_bilinear(*arrays, 0, 0, u, 0.5), halfway)
    below = {"repeat": halfway, "clamp": texel(IMAGE42, 2, 0), "mirror": texel(IMAGE42, 2, 0)}
    assert_colour(tx.sample_bilinear(*arrays, 0, 0, u, 0.0), below[wrap])


def test_bilinear_weights_at_0_3_0_7_of_a_4x4_texture():
    """x = 0.3 * 4 - 0.5 = 0.7: i0 = 0, alpha = 0.7; y = 0.7 * 4 - 0.5 = 2.3: j0 = 2,
    beta = 0.3. Weights (1 - a)(1 - b) = 0.21, a (1 - b) = 0.49, (1 - a) b = 0.09,
    a b = 0.21 on texels (0, 2), (1, 2), (0, 3), (1, 3)."""
    image = np.random.default_rng(7).random((4, 4, 3)).astype(np.float32)
    t = image.astype(np.float64)
    expected = 0.21 * t[2, 0] + 0.49 * t[2, 1] + 0.09 * t[3, 0] + 0.21 * t[3, 1]
    for wrap in WRAPS:  # all four texels are inside: the wrap mode does not matter
        arrays = packed(image, filter="bilinear", wrap=wrap)
        assert_colour(tx.sample_bilinear(*arrays, 0, 0, 0.3, 0.7), expected, 1e-12)
        assert_colour(tx.sample(*arrays, 0, 0.3, 0.7, 0.0, 0.0, 0.0, 0.0), expected, 1e-12)


@pytest.mark.parametrize("filt", ["nearest", "bilinear", "trilinear"])
@pytest.mark.parametrize("base", [1e4, 1e6, -37.0, -1e6])
def test_far_coordinates_sample_like_their_fractional_part(filt, base):
    """repeat: u = base + f samples as f does, texel-centre alignment kept."""
    image = np.random.default_rng(3).random((8, 16, 3)).astype(np.float32)
    arrays = packed(image, filter=filt, wrap="repeat")
    d = 1.0 / 16  # one texel per pixel: lambda = 0
    for f, g in [(0.3, 0.7), (0.55, 0.1), (0.01, 0.99)]:
        near = tx.sample(*arrays, 0, f, g, d, 0.0, 0.0, d)
        # base + f is not exactly representable: allow for the rounding of u itself
        # (half an ulp of base, times 16 texels, in each of u and v).
        tol = abs(base) * 2.0 ** -53 * 16 * 2 + 1e-12
        far = tx.sample(*arrays, 0, base + f, base + g, d, 0.0, 0.0, d)
        assert_colour(far, near, tol)
        if filt == "nearest":  # away from texel edges: the very same texel
            assert far == near
    # Texel centres stay texel centres far away: exact texels, not blends.
    for i in range(16):
        u = 1e6 + (i + 0.5) / 16  # exact in float64
        assert tx.sample_bilinear(*arrays, 0, 0, u, 0.5 / 8) == texel(image, i, 0)
        assert tx.sample_nearest(*arrays, 0, 0, -1e6 + (i + 0.5) / 16, 0.5 / 8) == \
            texel(image, i, 0)


def test_negative_u_samples_like_its_fraction():
    image = np.random.default_rng(4).random((4, 4, 3)).astype(np.float32)
    for filt in ("nearest", "bilinear"):
        arrays = packed(image, filter=filt, wrap="repeat")
        # -37.3 = -38 + 0.7
        assert_colour(tx.sample(*arrays, 0, -37.3, 0.4, 0, 0, 0, 0),
                      tx.sample(*arrays, 0, 0.7, 0.4, 0, 0, 0, 0), 1e-12)


def test_huge_and_non_finite_coordinates_stay_in_the_texture():
    image = grid_image(4, 4)
    for wrap in WRAPS:
        for filt in ("nearest", "bilinear"):
            arrays = packed(image, filter=filt, wrap=wrap)
            for u in (1e300, -1e300, math.inf, -math.inf, math.nan, 2.0 ** 62 + 0.0):
                colour = tx.sample(*arrays, 0, u, 0.3, 0, 0, 0, 0)
                assert all(0.0 <= c <= 1.0 for c in colour), (wrap, filt, u, colour)
    # Exactly representable huge coordinates that are multiples of the period: as 0.
    arrays = packed(image, filter="nearest", wrap="repeat")
    assert tx.sample(*arrays, 0, 2.0 ** 70, 0.3, 0, 0, 0, 0) == \
        tx.sample(*arrays, 0, 0.0, 0.3, 0, 0, 0, 0)


@settings(max_examples=200, deadline=None)
@given(st.floats(-50, 50), st.floats(-50, 50), st.integers(-20, 20), st.integers(-20, 20))
def test_repeat_is_periodic_and_mirror_is_symmetric(u, v, k, m):
    image = np.random.default_rng(5).random((4, 8, 3)).astype(np.float32)
    rep = packed(image, filter="bilinear", wrap="repeat")
    assert_colour(tx.sample_bilinear(*rep, 0, 0, u + k, v + m),
                  tx.sample_bilinear(*rep, 0, 0, u, v), 1e-9)
    mir = packed(image, filter="bilinear", wrap="mirror")
    assert_colour(tx.sample_bilinear(*mir, 0, 0, -u, v),
                  tx.sample_bilinear(*mir, 0, 0, u, v), 1e-9)
    assert_colour(tx.sample_bilinear(*mir, 0, 0, u + 2 * k, v + 2 * m),
                  tx.sample_bilinear(*mir, 0, 0, u, v), 1e-9)
    cla = packed(image, filter="bilinear", wrap="clamp")
    assert_colour(tx.sample_bilinear(*cla, 0, 0, u, v),
                  tx.sample_bilinear(*cla, 0, 0, min(max(u, 0.0), 1.0), min(max(v, 0.0), 1.0)),
                  1e-12)


def test_scale_multiplies_the_coordinates():
    image = np.random.default_rng(6).random((4, 4, 3)).astype(np.float32)
    plain = packed(image, filter="bilinear")
    scaled = packed(image, filter="bilinear", scale=(2.0, 3.0))
    for u, v in [(0.1, 0.2), (0.37, 0.81), (-0.4, 1.3)]:
        assert_colour(tx.sample(*scaled, 0, u, v, 0, 0, 0, 0),
                      tx.sample(*plain, 0, 2 * u, 3 * v, 0, 0, 0, 0), 1e-12)


def test_scale_multiplies_the_derivatives_for_the_level_of_detail():
    image = np.random.default_rng(16).random((16, 16, 3)).astype(np.float32)
    plain = packed(image, filter="trilinear")
    scaled = packed(image, filter="trilinear", scale=(2.0, 3.0))
    d = 1.2 / 16  # lambda 0.26 unscaled; scaled by 2 and 3: lambda = log2(3 * 1.2) = 1.85
    for u, v in [(0.1, 0.2), (0.37, 0.81)]:
        got = tx.sample(*scaled, 0, u, v, d, 0.0, 0.0, d)
        assert_colour(got, tx.sample(*plain, 0, 2 * u, 3 * v, 2 * d, 0.0, 0.0, 3 * d), 1e-12)
        assert np.abs(np.array(got) - tx.sample(*plain, 0, 2 * u, 3 * v, d, 0.0, 0.0, d)).max() \
            > 1e-3


def test_nearest_ignores_derivatives():
    image = np.random.default_rng(8).random((8, 8, 3)).astype(np.float32)
    arrays = packed(image, filter="nearest")
    assert tx.sample(*arrays, 0, 0.3, 0.6, 10.0, 3.0, -2.0, 7.0) == texel(image, 2, 4)


# --------------------------------------------------------------------------- mipmaps


@pytest.mark.parametrize("w, h, sizes", [
    (1024, 1024, [(1024 >> k, 1024 >> k) for k in range(11)]),
    (640, 480, [(640, 480), (320, 240), (160, 120), (80, 60), (40, 30), (20, 15), (10, 7),
                (5, 3), (2, 1), (1, 1)]),
    (5, 3, [(5, 3), (2, 1), (1, 1)]),
    (1, 7, [(1, 7), (1, 3), (1, 1)]),
    (1, 1, [(1, 1)]),
])
def test_mipmap_sizes(w, h, sizes):
    levels = tx.build_mipmaps(np.zeros((h, w, 3), dtype=np.float32))
    assert [(level.shape[1], level.shape[0]) for level in levels] == sizes
    assert all(level.dtype == np.float32 and level.shape[2] == 3 and level.flags.c_contiguous
               for level in levels)
    assert len(levels) == math.floor(math.log2(max(w, h))) + 1


@pytest.mark.parametrize("w, h", [(64, 32), (640, 480), (5, 3), (1, 7), (13, 11), (3, 1)])
def test_mipmaps_preserve_the_mean(w, h):
    image = np.random.default_rng(w * 100 + h).random((h, w, 3)).astype(np.float32)
    mean = image.astype(np.float64).mean(axis=(0, 1))
    for level in tx.build_mipmaps(image):
        np.testing.assert_allclose(level.astype(np.float64).mean(axis=(0, 1)), mean,
                                   rtol=0, atol=1e-6)


def test_mipmap_odd_sizes_use_exact_area_weights():
    """5 wide to 2 wide: output 0 covers [0, 2.5), output 1 [2.5, 5); 3 to 1: the mean."""
    row = np.array([1.0, 2.0, 4.0, 8.0, 16.0])
    image = np.zeros((1, 5, 3), dtype=np.float32)
    image[0, :, 0] = row
    levels = tx.build_mipmaps(image)
    np.testing.assert_allclose(levels[1][0, :, 0],
                               [(1 + 2 + 0.5 * 4) / 2.5, (0.5 * 4 + 8 + 16) / 2.5], rtol=1e-7)
    np.testing.assert_allclose(levels[2][0, 0, 0], row.mean(), rtol=1e-7)
    # 7 tall to 3 tall: each output covers 7/3 input rows.
    column = np.arange(1.0, 8.0)
    image = np.zeros((7, 1, 3), dtype=np.float32)
    image[:, 0, 1] = column
    level1 = tx.build_mipmaps(image)[1][:, 0, 1]
    third = 1.0 / 3.0
    expected = [(1 + 2 + third * 3) * 3 / 7,
                (2 * third * 3 + 4 + 2 * third * 5) * 3 / 7,
                (third * 5 + 6 + 7) * 3 / 7]
    np.testing.assert_allclose(level1, expected, rtol=1e-6)


def test_mipmaps_of_power_of_two_average_two_by_two_blocks():
    image = np.random.default_rng(9).random((8, 4, 3)).astype(np.float32)
    levels = tx.build_mipmaps(image)
    block = image.astype(np.float64).reshape(4, 2, 2, 2, 3).mean(axis=(1, 3))
    np.testing.assert_allclose(levels[1], block, rtol=0, atol=1e-7)


def test_checkerboard_top_level_is_its_mean():
    j, i = np.mgrid[0:64, 0:64]
    board = ((i // 8 + j // 8) % 2).astype(np.float32)
    image = np.stack([board, 1 - board, np.full_like(board, 0.25)], axis=2)
    levels = tx.build_mipmaps(image)
    assert levels[-1].shape == (1, 1, 3)
    np.testing.assert_allclose(levels[-1][0, 0], [0.5, 0.5, 0.25], rtol=0, atol=1e-7)
    # level 3 (8 x 8): each texel is exactly one 8 x 8 square of one colour
    np.testing.assert_array_equal(levels[3][:, :, 0], board[::8, ::8])


def test_build_mipmaps_rejects_bad_shapes():
    with pytest.raises(ValueError):
        tx.build_mipmaps(np.zeros((4, 4), dtype=np.float32))
    with pytest.raises(ValueError):
        tx.build_mipmaps(np.zeros((0, 4, 3), dtype=np.float32))


# --------------------------------------------------------------------------- level of detail


def spec_lambda(w, h, dudx, dvdx, dudy, dvdy):
    """OpenGL 4.6 (8.7) and (8.8): rho = max of the two footprint lengths in texels."""
    rho = max(math.hypot(w * dudx, h * dvdx), math.hypot(w * dudy, h * dvdy))
    return math.log2(rho)


def lod_arrays(w, h, scale=(1.0, 1.0)):
    return packed(np.zeros((h, w, 3), dtype=np.float32), filter="trilinear", scale=scale)


def test_lod_head_on_one_and_four_texels_per_pixel():
    arrays = lod_arrays(256, 128)
    assert tx.lod(*arrays, 0, 1 / 256, 0.0, 0.0, 1 / 128) == 0.0
    assert tx.lod(*arrays, 0, 4 / 256, 0.0, 0.0, 4 / 128) == 2.0
    assert tx.lod(*arrays, 0, 0.5 / 256, 0.0, 0.0, 0.5 / 128) == -1.0
    # The larger footprint wins: 1 texel across, 4 down.
    assert tx.lod(*arrays, 0, 1 / 256, 0.0, 0.0, 4 / 128) == 2.0
    # Scale 2 doubles every derivative: one level coarser.
    assert tx.lod(*lod_arrays(256, 128, (2.0, 2.0)), 0, 1 / 256, 0.0, 0.0, 1 / 128) == 1.0


@pytest.mark.parametrize("tilt_deg", [0.0, 30.0, 60.0, 75.0, 85.0])
@pytest.mark.parametrize("spin_deg", [0.0, 20.0, 45.0, 110.0])
def test_lod_of_a_tilted_plane_orthographic(tilt_deg, spin_deg):
    """A plane tilted by ``tilt`` about the screen's x axis under an orthographic camera
    with pixels p world units wide, its texture (L world units per repeat) rotated by
    ``spin`` in the plane: screen x moves (p, 0) across the plane, screen y moves
    (0, p / cos tilt); (u, v) = R(spin) (plane) / L."""
    w = h = 512
    p, size = 0.01, 2.0
    tilt, spin = math.radians(tilt_deg), math.radians(spin_deg)
    c, s = math.cos(spin), math.sin(spin)
    step_x = np.array([p, 0.0])
    step_y = np.array([0.0, p / math.cos(tilt)])
    rot = np.array([[c, -s], [s, c]])
    dudx, dvdx = rot @ step_x / size
    dudy, dvdy = rot @ step_y / size
    expected = spec_lambda(w, h, dudx, dvdx, dudy, dvdy)
    # The rotation keeps lengths: the closed form for a square texture.
    closed = math.log2(w * p / (size * math.cos(tilt)))
    assert expected == pytest.approx(closed, abs=1e-12)
    got = tx.lod(*lod_arrays(w, h), 0, dudx, dvdx, dudy, dvdy)
    assert got == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize("pitch_deg", [10.0, 35.0, 70.0])
def test_lod_of_a_plane_in_perspective(pitch_deg):
    """The ground plane z = 0 seen by a pinhole camera pitched down by ``pitch`` from the
    horizontal; (u, v) = (x, y) / 4 on the plane. The derivatives at a pixel come from
    ray-plane intersections one pixel apart; lod() must equal the spec's formula with a
    non-square texture (W = 256, H = 64), its footprint having cross terms."""
    W, H = 256, 64
    width, height, fov = 640, 480, math.radians(50)
    pitch = math.radians(pitch_deg)
    eye = np.array([0.3, -2.0, 3.0])
    forward = np.array([0.0, math.cos(pitch), -math.sin(pitch)])
    yaw = math.radians(25)
    rz = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0],
                   [0, 0, 1]])
    forward = rz @ forward
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    focal = (height / 2) / math.tan(fov / 2)

    def uv(x, y):
        ray = forward * focal + right * (x - width / 2) - up * (y - height / 2)
        t = -eye[2] / ray[2]
        hit = eye + t * ray
        return hit[:2] / 4.0

    arrays = lod_arrays(W, H)
    for x, y in [(320.5, 400.5), (100.5, 300.5), (600.5, 470.5)]:
        e = 1e-3  # central differences of the exact mapping
        dudx, dvdx = (uv(x + e, y) - uv(x - e, y)) / (2 * e)
        dudy, dvdy = (uv(x, y + e) - uv(x, y - e)) / (2 * e)
        assert abs(dvdx) > 1e-6 and abs(dudy) > 1e-6  # a genuinely oblique footprint
        expected = spec_lambda(W, H, dudx, dvdx, dudy, dvdy)
        assert tx.lod(*arrays, 0, dudx, dvdx, dudy, dvdy) == pytest.approx(expected,
                                                                           abs=1e-12)


def test_lod_of_zero_or_nan_derivatives_is_finite_and_negative():
    arrays = lod_arrays(16, 16)
    for d in [(0.0, 0.0, 0.0, 0.0), (math.nan, 0.0, 0.0, 0.0), (-0.0, 0.0, -0.0, 0.0)]:
        lam = tx.lod(*arrays, 0, *d)
        assert lam == tx.LOD_MIN and not math.isnan(lam)


# --------------------------------------------------------------------------- trilinear


TRI_IMAGE = np.random.default_rng(11).random((16, 16, 3)).astype(np.float32)
TRI = packed(TRI_IMAGE, filter="trilinear", wrap="repeat")


def deriv_for(lam, w=16):
    """du/dx giving lambda = lam on a w-wide texture (dv/dy zero)."""
    return 2.0 ** lam / w


@pytest.mark.parametrize("u, v", [(0.3, 0.7), (0.01, 0.5), (0.93, 0.07)])
def test_trilinear_at_1_5_is_the_even_blend_of_levels_1_and_2(u, v):
    l1 = np.array(tx.sample_bilinear(*TRI, 0, 1, u, v))
    l2 = np.array(tx.sample_bilinear(*TRI, 0, 2, u, v))
    assert np.abs(l1 - l2).max() > 1e-3  # the levels differ: the blend is visible
    got = tx.sample(*TRI, 0, u, v, deriv_for(1.5), 0.0, 0.0, 0.0)
    assert_colour(got, 0.5 * l1 + 0.5 * l2, 1e-12)
    # Same lambda with the footprint along y instead.
    got = tx.sample(*TRI, 0, u, v, 0.0, 0.0, 0.0, deriv_for(1.5))
    assert_colour(got, 0.5 * l1 + 0.5 * l2, 1e-12)
    # lambda = 1.25: a quarter of the way to level 2.
    got = tx.sample(*TRI, 0, u, v, deriv_for(1.25), 0.0, 0.0, 0.0)
    assert_colour(got, 0.75 * l1 + 0.25 * l2, 1e-12)


def test_trilinear_at_integer_lambda_is_one_level():
    for k in range(5):
        assert_colour(tx.sample(*TRI, 0, 0.37, 0.61, deriv_for(float(k)), 0.0, 0.0, 0.0),
                      tx.sample_bilinear(*TRI, 0, k, 0.37, 0.61), 1e-12)


def test_trilinear_between_level_0_and_1():
    l0 = np.array(tx.sample_bilinear(*TRI, 0, 0, 0.37, 0.61))
    l1 = np.array(tx.sample_bilinear(*TRI, 0, 1, 0.37, 0.61))
    assert_colour(tx.sample(*TRI, 0, 0.37, 0.61, deriv_for(0.5), 0.0, 0.0, 0.0),
                  0.5 * l0 + 0.5 * l1, 1e-12)


def test_trilinear_beyond_the_last_level_is_the_last_level():
    last = np.array(TRI_IMAGE, dtype=np.float64).mean(axis=(0, 1))
    for lam in (4.0, 4.5, 9.0, 100.0):
        assert_colour(tx.sample(*TRI, 0, 0.2, 0.9, deriv_for(lam), 0.0, 0.0, 0.0), last, 1e-6)
    assert_colour(tx.sample(*TRI, 0, 0.2, 0.9, math.inf, 0.0, 0.0, 0.0), last, 1e-6)


@pytest.mark.parametrize("lam", [-0.5, -3.0, 0.0])
def test_magnification_is_bilinear_at_level_0(lam):
    for u, v in [(0.3, 0.7), (0.55, 0.12)]:
        assert tx.sample(*TRI, 0, u, v, deriv_for(lam), 0.0, 0.0, 0.0) == \
            tx.sample_bilinear(*TRI, 0, 0, u, v)


def test_level_arguments_are_clamped_to_the_texture():
    for u, v in [(0.3, 0.7), (0.9, 0.05)]:
        assert tx.sample_bilinear(*TRI, 0, 99, u, v) == tx.sample_bilinear(*TRI, 0, 4, u, v)
        assert tx.sample_bilinear(*TRI, 0, -3, u, v) == tx.sample_bilinear(*TRI, 0, 0, u, v)
        assert tx.sample_nearest(*TRI, 0, 99, u, v) == tx.sample_nearest(*TRI, 0, 4, u, v)


def test_zero_derivatives_never_give_nan():
    for u, v in [(0.3, 0.7), (0.0, 0.0), (1e6, -1e6)]:
        colour = tx.sample(*TRI, 0, u, v, 0.0, 0.0, 0.0, 0.0)
        assert not any(math.isnan(c) for c in colour)
        assert colour == tx.sample_bilinear(*TRI, 0, 0, u, v)


@pytest.mark.parametrize("filt", ["nearest", "bilinear", "trilinear"])
@pytest.mark.parametrize("wrap", WRAPS)
def test_one_by_one_textures_are_constant(filt, wrap):
    image = np.array([[[0.25, 0.5, 0.75]]], dtype=np.float32)
    tex = tx.make_texture(image, filter=filt, wrap=wrap)
    assert len(tex.levels) == 1
    arrays = tx.pack([tex]).arrays
    for u, v, d in [(0.0, 0.0, 0.0), (0.5, 0.5, 1.0), (-3.7, 12.2, 100.0), (1.0, 1.0, 1e-3)]:
        assert tx.sample(*arrays, 0, u, v, d, 0.0, 0.0, d) == (0.25, 0.5, 0.75)
    assert tx.sample_height_gradient(*arrays, 0, 0.3, 0.3) == (0.0, 0.0)


# --------------------------------------------------------------------------- bump gradient


def test_height_gradient_of_a_ramp():
    """Luminance rising linearly with u (slope k per unit u over the interior): dh/du = k
    (times the scale), dh/dv = 0; a ramp in v likewise."""
    w, h = 32, 16
    ramp = ((np.arange(w) + 0.5) / w * 0.5).astype(np.float32)  # h(u) = 0.5 u at centres
    image = np.zeros((h, w, 3), dtype=np.float32)
    image[:, :, :] = ramp[None, :, None]
    arrays = packed(image, filter="bilinear", wrap="clamp")
    dhdu, dhdv = tx.sample_height_gradient(*arrays, 0, 0.41, 0.5)
    assert dhdu == pytest.approx(0.5, abs=1e-6) and dhdv == pytest.approx(0.0, abs=1e-12)
    scaled = packed(image, filter="bilinear", wrap="clamp", scale=(0.5, 3.0))
    dhdu, dhdv = tx.sample_height_gradient(*scaled, 0, 0.8, 0.1)
    assert dhdu == pytest.approx(0.25, abs=1e-6) and dhdv == pytest.approx(0.0, abs=1e-12)
    # A ramp in v through one channel only: luminance is the mean of r, g, b.
    image = np.zeros((h, w, 3), dtype=np.float32)
    image[:, :, 1] = ((np.arange(h) + 0.5) / h * 0.9)[:, None]
    arrays = packed(image, filter="nearest", wrap="repeat")  # the gradient is bilinear anyway
    dhdu, dhdv = tx.sample_height_gradient(*arrays, 0, 0.3, 0.45)
    assert dhdu == pytest.approx(0.0, abs=1e-12) and dhdv == pytest.approx(0.3, abs=1e-6)


def test_height_gradient_matches_central_differences_of_bilinear_samples():
    image = np.random.default_rng(12).random((8, 8, 3)).astype(np.float32)
    arrays = packed(image, filter="trilinear", scale=(2.0, 3.0))
    u, v = 0.23, 0.61
    us, vs = 2 * u, 3 * v

    def height(a, b):
        return sum(tx.sample_bilinear(*arrays, 0, 0, a, b)) / 3

    expected_u = (height(us + 1 / 8, vs) - height(us - 1 / 8, vs)) * 8 / 2 * 2
    expected_v = (height(us, vs + 1 / 8) - height(us, vs - 1 / 8)) * 8 / 2 * 3
    got = tx.sample_height_gradient(*arrays, 0, u, v)
    assert got == pytest.approx((expected_u, expected_v), abs=1e-12)


# --------------------------------------------------------------------------- pack


def test_empty_pack_has_the_kernel_dtypes():
    empty = tx.pack([])
    assert len(empty) == 0
    expect = [((0, 3), np.float32), ((0, 3), np.int64), ((0, 4), np.int64),
              ((0, 2), np.float64)]
    for array, (shape, dtype) in zip(empty.arrays, expect):
        assert array.shape == shape and array.dtype == dtype and array.flags.c_contiguous
    full = tx.pack([tx.make_texture(grid_image(4, 4))])
    # One Numba signature for both: the kernels compile once.
    assert [typeof(a) for a in empty.arrays] == [typeof(a) for a in full.arrays]


@njit(cache=False)
def _kernel(texels, levels, textures, scales, t, us, vs, out):
    """A stand-in for a raster kernel: one sample per entry, from compiled code."""
    for k in range(us.shape[0]):
        r, g, b = tx.sample(texels, levels, textures, scales, t, us[k], vs[k],
                            0.01, 0.0, 0.0, 0.01)
        out[k, 0] = r
        out[k, 1] = g
        out[k, 2] = b


def test_sample_runs_inside_compiled_code():
    image = np.random.default_rng(17).random((32, 32, 3)).astype(np.float32)
    arrays = packed(image, filter="trilinear", wrap="mirror", scale=(3.0, 2.0))
    us = np.linspace(-2.0, 2.0, 101)
    vs = np.linspace(3.0, -1.0, 101)
    out = np.zeros((101, 3))
    _kernel(*arrays, 0, us, vs, out)
    expected = [tx.sample(*arrays, 0, u, v, 0.01, 0.0, 0.0, 0.01) for u, v in zip(us, vs)]
    np.testing.assert_array_equal(out, np.array(expected))


def test_pack_layout_and_two_textures():
    a = tx.make_texture(grid_image(4, 2), filter="trilinear", wrap="clamp", scale=(2, 3))
    b = tx.make_texture(grid_image(3, 5)[::-1].copy(), filter="nearest", wrap="mirror")
    p = tx.pack([a, b])
    np.testing.assert_array_equal(p.levels, [[0, 4, 2], [8, 2, 1], [10, 1, 1], [11, 3, 5]])
    np.testing.assert_array_equal(p.textures, [[0, 3, CLAMP, TRILINEAR],
                                               [3, 1, MIRROR, NEAREST]])
    np.testing.assert_array_equal(p.scales, [[2, 3], [1, 1]])
    assert p.texels.shape == (26, 3) and p.texels.dtype == np.float32
    np.testing.assert_array_equal(p.texels[:8], grid_image(4, 2).reshape(8, 3))
    # Texture 1 reads its own texels, row j of its image at v = (j + 0.5) / 5.
    image_b = b.levels[0]
    for i in range(3):
        for j in range(5):
            assert tx.sample(*p.arrays, 1, (i + 0.5) / 3, (j + 0.5) / 5, 0, 0, 0, 0) == \
                texel(image_b, i, j)
    assert tx.fetch(p.texels, p.levels, 3, 2, 4) == texel(image_b, 2, 4)


def test_make_texture_validates_names():
    with pytest.raises(tx.TextureError, match="filter: must be one of nearest, bilinear"):
        tx.make_texture(grid_image(2, 2), filter="cubic")
    with pytest.raises(tx.TextureError, match="wrap: must be one of"):
        tx.make_texture(grid_image(2, 2), wrap="border")
    with pytest.raises(tx.TextureError, match="scale"):
        tx.make_texture(grid_image(2, 2), scale=(1, math.inf))
    assert tx.make_texture(grid_image(2, 2), scale=3).scale.tolist() == [3.0, 3.0]
    assert set(tx.WRAP_MODES.values()) == {0, 1, 2} and set(tx.FILTER_MODES.values()) == {0, 1, 2}


# --------------------------------------------------------------------------- load_texture


def test_load_texture_levels_per_filter(tmp_path):
    path = write(tmp_path, "t.png", Image.new("RGB", (8, 4), (10, 20, 30)))
    tx.clear_cache()
    assert len(tx.load_texture(path, filter="nearest").levels) == 1
    assert len(tx.load_texture(path, filter="bilinear").levels) == 1
    tri = tx.load_texture(path)  # trilinear by default
    assert [level.shape for level in tri.levels] == [(4, 8, 3), (2, 4, 3), (1, 2, 3), (1, 1, 3)]
    assert tri.filter == TRILINEAR and tri.wrap == REPEAT
    assert tri.scale.dtype == np.float64 and tri.scale.tolist() == [1.0, 1.0]
    assert tri.name == os.fspath(path)


def test_load_texture_decodes_an_image_once(tmp_path, monkeypatch):
    path = write(tmp_path, "t.png", Image.new("RGB", (4, 4), (10, 20, 30)))
    tx.clear_cache()
    calls = []
    real = tx.load_image
    monkeypatch.setattr(tx, "load_image", lambda p: calls.append(p) or real(p))
    first = tx.load_texture(path, wrap="clamp")
    second = tx.load_texture(tmp_path / "." / "t.png", wrap="mirror", scale=(2, 2))
    assert len(calls) == 1
    assert first.levels[0] is second.levels[0]
    assert not first.levels[0].flags.writeable
    tx.load_texture(path, filter="bilinear")  # level 0 of the pyramid serves
    assert len(calls) == 1
    # A changed file is decoded again.
    Image.new("RGB", (4, 4), (200, 20, 30)).save(path)
    os.utime(path, ns=(first_mtime := os.stat(path).st_mtime_ns, first_mtime + 10**9))
    third = tx.load_texture(path)
    assert len(calls) == 2
    assert third.levels[0][0, 0, 0] == np.float32(200 / 255)
    tx.clear_cache()


def test_load_texture_errors(tmp_path):
    with pytest.raises(tx.TextureError, match="no such file"):
        tx.load_texture(tmp_path / "nope.png")
    path = write(tmp_path, "t.png", Image.new("RGB", (2, 2)))
    with pytest.raises(tx.TextureError, match=r"t\.png: filter: must be one of"):
        tx.load_texture(path, filter="anisotropic")
