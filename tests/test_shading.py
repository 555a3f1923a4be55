"""Shading: the contract's formula (SCENE_FORMAT.md, "Shading") evaluated by hand in float64
and compared with rendered pixels, plus the light and material tables."""
from types import SimpleNamespace

import numpy as np
import pytest

from renderer import meshes, shading, transforms

from conftest import render_dict as render
from conftest import unit


def contract_colour(p, n, v, mat, lights):
    """colour = sum_ambient(A * ambient) + sum_lights(C * (diffuse * max(N.L, 0)
    + specular * max(R.V, 0)^shininess)), the specular term only where N.L > 0."""
    diffuse = np.asarray(mat["diffuse"], dtype=np.float64)
    ambient = np.asarray(mat.get("ambient", diffuse), dtype=np.float64)
    specular = np.broadcast_to(np.asarray(mat.get("specular", 0.0), dtype=np.float64), (3,))
    shininess = float(mat.get("shininess", 32.0))
    colour = np.zeros(3)
    for light in lights:
        c = np.asarray(light.get("color", (1.0, 1.0, 1.0)), dtype=np.float64)
        if light["type"] == "ambient":
            colour += c * ambient
            continue
        if light["type"] == "directional":
            l = -unit(light["direction"])
        else:
            to_light = np.asarray(light["position"], dtype=np.float64) - p
            d = np.linalg.norm(to_light)
            l = to_light / d
            att = light.get("attenuation", (1.0, 0.0, 0.0))
            c = c / (att[0] + att[1] * d + att[2] * d * d)
        ndl = float(n @ l)
        if ndl > 0:
            r = 2 * ndl * n - l
            colour += c * (diffuse * ndl + specular * max(float(r @ v), 0.0) ** shininess)
    return colour


def assert_pixel(got, colour, where=""):
    """8-bit match of round(255 * clamp(c)); one level of slack only within 1e-6 of a
    rounding boundary."""
    x = 255.0 * np.clip(colour, 0.0, 1.0)
    expect = np.floor(x + 0.5)
    diff = np.abs(np.asarray(got, dtype=np.float64) - expect)
    near = np.abs(x - np.floor(x) - 0.5) < 1e-6 * 255
    ok = (diff == 0) | ((diff <= 1) & near)
    assert np.all(ok), f"{where}: got {tuple(int(g) for g in got)}, expected {expect} ({x})"


def camera_matrices(cam, width, height):
    view = transforms.look_at(cam["eye"], cam.get("target", (0, 0, 0)), cam.get("up", (0, 1, 0)))
    if cam.get("projection", "perspective") == "orthographic":
        proj = transforms.orthographic(cam.get("height", 2.0), width / height,
                                       cam.get("near", 0.1), cam.get("far", 100.0))
    else:
        proj = transforms.perspective(cam.get("fov", 60.0), width / height,
                                      cam.get("near", 0.1), cam.get("far", 100.0))
    return proj @ view


def pixel_on_plane(cam, width, height, i, j, point, normal):
    """World point where the ray through pixel centre (i, j) meets a plane."""
    inv = np.linalg.inv(camera_matrices(cam, width, height))
    x = 2 * (i + 0.5) / width - 1
    y = 1 - 2 * (j + 0.5) / height
    a = inv @ [x, y, -1, 1]
    b = inv @ [x, y, 1, 1]
    a, b = a[:3] / a[3], b[:3] / b[3]
    t = ((np.asarray(point) - a) @ normal) / ((b - a) @ normal)
    return a + t * (b - a)


def project(cam, width, height, p):
    c = camera_matrices(cam, width, height) @ np.append(p, 1.0)
    return transforms.to_window(c[:2] / c[3], width, height)


