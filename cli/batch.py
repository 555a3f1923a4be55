"""``scanline render`` of many images: several scenes, animation frames, videos, workers.

Everything here runs in the client: it reads and validates each scene once, names every
output before anything renders (so a bad template or folder is a one-line error, exit
2, with nothing written), hands the jobs to an executor (renderer.batch: this process, or
Dask workers), and writes each image atomically as it arrives. A frame that fails is
reported with its name and reason and the others go on; the run ends with a summary and
exit status 1 if any failed. Ctrl-C (or SIGTERM) stops promptly: the workers are
released, no partial file is left, every finished image stays; the command exits 130
(143), as every scanline command does (renderer.cli.main).
"""
from __future__ import annotations

import os
import re
import string
import sys
import time

import click

from renderer.errors import OutputError, ScanlineError

VIDEO_EXTENSIONS = (".mp4", ".gif")


def parse_frames(text):
    """``--frames A:B[:STEP]`` (B excluded, like a Python slice; ``A:`` to the end) or
    ``N`` (that frame alone), as a range."""
    if text is None:
        return None
    m = re.fullmatch(r"\s*(\d*)\s*(?::\s*(\d*)\s*(?::\s*(\d+)\s*)?)?", text)
    if not m or (m.group(2) is None and not m.group(1)):
        raise click.BadParameter(f"{text!r}: expected A:B[:STEP] or a frame number",
                                 param_hint="--frames")
    start = int(m.group(1) or 0)
    if m.group(2) is None and ":" not in text:
        return range(start, start + 1)
    stop = int(m.group(2)) if m.group(2) else sys.maxsize
    step = int(m.group(3) or 1)
    if step < 1 or stop <= start:
        raise click.BadParameter(f"{text!r}: an empty range of frames", param_hint="--frames")
    return range(start, stop, step)


def _fields(template):
    try:
        return {name for _, name, _, _ in string.Formatter().parse(template) if name}
    except ValueError as err:
        raise OutputError(f"-o {template}: {err}") from err


def output_for(template, name, frame, frames_of_scene):
    """The file one frame is written to, from ``-o``: a template with ``{scene}`` and
    ``{frame}`` (``{frame:04d}``), or a folder (``DIR/``): DIR/<scene>.png, or
    DIR/<scene>_<frame>.png for a scene of several frames."""
    if template.endswith(("/", os.sep)) or os.path.isdir(template):
        stem = name if frames_of_scene == 1 else f"{name}_{frame:04d}"
        return os.path.join(template, stem + ".png")
    return _format(template, f"-o {template}", name, frame)


