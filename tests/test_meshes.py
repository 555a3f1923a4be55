"""Tests for renderer.meshes: OBJ loading, smooth normals, primitives, OBJ writing, and
load_mesh (OBJ, and PLY / STL / glTF through trimesh).

Fixtures live in tests/data/meshes/. The real-world models are read from
../shared/models relative to the project root and the tests that need them skip when
that folder is absent.
"""
import dataclasses
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from renderer.errors import MeshError, ScanlineError
from renderer.meshes import (
    PRIMITIVES,
    Mesh,
    Param,
    PrimitiveSpec,
    build_primitive,
    face_normals,
    load_mesh,
    load_obj,
    smooth_normals,
    write_obj,
)

from conftest import DATA as TEST_DATA
from conftest import ROOT, model, unit, write_file

DATA = TEST_DATA / "meshes"


def corners(mesh):
    """Per-triangle corner positions (F, 3, 3)."""
    return mesh.positions[mesh.faces]


def check_contract(mesh):
    """The Mesh contract every loader and builder must meet."""
    assert isinstance(mesh, Mesh)
    v = len(mesh.positions)
    assert mesh.positions.dtype == np.float64 and mesh.positions.shape == (v, 3)
    assert mesh.normals.dtype == np.float64 and mesh.normals.shape == (v, 3)
    assert mesh.faces.dtype == np.int32
    assert mesh.faces.ndim == 2 and mesh.faces.shape[1] == 3
    assert mesh.faces.min() >= 0 and mesh.faces.max() < v
    if mesh.uvs is not None:
        assert mesh.uvs.dtype == np.float64 and mesh.uvs.shape == (v, 2)
    assert np.isfinite(mesh.positions).all() and np.isfinite(mesh.normals).all()


def assert_unit_normals(mesh):
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-12)


def mesh_error(path, **kwargs):
    with pytest.raises(MeshError) as info:
        load_obj(path, **kwargs)
    message = str(info.value)
    assert "\n" not in message
    return message


# --------------------------------------------------------------------------------------
# OBJ: attributes kept
# --------------------------------------------------------------------------------------


def test_hard_edged_cube_keeps_24_corners_and_file_normals():
    mesh = load_obj(DATA / "cube_hard.obj")
    check_contract(mesh)
    assert mesh.name == "cube_hard.obj"
    assert len(mesh.positions) == 24
    assert len(mesh.faces) == 12
    # Every vertex's normal is the file's normal of its face, exactly.
    fn = unit(face_normals(mesh.positions, mesh.faces))
    for c in range(3):
        np.testing.assert_array_equal(mesh.normals[mesh.faces[:, c]], fn)
    axes = {tuple(n) for n in mesh.normals}
    assert axes == {(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)}
    # UVs are the file's: each face has corners (0,0), (1,0), (1,1), (0,1).
    assert {tuple(uv) for uv in mesh.uvs} == {(0, 0), (1, 0), (1, 1), (0, 1)}
    # 8 distinct positions, each used by 3 vertices with 3 different normals.
    distinct, counts = np.unique(mesh.positions, axis=0, return_counts=True)
    assert len(distinct) == 8 and np.all(counts == 3)


def test_uv_seam_kept_and_smooth_normals_shared_across_it():
    mesh = load_obj(DATA / "uv_seam.obj")
    check_contract(mesh)
    assert len(mesh.positions) == 10  # 8 positions + 2 seam duplicates
    assert len(mesh.faces) == 8
    seam = np.flatnonzero(np.all(mesh.positions == (0.0, 0.0, 1.0), axis=1))
    assert len(seam) == 2
    assert sorted(tuple(mesh.uvs[i]) for i in seam) == [(0.0, 0.0), (1.0, 0.0)]
    # Shared across the seam, and area weighted by hand: the vertex is in both
    # triangles of the +X+Z quad (unit normal (1,0,1)/sqrt2, area sqrt2/2 each) and in
    # one triangle of the -X+Z quad ((-1,0,1)/sqrt2): sum ∝ 2 (1,0,1) + (-1,0,1).
    expected = unit([1.0, 0.0, 3.0])
    for i in seam:
        np.testing.assert_allclose(mesh.normals[i], expected, atol=1e-15)
    assert_unit_normals(mesh)


def test_polygons_are_fan_triangulated():
    mesh = load_obj(DATA / "polygons.obj")
    check_contract(mesh)
    assert len(mesh.faces) == 2 + 3 + 4
    fn = face_normals(mesh.positions, mesh.faces)
    assert np.all(fn[:, :2] == 0) and np.all(fn[:, 2] > 0)  # all CCW, facing +Z
    polygons = [
        [(0, 0), (1, 0), (1, 1), (0, 1)],
        [(3, 0), (5, 0), (6, 1), (4, 3), (2, 1)],
        [(8, 0), (10, 0), (11, 1), (10, 2), (8, 2), (7, 1)],
    ]
    area = [0.5 * sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(p, p[1:] + p[:1]))
            for p in polygons]
    tri_area = 0.5 * fn[:, 2]
    split = [tri_area[:2].sum(), tri_area[2:5].sum(), tri_area[5:].sum()]
    np.testing.assert_allclose(split, area)
    # A fan: every triangle of a polygon starts at the polygon's first corner.
    first = mesh.positions[mesh.faces[:, 0]]
    np.testing.assert_array_equal(first[:2], [[0, 0, 0]] * 2)
    np.testing.assert_array_equal(first[2:5], [[3, 0, 0]] * 3)
    np.testing.assert_array_equal(first[5:], [[8, 0, 0]] * 4)
    assert mesh.uvs is None


def test_negative_indices_with_vertices_between_faces():
    """trimesh issue #2364: relative indices resolved against the end of the file."""
    mesh = load_obj(DATA / "negative_indices.obj")
    check_contract(mesh)
    np.testing.assert_array_equal(
        corners(mesh),
        [[[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 1], [1, 0, 1], [0, 1, 1]]],
    )


