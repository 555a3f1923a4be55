"""The one place that turns a scene's choices into a kernel variant.

Like llvmpipe's state key: every choice a scene fixes becomes a compile-time constant
of the kernels it gets, so a scene compiles and runs only the branches it uses (a flat
scene has no per-pixel lighting, a scene without lights interpolates no normals, a scene
without textures has no texture coordinates and no texel fetch, a scene with only
nearest filtering no level of detail, a painter's scene no depth test). The kernels
close over these values as constants; Numba prunes the branches they switch off and
keys its on-disk cache on them, so each variant compiles once per machine.

One key for every stage: ``variant_for(scene)`` fixes every compile-time choice of every
kernel, the geometry stage's (renderer/geometry.py, the sub-tuple ``GeometryFlags``) and
the raster kernel's (renderer/raster/scanline.py), and ``Variant.describe`` lists the
code they run, from the same flags (``scanline validate`` prints it).
"""
from typing import NamedTuple

import numpy as np

from .shading import FLAT, GOURAUD, MATCAP, PHONG, PHONG_MAP, SHADING_MODES, UNLIT

PER_PIXEL = (PHONG, PHONG_MAP, MATCAP)


class Layout(NamedTuple):
    """Where each per-vertex attribute sits in a vertex's attribute row (-1: absent).

    Slots are ordered so that each triangle kind interpolates one contiguous range:
    constant-colour triangles [uv, object position], gouraud [colour D, colour S, uv,
    object position], per-pixel [uv, object position, normal, position, tangent].
    """

    col_d: int      # 3: gouraud's diffuse-plus-ambient light (with no texture: D + S)
    col_s: int      # 3: gouraud's specular light, apart when a texture multiplies D only
    uv: int         # 2: texture coordinates
    obj: int        # 3: object-space position, where procedural textures are evaluated
    normal: int     # 3: world normal
    pos: int        # 3: world position
    tangent: int    # 4: world tangent and handedness
    size: int
    const_range: tuple
    vcolor_range: tuple
    pixel_range: tuple


class GeometryFlags(NamedTuple):
    """The compile-time flags of the geometry stage (geometry.emit_kernel): the part of a
    Variant that kernel is built with."""

    has_flat: bool    # face lighting compiled in (some material is flat)
    has_const: bool   # triangles carry a colour, tri_colour (some are flat or unlit)


class OutputFlags(NamedTuple):
    """The compile-time flags of the outputs' deferred pass (renderer/outputs.py): which
    outputs it fills beyond depth and object_id, and the maps the normal output passes
    through. Not part of Variant: the outputs are asked for per run, and the colour
    kernels of a scene stay the same whatever is asked."""

    normal: bool             # the normal output
    uv: bool                 # the uv output
    normal_map: bool = False  # normal maps (per-pixel modes), as the colour kernel has them
    bump_map: bool = False
    tangent: bool = False     # tangent frames (tangent-space normal maps, image bump maps)
    object_position: bool = False   # procedural bump maps' object-space position


def output_flags(variant, names):
    """The OutputFlags of the outputs ``names`` for a scene of ``variant``."""
    normal = "normal" in names
    return OutputFlags(normal=normal, uv="uv" in names,
                       normal_map=normal and variant.has_normal_map,
                       bump_map=normal and variant.has_bump_map,
                       tangent=normal and variant.need_tangent,
                       object_position=normal and variant.has_bump_map and variant.procedural)


