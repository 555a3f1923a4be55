"""``scanline``: render scene files, validate them, and compare images.

Every error caused by input is one line on standard error naming the file and the key
or line, with exit status 2; ``diff`` exits 1 when images differ beyond the limits.
"""
import gc
import os
import signal
import sys
import time
from pathlib import Path

import click

from renderer import __version__

from .command import Command


class _Group(click.Group):
    """The ``scanline`` group: a usage error (a bad option value, a missing argument) is
    one line and exit status 2 like every other bad input, and Ctrl-C exits 130 without
    click's "Aborted!"."""

    command_class = Command

    #: Commands in modules of their own, imported only when named (or listed by --help),
    #: so that `scanline render` does not pay for their imports.
    lazy = {"stability": ("renderer.cli.stability", "stability"),
            "bench": ("renderer.cli.bench", "bench"),
            "accuracy": ("renderer.cli.accuracy", "accuracy"),
            "check": ("renderer.cli.check", "check_command"),
            "compile": ("renderer.cli.compile", "compile_command")}

    def list_commands(self, ctx):
        return sorted({*super().list_commands(ctx), *self.lazy})

    def get_command(self, ctx, name):
        if name in self.lazy and name not in self.commands:
            import importlib

            module, attribute = self.lazy[name]
            self.add_command(getattr(importlib.import_module(module), attribute), name)
        return super().get_command(ctx, name)

    def main(self, args=None, prog_name=None, **extra):
        try:
            return super().main(args=args, prog_name=prog_name, standalone_mode=False,
                                **extra)
        except click.UsageError as err:
            hint = f" (try '{err.ctx.command_path} --help')" if err.ctx is not None else ""
            click.echo(f"error: {err.format_message()}{hint}", err=True)
            sys.exit(2)
        except click.ClickException as err:
            click.echo(f"error: {err.format_message()}", err=True)
            sys.exit(err.exit_code)
        except (click.Abort, KeyboardInterrupt):
            click.echo("interrupted", err=True)
            sys.exit(130)


#: True in the ``scanline`` process itself (set by :func:`run`), False where a program
#: calls ``main`` (the tests' CliRunner): only then does render pause the collector and
#: choose NumPy's BLAS threads, which are the whole process's.
_whole_process = False


def _one_blas_thread():
    """In a ``scanline render`` process (and the processes it starts: a compiling child,
    Dask workers), NumPy's BLAS on one thread unless the environment says otherwise:
    OpenBLAS otherwise starts a thread per core as NumPy is imported, which spin-waits
    for work there is none of (the renderer's only products are of 4x4 matrices and
    of a few vectors; its threads are its own, the kernels'). On this 2-core machine
    that was 100 ms of ``import numpy`` and 170 ms of CPU of a warm render, under load.
    Set before the first import of NumPy (run() imports none), or it changes nothing."""
    if _whole_process and "numpy" not in sys.modules:
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def _pause_collector():
    """Pause Python's cyclic garbage collector for a ``scanline render`` process's
    start-up and its one image: the imports (Numba's above all) make some 70,000
    long-lived container objects, which the collector would traverse again and again
    (over 200 collections, 40 ms or more of a warm half-second process) to free almost
    nothing, and a render whose kernels load from the cache makes little garbage.
    :func:`_resume_collector` freezes what was made so far (never traversed again) and
    collects as usual from there: before a batch of images, as soon as a kernel
    compiles (which makes garbage by the megabyte), and after the image is rendered.
    Returns whether it paused."""
    if not _whole_process or not gc.isenabled():
        return False
    gc.disable()
    return True


def _resume_collector(paused):
    if paused and not gc.isenabled():
        gc.freeze()
        gc.enable()


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", prog_name="scanline")
def main():
    """scanline: a Numba scanline rasteriser for scene YAML files."""


