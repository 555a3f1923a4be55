"""Scene files: the YAML of SCENE_FORMAT.md, validated into plain dataclasses.

``load_scene(path, overrides)`` reads a scene file, applies command-line overrides
(``--set camera.fov=45``, ``--set objects[0].material.diffuse=[1,0,0]``) to the raw data,
validates every node, and loads or builds the meshes; ``scene_from_dict`` does the same
for data already in memory; ``describe`` summarises a scene for ``scanline validate``.

Every problem is a ``SceneError`` whose message is one line naming the file and the key
path (``teapot.yaml: camera.fov: must be between 0 and 180, got 270``). Keys the format
does not define are errors with a suggestion, never silently ignored; so is a key given
twice in one mapping.

Each YAML node has one validating function below (``_image``, ``_camera``, ``_light``,
``_material``, ``_texture``, ``_procedural``, ``_normal_map``, ``_bump_map``, ``_object``,
``_primitive``, ``_transform``, ``_render``): it
takes the raw value and its key path and returns a dataclass, or raises ``_Invalid``, which
``scene_from_dict`` turns into a ``SceneError`` naming the source. Most nodes are a table
``{key: checker(value, where)}`` read by ``_fields``; the defaults live in the dataclasses.

This module runs on every ``scanline render``, so it imports only light modules;
``renderer.meshes`` is imported when the first mesh is needed (trimesh only when a mesh
file other than OBJ is read).
"""
from __future__ import annotations

import dataclasses
import difflib
import math
import re
import pathlib
import types
from dataclasses import dataclass, field

import numpy as np
import yaml

from .errors import MeshError, SceneError

PROJECTIONS = ("perspective", "orthographic")
LIGHT_TYPES = ("ambient", "directional", "point")
SHADING_MODES = ("unlit", "flat", "gouraud", "phong", "phong_map", "matcap")
TEXTURE_FILTERS = ("nearest", "bilinear", "trilinear")
TEXTURE_WRAPS = ("repeat", "clamp", "mirror")
NORMAL_MAP_SPACES = ("tangent", "object")
#: The filter of a ``texture``, ``specular_map`` and ``matcap`` unless given (the contract's)
#: and of a ``normal_map`` and ``bump_map`` (an extension: mipmaps average normals and
#: heights away, so these maps are not mipmapped unless asked).
DEFAULT_FILTER = "trilinear"
DEFAULT_DETAIL_FILTER = "bilinear"
#: ``phong_map_size``: the side in texels of the precomputed phong map.
PHONG_MAP_SIZES = (16, 4096)
VISIBILITY_MODES = ("zbuffer", "painter")
CULL_MODES = ("back", "front", "none")
MAX_IMAGE_SIZE = 65536
MAX_SAMPLES = 16
#: ``camera.up`` is rejected when the sine of its angle to the view direction is below
#: this: gluLookAt's basis (a normalised cross product) is meaningless there.
MIN_UP_SINE = 1e-9

OVERRIDE_SOURCE = "--set"


def _vec(*values):
    """A dataclass default factory for a float64 vector."""
    return field(default_factory=lambda: np.array(values, dtype=np.float64))


@dataclass
class ImageSpec:
    """The output image: size in pixels, background as linear RGB."""

    width: int = 640
    height: int = 480
    background: np.ndarray = _vec(0.0, 0.0, 0.0)


@dataclass
class Camera:
    """gluLookAt from ``eye`` toward ``target``; gluPerspective (``fov``, degrees,
    vertical) or glOrtho (``height`` world units spanned vertically)."""

    projection: str = "perspective"
    eye: np.ndarray = _vec(0.0, 0.0, 5.0)
    target: np.ndarray = _vec(0.0, 0.0, 0.0)
    up: np.ndarray = _vec(0.0, 1.0, 0.0)
    fov: float = 60.0
    height: float = 2.0
    near: float = 0.1
    far: float = 100.0


@dataclass
class Light:
    """One light. ``direction`` (the way the light travels, not normalised) is set for
    directional lights only, ``position`` for point lights only; ``attenuation`` [c, l, q]
    scales a point light by 1 / (c + l d + q d^2)."""

    type: str
    color: np.ndarray = _vec(1.0, 1.0, 1.0)
    direction: np.ndarray | None = None
    position: np.ndarray | None = None
    attenuation: np.ndarray = _vec(1.0, 0.0, 0.0)


@dataclass
class TextureSpec:
    """An image texture: the file (resolved against the scene's folder) and how to sample it."""

    image: pathlib.Path
    filter: str = DEFAULT_FILTER
    wrap: str = "repeat"
    scale: np.ndarray = _vec(1.0, 1.0)


