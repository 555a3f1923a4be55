"""Shadow maps (renderer/shadows.py): the scene keys, the variant flag, the lookup against
the exact ray-cast shadow (renderer/diagnostics/accuracy/shadowing.py), acne and
peter-panning, and shadows per pixel, per vertex and per face."""
import types

import numpy as np
import pytest

import renderer
from renderer import shading, shadows, variants
from renderer.diagnostics.accuracy import shadowing
from renderer.errors import SceneError
from renderer.scene import scene_from_dict
from renderer.transforms import unit

AMBIENT = 0.1
SUN = 0.8


def scene(shadow=True, light=None, shading_mode="phong", ground_cells=1, occluder=True,
          size=(96, 72), extra=None, eye=(0, 5, 3)):
    """A sphere of radius 0.5 resting on a 6-unit ground under one shadowed light."""
    light = dict(light or {"type": "directional", "direction": [-0.4, -1, -0.3]})
    light.setdefault("color", [SUN] * 3)
    if shadow is not None:
        light["shadow"] = shadow
    objects = [{"primitive": {"type": "plane", "size": 6, "subdivisions": ground_cells},
                "material": {"shading": shading_mode, "diffuse": [1, 1, 1]}}]
    if occluder:
        objects.append({"primitive": {"type": "sphere", "radius": 0.5},
                        "transform": {"translate": [0, 0.5, 0]},
                        "material": {"shading": shading_mode, "diffuse": [1, 1, 1]}})
    data = {"image": {"width": size[0], "height": size[1]},
            "camera": {"eye": list(eye), "target": [0, 0, 0], "fov": 50},
            "lights": [{"type": "ambient", "color": [AMBIENT] * 3}, light],
            "objects": objects + (extra or [])}
    return scene_from_dict(data)


# ------------------------------------------------------------------ the scene keys


def test_shadow_true_takes_the_documented_defaults():
    light = scene(True).lights[1]
    assert light.shadow == renderer.scene.model.ShadowSpec(2048, 1.0, 1.0, "pcf", 3)
    point = scene(True, {"type": "point", "position": [1, 3, 1]}).lights[1]
    assert point.shadow.resolution == 1024
    assert scene(False).lights[1].shadow is None
    assert scene(None).lights[1].shadow is None


@pytest.mark.parametrize("value, where, says", [
    ({"resolution": 8}, "lights[1].shadow.resolution", "8"),
    ({"resolution": 1.5}, "lights[1].shadow.resolution", "integer"),
    ({"filter": "gauss"}, "lights[1].shadow.filter", "none, pcf"),
    ({"kernel": 0}, "lights[1].shadow.kernel", "0"),
    ({"bias": -1}, "lights[1].shadow.bias", "-1"),
    ({"bias": 101}, "lights[1].shadow.bias", "101"),
    ({"resolutoin": 512}, "lights[1].shadow.resolutoin", "did you mean 'resolution'"),
    ("yes", "lights[1].shadow", "expected true, false or a mapping"),
])
def test_bad_shadow_keys_name_the_key(value, where, says):
    with pytest.raises(SceneError) as err:
        scene(value)
    assert where in str(err.value) and says in str(err.value)


def test_an_ambient_light_takes_no_shadow():
    data = {"lights": [{"type": "ambient", "shadow": True}],
            "objects": [{"primitive": {"type": "cube"}}]}
    with pytest.raises(SceneError, match=r"lights\[0\]\.shadow: unknown key"):
        scene_from_dict(data)


def test_a_point_light_cube_is_limited_to_4096():
    with pytest.raises(SceneError, match="resolution"):
        scene({"resolution": 8192}, {"type": "point", "position": [0, 3, 0]})


# ------------------------------------------------------------------ variant and cost


def test_the_variant_has_shadows_only_where_they_act():
    assert variants.variant_for(scene(True)).has_shadow
    assert not variants.variant_for(scene(False)).has_shadow
    assert not variants.variant_for(scene(True, shading_mode="unlit")).has_shadow
    # Phong with shadows needs world positions even for a directional light alone.
    assert variants.variant_for(scene(True)).need_pos
    assert not variants.variant_for(scene(False)).need_pos


def test_no_shadow_renders_what_no_key_renders():
    np.testing.assert_array_equal(renderer.render(scene(False)), renderer.render(scene(None)))


def test_transparent_materials_cast_no_shadow_alpha_cut_ones_do():
    assert shadows.casts_shadow(types.SimpleNamespace())
    assert not shadows.casts_shadow(types.SimpleNamespace(opacity=0.5))
    assert shadows.casts_shadow(types.SimpleNamespace(opacity=0.5, alpha_cutoff=0.5))
    assert shadows.casts_shadow(types.SimpleNamespace(opacity=1.0))


