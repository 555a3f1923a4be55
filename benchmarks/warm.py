"""Warm frames: the measuring loop every benchmark shares."""
import statistics
import time
from typing import NamedTuple

import renderer
from renderer import pipeline


class WarmRun(NamedTuple):
    times: list      # seconds per frame
    stages: dict     # stage name -> median seconds
    counts: dict     # the last frame's RenderStats counts
    image: object    # the last frame's image

    @property
    def median(self):
        return statistics.median(self.times)


def warm_frames(scene, frames, threads=None, first=True, outputs=None):
    """Render ``scene`` ``frames`` times (after one render that compiles or loads the
    kernels, unless ``first`` is False) and collect the times and stage split; with
    ``outputs`` (names, renderer/outputs.py) each frame renders those too."""
    if first:
        renderer.render(scene, threads=threads, outputs=outputs)
    times, stages, counts, image = [], {}, {}, None
    for _ in range(max(1, frames)):
        stats = pipeline.RenderStats()
        start = time.perf_counter()
        image = renderer.render(scene, threads=threads, stats=stats, outputs=outputs)
        times.append(time.perf_counter() - start)
        if outputs is not None:
            image = image.get("color")
        for name, seconds in stats.seconds.items():
            stages.setdefault(name, []).append(seconds)
        counts = stats.counts
    return WarmRun(times, {k: statistics.median(v) for k, v in stages.items()}, counts, image)
