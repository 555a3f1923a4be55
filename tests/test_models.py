"""Real-world models through the whole pipeline (part of issue 11).

The models are read from ../shared/models relative to the project root (conftest.MODELS,
its README.md): the african head (v/vt/vn, a 1024x1024 RLE TGA diffuse texture with a
bottom-left origin, tangent-space and object-space normal maps), Keenan Crane's spot
(v/vt without vn, a PNG texture) and the Stanford bunny (69,451 triangles, positions
only). They are never copied into the repository; every test skips, saying which file
is missing, where they are absent.

Each render is checked for properties that hold whatever the renderer's internals, with
expected values computed here independently of it:

- coverage: the model is in frame (not cut by the image border) and covers a plausible
  share of the pixels; every covered pixel is at least the ambient term (a NaN colour
  resolves to black, below it);
- texturing: our own OBJ reading and pinhole projection put each camera-facing face's
  centroid at a pixel, and the rendered colour there correlates with the texture at the
  centroid's UV as Pillow decodes the file (top-left origin), and not with the texture
  flipped in v;
- normal map: the tangent-space map, through the tangent frame built from the UVs,
  gives the image the object-space map gives (both were baked from one high-resolution
  head), much closer to it than the unmapped render, with more fine detail than the
  unmapped render and about the same mean brightness;
- the bunny: no background pixel inside its silhouette (a flood fill from the border),
  smooth normals that are finite and of unit length, and a light moved from one side
  to the other brightens the side it moved to;
- OpenGL: each render agrees with renderer.benchmarks.opengl.GLRenderer within the bar
  of tests/test_opengl.py (PSNR >= 40 dB, at most 0.5% of pixels over 8/255).
  Measured on llvmpipe (Mesa 22.3), 256 x 256: head 89.9 dB with no pixel over 8,
  spot 94.1 dB, none over (both: at most 1 level anywhere); bunny 57.7 dB, 1 pixel
  (0.0015%) over: in a crease near the front feet, where GL's pixel centre falls in a
  sub-pixel triangle turned from the light (31, like its neighbours) and ours in the lit
  one beside it (123), the edge-snapping difference tests/test_opengl.py describes.

The images are written to the test's tmp_path (name.png) for a look when one fails.
"""
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import renderer
from renderer import images
from renderer.scene import scene_from_dict

from conftest import assert_agrees_with_gl, erode, fine_detail, model

SIZE = 256
BACKGROUND = [0.0, 0.0, 0.3]   # no model pixel is this blue: the coverage mask is exact
BACKGROUND8 = np.floor(255 * np.array(BACKGROUND) + 0.5)
AMBIENT = 0.15
KEY = {"type": "directional", "direction": [-0.5, -0.4, -1.0], "color": [0.9, 0.9, 0.85]}

HEAD_CAMERA = {"eye": [0.0, 0.0, 3.2], "target": [0.0, 0.0, 0.0], "fov": 40.0}
SPOT_CAMERA = {"eye": [2.6, 0.8, 1.6], "target": [0.0, 0.1, 0.2], "fov": 40.0}
BUNNY_CAMERA = {"eye": [-0.017, 0.11, 0.42], "target": [-0.017, 0.11, 0.0], "fov": 35.0}


def make_scene(camera, objects, lights=None, name="model"):
    data = {"image": {"width": SIZE, "height": SIZE, "background": BACKGROUND},
            "camera": camera, "objects": objects,
            "lights": lights if lights is not None else
            [{"type": "ambient", "color": [AMBIENT] * 3}, KEY]}
    return scene_from_dict(data, source=f"<test_models {name}>", base_dir=".")