def plane_mask(cam, width, height, size, z=0.0, margin=1e-3):
    """The pixels whose centre ray meets the square facing_plane(size, z) between the
    near and far planes, from the camera's inverse matrix rather than the rasteriser;
    and the pixels whose ray passes within ``margin`` of its outline (left out of an
    exact comparison)."""
    inv = np.linalg.inv(camera_matrices(cam, width, height))
    j, i = np.mgrid[0:height, 0:width]
    ndc = np.stack([2 * (i + 0.5) / width - 1, 1 - 2 * (j + 0.5) / height], axis=-1)
    a = np.concatenate([ndc, np.full((height, width, 1), -1.0), np.ones((height, width, 1))],
                       axis=-1) @ inv.T
    b = np.concatenate([ndc, np.ones((height, width, 1)), np.ones((height, width, 1))],
                       axis=-1) @ inv.T
    a, b = a[..., :3] / a[..., 3:], b[..., :3] / b[..., 3:]
    t = (z - a[..., 2]) / (b[..., 2] - a[..., 2])
    p = a + t[..., None] * (b - a)
    reach = np.maximum(np.abs(p[..., 0]), np.abs(p[..., 1]))
    inside = (t >= 0) & (t <= 1) & (reach < size / 2)
    edge = np.abs(reach - size / 2) < margin * size
    return inside, edge


def facing_plane(size, z=0.0, subdivisions=1, **extra):
    """The plane primitive turned to face +z (Rx 90 takes +y to +z)."""
    obj = {"primitive": {"type": "plane", "size": size, "subdivisions": subdivisions},
           "transform": {"rotate": [90, 0, 0], "translate": [0, 0, z]}}
    obj.update(extra)
    return obj


# ------------------------------------------------------------------------ phong, the formula


PHONG = {"shading": "phong", "diffuse": [0.5, 0.35, 0.2], "ambient": [0.2, 0.3, 0.1],
         "specular": [0.4, 0.3, 0.5], "shininess": 12}
LIGHTS = [{"type": "ambient", "color": [0.1, 0.05, 0.08]},
          {"type": "directional", "direction": [0.3, -0.2, -1.0], "color": [0.6, 0.5, 0.4]},
          {"type": "point", "position": [0.5, 0.8, 1.5], "color": [0.7, 0.6, 0.5],
           "attenuation": [0.5, 0.3, 0.1]}]


@pytest.mark.parametrize("projection", ["perspective", "orthographic"])
def test_phong_pixels_match_the_formula(projection):
    width = height = 33                       # odd: the centre pixel looks down the axis
    cam = {"projection": projection, "eye": [0, 0, 4], "target": [0, 0, 0], "fov": 60,
           "height": 3.0}
    img = render({"image": {"width": width, "height": height}, "camera": cam,
                  "lights": LIGHTS, "objects": [facing_plane(20.0, material=PHONG)]})
    n = np.array([0.0, 0.0, 1.0])
    eye = np.array(cam["eye"], dtype=np.float64)
    values = []
    for j in range(12, 22):
        for i in range(12, 22):
            p = pixel_on_plane(cam, width, height, i, j, (0, 0, 0), n)
            v = unit(eye - p) if projection == "perspective" else unit(eye - cam["target"])
            c = contract_colour(p, n, v, PHONG, LIGHTS)
            assert c.max() < 1.0                      # no clamping hides a term
            assert_pixel(img[j, i], c, f"pixel ({i}, {j})")
            values.append(c)
    # The centre pixel sees the origin.
    np.testing.assert_allclose(pixel_on_plane(cam, width, height, 16, 16, (0, 0, 0), n), 0,
                               atol=1e-12)
    # The window spans a visible specular and attenuation gradient (the test bites).
    values = np.array(values)
    assert np.ptp(values[:, 2] * 255) > 3


