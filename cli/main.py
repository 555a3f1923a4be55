"""``scanline``: render scene files, validate them, and compare images.

Every error caused by input is one line on standard error naming the file and the key
or line, with exit status 2; ``diff`` exits 1 when images differ beyond the limits.
"""
import os
import sys
import time

import click

from renderer import __version__
from renderer.errors import ScanlineError


def _fail(err):
    click.echo(f"error: {err}", err=True)
    sys.exit(2)


class _Command(click.Command):
    """A command whose input errors end in one line and exit status 2."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except ScanlineError as err:
            _fail(err)


class _Group(click.Group):
    command_class = _Command


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", prog_name="scanline")
def main():
    """scanline: a Numba scanline rasteriser for scene YAML files."""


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
@click.argument("scene", type=click.Path(dir_okay=False))
@click.option("-o", "--output", required=True, type=click.Path(dir_okay=False),
              help="Image to write; the format follows the extension (.png, .jpg, ...).")
@click.option("--width", type=int, help="Image width in pixels (overrides image.width).")
@click.option("--height", type=int, help="Image height in pixels (overrides image.height).")
@click.option("--samples", type=int, help="Supersampling per axis (overrides render.samples).")
@_set_option
@click.option("--threads", type=click.IntRange(min=1), help="Raster threads (default: all cores).")
@click.option("--stats", is_flag=True, help="Print triangle counts, pixels and time per stage.")
@click.version_option(__version__, "--version", prog_name="scanline")
def render(scene, output, width, height, samples, sets, threads, stats):
    """Render SCENE to an image."""
    from renderer import images, scene as scene_mod

    start = time.perf_counter()
    loaded = scene_mod.load_scene(scene, _overrides(width, height, samples, sets))
    images.check_output_path(output)
    from renderer import pipeline, precompile, variants

    variant = variants.variant_for(loaded)
    images.check_image_size(loaded.image.width, loaded.image.height, loaded.render.samples,
                            pipeline.buffer_bytes_per_sample(variant))
    # With an empty kernel cache: the raster kernel compiles in a second process while
    # this one compiles the geometry stage.
    precompile.start(variant)
    loaded_at = time.perf_counter()
    record = pipeline.RenderStats() if stats else None
    image = pipeline.render(loaded, threads=threads, stats=record)
    rendered_at = time.perf_counter()
    images.write_image(image, output)
    if stats:
        record.seconds["write"] = time.perf_counter() - rendered_at
        record.seconds["load scene"] = loaded_at - start
        for line in record.lines():
            click.echo(line)
        click.echo(f"time total: {1000 * (time.perf_counter() - start):.1f} ms")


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

    if output:
        images.check_output_path(output)
    first, second = images.read_image(a), images.read_image(b)
    result = images.compare(first, second, tolerance=tolerance, max_fraction=max_fraction)
    for line in images.format_diff(result):
        click.echo(line)
    if output:
        images.write_image(images.diff_image(first, second, tolerance=tolerance), output)
    sys.exit(0 if result.agree else 1)


from cli.stability import stability  # noqa: E402 (a command in its own module)
main.add_command(stability)
from cli.bench import bench  # noqa: E402
main.add_command(bench)
from cli.accuracy import accuracy  # noqa: E402
main.add_command(accuracy)


def run(argv=None):
    """The ``scanline`` console script: the click group, then a quick exit.

    After the command has returned (its output written and closed), the interpreter's
    normal shutdown would spend about 0.3 s tearing down Numba's and LLVM's state object
    by object; standard output and error are flushed and the process ends at once with
    the command's status instead. Errors that are not exits (a bug's traceback) take the
    normal way out.
    """
    try:
        main.main(args=argv, prog_name="scanline")
        status = 0
    except SystemExit as done:
        status = done.code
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
