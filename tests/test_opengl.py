"""Our images against OpenGL's: moderngl on Mesa's llvmpipe, headless through EGL.

benchmarks/opengl.py draws a scene from the same world-space arrays, matrices, material
and light tables as renderer.render, with the contract's conventions (clip-space y
negated, clockwise GL winding as front: SCENE_FORMAT.md, Conventions) and the contract's
shading formula written again in GLSL. Each case builds a small scene and asks that the
two images agree: PSNR >= 40 dB and at most 0.5% of pixels differing by more than 8/255.

The 0.5% is for edges only: llvmpipe snaps vertices to 1/256 pixel and computes in
float32, so a pixel whose centre lies within about 1/256 pixel of an edge may be covered
by the neighbouring triangle (or the background) in one image and not in the other.
Inside triangles the colours agree to a level or so. Do not loosen the bar when a case
fails: look at the images (written to the test's tmp_path) and find which side is wrong
against the contract.

Textured cases (TEXTURE_CASES) sample our decoded texels and our box-filtered mip levels
through GL samplers (GL_RGB32F, so llvmpipe filters in float32 rather than with its 8-bit
fixed-point weights of unorm8 textures): the colour texture multiplies D and the
specular map S per pixel, normal, bump, phong and matcap maps as benchmarks/opengl.py
says. One expected difference: GL selects the mip level of a trilinear texture per 2x2
quad, from finite differences and llvmpipe's piecewise-linear log2; ours is exact per
pixel. On a surface seen at a slant that moves the blend between two levels by a few
hundredths, a few levels of 255 where the levels differ (measured: at most 7/255 on the
horizon strip of scenes/textures_filters.yaml, none over 8); the tilted trilinear case
meets the bar with that difference in it, and the head-on and magnified trilinear cases
check everything else of the filter where the approximation cannot matter.

The cases skip, with the reason, where moderngl or EGL/llvmpipe cannot start (Debian:
libegl1 libegl-mesa0 libgl1-mesa-dri libgl1; PyPI: moderngl). Not covered, as GL is no
reference there: affine interpolation of clipped triangles (see benchmarks/opengl.py).
"""
import shutil
import sys

import numpy as np
import pytest

import renderer
from renderer import textures
from renderer.benchmarks.opengl import GL_WRAP, GLRenderer, resolve
from renderer.errors import SceneError
from renderer.scene import scene_from_dict

# The bar (conftest.assert_agrees_with_gl, which tests/test_models.py meets too): PSNR
# >= 40 dB, at most 0.5% of the pixels over 8/255. The gl fixture (one GLRenderer per
# session, skipped with its reason) is conftest's.
from conftest import SCENES
from conftest import assert_agrees_with_gl as assert_agrees

SIZE = {"width": 128, "height": 96, "background": [0.1, 0.1, 0.15]}


def scene(base_dir=".", **data):
    """A validated Scene from keyword sections, at the small test size by default; paths
    (textures, meshes) relative to ``base_dir``."""
    return scene_from_dict({"image": SIZE, **data}, source="<test_opengl>", base_dir=base_dir)


