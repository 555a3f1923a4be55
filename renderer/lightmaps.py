"""Phong maps: the lighting of a material precomputed into a map indexed by the normal.

For a distant viewer (V fixed: the camera's view direction) and directional lights, the
Phong reflection model depends on the normal alone, so it can be tabulated once per
material over the view-space normals and looked up per pixel with the interpolated
normal: one bilinear fetch instead of the lighting loop ("fast Phong shading"; the same
lookup with an artist's image is a matcap). The map is indexed like a sphere map:
texel (u, v) holds the normal n = (2u - 1, 2v - 1, sqrt(1 - x^2 - y^2)) in view space
(x right, y up, z toward the viewer); texels outside the unit disc hold the nearest
normal on its rim, so bilinear filtering at the silhouette stays continuous.

What it leaves out, by design: point lights (they depend on the position), and the
viewer's actual direction at each pixel (perspective specular highlights move a little).
The accuracy command measures what that costs against ``phong``.
"""
import numpy as np

from .shading import MAT_AMBIENT, MAT_DIFFUSE, MAT_SHININESS, MAT_SPECULAR
from .tolerances import MIN_LIGHT_MAP_R2


def view_space_normals(size):
    """(size, size, 3) float64 unit view-space normals at the texel centres, row j at
    v = (j + 0.5) / size (rows bottom to top, as textures are stored)."""
    c = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    x, y = np.meshgrid(c, c)  # x varies along columns (u), y along rows (v)
    r2 = x * x + y * y
    outside = r2 > 1.0
    r = np.sqrt(np.maximum(r2, MIN_LIGHT_MAP_R2))
    x = np.where(outside, x / r, x)
    y = np.where(outside, y / r, y)
    z = np.sqrt(np.clip(1.0 - x * x - y * y, 0.0, None))
    return np.stack([x, y, z], axis=-1)


_CACHE = {}


def phong_map(material_row, view_rot, ambient, dirlights, size):
    """:func:`compute_phong_map`, cached on its inputs: a scene rendered again (a
    benchmark, an animation with a still camera) does not tabulate its maps again."""
    key = (material_row.tobytes(), view_rot.tobytes(), ambient.tobytes(),
           dirlights.tobytes(), int(size))
    if key not in _CACHE:
        if len(_CACHE) > 64:
            _CACHE.clear()
        _CACHE[key] = compute_phong_map(material_row, view_rot, ambient, dirlights, size)
    return _CACHE[key]


def compute_phong_map(material_row, view_rot, ambient, dirlights, size):
    """The (D, S) maps of one material: two (size, size, 3) float32 arrays.

    material_row : a row of shading.material_table;  view_rot : (3, 3) world to view
    ambient (3,), dirlights (Nd, 6): shading.light_tables' arrays (point lights are not
    part of a phong map). D = A ka + sum C kd max(N.L, 0); S = sum C ks max(R.V, 0)^n
    where N.L > 0, with V the view direction; the formula of SCENE_FORMAT.md.
    """
    n = view_space_normals(size) @ view_rot  # to world: view_rot^T n, row-vector form
    v = view_rot[2]                           # the view direction (+z of view space)
    kd = material_row[MAT_DIFFUSE:MAT_DIFFUSE + 3]
    ka = material_row[MAT_AMBIENT:MAT_AMBIENT + 3]
    ks = material_row[MAT_SPECULAR:MAT_SPECULAR + 3]
    shininess = material_row[MAT_SHININESS]
    d = np.broadcast_to(ambient * ka, n.shape).copy()
    s = np.zeros_like(n)
    for light in dirlights:
        l, c = light[:3], light[3:]
        ndl = n @ l
        lit = ndl > 0.0
        d += np.maximum(ndl, 0.0)[..., None] * (c * kd)
        if ks.max() > 0.0:
            r = 2.0 * ndl[..., None] * n - l
            rdv = np.maximum(r @ v, 0.0)
            s += np.where(lit, rdv ** shininess, 0.0)[..., None] * (c * ks)
    return d.astype(np.float32), s.astype(np.float32)
