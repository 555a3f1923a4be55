"""``--set key.path=value``: command-line overrides applied to the raw scene data.

A key path is names and ``[index]`` joined by dots (``objects[0].material.diffuse``);
the value is YAML. ``[+]`` in place of an index appends a new entry to a list
(``lights[+]={type: point, position: [0, 3, 0]}``, or ``objects[+].primitive.type=cube``
to build the entry key by key). The containers along the path are copied, so the
caller's data is never modified; missing mappings (and lists before ``[+]``) are created.
"""
from __future__ import annotations


from ..errors import SceneError
from .checks import _item, _join, _label, _show

OVERRIDE_SOURCE = "--set"



_MISSING = object()


class _Append:
    """The token of ``[+]`` in a parsed key path: a new entry at the end of the list."""

    def __repr__(self):
        return "[+]"


APPEND = _Append()


def _apply_overrides(data, overrides):
    """Apply ``key.path=value`` strings in order; return new data, sharing unchanged parts."""
    if isinstance(overrides, str):
        overrides = (overrides,)
    for text in overrides:
        data = _apply_override(data, text)
    return data


def _apply_override(data, text):
    if not isinstance(text, str):
        raise SceneError(OVERRIDE_SOURCE, None, f"expected key.path=value, got {_show(text)}")
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:   # bytes of another encoding, through the command line
        raise SceneError(OVERRIDE_SOURCE, None, f"not UTF-8 text: {_show(text)}") from None
    keypath, equals, raw = text.partition("=")
    keypath = keypath.strip()
    if not equals or not keypath:
        raise SceneError(OVERRIDE_SOURCE, _label(text), "expected key.path=value, e.g. camera.fov=45")
    tokens = _parse_keypath(keypath)
    where = _label(keypath)
    from .loading import _parse_yaml  # here: loading imports this module

    try:
        value = _parse_yaml(raw, OVERRIDE_SOURCE)   # the limits of a scene file, too
    except SceneError as err:
        raise SceneError(OVERRIDE_SOURCE, where, f"cannot parse the value: {err.message}") from None
    return _set_path(data, tokens, value, where)


def _parse_keypath(keypath):
    """``objects[0].material.diffuse`` -> ['objects', 0, 'material', 'diffuse'];
    ``lights[+]`` -> ['lights', APPEND]."""
    tokens = []
    for part in keypath.split("."):
        name, bracket, rest = part.partition("[")
        name = name.strip()
        if not name:
            raise _bad_keypath(keypath)
        tokens.append(name)
        indices = bracket + rest
        while indices:
            close = indices.find("]")
            digits = indices[1:close].strip()
            if close >= 0 and digits == "+":
                tokens.append(APPEND)
            elif close < 0 or not (digits.isascii() and digits.isdigit()):
                raise _bad_keypath(keypath)
            else:
                tokens.append(int(digits))
            indices = indices[close + 1:].strip()
            if indices and not indices.startswith("["):
                raise _bad_keypath(keypath)
    return tokens


def _bad_keypath(keypath):
    return SceneError(
        OVERRIDE_SOURCE, _label(keypath),
        "not a key path; expected names and [index] joined by dots, e.g. objects[0].material.diffuse",
    )


def _set_path(root, tokens, value, keypath):
    """Copy the containers along ``tokens``, creating missing mappings, and set the value;
    ``keypath`` is the override's key path, for messages."""
    root = dict(root)
    node, here = root, ""
    for i, token in enumerate(tokens):
        last = i == len(tokens) - 1
        if token is APPEND:
            if not isinstance(node, list):
                raise SceneError(
                    OVERRIDE_SOURCE, keypath,
                    f"{here} is {_show(node)}, not a list; [+] appends to a list",
                )
            token = len(node)
            node.append(_MISSING)
            child = _MISSING
        elif isinstance(token, int):
            if not isinstance(node, list):
                raise SceneError(OVERRIDE_SOURCE, keypath, f"{here} is {_show(node)}, not a list")
            if token >= len(node):
                entries = "1 entry" if len(node) == 1 else f"{len(node)} entries"
                raise SceneError(
                    OVERRIDE_SOURCE, keypath, f"index {token} out of range: {here} has {entries}"
                )
            child = node[token]
        else:
            if not isinstance(node, dict):
                raise SceneError(
                    OVERRIDE_SOURCE, keypath, f"{here} is {_show(node)}, not a mapping"
                )
            child = node.get(token, _MISSING)
        if last:
            node[token] = value
            break
        if child is _MISSING:
            child = [] if _is_index(tokens[i + 1]) else {}
            node[token] = child
        elif isinstance(child, (dict, list)):
            child = type(child)(child)
            node[token] = child
        node = child
        here = _item(here, token) if isinstance(token, int) else _join(here, token)
    return root


def _is_index(token):
    """Whether a key-path token indexes a list (``[0]`` or ``[+]``)."""
    return isinstance(token, int) or token is APPEND

