"""The value checkers of the scene loader and the spelling of its messages.

A checker takes a raw YAML value and its key path (``where``) and returns the checked
value (a float, an int, a float64 array, ...) or raises ``_Invalid(where, message)``;
``_fields`` checks a mapping against a table {key: checker}. The message helpers spell
key paths (``objects[0].material``) and values (``[1, 2, 3]``, cut at 80 characters) the
way the scene file does, on one line.

These names are private to ``renderer.scene``: its modules import them from here.
"""
from __future__ import annotations

import contextlib
import contextvars
import difflib
import math
import pathlib

import numpy as np


class _Invalid(Exception):
    """A bad value at a key path; scene_from_dict adds the source to make a SceneError."""

    def __init__(self, where, message):
        super().__init__(where, message)
        self.where = where
        self.message = message


#: The warnings of the scene being validated: (where, message) pairs, a list per
#: ``scene_from_dict`` call (a context variable, so threads validating scenes at once
#: keep theirs apart).
_WARNINGS = contextvars.ContextVar("scene_warnings", default=None)


@contextlib.contextmanager
def _collecting_warnings():
    """Collect what ``_warn`` says while validating; yields the list of (where, message)."""
    found = []
    token = _WARNINGS.set(found)
    try:
        yield found
    finally:
        _WARNINGS.reset(token)


def _warn(where, message):
    """A setting that is valid but has no effect: reported, never an error."""
    found = _WARNINGS.get()
    if found is not None:
        found.append((where, message))


# --- values ---------------------------------------------------------------------


def _fields(node, path, checkers, takes=None):
    """Check that ``node`` is a mapping whose keys are all in ``checkers``
    ({key: checker(value, where)}); return {key: checked value} for the keys it gives."""
    _known_keys(node, path, checkers, takes)
    return {key: checkers[key](value, _join(path, key)) for key, value in node.items()}


def _known_keys(node, path, allowed, takes=None):
    """Check that ``node`` is a mapping with no key outside ``allowed``; ``takes`` names
    the node in the message (``an ambient light``)."""
    if not isinstance(node, dict):
        raise _Invalid(path, f"expected a mapping, got {_show(node)}")
    for key in node:
        if not isinstance(key, str) or key not in allowed:
            raise _Invalid(_join(path, _label(key)), _unknown_key(key, list(allowed), takes))


def _unknown_key(key, allowed, takes):
    close = difflib.get_close_matches(key, allowed, n=1) if isinstance(key, str) else []
    if close:
        return f"unknown key; did you mean {close[0]!r}?"
    listed = ", ".join(allowed)
    return f"unknown key; {takes} takes {listed}" if takes else f"unknown key; expected one of {listed}"


def _is_number(value):
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
        value, (bool, np.bool_)
    )


def _float(value):
    try:
        return float(value)
    except OverflowError:  # an integer beyond float range
        return math.copysign(math.inf, value)


def _number(value, where, low=None, high=None, exclusive=False):
    """A finite number in [low, high] (or (low, high) when ``exclusive``), as float."""
    if not _is_number(value):
        raise _Invalid(where, f"expected a number, got {_show(value)}{_exponent_hint(value)}")
    number = _float(value)
    if not math.isfinite(number):
        raise _Invalid(where, f"must be finite, got {_show(value)}")
    if exclusive:
        inside = (low is None or number > low) and (high is None or number < high)
    else:
        inside = (low is None or number >= low) and (high is None or number <= high)
    if not inside:
        raise _Invalid(where, f"{_range_text(low, high, exclusive)}, got {_show(value)}")
    return number


def _integer(value, where, low=None, high=None):
    """An integer in [low, high]; an integral float (2.0) counts."""
    if isinstance(value, (float, np.floating)) and math.isfinite(value) and float(value).is_integer():
        value = int(value)
    if not isinstance(value, (int, np.integer)) or isinstance(value, (bool, np.bool_)):
        raise _Invalid(where, f"expected an integer, got {_show(value)}")
    number = int(value)
    if (low is not None and number < low) or (high is not None and number > high):
        raise _Invalid(where, f"{_range_text(low, high, False)}, got {_show(value)}")
    return number


