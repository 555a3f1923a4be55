"""One validating factory per node of the scene YAML.

``_scene``, ``_image``, ``_camera``, ``_light``, ``_material``, ``_texture``,
``_procedural``, ``_normal_map``, ``_bump_map``, ``_object``, ``_primitive``,
``_transform``, ``_render``: each takes the raw value and its key path and returns a
dataclass of ``renderer.scene.model``, or raises ``_Invalid``, which ``scene_from_dict``
turns into a ``SceneError`` naming the source. Most nodes are a table ``{key:
checker(value, where)}`` read by ``_fields``; the defaults live in the dataclasses.
"""
from __future__ import annotations

import dataclasses
import difflib
import math
import pathlib
import types

import numpy as np

from ..kinds import (
    COLOR_SPACES, CULL_MODES, LIGHT_TYPES, NORMAL_MAP_SPACES, PARAM_KINDS, PER_PIXEL_SHADING,
    PROJECTIONS, SHADING_MODES, TEXTURE_FILTERS, TEXTURE_WRAPS, TONEMAPS, VISIBILITY_MODES,
)
from ..errors import SceneError
from ..tolerances import MIN_UP_SINE, ROTATION_TOLERANCE
from .checks import (
    _article, _as_is, _attenuation, _boolean, _broadcast, _choice, _color, _compact,
    _direction, _existing_file, _fields, _integer, _Invalid, _item, _join, _known_keys,
    _label, _matrix, _number, _range_text, _scale, _show, _specular, _vector, _warn,
)
from .files import (_image_file, _load_meshes, _meshes_module, _procedural_module,
                    _textures_module)
from .model import (
    Animation, BumpMapSpec, Camera, DEFAULT_DETAIL_FILTER, DEFAULT_FILTER,
    DEFAULT_SHADOW_RESOLUTION, ImageSpec, Light, Material, MAX_FRAMES, MAX_IMAGE_SIZE,
    MAX_SAMPLES, NormalMapSpec, PHONG_MAP_SIZES, ProceduralSpec, RenderSettings, Scene,
    SceneObject, SHADOW_FILTERS, SHADOW_KERNELS, SHADOW_RESOLUTIONS, ShadowSpec,
    TextureSpec, Transform,
)

_TOP_KEYS = ("image", "camera", "lights", "materials", "objects", "render", "animation")


def _scene(data, source, base_dir, mesh_cache=None):
    _fields(data, "", dict.fromkeys(_TOP_KEYS, _as_is))
    if mesh_cache is None and "animation" in data:
        mesh_cache = {}     # the frames share the meshes their keys do not change
    image = _image(data.get("image", {}), "image")
    camera = _camera(data.get("camera", {}), "camera")
    lights_given = "lights" in data
    lights = _lights(data["lights"], "lights") if lights_given else _headlight(camera)
    render = _render(data.get("render", {}), "render")
    materials = _materials(data.get("materials", {}), "materials", base_dir)
    if "objects" not in data:
        raise _Invalid("objects", "required key is missing; a scene needs at least one object")
    objects = _objects(data["objects"], "objects", base_dir, materials, mesh_cache)
    scene = Scene(
        source=source, base_dir=base_dir, image=image, camera=camera, lights=lights,
        lights_given=lights_given, materials=materials, objects=objects, render=render,
    )
    if "animation" in data:
        scene.animation = _animation(data["animation"], "animation", data, source, base_dir,
                                     mesh_cache)
        if scene.animation.degrees and camera.projection == "opencv":
            raise _Invalid("animation.orbit", "turns the eye about camera.target, and an "
                           "opencv camera has none; give camera eye and target (projection "
                           "perspective), or key camera.t to move it")
    return scene


_ORBIT_KEYS = {"degrees": lambda v, w: _number(v, w)}
_ANIMATION_KEYS = {
    "frames": lambda v, w: _integer(v, w, 1, MAX_FRAMES),
    "fps": lambda v, w: _number(v, w, 0, 1000, exclusive=True),
    "orbit": lambda v, w: _fields(v, w, _ORBIT_KEYS).get("degrees", 0.0),
    "keys": _as_is,
}


def _animation(node, path, data, source, base_dir, mesh_cache):
    """The ``animation`` section. Every keyed value is checked where it is given: the
    scene is validated at each key frame with the keys' values there, so a value out of
    range names its key and frame now, not when that frame renders."""
    fields = _fields(node, path, _ANIMATION_KEYS)
    keys = _animation_keys(node.get("keys", {}), _join(path, "keys"))
    still = {key: value for key, value in data.items() if key != "animation"}
    anim = Animation(frames=fields.get("frames", 1), fps=fields.get("fps", 24.0),
                     degrees=fields.get("orbit", 0.0), keys=keys, data=still,
                     meshes=mesh_cache)
    for f in sorted({k for points in keys.values() for k, _ in points}):
        try:
            _scene(keyed_data(anim, f), source, base_dir, mesh_cache)
        except _Invalid as err:
            raise _Invalid(err.where, f"{err.message} (at frame {f} of animation.keys)") from None
    return anim