# ------------------------------------------------------------------ the shadow itself


def _centre_pixel_of(s, world):
    """The pixel whose centre sees world point ``world`` (by the camera's projection)."""
    from renderer import transforms
    cam = s.camera
    w, h = s.image.width, s.image.height
    mvp = transforms.projection_matrix(cam, w / h) @ transforms.look_at(cam.eye, cam.target,
                                                                        cam.up)
    c = mvp @ np.append(world, 1.0)
    x, y = (c[0] / c[3] + 1) / 2 * w, (1 - c[1] / c[3]) / 2 * h
    return int(y), int(x)


@pytest.mark.parametrize("mode", ["phong", "gouraud", "flat"])
def test_the_ground_under_the_sphere_gets_ambient_light_only(mode):
    """At 45 degrees: the ground in the sphere's shadow gets ambient light only and the
    ground far from it is fully lit, per pixel, per vertex (a ground of many cells) and
    per face."""
    light = {"type": "directional", "direction": [-1, -1, 0]}
    s = scene(True, light, shading_mode=mode, ground_cells=60)
    image = renderer.render(s)
    shadowed = image[_centre_pixel_of(s, [-0.8, 0, 0.0])]
    lit = image[_centre_pixel_of(s, [2.0, 0, -1.0])]
    assert np.all(np.abs(shadowed.astype(int) - round(255 * AMBIENT)) <= 1), shadowed
    assert np.all(np.abs(lit.astype(int) - round(255 * (AMBIENT + SUN * 0.5 ** 0.5))) <= 1), lit
    unshadowed = renderer.render(scene(False, light, shading_mode=mode, ground_cells=60))
    assert unshadowed[_centre_pixel_of(s, [-0.8, 0, 0.0])][0] == lit[0]


@pytest.mark.parametrize("light", [
    {"type": "directional", "direction": [-0.4, -1, -0.3]},
    {"type": "point", "position": [1.2, 2.5, 0.8]},
])
def test_the_map_agrees_with_the_ray_cast_shadow_and_more_with_resolution(light):
    """At every pixel seeing a surface facing the light, the map's lit fraction (>= 0.5
    as lit) says what the exact ray says; the disagreement shrinks as the map grows."""
    agree = {}
    for res in (128, 1024):
        s = scene({"resolution": res, "filter": "none"}, light, size=(160, 120))
        (row,) = shadowing.shadow_agreement(s)
        assert row["pixels"] > 10000
        assert 0 < np.count_nonzero(~row["exact"]) < row["pixels"]   # some shadow, some light
        agree[res] = row["agree"]
    assert agree[1024] >= 0.998, agree
    assert 1 - agree[1024] < (1 - agree[128]) / 2, agree


def test_the_ray_cast_reference_is_exact_on_a_hand_made_case():
    """A unit square at height 1 over the origin, light straight down: points under it
    are shadowed, points beside it lit, the square itself lit."""
    s = scene(True, {"type": "directional", "direction": [0, -1, 0]}, occluder=False)
    tris = np.array([[-0.5, 1, -0.5, 0.5, 1, -0.5, 0.5, 1, 0.5],
                     [-0.5, 1, -0.5, 0.5, 1, 0.5, -0.5, 1, 0.5]], float)
    points = np.array([[0, 0, 0], [0.49, -3, 0.49], [0.51, 0, 0], [0, 1, 0], [0, 2, 0]], float)
    lit = shadowing.lit_by_ray(s, s.lights[1], points, tris, 6.0)
    assert lit.tolist() == [False, False, True, True, True]
    # A point light at height 3: (0.51, 0, 0)'s ray meets the square's plane at x = 0.34
    # (shadowed), (0.8, 0, 0)'s at 0.53 (lit); the light's far side is lit.
    point = types.SimpleNamespace(type="point", position=np.array([0.0, 3.0, 0.0]))
    points = np.array([[0.51, 0, 0], [0.8, 0, 0], [0, 1, 0], [0, 4, 0], [0.9, 0, -0.9]], float)
    lit = shadowing.lit_by_ray(s, point, points, tris, 6.0)
    assert lit.tolist() == [False, True, True, True, True]


def test_no_acne_on_a_plane_at_a_grazing_light():
    """A bare plane (no occluder) under a light 80 degrees from its normal and under a
    low point light: shadows change no pixel (no self-shadowing)."""
    for light in ({"type": "directional", "direction": [1, -np.tan(np.radians(10)), 0.2]},
                  {"type": "point", "position": [-2.5, 0.3, 0.4]}):
        for shadow in ({"filter": "none"}, {"filter": "pcf", "kernel": 5}):
            got = renderer.render(scene(shadow, light, occluder=False))
            want = renderer.render(scene(False, light, occluder=False))
            np.testing.assert_array_equal(got, want, err_msg=str((light, shadow)))


