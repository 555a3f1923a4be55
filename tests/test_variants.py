"""Kernel variants: a scene compiles and runs only what it uses, and kernels are cached."""
import os
import subprocess
import sys

import numpy as np
import pytest

from renderer import scene as scene_mod, variants


def make(objects, lights=None, **render):
    data = {"objects": objects, "render": render}
    if lights is not None:
        data["lights"] = lights
    return scene_mod.scene_from_dict(data)


def ball(shading, **material):
    return {"primitive": {"type": "sphere", "segments": 8, "rings": 4},
            "material": {"shading": shading, **material}}


def test_flat_scene_has_no_per_pixel_stage():
    v = variants.variant_for(make([ball("flat")]))
    assert v.has_flat and not v.has_pixel and not v.has_vcolor
    assert v.n_attr == 0
    assert not any("per-pixel" in line for line in v.describe())


def test_no_lights_means_no_normals_interpolated():
    v = variants.variant_for(make([ball("phong"), ball("gouraud")], lights=[]))
    assert not v.has_pixel and not v.has_vcolor and not v.has_flat
    assert v.n_attr == 0


def test_ambient_only_lit_material_is_a_constant_colour():
    s = make([ball("phong", diffuse=[0.5, 0.5, 0.5])],
             lights=[{"type": "ambient", "color": [0.2, 0.4, 0.6]}])
    (mode, colour), = variants.effective_modes(s)
    assert mode == "unlit"
    assert colour == pytest.approx([0.1, 0.2, 0.3])


def test_phong_needs_positions_only_for_point_lights_or_perspective_specular():
    directional = [{"type": "directional", "direction": [0, 0, -1]}]
    point = [{"type": "point", "position": [0, 0, 3]}]
    assert not variants.variant_for(make([ball("phong")], directional)).need_pos
    assert variants.variant_for(make([ball("phong", specular=0.5)], directional)).need_pos
    assert variants.variant_for(make([ball("phong")], point)).need_pos
    ortho = make([ball("phong", specular=0.5)], directional)
    ortho.camera.projection = "orthographic"
    assert not variants.variant_for(ortho).need_pos


def test_render_settings_become_flags():
    v = variants.variant_for(make([ball("gouraud")], visibility="painter",
                                  perspective_correct=False))
    assert v.has_vcolor and not v.zbuffer and not v.perspective_correct
    assert v.n_attr == 3


def test_the_kernel_writes_the_image_only_where_nothing_reads_the_samples():
    """bytes_out: one sample a pixel, nothing blended, no output beyond colour; a colour
    space, tone map or exposure changes nothing of it (they share one raster kernel)."""
    plain = make([ball("phong")])
    assert variants.variant_for(plain).bytes_out
    assert variants.variant_for(plain, ("color",)).bytes_out
    assert not variants.variant_for(plain, ("color", "depth")).bytes_out
    assert not variants.variant_for(make([ball("phong")], samples=2)).bytes_out
    glass = make([ball("phong", opacity=0.5)])
    assert not variants.variant_for(glass).bytes_out
    srgb = scene_mod.scene_from_dict({"image": {"color_space": "srgb", "exposure": 1,
                                                "tonemap": "reinhard"},
                                      "objects": [ball("phong")]})
    v = variants.variant_for(srgb)
    assert v.bytes_out and v.raster() == variants.variant_for(plain).raster()
    assert any("8-bit pixels" in line for line in v.describe())
    assert not any("8-bit pixels" in line for line in variants.variant_for(glass).describe())


SCENE = """\
image: {width: 32, height: 24}
objects:
  - primitive: {type: sphere, segments: 8, rings: 4}
    material: {shading: gouraud}
"""


def test_second_process_loads_kernels_from_the_disk_cache(tmp_path):
    """Run `scanline render` twice with a fresh Numba cache: the first run compiles and
    saves, the second loads every kernel and compiles nothing."""
    path = tmp_path / "s.yaml"
    path.write_text(SCENE)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), NUMBA_DEBUG_CACHE="1")

    def run():
        return subprocess.run([sys.executable, "-m", "renderer.cli.main", "render", str(path), "-o",
                               str(tmp_path / "s.png")], env=env, capture_output=True,
                              text=True, check=True).stdout

    first = run()
    second = run()
    assert "data saved" in first
    assert "data saved" not in second
    assert "data loaded" in second


