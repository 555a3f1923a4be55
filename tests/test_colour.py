"""Colour management (SCENE_FORMAT.md, "Colour"): ``image.color_space``, ``exposure`` and
``tonemap``. sRGB colour textures are decoded before filtering and mipmapping, data maps
are not; the output is exposure, tone map, clamp, encode, round; version 1 settings run
version 1's resolve (tests/test_golden.py keeps every version 1 golden unchanged).
"""
import numpy as np
import pytest
from PIL import Image

from conftest import render_dict
from renderer import pipeline, shading, textures, variants
from renderer.errors import SceneError
from renderer.raster import resolve
from renderer.scene import describe, scene_from_dict


def encode(c):
    """The contract's sRGB encoding of linear values in [0, 1], float64."""
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)


def decode(c):
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def byte(c):
    """round(255 c) as the contract writes it, of a float32 sample c."""
    return np.floor(255.0 * np.asarray(c, dtype=np.float64) + 0.5).astype(int)


def flat(colour, samples=1, **image):
    """A 16 x 16 image of an unlit square of ``colour`` filling the view."""
    return render_dict({
        "image": {"width": 16, "height": 16, **image},
        "camera": {"projection": "orthographic", "eye": [0, 0, 5], "height": 1.0},
        "lights": [],
        "render": {"samples": samples},
        "objects": [{"primitive": {"type": "plane", "size": 2.0},
                     "transform": {"rotate": [90, 0, 0]},
                     "material": {"shading": "unlit", "diffuse": colour}}]})


@pytest.mark.parametrize("c", [0.0, 0.002, 0.0031308, 0.01, 0.2, 0.5, 0.73, 1.0])
def test_a_flat_colour_renders_round_255_encode_c(c):
    image = flat([c, c, c], color_space="srgb")
    c32 = np.float32(c)
    assert np.all(image == byte(encode(c32)))
    assert image[0, 0, 0] != byte(c32) or c in (0.0, 1.0)


def test_half_linear_is_188_in_srgb():
    assert flat([0.5, 0.5, 0.5], color_space="srgb")[8, 8, 0] == 188
    assert flat([0.5, 0.5, 0.5])[8, 8, 0] == 128


def test_exposure_plus_one_doubles_linear():
    assert flat([0.2, 0.1, 0.3])[8, 8].tolist() == byte(np.float32([0.2, 0.1, 0.3])).tolist()
    assert flat([0.2, 0.1, 0.3], exposure=1)[8, 8].tolist() == byte(
        2 * np.float32([0.2, 0.1, 0.3]).astype(np.float64)).tolist()
    assert flat([0.2, 0.1, 0.3], exposure=-2)[8, 8].tolist() == byte(
        np.float32([0.2, 0.1, 0.3]).astype(np.float64) / 4).tolist()
    # In srgb: encode(2 c).
    assert flat([0.2, 0.1, 0.3], exposure=1, color_space="srgb")[8, 8].tolist() == byte(
        encode(2 * np.float32([0.2, 0.1, 0.3]).astype(np.float64))).tolist()


@pytest.mark.parametrize("c", [0.0, 0.25, 0.5, 1.0, 3.0, 40.0, 1e6])
def test_reinhard_is_c_over_one_plus_c(c):
    c64 = np.float64(np.float32(c))
    assert flat([c, c, c], tonemap="reinhard")[8, 8, 0] == byte(c64 / (1 + c64))
    assert flat([c, c, c], tonemap="reinhard", color_space="srgb")[8, 8, 0] == byte(
        encode(c64 / (1 + c64)))
    # Exposure comes before the tone map.
    assert flat([c, c, c], tonemap="reinhard", exposure=1)[8, 8, 0] == byte(
        2 * c64 / (1 + 2 * c64))


def test_clamp_clips_and_reinhard_does_not():
    bright = [4.0, 2.0, 1.0]
    assert flat(bright).reshape(-1, 3)[0].tolist() == [255, 255, 255]
    assert flat(bright, tonemap="reinhard").reshape(-1, 3)[0].tolist() == [204, 170, 128]


