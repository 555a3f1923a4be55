"""Many images in one run: several scenes and animation frames, in this process or on a
Dask cluster.

A run is a list of :class:`Job` s, one per (scene, frame), each holding the frame's
validated :class:`~renderer.scene.Scene`. The client (this process) reads and validates
every scene once; what runs a job is an executor:

- :class:`InProcess` (the default): one job after another in this process, on all its
  cores. The kernels compile or load once for the whole run, not once per image.
- :class:`DaskExecutor`: ``dask.distributed`` workers, a ``LocalCluster`` of processes on
  this machine (``workers=N``, bound to 127.0.0.1) or an existing cluster
  (``scheduler="tcp://host:port"``, or a ``distributed.Client`` of a notebook). Each
  scene's meshes and decoded images go to every worker once, as the result of a task
  (so that a dead worker's copy can be made again); a job ships only its frame's scene
  without them, so a cluster needs no shared filesystem. Workers return the encoded
  image (or the array, for :func:`render_many`), and the client writes every file,
  atomically. A worker that dies loses no frame: the scheduler runs its jobs again on
  another. Each worker renders one job at a time with its host's cores shared evenly
  among the workers there (Numba's threads are not the nanny's to set).

:func:`render_many` is the Python API over the same machinery; ``scanline render`` (for
many images, ``renderer.cli.batch``) and ``scanline check`` use :func:`executor`.
"""
from __future__ import annotations

import dataclasses
import os
import time
from typing import Iterator, NamedTuple

from .errors import ScanlineError


class Job(NamedTuple):
    """One image to render: frame ``frame`` of the scene named ``name``; ``output`` is
    the path its image is written to (its extension chooses the encoding), or None to
    return the array. ``aovs``: (output name, path) pairs of outputs beyond colour
    (renderer/outputs.py) written beside it, depth PNGs at ``depth_scale``."""

    name: str
    frame: int
    scene: object
    output: str | None = None
    aovs: tuple = ()
    depth_scale: float = 1000.0


class Result(NamedTuple):
    """A finished job: ``data`` is the encoded image (bytes) when the job had an output,
    else the (H, W, 3) uint8 array; on failure ``data`` is None and ``error`` the
    one-line reason."""

    job: Job
    data: object
    error: str | None
    seconds: float
    #: The job's ``aovs``, in order: their arrays, or once encoded (path, bytes) pairs.
    extras: tuple = ()


class Rendered(NamedTuple):
    """What :func:`render_many` yields: frame ``frame`` of scene ``name``, as an image."""

    name: str
    frame: int
    image: object


class RenderFailed(ScanlineError):
    """Some images of :func:`render_many` failed (the others were yielded)."""


def cores():
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()


# ---------------------------------------------------------------------------- one job


def _split_meshes(scene):
    """(the scene with no meshes in it, its meshes by object): the light part travels
    with every job, the heavy part once per worker."""
    meshes = [obj.mesh for obj in scene.objects]
    light = dataclasses.replace(
        scene, objects=[dataclasses.replace(obj, mesh=None) for obj in scene.objects])
    return light, meshes


def _join_meshes(scene, meshes):
    return dataclasses.replace(
        scene, objects=[dataclasses.replace(obj, mesh=mesh)
                        for obj, mesh in zip(scene.objects, meshes)])


def scene_images(scene):
    """The image files a scene's materials read (textures, maps, matcaps), as given."""
    from .scene import TextureSpec

    found = []

    def visit(value):
        if isinstance(value, TextureSpec):
            if value.image not in found:
                found.append(value.image)
        elif dataclasses.is_dataclass(value) and not isinstance(value, type):
            for f in dataclasses.fields(value):
                visit(getattr(value, f.name))

    for obj in scene.objects:
        visit(obj.material)
    return found


def scene_alpha_images(scene):
    """The image files of a scene's colour textures with ``alpha: true`` (shipped with
    their alpha channel, see textures.ship)."""
    return [obj.material.texture.image for obj in scene.objects
            if getattr(obj.material, "alpha_map", False)]


