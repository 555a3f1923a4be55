"""Textures through the whole pipeline: orientation, flat normal maps, affine warping."""
import numpy as np
from PIL import Image

import renderer
from renderer import images
from renderer.scene import scene_from_dict

from conftest import assert_agrees_with_gl, erode, fine_detail


def quad_scene(tmp_path, material, **render):
    """A plane turned to face the camera, filling the middle of a 64x64 image; u runs
    right and v up on screen (the plane's u is +X, its v is -Z, turned up by rotate x 90)."""
    return scene_from_dict({
        "image": {"width": 64, "height": 64},
        "camera": {"projection": "orthographic", "eye": [0, 0, 5], "height": 2.0},
        "lights": [{"type": "ambient", "color": [1, 1, 1]}],
        "objects": [{"primitive": {"type": "plane", "size": 2.0},
                     "transform": {"rotate": [90, 0, 0]},
                     "material": {"shading": "unlit", "diffuse": [1, 1, 1], **material}}],
        "render": render}, source="t.yaml", base_dir=tmp_path)


def test_texture_orientation_u_right_v_up(tmp_path):
    # A 2x2 image: top row red, green; bottom row blue, white.
    pixels = np.array([[[255, 0, 0], [0, 255, 0]], [[0, 0, 255], [255, 255, 255]]], np.uint8)
    Image.fromarray(pixels).save(tmp_path / "corners.png")
    image = renderer.render(quad_scene(tmp_path, {"texture": {"image": "corners.png",
                                                              "filter": "nearest"}}))
    # The image appears upright: its top-left texel at the quad's top left, and so on.
    assert tuple(image[8, 8]) == (255, 0, 0)
    assert tuple(image[8, 56]) == (0, 255, 0)
    assert tuple(image[56, 8]) == (0, 0, 255)
    assert tuple(image[56, 56]) == (255, 255, 255)


def lit_scene(tmp_path, material):
    return scene_from_dict({
        "image": {"width": 96, "height": 72},
        "camera": {"eye": [0.5, 1.0, 3.0], "target": [0, 0, 0], "fov": 50},
        "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
                   {"type": "directional", "direction": [-1, -1, -0.5]},
                   {"type": "point", "position": [1, 1, 1.5]}],
        "objects": [{"primitive": {"type": "sphere", "radius": 1.0},
                     "material": {"shading": "phong", "specular": 0.5, **material}}]},
        source="t.yaml", base_dir=tmp_path)


def test_flat_normal_map_leaves_the_image_unchanged(tmp_path, monkeypatch):
    """A normal map of (0.5, 0.5, 1) everywhere is the unperturbed normal: the image must
    not change. 8-bit files cannot hold 0.5 (128/255 = 0.502 tilts normals by 0.0055 rad,
    up to 3 levels near highlights), so the map's texels are given exactly here."""
    from renderer import pipeline, textures

    Image.fromarray(np.full((4, 4, 3), 128, np.uint8)).save(tmp_path / "flat.png")
    real_load = pipeline._load

    def exact(spec, wrap=None, srgb=False):
        if spec.image.name == "flat.png":
            return textures.make_texture(np.full((4, 4, 3), [0.5, 0.5, 1.0], np.float32),
                                         spec.filter, spec.wrap, spec.scale)
        return real_load(spec, wrap, srgb)

    monkeypatch.setattr(pipeline, "_load", exact)
    plain = renderer.render(lit_scene(tmp_path, {}))
    mapped = renderer.render(lit_scene(tmp_path, {"normal_map": "flat.png"}))
    d = images.compare(mapped, plain, tolerance=0)
    assert d.max_abs == 0, images.format_diff(d)
    assert plain.max() > 100  # the sphere is lit


def bumpy_normal_map(tmp_path):
    """32 x 32 random tangent-space normals, tilted up to about 20 degrees."""
    rng = np.random.default_rng(3)
    bumpy = rng.integers(60, 200, (32, 32, 3)).astype(np.uint8)
    bumpy[..., 2] = 230
    Image.fromarray(bumpy).save(tmp_path / "bumpy.png")
    return "bumpy.png"