def test_negative_vt_vn_indices_count_back_from_the_line():
    mesh = load_obj(DATA / "negative_indices_vt_vn.obj")
    check_contract(mesh)
    np.testing.assert_array_equal(
        corners(mesh),
        [
            [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
            [[0, 0, 1], [0, 1, 1], [1, 0, 1]],
            [[0, 0, 0], [1, 0, 0], [0, 1, 1]],
        ],
    )
    np.testing.assert_array_equal(
        mesh.uvs[mesh.faces],
        [
            [[0, 0], [1, 0], [0, 1]],
            [[0.5, 0.5], [0.5, 1], [1, 0.5]],
            [[0, 0], [1, 0], [0.5, 1]],
        ],
    )
    np.testing.assert_array_equal(
        mesh.normals[mesh.faces],
        [[[0, 0, 1]] * 3, [[0, 0, -1]] * 3, [[0, 0, 1], [0, 0, 1], [0, 0, -1]]],
    )


def test_several_objects_groups_and_materials_come_out_whole_in_file_order():
    mesh = load_obj(DATA / "groups.obj")
    check_contract(mesh)
    np.testing.assert_array_equal(
        corners(mesh),
        [
            [[0, 0, 0], [1, 0, 0], [1, 1, 0]],
            [[0, 0, 0], [1, 1, 0], [0, 1, 0]],
            [[2, 0, 0], [3, 0, 0], [3, 1, 0]],
            [[2, 0, 0], [3, 1, 0], [2, 1, 0]],
        ],
    )
    np.testing.assert_array_equal(mesh.normals, np.tile([0.0, 0.0, 1.0], (8, 1)))


def test_file_normals_kept_where_trimesh_force_mesh_drops_them():
    """``trimesh.load(path, force='mesh')`` returns flat (0, 0, 1) normals here."""
    mesh = load_obj(DATA / "force_mesh_vn.obj")
    check_contract(mesh)
    assert len(mesh.positions) == 4 and len(mesh.faces) == 2
    for p, n in zip(mesh.positions, mesh.normals):
        np.testing.assert_allclose(n, unit([p[0], p[1], 2.0]), atol=1e-15)
    assert_unit_normals(mesh)


def test_vt_with_three_values_keeps_u_and_v(tmp_path):
    path = write_file(tmp_path, "uvw.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
                 "vt 0.25 0.5 0.75\nvt 1 0\nvt 0.5\nf 1/1 2/2 3/3\n")
    mesh = load_obj(path)
    np.testing.assert_array_equal(mesh.uvs[mesh.faces[0]], [[0.25, 0.5], [1, 0], [0.5, 0]])


def test_ignored_statements_comments_crlf_continuations_and_indentation(tmp_path):
    text = (
        "\ufeff# header\r\n"
        "mtllib scene.mtl\r\n"
        "  v 0 0 0   # indented, with a comment\r\n"
        "v 1 \\\r\n 0 0\r\n"
        "\tv 0 1 0\r\n"
        "vp 0.5 0.5\r\n"
        "usemtl thing\r\n"
        "s 1\r\n"
        "l 1 2\r\n"
        "f 1  2\t3 # trailing\r\n"
    )
    mesh = load_obj(write_file(tmp_path, "messy.obj", text))
    np.testing.assert_array_equal(corners(mesh), [[[0, 0, 0], [1, 0, 0], [0, 1, 0]]])


def test_corners_without_vt_get_zero_uv_and_without_vn_smooth_normals(tmp_path):
    text = ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0.5 0.5\nvn 1 0 0\n"
            "f 1/1/1 2/1/1 3/1/1\nf 2 4 3\n")
    mesh = load_obj(write_file(tmp_path, "mixed.obj", text))
    check_contract(mesh)
    np.testing.assert_array_equal(mesh.uvs[mesh.faces], [[[0.5, 0.5]] * 3, [[0, 0]] * 3])
    np.testing.assert_array_equal(mesh.normals[mesh.faces[0]], [[1, 0, 0]] * 3)
    np.testing.assert_allclose(mesh.normals[mesh.faces[1]], [[0, 0, 1]] * 3)


