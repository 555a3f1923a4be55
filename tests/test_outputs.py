"""Outputs beyond colour (renderer/outputs.py): every expected value computed here from
the contract (SCENE_FORMAT.md, "Outputs"): ray-plane and ray-sphere intersections at the
pixel centres, the documented UV layout of the plane primitive, the colour image's own
coverage; the writers read back with the real libraries (NumPy, OpenEXR, Pillow)."""
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import renderer
from renderer import images, outputs, transforms
from renderer.errors import OutputError
from renderer.scene import scene_from_dict

W, H = 96, 72


def _scene(objects, camera=None, samples=1, visibility="zbuffer", width=W, height=H,
           background=(0, 0, 0), lights=None):
    data = {"image": {"width": width, "height": height, "background": list(background)},
            "camera": camera or {"eye": [0, 1.0, 4], "target": [0, 0, 0], "fov": 50},
            "objects": objects,
            "render": {"samples": samples, "visibility": visibility}}
    if lights is not None:
        data["lights"] = lights
    return scene_from_dict(data)


def _rays(scene):
    """Per pixel centre: the eye-space direction of its ray, scaled so that z = -1
    (perspective camera), (H, W, 3)."""
    cam = scene.camera
    w, h = scene.image.width, scene.image.height
    j, i = np.mgrid[0:h, 0:w]
    x_ndc = 2.0 * (i + 0.5) / w - 1.0
    y_ndc = 1.0 - 2.0 * (j + 0.5) / h
    t = math.tan(math.radians(cam.fov) / 2.0)
    return np.stack([x_ndc * t * w / h, y_ndc * t, -np.ones_like(x_ndc)], axis=-1)


def _eye(scene, world):
    view = transforms.look_at(scene.camera.eye, scene.camera.target, scene.camera.up)
    return (view[:3, :3] @ np.asarray(world, float)) + view[:3, 3], view


def _plane_scene(**kw):
    return _scene([{"primitive": {"type": "plane", "size": 3, "subdivisions": 3},
                    "material": {"shading": "unlit", "diffuse": [1, 1, 1]},
                    "transform": {"rotate": [35, 20, 10], "translate": [0.1, -0.2, 0.3]}}],
                  **kw)


def test_depth_of_a_tilted_plane_is_the_ray_plane_intersection():
    scene = _plane_scene()
    out = renderer.render(scene, outputs=("depth", "object_id"))
    model = transforms.model_matrix([0.1, -0.2, 0.3], [35, 20, 10], 1.0)
    point, view = _eye(scene, model[:3, 3])
    normal = view[:3, :3] @ (transforms.normal_matrix(model) @ [0.0, 1.0, 0.0])
    d = _rays(scene)
    # The point t d on the plane: n.(t d - p) = 0; depth = -z = t (d_z = -1).
    expect = (normal @ point) / (d @ normal)
    hit = out["object_id"] == 0
    assert hit.mean() > 0.3
    rel = np.abs(out["depth"][hit] - expect[hit]) / expect[hit]
    print(f"tilted plane depth: max relative error {rel.max():.3g} over {hit.sum()} px")
    assert rel.max() < 2 * 2.0 ** -24      # float32 rounding of the exact value
    assert np.all(np.isinf(out["depth"][~hit]))


def test_orthographic_depth_is_linear_eye_depth():
    cam = {"projection": "orthographic", "eye": [0, 1, 4], "target": [0, 0, 0],
           "height": 3.0}
    scene = _plane_scene(camera=cam)
    out = renderer.render(scene, outputs=("depth", "object_id"))
    model = transforms.model_matrix([0.1, -0.2, 0.3], [35, 20, 10], 1.0)
    point, view = _eye(scene, model[:3, 3])
    normal = view[:3, :3] @ (transforms.normal_matrix(model) @ [0.0, 1.0, 0.0])
    j, i = np.mgrid[0:H, 0:W]
    x = (2.0 * (i + 0.5) / W - 1.0) * 1.5 * W / H
    y = (1.0 - 2.0 * (j + 0.5) / H) * 1.5
    # z on the plane through (x, y): n.(x, y, z) = n.p.
    z = (normal @ point - normal[0] * x - normal[1] * y) / normal[2]
    hit = out["object_id"] == 0
    assert hit.mean() > 0.3
    assert np.allclose(out["depth"][hit], -z[hit], rtol=1e-6, atol=0)


