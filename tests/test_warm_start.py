"""A warm start: a whole `scanline render` process whose kernels are all in the cache
imports and readies only what the scene uses (docs/benchmarks.md, "Warm start")."""
import json
import os
import subprocess
import sys

import numpy as np

from conftest import ROOT, SCENES
from renderer import images

SCENE = SCENES / "shading_modes.yaml"     # the scene `scanline bench` times

#: The command line in a process of its own, through run() as `scanline render` runs it
#: (nothing imported before it: it decides what NumPy starts with); at its quick exit
#: (os._exit) the probe reports what the process imported, the garbage collector's
#: state (paused for start-up and the render only, then frozen and collecting again)
#: and the BLAS threads. --stats says how long it compiled.
PROBE = """
import gc, json, os, sys
from renderer.cli.main import run
quick_exit = os._exit
def report(status):
    print(json.dumps({"status": status, "modules": sorted(sys.modules),
                      "collecting": gc.isenabled(), "frozen": gc.get_freeze_count(),
                      "blas": os.environ.get("OPENBLAS_NUM_THREADS"),
                      "threads": len(os.listdir("/proc/self/task"))}))
    sys.stdout.flush()
    quick_exit(status)
os._exit = report
run(sys.argv[1:])
"""


def _render(tmp_path, name):
    out = tmp_path / name
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    done = subprocess.run([sys.executable, "-c", PROBE, "render", str(SCENE), "-o", str(out),
                           "--stats"], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    *stats, last = done.stdout.strip().splitlines()
    report = json.loads(last)
    assert report["status"] == 0
    report["compile ms"] = [float(line.split()[2]) for line in stats
                            if line.startswith("time compile:")][0]
    return report, images.read_image(out)


def test_a_warm_render_imports_only_what_the_scene_uses(tmp_path):
    _render(tmp_path, "first.png")                 # fills the cache if it was not
    report, image = _render(tmp_path, "warm.png")
    assert report["compile ms"] == 0.0      # every kernel loaded from the cache
    assert report["collecting"] and report["frozen"] > 10000    # start-up's objects
    # NumPy's BLAS on one thread: no OpenBLAS thread pool spinning beside the render
    # (the render's own threads have ended by the time it exits).
    assert report["blas"] == "1"
    if os.path.isdir("/proc/self/task"):
        assert report["threads"] == 1, report["threads"]
    modules = set(report["modules"])
    # Loaded from the cache, the kernels need none of Numba's typing and lowering
    # registries (kernel_cache.load_lightly): these modules are imported only by them.
    assert not modules & {"numba.np.random.generator_methods", "numba.typed.dictimpl",
                          "numba.np.polynomial.polynomial_functions", "numba.np.linalg",
                          "numba.core.typing.setdecl"}, modules
    # Nor anything the scene does not use: meshes from other formats, the outputs
    # beyond colour, many images, the other commands.
    assert not modules & {"trimesh", "renderer.outputs", "renderer.sheets",
                          "renderer.batch", "renderer.diagnostics", "renderer.cli.bench",
                          "dask", "distributed", "imageio", "OpenEXR"}, modules
    assert "renderer.raster.scanline" in modules        # the probe sees what ran
    assert np.array_equal(image, images.read_image(ROOT / "tests" / "golden" /
                                                   "shading_modes.png"))


def test_compiling_after_a_light_load_readies_the_compiler(tmp_path):
    """A kernel read lightly from the cache, then a new function compiled in the same
    process: the compiler has every registry it needs (a dict, strings, np.random)."""
    code = f"""
import numpy as np
from numba import njit
import renderer
renderer.render(renderer.load_scene({str(SCENE)!r}, ["image.width=64", "image.height=48"]))
@njit
def uses_the_registries(n):
    names = {{}}
    for i in range(n):
        names[str(i)] = np.random.random() < 2.0
    return len(names)
print(uses_the_registries(7))
"""
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "7"


def _numba_opt(environment):
    """numba.config.OPT in a process that sets up as the ``scanline`` command does."""
    code = ("from renderer.cli import main\n"
            "main._llvm_opt_level()\n"
            "import numba\n"
            "print(int(numba.config.OPT))\n")
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=environment,
                          capture_output=True, text=True, check=True)
    return int(done.stdout.strip())


def test_the_command_compiles_at_llvm_o1_unless_told_otherwise():
    environment = {k: v for k, v in os.environ.items() if k != "NUMBA_OPT"}
    assert _numba_opt(environment) == 1
    assert _numba_opt({**environment, "NUMBA_OPT": "3"}) == 3