def _range_text(low, high, exclusive):
    if low is not None and high is not None:
        return f"must be between {_show(low)} and {_show(high)}"
    if low is not None:
        return f"must be {'>' if exclusive else '>='} {_show(low)}"
    return f"must be {'<' if exclusive else '<='} {_show(high)}"


def _boolean(value, where):
    if not isinstance(value, (bool, np.bool_)):
        raise _Invalid(where, f"expected true or false, got {_show(value)}")
    return bool(value)


def _choice(value, where, choices):
    if not isinstance(value, str) or value not in choices:
        raise _Invalid(where, f"must be one of {', '.join(choices)}, got {_show(value)}")
    return value


def _vector(value, where, size=3):
    """``size`` finite numbers as a float64 array."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)) or len(value) != size or not all(map(_is_number, value)):
        raise _Invalid(where, f"expected a list of {size} numbers, got {_show(value)}{_exponent_hint(value)}")
    vector = np.array([_float(x) for x in value], dtype=np.float64)
    if not np.all(np.isfinite(vector)):
        raise _Invalid(where, f"must be finite, got {_show(value)}")
    return vector


def _matrix(value, where, rows=3, cols=3):
    """A ``rows`` x ``cols`` matrix of finite numbers, a list of rows, as a float64 array."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    shape = f"a list of {rows} rows of {cols} numbers"
    if not isinstance(value, (list, tuple)) or len(value) != rows:
        raise _Invalid(where, f"expected {shape}, got {_show(value)}")
    for i, row in enumerate(value):
        if not isinstance(row, (list, tuple)) or len(row) != cols or not all(map(_is_number, row)):
            raise _Invalid(_item(where, i), f"expected a row of {cols} numbers, got "
                                            f"{_show(row)}{_exponent_hint(row)}")
    matrix = np.array([[_float(x) for x in row] for row in value], dtype=np.float64)
    if not np.all(np.isfinite(matrix)):
        raise _Invalid(where, f"must be finite, got {_show(value)}")
    return matrix


def _as_is(value, where):
    """For keys checked by their node's own function."""
    return value


def _direction(value, where):
    """A direction: 3 finite numbers, not all zero."""
    direction = _vector(value, where)
    if not np.any(direction):
        raise _Invalid(where, f"must be non-zero, got {_show(value)}")
    return direction


def _attenuation(value, where):
    """[constant, linear, quadratic]: 3 numbers >= 0, not all zero."""
    attenuation = _vector(value, where)
    if np.any(attenuation < 0):
        raise _Invalid(where, f"components must be >= 0, got {_show(value)}")
    if not np.any(attenuation):
        raise _Invalid(where, f"must not be all zero, got {_show(value)}")
    return attenuation


#: The brightest colour component (a light's intensity, a reflectance): far past any
#: lighting, yet small enough that light times reflectance times every scale the
#: shading applies stays finite (1e308 times 1e308 is inf, and inf times a zero term NaN,
#: an image silently black).
MAX_COLOR = 1e6


def _color(value, where):
    """Linear RGB: 3 finite numbers in [0, MAX_COLOR]."""
    color = _vector(value, where)
    if np.any(color < 0):
        raise _Invalid(where, f"components must be >= 0, got {_show(value)}")
    if np.any(color > MAX_COLOR):
        raise _Invalid(where, f"components must be at most 1e6, got {_show(value)}")
    return color


def _broadcast(value, where, size=3):
    """A number s (meaning [s] * size) or ``size`` numbers."""
    if _is_number(value):
        return np.full(size, _number(value, where))
    return _vector(value, where, size)


def _specular(value, where):
    """A colour, or a number s >= 0 meaning [s, s, s]."""
    if _is_number(value):
        number = _number(value, where, low=0)
        if number > MAX_COLOR:
            raise _Invalid(where, f"must be at most 1e6, got {_show(value)}")
        return np.full(3, number)
    return _color(value, where)


