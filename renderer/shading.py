"""The Phong reflection model of SCENE_FORMAT.md, as compiled device functions.

For each light, L is the unit vector from the surface point toward the light, N the unit
normal, V the unit vector toward the eye and R = 2 (N.L) N - L:

    D = sum_ambient(A * ambient) + sum_lights(C * diffuse * max(N.L, 0))
    S = sum_lights(C * specular * max(R.V, 0)^shininess)      (only where N.L > 0)

and the colour is D + S (a texture, later, multiplies D alone). Lights and materials
travel to the kernels as flat float64 tables so that any number of them compiles to the
same code:

- ``ambient``  : (3,) the sum of the ambient lights' colours;
- ``dirlights``: (Nd, 6) per directional light: L (unit, toward the light), colour;
- ``ptlights`` : (Np, 9) per point light: position, colour, attenuation (c, l, q);
- ``materials``: (M, MAT_SIZE) rows laid out by the MAT_* column indices below.
"""
import math

import numpy as np
from numba import njit

from .tolerances import LIGHT_AT_SURFACE, MIN_NORMAL_LENGTH
from .transforms import unit

# Shading modes, as stored in a material row (the registry of modes: one place).
# PHONG_MAP and MATCAP light per pixel by one lookup of the normal in a 2D map.
UNLIT, FLAT, GOURAUD, PHONG, PHONG_MAP, MATCAP = 0, 1, 2, 3, 4, 5
SHADING_MODES = {"unlit": UNLIT, "flat": FLAT, "gouraud": GOURAUD, "phong": PHONG,
                 "phong_map": PHONG_MAP, "matcap": MATCAP}

# Material row layout. Texture columns hold an index into the scene's TexturePack, or -1.
MAT_MODE = 0
MAT_DIFFUSE = 1      # 3 columns
MAT_AMBIENT = 4      # 3 columns
MAT_SPECULAR = 7     # 3 columns
MAT_SHININESS = 10
MAT_TEXTURE = 11     # multiplies diffuse and ambient
MAT_SPECULAR_MAP = 12
MAT_NORMAL_MAP = 13
MAT_NORMAL_SPACE = 14  # 0 tangent, 1 object
MAT_BUMP_MAP = 15
MAT_BUMP_STRENGTH = 16
MAT_LIGHT_MAP = 17   # phong_map: the diffuse-plus-ambient map; matcap: the image
MAT_LIGHT_MAP_S = 18  # phong_map: the specular map (-1 for matcap)
MAT_NORMAL_MATRIX = 19  # 9 columns, row-major: object-space normal maps to world space
MAT_SIZE = 28
NORMAL_TANGENT, NORMAL_OBJECT = 0, 1


def material_table(materials):
    """Pack scene ``Material`` objects into a (M, MAT_SIZE) float64 table.

    Texture columns are left at -1 and the normal matrix at identity: the pipeline fills
    them once the scene's textures are packed.
    """
    table = np.zeros((max(len(materials), 1), MAT_SIZE))
    table[:, MAT_TEXTURE:MAT_LIGHT_MAP_S + 1] = -1.0
    table[:, MAT_BUMP_STRENGTH] = 0.0
    table[:, MAT_NORMAL_SPACE] = NORMAL_TANGENT
    table[:, MAT_NORMAL_MATRIX:MAT_NORMAL_MATRIX + 9] = np.identity(3).ravel()
    for row, m in zip(table, materials):
        row[MAT_MODE] = SHADING_MODES[m.shading]
        row[MAT_DIFFUSE:MAT_DIFFUSE + 3] = m.diffuse
        row[MAT_AMBIENT:MAT_AMBIENT + 3] = m.ambient
        row[MAT_SPECULAR:MAT_SPECULAR + 3] = m.specular
        row[MAT_SHININESS] = m.shininess
    return table


def light_tables(lights):
    """Pack scene ``Light`` objects into (ambient (3,), dirlights (Nd, 6), ptlights (Np, 9))."""
    ambient = np.zeros(3)
    dirs, points = [], []
    for light in lights:
        if light.type == "ambient":
            ambient += light.color
        elif light.type == "directional":
            dirs.append(np.concatenate([unit(-np.asarray(light.direction, dtype=np.float64)),
                                        light.color]))
        else:
            points.append(np.concatenate([light.position, light.color, light.attenuation]))
    return (ambient,
            np.array(dirs, dtype=np.float64).reshape(-1, 6),
            np.array(points, dtype=np.float64).reshape(-1, 9))