def test_unreferenced_vertices_are_dropped_and_order_follows_v(tmp_path):
    text = "v 9 9 9\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 4 2 3\n"
    mesh = load_obj(write_file(tmp_path, "unused.obj", text))
    np.testing.assert_array_equal(mesh.positions, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    np.testing.assert_array_equal(mesh.faces, [[2, 0, 1]])


def test_module_import_does_not_import_trimesh():
    code = "import renderer.meshes, sys; assert 'trimesh' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True)
    # nor do the package's modules, nor loading an OBJ file through load_mesh
    code = ("import sys, renderer.meshes.obj, renderer.meshes.primitives\n"
            "from renderer.meshes import load_mesh\n"
            f"load_mesh({str(DATA / 'polygons.obj')!r})\n"
            "print('trimesh' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, check=True)
    assert out.stdout.strip() == "False"


# --------------------------------------------------------------------------------------
# OBJ: errors
# --------------------------------------------------------------------------------------


def test_error_no_faces():
    assert mesh_error(DATA / "empty.obj") == "empty.obj: no faces"


def test_error_nan_vertex_names_line_and_vertex():
    assert mesh_error(DATA / "bad.obj") == "bad.obj: line 7: vertex 3 is not finite"


def test_error_index_out_of_range():
    assert mesh_error(DATA / "bad_index.obj") == (
        "bad_index.obj: line 6: vertex index 9 is out of range (the file has 3 vertices)"
    )


def test_errors_are_scanline_errors():
    assert issubclass(MeshError, ScanlineError)


@pytest.mark.parametrize(
    "text, message",
    [
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 -2 -1\n",
         "line 4: vertex index -4 is out of range (3 vertices before this line)"),
        ("v 0 0 0\nf -1 -1 -1\nv 1 0 0\nf -2 -1 -3\nv 0 1 0\n",
         "line 4: vertex index -3 is out of range (2 vertices before this line)"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n",
         "line 5: texture coordinate index 2 is out of range "
         "(the file has 1 texture coordinate)"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n",
         "line 4: normal index 1 is out of range (the file has 0 normals)"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
         "line 4: index 0 is not valid (OBJ indices start at 1)"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/00 2/1 3/1\n",
         "line 5: index 0 is not valid (OBJ indices start at 1)"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n",
         "line 4: face needs at least 3 vertices, got 2"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", "line 4: cannot read face 'f 1 2 x'"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/\n", "line 4: cannot read face 'f 1 2 3/'"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/1/1/1\n",
         "line 4: cannot read face 'f 1 2 3/1/1/1'"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 - 3\n", "line 4: cannot read face 'f 1 2 - 3'"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3-1\n", "line 4: cannot read face 'f 1 2 3-1'"),
        ("v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n", "line 2: cannot read vertex 'v 1 x 0'"),
        ("v 0 0 0\nv 1 1.5.2 0\nv 0 1 0\nf 1 2 3\n",
         "line 2: cannot read vertex 'v 1 1.5.2 0'"),
        ("v 0 0 0\nv 1 0 -\nv 0 1 0\nf 1 2 3\n", "line 2: cannot read vertex 'v 1 0 -'"),
        ("v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n", "line 2: vertex needs 3 to 7 values, got 2"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 1\nf 1 2 3\n",
         "line 4: normal needs 3 values, got 2"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 inf 1\nf 1//1 2//1 3//1\n",
         "line 4: normal 1 is not finite"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 0 1e999\nf 1/1 2/1 3/1\n",
         "line 5: texture coordinate 2 is not finite"),
        # continuation lines and CRLF: the line is the physical one
        ("v 0 0 0\r\nv 1 \\\r\n 0 0\r\nv 0 1 0\r\nv inf 0 0\r\nf 1 2 3\r\n",
         "line 5: vertex 4 is not finite"),
        ("# only a comment\n", "no faces"),
        ("", "no faces"),
    ],
)
def test_error_messages(tmp_path, text, message):
    path = write_file(tmp_path, "case.obj", text)
    assert mesh_error(path) == f"case.obj: {message}"


def test_error_unreadable_files(tmp_path):
    assert mesh_error(tmp_path / "missing.obj") == (
        "missing.obj: cannot read: No such file or directory"
    )
    (tmp_path / "folder.obj").mkdir()
    assert mesh_error(tmp_path / "folder.obj").startswith("folder.obj: cannot read: ")


def test_error_and_mesh_name_can_be_given():
    message = mesh_error(DATA / "empty.obj", name="meshes/empty.obj")
    assert message == "meshes/empty.obj: no faces"
    assert load_obj(DATA / "polygons.obj", name="meshes/p.obj").name == "meshes/p.obj"


# --------------------------------------------------------------------------------------
# OBJ: against a plain reference reader, on random files
# --------------------------------------------------------------------------------------


def reference_read(text):
    """A line-by-line OBJ reader: per-triangle corner (v, vt, vn) with 0-based indices."""
    v, vt, vn, triangles = [], [], [], []
    for line in text.replace("\r\n", "\n").split("\n"):
        parts = line.split("#")[0].split()
        if not parts:
            continue
        key, args = parts[0], parts[1:]
        if key == "v":
            v.append([float(x) for x in args[:3]])
        elif key == "vt":
            vt.append(([float(x) for x in args[:2]] + [0.0])[:2])
        elif key == "vn":
            vn.append([float(x) for x in args])
        elif key == "f":
            polygon = []
            for token in args:
                fields = token.split("/") + ["", ""]
                resolved = []
                for field, pool in zip(fields[:3], (v, vt, vn)):
                    if field == "":
                        resolved.append(None)
                    else:
                        i = int(field)
                        resolved.append(i - 1 if i > 0 else len(pool) + i)
                polygon.append(tuple(resolved))
            for k in range(1, len(polygon) - 1):
                triangles.append((polygon[0], polygon[k], polygon[k + 1]))
    return np.array(v), np.array(vt), np.array(vn), triangles


@st.composite
def obj_files(draw):
    """Random OBJ text: v/vt/vn declared between faces, every corner format, signs."""
    counts = {"v": 0, "vt": 0, "vn": 0}
    lines = []
    spaces = st.sampled_from([" ", "  ", "\t", " \t "])
    number = st.integers(-8, 8).map(lambda i: repr(i / 4))
    for _ in range(draw(st.integers(1, 6))):
        for key, least in (("v", 3), ("vt", 0), ("vn", 0)):
            for _ in range(draw(st.integers(least, 4))):
                if key == "vn":
                    values = draw(st.tuples(*[st.integers(-2, 2)] * 3).filter(any))
                    values = [str(x) for x in values]
                else:
                    values = [draw(number) for _ in range(3 if key == "v" else 2)]
                sep = draw(spaces)
                lines.append(key + sep + sep.join(values))
                counts[key] += 1
        if draw(st.booleans()):
            ignored = ["o part", "g a b", "s off", "usemtl m", "mtllib m.mtl", "# c"]
            lines.append(draw(st.sampled_from(ignored)))
        for _ in range(draw(st.integers(1, 4))):
            corners_ = []
            for _ in range(draw(st.integers(3, 6))):
                def index(key):
                    i = draw(st.integers(1, counts[key]))
                    return str(i) if draw(st.booleans()) else str(i - counts[key] - 1)
                form = draw(st.sampled_from(
                    ["v"] + ["v/t"] * (counts["vt"] > 0) + ["v//n"] * (counts["vn"] > 0)
                    + ["v/t/n"] * (counts["vt"] > 0 and counts["vn"] > 0)))
                corner = index("v")
                if form in ("v/t", "v/t/n"):
                    corner += "/" + index("vt")
                if form == "v//n":
                    corner += "//" + index("vn")
                if form == "v/t/n":
                    corner += "/" + index("vn")
                corners_.append(corner)
            lines.append("f" + draw(spaces) + draw(spaces).join(corners_)
                         + draw(st.sampled_from(["", " ", " # end"])))
    end = draw(st.sampled_from(["\n", "\r\n"]))
    return end.join(lines) + draw(st.sampled_from(["", end]))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(obj_files())
def test_matches_reference_reader_on_random_files(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("random") / "random.obj"
    path.write_text(text, newline="")
    mesh = load_obj(path)
    check_contract(mesh)
    v, vt, vn, triangles = reference_read(text)
    assert len(mesh.faces) == len(triangles)
    triples = {c for tri in triangles for c in tri}
    assert len(mesh.positions) == len(triples)
    ref_pos = np.array([[v[c[0]] for c in tri] for tri in triangles])
    np.testing.assert_array_equal(corners(mesh), ref_pos)
    any_uv = any(c[1] is not None for c in triples)
    assert (mesh.uvs is not None) == any_uv
    if any_uv:
        ref_uv = np.array([[vt[c[1]] if c[1] is not None else (0.0, 0.0) for c in tri]
                           for tri in triangles])
        np.testing.assert_array_equal(mesh.uvs[mesh.faces], ref_uv)
    for t, tri in enumerate(triangles):
        for k, c in enumerate(tri):
            if c[2] is not None:
                np.testing.assert_allclose(mesh.normals[mesh.faces[t, k]], unit(vn[c[2]]),
                                           atol=1e-15)


FUZZ_BASE = b"".join((DATA / name).read_bytes()
                    for name in ("negative_indices_vt_vn.obj", "cube_hard.obj"))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 1), st.sampled_from(["set", "delete", "insert"]),
                          st.sampled_from(list(b"0123456789 /-+.\n\tvfnte#\\\r"))),
                min_size=1, max_size=6))
def test_damaged_files_give_a_mesh_or_a_one_line_mesh_error(tmp_path_factory, edits):
    data = bytearray(FUZZ_BASE)
    for where, op, byte in edits:
        at = min(int(where * len(data)), len(data) - 1)
        if op == "set":
            data[at] = byte
        elif op == "delete":
            del data[at]
        else:
            data.insert(at, byte)
    path = tmp_path_factory.mktemp("fuzz") / "damaged.obj"
    path.write_bytes(bytes(data))
    try:
        mesh = load_obj(path)
    except MeshError as error:
        assert str(error).startswith("damaged.obj: ") and "\n" not in str(error)
    else:
        check_contract(mesh)


# --------------------------------------------------------------------------------------
# Smooth normals
# --------------------------------------------------------------------------------------