def _parse_aovs(aovs, depth_scale):
    """--aov NAME=PATH values as (name, path) pairs; a bad one is a usage error."""
    from renderer.kinds import OUTPUT_NAMES as NAMES

    if not (depth_scale > 0 and depth_scale < float("inf")):
        raise click.BadParameter(f"must be a positive number, got {depth_scale}",
                                 param_hint="--depth-scale")
    pairs = []
    for value in aovs:
        name, sep, path = value.partition("=")
        if not sep or not path:
            raise click.BadParameter(f"{value!r}: expected NAME=PATH, e.g. "
                                     "depth=depth.exr", param_hint="--aov")
        if name not in NAMES:
            raise click.BadParameter(f"{value!r}: unknown output {name!r} (known: "
                                     f"{', '.join(NAMES)})", param_hint="--aov")
        pairs.append((name, path))
    return pairs


def _overrides(width, height, samples, sets):
    out = list(sets)
    if width is not None:
        out.append(f"image.width={width}")
    if height is not None:
        out.append(f"image.height={height}")
    if samples is not None:
        out.append(f"render.samples={samples}")
    return out


_set_option = click.option("--set", "sets", multiple=True, metavar="KEY=VALUE",
                           help="Override a scene key, e.g. --set camera.fov=45 or "
                                "objects[0].material.diffuse=[1,0,0] (the value is YAML); "
                                "[+] appends to a list, e.g. --set 'lights[+]={type: point, "
                                "position: [0, 3, 0]}'. Repeatable.")


@main.command()
@click.argument("scenes", nargs=-1, required=True, type=click.Path(dir_okay=False),
                metavar="SCENE...")
@click.option("-o", "--output", required=True, type=click.Path(),
              help="Image to write; the format follows the extension (.png, .jpg, ...). "
                   "For several scenes or frames a template: 'out/{scene}.png', "
                   "'out/frame_{frame:04d}.png', or a folder 'out/'; a .mp4 or .gif "
                   "writes each scene's frames as a video.")
@click.option("--width", type=int, help="Image width in pixels (overrides image.width).")
@click.option("--height", type=int, help="Image height in pixels (overrides image.height).")
@click.option("--samples", type=int, help="Supersampling per axis (overrides render.samples).")
@_set_option
@click.option("--threads", type=click.IntRange(min=1), help="Raster threads (default: all cores).")
@click.option("--stats", is_flag=True, help="Print triangle counts, pixels and time per stage.")
@click.option("-q", "--quiet", is_flag=True, help="Print nothing on success.")
@click.option("--frames", "frame_range", metavar="A:B[:STEP]",
              help="Render only these frames of an animation (B excluded), or one: N.")
@click.option("--workers", type=click.IntRange(min=1),
              help="Render on a local Dask cluster of N worker processes.")
@click.option("--scheduler", metavar="tcp://HOST:PORT",
              help="Render on the Dask cluster whose scheduler is at this address.")
@click.option("--resume", is_flag=True,
              help="Skip outputs that already exist and read back as images.")
@click.option("--aov", "aovs", multiple=True, metavar="NAME=PATH",
              help="Also write an output beyond colour: depth, normal, object_id, uv, "
                   "alpha, linear (or color) to PATH, as .npy, .exr or .png by its "
                   "extension. Repeatable.")
@click.option("--depth-scale", type=float, default=1000.0, show_default=True,
              help="A depth PNG holds round(depth * this) in 16 bits.")
