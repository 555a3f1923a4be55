"""``scanline compile [SCENE...]``: fill the kernel cache ahead of time.

For CI images and containers: after it, a render of any of those scenes compiles
nothing. Without SCENE, every example scene in scenes/ (each variant they use). It also
writes the package's Python bytecode (:func:`write_bytecode`), for where imports do not.

The scenes are grouped by kernel variant (renderer/variants.py) and compiled in child
processes, as many at a time as this process may
use cores, since Numba compiles one function at a time per process:

1. one child renders the scene of the variant with the most features, which compiles
   the kernels every variant shares (vertices, faces, bands) while its raster kernel,
   and with it most of the stages the raster kernels share, compiles in a second
   process beside it (as ``scanline render`` does with an empty cache:
   renderer/precompile.py);
2. then the other variants' raster kernels, one a child (``python -m
   renderer.precompile``), as many at a time as there are cores: their shared stages
   load from the cache instead of compiling in each of the first children at once;
3. then one child renders every other scene once: their raster kernels load from the
   cache, and what is left (the few kernels a variant adds besides its raster kernel)
   compiles, one process, so that no two processes write one kernel's cache entry.

A scene job is this module run as a program (``python -m renderer.cli.compile --scene
PATH ... [--set KEY=VALUE ...]``, :func:`worker`).
"""
import json
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import click

from renderer import __version__

from .command import Command

EXAMPLES = Path(__file__).resolve().parents[1] / "scenes"


def _cores():
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (
        os.cpu_count() or 1)


def _groups(paths, sets):
    """{variant: [scene paths]} in the order first seen; a bad scene raises its
    ScanlineError (one line, exit 2)."""
    from renderer import scene as scene_mod, variants

    groups = {}
    for path in paths:
        loaded = scene_mod.load_scene(path, list(sets))
        groups.setdefault(variants.variant_for(loaded), []).append(path)
    return groups


def compile_order(groups):
    """The variants, the one with the most features first (then in the order first
    seen): its raster kernel's stages are most of what the others share, so they are
    cached before the others compile side by side (each would compile them again)."""
    return sorted(groups, key=lambda v: -sum(map(bool, v)))


def _run(jobs, processes):
    """Run each (key, label, argv) job in a child, ``processes`` at a time; yields
    (label, result dict) as each ends, in order; a failed job raises ClickException."""
    from renderer import precompile

    def one(job):
        key, label, argv = job
        module = "renderer.cli.compile" if argv[0] == "--scene" else "renderer.precompile"
        precompile.spawn(key, module, argv)
        status, out, err = precompile.finish(key)
        if status != 0:
            lines = [line for line in (err or out).splitlines() if line.strip()]
            raise click.ClickException(
                f"compiling {label} failed: {lines[-1] if lines else f'exit {status}'}")
        return label, json.loads(out.strip().splitlines()[-1])

    with ThreadPoolExecutor(max(1, processes)) as pool:
        yield from pool.map(one, jobs)


@click.command("compile", cls=Command)
@click.argument("scenes", nargs=-1, type=click.Path(dir_okay=False), metavar="[SCENE...]")
@click.option("--set", "sets", multiple=True, metavar="KEY=VALUE",
              help="Override a scene key, as for render. Repeatable.")
@click.option("--processes", type=click.IntRange(min=1),
              help="Compiling processes at a time (default: the cores this process may use).")