def test_phong_each_term_matters():
    # The same scene with one light more at a time: each light adds its own term to the
    # centre pixel, by the amount the formula gives for that light alone (at least 3
    # levels in some channel here), and takes nothing away in any channel.
    width = height = 33
    cam = {"eye": [0, 0, 4]}
    n = v = np.array([0.0, 0, 1])
    base = None
    for k in range(len(LIGHTS) + 1):
        lights = LIGHTS[:k]
        img = render({"image": {"width": width, "height": height}, "camera": cam,
                      "lights": lights, "objects": [facing_plane(20.0, material=PHONG)]})
        c = contract_colour(np.zeros(3), n, v, PHONG, lights)
        where = f"lights {[l['type'] for l in lights]}"
        assert_pixel(img[16, 16], c, where)
        if base is not None:
            assert np.any(img[16, 16] != base)
            alone = contract_colour(np.zeros(3), n, v, PHONG, [LIGHTS[k - 1]])
            assert (alone >= 0).all() and 255 * alone.max() >= 3, where
            step = img[16, 16].astype(np.int64) - base
            assert (step >= 0).all(), f"{where}: a light darkened the pixel by {step}"
            # The pixel grows by the light's own term (one level of rounding either way).
            assert np.abs(step - 255 * alone).max() <= 1, (where, step, 255 * alone)
        base = img[16, 16].astype(np.int64)


# ------------------------------------------------------------------------ gouraud, flat, unlit


def test_gouraud_at_vertices_and_edge_midpoints():
    # Orthographic, 32 x 32 pixels over 2 x 2 world units: a 0.5 grid shifted by 1/32
    # puts every plane vertex on a pixel centre (columns and rows 0, 8, 16, 24).
    width = height = 32
    cam = {"projection": "orthographic", "eye": [0, 0, 5], "target": [0, 0, 0],
           "height": 2.0}
    mat = {"shading": "gouraud", "diffuse": [0.6, 0.5, 0.4], "specular": 0.5,
           "shininess": 4}
    lights = [{"type": "ambient", "color": [0.05, 0.05, 0.05]},
              {"type": "point", "position": [0.3, 0.2, 0.6], "attenuation": [1, 0, 0.5]}]
    plane = {"primitive": {"type": "plane", "size": 4.0, "subdivisions": 8},
             "material": mat,
             "transform": {"rotate": [90, 0, 0], "translate": [1 / 32, -1 / 32, 0]}}
    img = render({"image": {"width": width, "height": height}, "camera": cam,
                  "lights": lights, "objects": [plane]})
    n = np.array([0.0, 0.0, 1.0])
    v = np.array([0.0, 0.0, 1.0])

    def world(i, j):
        return np.array([(i + 0.5) / 16 - 1, 1 - (j + 0.5) / 16, 0.0])

    vertex_values = []
    for j in (0, 8, 16, 24):
        for i in (0, 8, 16, 24):
            c = contract_colour(world(i, j), n, v, mat, lights)
            vertex_values.append(c)
            assert_pixel(img[j, i], c, f"vertex pixel ({i}, {j})")
    assert np.ptp(np.array(vertex_values)[:, 0]) * 255 > 20
    # Midway along a horizontal grid edge: the mean of its two vertex colours, which is
    # not the formula evaluated there (gouraud, not phong).
    for i, j in ((12, 16), (20, 8), (4, 24)):
        mean = (contract_colour(world(i - 4, j), n, v, mat, lights)
                + contract_colour(world(i + 4, j), n, v, mat, lights)) / 2
        assert_pixel(img[j, i], mean, f"edge midpoint ({i}, {j})")
    here = contract_colour(world(12, 16), n, v, mat, lights)
    mean = (contract_colour(world(8, 16), n, v, mat, lights)
            + contract_colour(world(16, 16), n, v, mat, lights)) / 2
    assert np.abs(255 * (here - mean)).max() > 2


