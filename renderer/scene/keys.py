"""The keys the loader accepts, per node kind, read from the loader's own checker tables.

``accepted_keys()`` is what a reference of the format must cover:
``tests/test_scene_format_doc.py`` checks that ``docs/scene-format.md`` has a ``## ``
section per node kind (``NODE_KINDS``, the headings) listing each of its keys. The keys
come from the tables ``renderer.scene.nodes`` validates with, so a key added to the
loader shows up here with no second list to keep.
"""
from __future__ import annotations

from .files import _meshes_module, _procedural_module
from .nodes import (
    _ANIMATION_KEYS, _BUMP_MAP_KEYS, _CAMERA_KEYS, _COLOUR_TEXTURE_KEYS, _IMAGE_KEYS,
    _NORMAL_MAP_KEYS, _ORBIT_KEYS, _RENDER_KEYS, _TOP_KEYS,
    _TRANSFORM_KEYS, _light_keys, _material_keys, _object_keys, _primitive_keys,
    _procedural_keys, _texture_keys,
)
from ..kinds import LIGHT_TYPES

#: The node kinds, as the headings of the format's reference name them, in its order.
NODE_KINDS = ("image", "camera", "lights", "materials", "textures", "procedural textures",
              "normal_map", "bump_map", "objects", "transform", "primitives", "render",
              "animation")
#: The keys of a scene file's top level (each is also a node kind).
TOP_LEVEL_KEYS = _TOP_KEYS


def _union(tables):
    """The keys of several tables, each once, in first-seen order."""
    return tuple(dict.fromkeys(key for table in tables for key in table))


def accepted_keys():
    """{node kind: the keys its mapping accepts} for every kind of ``NODE_KINDS``.

    ``lights`` is the union over the light types, ``procedural textures`` the
    ``procedural`` key and every pattern's parameters, ``primitives`` ``type`` and every
    primitive's parameters; ``bump_map`` and ``normal_map`` are their image form (a
    procedural bump map takes the keys of ``procedural textures`` and ``strength``).
    """
    patterns = _procedural_module().PATTERNS.values()
    primitives = _meshes_module().PRIMITIVES.values()
    return {
        "image": tuple(_IMAGE_KEYS),
        "camera": tuple(_CAMERA_KEYS),
        "lights": _union(_light_keys(kind) for kind in LIGHT_TYPES),
        "materials": tuple(_material_keys(None)),
        "textures": tuple(_texture_keys(None, _COLOUR_TEXTURE_KEYS)),
        "procedural textures": _union(_procedural_keys(spec, {}) for spec in patterns),
        "normal_map": tuple(_texture_keys(None, _NORMAL_MAP_KEYS)),
        "bump_map": tuple(_texture_keys(None, _BUMP_MAP_KEYS)),
        "objects": tuple(_object_keys(None, {})),
        "transform": tuple(_TRANSFORM_KEYS),
        "primitives": _union(_primitive_keys(spec) for spec in primitives),
        "render": tuple(_RENDER_KEYS),
        "animation": _union([_ANIMATION_KEYS, _ORBIT_KEYS]),
    }


def primitive_types():
    """The names ``primitive.type`` accepts."""
    return tuple(_meshes_module().PRIMITIVES)


def procedural_names():
    """The names ``{procedural: NAME}`` accepts."""
    return tuple(_procedural_module().PATTERNS)
