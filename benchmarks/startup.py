"""A warm whole ``scanline render`` process, timed the way ``scanline bench --full`` does
(``suite._process_seconds``), against another install of scanline, alternated.

    python -m renderer.benchmarks.startup [--runs N] [--scene SCENE] [--against PYTHON]

Each side gets a kernel cache of its own (a temporary ``NUMBA_CACHE_DIR``, filled by
one untimed render); then ``--runs`` processes of each, alternated one by one (the
machines are shared: a drifting load hits both), each timed in wall time and in the
CPU time of the child (``getrusage``). ``--against`` is the Python of another checkout's
virtual environment (``main``'s, say); without it only this one is timed. Prints the
medians and the ratios (docs/benchmarks.md, "Warm start").
"""
import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from renderer.benchmarks.suite import STARTUP_SCENE


def _root(python):
    """The checkout (or install) whose scanline ``python`` runs: where it renders from."""
    done = subprocess.run([python, "-c", "import renderer, pathlib; "
                           "print(pathlib.Path(renderer.__file__).resolve().parents[1])"],
                          capture_output=True, text=True, check=True)
    return done.stdout.strip()


def _one(python, root, scene, cache, output):
    """(wall seconds, CPU seconds) of one render process."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run([python, "-m", "renderer.cli.main", "render", str(scene), "-o",
                           str(output)], cwd=root, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{python}: {done.stderr.strip().splitlines()[-1:]}")
    return wall, (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--scene", default=str(STARTUP_SCENE))
    parser.add_argument("--against", metavar="PYTHON",
                        help="another install's Python, timed alternately with this one")
    args = parser.parse_args(argv)
    sides = {"this": sys.executable}
    if args.against:
        sides = {"against": args.against, **sides}
    scene = Path(args.scene).resolve()
    with tempfile.TemporaryDirectory(prefix="scanline-startup-") as tmp:
        places = {name: (python, _root(python), Path(tmp) / name) for name, python in
                  sides.items()}
        out = Path(tmp) / "out.png"
        for python, root, cache in places.values():
            _one(python, root, scene, cache, out)          # fills the kernel cache
        times = {name: [] for name in places}
        for k in range(args.runs):
            order = list(places) if k % 2 else list(reversed(places))
            for name in order:
                python, root, cache = places[name]
                times[name].append(_one(python, root, scene, cache, out))
    medians = {}
    for name, runs in times.items():
        wall = statistics.median(w for w, _ in runs)
        cpu = statistics.median(c for _, c in runs)
        medians[name] = (wall, cpu)
        print(f"{name:8s} {places[name][0]}: wall median {wall:.3f} s, CPU median {cpu:.3f} s "
              f"({args.runs} processes)")
    if "against" in medians:
        (wa, ca), (wt, ct) = medians["against"], medians["this"]
        print(f"this / against: wall {wt / wa:.2f}x, CPU {ct / ca:.2f}x")


if __name__ == "__main__":
    main()