def test_flat_is_lit_at_the_centroid_with_the_face_normal():
    width, height = 48, 40
    cam = {"eye": [0.5, 1.0, 4.0], "target": [0, 0, 0], "fov": 50}
    mat = {"shading": "flat", "diffuse": [0.55, 0.45, 0.35], "specular": [0.3, 0.3, 0.3],
           "shininess": 6}
    lights = [{"type": "ambient", "color": [0.05, 0.05, 0.05]},
              {"type": "point", "position": [-0.4, 0.6, 1.0], "attenuation": [0.5, 0.2, 0.3]},
              {"type": "directional", "direction": [1, -1, -2], "color": [0.3, 0.3, 0.3]}]
    transform = {"rotate": [70, 20, 0], "translate": [0.1, -0.1, 0.0], "scale": [1.5, 1, 1.0]}
    img = render({"image": {"width": width, "height": height}, "camera": cam,
                  "lights": lights, "render": {"cull": "none"},
                  "objects": [{"primitive": {"type": "plane", "size": 2.0},
                               "material": mat, "transform": transform}]})
    mesh = meshes.build_primitive("plane", size=2.0)
    model = transforms.model_matrix(transform["translate"], transform["rotate"],
                                    transform["scale"])
    pos = (model @ np.c_[mesh.positions, np.ones(len(mesh.positions))].T).T[:, :3]
    eye = np.array(cam["eye"], dtype=np.float64)
    px, py = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    colours = []
    assert len(mesh.faces) == 2
    for face in mesh.faces:
        p = pos[face]
        centroid = p.mean(axis=0)
        normal = unit(np.cross(p[1] - p[0], p[2] - p[0]))
        if normal @ (eye - centroid) < 0:
            normal = -normal       # not needed for the plane seen from its front
        c = contract_colour(centroid, normal, unit(eye - centroid), mat, lights)
        colours.append(c)
        w = np.array([project(cam, width, height, q) for q in p])
        # Pixels at least half a pixel inside the triangle.
        inside = np.ones((height, width), bool)
        area = ((w[1, 0] - w[0, 0]) * (w[2, 1] - w[0, 1])
                - (w[2, 0] - w[0, 0]) * (w[1, 1] - w[0, 1]))
        for a, b in ((0, 1), (1, 2), (2, 0)):
            e = np.sign(area) * ((w[b, 0] - w[a, 0]) * (py - w[a, 1])
                                 - (w[b, 1] - w[a, 1]) * (px - w[a, 0]))
            inside &= e / np.hypot(*(w[b] - w[a])) > 0.75
        assert inside.sum() > 50
        for j, i in np.argwhere(inside):
            assert_pixel(img[j, i], c, f"pixel ({i}, {j})")
    assert np.abs(255 * (colours[0] - colours[1])).max() > 2   # the faces differ


@pytest.mark.parametrize("lights", [LIGHTS, []], ids=["lights", "no-lights"])
def test_unlit_is_the_diffuse_colour(lights):
    img = render({"image": {"width": 20, "height": 20, "background": [0, 0, 1]},
                  "camera": {"eye": [0, 0, 4]}, "lights": lights,
                  "objects": [facing_plane(2.0, material={"shading": "unlit",
                                                           "diffuse": [0.2, 0.55, 0.8],
                                                           "specular": 1.0})]})
    plane = np.any(img != (0, 0, 255), axis=2)
    assert plane.sum() > 20
    # ... exactly the pixels whose centres see the square (8 x 8 here).
    expected, edge = plane_mask({"eye": [0, 0, 4]}, 20, 20, 2.0)
    assert not edge.any() and expected.sum() == 64
    np.testing.assert_array_equal(plane, expected)
    assert np.all(img[plane] == (51, 140, 204))     # round(255 * [0.2, 0.55, 0.8])


# ------------------------------------------------------------------------ lights


@pytest.mark.parametrize("mode", ["phong", "gouraud", "flat"])
def test_empty_lights_make_lit_materials_black(mode):
    img = render({"image": {"width": 20, "height": 20, "background": [0.5, 0.5, 0.5]},
                  "camera": {"eye": [0, 0, 4]}, "lights": [],
                  "objects": [facing_plane(2.0, material={"shading": mode,
                                                           "diffuse": [0.9, 0.8, 0.7],
                                                           "specular": 0.5})]})
    plane = np.any(img != 128, axis=2)
    assert plane.sum() > 20
    expected, edge = plane_mask({"eye": [0, 0, 4]}, 20, 20, 2.0)
    assert not edge.any() and expected.sum() == 64
    np.testing.assert_array_equal(plane, expected)   # black, and only on the plane
    assert np.all(img[plane] == 0)
    assert tuple(img[0, 0]) == (128, 128, 128)


