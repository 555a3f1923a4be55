"""``scanline bench``: frame times, throughput, memory and stages, beside OpenGL (llvmpipe).

The measuring is ``benchmarks/suite.py`` (each scene in a fresh process of its own); this
module chooses the scenes, reports progress on standard error and prints the table (or
``--json``).
"""
import json
import sys
from pathlib import Path

import click


STAGE_HEADS = (("geometry", "geom"), ("setup", "setup"), ("raster and shade", "raster"),
               ("output", "output"), ("outputs", "aov"))


def load_suite():
    """The benchmark suite (benchmarks/suite.py, installed as renderer.benchmarks.suite)."""
    from renderer.benchmarks import suite

    return suite


# ---------------------------------------------------------------------------- formatting


def _num(value, fmt, scale=1.0):
    return "-" if value is None else format(value * scale, fmt)


def _table(heads, rows, left=1):
    """Aligned columns: the first ``left`` columns to the left, the rest to the right. A
    row given as (cells, text) prints ``cells`` then ``text`` in place of the rest."""
    widths = [len(h) for h in heads]
    for row in rows:
        cells = row[0] if isinstance(row, tuple) else row
        for k, cell in enumerate(cells):
            widths[k] = max(widths[k], len(cell))

    def line(cells):
        out = [c.ljust(w) if k < left else c.rjust(w)
               for k, (c, w) in enumerate(zip(cells, widths))]
        return "  ".join(out)

    lines = [line(heads), "  ".join("-" * w for w in widths)]
    for row in rows:
        if isinstance(row, tuple):
            cells, text = row
            lines.append((line(cells) + "  " + text).rstrip())
        else:
            lines.append(line(row).rstrip())
    return lines


def _size(r):
    size = f"{r['width']}x{r['height']}"
    return size + (f"x{r['samples']}" if r.get("samples", 1) > 1 else "")


def _ns_per_pixel(seconds, r):
    return f"{1e9 * seconds / (r['width'] * r['height'] * r.get('samples', 1) ** 2):.1f}"


def _gl_cells(r):
    gl = r.get("gl") or {}
    if not gl.get("median_s"):
        return ["-", "-", "-", "-"]
    psnr = "inf" if gl.get("psnr") is None else f"{gl['psnr']:.1f}"
    return [f"{1000 * gl['median_s']:.1f}", _ns_per_pixel(gl["median_s"], r),
            f"{r['median_s'] / gl['median_s']:.2f}", psnr]


def scene_lines(results):
    heads = ["scene", "size", "triangles", "ms", "ns/px", "Mtri/s", "Mpx/s", "RSS MB",
             "heap MB", *[h for _, h in STAGE_HEADS], "GL ms", "GL ns/px", "ours/GL", "PSNR"]
    rows = []
    for r in results:
        name = r.get("name") or Path(r["path"]).stem
        if r["status"] != "ok":
            rows.append(([name], f"{r['status']}: {r.get('reason')}"))
            continue
        stages = r.get("stages_s", {})
        cells = [name, _size(r), f"{r['triangles']:,}", f"{1000 * r['median_s']:.1f}",
                 _ns_per_pixel(r["median_s"], r),
                 _num(r["triangles_per_s"], ".2f", 1e-6),
                 _num(r["shaded_pixels_per_s"], ".1f", 1e-6),
                 _mb(r.get("peak_rss_mb")), _mb(r.get("tracemalloc_peak_mb")),
                 *[_num(stages.get(key), ".1f", 1000) for key, _ in STAGE_HEADS],
                 *_gl_cells(r)]
        notes = []
        if r.get("compiled"):
            notes.append("compiled its kernels twice: RSS includes LLVM's")
        gl_error = (r.get("gl") or {}).get("error")
        if gl_error and not (r.get("gl") or {}).get("unavailable"):
            notes.append(f"GL: {gl_error}")
        rows.append((cells, "; ".join(notes)) if notes else cells)
    return _table(heads, rows)


LEGEND = """\
ms: median frame (the whole renderer.render call); ns/px: ms per sample of the image
(width x height x samples^2), in nanoseconds; Mtri/s: triangles in / median;
Mpx/s: pixels shaded / median; RSS MB: peak resident memory of the scene's own fresh
process (ru_maxrss: interpreter, Numba and the cached kernels included; a scene whose
kernels had to compile is measured again once they are cached); heap MB: tracemalloc peak
of one warm render (Python and NumPy allocations, the kernels' arrays included);
geom, setup, raster, output: median ms of each stage (RenderStats); aov: the outputs
beyond colour ("heavy +outputs": every one, renderer/outputs.py); GL ms: llvmpipe's
median frame into an RGBA8 framebuffer (clear, draw, glFinish; no upload); GL ns/px:
the same per sample; ours/GL: ms / GL ms; PSNR: ours against llvmpipe's image in dB
(inf: identical)."""


def _mb(value):
    return "-" if value is None else format(value, ".1f" if value < 10 else ".0f")


