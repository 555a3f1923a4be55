"""Transparency (SCENE_FORMAT.md version 2): opacity, texture alpha, alpha_cutoff.

Each test renders small unlit scenes with an orthographic camera looking down -z, so a
pixel's colour is known in closed form: the background, opaque squares at some depths
and transparent panes blended over them farthest first, dst = a src + (1 - a) dst.
The expected 8-bit value is round(255 c) of that float64 closed form; the renderer keeps
samples in float32, so a value within 0.5 + 1e-3 levels of 255 c is asked for.
"""
import itertools

import numpy as np
import pytest
from PIL import Image

import renderer
from renderer import variants
from renderer.errors import SceneError
from renderer.scene import scene_from_dict

BACKGROUND = [0.1, 0.2, 0.3]


def square(z, colour, size=2.0, at=(0.0, 0.0), **material):
    """An unlit square facing the camera (+z) at depth ``z``, centred at ``at``."""
    return {"primitive": {"type": "plane", "size": size},
            "transform": {"translate": [at[0], at[1], z], "rotate": [90, 0, 0]},
            "material": {"shading": "unlit", "diffuse": list(colour), **material}}


def scene(objects, tmp_path=".", size=32, **render):
    return scene_from_dict({
        "image": {"width": size, "height": size, "background": BACKGROUND},
        "camera": {"projection": "orthographic", "eye": [0, 0, 5], "height": 2.0},
        "objects": objects, "render": render}, source="t.yaml", base_dir=tmp_path)


def blend(*layers, dst=BACKGROUND):
    """The closed form: layers (colour, opacity) farthest first over ``dst``."""
    out = np.asarray(dst, dtype=np.float64)
    for colour, opacity in layers:
        out = opacity * np.asarray(colour, dtype=np.float64) + (1.0 - opacity) * out
    return out


def assert_pixel(image, row, col, expected):
    got = image[row, col].astype(np.float64)
    want = 255.0 * np.clip(np.asarray(expected, dtype=np.float64), 0.0, 1.0)
    assert np.all(np.abs(got - want) <= 0.5 + 1e-3), (got, want)


RED, GREEN, BLUE, GREY = (0.9, 0.1, 0.1), (0.1, 0.8, 0.2), (0.2, 0.3, 0.95), (0.6, 0.6, 0.6)


def test_blend_formula_at_a_pixel_against_the_closed_form():
    # A grey opaque wall, then two panes over it: the farther red (0.4), the nearer
    # blue (0.7). A small green pane over the background alone, at the corner.
    image = renderer.render(scene([
        square(-1.0, GREY, size=1.2),
        square(0.0, RED, size=1.2, opacity=0.4),
        square(1.0, BLUE, size=1.2, opacity=0.7),
        square(0.5, GREEN, size=0.3, at=(0.8, 0.8), opacity=0.25),
    ]))
    assert_pixel(image, 16, 16, blend((RED, 0.4), (BLUE, 0.7), dst=GREY))
    assert_pixel(image, 2, 29, blend((GREEN, 0.25)))           # over the background
    assert_pixel(image, 0, 0, BACKGROUND)
    # The closed form is order-sensitive: the other order is a different colour, so
    # the test above can tell the painter's order from its reverse.
    other = blend((BLUE, 0.7), (RED, 0.4), dst=GREY)
    assert np.abs(255 * other - image[16, 16]).max() > 10


def test_drawing_order_is_farthest_first_whatever_the_file_order():
    layers = [square(-1.0, GREY), square(0.0, RED, opacity=0.5),
              square(0.5, GREEN, opacity=0.3), square(1.0, BLUE, opacity=0.6)]
    expected = blend((RED, 0.5), (GREEN, 0.3), (BLUE, 0.6), dst=GREY)
    first = None
    for order in itertools.permutations(range(4)):
        image = renderer.render(scene([layers[k] for k in order]))
        assert_pixel(image, 16, 16, expected)
        if first is None:
            first = image
        assert np.array_equal(image, first), order


