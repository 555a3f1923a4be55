"""The knobs of ``scanline accuracy``: the settings measured, the :class:`Row` each
gives, and each setting as overrides of the scene (:func:`knobs`).
"""
import json
import os
from dataclasses import dataclass, field

from ... import variants
from ...kinds import TEXTURE_FILTERS


SAMPLES = (1, 2, 3, 4, 8)
FILTERS = tuple(TEXTURE_FILTERS)
SHADINGS = ("phong_map", "phong")
#: Shadow-map settings measured against the exact (ray-cast) shadow.
SHADOW_RESOLUTIONS = (256, 512, 1024, 2048, 4096)
SHADOW_FILTERS = (("none", 1), ("pcf", 1), ("pcf", 3), ("pcf", 5))
SHADOW_REFERENCE = "exact: ray-cast shadow at each pixel's surface point"
BUDGETS = (1, 2, 4, 8)
#: Pixels with a channel off by more than this (of 255) count in ``over``.
TOLERANCE = 2
#: Points per pixel side at which an analytic sphere is averaged for a box-filtered pixel.
ANALYTIC_SUBSAMPLES = 16
PRECISION_NOTE = ("not a knob: float64 arithmetic, float32 samples "
                  "(scanline stability compares float64 samples)")
TEXTURED_LABEL = "analytic: textured plane (texels box-filtered exactly)"


@dataclass
class Row:
    """One measured setting (or a knob that is reported but not measured: ``note``)."""

    scene: str
    knob: str
    setting: str
    time_ms: float | None = None
    rmse: float | None = None
    psnr: float | None = None
    max_error: int | None = None
    over: float | None = None       # fraction of pixels off by more than TOLERANCE/255
    reference: str = ""             # "supersampled xS" or "analytic: ..."
    overrides: list = field(default_factory=list)
    note: str = ""

    @property
    def measured(self):
        return self.time_ms is not None and self.rmse is not None


# ----------------------------------------------------------------------------- knobs


def _texture_override(scene, filter_name):
    """Overrides that set the filter of every material's image ``texture``."""
    out, seen = [], set()
    for index, obj in enumerate(scene.objects):
        m = obj.material
        t = getattr(m, "texture", None)
        if t is None or variants.is_procedural(t):
            continue
        prefix = f"materials.{m.name}" if m.name is not None else f"objects[{index}].material"
        if prefix in seen:
            continue
        seen.add(prefix)
        key = m._given_as.get("texture", "texture")
        # The whole mapping, so the short form (a path) and `diffuse: path` work too; the
        # image path relative to the scene's folder, as the scene names it.
        image = os.path.relpath(t.image, scene.base_dir).replace(os.sep, "/")
        value = {"image": image, "filter": filter_name, "wrap": t.wrap,
                 "scale": [float(x) for x in t.scale]}
        out.append(f"{prefix}.{key}={json.dumps(value)}")
    return out


def _shading_override(scene, shading):
    out, seen = [], set()
    for index, obj in enumerate(scene.objects):
        m = obj.material
        if m.shading not in SHADINGS:
            continue
        prefix = f"materials.{m.name}" if m.name is not None else f"objects[{index}].material"
        if prefix not in seen:
            seen.add(prefix)
            out.append(f"{prefix}.shading={shading}")
    return out


def _shadow_override(scene, **change):
    """Overrides that set ``change`` (resolution, filter, kernel) on every shadowed
    light, keeping its other shadow settings."""
    out = []
    for index, light in enumerate(scene.lights):
        spec = getattr(light, "shadow", None)
        if spec is None:
            continue
        value = {"resolution": spec.resolution, "bias": spec.bias,
                 "slope_bias": spec.slope_bias, "filter": spec.filter, "kernel": spec.kernel}
        value.update(change)
        if light.type == "point":
            value["resolution"] = min(value["resolution"], 4096)
        out.append(f"lights[{index}].shadow={json.dumps(value)}")
    return out


def shadow_knob(knob):
    """Whether a knob is measured against the exact shadow rather than an image."""
    return knob.startswith("shadow ")


def knobs(scene):
    """The knobs of a scene: a list of (knob, [(setting, overrides)]), and notes:
    a list of (knob, text) for knobs reported but not rendered."""
    out = [("samples", [(str(s), [f"render.samples={s}"]) for s in SAMPLES])]
    notes = []
    if _texture_override(scene, "nearest"):
        out.append(("filter", [(f, _texture_override(scene, f)) for f in FILTERS]))
    else:
        notes.append(("filter", "skipped (no image texture)"))
    out.append(("perspective_correct",
                [(v, [f"render.perspective_correct={v}"]) for v in ("true", "false")]))
    if _shading_override(scene, "phong"):
        out.append(("shading", [(s, _shading_override(scene, s)) for s in SHADINGS]))
    else:
        notes.append(("shading", "skipped (no phong material)"))
    if _shadow_override(scene):
        out.append(("shadow resolution", [(str(r), _shadow_override(scene, resolution=r))
                                          for r in SHADOW_RESOLUTIONS]))
        out.append(("shadow filter",
                    [(f if f == "none" else f"{f} {k}x{k}",
                      _shadow_override(scene, filter=f, kernel=k))
                     for f, k in SHADOW_FILTERS]))
    notes.append(("precision", PRECISION_NOTE))
    return out, notes


def reference_overrides(scene, samples):
    """The converged reference: ``samples`` samples, trilinear, perspective-correct, phong."""
    return ([f"render.samples={samples}", "render.perspective_correct=true"]
            + _texture_override(scene, "trilinear") + _shading_override(scene, "phong"))