def target_lines(targets):
    width = max(len(t["text"]) for t in targets)
    out = ["targets (printed beside the figures, not asserted):"]
    for t in targets:
        value, unit = t["value"], t["unit"]
        if value is None:
            shown, verdict = "-", "not measured in this run"
        else:
            if unit == "triangles/s":
                shown = f"{value / 1e6:.2f}M triangles/s"
            elif unit == "x":
                shown = f"{value:.2f}x"
            elif unit == "MB":
                shown = f"{value:.0f} MB"
            else:
                shown = f"{value:.2f} s"
            verdict = "met" if t["met"] else "missed"
            if t.get("scene"):
                verdict += f" ({t['scene']})"
        out.append(f"  {t['text']:<{width}}  {shown:>18}  {verdict}")
    return out


def example_lines(rows, size, same_image):
    """The example scenes at ``size`` beside llvmpipe; a row GL draws differently is
    marked, and left out of the target."""
    heads = ["scene", "size", "triangles", "ms", "ns/px", "GL ms", "GL ns/px", "ours/GL",
             "PSNR"]
    table = []
    for r in rows:
        if r["status"] != "ok":
            table.append(([r["name"]], f"{r['status']}: {r.get('reason')}"))
            continue
        cells = [r["name"], _size(r), f"{r['triangles']:,}", f"{1000 * r['median_s']:.1f}",
                 _ns_per_pixel(r["median_s"], r), *_gl_cells(r)]
        gl = r.get("gl") or {}
        if gl.get("median_s") and not same_image(r):
            table.append((cells, "GL draws it differently: not in the target"))
        else:
            table.append(cells)
    return ([f"example scenes at {size[0]}x{size[1]} (image.width and image.height set; "
             "their own sizes are in the table above):"]
            + ["  " + line for line in _table(heads, table)])


def kernel_lines(rows):
    heads = ["variant", "scene", "triangles", "frame ms", "first render s", "compile s"]
    table = []
    for r in rows:
        if r["status"] != "ok":
            table.append(([r["name"], Path(r["path"]).name], f"{r['status']}: {r['reason']}"))
            continue
        table.append([r["name"], Path(r["path"]).name, f"{r['triangles']:,}",
                      f"{1000 * r['median_s']:.1f}", f"{r['first_render_s']:.2f}",
                      f"{r['compile_s']:.2f}"])
    return (["specialised kernels: warm frame, and the first render of a fresh process "
             "with an empty Numba cache",
             "(compile = first render - warm frame; it includes the kernels both share)"]
            + ["  " + line for line in _table(heads, table, left=2)])


def huge_lines(r):
    head = f"memory at 8K: {r.get('name', 'heavy')} ({r.get('path', '')})"
    if r.get("status") != "ok":
        return [head, f"  {r.get('status')}: {r.get('reason')}"]
    return [head, f"  peak RSS {r['peak_rss_mb']:.0f} MB (before the scene: "
                  f"{r['baseline_rss_mb']:.0f} MB), frame {1000 * r['median_s']:.0f} ms"]


def startup_lines(s, targets):
    by_key = {t["key"]: t for t in targets}
    out = [f"start-up: time to first image, a whole `scanline render` process, {s['path']}"]
    if s.get("status") != "ok":
        return out + [f"  failed: {s.get('reason')}"]
    for key, label, value, extra in (
            ("startup_cold", "empty cache", s["cold_s"], ""),
            ("startup_variant", "new variant", s.get("variant_s"),
             f" ({s.get('variant_path')}, the shared kernels cached)"),
            ("startup_warm", "warm cache", s["warm_s"],
             f" (median of {s['runs']}, min {min(s['warm_times_s']):.2f} s)")):
        if value is None:
            continue
        t = by_key[key]
        out.append(f"  {label:<11} {value:6.2f} s{extra}   target: {t['text'].split(', ')[-1]}"
                   f" ({'met' if t['met'] else 'missed'})")
    return out


def scaling_lines(name, part):
    heads = [part["size"], "ms", "M " + part["size"] + "/s"]
    rows = []
    for p in part["points"]:
        if p["status"] != "ok":
            rows.append(([p["label"]], f"{p['status']}: {p['reason']}"))
            continue
        rows.append([p["label"], f"{1000 * p['median_s']:.1f}",
                     f"{p['size'] / p['median_s'] / 1e6:.2f}"])
    slope = part["exponent"]
    fit = "-" if slope is None else f"{slope:.2f}"
    return ([f"scaling against {name} ({part['scene']}):"]
            + ["  " + line for line in _table(heads, rows)]
            + [f"  fitted exponent: time ~ {part['size']}^{fit} (least squares on log-log)"])


# ------------------------------------------------------------------------------- command


@click.command()
@click.argument("scenes", nargs=-1, type=click.Path(dir_okay=False))
@click.option("--frames", type=click.IntRange(min=1),
              help="Warm frames per scene after one that compiles (default 7; 3 with --quick).")
@click.option("--threads", type=click.IntRange(min=1),
              help="Raster threads, ours and llvmpipe's (default: all cores).")
