"""The stability cases' shared ground: :class:`Result`, and the references computed
independently of the renderer's own arithmetic.

- coverage: :func:`reference_cover` (the top-left rule in float64, exact on a 1/256 grid)
  and :func:`exact_cover` (the same in exact integer arithmetic for any float64
  coordinates);
- the raster kernel run directly: :func:`kernel_draw`, :func:`drawn_alone`,
  :func:`draw_counts`;
- the pipeline observed: :func:`capture` and :func:`render_buffers` (the float colour
  buffer and the window-space triangles), scene and file helpers, and :func:`raycast`
  (per-pixel ray casting of unlit triangles).
"""
import contextlib
import math
import pathlib
import tempfile
import threading
import types
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ... import pipeline, shading, shadows, textures, transforms, variants
from ...raster import bands, resolve, scanline
from ...scene import scene_from_dict
from ...tolerances import BAND_ROWS


@dataclass(frozen=True)
class Result:
    """One case's verdict: ``figure`` is the measured number(s) behind ``passed``;
    ``details`` are extra lines (a figure's table, the first failing inputs)."""

    name: str
    property: str
    figure: str
    passed: bool
    details: tuple = ()


def _result(name, prop, figure, passed, details=()):
    return Result(name, prop, figure, bool(passed), tuple(str(d) for d in details))


# ----------------------------------------------------------------------------- coverage


def _edges(tri):
    return ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0]))


def _top_left(ax, ay, bx, by, s):
    """Edge a -> b of a triangle of orientation s (sign of the doubled area) is a left
    edge (interior at larger x, y down) or a flat top edge (interior below it)."""
    return s * (ay - by) > 0 or (ay == by and s * (bx - ax) > 0)


def reference_cover(tri, width, height, closed=False):
    """Pixel centres inside ``tri`` (3 x 2 window coordinates) under the top-left rule,
    in float64 over the whole image: exact when the coordinates lie on a 1/256 grid and
    are below 2**12 in magnitude. ``closed``: every centre on an edge counts."""
    (x0, y0), (x1, y1), (x2, y2) = np.asarray(tri, dtype=np.float64)
    area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    if area == 0:
        return np.zeros((height, width), bool)
    s = 1.0 if area > 0 else -1.0
    px, py = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    inside = np.ones((height, width), bool)
    for (ax, ay), (bx, by) in _edges(((x0, y0), (x1, y1), (x2, y2))):
        e = s * ((bx - ax) * (py - ay) - (by - ay) * (px - ax))
        inside &= (e > 0) | ((e == 0) & (closed or _top_left(ax, ay, bx, by, s)))
    return inside


def _pow2_exponent(values):
    """The smallest k >= 1 with every value times 2**k an integer (values are float64)."""
    k = 1
    for v in values:
        k = max(k, Fraction(float(v)).denominator.bit_length() - 1)
    return k


def _scaled_int(v, k):
    f = Fraction(float(v))
    return f.numerator * (1 << k) // f.denominator


def _candidates(tri, width, height):
    """Pixels whose centres may lie in the closed triangle: a float64 prefilter with a
    margin far above its rounding (the exact test decides)."""
    tri = np.asarray(tri, dtype=np.float64)
    lo = np.floor(tri.min(axis=0) - 1.0)
    hi = np.ceil(tri.max(axis=0) + 1.0)
    i0, i1 = int(max(lo[0], 0)), int(min(hi[0], width))
    j0, j1 = int(max(lo[1], 0)), int(min(hi[1], height))
    out = np.zeros((height, width), bool)
    if i0 >= i1 or j0 >= j1:
        return out
    px, py = np.meshgrid(np.arange(i0, i1) + 0.5, np.arange(j0, j1) + 0.5)
    (x0, y0), (x1, y1), (x2, y2) = tri
    area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    box = np.ones(px.shape, bool)
    if area != 0:
        s = 1.0 if area > 0 else -1.0
        reach = float(np.abs(tri).max()) + width + height
        margin = 1e-6 + 1e-13 * reach
        for (ax, ay), (bx, by) in _edges(tri):
            length = math.hypot(bx - ax, by - ay)
            e = s * ((bx - ax) * (py - ay) - (by - ay) * (px - ax))
            box &= e >= -margin * max(length, 1e-300)
    out[j0:j1, i0:i1] = box
    return out