def _coloured_objects():
    """Three unlit boxes and a sphere in distinct colours, overlapping and
    interpenetrating."""
    colours = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0]]
    shapes = [({"type": "cube", "size": 1.2}, [-0.5, 0, 0], [0, 30, 0]),
              ({"type": "cube", "size": 1.0}, [0.1, 0.2, 0.2], [20, 10, 0]),
              ({"type": "sphere", "radius": 0.6, "segments": 24, "rings": 12},
               [0.7, -0.1, 0.4], [0, 0, 0]),
              ({"type": "torus", "major_radius": 0.7, "minor_radius": 0.2}, [0.0, -0.3, 0.6], [60, 0, 0])]
    return [{"primitive": p, "material": {"shading": "unlit", "diffuse": c},
             "transform": {"translate": t, "rotate": r}}
            for (p, t, r), c in zip(shapes, colours)], colours


@pytest.mark.parametrize("visibility", ["zbuffer", "painter"])
def test_object_id_is_the_colour_image_coverage(visibility):
    objects, colours = _coloured_objects()
    scene = _scene(objects, visibility=visibility, width=160, height=120,
                   background=(0.5, 0.5, 0.5))
    out = renderer.render(scene, outputs=("color", "object_id"))
    table = np.array([[128, 128, 128]] + [[255 * c for c in col] for col in colours])
    found = np.argmax(np.all(out["color"][:, :, None, :] == table[None, None], axis=3),
                      axis=2) - 1
    agree = (found == out["object_id"]).mean()
    print(f"object_id agreement with colour coverage ({visibility}): {agree:.6f}")
    assert agree == 1.0
    assert set(np.unique(out["object_id"])) == {-1, 0, 1, 2, 3}


def test_samples_do_not_blend_masks_depth_normals_or_uv():
    objects, _ = _coloured_objects()
    one = renderer.render(_scene(objects, samples=1),
                          outputs=("object_id", "depth", "normal", "uv"))
    three = renderer.render(_scene(objects, samples=3),
                            outputs=("object_id", "depth", "normal", "uv", "color"))
    for name in ("object_id", "depth", "normal"):
        assert np.array_equal(one[name], three[name]), name
    assert np.array_equal(one["uv"], three["uv"], equal_nan=True)
    # ... while the colour does blend at the edges there.
    colours = {tuple(p) for p in three["color"].reshape(-1, 3)}
    assert len(colours) > 10


def test_normals_of_a_sphere_are_unit_and_radial():
    centre = np.array([0.2, 0.1, -0.3])
    scene = _scene([{"primitive": {"type": "sphere", "radius": 1.0, "segments": 128,
                                   "rings": 64},
                     "material": {"shading": "phong"},
                     "transform": {"translate": centre.tolist()}}], width=120, height=90)
    out = renderer.render(scene, outputs=("normal", "depth", "object_id"))
    hit = out["object_id"] == 0
    n = out["normal"]
    assert np.allclose(np.linalg.norm(n[hit], axis=1), 1.0, atol=1e-6)
    assert np.all(n[~hit] == 0)
    # The surface point from the depth: eye + depth * (world ray with eye depth 1).
    _, view = _eye(scene, [0, 0, 0])
    rot = view[:3, :3]
    world_rays = _rays(scene) @ rot        # rot^T d for each row vector d
    points = np.asarray(scene.camera.eye) + world_rays * out["depth"][..., None]
    radial = (points - centre)[hit]
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    angle = np.degrees(np.arccos(np.clip(np.sum(n[hit] * radial, axis=1), -1, 1)))
    print(f"sphere normals: max angle to the radial {angle.max():.3f} deg")
    assert angle.max() < 0.1


