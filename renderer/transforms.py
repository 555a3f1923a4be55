"""Model, view and projection matrices, with OpenGL's conventions.

All matrices are (4, 4) float64 and act on column vectors: ``clip = P @ V @ M @ p``.
``look_at`` is gluLookAt, ``perspective`` is gluPerspective, ``orthographic`` is glOrtho
with a symmetric box; normalised device coordinates span [-1, 1] on every axis
(OpenGL 4.6 core specification, section 13.8 "Coordinate transformations").

The OpenCV camera (``projection: opencv``: K, R, t) is turned into the same two
matrices, so that everything after them (clipping, lighting, depth) is unchanged:
``opencv_view`` is [R | t] followed by the flip of y and z from OpenCV's camera axes
(x right, y down, z forward) to OpenGL's (x right, y up, z backward), and
``opencv_projection`` is the projection whose window mapping (``to_window``) puts a
camera-space point at x_w = u + 0.5, y_w = v + 0.5, u and v OpenCV's pixel coordinates
(the centre of the top-left pixel is (0, 0) there, (0.5, 0.5) here).
``camera_matrices`` gives a scene camera's view, projection, eye and view direction.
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


def opencv_view(R, t):
    """The view matrix of an OpenCV camera, x_cam = R x_world + t: [R | t], then y and z
    negated (OpenCV's camera looks along +z with y down, OpenGL's along -z with y up)."""
    m = np.identity(4)
    m[:3, :3] = R
    m[:3, 3] = t
    m[1] = -m[1]
    m[2] = -m[2]
    return m


def opencv_projection(K, width, height, near, far):
    """The projection matrix of an OpenCV intrinsic matrix K = [[fx, s, cx], [0, fy, cy],
    [0, 0, 1]] (pixels) for a ``width`` x ``height`` image, depth as gluPerspective's.

    With the view of ``opencv_view``, eye coordinates are (x, -y, -z) of the OpenCV
    camera point (x, y, z), and w_clip = z. The rows are chosen so that NDC to window
    (x_w = (x_ndc + 1) / 2 width, y_w = (1 - y_ndc) / 2 height) gives
    x_w = (fx x + s y) / z + cx + 0.5 and y_w = fy y / z + cy + 0.5: OpenCV's u + 0.5 and
    v + 0.5. A centred K (cx = width / 2 - 0.5, cy = height / 2 - 0.5, no skew, fx = fy
    = height / (2 tan(fov / 2))) gives gluPerspective's matrix.
    """
    K = np.asarray(K, dtype=np.float64)
    fx, s, cx = K[0]
    fy, cy = K[1, 1], K[1, 2]
    m = np.zeros((4, 4))
    m[0, 0] = 2.0 * fx / width
    m[0, 1] = -2.0 * s / width
    m[0, 2] = 1.0 - 2.0 * (cx + 0.5) / width
    m[1, 1] = 2.0 * fy / height
    m[1, 2] = 2.0 * (cy + 0.5) / height - 1.0
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def projection_matrix(camera, aspect, size=None):
    """The projection of a scene ``Camera`` for an image of the given aspect ratio;
    ``size`` (width, height) in pixels is needed by an opencv camera (K is in pixels)."""
    if camera.projection == "orthographic":
        return orthographic(camera.height, aspect, camera.near, camera.far)
    if camera.projection == "opencv":
        if size is None:
            raise ValueError("an opencv camera's projection needs the image size")
        return opencv_projection(camera.K, size[0], size[1], camera.near, camera.far)
    return perspective(camera.fov, aspect, camera.near, camera.far)


def camera_matrices(camera, width, height):
    """(view, projection, eye, view direction) of a scene ``Camera`` for a ``width`` x
    ``height`` image: the (4, 4) matrices, the eye's world position and the unit vector
    from the scene toward the eye along the optical axis (orthographic lighting's V).

    A look-at camera's eye is ``eye`` and its direction unit(eye - target); an opencv
    camera's eye is -R^T t and its direction -R^T (0, 0, 1), the reverse of its +z axis.
    """
    if camera.projection == "opencv":
        R = np.asarray(camera.R, dtype=np.float64)
        t = np.asarray(camera.t, dtype=np.float64)
        view = opencv_view(R, t)
        eye = -(R.T @ t)
        view_dir = unit(-R[2])
    else:
        view = look_at(camera.eye, camera.target, camera.up)
        eye = np.asarray(camera.eye, dtype=np.float64)
        view_dir = unit(eye - np.asarray(camera.target, dtype=np.float64))
    proj = projection_matrix(camera, width / height, (width, height))
    return view, proj, eye, view_dir


def to_window(ndc_xy, width, height):
    """NDC (x, y) to window coordinates: row 0 is the top of the image.

    x_w = (x + 1) / 2 * width, y_w = (1 - y) / 2 * height (SCENE_FORMAT.md, Conventions).
    """
    ndc_xy = np.asarray(ndc_xy, dtype=np.float64)
    return np.stack([(ndc_xy[..., 0] + 1.0) * 0.5 * width,
                     (1.0 - ndc_xy[..., 1]) * 0.5 * height], axis=-1)
