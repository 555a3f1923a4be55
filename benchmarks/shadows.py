"""Shadow benchmark: the heavy scene with no, one and two shadowed lights.

    python -m renderer.benchmarks.shadows [--frames 7] [--threads N]

scenes/heavy.yaml (1920x1080, a 104k-triangle torus knot, Phong) as it is, then with
``shadow: true`` on its directional light (one 2048 x 2048 orthographic map), then on
its point light too (a cube of six 1024 x 1024 faces). Each is measured by the suite's
worker (renderer/benchmarks/suite.py: a fresh process, one render that compiles or
loads the kernels, then the median of ``frames`` warm frames) and the table gives the
median frame, its ratio to the unshadowed frame, and the median of the ``shadow maps``
stage alone (building the maps: the light's geometry pass and the visibility kernel;
the lookups are part of "raster and shade"). ``scanline bench`` prints it with the
benchmark scenes.
"""
import argparse

SETTINGS = (
    ("no shadows", ()),
    ("1 shadowed light", ("lights[1].shadow=true",)),
    ("2 shadowed lights", ("lights[1].shadow=true", "lights[2].shadow=true")),
)


def run(frames, threads=None, progress=None):
    """One row per setting: {name, status, median_s, shadow_s, raster_s, reason}."""
    from renderer.benchmarks import suite

    rows = []
    for name, overrides in SETTINGS:
        if progress:
            progress(f"shadows: heavy, {name} ...")
        r = suite.run_worker(suite.EXAMPLES / "heavy.yaml", frames, threads, overrides,
                             gl=False)
        stages = r.get("stages_s") or {}
        rows.append({"name": name, "status": r["status"], "reason": r.get("reason"),
                     "median_s": r.get("median_s"), "shadow_s": stages.get("shadow maps"),
                     "raster_s": stages.get("raster and shade"), "overrides": list(overrides)})
    return rows


def lines(rows):
    """The table of :func:`run`'s rows."""
    base = next((r["median_s"] for r in rows if r["status"] == "ok" and not r["overrides"]),
                None)
    out = ["shadows (heavy.yaml, 1920x1080): median frame, against no shadows, and the "
           "shadow pass alone",
           f"{'setting':<18} {'frame ms':>9} {'x':>6} {'shadow maps ms':>15} "
           f"{'raster ms':>10}"]
    for r in rows:
        if r["status"] != "ok":
            out.append(f"{r['name']:<18} {r['status']}: {r['reason']}")
            continue
        ratio = f"{r['median_s'] / base:.2f}" if base else "-"
        shadow = f"{1000 * r['shadow_s']:.1f}" if r["shadow_s"] is not None else "-"
        raster = f"{1000 * r['raster_s']:.1f}" if r["raster_s"] is not None else "-"
        out.append(f"{r['name']:<18} {1000 * r['median_s']:>9.1f} {ratio:>6} {shadow:>15} "
                   f"{raster:>10}")
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=7)
    parser.add_argument("--threads", type=int)
    args = parser.parse_args(argv)
    for line in lines(run(args.frames, args.threads, print)):
        print(line)


if __name__ == "__main__":
    main()
