"""The one place that turns a scene's choices into a kernel variant.

Like llvmpipe's state key: every choice a scene fixes becomes a compile-time constant
of the kernels it gets, so a scene compiles and runs only the branches it uses (a flat
scene has no per-pixel lighting, a scene without lights interpolates no normals, a
painter's scene has no depth test). Numba specialises the kernels on these values as
literal arguments and caches each specialisation on disk.
"""
from typing import NamedTuple

import numpy as np

from .shading import FLAT, GOURAUD, PHONG, UNLIT, SHADING_MODES


class Variant(NamedTuple):
    """The compile-time flags of one kernel variant."""

    has_flat: bool             # some triangles lit once per face (geometry stage)
    has_vcolor: bool           # some triangles interpolate vertex colours (gouraud)
    has_pixel: bool            # some triangles are lit per pixel (phong)
    need_pos: bool             # per-pixel lighting needs the world position
    perspective_correct: bool  # attributes through a/w and 1/w, else affine
    zbuffer: bool              # depth test; False: painter's order, no depth buffer

    @property
    def n_attr(self):
        """Attribute slots per vertex: normal or colour (3), world position (3)."""
        if not (self.has_vcolor or self.has_pixel):
            return 0
        return 6 if self.need_pos else 3

    def raster_flags(self):
        return (self.has_vcolor, self.has_pixel, self.need_pos,
                self.perspective_correct, self.zbuffer)

    def describe(self):
        """Which pipeline stages this variant runs, one line each, for `validate`."""
        lines = ["vertex transform, frustum culling, clipping (near, far, guard band)"]
        if self.has_flat:
            lines.append("face lighting (flat)")
        if self.has_vcolor:
            lines.append("vertex lighting and colour interpolation (gouraud)")
        if self.has_pixel:
            lines.append("normal interpolation and per-pixel lighting (phong)"
                         + (" with world positions" if self.need_pos else ""))
        lines.append("perspective-correct interpolation" if self.perspective_correct
                     else "affine interpolation")
        lines.append("z-buffer" if self.zbuffer else "painter's algorithm (sorted, no z-buffer)")
        return lines


def effective_modes(scene):
    """The shading mode each scene material actually needs, by material index.

    A lit material in a scene with no directional or point light reduces to a constant
    colour (the ambient term), so it is drawn as ``unlit`` with that colour: no normals
    are interpolated and nothing is lit. Returns (modes list, colours list or None).
    """
    directional = any(light.type != "ambient" for light in scene.lights)
    ambient = np.zeros(3)
    for light in scene.lights:
        if light.type == "ambient":
            ambient += light.color
    out = []
    for obj in scene.objects:
        m = obj.material
        if m.shading != "unlit" and not directional:
            out.append(("unlit", ambient * m.ambient))
        else:
            out.append((m.shading, None))
    return out


def variant_for(scene):
    """The Variant a scene gets (after its overrides)."""
    modes = [SHADING_MODES[mode] for mode, _ in effective_modes(scene)]
    has_pixel = PHONG in modes
    has_point = any(light.type == "point" for light in scene.lights)
    specular = any(obj.material.specular.max() > 0 for obj in scene.objects
                   if obj.material.shading == "phong")
    perspective = scene.camera.projection == "perspective"
    return Variant(
        has_flat=FLAT in modes,
        has_vcolor=GOURAUD in modes,
        has_pixel=has_pixel,
        need_pos=has_pixel and (has_point or (perspective and specular)),
        perspective_correct=bool(scene.render.perspective_correct),
        zbuffer=scene.render.visibility == "zbuffer",
    )