def test_a_pane_writes_no_depth_an_opaque_object_behind_it_drawn_later_shows():
    # The pane comes first in the file; the red square behind it is opaque and drawn
    # (with the z-buffer) in file order among the opaque ones, before the pane: the
    # pane blends over it. A grey square in front of the pane hides it (depth test).
    image = renderer.render(scene([
        square(1.0, BLUE, size=2.0, opacity=0.5),
        square(-1.0, RED, size=1.0),
        square(2.0, GREY, size=0.5, at=(0.6, 0.6)),
    ]))
    assert_pixel(image, 16, 16, blend((BLUE, 0.5), dst=RED))        # through the pane
    assert_pixel(image, 1, 1, blend((BLUE, 0.5)))                    # pane over background
    assert_pixel(image, 5, 26, GREY)                                  # in front of the pane


def test_opacity_zero_is_invisible_and_one_is_opaque():
    base = [square(-1.0, RED, size=1.0), square(0.5, GREY, size=0.5, at=(0.5, 0.5))]
    plain = renderer.render(scene(base))
    # Opacity 0: nothing drawn and no depth written (the grey square behind it at the
    # corner is still there; a depth write would hide... nothing but itself).
    ghost = renderer.render(scene(base + [square(1.0, BLUE, opacity=0.0)]))
    assert np.array_equal(ghost, plain)
    ghost_behind = renderer.render(scene([square(2.0, BLUE, opacity=0.0)] + base))
    assert np.array_equal(ghost_behind, plain)
    # Opacity 1: an opaque material, the same variant and the same image as no key.
    solid = scene(base + [square(1.0, BLUE, size=0.8, opacity=1.0)])
    assert not variants.variant_for(solid).blend
    assert np.array_equal(renderer.render(solid),
                          renderer.render(scene(base + [square(1.0, BLUE, size=0.8)])))


def test_a_scene_without_transparency_gets_the_variants_it_had():
    plain = scene([square(0.0, RED)])
    v = variants.variant_for(plain)
    assert not (v.blend or v.alpha_test or v.alpha_map)
    assert variants.variant_for(scene([square(0.0, RED, opacity=0.5)])).blend


def write_rgba(path, rgba):
    Image.fromarray(np.asarray(rgba, np.uint8), "RGBA").save(path)


def test_cutoff_edges_discard_below_and_write_depth_above(tmp_path):
    # A 4x1 texture, nearest: alpha 0, 100, 160, 255 from left to right, cut at 0.5:
    # the two left quarters are discarded (the red square behind shows), the two right
    # ones are drawn opaque in their texel's colour and write depth, so the red square,
    # listed after, is hidden there.
    texels = [[[255, 255, 255, 0], [0, 255, 0, 100], [0, 0, 255, 160], [255, 255, 0, 255]]]
    write_rgba(tmp_path / "strip.png", texels)
    image = renderer.render(scene([
        square(1.0, (1, 1, 1), texture={"image": "strip.png", "alpha": True,
                                        "filter": "nearest"}, alpha_cutoff=0.5),
        square(-1.0, RED, size=2.0),
    ], tmp_path))
    for col in (1, 6, 9, 14):                       # the two left quarters: discarded
        assert_pixel(image, 16, col, RED)
    for col in (17, 22):                            # alpha 160/255 >= 0.5: blue, opaque
        assert_pixel(image, 16, col, (0, 0, 1))
    for col in (25, 30):
        assert_pixel(image, 16, col, (1, 1, 0))
    # The boundary between cut and kept is at the texel edge u = 1/2: column 15 is cut,
    # column 16 kept (pixel centres at u = (i + 0.5) / 32).
    assert_pixel(image, 16, 15, RED)
    assert_pixel(image, 16, 16, (0, 0, 1))