def plan(loaded, template, frames, aovs=(), depth_scale=1000.0):
    """The jobs of a run and where each goes: (jobs, videos), where a video is
    (path, fps, [jobs in frame order]) and its jobs have no output of their own.

    ``loaded``: [(name, scene)]. ``aovs``: (output name, path template) pairs of outputs
    beyond colour, their templates with ``{scene}`` and ``{frame}`` as ``-o``'s. Raises
    OutputError before anything renders when two images would land on one file, or an
    output cannot be written."""
    from renderer import animation, images
    from renderer.batch import Job

    unknown = _fields(template) - {"scene", "frame"}
    if unknown:
        raise OutputError(f"-o {template}: unknown field {{{sorted(unknown)[0]}}}; "
                          "use {scene} and {frame}")
    for aov_name, aov_template in aovs:
        unknown = _fields(aov_template) - {"scene", "frame"}
        if unknown:
            raise OutputError(f"--aov {aov_name}={aov_template}: unknown field "
                              f"{{{sorted(unknown)[0]}}}; use {{scene}} and {{frame}}")
    ext = os.path.splitext(template)[1].lower()
    jobs, videos, seen = [], [], {}
    for name, scene in loaded:
        numbers = animation.frame_numbers(scene, frames)
        if not numbers:
            raise OutputError(f"{scene.source}: --frames selects none of its "
                              f"{animation.frame_numbers(scene).stop} frames")
        size = (scene.image.width, scene.image.height)
        # A GIF of one frame is a still image; an .mp4 is always a video.
        def extras(f):   # this frame's outputs beyond colour, checked
            pairs = tuple((aov_name, _aov_path(aov_template, aov_name, name, f))
                          for aov_name, aov_template in aovs)
            for aov_name, path in pairs:
                images.check_output_file(aov_name, path, size)
            return pairs

        if ext == ".mp4" or (ext in VIDEO_EXTENSIONS and len(numbers) > 1):
            path = output_for(template, name, 0, 1)
            _check_video_path(path, size)
            fps = scene.animation.fps if scene.animation is not None else 24
            own = [Job(name, f, animation.scene_at(scene, f), None, extras(f), depth_scale)
                   for f in numbers]
            videos.append((path, fps, own))
            outputs = [(path, own[0])]
            jobs.extend(own)
        else:
            outputs = []
            for f in numbers:
                path = output_for(template, name, f, len(numbers))
                images.check_output_path(path, size)
                job = Job(name, f, animation.scene_at(scene, f), path, extras(f),
                          depth_scale)
                jobs.append(job)
                outputs.append((path, job))
        flags = {aov_name: f"--aov {aov_name}={aov_template}"
                 for aov_name, aov_template in aovs}
        outputs = [(path, job, f"-o {template}") for path, job in outputs]
        outputs += [(path, job, flags[aov_name]) for job in jobs[len(jobs) - len(numbers):]
                    for aov_name, path in job.aovs]
        for path, job, flag in outputs:
            key = os.path.abspath(path)
            if key in seen:
                other = seen[key]
                raise OutputError(
                    f"{flag}: {other.name} frame {other.frame} and {job.name} frame "
                    f"{job.frame} would both be written to {path}; put {{scene}} and "
                    "{frame} in it")
            seen[key] = job
    return jobs, videos


def _aov_path(template, output, name, frame):
    """The file of one frame's output ``output`` from its ``--aov`` template."""
    return _format(template, f"--aov {output}={template}", name, frame)


def _format(template, option, name, frame):
    """``template`` with the scene's name and the frame number filled in; a template
    that cannot take them is an OutputError naming ``option``."""
    try:
        return template.format(scene=name, frame=frame)
    except (KeyError, IndexError, ValueError) as err:
        raise OutputError(f"{option}: cannot use this template "
                          f"({type(err).__name__}: {err}); it may name {{scene}} and "
                          "{frame}") from err


def _check_video_path(path, size):
    folder = os.path.dirname(path) or "."
    if not os.path.isdir(folder):
        raise OutputError(f"{path}: the folder {folder} does not exist")
    limit = 65535 if path.lower().endswith(".gif") else 16384   # GIF's fields; H.264's
    if max(size) > limit:
        raise OutputError(f"{path}: a video frame can be at most {limit} pixels a side, "
                          f"this one is {size[0]}x{size[1]}")
    if path.lower().endswith(".mp4"):
        try:
            import imageio_ffmpeg

            imageio_ffmpeg.get_ffmpeg_exe()
        except (ImportError, RuntimeError) as err:
            raise OutputError(f"{path}: writing .mp4 needs ffmpeg (imageio-ffmpeg): "
                              f"{str(err).splitlines()[0]}") from err


def _readable_image(path):
    from renderer import images

    try:
        images.read_image(path)
        return True
    except ScanlineError:
        return False