def render_job(job, threads=None, encode=True):
    """Render one job here: a :class:`Result`, never an exception for a bad frame. With
    ``encode`` False the data is the image even when the job has an output (see
    :func:`encoded`)."""
    from . import pipeline

    start = time.perf_counter()
    extras = ()
    try:
        if job.aovs:
            found = pipeline.render(job.scene, threads=threads,
                                    outputs=("color",) + tuple(n for n, _ in job.aovs))
            image = found["color"]
            extras = tuple(found[name] for name, _ in job.aovs)
        else:
            image = pipeline.render(job.scene, threads=threads)
    except ScanlineError as err:
        return Result(job, None, str(err), time.perf_counter() - start)
    except MemoryError:
        return Result(job, None, "out of memory", time.perf_counter() - start)
    result = Result(job, image, None, time.perf_counter() - start, extras)
    return encoded(result) if encode else result


def encoded(result):
    """``result`` with its image encoded for its job's output (unchanged without one)
    and its outputs beyond colour as (path, bytes) pairs."""
    from . import images

    job = result.job
    if result.error or not (job.output or job.aovs):
        return result
    start = time.perf_counter()
    try:
        data = images.encode_image(result.data, job.output) if job.output else result.data
        extras = tuple((path, images.encode_output(name, array, path, job.depth_scale))
                       for (name, path), array in zip(job.aovs, result.extras))
    except ScanlineError as err:
        return result._replace(data=None, error=str(err), extras=())
    return result._replace(data=data, extras=extras,
                           seconds=result.seconds + time.perf_counter() - start)


def _same(value):
    """A task whose result is its argument: data held on a worker with a recipe."""
    return value


def _render_on_worker(job, meshes, shipped, threads_by_worker):
    """A Dask task: the job's scene with its meshes and images put back, rendered with
    this worker's share of its host's cores."""
    from distributed import get_worker

    from . import textures

    textures.receive(shipped)
    job = job._replace(scene=_join_meshes(job.scene, meshes))
    threads = threads_by_worker.get(get_worker().address)
    return render_job(job, threads)


# ---------------------------------------------------------------------------- executors


class InProcess:
    """Jobs one after another in this process, each on ``threads`` threads (all cores)."""

    description = "this process"

    def __init__(self, threads=None):
        self.threads = threads

    def map(self, jobs):
        """The Results in job order. Each image is encoded in a thread of its own while
        the next one renders: zlib lets go of the GIL, and at 640x480 a PNG takes as long
        to encode as the image to render."""
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(1) as encoder:
            pending = None
            for job in jobs:
                rendered = encoder.submit(encoded, render_job(job, self.threads, encode=False))
                if pending is not None:
                    yield pending.result()
                pending = rendered
            if pending is not None:
                yield pending.result()

    def close(self):
        pass