def test_opacity_times_alpha_against_the_cutoff(tmp_path):
    # Alpha 200/255 = 0.784 times opacity 0.6 = 0.47 < 0.5: discarded; opacity 0.7 gives
    # 0.549: kept, drawn opaque.
    write_rgba(tmp_path / "flat.png", np.full((2, 2, 4), [0, 0, 255, 200]))
    def render(opacity):
        return renderer.render(scene([
            square(1.0, (1, 1, 1), texture={"image": "flat.png", "alpha": True},
                   alpha_cutoff=0.5, opacity=opacity),
            square(-1.0, RED)], tmp_path))
    assert_pixel(render(0.6), 16, 16, RED)
    assert_pixel(render(0.7), 16, 16, (0, 0, 1))


def test_alpha_texture_magnified_is_filtered_premultiplied(tmp_path):
    # A 2x1 texture, bilinear, clamped: the left texel red and opaque, the right one
    # white and fully transparent. Magnified across the image, alpha falls linearly
    # from 1 to 0 between the texel centres (u = 1/4 and 3/4); the colour stays red
    # (premultiplied: the transparent white never tints it), blended over the background.
    write_rgba(tmp_path / "edge.png", [[[255, 0, 0, 255], [255, 255, 255, 0]]])
    image = renderer.render(scene([
        square(0.0, (1, 1, 1), texture={"image": "edge.png", "alpha": True,
                                        "filter": "bilinear", "wrap": "clamp"}),
    ], tmp_path, size=64))
    for col in range(64):
        u = (col + 0.5) / 64
        a = float(np.clip(1.5 - 2.0 * u, 0.0, 1.0))   # 1 at u <= 1/4, 0 at u >= 3/4
        assert_pixel(image, 32, col, blend(((1, 0, 0), a)))


def test_alpha_texture_minified_through_mipmaps(tmp_path):
    # A 64x64 checker of opaque green and transparent texels, trilinear, seen from far
    # away: every mip level averages alpha to 1/2 and the premultiplied colour to green
    # / 2, so a pixel is green blended at 1/2 over the background.
    checker = np.zeros((64, 64, 4), np.uint8)
    rows, cols = np.mgrid[0:64, 0:64]
    on = (rows + cols) % 2 == 0
    checker[on] = [0, 255, 0, 255]
    checker[~on] = [255, 255, 255, 0]
    write_rgba(tmp_path / "fine.png", checker)
    image = renderer.render(scene([
        square(0.0, (1, 1, 1), texture={"image": "fine.png", "alpha": True}),
    ], tmp_path, size=16))
    assert_pixel(image, 8, 8, blend(((0, 1, 0), 0.5)))


def test_blend_per_sample_with_supersampling():
    # A pane whose edge splits pixel column 8 of a 16-pixel image in half (x = 0 in
    # the world is the pixel boundary between columns 7 and 8... shifted by a quarter
    # pixel): with 2x2 samples, half of that pixel's samples are blended.
    quarter = 2.0 / 16 / 4
    objects = [square(-1.0, GREY), square(0.0, BLUE, size=2.0, at=(1.0 - quarter, 0.0),
                                          opacity=0.5)]
    image = renderer.render(scene(objects, size=16, samples=2))
    inside = blend((BLUE, 0.5), dst=GREY)
    assert_pixel(image, 8, 12, inside)
    assert_pixel(image, 8, 3, GREY)
    assert_pixel(image, 8, 7, (np.asarray(inside) + np.asarray(GREY)) / 2)


def test_painter_visibility_keeps_one_order():
    # With the painter's algorithm there is no depth buffer: a transparent pane behind
    # an opaque square is painted over by it (the one farthest-first order), not
    # blended over it afterwards.
    image = renderer.render(scene([square(1.0, RED, size=1.0),
                                   square(0.0, BLUE, opacity=0.5)], visibility="painter"))
    assert_pixel(image, 16, 16, RED)
    assert_pixel(image, 2, 2, blend((BLUE, 0.5)))


