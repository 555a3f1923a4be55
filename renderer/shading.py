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

Shadows: ``light_terms`` and ``light_span`` take an optional ``shadow``, the tables of
renderer/shadows.py; given, each directional and point light's diffuse and specular
terms are scaled by its lit fraction there (ambient light is never shadowed). Left out
(None), its branches are pruned when Numba compiles the caller, so a scene without
shadows compiles and runs exactly the code it did before.
"""
import math

import numpy as np
from numba import njit

from . import shadows as shadow_maps
from .kinds import (FLAT, GOURAUD, MATCAP, NORMAL_MAP_SPACES, NORMAL_OBJECT,  # noqa: F401
                    NORMAL_TANGENT, PHONG, PHONG_MAP, SHADING_MODES, TEX_NONE, UNLIT)
from .tolerances import LIGHT_AT_SURFACE, MIN_NORMAL_LENGTH
from .transforms import unit

# Shading modes and normal-map spaces, as stored in a material row: their registries are
# renderer.kinds' (SHADING_MODES, NORMAL_MAP_SPACES), re-exported here for the kernels.

# Material row layout. A map is two columns: its kind (renderer/kinds.py TEX_NONE,
# TEX_IMAGE or TEX_PROCEDURAL, in the *_KIND column) and its index (an image of the
# scene's TexturePack, or a row of its procedural table; -1 with TEX_NONE).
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
MAT_LIGHT_MAP_S = 18  # phong_map: the specular map (none for matcap)
MAT_NORMAL_MATRIX = 19  # 9 columns, row-major: object-space normal maps to world space
MAT_TEXTURE_KIND = 28
MAT_SPECULAR_MAP_KIND = 29
MAT_NORMAL_MAP_KIND = 30
MAT_BUMP_MAP_KIND = 31
MAT_LIGHT_MAP_KIND = 32
MAT_LIGHT_MAP_S_KIND = 33
# Transparency (read only by kernels of a variant with blend or alpha_test, see
# renderer/variants.py): the opacity, the alpha cutoff (-1: none), whether the
# material is blended (1) or opaque (0), and the alpha map of a colour texture with
# alpha (renderer/textures.py Texture.alpha: the texture's colour is premultiplied).
MAT_OPACITY = 34
MAT_ALPHA_CUTOFF = 35
MAT_BLEND = 36
MAT_ALPHA_MAP = 37
MAT_ALPHA_MAP_KIND = 38
MAT_SIZE = 39
#: The kind column of each map's index column.
MAT_MAP_KIND = {MAT_TEXTURE: MAT_TEXTURE_KIND, MAT_SPECULAR_MAP: MAT_SPECULAR_MAP_KIND,
                MAT_NORMAL_MAP: MAT_NORMAL_MAP_KIND, MAT_BUMP_MAP: MAT_BUMP_MAP_KIND,
                MAT_LIGHT_MAP: MAT_LIGHT_MAP_KIND, MAT_LIGHT_MAP_S: MAT_LIGHT_MAP_S_KIND,
                MAT_ALPHA_MAP: MAT_ALPHA_MAP_KIND}


def material_table(materials):
    """Pack scene ``Material`` objects into a (M, MAT_SIZE) float64 table.

    Every map is left at kind TEX_NONE (index -1) and the normal matrix at identity: the
    pipeline fills them once the scene's textures are packed.
    """
    table = np.zeros((max(len(materials), 1), MAT_SIZE))
    for index, kind in MAT_MAP_KIND.items():
        table[:, index] = -1.0
        table[:, kind] = TEX_NONE
    table[:, MAT_BUMP_STRENGTH] = 0.0
    table[:, MAT_NORMAL_SPACE] = NORMAL_TANGENT
    table[:, MAT_NORMAL_MATRIX:MAT_NORMAL_MATRIX + 9] = np.identity(3).ravel()
    table[:, MAT_OPACITY] = 1.0
    table[:, MAT_ALPHA_CUTOFF] = -1.0
    for row, m in zip(table, materials):
        row[MAT_MODE] = SHADING_MODES[m.shading]
        row[MAT_DIFFUSE:MAT_DIFFUSE + 3] = m.diffuse
        row[MAT_AMBIENT:MAT_AMBIENT + 3] = m.ambient
        row[MAT_SPECULAR:MAT_SPECULAR + 3] = m.specular
        row[MAT_SHININESS] = m.shininess
        row[MAT_OPACITY] = getattr(m, "opacity", 1.0)
        cutoff = getattr(m, "alpha_cutoff", None)
        row[MAT_ALPHA_CUTOFF] = -1.0 if cutoff is None else cutoff
        row[MAT_BLEND] = 1.0 if getattr(m, "transparent", False) else 0.0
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


@njit(cache=True, forceinline=True, no_cpython_wrapper=True, error_model="numpy")
def normalize3(x, y, z):
    """(x, y, z) scaled to unit length; a vector shorter than MIN_NORMAL_LENGTH gives 0."""
    n = math.sqrt(x * x + y * y + z * z)
    if n < MIN_NORMAL_LENGTH:
        return 0.0, 0.0, 0.0
    inv = 1.0 / n
    return x * inv, y * inv, z * inv


#: A shininess that is a whole number from 1 to this is raised by repeated squaring (at
#: most 2 log2(n) products, a relative error below 1e-13) instead of pow, a libm call that
#: keeps the span loops scalar and costs more than the rest of a light's specular term.
MAX_WHOLE_SHININESS = 1024.0


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _whole(shininess):
    """Whether ``shininess`` is raised by repeated squaring (see MAX_WHOLE_SHININESS)."""
    return 1.0 <= shininess <= MAX_WHOLE_SHININESS and shininess == np.floor(shininess)


@njit(cache=True, forceinline=True, no_cpython_wrapper=True, error_model="numpy")
def _whole_power(x, n):
    """x^n for a whole n >= 1 by repeated squaring, low bit first: the products that
    light_span's passes make, in the same order."""
    acc = 1.0
    base = x
    m = n
    while m > 0:
        if m & 1:
            acc *= base
        m >>= 1
        if m > 0:
            base *= base
    return acc