def test_smooth_normals_are_area_weighted():
    # Vertex 0 is shared by a triangle of area 2 facing +Z and one of area 1/2 facing
    # +Y. Area weighting gives (0, 1, 4) / sqrt(17); angle or unweighted averaging
    # would give (0, 1, 1) / sqrt(2) (both angles at vertex 0 are 90 degrees).
    positions = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0], [0, 0, 1], [1, 0, 0.0]])
    faces = np.array([[0, 1, 2], [0, 3, 4]])
    normals = smooth_normals(positions, faces)
    np.testing.assert_allclose(normals[0], np.array([0, 1, 4]) / math.sqrt(17), atol=1e-15)
    np.testing.assert_allclose(normals[1], [0, 0, 1])
    np.testing.assert_allclose(normals[3], [0, 1, 0])
    # Split vertex 0 into two vertices at the same position, one per triangle: both
    # still get the normal of the position.
    positions2 = np.vstack([positions, [[0, 0, 0]]])
    faces2 = np.array([[0, 1, 2], [5, 3, 4]])
    normals2 = smooth_normals(positions2, faces2)
    np.testing.assert_allclose(normals2[0], np.array([0, 1, 4]) / math.sqrt(17), atol=1e-15)
    np.testing.assert_array_equal(normals2[0], normals2[5])


def test_smooth_normals_degenerate_and_unused_vertices_are_zero():
    positions = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [5, 5, 5.0]])
    normals = smooth_normals(positions, np.array([[0, 1, 2]]))
    np.testing.assert_array_equal(normals, np.zeros((4, 3)))


def test_obj_without_vn_gets_area_weighted_normals_shared_across_split_vertices(tmp_path):
    # The same configuration as above, with vertex 0 split by two different vt.
    text = ("v 0 0 0\nv 2 0 0\nv 0 2 0\nv 0 0 1\nv 1 0 0\nvt 0 0\nvt 1 1\n"
            "f 1/1 2/1 3/1\nf 1/2 4/2 5/2\n")
    mesh = load_obj(write_file(tmp_path, "split.obj", text))
    origin = np.flatnonzero(np.all(mesh.positions == 0, axis=1))
    assert len(origin) == 2
    for i in origin:
        np.testing.assert_allclose(mesh.normals[i], np.array([0, 1, 4]) / math.sqrt(17),
                                   atol=1e-15)


def test_smooth_normals_tiny_and_huge_meshes_stay_unit():
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    for scale in (1e-160, 1e150):
        n = smooth_normals(positions * scale, np.array([[0, 1, 2]]))
        np.testing.assert_allclose(n, [[0, 0, 1]] * 3)


# --------------------------------------------------------------------------------------
# Real-world models (skipped when ../shared/models is absent)
# --------------------------------------------------------------------------------------


def trimesh_reference(path):
    """Per-triangle corner arrays from trimesh's own OBJ reader (where it is right)."""
    obj = pytest.importorskip("trimesh.exchange.obj")
    with open(path, "rb") as f:
        kwargs = obj.load_obj(f, group_material=False, skip_materials=True)
    (geometry,) = kwargs["geometry"].values()
    faces = np.asarray(geometry["faces"])
    out = {"positions": np.asarray(geometry["vertices"])[faces]}
    visual = geometry.get("visual")
    if visual is not None and getattr(visual, "uv", None) is not None:
        out["uvs"] = np.asarray(visual.uv)[faces]
    if "vertex_normals" in geometry:
        out["normals"] = unit(np.asarray(geometry["vertex_normals"]))[faces]
    return out


def test_african_head():
    path = model("african_head", "african_head.obj")
    mesh = load_obj(path)
    check_contract(mesh)
    assert len(mesh.faces) == 2492
    assert mesh.uvs is not None
    assert_unit_normals(mesh)
    # vt lines are "u v 0": u and v kept
    lines = path.read_text().splitlines()
    first_vt = next(line for line in lines if line.startswith("vt "))
    u, v = (float(x) for x in first_vt.split()[1:3])
    assert np.any(np.all(mesh.uvs == (u, v), axis=1))
    assert mesh.uvs.min() >= 0 and mesh.uvs.max() <= 1
    reference = trimesh_reference(path)
    np.testing.assert_array_equal(corners(mesh), reference["positions"])
    np.testing.assert_array_equal(mesh.uvs[mesh.faces], reference["uvs"])
    np.testing.assert_allclose(mesh.normals[mesh.faces], reference["normals"], atol=1e-15)


@pytest.mark.parametrize(
    "name, faces",
    [("spot_triangulated.obj", 5856), ("spot_quadrangulated.obj", 2 * 2928),
     ("spot_control_mesh.obj", 4 + 2 * 160 + 3 * 16)],
)
def test_spot(name, faces):
    path = model("spot", name)
    mesh = load_obj(path)
    check_contract(mesh)
    assert len(mesh.faces) == faces
    assert mesh.uvs is not None
    # the UVs are the file's vt rows (a few lie slightly outside [0, 1] in the file)
    vt = {tuple(float(x) for x in line.split()[1:3])
          for line in path.read_text().splitlines() if line.startswith("vt ")}
    assert {tuple(uv) for uv in mesh.uvs.tolist()} <= vt
    assert_unit_normals(mesh)
    # no vn in the file: vertices at one position share their normal across UV seams
    _, group = np.unique(mesh.positions, axis=0, return_inverse=True)
    group = group.reshape(-1)
    assert len(np.unique(group)) < len(mesh.positions)  # the file has UV seams
    # ... and the seams split vertices only: one distinct position per v line of the
    # file (its v lines are distinct), one vertex per distinct v/vt pair of the faces.
    v_lines = [line for line in path.read_text().splitlines() if line.startswith("v ")]
    pairs = {tuple(corner.split("/")[:2]) for line in path.read_text().splitlines()
             if line.startswith("f ") for corner in line.split()[1:]}
    assert len(np.unique(group)) == len(v_lines)
    assert len(mesh.positions) == len(pairs)
    first = np.zeros(group.max() + 1, dtype=np.int64)
    first[group[::-1]] = np.arange(len(group))[::-1]
    np.testing.assert_array_equal(mesh.normals, mesh.normals[first[group]])
    # outward: the cow is closed, its signed volume is positive
    p = corners(mesh)
    assert np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() > 0


def test_spot_triangulated_matches_trimesh():
    path = model("spot", "spot_triangulated.obj")
    mesh = load_obj(path)
    reference = trimesh_reference(path)
    np.testing.assert_array_equal(corners(mesh), reference["positions"])
    np.testing.assert_array_equal(mesh.uvs[mesh.faces], reference["uvs"])


def test_bunny():
    path = model("stanford_bunny", "stanford-bunny.obj")
    mesh = load_obj(path)
    check_contract(mesh)
    assert len(mesh.faces) == 69451
    assert mesh.uvs is None
    assert len(mesh.positions) == 34834  # referenced vertices only
    np.testing.assert_array_equal(corners(mesh), trimesh_reference(path)["positions"])
    lengths = np.linalg.norm(mesh.normals, axis=1)
    assert np.all((np.abs(lengths - 1) < 1e-12) | (lengths == 0))
    assert np.mean(lengths == 0) < 1e-3


# --------------------------------------------------------------------------------------
# Size: a generated ~200k-triangle OBJ (no wall-clock assertion)
# --------------------------------------------------------------------------------------