def test_a_sphere_shadows_itself_only_past_its_terminator():
    """A lone sphere under a shadowed light: what differs from the unshadowed image lies
    where the sphere turns away from the light (N.L below 0.1: its light there is
    small), never where it faces it."""
    s_on = scene(True, occluder=True, size=(200, 150))
    s_off = scene(False, occluder=True, size=(200, 150))
    s_on.objects = s_on.objects[1:]
    s_off.objects = s_off.objects[1:]
    diff = np.abs(renderer.render(s_on).astype(int) - renderer.render(s_off).astype(int))
    assert diff.max() <= round(255 * SUN * 0.1) + 1


def test_no_peter_panning_at_a_contact():
    """A cube standing on the ground under a low light: the ground right at the cube's
    foot, on the shadow side, is dark; the map agrees with the ray almost everywhere."""
    cube = {"primitive": {"type": "cube", "size": 1.0},
            "transform": {"translate": [0, 0.5, 0]},
            "material": {"shading": "phong", "diffuse": [1, 1, 1]}}
    light = {"type": "directional", "direction": [-1, -0.6, 0]}
    s = scene({"resolution": 2048}, light, occluder=False, extra=[cube], size=(240, 180),
              eye=(-3, 3, 3))
    image = renderer.render(s)
    for z in (-0.3, 0.0, 0.3):
        assert image[_centre_pixel_of(s, [-0.53, 0, z])][0] <= round(255 * AMBIENT) + 1
    (row,) = shadowing.shadow_agreement(s)
    assert row["agree"] >= 0.999


def test_light_span_is_light_terms_to_the_bit_with_shadows():
    """The span-at-a-time lighting and the pixel-at-a-time lighting see the same
    shadows, to the bit (the kernels' long and short spans)."""
    s = scene(True, {"type": "point", "position": [1.2, 2.5, 0.8]})
    from renderer import pipeline, transforms
    pos, _, _, _, _, faces, face_mat = pipeline._gather(s)
    cam = s.camera
    mvp = transforms.projection_matrix(cam, 4 / 3) @ transforms.look_at(cam.eye, cam.target,
                                                                        cam.up)
    tables = shadows.build(s, pos, faces, face_mat, mvp)
    ambient, dirl, ptl = shading.light_tables(s.lights)
    ptl = np.concatenate([ptl, [[-1, 3, -1, 0.5, 0.5, 0.5, 1, 0, 0]]])   # an unshadowed one
    tables = (np.concatenate([tables[0], np.zeros((1, shadows.SL_SIZE))]),) + tables[1:]
    rng = np.random.default_rng(5)
    n_px = 300
    row = shading.material_table([s.objects[0].material])[0]
    row[shading.MAT_SPECULAR:shading.MAT_SPECULAR + 3] = 0.5
    rn, rp, rv, rd, rt, rs = 0, 3, 6, 9, 15, 19
    span = np.zeros((20, n_px))
    for k in range(n_px):
        span[rn:rn + 3, k] = unit(rng.normal(size=3) + [0, 2, 0])
        span[rp:rp + 3, k] = [rng.uniform(-3, 3), 0.0, rng.uniform(-3, 3)]
        span[rv:rv + 3, k] = unit(rng.normal(size=3) + [0, 2, 0])
    shading.light_span(span, n_px, rn, rp, rv, rd, rt, row, ambient, dirl, ptl, True,
                       tables, rs)
    dark = 0
    for k in range(n_px):
        want = shading.light_terms(*span[rp:rp + 3, k], *span[rn:rn + 3, k],
                                   *span[rv:rv + 3, k], row, ambient, dirl, ptl, tables)
        np.testing.assert_array_equal(span[rd:rd + 6, k], want, err_msg=f"pixel {k}")
        plain = shading.light_terms(*span[rp:rp + 3, k], *span[rn:rn + 3, k],
                                    *span[rv:rv + 3, k], row, ambient, dirl, ptl)
        dark += want[0] < plain[0]
    assert dark > 0   # some points lie in the sphere's shadow


