"""Measuring: the error metrics and timing, the reference each scene is measured against
(:func:`analytic_reference`, else the supersampled render), and :func:`measure`.
"""
import dataclasses
import statistics
import time

import numpy as np

from ... import images
from ...pipeline import render
from .settings import (
    ANALYTIC_SUBSAMPLES, Row, SHADOW_REFERENCE, TEXTURED_LABEL, TOLERANCE, knobs,
    reference_overrides, shadow_knob,
)
from .references import _analytic_plane, sphere_image
from .textured import textured_plane_image


# --------------------------------------------------------------------------- metrics


def errors(reference, image):
    """(RMSE, PSNR, max, fraction over TOLERANCE) of uint8 ``image`` against ``reference``."""
    d = images.compare(reference, image, tolerance=TOLERANCE)
    diff = reference.astype(np.float64) - image.astype(np.float64)
    rmse = float(np.sqrt(np.mean(diff * diff))) if diff.size else 0.0
    return rmse, d.psnr, d.max_abs, d.fraction


def timed(scene, frames, threads=None):
    """(median seconds of ``frames`` warm renders, image); one render first compiles."""
    image = render(scene, threads=threads)
    times = []
    for _ in range(max(1, frames)):
        t0 = time.perf_counter()
        image = render(scene, threads=threads)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), image


# -------------------------------------------------------------------------- reference


def reference_pixels(exact):
    """An analytic float image as 8-bit pixels, the way the renderer makes its own:
    through its float32 colour buffer, then ``images.to_uint8``. Only ties move: a value
    exactly halfway between two levels (a background of 0.7 is 178.5 of 255) rounds the
    renderer's way (down, 0.7 being 0.69999999 in float32) rather than up, and float64
    noise of 1e-16 just under a tie no longer pushes it down. Either would charge every
    setting a level over the whole background that no setting can remove."""
    return images.to_uint8(np.asarray(exact, dtype=np.float32))


def analytic_reference(scene):
    """(float image (H, W, 3) in 0..1, description), or None when no analytic answer."""
    plane = _analytic_plane(scene)
    if plane is not None:
        return plane
    textured = textured_plane_image(scene)
    if textured is not None:
        return textured, TEXTURED_LABEL
    sphere = sphere_image(scene, ANALYTIC_SUBSAMPLES)
    if sphere is not None:
        return sphere, f"analytic: Lambertian sphere ({ANALYTIC_SUBSAMPLES}x{ANALYTIC_SUBSAMPLES} points/pixel)"
    return None


# ---------------------------------------------------------------------------- measure


def configuration(scene):
    """What the knobs can change in a scene: samples, perspective correction, and each
    object's shading and texture filter. Settings of one configuration render the same
    image (the scene's own samples, filter and shading each appear under every knob),
    so :func:`measure` renders and times each configuration once."""
    shadows = tuple(None if getattr(light, "shadow", None) is None
                    else dataclasses.astuple(light.shadow) for light in scene.lights)
    return (scene.render.samples, scene.render.perspective_correct,
            tuple((obj.material.shading, getattr(obj.material.texture, "filter", None))
                  for obj in scene.objects), shadows)


def shadow_errors(scene):
    """(RMSE, PSNR, max, fraction over) of the scene's shadows against the exact ones,
    on the 0-255 scale: the lit fraction of each shadowed light at every pixel seeing a
    surface that faces it, against 1 or 0 as the ray says (diagnostics/accuracy/
    shadowing.py); ``over`` is the fraction of those pixels whose rounded lit fraction
    disagrees with the ray."""
    from . import shadowing

    rows = shadowing.shadow_agreement(scene)
    diff = np.concatenate([r["mapped"] - r["exact"] for r in rows]) if rows else np.zeros(0)
    if diff.size == 0:
        return 0.0, float("inf"), 0, 0.0
    rmse = 255.0 * float(np.sqrt(np.mean(diff * diff)))
    psnr = float("inf") if rmse == 0 else 20 * np.log10(255.0 / rmse)
    over = float(np.mean(np.abs(diff) > 0.5))
    return rmse, psnr, int(round(255 * np.abs(diff).max())), over


def measure(name, make_scene, frames=3, reference_samples=8, threads=None, log=None):
    """Rows for one scene. ``make_scene(overrides)`` returns the Scene with the given
    "key.path=value" overrides (e.g. ``lambda o: load_scene(path, o)``); ``log(text)``
    hears progress.

    Every distinct :func:`configuration` is rendered once (which compiles its kernels
    and gives the image that is measured), then timed in ``frames`` rounds, each round
    rendering every configuration once: on a shared machine a change of load then falls
    on all settings alike instead of on the few measured while it lasts, and a setting
    listed under two knobs gets one time."""
    log = log or (lambda text: None)
    base = make_scene([])
    settings, notes = knobs(base)
    ref_over = reference_overrides(base, reference_samples)
    exact = analytic_reference(base)
    jobs = [(knob, setting, over) for knob, values in settings for setting, over in values]
    if exact is not None:   # the supersampled reference is measured too: time it
        jobs.insert(0, ("reference", f"samples {reference_samples}", ref_over))
        reference, label = reference_pixels(exact[0]), exact[1]
    configs, keys = {}, []
    for knob, setting, over in jobs:
        scene = make_scene(over)
        key = configuration(scene)
        if key not in configs:
            log(f"{name}: {knob} = {setting}")
            configs[key] = (scene, render(scene, threads=threads), [])
        keys.append(key)
    if exact is None:
        scene = make_scene(ref_over)
        key = configuration(scene)
        log(f"{name}: reference ({reference_samples}x{reference_samples} samples)")
        reference = configs[key][1] if key in configs else render(scene, threads=threads)
        label = f"supersampled {reference_samples}x{reference_samples}"
    for k in range(max(1, frames)):
        log(f"{name}: timing, round {k + 1} of {max(1, frames)}")
        for scene, _, times in configs.values():
            t0 = time.perf_counter()
            render(scene, threads=threads)
            times.append(time.perf_counter() - t0)
    rows = []
    for (knob, setting, over), key in zip(jobs, keys):
        scene, image, times = configs[key]
        if shadow_knob(knob):   # against the exact shadow, not an image
            rows.append(Row(name, knob, setting, 1000 * statistics.median(times),
                            *shadow_errors(scene), reference=SHADOW_REFERENCE,
                            overrides=over))
            continue
        rows.append(Row(name, knob, setting, 1000 * statistics.median(times),
                        *errors(reference, image), reference=label, overrides=over))
    for knob, text in notes:
        rows.append(Row(name, knob, "-", reference=label, note=text))
    return rows
