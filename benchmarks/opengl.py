"""An OpenGL reference renderer of our scenes: moderngl on Mesa's llvmpipe, headless (EGL).

    from renderer.benchmarks.opengl import GLRenderer
    gl = GLRenderer()
    ok, reason = gl.available()          # (False, "why") when moderngl or EGL cannot start
    image = gl.render(scene)             # (H, W, 3) uint8, row 0 at the top, like ours
    gl.last_seconds                      # clear + draw + glFinish, no upload or compile

It draws what ``renderer.render`` draws from the same input, so that the two images can
be compared pixel for pixel (benchmarks/compare_gl.py, tests/test_opengl.py):

- the same world-space arrays (``pipeline._gather``), material rows with the effective
  modes (``pipeline._material_table``) and light tables (``shading.light_tables``);
- the same view and projection matrices, with clip-space y negated in the vertex shader
  (SCENE_FORMAT.md, Conventions): GL's window row y is then our image row y, the first
  row glReadPixels returns is the top of the image, and clockwise GL winding is front;
- ``visibility: zbuffer``: depth test GL_LESS, depth cleared to 1.0, a 32-bit float depth
  buffer where the driver takes one; ``painter``: no depth test, faces sorted by the
  eye-space depth of their centroids, farthest first, stably (GL draws the primitives
  of one draw call in order);
- ``render.cull``: GL face culling with front = clockwise after the y flip;
- the contract's shading formula written again here, independently of
  ``renderer.shading``: in GLSL (float32) per vertex for ``gouraud`` and per pixel for
  ``phong`` (normalised vertex normals, interpolated, renormalised), and in numpy
  (float64) per face for ``flat`` (face normal and centroid, read in the fragment shader
  through gl_PrimitiveID); ``unlit`` is the material's diffuse colour;
- one draw call per run of consecutive faces (in drawing order) with one material, by a
  program made for that material's mode and the scene's light counts (like our kernel
  variants), with the material and the lights as uniforms;
- ``perspective_correct: false``: ``noperspective`` varyings;
- ``samples: s``: an s*W x s*H float32 (RGBA32F) framebuffer, each sample clamped to
  [0, 1], box-filtered in float64 and written as floor(255 c + 0.5);
- textures (SCENE_FORMAT.md, "Texture space", and the map keys of README.md): one
  ``sampler2D`` per map, a GL_RGB32F texture of our decoded texels
  (``renderer.textures.load_texture(...).levels``, rows bottom to top, which is GL's row
  order) so that GL filters exactly our values; ``wrap`` is GL_REPEAT, GL_CLAMP_TO_EDGE
  or GL_MIRRORED_REPEAT; ``filter`` GL_NEAREST, GL_LINEAR, or GL_LINEAR_MIPMAP_LINEAR
  (magnification GL_LINEAR) with every mip level uploaded from our box-filtered pyramid;
  GL selects the level (lambda) itself. The uv scale multiplies the interpolated uv in
  the fragment shader, so GL's derivatives include it;
- shading with maps, in the fragment shader: colour = T * D + Ts * S with T the colour
  texture, Ts the specular map, D the ambient-plus-diffuse light and S the specular
  light, kept apart everywhere: ``phong`` per pixel, ``gouraud`` as two varyings
  computed per vertex, ``flat`` as a D and an S per face; ``unlit``: T * diffuse;
- normal maps (``phong``, ``phong_map``, ``matcap`` only): m = 2 texel - 1; tangent
  space n' = T m.x + B m.y + N m.z, T the interpolated vertex tangent made orthogonal to
  N (Gram-Schmidt), B = sign(handedness) N x T; object space n' = (inverse transpose of
  the model matrix, negated for ``inside_out``) m; bump maps n' = N - strength (dh/du T
  + dh/dv B), h the mean of r, g, b, by central differences one texel apart in the
  scaled coordinates (``textureLod`` at level 0, with the bump map's own filter);
- ``phong_map``: renderer.lightmaps.phong_map's D and S arrays, ``matcap``: the image's
  level 0, each GL_LINEAR with GL_CLAMP_TO_EDGE, looked up at (0.5, 0.5) + 0.5 (n_x,
  n_y) of the view-space normal (the renderer's documented lookup: one bilinear sample
  whatever the matcap's ``filter``).

Known differences from ours: llvmpipe snaps vertices to 1/256 pixel and shades in
float32, so edge pixels and the last bit of a colour may differ. With
``perspective_correct: false`` GL is no reference where triangles are clipped: the
contract interpolates clipped vertices in clip space, GL in window space, and llvmpipe
(Mesa 22.3) gives NaN ``noperspective`` varyings on triangles it clips (a constant normal
comes out NaN, and the pixel shows the ambient term only). Trilinear filtering: GL takes
lambda per 2x2 quad from finite differences of the texture coordinates, and llvmpipe
computes it as half the ``lp_build_fast_log2`` (piecewise-linear) of rho^2: exact where
rho^2 is a power of two, off by up to about 0.04 between. Ours is exact per pixel, so
where two levels blend the blend weight differs by a few hundredths: measured at most
7/255 on the horizon of scenes/textures_filters.yaml, none over 8/255; given our analytic
lambda (``textureLod``) GL agrees there to 1/255. Nearest and bilinear filtering, even at
pixel centres exactly on texel edges, agree to the last bit or one level: float32
textures take llvmpipe's float sampling path, not its 8-bit fixed-point weights.

Needs ``pip install moderngl`` and Mesa's EGL and llvmpipe with the GL dispatch library
(Debian: libegl1 libegl-mesa0 libgl1-mesa-dri libgl1).
"""
import os
import statistics
import time
from typing import NamedTuple