def head_material(texture=True, normal_map="tangent", specular=0.3, diffuse=(1, 1, 1)):
    mat = {"shading": "phong", "diffuse": list(diffuse), "specular": specular,
           "shininess": 20}
    if texture:
        mat["texture"] = {"image": str(model("african_head", "african_head_diffuse.tga")),
                          "filter": "bilinear"}
    if normal_map == "tangent":
        mat["normal_map"] = {"image": str(model("african_head", "african_head_nm_tangent.tga")),
                             "space": "tangent"}
    elif normal_map == "object":
        mat["normal_map"] = {"image": str(model("african_head", "african_head_nm.tga")),
                             "space": "object"}
    return mat


def head_object(material):
    return {"mesh": str(model("african_head", "african_head.obj")), "material": material}


def spot_object(material):
    return {"mesh": str(model("spot", "spot_triangulated.obj")), "material": material}


def bunny_object(shading="phong"):
    return {"mesh": str(model("stanford_bunny", "stanford-bunny.obj")),
            "material": {"shading": shading, "diffuse": [0.8, 0.75, 0.7], "specular": 0.3}}


def save(image, tmp_path, name):
    images.write_image(image, Path(tmp_path) / f"{name}.png")


# --------------------------------------------------------------------------- helpers

def coverage(image):
    """The pixels that are not the background colour."""
    return ~(image == BACKGROUND8).all(axis=2)


def outside(background):
    """The background pixels reachable from the image border through background pixels
    (4-neighbourhood): a flood fill by repeated dilation, numpy only."""
    reached = np.zeros_like(background)
    reached[0, :], reached[-1, :] = background[0, :], background[-1, :]
    reached[:, 0], reached[:, -1] = background[:, 0], background[:, -1]
    while True:
        p = np.pad(reached, 1)
        grown = background & (reached | p[:-2, 1:-1] | p[2:, 1:-1] | p[1:-1, :-2] | p[1:-1, 2:])
        if (grown == reached).all():
            return reached
        reached = grown


def assert_in_frame(image, lo, hi):
    """The model covers between ``lo`` and ``hi`` of the pixels and touches no border."""
    mask = coverage(image)
    share = mask.mean()
    assert lo <= share <= hi, f"the model covers {share:.1%} of the image, not {lo:.0%}-{hi:.0%}"
    assert not (mask[0].any() or mask[-1].any() or mask[:, 0].any() or mask[:, -1].any()), \
        "the model is cut by the image border"
    return mask


def assert_at_least_ambient(image, mask, floor):
    """Every covered pixel has each channel >= the ambient term (minus a level of
    rounding): a NaN or negative colour would resolve to 0 there."""
    low = image[mask].min(axis=0)
    assert (low >= np.floor(255 * np.asarray(floor)) - 1).all(), \
        f"covered pixels darker than the ambient term {floor}: channel minima {low}"


def read_obj(path):
    """Positions, texture coordinates and per-triangle indices into each (polygons fanned),
    read here without renderer.meshes: (V, 3), (T, 2) or None, (F, 3), (F, 3) or None."""
    v, vt, corners = [], [], []
    with open(path) as f:
        for line in f:
            p = line.split()
            if not p:
                continue
            if p[0] == "v":
                v.append([float(x) for x in p[1:4]])
            elif p[0] == "vt":
                vt.append([float(x) for x in p[1:3]])
            elif p[0] == "f":
                c = [q.split("/") for q in p[1:]]
                corners.extend([c[0], c[k], c[k + 1]] for k in range(1, len(c) - 1))
    fv = np.array([[int(a[0]) - 1 for a in f] for f in corners])
    ft = np.array([[int(a[1]) - 1 for a in f] for f in corners]) if vt else None
    return np.array(v), (np.array(vt) if vt else None), fv, ft


def pinhole(points, camera, width, height):
    """Image row and column of world points seen by a perspective camera (y up, square
    pixels, vertical fov), by the textbook formula rather than renderer.transforms."""
    eye = np.asarray(camera["eye"], float)
    forward = np.asarray(camera["target"], float) - eye
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 1.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    d = points - eye
    x, y, z = d @ right, d @ up, d @ forward
    t = np.tan(np.radians(camera["fov"]) / 2)
    col = (x / z / (t * width / height) + 1) / 2 * width
    row = (1 - y / z / t) / 2 * height
    return row, col