@dataclass
class ProceduralSpec:
    """A procedural texture (an extension): ``{procedural: NAME, ...}``, a pattern of
    ``renderer.procedural.PATTERNS`` computed from the object-space position, so it needs
    no texture coordinates. It stands wherever a TextureSpec may, but for ``matcap`` and
    ``normal_map`` (a texture, specular map, bump map, or a texture given as diffuse or
    specular).

    ``params`` holds every parameter of the pattern, the defaults filled in: floats,
    ints, float64 (3,) arrays for vec3 and colour parameters, and an (n, 4) float64 array
    of [t, r, g, b] rows for a colour map; ``renderer.procedural.pack(name, params)``
    makes the kernels' row.
    """

    name: str
    params: dict = field(default_factory=dict)


@dataclass
class NormalMapSpec:
    """A normal map (an extension): its image, and whether its texels are normals in the
    tangent frame (``tangent``: the surface's T, B, N from its UVs) or in object space."""

    texture: TextureSpec
    space: str = "tangent"


@dataclass
class BumpMapSpec:
    """A bump map (an extension): a height image whose gradient, times ``strength``,
    tilts the normal."""

    texture: TextureSpec
    strength: float = 1.0


@dataclass
class Material:
    """Phong reflection parameters; ``ambient`` is ``diffuse`` unless given. ``name`` is the
    key in ``materials`` for named materials, None for inline and default ones.

    ``texture`` multiplies ``diffuse`` and ``ambient`` (a texture given as ``diffuse``
    lands here, with ``diffuse`` [1, 1, 1]). The extensions of the format:

    - ``specular_map``: a TextureSpec scaling ``specular`` per texel (a texture given as
      ``specular`` lands here, with ``specular`` [1, 1, 1]);
    - ``normal_map``: a NormalMapSpec, or ``bump_map``: a BumpMapSpec (never both);
    - ``phong_map_size``: the side of the precomputed lighting map of ``shading:
      phong_map`` (the directional and ambient lights for a distant viewer, indexed by
      the normal), used with that shading only;
    - ``matcap``: the TextureSpec of ``shading: matcap`` (indexed by the normal; set
      exactly when the shading is matcap).
    """

    name: str | None = None
    shading: str = "phong"
    diffuse: np.ndarray = _vec(0.8, 0.8, 0.8)
    ambient: np.ndarray | None = None
    specular: np.ndarray = _vec(0.0, 0.0, 0.0)
    shininess: float = 32.0
    texture: TextureSpec | None = None
    specular_map: TextureSpec | None = None
    normal_map: NormalMapSpec | None = None
    bump_map: BumpMapSpec | None = None
    phong_map_size: int = 256
    matcap: TextureSpec | None = None

    #: Not a field: the material key that gave a map where it is not the map's own key
    #: (``{"texture": "diffuse"}`` for a texture given as ``diffuse``), for messages.
    _given_as = types.MappingProxyType({})

    def __post_init__(self):
        if self.ambient is None:
            self.ambient = np.array(self.diffuse, dtype=np.float64)


@dataclass
class Transform:
    """Model transform M = T * Rz * Ry * Rx * S; ``rotate`` in degrees about x, y, z."""

    translate: np.ndarray = _vec(0.0, 0.0, 0.0)
    rotate: np.ndarray = _vec(0.0, 0.0, 0.0)
    scale: np.ndarray = _vec(1.0, 1.0, 1.0)


@dataclass
class SceneObject:
    """One entry of ``objects``: exactly one of ``mesh_path`` and ``primitive`` is set;
    ``primitive`` is (type, parameters with defaults filled); ``mesh`` is the loaded mesh."""

    key: str
    mesh_path: pathlib.Path | None
    primitive: tuple[str, dict] | None
    material: Material
    transform: Transform
    mesh: Mesh  # noqa: F821 (renderer.meshes.Mesh, imported lazily)
    inside_out: bool = False  # an extension: winding reversed and normals negated


@dataclass
class RenderSettings:
    """Pipeline switches: hidden-surface method, face culling, interpolation, supersampling."""

    visibility: str = "zbuffer"
    cull: str = "back"
    perspective_correct: bool = True
    samples: int = 1


@dataclass
class Scene:
    """A validated scene. ``lights_given`` is False when the file has no ``lights`` key
    and ``lights`` is the headlight."""

    source: str
    base_dir: pathlib.Path
    image: ImageSpec
    camera: Camera
    lights: list[Light]
    lights_given: bool
    materials: dict[str, Material]
    objects: list[SceneObject]
    render: RenderSettings


# --- entry points -------------------------------------------------------------------