import numpy as np

from renderer import lightmaps, pipeline, shading, textures, transforms, variants
from renderer.colour import encode as srgb_encode

# Each run of faces with one material is drawn by a program made for that material's
# shading mode, maps and the scene's lights, like our kernel variants (renderer/variants.py):
# light counts and switches are compile-time constants, the material and the lights are
# uniforms. llvmpipe compiles a shader once per state, and constant loop bounds and
# uniform (not per-fragment) material data keep its fragment code short.
_GLSL_HEADER = """#version 430
#define MODE_{mode}
#define N_DIR {n_dir}
#define N_POINT {n_point}
#define ORTHO {ortho}
#define SPECULAR {specular}
#define NEED_POS {need_pos}
#define INTERP {interp}
#define TEXTURE {texture}
#define SPEC_MAP {spec_map}
#define NORMAL_MAP {normal_map}
#define BUMP_MAP {bump_map}
#define LIGHT_MAP_S {light_map_s}
#define NEED_UV (TEXTURE || SPEC_MAP || NORMAL_MAP || BUMP_MAP)
#define NEED_TANGENT (NORMAL_MAP == 1 || BUMP_MAP)
#if defined(MODE_PHONG) || defined(MODE_PHONG_MAP) || defined(MODE_MATCAP)
#define PER_PIXEL 1
#else
#define PER_PIXEL 0
#endif
"""

# The contract's Phong reflection model (SCENE_FORMAT.md, "Shading"), in world space,
# with the light that a texture multiplies (D: ambient and diffuse) apart from the
# specular light S that a specular map multiplies.
_GLSL_SHADE = """
uniform vec3 u_kd;            // diffuse
uniform vec3 u_ka;            // ambient
uniform vec3 u_ks;            // specular
uniform float u_shininess;
uniform vec3 u_ambient;       // the sum of the ambient lights
uniform vec3 u_eye;
uniform vec3 u_view_dir;      // unit eye - target: V of orthographic cameras
#if N_DIR > 0
uniform vec3 u_dir_l[N_DIR];  // unit vector toward the light, -normalize(direction)
uniform vec3 u_dir_c[N_DIR];
#endif
#if N_POINT > 0
uniform vec3 u_pt_pos[N_POINT];
uniform vec3 u_pt_c[N_POINT];
uniform vec3 u_pt_att[N_POINT];  // c, l, q
#endif

vec3 unit_or_zero(vec3 x) {
    float n = length(x);
    return n > 0.0 ? x / n : vec3(0.0);
}

vec3 view_vector(vec3 p) {
#if ORTHO
    return u_view_dir;
#else
    return unit_or_zero(u_eye - p);
#endif
}

// C * (diffuse * max(N.L, 0)) into d, C * specular * max(R.V, 0)^shininess into s,
// both only where N.L > 0.
void one_light(vec3 n, vec3 l, vec3 v, vec3 c, inout vec3 d, inout vec3 s) {
    float ndl = dot(n, l);
    if (ndl <= 0.0) return;
    d += c * (u_kd * ndl);
#if SPECULAR
    vec3 r = 2.0 * ndl * n - l;
    float rdv = max(dot(r, v), 0.0);
    // pow(0, y) is undefined in GLSL for y <= 0; the contract's x^0 is 1.
    float spec = u_shininess == 0.0 ? 1.0 : (rdv > 0.0 ? pow(rdv, u_shininess) : 0.0);
    s += c * (u_ks * spec);
#endif
}

// D = ambient term + diffuse terms, S = specular terms.
void shade(vec3 p, vec3 n, vec3 v, out vec3 d, out vec3 s) {
    d = u_ambient * u_ka;
    s = vec3(0.0);
#if N_DIR > 0
    for (int k = 0; k < N_DIR; ++k)
        one_light(n, u_dir_l[k], v, u_dir_c[k], d, s);
#endif
#if N_POINT > 0
    for (int k = 0; k < N_POINT; ++k) {
        vec3 e = u_pt_pos[k] - p;
        float dist = length(e);
        vec3 att = u_pt_att[k];
        one_light(n, unit_or_zero(e), v,
                  u_pt_c[k] / (att.x + att.y * dist + att.z * dist * dist), d, s);
    }
#endif
}
"""

_VERTEX = """
layout(location = 0) in vec3 in_pos;   // world space
uniform mat4 u_clip;                   // P * V with its y row negated
#if defined(MODE_GOURAUD) || PER_PIXEL
layout(location = 1) in vec3 in_nrm;   // world space, not yet normalised
#endif
#if NEED_UV
layout(location = 2) in vec2 in_uv;    // as the mesh gives them: scaled per map later
INTERP out vec2 v_uv;
#endif
#if NEED_TANGENT
layout(location = 3) in vec4 in_tan;   // world tangent, handedness
INTERP out vec4 v_tan;
#endif
#if defined(MODE_GOURAUD)
INTERP out vec3 v_d;                   // ambient + diffuse light (a texture multiplies it)
INTERP out vec3 v_s;                   // specular light (a specular map multiplies it)
#elif PER_PIXEL
INTERP out vec3 v_nrm;
#if NEED_POS
INTERP out vec3 v_pos;
#endif
#endif

void main() {
    gl_Position = u_clip * vec4(in_pos, 1.0);
#if NEED_UV
    v_uv = in_uv;
#endif
#if NEED_TANGENT
    v_tan = in_tan;
#endif
#if defined(MODE_GOURAUD)
    shade(in_pos, unit_or_zero(in_nrm), view_vector(in_pos), v_d, v_s);
#elif PER_PIXEL
    v_nrm = unit_or_zero(in_nrm);
#if NEED_POS
    v_pos = in_pos;
#endif
#endif
}
"""