def test_ambient_only_lights():
    lights = [{"type": "ambient", "color": [0.3, 0.2, 0.1]},
              {"type": "ambient", "color": [0.1, 0.2, 0.4]}]
    mat = {"shading": "phong", "diffuse": [0.9, 0.9, 0.9], "ambient": [0.5, 0.75, 1.0]}
    img = render({"image": {"width": 16, "height": 16}, "camera": {"eye": [0, 0, 4]},
                  "lights": lights, "objects": [facing_plane(10.0, material=mat)]})
    c = contract_colour(np.zeros(3), np.array([0.0, 0, 1]), np.array([0.0, 0, 1]), mat, lights)
    for j, i in ((0, 0), (8, 8), (15, 3)):
        assert_pixel(img[j, i], c)


@pytest.mark.parametrize("eye", [[0, 0, 4], [1.0, 2.0, 4.0]])
def test_no_lights_key_gives_the_headlight(eye):
    width = height = 33
    mat = {"shading": "phong", "diffuse": [0.7, 0.6, 0.5], "specular": 0.3, "shininess": 5}
    img = render({"image": {"width": width, "height": height}, "camera": {"eye": eye},
                  "objects": [facing_plane(20.0, material=mat)]})
    headlight = [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
                 {"type": "directional", "direction": -np.asarray(eye, dtype=np.float64),
                  "color": [0.9, 0.9, 0.9]}]
    cam = {"eye": eye}
    n = np.array([0.0, 0.0, 1.0])
    for i, j in ((16, 16), (10, 20), (22, 12)):
        p = pixel_on_plane(cam, width, height, i, j, (0, 0, 0), n)
        c = contract_colour(p, n, unit(np.asarray(eye) - p), mat, headlight)
        assert_pixel(img[j, i], c, f"pixel ({i}, {j})")


def test_specular_only_where_n_dot_l_is_positive_pipeline():
    # A directional light grazing the plane from behind (N.L = -0.1) while the eye looks
    # along the mirror direction R (R.V ~ 0.98): only the ambient term may show.
    width, height = 40, 30
    mat = {"shading": "phong", "diffuse": [0.5, 0.5, 0.5], "specular": 1.0, "shininess": 1}
    lights = [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
              {"type": "directional", "direction": [0.995, 0.0, 0.1]}]
    img = render({"image": {"width": width, "height": height, "background": [0, 0, 1]},
                  "camera": {"eye": [10, 0, 1], "target": [0, 0, 0]}, "lights": lights,
                  "objects": [facing_plane(40.0, material=mat)]})
    plane = np.any(img != (0, 0, 255), axis=2)
    assert plane.sum() > 100
    expected, edge = plane_mask({"eye": [10, 0, 1], "target": [0, 0, 0]}, 40, 30, 40.0)
    np.testing.assert_array_equal(plane[~edge], expected[~edge])
    assert np.all(img[plane] == 13)                # round(255 * 0.1 * 0.5) = round(12.75)
    # Sanity: a naive specular would be bright here.
    n, l = np.array([0.0, 0, 1]), -unit(lights[1]["direction"])
    r = 2 * (n @ l) * n - l
    assert n @ l < 0 and r @ unit([10, 0, 1]) > 0.9