def test_flat_normals_are_the_face_normals():
    scene = _scene([{"primitive": {"type": "cube", "size": 1.5},
                     "material": {"shading": "flat"},
                     "transform": {"rotate": [20, 30, 0]}}])
    out = renderer.render(scene, outputs=("normal", "object_id"))
    model = transforms.model_matrix([0, 0, 0], [20, 30, 0], 1.0)
    faces = np.vstack([model[:3, :3] @ a for a in np.vstack([np.eye(3), -np.eye(3)])])
    n = out["normal"][out["object_id"] == 0]
    nearest = np.max(n @ faces.T, axis=1)
    assert nearest.min() > 1 - 1e-6


def test_uv_of_a_plane_follows_its_documented_layout():
    # The plane seen from above (-z up in the image): u = x / size + 0.5, v = 0.5 - z / size.
    cam = {"projection": "orthographic", "eye": [0, 5, 0], "target": [0, 0, 0],
           "up": [0, 0, -1], "height": 2.0}
    objects = [{"primitive": {"type": "plane", "size": 1.6, "subdivisions": 2},
                "material": {"shading": "unlit",
                             "texture": {"image": "scenes/textures/checker.png",
                                         "scale": [4, 4]}}}]
    data = {"image": {"width": W, "height": W}, "camera": cam, "objects": objects}
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    scene = scene_from_dict(data, base_dir=root)
    out = renderer.render(scene, outputs=("uv", "object_id"))
    j, i = np.mgrid[0:W, 0:W]
    x = (2.0 * (i + 0.5) / W - 1.0)        # world x (height 2, square image)
    z = -(1.0 - 2.0 * (j + 0.5) / W)       # image up is -z
    hit = out["object_id"] == 0
    assert np.array_equal(hit, (np.abs(x) < 0.8) & (np.abs(z) < 0.8))
    assert np.allclose(out["uv"][hit, 0], (x / 1.6 + 0.5)[hit], atol=1e-6)
    assert np.allclose(out["uv"][hit, 1], (0.5 - z / 1.6)[hit], atol=1e-6)
    assert np.all(np.isnan(out["uv"][~hit]))


def test_uv_is_nan_on_a_mesh_without_uvs(tmp_path):
    mesh = tmp_path / "tri.obj"
    mesh.write_text("v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n")
    scene = scene_from_dict({"image": {"width": 32, "height": 32},
                             "camera": {"eye": [0, 0, 3], "target": [0, 0, 0]},
                             "objects": [{"mesh": "tri.obj"}]}, base_dir=str(tmp_path))
    out = renderer.render(scene, outputs=("uv", "object_id"))
    assert (out["object_id"] == 0).sum() > 50
    assert np.all(np.isnan(out["uv"]))


def test_alpha_is_the_covered_fraction_of_the_samples():
    scene = _plane_scene(samples=4)
    out = renderer.render(scene, outputs=("alpha", "object_id"))
    a = out["alpha"]
    edge = (a > 0) & (a < 1)
    assert edge.sum() > 50                 # the plane's outline
    assert np.all(np.isin(np.round(a * 16), np.arange(17)))
    assert np.all(np.abs(a * 16 - np.round(a * 16)) < 1e-6)
    # Away from the outline: 1 inside, 0 outside.
    inside = out["object_id"] == 0
    core = inside & ~edge
    assert np.all(a[core] == 1.0) and np.all(a[~inside & ~edge] == 0.0)
    one = renderer.render(_plane_scene(), outputs=("alpha", "object_id"))
    assert np.array_equal(one["alpha"], (one["object_id"] >= 0).astype(np.float32))


