"""Stability cases: shading against the Phong formula evaluated in float64
(extreme shininess, zero normals, a point light at the surface).
"""
import math

import numpy as np

from ... import transforms
from .references import (
    _nonfinite_count, _pixels, _result, _scene, _tempdir, _write_obj, render_buffers,
)


# ----------------------------------------------------------------------------- shading

MIN_LENGTH = 1e-20      # the contract's "no direction" length (renderer/tolerances.py)


def _unit(v):
    v = np.asarray(v, dtype=np.float64)
    m = np.abs(v).max()
    if m == 0:
        return v * 0.0
    v = v / m
    return v / math.sqrt(float(v @ v))


def phong_reference(p, n, v, material, lights):
    """The contract's Phong model (renderer/shading.py's docstring) in float64 numpy,
    from the scene's own lights and material: p, n, v (..., 3) positions, unit normals,
    unit view vectors. D = ambient ka + sum C kd max(N.L, 0), S = sum C ks max(R.V, 0)^n
    where N.L > 0 (0^0 = 1), point lights attenuated by 1 / (c + l d + q d^2) and giving
    no light from where they stand (d < 1e-20). Returns D + S (..., 3)."""
    kd, ka, ks = material.diffuse, material.ambient, material.specular
    shin = material.shininess
    out = np.zeros(p.shape)
    for light in lights:
        c = np.asarray(light.color, dtype=np.float64)
        if light.type == "ambient":
            out += c * ka
            continue
        if light.type == "directional":
            L = np.broadcast_to(_unit(-np.asarray(light.direction)), p.shape)
            att = np.ones(p.shape[:-1])
        else:
            e = np.asarray(light.position) - p
            dist = np.sqrt((e * e).sum(axis=-1))
            with np.errstate(divide="ignore", invalid="ignore"):
                L = np.where((dist >= MIN_LENGTH)[..., None], e / dist[..., None], 0.0)
                a = light.attenuation
                att = 1.0 / (a[0] + a[1] * dist + a[2] * dist * dist)
        ndl = (n * L).sum(axis=-1)
        lit = ndl > 0
        if light.type == "point":
            att = np.where(dist >= MIN_LENGTH, att, 0.0)   # no light from where it stands
        r = 2.0 * ndl[..., None] * n - L
        rdv = np.maximum((r * v).sum(axis=-1), 0.0)
        spec = np.where(lit, np.power(rdv, shin), 0.0) if np.any(ks > 0) else 0.0 * ndl
        diff = np.where(lit, ndl, 0.0)
        with np.errstate(invalid="ignore"):
            out += (att * diff)[..., None] * c * kd + (att * spec)[..., None] * c * ks
    return out


def _ortho_plane(rotate, material, lights, width=64, height=48):
    """A plane facing the orthographic camera (eye (0, 0, 5), height 2) turned by
    ``rotate`` (after the 90 degrees that make it face +z), and per pixel centre the
    world point it shows and its unit normal (float64, ray against the plane)."""
    rot = [90.0 + rotate[0], rotate[1], rotate[2]]
    data = {"image": {"width": width, "height": height},
            "camera": {"projection": "orthographic", "eye": [0, 0, 5], "target": [0, 0, 0],
                       "height": 2.0},
            "lights": lights,
            "objects": [{"primitive": {"type": "plane", "size": 6.0},
                         "transform": {"rotate": rot}, "material": material}]}
    model = transforms.model_matrix(np.zeros(3), np.array(rot), np.ones(3))
    n = _unit(model[:3, :3] @ np.array([0.0, 1.0, 0.0]))
    aspect = width / height
    xs = (2.0 * (np.arange(width) + 0.5) / width - 1.0) * aspect
    ys = 1.0 - 2.0 * (np.arange(height) + 0.5) / height
    gx, gy = np.meshgrid(xs, ys)
    gz = -(n[0] * gx + n[1] * gy) / n[2]
    return data, np.stack([gx, gy, gz], axis=-1), n


_SHADING_LIGHTS = [
    {"type": "ambient", "color": [0.1, 0.1, 0.1]},
    {"type": "directional", "direction": [-0.2, -0.3, -1.0], "color": [0.7, 0.7, 0.7]},
    {"type": "point", "position": [0.3, 0.2, 0.6], "attenuation": [1.0, 0.5, 0.25]},
    {"type": "point", "position": [-0.2, 0.1, -0.5], "color": [0.5, 0.5, 0.5]},
]
#: Largest difference allowed between the float colour buffer and the float64 formula.
SHADING_TOLERANCE = 1e-5