def test_generated_200k_triangle_obj_loads(tmp_path):
    source = build_primitive("torus", segments=500, rings=200)
    assert len(source.faces) == 200_000
    path = tmp_path / "big.obj"
    write_obj(source, path)
    mesh = load_obj(path)
    check_contract(mesh)
    assert len(mesh.faces) == 200_000
    np.testing.assert_array_equal(mesh.positions, source.positions)
    np.testing.assert_array_equal(mesh.faces, source.faces)
    np.testing.assert_array_equal(mesh.uvs, source.uvs)


def test_generated_polygon_obj_with_relative_indices(tmp_path):
    # 50k quads written with relative v//vn indices, vertices declared per row
    rows, columns = 100, 500
    lines = []
    for r in range(rows + 1):
        lines.append("\n".join(f"v {c} {r} 0" for c in range(columns + 1)))
    text = [lines[0], "vn 0 0 1"]
    w = columns + 1
    for r in range(1, rows + 1):
        text.append(lines[r])
        # the previous row is -2w..-w-1, this row -w..-1
        quads = (f"f {c - 2 * w}//-1 {c + 1 - 2 * w}//-1 {c + 1 - w}//-1 {c - w}//-1"
                 for c in range(columns))
        text.append("\n".join(quads))
    mesh = load_obj(write_file(tmp_path, "quads.obj", "\n".join(text) + "\n"))
    assert len(mesh.faces) == 2 * rows * columns
    fn = face_normals(mesh.positions, mesh.faces)
    np.testing.assert_allclose(fn, np.tile([0.0, 0.0, 1.0], (len(fn), 1)))
    assert len(mesh.positions) == (rows + 1) * (columns + 1)


# --------------------------------------------------------------------------------------
# Primitives
# --------------------------------------------------------------------------------------

CLOSED = ["cube", "box", "sphere", "cylinder", "torus", "torus_knot"]
VARIANTS = [
    ("cube", {}), ("cube", {"size": 2.5}),
    ("box", {}), ("box", {"size": [1.0, 2.0, 0.5]}),
    ("sphere", {}), ("sphere", {"segments": 3, "rings": 2}),
    ("sphere", {"radius": 2.0, "segments": 17, "rings": 9}),
    ("plane", {}), ("plane", {"size": 3.0, "subdivisions": 4}),
    ("cylinder", {}), ("cylinder", {"segments": 3}),
    ("cylinder", {"radius": 0.5, "height": 3.0, "segments": 7}),
    ("torus", {}), ("torus", {"segments": 3, "rings": 3}),
    ("torus_knot", {}),
    ("torus_knot", {"p": 3, "q": 5, "segments": 300, "tube_segments": 8}),
]


def variant_id(v):
    return v[0] + "".join(f"-{k}={val}" for k, val in v[1].items())


def signed_volume(mesh):
    p = corners(mesh)
    return np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6.0


def merged_faces(mesh):
    """Faces re-indexed by bit-identical positions."""
    bits = np.ascontiguousarray(mesh.positions).view(np.uint64).reshape(-1, 3)
    _, ids = np.unique(bits, axis=0, return_inverse=True)
    return ids.reshape(-1)[mesh.faces]


@pytest.mark.parametrize("kind, params", VARIANTS, ids=[variant_id(v) for v in VARIANTS])
def test_primitive_contract_normals_and_winding(kind, params):
    mesh = build_primitive(kind, **params)
    check_contract(mesh)
    assert mesh.name == kind
    assert_unit_normals(mesh)
    assert mesh.uvs is not None
    assert mesh.uvs.min() >= 0.0 and mesh.uvs.max() <= 1.0
    # no degenerate triangles, and every vertex normal on the front side of its faces
    fn = face_normals(mesh.positions, mesh.faces)
    assert np.all(np.linalg.norm(fn, axis=1) > 0)
    fn = unit(fn)
    for c in range(3):
        assert np.all(np.einsum("ij,ij->i", fn, mesh.normals[mesh.faces[:, c]]) > 0)
    # every vertex is used
    assert len(np.unique(mesh.faces)) == len(mesh.positions)


@pytest.mark.parametrize("kind, params", [v for v in VARIANTS if v[0] in CLOSED],
                         ids=[variant_id(v) for v in VARIANTS if v[0] in CLOSED])
def test_closed_primitive_is_watertight_and_outward(kind, params):
    mesh = build_primitive(kind, **params)
    assert signed_volume(mesh) > 0
    f = merged_faces(mesh)
    assert np.all((f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 2] != f[:, 0]))
    directed = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    # every edge in exactly two faces, once in each direction (consistent winding)
    _, counts = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    assert np.all(counts == 2)
    _, counts = np.unique(directed, axis=0, return_counts=True)
    assert np.all(counts == 1)


@pytest.mark.parametrize(
    "kind, params, volume, rel",
    [
        ("cube", {"size": 2.0}, 8.0, 1e-15),
        ("box", {"size": [1.0, 2.0, 3.0]}, 6.0, 1e-15),
        ("sphere", {"radius": 2.0, "segments": 64, "rings": 32}, 4 / 3 * math.pi * 8, 0.01),
        ("cylinder", {"radius": 0.5, "height": 3.0, "segments": 128},
         math.pi * 0.25 * 3, 0.001),
        ("torus", {"major_radius": 1.0, "minor_radius": 0.25, "segments": 128, "rings": 64},
         2 * math.pi**2 * 0.25**2, 0.005),
    ],
)
def test_primitive_volume_and_size(kind, params, volume, rel):
    mesh = build_primitive(kind, **params)
    assert signed_volume(mesh) == pytest.approx(volume, rel=rel)


def test_cube_layout():
    mesh = build_primitive("cube", size=2.0)
    assert len(mesh.positions) == 24 and len(mesh.faces) == 12
    assert np.abs(mesh.positions).max() == 1.0
    # each face: one normal, UV corners (0,0) (1,0) (1,1) (0,1), u to the right seen
    # from outside (u x v along the normal, in position space)
    for n in np.eye(3).tolist() + (-np.eye(3)).tolist():
        on = np.flatnonzero(np.all(mesh.normals == n, axis=1))
        assert len(on) == 4
        uv = mesh.uvs[on]
        assert {tuple(x) for x in uv} == {(0, 0), (1, 0), (1, 1), (0, 1)}
        p = mesh.positions[on]
        du = p[np.argmax(uv[:, 0] - uv[:, 1])] - p[np.argmax(-uv[:, 0] - uv[:, 1])]
        dv = p[np.argmax(uv[:, 1] - uv[:, 0])] - p[np.argmax(-uv[:, 0] - uv[:, 1])]
        assert np.dot(np.cross(du, dv), n) > 0


