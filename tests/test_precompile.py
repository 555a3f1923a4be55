"""The raster kernel compiled in a child process (renderer/precompile.py): the child's
arguments have the pipeline's types, so the parent finds the kernel in the cache."""
import json
import os
import subprocess
import sys

import numba
import pytest

from renderer import pipeline, precompile, variants
from renderer.raster import scanline
from renderer.scene import load_scene

from conftest import ROOT

SCENES = ["shading_modes.yaml", "textures_maps.yaml", "painter.yaml",
          "procedural_bump.yaml", "textures_phong_map.yaml"]


@pytest.mark.parametrize("name", SCENES)
def test_child_arguments_have_the_types_the_pipeline_passes(name, monkeypatch):
    scene = load_scene(ROOT / "scenes" / name)
    variant = variants.variant_for(scene)
    seen = []
    real = scanline.raster_kernel

    def spy(v):
        kernel = real(v)

        def call(*args):
            seen.append(args)
            return kernel(*args)
        return call

    monkeypatch.setattr(scanline, "raster_kernel", spy)
    pipeline.render(scene, threads=2)
    assert seen
    want = [numba.typeof(a) for a in seen[0]]
    got = [numba.typeof(a) for a in precompile.raster_arguments(variant)]
    assert got == want


SCRIPT = """
import json, sys
import renderer
from renderer import pipeline, precompile, variants
from renderer.raster import scanline
scene = renderer.load_scene(sys.argv[1])
variant = variants.variant_for(scene)
started = precompile.start(variant)
pipeline.render(scene)
kernel = scanline.raster_kernel(variant)
print(json.dumps({"started": started, "hits": len(kernel.stats.cache_hits),
                  "misses": len(kernel.stats.cache_misses)}))
"""


@pytest.mark.skipif(precompile._cores() < 2, reason="the child runs only with a second core")
def test_parent_loads_the_kernel_the_child_compiled(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    scene = str(ROOT / "scenes" / "painter.yaml")

    def run():
        done = subprocess.run([sys.executable, "-c", SCRIPT, scene], cwd=ROOT, env=env,
                              capture_output=True, text=True, timeout=900)
        assert done.returncode == 0, done.stderr
        return json.loads(done.stdout.strip().splitlines()[-1])

    first = run()     # empty cache: the child compiles, the parent loads
    assert first == {"started": True, "hits": 1, "misses": 0}
    second = run()    # cached: no child
    assert second == {"started": False, "hits": 1, "misses": 0}