# Texture units of the maps, by sampler uniform.
TEXTURE_UNITS = {"u_texture": 0, "u_spec_map": 1, "u_normal_map": 2, "u_bump_map": 3,
                 "u_light_d": 4, "u_light_s": 5}

_FRAGMENT = """
layout(location = 0) out vec4 out_colour;   // float32 target: no clamping here
uniform float u_opacity;   // the alpha that GL's blending reads (transparent draws)
#if defined(MODE_FLAT)
// D and S of each face in drawing order; gl_PrimitiveID counts from 0 in each draw call.
struct FaceLight { vec4 d; vec4 s; };
layout(std430, binding = 0) readonly buffer FaceLights { FaceLight face_light[]; };
uniform int u_face_base;
#elif defined(MODE_GOURAUD)
INTERP in vec3 v_d;
INTERP in vec3 v_s;
#elif PER_PIXEL
INTERP in vec3 v_nrm;
#if NEED_POS
INTERP in vec3 v_pos;
#endif
#endif
#if NEED_UV
INTERP in vec2 v_uv;
#endif
#if NEED_TANGENT
INTERP in vec4 v_tan;
#endif

// Each map: its sampler (filter and wrap are the texture's state) and its uv scale.
#if TEXTURE
uniform sampler2D u_texture;
uniform vec2 u_texture_scale;
#endif
#if SPEC_MAP
uniform sampler2D u_spec_map;
uniform vec2 u_spec_map_scale;
#endif
#if NORMAL_MAP
uniform sampler2D u_normal_map;
uniform vec2 u_normal_map_scale;
#if NORMAL_MAP == 2
uniform mat3 u_normal_matrix;         // object-space normals to world space
#endif
#endif
#if BUMP_MAP
uniform sampler2D u_bump_map;
uniform vec2 u_bump_map_scale;
uniform float u_bump_strength;
#endif
#if defined(MODE_PHONG_MAP) || defined(MODE_MATCAP)
uniform sampler2D u_light_d;          // phong map D, or the matcap image
#if LIGHT_MAP_S
uniform sampler2D u_light_s;          // phong map S
#endif
uniform mat3 u_view_rot;              // world to view rotation
#endif

#if BUMP_MAP
float height(vec2 st) {               // luminance of level 0 at scaled coordinates st
    vec3 c = textureLod(u_bump_map, st, 0.0).rgb;
    return (c.r + c.g + c.b) / 3.0;
}
#endif

#if PER_PIXEL
// The shading normal after the normal map or bump map; n is the unit interpolated normal.
vec3 mapped_normal(vec3 n) {
#if NEED_TANGENT
    vec3 t = v_tan.xyz;
    t = unit_or_zero(t - dot(t, n) * n);                 // Gram-Schmidt against N
    vec3 b = (v_tan.w >= 0.0 ? 1.0 : -1.0) * cross(n, t);
#endif
#if NORMAL_MAP
    vec3 m = 2.0 * texture(u_normal_map, v_uv * u_normal_map_scale).rgb - 1.0;
#if NORMAL_MAP == 1
    return unit_or_zero(t * m.x + b * m.y + n * m.z);
#else
    return unit_or_zero(u_normal_matrix * m);
#endif
#elif BUMP_MAP
    // dh/du, dh/dv by central differences one texel apart in the scaled coordinates,
    // then the chain rule through the scale: per unit of the mesh's u and v.
    vec2 st = v_uv * u_bump_map_scale;
    vec2 size = vec2(textureSize(u_bump_map, 0));
    float dhdu = (height(st + vec2(1.0 / size.x, 0.0)) - height(st - vec2(1.0 / size.x, 0.0)))
                 * 0.5 * size.x * u_bump_map_scale.x;
    float dhdv = (height(st + vec2(0.0, 1.0 / size.y)) - height(st - vec2(0.0, 1.0 / size.y)))
                 * 0.5 * size.y * u_bump_map_scale.y;
    return unit_or_zero(n - u_bump_strength * (dhdu * t + dhdv * b));
#else
    return n;
#endif
}
#endif

void main() {
    vec3 d;                           // multiplied by the colour texture
    vec3 s = vec3(0.0);               // multiplied by the specular map
#if defined(MODE_UNLIT)
    d = u_kd;
#elif defined(MODE_FLAT)
    d = face_light[u_face_base + gl_PrimitiveID].d.xyz;
    s = face_light[u_face_base + gl_PrimitiveID].s.xyz;
#elif defined(MODE_GOURAUD)
    d = v_d;
    s = v_s;
#else
    vec3 n = mapped_normal(unit_or_zero(v_nrm));
#if defined(MODE_PHONG)
#if NEED_POS
    vec3 p = v_pos;
#else
    vec3 p = vec3(0.0);   // unused: directional lights, and V constant or no specular
#endif
    shade(p, n, view_vector(p), d, s);
#else
    // Phong map or matcap: one lookup at the view-space normal, like a sphere map.
    vec2 st = 0.5 + 0.5 * (u_view_rot * n).xy;
    d = texture(u_light_d, st).rgb;
#if LIGHT_MAP_S
    s = texture(u_light_s, st).rgb;
#endif
#endif
#endif
#if TEXTURE
    d *= texture(u_texture, v_uv * u_texture_scale).rgb;
#endif
#if SPEC_MAP
    s *= texture(u_spec_map, v_uv * u_spec_map_scale).rgb;
#endif
    out_colour = vec4(d + s, u_opacity);
}
"""