def _animation_keys(node, path):
    """{key path: [(frame, value), ...] sorted}: numeric values (a number or a list of
    numbers, one length per key) at frames >= 0."""
    from .overrides import APPEND, _parse_keypath

    if not isinstance(node, dict):
        raise _Invalid(path, f"expected a mapping of key paths to {{frame: value}}, got {_show(node)}")
    keys = {}
    for keypath, frames in node.items():
        where = _join(path, str(keypath))
        if not isinstance(keypath, str):
            raise _Invalid(where, f"expected a key path such as camera.fov, got {_show(keypath)}")
        try:
            tokens = _parse_keypath(keypath)
        except SceneError as err:
            raise _Invalid(where, err.message) from None
        if APPEND in tokens:
            raise _Invalid(where, "[+] appends with --set; a key names an existing value")
        if not isinstance(frames, dict) or not frames:
            raise _Invalid(where, f"expected a mapping of frames to values, got {_show(frames)}")
        points, shape = [], None
        for frame, value in frames.items():
            at = _item(where, frame) if isinstance(frame, int) else _join(where, str(frame))
            frame = _integer(frame, at, 0, MAX_FRAMES)
            flat = value if isinstance(value, list) else [value]
            if not flat or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                   for v in flat):
                raise _Invalid(at, f"expected a number or a list of numbers, got {_show(value)}")
            if not all(math.isfinite(v) for v in flat):
                raise _Invalid(at, f"must be finite, got {_show(value)}")
            here = len(flat) if isinstance(value, list) else None
            if shape is not None and here != shape:
                raise _Invalid(at, f"expected {'a number' if shape is None else f'{shape} numbers'} "
                                   f"like the other frames, got {_show(value)}")
            shape = here
            points.append((frame, value))
        keys[keypath] = sorted(points, key=lambda p: p[0])
    return keys


def keyed_data(anim, f, also=None):
    """The scene data of frame ``f``: ``anim.data`` with every keyed value of f set, and
    the values of ``also`` ({key path: value}, the orbit's eye) after them."""
    from ..animation import value_at
    from .overrides import _parse_keypath, _set_path

    data = anim.data
    values = {keypath: value_at(points, f) for keypath, points in anim.keys.items()}
    values.update(also or {})
    for keypath, value in values.items():
        try:
            data = _set_path(data, _parse_keypath(keypath), value, keypath)
        except SceneError as err:
            raise _Invalid(_join("animation.keys", keypath), err.message) from None
    return data


# Each node's table {key: checker(value, where)}: what ``_fields`` reads, and what
# ``renderer.scene.keys.accepted_keys`` lists (so the documentation test sees the keys
# the loader accepts, from the same tables). Tables that need the scene's folder (or
# its materials) are functions of them.

#: The largest ``image.exposure`` magnitude, in stops: 2^64 times the brightest colour
#: (1e6) stays far inside float64, and no scene needs more.
MAX_EXPOSURE = 64

_IMAGE_KEYS = {
    "width": lambda v, w: _integer(v, w, 1, MAX_IMAGE_SIZE),
    "height": lambda v, w: _integer(v, w, 1, MAX_IMAGE_SIZE),
    "background": _color,
    "color_space": lambda v, w: _choice(v, w, COLOR_SPACES),
    "exposure": lambda v, w: _number(v, w, -MAX_EXPOSURE, MAX_EXPOSURE),
    "tonemap": lambda v, w: _choice(v, w, TONEMAPS),
}


def _image(node, path):
    return ImageSpec(**_fields(node, path, _IMAGE_KEYS))


_CAMERA_KEYS = {
    "projection": lambda v, w: _choice(v, w, PROJECTIONS),
    "eye": _vector,
    "target": _vector,
    "up": _vector,
    "fov": lambda v, w: _number(v, w, 0, 180, exclusive=True),
    "height": lambda v, w: _number(v, w, low=0, exclusive=True),
    "near": lambda v, w: _number(v, w, low=0, exclusive=True),
    "far": _number,
    "K": _matrix,
    "R": _matrix,
    "t": _vector,
}
#: The keys of a look-at camera (perspective, orthographic) and of an opencv camera: a
#: camera takes one kind.
_LOOK_AT_KEYS = ("eye", "target", "up", "fov", "height")
_OPENCV_KEYS = ("K", "R", "t")