def load_scene(path, overrides=()) -> Scene:
    """Read, override, validate and load the scene file at ``path``.

    ``overrides`` are ``"key.path=value"`` strings (values are YAML) applied to the raw data
    before validation. Raises SceneError, whose source is ``str(path)``.
    """
    source = str(path)
    path = pathlib.Path(path)
    try:
        text = path.read_bytes()
    except FileNotFoundError:
        raise SceneError(source, None, "file not found") from None
    except IsADirectoryError:
        raise SceneError(source, None, "is a directory, not a scene file") from None
    except OSError as err:
        raise SceneError(source, None, f"cannot read: {err.strerror or err}") from None
    data = _parse_yaml(text, source)
    return scene_from_dict(data, source, path.parent, overrides)


def scene_from_dict(data, source="<scene>", base_dir=".", overrides=()) -> Scene:
    """Validate already-parsed scene data; relative paths start at ``base_dir``.

    ``data`` is not modified (overrides copy what they change).
    """
    source = str(source)
    if data is None:
        raise SceneError(source, None, "empty scene; a scene needs at least 'objects'")
    if not isinstance(data, dict):
        raise SceneError(source, None, f"expected a mapping of scene keys, got {_show(data)}")
    data = _apply_overrides(data, overrides)
    try:
        return _scene(data, source, pathlib.Path(base_dir))
    except _Invalid as err:
        raise SceneError(source, err.where, err.message) from None


def describe(scene: Scene) -> list[str]:
    """Human-readable summary lines of a validated scene (for ``scanline validate``)."""
    image, camera, render = scene.image, scene.camera, scene.render
    lines = [f"image: {image.width} x {image.height}"]
    if camera.projection == "perspective":
        lines.append(f"camera: perspective, fov {camera.fov:g} degrees")
    else:
        lines.append(f"camera: orthographic, height {camera.height:g}")
    counts = [(kind, sum(light.type == kind for light in scene.lights)) for kind in LIGHT_TYPES]
    counted = ", ".join(f"{n} {kind}" for kind, n in counts if n)
    if not scene.lights:
        lines.append("no lights: lit materials render black")
    elif scene.lights_given:
        lines.append(f"lights: {counted}")
    else:
        lines.append(f"lights: headlight ({counted})")
    for obj in scene.objects:
        if obj.mesh_path is not None:
            source = f"mesh {_relative(obj.mesh_path, scene.base_dir)}"
        else:
            source = f"primitive {obj.primitive[0]}"
        triangles = len(obj.mesh.faces)
        material = obj.material
        shading = f"{material.shading} shading"
        if material.name is not None:
            shading += f" (material {material.name})"
        maps = ", ".join(_describe_maps(material, scene.base_dir)) or "no texture"
        plural = "" if triangles == 1 else "s"
        lines.append(f"{obj.key}: {source}, {triangles} triangle{plural}, {shading}, {maps}")
    plural = "" if render.samples == 1 else "s"
    interpolation = "perspective-correct" if render.perspective_correct else "affine"
    lines.append(
        f"render: {render.visibility}, cull {render.cull}, {interpolation}, "
        f"{render.samples}x{render.samples} sample{plural} per pixel"
    )
    return lines


def _describe_maps(material, base_dir):
    """``texture t.png (trilinear, repeat, scale 4x4)``, ... for each map a material uses."""

    def image(texture, *details):
        if isinstance(texture, ProceduralSpec):
            return _describe_procedural(texture, details)
        sampling = [*details, texture.filter, texture.wrap]
        if np.any(texture.scale != 1):
            sampling.append("scale " + "x".join(_compact(float(x)) for x in texture.scale))
        return f"{_relative(texture.image, base_dir)} ({', '.join(sampling)})"

    maps = []
    if material.texture is not None:
        maps.append("texture " + image(material.texture))
    if material.specular_map is not None:
        maps.append("specular map " + image(material.specular_map))
    if material.normal_map is not None:
        normal = material.normal_map
        maps.append("normal map " + image(normal.texture, f"{normal.space} space"))
    if material.bump_map is not None:
        bump = material.bump_map
        maps.append("bump map " + image(bump.texture, f"strength {_compact(bump.strength)}"))
    if material.shading == "phong_map":
        maps.append(f"phong map {material.phong_map_size}x{material.phong_map_size}")
    if material.matcap is not None:
        maps.append(f"matcap {_relative(material.matcap.image, base_dir)} (bilinear, clamp)")
    return maps


def _describe_procedural(spec, details):
    """``procedural marble (scale 2, octaves 6)``: ``details`` (a bump map's strength),
    then the number and vector parameters that differ from their defaults."""
    shown = list(details)
    for key, param in _procedural_module().PATTERNS[spec.name].params.items():
        value = spec.params.get(key, param.default)
        if param.kind in ("float", "int") and value != param.default:
            shown.append(f"{key} {_compact(float(value))}")
        elif param.kind == "vec3" and not np.array_equal(value, param.default):
            shown.append(f"{key} {_show(value)}")
    return f"procedural {spec.name}" + (f" ({', '.join(shown)})" if shown else "")


