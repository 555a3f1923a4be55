"""``scanline accuracy``: error against run time for each quality knob of each scene.

The measuring is the renderer/diagnostics/accuracy/ package's: each setting as overrides
of the scene, timed (median of warm renders) and compared with a converged (or analytic)
reference. Prints the table and the best setting per time budget; optionally writes CSV,
JSON and a plot.
"""
import sys

import click

from renderer.errors import ScanlineError


@click.command()
@click.argument("scenes", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.option("--csv", "csv_path", type=click.Path(dir_okay=False), help="Write the table as CSV.")
@click.option("--json", "json_path", type=click.Path(dir_okay=False), help="Write the table as JSON.")
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False),
              help="Write the error-against-time plot (PNG).")
@click.option("--frames", default=3, show_default=True, type=click.IntRange(1),
              help="Warm renders per setting (after one that compiles); the median is kept.")
@click.option("--reference-samples", default=8, show_default=True, type=click.IntRange(1, 16),
              help="Samples per pixel side of the supersampled reference.")
@click.option("--threads", type=click.IntRange(1), help="Raster threads (default: all cores).")
@click.option("--set", "sets", multiple=True, metavar="KEY=VALUE",
              help="Override a scene key before the knobs (the value is YAML). Repeatable.")
def accuracy(scenes, csv_path, json_path, plot_path, frames, reference_samples, threads, sets):
    """Render SCENE... over the settings that trade quality for time and measure each
    setting's run time and error against a converged reference."""
    from pathlib import Path

    import renderer
    from renderer.diagnostics import accuracy as acc
    from renderer import images

    try:
        for path in (csv_path, json_path, plot_path):
            if path:
                images.check_output_path(path) if path == plot_path else _check_folder(path)
        rows = []
        for scene_path in scenes:
            name = Path(scene_path).stem
            make = (lambda over, p=scene_path: renderer.load_scene(p, list(sets) + list(over)))
            rows += acc.measure(name, make, frames=frames, reference_samples=reference_samples,
                                threads=threads, log=lambda t: click.echo(t, err=True))
    except ScanlineError as err:
        click.echo(f"error: {err}", err=True)
        sys.exit(2)
    for line in acc.format_table(rows):
        click.echo(line)
    click.echo("")
    for line in acc.format_budgets(rows):
        click.echo(line)
    if csv_path:
        acc.write_csv(rows, csv_path)
    if json_path:
        acc.write_json(rows, json_path)
    if plot_path:
        acc.plot(rows, plot_path)


def _check_folder(path):
    from pathlib import Path

    folder = Path(path).parent
    if not folder.is_dir():
        from renderer.errors import OutputError
        raise OutputError(f"{path}: folder does not exist: {folder}")
