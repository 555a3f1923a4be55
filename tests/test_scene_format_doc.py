"""docs/scene-format.md covers the loader: every key the loader accepts is a row of its
node's section, and every primitive type and procedural texture is named.

The reference has one ``## `` section per node kind (``renderer.scene.NODE_KINDS``, the
exact headings); a key is documented by a Markdown table row whose first cell is the key
in backticks (| `fov` | ...). The keys come from ``renderer.scene.accepted_keys()``, read
from the loader's own checker tables, so a key added to the loader and not to the page
fails here. The checker itself is tested on small pages first, so that these tests can
fail even where the page is absent.
"""
import pathlib
import re

import pytest

from renderer.scene import (
    NODE_KINDS,
    accepted_keys,
    primitive_types,
    procedural_names,
)
from renderer.scene.keys import TOP_LEVEL_KEYS

DOC = pathlib.Path(__file__).resolve().parents[1] / "docs" / "scene-format.md"
#: The sections where each primitive type and each procedural texture must be named.
NAMED = {"primitives": primitive_types, "procedural textures": procedural_names}


def sections(text):
    """{heading: body} of the ``## `` sections of a Markdown page (``### `` and deeper
    stay in their section; fenced code is skipped, so a ``## `` in a YAML comment is not
    a heading)."""
    found, heading, fenced = {}, None, False
    for line in text.splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
        if not fenced and line.startswith("## "):
            heading = line[3:].strip()
            found.setdefault(heading, [])
        elif heading is not None:
            found[heading].append(line)
    return {heading: "\n".join(lines) for heading, lines in found.items()}


def table_keys(body):
    """The keys of a section: the backticked first cells of its table rows."""
    keys = set()
    for line in body.splitlines():
        line = line.strip()
        if not line.startswith("|"):
            continue
        first = line.strip("|").split("|")[0].strip()
        match = re.match(r"`([^`]+)`", first)
        if match:
            keys.add(match.group(1))
    return keys


def names_in(body):
    """The backticked words of a section and its ``### `` headings' words."""
    words = set(re.findall(r"`([^`]+)`", body))
    for line in body.splitlines():
        if line.startswith("#"):
            words.update(re.findall(r"[\w]+", line))
    return words


def problems(text):
    """What the page misses, one line each: absent sections, undocumented keys, unnamed
    primitive types and procedural textures."""
    found = sections(text)
    missing = []
    for kind, keys in accepted_keys().items():
        if kind not in found:
            missing.append(f"no '## {kind}' section")
            continue
        absent = [key for key in keys if key not in table_keys(found[kind])]
        if absent:
            missing.append(f"## {kind}: no table row for " + ", ".join(f"`{k}`" for k in absent))
    for kind, names in NAMED.items():
        if kind in found:
            absent = [name for name in names() if name not in names_in(found[kind])]
            if absent:
                missing.append(f"## {kind}: does not name " + ", ".join(absent))
    return missing


def page(kinds=None, drop=(), named=True):
    """A page that documents everything, but for ``drop`` ((kind, key) pairs)."""
    lines = ["# The scene format", ""]
    for kind, keys in accepted_keys().items():
        if kinds is not None and kind not in kinds:
            continue
        lines += [f"## {kind}", "", "| key | meaning |", "|---|---|"]
        lines += [f"| `{key}` | ... |" for key in keys if (kind, key) not in drop]
        if named and kind in NAMED:
            lines += [f"### `{name}`" for name in NAMED[kind]()]
        lines.append("")
    return "\n".join(lines)


# --- the checker, on pages made here -----------------------------------------------------


def test_the_node_kinds_are_the_headings_and_cover_the_top_level():
    assert tuple(accepted_keys()) == NODE_KINDS
    assert set(TOP_LEVEL_KEYS) <= set(NODE_KINDS)
    assert all(keys for keys in accepted_keys().values())


def test_keys_come_from_the_loaders_tables():
    keys = accepted_keys()
    assert "fov" in keys["camera"] and "attenuation" in keys["lights"]
    assert "inside_out" in keys["objects"] and "phong_map_size" in keys["materials"]
    assert {"radius", "tube_segments"} <= set(keys["primitives"])
    assert {"procedural", "octaves", "ring_frequency"} <= set(keys["procedural textures"])
    assert "space" in keys["normal_map"] and "strength" in keys["bump_map"]


def test_a_complete_page_has_no_problems():
    assert problems(page()) == []


def test_a_missing_key_is_found():
    assert problems(page(drop={("camera", "fov"), ("primitives", "radius")})) == [
        "## camera: no table row for `fov`", "## primitives: no table row for `radius`"]


def test_a_missing_section_is_found():
    everything_but_render = [kind for kind in NODE_KINDS if kind != "render"]
    assert problems(page(kinds=everything_but_render)) == ["no '## render' section"]


def test_unnamed_primitives_and_patterns_are_found():
    found = problems(page(named=False))
    assert found == ["## primitives: does not name " + ", ".join(primitive_types()),
                     "## procedural textures: does not name " + ", ".join(procedural_names())]


def test_only_a_tables_first_cell_documents_a_key():
    text = ("## render\n\nThe `samples` key is described in prose only.\n\n"
            "| key | meaning |\n|---|---|\n| `cull` | see `visibility` |\n"
            "| `perspective_correct` (bool) | ... |\n")
    assert table_keys(sections(text)["render"]) == {"cull", "perspective_correct"}


def test_headings_inside_code_do_not_count():
    text = "## camera\n\n```yaml\n## render\n```\n| `fov` | ... |\n"
    assert set(sections(text)) == {"camera"}
    assert table_keys(sections(text)["camera"]) == {"fov"}


# --- the page ------------------------------------------------------------------------


def test_the_scene_format_page_covers_the_loader():
    if not DOC.is_file():
        pytest.skip("docs/scene-format.md is not in this branch (it is written on "
                    "house-docs); the check runs once it is merged")
    missing = problems(DOC.read_text(encoding="utf-8"))
    assert not missing, "docs/scene-format.md does not cover the loader:\n" + "\n".join(missing)
