"""Scratch arrays reused between renders (renderer/workspace.py): the reuse is real, and
no render can see or spoil another's arrays or images."""
import threading

import numpy as np

from renderer import pipeline, workspace
from renderer.scene import scene_from_dict


def scene(colour, size=48, segments=24):
    return scene_from_dict({
        "image": {"width": size, "height": size},
        "lights": [{"type": "directional", "direction": [0, 0, -1], "color": [1, 1, 1]}],
        "objects": [{"primitive": {"type": "sphere", "segments": segments,
                                   "rings": segments // 2},
                     "material": {"shading": "phong", "diffuse": colour,
                                  "specular": 0.3}}]})


def test_empty_reuses_a_buffer_that_fits_and_grows_one_that_does_not():
    ws = workspace.Workspace()
    a = ws.empty("x", (100, 4))
    a[:] = 1.0
    b = ws.empty("x", (90, 4))           # smaller: the same memory
    assert np.shares_memory(a, b) and b.shape == (90, 4) and b.dtype == np.float64
    c = ws.empty("x", 50, np.int32)      # another type over the same bytes
    assert np.shares_memory(a, c) and c.shape == (50,) and c.dtype == np.int32
    d = ws.empty("x", (1000, 4))         # larger: a new buffer
    assert not np.shares_memory(a, d) and d.shape == (1000, 4)
    e = ws.empty("y", (90, 4))           # another name: other memory
    assert not np.shares_memory(d, e)
    assert ws.empty("z", (0, 6), np.float32).shape == (0, 6)
    np.testing.assert_array_equal(ws.iota(7), np.arange(7))
    np.testing.assert_array_equal(ws.iota(70), np.arange(70))
    assert ws.nbytes >= d.nbytes + e.nbytes


def test_a_render_keeps_its_workspace_for_the_next_and_drops_a_huge_one(monkeypatch):
    workspace.release()
    pipeline.render(scene([0.8, 0.2, 0.2]), threads=1)
    assert len(workspace._idle) == 1
    kept = workspace._idle[0]
    pipeline.render(scene([0.8, 0.2, 0.2]), threads=1)
    assert workspace._idle == [kept]      # the same one, taken and given back
    monkeypatch.setattr(workspace, "KEEP_BYTES", 1000)
    pipeline.render(scene([0.8, 0.2, 0.2]), threads=1)
    assert workspace._idle == []          # over the limit: dropped
    workspace.release()


def test_images_are_not_overwritten_by_later_renders():
    workspace.release()
    red = pipeline.render(scene([0.9, 0.1, 0.1]), threads=2)
    red_copy = red.copy()
    green = pipeline.render(scene([0.1, 0.9, 0.1], segments=40), threads=2)
    np.testing.assert_array_equal(red, red_copy)
    assert not np.shares_memory(red, green)
    assert red[24, 24, 0] > red[24, 24, 1] and green[24, 24, 1] > green[24, 24, 0]
    # A render after another of other sizes gives the image of a fresh process's.
    workspace.release()
    fresh = pipeline.render(scene([0.1, 0.9, 0.1], segments=40), threads=2)
    np.testing.assert_array_equal(green, fresh)


def test_concurrent_renders_each_get_their_own_workspace():
    workspace.release()
    scenes = [scene([0.9, 0.1, 0.1]), scene([0.1, 0.1, 0.9], size=64, segments=32)]
    want = [pipeline.render(s, threads=1) for s in scenes]
    got = {}
    errors = []

    def work(k):
        try:
            for r in range(6):
                got[(k, r)] = pipeline.render(scenes[k], threads=1)
        except Exception as exc:  # reported below, not lost in the thread
            errors.append(exc)

    threads = [threading.Thread(target=work, args=(k,)) for k in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for (k, r), image in got.items():
        np.testing.assert_array_equal(image, want[k], err_msg=f"scene {k}, round {r}")
    assert len(workspace._idle) <= workspace.KEEP_WORKSPACES