@click.version_option(__version__, "--version", prog_name="scanline")
def render(scenes, output, width, height, samples, sets, threads, stats, quiet, frame_range,
           workers, scheduler, resume, aovs, depth_scale):
    """Render SCENE... to images: one file, or several scenes and animation frames.

    Prints one line on success (the image written, its size, the time) unless --quiet,
    and a warning on standard error when nothing was drawn, saying why. Several images
    render in this process (kernels compile once), or on Dask workers with --workers or
    --scheduler; a progress bar shows on a terminal."""
    _one_blas_thread()
    paused = _pause_collector()   # until rendered or compiling (an error ends the process)
    from renderer import images, scene as scene_mod

    start = time.perf_counter()
    aov = _parse_aovs(aovs, depth_scale)
    frames = None
    if frame_range is not None:    # cli/batch.py is for many images; one does without
        from .batch import parse_frames

        frames = parse_frames(frame_range)
    overrides = _overrides(width, height, samples, sets)
    loaded = [(Path(path).stem, scene_mod.load_scene(path, overrides)) for path in scenes]
    many = (len(loaded) > 1 or workers or scheduler or frames is not None or resume
            or any(s.animation is not None for _, s in loaded)
            or os.path.splitext(output)[1].lower() == ".mp4"
            or output.endswith(("/", os.sep)) or os.path.isdir(output)
            or any("{" in path for _, path in aov))   # --aov templates: {scene}, {frame}
    if many:
        if stats:
            raise click.UsageError("--stats reports one image; render one scene for it")
        _resume_collector(paused)
        from . import batch

        sys.exit(batch.run(loaded, output, frames, workers, scheduler, threads, resume,
                           quiet, aov, depth_scale))
    (_, loaded), = loaded
    scene = scenes[0]
    size = (loaded.image.width, loaded.image.height)
    images.check_output_path(output, size)
    for name, path in aov:   # every output checked before anything renders
        images.check_output_file(name, path, size)
    paths = [os.path.abspath(output)] + [os.path.abspath(path) for _, path in aov]
    for (name, path), key in zip(aov, paths[1:]):
        if paths.count(key) > 1:
            raise click.BadParameter(f"{name}={path}: {path} is written twice",
                                     param_hint="--aov")
    from renderer import pipeline, precompile, threadpool, variants

    # The outputs asked for decide whether the kernel keeps float samples (bytes_out).
    variant = variants.variant_for(loaded, ("color",) + tuple(name for name, _ in aov))
    # render.samples is per axis: s x s samples a pixel.
    images.check_image_size(loaded.image.width, loaded.image.height,
                            loaded.render.samples ** 2,
                            pipeline.buffer_bytes_per_sample(variant))
    from .compiling import CompileWatch, estimate, say_compiling, split_stages

    # With an empty kernel cache: the raster kernel compiles in a second process while
    # this one compiles the geometry stage. Either compiling is said on stderr, once.
    child = precompile.start(variant)

    def first_compile():
        _resume_collector(paused)     # compiling makes garbage: collect it as always
        if not quiet:
            say_compiling(estimate(variant, child))

    watch = CompileWatch(on_first=first_compile)
    if child:
        watch.announce()
    loaded_at = time.perf_counter()
    record = pipeline.RenderStats()
    with watch:
        if aov:
            result = pipeline.render(loaded, threads=threads, stats=record,
                                     outputs=("color",) + tuple(name for name, _ in aov))
            image = result["color"]
        else:
            image = pipeline.render(loaded, threads=threads, stats=record)
    rendered_at = time.perf_counter()
    _exit_if_terminated()
    # One image, then the process ends: the render threads kept for a next render
    # (renderer/threadpool.py) end now, not idle beside the writing and the exit.
    threadpool.shutdown()
    _resume_collector(paused)
    for begin, end in precompile.waits:
        watch.waited(begin, end)
    record.seconds = split_stages(record.seconds, loaded_at, watch.intervals)
    images.write_image(image, output)
    for name, path in aov:
        images.write_output(name, result[name], path, depth_scale)
    reason = record.nothing_drawn()
    if reason:
        click.echo(f"warning: {scene}: nothing drawn: {reason}", err=True)
    if stats:
        record.seconds["write"] = time.perf_counter() - rendered_at
        record.seconds["load scene"] = loaded_at - start
        for line in record.lines():
            click.echo(line)
        click.echo(f"time total: {1000 * (time.perf_counter() - start):.1f} ms")
    elif not quiet:
        click.echo(f"wrote {output} ({image.shape[1]}x{image.shape[0]}, "
                   f"{time.perf_counter() - start:.2f} s)")


@main.command()
@click.argument("scene", type=click.Path(dir_okay=False))
@_set_option
@click.version_option(__version__, "--version", prog_name="scanline")
def validate(scene, sets):
    """Check SCENE and print what it uses and which pipeline stages will run."""
    from renderer import scene as scene_mod, variants

    loaded = scene_mod.load_scene(scene, list(sets))
    click.echo(f"{scene}: ok")
    for line in scene_mod.describe(loaded):
        click.echo(f"  {line}")
    click.echo("  stages:")
    for line in variants.variant_for(loaded).describe():
        click.echo(f"    {line}")