# --- YAML ---------------------------------------------------------------------------


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """Safe YAML loading (the C parser when available) where a key given twice in one
    mapping is an error instead of a silent overwrite."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = set()
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue  # `<<: *base` may be overridden by explicit keys
                key = self.construct_object(key_node, deep=True)
                try:
                    duplicate = key in seen
                    seen.add(key)
                except TypeError:
                    continue  # unhashable: the base class reports it
                if duplicate:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {_show(key)}", key_node.start_mark
                    )
        return super().construct_mapping(node, deep)


# YAML 1.1 (PyYAML) reads 1e-3 and 1e6 as text; scenes mean numbers, as YAML 1.2 does.
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^[-+]?(?:[0-9][0-9_]*\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                  |[0-9][0-9_]*[eE][-+]?[0-9]+
                  |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                  |\.(?:inf|Inf|INF))$
                  |^\.(?:nan|NaN|NAN)$""", re.X),
    list("-+0123456789."),
)


def _parse_yaml(text, source):
    """Parse YAML bytes or text; a syntax error is a SceneError at ``line N``."""
    try:
        return yaml.load(text, Loader=_Loader)
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        where = f"line {mark.line + 1}" if mark is not None else None
        raise SceneError(source, where, _one_line(err.problem or err.context or str(err))) from None
    except yaml.YAMLError as err:  # ReaderError: bytes that are not text
        raise SceneError(source, None, str(err).strip().splitlines()[0]) from None


# --- overrides ----------------------------------------------------------------------


_MISSING = object()


def _apply_overrides(data, overrides):
    """Apply ``key.path=value`` strings in order; return new data, sharing unchanged parts."""
    if isinstance(overrides, str):
        overrides = (overrides,)
    for text in overrides:
        data = _apply_override(data, text)
    return data


def _apply_override(data, text):
    if not isinstance(text, str):
        raise SceneError(OVERRIDE_SOURCE, None, f"expected key.path=value, got {_show(text)}")
    keypath, equals, raw = text.partition("=")
    keypath = keypath.strip()
    if not equals or not keypath:
        raise SceneError(OVERRIDE_SOURCE, _label(text), "expected key.path=value, e.g. camera.fov=45")
    tokens = _parse_keypath(keypath)
    where = _label(keypath)
    try:
        value = yaml.load(raw, Loader=_Loader)
    except yaml.YAMLError as err:
        problem = getattr(err, "problem", None) or getattr(err, "reason", None) or str(err)
        raise SceneError(OVERRIDE_SOURCE, where, f"cannot parse the value: {_one_line(problem)}") from None
    return _set_path(data, tokens, value, where)


def _parse_keypath(keypath):
    """``objects[0].material.diffuse`` -> ['objects', 0, 'material', 'diffuse']."""
    tokens = []
    for part in keypath.split("."):
        name, bracket, rest = part.partition("[")
        name = name.strip()
        if not name:
            raise _bad_keypath(keypath)
        tokens.append(name)
        indices = bracket + rest
        while indices:
            close = indices.find("]")
            digits = indices[1:close].strip()
            if close < 0 or not (digits.isascii() and digits.isdigit()):
                raise _bad_keypath(keypath)
            tokens.append(int(digits))
            indices = indices[close + 1:].strip()
            if indices and not indices.startswith("["):
                raise _bad_keypath(keypath)
    return tokens


def _bad_keypath(keypath):
    return SceneError(
        OVERRIDE_SOURCE, _label(keypath),
        "not a key path; expected names and [index] joined by dots, e.g. objects[0].material.diffuse",
    )


def _set_path(root, tokens, value, keypath):
    """Copy the containers along ``tokens``, creating missing mappings, and set the value;
    ``keypath`` is the override's key path, for messages."""
    root = dict(root)
    node, here = root, ""
    for i, token in enumerate(tokens):
        last = i == len(tokens) - 1
        if isinstance(token, int):
            if not isinstance(node, list):
                raise SceneError(OVERRIDE_SOURCE, keypath, f"{here} is {_show(node)}, not a list")
            if token >= len(node):
                entries = "1 entry" if len(node) == 1 else f"{len(node)} entries"
                raise SceneError(
                    OVERRIDE_SOURCE, keypath, f"index {token} out of range: {here} has {entries}"
                )
            child = node[token]
        else:
            if not isinstance(node, dict):
                raise SceneError(
                    OVERRIDE_SOURCE, keypath, f"{here} is {_show(node)}, not a mapping"
                )
            child = node.get(token, _MISSING)
        if last:
            node[token] = value
            break
        if child is _MISSING:
            child = [] if isinstance(tokens[i + 1], int) else {}
            node[token] = child
        elif isinstance(child, (dict, list)):
            child = type(child)(child)
            node[token] = child
        node = child
        here = _item(here, token) if isinstance(token, int) else _join(here, token)
    return root