@njit(cache=True, forceinline=True, error_model="numpy")
def specular_power(x, shininess):
    """x^shininess for x >= 0 (or NaN): repeated squaring for a whole shininess up to
    MAX_WHOLE_SHININESS, pow otherwise."""
    if _whole(shininess):
        return _whole_power(x, np.int64(shininess))
    return x ** shininess


@njit(cache=True, forceinline=True, no_cpython_wrapper=True, error_model="numpy")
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
            spec = specular_power(max(rdv, 0.0), shininess)
    return ndl, spec


@njit(cache=True, forceinline=True, error_model="numpy")
def light_terms(px, py, pz, nx, ny, nz, vx, vy, vz, mat, ambient, dirlights, ptlights,
                shadow=None):
    """The diffuse-plus-ambient light D and specular light S at one surface point.

    p : world position, n : unit normal (zero for none), v : unit vector toward the eye,
    mat : one material row, shadow : renderer/shadows.py's tables, or None (no shadows,
    pruned at compile time). Returns (Dr, Dg, Db, Sr, Sg, Sb).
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
        if shadow is not None:
            if d > 0.0:   # d is N.L here: the lit fraction scales both terms
                lit = shadow_maps.visibility(shadow, k, px, py, pz, nx, ny, nz, d)
                d *= lit
                s *= lit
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
            if shadow is not None:
                if d > 0.0:
                    lit = shadow_maps.visibility(shadow, dirlights.shape[0] + k, px, py, pz,
                                                 nx, ny, nz, d)
                    d *= lit
                    s *= lit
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
def light_span(span, n, rn, rp, rv, rd, rt, mat, ambient, dirlights, ptlights, need_pos,
               shadow=None, rs=-1):
    """light_terms for the n pixels of a span at once, light by light.

    ``span`` is a (rows, width) scratch table; pixel k's unit normal is in rows
    rn..rn+2, its world position in rp..rp+2 (read if ``need_pos``), its unit view vector
    in rv..rv+2. D and S are written to rows rd..rd+2 and rd+3..rd+5; rows rt..rt+3 are
    scratch. With ``shadow`` (renderer/shadows.py's tables; None prunes it at compile
    time) row rs is scratch too, each pixel's lit fraction of the light. Each pixel gets exactly light_terms' operations in light_terms' order (the
    branches become selects), so the result is the same to the bit; laid out this way
    the loops over pixels have no branches and no calls but the pow, which has a loop of
    its own, and LLVM vectorises the rest.
    """
    kdr, kdg, kdb = mat[MAT_DIFFUSE], mat[MAT_DIFFUSE + 1], mat[MAT_DIFFUSE + 2]
    ksr, ksg, ksb = mat[MAT_SPECULAR], mat[MAT_SPECULAR + 1], mat[MAT_SPECULAR + 2]
    shininess = mat[MAT_SHININESS]
    want_specular = ksr > 0.0 or ksg > 0.0 or ksb > 0.0
    zero_pow = 1.0 if shininess == 0.0 else 0.0  # max(R.V, 0)^shininess where R.V <= 0
    whole = _whole(shininess)
    power = np.int64(shininess) if whole else 0
    a0 = ambient[0] * mat[MAT_AMBIENT]
    a1 = ambient[1] * mat[MAT_AMBIENT + 1]
    a2 = ambient[2] * mat[MAT_AMBIENT + 2]
    for k in range(n):
        span[rd, k] = a0
        span[rd + 1, k] = a1
        span[rd + 2, k] = a2
        span[rd + 3, k] = 0.0
        span[rd + 4, k] = 0.0
        span[rd + 5, k] = 0.0
    n_dir = dirlights.shape[0]
    for light in range(n_dir + ptlights.shape[0]):
        point = light >= n_dir
        row = light - n_dir if point else light
        # The light's columns: a directional light (L, colour), or a point light's.
        if point:
            qx, qy, qz = ptlights[row, 0], ptlights[row, 1], ptlights[row, 2]
            cr, cg, cb = ptlights[row, 3], ptlights[row, 4], ptlights[row, 5]
            ac, al, aq = ptlights[row, 6], ptlights[row, 7], ptlights[row, 8]
            qsize = max(abs(qx), abs(qy), abs(qz), 1.0)
        else:
            qx, qy, qz = dirlights[row, 0], dirlights[row, 1], dirlights[row, 2]
            cr, cg, cb = dirlights[row, 3], dirlights[row, 4], dirlights[row, 5]
            ac = al = aq = qsize = 0.0
        # Pass 1: the diffuse factor max(N.L, 0), R.V, and whether there is a specular
        # term (N.L > 0 and a specular colour), for every pixel.
        for k in range(n):
            nx, ny, nz = span[rn, k], span[rn + 1, k], span[rn + 2, k]
            vx, vy, vz = span[rv, k], span[rv + 1, k], span[rv + 2, k]
            lx, ly, lz = qx, qy, qz
            if point:
                px = py = pz = 0.0
                if need_pos:
                    px, py, pz = span[rp, k], span[rp + 1, k], span[rp + 2, k]
                ex = qx - px
                ey = qy - py
                ez = qz - pz
                dist = math.sqrt(ex * ex + ey * ey + ez * ez)
                span[rt + 3, k] = dist      # for pass 3: one square root a pixel
                lx, ly, lz = ex / dist, ey / dist, ez / dist
            ndl = nx * lx + ny * ly + nz * lz
            rx = 2.0 * ndl * nx - lx
            ry = 2.0 * ndl * ny - ly
            rz = 2.0 * ndl * nz - lz
            rdv = rx * vx + ry * vy + rz * vz
            off = ndl <= 0.0
            span[rt, k] = 0.0 if off else ndl
            span[rt + 1, k] = rdv
            span[rt + 2, k] = 0.0 if (off or not want_specular) else 1.0
        # Shadows: row rs the lit fraction, row rt (N.L) scaled by it, as light_terms
        # scales its d (and its s, in pass 3).
        if shadow is not None:
            shadow_maps.visibility_span(shadow, light, span, n, rp, rn, rt, rs)
        # Pass 2: the specular factor max(R.V, 0)^shininess where there is one. A whole
        # shininess: _whole_power's products, a pass each over the span (row rt + 1 the
        # product, rt + 2 the squared base). Otherwise pow, a call: in a loop of its own,
        # the other loops stay free of it.
        if whole:
            for k in range(n):
                rdv = span[rt + 1, k]
                off = span[rt + 2, k] == 0.0 or rdv <= 0.0  # zero_pow is 0 here
                span[rt + 1, k] = 1.0
                span[rt + 2, k] = 0.0 if off else max(rdv, 0.0)
            m = power
            while m > 0:
                if m & 1:
                    for k in range(n):
                        span[rt + 1, k] *= span[rt + 2, k]
                m >>= 1
                if m > 0:
                    for k in range(n):
                        span[rt + 2, k] *= span[rt + 2, k]
        else:
            for k in range(n):
                rdv = span[rt + 1, k]
                if span[rt + 2, k] == 0.0:
                    span[rt + 1, k] = 0.0
                elif rdv <= 0.0:
                    span[rt + 1, k] = zero_pow
                else:  # NaN too, as in _one_light
                    span[rt + 1, k] = max(rdv, 0.0) ** shininess
        # Pass 3: the sums.
        if point:
            for k in range(n):
                px = py = pz = 0.0
                if need_pos:
                    px, py, pz = span[rp, k], span[rp + 1, k], span[rp + 2, k]
                dist = span[rt + 3, k]
                size = max(abs(px), abs(py), abs(pz), qsize)
                far = dist > LIGHT_AT_SURFACE * size
                att = 1.0 / (ac + al * dist + aq * dist * dist)
                wr, wg, wb = cr * att, cg * att, cb * att
                d = span[rt, k]
                s = span[rt + 1, k]
                if shadow is not None:
                    s = s * span[rs, k]
                dr = span[rd, k] + wr * kdr * d
                dg = span[rd + 1, k] + wg * kdg * d
                db = span[rd + 2, k] + wb * kdb * d
                sr = span[rd + 3, k] + wr * ksr * s
                sg = span[rd + 4, k] + wg * ksg * s
                sb = span[rd + 5, k] + wb * ksb * s
                span[rd, k] = dr if far else span[rd, k]
                span[rd + 1, k] = dg if far else span[rd + 1, k]
                span[rd + 2, k] = db if far else span[rd + 2, k]
                span[rd + 3, k] = sr if far else span[rd + 3, k]
                span[rd + 4, k] = sg if far else span[rd + 4, k]
                span[rd + 5, k] = sb if far else span[rd + 5, k]
        else:
            for k in range(n):
                d = span[rt, k]
                s = span[rt + 1, k]
                if shadow is not None:
                    s = s * span[rs, k]
                span[rd, k] += cr * kdr * d
                span[rd + 1, k] += cg * kdg * d
                span[rd + 2, k] += cb * kdb * d
                span[rd + 3, k] += cr * ksr * s
                span[rd + 4, k] += cg * ksg * s
                span[rd + 5, k] += cb * ksb * s


@njit(cache=True, forceinline=True, no_cpython_wrapper=True, error_model="numpy")
def view_vector(px, py, pz, eye, view_dir, ortho):
    """Unit vector toward the eye: constant ``view_dir`` for orthographic cameras."""
    if ortho:
        return view_dir[0], view_dir[1], view_dir[2]
    return normalize3(eye[0] - px, eye[1] - py, eye[2] - pz)