def _camera(node, path):
    fields = _fields(node, path, _CAMERA_KEYS)
    _check_camera_kind(node, path, fields.get("projection", "perspective"))
    camera = Camera(**fields)
    if camera.far <= camera.near:
        near, far = node.get("near", camera.near), node.get("far", camera.far)
        raise _Invalid(_join(path, "far"), f"must be greater than near ({_show(near)}), got {_show(far)}")
    if camera.projection == "opencv":
        return _opencv_camera(camera, node, path)
    view = camera.target - camera.eye
    if not np.any(view):
        raise _Invalid(_join(path, "target"), f"must differ from eye, got {_show(camera.target)}")
    if not np.any(camera.up):
        raise _Invalid(_join(path, "up"), f"must be non-zero, got {_show(camera.up)}")
    sine = np.linalg.norm(np.cross(view, camera.up)) / (np.linalg.norm(view) * np.linalg.norm(camera.up))
    if not sine >= MIN_UP_SINE:
        raise _Invalid(
            _join(path, "up"),
            f"must not be parallel to the view direction (target - eye = {_show(view)}), "
            f"got {_show(camera.up)}",
        )
    return camera


def _check_camera_kind(node, path, projection):
    """A camera is placed by eye, target and up (perspective, orthographic) or by K, R
    and t (opencv), never by a mix: a look-at key beside an opencv one is an error
    naming both."""
    given = [key for key in _OPENCV_KEYS if key in node]
    if projection != "opencv":
        if given:
            raise _Invalid(_join(path, given[0]), f"only used with projection opencv, got "
                           f"projection {projection}; add projection: opencv")
        return
    look_at = [key for key in _LOOK_AT_KEYS if key in node]
    if look_at:
        with_key = "camera.K" if "K" in node else "projection opencv"
        raise _Invalid(_join(path, look_at[0]), f"cannot be given with {with_key}: an opencv "
                       "camera is placed by R and t and its view is K's")
    if "K" not in node:
        raise _Invalid(_join(path, "K"), "required key is missing; projection opencv needs "
                       "K, [[fx, s, cx], [0, fy, cy], [0, 0, 1]] in pixels")


def _opencv_camera(camera, node, path):
    """Check K and R of an opencv camera (R defaults to the identity, t to zero) and
    fill eye, target and up as derived values (see ``Camera``)."""
    K = camera.K
    where = _join(path, "K")
    for i, j, value in ((1, 0, 0.0), (2, 0, 0.0), (2, 1, 0.0), (2, 2, 1.0)):
        if K[i, j] != value:
            raise _Invalid(_item(_item(where, i), j), f"must be {_compact(value)} (K is "
                           f"[[fx, s, cx], [0, fy, cy], [0, 0, 1]]), got {_show(node['K'][i][j])}")
    for i, name in ((0, "fx"), (1, "fy")):
        if not K[i, i] > 0:
            raise _Invalid(_item(_item(where, i), i), f"{name} must be > 0, got "
                           f"{_show(node['K'][i][i])}")
    R = np.identity(3) if camera.R is None else camera.R
    where = _join(path, "R")
    off = float(np.max(np.abs(R @ R.T - np.identity(3))))
    if not off <= ROTATION_TOLERANCE:
        raise _Invalid(where, f"must be a rotation (orthonormal rows): R R^T differs from the "
                       f"identity by {off:.3g}, got {_show(node['R'])}")
    det = float(np.linalg.det(R))
    if not abs(det - 1.0) <= ROTATION_TOLERANCE:
        raise _Invalid(where, f"must be a rotation, got a reflection (det {det:.6g}): "
                       "negate a row of R to keep its axes right-handed")
    t = np.zeros(3) if camera.t is None else camera.t
    eye = -(R.T @ t)
    return dataclasses.replace(camera, R=R, t=t, eye=eye, target=eye + R[2], up=-R[1])


def _headlight(camera):
    """The lights of a scene without a ``lights`` key (SCENE_FORMAT.md, Defaults)."""
    return [
        Light("ambient", color=np.full(3, 0.1)),
        Light("directional", color=np.full(3, 0.9), direction=camera.target - camera.eye),
    ]


def _lights(node, path):
    if not isinstance(node, list):
        raise _Invalid(path, f"expected a list of lights, got {_show(node)}")
    return [_light(item, _item(path, i)) for i, item in enumerate(node)]


#: The key each light type requires.
_LIGHT_REQUIRED = {"directional": "direction", "point": "position"}


def _light_keys(kind):
    """The keys of a light of type ``kind``: each type takes only its own."""
    checkers = {"type": _as_is, "color": _color}
    if kind == "directional":
        checkers["direction"] = _direction
    elif kind == "point":
        checkers.update(position=_vector, attenuation=_attenuation)
    if kind in SHADOW_RESOLUTIONS:
        checkers["shadow"] = lambda v, w: _shadow(v, w, kind)
    return checkers