# Scene data by case name, built in the test (a broken scene fails its case, not the module).
CASES = {
    "phong_sphere_directional_and_point": dict(
        camera={"eye": [0, 0.5, 3.5], "target": [0, 0, 0], "fov": 45},
        lights=[
            {"type": "ambient", "color": [0.1, 0.1, 0.1]},
            {"type": "directional", "direction": [-1, -1, -1], "color": [0.7, 0.7, 0.6]},
            {"type": "point", "position": [1.5, 1.0, 2.0], "color": [0.6, 0.7, 1.0],
             "attenuation": [1, 0.2, 0.1]},
        ],
        objects=[{"primitive": {"type": "sphere", "radius": 1.0, "segments": 40, "rings": 20},
                  "material": {"shading": "phong", "diffuse": [0.8, 0.3, 0.2],
                               "specular": 0.6, "shininess": 40}}],
    ),
    "gouraud_torus": dict(
        camera={"eye": [0, 2, 3], "target": [0, 0, 0], "fov": 50},
        lights=[
            {"type": "ambient", "color": [0.05, 0.05, 0.05]},
            {"type": "directional", "direction": [0, -1, -0.5], "color": [0.8, 0.8, 0.8]},
            {"type": "point", "position": [-2, 1, 1], "color": [0.5, 0.2, 0.1]},
        ],
        objects=[{"primitive": {"type": "torus", "major_radius": 1.0, "minor_radius": 0.35,
                                "segments": 48, "rings": 24},
                  "material": {"shading": "gouraud", "diffuse": [0.3, 0.7, 0.4],
                               "specular": 0.4, "shininess": 16},
                  "transform": {"rotate": [20, 0, 10]}}],
    ),
    "flat_cube": dict(
        camera={"eye": [2, 1.5, 3], "target": [0, 0, 0], "fov": 45},
        lights=[
            {"type": "ambient", "color": [0.15, 0.15, 0.15]},
            {"type": "directional", "direction": [-0.5, -1, -0.3], "color": [0.8, 0.8, 0.8]},
            {"type": "point", "position": [2, 0, 2], "color": [0.4, 0.4, 0.2]},
        ],
        objects=[{"primitive": {"type": "cube", "size": 1.4},
                  "material": {"shading": "flat", "diffuse": [0.9, 0.6, 0.2],
                               "specular": 0.5, "shininess": 8},
                  "transform": {"rotate": [10, 30, 0]}}],
    ),
    # No `lights` key: the headlight. Every shading mode, an orthographic camera.
    "orthographic_every_mode": dict(
        camera={"projection": "orthographic", "eye": [4, 3, 5], "target": [0, 0.3, 0],
                "height": 4.0, "near": 1.0, "far": 20.0},
        objects=[
            {"primitive": {"type": "plane", "size": 4, "subdivisions": 2},
             "material": {"shading": "unlit", "diffuse": [0.4, 0.4, 0.45]}},
            {"primitive": {"type": "cube", "size": 0.9},
             "material": {"shading": "flat", "diffuse": [0.8, 0.25, 0.2]},
             "transform": {"translate": [-1, 0.45, 0], "rotate": [0, 20, 0]}},
            {"primitive": {"type": "cylinder", "radius": 0.4, "height": 1.2, "segments": 24},
             "material": {"shading": "phong", "diffuse": [0.2, 0.5, 0.85], "specular": 0.5,
                          "shininess": 24},
             "transform": {"translate": [0.4, 0.6, -1]}},
            {"primitive": {"type": "sphere", "radius": 0.5},
             "material": {"shading": "gouraud", "diffuse": [0.9, 0.75, 0.2],
                          "specular": 0.3},
             "transform": {"translate": [0.9, 0.5, 0.9]}},
        ],
    ),
    # A floor that runs behind the eye and a cube cut by the near plane: both are clipped
    # in clip space; the cut cube shows its inside (cull none).
    "near_plane_crossing": dict(
        camera={"eye": [0, 0.6, 0], "target": [0, 0.2, -2], "fov": 70, "near": 0.5},
        render={"cull": "none"},
        lights=[
            {"type": "ambient", "color": [0.1, 0.1, 0.1]},
            {"type": "point", "position": [0.5, 1.5, -1], "color": [1, 0.9, 0.8],
             "attenuation": [0.5, 0.2, 0.1]},
        ],
        objects=[
            {"primitive": {"type": "plane", "size": 12, "subdivisions": 3},
             "material": {"shading": "phong", "diffuse": [0.6, 0.6, 0.6], "specular": 0.3,
                          "shininess": 16}},
            {"primitive": {"type": "cube", "size": 1.0},
             "material": {"shading": "flat", "diffuse": [0.9, 0.5, 0.2]},
             "transform": {"translate": [0.3, 0.6, -0.6], "rotate": [15, 30, 0]}},
        ],
    ),
    "painter_cull_front": dict(
        camera={"eye": [0, 1.5, 5], "target": [0, 0, 0], "fov": 45},
        render={"visibility": "painter", "cull": "front"},
        objects=[
            {"primitive": {"type": "cube", "size": 1.0},
             "material": {"shading": "flat", "diffuse": [0.85, 0.2, 0.2]},
             "transform": {"scale": [3, 0.2, 1.4], "rotate": [0, 25, 20]}},
            {"primitive": {"type": "sphere", "radius": 0.6, "segments": 24, "rings": 12},
             "material": {"shading": "gouraud", "diffuse": [0.9, 0.85, 0.3]},
             "transform": {"translate": [0, 0, 0.6]}},
        ],
    ),
    "supersampled_many_lights": dict(
        camera={"eye": [0, 0, 4], "target": [0, 0, 0], "fov": 40},
        render={"samples": 3},
        lights=[{"type": "ambient", "color": [0.05, 0.05, 0.05]}] + [
            {"type": "point", "color": [0.08, 0.06, 0.05],
             "position": [2 * np.cos(k), 2 * np.sin(k), 1.5]} for k in range(20)
        ] + [{"type": "directional", "direction": [0, 0, -1], "color": [0.2, 0.2, 0.3]}],
        objects=[{"primitive": {"type": "torus_knot", "radius": 1.0, "tube_radius": 0.25,
                                "segments": 200, "tube_segments": 12},
                  "material": {"shading": "phong", "diffuse": [0.7, 0.7, 0.7],
                               "specular": 0.4, "shininess": 20}}],
    ),
    # Lit from below at a grazing angle, seen from above: R.V > 0 while N.L < 0, so
    # only the ambient term may show (the specular term only where N.L > 0).
    "specular_only_where_lit": dict(
        camera={"eye": [-3, 2.5, 0], "target": [0, 0, 0], "fov": 60},
        lights=[{"type": "ambient", "color": [0.2, 0.2, 0.2]},
                {"type": "directional", "direction": [-0.8, 0.6, 0], "color": [1, 1, 1]}],
        objects=[{"primitive": {"type": "plane", "size": 2, "subdivisions": 4},
                  "material": {"shading": mode, "diffuse": [0.5, 0.5, 0.5], "specular": 1.0,
                               "shininess": 1},
                  "transform": {"translate": [0, 0, z]}}
                 for mode, z in (("phong", -2.1), ("gouraud", 0.0), ("flat", 2.1))],
    ),
    "zbuffer_interpenetrating": dict(
        camera={"eye": [0, 1.5, 5], "target": [0, 0, 0], "fov": 45},
        render={"cull": "none"},
        objects=[
            {"primitive": {"type": "cube", "size": 1.0},
             "material": {"shading": "flat", "diffuse": [0.85, 0.2, 0.2]},
             "transform": {"scale": [3, 0.2, 1.4], "rotate": [0, 25, 20]}},
            {"primitive": {"type": "cube", "size": 1.0},
             "material": {"shading": "phong", "diffuse": [0.2, 0.45, 0.9], "specular": 0.5},
             "transform": {"scale": [3, 0.2, 1.4], "rotate": [0, -25, -20]}},
        ],
    ),
    # Lit materials without a non-ambient light are drawn as their ambient colour.
    "ambient_only_affine": dict(
        camera={"eye": [0, 0, 3], "target": [0, 0, 0], "fov": 50},
        render={"perspective_correct": False},
        lights=[{"type": "ambient", "color": [0.6, 0.5, 0.4]}],
        objects=[{"primitive": {"type": "sphere", "radius": 0.9},
                  "material": {"shading": "phong", "diffuse": [0.9, 0.9, 0.9],
                               "ambient": [0.5, 1.0, 0.25]}}],
    ),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_agrees_with_opengl(gl, name, tmp_path):
    s = scene(**CASES[name])
    ours = renderer.render(s)
    theirs = gl.render(s)
    assert theirs.shape == ours.shape == (s.image.height, s.image.width, 3)
    assert_agrees(ours, theirs, name, tmp_path)


# --- textures -------------------------------------------------------------------------

PROJECT_TEXTURES = ("checker.png", "grid_uv.png", "bricks.png", "bricks_normal.png",
                    "bricks_height.png", "specular.png", "matcap.png")

# A quad facing +z whose UVs run past [0, 1] on both sides (negative ones too), so that
# each wrap mode decides most of the pixels.
QUAD_OBJ = """v -1 -1 0
v 1 -1 0
v 1 1 0
v -1 1 0
vt -1.3 -1.2
vt 1.7 -1.2
vt 1.7 1.8
vt -1.3 1.8
vn 0 0 1
f 1/1/1 2/2/1 3/3/1 4/4/1
"""


@pytest.fixture(scope="module")
def texture_dir(tmp_path_factory):
    """A folder with the project's textures (textures/*.png), textures made here and a
    mesh: tile8.png, 8 x 8 random colours (wrap cases: magnified, so the wrapped
    bilinear taps at every seam show); dome_normals.png, an object-space normal map for
    the plane primitive (u along +x, v along -z, facing +y) that tilts its normals
    outward like a dome; quad.obj (QUAD_OBJ)."""
    from PIL import Image
    root = tmp_path_factory.mktemp("gl_textures")
    (root / "textures").mkdir()
    for name in PROJECT_TEXTURES:
        shutil.copy(SCENES / "textures" / name, root / "textures" / name)
    rng = np.random.default_rng(7)
    Image.fromarray(rng.integers(0, 256, (8, 8, 3), dtype=np.uint8), "RGB").save(
        root / "textures" / "tile8.png")
    c = (np.arange(64) + 0.5) / 64 - 0.5
    u, v = np.meshgrid(c, -c)                 # image rows top to bottom: v decreasing
    n = np.stack([1.4 * u, np.ones_like(u), -1.4 * v], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    Image.fromarray(np.rint((0.5 * n + 0.5) * 255).astype(np.uint8), "RGB").save(
        root / "textures" / "dome_normals.png")
    (root / "quad.obj").write_text(QUAD_OBJ)
    return root


def _unlit_texture(**texture):
    return {"shading": "unlit", "diffuse": [1, 1, 1], "texture": texture}


# A plane running away from a perspective camera, the checker (32-texel squares) tiled
# 3 x 3: magnified in front, minified toward the back, lambda from about -1 to 3.
TILTED_CAMERA = {"eye": [0, 1.3, 2.6], "target": [0, 0, -0.6], "fov": 50, "far": 50}


def _tilted_plane(filter):
    return dict(camera=TILTED_CAMERA, objects=[
        {"primitive": {"type": "plane", "size": 4, "subdivisions": 2},
         "material": _unlit_texture(image="textures/checker.png", filter=filter, scale=[3, 3])}])


def _wrap_quad(wrap):
    return dict(camera={"projection": "orthographic", "eye": [0, 0, 5], "target": [0, 0, 0],
                        "height": 2.4},
                objects=[{"mesh": "quad.obj", "transform": {"rotate": [0, 0, 8]},
                          "material": _unlit_texture(image="textures/tile8.png",
                                                     filter="bilinear", wrap=wrap)}])


KEY_LIGHTS = [{"type": "ambient", "color": [0.12, 0.12, 0.12]},
              {"type": "directional", "direction": [0.6, -0.7, -0.4], "color": [0.9, 0.88, 0.8]}]
TORUS = {"type": "torus", "major_radius": 0.8, "minor_radius": 0.35, "segments": 64,
         "rings": 32}

TEXTURE_CASES = {
    "filter_nearest_tilted_plane": _tilted_plane("nearest"),
    "filter_bilinear_tilted_plane": _tilted_plane("bilinear"),
    # GL's level of detail (per 2x2 quad, finite differences, llvmpipe's fast log2) is
    # not ours (exact, per pixel): measured here at most 6/255, on ~8% of the pixels
    # over 2/255, all toward the back where two levels blend; within the bar.
    "filter_trilinear_tilted_plane": _tilted_plane("trilinear"),
    # Trilinear where GL's approximation of lambda cannot matter. Head-on, orthographic:
    # the derivatives are constant, so finite differences are exact, and the scale puts
    # rho = 256 s / 80 px = 4 sqrt(2), rho^2 = 32, a power of two, where llvmpipe's
    # piecewise-linear log2 is exact: lambda = 2.5, levels 2 and 3 blended half and half.
    # (At scale 3, lambda = log2(9.6), the approximation alone gives up to 7/255 here.)
    # Magnified (lambda < 0): GL_LINEAR magnification of level 0 in both.
    "filter_trilinear_head_on": dict(
        camera={"projection": "orthographic", "eye": [0, 0, 5], "target": [0, 0, 0],
                "height": 2.4},
        objects=[{"primitive": {"type": "plane", "size": 2.0}, "transform": {"rotate": [90, 0, 12]},
                  "material": _unlit_texture(image="textures/grid_uv.png", filter="trilinear",
                                             scale=[4 * 2 ** 0.5 * 80 / 256] * 2)}]),
    "filter_trilinear_magnified": dict(
        camera=TILTED_CAMERA,
        objects=[{"primitive": {"type": "plane", "size": 4, "subdivisions": 2},
                  "material": _unlit_texture(image="textures/tile8.png", filter="trilinear",
                                             scale=[0.8, 0.8], wrap="mirror")}]),
    "wrap_repeat": _wrap_quad("repeat"),
    "wrap_clamp": _wrap_quad("clamp"),
    "wrap_mirror": _wrap_quad("mirror"),
    # Supersampled: the level of detail at the sample scale (2x2 samples a pixel).
    "trilinear_supersampled": dict(render={"samples": 2}, **_tilted_plane("trilinear")),
    # A point light close in front of a wall: its highlight cut by the map's dull stripes.
    "specular_map_point_light": dict(
        camera={"eye": [0, 0, 3], "target": [0, 0, 0], "fov": 45},
        lights=[{"type": "ambient", "color": [0.08, 0.08, 0.1]},
                {"type": "point", "position": [-0.4, 0.3, 1.2], "color": [0.9, 0.9, 0.9]}],
        objects=[{"primitive": {"type": "plane", "size": 2.2, "subdivisions": 4},
                  "transform": {"rotate": [90, 15, 0]},
                  "material": {"shading": "phong", "diffuse": [0.15, 0.3, 0.55],
                               "specular": 1.0, "shininess": 16,
                               "specular_map": {"image": "textures/specular.png",
                                                "filter": "bilinear"}}}]),
    # Curved: interpolated tangents, Gram-Schmidt against the interpolated normal.
    "normal_map_tangent_sphere": dict(
        camera={"eye": [0, 0.4, 3], "target": [0, 0, 0], "fov": 45}, lights=KEY_LIGHTS,
        objects=[{"primitive": {"type": "sphere", "radius": 1.0, "segments": 48, "rings": 24},
                  "transform": {"rotate": [20, 30, 0]},
                  "material": {"shading": "phong", "diffuse": [0.8, 0.6, 0.5], "specular": 0.3,
                               "shininess": 24,
                               "normal_map": {"image": "textures/bricks_normal.png",
                                              "scale": [4, 2]}}}]),
    # Object space under a non-uniform scale: the map's normals go through the inverse
    # transpose of the model matrix.
    "normal_map_object_space_scaled": dict(
        camera={"eye": [0.3, 0.4, 3], "target": [0, 0, 0], "fov": 45}, lights=KEY_LIGHTS,
        objects=[{"primitive": {"type": "plane", "size": 1.6, "subdivisions": 2},
                  "transform": {"rotate": [90, 20, 0], "scale": [1.5, 1, 0.7]},
                  "material": {"shading": "phong", "diffuse": [0.7, 0.7, 0.7], "specular": 0.4,
                               "shininess": 20,
                               "normal_map": {"image": "textures/dome_normals.png",
                                              "space": "object"}}}]),
    "bump_map_plane": dict(
        camera={"eye": [0, 0.3, 2.6], "target": [0, 0, 0], "fov": 45},
        lights=[{"type": "ambient", "color": [0.15, 0.15, 0.15]},
                {"type": "directional", "direction": [0.6, -0.7, -0.3], "color": [1.2, 1.15, 1.1]}],
        objects=[{"primitive": {"type": "plane", "size": 2.0, "subdivisions": 2},
                  "transform": {"rotate": [80, 10, 0]},
                  "material": {"shading": "phong", "diffuse": [0.8, 0.5, 0.4], "specular": 0.25,
                               "shininess": 24,
                               "bump_map": {"image": "textures/bricks_height.png",
                                            "strength": 0.0156}}}]),
    # A phong map with a colour texture: T * D + S with D and S looked up by the normal.
    "phong_map_textured_torus": dict(
        camera={"eye": [0, 0.8, 3.2], "target": [0, 0, 0], "fov": 45},
        lights=KEY_LIGHTS + [{"type": "directional", "direction": [1, 0.2, -0.3],
                              "color": [0.25, 0.3, 0.4]}],
        objects=[{"primitive": TORUS, "transform": {"rotate": [55, 0, 15]},
                  "material": {"shading": "phong_map", "diffuse": [1, 1, 1], "specular": 0.7,
                               "shininess": 40,
                               "texture": {"image": "textures/bricks.png", "filter": "bilinear",
                                           "scale": [3, 1]}}}]),
    "matcap_torus": dict(
        camera={"eye": [0, 0.8, 3.2], "target": [0, 0, 0], "fov": 45},
        objects=[{"primitive": TORUS, "transform": {"rotate": [55, 0, 15]},
                  "material": {"shading": "matcap", "matcap": "textures/matcap.png"}}]),
    # Gouraud and flat keep D and S apart: the texture multiplies D alone, per pixel.
    "gouraud_textured_specular_sphere": dict(
        camera={"eye": [0, 0.4, 3], "target": [0, 0, 0], "fov": 45},
        lights=KEY_LIGHTS + [{"type": "point", "position": [1.5, 1.0, 2.0],
                              "color": [0.5, 0.5, 0.6]}],
        objects=[{"primitive": {"type": "sphere", "radius": 1.0, "segments": 48, "rings": 24},
                  "transform": {"rotate": [0, -20, 0]},
                  "material": {"shading": "gouraud", "diffuse": [1, 1, 1], "specular": 0.6,
                               "shininess": 12,
                               "texture": {"image": "textures/bricks.png", "filter": "bilinear",
                                           "scale": [4, 2]}}}]),
    "flat_textured_specular_map_cube": dict(
        camera={"eye": [2, 1.5, 3], "target": [0, 0, 0], "fov": 45},
        lights=[{"type": "ambient", "color": [0.15, 0.15, 0.15]},
                {"type": "directional", "direction": [-0.5, -1, -0.3], "color": [0.8, 0.8, 0.8]},
                {"type": "point", "position": [2, 0, 2], "color": [0.4, 0.4, 0.3]}],
        objects=[{"primitive": {"type": "cube", "size": 1.4}, "transform": {"rotate": [10, 30, 0]},
                  "material": {"shading": "flat", "diffuse": [1, 1, 1], "specular": 0.5,
                               "shininess": 8,
                               "texture": {"image": "textures/grid_uv.png", "filter": "bilinear"},
                               "specular_map": {"image": "textures/specular.png",
                                                "filter": "bilinear"}}}]),
}


@pytest.mark.parametrize("name", sorted(TEXTURE_CASES))
def test_textured_agrees_with_opengl(gl, texture_dir, name, tmp_path):
    s = scene(base_dir=texture_dir, **TEXTURE_CASES[name])
    ours = renderer.render(s)
    theirs = gl.render(s)
    assert gl.last_textures >= 1
    assert_agrees(ours, theirs, name, tmp_path)


def test_bump_map_filter_other_than_bilinear_is_refused(texture_dir):
    """A bump map is sampled bilinear (its gradient needs continuous heights); a scene
    asking for nearest gets a one-line error rather than a silently different image."""
    data = TEXTURE_CASES["bump_map_plane"]
    material = dict(data["objects"][0]["material"])
    material["bump_map"] = dict(material["bump_map"], filter="nearest")
    with pytest.raises(SceneError, match="bump_map.filter: a bump map is sampled bilinear"):
        scene(base_dir=texture_dir, **dict(data, objects=[dict(data["objects"][0],
                                                                material=material)]))


def test_gl_textures_hold_our_texels_and_levels(gl, texture_dir):
    """The GL texture of a trilinear map holds our texels at every level (a 200 x 120
    image: odd sizes down the chain), in GL_RGB32F, with the wrap mode asked for."""
    import ctypes

    from renderer.benchmarks.opengl import _gl_function
    levels = textures.load_texture(SCENES / "textures" / "checker_npot.png",
                                   "trilinear", "mirror").levels
    assert len(levels) == 8 and levels[-1].shape == (1, 1, 3)
    tex = gl.texture(levels, "trilinear", "mirror")
    try:
        for k, level in enumerate(levels):
            back = np.frombuffer(tex.read(level=k), np.float32).reshape(level.shape)
            assert np.array_equal(back, level), f"level {k}"
        get = _gl_function("glGetTextureParameteriv", None, ctypes.c_uint, ctypes.c_uint,
                           ctypes.POINTER(ctypes.c_int))
        value = ctypes.c_int()
        for pname in (0x2802, 0x2803):   # GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T
            get(tex.glo, pname, ctypes.byref(value))
            assert value.value == GL_WRAP["mirror"]
        assert tex.dtype == "f4" and tex.components == 3
    finally:
        tex.release()


def test_background_only(gl):
    s = scene(camera={"eye": [0, 0, 5], "target": [0, 0, 0]},
              objects=[{"primitive": {"type": "cube"}, "transform": {"translate": [0, 0, 10]}}])
    image = gl.render(s)
    assert (image == np.floor(255 * np.array(SIZE["background"]) + 0.5)).all()


def test_renderer_is_llvmpipe_with_float_depth(gl):
    gl.render(scene(objects=[{"primitive": {"type": "cube"}}]), repeats=2)
    assert "llvmpipe" in gl.info["GL_RENDERER"]
    assert gl.depth_bits == 32
    assert len(gl.last_times) == 2 and gl.last_seconds > 0


def test_unavailable_says_why(monkeypatch):
    monkeypatch.setitem(sys.modules, "moderngl", None)   # import moderngl -> ImportError
    ok, reason = GLRenderer().available()
    assert not ok
    assert "moderngl" in reason


def test_resolve_clamps_filters_and_rounds():
    samples = np.zeros((2, 4, 3), np.float32)
    samples[:, :2] = [2.0, -1.0, np.nan]                   # clamped to 1, 0; NaN is 0
    samples[:, 2:, 0] = [[0.25, 0.5], [0.75, 0.5]]         # mean 0.5: 127.5 rounds up
    samples[:, 2:, 1] = [[0.0, 0.0], [0.0, 1.0]]           # mean 0.25: 63.75
    samples[:, 2:, 2] = 1.5                                # clamped before the mean
    out = resolve(samples, 2)
    assert out.dtype == np.uint8
    assert out.tolist() == [[[255, 0, 0], [128, 64, 255]]]