def test_the_srgb_byte_is_the_formula_at_every_step():
    """The compiled sRGB byte (a table search, no power) against the formula, at every
    float32 just below, at and above each of the 255 values where the byte steps, and at
    random values."""
    T = resolve.SRGB_THRESHOLDS[1:256].astype(np.float32)
    values = np.concatenate([T, np.nextafter(T, np.float32(0)), np.nextafter(T, np.float32(2)),
                             np.random.default_rng(3).uniform(0, 1, 30000).astype(np.float32),
                             np.float32([0, 1e-30, 1e-8, 0.0031308, 1])])
    samples = np.repeat(values[None, :, None], 3, axis=2)
    got = resolve.resolve_mapped(samples, 1, srgb=True)[0, :, 0]
    assert np.array_equal(got, byte(encode(values.astype(np.float64))))
    assert np.array_equal(resolve.srgb_byte(values), byte(encode(values.astype(np.float64))))


def test_samples_are_averaged_in_linear_light_before_the_mapping():
    """An edge pixel half covered by white on black is 0.5 linear: 188 in srgb (an
    average of encoded samples would give 128), and with samples straddling 1, the
    mapped pipeline averages first (version 1 clamps each sample first)."""
    samples = np.zeros((2, 2, 3), np.float32)
    samples[:, 0] = 1.0
    assert resolve.resolve_mapped(samples, 2, srgb=True)[0, 0, 0] == 188
    assert resolve.resolve(samples, 2)[0, 0, 0] == 128
    samples[:, 0] = 3.0          # 1.5 linear: white either way once clamped
    assert resolve.resolve_mapped(samples, 2, exposure=-1)[0, 0, 0] == byte(0.75)
    assert resolve.resolve(samples, 2)[0, 0, 0] == 128   # version 1: clamp, then mean
    assert np.allclose(resolve.resolve_linear(samples, 2), 1.5)


def test_the_linear_resolve_is_the_mean_with_nan_and_negatives_as_zero():
    rng = np.random.default_rng(5)
    samples = rng.uniform(-0.5, 3.0, (6, 9, 3)).astype(np.float32)
    samples[0, 0, 0] = np.nan
    expected = np.where(samples > 0, samples, 0).reshape(2, 3, 3, 3, 3).mean(axis=(1, 3))
    assert np.allclose(resolve.resolve_linear(samples, 3), expected, rtol=1e-6)
    assert np.array_equal(resolve.resolve_linear(samples, 1), np.where(samples > 0, samples, 0))
    mapped = resolve.resolve_mapped(samples, 3, srgb=True, reinhard=True, exposure=0.5)
    e = expected * 2 ** 0.5
    assert np.abs(mapped.astype(int) - byte(encode(e / (1 + e)))).max() <= 1


def checker(tmp_path, n, name="checker.png"):
    """An n x n checker of one-texel black and white squares, saved as a PNG."""
    ij = np.indices((n, n)).sum(axis=0) % 2
    Image.fromarray((ij * 255).astype(np.uint8)).convert("RGB").save(tmp_path / name)
    return name


def textured(tmp_path, texture, width, height, **image):
    """An unlit, textured square filling the view: u = x_w / width, v = 1 - y_w / height."""
    return render_dict({
        "image": {"width": width, "height": height, **image},
        "camera": {"projection": "orthographic", "eye": [0, 0, 5], "height": 2.0},
        "lights": [],
        "objects": [{"primitive": {"type": "plane", "size": 2.0},
                     "transform": {"rotate": [90, 0, 0], "scale": [width / height, 1, 1]},
                     "material": {"shading": "unlit", "diffuse": [1, 1, 1],
                                  "texture": texture}}]}, base_dir=tmp_path)


def test_a_magnified_checker_blends_in_linear_light(tmp_path):
    """2 x 2 checker, bilinear: the pixel at u = 0.5, v = 0.25 (the bottom texel row's
    centre, between a white and a black texel) is 0.5 linear: 188 in srgb, where
    blending the encoded texels would give 128."""
    tex = {"image": checker(tmp_path, 2), "filter": "bilinear", "wrap": "clamp"}
    srgb = textured(tmp_path, tex, 65, 66, color_space="srgb")
    linear = textured(tmp_path, tex, 65, 66)
    # Pixel (32, 49): x_w = 32.5 = 65 / 2, y_w = 49.5 = 0.75 * 66.
    assert srgb[49, 32].tolist() == [188, 188, 188]
    assert linear[49, 32, 0] in (127, 128)
    # The whole row: the bilinear weight of the black texel is 2u - 1/2, clamped, the
    # linear value its complement; srgb writes its encoding, linear the value itself.
    u = (np.arange(65) + 0.5) / 65
    value = 1 - np.clip(2 * u - 0.5, 0, 1)
    assert srgb[49, 0, 0] == 255 and srgb[49, -1, 0] == 0
    assert np.abs(srgb[49, :, 0].astype(int) - byte(encode(value))).max() <= 1
    assert np.abs(linear[49, :, 0].astype(int) - byte(value)).max() <= 1