def test_normal_map_changes_the_image(tmp_path):
    """A random normal map changes the shading, and only as a normal map may: inside the
    sphere (no background pixel changes, the silhouette stays), as detail at the scale
    of the map's texels (the plain sphere's shading is smooth). Measured: pixel-scale
    detail (RMS Laplacian of the luminance) 3.8 plain, 53.8 mapped; mean 190 and 177."""
    s = lit_scene(tmp_path, {})
    plain = renderer.render(s)
    mapped = renderer.render(lit_scene(tmp_path, {"normal_map": bumpy_normal_map(tmp_path)}))
    assert images.compare(mapped, plain, tolerance=8).fraction > 0.05
    background = np.floor(255 * np.asarray(s.image.background) + 0.5)
    sphere = ~(plain == background).all(axis=2)
    assert sphere.sum() > 1000
    assert (~(mapped == background).all(axis=2) == sphere).all()    # the silhouette stays
    assert (mapped[~sphere] == plain[~sphere]).all()
    inner = erode(sphere, 2)
    smooth, detailed = fine_detail(plain, inner), fine_detail(mapped, inner)
    assert smooth < 8 and detailed > 4 * smooth, (smooth, detailed)
    # Tilted normals redistribute the light; they do not add much or take much away.
    assert abs(mapped[inner].mean() - plain[inner].mean()) < 0.15 * plain[inner].mean()


def test_normal_mapped_sphere_agrees_with_opengl(gl, tmp_path):
    """The same normal-mapped sphere against the OpenGL reference (its tangent frame and
    map lookup written again in GLSL): measured 44.5 dB, 1 pixel (0.014%) over 8/255."""
    s = lit_scene(tmp_path, {"normal_map": bumpy_normal_map(tmp_path)})
    assert_agrees_with_gl(renderer.render(s), gl.render(s), "normal_mapped_sphere", tmp_path)


def test_affine_differs_from_perspective_only_inside_triangles(tmp_path):
    Image.fromarray(((np.indices((64, 64)).sum(0) // 8) % 2 * 255).astype(np.uint8)).save(
        tmp_path / "check.png")
    material = {"shading": "unlit", "texture": {"image": "check.png", "filter": "nearest"}}

    def scene(correct):
        return scene_from_dict({
            "image": {"width": 80, "height": 60},
            "camera": {"eye": [0, 1.5, 2.5], "target": [0, 0, -1], "fov": 60},
            "objects": [{"primitive": {"type": "plane", "size": 4.0}, "material": material}],
            "render": {"perspective_correct": correct}}, source="t.yaml", base_dir=tmp_path)

    persp = renderer.render(scene(True))
    affine = renderer.render(scene(False))
    # The silhouette is the same (coverage does not depend on interpolation) ...
    bg = np.zeros(3, np.uint8)
    assert np.array_equal((persp != bg).any(-1) | (persp == 0).all(-1),
                          (affine != bg).any(-1) | (affine == 0).all(-1))
    # ... and the texture inside differs (the classic affine warp).
    assert images.compare(persp, affine, tolerance=0).fraction > 0.05
    # Against the exact image, by ray casting here: the ray through each pixel centre
    # meets the plane y = 0 at (x, z); u = x / 4 + 0.5, v = 0.5 - z / 4 (the plane's
    # layout); the nearest texel of the stripes, drawn as the default diffuse 0.8
    # (204). Pixels within half a texel of a stripe's edge are left out. Perspective-
    # correct interpolation gives the exact image (measured: all of 2174 pixels);
    # affine interpolation does not (measured: 53%, no better than chance).
    width, height, fov = 80, 60, 60.0
    eye = np.array([0.0, 1.5, 2.5])
    forward = np.array([0.0, 0.0, -1.0]) - eye
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 1.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    t = np.tan(np.radians(fov) / 2)
    j, i = np.mgrid[0:height, 0:width]
    x = (2 * (i + 0.5) / width - 1) * t * width / height
    y = (1 - 2 * (j + 0.5) / height) * t
    ray = forward + x[..., None] * right + y[..., None] * up
    hit = eye + (-eye[1] / ray[..., 1])[..., None] * ray
    on_plane = (ray[..., 1] < 0) & (np.abs(hit[..., 0]) < 2) & (np.abs(hit[..., 2]) < 2)
    s_tex = (hit[..., 0] / 4 + 0.5) * 64          # texel column coordinate
    t_tex = (1 - (0.5 - hit[..., 2] / 4)) * 64    # texel row coordinate, from the top
    exact = np.where(((np.floor(s_tex) + np.floor(t_tex)) // 8) % 2 == 1, 204, 0)
    phase = (s_tex + t_tex) % 8
    clear = on_plane & (np.minimum(phase, 8 - phase) > 0.5)
    assert clear.sum() > 1500
    persp_match = (persp[..., 0] == exact)[clear].mean()
    affine_match = (affine[..., 0] == exact)[clear].mean()
    assert persp_match > 0.99 and affine_match < 0.8, (persp_match, affine_match)
