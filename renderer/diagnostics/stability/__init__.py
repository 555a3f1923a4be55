"""Numerical stability: stiff and extreme cases, each checking a property.

Every case is a plain function that takes no arguments and returns a :class:`Result`
(name, property, measured figure, passed). ``tests/test_stability.py`` asserts that each
passes and ``scanline stability`` prints them as a table, so both run the same code.
``CASES`` lists them in order; :func:`run_case` turns an exception into a failed record.

The references are computed independently of the renderer's own arithmetic (in
``references``):

- coverage: a pixel centre belongs to a triangle under the top-left rule (y down): it is
  inside when every edge function is positive, or zero on a left edge or a flat top edge
  (:func:`reference_cover`, float64, exact for coordinates on a 1/256 grid) and the same
  in exact integer arithmetic for any float64 coordinates (:func:`exact_cover`: every
  float64 is a dyadic rational, so scaled by a power of two it is an integer);
- images: per-pixel ray casting for unlit scenes (:func:`raycast`) and the Phong formula
  of renderer/shading.py's contract evaluated in float64 for lit ones;
- textures: the sampler compared with itself at the fractional part of u, v.

Drawn pixels are observed through the raster kernel directly (as tests/test_raster.py
does) or through :func:`capture`, which runs ``pipeline.render`` and keeps the float
colour buffer (NaN would vanish in the 8-bit image: resolve counts NaN as 0) and the
window-space triangles it rasterised.

The package's modules:

- ``references``: :class:`Result` and the independent references above, with the
  helpers the cases share (the raster kernel run directly, :func:`capture`, scenes,
  mesh files, :func:`raycast`);
- the cases, by group: ``geometry`` (degenerate triangles, slivers, watertight meshes),
  ``coverage`` (random triangles), ``depth`` (depth precision, the eye plane, the camera
  inside a mesh), ``scale`` (huge and tiny triangles, world scale), ``lighting``
  (shading against the Phong formula), ``inputs`` (input errors), ``sampling``
  (textures and float32 samples), ``transparency`` (opacity 0 and 1, a thousand
  stacked layers against the closed-form blend), ``shadows`` (shadow maps against the
  ray-cast shadow: a light edge-on to a plane, a contact, a light inside a closed mesh,
  a huge scene).

Each case returns a Result; the property string says what is asserted, the figure
what was measured.
"""
import numpy as np

from .references import (
    Result, _result, _scene, capture, draw_counts, drawn_alone, exact_cover, kernel_draw,
    raycast, reference_cover, render_buffers,
)
from .geometry import (
    DEGENERATE, SLIVER_ASPECT, SLIVER_FANS, degenerate_kernel, degenerate_pipeline,
    sliver_coverage, sliver_fans, watertight_sphere, watertight_torus,
)
from .coverage import COVERAGE_SIZE, GRID, coverage_check, coverage_random, random_triangle
from .depth import (
    BEHIND_TRIANGLES, DEPTH_GAPS, DEPTH_GAP_REQUIRED, DEPTH_ONSET_GAPS, DEPTH_RATIOS,
    EYE_TRIANGLES, camera_inside, depth_fighting, depth_precision, eye_plane,
)
from .scale import (
    TINY, WORLD_SCALE_FRACTION, WORLD_SCALE_LEVELS, huge_triangles_kernel,
    huge_triangles_pipeline, tiny_triangles, world_scale,
)
from .lighting import (
    MIN_LENGTH, SHADING_TOLERANCE, phong_reference, shading_light_at_surface,
    shading_shininess, shading_zero_normals,
)
from .inputs import (
    NONFINITE_OBJ, light_direction_scale, light_direction_zero, nonfinite_vertices,
)
from .sampling import (
    UV_OFFSETS, precision_samples, texture_1x1, texture_large_uv, texture_lod_extremes,
)
from .transparency import (
    LAYERS, LAYERS_FLOAT32_TOLERANCE, LAYERS_FLOAT64_TOLERANCE, transparency_opacity_one,
    transparency_opacity_zero, transparency_stacked_layers,
)
from .shadows import (
    SHADOW_AGREEMENT, shadow_contact, shadow_edge_on, shadow_large_scene, shadow_light_inside,
)


# ============================================================================= running

#: Every case, in the order the table lists them.
CASES = (
    degenerate_kernel, degenerate_pipeline, sliver_coverage, sliver_fans, coverage_random,
    watertight_sphere, watertight_torus, depth_precision, eye_plane, camera_inside,
    huge_triangles_kernel, huge_triangles_pipeline, tiny_triangles, world_scale,
    shading_shininess, shading_zero_normals, shading_light_at_surface, light_direction_zero,
    light_direction_scale, nonfinite_vertices, texture_large_uv, texture_lod_extremes,
    texture_1x1, precision_samples, transparency_opacity_zero, transparency_opacity_one,
    transparency_stacked_layers, shadow_edge_on, shadow_contact, shadow_light_inside,
    shadow_large_scene,
)


def run_case(case):
    """Run one case; an exception becomes a failed Result naming it (for the table)."""
    import warnings

    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            return case()
    except Exception as exc:     # noqa: BLE001 - reported as the case's verdict
        doc = (case.__doc__ or "").strip().splitlines()
        return _result(case.__name__.replace("_", " "), doc[0] if doc else "runs",
                       f"raised {type(exc).__name__}: {exc}", False)
