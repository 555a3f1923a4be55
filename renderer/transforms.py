"""Model, view and projection matrices, with OpenGL's conventions.

All matrices are (4, 4) float64 and act on column vectors: ``clip = P @ V @ M @ p``.
``look_at`` is gluLookAt, ``perspective`` is gluPerspective, ``orthographic`` is glOrtho
with a symmetric box; normalised device coordinates span [-1, 1] on every axis
(OpenGL 4.6 core specification, section 13.8 "Coordinate transformations").
"""
import math

import numpy as np


def unit(v):
    """v / |v| without overflow or underflow: scaled by its largest component first, so
    1e-200 * (1, -2, -1) and 1e200 * (1, -2, -1) give the unit vector of (1, -2, -1)."""
    v = np.asarray(v, dtype=np.float64)
    v = v / np.max(np.abs(v))
    return v / np.linalg.norm(v)


def look_at(eye, target, up):
    """The view matrix of a camera at ``eye`` looking toward ``target`` (gluLookAt)."""
    eye = np.asarray(eye, dtype=np.float64)
    f = unit(np.asarray(target, dtype=np.float64) - eye)
    s = unit(np.cross(f, unit(up)))
    u = np.cross(s, f)
    m = np.identity(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fov_degrees, aspect, near, far):
    """gluPerspective: vertical field of view in degrees, aspect = width / height."""
    f = 1.0 / math.tan(math.radians(fov_degrees) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def orthographic(height, aspect, near, far):
    """glOrtho(-r, r, -t, t, near, far) with t = height / 2 and r = t * aspect."""
    t = height / 2.0
    r = t * aspect
    m = np.identity(4)
    m[0, 0] = 1.0 / r
    m[1, 1] = 1.0 / t
    m[2, 2] = -2.0 / (far - near)
    m[2, 3] = -(far + near) / (far - near)
    return m


def translation(t):
    m = np.identity(4)
    m[:3, 3] = t
    return m


def rotation_x(degrees):
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    m = np.identity(4)
    m[1, 1], m[1, 2], m[2, 1], m[2, 2] = c, -s, s, c
    return m


def rotation_y(degrees):
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    m = np.identity(4)
    m[0, 0], m[0, 2], m[2, 0], m[2, 2] = c, s, -s, c
    return m


def rotation_z(degrees):
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    m = np.identity(4)
    m[0, 0], m[0, 1], m[1, 0], m[1, 1] = c, -s, s, c
    return m


def scaling(s):
    m = np.identity(4)
    m[0, 0], m[1, 1], m[2, 2] = np.broadcast_to(np.asarray(s, dtype=np.float64), (3,))
    return m


def model_matrix(translate, rotate, scale):
    """M = T * Rz * Ry * Rx * S: rotations in degrees about x, then y, then z."""
    rx, ry, rz = rotate
    return (translation(translate) @ rotation_z(rz) @ rotation_y(ry)
            @ rotation_x(rx) @ scaling(scale))


def normal_matrix(model):
    """The inverse transpose of the model matrix's upper 3x3: normals to world space."""
    return np.linalg.inv(model[:3, :3]).T


def projection_matrix(camera, aspect):
    """The projection of a scene ``Camera`` for an image of the given aspect ratio."""
    if camera.projection == "orthographic":
        return orthographic(camera.height, aspect, camera.near, camera.far)
    return perspective(camera.fov, aspect, camera.near, camera.far)


def to_window(ndc_xy, width, height):
    """NDC (x, y) to window coordinates: row 0 is the top of the image.

    x_w = (x + 1) / 2 * width, y_w = (1 - y) / 2 * height (SCENE_FORMAT.md, Conventions).
    """
    ndc_xy = np.asarray(ndc_xy, dtype=np.float64)
    return np.stack([(ndc_xy[..., 0] + 1.0) * 0.5 * width,
                     (1.0 - ndc_xy[..., 1]) * 0.5 * height], axis=-1)