def texture_at_centroids(obj_path, texture_path, camera, min_cos=0.5):
    """For each face whose normal (from its winding) looks at the camera with cosine >
    min_cos: the pixel its centroid projects to, and the texture's colour (Pillow's
    decoding, row 0 at the top) at the centroid's UV and at the UV flipped in v."""
    v, vt, fv, ft = read_obj(obj_path)
    p = v[fv]
    centroid = p.mean(axis=1)
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    to_eye = np.asarray(camera["eye"], float) - centroid
    to_eye /= np.linalg.norm(to_eye, axis=1, keepdims=True)
    keep = (n * to_eye).sum(axis=1) > min_cos
    uv = vt[ft].mean(axis=1)[keep]
    row, col = pinhole(centroid[keep], camera, SIZE, SIZE)
    tex = np.asarray(Image.open(texture_path).convert("RGB"), dtype=np.float64)
    th, tw = tex.shape[:2]

    def at(u, w):
        return tex[np.clip(((1 - w) * th).astype(int), 0, th - 1),
                   np.clip((u * tw).astype(int), 0, tw - 1)]

    return (row.astype(int), col.astype(int)), at(uv[:, 0], uv[:, 1]), at(uv[:, 0], 1 - uv[:, 1])


def luminance_correlation(a, b):
    return float(np.corrcoef(a.mean(axis=1), b.mean(axis=1))[0, 1])


def rms(a, b, mask):
    return float(np.sqrt(((a.astype(np.float64) - b)[mask] ** 2).mean()))


# --------------------------------------------------------------------------- the head

def test_head_textured_normal_mapped_in_frame_and_lit(tmp_path):
    image = renderer.render(make_scene(HEAD_CAMERA, [head_object(head_material())]))
    save(image, tmp_path, "head")
    # The head spans about 2/3 of the height and 2/5 of the width of the frame.
    mask = assert_in_frame(image, 0.15, 0.5)
    # The texture is dark skin: the ambient floor is AMBIENT times the darkest texel, so
    # check only that no covered pixel is black (a NaN resolves to 0 in every channel).
    assert (image[mask].max(axis=1) > 0).all()
    # Lit from the upper right front (the light travels to -x, -y, -z): the head's right
    # half on screen is brighter than its left half.
    cols = np.nonzero(mask.any(axis=0))[0]
    mid = (cols[0] + cols[-1]) // 2
    lum = image.astype(np.float64).mean(axis=2)
    left, right = lum[:, :mid][mask[:, :mid]].mean(), lum[:, mid:][mask[:, mid:]].mean()
    assert right > 1.2 * left, (left, right)


def test_head_texture_is_sampled_at_the_model_uvs(tmp_path):
    """Unlit, white: each pixel is the texture at its UV. Rendered colours at the
    camera-facing faces' centroids follow the texture at the centroid's UV (Pillow's
    reading of the RLE TGA, bottom-left origin) and not the texture upside down.
    Measured: correlation 0.90, v flipped 0.13."""
    texture = model("african_head", "african_head_diffuse.tga")
    image = renderer.render(make_scene(HEAD_CAMERA, [head_object(
        {"shading": "unlit", "diffuse": [1, 1, 1],
         "texture": {"image": str(texture), "filter": "trilinear"}})], lights=[]))
    save(image, tmp_path, "head_unlit")
    pixel, true, flipped = texture_at_centroids(model("african_head", "african_head.obj"),
                                                texture, HEAD_CAMERA)
    assert len(true) > 500
    got = image[pixel].astype(np.float64)
    assert luminance_correlation(got, true) > 0.8
    assert luminance_correlation(got, flipped) < 0.4
    assert np.median(np.abs(got - true)) <= 6 < np.median(np.abs(got - flipped))