def _shadow_keys(kind):
    """The keys of a ``shadow`` mapping on a light of type ``kind``."""
    low, high = SHADOW_RESOLUTIONS[kind]
    return {
        "resolution": lambda v, w: _integer(v, w, low, high),
        "bias": lambda v, w: _number(v, w, 0, 100),
        "slope_bias": lambda v, w: _number(v, w, 0, 100),
        "filter": lambda v, w: _choice(v, w, SHADOW_FILTERS),
        "kernel": lambda v, w: _integer(v, w, *SHADOW_KERNELS),
    }


def _shadow(node, path, kind):
    """``shadow: true | false | {resolution, bias, slope_bias, filter, kernel}``: the
    light's ShadowSpec, or None for no shadow."""
    if isinstance(node, (bool, np.bool_)):
        return ShadowSpec(DEFAULT_SHADOW_RESOLUTION[kind]) if node else None
    if not isinstance(node, dict):
        raise _Invalid(path, f"expected true, false or a mapping of shadow-map settings, "
                             f"got {_show(node)}")
    fields = _fields(node, path, _shadow_keys(kind), takes="a shadow")
    fields.setdefault("resolution", DEFAULT_SHADOW_RESOLUTION[kind])
    return ShadowSpec(**fields)


def _light(node, path):
    """``{type: ambient|directional|point, ...}``; each type takes only its own keys."""
    if not isinstance(node, dict):
        raise _Invalid(path, f"expected a light mapping, got {_show(node)}")
    if "type" not in node:
        raise _Invalid(_join(path, "type"), "required key is missing; one of " + ", ".join(LIGHT_TYPES))
    kind = _choice(node["type"], _join(path, "type"), LIGHT_TYPES)
    required = _LIGHT_REQUIRED.get(kind)
    light = f"{_article(kind)} {kind} light"
    fields = _fields(node, path, _light_keys(kind), takes=light)
    if required is not None and required not in fields:
        raise _Invalid(_join(path, required), f"required key is missing; {light} needs a {required}")
    return Light(**fields)


def _materials(node, path, base_dir):
    if not isinstance(node, dict):
        raise _Invalid(path, f"expected a mapping of material names to materials, got {_show(node)}")
    materials = {}
    for name, value in node.items():
        if not isinstance(name, str):
            raise _Invalid(_join(path, _label(name)), f"material names must be strings, got {_show(name)}")
        materials[name] = _material(value, _join(path, name), base_dir, name)
    return materials


#: Colour keys that may instead be a texture (an extension): the map it becomes.
_TEXTURE_COLORS = {"diffuse": "texture", "specular": "specular_map"}
#: The material's maps that are sampled at the texture coordinates, in message order.
_UV_MAPS = ("texture", "specular_map", "normal_map", "bump_map")


def _material_keys(base_dir):
    return {
        "shading": lambda v, w: _choice(v, w, SHADING_MODES),
        "diffuse": lambda v, w: (_texture(v, w, base_dir, colour=True) if _is_texture(v)
                                 else _color(v, w)),
        "ambient": _ambient,
        "specular": lambda v, w: _texture(v, w, base_dir) if _is_texture(v) else _specular(v, w),
        "shininess": lambda v, w: _number(v, w, low=0),
        "texture": lambda v, w: _texture(v, w, base_dir, colour=True),
        "specular_map": lambda v, w: _texture(v, w, base_dir),
        "normal_map": lambda v, w: _normal_map(v, w, base_dir),
        "bump_map": lambda v, w: _bump_map(v, w, base_dir),
        "phong_map_size": lambda v, w: _integer(v, w, *PHONG_MAP_SIZES),
        "matcap": lambda v, w: _matcap(v, w, base_dir),
        "opacity": lambda v, w: _number(v, w, low=0, high=1),
        "alpha_cutoff": lambda v, w: _number(v, w, low=0, high=1),
    }