def _textured(tmp_path, filter_):
    from PIL import Image
    import numpy as np

    Image.fromarray(np.zeros((8, 8, 3), np.uint8)).save(tmp_path / "t.png")
    return scene_mod.scene_from_dict({"objects": [{
        "primitive": {"type": "plane"},
        "material": {"texture": {"image": "t.png", "filter": filter_}}}]},
        source="t.yaml", base_dir=tmp_path)


def test_a_scene_without_textures_has_no_texture_stage():
    v = variants.variant_for(make([ball("phong")]))
    assert not v.need_uv and not v.textured and not v.need_lod
    assert v.layout().uv == -1
    assert not any("texel" in line for line in v.describe())


def test_nearest_only_builds_no_mip_pyramid(tmp_path):
    from renderer import pipeline

    s = _textured(tmp_path, "nearest")
    v = variants.variant_for(s)
    assert v.textured and not v.need_lod
    table = pipeline._material_table(s)
    pack, _ = pipeline._texture_pack(s, table, np.identity(3), np.zeros(3), np.zeros((0, 6)))
    assert pack.textures[:, 1].tolist() == [1]  # one level
    trilinear = _textured(tmp_path, "trilinear")
    assert variants.variant_for(trilinear).need_lod
    pack, _ = pipeline._texture_pack(trilinear, pipeline._material_table(trilinear),
                                  np.identity(3), np.zeros(3), np.zeros((0, 6)))
    assert pack.textures[:, 1].tolist() == [4]  # 8x8, 4x4, 2x2, 1x1


@pytest.mark.parametrize("name", ["shading_modes", "painter", "textures_maps",
                                  "procedural_bump", "textures_phong_map"])
def test_describe_lists_what_the_kernels_were_built_with(name, monkeypatch):
    """``scanline validate``'s stages (Variant.describe) are the code a render runs: the
    raster kernel is built with variant_for(scene) and the geometry stage with its
    GeometryFlags, nothing else, and describe() read from those flags says the same."""
    from pathlib import Path

    import renderer
    from renderer import geometry
    from renderer.raster import scanline

    built = {}
    raster_kernel, emit_kernel = scanline.raster_kernel, geometry.emit_kernel

    def raster_spy(variant):
        built["raster"] = variant
        return raster_kernel(variant)

    def emit_spy(flags):
        built["geometry"] = flags
        return emit_kernel(flags)

    monkeypatch.setattr(scanline, "raster_kernel", raster_spy)
    monkeypatch.setattr(geometry, "emit_kernel", emit_spy)
    path = Path(__file__).resolve().parents[1] / "scenes" / f"{name}.yaml"
    scene = renderer.load_scene(path, ["image.width=48", "image.height=32",
                                       "render.samples=1"])
    renderer.render(scene, threads=1)
    variant = variants.variant_for(scene)
    assert built["raster"] == variant
    assert built["geometry"] == variant.geometry()
    # The lines from the flags the kernels got: the raster kernel's, with the geometry
    # stage's own in place of the raster variant's copies.
    from_kernels = built["raster"]._replace(**built["geometry"]._asdict()).describe()
    assert from_kernels == variant.describe()
    lines = variant.describe()
    assert ("face lighting (flat)" in lines) == built["geometry"].has_flat
    assert ("one colour per triangle (flat or unlit)" in lines) == built["geometry"].has_const
    assert ("z-buffer" in lines) == built["raster"].zbuffer
    assert any("per-pixel" in line for line in lines) == built["raster"].has_pixel
    assert any("texel fetch" in line for line in lines) == built["raster"].need_uv
    assert any("procedural" in line for line in lines) == built["raster"].procedural


def test_geometry_flags_follow_the_materials():
    phong = variants.variant_for(make([ball("phong")],
                                      lights=[{"type": "directional",
                                               "direction": [0, 0, -1]}]))
    assert phong.geometry() == variants.GeometryFlags(has_flat=False, has_const=False)
    unlit = variants.variant_for(make([ball("unlit"), ball("phong")]))
    assert unlit.geometry() == variants.GeometryFlags(has_flat=False, has_const=True)
    flat = variants.variant_for(make([ball("flat")]))
    assert flat.geometry() == variants.GeometryFlags(has_flat=True, has_const=True)
