"""Tests of renderer.images: output checks, atomic writes, reading, comparing, colour."""
import math
import os
from fractions import Fraction

import numpy as np
import pytest
from PIL import Image

from renderer import images
from renderer.errors import OutputError, ScanlineError
from renderer.images import (
    ImageDiff,
    check_image_size,
    check_output_path,
    compare,
    diff_image,
    downsample,
    format_diff,
    read_image,
    to_uint8,
    write_image,
)


def random_image(h=7, w=5, seed=0):
    return np.random.default_rng(seed).integers(0, 256, (h, w, 3), dtype=np.uint8)


def files_in(folder):
    return sorted(os.listdir(folder))


# --------------------------------------------------------------------------- paths


def test_output_error_is_a_scanline_error():
    assert issubclass(OutputError, ScanlineError)


def test_check_output_path_returns_pillow_format(tmp_path):
    assert check_output_path(tmp_path / "a.png") == "PNG"
    assert check_output_path(tmp_path / "a.jpg") == "JPEG"
    assert check_output_path(tmp_path / "a.JPEG") == "JPEG"
    assert check_output_path(tmp_path / "a.tga") == "TGA"
    assert check_output_path(tmp_path / "a.tif") == "TIFF"
    assert check_output_path(tmp_path / "a.bmp") == "BMP"


def test_check_output_path_relative_name_in_current_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert check_output_path("x.png") == "PNG"


