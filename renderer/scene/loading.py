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
    text = _read_scene_file(path, source)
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


#: What a scene file may be, so that no file, however made, exhausts memory or time:
#: its size, the nodes its aliases expand to (each alias counts as a copy of what it
#: names), how deep it nests, and how long one value may be. A hand-written scene is
#: far inside each; a generated one with a million vertices inline would be past them
#: (meshes belong in mesh files).
MAX_SCENE_BYTES = 16 * 2 ** 20
MAX_EXPANDED_NODES = 1_000_000
MAX_DEPTH = 64
MAX_SCALAR = 4096


def _read_scene_file(path, source):
    """The bytes of a scene file: a regular file of at most MAX_SCENE_BYTES."""
    import os
    import stat

    try:
        # Opened without blocking: a FIFO would otherwise wait here for a writer.
        with open(os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0)), "rb") as handle:
            info = os.fstat(handle.fileno())
            if stat.S_ISDIR(info.st_mode):
                raise IsADirectoryError
            if not stat.S_ISREG(info.st_mode):
                raise SceneError(source, None, "not a regular file (a device, a pipe or a "
                                 "socket); a scene is a YAML file")
            text = handle.read(MAX_SCENE_BYTES + 1)
    except FileNotFoundError:
        raise SceneError(source, None, "file not found") from None
    except IsADirectoryError:
        raise SceneError(source, None, "is a directory, not a scene file") from None
    except OSError as err:
        raise SceneError(source, None, f"cannot read: {err.strerror or err}") from None
    if len(text) > MAX_SCENE_BYTES:
        raise SceneError(source, None, f"larger than {MAX_SCENE_BYTES // 2 ** 20} MB, the "
                         "most a scene file may be (meshes belong in mesh files)")
    return text


def _check_graph(root):
    """Refuse a composed YAML graph that holds itself (a recursive alias), nests deeper
    than MAX_DEPTH, expands to more than MAX_EXPANDED_NODES, or has a value longer than
    MAX_SCALAR; counted over the graph with shared nodes counted once per use, without
    building the expansion. Raises (mark, message)."""
    size = {}
    on_path = set()

    def visit(node, depth):
        key = id(node)
        if key in size:
            return size[key]
        if key in on_path:
            raise _GraphError(node.start_mark, "an alias refers to a node that holds it "
                              "(a recursive alias)")
        if depth > MAX_DEPTH:
            raise _GraphError(node.start_mark, f"nested more than {MAX_DEPTH} levels deep")
        if isinstance(node, yaml.ScalarNode):
            if len(node.value) > MAX_SCALAR:
                raise _GraphError(node.start_mark, f"a value of {len(node.value):,} "
                                  f"characters; the most is {MAX_SCALAR:,}")
            size[key] = 1
            return 1
        on_path.add(key)
        children = (node.value if isinstance(node, yaml.SequenceNode)
                    else [n for pair in node.value for n in pair])
        total = 1 + sum(visit(child, depth + 1) for child in children)
        on_path.discard(key)
        if total > MAX_EXPANDED_NODES:
            raise _GraphError(node.start_mark, f"its aliases expand to more than "
                              f"{MAX_EXPANDED_NODES:,} values")
        size[key] = total
        return total

    visit(root, 0)


class _GraphError(Exception):
    def __init__(self, mark, message):
        super().__init__(message)
        self.mark = mark
        self.message = message


def _parse_yaml(text, source):
    """Parse YAML bytes or text; a syntax error is a SceneError at ``line N``, and so is
    a document past the limits of :func:`_check_graph`."""
    if isinstance(text, str):
        try:
            text.encode("utf-8")
        except UnicodeEncodeError:
            raise SceneError(source, None, "not UTF-8 text") from None
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _check_graph(node)
        return loader.construct_document(node)
    except _GraphError as err:
        raise SceneError(source, f"line {err.mark.line + 1}", err.message) from None
    except RecursionError:
        raise SceneError(source, None, f"nested more than {MAX_DEPTH} levels deep") from None
    except ValueError as err:   # an integer of thousands of digits, and the like
        raise SceneError(source, None, f"a value cannot be read: {_one_line(str(err))}") from None
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        where = f"line {mark.line + 1}" if mark is not None else None
        raise SceneError(source, where, _one_line(err.problem or err.context or str(err))) from None
    except yaml.YAMLError as err:  # ReaderError: bytes that are not text
        raise SceneError(source, None, str(err).strip().splitlines()[0]) from None
    finally:
        loader.dispose()


