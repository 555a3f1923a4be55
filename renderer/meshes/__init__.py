"""Triangle meshes: the ``Mesh`` every loader and builder returns, vertex normals, and
``load_mesh``, which reads a mesh file chosen by its extension.

A ``Mesh`` is indexed per corner: every distinct (position, uv, normal) combination of
the source is one vertex, so UV seams and hard edges survive.

The package is split by concern; every name below is importable from
``renderer.meshes``:

- this module: ``Mesh``, ``face_normals``, ``smooth_normals`` (area-weighted, shared by
  all vertices at one position) and ``load_mesh``;
- ``renderer.meshes.obj``: ``load_obj`` and ``write_obj``, Wavefront OBJ through the
  project's own vectorised parser (its docstring says why trimesh is not used there);
- ``renderer.meshes.primitives``: ``PRIMITIVES``, ``PrimitiveSpec``, ``Param``,
  ``build_primitive`` and the ``build_*`` builders.

Importing the package is cheap (numpy only): trimesh is imported by ``load_mesh`` when
it first reads a file that is not OBJ.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import MeshError


@dataclass
class Mesh:
    """An indexed triangle mesh.

    positions : (V, 3) float64   object-space vertex positions
    normals   : (V, 3) float64   unit vertex normals (the file's own or smooth ones)
    uvs       : (V, 2) float64 or None   texture coordinates (u right, v up)
    faces     : (F, 3) int32     counter-clockwise (front) vertex indices
    name      : str              file name or primitive name, for messages
    """

    positions: np.ndarray
    normals: np.ndarray
    uvs: object
    faces: np.ndarray
    name: str = ""


# --------------------------------------------------------------------------------------
# Vector helpers
# --------------------------------------------------------------------------------------


def _unitize(vectors):
    """Scale rows to unit length; rows of zeros stay zero.

    Parameters
    ----------
    vectors : (N, 3) float64

    Returns
    -------
    (N, 3) float64
        Unit rows, computed after dividing by the largest component so that very
        small or very large vectors neither underflow nor overflow.
    """
    vectors = np.asarray(vectors, dtype=np.float64)
    scale = np.abs(vectors).max(axis=1, initial=0.0)
    nonzero = scale > 0.0
    out = np.zeros_like(vectors)
    scaled = vectors[nonzero] / scale[nonzero, None]
    out[nonzero] = scaled / np.sqrt((scaled * scaled).sum(axis=1))[:, None]
    return out


def _position_groups(positions):
    """Group vertices whose positions are equal (0.0 and -0.0 count as equal).

    Parameters
    ----------
    positions : (V, 3) float64

    Returns
    -------
    group : (V,) int64
        Group index of each vertex, in 0..G-1.
    count : int
        G, the number of distinct positions.
    """
    count = len(positions)
    if count == 0:
        return np.zeros(0, dtype=np.int64), 0
    order = np.lexsort((positions[:, 2], positions[:, 1], positions[:, 0]))
    ranked = positions[order]
    starts = np.empty(count, dtype=bool)
    starts[0] = True
    starts[1:] = np.any(ranked[1:] != ranked[:-1], axis=1)
    group = np.empty(count, dtype=np.int64)
    group[order] = np.cumsum(starts) - 1
    return group, int(starts.sum())


def face_normals(positions, faces):
    """Unnormalised face normals: the cross product of two edges.

    Parameters
    ----------
    positions : (V, 3) float64
    faces : (F, 3) int

    Returns
    -------
    (F, 3) float64
        (p1 - p0) x (p2 - p0); its length is twice the triangle's area and it points to
        the side from which the corners run counter-clockwise.
    """
    p = np.asarray(positions, dtype=np.float64)
    f = np.asarray(faces)
    p0, p1, p2 = p[f[:, 0]], p[f[:, 1]], p[f[:, 2]]
    return np.cross(p1 - p0, p2 - p0)


def smooth_normals(positions, faces):
    """Area-weighted smooth vertex normals, shared by all vertices at one position.

    Each triangle adds its unnormalised normal (twice its area times its unit normal)
    to every distinct position it touches; all vertices at one position (equal
    coordinates, so across UV seams and hard edges of the indexing) get the same
    normalised sum.

    Parameters
    ----------
    positions : (V, 3) float64
    faces : (F, 3) int
        Counter-clockwise (front) vertex indices.

    Returns
    -------
    (V, 3) float64
        Unit normals; (0, 0, 0) for a vertex whose faces all have zero area (or that no
        face uses). The renderer treats such normals as absent.
    """
    positions = np.asarray(positions, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    group, count = _position_groups(positions)
    if count == 0:
        return np.zeros((0, 3))
    weighted = face_normals(positions, faces)
    corner_group = group[faces].ravel()
    summed = np.empty((count, 3))
    for axis in range(3):
        summed[:, axis] = np.bincount(
            corner_group, weights=np.repeat(weighted[:, axis], 3), minlength=count
        )
    return _unitize(summed)[group]


# --------------------------------------------------------------------------------------
# Loading by extension
# --------------------------------------------------------------------------------------

#: Extensions (without the dot) that ``load_mesh`` hands to trimesh, in the order error
#: messages list them; each is used only when the installed trimesh reads it. trimesh's
#: other formats are left out: ``xyz`` is a point cloud, ``stl_ascii`` is not an
#: extension, archives and DXF are not triangle meshes.
_TRIMESH_FORMATS = ("ply", "stl", "off", "glb", "gltf")


def load_mesh(path):
    """Load a triangle mesh file, chosen by its extension (case-insensitive).

    The scene format's ``mesh:`` is Wavefront OBJ; the other formats are this
    renderer's extension of it.

    ``.obj`` goes to ``load_obj``. ``.ply``, ``.stl``, ``.off``, ``.glb`` and ``.gltf``
    (those the installed trimesh reads) go through ``trimesh.load(path,
    process=False)``, imported here on first use:

    - Positions are kept exactly (STL's float32 widened) and faces as trimesh gives
      them (polygons are triangulated by trimesh; STL has three vertices per triangle).
      Vertices no face uses are kept too, with zero normals unless the file gives some.
    - PLY is read with ``fix_texture=False``: with it trimesh re-indexes the vertices of
      a file with texture coordinates and loses the file's normals. Only when the
      faces carry their own UVs (a ``texcoord`` list) is the file read again with
      vertices split at UV seams (unused ones dropped), and the file's normals are
      carried over corner by corner.
    - A Scene (glTF) is concatenated in the scene's order, trimesh's
      ``scene.graph.nodes_geometry`` (the order of ``scene.dump()``, trimesh's own
      traversal, not necessarily the file's node order), each geometry moved by its
      node's transform (trimesh also reverses the winding of mirroring transforms);
      geometry without faces (points, lines) is skipped.
    - UVs are ``visual.uv`` where present; parts without them get (0, 0) when others
      have them, and with none at all ``uvs`` is None.
    - Normals are the file's own vertex normals where the file defines them (PLY
      ``nx ny nz``, glTF ``NORMAL``), normalised; elsewhere (STL's face normals are
      not vertex normals, OFF has none) and for zero-length ones, ``smooth_normals`` of
      the whole mesh. "From the file" is told by trimesh keeping loaded normals in the
      mesh's cache: ``"vertex_normals" in mesh._cache`` right after loading (with
      ``process=False`` nothing computes them during the load; trimesh's own PLY
      exporter makes the same test). That is a private attribute, so tests cover PLY
      and glTF with and without normals: should trimesh change it, they fail rather
      than normals going silently wrong.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    Mesh
        positions (V, 3) float64, normals (V, 3) float64 unit (or zero, see above),
        uvs (V, 2) float64 or None, faces (F, 3) int32; ``name`` is the file name.

    Raises
    ------
    MeshError
        One line naming the file: ``x.xyz: unknown mesh format '.xyz' (known: .obj,
        .ply, ...)``, ``x.stl: cannot read: No such file or directory``, trimesh's own
        failure message (``x.ply: cannot read .ply file: Not a ply file!``),
        ``x.stl: no faces``, ``x.ply: vertex 3 is not finite`` (counted from 1; in a
        Scene prefixed by the geometry, ``geometry 'wheel': vertex 3 ...``), a normal
        or texture coordinate that is not finite, a face index out of range. OBJ
        files raise what ``load_obj`` raises.
    """
    path = Path(path)
    label = path.name
    ext = path.suffix.lower()
    _check_file(path, label)
    if ext == ".obj":
        # Looked up in this module at call time, so patching ``meshes.load_obj`` works.
        return load_obj(path)
    formats = _trimesh_formats()
    if ext[1:] not in formats:
        if ext[1:] in _TRIMESH_FORMATS and not formats:
            raise MeshError(f"{label}: reading {ext} files needs trimesh (not installed)")
        known = ", ".join(f".{e}" for e in ("obj",) + formats)
        what = f" {ext!r}" if ext else ": no file extension"
        raise MeshError(f"{label}: unknown mesh format{what} (known: {known})")
    try:
        with path.open("rb"):
            pass
    except OSError as exc:
        raise MeshError(f"{label}: cannot read: {exc.strerror or exc}") from None
    return _from_trimesh(path, label, ext)


#: Memory a mesh file takes to read, per byte of the file (about 16 measured on the
#: Stanford bunny's OBJ: the parse, the arrays, the corner table), doubled for margin.
READ_BYTES_PER_FILE_BYTE = 32


def _check_file(path, label):
    """A mesh file must be a regular file whose reading fits in the memory available."""
    import stat

    from ..images import format_bytes, memory_shortfall

    try:
        info = path.stat()
    except OSError:
        return   # the reader says what is wrong with it
    if stat.S_ISDIR(info.st_mode):
        return   # the reader says so
    if not stat.S_ISREG(info.st_mode):   # a device or a pipe would block or never end
        raise MeshError(f"{label}: not a regular file")
    short = memory_shortfall(info.st_size * READ_BYTES_PER_FILE_BYTE)
    if short:
        raise MeshError(f"{label}: reading this {format_bytes(info.st_size)} file {short}")


def _trimesh_formats():
    """The ``_TRIMESH_FORMATS`` the installed trimesh reads; () without trimesh."""
    try:
        from trimesh.exchange.load import mesh_formats
    except ImportError:
        return ()
    readable = mesh_formats()
    return tuple(e for e in _TRIMESH_FORMATS if e in readable)


def _from_trimesh(path, label, ext):
    """Read ``path`` with trimesh and convert it as ``load_mesh`` describes."""
    import trimesh

    parts = None
    if ext == ".ply":
        # With texture coordinates, trimesh's PLY reader re-indexes the vertices unless
        # fix_texture=False; the file's normals, set before that, are then dropped (or,
        # when the count happens to match, attached to the wrong vertices). So keep the
        # file's vertices, unless the faces carry their own UVs: then vertices must be
        # split at UV seams, and the file's normals are carried over corner by corner.
        loaded = _trimesh_load(trimesh, path, label, ext, fix_texture=False)
        if isinstance(loaded, trimesh.Trimesh) and _ply_corner_uvs(path):
            split = _trimesh_load(trimesh, path, label, ext, fix_texture=True)
            if isinstance(split, trimesh.Trimesh):
                carried = None
                if "vertex_normals" in loaded._cache:
                    carried = _carry_normals(loaded, split)
                parts = [("", split, carried)]
    else:
        loaded = _trimesh_load(trimesh, path, label, ext)
    if parts is None:
        parts = _trimesh_parts(trimesh, loaded)
    parts = [part for part in parts if len(part[1].faces)]
    if not parts:
        raise MeshError(f"{label}: no faces")
    return _concatenate(label, parts)


def _concatenate(label, parts):
    """One Mesh from the ``_trimesh_parts``, checked, in their order.

    Normals missing from the file (and zero-length ones) are ``smooth_normals`` of the
    whole mesh, as in ``load_obj``.
    """
    positions, normals, uvs, faces = [], [], [], []
    offset = 0
    for where, part, file_normals in parts:
        p = np.array(part.vertices, dtype=np.float64).reshape(-1, 3)
        f = np.array(part.faces, dtype=np.int64).reshape(-1, 3)
        _check_finite(label, where, "vertex", p)
        wrong = (f < 0) | (f >= len(p))
        if wrong.any():
            face, corner = np.argwhere(wrong)[0]
            raise MeshError(
                f"{label}: {where}face {face + 1}: vertex index {f[face, corner]} is out "
                f"of range (the file has {len(p)} vertices)"
            )
        n = np.zeros_like(p)
        if file_normals is not None:
            n = np.array(file_normals, dtype=np.float64).reshape(-1, 3)
            _check_finite(label, where, "normal", n)
            n = _unitize(n)
        uv = getattr(part.visual, "uv", None)
        if uv is not None:
            uv = np.array(uv, dtype=np.float64)
            if uv.shape != (len(p), 2):
                uv = None
            else:
                _check_finite(label, where, "texture coordinate", uv)
        positions.append(p)
        normals.append(n)
        uvs.append(uv)
        faces.append(f + offset)
        offset += len(p)
    if offset >= 2**31:
        raise MeshError(f"{label}: too many vertices ({offset})")

    mesh_positions = np.concatenate(positions)
    mesh_faces = np.concatenate(faces).astype(np.int32)
    mesh_normals = np.concatenate(normals)
    missing = ~mesh_normals.any(axis=1)
    if missing.any():
        mesh_normals[missing] = smooth_normals(mesh_positions, mesh_faces)[missing]
    mesh_uvs = None
    if any(uv is not None for uv in uvs):
        mesh_uvs = np.concatenate(
            [np.zeros((len(p), 2)) if uv is None else uv for p, uv in zip(positions, uvs)]
        )
    return Mesh(
        positions=mesh_positions,
        normals=mesh_normals,
        uvs=mesh_uvs,
        faces=mesh_faces,
        name=label,
    )


def _trimesh_load(trimesh, path, label, ext, **options):
    """``trimesh.load(path, process=False)``; its failure as a one-line MeshError."""
    try:
        return trimesh.load(str(path), file_type=ext[1:], process=False, **options)
    except Exception as exc:  # a third-party parser on a broken file raises anything
        raise MeshError(f"{label}: cannot read {ext} file: {_describe(exc)}") from None


def _trimesh_parts(trimesh, loaded):
    """The triangle meshes of what trimesh loaded, each with the file's normals.

    Returns
    -------
    list of (where, trimesh.Trimesh, (V, 3) array or None)
        ``where`` prefixes messages (the geometry's name in a Scene, else empty); the
        normals are None where the file defines none. A Scene's geometry comes in
        ``graph.nodes_geometry`` order, moved by its node's transform; anything that
        is not a Trimesh (points, lines) is left out.
    """
    if isinstance(loaded, trimesh.Trimesh):
        from_file = "vertex_normals" in loaded._cache
        return [("", loaded, loaded.vertex_normals if from_file else None)]
    if not isinstance(loaded, trimesh.Scene):
        return []
    parts = []
    for node in loaded.graph.nodes_geometry:
        transform, geometry_name = loaded.graph[node]
        geometry = loaded.geometry[geometry_name]
        if isinstance(geometry, trimesh.Trimesh):
            from_file = "vertex_normals" in geometry._cache
            # include_cache keeps the file's normals, which apply_transform then turns
            # with the geometry; scene.dump() copies the geometry without them.
            moved = geometry.copy(include_cache=True).apply_transform(transform)
            normals = moved.vertex_normals if from_file else None
            parts.append((f"geometry {geometry_name!r}: ", moved, normals))
    return parts


def _ply_corner_uvs(path):
    """Whether a PLY file's faces carry texture coordinates of their own (``texcoord``).

    Reads the header only; False for anything that is not a PLY header.
    """
    try:
        with path.open("rb") as file:
            header = file.read(1 << 16)
    except OSError:
        return False
    element = None
    for line in header.split(b"end_header")[0].splitlines():
        words = line.split()
        if len(words) >= 2 and words[0] == b"element":
            element = words[1]
        elif len(words) >= 3 and words[0] == b"property" and element == b"face":
            if words[-1] == b"texcoord":
                return True
    return False


def _carry_normals(plain, split):
    """The file's vertex normals moved onto a PLY's vertices split at UV seams.

    ``plain`` is the file read with its own vertices (and normals), ``split`` the same
    file with vertices split at UV seams; their faces correspond corner by corner.
    Returns None, for smooth normals instead, unless every corner of ``split`` has
    the position of the same corner of ``plain`` and every split vertex comes from
    one file vertex.
    """
    old = np.asarray(plain.faces, dtype=np.int64).reshape(-1)
    new = np.asarray(split.faces, dtype=np.int64).reshape(-1)
    count = len(plain.vertices)
    if len(old) != len(new) or not len(old) or old.min() < 0 or old.max() >= count:
        return None
    if not np.array_equal(plain.vertices[old], split.vertices[new]):
        return None
    file_normals = np.asarray(plain.vertex_normals, dtype=np.float64)
    normals = np.zeros((len(split.vertices), 3))
    normals[new] = file_normals[old]
    if not np.array_equal(normals[new], file_normals[old]):
        return None
    return normals


def _check_finite(label, where, noun, values):
    """MeshError naming the first row (counted from 1) with a NaN or infinite value."""
    finite = np.isfinite(values).all(axis=1)
    if not finite.all():
        row = int(np.argmin(finite))
        raise MeshError(f"{label}: {where}{noun} {row + 1} is not finite")


def _describe(exc):
    """An exception as one line of at most 200 characters.

    A ``ValueError`` is the parser telling what is wrong, so its message stands alone;
    other types (KeyError, IndexError, struct.error...) are named, as their message
    alone (a key, a number) would not say much.
    """
    text = " ".join(str(exc).split())
    if not isinstance(exc, ValueError) or not text:
        text = f"{type(exc).__name__}: {text}" if text else type(exc).__name__
    return text if len(text) <= 200 else text[:197] + "..."


# --------------------------------------------------------------------------------------
# The other modules (imported last: they import ``Mesh`` and the helpers above from this
# package, so those must exist first)
# --------------------------------------------------------------------------------------

from .obj import load_obj, write_obj  # noqa: E402
from .primitives import (  # noqa: E402
    PRIMITIVES,
    Param,
    PrimitiveSpec,
    build_box,
    build_cube,
    build_cylinder,
    build_plane,
    build_primitive,
    build_sphere,
    build_torus,
    build_torus_knot,
)

__all__ = [
    "Mesh",
    "PRIMITIVES",
    "Param",
    "PrimitiveSpec",
    "build_box",
    "build_cube",
    "build_cylinder",
    "build_plane",
    "build_primitive",
    "build_sphere",
    "build_torus",
    "build_torus_knot",
    "face_normals",
    "load_mesh",
    "load_obj",
    "smooth_normals",
    "write_obj",
]