# --- validation: the scene's nodes --------------------------------------------------


class _Invalid(Exception):
    """A bad value at a key path; scene_from_dict adds the source to make a SceneError."""

    def __init__(self, where, message):
        super().__init__(where, message)
        self.where = where
        self.message = message


_TOP_KEYS = ("image", "camera", "lights", "materials", "objects", "render")


def _scene(data, source, base_dir):
    _fields(data, "", dict.fromkeys(_TOP_KEYS, _as_is))
    image = _image(data.get("image", {}), "image")
    camera = _camera(data.get("camera", {}), "camera")
    lights_given = "lights" in data
    lights = _lights(data["lights"], "lights") if lights_given else _headlight(camera)
    render = _render(data.get("render", {}), "render")
    materials = _materials(data.get("materials", {}), "materials", base_dir)
    if "objects" not in data:
        raise _Invalid("objects", "required key is missing; a scene needs at least one object")
    objects = _objects(data["objects"], "objects", base_dir, materials)
    return Scene(
        source=source, base_dir=base_dir, image=image, camera=camera, lights=lights,
        lights_given=lights_given, materials=materials, objects=objects, render=render,
    )


def _image(node, path):
    return ImageSpec(**_fields(node, path, {
        "width": lambda v, w: _integer(v, w, 1, MAX_IMAGE_SIZE),
        "height": lambda v, w: _integer(v, w, 1, MAX_IMAGE_SIZE),
        "background": _color,
    }))


def _camera(node, path):
    camera = Camera(**_fields(node, path, {
        "projection": lambda v, w: _choice(v, w, PROJECTIONS),
        "eye": _vector,
        "target": _vector,
        "up": _vector,
        "fov": lambda v, w: _number(v, w, 0, 180, exclusive=True),
        "height": lambda v, w: _number(v, w, low=0, exclusive=True),
        "near": lambda v, w: _number(v, w, low=0, exclusive=True),
        "far": _number,
    }))
    if camera.far <= camera.near:
        near, far = node.get("near", camera.near), node.get("far", camera.far)
        raise _Invalid(_join(path, "far"), f"must be greater than near ({_show(near)}), got {_show(far)}")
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


def _light(node, path):
    """``{type: ambient|directional|point, ...}``; each type takes only its own keys."""
    if not isinstance(node, dict):
        raise _Invalid(path, f"expected a light mapping, got {_show(node)}")
    if "type" not in node:
        raise _Invalid(_join(path, "type"), "required key is missing; one of " + ", ".join(LIGHT_TYPES))
    kind = _choice(node["type"], _join(path, "type"), LIGHT_TYPES)
    checkers = {"type": _as_is, "color": _color}
    required = None
    if kind == "directional":
        checkers["direction"] = _direction
        required = "direction"
    elif kind == "point":
        checkers.update(position=_vector, attenuation=_attenuation)
        required = "position"
    light = f"{_article(kind)} {kind} light"
    fields = _fields(node, path, checkers, takes=light)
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


def _material(node, path, base_dir, name=None):
    if not isinstance(node, dict):
        raise _Invalid(path, f"expected a material mapping, got {_show(node)}")
    fields = _fields(node, path, {
        "shading": lambda v, w: _choice(v, w, SHADING_MODES),
        "diffuse": lambda v, w: _texture(v, w, base_dir) if _is_texture(v) else _color(v, w),
        "ambient": _ambient,
        "specular": lambda v, w: _texture(v, w, base_dir) if _is_texture(v) else _specular(v, w),
        "shininess": lambda v, w: _number(v, w, low=0),
        "texture": lambda v, w: _texture(v, w, base_dir),
        "specular_map": lambda v, w: _texture(v, w, base_dir),
        "normal_map": lambda v, w: _normal_map(v, w, base_dir),
        "bump_map": lambda v, w: _bump_map(v, w, base_dir),
        "phong_map_size": lambda v, w: _integer(v, w, *PHONG_MAP_SIZES),
        "matcap": lambda v, w: _matcap(v, w, base_dir),
    })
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
    material = Material(name=name, **fields)
    if given_as:
        material._given_as = types.MappingProxyType(given_as)
    return material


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