def test_shininess_zero_pipeline():
    # N.L > 0 but R.V < 0 everywhere in view: max(R.V, 0)^0 = 1, so the full specular
    # colour is added.
    width, height = 40, 30
    mat = {"shading": "phong", "diffuse": [0.3, 0.2, 0.1], "specular": [0.2, 0.4, 0.1],
           "shininess": 0}
    lights = [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
              {"type": "directional", "direction": [-0.8, 0.0, -0.6]}]
    cam = {"eye": [10, 0, 1], "target": [0, 0, 0]}
    img = render({"image": {"width": width, "height": height, "background": [0, 0, 1]},
                  "camera": cam, "lights": lights,
                  "objects": [facing_plane(40.0, material=mat)]})
    plane = np.any(img != (0, 0, 255), axis=2)
    assert plane.sum() > 100
    expected, edge = plane_mask({"eye": [10, 0, 1], "target": [0, 0, 0]}, 40, 30, 40.0)
    np.testing.assert_array_equal(plane[~edge], expected[~edge])
    n = np.array([0.0, 0, 1])
    for j, i in np.argwhere(plane)[::7]:
        p = pixel_on_plane(cam, width, height, i, j, (0, 0, 0), n)
        v = unit(np.asarray(cam["eye"]) - p)
        l = -unit(lights[1]["direction"])
        assert (2 * (n @ l) * n - l) @ v < 0
        c = contract_colour(p, n, v, mat, lights)
        # A * ambient + C * (diffuse * N.L + specular * 1), N.L = 0.6.
        expect = (0.1 * np.array([0.3, 0.2, 0.1]) + np.array([0.3, 0.2, 0.1]) * 0.6
                  + np.array([0.2, 0.4, 0.1]))
        np.testing.assert_allclose(c, expect, atol=1e-12)
        assert_pixel(img[j, i], c, f"pixel ({i}, {j})")


# ------------------------------------------------------------------------ light_terms


def terms(p, n, v, mat_row, ambient=(0, 0, 0), dirlights=None, ptlights=None):
    return np.array(shading.light_terms(
        *p, *n, *v, mat_row, np.asarray(ambient, dtype=np.float64),
        np.zeros((0, 6)) if dirlights is None else np.asarray(dirlights, dtype=np.float64),
        np.zeros((0, 9)) if ptlights is None else np.asarray(ptlights, dtype=np.float64)))


def material_row(diffuse, ambient, specular, shininess, mode=shading.PHONG):
    row = np.zeros(shading.MAT_SIZE)
    row[shading.MAT_MODE] = mode
    row[shading.MAT_DIFFUSE:shading.MAT_DIFFUSE + 3] = diffuse
    row[shading.MAT_AMBIENT:shading.MAT_AMBIENT + 3] = ambient
    row[shading.MAT_SPECULAR:shading.MAT_SPECULAR + 3] = specular
    row[shading.MAT_SHININESS] = shininess
    # No maps: every texture column -1, tangent space, identity normal matrix.
    for column in (shading.MAT_TEXTURE, shading.MAT_SPECULAR_MAP, shading.MAT_NORMAL_MAP,
                   shading.MAT_BUMP_MAP, shading.MAT_LIGHT_MAP, shading.MAT_LIGHT_MAP_S,
                   shading.MAT_ALPHA_MAP):
        row[column] = -1
    row[shading.MAT_NORMAL_SPACE] = shading.NORMAL_TANGENT
    row[shading.MAT_NORMAL_MATRIX:shading.MAT_NORMAL_MATRIX + 9] = np.identity(3).ravel()
    # Opaque: opacity 1, no alpha cutoff (-1), not blended.
    row[shading.MAT_OPACITY] = 1.0
    row[shading.MAT_ALPHA_CUTOFF] = -1.0
    return row


def test_light_terms_specular_needs_n_dot_l_positive():
    n = (0.0, 0.0, 1.0)
    l = unit([-0.995, 0.0, -0.1])                      # from below, grazing
    r = 2 * (np.dot(n, l)) * np.array(n) - l
    v = unit([1.0, 0.0, 0.1])
    assert np.dot(n, l) < 0 and r @ v > 0.9
    row = material_row([0.5] * 3, [0.4] * 3, [1.0] * 3, 1.0)
    out = terms((0, 0, 0), n, v, row, ambient=(0.1, 0.2, 0.3),
                dirlights=[[*l, 1.0, 1.0, 1.0]])
    np.testing.assert_allclose(out[:3], [0.04, 0.08, 0.12], atol=1e-15)
    np.testing.assert_array_equal(out[3:], 0.0)