def _material(node, path, base_dir, name=None):
    if not isinstance(node, dict):
        raise _Invalid(path, f"expected a material mapping, got {_show(node)}")
    fields = _fields(node, path, _material_keys(base_dir))
    given_as = {}
    for key, target in _TEXTURE_COLORS.items():
        if isinstance(fields.get(key), (TextureSpec, ProceduralSpec)):
            if fields.get(target) is not None:
                raise _Invalid(
                    _join(path, key),
                    f"a texture here and a {target} key give the same map; give one of them",
                )
            fields[target] = fields.pop(key)
            fields[key] = np.ones(3)
            given_as[target] = key
    maps = [key for key in node if key in ("normal_map", "bump_map") and fields[key] is not None]
    if len(maps) == 2:
        raise _Invalid(
            _join(path, maps[1]), "a material takes a normal_map or a bump_map, not both"
        )
    shading = fields.get("shading", "phong")
    if shading == "matcap" and fields.get("matcap") is None:
        raise _Invalid(_join(path, "matcap"), "required when shading is matcap")
    if shading != "matcap" and fields.get("matcap") is not None:
        raise _Invalid(
            _join(path, "matcap"), f"only used when shading is matcap, got shading {shading}"
        )
    _check_used(node, path, shading)
    material = Material(name=name, **fields)
    if given_as:
        material._given_as = types.MappingProxyType(given_as)
    return material


_PER_PIXEL_ONLY = ("{key}s act on per-pixel normals only (shading "
                   + ", ".join(PER_PIXEL_SHADING[:-1]) + f" or {PER_PIXEL_SHADING[-1]})")
_UNLIT_COLOUR = "it draws the diffuse colour (times the texture) unlit"
_MATCAP_COLOUR = "its colour is the matcap image's (times the texture)"
#: The material keys a shading mode makes no use of: key -> {mode: why}. Where
#: ``_ERROR_UNUSED`` lists the key, giving it is an error (the scene surely means an
#: effect it would not get: a normal map on a gouraud material renders smooth);
#: otherwise a warning (harmless: a specular colour left on a material switched to
#: unlit, as ``--set objects[0].material.shading=unlit`` does).
_UNUSED_BY_SHADING = {
    "normal_map": dict.fromkeys(("unlit", "flat", "gouraud"), _PER_PIXEL_ONLY),
    "bump_map": dict.fromkeys(("unlit", "flat", "gouraud"), _PER_PIXEL_ONLY),
    "specular": {"unlit": _UNLIT_COLOUR, "matcap": _MATCAP_COLOUR},
    "specular_map": {"unlit": _UNLIT_COLOUR, "matcap": _MATCAP_COLOUR},
    "shininess": {"unlit": _UNLIT_COLOUR, "matcap": _MATCAP_COLOUR},
    "ambient": {"unlit": _UNLIT_COLOUR, "matcap": _MATCAP_COLOUR},
    "diffuse": {"matcap": _MATCAP_COLOUR},  # a texture given as diffuse is used
    "phong_map_size": {mode: "only shading phong_map makes a phong map"
                       for mode in SHADING_MODES if mode != "phong_map"},
}
_ERROR_UNUSED = ("normal_map", "bump_map")


def _check_used(node, path, shading):
    """Every key given (not null) in a material mapping is used by its ``shading``: an
    error or a warning (``_UNUSED_BY_SHADING``) otherwise, naming the key."""
    for key, value in node.items():
        why = _UNUSED_BY_SHADING.get(key, {}).get(shading)
        if why is None or value is None or (key == "diffuse" and _is_texture(value)):
            continue
        message = f"has no effect with shading {shading}: {why.format(key=key.replace('_', ' '))}"
        if key in _ERROR_UNUSED:
            raise _Invalid(_join(path, key), message)
        _warn(_join(path, key), message)


def _is_texture(value):
    """Whether a colour key's value is a texture (an image path or a mapping) instead."""
    return isinstance(value, (str, pathlib.PurePath, dict))


def _ambient(value, where):
    if _is_texture(value):
        raise _Invalid(
            where,
            "a texture here is not supported; a texture on diffuse or 'texture' multiplies ambient too",
        )
    return _color(value, where)


#: The keys a colour texture (``texture``, a texture given as ``diffuse``) takes besides
#: those of every image map.
_COLOUR_TEXTURE_KEYS = {"alpha": _boolean}


def _texture(node, path, base_dir, procedural=True, colour=False):
    """``texture: file.png`` or ``texture: {image, filter, wrap, scale}``; null: none.
    The same for ``specular_map``, ``matcap`` and a texture ``diffuse`` or ``specular``.
    Where ``procedural`` (all but ``matcap``), ``{procedural: NAME, ...}`` gives a
    ProceduralSpec (see ``_procedural``). A ``colour`` texture (``texture``, ``diffuse``)
    also takes ``alpha``."""
    if node is None:
        return None
    if isinstance(node, dict) and "alpha" in node:
        if not colour:
            raise _Invalid(_join(path, "alpha"), "only a colour texture takes alpha "
                           "(texture, or a texture given as diffuse)")
        if _is_procedural(node):
            raise _Invalid(_join(path, "alpha"), "a procedural texture has no alpha; "
                           "alpha is an image texture's (its alpha channel)")
    if procedural and _is_procedural(node):
        return _procedural(node, path, {}, "texture")[0]
    extra = _COLOUR_TEXTURE_KEYS if colour else {}
    spec = TextureSpec(**_texture_fields(node, path, base_dir, "a texture", extra,
                                         DEFAULT_FILTER))
    if spec.alpha and not _textures_module().has_alpha(spec.image):
        _warn(_join(path, "alpha"), "the image has no alpha channel: its alpha is 1 "
              "everywhere")
    return spec