def test_plane_layout():
    mesh = build_primitive("plane", size=2.0, subdivisions=3)
    assert len(mesh.faces) == 18 and len(mesh.positions) == 16
    np.testing.assert_array_equal(mesh.positions[:, 1], 0.0)
    np.testing.assert_array_equal(mesh.normals, np.tile([0.0, 1.0, 0.0], (16, 1)))
    assert np.all(face_normals(mesh.positions, mesh.faces)[:, 1] > 0)
    # u along +X, v along -Z
    np.testing.assert_allclose(mesh.uvs[:, 0], (mesh.positions[:, 0] + 1) / 2)
    np.testing.assert_allclose(mesh.uvs[:, 1], (1 - mesh.positions[:, 2]) / 2)


@pytest.mark.parametrize("kind", ["sphere", "torus", "cylinder", "torus_knot"])
def test_u_seam_is_duplicated_with_bit_identical_positions(kind):
    mesh = build_primitive(kind)
    wraps = np.abs(mesh.normals[:, 1]) < 1.0  # leaves out the cylinder's caps
    u0 = np.flatnonzero((mesh.uvs[:, 0] == 0.0) & wraps)
    u1 = np.flatnonzero((mesh.uvs[:, 0] == 1.0) & wraps)
    assert len(u0) >= 2 and len(u0) == len(u1)
    a = mesh.positions[u0][np.lexsort(mesh.positions[u0].T)]
    b = mesh.positions[u1][np.lexsort(mesh.positions[u1].T)]
    assert a.tobytes() == b.tobytes()


def test_sphere_layout():
    r = 1.5
    mesh = build_primitive("sphere", radius=r, segments=8, rings=4)
    np.testing.assert_allclose(np.linalg.norm(mesh.positions, axis=1), r)
    np.testing.assert_allclose(mesh.normals, mesh.positions / r, atol=1e-15)
    assert len(mesh.faces) == 2 * 8 * (4 - 1)
    # v from the south pole (0) to the north pole (1), linear in latitude
    latitude = np.arcsin(np.clip(mesh.positions[:, 1] / r, -1, 1))
    np.testing.assert_allclose(mesh.uvs[:, 1], latitude / np.pi + 0.5, atol=1e-12)
    # u = 0.5 faces +Z, 0.75 +X
    for u, where in ((0.5, [0, 0, r]), (0.75, [r, 0, 0])):
        at = np.flatnonzero(np.isclose(mesh.uvs[:, 0], u) & np.isclose(mesh.uvs[:, 1], 0.5))
        np.testing.assert_allclose(mesh.positions[at], [where], atol=1e-15)


def test_cylinder_caps_have_hard_edges():
    mesh = build_primitive("cylinder", radius=1.0, height=2.0, segments=12)
    assert len(mesh.faces) == 4 * 12
    top_rim = np.flatnonzero((mesh.positions[:, 1] == 1.0)
                             & (np.linalg.norm(mesh.positions[:, [0, 2]], axis=1) > 0.5))
    up = np.all(mesh.normals[top_rim] == (0.0, 1.0, 0.0), axis=1)
    # each rim position has a side vertex (radial normal) and a cap vertex (up)
    assert up.sum() == 12 and (~up).sum() == 13
    np.testing.assert_allclose(mesh.normals[top_rim[~up], 1], 0.0)


def test_torus_knot_benchmark_size():
    mesh = build_primitive("torus_knot", segments=2000, tube_segments=26)
    assert len(mesh.faces) == 104_000
    assert signed_volume(mesh) > 0
    f = merged_faces(mesh)
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 2)


def test_torus_knot_normals_point_away_from_the_centre_line():
    r = 0.1
    mesh = build_primitive("torus_knot", tube_radius=r, segments=64, tube_segments=8)
    centre = mesh.positions - r * mesh.normals
    # the centre line is radius * (2 + cos qt) / 2 from the y axis, at height
    # radius * sin(qt) / 2: on the torus of major radius 1 and minor radius 1/2
    rho = np.linalg.norm(centre[:, [0, 2]], axis=1)
    np.testing.assert_allclose((rho - 1) ** 2 + centre[:, 1] ** 2, 0.25, atol=1e-12)
    assert rho.min() == pytest.approx(0.5) and rho.max() == pytest.approx(1.5)


def test_primitive_registry():
    assert {"cube", "sphere", "plane", "cylinder", "torus", "torus_knot"} <= set(PRIMITIVES)
    for kind, spec in PRIMITIVES.items():
        assert isinstance(spec, PrimitiveSpec) and spec.doc and spec.build.__doc__
        assert "u" in spec.build.__doc__ and "v" in spec.build.__doc__
        for key, param in spec.params.items():
            assert isinstance(param, Param)
            assert param.kind in ("float", "int", "vec3")
            values = param.default if param.kind == "vec3" else [param.default]
            for value in values:
                assert param.min is None or value >= param.min
                assert param.max is None or value <= param.max
        mesh = spec.build(**{k: p.default for k, p in spec.params.items()})
        check_contract(mesh)
    with pytest.raises(dataclasses.FrozenInstanceError):
        PRIMITIVES["cube"].params["size"].default = 3


@pytest.mark.parametrize(
    "kind, params, message",
    [
        ("sphere", {"segments": 2}, "segments: must be >= 3, got 2"),
        ("sphere", {"segments": 3.5}, "segments: must be a whole number, got 3.5"),
        ("sphere", {"radius": -1.0}, "radius: must be >= 0.0, got -1.0"),
        ("sphere", {"radius": True}, "radius: must be a number, got True"),
        ("sphere", {"radius": float("nan")}, "radius: must be finite, got nan"),
        ("sphere", {"radus": 1.0},
         "radus: unknown parameter of sphere; one of radius, segments, rings"),
        ("box", {"size": [1, 2]}, "size: must be a list of 3 numbers, got [1, 2]"),
        ("plane", {"subdivisions": 5000}, "subdivisions: must be <= 4096, got 5000"),
        ("teapot", {}, "unknown primitive 'teapot'; one of " + ", ".join(PRIMITIVES)),
    ],
)
def test_build_primitive_checks_parameters(kind, params, message):
    with pytest.raises(ValueError) as info:
        build_primitive(kind, **params)
    assert str(info.value) == message


def test_build_primitive_accepts_whole_floats_for_ints():
    assert len(build_primitive("sphere", segments=8.0, rings=4).faces) == 2 * 8 * 3


# --------------------------------------------------------------------------------------
# write_obj
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", sorted(PRIMITIVES))
def test_write_obj_round_trips(tmp_path, kind):
    source = build_primitive(kind)
    path = tmp_path / f"{kind}.obj"
    write_obj(source, path)
    mesh = load_obj(path)
    np.testing.assert_array_equal(mesh.positions, source.positions)
    np.testing.assert_array_equal(mesh.uvs, source.uvs)
    np.testing.assert_array_equal(mesh.faces, source.faces)
    np.testing.assert_allclose(mesh.normals, source.normals, atol=1e-15)


def test_write_obj_without_uvs(tmp_path):
    source = load_obj(DATA / "polygons.obj")
    path = tmp_path / "out.obj"
    write_obj(source, path)
    assert "vt" not in path.read_text()
    mesh = load_obj(path)
    assert mesh.uvs is None
    np.testing.assert_array_equal(corners(mesh), corners(source))
    np.testing.assert_allclose(mesh.normals, source.normals)


