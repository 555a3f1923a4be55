"""``scanline check``: render scenes and compare each with its golden image, for CI.

Each scene renders through the same executors as ``scanline render`` (this process, or
Dask workers with ``--workers`` / ``--scheduler``) and is compared with
``GOLDEN/<scene>.png`` (``GOLDEN/<scene>_<frame>.png`` for each frame of an animation) by
``renderer.images.compare``, the code behind ``scanline diff``. One line per image;
``--report DIR`` writes an HTML page with the expected, actual and difference images of
every failure side by side and a summary table, ``--junit FILE`` a JUnit XML report for
CI services, and ``--update`` writes the goldens that are missing or differ. Exit 0 when
every image agrees, 1 when any differs, is missing or fails to render, 2 on bad input.
"""
from __future__ import annotations

import html
import os
import sys
import time
from pathlib import Path
from typing import NamedTuple
from xml.etree import ElementTree

import click

from .command import Command


class Outcome(NamedTuple):
    """One image's verdict: ``status`` is ok, differs, missing, failed or updated."""

    name: str
    golden: str
    status: str
    detail: str
    seconds: float
    actual: object = None     # the rendered image, when there is one
    expected: object = None   # the golden, when it was read


def check(loaded, golden, tolerance, max_fraction, frames=None, workers=None, scheduler=None,
          threads=None, update=False):
    """Render every frame of ``loaded`` ([(name, scene)]) and compare: [Outcome]."""
    from renderer import animation, batch, images
    from renderer.errors import ScanlineError

    from .batch import output_for

    jobs, paths = [], {}
    for name, scene in loaded:
        numbers = animation.frame_numbers(scene, frames)
        for f in numbers:
            job = batch.Job(name, f, animation.scene_at(scene, f))
            jobs.append(job)
            # The names `scanline render ... -o GOLDEN/` gives: <scene>.png, <scene>_<f>.png
            paths[(name, f)] = output_for(os.path.join(golden, ""), name, f, len(numbers))
    outcomes = {}
    run_on = batch.executor(workers, scheduler, threads=threads)
    try:
        for result in run_on.map(jobs):
            job = result.job
            path = paths[(job.name, job.frame)]
            label = job.name if len(paths) == len(loaded) else f"{job.name} frame {job.frame}"
            if result.error:
                outcomes[(job.name, job.frame)] = Outcome(label, path, "failed", result.error,
                                                          result.seconds)
                continue
            actual = result.data
            try:
                expected = images.read_image(path) if os.path.exists(path) else None
            except ScanlineError as err:
                expected, unreadable = None, str(err)
            else:
                unreadable = None
            if expected is None:
                status, detail = "missing", unreadable or f"no golden image {path}"
            elif expected.shape != actual.shape:
                status = "differs"
                detail = (f"size {actual.shape[1]}x{actual.shape[0]}, golden "
                          f"{expected.shape[1]}x{expected.shape[0]}")
            else:
                d = images.compare(actual, expected, tolerance=tolerance,
                                   max_fraction=max_fraction)
                status = "ok" if d.agree else "differs"
                detail = (f"max difference {d.max_abs}, {d.over} pixels over "
                          f"{tolerance} ({100 * d.fraction:.3g}%), PSNR {d.psnr:.1f} dB")
            if update and status != "ok":
                images.write_image(actual, path)
                status, detail = "updated", f"{detail}; wrote {path}"
            outcomes[(job.name, job.frame)] = Outcome(label, path, status, detail,
                                                      result.seconds, actual, expected)
    finally:
        run_on.close()
    return [outcomes[(job.name, job.frame)] for job in jobs]


# ---------------------------------------------------------------------------- reports


def write_junit(outcomes, path, seconds):
    """A JUnit XML report: one testcase per image, failures and errors as JUnit says."""
    from renderer import images

    suite = ElementTree.Element(
        "testsuite", name="scanline check", tests=str(len(outcomes)),
        failures=str(sum(o.status in ("differs", "missing") for o in outcomes)),
        errors=str(sum(o.status == "failed" for o in outcomes)), time=f"{seconds:.3f}")
    for o in outcomes:
        case = ElementTree.SubElement(suite, "testcase", classname="scanline.check",
                                      name=o.name, time=f"{o.seconds:.3f}")
        if o.status in ("differs", "missing"):
            ElementTree.SubElement(case, "failure", message=o.detail, type=o.status)
        elif o.status == "failed":
            ElementTree.SubElement(case, "error", message=o.detail, type="render")
    data = ElementTree.tostring(suite, encoding="utf-8", xml_declaration=True)
    images.write_bytes(data, path)


