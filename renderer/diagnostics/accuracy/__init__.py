"""Error against run time: how much accuracy each quality knob buys per millisecond.

For a scene, every setting that trades quality for time is rendered as overrides of the
scene (one knob at a time, the other knobs as the scene sets them):

- ``render.samples`` 1, 2, 3, 4, 8 (ordered supersampling, box-filtered);
- ``filter`` nearest, bilinear, trilinear of every material's image ``texture``
  (skipped when the scene has no image texture);
- ``render.perspective_correct`` true and false;
- ``shading`` phong_map against phong for every phong (or phong_map) material
  (skipped when the scene has none);
- ``shadow resolution`` 256 to 4096 and ``shadow filter`` none, pcf 1x1, 3x3, 5x5 of
  every shadowed light (skipped when the scene has none), measured against the exact
  shadow instead of an image: ray casting from the surface seen at each pixel centre
  (``shadowing``), the RMSE of the map's lit fraction against it on the 0-255 scale and
  ``over`` the fraction of pixels whose shadowing disagrees;
- precision: not a knob, reported, not rendered: the kernels compute in float64 and
  store float32 samples (the stability case ``precision_samples`` compares float64 ones).

Each setting gets the median time of ``frames`` warm renders (after one that compiles;
settings that render the same configuration, such as the scene's own sample count under
every knob, are rendered and timed once, and the timing goes in rounds over all of them,
see :func:`measure`) and its error against a reference: the scene at ``reference_samples`` samples with the
best settings (trilinear, perspective-correct, phong), or, where one exists, an analytic
image (:func:`analytic_reference`): the exact pixel coverage of an unlit plane; the
exact box-filtered image of an unlit plane with an image texture (its texels as
piecewise-constant cells, integrated through the perspective mapping:
:func:`textured_plane_image`); or the closed-form image of a Lambertian sphere under an
orthographic camera. With an analytic reference the supersampled reference is measured
against it too (knob ``reference``).

Errors are on the 0-255 scale of the 8-bit images: RMSE over all channels, PSNR, the
maximum channel difference and the fraction of pixels with a channel off by more than
2/255 (``images.compare`` with tolerance 2).

The package's modules: ``settings`` (the knobs, their settings as scene overrides, the
:class:`Row` of each), ``references`` (exact pixel coverage, the unlit plane, the
Lambertian sphere), ``textured`` (the textured plane's exact image), ``shadowing`` (the
ray-cast shadow and the maps' agreement with it), ``measuring`` (the
metrics, the choice of reference, :func:`measure`) and ``report`` (the Pareto front, best
per budget, table, CSV, JSON and the plot).
"""
from .settings import (
    ANALYTIC_SUBSAMPLES, BUDGETS, FILTERS, PRECISION_NOTE, Row, SAMPLES, SHADINGS,
    SHADOW_FILTERS, SHADOW_REFERENCE, SHADOW_RESOLUTIONS, TEXTURED_LABEL, TOLERANCE,
    _texture_override, knobs, reference_overrides, shadow_knob,
)
from .references import (
    clip_polygon, convex_hull, pixel_coverage, polygon_area, sphere_image,
)
from .textured import (
    TEXTURED_MAX_PIECES, _textured_plane, batch_areas, clip_batch,
    integrate_textured_plane, textured_plane_image, textured_plane_sampled,
)
from .measuring import (
    analytic_reference, configuration, errors, measure, reference_pixels, shadow_errors,
    timed,
)
from .report import (
    CSV_FIELDS, HEADS, KNOB_COLOURS, RMSE_FLOOR, best_per_budget, format_budgets,
    format_table, pareto_front, plot, table_cells, write_csv, write_json,
)