#: The keys a normal map takes besides those of every image map.
_NORMAL_MAP_KEYS = {"space": lambda v, w: _choice(v, w, NORMAL_MAP_SPACES)}
#: The keys a bump map (an image or procedural) takes besides those of its texture.
_BUMP_MAP_KEYS = {"strength": lambda v, w: _number(v, w, low=0)}


def _normal_map(node, path, base_dir):
    """``normal_map: file.png`` or ``{image, space, filter, wrap, scale}``; null: none."""
    if node is None:
        return None
    fields = _texture_fields(node, path, base_dir, "a normal map", _NORMAL_MAP_KEYS,
                             DEFAULT_DETAIL_FILTER)
    space = fields.pop("space", "tangent")
    return NormalMapSpec(texture=TextureSpec(**fields), space=space)


def _matcap(node, path, base_dir):
    """``matcap: image.png`` or ``{image: ...}``: looked up at the view-space normal,
    always bilinear from the image itself with clamping, so it takes no filter, wrap or
    scale (they would be silently ignored)."""
    if isinstance(node, dict):
        extra = [key for key in node if key != "image"]
        if extra:
            raise _Invalid(_join(path, extra[0]), "a matcap takes only an image: it is "
                           "sampled bilinear with clamping at the view-space normal")
    spec = _texture(node, path, base_dir, procedural=False)
    return None if spec is None else dataclasses.replace(spec, filter="bilinear", wrap="clamp")


def _bump_map(node, path, base_dir):
    """``bump_map: file.png`` or ``{image, strength, filter, wrap, scale}``, or
    ``{procedural: NAME, strength, ...}`` (a ProceduralSpec whose value is the height);
    null: none."""
    if node is None:
        return None
    if _is_procedural(node):
        spec, fields = _procedural(node, path, _BUMP_MAP_KEYS, "bump map")
        return BumpMapSpec(texture=spec, strength=fields.get("strength", 1.0))
    fields = _texture_fields(node, path, base_dir, "a bump map", _BUMP_MAP_KEYS,
                             DEFAULT_DETAIL_FILTER)
    if fields["filter"] != "bilinear":
        raise _Invalid(_join(path, "filter"), "a bump map is sampled bilinear (its gradient "
                       f"needs continuous heights), got {_show(fields['filter'])}")
    strength = fields.pop("strength", 1.0)
    return BumpMapSpec(texture=TextureSpec(**fields), strength=strength)


def _texture_keys(base_dir, extra):
    """The keys of an image map's mapping: ``image``, ``extra`` (the map's own), ``filter``,
    ``wrap`` and ``scale``."""
    return {
        "image": lambda v, w: _image_file(v, w, base_dir),
        **extra,
        "filter": lambda v, w: _choice(v, w, TEXTURE_FILTERS),
        "wrap": lambda v, w: _choice(v, w, TEXTURE_WRAPS),
        "scale": lambda v, w: _broadcast(v, w, 2),
    }


def _texture_fields(node, path, base_dir, noun, extra, default_filter):
    """The fields of an image map: a path (the short form) or a mapping of ``image``,
    ``extra`` ({key: checker}), ``filter``, ``wrap`` and ``scale``; ``noun`` names the
    map in messages."""
    if _is_procedural(node):
        raise _Invalid(
            _join(path, "procedural"),
            "not supported here: this map is an image; procedural textures stand in "
            "texture, specular_map, bump_map, diffuse and specular",
        )
    if isinstance(node, (str, pathlib.PurePath)):
        return {"image": _image_file(node, path, base_dir), "filter": default_filter}
    if not isinstance(node, dict):
        raise _Invalid(path, f"expected an image path or {noun} mapping, got {_show(node)}")
    fields = _fields(node, path, _texture_keys(base_dir, extra))
    if "image" not in fields:
        raise _Invalid(_join(path, "image"), "required key is missing")
    fields.setdefault("filter", default_filter)
    return fields


def _is_procedural(node):
    """Whether a map's value is the procedural form ``{procedural: NAME, ...}``."""
    return isinstance(node, dict) and "procedural" in node