def test_linear_is_the_unclamped_mean_and_color_is_unchanged():
    def scene(samples, scale=1):
        return _scene([{"primitive": {"type": "sphere", "radius": 1},
                        "material": {"shading": "phong", "diffuse": [1, 1, 1],
                                     "specular": 1.0}}],
                      lights=[{"type": "directional", "direction": [0, 0, -1],
                               "color": [2, 2, 2]}], samples=samples, width=W * scale,
                      height=H * scale)

    one = renderer.render(scene(1), outputs=("color", "linear"))
    assert np.array_equal(one["color"], renderer.render(scene(1)))
    assert one["linear"].dtype == np.float32 and one["linear"].max() > 1.5
    # With one sample a pixel the image is the linear colour clamped and rounded.
    assert np.array_equal(images.to_uint8(one["linear"]), one["color"])
    # 2 x 2 samples of a W x H image are the pixels of a 2W x 2H one: the linear colour
    # is their mean, unclamped.
    two = renderer.render(scene(2), outputs=("color", "linear"))
    assert np.array_equal(two["color"], renderer.render(scene(2)))
    big = renderer.render(scene(1, 2), outputs=("linear",))["linear"].astype(np.float64)
    mean = big.reshape(H, 2, W, 2, 3).mean(axis=(1, 3)).astype(np.float32)
    assert np.allclose(two["linear"], mean, rtol=1e-7, atol=0) and mean.max() > 1.5


def test_names_are_checked():
    scene = _plane_scene()
    with pytest.raises(ValueError, match="unknown output 'depht'"):
        renderer.render(scene, outputs=("depht",))
    out = renderer.render(scene, outputs="depth")
    assert list(out) == ["depth"]


# ------------------------------------------------------------------------ writers


def test_writers_round_trip(tmp_path):
    rng = np.random.default_rng(1)
    depth = rng.uniform(0.5, 60, (5, 7)).astype(np.float32)
    depth[0, 0] = np.inf
    depth[1, 1] = 70.0                     # out of a 16-bit PNG's range at 1000
    normal = rng.normal(size=(5, 7, 3)).astype(np.float32)
    normal /= np.linalg.norm(normal, axis=2, keepdims=True)
    ids = rng.integers(-1, 5, (5, 7)).astype(np.int32)
    alpha = rng.uniform(0, 1, (5, 7)).astype(np.float32)
    uv = rng.uniform(0, 1, (5, 7, 2)).astype(np.float32)
    for name, array in (("depth", depth), ("normal", normal), ("object_id", ids),
                        ("alpha", alpha), ("uv", uv)):
        path = tmp_path / f"{name}.npy"
        images.write_output(name, array, path)
        back = np.load(path)
        assert back.dtype == array.dtype and np.array_equal(back, array)
    import OpenEXR
    for name, array, channels in (("depth", depth, ["Z"]), ("normal", normal, list("RGB")),
                                  ("uv", uv, list("RG")), ("alpha", alpha, ["A"])):
        path = tmp_path / f"{name}.exr"
        images.write_output(name, array, path)
        with OpenEXR.File(str(path), separate_channels=True) as exr:
            found = exr.channels()
            assert sorted(found) == sorted(channels)
            planes = [found[c].pixels for c in channels]
        back = planes[0] if len(planes) == 1 else np.stack(planes, axis=2)
        assert back.dtype == np.float32 and np.array_equal(back, array)
    from PIL import Image
    images.write_output("depth", depth, tmp_path / "d.png", depth_scale=500)
    with Image.open(tmp_path / "d.png") as png:
        assert png.mode == "I;16"
        back = np.array(png)
    expect = np.floor(depth.astype(np.float64) * 500 + 0.5)
    expect[~np.isfinite(expect) | (expect > 65535)] = 0
    assert np.array_equal(back, expect.astype(np.uint16))
    images.write_output("object_id", ids, tmp_path / "i.png")
    with Image.open(tmp_path / "i.png") as png:
        assert png.mode == "I;16" and np.array_equal(np.array(png), ids + 1)
    images.write_output("normal", normal, tmp_path / "n.png")
    with Image.open(tmp_path / "n.png") as png:
        assert png.mode == "RGB"
        assert np.array_equal(np.array(png), np.floor(255 * (normal.astype(np.float64) + 1)
                                                      / 2 + 0.5).astype(np.uint8))
    images.write_output("alpha", alpha, tmp_path / "a.png")
    with Image.open(tmp_path / "a.png") as png:
        assert png.mode == "L"
        assert np.array_equal(np.array(png), np.floor(255 * alpha.astype(np.float64)
                                                      + 0.5).astype(np.uint8))
    assert sorted(os.listdir(tmp_path)) == sorted(
        [f"{n}.npy" for n in ("depth", "normal", "object_id", "alpha", "uv")]
        + [f"{n}.exr" for n in ("depth", "normal", "uv", "alpha")]
        + ["d.png", "i.png", "n.png", "a.png"])   # no temporary file left


