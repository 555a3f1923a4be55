"""The files a scene names, read while it loads: texture images (decoded into
``renderer.textures``' cache) and meshes (and primitives built), so that a file that
cannot be used is an error naming its key like any other.
"""
from __future__ import annotations

from ..errors import MeshError
from .checks import _existing_file, _Invalid, _one_line


def _procedural_module():
    """``renderer.procedural``, imported on first use (it imports Numba)."""
    from .. import procedural

    return procedural


def _textures_module():
    """``renderer.textures``, imported on first use (it imports Numba and Pillow)."""
    from .. import textures

    return textures


#: The prefix of ``TextureError`` messages that the loader's own wording replaces.
_CANNOT_READ = "cannot read image: "


def _image_file(value, where, base_dir):
    """An existing image file (see ``_existing_file``) that decodes: ``cannot read
    'x.png': <reason>`` otherwise, for a file that is not an image or is truncated."""
    path = _existing_file(value, where, base_dir)
    textures = _textures_module()
    try:
        textures.preload(path)
    except textures.TextureError as err:
        reason = err.message
        if reason.startswith(_CANNOT_READ):
            reason = reason[len(_CANNOT_READ):]
        raise _Invalid(where, f"cannot read {str(value)!r}: {_one_line(reason)}") from None
    return path


def _meshes_module():
    """``renderer.meshes``, imported on first use (it imports trimesh only for non-OBJ files)."""
    from .. import meshes

    return meshes


#: Bytes a triangle costs from building to the last render stage, counted generously:
#: its share of the mesh's arrays (about 50) and of the render's scratch arrays (about
#: 90; 140 in all measured on a 4 M-triangle torus at 640x480, Phong).
BYTES_PER_TRIANGLE = 256


def _check_primitive_memory(spec, params, where):
    """Refuse, before building it, a tessellation whose triangles cannot fit in memory."""
    from ..images import memory_shortfall

    count = spec.triangles(**params)
    short = memory_shortfall(count * BYTES_PER_TRIANGLE)
    if short:
        raise _Invalid(where, f"{count:,} triangles: {short}")


def _load_meshes(objects, cache=None):
    """Load each distinct mesh file once and build each primitive; a MeshError names the key.

    ``cache`` ({}) keeps the meshes for later calls: the frames of an animation share
    the meshes and primitives their keys do not change."""
    meshes = _meshes_module()
    cache = {} if cache is None else cache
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
            cache_key = ("primitive", kind, repr(sorted(params.items())))
            try:
                if cache_key not in cache:
                    _check_primitive_memory(meshes.PRIMITIVES[kind], params,
                                            f"{obj.key}.primitive")
                    cache[cache_key] = meshes.PRIMITIVES[kind].build(**params)
            except MeshError as err:
                raise _Invalid(f"{obj.key}.primitive", _one_line(str(err))) from None
            obj.mesh = cache[cache_key]