def _texture(node, path, base_dir, procedural=True):
    """``texture: file.png`` or ``texture: {image, filter, wrap, scale}``; null: none.
    The same for ``specular_map``, ``matcap`` and a texture ``diffuse`` or ``specular``.
    Where ``procedural`` (all but ``matcap``), ``{procedural: NAME, ...}`` gives a
    ProceduralSpec (see ``_procedural``)."""
    if node is None:
        return None
    if procedural and _is_procedural(node):
        return _procedural(node, path, {}, "texture")[0]
    return TextureSpec(**_texture_fields(node, path, base_dir, "a texture", {}, DEFAULT_FILTER))


def _normal_map(node, path, base_dir):
    """``normal_map: file.png`` or ``{image, space, filter, wrap, scale}``; null: none."""
    if node is None:
        return None
    fields = _texture_fields(
        node, path, base_dir, "a normal map",
        {"space": lambda v, w: _choice(v, w, NORMAL_MAP_SPACES)}, DEFAULT_DETAIL_FILTER,
    )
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
    strength = {"strength": lambda v, w: _number(v, w, low=0)}
    if _is_procedural(node):
        spec, fields = _procedural(node, path, strength, "bump map")
        return BumpMapSpec(texture=spec, strength=fields.get("strength", 1.0))
    fields = _texture_fields(node, path, base_dir, "a bump map", strength, DEFAULT_DETAIL_FILTER)
    if fields["filter"] != "bilinear":
        raise _Invalid(_join(path, "filter"), "a bump map is sampled bilinear (its gradient "
                       f"needs continuous heights), got {_show(fields['filter'])}")
    strength = fields.pop("strength", 1.0)
    return BumpMapSpec(texture=TextureSpec(**fields), strength=strength)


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
        return {"image": _existing_file(node, path, base_dir), "filter": default_filter}
    if not isinstance(node, dict):
        raise _Invalid(path, f"expected an image path or {noun} mapping, got {_show(node)}")
    fields = _fields(node, path, {
        "image": lambda v, w: _existing_file(v, w, base_dir),
        **extra,
        "filter": lambda v, w: _choice(v, w, TEXTURE_FILTERS),
        "wrap": lambda v, w: _choice(v, w, TEXTURE_WRAPS),
        "scale": lambda v, w: _broadcast(v, w, 2),
    })
    if "image" not in fields:
        raise _Invalid(_join(path, "image"), "required key is missing")
    fields.setdefault("filter", default_filter)
    return fields


def _is_procedural(node):
    """Whether a map's value is the procedural form ``{procedural: NAME, ...}``."""
    return isinstance(node, dict) and "procedural" in node


def _procedural_module():
    """``renderer.procedural``, imported on first use (it imports Numba)."""
    from . import procedural

    return procedural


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
    checkers = {"procedural": _as_is, **extra}
    for key, param in spec.params.items():
        checkers[key] = lambda v, w, param=param: _pattern_parameter(v, w, param)
    fields = _fields(node, path, checkers, takes=f"{_article(name)} {name} {noun}")
    params = {key: _pattern_default(param) for key, param in spec.params.items()}
    params.update((key, value) for key, value in fields.items() if key in spec.params)
    given = {key: value for key, value in fields.items() if key in extra}
    return ProceduralSpec(name=name, params=params), given


def _pattern_parameter(value, where, param):
    """A pattern parameter of ``param.kind`` (``renderer.procedural.Param``)."""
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
    raise ValueError(f"pattern parameter kind {param.kind!r} is not one of float, int, "
                     "vec3, colour, colourmap")


def _pattern_default(param):
    """A pattern parameter's default as a given value of its kind would be."""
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


def _objects(node, path, base_dir, materials):
    if not isinstance(node, list):
        raise _Invalid(path, f"expected a list of objects, got {_show(node)}")
    if not node:
        raise _Invalid(path, "must be a non-empty list; a scene needs at least one object")
    # Validate every object before loading any mesh: bad input fails fast.
    objects = [_object(item, _item(path, i), base_dir, materials) for i, item in enumerate(node)]
    _load_meshes(objects)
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


def _object(node, key, base_dir, materials):
    """One object, validated; its ``mesh`` is left None for ``_load_meshes``."""
    if not isinstance(node, dict):
        raise _Invalid(key, f"expected an object mapping, got {_show(node)}")
    checkers = {
        "mesh": lambda v, w: _existing_file(v, w, base_dir),
        "primitive": _primitive,
        "material": lambda v, w: _object_material(v, w, base_dir, materials),
        "transform": _transform,
        "inside_out": _boolean,
    }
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
    checkers = {"type": _as_is}
    for name, param in spec.params.items():
        checkers[name] = lambda v, w, param=param: _parameter(v, w, param)
    params = {name: _default(param) for name, param in spec.params.items()}
    params.update(_fields(node, path, checkers, takes=f"{_article(kind)} {kind} primitive"))
    del params["type"]
    return kind, params


