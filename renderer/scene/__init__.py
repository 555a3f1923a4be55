"""Scene files: the YAML of SCENE_FORMAT.md, validated into plain dataclasses.

``load_scene(path, overrides)`` reads a scene file, applies command-line overrides
(``--set camera.fov=45``, ``--set objects[0].material.diffuse=[1,0,0]``, ``--set
'lights[+]={type: ambient}'``) to the raw data, validates every node, decodes the images
and loads or builds the meshes; ``scene_from_dict`` does the same for data already in
memory; ``describe`` summarises a scene for ``scanline validate``.

Every problem is a ``SceneError`` whose message is one line naming the file and the key
path (``teapot.yaml: camera.fov: must be between 0 and 180, got 270``), an image or mesh
that cannot be read included. Keys the format does not define are errors with a
suggestion, never silently ignored; so is a key given twice in one mapping. A setting
the material's shading makes no use of is an error where the scene surely means its
effect (a normal map on a gouraud material) and otherwise a warning in
``Scene.warnings``, which ``load_scene`` prints on standard error.

The package, one concern a module:

- ``model``: the dataclasses (Scene, Camera, Light, Material, ...) and the format's limits;
- ``loading``: the safe YAML loader, ``load_scene`` and ``scene_from_dict``;
- ``overrides``: ``--set`` key paths applied to the raw data;
- ``nodes``: one validating factory per YAML node (``_image``, ``_camera``, ``_light``,
  ``_material``, ``_texture``, ``_procedural``, ``_normal_map``, ``_bump_map``,
  ``_object``, ``_primitive``, ``_transform``, ``_render``), each returning a dataclass
  or raising ``_Invalid``, which ``scene_from_dict`` turns into a ``SceneError`` naming
  the source;
- ``checks``: the value checkers those factories are tables of, and the spelling of
  every message;
- ``files``: the meshes and images a scene names, read while it loads;
- ``describe``: the summary of ``scanline validate``;
- ``keys``: the keys the loader accepts per node kind (``accepted_keys``), from the
  same tables ``nodes`` validates with, for the format's documentation test.

The names of every kind (shading modes, filters, light types, ...) are
``renderer.kinds``'; the names starting with ``_`` are private to this package.

This package runs on every ``scanline render``, so it imports only light modules;
``renderer.meshes`` is imported when the first mesh is needed (trimesh only when a mesh
file other than OBJ is read), ``renderer.textures`` (Numba, Pillow) when the first image
is, ``renderer.procedural`` when the first procedural texture is.
"""
from ..kinds import (  # noqa: F401 (the registries, as renderer.scene offered them)
    CULL_MODES,
    LIGHT_TYPES,
    NORMAL_MAP_SPACES,
    PROJECTIONS,
    SHADING_MODES,
    TEXTURE_FILTERS,
    TEXTURE_WRAPS,
    VISIBILITY_MODES,
)
from ..tolerances import MIN_UP_SINE  # noqa: F401
from .describe import describe
from .keys import NODE_KINDS, accepted_keys, primitive_types, procedural_names
from .loading import load_scene, scene_from_dict
from .nodes import keyed_data
from .model import (
    Animation,
    DEFAULT_DETAIL_FILTER,
    DEFAULT_FILTER,
    MAX_IMAGE_SIZE,
    MAX_SAMPLES,
    PHONG_MAP_SIZES,
    BumpMapSpec,
    Camera,
    ImageSpec,
    Light,
    Material,
    NormalMapSpec,
    ProceduralSpec,
    RenderSettings,
    Scene,
    SceneObject,
    TextureSpec,
    Transform,
)
from .overrides import OVERRIDE_SOURCE

__all__ = [
    "Animation", "BumpMapSpec", "Camera", "ImageSpec", "Light", "Material", "NormalMapSpec",
    "ProceduralSpec", "RenderSettings", "Scene", "SceneObject", "TextureSpec", "Transform",
    "DEFAULT_DETAIL_FILTER", "DEFAULT_FILTER", "MAX_IMAGE_SIZE", "MAX_SAMPLES",
    "NODE_KINDS", "OVERRIDE_SOURCE", "PHONG_MAP_SIZES", "accepted_keys", "describe",
    "keyed_data", "load_scene", "primitive_types", "procedural_names", "scene_from_dict",
]