def test_mipmaps_are_built_from_decoded_texels(tmp_path):
    """A 64 x 64 one-texel checker minified 4 times (trilinear, level 2, every texel the
    mean 0.5 of its decoded block): 188 in srgb, 128 in linear."""
    tex = {"image": checker(tmp_path, 64), "filter": "trilinear"}
    srgb = textured(tmp_path, tex, 16, 16, color_space="srgb")
    linear = textured(tmp_path, tex, 16, 16)
    assert np.all(np.abs(srgb.astype(int) - 188) <= 1) and np.median(srgb) == 188
    assert np.all(np.abs(linear.astype(int) - 128) <= 1) and np.median(linear) == 128


def maps_scene(tmp_path, color_space):
    grey = np.full((4, 4, 3), 100, np.uint8)
    Image.fromarray(grey).save(tmp_path / "grey.png")
    return scene_from_dict({
        "image": {"width": 16, "height": 16, "color_space": color_space},
        "objects": [
            {"primitive": {"type": "sphere"},
             "material": {"texture": "grey.png", "normal_map": "grey.png",
                          "specular": "grey.png"}},
            {"primitive": {"type": "sphere"},
             "material": {"bump_map": "grey.png"}},
            {"primitive": {"type": "sphere"},
             "material": {"shading": "matcap", "matcap": "grey.png"}}]},
        base_dir=tmp_path)


def packed_maps(scene):
    """{material column: the level-0 texels of that map} for each object's maps."""
    table = pipeline._material_table(scene)
    ambient, dirlights, _ = shading.light_tables(scene.lights)
    pack, _ = pipeline._texture_pack(scene, table, np.identity(3), ambient, dirlights)
    found = {}
    for k, row in enumerate(table):
        for column in (shading.MAT_TEXTURE, shading.MAT_NORMAL_MAP, shading.MAT_SPECULAR_MAP,
                       shading.MAT_BUMP_MAP, shading.MAT_LIGHT_MAP):
            if row[shading.MAT_MAP_KIND[column]] == 1:      # an image
                first = pack.textures[int(row[column]), 0]
                offset = pack.levels[first, 0]
                found[(k, column)] = pack.texels[offset:offset + 16].copy()
    return found


def test_data_maps_are_not_decoded(tmp_path):
    """Normal, bump and specular maps read the same in either colour space; the colour
    texture and the matcap are decoded in srgb."""
    textures.clear_cache()
    linear = packed_maps(maps_scene(tmp_path, "linear"))
    srgb = packed_maps(maps_scene(tmp_path, "srgb"))
    assert linear.keys() == srgb.keys() and len(linear) == 5
    value = np.float32(100 / 255)
    for (k, column), texels in linear.items():
        assert np.all(texels == value)
        if column in (shading.MAT_TEXTURE, shading.MAT_LIGHT_MAP):
            assert np.allclose(srgb[k, column], decode(value), rtol=1e-6)
        else:
            assert np.array_equal(srgb[k, column], texels), (k, column)


def test_the_cache_keeps_the_two_readings_of_a_file_apart(tmp_path):
    name = checker(tmp_path, 8, "grey.png")
    Image.fromarray(np.full((8, 8, 3), 60, np.uint8)).save(tmp_path / name)
    for first in (False, True):
        textures.clear_cache()
        a = textures.load_texture(tmp_path / name, "trilinear", srgb=first)
        b = textures.load_texture(tmp_path / name, "trilinear", srgb=not first)
        data, decoded = (b, a) if first else (a, b)
        assert np.all(data.levels[0] == np.float32(60 / 255))
        assert np.allclose(decoded.levels[0], decode(60 / 255), rtol=1e-6)
        assert np.allclose(decoded.levels[-1], decode(60 / 255), rtol=1e-6)
        assert np.all(data.levels[-1] == np.float32(60 / 255))


def test_srgb_decode_keeps_alpha():
    rgba = np.array([[[0.5, 0.04045, 1.0, 0.5]]], np.float32)
    out = textures.srgb_to_linear(rgba)
    assert out.dtype == np.float32 and out.shape == rgba.shape
    assert np.allclose(out[0, 0, :3], decode(rgba[0, 0, :3]), rtol=1e-6)
    assert out[0, 0, 3] == np.float32(0.5)


