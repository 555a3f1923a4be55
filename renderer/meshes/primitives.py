"""Built-in primitives: the ``PRIMITIVES`` registry a scene's ``primitive:`` names.

``PRIMITIVES`` maps a primitive type name to a ``PrimitiveSpec`` (builder, parameters,
one-line description); ``build_primitive`` fills in defaults and checks parameters.
Builders are vectorised, give analytic unit normals, outward counter-clockwise
winding, documented UVs (u around, v up, seams duplicated) and closed shapes are
watertight in positions: vertices on a seam are computed from the same angle, so they
are bit-identical. Each builder's docstring gives its parameters and UV layout.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..kinds import PRIMITIVE_TYPES
from ..params import Param
from . import Mesh, _unitize


@dataclass(frozen=True)
class PrimitiveSpec:
    """A built-in primitive: its builder, parameters and a one-line description.

    Attributes
    ----------
    build : Callable[..., Mesh]
        Called with every parameter as a keyword argument.
    params : dict[str, Param]
    doc : str
    """

    build: Callable[..., Mesh]
    params: dict
    doc: str
    #: The triangles it will have for given parameters, known before building it (so
    #: that a tessellation too large for memory is refused, not attempted).
    triangles: Callable[..., int] = lambda **params: 12


def _grid_faces(rows, columns):
    """Triangles of a (rows + 1) x (columns + 1) vertex grid, row-major.

    Vertex (i, j) is index i * (columns + 1) + j, with j along u and i along v. Every
    cell (i, j) gives (a, b, c) and (a, c, d) with a = (i, j), b = (i, j + 1),
    c = (i + 1, j + 1), d = (i + 1, j): counter-clockwise in the (u, v) plane.

    Parameters
    ----------
    rows, columns : int

    Returns
    -------
    (2 * rows * columns, 3) int64
        Cell after cell, row after row.
    """
    i, j = np.meshgrid(np.arange(rows), np.arange(columns), indexing="ij")
    a = (i * (columns + 1) + j).ravel()
    b, c, d = a + 1, a + columns + 2, a + columns + 1
    return np.stack((a, b, c, a, c, d), axis=1).reshape(-1, 3)


def _around(segments):
    """Sines and cosines of the angle phi = 2 pi u - pi, u = j / segments.

    Column ``segments`` repeats column 0 bit for bit (the angle is taken from
    j mod segments), so a seam closes exactly.

    Parameters
    ----------
    segments : int

    Returns
    -------
    u : (segments + 1,) float64
        j / segments.
    sin, cos : (segments + 1,) float64
        Of phi, where phi = 0 (u = 0.5) faces +Z and u grows toward +X there.
    """
    j = np.arange(segments + 1)
    phi = 2.0 * np.pi * (j % segments) / segments - np.pi
    return j / segments, np.sin(phi), np.cos(phi)


def _finish(name, positions, normals, uvs, faces):
    """Make a primitive's Mesh, dropping vertices no face uses.

    Adding 0.0 turns -0.0 into 0.0, so positions that are equal are also bit-identical.

    Parameters
    ----------
    name : str
    positions, normals : (V, 3) float64
    uvs : (V, 2) float64
    faces : (F, 3) int

    Returns
    -------
    Mesh
    """
    used = np.zeros(len(positions), dtype=bool)
    used[faces.ravel()] = True
    remap = np.cumsum(used) - 1
    return Mesh(
        positions=np.ascontiguousarray(positions[used], dtype=np.float64) + 0.0,
        normals=np.ascontiguousarray(normals[used], dtype=np.float64) + 0.0,
        uvs=np.ascontiguousarray(uvs[used], dtype=np.float64),
        faces=remap[faces].astype(np.int32),
        name=name,
    )


def build_cube(size=1.0):
    """An axis-aligned cube centred on the origin, hard-edged: 24 vertices, 12 triangles.

    Parameters
    ----------
    size : float
        Edge length.

    Returns
    -------
    Mesh
        Each face has its own 4 vertices with the face's normal, and UVs covering
        [0, 1]^2, seen from outside with u to the right and v up: on the four side
        faces "up" is +Y; on the top (+Y) face u runs along +X and v along -Z; on the
        bottom (-Y) face u runs along +X and v along +Z.
    """
    return _box("cube", (size, size, size))


def build_box(size=(1.0, 1.0, 1.0)):
    """An axis-aligned box centred on the origin, hard-edged: 24 vertices, 12 triangles.

    Parameters
    ----------
    size : (3,) float
        Edge lengths along x, y and z.

    Returns
    -------
    Mesh
        UVs as ``build_cube``: every face covers [0, 1]^2.
    """
    return _box("box", size)


def _box(name, size):
    half = np.asarray(size, dtype=np.float64).reshape(3) / 2.0
    # normal, u axis, v axis with u x v = normal (counter-clockwise from outside).
    frames = np.array(
        [
            [(1, 0, 0), (0, 0, -1), (0, 1, 0)],
            [(-1, 0, 0), (0, 0, 1), (0, 1, 0)],
            [(0, 1, 0), (1, 0, 0), (0, 0, -1)],
            [(0, -1, 0), (1, 0, 0), (0, 0, 1)],
            [(0, 0, 1), (1, 0, 0), (0, 1, 0)],
            [(0, 0, -1), (-1, 0, 0), (0, 1, 0)],
        ],
        dtype=np.float64,
    )
    square = np.array([(0, 0), (1, 0), (1, 1), (0, 1)], dtype=np.float64)
    n, tu, tv = frames[:, None, 0], frames[:, None, 1], frames[:, None, 2]
    su = (2.0 * square[:, 0] - 1.0)[None, :, None]
    sv = (2.0 * square[:, 1] - 1.0)[None, :, None]
    positions = ((n + su * tu + sv * tv) * half).reshape(-1, 3)
    normals = np.repeat(frames[:, 0], 4, axis=0)
    uvs = np.tile(square, (6, 1))
    base = 4 * np.arange(6)[:, None]
    faces = (base[:, None, :] + np.array([[0, 1, 2], [0, 2, 3]])[None]).reshape(-1, 3)
    return _finish(name, positions, normals, uvs, faces)


def build_sphere(radius=1.0, segments=32, rings=16):
    """A UV sphere centred on the origin, poles on the y axis.

    Parameters
    ----------
    radius : float
    segments : int
        Divisions around the y axis (>= 3).
    rings : int
        Divisions from pole to pole (>= 2).

    Returns
    -------
    Mesh
        u = longitude / (2 pi) runs around the y axis: u = 0 and u = 1 at -Z (the seam,
        whose vertices are duplicated), 0.25 at -X, 0.5 at +Z, 0.75 at +X, so u grows
        to the right seen from outside. v = 0 at the south pole (-Y), 1 at the north
        pole, linear in latitude. Pole vertices are one per segment with u at the
        middle of the segment. Normals are the exact radial directions.
        2 * segments * (rings - 1) triangles.
    """
    segments, rings = int(segments), int(rings)
    u, sin_phi, cos_phi = _around(segments)
    i = np.arange(rings + 1)
    theta = np.pi * i / rings
    ring = np.sin(theta)
    ring[[0, -1]] = 0.0
    height = -np.cos(theta)
    height[[0, -1]] = (-1.0, 1.0)
    directions = np.stack(
        (
            ring[:, None] * sin_phi[None, :],
            np.broadcast_to(height[:, None], (rings + 1, segments + 1)),
            ring[:, None] * cos_phi[None, :],
        ),
        axis=-1,
    ).reshape(-1, 3)
    uu = np.broadcast_to(u[None, :], (rings + 1, segments + 1)).copy()
    # The south pole's vertex j serves cell j, the north pole's vertex j cell j - 1.
    uu[0] = (np.arange(segments + 1) + 0.5) / segments
    uu[-1] = (np.arange(segments + 1) - 0.5) / segments
    vv = np.broadcast_to((i / rings)[:, None], (rings + 1, segments + 1))
    uvs = np.stack((uu, vv), axis=-1).reshape(-1, 2)
    positions = radius * directions
    # Cells touching a pole keep only their triangle that is not folded onto the pole:
    # (a, c, d) in the bottom row, (a, b, c) in the top row.
    faces = _grid_faces(rings, segments).reshape(rings, segments, 2, 3)
    faces = np.concatenate((faces[0, :, 1], faces[1:-1].reshape(-1, 3), faces[-1, :, 0]))
    return _finish("sphere", positions, directions, uvs, faces)


def build_plane(size=1.0, subdivisions=1):
    """A square in the XZ plane centred on the origin, facing +Y.

    Parameters
    ----------
    size : float
        Edge length.
    subdivisions : int
        Cells along each edge (>= 1).

    Returns
    -------
    Mesh
        u runs along +X and v along -Z, both over [0, 1], so seen from above with -Z
        up, u is to the right and v up. Normals are (0, 1, 0).
        2 * subdivisions^2 triangles.
    """
    n = int(subdivisions)
    t = np.arange(n + 1) / n
    v, u = np.meshgrid(t, t, indexing="ij")
    positions = np.stack(
        ((u - 0.5) * size, np.zeros_like(u), (0.5 - v) * size), axis=-1
    ).reshape(-1, 3)
    normals = np.tile([0.0, 1.0, 0.0], (len(positions), 1))
    uvs = np.stack((u, v), axis=-1).reshape(-1, 2)
    return _finish("plane", positions, normals, uvs, _grid_faces(n, n))


def build_cylinder(radius=1.0, height=2.0, segments=32):
    """A capped cylinder centred on the origin, axis along y.

    Parameters
    ----------
    radius : float
    height : float
        Extent along y (from -height / 2 to height / 2).
    segments : int
        Divisions around the axis (>= 3).

    Returns
    -------
    Mesh
        Side: u around as on the sphere (seam at -Z, duplicated; 0.5 at +Z), v = 0 at
        the bottom and 1 at the top, radial normals. Caps have their own vertices
        (hard edges) with normals (0, +-1, 0) and planar UVs in the disc inscribed in
        [0, 1]^2, seen from outside: top u = 0.5 + x / (2 r), v = 0.5 - z / (2 r);
        bottom u = 0.5 + x / (2 r), v = 0.5 + z / (2 r). 4 * segments triangles.
    """
    segments = int(segments)
    u, s, c = _around(segments)
    half = height / 2.0
    zero = np.zeros_like(s)
    ring = np.stack((radius * s, zero, radius * c), axis=1)  # (segments + 1, 3)
    bottom, top = ring + (0.0, -half, 0.0), ring + (0.0, half, 0.0)
    # Side: row 0 at the bottom, row 1 at the top.
    positions = [bottom, top]
    normals = [np.stack((s, zero, c), axis=1)] * 2
    uvs = [np.stack((u, zero), axis=1), np.stack((u, zero + 1.0), axis=1)]
    faces = [_grid_faces(1, segments)]
    count = 2 * (segments + 1)
    # Caps: a centre and the same ring positions (so they are bit-identical), with
    # their own normals; fans counter-clockwise seen from outside.
    j = np.arange(segments)
    centre = np.zeros(segments, dtype=np.int64)
    for cap, sign in ((top, 1.0), (bottom, -1.0)):
        positions.append(np.concatenate(([[0.0, sign * half, 0.0]], cap[:segments])))
        normals.append(np.tile([0.0, sign, 0.0], (segments + 1, 1)))
        disc = np.stack((0.5 + s[:segments] / 2.0, 0.5 - sign * c[:segments] / 2.0), axis=1)
        uvs.append(np.concatenate(([[0.5, 0.5]], disc)))
        here, after = j + 1, (j + 1) % segments + 1
        fan = (centre, here, after) if sign > 0 else (centre, after, here)
        faces.append(np.stack(fan, axis=1) + count)
        count += segments + 1
    return _finish(
        "cylinder",
        np.concatenate(positions),
        np.concatenate(normals),
        np.concatenate(uvs),
        np.concatenate(faces),
    )


def build_torus(major_radius=1.0, minor_radius=0.25, segments=48, rings=24):
    """A torus centred on the origin, lying in the XZ plane (axis along y).

    Parameters
    ----------
    major_radius : float
        From the centre to the middle of the tube.
    minor_radius : float
        Of the tube.
    segments : int
        Divisions around the y axis (>= 3).
    rings : int
        Divisions around the tube (>= 3).

    Returns
    -------
    Mesh
        u around the y axis as on the sphere (seam at -Z; 0.5 at +Z); v around the
        tube, 0 (and 1, the seam) at the outer equator, 0.25 on top, 0.5 on the inner
        equator, 0.75 underneath. Both seams have duplicated vertices. Normals are the
        exact tube directions. 2 * segments * rings triangles.
    """
    segments, rings = int(segments), int(rings)
    u, s, c = _around(segments)
    k = np.arange(rings + 1)
    psi = 2.0 * np.pi * (k % rings) / rings
    sp, cp = np.sin(psi)[:, None], np.cos(psi)[:, None]
    normals = np.stack(
        (cp * s[None, :], np.broadcast_to(sp, (rings + 1, segments + 1)), cp * c[None, :]),
        axis=-1,
    )
    reach = major_radius + minor_radius * cp
    shape = (rings + 1, segments + 1)
    positions = np.stack(
        (reach * s[None, :], np.broadcast_to(minor_radius * sp, shape), reach * c[None, :]),
        axis=-1,
    )
    uu, vv = np.meshgrid(u, k / rings)
    uvs = np.stack((uu, vv), axis=-1)
    return _finish(
        "torus",
        positions.reshape(-1, 3),
        normals.reshape(-1, 3),
        uvs.reshape(-1, 2),
        _grid_faces(rings, segments),
    )


def build_torus_knot(
    p=2, q=3, radius=1.0, tube_radius=0.3, segments=256, tube_segments=16
):
    """A tube around a (p, q) torus knot, centred on the origin, axis along y.

    The centre line is C(t) = (rho sin(p t), radius sin(q t) / 2, rho cos(p t)) with
    rho = radius (2 + cos(q t)) / 2, t in [0, 2 pi): it lies on a torus of major radius
    ``radius`` and minor radius ``radius / 2`` (the curve of three.js's
    TorusKnotGeometry, about y instead of z), winding p times around the y axis and q
    times through the hole; p and q coprime give a knot (otherwise the curve is traced
    more than once). Each tube ring is spanned by N (the horizontal outward direction
    made normal to the unit tangent T) and B = T x N.

    Parameters
    ----------
    p, q : int
    radius : float
        Major radius of the torus the centre line lies on; the centre line reaches
        from radius / 2 to 3 radius / 2 from the y axis.
    tube_radius : float
        For p, q = 2, 3 the strands pass 0.83 radius apart, so the tube does not cut
        itself below about 0.4 radius.
    segments : int
        Divisions along the knot (>= 3).
    tube_segments : int
        Divisions around the tube (>= 3).

    Returns
    -------
    Mesh
        u = t / (2 pi) along the knot, v around the tube (0 on the N side, 0.25 on the
        -B side); both seams have duplicated vertices. Normals are the exact tube
        directions (P - C) / tube_radius. 2 * segments * tube_segments triangles
        (segments=2000, tube_segments=26: 104,000).
    """
    p, q = int(p), int(q)
    segments, tube_segments = int(segments), int(tube_segments)
    j = np.arange(segments + 1)
    t = 2.0 * np.pi * (j % segments) / segments
    sp, cp, sq, cq = np.sin(p * t), np.cos(p * t), np.sin(q * t), np.cos(q * t)
    rho = radius * (2.0 + cq) / 2.0
    centre = np.stack((rho * sp, radius * sq / 2.0, rho * cp), axis=1)
    d_rho = -radius * q * sq / 2.0
    tangent = np.stack(
        (d_rho * sp + rho * p * cp, radius * q * cq / 2.0, d_rho * cp - rho * p * sp),
        axis=1,
    )
    tangent = _unitize(tangent)
    outward = np.stack((sp, np.zeros_like(sp), cp), axis=1)
    normal = _unitize(outward - (outward * tangent).sum(axis=1, keepdims=True) * tangent)
    binormal = np.cross(tangent, normal)
    k = np.arange(tube_segments + 1)
    psi = 2.0 * np.pi * (k % tube_segments) / tube_segments
    cs, sn = np.cos(psi)[:, None, None], np.sin(psi)[:, None, None]
    directions = cs * normal[None] - sn * binormal[None]  # (tube + 1, segments + 1, 3)
    positions = centre[None] + tube_radius * directions
    uu, vv = np.meshgrid(j / segments, k / tube_segments)
    uvs = np.stack((uu, vv), axis=-1)
    return _finish(
        "torus_knot",
        positions.reshape(-1, 3),
        _unitize(directions.reshape(-1, 3)),
        uvs.reshape(-1, 2),
        _grid_faces(tube_segments, segments),
    )


_SIZE = Param(1.0, "float", 0.0)
_COUNT_MAX = 4096

#: The built-in primitives a scene can name (``primitive: {type: sphere, ...}``).
PRIMITIVES = {
    "cube": PrimitiveSpec(
        build_cube,
        {"size": _SIZE},
        "axis-aligned cube centred on the origin, hard edges, each face mapped to [0, 1]^2",
    ),
    "box": PrimitiveSpec(
        build_box,
        {"size": Param((1.0, 1.0, 1.0), "vec3", 0.0)},
        "axis-aligned box with edge lengths [x, y, z], UV-mapped like the cube",
    ),
    "sphere": PrimitiveSpec(
        build_sphere,
        {
            "radius": _SIZE,
            "segments": Param(32, "int", 3, _COUNT_MAX),
            "rings": Param(16, "int", 2, _COUNT_MAX),
        },
        "UV sphere, poles on the y axis, u around (seam at -Z), v from south to north",
        lambda segments, rings, **_: 2 * segments * rings,
    ),
    "plane": PrimitiveSpec(
        build_plane,
        {"size": _SIZE, "subdivisions": Param(1, "int", 1, _COUNT_MAX)},
        "square in the XZ plane facing +Y, u along +X, v along -Z",
        lambda subdivisions, **_: 2 * subdivisions ** 2,
    ),
    "cylinder": PrimitiveSpec(
        build_cylinder,
        {
            "radius": _SIZE,
            "height": Param(2.0, "float", 0.0),
            "segments": Param(32, "int", 3, 65536),
        },
        "capped cylinder along y with hard-edged caps, u around, v up the side",
        lambda segments, **_: 4 * segments,
    ),
    "torus": PrimitiveSpec(
        build_torus,
        {
            "major_radius": _SIZE,
            "minor_radius": Param(0.25, "float", 0.0),
            "segments": Param(48, "int", 3, _COUNT_MAX),
            "rings": Param(24, "int", 3, _COUNT_MAX),
        },
        "torus in the XZ plane, u around the y axis, v around the tube",
        lambda segments, rings, **_: 2 * segments * rings,
    ),
    "torus_knot": PrimitiveSpec(
        build_torus_knot,
        {
            "p": Param(2, "int", 1, 64),
            "q": Param(3, "int", 1, 64),
            "radius": _SIZE,
            "tube_radius": Param(0.3, "float", 0.0),
            "segments": Param(256, "int", 3, 100_000),
            "tube_segments": Param(16, "int", 3, 1024),
        },
        "tube around a (p, q) torus knot, u along the knot, v around the tube",
        lambda segments, tube_segments, **_: 2 * segments * tube_segments,
    ),
}
# The registry of names is renderer.kinds.PRIMITIVE_TYPES: the same names, in order.
assert tuple(PRIMITIVES) == PRIMITIVE_TYPES


def build_primitive(kind, **params):
    """Build a built-in primitive, filling in defaults and checking parameters.

    Parameters
    ----------
    kind : str
        A key of ``PRIMITIVES``.
    **params
        Parameter values; missing ones take their defaults.

    Returns
    -------
    Mesh

    Raises
    ------
    ValueError
        An unknown primitive or parameter, a value of the wrong kind or out of
        bounds; the message names the parameter (``segments: must be >= 3, got 2``),
        for the caller to prefix with where it stands.
    """
    if kind not in PRIMITIVES:
        raise ValueError(f"unknown primitive {kind!r}; one of {', '.join(PRIMITIVES)}")
    spec = PRIMITIVES[kind]
    values = {}
    for key, value in params.items():
        if key not in spec.params:
            known = ", ".join(spec.params)
            raise ValueError(f"{key}: unknown parameter of {kind}; one of {known}")
    for key, param in spec.params.items():
        values[key] = _check_param(key, params.get(key, param.default), param)
    return spec.build(**values)


def _check_param(key, value, param):
    """A parameter value converted to its kind, or ValueError naming ``key``."""
    if param.kind == "vec3":
        try:
            items = [float(x) for x in value]
        except TypeError:
            items = None
        if items is None or len(items) != 3 or isinstance(value, (str, bytes)):
            raise ValueError(f"{key}: must be a list of 3 numbers, got {value!r}")
        for item in items:
            _check_bounds(key, item, param)
        return tuple(items)
    numeric = isinstance(value, (int, float, np.integer, np.floating))
    if isinstance(value, bool) or not numeric:
        raise ValueError(f"{key}: must be a number, got {value!r}")
    if param.kind == "int":
        if float(value) != int(value):
            raise ValueError(f"{key}: must be a whole number, got {value!r}")
        value = int(value)
    else:
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"{key}: must be finite, got {value!r}")
    _check_bounds(key, value, param)
    return value


def _check_bounds(key, value, param):
    if not math.isfinite(value):
        raise ValueError(f"{key}: must be finite, got {value!r}")
    if param.min is not None and value < param.min:
        raise ValueError(f"{key}: must be >= {param.min}, got {value!r}")
    if param.max is not None and value > param.max:
        raise ValueError(f"{key}: must be <= {param.max}, got {value!r}")