def write_report(outcomes, folder):
    """An HTML page in ``folder``: a summary table, then expected, actual and difference
    images side by side for each image that did not agree."""
    from renderer import images

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    rows, panels = [], []
    for k, o in enumerate(outcomes):
        rows.append(f"<tr class='{o.status}'><td>{html.escape(o.name)}</td>"
                    f"<td>{o.status}</td><td>{html.escape(o.detail)}</td></tr>")
        if o.status == "ok":
            continue
        cells = []
        for label, image in (("expected", o.expected), ("actual", o.actual),
                             ("difference", None if o.expected is None or o.actual is None
                              or o.expected.shape != o.actual.shape
                              else images.diff_image(o.expected, o.actual))):
            if image is None:
                cells.append(f"<figure><figcaption>{label}</figcaption><p>none</p></figure>")
                continue
            name = f"{k:03d}_{label}.png"
            images.write_image(image, folder / name)
            cells.append(f"<figure><img src='{name}' alt='{label}'>"
                         f"<figcaption>{label}</figcaption></figure>")
        panels.append(f"<section><h2>{html.escape(o.name)}: {o.status}</h2>"
                      f"<p>{html.escape(o.detail)}</p><div class='row'>{''.join(cells)}"
                      "</div></section>")
    agree = sum(o.status == "ok" for o in outcomes)
    page = f"""<!doctype html>
<html><head><meta charset="utf-8"><title>scanline check</title>
<style>
body {{ font-family: sans-serif; margin: 2em; }}
table {{ border-collapse: collapse; }} td, th {{ border: 1px solid #ccc; padding: 4px 8px; }}
tr.ok td:nth-child(2) {{ color: #080; }} tr.differs td:nth-child(2),
tr.missing td:nth-child(2), tr.failed td:nth-child(2) {{ color: #b00; font-weight: bold; }}
.row {{ display: flex; gap: 1em; }} figure {{ margin: 0; }}
img {{ max-width: 32vw; image-rendering: pixelated; border: 1px solid #888; }}
</style></head><body>
<h1>scanline check: {agree} of {len(outcomes)} agree</h1>
<table><tr><th>image</th><th>status</th><th>detail</th></tr>
{''.join(rows)}
</table>
{''.join(panels)}
</body></html>
"""
    images.write_bytes(page.encode(), folder / "index.html")


@click.command("check", cls=Command)
@click.argument("scenes", nargs=-1, required=True, type=click.Path(dir_okay=False),
                metavar="SCENE...")
@click.option("--golden", required=True, type=click.Path(file_okay=False),
              help="Folder of golden images, <scene>.png each.")
@click.option("--tolerance", default=0, show_default=True, type=click.IntRange(0, 255),
              help="Largest per-channel difference (0-255) a pixel may have and agree.")
@click.option("--max-fraction", default=0.0, show_default=True,
              type=click.FloatRange(0.0, 1.0),
              help="Largest fraction of pixels allowed over the tolerance.")
@click.option("--frames", "frame_range", metavar="A:B[:STEP]",
              help="Only these frames of animated scenes.")
@click.option("--report", type=click.Path(file_okay=False),
              help="Write an HTML report (index.html and images) to this folder.")
@click.option("--junit", type=click.Path(dir_okay=False), help="Write a JUnit XML report.")
@click.option("--update", is_flag=True, help="Write the goldens that are missing or differ.")
@click.option("--set", "sets", multiple=True, metavar="KEY=VALUE",
              help="Override a scene key in every scene (the value is YAML). Repeatable.")
@click.option("--workers", type=click.IntRange(min=1),
              help="Render on a local Dask cluster of N worker processes.")
@click.option("--scheduler", metavar="tcp://HOST:PORT",
              help="Render on the Dask cluster whose scheduler is at this address.")
@click.option("--threads", type=click.IntRange(min=1), help="Raster threads per image.")
@click.option("-q", "--quiet", is_flag=True, help="Print only the images that do not agree.")
def check_command(scenes, golden, tolerance, max_fraction, frame_range, report, junit,
                  update, sets, workers, scheduler, threads, quiet):
    """Render SCENE... and compare each with GOLDEN/<scene>.png: exit 0 when all agree."""
    from renderer import scene as scene_mod
    from renderer.errors import OutputError

    from .batch import parse_frames

    frames = parse_frames(frame_range)
    if not os.path.isdir(golden) and not update:
        raise OutputError(f"{golden}: no such folder of golden images")
    os.makedirs(golden, exist_ok=True)
    if junit and not os.path.isdir(os.path.dirname(junit) or "."):
        raise OutputError(f"{junit}: the folder {os.path.dirname(junit)} does not exist")
    loaded = [(Path(path).stem, scene_mod.load_scene(path, list(sets))) for path in scenes]
    start = time.perf_counter()
    outcomes = check(loaded, golden, tolerance, max_fraction, frames, workers, scheduler,
                     threads, update)
    seconds = time.perf_counter() - start
    for o in outcomes:
        if not quiet or o.status not in ("ok", "updated"):
            click.echo(f"{o.status.upper():8} {o.name}: {o.detail}")
    bad = [o for o in outcomes if o.status in ("differs", "missing", "failed")]
    click.echo(f"{len(outcomes) - len(bad)} of {len(outcomes)} images agree "
               f"({seconds:.1f} s)")
    if junit:
        write_junit(outcomes, junit, seconds)
    if report:
        write_report(outcomes, report)
        click.echo(f"report: {os.path.join(report, 'index.html')}")
    sys.exit(1 if bad else 0)