@pytest.mark.parametrize("material, key, message", [
    ({"opacity": 1.5}, "opacity", "must be between 0 and 1"),
    ({"opacity": "half"}, "opacity", "expected a number"),
    ({"alpha_cutoff": -0.1}, "alpha_cutoff", "must be between 0 and 1"),
    ({"specular_map": {"image": "a.png", "alpha": True}}, "specular_map.alpha",
     "only a colour texture takes alpha"),
    ({"texture": {"image": "a.png", "alpha": "yes"}}, "texture.alpha",
     "expected true or false"),
    ({"texture": {"procedural": "marble", "alpha": True}}, "texture.alpha",
     "a procedural texture has no alpha"),
])
def test_bad_transparency_keys_name_the_key(tmp_path, material, key, message):
    write_rgba(tmp_path / "a.png", np.zeros((2, 2, 4)))
    with pytest.raises(SceneError) as info:
        scene([square(0.0, RED, **material)], tmp_path)
    text = str(info.value)
    assert f"objects[0].material.{key}: " in text and message in text, text
    assert "\n" not in text


def test_an_alpha_texture_ships_with_its_alpha(tmp_path, monkeypatch):
    # A worker without the file (renderer/batch.py ships decoded images): the texture
    # arrives with its alpha channel and renders as from the file.
    import dataclasses

    from renderer import batch, textures

    monkeypatch.setattr(textures, "_SHIPPED", {})
    write_rgba(tmp_path / "strip.png", [[[255, 0, 0, 0], [0, 0, 255, 255]]])
    here = scene([square(1.0, (1, 1, 1), texture={"image": "strip.png", "alpha": True,
                                                  "filter": "nearest"}, alpha_cutoff=0.5),
                  square(-1.0, GREEN)], tmp_path)
    want = renderer.render(here)
    shipped = textures.ship(batch.scene_images(here), alpha=batch.scene_alpha_images(here))
    assert next(iter(shipped.values())).shape == (1, 2, 4)
    nowhere = str(tmp_path / "nowhere" / "strip.png")
    material = here.objects[0].material
    moved = dataclasses.replace(material, texture=dataclasses.replace(material.texture,
                                                                     image=nowhere))
    there = dataclasses.replace(here, objects=[dataclasses.replace(here.objects[0],
                                                                   material=moved),
                                               here.objects[1]])
    textures.receive({nowhere: next(iter(shipped.values()))})
    got = renderer.render(there)
    textures.clear_cache()
    assert np.array_equal(got, want)
    assert_pixel(got, 16, 4, GREEN)
    assert_pixel(got, 16, 28, (0, 0, 1))


def test_alpha_on_an_image_without_alpha_warns(tmp_path):
    Image.fromarray(np.zeros((2, 2, 3), np.uint8)).save(tmp_path / "rgb.png")
    write_rgba(tmp_path / "rgba.png", np.zeros((2, 2, 4)))
    plain = scene([square(0.0, RED, texture={"image": "rgb.png", "alpha": True})], tmp_path)
    assert any("texture.alpha: the image has no alpha channel" in w for w in plain.warnings)
    assert not scene([square(0.0, RED, texture={"image": "rgba.png", "alpha": True})],
                     tmp_path).warnings


def test_glass_agrees_with_opengl(gl, tmp_path):
    # The glass example, small: GL (llvmpipe, RGBA32F) blends with SRC_ALPHA,
    # ONE_MINUS_SRC_ALPHA in float, in the same order (benchmarks/opengl.py).
    from conftest import SCENES, assert_agrees_with_gl

    path = SCENES / "transparency_glass.yaml"
    glass = renderer.load_scene(path, ["image.width=320", "image.height=240"])
    assert_agrees_with_gl(renderer.render(glass), gl.render(glass), "glass", tmp_path)