# --------------------------------------------------------------------------------------
# load_mesh: OBJ, and PLY / STL / glTF through trimesh
# --------------------------------------------------------------------------------------

#: An irregular fan around vertex 0 (so area- and angle-weighted normals differ), plus a
#: vertex (5) that no face uses.
FAN_FACES = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]])


def fan_positions():
    return np.random.default_rng(7).normal(size=(6, 3))


def ply_bytes(positions, faces, normals=None, uvs=None):
    """A binary PLY written by hand: double x y z, float nx ny nz, float s t."""
    fields = [("x", "<f8"), ("y", "<f8"), ("z", "<f8")]
    header = ["ply", "format binary_little_endian 1.0", f"element vertex {len(positions)}",
              "property double x", "property double y", "property double z"]
    if normals is not None:
        fields += [("nx", "<f4"), ("ny", "<f4"), ("nz", "<f4")]
        header += ["property float nx", "property float ny", "property float nz"]
    if uvs is not None:
        fields += [("s", "<f4"), ("t", "<f4")]
        header += ["property float s", "property float t"]
    header += [f"element face {len(faces)}", "property list uchar int vertex_indices",
               "end_header"]
    vertex = np.zeros(len(positions), dtype=fields)
    for column, axis in enumerate("xyz"):
        vertex[axis] = positions[:, column]
        if normals is not None:
            vertex["n" + axis] = normals[:, column]
    if uvs is not None:
        vertex["s"], vertex["t"] = uvs[:, 0], uvs[:, 1]
    face = np.zeros(len(faces), dtype=[("count", "u1"), ("index", "<i4", (3,))])
    face["count"], face["index"] = 3, faces
    return ("\n".join(header) + "\n").encode() + vertex.tobytes() + face.tobytes()


def load_mesh_error(path):
    with pytest.raises(MeshError) as info:
        load_mesh(path)
    message = str(info.value)
    assert "\n" not in message
    return message


def test_load_mesh_reads_obj_with_load_obj(tmp_path):
    expected = load_obj(DATA / "cube_hard.obj")
    for path in (DATA / "cube_hard.obj", write_file(tmp_path, "CUBE.OBJ",
                                              (DATA / "cube_hard.obj").read_bytes())):
        mesh = load_mesh(path)
        assert mesh.name == path.name
        for field in ("positions", "normals", "uvs", "faces"):
            np.testing.assert_array_equal(getattr(mesh, field), getattr(expected, field))


def test_load_mesh_ply_with_normals_keeps_them(tmp_path):
    positions = fan_positions()
    normals = np.random.default_rng(8).normal(size=(6, 3)).astype(np.float32)
    normals[3] = 0.0  # a zero-length file normal: smooth instead, as in OBJ
    uvs = np.random.default_rng(9).random((6, 2)).astype(np.float32)
    path = write_file(tmp_path, "n.PLY", ply_bytes(positions, FAN_FACES, normals, uvs))
    mesh = load_mesh(path)
    check_contract(mesh)
    assert mesh.name == "n.PLY"
    np.testing.assert_array_equal(mesh.positions, positions)
    np.testing.assert_array_equal(mesh.faces, FAN_FACES)
    # trimesh takes a PLY's UVs through the faces: the unused vertex 5 gets (0, 0)
    np.testing.assert_array_equal(mesh.uvs[:5], uvs[:5].astype(np.float64))
    np.testing.assert_array_equal(mesh.uvs[5], 0.0)
    given = [0, 1, 2, 4, 5]  # vertex 5 is unused, yet the file gives it a normal
    expected = smooth_normals(positions, FAN_FACES)
    expected[given] = unit(normals[given].astype(np.float64))
    np.testing.assert_allclose(mesh.normals, expected, atol=1e-12)
    assert_unit_normals(mesh)


def test_load_mesh_ply_without_normals_gets_smooth_ones(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    positions = fan_positions()
    path = write_file(tmp_path, "nn.ply", ply_bytes(positions, FAN_FACES))
    mesh = load_mesh(path)
    check_contract(mesh)
    np.testing.assert_array_equal(mesh.positions, positions)
    np.testing.assert_array_equal(mesh.faces, FAN_FACES)
    assert mesh.uvs is None
    np.testing.assert_array_equal(mesh.normals, smooth_normals(positions, FAN_FACES))
    # ours, not the angle-weighted ones trimesh would compute
    computed = trimesh.load(path, process=False).vertex_normals
    assert not np.allclose(mesh.normals[:5], computed[:5], atol=1e-3)
    # vertex 5 is unused: kept, with a zero normal (the renderer treats it as absent)
    np.testing.assert_array_equal(mesh.normals[5], 0.0)
    np.testing.assert_allclose(np.linalg.norm(mesh.normals[:5], axis=1), 1.0, atol=1e-12)


def test_load_mesh_ply_with_per_face_uvs_splits_seams_and_keeps_normals(tmp_path):
    """Faces with a texcoord list: vertices split at UV seams carry the file's normals."""
    path = write_file(tmp_path, "wedge.ply", HEADER.replace("vertex 3", "vertex 4").replace(
        "element face 1\nproperty list uchar int vertex_indices\n",
        "element face 2\nproperty list uchar int vertex_indices\n"
        "property list uchar float texcoord\n").format(
        "property float nx\nproperty float ny\nproperty float nz\n")
        + "0 0 0 0 0 2\n1 0 0 0 0 1\n1 1 0 0 1 0\n0 1 0 1 0 0\n"
        + "3 0 1 2 6 0 0 1 0 1 1\n3 0 2 3 6 0.5 0.5 0.75 0.75 0.25 1\n")
    mesh = load_mesh(path)
    check_contract(mesh)
    file_positions = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.0]])
    file_normals = np.array([[0, 0, 1], [0, 0, 1], [0, 1, 0], [1, 0, 0.0]])
    file_faces = np.array([[0, 1, 2], [0, 2, 3]])
    # corner by corner: the file's positions, normals and the face's own UVs
    np.testing.assert_array_equal(corners(mesh), file_positions[file_faces])
    np.testing.assert_array_equal(mesh.normals[mesh.faces], file_normals[file_faces])
    np.testing.assert_array_equal(mesh.uvs[mesh.faces], [
        [[0, 0], [1, 0], [1, 1]], [[0.5, 0.5], [0.75, 0.75], [0.25, 1]]])
    assert len(mesh.positions) == 6  # vertices 0 and 2 split at the seam