def exact_cover(tri, width, height, closed=False):
    """:func:`reference_cover` in exact integer arithmetic, for any finite float64
    coordinates: coordinates and pixel centres are scaled by 2**k to integers and the
    edge functions evaluated as Python integers."""
    tri = np.asarray(tri, dtype=np.float64)
    out = np.zeros((height, width), bool)
    rows, cols = np.nonzero(_candidates(tri, width, height))
    if len(rows) == 0:
        return out
    k = _pow2_exponent(tri.ravel())
    pts = [(_scaled_int(x, k), _scaled_int(y, k)) for x, y in tri]
    (x0, y0), (x1, y1), (x2, y2) = pts
    area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    if area == 0:
        return out
    s = 1 if area > 0 else -1
    half = 1 << (k - 1)
    px = np.array([(2 * int(c) + 1) * half for c in cols], dtype=object)
    py = np.array([(2 * int(r) + 1) * half for r in rows], dtype=object)
    inside = np.ones(len(rows), bool)
    for (ax, ay), (bx, by) in _edges(pts):
        e = s * ((bx - ax) * (py - ay) - (by - ay) * (px - ax))
        positive = (e > 0).astype(bool)
        zero = (e == 0).astype(bool)
        inside &= positive | (zero & (closed or _top_left(ax, ay, bx, by, s)))
    out[rows[inside], cols[inside]] = True
    return out


# ----------------------------------------------------------------------------- kernel


def _all_bands(n_tris, height):
    nb = (height + BAND_ROWS - 1) // BAND_ROWS
    start = np.arange(nb + 1, dtype=np.int64) * n_tris
    return start, np.tile(np.arange(n_tris, dtype=np.int32), nb)


def _kernel_arguments(kernel, values):
    """The raster kernel's arguments in its own order, taken by parameter name from
    ``values``; parameters this module does not know (the kernel gained a stage) get
    an empty table if the name says what it is, else a clear error."""
    import inspect

    names = list(inspect.signature(kernel.py_func).parameters)
    missing = [n for n in names if n not in values]
    if missing:
        raise TypeError(f"stability.kernel_draw does not know the raster kernel's "
                        f"parameters {missing}; add them to its table")
    return [values[n] for n in names]


def _empty_procedural():
    try:
        from ... import procedural
    except ImportError:
        return np.zeros((0, 1))
    return np.zeros((0, procedural.PARAMS_SIZE))


def kernel_draw(screen, tris, width, height, *, colours=None, attrs=None, zbuf=False,
                buffer=None, depth=None):
    """Run the raster kernel over every band, each band listing every triangle.

    screen : (N, 2) window x, y (z 0.5, q 1) or (N, 4) x, y, z/w, q as the pipeline
    makes them; tris (T, 3); colours (T, 3) unlit colours (default 1); attrs (N, 3)
    gouraud colours times q (then the triangles are gouraud, else unlit).
    Returns (colour (H, W, 3) float32, depth, counts (fragments, shaded)).
    """
    screen = np.asarray(screen, dtype=np.float64)
    if screen.shape[1] == 2:
        full = np.zeros((screen.shape[0], 4))
        full[:, :2] = screen
        full[:, 2] = 0.5
        full[:, 3] = 1.0
        screen = full
    screen = np.ascontiguousarray(screen)
    tris = np.ascontiguousarray(tris, dtype=np.int32).reshape(-1, 3)
    nt = tris.shape[0]
    tri_colour = np.zeros((nt, 6), np.float32)
    tri_colour[:, :3] = 1.0 if colours is None else np.asarray(colours).reshape(nt, 3)
    gouraud = attrs is not None
    sattrs = (np.ascontiguousarray(attrs, dtype=np.float64) if gouraud
              else np.zeros((screen.shape[0], 0)))
    materials = np.zeros((1, shading.MAT_SIZE))
    materials[0, shading.MAT_MODE] = shading.GOURAUD if gouraud else shading.UNLIT
    if buffer is None:
        buffer = np.zeros((height, width, 3), np.float32)
    if depth is None:
        depth = np.full((height, width), np.inf) if zbuf else np.zeros((1, 1))
    start, lists = _all_bands(nt, height)
    counts = np.zeros(2, np.int64)
    variant = variants.Variant(has_flat=False, has_vcolor=gouraud, has_pixel=False,
                               need_pos=False, perspective_correct=True, zbuffer=zbuf)
    kernel = scanline.raster_kernel(variant)
    texels, levels, tex_table, tex_scales = textures.pack([]).arrays
    values = dict(
        bands=np.arange(start.shape[0] - 1, dtype=np.int64), band_start=start,
        band_tris=lists, screen=screen, sattrs=sattrs, tris=tris, tri_colour=tri_colour,
        tri_mat=np.zeros(nt, np.int32), materials=materials, colour=buffer, depth=depth,
        rows=buffer.shape[0],
        clear=False, background=np.zeros(3), pixel_rule=np.zeros(4), eye=np.zeros(3), view_dir=np.array([0.0, 0.0, 1.0]), ortho=False,
        view_rot=np.identity(3), ambient=np.zeros(3), dirlights=np.zeros((0, 6)),
        ptlights=np.zeros((0, 9)), texels=texels, levels=levels, tex_table=tex_table,
        tex_scales=tex_scales, proc=_empty_procedural(), counts=counts,
        shadow_lights=np.zeros((0, shadows.SL_SIZE)), shadow_faces=np.zeros((0, shadows.SF_SIZE)),
        shadow_texels=np.zeros(0))
    kernel(*_kernel_arguments(kernel, values))
    return buffer, depth, counts