@pytest.mark.parametrize("shininess", [0.0, 1.0, 7.5])
def test_light_terms_match_the_formula(shininess):
    rng = np.random.default_rng(int(shininess * 10))
    for _ in range(50):
        p = rng.normal(size=3)
        n = unit(rng.normal(size=3))
        v = unit(rng.normal(size=3))
        mat = {"diffuse": rng.uniform(0, 1, 3), "ambient": rng.uniform(0, 1, 3),
               "specular": rng.uniform(0, 1, 3), "shininess": shininess}
        lights = [{"type": "ambient", "color": rng.uniform(0, 1, 3)},
                  {"type": "directional", "direction": rng.normal(size=3),
                   "color": rng.uniform(0, 1, 3)},
                  {"type": "point", "position": rng.normal(size=3) * 2,
                   "color": rng.uniform(0, 1, 3), "attenuation": rng.uniform(0.1, 1, 3)}]
        table = [SimpleNamespace(type=l["type"], color=l["color"], direction=l.get("direction"),
                                 position=l.get("position"), attenuation=l.get("attenuation"))
                 for l in lights]
        ambient, dirl, ptl = shading.light_tables(table)
        row = material_row(mat["diffuse"], mat["ambient"], mat["specular"], shininess)
        out = terms(p, n, v, row, ambient, dirl, ptl)
        np.testing.assert_allclose(out[:3] + out[3:], contract_colour(p, n, v, mat, lights),
                                   rtol=1e-12, atol=1e-14)


def test_light_terms_shininess_zero():
    n = np.array([0.0, 0.0, 1.0])
    row = material_row([0.0] * 3, [0.0] * 3, [0.25, 0.5, 0.75], 0.0)
    # N.L > 0 and R.V < 0: max(R.V, 0)^0 = 1.
    l = unit([0.8, 0, 0.6])
    v = unit([1.0, 0, 0.1])
    assert (2 * (n @ l) * n - l) @ v < 0
    out = terms((0, 0, 0), n, v, row, dirlights=[[*l, 1, 1, 1]])
    np.testing.assert_allclose(out[3:], [0.25, 0.5, 0.75], rtol=1e-15)
    # N.L < 0: nothing.
    out = terms((0, 0, 0), n, v, row, dirlights=[[*(-l), 1, 1, 1]])
    np.testing.assert_array_equal(out, 0.0)


def test_light_tables_and_material_table():
    lights = [SimpleNamespace(type="ambient", color=np.array([0.1, 0.2, 0.3])),
              SimpleNamespace(type="directional", color=np.array([1.0, 0.5, 0.25]),
                              direction=np.array([0.0, -3.0, -4.0])),
              SimpleNamespace(type="ambient", color=np.array([0.05, 0.05, 0.05])),
              SimpleNamespace(type="point", color=np.array([0.7, 0.8, 0.9]),
                              position=np.array([1.0, 2.0, 3.0]),
                              attenuation=np.array([1.0, 0.5, 0.25]))]
    ambient, dirl, ptl = shading.light_tables(lights)
    np.testing.assert_allclose(ambient, [0.15, 0.25, 0.35])
    np.testing.assert_allclose(dirl, [[0.0, 0.6, 0.8, 1.0, 0.5, 0.25]])   # toward the light
    np.testing.assert_allclose(ptl, [[1, 2, 3, 0.7, 0.8, 0.9, 1.0, 0.5, 0.25]])
    assert shading.light_tables([])[1].shape == (0, 6)
    assert shading.light_tables([])[2].shape == (0, 9)
    mats = [SimpleNamespace(shading="gouraud", diffuse=np.array([0.1, 0.2, 0.3]),
                            ambient=np.array([0.4, 0.5, 0.6]),
                            specular=np.array([0.7, 0.8, 0.9]), shininess=17.0)]
    table = shading.material_table(mats)
    np.testing.assert_array_equal(
        table[0], material_row([0.1, 0.2, 0.3], [0.4, 0.5, 0.6], [0.7, 0.8, 0.9], 17.0,
                               mode=shading.GOURAUD))