_MODE_NAMES = {shading.UNLIT: "UNLIT", shading.FLAT: "FLAT", shading.GOURAUD: "GOURAUD",
               shading.PHONG: "PHONG", shading.PHONG_MAP: "PHONG_MAP",
               shading.MATCAP: "MATCAP"}
_PER_PIXEL = (shading.PHONG, shading.PHONG_MAP, shading.MATCAP)

GL_DEPTH_COMPONENT32F = 0x8CAC
GL_RENDERBUFFER = 0x8D41
GL_TEXTURE_WRAP_S = 0x2802
GL_TEXTURE_WRAP_T = 0x2803
GL_REPEAT = 0x2901
GL_CLAMP_TO_EDGE = 0x812F
GL_MIRRORED_REPEAT = 0x8370
GL_WRAP = {"repeat": GL_REPEAT, "clamp": GL_CLAMP_TO_EDGE, "mirror": GL_MIRRORED_REPEAT}


class Map(NamedTuple):
    """One texture a program samples: its levels ((h, w, 3) float32, rows bottom to top,
    level 0 first: more than one for trilinear only), filter and wrap names, and a key
    under which a render uploads it once."""

    levels: list
    filter: str
    wrap: str
    key: tuple


class MaterialMaps(NamedTuple):
    """What one material (object) samples: sampler uniform -> Map, the program's map
    switches (texture, spec_map, normal_map 0/1 tangent/2 object, bump_map, light_map_s)
    and the maps' uniforms (uv scales, normal matrix, bump strength), as bytes."""

    maps: dict
    switches: tuple
    uniforms: dict


def _image_map(spec, filter=None, wrap=None, levels=None, srgb=False):
    """A Map of a scene TextureSpec: our decoded texels and, for trilinear, our
    box-filtered pyramid (renderer.textures.load_texture), so both renderers filter the
    same texels; ``filter``/``wrap`` override the spec's, ``levels`` limits the levels;
    ``srgb``: a colour texture of an srgb scene, decoded to linear before mipmapping."""
    if variants.is_procedural(spec):
        raise NotImplementedError("procedural textures are not drawn by the GL reference "
                                  f"({spec.name})")
    filter = filter or spec.filter
    wrap = wrap or spec.wrap
    loaded = textures.load_texture(spec.image, filter, wrap, spec.scale, srgb=srgb).levels
    loaded = list(loaded[:levels] if levels else loaded)
    return Map(loaded, filter, wrap, (str(spec.image), filter, wrap, len(loaded), srgb))


def material_maps(scene, materials, view_rot, ambient, dirlights):
    """The MaterialMaps of each object of ``scene`` (index = object = material row).

    ``materials`` holds the effective modes (pipeline._material_table). Normal and bump
    maps act on per-pixel normals only (phong, phong_map, matcap). A phong map's D and S
    are renderer.lightmaps.phong_map's arrays; they and a matcap's image are sampled
    GL_LINEAR from one level with GL_CLAMP_TO_EDGE (renderer/lightmaps.py; the matcap's
    own filter is not used by our renderer either).
    """
    out = []
    srgb = scene.image.color_space == "srgb"    # colour textures and matcaps decoded
    for index, (obj, row) in enumerate(zip(scene.objects, materials)):
        m = obj.material
        mode = int(row[shading.MAT_MODE])
        maps, uniforms = {}, {}
        texture = spec_map = normal_map = bump_map = light_s = 0
        if m.texture is not None:
            maps["u_texture"] = _image_map(m.texture, srgb=srgb)
            uniforms["u_texture_scale"] = f4(m.texture.scale)
            texture = 1
        if m.specular_map is not None:
            maps["u_spec_map"] = _image_map(m.specular_map)
            uniforms["u_spec_map_scale"] = f4(m.specular_map.scale)
            spec_map = 1
        if mode in _PER_PIXEL and m.normal_map is not None:
            spec = m.normal_map.texture
            maps["u_normal_map"] = _image_map(spec)
            uniforms["u_normal_map_scale"] = f4(spec.scale)
            normal_map = 1 if m.normal_map.space == "tangent" else 2
            if normal_map == 2:
                t = obj.transform
                model = transforms.model_matrix(t.translate, t.rotate, t.scale)
                nmat = np.linalg.inv(model[:3, :3]).T * (-1.0 if obj.inside_out else 1.0)
                uniforms["u_normal_matrix"] = f4(nmat.T)   # GLSL mat3: column-major
        if mode in _PER_PIXEL and m.bump_map is not None:
            spec = m.bump_map.texture
            maps["u_bump_map"] = _image_map(spec)
            uniforms["u_bump_map_scale"] = f4(spec.scale)
            uniforms["u_bump_strength"] = f4([m.bump_map.strength])
            bump_map = 1
        if mode == shading.PHONG_MAP:
            d, s = lightmaps.phong_map(row, view_rot, ambient, dirlights, m.phong_map_size)
            maps["u_light_d"] = Map([d], "bilinear", "clamp", ("phong map D", index))
            maps["u_light_s"] = Map([s], "bilinear", "clamp", ("phong map S", index))
            light_s = 1
        elif mode == shading.MATCAP:
            maps["u_light_d"] = _image_map(m.matcap, "bilinear", "clamp", levels=1, srgb=srgb)
        if mode in (shading.PHONG_MAP, shading.MATCAP):
            uniforms["u_view_rot"] = f4(view_rot.T)
        out.append(MaterialMaps(maps, (texture, spec_map, normal_map, bump_map, light_s),
                                uniforms))
    return out