def drawn_alone(screen, tris, width, height):
    """Yield, per triangle, the bool mask of the pixels it draws drawn alone (unlit,
    painter's, no depth test)."""
    buffer = np.zeros((height, width, 3), np.float32)
    tris = np.asarray(tris, dtype=np.int32).reshape(-1, 3)
    for t in range(tris.shape[0]):
        kernel_draw(screen, tris[t:t + 1], width, height, buffer=buffer)
        mask = buffer[..., 0] != 0.0
        buffer[mask] = 0.0
        yield mask


def draw_counts(screen, tris, width, height):
    """How many triangles draw each pixel, each triangle drawn alone: (H, W) int."""
    total = np.zeros((height, width), np.int64)
    for mask in drawn_alone(screen, tris, width, height):
        total += mask
    return total


def _pixels(mask, limit=4):
    """The first ``limit`` (row, column) pairs of a mask, for messages."""
    return [tuple(int(v) for v in rc) for rc in np.argwhere(mask)[:limit]]


# ----------------------------------------------------------------------------- pipeline

_CAPTURE_LOCK = threading.Lock()


def _copies(*args):
    """A call's arguments, arrays as copies: the pipeline's scratch arrays live in a
    workspace that the next render reuses."""
    return tuple(a.copy() if isinstance(a, np.ndarray) else a for a in args)


def _resolved_rows(colour, s, image, j0, j1):
    """What a call resolve_rows(colour, s, image, j0, j1) read: the first sample row,
    a copy of the sample rows of pixel rows [j0, j1), and the buffer's shape."""
    return j0 * s, colour[j0 * s:j1 * s].copy(), colour.shape


class _Recorder:
    """Stands in for a module of the pipeline's (``bands``, ``resolve``): records each
    call of one function (``keep`` of its arguments), then calls the real one."""

    def __init__(self, module, name, record, keep=_copies):
        self._module, self._name, self._record, self._keep = module, name, record, keep

    def __getattr__(self, attr):
        real = getattr(self._module, attr)
        if attr != self._name:
            return real

        def recorded(*args):
            self._record.append(self._keep(*args))
            return real(*args)

        return recorded


def capture(scene, sample_dtype=pipeline.SAMPLE_DTYPE):
    """Run ``pipeline.render(scene, threads=1)`` and keep what it computes on the way:
    a namespace with ``image`` (H, W, 3) uint8, ``colour`` the float32 sample buffer
    (before resolve, where NaN would turn into 0), ``screen`` (N, 4) window-space
    vertices and ``tris`` (T, 3) the triangles that reach the rasteriser, ``counts``
    the render's statistics. The pipeline's ``bands`` and ``resolve`` names are wrapped
    for the call (under a lock) and restored. The sample buffer is put together from the
    rows each call of resolve_rows read (the pipeline resolves band by band, right after
    each band is drawn, where the samples divide a band's rows)."""
    binned, resolved = [], []
    stats = pipeline.RenderStats()
    with _CAPTURE_LOCK:
        saved = pipeline.bands, pipeline.resolve
        pipeline.bands = _Recorder(bands, "bin_triangles", binned)
        pipeline.resolve = _Recorder(resolve, "resolve_rows", resolved, _resolved_rows)
        try:
            image = pipeline.render(scene, threads=1, stats=stats, sample_dtype=sample_dtype)
        finally:
            pipeline.bands, pipeline.resolve = saved
    if len(binned) != 1 or not resolved:
        raise AssertionError("stability.capture: pipeline.render no longer calls "
                             "bands.bin_triangles once and resolve.resolve_rows")
    screen, tris = binned[0][0], binned[0][1]
    colour = np.full(resolved[0][2], np.nan, resolved[0][1].dtype)
    covered = np.zeros(colour.shape[0], bool)
    for first, rows, _ in resolved:
        colour[first:first + rows.shape[0]] = rows
        covered[first:first + rows.shape[0]] = True
    if not covered.all():
        raise AssertionError("stability.capture: resolve_rows did not read every sample row")
    return types.SimpleNamespace(image=image, colour=colour, screen=screen, tris=tris,
                                 counts=stats.counts, width=colour.shape[1],
                                 height=colour.shape[0])