class Variant(NamedTuple):
    """The compile-time flags of one kernel variant, every stage's."""

    has_flat: bool             # some triangles lit once per face (geometry stage)
    has_vcolor: bool           # some triangles interpolate vertex colours (gouraud)
    has_pixel: bool            # some triangles are shaded per pixel (phong, phong_map, matcap)
    need_pos: bool             # per-pixel lighting needs the world position
    perspective_correct: bool  # attributes through a/w and 1/w, else affine
    zbuffer: bool              # depth test; False: painter's order, no depth buffer
    textured: bool = False     # some material has a colour texture
    has_specular_map: bool = False
    has_normal_map: bool = False
    has_bump_map: bool = False
    need_tangent: bool = False  # tangent-space normal maps or bump maps
    has_light_map: bool = False  # phong_map or matcap: lighting by one lookup
    need_lod: bool = False     # some texture is filtered trilinearly
    procedural: bool = False   # some map is a procedural texture (object-space position)
    image_maps: bool = False   # some map is an image (texture coordinates)
    has_const: bool = True     # some triangles have one colour, flat or unlit (geometry)
    # The output stage's (renderer/raster/resolve.py; no other kernel reads them):
    srgb: bool = False         # pixels encoded to sRGB (image.color_space: srgb)
    reinhard: bool = False     # tone map c / (1 + c) (image.tonemap: reinhard)
    exposed: bool = False      # colour scaled by 2^exposure (image.exposure != 0)
    # Transparency (SCENE_FORMAT.md version 2): off unless a material asks for it.
    blend: bool = False        # some material is transparent: blended, no depth write
    alpha_test: bool = False   # some material has an alpha_cutoff: fragments discarded
    alpha_map: bool = False    # some colour texture has alpha: its alpha map fetched
    # The lighting's (geometry stage and raster kernel):
    has_shadow: bool = False   # some light casts shadows onto lit triangles (shadow maps)
    # Where the pixels go (raster kernel and pipeline): the kernel writes the 8-bit image
    # itself, with the resolve's rule per pixel, where nothing else needs the float
    # samples (one sample a pixel, no blending, no outputs beyond colour): no sample
    # buffer, no resolve pass (writes_bytes).
    bytes_out: bool = False

    @property
    def maps_colour(self):
        """Whether the output stage does more than version 1's clamp and round."""
        return self.srgb or self.reinhard or self.exposed

    def raster(self):
        """This variant with the output stage's flags cleared: what the raster kernel is
        compiled and cached for, so that a change of colour space, tone map or exposure
        never compiles the raster kernel again."""
        return self._replace(srgb=False, reinhard=False, exposed=False)

    @property
    def need_uv(self):
        return self.image_maps

    def layout(self):
        """The attribute Layout of this variant."""
        at = 0
        slots = {}
        for name, width, present in (
                ("col_d", 3, self.has_vcolor),
                ("col_s", 3, self.has_vcolor and (self.textured or self.has_specular_map)),
                ("uv", 2, self.need_uv),
                ("obj", 3, self.procedural),
                ("normal", 3, self.has_pixel),
                ("pos", 3, self.need_pos),
                ("tangent", 4, self.need_tangent)):
            slots[name] = at if present else -1
            at += width if present else 0
        # The texture slots (uv, obj) sit between the colour slots and the normal.
        tex_lo = 3 * (self.has_vcolor + (slots["col_s"] >= 0))
        tex_hi = tex_lo + (2 if slots["uv"] >= 0 else 0) + (3 if slots["obj"] >= 0 else 0)
        return Layout(size=at, const_range=(tex_lo, tex_hi), vcolor_range=(0, tex_hi),
                      pixel_range=(tex_lo, at), **slots)

    def geometry(self):
        """The GeometryFlags of this variant: what geometry.emit_kernel is built with."""
        return GeometryFlags(has_flat=self.has_flat, has_const=self.has_const)

    @property
    def n_attr(self):
        return self.layout().size

    def describe(self):
        """Which pipeline stages this variant runs, one line each, for `validate`."""
        lines = ["vertex transform, frustum culling, clipping (near, far, guard band)"]
        if self.has_flat:
            lines.append("face lighting (flat)")
        if self.has_const:
            lines.append("one colour per triangle (flat or unlit)")
        if self.has_vcolor:
            lines.append("vertex lighting and colour interpolation (gouraud)")
        if self.has_pixel:
            lines.append("normal interpolation and per-pixel shading"
                         + (" with world positions" if self.need_pos else ""))
        if self.has_light_map:
            lines.append("lighting by normal lookup (phong map or matcap)")
        kinds = [name for name, on in (("colour", self.textured),
                                       ("specular map", self.has_specular_map),
                                       ("normal map", self.has_normal_map),
                                       ("bump map", self.has_bump_map)) if on]
        if self.need_uv:
            lines.append("texture coordinates and texel fetch"
                         + (" with mip level of detail" if self.need_lod else ""))
        if self.procedural:
            lines.append("object-space positions and procedural textures")
        if kinds:
            lines.append("maps: " + ", ".join(kinds))
        if self.need_tangent:
            lines.append("tangent frames")
        if self.has_shadow:
            lines.append("shadow maps (depth seen from each shadowed light) and shadowed "
                         "lighting")
        lines.append("perspective-correct interpolation" if self.perspective_correct
                     else "affine interpolation")
        lines.append("z-buffer" if self.zbuffer else "painter's algorithm (sorted, no z-buffer)")
        if self.bytes_out:
            lines.append("8-bit pixels written by the raster kernel as the resolve rule "
                         "gives them (no sample buffer, no resolve pass)")
        if self.maps_colour:
            steps = [name for name, on in (("exposure", self.exposed),
                                           ("Reinhard tone map", self.reinhard),
                                           ("sRGB encoding", self.srgb)) if on]
            lines.append("resolve in linear light, then " + ", ".join(steps))
        if self.blend:
            lines.append("transparent triangles drawn last, farthest first, blended"
                         + (" without writing depth" if self.zbuffer else ""))
        if self.alpha_test:
            lines.append("alpha test (alpha_cutoff): fragments below it discarded")
        if self.alpha_map:
            lines.append("texture alpha (premultiplied colour, alpha map fetched)")
        return lines


