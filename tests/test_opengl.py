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

The cases skip, with the reason, where moderngl or EGL/llvmpipe cannot start (Debian:
libegl1 libegl-mesa0 libgl1-mesa-dri libgl1; PyPI: moderngl). Not covered, as GL is no
reference there: affine interpolation of clipped triangles, and textures (see
benchmarks/opengl.py).
"""
import sys
from pathlib import Path

import numpy as np
import pytest

import renderer
from renderer import images
from renderer.scene import scene_from_dict

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.opengl import GLRenderer, resolve  # noqa: E402

MIN_PSNR = 40.0
EDGE_TOLERANCE = 8          # of 255
MAX_EDGE_FRACTION = 0.005   # of the pixels

SIZE = {"width": 128, "height": 96, "background": [0.1, 0.1, 0.15]}


@pytest.fixture(scope="module")
def gl():
    r = GLRenderer()
    ok, reason = r.available()
    if not ok:
        pytest.skip(f"OpenGL reference unavailable: {reason}")
    yield r
    r.close()


def scene(**data):
    """A validated Scene from keyword sections, at the small test size by default."""
    return scene_from_dict({"image": SIZE, **data}, source="<test_opengl>")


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
    d = images.compare(ours, theirs, tolerance=EDGE_TOLERANCE, max_fraction=MAX_EDGE_FRACTION)
    picture = tmp_path / f"{name}.png"
    images.write_image(np.concatenate(
        [ours, theirs, images.diff_image(ours, theirs, EDGE_TOLERANCE)], axis=1), picture)
    why = f"{name}: " + "; ".join(images.format_diff(d)) + f" (ours | GL | diff: {picture})"
    assert d.psnr >= MIN_PSNR, why
    assert d.agree, why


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
