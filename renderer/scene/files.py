"""The files a scene names, read while it loads: meshes (and primitives built), so that
a file that cannot be used is an error naming its key like any other.
"""
from __future__ import annotations

from ..errors import MeshError
from .checks import _Invalid, _one_line


def _procedural_module():
    """``renderer.procedural``, imported on first use (it imports Numba)."""
    from .. import procedural

    return procedural


def _meshes_module():
    """``renderer.meshes``, imported on first use (it imports trimesh only for non-OBJ files)."""
    from .. import meshes

    return meshes


def _load_meshes(objects):
    """Load each distinct mesh file once and build each primitive; a MeshError names the key."""
    meshes = _meshes_module()
    cache = {}
    for obj in objects:
        if obj.mesh_path is not None:
            where, cache_key = f"{obj.key}.mesh", obj.mesh_path.resolve()
            try:
                if cache_key not in cache:
                    cache[cache_key] = meshes.load_mesh(obj.mesh_path)
            except MeshError as err:
                raise _Invalid(where, _one_line(str(err))) from None
            obj.mesh = cache[cache_key]
        else:
            kind, params = obj.primitive
            try:
                obj.mesh = meshes.PRIMITIVES[kind].build(**params)
            except MeshError as err:
                raise _Invalid(f"{obj.key}.primitive", _one_line(str(err))) from None

