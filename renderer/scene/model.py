"""The validated scene: plain dataclasses, their defaults, and the format's limits.

Every node of the YAML (SCENE_FORMAT.md) becomes one of these (``renderer.scene.nodes``
builds them); the defaults of the format live here, in the fields. The renderer reads
only these, never the raw YAML.
"""
from __future__ import annotations

import pathlib
import types
from dataclasses import dataclass, field

import numpy as np

#: The filter of a ``texture``, ``specular_map`` and ``matcap`` unless given (the contract's)
#: and of a ``normal_map`` and ``bump_map`` (an extension: mipmaps average normals and
#: heights away, so these maps are not mipmapped unless asked).
DEFAULT_FILTER = "trilinear"
DEFAULT_DETAIL_FILTER = "bilinear"
#: ``phong_map_size``: the side in texels of the precomputed phong map.
PHONG_MAP_SIZES = (16, 4096)
MAX_IMAGE_SIZE = 65536
MAX_SAMPLES = 16
MAX_FRAMES = 1_000_000


def _vec(*values):
    """A dataclass default factory for a float64 vector."""
    return field(default_factory=lambda: np.array(values, dtype=np.float64))


@dataclass
class ImageSpec:
    """The output image: size in pixels, background as linear RGB; ``color_space``
    (linear: texels and pixels as version 1; srgb: colour textures decoded, pixels
    encoded), ``exposure`` in stops and ``tonemap`` (clamp or reinhard)."""

    width: int = 640
    height: int = 480
    background: np.ndarray = _vec(0.0, 0.0, 0.0)
    color_space: str = "linear"
    exposure: float = 0.0
    tonemap: str = "clamp"

    @property
    def maps_colour(self):
        """Whether the output stage does more than version 1's clamp and round."""
        return (self.color_space != "linear" or self.tonemap != "clamp"
                or self.exposure != 0.0)


@dataclass
class Camera:
    """gluLookAt from ``eye`` toward ``target``; gluPerspective (``fov``, degrees,
    vertical) or glOrtho (``height`` world units spanned vertically); or ``projection:
    opencv``, a pinhole camera given by ``K`` (3, 3) in pixels, ``R`` (3, 3) and ``t`` (3,)
    with x_cam = R x_world + t in OpenCV's camera axes (x right, y down, z forward).

    For an opencv camera the loader fills ``eye`` (-R^T t), ``target`` (eye + R^T
    (0, 0, 1)) and ``up`` (-R^T (0, 1, 0)) as derived values for code that reads a
    look-at camera; the renderer builds its matrices from K, R and t
    (``renderer.transforms.camera_matrices``). K, R and t are None otherwise."""

    projection: str = "perspective"
    eye: np.ndarray = _vec(0.0, 0.0, 5.0)
    target: np.ndarray = _vec(0.0, 0.0, 0.0)
    up: np.ndarray = _vec(0.0, 1.0, 0.0)
    fov: float = 60.0
    height: float = 2.0
    near: float = 0.1
    far: float = 100.0
    K: np.ndarray | None = None
    R: np.ndarray | None = None
    t: np.ndarray | None = None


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
    shadow: ShadowSpec | None = None   # directional and point lights: cast shadows


#: ``shadow.resolution``: the side of a shadow map in texels (a point light's cube has
#: six faces of this side), and its default per light type.
SHADOW_RESOLUTIONS = {"directional": (16, 8192), "point": (16, 4096)}
DEFAULT_SHADOW_RESOLUTION = {"directional": 2048, "point": 1024}
#: ``shadow.kernel``: the side of the PCF tap grid.
SHADOW_KERNELS = (1, 9)
SHADOW_FILTERS = ("none", "pcf")


@dataclass
class ShadowSpec:
    """A light's shadow map (``shadow: true`` or a mapping; see renderer/shadows.py).

    resolution : texels a side (a point light: of each of its cube's six faces)
    bias       : constant depth offset, in texels of the map (its world size where the
                 point is looked up)
    slope_bias : depth offset in texels times tan(angle of incidence), the
                 slope-scaled part that keeps grazing surfaces free of acne
    filter     : none (one texel) or pcf (kernel x kernel taps, each bilinear-weighted)
    """

    resolution: int
    bias: float = 1.0
    slope_bias: float = 1.0
    filter: str = "pcf"
    kernel: int = 3


@dataclass
class TextureSpec:
    """An image texture: the file (resolved against the scene's folder) and how to sample it."""

    image: pathlib.Path
    filter: str = DEFAULT_FILTER
    wrap: str = "repeat"
    scale: np.ndarray = _vec(1.0, 1.0)
    alpha: bool = False   # a colour texture's alpha multiplies the material's opacity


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

    Transparency (the contract's version 2): ``opacity`` in [0, 1], times the colour
    texture's alpha where it has ``alpha: true``; with ``alpha_cutoff`` a fragment whose
    opacity is below it is discarded and the others are opaque, otherwise a material
    whose opacity can be below 1 is ``transparent`` (blended, drawn last).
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
    opacity: float = 1.0
    alpha_cutoff: float | None = None

    #: Not a field: the material key that gave a map where it is not the map's own key
    #: (``{"texture": "diffuse"}`` for a texture given as ``diffuse``), for messages.
    _given_as = types.MappingProxyType({})

    def __post_init__(self):
        if self.ambient is None:
            self.ambient = np.array(self.diffuse, dtype=np.float64)

    @property
    def alpha_map(self):
        """Whether the colour texture's alpha multiplies the opacity (an image texture
        with ``alpha: true``)."""
        return isinstance(self.texture, TextureSpec) and self.texture.alpha

    @property
    def transparent(self):
        """Blended and drawn after the opaque triangles: no ``alpha_cutoff``, and an
        opacity below 1 or an alpha texture."""
        return self.alpha_cutoff is None and (self.opacity < 1.0 or self.alpha_map)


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
class Animation:
    """A scene's ``animation`` section: frames 0 .. ``frames`` - 1 at ``fps``; over them
    the eye turns ``degrees`` about the target; ``keys`` maps a ``--set`` key path to its
    [(frame, value), ...] sorted by frame. ``data`` is the scene's data (its ``--set``
    overrides applied) without the section: frame f is that data with every keyed value
    of f set, validated (renderer.animation)."""

    frames: int = 1
    fps: float = 24.0
    degrees: float = 0.0
    keys: dict = field(default_factory=dict)
    data: dict = field(default_factory=dict)
    #: The meshes built for the scene and its key frames, for the frames to reuse.
    meshes: dict = field(default_factory=dict, repr=False, compare=False)


@dataclass
class Scene:
    """A validated scene. ``lights_given`` is False when the file has no ``lights`` key
    and ``lights`` is the headlight. ``warnings`` are one-line messages (``scene.yaml:
    objects[0].material.specular: ignored: ...``) about settings that have no effect;
    ``load_scene`` prints them on standard error."""

    source: str
    base_dir: pathlib.Path
    image: ImageSpec
    camera: Camera
    lights: list[Light]
    lights_given: bool
    materials: dict[str, Material]
    objects: list[SceneObject]
    render: RenderSettings
    warnings: list[str] = field(default_factory=list)
    animation: Animation | None = None   # None: a still, one frame
