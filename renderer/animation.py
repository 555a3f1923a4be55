"""Animation: the frames of a scene with an ``animation`` section.

Frame f of a scene is the scene with every keyed value set to its value at f and the eye
turned about the target (the contract's "Animation"):

- ``keys``: ``{key path: {frame: value, ...}}`` over any numeric key, in the ``--set``
  key-path syntax (``objects[0].transform.rotate``, ``camera.fov``, ``lights[1].color``);
  linear between the key frames around f, held before the first and after the last.
  Where both key values around f are integers the value is rounded to an integer (an
  image size, a sample count). The frame is then validated as if the values had been
  given with ``--set``, so a keyed value out of range at some frame is that frame's
  one-line error, and a default that follows another key (``ambient`` follows
  ``diffuse``) follows it in every frame.
- ``orbit: {degrees: D}``: the eye turns by f / frames * D degrees about the target,
  around ``camera.up``; a positive angle turns right-handed about up (counter-clockwise
  seen from above).

A scene without ``animation`` is one frame, frame 0. Meshes and primitives are built
once for all the frames that do not change them.
"""
from __future__ import annotations

import bisect
import math

import numpy as np


def frame_numbers(scene, frames=None):
    """The frame numbers to render: ``frames`` (a range) within the scene's, or all."""
    total = scene.animation.frames if scene.animation is not None else 1
    if frames is None:
        return range(total)
    return range(frames.start, min(frames.stop, total), frames.step)


def value_at(points, f):
    """The keyed value at frame f: points is [(frame, value), ...] sorted by frame."""
    frames = [k for k, _ in points]
    if f <= frames[0]:
        return points[0][1]
    if f >= frames[-1]:
        return points[-1][1]
    i = bisect.bisect_right(frames, f)
    (f0, v0), (f1, v1) = points[i - 1], points[i]
    t = (f - f0) / (f1 - f0)
    a, b = np.asarray(v0, dtype=np.float64), np.asarray(v1, dtype=np.float64)
    value = a + (b - a) * t
    if _integral(v0) and _integral(v1):
        value = np.floor(value + 0.5).astype(np.int64)
    return value.tolist() if value.ndim else value.item()


def _integral(value):
    values = value if isinstance(value, (list, tuple)) else [value]
    return all(isinstance(v, int) and not isinstance(v, bool) for v in values)


def orbit_eye(eye, target, up, degrees):
    """``eye`` turned by ``degrees`` about the axis through ``target`` along ``up``
    (Rodrigues' rotation formula; right-handed)."""
    eye, target = np.asarray(eye, np.float64), np.asarray(target, np.float64)
    k = np.asarray(up, np.float64)
    k = k / np.linalg.norm(k)
    v = eye - target
    a = math.radians(degrees)
    turned = (v * math.cos(a) + np.cross(k, v) * math.sin(a)
              + k * np.dot(k, v) * (1.0 - math.cos(a)))
    return target + turned


def scene_at(scene, f):
    """Frame ``f`` of a loaded scene, as a still Scene of its own (the scene itself when
    it has no animation): its data with the keyed values and the turned eye set,
    validated as if they had been given with --set (so the default headlight, which
    shines from the eye, turns with it), with the meshes built once for all frames."""
    anim = scene.animation
    if anim is None:
        return scene
    from .scene import keyed_data, scene_from_dict

    def still(also=None):
        return scene_from_dict(keyed_data(anim, f, also), source=scene.source,
                               base_dir=scene.base_dir, mesh_cache=anim.meshes)

    frame = still()
    if anim.degrees:
        cam = frame.camera
        eye = orbit_eye(cam.eye, cam.target, cam.up, f / anim.frames * anim.degrees)
        frame = still({"camera.eye": [float(c) for c in eye]})
    return frame


def frames_of_scene(scene, frames=None, name=None):
    """(name, frame number, frame scene) for every frame of a loaded scene."""
    from pathlib import Path

    name = name or Path(str(scene.source)).stem
    for f in frame_numbers(scene, frames):
        yield name, f, scene_at(scene, f)


def frames_of_file(path, frames=None, overrides=()):
    """(scene file stem, frame number, frame scene) for every frame of a scene file."""
    from pathlib import Path

    from .scene import load_scene

    scene = load_scene(path, overrides)
    yield from frames_of_scene(scene, frames, Path(path).stem)