@click.version_option(__version__, "--version", prog_name="scanline")
def compile_command(scenes, sets, processes):
    """Compile the kernels SCENE... use into the kernel cache, ahead of the first render.

    Without SCENE, every example scene in scenes/. Prints what it compiled and how long
    it took; a later render of those scenes loads every kernel from the cache."""
    from renderer import precompile
    from renderer.raster import scanline

    start = time.perf_counter()
    paths = [str(p) for p in scenes] or [str(p) for p in sorted(EXAMPLES.glob("*.yaml"))]
    groups = _groups(paths, sets)
    processes = processes or _cores()
    options = [arg for item in sets for arg in ("--set", item)]
    variants = compile_order(groups)
    first = variants[0]
    beside = ["--beside"] if processes > 1 else []
    first_job = ("compile 0", "the shared kernels and the raster kernel of " + ", ".join(
        Path(p).stem for p in groups[first]), ["--scene", groups[first][0], *options,
                                               *beside])
    jobs = [(f"compile {k}", "the raster kernel of " + ", ".join(
        Path(p).stem for p in groups[variant]), [json.dumps(list(variant))])
        for k, variant in enumerate(variants[1:], 1)]
    rest = [arg for v in variants[1:] for arg in ("--scene", groups[v][0])]

    def report(finished):
        compiled = 0
        for label, result in finished:
            compiled += result["compiled"]
            click.echo(f"{label}: {result['compiled']} functions compiled, "
                       f"{result['seconds']:.1f} s")
        return compiled

    total = report(_run([first_job], 1))
    # The other variants' raster kernels, those the first job left uncompiled.
    jobs = [job for job, variant in zip(jobs, variants[1:])
            if not precompile._cached(scanline.raster_kernel(variant))]
    total += report(_run(jobs, processes))
    if rest:
        total += report(_run([("compile rest", f"the rest of {len(variants) - 1} "
                               "variants' kernels", rest + options)], 1))
    modules = write_bytecode()
    if modules:
        click.echo(f"bytecode of the package's {modules} Python modules written")
    click.echo(f"compiled {total} functions for {len(paths)} scenes ({len(variants)} "
               f"variants) in {time.perf_counter() - start:.1f} s with up to "
               f"{min(processes, max(len(jobs), 2 if beside else 1))} processes")


def write_bytecode():
    """Byte-compile the package's Python modules into their ``__pycache__``, as pip does
    for an installed wheel but not for an editable install: where bytecode is not
    written as modules are imported (PYTHONDONTWRITEBYTECODE, which many container
    images set), every render would otherwise compile the package's sources again,
    some 70 ms of CPU of a warm start. Returns the number of modules, 0 where the
    package's folders cannot be written (nothing is said: imports compile as before)."""
    import compileall
    import importlib.util

    found = set()
    for name in ("renderer", "renderer.cli", "renderer.benchmarks"):
        found.update(Path(p) for p in importlib.util.find_spec(name).submodule_search_locations)
    # Installed, cli/ and benchmarks/ are folders of renderer/; in a checkout, beside it.
    folders = [f for f in sorted(found) if not any(g in f.parents for g in found)]
    ok, modules = True, 0
    for folder in folders:
        ok &= bool(compileall.compile_dir(folder, quiet=2))
        modules += sum(1 for path in folder.rglob("*.py")
                       if "__pycache__" not in path.parts)
    return modules if ok else 0


def worker(argv):
    """A scene job: render each ``--scene`` once (every kernel it uses compiles into the
    cache) with the ``--set`` overrides; with ``--beside``, the first scene's raster
    kernel compiles in a second process meanwhile. Prints a JSON line with the functions
    compiled (both processes') and the seconds."""
    from renderer import pipeline, precompile, variants
    from renderer.scene import load_scene

    start = time.perf_counter()
    paths = [argv[k + 1] for k in range(len(argv) - 1) if argv[k] == "--scene"]
    sets = [argv[k + 1] for k in range(len(argv) - 1) if argv[k] == "--set"]

    def render_all():
        for k, path in enumerate(paths):
            scene = load_scene(path, sets)
            if k == 0 and "--beside" in argv:
                precompile.start(variants.variant_for(scene), report=True)
            pipeline.render(scene, threads=1)

    compiled = precompile.compiled_functions(render_all)
    compiled += sum(r["compiled"] for r in precompile.reports)
    print(json.dumps({"compiled": compiled, "seconds": time.perf_counter() - start}))
    return 0


if __name__ == "__main__":
    sys.exit(worker(sys.argv[1:]))
