"""The render threads kept across renders (renderer/threadpool.py), the per-frame work
that is cached on values (object and camera matrices) and the resolve done band by
band: the same images, whatever the threads, shares and caches."""
import threading
import time

import numpy as np
import pytest

from renderer import pipeline, threadpool
from renderer.raster import resolve
from renderer.scene import scene_from_dict


def scene(samples=1, size=48, segments=24):
    return scene_from_dict({
        "image": {"width": size, "height": size + 8},
        "lights": [{"type": "directional", "direction": [-0.3, -0.5, -1],
                    "color": [1, 1, 1]}],
        "render": {"samples": samples},
        "objects": [
            {"primitive": {"type": "sphere", "segments": segments, "rings": segments // 2},
             "material": {"shading": "phong", "diffuse": [0.8, 0.3, 0.2], "specular": 0.4},
             "transform": {"translate": [-0.6, 0, 0], "rotate": [10, 20, 30]}},
            {"primitive": {"type": "cube", "size": 1.0},
             "material": {"shading": "flat", "diffuse": [0.2, 0.5, 0.9]},
             "transform": {"translate": [0.8, 0.2, -0.5], "rotate": [30, 45, 0]}},
            {"primitive": {"type": "sphere", "segments": 16, "rings": 8},
             "material": {"shading": "gouraud", "diffuse": [0.9, 0.9, 0.3]},
             "transform": {"translate": [0, -0.8, 0.3], "scale": [0.5, 0.4, 0.5]},
             "inside_out": True}]})


def test_map_runs_the_first_share_here_and_the_others_in_kept_workers():
    pool = threadpool.pool(3)
    assert threadpool.pool(3) is pool and threadpool.pool(1) is None
    where = pool.map(lambda k: (k, threading.get_ident()), range(5))
    assert [k for k, _ in where] == list(range(5))
    assert where[0][1] == threading.get_ident()
    assert all(ident != threading.get_ident() for _, ident in where[1:])
    away = pool.map(lambda k: (k, threading.get_ident()), range(3), here=False)
    assert [k for k, _ in away] == [0, 1, 2]
    assert all(ident != threading.get_ident() for _, ident in away)


def test_an_interrupt_in_the_callers_share_stops_and_waits_for_the_others():
    """As Ctrl-C in the raster stage: ``stop`` is called, and no share still runs (or
    writes into the render's arrays) once the exception has left map."""
    pool = threadpool.pool(2)
    stop = threading.Event()
    finished = []

    def share(k):
        if k == 0:
            time.sleep(0.05)
            raise KeyboardInterrupt
        deadline = time.monotonic() + 5.0
        while not stop.is_set() and time.monotonic() < deadline:   # between bands
            time.sleep(0.001)
        time.sleep(0.05)
        finished.append(k)

    with pytest.raises(KeyboardInterrupt):
        pool.map(share, range(2), stop=stop.set)
    assert stop.is_set() and finished == [1]


def test_renders_reuse_the_threads_and_shutdown_ends_them():
    threadpool.shutdown()
    pipeline.render(scene(), threads=2)
    workers = {t for t in threading.enumerate() if t.name.startswith("scanline-render")}
    for _ in range(5):
        pipeline.render(scene(), threads=2)
    now = {t for t in threading.enumerate() if t.name.startswith("scanline-render")}
    # The workers start as needed (ThreadPoolExecutor's way: a second one only when the
    # first is busy at a submission, which depends on timing), and are kept: the first
    # render's are still there, and there are never more than the two threads asked for.
    assert len(workers) >= 1 and workers <= now and len(now) <= 2
    threadpool.shutdown()
    assert not any(t.is_alive() for t in now)
    pipeline.render(scene(), threads=2)       # a new pool after a shutdown


@pytest.mark.parametrize("samples", [1, 2, 3])
def test_the_image_does_not_depend_on_threads_or_shares(monkeypatch, samples):
    """Every vertex and face pass split into one share per thread (MIN_SHARE 1), or run
    in one thread; resolved band by band (samples 1, 2) or after the bands (3)."""
    one = pipeline.render(scene(samples), threads=1)
    monkeypatch.setattr(threadpool, "MIN_SHARE", 1)
    split = pipeline.render(scene(samples), threads=2)
    three = pipeline.render(scene(samples), threads=3)
    monkeypatch.setattr(threadpool, "MIN_SHARE", 10 ** 9)
    whole = pipeline.render(scene(samples), threads=2)
    for image in (split, three, whole):
        np.testing.assert_array_equal(image, one)
    assert len(np.unique(one.reshape(-1, 3), axis=0)) > 20     # something was drawn


def test_matrices_are_cached_on_values_not_on_objects():
    """A transform or camera changed in place between frames (as animation does) is
    rendered as changed, and as a scene loaded with those values is."""
    s = scene()
    before = pipeline.render(s, threads=1)
    s.objects[0].transform.rotate[1] += 40.0
    s.camera.eye[0] += 0.5
    after = pipeline.render(s, threads=1)
    fresh = scene()
    fresh.objects[0].transform.rotate[1] += 40.0
    fresh.camera.eye[0] += 0.5
    assert not np.array_equal(before, after)
    np.testing.assert_array_equal(after, pipeline.render(fresh, threads=1))


def _rule(colour, s):
    """Version 1's resolve written out: clamp each sample (NaN as 0), sum row by row in
    float64, times 1 / s^2, floor(255 c + 0.5)."""
    h, w = colour.shape[0] // s, colour.shape[1] // s
    out = np.empty((h, w, 3), np.uint8)
    for j in range(h):
        for i in range(w):
            for c in range(3):
                acc = 0.0
                for dj in range(s):
                    for di in range(s):
                        v = float(colour[j * s + dj, i * s + di, c])
                        acc += 0.0 if not v > 0.0 else min(v, 1.0)
                out[j, i, c] = int(np.floor(255.0 * (acc * (1.0 / (s * s))) + 0.5))
    return out


@pytest.mark.parametrize("s", [2, 3, 4])
def test_the_resolve_is_the_rule_bit_for_bit(s):
    rng = np.random.default_rng(s)
    colour = (rng.random((5 * s, 7 * s, 3)) * 1.6 - 0.3).astype(np.float32)
    flat = colour.reshape(-1)
    flat[rng.integers(0, flat.size, 12)] = np.nan
    flat[rng.integers(0, flat.size, 12)] = np.inf
    flat[rng.integers(0, flat.size, 12)] = -np.inf
    flat[rng.integers(0, flat.size, 12)] = np.float32(1e-40)
    np.testing.assert_array_equal(resolve.resolve(colour, s), _rule(colour, s))
