"""``describe``: the summary lines of a validated scene that ``scanline validate`` prints."""
from __future__ import annotations

import numpy as np

from ..kinds import LIGHT_TYPES
from .checks import _compact, _relative, _show
from .files import _procedural_module
from .model import ProceduralSpec, Scene



def describe(scene: Scene) -> list[str]:
    """Human-readable summary lines of a validated scene (for ``scanline validate``)."""
    image, camera, render = scene.image, scene.camera, scene.render
    lines = [f"image: {image.width} x {image.height}"]
    if image.maps_colour:
        lines.append(f"colour: {image.color_space}, exposure {image.exposure:g} stops, "
                     f"tone map {image.tonemap}"
                     + (" (colour textures decoded from sRGB, pixels encoded to sRGB)"
                        if image.color_space == "srgb" else ""))
    if camera.projection == "perspective":
        lines.append(f"camera: perspective, fov {camera.fov:g} degrees")
    elif camera.projection == "opencv":
        (fx, skew, cx), (_, fy, cy) = camera.K[0], camera.K[1]
        eye = ", ".join(_compact(round(float(c), 6) + 0.0) for c in camera.eye)
        lines.append(f"camera: opencv, fx {fx:g}, fy {fy:g}, cx {cx:g}, cy {cy:g}, skew "
                     f"{skew:g}, eye at [{eye}] (-R^T t)")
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
    for index, light in enumerate(scene.lights):
        spec = getattr(light, "shadow", None)
        if spec is not None:
            maps = ("a cube of six " if light.type == "point" else "one ") + (
                f"{spec.resolution}x{spec.resolution} map" + ("s" if light.type == "point" else ""))
            kind = "no filter" if spec.filter == "none" else f"pcf {spec.kernel}x{spec.kernel}"
            lines.append(f"shadows: lights[{index}] ({light.type}), {maps}, {kind}")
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
        alpha = ("alpha",) if getattr(material.texture, "alpha", False) else ()
        maps.append("texture " + image(material.texture, *alpha))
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
    if material.alpha_cutoff is not None:
        maps.append(f"alpha cutoff {_compact(material.alpha_cutoff)}"
                    + (f" of opacity {_compact(material.opacity)}"
                       if material.opacity < 1 else ""))
    elif material.transparent:
        maps.append(f"transparent, opacity {_compact(material.opacity)}")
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