def flat_colours(pos, faces, face_mat, materials, eye, view_dir, ortho, ambient,
                 dirlights, ptlights):
    """The contract's formula once per face, at its centroid with its face normal (float64).

    pos (V, 3), faces (F, 3), face_mat (F,), materials (M, MAT_SIZE), light tables as
    ``shading.light_tables`` returns them. Returns (D, S), each (F, 3) float64 (unclamped):
    the ambient-plus-diffuse light (a texture multiplies it) and the specular light.
    Written with numpy, apart from renderer.shading, so that GL checks our numbers.
    """
    p0, p1, p2 = pos[faces[:, 0]], pos[faces[:, 1]], pos[faces[:, 2]]
    centroid = (p0 + p1 + p2) / 3.0
    n = _unit(np.cross(p1 - p0, p2 - p0))
    v = np.broadcast_to(view_dir, centroid.shape) if ortho else _unit(eye - centroid)
    m = materials[face_mat]
    kd = m[:, shading.MAT_DIFFUSE:shading.MAT_DIFFUSE + 3]
    ka = m[:, shading.MAT_AMBIENT:shading.MAT_AMBIENT + 3]
    ks = m[:, shading.MAT_SPECULAR:shading.MAT_SPECULAR + 3]
    sh = m[:, shading.MAT_SHININESS]
    d = ambient * ka
    s = np.zeros_like(d)

    def add(l, c):
        ndl = np.sum(n * l, axis=1)
        lit = ndl > 0.0
        r = 2.0 * ndl[:, None] * n - l
        rdv = np.maximum(np.sum(r * v, axis=1), 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            spec = np.where(sh == 0.0, 1.0, rdv ** sh)
        return (c * kd * np.where(lit, ndl, 0.0)[:, None],
                c * ks * np.where(lit, spec, 0.0)[:, None])

    for light in dirlights:
        dd, ss = add(light[:3], light[3:6])
        d, s = d + dd, s + ss
    for light in ptlights:
        e = light[:3] - centroid
        dist = np.linalg.norm(e, axis=1)
        att = 1.0 / (light[6] + light[7] * dist + light[8] * dist * dist)
        dd, ss = add(_unit(e), light[3:6] * att[:, None])
        d, s = d + dd, s + ss
    return d, s


def f4(values):
    """float32 bytes, as GL uniforms and buffers take them."""
    return np.ascontiguousarray(values, dtype=np.float32).tobytes()


def _unit(x):
    n = np.linalg.norm(x, axis=-1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(n > 0.0, x / np.where(n > 0.0, n, 1.0), 0.0)


def resolve(samples, s, image=None):
    """(s*H, s*W, 3) float32 samples -> (H, W, 3) uint8: clamp each sample to [0, 1] (NaN
    as 0), box filter in float64, floor(255 c + 0.5) (SCENE_FORMAT.md, "Shading").

    With an ``image`` (ImageSpec) whose colour settings are not version 1's, the contract's
    "Colour" instead, written out here apart from our kernels: the mean of the samples
    (NaN and negatives as 0), times 2^exposure, tone mapped, clamped, sRGB-encoded by
    the formula, floor(255 c' + 0.5)."""
    h, w = samples.shape[0] // s, samples.shape[1] // s
    if image is None or not image.maps_colour:
        c = np.nan_to_num(samples.astype(np.float64), nan=0.0, posinf=1.0, neginf=0.0)
        c = np.clip(c, 0.0, 1.0)
        c = c.reshape(h, s, w, s, 3).sum(axis=(1, 3)) * (1.0 / (s * s))
        return np.floor(255.0 * c + 0.5).astype(np.uint8)
    c = np.nan_to_num(samples.astype(np.float64), nan=0.0, posinf=1e300, neginf=0.0)
    c = np.maximum(c, 0.0).reshape(h, s, w, s, 3).mean(axis=(1, 3)) * 2.0 ** image.exposure
    if image.tonemap == "reinhard":
        c = c / (1.0 + c)
    c = np.minimum(c, 1.0)
    if image.color_space == "srgb":
        c = srgb_encode(c)
    return np.floor(255.0 * c + 0.5).astype(np.uint8)


def _gl_function(name, restype, *argtypes):
    """A GL entry point through eglGetProcAddress, or None (moderngl wraps neither
    GL_DEPTH_COMPONENT32F renderbuffers nor GL_MIRRORED_REPEAT)."""
    import ctypes
    try:
        egl = ctypes.CDLL("libEGL.so.1")
    except OSError:
        return None
    egl.eglGetProcAddress.restype = ctypes.c_void_p
    egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
    address = egl.eglGetProcAddress(name.encode())
    return ctypes.CFUNCTYPE(restype, *argtypes)(address) if address else None


class GLRenderer:
    """Draws scenes with OpenGL (moderngl, EGL, Mesa llvmpipe by default).

    require_llvmpipe : refuse (``available()`` says why) any GL but Mesa's llvmpipe, and
                       ask Mesa for software rendering (LIBGL_ALWAYS_SOFTWARE=1).
    threads          : llvmpipe's raster threads (LP_NUM_THREADS), read when the first
                       context of the process is made; None leaves Mesa's default (cores).
    """

    def __init__(self, require_llvmpipe=True, threads=None):
        self.require_llvmpipe = require_llvmpipe
        self.threads = threads
        self.ctx = None
        self.info = {}
        self.depth_bits = None       # 32 (float) or 24, of the last render
        self.last_seconds = None     # median of the timed frames of the last render
        self.last_times = []
        self.last_draws = 0          # draw calls (runs of one material) of the last render
        self.last_textures = 0       # textures uploaded for the last render
        self._reason = None
        self._programs = {}
        self._texture_parameter = None

    # --- context ----------------------------------------------------------------------

    def available(self):
        """(True, "llvmpipe (...)") or (False, why moderngl or EGL cannot start)."""
        if self.ctx is not None:
            return True, self.info.get("GL_RENDERER", "")
        if self._reason is not None:
            return False, self._reason
        try:
            import moderngl
        except ImportError as err:
            self._reason = f"moderngl is not installed ({err}); pip install moderngl"
            return False, self._reason
        if self.require_llvmpipe:
            os.environ.setdefault("LIBGL_ALWAYS_SOFTWARE", "1")
        if self.threads:
            os.environ["LP_NUM_THREADS"] = str(int(self.threads))
        try:
            ctx = moderngl.create_standalone_context(backend="egl", require=430)
        except Exception as err:  # glcontext raises plain Exceptions for EGL failures
            self._reason = (f"cannot create a headless OpenGL 4.3 context through EGL: "
                            f"{str(err).strip() or type(err).__name__} (Debian: libegl1 "
                            f"libegl-mesa0 libgl1-mesa-dri libgl1)")
            return False, self._reason
        info = dict(ctx.info)
        renderer_name = str(info.get("GL_RENDERER", ""))
        if self.require_llvmpipe and "llvmpipe" not in renderer_name:
            ctx.release()
            self._reason = f"the EGL context renders with {renderer_name!r}, not llvmpipe"
            return False, self._reason
        self.ctx, self.info, self._moderngl = ctx, info, moderngl
        return True, renderer_name

    def _require(self):
        ok, reason = self.available()
        if not ok:
            raise RuntimeError(f"OpenGL is not available: {reason}")

    def _program(self, key):
        """The program of one variant key (see render), compiled once per renderer."""
        if key not in self._programs:
            (mode, n_dir, n_point, ortho, specular, need_pos, persp,
             (texture, spec_map, normal_map, bump_map, light_map_s)) = key
            header = _GLSL_HEADER.format(
                mode=_MODE_NAMES[mode], n_dir=n_dir, n_point=n_point, ortho=int(ortho),
                specular=int(specular), need_pos=int(need_pos),
                interp="smooth" if persp else "noperspective", texture=texture,
                spec_map=spec_map, normal_map=normal_map, bump_map=bump_map,
                light_map_s=light_map_s)
            prog = self.ctx.program(vertex_shader=header + _GLSL_SHADE + _VERTEX,
                                    fragment_shader=header + _GLSL_SHADE + _FRAGMENT)
            for name, unit in TEXTURE_UNITS.items():
                if name in prog:
                    prog[name].value = unit
            self._programs[key] = prog
        return self._programs[key]

    def _depth_buffer(self, size):
        """A depth renderbuffer, re-specified as GL_DEPTH_COMPONENT32F where possible
        (moderngl makes 24-bit ones; ours is float64, so more bits are closer)."""
        import ctypes
        rb = self.ctx.depth_renderbuffer(size)
        self.depth_bits = 24
        bind = _gl_function("glBindRenderbuffer", None, ctypes.c_uint, ctypes.c_uint)
        storage = _gl_function("glRenderbufferStorage", None, ctypes.c_uint, ctypes.c_uint,
                               ctypes.c_int, ctypes.c_int)
        if bind is None or storage is None:
            return rb
        bind(GL_RENDERBUFFER, rb.glo)
        storage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, size[0], size[1])
        bind(GL_RENDERBUFFER, 0)
        if self.ctx.error == "GL_NO_ERROR":
            self.depth_bits = 32
        return rb

    def texture(self, levels, filter, wrap):
        """A GL_TEXTURE_2D of (h, w, 3) float32 ``levels`` (rows bottom to top: GL's row
        order), internal format GL_RGB32F so GL filters exactly our texel values.

        filter: nearest -> GL_NEAREST, bilinear -> GL_LINEAR, trilinear ->
        GL_LINEAR_MIPMAP_LINEAR (magnification GL_LINEAR) with every level uploaded from
        ``levels`` (glGenerateMipmap only allocates them; GL's chain sizes,
        max(1, floor(w / 2^k)), are ours). wrap: GL_REPEAT, GL_CLAMP_TO_EDGE or
        GL_MIRRORED_REPEAT on s and t. The caller releases it.
        """
        import ctypes
        mgl = self._moderngl
        h, w = levels[0].shape[:2]
        tex = self.ctx.texture((w, h), 3, f4(levels[0]), dtype="f4")
        try:
            if filter == "trilinear":
                if len(levels) != max(w, h).bit_length():   # floor(log2) + 1
                    raise ValueError(f"trilinear needs the whole pyramid, got {len(levels)} "
                                     f"levels for {w}x{h}")
                tex.build_mipmaps(0, len(levels) - 1)
                for k, level in enumerate(levels[1:], start=1):
                    if level.shape[:2] != (max(1, h >> k), max(1, w >> k)):
                        raise ValueError(f"level {k} is {level.shape[:2]}, not GL's size")
                    tex.write(f4(level), level=k)
                tex.filter = (mgl.LINEAR_MIPMAP_LINEAR, mgl.LINEAR)
            elif filter == "bilinear":
                tex.filter = (mgl.LINEAR, mgl.LINEAR)
            elif filter == "nearest":
                tex.filter = (mgl.NEAREST, mgl.NEAREST)
            else:
                raise ValueError(f"unknown filter {filter!r}")
            if self._texture_parameter is None:
                self._texture_parameter = _gl_function(   # GL 4.5 direct state access
                    "glTextureParameteri", None, ctypes.c_uint, ctypes.c_uint, ctypes.c_int)
                if self._texture_parameter is None:
                    raise RuntimeError("glTextureParameteri is not available")
            for pname in (GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T):
                self._texture_parameter(tex.glo, pname, GL_WRAP[wrap])
            error = self.ctx.error
            if error != "GL_NO_ERROR":
                raise RuntimeError(f"uploading a {w}x{h} texture: {error}")
        except Exception:
            tex.release()
            raise
        return tex

    # --- drawing ----------------------------------------------------------------------

    def render(self, scene, repeats=1, dtype="f4"):
        """Draw ``scene``; returns (H, W, 3) uint8, row 0 at the top.

        One untimed frame first (llvmpipe compiles its shader variants at the first
        draw), then ``repeats`` timed frames (clear, draw, glFinish); ``last_seconds`` is
        their median and ``last_times`` all of them. Uploads and compiles are not timed.
        ``dtype``: "f4" an RGBA32F framebuffer (the comparison: clamping and rounding in
        numpy by our rule); "f1" RGBA8, GL's own clamp and rounding, for timing only.
        """
        self._require()
        ctx, mgl = self.ctx, self._moderngl
        s = scene.render.samples
        width, height = scene.image.width, scene.image.height
        bw, bh = width * s, height * s
        dims = np.ravel(self.info.get("GL_MAX_VIEWPORT_DIMS", (16384, 16384)))
        limit = min(int(self.info.get("GL_MAX_RENDERBUFFER_SIZE", 16384)),
                    *(int(v) for v in dims))
        if bw > limit or bh > limit:
            raise ValueError(f"{bw}x{bh} samples exceed this GL's limit of {limit} a side")

        # The same input as renderer.pipeline.render.
        cam = scene.camera
        view, proj, eye, view_dir = transforms.camera_matrices(cam, width, height)
        view_rot = np.ascontiguousarray(view[:3, :3])
        ortho = cam.projection == "orthographic"
        perspective_correct = bool(scene.render.perspective_correct)
        ambient, dirlights, ptlights = shading.light_tables(scene.lights)
        materials = pipeline._material_table(scene)
        mat_maps = material_maps(scene, materials, view_rot, ambient, dirlights)
        need_tangent = any(mm.switches[2] == 1 or mm.switches[3] for mm in mat_maps)
        pos, nrm, uvs, tangents, vert_mat, faces, face_mat = pipeline._gather(
            scene, need_tangent=need_tangent)

        if scene.render.visibility == "painter":
            # Eye-space depth of each centroid, farthest first, stably (ties: file order).
            centroid = pos[faces].mean(axis=1)
            eye_depth = -(centroid @ view[2, :3] + view[2, 3])
            order = np.argsort(-eye_depth, kind="stable")
            faces, face_mat = faces[order], face_mat[order]
        elif materials[:, shading.MAT_BLEND].any():
            # Transparency: opaque faces first, then the transparent ones farthest first,
            # the pipeline's order; drawn with GL's blending (SRC_ALPHA,
            # ONE_MINUS_SRC_ALPHA) and no depth writes. Opacity per material only: no
            # texture alpha or alpha cutoff here.
            order = pipeline.transparent_last(scene, faces, face_mat, pos, view)
            faces, face_mat = faces[order], face_mat[order]
        modes = materials[face_mat, shading.MAT_MODE].astype(np.int64)
        face_light = np.zeros((max(len(faces), 1), 8), np.float32)   # D (vec4), S (vec4)
        is_flat = modes == shading.FLAT
        if is_flat.any():
            d, s_light = flat_colours(pos, faces[is_flat], face_mat[is_flat], materials, eye,
                                      view_dir, ortho, ambient, dirlights, ptlights)
            face_light[np.flatnonzero(is_flat), 0:3] = d
            face_light[np.flatnonzero(is_flat), 4:7] = s_light

        # Runs of consecutive faces (in drawing order) with one material: one draw each.
        cuts = np.flatnonzero(np.diff(face_mat)) + 1
        starts = np.concatenate([[0], cuts]).astype(np.int64) if len(faces) else []
        ends = np.concatenate([cuts, [len(faces)]]).astype(np.int64) if len(faces) else []

        flip = np.diag([1.0, -1.0, 1.0, 1.0])
        shared = {"u_clip": f4((flip @ proj @ view).T), "u_ambient": f4(ambient),
                  "u_eye": f4(eye), "u_view_dir": f4(view_dir),
                  "u_dir_l": f4(dirlights[:, 0:3]), "u_dir_c": f4(dirlights[:, 3:6]),
                  "u_pt_pos": f4(ptlights[:, 0:3]), "u_pt_c": f4(ptlights[:, 3:6]),
                  "u_pt_att": f4(ptlights[:, 6:9])}

        owned = []
        previous = ctx.fbo if ctx.fbo is not None else ctx.detect_framebuffer(0)

        def own(obj):
            owned.append(obj)
            return obj

        try:
            vbo_pos = own(ctx.buffer(f4(pos)))
            vbo_nrm = own(ctx.buffer(f4(nrm)))
            vbo_uv = own(ctx.buffer(f4(uvs)))
            vbo_tan = own(ctx.buffer(f4(tangents)))
            ibo = own(ctx.buffer(np.ascontiguousarray(faces, np.int32).tobytes()))
            ssbo = own(ctx.buffer(face_light.tobytes()))
            vaos, gl_textures = {}, {}
            draws = []   # (program, vao, per-run uniforms, textures, first index, count)
            for a, b in zip(starts, ends):
                m = materials[face_mat[a]]
                mm = mat_maps[face_mat[a]]
                mode = int(m[shading.MAT_MODE])
                spec = bool(m[shading.MAT_SPECULAR:shading.MAT_SPECULAR + 3].max() > 0.0)
                lit = mode in (shading.GOURAUD, shading.PHONG)
                need_pos = mode == shading.PHONG and (
                    len(ptlights) > 0 or (not ortho and spec))
                key = (mode, len(dirlights) if lit else 0, len(ptlights) if lit else 0,
                       ortho, spec and lit, need_pos, perspective_correct, mm.switches)
                prog = self._program(key)
                if key not in vaos:
                    content = [(vbo_pos, "3f", "in_pos")]
                    for vbo, fmt, name in ((vbo_nrm, "3f", "in_nrm"), (vbo_uv, "2f", "in_uv"),
                                           (vbo_tan, "4f", "in_tan")):
                        if name in prog:
                            content.append((vbo, fmt, name))
                    vaos[key] = own(ctx.vertex_array(prog, content, index_buffer=ibo,
                                                     index_element_size=4))
                    for name, data in shared.items():
                        if name in prog:
                            prog[name].write(data)
                run = {"u_kd": f4(m[shading.MAT_DIFFUSE:shading.MAT_DIFFUSE + 3]),
                       "u_ka": f4(m[shading.MAT_AMBIENT:shading.MAT_AMBIENT + 3]),
                       "u_ks": f4(m[shading.MAT_SPECULAR:shading.MAT_SPECULAR + 3]),
                       "u_shininess": f4([m[shading.MAT_SHININESS]]),
                       "u_opacity": f4([m[shading.MAT_OPACITY]]),
                       "u_face_base": np.array([a], np.int32).tobytes(), **mm.uniforms}
                run = {name: data for name, data in run.items() if name in prog}
                bound = []
                for name, tex_map in mm.maps.items():
                    if name not in prog:
                        continue
                    if tex_map.key not in gl_textures:
                        gl_textures[tex_map.key] = own(
                            self.texture(tex_map.levels, tex_map.filter, tex_map.wrap))
                    bound.append((TEXTURE_UNITS[name], gl_textures[tex_map.key]))
                draws.append((prog, vaos[key], run, bound, 3 * int(a), 3 * int(b - a),
                              bool(m[shading.MAT_BLEND])))

            colour = own(ctx.renderbuffer((bw, bh), components=4, dtype=dtype))
            depth = own(self._depth_buffer((bw, bh)))
            fbo = own(ctx.framebuffer(color_attachments=[colour], depth_attachment=depth))
            fbo.use()
            ctx.viewport = (0, 0, bw, bh)
            ssbo.bind_to_storage_buffer(0)
            flags = 0
            if scene.render.visibility == "zbuffer":
                flags |= mgl.DEPTH_TEST
                ctx.depth_func = "<"
            if scene.render.cull != "none":
                flags |= mgl.CULL_FACE
                ctx.cull_face = scene.render.cull
            ctx.enable_only(flags)
            # Contract front = counter-clockwise in NDC, y up (renderer.geometry._keep:
            # NDC area > 0); with y negated that is GL's clockwise.
            ctx.front_face = "cw"
            background = [float(c) for c in scene.image.background]

            ctx.blend_func = mgl.SRC_ALPHA, mgl.ONE_MINUS_SRC_ALPHA

            def frame():
                fbo.clear(*background, 1.0, depth=1.0)
                for prog, vao, run, bound, first, count, blended in draws:
                    if blended:
                        ctx.enable(mgl.BLEND)
                    else:
                        ctx.disable(mgl.BLEND)
                    ctx.depth_mask = not blended
                    for name, data in run.items():
                        prog[name].write(data)
                    for unit, tex in bound:
                        tex.use(location=unit)
                    vao.render(mgl.TRIANGLES, vertices=count, first=first)
                ctx.depth_mask = True
                ctx.finish()

            frame()
            self.last_times = []
            for _ in range(max(1, int(repeats))):
                start = time.perf_counter()
                frame()
                self.last_times.append(time.perf_counter() - start)
            self.last_seconds = statistics.median(self.last_times)
            self.last_draws = len(draws)
            self.last_textures = len(gl_textures)
            data = fbo.read(components=4, dtype="f4", alignment=1)
        finally:
            previous.use()   # moderngl rebinds its current framebuffer: not a released one
            for obj in reversed(owned):
                obj.release()
        samples = np.frombuffer(data, np.float32).reshape(bh, bw, 4)[:, :, :3]
        return resolve(samples, s, scene.image)

    def close(self):
        for prog in self._programs.values():
            prog.release()
        self._programs.clear()
        if self.ctx is not None:
            self.ctx.release()
            self.ctx = None