def _procedural_keys(spec, extra):
    """The keys of a procedural map of pattern ``spec``: ``procedural``, ``extra`` (the
    map's own, a bump map's strength), then the pattern's parameters."""
    checkers = {"procedural": _as_is, **extra}
    for key, param in spec.params.items():
        checkers[key] = lambda v, w, param=param: _parameter(v, w, param)
    return checkers


def _procedural(node, path, extra, noun):
    """``{procedural: NAME, parameter: value...}`` checked against
    ``renderer.procedural.PATTERNS``; returns (ProceduralSpec with every parameter, the
    defaults filled in, {key: value} of the ``extra`` keys given). ``extra`` is {key:
    checker} for the map's own keys (a bump map's strength); ``noun`` names the map in
    messages (``a marble texture takes ...``)."""
    registry = _procedural_module().PATTERNS
    name = node["procedural"]
    if not isinstance(name, str) or name not in registry:
        close = difflib.get_close_matches(name, list(registry), n=1) if isinstance(name, str) else []
        hint = f"did you mean {close[0]!r}? " if close else ""
        known = ", ".join(sorted(registry))
        raise _Invalid(
            _join(path, "procedural"),
            f"unknown procedural texture {_show(name)}; {hint}known patterns: {known}",
        )
    spec = registry[name]
    checkers = _procedural_keys(spec, extra)
    fields = _fields(node, path, checkers, takes=f"{_article(name)} {name} {noun}")
    params = {key: _default(param) for key, param in spec.params.items()}
    params.update((key, value) for key, value in fields.items() if key in spec.params)
    given = {key: value for key, value in fields.items() if key in extra}
    return ProceduralSpec(name=name, params=params), given


def _parameter(value, where, param):
    """A parameter of a primitive or a procedural texture, of ``param.kind`` within its
    bounds (``renderer.params.Param``)."""
    if param.kind == "float":
        return _number(value, where, param.min, param.max, exclusive=param.exclusive)
    if param.kind == "int":
        return _integer(value, where, param.min, param.max)
    if param.kind == "vec3":
        vector = _direction(value, where) if param.unit else _vector(value, where)
        if (param.min is not None and np.any(vector < param.min)) or (
            param.max is not None and np.any(vector > param.max)
        ):
            bounds = _range_text(param.min, param.max, param.exclusive)
            raise _Invalid(where, f"components {bounds}, got {_show(value)}")
        return vector
    if param.kind == "colour":
        return _color(value, where)
    if param.kind == "colourmap":
        return _colour_map(value, where)
    raise ValueError(f"parameter kind {param.kind!r} is not one of {', '.join(PARAM_KINDS)}")


def _default(param):
    """A parameter's default as a given value of its kind would be (vec3 and colour: a
    float64 array; colourmap: an (n, 4) float64 array)."""
    if param.kind in ("vec3", "colour"):
        return np.array(param.default, dtype=np.float64)
    if param.kind == "colourmap":
        return np.array([[t, *colour] for t, colour in param.default], dtype=np.float64)
    return param.default


def _colour_map(value, where):
    """``[[t, [r, g, b]], ...]``: 2 to 8 stops, t ascending in [0, 1] (equal t allowed),
    colours >= 0; as an (n, 4) float64 array of [t, r, g, b] rows."""
    low, high = _procedural_module().MIN_STOPS, _procedural_module().MAX_STOPS
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)):
        raise _Invalid(where, f"expected a list of [t, [r, g, b]] stops, got {_show(value)}")
    if not low <= len(value) <= high:
        raise _Invalid(where, f"expected {low} to {high} [t, [r, g, b]] stops, got {len(value)}")
    rows = []
    for i, stop in enumerate(value):
        here = _item(where, i)
        if not isinstance(stop, (list, tuple)) or len(stop) != 2:
            raise _Invalid(here, f"expected a stop [t, [r, g, b]], got {_show(stop)}")
        t = _number(stop[0], _item(here, 0), 0, 1)
        if rows and t < rows[-1][0]:
            raise _Invalid(
                _item(here, 0),
                f"stops must ascend in t, got {_show(stop[0])} after {_compact(rows[-1][0])}",
            )
        rows.append([t, *_color(stop[1], _item(here, 1))])
    return np.array(rows, dtype=np.float64)


def _objects(node, path, base_dir, materials, mesh_cache=None):
    if not isinstance(node, list):
        raise _Invalid(path, f"expected a list of objects, got {_show(node)}")
    if not node:
        raise _Invalid(path, "must be a non-empty list; a scene needs at least one object")
    # Validate every object before loading any mesh: bad input fails fast.
    objects = [_object(item, _item(path, i), base_dir, materials) for i, item in enumerate(node)]
    _load_meshes(objects, mesh_cache)
    for obj in objects:
        _check_uvs(obj)
    return objects


