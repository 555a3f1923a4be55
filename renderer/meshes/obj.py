"""Wavefront OBJ: ``load_obj`` (the project's own vectorised parser) and ``write_obj``.

``load_obj`` reads OBJ with this module's own vectorised numpy parser, used for **all**
files. The design card names trimesh as the OBJ library, and trimesh 5.x was tried
first, but it gets several things wrong that a renderer depends on (each is covered by
a fixture in ``tests/data/meshes/`` and a test in ``tests/test_meshes.py``):

- ``trimesh.load(path, force='mesh')`` drops the file's ``vn`` (it recomputes normals),
  even for a single-part file and with ``process=False``.
- Relative (negative) indices are resolved against the end of the whole file, not
  against the vertices declared so far (trimesh issue #2364): ``v v v; f -3 -2 -1;
  v v v; f -3 -2 -1`` gives the second triangle twice.
- ``maintain_order=True`` (the option meant to keep the file's order) does not unmerge
  corners: a vertex used with two ``vt`` or two ``vn`` keeps only one of them, so UV
  seams and hard edges are lost.
- Files with several ``usemtl`` come back as a Scene split by material, the last
  material first, so face order is lost (``visibility: painter`` keeps file order on
  ties); files mixing polygon sizes take a per-line Python fallback, slow on large
  files; a 1M-triangle file takes trimesh about 1.6 times as long as this parser.
- Errors cannot name the line (a NaN vertex, an index out of range).

Every one of these needs the file's own face/vertex structure, so fixing them around
trimesh would mean parsing the file anyway. trimesh is therefore not used for OBJ and
not imported here at all (this module imports numpy only); ``renderer.meshes.load_mesh``
still hands it the other formats (PLY, STL, OFF, glTF), none of which has OBJ's
separate v/vt/vn indices or relative indices. The tests use trimesh as an independent
reference on the real-world models, where it is right.

The parser classifies lines with numpy, gathers the ``v``/``vt``/``vn``/``f`` lines of
each kind into one byte string and converts each with one ``np.fromstring`` call;
face corners (``v``, ``v/vt``, ``v//vn``, ``v/vt/vn``, mixed freely) are split by
vectorised byte scans. Python loops run only over runs of consecutive lines of one
kind (a handful in usual files), over numbers written with a leading zero, and to
report an error; never per line or per face otherwise. Details:

- Per-corner vertices are the distinct (v, vt, vn) index triples used by the faces,
  ordered by (v, vt, vn); unreferenced ``v`` lines are dropped. Faces keep file order.
- Polygons are triangulated as fans around their first corner (right for convex ones).
- Negative indices count back from the last element declared before the face line;
  positive indices may refer to any element of the file.
- ``vn`` values are normalised. Corners without ``vn`` (or with a zero-length one) get
  smooth area-weighted normals shared by all vertices at one position, across UV seams
  (``smooth_normals``).
- ``vt`` with one to three values keeps u and v (v = 0 when absent); ``v`` lines may
  carry extra values (w, colours), which are ignored. When some corners have ``vt`` and
  others do not, the latter get uv (0, 0); with no ``vt`` at all ``uvs`` is None.
- ``mtllib``, ``usemtl``, ``s``, ``o``, ``g``, ``l``, ``p`` and every other statement are
  ignored; materials come from the scene. ``o``/``g`` groups all go into the one Mesh.
- ``#`` comments, ``\\`` line continuations, CRLF line ends, a UTF-8 byte-order mark and
  leading white space are accepted.
- Errors are ``MeshError`` with one line naming the file and, where there is one, the
  line: ``empty.obj: no faces``, ``bad.obj: line 7: vertex 3 is not finite``.

``write_obj`` writes a Mesh as OBJ that ``load_obj`` reads back exactly (same vertices
in the same order, float64 round-tripped).
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..errors import MeshError
from . import Mesh, _unitize, smooth_normals

# --------------------------------------------------------------------------------------
# OBJ reading
# --------------------------------------------------------------------------------------

#: Bytes up to and including the space (control characters, tab, CR, LF, space) are
#: white space.
_SPACE = 32
_WHITE = bytes(range(_SPACE + 1))
#: Everything a face line may hold once its keyword is blanked out.
_FACE_ALLOWED = _WHITE + b"0123456789/+-"
#: Everything a v / vt / vn line may hold (numbers, nan, inf, infinity).
_FLOAT_ALLOWED = _WHITE + b"0123456789.+-eEnNaAiIfFtTyY"
_COMMENT = re.compile(rb"#[^\n]*")
_CONTINUATION = re.compile(rb"\\\r?\n")

_V, _VT, _VN, _F = 1, 2, 3, 4
#: (singular, plural) names of the indexed elements, for messages.
_NOUNS = {
    _V: ("vertex", "vertices"),
    _VT: ("texture coordinate", "texture coordinates"),
    _VN: ("normal", "normals"),
}


def _is_digit(codes):
    return (codes >= ord("0")) & (codes <= ord("9"))


def _is_sign(codes):
    return (codes == ord("+")) | (codes == ord("-"))


def _first_disallowed(text, allowed):
    """Offset of the first byte of ``text`` not in ``allowed`` (error path only)."""
    table = np.ones(256, dtype=bool)
    table[np.frombuffer(allowed, dtype=np.uint8)] = False
    return int(np.argmax(table[np.frombuffer(text, dtype=np.uint8)]))


class _ObjText:
    """The raw bytes of one OBJ file, split into classified logical lines.

    Parameters
    ----------
    data : bytes
        The file's contents.
    label : str
        The name that messages start with.

    Attributes
    ----------
    starts, ends : (L,) int64
        Byte range of each logical line (leading white space skipped, newline
        excluded).
    lines : dict[int, (n,) int64]
        For each kind (``_V``, ``_VT``, ``_VN``, ``_F``) the indices of its lines.
    """

    def __init__(self, data, label):
        self.label = label
        self.original = data
        if data.startswith(b"\xef\xbb\xbf"):
            data = b"   " + data[3:]
        if b"\\" in data:
            # Same-length replacement keeps byte offsets, hence line numbers, valid.
            data = _CONTINUATION.sub(lambda m: b" " * len(m.group()), data)
        self.data = data
        size = len(data)
        buf = np.frombuffer(data + b"   ", dtype=np.uint8)
        newlines = np.flatnonzero(buf[:size] == 10)
        starts = np.concatenate(([0], newlines + 1))
        ends = np.concatenate((newlines, [size]))
        if data.endswith(b"\n"):
            starts, ends = starts[:-1], ends[:-1]
        # Skip leading blanks: one vectorised step per column of indentation.
        starts = starts.copy()
        head = buf[starts]
        indented = np.flatnonzero(((head == 32) | (head == 9)) & (starts < ends))
        while len(indented):
            starts[indented] += 1
            head = buf[starts[indented]]
            more = ((head == 32) | (head == 9)) & (starts[indented] < ends[indented])
            indented = indented[more]
        self.starts, self.ends = starts, ends
        # A keyword at the very end of the file reads into the padding, which is white
        # space, so "v" as the last line is a vertex line without values.
        b0, b1, b2 = buf[starts], buf[starts + 1], buf[starts + 2]
        after1, after2 = b1 <= _SPACE, b2 <= _SPACE
        is_v = b0 == ord("v")
        kind = np.zeros(len(starts), dtype=np.int8)
        kind[is_v & after1] = _V
        kind[is_v & (b1 == ord("t")) & after2] = _VT
        kind[is_v & (b1 == ord("n")) & after2] = _VN
        kind[(b0 == ord("f")) & after1] = _F
        self.lines = {k: np.flatnonzero(kind == k) for k in (_V, _VT, _VN, _F)}

    def fail(self, line, message):
        """Raise ``MeshError`` naming the file and a logical line.

        Parameters
        ----------
        line : int or None
            Logical line index (0-based), or None for a message without a line.
        message : str
        """
        if line is None:
            raise MeshError(f"{self.label}: {message}")
        number = self.original.count(b"\n", 0, int(self.starts[line])) + 1
        raise MeshError(f"{self.label}: line {number}: {message}")

    def line_text(self, line, limit=60):
        """The stripped text of a logical line, shortened for a message."""
        text = self.data[self.starts[line] : self.ends[line]].strip()
        text = text.decode("utf-8", "replace")
        return text if len(text) <= limit else text[: limit - 3] + "..."

    def chunk(self, kind, keyword):
        """All lines of one kind joined by newlines, keyword and comments blanked.

        Parameters
        ----------
        kind : int
            One of the line kinds.
        keyword : bytes
            The statement keyword (``b"v"``, ``b"vt"``, ...).

        Returns
        -------
        bytes
            Line k is the k-th line of that kind in file order. Every line keeps at
            least one byte (the blanked keyword), and the first byte is white space.
        """
        lines = self.lines[kind]
        breaks = np.flatnonzero(np.diff(lines) != 1)
        first = lines[np.concatenate(([0], breaks + 1))]
        last = lines[np.concatenate((breaks, [len(lines) - 1]))]
        data, starts, ends = self.data, self.starts, self.ends
        text = b"\n".join(data[starts[a] : ends[b]] for a, b in zip(first, last))
        if b"#" in text:
            text = _COMMENT.sub(b"", text)
        return text.replace(keyword, b" " * len(keyword))


class _Chunk:
    """A chunk's bytes with its line starts and token starts.

    Parameters
    ----------
    text : bytes
        Newline-separated lines, none empty.
    """

    def __init__(self, text):
        self.text = text
        self.buf = np.frombuffer(text, dtype=np.uint8)
        self.line_starts = np.concatenate(([0], np.flatnonzero(self.buf == 10) + 1))
        white = self.buf <= _SPACE
        begins = ~white
        begins[1:] &= white[:-1]
        #: (N,) bool: the byte starts a white-space separated token.
        self.begins = begins
        bounds = np.append(self.line_starts, len(text))
        #: (lines,) int64: tokens on each line.
        self.per_line = np.diff(np.searchsorted(np.flatnonzero(begins), bounds))

    def line_of(self, offset):
        """Index of the chunk line holding byte ``offset``."""
        return int(np.searchsorted(self.line_starts, offset, side="right") - 1)


def _parse_numbers(obj, kind, keyword, least, most, keep):
    """Parse the float rows of one vertex-like kind (``v``, ``vt`` or ``vn``).

    Parameters
    ----------
    obj : _ObjText
    kind : int
    keyword : bytes
    least, most : int
        Allowed number of values on a line.
    keep : int
        Values kept per line (the rest, such as w or vertex colours, are ignored).

    Returns
    -------
    (N, keep) float64
        One row per line of that kind; values past a line's own count are 0.

    Raises
    ------
    MeshError
        A line with a wrong number of values, one that is not a number, or a kept
        value that is not finite.
    """
    lines = obj.lines[kind]
    if len(lines) == 0:
        return np.zeros((0, keep))
    singular = _NOUNS[kind][0]
    chunk = _Chunk(obj.chunk(kind, keyword))
    text, buf = chunk.text, chunk.buf

    def unreadable(offset):
        line = lines[chunk.line_of(offset)]
        obj.fail(line, f"cannot read {singular} '{obj.line_text(line)}'")

    if text.translate(None, _FLOAT_ALLOWED):
        unreadable(_first_disallowed(text, _FLOAT_ALLOWED))
    if b"-" in text or b"+" in text:
        # numpy reads a lone sign as 0; a sign must start a number.
        signs = np.flatnonzero(_is_sign(buf))
        after = np.frombuffer(text + b" ", dtype=np.uint8)[signs + 1]
        lead = _is_digit(after) | np.isin(after, np.frombuffer(b".nNiI", np.uint8))
        if not lead.all():
            unreadable(int(signs[np.argmin(lead)]))
    per_line = chunk.per_line
    wrong = (per_line < least) | (per_line > most)
    if wrong.any():
        j = int(np.argmax(wrong))
        need = f"{least}" if least == most else f"{least} to {most}"
        obj.fail(lines[j], f"{singular} needs {need} values, got {int(per_line[j])}")
    try:
        values = np.fromstring(text, dtype=np.float64, sep=" ")
    except ValueError:
        values = None
    if values is None or len(values) != per_line.sum():
        # Only for a broken file: name the first line numpy cannot read.
        bounds = np.append(chunk.line_starts, len(text))
        for j in range(len(lines)):
            body = text[bounds[j] : bounds[j + 1]]
            try:
                ok = len(np.fromstring(body, dtype=np.float64, sep=" ")) == per_line[j]
            except ValueError:
                ok = False
            if not ok:
                unreadable(int(chunk.line_starts[j]))
        unreadable(0)
    rows = np.zeros((len(lines), keep))
    if np.all(per_line == per_line[0]):
        count = int(per_line[0])
        rows[:, : min(count, keep)] = values.reshape(-1, count)[:, :keep]
    else:
        first = np.concatenate(([0], np.cumsum(per_line)[:-1]))
        for column in range(keep):
            has = per_line > column
            rows[has, column] = values[first[has] + column]
    finite = np.isfinite(rows).all(axis=1)
    if not finite.all():
        j = int(np.argmin(finite))
        obj.fail(lines[j], f"{singular} {j + 1} is not finite")
    return rows


def _parse_faces(obj):
    """Parse every ``f`` line into per-corner raw indices.

    Corners are ``v``, ``v/vt``, ``v//vn`` or ``v/vt/vn`` (signed), mixed freely.

    Parameters
    ----------
    obj : _ObjText

    Returns
    -------
    raw : (C, 3) int64
        Raw file indices (v, vt, vn) of each corner, in file order; 0 where the corner
        has no vt or no vn.
    per_face : (F,) int64
        Number of corners of each face line (>= 3).

    Raises
    ------
    MeshError
        A face line that is not made of such corners, has fewer than 3 of them, or
        uses index 0.
    """
    lines = obj.lines[_F]
    text = obj.chunk(_F, b"f")
    chunk = _Chunk(text)

    def unreadable(offset):
        line = lines[chunk.line_of(offset)]
        obj.fail(line, f"cannot read face '{obj.line_text(line)}'")

    if text.translate(None, _FACE_ALLOWED):
        unreadable(_first_disallowed(text, _FACE_ALLOWED))
    buf, size = chunk.buf, len(text)
    # buf[0] is the blanked keyword, so offset - 1 is never negative below.
    zeros = np.flatnonzero(buf == ord("0"))
    zeros = zeros[~_is_digit(buf[zeros - 1])]
    for offset in zeros:  # numbers that start with "0": rare, and 0 is invalid
        end = int(offset)
        while end < size and text[end] in b"0123456789":
            end += 1
        if int(text[offset:end]) == 0:
            line = lines[chunk.line_of(offset)]
            obj.fail(line, "index 0 is not valid (OBJ indices start at 1)")
    if b"-" in text or b"+" in text:
        signs = np.flatnonzero(_is_sign(buf))
        after = buf[np.minimum(signs + 1, size - 1)]
        before = buf[signs - 1]
        ok = (signs + 1 < size) & _is_digit(after)
        ok &= (before <= _SPACE) | (before == ord("/"))
        if not ok.all():
            unreadable(int(signs[np.argmin(ok)]))
    per_face = chunk.per_line
    short = per_face < 3
    if short.any():
        j = int(np.argmax(short))
        obj.fail(lines[j], f"face needs at least 3 vertices, got {int(per_face[j])}")
    if b"/" not in text:
        values = _read_ints(text)
        if values is None or len(values) != per_face.sum():
            unreadable(0)
        raw = np.zeros((len(values), 3), dtype=np.int64)
        raw[:, 0] = values
        return raw, per_face
    if b"//" in text:
        # "v//vn": an empty vt slot reads as 0 ("0" itself was ruled out above).
        text = text.replace(b"//", b"/0/")
        chunk = _Chunk(text)
        buf, size = chunk.buf, len(text)
    slash = buf == ord("/")
    slashes = np.flatnonzero(slash)
    after = buf[np.minimum(slashes + 1, size - 1)]
    ok = (slashes + 1 < size) & _is_digit(buf[slashes - 1])
    ok &= _is_digit(after) | _is_sign(after)
    if not ok.all():
        unreadable(int(slashes[np.argmin(ok)]))
    # Every corner start and every slash starts one number, in byte order.
    events = np.flatnonzero(chunk.begins | slash)
    opens = ~slash[events]
    count = int(per_face.sum())
    width = len(events) // count
    # All corners alike (the usual case): every width-th number opens a corner.
    uniform = width * count == len(events) and width <= 3 and opens[::width].all()
    if not uniform:
        corner = np.cumsum(opens) - 1
        slot = np.arange(len(events)) - np.flatnonzero(opens)[corner]
        if slot.max() > 2:
            unreadable(int(events[np.argmax(slot > 2)]))
    values = _read_ints(text.replace(b"/", b" "))
    if values is None or len(values) != len(events):
        unreadable(0)
    raw = np.zeros((count, 3), dtype=np.int64)
    if uniform:
        raw[:, :width] = values.reshape(count, width)
    else:
        raw[corner, slot] = values
    return raw, per_face


def _read_ints(text):
    """White-space separated integers, or None when numpy cannot read them all."""
    try:
        return np.fromstring(text, dtype=np.int64, sep=" ")
    except ValueError:
        return None


def _resolve(obj, kind, raw, per_face, total):
    """Turn raw OBJ indices of one kind into 0-based ones, checking their range.

    Parameters
    ----------
    obj : _ObjText
    kind : int
        ``_V``, ``_VT`` or ``_VN``.
    raw : (C,) int64
        Raw file indices of the corners; 0 means absent.
    per_face : (F,) int64
        Corners of each face line (corners are stored face after face).
    total : int
        Number of elements of that kind in the file.

    Returns
    -------
    (C,) int64
        0-based indices, -1 where absent.

    Raises
    ------
    MeshError
        An index out of range, naming the face line.
    """
    index = raw - 1
    negative = raw < 0
    before = None
    if negative.any():
        # Relative indices count back from the last element declared so far.
        before = np.repeat(np.searchsorted(obj.lines[kind], obj.lines[_F]), per_face)
        index = np.where(negative, before + raw, index)
    index[raw == 0] = -1
    wrong = (raw != 0) & ((index < 0) | (index >= total))
    if wrong.any():
        c = int(np.argmax(wrong))
        line = obj.lines[_F][np.searchsorted(np.cumsum(per_face), c, side="right")]
        singular, plural = _NOUNS[kind]

        def counted(n):
            return f"{n} {singular if n == 1 else plural}"

        if raw[c] > 0:
            where = f"the file has {counted(total)}"
        else:
            where = f"{counted(int(before[c]))} before this line"
        obj.fail(line, f"{singular} index {int(raw[c])} is out of range ({where})")
    return index


def _fan(per_face):
    """Fan triangulation of polygons stored corner after corner.

    Parameters
    ----------
    per_face : (F,) int64
        Corners of each polygon (>= 3), stored consecutively.

    Returns
    -------
    (T, 3) int64
        Corner indices of the triangles (first, k, k + 1), polygon after polygon;
        T = sum(per_face - 2).
    """
    if np.all(per_face == 3):
        return np.arange(3 * len(per_face)).reshape(-1, 3)
    first = np.concatenate(([0], np.cumsum(per_face)[:-1]))
    triangles = per_face - 2
    owner = np.repeat(np.arange(len(per_face)), triangles)
    tri_first = np.concatenate(([0], np.cumsum(triangles)[:-1]))
    k = np.arange(int(triangles.sum())) - tri_first[owner] + 1
    base = first[owner]
    return np.stack((base, base + k, base + k + 1), axis=1)


def _parse_obj(data, label):
    """Build a Mesh from the bytes of an OBJ file.

    Parameters
    ----------
    data : bytes
    label : str
        Name for the Mesh and for messages.

    Returns
    -------
    Mesh
    """
    obj = _ObjText(data, label)
    if len(obj.lines[_F]) == 0:
        obj.fail(None, "no faces")
    positions = _parse_numbers(obj, _V, b"v", 3, 7, keep=3)  # x y z [w] [r g b]
    texcoords = _parse_numbers(obj, _VT, b"vt", 1, 3, keep=2)  # u [v] [w]
    normals = _parse_numbers(obj, _VN, b"vn", 3, 3, keep=3)
    raw, per_face = _parse_faces(obj)
    vi = _resolve(obj, _V, raw[:, 0], per_face, len(positions))
    ti = _resolve(obj, _VT, raw[:, 1], per_face, len(texcoords))
    ni = _resolve(obj, _VN, raw[:, 2], per_face, len(normals))

    # One vertex per distinct (v, vt, vn) triple, ordered by the triple.
    nt, nn = len(texcoords) + 1, len(normals) + 1
    if len(positions) * nt * nn < 2**62:
        key = (vi * nt + (ti + 1)) * nn + (ni + 1)
        _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    else:
        triples = np.stack((vi, ti, ni), axis=1)
        _, first, inverse = np.unique(
            triples, axis=0, return_index=True, return_inverse=True
        )
    inverse = inverse.reshape(-1)
    if len(first) >= 2**31:
        obj.fail(None, f"too many vertices ({len(first)})")
    faces = inverse[_fan(per_face)].astype(np.int32)
    vi, ti, ni = vi[first], ti[first], ni[first]

    mesh_positions = positions[vi]
    uvs = None
    if (ti >= 0).any():
        uvs = np.where((ti >= 0)[:, None], texcoords[np.maximum(ti, 0)], 0.0)
    mesh_normals = np.zeros((len(vi), 3))
    has = ni >= 0
    mesh_normals[has] = _unitize(normals[ni[has]])
    missing = ~mesh_normals.any(axis=1)
    if missing.any():
        mesh_normals[missing] = smooth_normals(mesh_positions, faces)[missing]
    return Mesh(
        positions=mesh_positions,
        normals=mesh_normals,
        uvs=uvs,
        faces=faces,
        name=label,
    )


def load_obj(path, *, name=None):
    """Load a Wavefront OBJ file as one per-corner indexed triangle mesh.

    Parameters
    ----------
    path : str or os.PathLike
        The OBJ file.
    name : str, optional
        How messages and ``Mesh.name`` call the file; default: its file name.

    Returns
    -------
    Mesh
        positions (V, 3) float64, normals (V, 3) float64 unit, uvs (V, 2) float64 or
        None, faces (F, 3) int32 counter-clockwise, in file order (polygons fanned).

    Raises
    ------
    MeshError
        One line naming the file and, where there is one, the line: the file cannot
        be read, has no faces, has a value that is not a number or not finite, a
        face index that is 0 or out of range, or a face with fewer than 3 corners.
    """
    path = Path(path)
    label = path.name if name is None else str(name)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise MeshError(f"{label}: cannot read: {exc.strerror or exc}") from None
    return _parse_obj(data, label)


# --------------------------------------------------------------------------------------
# OBJ writing
# --------------------------------------------------------------------------------------


def write_obj(mesh, path):
    """Write a Mesh as a Wavefront OBJ file that ``load_obj`` reads back exactly.

    Every vertex becomes one ``v``, one ``vn`` and (with UVs) one ``vt`` line, and every
    face a ``f v/vt/vn`` (or ``v//vn``) line with the same index three times, so the
    loaded Mesh has the same vertices in the same order. Numbers are written with 17
    significant digits, which round-trip float64 exactly.

    Parameters
    ----------
    mesh : Mesh
        positions (V, 3), normals (V, 3), uvs (V, 2) or None, faces (F, 3).
    path : str or os.PathLike
        The file to write (overwritten).
    """
    positions = np.asarray(mesh.positions, dtype=np.float64).reshape(-1, 3)
    normals = np.asarray(mesh.normals, dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3) + 1
    parts = []
    if mesh.name:
        parts.append(f"# {mesh.name}: {len(positions)} vertices, {len(faces)} faces\n")
    # One %-format over all rows: C speed, no Python loop per row.
    parts.append(("v %.17g %.17g %.17g\n" * len(positions)) % tuple(positions.ravel()))
    if mesh.uvs is not None:
        uvs = np.asarray(mesh.uvs, dtype=np.float64).reshape(-1, 2)
        parts.append(("vt %.17g %.17g\n" * len(uvs)) % tuple(uvs.ravel()))
        corner = "%d/%d/%d"
        indices = np.repeat(faces, 3, axis=1)
    else:
        corner = "%d//%d"
        indices = np.repeat(faces, 2, axis=1)
    parts.append(("vn %.17g %.17g %.17g\n" * len(normals)) % tuple(normals.ravel()))
    line = f"f {corner} {corner} {corner}\n"
    parts.append((line * len(faces)) % tuple(indices.ravel().tolist()))
    Path(path).write_text("".join(parts), encoding="ascii")

