"""Reading scene files: the safe YAML loader, ``load_scene`` and ``scene_from_dict``."""
from __future__ import annotations

import pathlib
import re
import sys

import yaml

from ..errors import SceneError
from .checks import _collecting_warnings, _Invalid, _one_line, _show
from .model import Scene
from .nodes import _scene
from .overrides import _apply_overrides


def load_scene(path, overrides=(), warn=True) -> Scene:
    """Read, override, validate and load the scene file at ``path``.

    ``overrides`` are ``"key.path=value"`` strings (values are YAML) applied to the raw data
    before validation. Raises SceneError, whose source is ``str(path)``. With ``warn``,
    each of the scene's ``warnings`` (settings without effect) is printed on standard
    error as ``warning: <message>``, so ``scanline render`` and ``validate`` both say it.
    """
    source = str(path)
    path = pathlib.Path(path)
    try:
        text = path.read_bytes()
    except FileNotFoundError:
        raise SceneError(source, None, "file not found") from None
    except IsADirectoryError:
        raise SceneError(source, None, "is a directory, not a scene file") from None
    except OSError as err:
        raise SceneError(source, None, f"cannot read: {err.strerror or err}") from None
    data = _parse_yaml(text, source)
    scene = scene_from_dict(data, source, path.parent, overrides)
    if warn:
        for message in scene.warnings:
            print(f"warning: {message}", file=sys.stderr)
    return scene


def scene_from_dict(data, source="<scene>", base_dir=".", overrides=(),
                    mesh_cache=None) -> Scene:
    """Validate already-parsed scene data; relative paths start at ``base_dir``.

    ``data`` is not modified (overrides copy what they change). Settings that have no
    effect are listed in the scene's ``warnings``, not printed. ``mesh_cache`` (a dict
    kept by the caller) reuses meshes and primitives built by earlier calls: the frames
    of an animation.
    """
    source = str(source)
    if data is None:
        raise SceneError(source, None, "empty scene; a scene needs at least 'objects'")
    if not isinstance(data, dict):
        raise SceneError(source, None, f"expected a mapping of scene keys, got {_show(data)}")
    data = _apply_overrides(data, overrides)
    try:
        with _collecting_warnings() as found:
            scene = _scene(data, source, pathlib.Path(base_dir), mesh_cache)
    except _Invalid as err:
        raise SceneError(source, err.where, err.message) from None
    scene.warnings.extend(str(SceneError(source, where, message)) for where, message in found)
    return scene

# --- YAML ---------------------------------------------------------------------------


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """Safe YAML loading (the C parser when available) where a key given twice in one
    mapping is an error instead of a silent overwrite."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = set()
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue  # `<<: *base` may be overridden by explicit keys
                key = self.construct_object(key_node, deep=True)
                try:
                    duplicate = key in seen
                    seen.add(key)
                except TypeError:
                    continue  # unhashable: the base class reports it
                if duplicate:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {_show(key)}", key_node.start_mark
                    )
        return super().construct_mapping(node, deep)


# YAML 1.1 (PyYAML) reads 1e-3 and 1e6 as text; scenes mean numbers, as YAML 1.2 does.
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^[-+]?(?:[0-9][0-9_]*\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                  |[0-9][0-9_]*[eE][-+]?[0-9]+
                  |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                  |\.(?:inf|Inf|INF))$
                  |^\.(?:nan|NaN|NAN)$""", re.X),
    list("-+0123456789."),
)


def _parse_yaml(text, source):
    """Parse YAML bytes or text; a syntax error is a SceneError at ``line N``."""
    try:
        return yaml.load(text, Loader=_Loader)
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        where = f"line {mark.line + 1}" if mark is not None else None
        raise SceneError(source, where, _one_line(err.problem or err.context or str(err))) from None
    except yaml.YAMLError as err:  # ReaderError: bytes that are not text
        raise SceneError(source, None, str(err).strip().splitlines()[0]) from None