def _check_uvs(obj):
    """A material's image maps other than ``matcap`` are sampled at the mesh's UVs
    (procedural maps, computed from the position, need none)."""
    if obj.mesh.uvs is not None:
        return
    material = obj.material
    for key in _UV_MAPS:
        spec = getattr(material, key)
        if spec is not None and not isinstance(getattr(spec, "texture", spec), ProceduralSpec):
            break
    else:
        return
    key = material._given_as.get(key, key)
    if obj.mesh_path is None:
        problem = "the primitive has no texture coordinates"
    elif obj.mesh_path.suffix.lower() == ".obj":
        problem = "the mesh has no texture coordinates (vt lines)"
    else:
        problem = "the mesh has no texture coordinates"
    raise _Invalid(f"{obj.key}.material.{key}", problem)


def _object_keys(base_dir, materials):
    return {
        "mesh": lambda v, w: _existing_file(v, w, base_dir),
        "primitive": _primitive,
        "material": lambda v, w: _object_material(v, w, base_dir, materials),
        "transform": _transform,
        "inside_out": _boolean,
    }


def _object(node, key, base_dir, materials):
    """One object, validated; its ``mesh`` is left None for ``_load_meshes``."""
    if not isinstance(node, dict):
        raise _Invalid(key, f"expected an object mapping, got {_show(node)}")
    checkers = _object_keys(base_dir, materials)
    _known_keys(node, key, checkers)
    if ("mesh" in node) == ("primitive" in node):
        which = "both" if "mesh" in node else "neither"
        raise _Invalid(key, f"needs exactly one of 'mesh' (a mesh file) or 'primitive', got {which}")
    fields = _fields(node, key, checkers)
    return SceneObject(
        key=key,
        mesh_path=fields.get("mesh"),
        primitive=fields.get("primitive"),
        material=fields["material"] if "material" in fields else Material(),
        transform=fields["transform"] if "transform" in fields else Transform(),
        mesh=None,
        inside_out=fields.get("inside_out", False),
    )


def _object_material(node, path, base_dir, materials):
    """A name from ``materials`` or an inline material mapping."""
    if isinstance(node, str):
        if node in materials:
            return materials[node]
        if not materials:
            raise _Invalid(path, f"unknown material {node!r}; the scene defines no materials")
        close = difflib.get_close_matches(node, list(materials), n=1)
        hint = f"did you mean {close[0]!r}? " if close else ""
        known = ", ".join(_label(name) for name in materials)
        raise _Invalid(path, f"unknown material {node!r}; {hint}known materials: {known}")
    if not isinstance(node, dict):
        raise _Invalid(path, f"expected a material name or mapping, got {_show(node)}")
    return _material(node, path, base_dir)


def _primitive_keys(spec):
    """The keys of a primitive of ``spec``: ``type``, then its parameters."""
    checkers = {"type": _as_is}
    for name, param in spec.params.items():
        checkers[name] = lambda v, w, param=param: _parameter(v, w, param)
    return checkers


def _primitive(node, path):
    """``{type: name, param: value...}`` checked against ``renderer.meshes.PRIMITIVES``;
    returns (type, parameters with the defaults filled in)."""
    registry = _meshes_module().PRIMITIVES
    if not isinstance(node, dict):
        raise _Invalid(path, f"expected a mapping with a type, got {_show(node)}")
    known = ", ".join(sorted(registry))
    if "type" not in node:
        raise _Invalid(_join(path, "type"), f"required key is missing; known types: {known}")
    kind = node["type"]
    if not isinstance(kind, str) or kind not in registry:
        close = difflib.get_close_matches(kind, list(registry), n=1) if isinstance(kind, str) else []
        hint = f"did you mean {close[0]!r}? " if close else ""
        raise _Invalid(_join(path, "type"), f"unknown primitive {_show(kind)}; {hint}known types: {known}")
    spec = registry[kind]
    params = {name: _default(param) for name, param in spec.params.items()}
    params.update(_fields(node, path, _primitive_keys(spec),
                          takes=f"{_article(kind)} {kind} primitive"))
    del params["type"]
    return kind, params


_TRANSFORM_KEYS = {
    "translate": _vector,
    "rotate": _vector,
    "scale": _scale,
}


def _transform(node, path):
    return Transform(**_fields(node, path, _TRANSFORM_KEYS))


_RENDER_KEYS = {
    "visibility": lambda v, w: _choice(v, w, VISIBILITY_MODES),
    "cull": lambda v, w: _choice(v, w, CULL_MODES),
    "perspective_correct": _boolean,
    "samples": lambda v, w: _integer(v, w, 1, MAX_SAMPLES),
}


def _render(node, path):
    return RenderSettings(**_fields(node, path, _RENDER_KEYS))