def test_head_normal_map_adds_the_baked_detail(tmp_path):
    """White diffuse, no specular, no texture: only the normals shade. The tangent-space
    map (through the UV-derived tangent frame and its handedness) and the object-space
    map encode the same high-resolution normals, so their images agree closely, far
    more closely than either does with the unmapped render; the map adds detail at the
    pixel scale and leaves the mean brightness about where it was (it tilts normals, it
    does not darken or brighten the surface). Measured: RMS tangent-object 1.2 levels,
    none-object 17.6; fine detail 38.6 against 20.3 unmapped; means 143.3, 145.3."""
    grey = dict(texture=False, specular=0.0, diffuse=(0.8, 0.8, 0.8))
    out = {}
    for space in ("none", "tangent", "object"):
        out[space] = renderer.render(make_scene(HEAD_CAMERA, [head_object(
            head_material(normal_map=space, **grey))], name=f"head {space}"))
        save(out[space], tmp_path, f"head_normals_{space}")
    mask = coverage(out["none"])
    assert (coverage(out["tangent"]) == mask).all()   # a normal map moves no edge
    inner = erode(mask, 2)
    assert inner.sum() > 0.1 * SIZE * SIZE
    assert_at_least_ambient(out["tangent"], mask, [AMBIENT * 0.8] * 3)

    agree = rms(out["tangent"], out["object"], inner)
    unmapped = rms(out["none"], out["object"], inner)
    assert agree < 3.0 and unmapped > 10.0 and agree < unmapped / 5, (agree, unmapped)
    detail = {k: fine_detail(v, inner) for k, v in out.items()}
    assert detail["tangent"] > 1.5 * detail["none"], detail
    assert detail["object"] > 1.5 * detail["none"], detail
    means = {k: float(v[inner].mean()) for k, v in out.items()}
    assert abs(means["tangent"] - means["none"]) < 0.05 * means["none"], means


def test_head_agrees_with_opengl(gl, tmp_path):
    s = make_scene(HEAD_CAMERA, [head_object(head_material())])
    ours, theirs = renderer.render(s), gl.render(s)
    assert gl.last_textures == 2          # the diffuse texture and the normal map
    assert_agrees_with_gl(ours, theirs, "head", tmp_path)


# --------------------------------------------------------------------------- spot

SPOT_MATERIAL = {"shading": "phong", "diffuse": [1, 1, 1], "specular": 0.2}


def spot_textured(filter="bilinear", **material):
    return spot_object({**SPOT_MATERIAL, **material, "texture": {
        "image": str(model("spot", "spot_texture.png")), "filter": filter}})


def test_spot_textured_in_frame(tmp_path):
    image = renderer.render(make_scene(SPOT_CAMERA, [spot_textured()]))
    save(image, tmp_path, "spot")
    mask = assert_in_frame(image, 0.15, 0.5)
    # No vn in the file: smooth normals; the darkest texel (the black spots, about
    # 0.1) times the ambient term is the floor.
    assert (image[mask].max(axis=1) > 0).all()
    # The texture's black patches show: a share of the cow is much darker than its
    # median (white hide), and most of it is bright.
    lum = image.astype(np.float64).mean(axis=2)[erode(mask, 2)]
    assert 0.05 < (lum < 0.3 * np.median(lum)).mean() < 0.4


def test_spot_texture_is_sampled_at_the_model_uvs(tmp_path):
    """As for the head: unlit white, colours at the face centroids follow the PNG at the
    centroid UV. Measured: correlation 0.95, v flipped 0.03."""
    texture = model("spot", "spot_texture.png")
    image = renderer.render(make_scene(SPOT_CAMERA, [spot_object(
        {"shading": "unlit", "diffuse": [1, 1, 1],
         "texture": {"image": str(texture), "filter": "trilinear"}})], lights=[]))
    save(image, tmp_path, "spot_unlit")
    pixel, true, flipped = texture_at_centroids(model("spot", "spot_triangulated.obj"),
                                                texture, SPOT_CAMERA)
    assert len(true) > 500
    got = image[pixel].astype(np.float64)
    assert luminance_correlation(got, true) > 0.85
    assert luminance_correlation(got, flipped) < 0.3