@pytest.mark.parametrize("name, path", [("object_id", "x.jpg"), ("linear", "x.png"),
                                        ("depth", "x.jpg"), ("object_id", "x.exr"),
                                        ("uv", "x.png"), ("color", "x.pnx")])
def test_a_file_that_cannot_hold_the_output_is_refused(tmp_path, name, path):
    with pytest.raises(OutputError, match=r"x\.(jpg|png|exr|pnx)"):
        images.check_output_file(name, tmp_path / path)


# ------------------------------------------------------------------------ command line


def _scanline(*args, cwd):
    return subprocess.run([sys.executable, "-m", "renderer.cli.main", *args], cwd=cwd,
                          capture_output=True, text=True)


SCENE = """
image: {width: 48, height: 36}
camera: {eye: [0, 1, 4], target: [0, 0, 0]}
objects:
  - primitive: {type: sphere, radius: 1}
    material: {shading: unlit, diffuse: [1, 0, 0]}
"""


@pytest.mark.parametrize("aov, message", [
    ("object_id=ids.jpg", "ids.jpg: a .jpg file cannot hold object_id"),
    ("linear=lin.png", "lin.png: a .png file cannot hold linear"),
    ("depth=d.jpg", "d.jpg: a .jpg file cannot hold depth"),
    ("dpeth=d.npy", "unknown output 'dpeth'"),
    ("depth", "expected NAME=PATH"),
])
def test_cli_refuses_bad_outputs_before_rendering(tmp_path, aov, message):
    (tmp_path / "s.yaml").write_text(SCENE)
    run = _scanline("render", "s.yaml", "-o", "c.png", "--aov", "depth=ok.npy", "--aov",
                    aov, cwd=tmp_path)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], run.stderr
    assert sorted(os.listdir(tmp_path)) == ["s.yaml"]     # nothing written