def effective_modes(scene):
    """The shading mode each object's material actually needs, by object index.

    A lit material in a scene with no directional or point light reduces to a constant
    colour (the ambient term), so it is drawn as ``unlit`` with that colour: no normals
    are interpolated and nothing is lit (a matcap needs no light and stays). Returns a
    list of (mode, colour or None).
    """
    directional = any(light.type != "ambient" for light in scene.lights)
    ambient = np.zeros(3)
    for light in scene.lights:
        if light.type == "ambient":
            ambient += light.color
    out = []
    for obj in scene.objects:
        m = obj.material
        if m.shading not in ("unlit", "matcap") and not directional:
            out.append(("unlit", ambient * m.ambient))
        else:
            out.append((m.shading, None))
    return out


def _maps(material):
    """(colour texture, specular map, normal map spec, bump map spec) of a material."""
    return (getattr(material, "texture", None), getattr(material, "specular_map", None),
            getattr(material, "normal_map", None), getattr(material, "bump_map", None))


def is_procedural(spec):
    """A map given as a procedural texture (a ProceduralSpec) rather than an image."""
    return spec is not None and hasattr(spec, "params")


def variant_for(scene, outputs=None):
    """The Variant a scene gets (after its overrides); ``outputs``: the names of the
    outputs a render of it computes (renderer/outputs.py), None or ("color",) for the
    image alone."""
    modes = [SHADING_MODES[mode] for mode, _ in effective_modes(scene)]
    per_pixel = [mode in PER_PIXEL for mode in modes]
    # Shadows act where lights are evaluated: flat faces, gouraud vertices, phong pixels
    # (a phong map or matcap looks its light up, unshadowed).
    shadow = (any(getattr(light, "shadow", None) is not None for light in scene.lights)
              and any(mode in (FLAT, GOURAUD, PHONG) for mode in modes))
    has_point = any(light.type == "point" for light in scene.lights)
    perspective = scene.camera.projection != "orthographic"   # perspective or opencv
    specular = any(obj.material.specular.max() > 0
                   for obj, mode in zip(scene.objects, modes) if mode == PHONG)
    blend = any(getattr(obj.material, "transparent", False) for obj in scene.objects)
    textured = specmap = normal = bump = tangent = lod = False
    images = procedural = False
    for obj, mode, pixel in zip(scene.objects, modes, per_pixel):
        texture, spec_map, normal_map, bump_map = _maps(obj.material)
        used = [texture, spec_map]
        textured |= texture is not None
        specmap |= spec_map is not None
        if pixel:  # normal and bump maps act on per-pixel normals only
            bump_spec = bump_map.texture if bump_map else None
            normal |= normal_map is not None
            bump |= bump_map is not None
            tangent |= ((bump_map is not None and not is_procedural(bump_spec))
                        or (normal_map is not None and normal_map.space == "tangent"))
            used += [normal_map.texture if normal_map else None, bump_spec]
        if mode == MATCAP:
            used.append(obj.material.matcap)
        used = [t for t in used if t is not None]
        lod |= any(not is_procedural(t) and t.filter == "trilinear" for t in used)
        procedural |= any(is_procedural(t) for t in used)
        images |= any(not is_procedural(t) for t in used if t is not obj.material.matcap)
    return Variant(
        has_flat=FLAT in modes,
        has_vcolor=GOURAUD in modes,
        has_pixel=any(per_pixel),
        need_pos=PHONG in modes and (has_point or (perspective and specular) or shadow),
        perspective_correct=bool(scene.render.perspective_correct),
        zbuffer=scene.render.visibility == "zbuffer",
        textured=textured,
        has_specular_map=specmap,
        has_normal_map=normal,
        has_bump_map=bump,
        need_tangent=tangent,
        has_light_map=PHONG_MAP in modes or MATCAP in modes,
        need_lod=lod,
        procedural=procedural,
        image_maps=images,
        has_const=FLAT in modes or UNLIT in modes,
        srgb=scene.image.color_space == "srgb",
        reinhard=scene.image.tonemap == "reinhard",
        exposed=scene.image.exposure != 0.0,
        blend=blend,
        alpha_test=any(getattr(obj.material, "alpha_cutoff", None) is not None
                       for obj in scene.objects),
        alpha_map=any(getattr(obj.material, "alpha_map", False) for obj in scene.objects),
        has_shadow=shadow,
        bytes_out=writes_bytes(scene.render.samples, blend, outputs),
    )


def writes_bytes(samples, blend, outputs=None):
    """Whether the raster kernel can write a scene's 8-bit pixels itself (Variant's
    bytes_out): one sample a pixel (no box filter to apply after every sample is
    drawn: the colour rule, any colour space, tone map and exposure, is then a function
    of the pixel's last write), nothing blended (``blend``: a blend reads the float
    colour under it) and no output beyond colour (the linear and alpha outputs read the
    samples)."""
    return samples == 1 and not blend and not (set(outputs or ()) - {"color"})
