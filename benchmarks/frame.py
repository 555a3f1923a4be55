"""The fixed cost of a warm frame, stage by stage (RenderStats), against another install
of scanline, alternated.

    python -m renderer.benchmarks.frame [--rounds N] [--frames N] [--threads N]
                                        [--against PYTHON] [SCENE ...]

Each round runs one process per side (``--against`` is the Python of another checkout's
virtual environment, ``main``'s say; without it only this one is timed), the sides in
turn and their order swapped each round (the machines are shared: a drifting load hits
both). A process renders each scene twice untimed (kernels loaded, workspace grown),
then ``--frames`` times, recording each frame's wall time and RenderStats seconds.
Prints per scene and stage the median over every frame of every round, and the ratio
this / against. Default scenes: the small example scene, two triangles at 1080p, the
heavy scene at 1080p and 4x4 supersampling (renderer/pipeline.py's per-frame work
outside the raster kernel is most of the first two).
"""
import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]   # the checkout, or the installed renderer/
SCENES = ("scenes/shading_modes.yaml", "benchmarks/scenes/fill_plain.yaml",
          "benchmarks/scenes/heavy_phong_dir.yaml", "scenes/supersampling.yaml")

#: What a child process runs: argv = frames, threads, scene paths; prints JSON.
CHILD = """
import json, sys, time
import renderer
from renderer import pipeline
frames, threads = int(sys.argv[1]), int(sys.argv[2])
out = {}
for path in sys.argv[3:]:
    scene = renderer.load_scene(path)
    for _ in range(2):
        renderer.render(scene, threads=threads)
    stages = {"total": []}
    for _ in range(frames):
        stats = pipeline.RenderStats()
        start = time.perf_counter()
        renderer.render(scene, threads=threads, stats=stats)
        stages["total"].append(time.perf_counter() - start)
        for name, seconds in stats.seconds.items():
            stages.setdefault(name, []).append(seconds)
    out[path] = stages
print(json.dumps(out))
"""


def _one(python, frames, threads, scenes):
    # From a folder of no checkout's: ``python -c`` puts its working folder first on
    # sys.path, and from a checkout both sides would import that checkout's renderer.
    done = subprocess.run([python, "-c", CHILD, str(frames), str(threads), *scenes],
                          capture_output=True, text=True, cwd=tempfile.gettempdir())
    if done.returncode != 0:
        raise SystemExit(f"{python}: {done.stderr.strip().splitlines()[-1:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="*", metavar="SCENE")
    parser.add_argument("--rounds", type=int, default=6)
    parser.add_argument("--frames", type=int, default=25)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--against", metavar="PYTHON",
                        help="another install's Python, timed alternately with this one")
    args = parser.parse_args(argv)
    scenes = [str(Path(p).resolve()) for p in args.scenes] or [str(ROOT / p)
                                                                  for p in SCENES]
    sides = {"this": sys.executable}
    if args.against:
        sides = {"against": args.against, **sides}
    found = {name: {} for name in sides}
    for k in range(max(1, args.rounds)):
        for name in (list(sides) if k % 2 else list(reversed(sides))):
            for scene, stages in _one(sides[name], args.frames, args.threads,
                                      scenes).items():
                for stage, seconds in stages.items():
                    found[name].setdefault(scene, {}).setdefault(stage, []).extend(seconds)
    for scene in scenes:
        print(Path(scene).name)
        for stage, seconds in found["this"][scene].items():
            this = 1000 * statistics.median(seconds)
            line = f"  {stage:18s} this {this:8.2f} ms"
            other = found.get("against", {}).get(scene, {}).get(stage)
            if other:
                against = 1000 * statistics.median(other)
                line += f"  against {against:8.2f} ms  this / against {this / against:5.2f}"
            print(line)
    return found


if __name__ == "__main__":
    main()