def test_version_1_settings_run_version_1_code():
    """The default image keys, given or not, change no flag, and so no kernel."""
    cube = [{"primitive": {"type": "cube"}}]
    plain = scene_from_dict({"objects": cube})
    given = scene_from_dict({"image": {"color_space": "linear", "tonemap": "clamp",
                                       "exposure": 0}, "objects": cube})
    assert variants.variant_for(plain) == variants.variant_for(given)
    assert not variants.variant_for(given).maps_colour
    srgb = variants.variant_for(scene_from_dict({"image": {"color_space": "srgb"},
                                                 "objects": cube}))
    assert srgb.srgb and srgb.raster() == variants.variant_for(plain)
    assert "sRGB encoding" in srgb.describe()[-1]


def test_validate_says_the_colour_pipeline():
    cube = [{"primitive": {"type": "cube"}}]
    lines = describe(scene_from_dict({"image": {"color_space": "srgb", "exposure": -1.5,
                                                "tonemap": "reinhard"}, "objects": cube}))
    assert "colour: srgb, exposure -1.5 stops, tone map reinhard" in "\n".join(lines)
    assert not any(line.startswith("colour") for line in describe(
        scene_from_dict({"objects": cube})))


@pytest.mark.parametrize("image, expected", [
    ({"color_space": "sRGB"}, "image.color_space: must be one of linear, srgb, got 'sRGB'"),
    ({"tonemap": "aces"}, "image.tonemap: must be one of clamp, reinhard, got 'aces'"),
    ({"exposure": "1"}, "image.exposure: expected a number, got '1'"),
    ({"exposure": 100}, "image.exposure: must be between -64 and 64, got 100"),
    ({"gamma": 2.2}, "image.gamma: unknown key"),
])
def test_bad_colour_keys(image, expected):
    with pytest.raises(SceneError) as info:
        scene_from_dict({"image": image, "objects": [{"primitive": {"type": "cube"}}]},
                        source="c.yaml")
    assert str(info.value).startswith("c.yaml: " + expected)


@pytest.mark.parametrize("name", ["color_srgb", "mixed_lights"])
def test_example_scenes_agree_with_opengl(gl, name, tmp_path):
    """The example scenes of the colour pipeline against OpenGL (llvmpipe), whose float
    framebuffer goes through the contract's formulas written out in numpy
    (renderer.benchmarks.opengl.resolve), its textures decoded as ours."""
    from conftest import SCENES, assert_agrees_with_gl
    import renderer

    scene = renderer.load_scene(SCENES / f"{name}.yaml")
    assert scene.image.maps_colour
    assert_agrees_with_gl(renderer.render(scene), gl.render(scene), name, tmp_path)


def test_the_gl_reference_resolve_is_the_contract():
    from renderer.benchmarks.opengl import resolve as gl_resolve
    from renderer.scene import ImageSpec

    samples = np.random.default_rng(2).uniform(0, 4, (8, 8, 3)).astype(np.float32)
    for image in (ImageSpec(color_space="srgb"), ImageSpec(tonemap="reinhard", exposure=-1),
                  ImageSpec(color_space="srgb", tonemap="reinhard", exposure=0.5)):
        ours = resolve.resolve_mapped(samples, 2, image.color_space == "srgb",
                                      image.tonemap == "reinhard", image.exposure)
        assert np.abs(ours.astype(int) - gl_resolve(samples, 2, image)).max() <= 1


def test_shipped_images_are_decoded_on_arrival(tmp_path):
    """A worker gets a file's data reading (textures.ship) and decodes sRGB itself."""
    path = tmp_path / "grey.png"
    Image.fromarray(np.full((4, 4, 3), 60, np.uint8)).save(path)
    textures.clear_cache()
    shipped = textures.ship([path])
    path.unlink()
    textures.clear_cache()
    textures.receive(shipped)
    try:
        decoded = textures.load_texture(path, "trilinear", srgb=True)
        data = textures.load_texture(path, "bilinear")
        assert np.all(data.levels[0] == np.float32(60 / 255))
        assert np.allclose(decoded.levels[0], decode(60 / 255), rtol=1e-6)
        assert np.allclose(decoded.levels[-1], decode(60 / 255), rtol=1e-6)
    finally:
        textures._SHIPPED.pop(str(path), None)
        textures.clear_cache()