def test_a_point_light_inside_a_closed_mesh_lights_only_its_inside():
    """A point light inside a closed box (seen from inside: inside_out): the box's inner
    walls are lit, a sphere outside the box is not (only ambient)."""
    box = {"primitive": {"type": "cube", "size": 2.0}, "inside_out": True,
           "material": {"shading": "phong", "diffuse": [1, 1, 1]}}
    ball = {"primitive": {"type": "sphere", "radius": 0.5},
            "transform": {"translate": [2.0, 0, 1.5]},
            "material": {"shading": "phong", "diffuse": [1, 1, 1]}}
    data = {"image": {"width": 64, "height": 48},
            "camera": {"eye": [0, 0, 6], "target": [0, 0, 0], "fov": 50},
            "lights": [{"type": "ambient", "color": [AMBIENT] * 3},
                       {"type": "point", "position": [0, 0, 0], "color": [SUN] * 3,
                        "shadow": True}],
            "objects": [box, ball], "render": {"cull": "none"}}
    s = scene_from_dict(data)
    (row,) = shadowing.shadow_agreement(s)
    assert row["pixels"] > 0 and not row["exact"].any()   # the ball is all in shadow
    assert np.all(row["mapped"] == 0.0)
    data["camera"] = {"eye": [0, 0, 0.5], "target": [0, 0, -1], "fov": 60}
    inside = shadowing.shadow_agreement(scene_from_dict(data))[0]
    assert inside["exact"].all() and np.all(inside["mapped"] == 1.0)


def test_validate_names_each_shadowed_light_and_the_stage():
    from renderer.scene import describe
    text = "\n".join(describe(scene({"resolution": 512, "filter": "none"})))
    assert "shadows: lights[1] (directional), one 512x512 map, no filter" in text
    point = "\n".join(describe(scene(True, {"type": "point", "position": [0, 3, 0]})))
    assert "a cube of six 1024x1024 maps, pcf 3x3" in point
    assert "shadows" not in "\n".join(describe(scene(False)))
    assert any("shadow maps" in line for line in variants.variant_for(scene(True)).describe())


def test_a_light_whose_casters_shade_nothing_in_view_has_no_map():
    """The camera looking away from everything: the sun's fitted window is empty, the
    light gets no map (lit everywhere) and the render is the unshadowed one."""
    far = {"primitive": {"type": "cube", "size": 0.5},
           "transform": {"translate": [0, 0.25, 40]}, "material": {"shading": "phong"}}
    light = {"type": "directional", "direction": [0, -1, 0.2]}
    s = scene(True, light, occluder=False, extra=[far], eye=(0, 5, 3))
    s.objects = s.objects[1:]    # the far cube alone, behind the camera
    from renderer import pipeline, transforms
    pos, _, _, _, _, faces, face_mat = pipeline._gather(s)
    cam = s.camera
    mvp = transforms.projection_matrix(cam, 4 / 3) @ transforms.look_at(cam.eye, cam.target,
                                                                        cam.up)
    lights_table, faces_table, _ = shadows.build(s, pos, faces, face_mat, mvp)
    assert lights_table[0, shadows.SL_NFACES] == 0 and faces_table.shape[0] == 0
    renderer.render(s)


def test_alpha_cut_fragments_cast_and_cut_away_ones_do_not():
    """A leaf cut by alpha over the ground, the sun straight above: the ground under the
    leaf's opaque middle is shadowed, under its cut-away corner lit (the visibility
    kernel's alpha test in the shadow pass); the same quad opaque shadows both."""
    import pathlib
    leaf_png = pathlib.Path(__file__).resolve().parents[1] / "scenes" / "textures" / "leaf.png"

    def leaf_scene(cutoff):
        material = {"texture": {"image": str(leaf_png), "alpha": True}, "diffuse": [1, 1, 1]}
        if cutoff:
            material["alpha_cutoff"] = 0.5
        quad = {"primitive": {"type": "plane", "size": 1.0},
                "transform": {"translate": [0, 1.0, 0]}, "material": material}
        return scene({"resolution": 1024, "filter": "none"},
                      {"type": "directional", "direction": [0, -1, 0]}, occluder=False,
                      extra=[quad], eye=(0, 4, 4))

    from renderer import pipeline, transforms
    points = np.array([[0.0, 0, 0], [0.47, 0, 0.47]])
    up = np.array([[0.0, 1, 0]] * 2)
    for cutoff, want in ((True, [0.0, 1.0]), (False, [0.0, 0.0])):
        s = leaf_scene(cutoff)
        pos, _, uvs, _, _, faces, face_mat = pipeline._gather(s)
        cam = s.camera
        mvp = transforms.projection_matrix(cam, 4 / 3) @ transforms.look_at(
            cam.eye, cam.target, cam.up)
        materials = pipeline._material_table(s)
        view_rot = np.ascontiguousarray(transforms.look_at(cam.eye, cam.target, cam.up)[:3, :3])
        ambient, dirl, _ = shading.light_tables(s.lights)
        pack, _ = pipeline._texture_pack(s, materials, view_rot, ambient, dirl)
        cut = (uvs, materials, pack.arrays) if cutoff else None
        table = shadows.build(s, pos, faces, face_mat, mvp, cut=cut)
        out = np.empty(2)
        shadows.visibility_many(table, 0, points, up, np.ones(2), out)
        assert out.tolist() == want, (cutoff, out)
    renderer.render(leaf_scene(True))