def test_missing_folder_message(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(OutputError) as info:
        check_output_path("out/x.png")
    assert str(info.value) == "out/x.png: folder 'out' does not exist"


def test_unknown_extension_message(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(OutputError) as info:
        check_output_path("x.pnx")
    assert str(info.value) == (
        "x.pnx: unknown image format '.pnx' (known: .bmp, .jpg, .png, .tga, .tif, ...)"
    )


def test_no_extension_is_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(OutputError, match=r"^x: no file extension"):
        check_output_path("x")


def test_formats_pillow_cannot_write_rgb_are_unknown(tmp_path, monkeypatch):
    # XBM is in Pillow's SAVE table but only holds 1-bit images.
    monkeypatch.chdir(tmp_path)
    with pytest.raises(OutputError, match=r"^x\.xbm: unknown image format '\.xbm'"):
        check_output_path("x.xbm")


def test_fast_format_lookup_agrees_with_the_full_probe():
    # _format_for answers core formats without loading every plugin; it must give the
    # same answer as probing them all, for every extension Pillow knows and some it does not.
    full = images._writable_formats()
    for ext in sorted(set(Image.registered_extensions()) | {".foo", ""}):
        images._format_for.cache_clear()
        assert images._format_for(ext.lower()) == full.get(ext.lower()), ext


def test_folder_path_is_refused(tmp_path):
    (tmp_path / "d.png").mkdir()
    with pytest.raises(OutputError, match="is a folder"):
        check_output_path(tmp_path / "d.png")


# --------------------------------------------------------------------------- memory


def test_image_size_message(monkeypatch):
    monkeypatch.setattr(images, "_available_memory", lambda: 23_400_000_000)
    with pytest.raises(OutputError) as info:
        check_image_size(200000, 200000)
    # 200000^2 * (28 + 3) = 1.24e12 bytes
    assert str(info.value) == (
        "image 200000x200000 at 1 sample needs 1.2 TB of buffers; "
        "this machine has 23.4 GB available"
    )


def test_image_size_plural_samples_and_custom_cost(monkeypatch):
    monkeypatch.setattr(images, "_available_memory", lambda: 10_000)
    with pytest.raises(OutputError) as info:
        check_image_size(100, 10, samples=4, bytes_per_sample=10)
    # 1000 pixels * (4 * 10 + 3) = 43000 bytes
    assert str(info.value) == (
        "image 100x10 at 4 samples needs 43.0 kB of buffers; this machine has 10.0 kB available"
    )


def test_image_size_boundary(monkeypatch):
    need = 640 * 480 * (28 + 3)
    monkeypatch.setattr(images, "_available_memory", lambda: need)
    check_image_size(640, 480)  # exactly fits
    monkeypatch.setattr(images, "_available_memory", lambda: need - 1)
    with pytest.raises(OutputError):
        check_image_size(640, 480)


def test_image_size_skipped_when_memory_unknown(monkeypatch):
    monkeypatch.setattr(images, "_available_memory", lambda: None)
    check_image_size(10**6, 10**6, samples=16)


def test_image_size_refuses_empty_images():
    with pytest.raises(OutputError):
        check_image_size(0, 10)


def test_available_memory_reads_something_positive():
    available = images._available_memory()
    assert available is None or available > 0


# --------------------------------------------------------------------------- writing


def test_png_round_trip_is_bit_exact(tmp_path):
    image = random_image(31, 17)
    write_image(image, tmp_path / "a.png")
    back = read_image(tmp_path / "a.png")
    assert back.dtype == np.uint8 and back.shape == (31, 17, 3)
    np.testing.assert_array_equal(back, image)
    assert files_in(tmp_path) == ["a.png"]


@pytest.mark.parametrize("ext, fmt", [(".bmp", "BMP"), (".tga", "TGA"), (".tif", "TIFF")])
def test_lossless_formats_by_extension(tmp_path, ext, fmt):
    image = random_image(9, 11, seed=3)
    path = tmp_path / f"a{ext}"
    write_image(image, path)
    with Image.open(path) as opened:
        assert opened.format == fmt
    np.testing.assert_array_equal(read_image(path), image)


def test_jpeg_by_extension_is_high_quality(tmp_path):
    # A smooth gradient: JPEG at quality 95 stays within a few levels.
    y, x = np.mgrid[0:32, 0:48]
    image = np.stack([x * 5, y * 7, (x + y) * 3], axis=2).astype(np.uint8)
    path = tmp_path / "a.jpg"
    write_image(image, path)
    with Image.open(path) as opened:
        assert opened.format == "JPEG"
    back = read_image(path)
    assert back.shape == image.shape
    assert compare(image, back).mean_abs < 2.0


def test_write_replaces_existing_file(tmp_path):
    path = tmp_path / "a.png"
    path.write_bytes(b"old")
    image = random_image()
    write_image(image, path)
    np.testing.assert_array_equal(read_image(path), image)
    assert files_in(tmp_path) == ["a.png"]


def test_new_file_is_not_private(tmp_path):
    # NamedTemporaryFile creates 0600; the written image should get normal permissions.
    path = tmp_path / "a.png"
    write_image(random_image(), path)
    mask = os.umask(0)
    os.umask(mask)
    assert (os.stat(path).st_mode & 0o777) == (0o666 & ~mask)


def test_failed_save_leaves_nothing_behind(tmp_path, monkeypatch):
    def broken_save(self, fp, *args, **kwargs):
        fp.write(b"partial")
        raise OSError("disk on fire")

    monkeypatch.setattr(Image.Image, "save", broken_save)
    with pytest.raises(OutputError) as info:
        write_image(random_image(), tmp_path / "a.png")
    assert str(info.value) == f"{tmp_path / 'a.png'}: cannot write image: disk on fire"
    assert files_in(tmp_path) == []


def test_unexpected_exception_also_cleans_up(tmp_path, monkeypatch):
    def broken_save(self, fp, *args, **kwargs):
        raise RuntimeError("boom")

    monkeypatch.setattr(Image.Image, "save", broken_save)
    with pytest.raises(RuntimeError):
        write_image(random_image(), tmp_path / "a.png")
    assert files_in(tmp_path) == []


def test_failed_write_keeps_existing_file(tmp_path, monkeypatch):
    path = tmp_path / "a.png"
    original = random_image(seed=1)
    write_image(original, path)
    before = path.read_bytes()

    def broken_save(self, fp, *args, **kwargs):
        fp.write(b"x" * 10)
        raise OSError("No space left on device")

    monkeypatch.setattr(Image.Image, "save", broken_save)
    with pytest.raises(OutputError):
        write_image(random_image(seed=2), path)
    assert path.read_bytes() == before
    assert files_in(tmp_path) == ["a.png"]


def test_failed_replace_leaves_nothing_behind(tmp_path, monkeypatch):
    def broken_replace(src, dst):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(images.os, "replace", broken_replace)
    with pytest.raises(OutputError, match="cannot write image: Permission denied$"):
        write_image(random_image(), tmp_path / "a.png")
    assert files_in(tmp_path) == []


def test_write_checks_path_first(tmp_path):
    with pytest.raises(OutputError, match="folder .* does not exist"):
        write_image(random_image(), tmp_path / "missing" / "a.png")
    with pytest.raises(OutputError, match="unknown image format"):
        write_image(random_image(), tmp_path / "a.pnx")
    assert files_in(tmp_path) == []


@pytest.mark.parametrize(
    "bad", [np.zeros((4, 4, 3), np.float32), np.zeros((4, 4), np.uint8),
            np.zeros((4, 4, 4), np.uint8)]
)
def test_write_refuses_wrong_arrays(tmp_path, bad):
    with pytest.raises(ValueError):
        write_image(bad, tmp_path / "a.png")
    assert files_in(tmp_path) == []


# --------------------------------------------------------------------------- reading


def test_read_converts_modes_to_rgb(tmp_path):
    rgba = np.zeros((2, 3, 4), np.uint8)
    rgba[..., :3] = random_image(2, 3)
    rgba[..., 3] = 7
    Image.fromarray(rgba, "RGBA").save(tmp_path / "rgba.png")
    np.testing.assert_array_equal(read_image(tmp_path / "rgba.png"), rgba[..., :3])

    grey = np.array([[0, 100, 255]], np.uint8)
    Image.fromarray(grey, "L").save(tmp_path / "l.png")
    np.testing.assert_array_equal(read_image(tmp_path / "l.png"), np.repeat(grey[..., None], 3, 2))

    pal = Image.fromarray(grey, "L").convert("P")
    pal.save(tmp_path / "p.png")
    back = read_image(tmp_path / "p.png")
    assert back.shape == (1, 3, 3) and back.dtype == np.uint8
    np.testing.assert_array_equal(back[..., 0], grey)


def test_read_scales_16_bit_grey(tmp_path):
    values = np.array([[0, 128, 129, 257, 386, 32896, 65535]], np.uint16)
    Image.fromarray(values).save(tmp_path / "g16.png")
    with Image.open(tmp_path / "g16.png") as opened:
        assert opened.mode.startswith("I")
    back = read_image(tmp_path / "g16.png")
    # round(v / 257): 128/257 < 0.5 <= 129/257; 386/257 = 1.502
    np.testing.assert_array_equal(back[..., 0], [[0, 0, 1, 1, 2, 128, 255]])
    np.testing.assert_array_equal(back[..., 0], back[..., 2])


def test_read_missing_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(OutputError) as info:
        read_image("nope.png")
    assert str(info.value) == "nope.png: no such file"


def test_read_garbage_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "bad.png").write_bytes(b"not an image at all")
    with pytest.raises(OutputError) as info:
        read_image("bad.png")
    assert str(info.value) == "bad.png: not an image Pillow can read"


def test_read_truncated_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write_image(random_image(64, 64), "t.png")
    data = (tmp_path / "t.png").read_bytes()
    (tmp_path / "t.png").write_bytes(data[: len(data) // 2])
    with pytest.raises(OutputError, match=r"^t\.png: cannot read image: "):
        read_image("t.png")


# --------------------------------------------------------------------------- compare


def test_compare_identical():
    a = random_image()
    d = compare(a, a.copy())
    assert d == ImageDiff(0, 0.0, math.inf, 0, 35, 0.0, 0, 0.0, True)


def test_compare_metrics_by_hand():
    a = np.zeros((2, 2, 3), np.uint8)
    b = a.copy()
    b[0, 0] = [10, 0, 0]     # pixel max diff 10
    b[0, 1] = [0, 3, 3]      # pixel max diff 3
    b[1, 1] = [0, 0, 255]    # b > a by 255
    a[1, 0] = [4, 0, 0]      # a > b: |diff| 4
    d = compare(a, b, tolerance=3)
    # channels: 10, 3, 3, 255, 4 and seven zeros (12 values)
    assert d.max_abs == 255
    assert d.mean_abs == pytest.approx((10 + 3 + 3 + 255 + 4) / 12)
    mse = (100 + 9 + 9 + 255 ** 2 + 16) / 12
    assert d.psnr == pytest.approx(10 * math.log10(255 ** 2 / mse))
    assert d.over == 3       # 10, 255 and 4 exceed 3; the 3s do not
    assert d.total == 4
    assert d.fraction == 0.75
    assert d.tolerance == 3
    assert isinstance(d.max_abs, int) and isinstance(d.over, int)


def test_compare_uint8_does_not_wrap():
    a = np.full((1, 1, 3), 0, np.uint8)
    b = np.full((1, 1, 3), 200, np.uint8)
    assert compare(a, b).max_abs == 200
    assert compare(b, a).max_abs == 200


def test_agree_at_the_max_fraction_boundary():
    a = np.zeros((2, 2, 3), np.uint8)
    b = a.copy()
    b[0, 0, 1] = 1           # one pixel of four over tolerance 0
    assert compare(a, b, 0, 0.25).agree is True
    assert compare(a, b, 0, 0.2499).agree is False
    assert compare(a, b, 0, 0.0).agree is False
    assert compare(a, b, tolerance=1).agree is True
    assert compare(a, b, tolerance=1).over == 0


def test_compare_size_mismatch_message():
    a = np.zeros((480, 640, 3), np.uint8)
    b = np.zeros((240, 320, 3), np.uint8)
    with pytest.raises(OutputError) as info:
        compare(a, b)
    assert str(info.value) == "images differ in size: 640x480 vs 320x240"
    with pytest.raises(OutputError):
        diff_image(a, b)


def test_compare_rejects_bad_limits():
    a = random_image()
    with pytest.raises(ValueError):
        compare(a, a, tolerance=-1)
    with pytest.raises(ValueError):
        compare(a, a, max_fraction=1.5)


# --------------------------------------------------------------------------- diff image


def test_diff_image_marks_exactly_the_pixels_over_tolerance():
    rng = np.random.default_rng(5)
    a = rng.integers(0, 256, (20, 30, 3), dtype=np.uint8)
    delta = rng.integers(-3, 4, (20, 30, 3))
    b = np.clip(a.astype(int) + delta, 0, 255).astype(np.uint8)
    tol = 1
    out = diff_image(a, b, tolerance=tol)
    assert out.shape == a.shape and out.dtype == np.uint8
    pixel_diff = np.abs(a.astype(int) - b.astype(int)).max(axis=2)
    over = pixel_diff > tol
    assert over.any() and (~over).any()
    np.testing.assert_array_equal(out[..., 0] == 255, over)
    assert int(np.count_nonzero(out[..., 0] == 255)) == compare(a, b, tol).over


def test_diff_image_one_level_is_plainly_visible():
    a = np.full((1, 3, 3), 255, np.uint8)   # a bright reference
    b = a.copy()
    b[0, 1, 0] = 254
    out = diff_image(a, b)
    assert tuple(out[0, 1]) == (255, 8, 0)             # heat colour, amplified
    assert tuple(out[0, 0]) == tuple(out[0, 2]) == (64, 64, 64)   # dimmed grey


def test_diff_image_heat_scales_with_difference():
    a = np.zeros((1, 3, 3), np.uint8)
    b = np.array([[[1, 0, 0], [10, 0, 0], [200, 0, 0]]], np.uint8)
    out = diff_image(a, b)
    green = out[0, :, 1].astype(int)
    assert list(green) == [8, 80, 255]
    assert (out[0, :, 0] == 255).all()


def test_diff_image_faint_within_tolerance():
    a = np.zeros((1, 2, 3), np.uint8)
    b = a.copy()
    b[0, 1] = [2, 0, 0]
    out = diff_image(a, b, tolerance=2)
    assert tuple(out[0, 0]) == (0, 0, 0)
    assert tuple(out[0, 1]) == (0, 0, 64)
    assert out[0, 1, 0] != 255


# --------------------------------------------------------------------------- format


def test_format_diff_identical():
    a = random_image()
    lines = format_diff(compare(a, a))
    assert len(lines) == 5
    assert lines[2].endswith("inf (identical)")
    assert lines[3] == "pixels over tolerance 0: 0 of 35 (0.000%)"
    assert lines[4].startswith("agree")


def test_format_diff_differ():
    a = np.zeros((10, 20, 3), np.uint8)
    b = a.copy()
    b[0, 0] = 9
    d = compare(a, b, tolerance=2, max_fraction=0.001)
    lines = format_diff(d)
    assert lines[0].split() == ["max", "abs", "difference:", "9"]
    assert lines[1].endswith(f"{27 / 600:.4f}")
    assert lines[2].endswith(f"{10 * math.log10(255 ** 2 / (243 / 600)):.2f} dB")
    assert lines[3] == "pixels over tolerance 2: 1 of 200 (0.500%)"
    assert lines[4].startswith("differ")
    assert "tolerance 2" in lines[4] and "0.100%" in lines[4]


def test_format_diff_tiny_fraction_is_not_printed_as_zero():
    d = ImageDiff(1, 1e-9, 90.0, 1, 10**7, 1e-7, 0, 0.0, False)
    assert "(<0.001%)" in format_diff(d)[3]


# --------------------------------------------------------------------------- colour


def as_image(values, dtype=np.float64):
    v = np.asarray(values, dtype=dtype).reshape(-1, 1, 1)
    return np.repeat(v, 3, axis=2)


def test_to_uint8_half_up_at_every_boundary():
    k = np.arange(255)
    mid = (k + 0.5) / 255
    np.testing.assert_array_equal(to_uint8(as_image(mid))[:, 0, 0], k + 1)
    below = np.nextafter(mid, 0) - 1e-12
    np.testing.assert_array_equal(to_uint8(as_image(below))[:, 0, 0], k)
    exact = k / 255
    np.testing.assert_array_equal(to_uint8(as_image(exact))[:, 0, 0], k)


def test_to_uint8_float32_matches_exact_rounding():
    # float32 input: the result is round-half-up of the exact 255 * c.
    c = ((np.arange(255) + 0.5) / 255).astype(np.float32)
    got = to_uint8(as_image(c, np.float32))[:, 0, 0]
    want = [math.floor(Fraction(float(x)) * 255 + Fraction(1, 2)) for x in c]
    np.testing.assert_array_equal(got, want)


def test_to_uint8_clamps_and_maps_nan_to_zero():
    values = [-1.0, -0.0, 0.0, 1.0, 1.5, 1e30, np.nan, np.inf, -np.inf, 0.5]
    got = to_uint8(as_image(values))[:, 0, 0]
    assert list(got) == [0, 0, 0, 255, 255, 255, 0, 255, 0, 128]
    assert to_uint8(as_image(values)).dtype == np.uint8
    assert to_uint8(np.zeros((2, 3, 3), np.float32)).shape == (2, 3, 3)


def test_downsample_by_hand():
    c = np.zeros((2, 4, 3), np.float32)
    c[:, :2, 0] = [[0.1, 0.2], [0.3, 0.4]]      # block (0, 0) red
    c[:, 2:, 0] = [[2.0, -1.0], [1.0, 0.5]]     # clamped to 1, 0, 1, 0.5
    c[0, 3, 1] = np.nan                          # counts as 0
    c[:, 2:, 2] = 0.8
    out = downsample(c, 2)
    assert out.shape == (1, 2, 3) and out.dtype == np.float32
    assert out[0, 0, 0] == pytest.approx(0.25)
    assert out[0, 1, 0] == pytest.approx(2.5 / 4)   # not (2 - 1 + 1 + 0.5) / 4
    assert out[0, 1, 1] == 0.0
    assert out[0, 1, 2] == pytest.approx(0.8)
    assert out[0, 0, 1] == 0.0


def test_downsample_matches_loop():
    rng = np.random.default_rng(2)
    s = 3
    c = rng.uniform(-0.2, 1.2, (4 * s, 5 * s, 3)).astype(np.float32)
    out = downsample(c, s)
    want = np.empty((4, 5, 3))
    for y in range(4):
        for x in range(5):
            want[y, x] = np.clip(c[y * s:(y + 1) * s, x * s:(x + 1) * s], 0, 1).mean(axis=(0, 1))
    np.testing.assert_allclose(out, want, rtol=0, atol=1e-6)


def test_downsample_by_one_is_clamp():
    c = np.array([[[-1.0, 0.5, 3.0]]], np.float32)
    np.testing.assert_array_equal(downsample(c, 1), [[[0.0, 0.5, 1.0]]])


def test_downsample_rejects_bad_shapes():
    with pytest.raises(ValueError):
        downsample(np.zeros((5, 4, 3), np.float32), 2)
    with pytest.raises(ValueError):
        downsample(np.zeros((4, 4, 3), np.float32), 0)