def _scale(value, where):
    """A number or 3 numbers, none of them zero."""
    scale = _broadcast(value, where)
    if not np.all(scale):
        noun = "must be non-zero" if _is_number(value) else "components must be non-zero"
        raise _Invalid(where, f"{noun}, got {_show(value)}")
    return scale


def _existing_file(value, where, base_dir):
    """A path relative to the scene's folder (or absolute) naming an existing file."""
    if isinstance(value, pathlib.PurePath):
        value = str(value)
    if not isinstance(value, str) or not value:
        raise _Invalid(where, f"expected a file path, got {_show(value)}")
    path = base_dir / value
    if not path.is_file():
        problem = "not a file" if path.exists() else "file not found"
        raise _Invalid(where, f"{problem}: {_label(value)}")
    return path

# --- messages -----------------------------------------------------------------------


def _join(path, key):
    return f"{path}.{key}" if path else str(key)


def _item(path, index):
    return f"{path}[{index}]"


def _article(word):
    return "an" if word[:1] in "aeiou" else "a"


def _label(key):
    """A key or name as it can stand in a one-line message."""
    return key if isinstance(key, str) and key.isprintable() and key.strip() == key else _show(key)


def _one_line(text):
    text = str(text)
    return " ".join(text.split()) if "\n" in text or "\r" in text else text


def _exponent_hint(value):
    """PyYAML (YAML 1.1) reads 1e-3 as text; say so when that is the likely mistake."""
    texts = value if isinstance(value, (list, tuple)) else [value]
    for text in texts:
        if isinstance(text, str) and "e" in text.lower():
            try:
                float(text)
            except ValueError:
                continue
            return " (YAML reads 1e-3 as text: write 1.0e-3)"
    return ""


_SHOW_LIMIT = 80


def _show(value):
    """A value as the scene would spell it, one line, cut at ``_SHOW_LIMIT`` characters.

    Spelled piece by piece and stopped once past the limit, so a value of a billion
    nodes (YAML aliases, shared rather than copied) or one that holds itself costs no
    more than a short one."""
    pieces, room = [], [_SHOW_LIMIT + 1]
    _spell(value, pieces, room)
    text = "".join(pieces)
    return text if len(text) <= _SHOW_LIMIT else text[: _SHOW_LIMIT - 3] + "..."


def _spell(value, pieces, room):
    """Append the spelling of ``value`` to ``pieces`` until ``room`` [characters] runs out."""
    def put(text):
        pieces.append(text)
        room[0] -= len(text)

    if room[0] <= 0:
        return
    if value is None:
        put("null")
    elif isinstance(value, (bool, np.bool_)):
        put("true" if value else "false")
    elif isinstance(value, np.ndarray):
        _spell_items([_compact(float(x)) for x in value.ravel()[:_SHOW_LIMIT]], "[", "]",
                     pieces, room, put, lambda item: put(item))
    elif isinstance(value, np.generic):
        _spell(value.item(), pieces, room)
    elif isinstance(value, (list, tuple)):
        _spell_items(value, "[", "]", pieces, room, put,
                     lambda item: _spell(item, pieces, room))
    elif isinstance(value, dict):
        def pair(item):
            _spell(item[0], pieces, room)
            put(": ")
            _spell(item[1], pieces, room)
        _spell_items(value.items(), "{", "}", pieces, room, put, pair)
    elif isinstance(value, int) and abs(value) > 10 ** 60:
        put(f"an integer of {len(str(abs(value))) if abs(value) < 10 ** 4000 else 'thousands of'} digits")
    else:
        put(repr(value)[: room[0] + 1])


def _spell_items(items, opening, closing, pieces, room, put, each):
    put(opening)
    for k, item in enumerate(items):
        if room[0] <= 0:
            return
        if k:
            put(", ")
        each(item)
    put(closing)


def _compact(number):
    """A computed float without a trailing .0 when integral (5.0 -> 5)."""
    return str(int(number)) if number.is_integer() and abs(number) < 1e16 else repr(number)


def _relative(path, base_dir):
    try:
        return str(path.relative_to(base_dir))
    except ValueError:
        return str(path)