class DaskExecutor:
    """Jobs on Dask workers: a LocalCluster of ``workers`` processes on 127.0.0.1, an
    existing cluster at ``scheduler``, or a ``distributed.Client`` given as ``client``."""

    def __init__(self, workers=None, scheduler=None, client=None, threads=None):
        import distributed

        self._own = []
        if client is None:
            if scheduler:
                client = distributed.Client(scheduler, timeout="20s")
            else:
                n = max(1, int(workers or 1))
                cluster = distributed.LocalCluster(
                    n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                    dashboard_address=None, silence_logs=50)
                self._own.append(cluster)
                client = distributed.Client(cluster)
            self._own.insert(0, client)
        self.client = client
        self.threads = threads
        info = client.scheduler_info()["workers"]
        self.description = (f"{len(info)} Dask worker{'s' if len(info) != 1 else ''} at "
                            f"{client.scheduler.address}")

    def _threads_by_worker(self):
        """Each worker's render threads: its host's cores over the job slots there."""
        if self.threads:
            return {address: self.threads for address in self.client.scheduler_info()["workers"]}
        host_cores = self.client.run(cores)
        slots = {}
        info = self.client.scheduler_info()["workers"]
        for address, worker in info.items():
            slots[worker["host"]] = slots.get(worker["host"], 0) + worker["nthreads"]
        return {address: max(1, host_cores.get(address, 1) // slots[worker["host"]])
                for address, worker in info.items()}

    def map(self, jobs):
        """Submit every job now (shipping each scene's meshes and images once), then
        yield the Results as they finish."""
        return self._results(*self._submit(list(jobs)))

    def _submit(self, jobs):
        import distributed

        from . import textures

        client = self.client
        threads = self._threads_by_worker()
        # Each scene's meshes and images go to the workers once, not once per frame, as
        # the result of a task rather than scattered: the scheduler keeps the task, so
        # if the worker holding them dies they are made again, not lost.
        heavy = {}
        futures = []
        for job in jobs:
            light, meshes = _split_meshes(job.scene)
            key = tuple(map(id, meshes))   # the frames of one scene share its meshes
            if key not in heavy:
                shipped = textures.ship(scene_images(job.scene),
                                        alpha=scene_alpha_images(job.scene))
                heavy[key] = (client.submit(_same, meshes, pure=False),
                              client.submit(_same, shipped, pure=False) if shipped else {})
                # On every worker: the scheduler runs a job where its data is, so data
                # held by one worker would leave the others idle.
                client.replicate([f for f in heavy[key] if isinstance(f, distributed.Future)])
            meshes_f, shipped_f = heavy[key]
            futures.append(client.submit(_render_on_worker, job._replace(scene=light),
                                         meshes_f, shipped_f, threads, pure=False,
                                         key=f"render-{len(futures)}-{job.name}-{job.frame}"))
        return futures, jobs, heavy

    def _results(self, futures, jobs, heavy):
        """The Results of ``futures`` as they finish. ``heavy`` (the meshes and images)
        is held until the last one: data that no client holds is forgotten by the
        scheduler, and a job rerun after its worker died would find it gone."""
        import distributed

        by_future = dict(zip(futures, jobs))
        try:
            for future in distributed.as_completed(futures):
                try:
                    result = future.result()
                except Exception as err:   # noqa: BLE001 - a worker lost for good, ...
                    result = Result(by_future[future], None,
                                    f"{type(err).__name__}: {err}".splitlines()[0], 0.0)
                yield result._replace(job=by_future[future])
        finally:
            self.client.cancel(futures)

    def close(self):
        for thing in self._own:
            try:
                thing.close()
            except Exception:   # noqa: BLE001 - closing while interrupted; nothing to keep
                pass


def executor(workers=None, scheduler=None, client=None, threads=None):
    """The executor these options name: in this process unless a cluster is asked for."""
    if workers or scheduler or client is not None:
        return DaskExecutor(workers=workers, scheduler=scheduler, client=client,
                            threads=threads)
    return InProcess(threads)


# ---------------------------------------------------------------------------- the API


def _scene_frames(item, frames):
    """(name, frame number, frame scene) of a scene file's path or a loaded Scene."""
    from . import animation
    from .scene import Scene

    if isinstance(item, Scene):
        return animation.frames_of_scene(item, frames)
    return animation.frames_of_file(item, frames)


def render_many(scenes, frames=None, workers=None, scheduler=None, client=None,
                threads=None) -> Iterator[Rendered]:
    """Render several scenes (paths or loaded Scenes) and every frame of their animation,
    yielding :class:`Rendered` (name, frame, image) as each finishes (in any order).

    ``frames``: a ``range`` of frame numbers to render (default: all). ``workers``,
    ``scheduler``, ``client``: run on Dask (see :class:`DaskExecutor`); by default in
    this process. Images that fail do not stop the others; after the last one a
    :class:`RenderFailed` lists them.
    """
    jobs = [Job(name, frame, scene) for item in scenes
            for name, frame, scene in _scene_frames(item, frames)]
    run_on = executor(workers, scheduler, client, threads)
    failed = []
    try:
        for result in run_on.map(jobs):
            if result.error:
                failed.append(f"{result.job.name} frame {result.job.frame}: {result.error}")
            else:
                yield Rendered(result.job.name, result.job.frame, result.data)
    finally:
        run_on.close()
    if failed:
        raise RenderFailed(f"{len(failed)} of {len(jobs)} images failed: " + "; ".join(failed))