def test_cli_writes_every_output(tmp_path):
    (tmp_path / "s.yaml").write_text(SCENE)
    run = _scanline("render", "s.yaml", "-o", "c.png", "--aov", "depth=d.png",
                    "--depth-scale", "10000", "--aov", "object_id=i.png", "--aov",
                    "normal=n.exr", "--aov", "alpha=a.npy", "--samples", "2", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    scene = renderer.load_scene(str(tmp_path / "s.yaml"), ["render.samples=2"])
    out = renderer.render(scene, outputs=outputs.NAMES)
    assert np.array_equal(images.read_image(tmp_path / "c.png"), out["color"])
    d = images.read_output(tmp_path / "d.png")
    expect = np.where(np.isfinite(out["depth"]), np.floor(out["depth"] * 1e4 + 0.5), 0)
    assert np.array_equal(d, expect.astype(np.uint16))
    assert np.array_equal(images.read_output(tmp_path / "i.png"), out["object_id"] + 1)
    assert np.array_equal(images.read_output(tmp_path / "n.exr"), out["normal"])
    assert np.array_equal(images.read_output(tmp_path / "a.npy"), out["alpha"])


def test_normal_and_bump_maps_turn_the_normal_output():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    path = os.path.join(root, "scenes", "textures_maps.yaml")
    out = renderer.render(renderer.load_scene(path, ["image.width=320", "image.height=240"]),
                          outputs=("normal", "object_id"))
    n, ids = out["normal"], out["object_id"]
    assert np.allclose(n[ids == 0], [0, 0, 1], atol=1e-6)      # the plain wall
    for k in (1, 2):                                          # normal- and bump-mapped
        mapped = n[ids == k]
        assert np.allclose(np.linalg.norm(mapped, axis=1), 1, atol=1e-6)
        assert np.mean(mapped[:, 2] < 0.999) > 0.2            # turned by the map
        assert np.linalg.norm(mapped.mean(axis=0) - [0, 0, 1]) < 0.1
    # With no light the walls render unlit and no map turns a normal (as in the colour).
    dark = renderer.render(renderer.load_scene(path, ["lights=[]", "image.width=320",
                                                      "image.height=240"]),
                           outputs=("normal", "object_id"))
    assert np.allclose(dark["normal"][dark["object_id"] >= 0], [0, 0, 1], atol=1e-6)


def test_a_colour_only_render_imports_no_output_code():
    code = ("import sys, renderer; from renderer.scene import scene_from_dict; "
            "s = scene_from_dict({'image': {'width': 8, 'height': 8}, "
            "'objects': [{'primitive': {'type': 'sphere'}}]}); renderer.render(s); "
            "print('renderer.outputs' in sys.modules)")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "False"


ANIMATED = SCENE + """
animation: {frames: 3, orbit: {degrees: 90}}
"""


def test_cli_writes_the_outputs_of_every_frame(tmp_path):
    from renderer import animation

    (tmp_path / "s.yaml").write_text(ANIMATED)
    run = _scanline("render", "s.yaml", "-o", "c_{frame}.png", "--aov",
                    "depth={scene}_{frame:02d}.npy", "--aov", "object_id=id_{frame}.png",
                    cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    scene = renderer.load_scene(str(tmp_path / "s.yaml"))
    for f in range(3):
        out = renderer.render(animation.scene_at(scene, f), outputs=("depth", "object_id"))
        assert np.array_equal(np.load(tmp_path / f"s_{f:02d}.npy"), out["depth"])
        assert np.array_equal(images.read_output(tmp_path / f"id_{f}.png"),
                              out["object_id"] + 1)
    # Frames that would share a file: refused before anything renders.
    (tmp_path / "t").mkdir()
    (tmp_path / "t" / "s.yaml").write_text(ANIMATED)
    run = _scanline("render", "s.yaml", "-o", "c_{frame}.png", "--aov", "depth=d.npy",
                    cwd=tmp_path / "t")
    assert run.returncode == 2 and "--aov depth=d.npy" in run.stderr
    assert os.listdir(tmp_path / "t") == ["s.yaml"]


# ------------------------------------------------------------------------ a real model


def test_depth_and_mask_sheet_of_the_textured_head(tmp_path):
    """The textured, normal-mapped head from ../shared/models (skipped where absent):
    its mask is the colour image's coverage, its depth within the head's extent from the
    eye, its normals unit and turned by the map; the sheet is written for a look."""
    from conftest import model

    from renderer import sheets

    head = model("african_head", "african_head.obj")
    data = {"image": {"width": 256, "height": 256, "background": [0, 0, 0.2]},
            "camera": {"eye": [0.0, 0.0, 3.2], "target": [0, 0, 0], "fov": 40},
            "lights": [{"type": "ambient", "color": [0.2, 0.2, 0.2]},
                       {"type": "directional", "direction": [-1, -1, -1]}],
            "objects": [{"mesh": str(head), "material": {
                "shading": "phong", "specular": 0.3,
                "texture": {"image": str(model("african_head", "african_head_diffuse.tga"))},
                "normal_map": {"image": str(model("african_head",
                                                  "african_head_nm_tangent.tga")),
                               "space": "tangent"}}}]}
    found = renderer.render(scene_from_dict(data), outputs=outputs.NAMES)
    path = tmp_path / "head_outputs.png"
    images.write_image(sheets.sheet(found, ("color", "depth", "normal", "object_id",
                                            "uv", "alpha")), path)
    mask = found["object_id"] == 0
    assert 0.15 < mask.mean() < 0.6, path
    # The colour image's coverage: the pixels off the mask are the background's, those
    # on it are not (no texel of the head is that blue).
    background = np.all(found["color"] == [0, 0, 51], axis=2)
    assert np.array_equal(~mask, background), path
    # The head spans [-1, 1] in each axis: depths between 3.2 - 1 and 3.2 + 1.
    d = found["depth"][mask]
    assert d.min() > 2.1 and d.max() < 4.3 and np.all(np.isinf(found["depth"][~mask]))
    n = found["normal"][mask]
    assert np.allclose(np.linalg.norm(n, axis=1), 1, atol=1e-5)
    assert np.mean(n[:, 2] > 0) > 0.95          # facing the camera (+z)
    assert np.all(found["alpha"][mask] == 1) and np.all(found["alpha"][~mask] == 0)
    assert np.all((found["uv"][mask] >= 0) & (found["uv"][mask] <= 1))


def test_clipped_triangles_keep_their_ids_depths_and_normals():
    # The camera inside an inside-out box (every wall crosses the guard band or near
    # plane) looking at a cube that crosses the near plane: the triangles made by
    # clipping carry the outputs' attributes too.
    objects = [{"primitive": {"type": "cube", "size": 6}, "inside_out": True,
                "material": {"shading": "unlit", "diffuse": [0, 0, 1]}},
               {"primitive": {"type": "cube", "size": 1.0},
                "material": {"shading": "unlit", "diffuse": [1, 0, 0]},
                "transform": {"translate": [0.6, 0, 1.5], "rotate": [10, 30, 0]}}]
    camera = {"eye": [0, 0, 2.2], "target": [0, 0, -1], "fov": 70, "near": 0.5}
    scene = _scene(objects, camera=camera, width=120, height=90)
    out = renderer.render(scene, outputs=("color", "object_id", "depth", "normal"))
    red = np.all(out["color"] == [255, 0, 0], axis=2)
    blue = np.all(out["color"] == [0, 0, 255], axis=2)
    assert red.sum() > 100 and np.array_equal(red, out["object_id"] == 1)
    assert np.array_equal(blue, out["object_id"] == 0) and np.all(red | blue)
    assert out["depth"].min() >= 0.5 * (1 - 1e-6)
    assert np.allclose(np.linalg.norm(out["normal"], axis=2), 1, atol=1e-6)
    # Inside the box, seen from within: its walls' normals point inward, toward the
    # camera, at every pixel (the surface point from the depth along the pixel's ray).
    _, view = _eye(scene, [0, 0, 0])
    points = np.asarray(camera["eye"]) + (_rays(scene) @ view[:3, :3]) * out["depth"][..., None]
    toward = np.sum(out["normal"] * (np.asarray(camera["eye"]) - points), axis=2)
    assert np.all(toward[out["object_id"] == 0] > 0)
    assert np.all(toward[out["object_id"] == 1] > 0)    # the cube's faces seen from outside


@pytest.mark.parametrize("visibility", ["zbuffer", "painter"])
def test_threads_give_the_same_outputs(visibility):
    objects, _ = _coloured_objects()
    scene = _scene(objects, visibility=visibility, samples=2)
    one = renderer.render(scene, threads=1, outputs=outputs.NAMES)
    two = renderer.render(scene, threads=2, outputs=outputs.NAMES)
    for name in outputs.NAMES:
        assert np.array_equal(one[name], two[name], equal_nan=True), name


def test_depth_of_an_opencv_camera_is_its_z():
    # A pinhole camera as OpenCV gives it (skew included), turned a little: the depth of a
    # tilted plane at each pixel centre (u, v) = (i, j) is the z of the ray K^-1 (u, v, 1)
    # where it meets the plane, in camera space.
    K = np.array([[90.0, 4.0, 47.0], [0.0, 85.0, 36.5], [0.0, 0.0, 1.0]])
    a = math.radians(10)
    R = np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])
    t = np.array([0.2, -0.1, 4.0])
    camera = {"projection": "opencv", "K": K.tolist(), "R": R.tolist(), "t": t.tolist()}
    scene = _scene([{"primitive": {"type": "plane", "size": 4, "subdivisions": 2},
                     "material": {"shading": "unlit"},
                     "transform": {"rotate": [-70, 15, 0]}}], camera=camera)
    out = renderer.render(scene, outputs=("depth", "object_id"))
    model = transforms.model_matrix([0, 0, 0], [-70, 15, 0], 1.0)
    n_c = R @ (transforms.normal_matrix(model) @ [0.0, 1.0, 0.0])
    p_c = R @ model[:3, 3] + t
    j, i = np.mgrid[0:H, 0:W]
    rays = np.stack([i, j, np.ones_like(i)], axis=-1).astype(float) @ np.linalg.inv(K).T
    expect = (n_c @ p_c) / (rays @ n_c)
    hit = out["object_id"] == 0
    assert hit.mean() > 0.3
    rel = np.abs(out["depth"][hit] - expect[hit]) / expect[hit]
    print(f"opencv camera depth: max relative error {rel.max():.3g}")
    assert rel.max() < 2 * 2.0 ** -24