def test_visibility_alpha_test_cuts_where_the_colour_kernel_does(tmp_path):
    # The call a shadow map (or an output buffer) of alpha-cut materials makes: the
    # geometry stage with the UVs as the one attribute, perspective-correct, then the
    # visibility kernel's alpha-test variant. Seen from the camera, with leaves alone
    # over a background no leaf texel has, it covers exactly the pixels the colour
    # render draws: same fill rule, same uv arithmetic, same texel.
    from renderer import geometry, pipeline, transforms
    from renderer.raster import visibility

    from conftest import SCENES

    leaves = renderer.load_scene(
        SCENES / "transparency_leaves.yaml",
        ["image.width=160", "image.height=120", "image.background=[1, 0, 1]",
         "lights=[{type: ambient, color: [1, 1, 1]}]"])
    leaves.objects = [o for o in leaves.objects if o.material.alpha_cutoff is not None]
    image = renderer.render(leaves)
    drawn = ~np.all(image == [255, 0, 255], axis=2)

    w, h = leaves.image.width, leaves.image.height
    cam = leaves.camera
    view, proj, _, _ = transforms.camera_matrices(cam, w, h)
    mvp = proj @ view
    materials = pipeline._material_table(leaves)
    pack, _ = pipeline._texture_pack(leaves, materials, np.ascontiguousarray(view[:3, :3]),
                                     np.ones(3), np.zeros((0, 6)))
    pos, _, uvs, _, _, faces, face_mat = pipeline._gather(leaves)
    nv = pos.shape[0]
    clip, codes, ndc = np.empty((nv, 4)), np.empty(nv, np.int32), np.empty((nv, 2))
    geometry.project_and_code(pos, mvp, 0, nv, clip, codes, ndc)
    zeros3 = np.zeros(3)
    tris, _, tri_mat, new_clip, new_uv, _ = geometry.cull_and_clip(
        clip, uvs, faces, face_mat, np.arange(len(faces), dtype=np.int64), pos, materials,
        geometry.CULL_NONE, zeros3, zeros3, False, zeros3, np.zeros((0, 6)),
        np.zeros((0, 9)), False, None, 1, codes, ndc, has_const=False,
        order_is_faces=True)
    allclip = np.concatenate([clip, new_clip])
    alluv = np.concatenate([uvs, new_uv])
    screen, suv = np.empty((len(allclip), 4)), np.empty((len(allclip), 2))
    geometry.screen_vertices(allclip, alluv, w, h, True, 0, len(allclip), screen, suv)
    depth, _ = visibility.draw(screen, tris, w, h, ids=False, alpha=visibility.AlphaTest(
        suv, tri_mat, materials, pack.arrays))
    covered = np.isfinite(depth)
    assert covered.sum() > 0.05 * covered.size
    assert np.array_equal(covered, drawn), np.argwhere(covered != drawn)[:5]


def test_clipped_panes_keep_the_drawing_order():
    # A pane far larger than the guard band is clipped into a fan; it is the nearer
    # one, listed first: its pieces must still be drawn after the farther pane.
    image = renderer.render(scene([square(1.0, BLUE, size=1e5, opacity=0.6),
                                   square(0.0, RED, size=1.0, opacity=0.5),
                                   square(-1.0, GREY, size=1.6)]))
    assert_pixel(image, 16, 16, blend((RED, 0.5), (BLUE, 0.6), dst=GREY))
    assert_pixel(image, 0, 0, blend((BLUE, 0.6)))


def test_the_same_image_for_any_thread_count():
    from conftest import SCENES

    glass = renderer.load_scene(SCENES / "transparency_glass.yaml",
                                ["image.width=200", "image.height=150", "render.samples=2"])
    one = renderer.render(glass, threads=1)
    assert np.array_equal(one, renderer.render(glass, threads=2))
    assert np.array_equal(one, renderer.render(glass, threads=3))