def test_scene_material_defaults_reach_the_pixels():
    # Defaults: diffuse 0.8, ambient = diffuse, specular 0: headlight-free, one ambient
    # and one directional light straight on.
    lights = [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
              {"type": "directional", "direction": [0, 0, -1], "color": [0.5, 0.5, 0.5]}]
    img = render({"image": {"width": 9, "height": 9}, "camera": {"eye": [0, 0, 4]},
                  "lights": lights, "objects": [facing_plane(10.0)]})
    assert_pixel(img[4, 4], np.full(3, 0.1 * 0.8 + 0.5 * 0.8))


@pytest.mark.parametrize("shininess", [0.0, 1.0, 3.0, 32.0, 48.0, 1024.0, 1025.0, 7.5])
@pytest.mark.parametrize("specular", [0.0, 0.6])
def test_light_span_is_light_terms_to_the_bit(shininess, specular):
    """The span-at-a-time lighting of the raster kernels gives each pixel exactly what
    light_terms gives it: N.L <= 0, R.V <= 0, no specular colour, a point light at the
    surface point and a zero normal included."""
    rng = np.random.default_rng(int(shininess * 10 + specular * 100))
    n_px = 61
    ambient = rng.uniform(0, 0.3, 3)
    dirl = np.array([[*unit(rng.normal(size=3)), *rng.uniform(0, 1, 3)] for _ in range(2)])
    ptl = np.array([[*(rng.normal(size=3) * 2), *rng.uniform(0, 1, 3), *rng.uniform(0.1, 1, 3)]
                    for _ in range(2)])
    row = material_row(rng.uniform(0, 1, 3), rng.uniform(0, 1, 3), [specular] * 3, shininess)
    rn, rp, rv, rd, rt = 0, 3, 6, 9, 15
    span = np.zeros((19, n_px + 3))
    for k in range(n_px):
        span[rn:rn + 3, k] = unit(rng.normal(size=3))
        span[rp:rp + 3, k] = rng.normal(size=3)
        span[rv:rv + 3, k] = unit(rng.normal(size=3))
    span[rp:rp + 3, 5] = ptl[0, :3]          # the light at the surface point
    span[rn:rn + 3, 7] = 0.0                 # no normal
    for need_pos in (True, False):
        shading.light_span(span, n_px, rn, rp, rv, rd, rt, row, ambient, dirl, ptl, need_pos)
        for k in range(n_px):
            p = span[rp:rp + 3, k] if need_pos else np.zeros(3)
            want = terms(p, span[rn:rn + 3, k], span[rv:rv + 3, k], row, ambient, dirl, ptl)
            np.testing.assert_array_equal(span[rd:rd + 6, k], want, err_msg=f"pixel {k}")


@pytest.mark.parametrize("n", [1, 2, 3, 5, 32, 48, 127, 1000, 1024])
def test_whole_shininess_by_squaring_is_pow_within_1e_13(n):
    """A whole shininess is raised by repeated squaring: within 1e-13 relative of pow
    over (0, 1], and exactly pow's 0 and 1 at the ends."""
    xs = np.concatenate([np.linspace(0.0, 1.0, 2001), np.random.default_rng(n).random(500)])
    got = np.array([shading.specular_power(x, float(n)) for x in xs])
    want = xs ** float(n)
    np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-300)
    assert shading.specular_power(0.0, float(n)) == 0.0
    assert shading.specular_power(1.0, float(n)) == 1.0
    # Beyond MAX_WHOLE_SHININESS, and for fractions, it is pow itself.
    for s in (1025.0, 7.5, 0.5):
        assert shading.specular_power(0.75, s) == 0.75 ** s