def _shading_error(rotate, material, lights):
    data, p, n = _ortho_plane(rotate, material, lights)
    scene = _scene(data, "shading")
    colour, _ = render_buffers(scene)
    obj = scene.objects[0]
    v = np.broadcast_to(_unit(np.asarray(scene.camera.eye) - scene.camera.target), p.shape)
    ref = phong_reference(p, np.broadcast_to(n, p.shape), v, obj.material, scene.lights)
    err = np.abs(colour.astype(np.float64) - ref)
    return colour, ref, err


def shading_shininess():
    """Phong per pixel with shininess 0 (S = C ks wherever N.L > 0), 1 and 1e4 on a
    plane under an orthographic camera, flat and tilted: finite and equal to the
    formula within SHADING_TOLERANCE."""
    worst = 0.0
    nonfinite = 0
    details = []
    for shininess in (0.0, 1.0, 1e4):
        for rotate in ((0.0, 0.0, 0.0), (-25.0, 20.0, 10.0)):
            material = {"shading": "phong", "diffuse": [0.7, 0.5, 0.3],
                        "specular": [0.6, 0.6, 0.6], "shininess": shininess}
            colour, ref, err = _shading_error(rotate, material, _SHADING_LIGHTS)
            nonfinite += _nonfinite_count(colour)
            e = float(np.nanmax(err)) if np.isfinite(err).any() else math.inf
            worst = max(worst, e)
            if not e <= SHADING_TOLERANCE:
                where = np.unravel_index(int(np.nanargmax(err)), err.shape)[:2]
                details.append(f"shininess {shininess:g}, tilt {rotate}: error {e:.3g} at "
                               f"{where}: got {colour[where].tolist()}, formula "
                               f"{ref[where].round(6).tolist()}")
    figure = f"max error {worst:.2g} (allowed {SHADING_TOLERANCE:g}), {nonfinite} NaN; 6 renders"
    return _result("shading: shininess 0, 1, 1e4", "finite, = Phong formula", figure,
                   worst <= SHADING_TOLERANCE and nonfinite == 0, details)


def _grid_mesh(n=4, size=2.0):
    """A flat n x n grid of quads in the plane z = 0, counter-clockwise seen from +z."""
    t = np.linspace(-size / 2, size / 2, n + 1)
    gx, gy = np.meshgrid(t, t)
    verts = np.c_[gx.ravel(), gy.ravel(), np.zeros(gx.size)]
    faces = []
    for r in range(n):
        for c in range(n):
            a, b, d, e = r * (n + 1) + c, r * (n + 1) + c + 1, (r + 1) * (n + 1) + c, \
                (r + 1) * (n + 1) + c + 1
            faces += [(a, b, e), (a, e, d)]
    return verts, faces


def shading_zero_normals():
    """An OBJ with ``vn 0 0 0`` at every corner (and at every other one) shades exactly
    as the same OBJ without normals (the loader's rule: a zero-length vn gets the
    smooth normal), flat, gouraud and phong; normals that cancel in the interpolation
    (vn (0, 0, 1) and (0, 0, -1) at neighbours) give finite colours."""
    verts, faces = _grid_mesh()
    nv = len(verts)
    differ = nonfinite = 0
    details = []
    with _tempdir() as tmp:
        _write_obj(tmp / "none.obj", verts, faces)
        _write_obj(tmp / "zero.obj", verts, faces, normals=np.zeros((nv, 3)))
        half = np.zeros((nv, 3))
        half[::2] = (0.0, 0.0, 1.0)
        _write_obj(tmp / "half.obj", verts, faces, normals=half)
        flip = np.zeros((nv, 3))
        flip[:, 2] = np.where(np.arange(nv) % 2 == 0, 1.0, -1.0)
        _write_obj(tmp / "cancel.obj", verts, faces, normals=flip)
        for mode in ("flat", "gouraud", "phong"):
            buffers = {}
            for mesh in ("none", "zero", "half", "cancel"):
                data = {"image": {"width": 48, "height": 40},
                        "camera": {"eye": [0.4, -0.6, 3.0], "target": [0, 0, 0], "fov": 50},
                        "lights": _SHADING_LIGHTS,
                        "objects": [{"mesh": f"{mesh}.obj",
                                     "material": {"shading": mode, "specular": 0.5,
                                                  "shininess": 20}}]}
                buffers[mesh] = render_buffers(_scene(data, "zero_normals", tmp))[0]
                nonfinite += _nonfinite_count(buffers[mesh])
            for mesh in ("zero", "half"):
                if not np.array_equal(buffers[mesh], buffers["none"]):
                    bad = np.any(buffers[mesh] != buffers["none"], axis=2)
                    differ += int(bad.sum())
                    details.append(f"{mode}, {mesh}.obj differs from no vn at {_pixels(bad)}")
    figure = f"{differ} pixels differ from no-vn, {nonfinite} NaN; 12 renders"
    return _result("shading: zero-length normals (vn 0 0 0)",
                   "finite; = smooth normals (loader's rule)", figure,
                   differ == 0 and nonfinite == 0, details)