def _parameter(value, where, param):
    """A primitive parameter of ``param.kind`` within [param.min, param.max]."""
    if param.kind == "float":
        return _number(value, where, param.min, param.max)
    if param.kind == "int":
        return _integer(value, where, param.min, param.max)
    if param.kind == "vec3":
        vector = _vector(value, where)
        if (param.min is not None and np.any(vector < param.min)) or (
            param.max is not None and np.any(vector > param.max)
        ):
            bounds = _range_text(param.min, param.max, False)
            raise _Invalid(where, f"components {bounds}, got {_show(value)}")
        return vector
    raise ValueError(f"primitive parameter kind {param.kind!r} is not float, int or vec3")


def _default(param):
    """A parameter's default, as a given value of its kind would be (vec3: float64 array)."""
    if param.kind == "vec3":
        return np.array(param.default, dtype=np.float64)
    return param.default


def _transform(node, path):
    return Transform(**_fields(node, path, {
        "translate": _vector,
        "rotate": _vector,
        "scale": _scale,
    }))


def _render(node, path):
    return RenderSettings(**_fields(node, path, {
        "visibility": lambda v, w: _choice(v, w, VISIBILITY_MODES),
        "cull": lambda v, w: _choice(v, w, CULL_MODES),
        "perspective_correct": _boolean,
        "samples": lambda v, w: _integer(v, w, 1, MAX_SAMPLES),
    }))


# --- meshes -------------------------------------------------------------------------


def _meshes_module():
    """``renderer.meshes``, imported on first use (it imports trimesh only for non-OBJ files)."""
    from . import meshes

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


# --- validation: values -------------------------------------------------------------


def _fields(node, path, checkers, takes=None):
    """Check that ``node`` is a mapping whose keys are all in ``checkers``
    ({key: checker(value, where)}); return {key: checked value} for the keys it gives."""
    _known_keys(node, path, checkers, takes)
    return {key: checkers[key](value, _join(path, key)) for key, value in node.items()}


def _known_keys(node, path, allowed, takes=None):
    """Check that ``node`` is a mapping with no key outside ``allowed``; ``takes`` names
    the node in the message (``an ambient light``)."""
    if not isinstance(node, dict):
        raise _Invalid(path, f"expected a mapping, got {_show(node)}")
    for key in node:
        if not isinstance(key, str) or key not in allowed:
            raise _Invalid(_join(path, _label(key)), _unknown_key(key, list(allowed), takes))


def _unknown_key(key, allowed, takes):
    close = difflib.get_close_matches(key, allowed, n=1) if isinstance(key, str) else []
    if close:
        return f"unknown key; did you mean {close[0]!r}?"
    listed = ", ".join(allowed)
    return f"unknown key; {takes} takes {listed}" if takes else f"unknown key; expected one of {listed}"


def _is_number(value):
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
        value, (bool, np.bool_)
    )


def _float(value):
    try:
        return float(value)
    except OverflowError:  # an integer beyond float range
        return math.copysign(math.inf, value)


def _number(value, where, low=None, high=None, exclusive=False):
    """A finite number in [low, high] (or (low, high) when ``exclusive``), as float."""
    if not _is_number(value):
        raise _Invalid(where, f"expected a number, got {_show(value)}{_exponent_hint(value)}")
    number = _float(value)
    if not math.isfinite(number):
        raise _Invalid(where, f"must be finite, got {_show(value)}")
    if exclusive:
        inside = (low is None or number > low) and (high is None or number < high)
    else:
        inside = (low is None or number >= low) and (high is None or number <= high)
    if not inside:
        raise _Invalid(where, f"{_range_text(low, high, exclusive)}, got {_show(value)}")
    return number


def _integer(value, where, low=None, high=None):
    """An integer in [low, high]; an integral float (2.0) counts."""
    if isinstance(value, (float, np.floating)) and math.isfinite(value) and float(value).is_integer():
        value = int(value)
    if not isinstance(value, (int, np.integer)) or isinstance(value, (bool, np.bool_)):
        raise _Invalid(where, f"expected an integer, got {_show(value)}")
    number = int(value)
    if (low is not None and number < low) or (high is not None and number > high):
        raise _Invalid(where, f"{_range_text(low, high, False)}, got {_show(value)}")
    return number


def _range_text(low, high, exclusive):
    if low is not None and high is not None:
        return f"must be between {_show(low)} and {_show(high)}"
    if low is not None:
        return f"must be {'>' if exclusive else '>='} {_show(low)}"
    return f"must be {'<' if exclusive else '<='} {_show(high)}"


def _boolean(value, where):
    if not isinstance(value, (bool, np.bool_)):
        raise _Invalid(where, f"expected true or false, got {_show(value)}")
    return bool(value)