def write_video(path, fps, frames):
    """Write ``frames`` (H, W, 3) uint8 arrays as a video, atomically: .mp4 through
    imageio's ffmpeg (H.264, yuv420p), .gif with Pillow (each frame's own palette, an
    octree quantisation: a tenth of the time of the median cut imageio uses)."""
    import tempfile

    folder = os.path.dirname(path) or "."
    ext = os.path.splitext(path)[1].lower()
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{os.path.basename(path)}.", suffix=ext)
    os.close(fd)
    try:
        if ext == ".gif":
            from PIL import Image

            pictures = [Image.fromarray(f).quantize(method=Image.Quantize.FASTOCTREE)
                        for f in frames]
            pictures[0].save(tmp, format="GIF", save_all=True, append_images=pictures[1:],
                             duration=round(1000.0 / fps), loop=0)
        else:
            import imageio.v3 as iio

            iio.imwrite(tmp, frames, extension=ext, plugin="FFMPEG", fps=fps,
                        codec="libx264", macro_block_size=1, ffmpeg_log_level="error")
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, Exception):
            raise OutputError(f"{path}: cannot write video: {str(exc).splitlines()[0]}") from exc
        raise


def run(loaded, template, frames=None, workers=None, scheduler=None, threads=None,
        resume=False, quiet=False, aovs=(), depth_scale=1000.0):
    """Render every frame of ``loaded`` ([(name, scene)]) to the outputs ``template``
    names (and the outputs beyond colour ``aovs``, (name, template) pairs); returns the
    exit status (0, or 1 when any image failed)."""
    from renderer import batch, images

    jobs, videos = plan(loaded, template, frames, aovs, depth_scale)
    skipped = 0
    if resume:   # what is there and reads back stays; a video is one output
        in_done_video = {id(j) for path, _, own in videos if os.path.exists(path)
                         for j in own}
        kept = [job for job in jobs if id(job) not in in_done_video
                and not (job.output and _readable_image(job.output))]
        skipped = len(jobs) - len(kept)
        jobs = kept
    total = len(jobs)
    video_frames = {}
    failures = []
    written = 0
    start = time.perf_counter()
    executor = None
    bar = None
    try:
        executor = batch.executor(workers, scheduler, threads=threads)
        show = not quiet and sys.stderr.isatty() and total > 1
        if show:
            bar = click.progressbar(length=total, label="rendering", file=sys.stderr,
                                    show_eta=True, show_pos=True,
                                    item_show_func=lambda rate: rate)
            bar.__enter__()
        for result in executor.map(jobs):
            job = result.job
            if result.error:
                failures.append(f"{job.name} frame {job.frame}: {result.error}")
                click.echo(f"error: {job.name} frame {job.frame}: {result.error}", err=True)
            elif job.output:
                images.write_bytes(result.data, job.output)
                written += 1
            else:
                video_frames[(job.name, job.frame)] = result.data
            for path, data in ([] if result.error else result.extras):
                images.write_bytes(data, path)
            if bar is not None:
                done = written + len(failures) + len(video_frames)
                bar.update(1, f"{done / (time.perf_counter() - start):.1f} images/s")
        for path, fps, own in videos:
            if resume and os.path.exists(path):
                continue
            arrays = [video_frames.get((j.name, j.frame)) for j in own]
            if any(a is None for a in arrays):
                failures.append(f"{path}: not written, some of its frames failed")
                click.echo(f"error: {path}: not written, some of its frames failed", err=True)
                continue
            write_video(path, fps, arrays)
            written += 1
    finally:   # Ctrl-C and SIGTERM too (the command's handlers): workers released
        if bar is not None:
            bar.__exit__(None, None, None)
        if executor is not None:
            executor.close()
    seconds = time.perf_counter() - start
    if not quiet:
        rate = f", {total / seconds:.1f} images/s" if seconds > 0 and total else ""
        where = executor.description if executor is not None else "this process"
        extra = f", {skipped} already there (--resume)" if skipped else ""
        click.echo(f"rendered {total - len(failures)} of {total} images in {seconds:.2f} s"
                   f"{rate} on {where}{extra}")
    if failures:
        click.echo(f"{len(failures)} of {total} images failed", err=True)
        return 1
    return 0