@main.command()
@click.argument("a", type=click.Path(dir_okay=False))
@click.argument("b", type=click.Path(dir_okay=False))
@click.option("--tolerance", default=0, show_default=True, type=click.IntRange(0, 255),
              help="Largest per-channel difference (0-255) a pixel may have and agree.")
@click.option("--max-fraction", default=0.0, show_default=True,
              type=click.FloatRange(0.0, 1.0),
              help="Largest fraction of pixels allowed over the tolerance.")
@click.option("-o", "--output", type=click.Path(dir_okay=False),
              help="Write a visible difference image here.")
@click.version_option(__version__, "--version", prog_name="scanline")
def diff(a, b, tolerance, max_fraction, output):
    """Compare images A and B: exit 0 when they agree within the limits, 1 otherwise."""
    from renderer import images

    if max_fraction != max_fraction:
        raise click.BadParameter("must be a number between 0 and 1, got nan",
                                 param_hint="--max-fraction")
    if output:
        images.check_output_path(output)
    first, second = images.read_image(a), images.read_image(b)
    result = images.compare(first, second, tolerance=tolerance, max_fraction=max_fraction)
    for line in images.format_diff(result):
        click.echo(line)
    if output:
        images.write_image(images.diff_image(first, second, tolerance=tolerance), output)
    sys.exit(0 if result.agree else 1)



#: The signal that _terminated met, if any. Its SystemExit can be lost: raised while
#: Python code runs inside a C callback (LLVM calls back into Numba while it compiles),
#: it is printed and ignored there, and the command would go on; the command checks this
#: before it writes anything (_exit_if_terminated).
_terminating = None


def _terminated(signum, _frame):
    """SIGTERM: unwind like Ctrl-C (temporary files removed, children stopped), 143."""
    global _terminating
    _terminating = signum
    click.echo("terminated", err=True)
    raise SystemExit(128 + signum)


def _exit_if_terminated():
    """End with 143 if a SIGTERM arrived whose exit was swallowed (see _terminating)."""
    if _terminating is not None:
        raise SystemExit(128 + _terminating)


def _llvm_opt_level():
    """Numba's LLVM at -O1 in the ``scanline`` process and the processes it starts (the
    compiling child, ``scanline compile``'s, Dask workers), unless NUMBA_OPT says
    otherwise: the kernels compile in about three quarters of the time they take at
    Numba's default -O3, and run as fast (the loop and SLP vectorisers run at both) to
    the same bits (every example scene's image compared at both levels; docs/benchmarks.md,
    "LLVM at -O1"). Numba reads it once, at its import: set before (run() imports none of
    Numba), or it changes nothing. A program that imports ``renderer`` keeps Numba's
    default unless it sets NUMBA_OPT itself."""
    if "numba" not in sys.modules:
        os.environ.setdefault("NUMBA_OPT", "1")


def run(argv=None):
    """The ``scanline`` console script: the click group, then a quick exit.

    After the command has returned (its output written and closed), the interpreter's
    normal shutdown would spend about 0.3 s tearing down Numba's and LLVM's state object
    by object; standard output and error are flushed and the process ends at once with
    the command's status instead. Errors that are not exits (a bug's traceback) take the
    normal way out.
    """
    global _whole_process
    _whole_process = True
    _llvm_opt_level()
    signal.signal(signal.SIGTERM, _terminated)
    try:
        main.main(args=argv, prog_name="scanline")
        status = 0
    except SystemExit as done:
        status = done.code
    finally:
        if "renderer.precompile" in sys.modules:   # no compiling child outlives us
            sys.modules["renderer.precompile"].stop()
    if status is None:
        status = 0
    elif not isinstance(status, int):
        click.echo(status, err=True)
        status = 1
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)


if __name__ == "__main__":
    run()