@click.option("--json", "as_json", is_flag=True, help="Print JSON for machines instead of tables.")
@click.option("--no-gl", is_flag=True, help="Do not run the OpenGL (llvmpipe) reference.")
@click.option("--quick", is_flag=True, help="Only the example scenes (scenes/*.yaml), 3 frames.")
@click.option("--full", is_flag=True,
              help="Also specialised kernels (cold compiles), start-up processes, "
                   "scaling with resolution and triangles, and the example scenes at "
                   "1920x1080: minutes.")
def bench(scenes, frames, threads, as_json, no_gl, quick, full):
    """Benchmark SCENEs (default: the benchmark and example scenes) against OpenGL.

    Each scene is rendered once to compile or load its kernels, then FRAMES more times in
    a fresh process of its own; the table shows the median frame, triangles and shaded
    pixels per second, peak memory, the time of each stage and, beside them, Mesa
    llvmpipe's median frame for the same scene, the ratio and the PSNR of the images.
    """
    suite = load_suite()
    frames = frames or (suite.QUICK_FRAMES if quick else suite.DEFAULT_FRAMES)
    chosen = ([(Path(p).stem, Path(p)) for p in scenes] if scenes
              else suite.default_scenes(quick=quick))
    if not scenes and not quick:   # the heavy scene with every output, beside colour only
        at = next((k + 1 for k, item in enumerate(chosen) if item[0] == "heavy"), 0)
        chosen[at:at] = [tuple(item) for item in suite.OUTPUT_SCENES]
    cores = suite.default_threads()
    used = threads or cores

    def note(text):
        click.echo(text, err=True)

    def head(text):
        if not as_json:
            click.echo(text)

    plural = "s" if len(chosen) != 1 else ""
    head(f"scanline bench: {len(chosen)} scene{plural}, median of {frames} warm frames, "
         f"threads {used} (of {cores} cores)")
    gl_info = {"available": False, "reason": "--no-gl"}
    if not no_gl:
        ok, reason = suite.gl_status(threads)
        if ok:
            gl_info = {"available": True, "renderer": reason}
            head(f"OpenGL reference: {reason}, threads {used}")
        else:
            gl_info = {"available": False, "reason": reason}
            (note if as_json else head)(f"OpenGL reference unavailable, ours alone: {reason}")

    def progress(index, total, name, result):
        if result is None:
            click.echo(f"[{index}/{total}] {name} ...", err=True, nl=False)
        elif result["status"] == "ok":
            gl = result.get("gl") or {}
            extra = f", GL {1000 * gl['median_s']:.1f} ms" if gl.get("median_s") else ""
            click.echo(f" {1000 * result['median_s']:.1f} ms{extra}", err=True)
        else:
            click.echo(f" {result['status']}: {result.get('reason')}", err=True)

    load_before = suite.load_average()
    results = suite.run_scenes(chosen, frames, threads, gl_info["available"], progress)
    load_after = suite.load_average()
    report = {"frames": frames, "threads": used, "cores": cores, "gl": gl_info,
              "load_average": [load_before, load_after], "scenes": results}
    if not as_json:
        click.echo("")
        for line in scene_lines(results):
            click.echo(line)
        click.echo("")
        click.echo(LEGEND)
        loads = [x for x in (load_before, load_after) if x is not None]
        if loads:
            busy = max(loads) > cores
            click.echo(f"load average {' -> '.join(f'{x:.1f}' for x in loads)} on {cores} "
                       f"cores" + (": other processes were running; these times are slower"
                                   "\nthan an idle machine's" if busy else ""))

    # The 8K memory figure: with the benchmark scenes (not with chosen SCENEs or --quick).
    huge = None
    if not scenes and not quick:
        huge = report["huge"] = suite.huge(threads, note)
        if not as_json:
            click.echo("")
            for line in huge_lines(huge):
                click.echo(line)
        # Shadows: the heavy scene with 0, 1 and 2 shadowed lights (benchmarks/shadows.py).
        from renderer.benchmarks import shadows as shadow_bench
        report["shadows"] = shadow_bench.run(frames, threads, note)
        if not as_json:
            click.echo("")
            for line in shadow_bench.lines(report["shadows"]):
                click.echo(line)
    startup = None
    if full:
        report["kernels"] = suite.kernels(frames, threads, note)
        startup = report["startup"] = suite.startup(progress=note)
        report["scaling"] = suite.scaling(frames, threads, note)
        report["examples"] = suite.examples_at(suite.EXAMPLE_SIZE, frames, threads,
                                               gl_info["available"], note)
    report["targets"] = suite.targets(results, startup, huge, report.get("examples"))

    if as_json:
        click.echo(json.dumps(report, indent=2))
    else:
        if full:
            for block in (kernel_lines(report["kernels"]),
                          startup_lines(report["startup"], report["targets"]),
                          scaling_lines("resolution", report["scaling"]["resolution"]),
                          scaling_lines("triangle count", report["scaling"]["triangles"]),
                          example_lines(report["examples"], suite.EXAMPLE_SIZE,
                                        suite.same_image)):
                click.echo("")
                for line in block:
                    click.echo(line)
        click.echo("")
        for line in target_lines(report["targets"]):
            click.echo(line)
    if any(r["status"] == "failed" for r in results):
        sys.exit(1)