def test_linear_is_before_exposure_tone_map_and_encoding():
    objects, _ = _coloured_objects()
    plain = _scene(objects, samples=2)
    graded = scene_from_dict({
        "image": {"width": W, "height": H, "exposure": 1.0, "tonemap": "reinhard",
                  "color_space": "srgb"},
        "camera": {"eye": [0, 1.0, 4], "target": [0, 0, 0], "fov": 50},
        "objects": objects, "render": {"samples": 2}})
    a = renderer.render(plain, outputs=("color", "linear"))
    b = renderer.render(graded, outputs=("color", "linear"))
    assert np.array_equal(a["linear"], b["linear"])
    assert not np.array_equal(a["color"], b["color"])


def test_alpha_cut_texels_are_not_in_the_masks_or_the_alpha():
    # The leaves example: a leaf's cut-away texels show the sky in the colour image, so
    # they must have no object_id there and no coverage in alpha.
    from conftest import SCENES
    from renderer.scene import load_scene
    scene = load_scene(str(SCENES / "transparency_leaves.yaml"))
    scene.image.width, scene.image.height = 160, 120
    out = renderer.render(scene, outputs=("color", "object_id", "depth", "alpha"))
    sky = np.round(255 * np.asarray(scene.image.background)).astype(np.uint8)
    is_sky = np.all(out["color"] == sky, axis=2)
    drawn = out["object_id"] >= 0
    assert drawn.sum() > 1000 and is_sky.sum() > 1000
    # No cut-away texel counts as drawn; a drawn pixel of exactly the sky colour would
    # be a coincidence of shading, so the agreement is exact.
    assert np.array_equal(drawn, ~is_sky)
    assert np.array_equal(np.isinf(out["depth"]), is_sky)
    assert np.array_equal(out["alpha"] > 0, drawn)
    # With 2 x 2 samples a pixel is exactly the sky colour where no sample is drawn:
    # there, and only there, alpha is 0; cut edges give partial coverage.
    scene.render.samples = 2
    out = renderer.render(scene, outputs=("color", "alpha"))
    is_sky = np.all(out["color"] == sky, axis=2)
    assert np.array_equal(out["alpha"] == 0, is_sky)
    assert ((out["alpha"] > 0) & (out["alpha"] < 1)).sum() > 100