def _choice(value, where, choices):
    if not isinstance(value, str) or value not in choices:
        raise _Invalid(where, f"must be one of {', '.join(choices)}, got {_show(value)}")
    return value


def _vector(value, where, size=3):
    """``size`` finite numbers as a float64 array."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)) or len(value) != size or not all(map(_is_number, value)):
        raise _Invalid(where, f"expected a list of {size} numbers, got {_show(value)}{_exponent_hint(value)}")
    vector = np.array([_float(x) for x in value], dtype=np.float64)
    if not np.all(np.isfinite(vector)):
        raise _Invalid(where, f"must be finite, got {_show(value)}")
    return vector


def _as_is(value, where):
    """For keys checked by their node's own function."""
    return value


def _direction(value, where):
    """A direction: 3 finite numbers, not all zero."""
    direction = _vector(value, where)
    if not np.any(direction):
        raise _Invalid(where, f"must be non-zero, got {_show(value)}")
    return direction


def _attenuation(value, where):
    """[constant, linear, quadratic]: 3 numbers >= 0, not all zero."""
    attenuation = _vector(value, where)
    if np.any(attenuation < 0):
        raise _Invalid(where, f"components must be >= 0, got {_show(value)}")
    if not np.any(attenuation):
        raise _Invalid(where, f"must not be all zero, got {_show(value)}")
    return attenuation


def _color(value, where):
    """Linear RGB: 3 finite numbers >= 0."""
    color = _vector(value, where)
    if np.any(color < 0):
        raise _Invalid(where, f"components must be >= 0, got {_show(value)}")
    return color


def _broadcast(value, where, size=3):
    """A number s (meaning [s] * size) or ``size`` numbers."""
    if _is_number(value):
        return np.full(size, _number(value, where))
    return _vector(value, where, size)


def _specular(value, where):
    """A colour, or a number s >= 0 meaning [s, s, s]."""
    if _is_number(value):
        return np.full(3, _number(value, where, low=0))
    return _color(value, where)


def _scale(value, where):
    """A number or 3 numbers, none of them zero."""
    scale = _broadcast(value, where)
    if not np.all(scale):
        noun = "must be non-zero" if _is_number(value) else "components must be non-zero"
        raise _Invalid(where, f"{noun}, got {_show(value)}")
    return scale


def _existing_file(value, where, base_dir):
    """A path relative to the scene's folder (or absolute) naming an existing file."""
    if isinstance(value, pathlib.PurePath):
        value = str(value)
    if not isinstance(value, str) or not value:
        raise _Invalid(where, f"expected a file path, got {_show(value)}")
    path = base_dir / value
    if not path.is_file():
        problem = "not a file" if path.exists() else "file not found"
        raise _Invalid(where, f"{problem}: {_label(value)}")
    return path


# --- messages -----------------------------------------------------------------------


def _join(path, key):
    return f"{path}.{key}" if path else str(key)


def _item(path, index):
    return f"{path}[{index}]"


def _article(word):
    return "an" if word[:1] in "aeiou" else "a"


def _label(key):
    """A key or name as it can stand in a one-line message."""
    return key if isinstance(key, str) and key.isprintable() and key.strip() == key else _show(key)


def _one_line(text):
    text = str(text)
    return " ".join(text.split()) if "\n" in text or "\r" in text else text


def _exponent_hint(value):
    """PyYAML (YAML 1.1) reads 1e-3 as text; say so when that is the likely mistake."""
    texts = value if isinstance(value, (list, tuple)) else [value]
    for text in texts:
        if isinstance(text, str) and "e" in text.lower():
            try:
                float(text)
            except ValueError:
                continue
            return " (YAML reads 1e-3 as text: write 1.0e-3)"
    return ""


_SHOW_LIMIT = 80


def _show(value):
    """A value as the scene would spell it, one line, cut at ``_SHOW_LIMIT`` characters."""
    text = _spell(value)
    return text if len(text) <= _SHOW_LIMIT else text[: _SHOW_LIMIT - 3] + "..."


def _spell(value):
    if value is None:
        return "null"
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, np.ndarray):
        return "[" + ", ".join(_compact(float(x)) for x in value.ravel()) + "]"
    if isinstance(value, np.generic):
        return _spell(value.item())
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_spell(item) for item in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_spell(k)}: {_spell(v)}" for k, v in value.items()) + "}"
    return repr(value)


def _compact(number):
    """A computed float without a trailing .0 when integral (5.0 -> 5)."""
    return str(int(number)) if number.is_integer() and abs(number) < 1e16 else repr(number)


def _relative(path, base_dir):
    try:
        return str(path.relative_to(base_dir))
    except ValueError:
        return str(path)