def render_buffers(scene, sample_dtype=pipeline.SAMPLE_DTYPE):
    """(colour sample buffer, uint8 image) of ``scene`` (see :func:`capture`)."""
    c = capture(scene, sample_dtype)
    return c.colour, c.image


def _scene(data, name, base_dir="."):
    return scene_from_dict(data, source=f"stability/{name}.yaml", base_dir=base_dir)


def _unlit(colour):
    return {"shading": "unlit", "diffuse": list(map(float, colour))}


def _write_obj(path, vertices, faces, normals=None, uvs=None):
    """A minimal OBJ: ``v`` lines, optional ``vt`` / ``vn`` (one per vertex), 1-based
    faces; numbers written with repr (exact)."""
    def num(x):
        return repr(float(x))

    lines = [f"v {num(x)} {num(y)} {num(z)}" for x, y, z in vertices]
    if uvs is not None:
        lines += [f"vt {num(u)} {num(v)}" for u, v in uvs]
    if normals is not None:
        lines += [f"vn {num(x)} {num(y)} {num(z)}" for x, y, z in normals]
    for face in faces:
        corners = []
        for i in face:
            i = int(i) + 1
            if uvs is not None and normals is not None:
                corners.append(f"{i}/{i}/{i}")
            elif uvs is not None:
                corners.append(f"{i}/{i}")
            elif normals is not None:
                corners.append(f"{i}//{i}")
            else:
                corners.append(f"{i}")
        lines.append("f " + " ".join(corners))
    pathlib.Path(path).write_text("\n".join(lines) + "\n")


@contextlib.contextmanager
def _tempdir():
    with tempfile.TemporaryDirectory(prefix="scanline-stability-") as name:
        yield pathlib.Path(name)


def _finite(*arrays):
    return all(bool(np.isfinite(a).all()) for a in arrays)


def _nonfinite_count(*arrays):
    return sum(int((~np.isfinite(a)).sum()) for a in arrays)


def _pixel_rays(camera, width, height):
    """World-space eye and ray directions through every pixel centre of a perspective
    camera, the directions scaled to eye-space depth 1 (t along a ray is its depth)."""
    view = transforms.look_at(camera.eye, camera.target, camera.up)
    rot = view[:3, :3]                      # rows: s, u, -f
    tan = math.tan(math.radians(camera.fov) / 2.0)
    aspect = width / height
    xs = (2.0 * (np.arange(width) + 0.5) / width - 1.0) * tan * aspect
    ys = (1.0 - 2.0 * (np.arange(height) + 0.5) / height) * tan
    gx, gy = np.meshgrid(xs, ys)
    d_eye = np.stack([gx, gy, -np.ones_like(gx)], axis=-1)
    return np.asarray(camera.eye, dtype=np.float64), d_eye @ rot


def raycast(camera, width, height, triangles, colours, background=(0.0, 0.0, 0.0)):
    """The image of unlit world triangles (K, 3, 3) seen by a perspective ``camera``: per
    pixel centre, the colour of the nearest hit whose eye depth lies in [near, far]
    (both sides of a triangle count, as with ``cull: none``). Float64, (H, W, 3)."""
    eye, d = _pixel_rays(camera, width, height)
    best = np.full((height, width), np.inf)
    image = np.empty((height, width, 3))
    image[:] = background
    for tri, colour in zip(np.asarray(triangles, dtype=np.float64), colours):
        e1, e2 = tri[1] - tri[0], tri[2] - tri[0]
        p = np.cross(d, e2)
        det = p @ e1
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            s = eye - tri[0]
            u = (p @ s) * inv
            q = np.cross(s, e1)
            v = (d @ q) * inv
            t = (q @ e2) * inv
        hit = ((det != 0) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t >= camera.near)
               & (t <= camera.far) & (t < best))
        best[hit] = t[hit]
        image[hit] = colour
    return image


def _boundary(image):
    """Pixels whose 3 x 3 neighbourhood holds more than one value in ``image``."""
    h, w = image.shape[:2]
    flat = image.reshape(h, w, -1)
    pad = np.pad(flat, ((1, 1), (1, 1), (0, 0)), mode="edge")
    out = np.zeros((h, w), bool)
    for dj in (0, 1, 2):
        for di in (0, 1, 2):
            out |= np.any(pad[dj:dj + h, di:di + w] != flat, axis=2)
    return out