def test_spot_agrees_with_opengl(gl, tmp_path):
    s = make_scene(SPOT_CAMERA, [spot_textured()])
    ours, theirs = renderer.render(s), gl.render(s)
    assert gl.last_textures == 1
    assert_agrees_with_gl(ours, theirs, "spot", tmp_path)


# --------------------------------------------------------------------------- the bunny

@pytest.fixture(scope="module")
def bunny_scene():
    return make_scene(BUNNY_CAMERA, [bunny_object()], name="bunny")


def test_bunny_smooth_normals_are_finite_unit_vectors(bunny_scene):
    mesh = bunny_scene.objects[0].mesh
    assert len(mesh.faces) == 69451
    assert np.isfinite(mesh.normals).all()
    assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-6)
    # Smooth, not faceted: the normals of a face's three corners are close to each other
    # (a faceted mesh would repeat one; the scan's curvature over a triangle is small).
    n = mesh.normals[mesh.faces]
    assert np.median((n[:, 0] * n[:, 1]).sum(axis=1)) > 0.95
    assert not np.allclose(n[:, 0], n[:, 1])


def test_bunny_silhouette_is_watertight(bunny_scene, tmp_path):
    """69k triangles, most smaller than a pixel: shared edges leave no crack. No
    background pixel lies inside the silhouette (none is unreachable from the border
    through background), and every covered pixel is at least the ambient term."""
    image = renderer.render(bunny_scene)
    save(image, tmp_path, "bunny")
    mask = assert_in_frame(image, 0.15, 0.6)
    holes = ~mask & ~outside(~mask)
    assert not holes.any(), f"{holes.sum()} background pixels inside the silhouette, " \
                            f"first at {np.argwhere(holes)[:5].tolist()}"
    assert_at_least_ambient(image, mask, [AMBIENT * c for c in (0.8, 0.75, 0.7)])


def test_bunny_light_from_each_side_brightens_that_side(tmp_path):
    """Gouraud this time. A light from the left, then one from the right, mirrored:
    the left one leaves the left half of the silhouette brighter than the right one
    does, and the right half darker. Measured (mean luminance, left light - right
    light): left half +7, right half -60 (the bunny's left half is mostly its head
    and chest facing the camera, its right half its back, turned to the right)."""
    renders = {}
    for side, x in (("left", -1.0), ("right", 1.0)):
        lights = [{"type": "ambient", "color": [0.1] * 3},
                  {"type": "directional", "direction": [-x, 0.0, -0.6], "color": [0.9] * 3}]
        renders[side] = renderer.render(make_scene(BUNNY_CAMERA, [bunny_object("gouraud")],
                                                   lights=lights, name=f"bunny {side}"))
        save(renders[side], tmp_path, f"bunny_{side}")
    mask = coverage(renders["left"])
    assert (coverage(renders["right"]) == mask).all()
    cols = np.nonzero(mask.any(axis=0))[0]
    mid = (cols[0] + cols[-1]) // 2
    left_half = mask.copy()
    left_half[:, mid:] = False
    right_half = mask & ~left_half
    gain = (renders["left"].astype(np.float64) - renders["right"]).mean(axis=2)
    on_left, on_right = gain[left_half].mean(), gain[right_half].mean()
    assert on_left > 0 > on_right and on_left - on_right > 30, (on_left, on_right)


def test_bunny_agrees_with_opengl(gl, bunny_scene, tmp_path):
    ours, theirs = renderer.render(bunny_scene), gl.render(bunny_scene)
    assert_agrees_with_gl(ours, theirs, "bunny", tmp_path)