def shading_light_at_surface():
    """A point light exactly at a surface point: on a plane facing the camera and on a
    tilted one (the light at the point a pixel centre shows), phong; and at a mesh
    vertex, gouraud, with constant, linear and quadratic attenuation. Every colour
    finite and equal to the formula (the light lies in the surface, so N.L = 0: it adds
    nothing anywhere, and at its own point the contract says no light)."""
    worst = 0.0
    nonfinite = errors = 0
    details = []
    material = {"shading": "phong", "diffuse": [0.7, 0.5, 0.3], "specular": 0.6,
                "shininess": 30}
    for rotate in ((0.0, 0.0, 0.0), (-25.0, 20.0, 10.0)):
        _, p, _ = _ortho_plane(rotate, material, [])
        at = p[13, 20]
        for attenuation in ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]):
            lights = [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
                      {"type": "point", "position": at.tolist(), "attenuation": attenuation}]
            try:
                colour, ref, err = _shading_error(rotate, material, lights)
            except Exception as exc:     # noqa: BLE001 - a crash is the finding
                errors += 1
                details.append(f"phong, tilt {rotate}, attenuation {attenuation}: "
                               f"{type(exc).__name__}: {exc}")
                continue
            nonfinite += _nonfinite_count(colour)
            e = float(np.max(np.where(np.isfinite(err), err, np.inf)))
            worst = max(worst, e)
            if not e <= SHADING_TOLERANCE:
                where = np.unravel_index(int(np.argmax(np.where(np.isfinite(err), err,
                                                                np.inf))), err.shape)[:2]
                details.append(f"phong, tilt {rotate}, attenuation {attenuation}, light at "
                               f"pixel (13, 20): error {e:.3g} at {tuple(map(int, where))}: "
                               f"got {colour[where].tolist()}, formula "
                               f"{ref[where].round(6).tolist()}")
    # Gouraud: the light exactly at a vertex of the mesh.
    with _tempdir() as tmp:
        verts, faces = _grid_mesh()
        _write_obj(tmp / "grid.obj", verts, faces)
        for attenuation in ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]):
            data = {"image": {"width": 48, "height": 40},
                    "camera": {"eye": [0.0, -1.0, 3.0], "target": [0, 0, 0], "fov": 60},
                    "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
                               {"type": "point", "position": verts[12].tolist(),
                                "attenuation": attenuation}],
                    "objects": [{"mesh": "grid.obj", "material": dict(material,
                                                                      shading="gouraud")}]}
            try:
                colour, _ = render_buffers(_scene(data, "light_at_vertex", tmp))
            except Exception as exc:     # noqa: BLE001
                errors += 1
                details.append(f"gouraud, light at vertex {verts[12].tolist()}, attenuation "
                               f"{attenuation}: {type(exc).__name__}: {exc}")
                continue
            nonfinite += _nonfinite_count(colour)
            # Only the ambient term: 0.1 * diffuse wherever the mesh is drawn.
            drawn = colour.max(axis=2) > 0
            e = float(np.abs(colour[drawn] - 0.1 * np.array([0.7, 0.5, 0.3])).max())
            worst = max(worst, e)
            if not e <= SHADING_TOLERANCE:
                details.append(f"gouraud, attenuation {attenuation}: error {e:.3g}")
    figure = f"max error {worst:.2g}, {nonfinite} NaN, {errors} renders raised; 7 renders"
    return _result("shading: point light at the surface", "finite, = formula, no crash",
                   figure, worst <= SHADING_TOLERANCE and nonfinite == 0 and errors == 0,
                   details)