@njit(cache=True, forceinline=True, error_model="numpy")
def normalize3(x, y, z):
    """(x, y, z) scaled to unit length; a vector shorter than MIN_NORMAL_LENGTH gives 0."""
    n = math.sqrt(x * x + y * y + z * z)
    if n < MIN_NORMAL_LENGTH:
        return 0.0, 0.0, 0.0
    inv = 1.0 / n
    return x * inv, y * inv, z * inv


@njit(cache=True, forceinline=True, error_model="numpy")
def _one_light(nx, ny, nz, lx, ly, lz, vx, vy, vz, shininess, want_specular):
    """Diffuse factor max(N.L, 0) and specular factor max(R.V, 0)^shininess of one light."""
    ndl = nx * lx + ny * ly + nz * lz
    if ndl <= 0.0:
        return 0.0, 0.0
    spec = 0.0
    if want_specular:
        rx = 2.0 * ndl * nx - lx
        ry = 2.0 * ndl * ny - ly
        rz = 2.0 * ndl * nz - lz
        rdv = rx * vx + ry * vy + rz * vz
        if rdv <= 0.0:  # max(rdv, 0)^shininess without the pow: 0, or 0^0 = 1
            spec = 1.0 if shininess == 0.0 else 0.0
        else:  # NaN too, as before
            spec = max(rdv, 0.0) ** shininess
    return ndl, spec


@njit(cache=True, forceinline=True, error_model="numpy")
def light_terms(px, py, pz, nx, ny, nz, vx, vy, vz, mat, ambient, dirlights, ptlights):
    """The diffuse-plus-ambient light D and specular light S at one surface point.

    p : world position, n : unit normal (zero for none), v : unit vector toward the eye,
    mat : one material row. Returns (Dr, Dg, Db, Sr, Sg, Sb).
    """
    kdr, kdg, kdb = mat[MAT_DIFFUSE], mat[MAT_DIFFUSE + 1], mat[MAT_DIFFUSE + 2]
    ksr, ksg, ksb = mat[MAT_SPECULAR], mat[MAT_SPECULAR + 1], mat[MAT_SPECULAR + 2]
    shininess = mat[MAT_SHININESS]
    want_specular = ksr > 0.0 or ksg > 0.0 or ksb > 0.0
    dr = ambient[0] * mat[MAT_AMBIENT]
    dg = ambient[1] * mat[MAT_AMBIENT + 1]
    db = ambient[2] * mat[MAT_AMBIENT + 2]
    sr = 0.0
    sg = 0.0
    sb = 0.0
    for k in range(dirlights.shape[0]):
        d, s = _one_light(nx, ny, nz, dirlights[k, 0], dirlights[k, 1], dirlights[k, 2],
                          vx, vy, vz, shininess, want_specular)
        cr, cg, cb = dirlights[k, 3], dirlights[k, 4], dirlights[k, 5]
        dr += cr * kdr * d
        dg += cg * kdg * d
        db += cb * kdb * d
        sr += cr * ksr * s
        sg += cg * ksg * s
        sb += cb * ksb * s
    for k in range(ptlights.shape[0]):
        # Every column is read before the branch: an array read on one path only costs
        # its reference count, two atomic updates a pixel, shared by all the threads.
        qx, qy, qz = ptlights[k, 0], ptlights[k, 1], ptlights[k, 2]
        cr, cg, cb = ptlights[k, 3], ptlights[k, 4], ptlights[k, 5]
        ac, al, aq = ptlights[k, 6], ptlights[k, 7], ptlights[k, 8]
        ex = qx - px
        ey = qy - py
        ez = qz - pz
        dist = math.sqrt(ex * ex + ey * ey + ez * ez)
        size = max(abs(px), abs(py), abs(pz), abs(qx), abs(qy), abs(qz), 1.0)
        if dist > LIGHT_AT_SURFACE * size:  # else the light is at the surface point:
            lx, ly, lz = ex / dist, ey / dist, ez / dist  # no direction, no light
            d, s = _one_light(nx, ny, nz, lx, ly, lz, vx, vy, vz, shininess, want_specular)
            att = 1.0 / (ac + al * dist + aq * dist * dist)
            cr, cg, cb = cr * att, cg * att, cb * att
            dr += cr * kdr * d
            dg += cg * kdg * d
            db += cb * kdb * d
            sr += cr * ksr * s
            sg += cg * ksg * s
            sb += cb * ksb * s
    return dr, dg, db, sr, sg, sb


@njit(cache=True, forceinline=True, error_model="numpy")
def view_vector(px, py, pz, eye, view_dir, ortho):
    """Unit vector toward the eye: constant ``view_dir`` for orthographic cameras."""
    if ortho:
        return view_dir[0], view_dir[1], view_dir[2]
    return normalize3(eye[0] - px, eye[1] - py, eye[2] - pz)
