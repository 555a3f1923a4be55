"""renderer.kinds, renderer.params, renderer.tolerances: one registry per kind of name
(with the integers the kernels store unchanged), one Param class, each epsilon named once."""
import io
import pathlib
import re
import tokenize

import pytest

from renderer import geometry, kinds, meshes, params, procedural, shading, textures, tolerances
from renderer import variants
from renderer.errors import SceneError
from renderer.scene import scene_from_dict

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_the_kernels_integers_are_unchanged():
    assert kinds.SHADING_MODES == {"unlit": 0, "flat": 1, "gouraud": 2, "phong": 3,
                                   "phong_map": 4, "matcap": 5}
    assert kinds.TEXTURE_WRAPS == {"repeat": 0, "clamp": 1, "mirror": 2}
    assert kinds.TEXTURE_FILTERS == {"nearest": 0, "bilinear": 1, "trilinear": 2}
    assert kinds.NORMAL_MAP_SPACES == {"tangent": 0, "object": 1}
    assert kinds.CULL_MODES == {"back": 1, "front": 2, "none": 0}
    assert kinds.PROCEDURAL_TEXTURES == {"stripes": 1, "smooth_stripes": 2, "checker": 3,
                                         "noise": 4, "marble": 5, "wood": 6}


def test_the_modules_use_the_registries():
    assert shading.SHADING_MODES is kinds.SHADING_MODES
    assert (shading.UNLIT, shading.PHONG, shading.MATCAP) == (kinds.UNLIT, kinds.PHONG, kinds.MATCAP)
    assert (shading.NORMAL_TANGENT, shading.NORMAL_OBJECT) == (0, 1)
    assert textures.WRAP_MODES is kinds.TEXTURE_WRAPS
    assert textures.FILTER_MODES is kinds.TEXTURE_FILTERS
    assert textures.FILTER_TRILINEAR == kinds.FILTER_TRILINEAR
    assert geometry.CULL_MODES == kinds.CULL_MODES   # geometry keeps its own dict: same values
    assert {mode for mode, value in kinds.SHADING_MODES.items()
            if value in variants.PER_PIXEL} == set(kinds.PER_PIXEL_SHADING)


def test_the_registries_with_specs_follow_their_names():
    assert tuple(meshes.PRIMITIVES) == kinds.PRIMITIVE_TYPES
    assert {name: spec.id for name, spec in procedural.PATTERNS.items()} == kinds.PROCEDURAL_TEXTURES
    assert procedural.MARBLE == kinds.MARBLE and procedural.KINDS == kinds.PARAM_KINDS


def test_one_param_class():
    assert meshes.Param is params.Param and procedural.Param is params.Param
    for spec in [*meshes.PRIMITIVES.values(), *procedural.PATTERNS.values()]:
        for param in spec.params.values():
            assert type(param) is params.Param and param.kind in kinds.PARAM_KINDS
    assert all(p.slot is None for spec in meshes.PRIMITIVES.values() for p in spec.params.values())
    assert all(p.slot is not None
               for spec in procedural.PATTERNS.values() for p in spec.params.values())
    with pytest.raises(ValueError, match="parameter kind 'vec4' is not one of float, int"):
        params.Param(0.0, "vec4")


@pytest.mark.parametrize("key, value, names", [
    ("shading", "toon", kinds.SHADING_MODES),
    ("texture", {"image": "t.png", "filter": "cubic"}, kinds.TEXTURE_FILTERS),
    ("texture", {"image": "t.png", "wrap": "border"}, kinds.TEXTURE_WRAPS),
    ("normal_map", {"image": "t.png", "space": "world"}, kinds.NORMAL_MAP_SPACES),
])
def test_the_loader_lists_the_registries_names(tmp_path, key, value, names):
    from PIL import Image

    Image.new("RGB", (2, 2)).save(tmp_path / "t.png")
    data = {"objects": [{"primitive": {"type": "plane"}, "material": {key: value}}]}
    with pytest.raises(SceneError) as info:
        scene_from_dict(data, "s.yaml", tmp_path)
    assert f"must be one of {', '.join(names)}, got" in str(info.value)


def test_the_moved_epsilons_keep_their_values():
    assert (tolerances.MIN_UP_SINE, tolerances.MIN_UV_SINE, tolerances.MIN_TANGENT_FRACTION,
            tolerances.GRADIENT_STEP) == (1e-9, 1e-12, 1e-9, 1e-4)
    assert (tolerances.MIN_LOD_RHO2, tolerances.MAX_LOD_RHO2,
            tolerances.MIN_LIGHT_MAP_R2, tolerances.EXACT_GEOMETRY_RTOL) == (1e-300, 1e300,
                                                                              1e-300, 1e-9)
    assert procedural.GRADIENT_STEP is tolerances.GRADIENT_STEP


#: Modules whose small literals are not the renderer's epsilons: the stability command's
#: experiments (depth gaps, sliver sizes, judging margins: every module of its package)
#: and the raster kernel's own exact-arithmetic constant (renderer/raster, another part's).
NOT_EPSILONS = ("renderer/diagnostics/stability/", "renderer/tolerances.py")


def test_no_epsilon_literal_outside_tolerances():
    found = []
    for path in sorted((ROOT / "renderer").rglob("*.py")):
        name = path.relative_to(ROOT).as_posix()
        if name.startswith((*NOT_EPSILONS, "renderer/raster/")):
            continue
        tokens = tokenize.tokenize(io.BytesIO(path.read_bytes()).readline)
        found += [f"{name}:{tok.start[0]}: {tok.string}" for tok in tokens
                  if tok.type == tokenize.NUMBER and re.search(r"[eE]-", tok.string)]
    assert found == []
