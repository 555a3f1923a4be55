"""Many images: a turntable and a batch of scenes, four ways, frames per second.

    python -m renderer.benchmarks.batch [--frames 48] [--scenes 12] [--skip-loop]

Both jobs are timed as
  (a) a shell loop: one ``scanline render`` process per image (what a script without
      batch rendering does: process start, kernel loading and scene loading every time);
  (b) one process: ``scanline render`` with every image in one command;
  (c) ``--workers 2``: a Dask LocalCluster of two worker processes;
  (d) ``--scheduler``: a ``dask scheduler`` and two ``dask worker`` processes started
      here on 127.0.0.1, as a cluster of other machines would be used;
and printed as images per second and the ratio to (a). The turntable is
``scenes/turntable.yaml`` (the heavy scene's 104k-triangle knot at 640x480, the eye
orbiting it, 48 frames); the batch is the first ``--scenes`` example scenes. Every image
of (c) and (d) is compared with (b)'s, which must agree bit for bit. The kernels are
compiled once before the timing (a warm cache), so the figures are the steady state of
each way, not the first compile; a worker still loads them from the cache when it
starts, which is part of (c) and (d).
"""
import argparse
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]   # the checkout, or the installed renderer/
SCENES = ROOT / "scenes"
TURNTABLE = SCENES / "turntable.yaml"
SCANLINE = [sys.executable, "-m", "renderer.cli.main"]


def _run(args, **kw):
    done = subprocess.run(SCANLINE + [str(a) for a in args], capture_output=True, text=True,
                          **kw)
    if done.returncode != 0:
        raise SystemExit(f"failed: scanline {' '.join(map(str, args))}\n{done.stderr}")
    return done


def shell_loop(items, out):
    """(a): one process per image; items are (scene, frame or None, output)."""
    start = time.perf_counter()
    for scene, frame, path in items:
        extra = ["--frames", str(frame)] if frame is not None else []
        _run(["render", scene, "-o", path, "--quiet", *extra])
    return time.perf_counter() - start


def one_command(scenes, template, *extra):
    start = time.perf_counter()
    _run(["render", *scenes, "-o", template, "--quiet", *extra])
    return time.perf_counter() - start


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Cluster:
    """A dask scheduler and two dask workers on 127.0.0.1, for (d)."""

    def __enter__(self):
        import distributed

        port = _free_port()
        self.address = f"tcp://127.0.0.1:{port}"
        self.procs = [subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
             "--port", str(port), "--no-dashboard"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
        for _ in range(2):
            self.procs.append(subprocess.Popen(
                [sys.executable, "-m", "distributed.cli.dask_worker", self.address,
                 "--host", "127.0.0.1", "--nthreads", "1", "--no-dashboard"],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        with distributed.Client(self.address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=120)
        return self

    def __exit__(self, *exc):
        for proc in reversed(self.procs):
            proc.terminate()
        for proc in self.procs:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()


def _same(folder_a, folder_b):
    from renderer import images

    names = sorted(p.name for p in Path(folder_a).glob("*.png"))
    assert names, folder_a
    return all(np.array_equal(images.read_image(Path(folder_a) / n),
                              images.read_image(Path(folder_b) / n)) for n in names)


def measure(name, scenes, count, loop_items, template, tmp, skip_loop):
    rows = []
    folders = {}
    for way in ("one process", "--workers 2", "--scheduler"):
        folder = Path(tmp) / f"{name}-{way.strip('-').replace(' ', '_')}"
        folder.mkdir()
        folders[way] = folder
    seconds = {}
    if not skip_loop:
        loop_folder = Path(tmp) / f"{name}-loop"
        loop_folder.mkdir()
        seconds["shell loop"] = shell_loop(
            [(s, f, loop_folder / p) for s, f, p in loop_items], loop_folder)
    seconds["one process"] = one_command(scenes, folders["one process"] / template)
    seconds["--workers 2"] = one_command(scenes, folders["--workers 2"] / template,
                                         "--workers", "2")
    with Cluster() as cluster:
        seconds["--scheduler"] = one_command(scenes, folders["--scheduler"] / template,
                                             "--scheduler", cluster.address)
    same = {way: _same(folders["one process"], folders[way])
            for way in ("--workers 2", "--scheduler")}
    base = seconds.get("shell loop")
    for way, s in seconds.items():
        ratio = f"{base / s:.1f}x" if base else "-"
        check = "" if way not in same else ("  bit-identical" if same[way] else "  DIFFERENT")
        rows.append(f"  {way:12} {s:8.2f} s  {count / s:7.2f} images/s  {ratio:>6} the loop"
                    + check)
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--frames", type=int, default=48, help="turntable frames")
    parser.add_argument("--scenes", type=int, default=12, help="example scenes in the batch")
    parser.add_argument("--skip-loop", action="store_true", help="skip the shell loop (a)")
    args = parser.parse_args(argv)
    examples = [p for p in sorted(SCENES.glob("*.yaml"))
                if p.name not in ("heavy.yaml", "turntable.yaml")][:args.scenes]
    # A warm cache: every kernel these scenes use, compiled once before the timing.
    _run(["render", TURNTABLE, *examples, "-o", str(Path(tempfile.gettempdir())
                                                     / "scanline-warm-{scene}-{frame}.png"),
          "--quiet", "--frames", "0"])
    with tempfile.TemporaryDirectory() as tmp:
        frames = f"0:{args.frames}"
        print(f"turntable: {args.frames} frames of {TURNTABLE.name} (640x480, 104k triangles)")
        rows = measure("turntable", [TURNTABLE, "--frames", frames], args.frames,
                       [(TURNTABLE, f, f"frame_{f:04d}.png") for f in range(args.frames)],
                       "frame_{frame:04d}.png", tmp, args.skip_loop)
        print("\n".join(rows))
        print(f"batch: {len(examples)} example scenes")
        rows = measure("batch", examples, len(examples),
                       [(p, None, f"{p.stem}.png") for p in examples], "{scene}.png", tmp,
                       args.skip_loop)
        print("\n".join(rows))


if __name__ == "__main__":
    main()