def test_load_mesh_stl_written_by_trimesh(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    positions = fan_positions()[:5].astype(np.float32).astype(np.float64)
    source = trimesh.Trimesh(positions, FAN_FACES, process=False)
    path = write_file(tmp_path, "fan.stl", trimesh.exchange.stl.export_stl(source))
    mesh = load_mesh(path)
    check_contract(mesh)
    assert mesh.uvs is None
    # STL stores each triangle's corners: three vertices per face, in file order
    np.testing.assert_array_equal(mesh.positions, positions[FAN_FACES].reshape(-1, 3))
    np.testing.assert_array_equal(mesh.faces, np.arange(12).reshape(4, 3))
    assert_unit_normals(mesh)
    # smooth across triangles: every copy of a position gets that position's normal
    np.testing.assert_allclose(
        mesh.normals, smooth_normals(positions, FAN_FACES)[FAN_FACES.ravel()], atol=1e-12)


def test_load_mesh_glb_scene_concatenated_in_scene_order(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    triangle = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    textured = trimesh.Trimesh(triangle, [[0, 1, 2]], process=False,
                               visual=trimesh.visual.TextureVisuals(uv=triangle[:, :2]))
    plain = trimesh.Trimesh(triangle + 5.0, [[0, 1, 2]], process=False)
    # file normals that are not the face's normal (0, 0, 1), so smooth ones would show
    with_normals = trimesh.Trimesh(2.0 * triangle, [[0, 1, 2]], process=False,
                                   vertex_normals=[[0.0, 0.6, 0.8]] * 3)
    shift, mirror, turn = np.eye(4), np.diag([-1.0, 1.0, 1.0, 1.0]), np.eye(4)
    shift[:3, 3] = (10.0, 0.0, 0.0)
    turn[1:3, 1:3] = [[0.0, -1.0], [1.0, 0.0]]  # about x: (x, y, z) -> (x, -z, y)
    scene = trimesh.Scene()
    for name, geometry, transform in [("with_normals", with_normals, turn),
                                      ("textured", textured, shift),
                                      ("plain", plain, mirror)]:
        scene.add_geometry(geometry, geom_name=name, node_name=name, transform=transform)
    path = tmp_path / "parts.glb"
    scene.export(path)

    mesh = load_mesh(path)
    check_contract(mesh)
    reference = trimesh.load(path, process=False)
    order = [reference.graph[node][1] for node in reference.graph.nodes_geometry]
    baked = reference.dump()  # trimesh's own baking of the transforms, in scene order
    assert [part.metadata["name"] for part in baked] == order
    np.testing.assert_array_equal(mesh.positions,
                                  np.concatenate([part.vertices for part in baked]))
    np.testing.assert_array_equal(
        mesh.faces, np.concatenate([part.faces + 3 * i for i, part in enumerate(baked)]))
    assert_unit_normals(mesh)
    at = {name: slice(3 * i, 3 * i + 3) for i, name in enumerate(order)}
    # the file's normals, turned with their geometry
    np.testing.assert_allclose(mesh.normals[at["with_normals"]], [[0.0, -0.8, 0.6]] * 3,
                               atol=1e-7)
    # the mirrored triangle keeps facing +z: trimesh reverses its winding
    np.testing.assert_allclose(mesh.normals[at["plain"]], [[0.0, 0.0, 1.0]] * 3)
    np.testing.assert_allclose(mesh.uvs[at["textured"]], triangle[:, :2], atol=1e-7)
    np.testing.assert_array_equal(mesh.uvs[at["plain"]], 0.0)
    np.testing.assert_array_equal(mesh.uvs[at["with_normals"]], 0.0)


HEADER = ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
          "property float z\n{}element face 1\nproperty list uchar int vertex_indices\n"
          "end_header\n")


@pytest.mark.parametrize(
    "name, text, message",
    [
        ("x.xyz", "0 0 0\n",
         "unknown mesh format '.xyz' (known: .obj, .ply, .stl, .off, .glb, .gltf)"),
        ("x", "", "unknown mesh format: no file extension "
                  "(known: .obj, .ply, .stl, .off, .glb, .gltf)"),
        ("x.ply", HEADER.format("") + "0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n",
         "vertex 2 is not finite"),
        ("x.ply", HEADER.format("property float nx\nproperty float ny\nproperty float nz\n")
         + "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 inf 1\n3 0 1 2\n",
         "normal 3 is not finite"),
        ("x.ply", HEADER.format("") + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
         "face 1: vertex index 7 is out of range (the file has 3 vertices)"),
        ("x.ply", HEADER.replace("element face 1\nproperty list uchar int vertex_indices\n",
                                 "").format("") + "0 0 0\n1 0 0\n0 1 0\n",
         "no faces"),
        ("x.stl", "solid x\nendsolid x\n", "no faces"),
    ],
)
def test_load_mesh_errors(tmp_path, name, text, message):
    assert load_mesh_error(write_file(tmp_path, name, text)) == f"{name}: {message}"


@pytest.mark.parametrize("name, data", [
    ("x.ply", b"hello\n"),
    ("x.off", b"OFF\n3 1\n0 0 0\n"),
    ("x.glb", b"glTF junk"),
    ("x.ply", ply_bytes(fan_positions(), FAN_FACES)[:-30]),
])
def test_load_mesh_error_from_trimesh_is_one_line(tmp_path, name, data):
    """trimesh's own message (or, truncated files, whatever it makes of them)."""
    message = load_mesh_error(write_file(tmp_path, name, data))
    assert message.startswith(f"{name}: cannot read {Path(name).suffix} file: ") or (
        message == f"{name}: no faces")


def test_load_mesh_error_unreadable_files(tmp_path):
    assert load_mesh_error(tmp_path / "missing.ply") == (
        "missing.ply: cannot read: No such file or directory")
    (tmp_path / "folder.stl").mkdir()
    assert load_mesh_error(tmp_path / "folder.stl").startswith("folder.stl: cannot read: ")


def test_load_mesh_without_trimesh_says_so(tmp_path, monkeypatch):
    import renderer.meshes

    monkeypatch.setattr(renderer.meshes, "_trimesh_formats", lambda: ())
    path = write_file(tmp_path, "x.ply", ply_bytes(fan_positions(), FAN_FACES))
    assert load_mesh_error(path) == (
        "x.ply: reading .ply files needs trimesh (not installed)")
    assert load_mesh_error(tmp_path / "x.xyz") == (
        "x.xyz: unknown mesh format '.xyz' (known: .obj)")


def test_scene_mesh_goes_through_load_mesh(tmp_path):
    from renderer.errors import SceneError
    from renderer.scene import scene_from_dict

    write_file(tmp_path, "fan.ply", ply_bytes(fan_positions(), FAN_FACES))
    scene = scene_from_dict({"objects": [{"mesh": "fan.ply"}]}, source="s.yaml",
                            base_dir=tmp_path)
    np.testing.assert_array_equal(scene.objects[0].mesh.positions, fan_positions())
    write_file(tmp_path, "points.xyz", "0 0 0\n")
    with pytest.raises(SceneError) as info:
        scene_from_dict({"objects": [{"mesh": "points.xyz"}]}, source="s.yaml",
                        base_dir=tmp_path)
    assert str(info.value).startswith(
        "s.yaml: objects[0].mesh: points.xyz: unknown mesh format '.xyz' (known: .obj, ")
