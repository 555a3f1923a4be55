"""Named kinds in the material table: each map has a kind column (renderer/kinds.py)
and an index column, filled by pipeline._texture_pack."""
from pathlib import Path

import numpy as np

import renderer
from renderer import kinds, pipeline, procedural, shading, transforms, variants

SCENES = Path(__file__).resolve().parents[1] / "scenes"

MAPS = ((shading.MAT_TEXTURE, "texture"), (shading.MAT_SPECULAR_MAP, "specular_map"),
        (shading.MAT_NORMAL_MAP, "normal_map"), (shading.MAT_BUMP_MAP, "bump_map"))


def packed(name):
    scene = renderer.load_scene(SCENES / f"{name}.yaml")
    cam = scene.camera
    view_rot = np.ascontiguousarray(transforms.look_at(cam.eye, cam.target, cam.up)[:3, :3])
    ambient, dirlights, _ = shading.light_tables(scene.lights)
    table = pipeline._material_table(scene)
    pack, proc = pipeline._texture_pack(scene, table, view_rot, ambient, dirlights)
    return scene, table, pack, proc


def spec_of(material, attribute):
    spec = getattr(material, attribute, None)
    if attribute in ("normal_map", "bump_map") and spec is not None:
        spec = spec.texture
    return spec


def test_kinds_are_distinct_and_none_is_zero():
    assert kinds.TEX_NONE == 0   # a row of zeros has no maps
    assert len(set(kinds.TEXTURE_KINDS.values())) == len(kinds.TEXTURE_KINDS)
    row = shading.material_table([])[0]
    for index, kind in shading.MAT_MAP_KIND.items():
        assert row[kind] == kinds.TEX_NONE and row[index] == -1


def test_each_map_column_names_its_kind_and_index():
    seen = set()
    for name in ("procedural_bump", "textures_maps", "procedural_marble", "textures_specular"):
        scene, table, pack, proc = packed(name)
        for obj, row in zip(scene.objects, table):
            for column, attribute in MAPS:
                spec = spec_of(obj.material, attribute)
                kind = int(row[shading.MAT_MAP_KIND[column]])
                index = int(row[column])
                seen.add(kind)
                if spec is None:
                    assert kind == kinds.TEX_NONE and index == -1
                elif variants.is_procedural(spec):
                    assert kind == kinds.TEX_PROCEDURAL
                    np.testing.assert_array_equal(proc[index],
                                                  procedural.pack(spec.name, spec.params))
                else:
                    assert kind == kinds.TEX_IMAGE
                    assert 0 <= index < len(pack)
    assert seen == set(kinds.TEXTURE_KINDS.values())


def test_a_phong_map_has_two_image_maps_and_a_matcap_one():
    scene, table, pack, _ = packed("textures_phong_map")
    modes = table[:, shading.MAT_MODE]
    assert shading.PHONG_MAP in modes
    for row in table:
        if row[shading.MAT_MODE] == shading.PHONG_MAP:
            assert row[shading.MAT_LIGHT_MAP_KIND] == kinds.TEX_IMAGE
            assert row[shading.MAT_LIGHT_MAP_S_KIND] == kinds.TEX_IMAGE
            assert row[shading.MAT_LIGHT_MAP] != row[shading.MAT_LIGHT_MAP_S]
        elif row[shading.MAT_MODE] == shading.MATCAP:
            assert row[shading.MAT_LIGHT_MAP_KIND] == kinds.TEX_IMAGE
            assert row[shading.MAT_LIGHT_MAP_S_KIND] == kinds.TEX_NONE
