"""Numerical stability: stiff and extreme cases, each checking a property.

Every case is a plain function that takes no arguments and returns a :class:`Result`
(name, property, measured figure, passed). ``tests/test_stability.py`` asserts that each
passes and ``scanline stability`` prints them as a table, so both run the same code.
``CASES`` lists them in order; :func:`run_case` turns an exception into a failed record.

The references are computed here, independently of the renderer's own arithmetic:

- coverage: a pixel centre belongs to a triangle under the top-left rule (y down): it is
  inside when every edge function is positive, or zero on a left edge or a flat top edge
  (:func:`reference_cover`, float64, exact for coordinates on a 1/256 grid) and the same
  in exact integer arithmetic for any float64 coordinates (:func:`exact_cover`: every
  float64 is a dyadic rational, so scaled by a power of two it is an integer);
- images: per-pixel ray casting for unlit scenes (:func:`raycast`) and the Phong formula
  of renderer/shading.py's contract evaluated in float64 for lit ones;
- textures: the sampler compared with itself at the fractional part of u, v.

Drawn pixels are observed through the raster kernel directly (as tests/test_raster.py
does) or through :func:`capture`, which runs ``pipeline.render`` and keeps the float
colour buffer (NaN would vanish in the 8-bit image: resolve counts NaN as 0) and the
window-space triangles it rasterised.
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

from .. import pipeline, shading, textures, transforms, variants
from ..errors import MeshError, SceneError
from ..raster import bands, resolve, scanline
from ..scene import scene_from_dict
from ..tolerances import BAND_ROWS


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
        from .. import procedural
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
        clear=False, background=np.zeros(3), eye=np.zeros(3), view_dir=np.array([0.0, 0.0, 1.0]), ortho=False,
        view_rot=np.identity(3), ambient=np.zeros(3), dirlights=np.zeros((0, 6)),
        ptlights=np.zeros((0, 9)), texels=texels, levels=levels, tex_table=tex_table,
        tex_scales=tex_scales, proc=_empty_procedural(), counts=counts)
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


class _Recorder:
    """Stands in for a module of the pipeline's (``bands``, ``resolve``): records the
    arguments of one function, then calls the real one. Arrays are recorded as copies:
    the pipeline's scratch arrays live in a workspace that the next render reuses."""

    def __init__(self, module, name, record):
        self._module, self._name, self._record = module, name, record

    def __getattr__(self, attr):
        real = getattr(self._module, attr)
        if attr != self._name:
            return real

        def recorded(*args):
            self._record.append(tuple(a.copy() if isinstance(a, np.ndarray) else a
                                      for a in args))
            return real(*args)

        return recorded


def capture(scene, sample_dtype=pipeline.SAMPLE_DTYPE):
    """Run ``pipeline.render(scene, threads=1)`` and keep what it computes on the way:
    a namespace with ``image`` (H, W, 3) uint8, ``colour`` the float32 sample buffer
    (before resolve, where NaN would turn into 0), ``screen`` (N, 4) window-space
    vertices and ``tris`` (T, 3) the triangles that reach the rasteriser, ``counts``
    the render's statistics. The pipeline's ``bands`` and ``resolve`` names are wrapped
    for the call (under a lock) and restored."""
    binned, resolved = [], []
    stats = pipeline.RenderStats()
    with _CAPTURE_LOCK:
        saved = pipeline.bands, pipeline.resolve
        pipeline.bands = _Recorder(bands, "bin_triangles", binned)
        pipeline.resolve = _Recorder(resolve, "resolve_rows", resolved)
        try:
            image = pipeline.render(scene, threads=1, stats=stats, sample_dtype=sample_dtype)
        finally:
            pipeline.bands, pipeline.resolve = saved
    if len(binned) != 1 or len(resolved) != 1:
        raise AssertionError("stability.capture: pipeline.render no longer calls "
                             "bands.bin_triangles and resolve.resolve_rows once each")
    screen, tris = binned[0][0], binned[0][1]
    colour = resolved[0][0]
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


# ============================================================================= cases
#
# Each case returns a Result; the property string says what is asserted, the figure
# what was measured.

# ----------------------------------------------------------------------------- degenerate

#: Degenerate window-space triangles: zero area exactly in float64.
DEGENERATE = {
    "point": [(10.5, 7.5)] * 3,
    "repeated vertex": [(3.5, 2.5), (3.5, 2.5), (20.25, 13.5)],
    "repeated vertex, other order": [(20.25, 13.5), (3.5, 2.5), (3.5, 2.5)],
    "collinear through centres": [(0.5, 0.5), (6.5, 4.5), (30.5, 20.5)],
    "collinear, middle vertex last": [(0.5, 0.5), (30.5, 20.5), (6.5, 4.5)],
    "horizontal on a centre row": [(-4.0, 9.5), (12.5, 9.5), (40.0, 9.5)],
    "vertical on a centre column": [(7.5, -3.0), (7.5, 11.0), (7.5, 40.0)],
    "sloped 1/3 through centres": [(1.5, 0.5), (4.5, 9.5), (10.5, 27.5)],
    "collinear, huge coordinates": [(-1e9 + 0.5, -1e9 + 0.5), (0.5, 0.5), (1e9 + 0.5, 1e9 + 0.5)],
    "collinear, tiny spacing": [(12.5, 12.5), (12.5 + 2.0 ** -40, 12.5 + 2.0 ** -40),
                                (12.5 + 2.0 ** -39, 12.5 + 2.0 ** -39)],
    "repeated, on the image edge": [(0.0, 0.0), (0.0, 0.0), (40.0, 30.0)],
}


def degenerate_kernel():
    """Exactly degenerate triangles in window space drawn by the raster kernel, unlit
    and gouraud (whose setup divides by the area), with and without the depth test."""
    width, height = 40, 30
    drawn = nonfinite = 0
    bad = []
    for label, tri in DEGENERATE.items():
        xy = np.asarray(tri, dtype=np.float64)
        for gouraud in (False, True):
            for zbuf in (False, True):
                attrs = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]) \
                    if gouraud else None
                colour, depth, counts = kernel_draw(xy, [[0, 1, 2]], width, height,
                                                    attrs=attrs, zbuf=zbuf)
                n = int(np.count_nonzero(colour.any(axis=2))) + int(counts[0])
                n += int(np.count_nonzero(np.isfinite(depth))) if zbuf else 0
                bad_here = _nonfinite_count(colour)
                drawn += n
                nonfinite += bad_here
                if n or bad_here:
                    bad.append(f"{label} (gouraud={gouraud}, zbuffer={zbuf}): {n} pixels "
                               f"or depths written, {bad_here} non-finite")
    figure = f"{drawn} pixels drawn, {nonfinite} NaN/inf over {len(DEGENERATE) * 4} draws"
    return _result("degenerate triangles (kernel)",
                   "nothing drawn, no NaN in the colour buffer", figure,
                   drawn == 0 and nonfinite == 0, bad)


def degenerate_pipeline():
    """World-space degenerate faces (zero area, collinear, repeated vertices) in an OBJ
    mesh, lit flat, gouraud and phong by every light type, perspective: the rounding of
    the projection must not turn them into drawn slivers or NaN."""
    vertices = [
        (0.0, 0.0, 0.0), (0.5, 0.5, 0.0), (1.0, 1.0, 0.0),          # collinear, exact
        (0.1, 0.2, 0.3), (0.2, 0.4, 0.6), (0.3, 0.6, 0.9),          # collinear, decimal
        (-0.7, 0.3, 0.1), (-0.7, 0.3, 0.1), (0.4, -0.6, 0.2),       # repeated vertex
        (0.25, -0.25, 0.5), (0.25, -0.25, 0.5), (0.25, -0.25, 0.5),  # a point
        (-1.0, -0.9, -0.5), (0.0, 0.0, 0.0), (1.0, 0.9, 0.5),        # through the origin
        (-0.3, 0.8, 0.0), (-0.3, -0.8, 0.0), (-0.3, 0.1, 0.0),       # vertical
    ]
    faces = [(3 * k, 3 * k + 1, 3 * k + 2) for k in range(len(vertices) // 3)]
    faces += [(b, a, c) for a, b, c in faces]     # both windings
    drawn = nonfinite = 0
    details = []
    with _tempdir() as tmp:
        _write_obj(tmp / "degenerate.obj", vertices, faces)
        for mode in ("flat", "gouraud", "phong"):
            for cull in ("back", "none"):
                data = {
                    "image": {"width": 48, "height": 40, "background": [0.0, 0.0, 0.0]},
                    "camera": {"eye": [0.3, 0.2, 3.0], "target": [0.0, 0.0, 0.0],
                               "fov": 50},
                    "lights": [{"type": "ambient", "color": [0.2, 0.2, 0.2]},
                               {"type": "directional", "direction": [-1, -1, -1]},
                               {"type": "point", "position": [0.5, 0.5, 1.0]}],
                    "render": {"cull": cull},
                    "objects": [{"mesh": "degenerate.obj",
                                 "material": {"shading": mode, "specular": 0.5}}],
                }
                colour, image = render_buffers(_scene(data, "degenerate", tmp))
                n = int(np.count_nonzero(colour.any(axis=2)))
                m = _nonfinite_count(colour)
                drawn += n
                nonfinite += m
                if n or m:
                    details.append(f"{mode}, cull {cull}: {n} pixels drawn at "
                                   f"{_pixels(colour.any(axis=2))}, {m} non-finite")
    figure = f"{drawn} pixels drawn, {nonfinite} NaN/inf over 6 renders of {len(faces)} faces"
    return _result("degenerate triangles (pipeline)",
                   "nothing drawn, no NaN in the colour buffer", figure,
                   drawn == 0 and nonfinite == 0, details)


# ----------------------------------------------------------------------------- slivers

SLIVER_ASPECT = 1e6


def _slivers(rng, n, width, height):
    """``n`` random slivers of aspect SLIVER_ASPECT (longest edge over the altitude on
    it), plus hand-made ones lying on rows and columns of pixel centres and on a
    diagonal through centres, in both windings."""
    out = []
    for _ in range(n):
        c = rng.uniform([4, 4], [width - 4, height - 4])
        theta = rng.uniform(0, np.pi)
        length = rng.uniform(15, 60)
        d = np.array([math.cos(theta), math.sin(theta)])
        normal = np.array([-d[1], d[0]])
        a, b = c - 0.5 * length * d, c + 0.5 * length * d
        apex = c + rng.uniform(-0.45, 0.45) * length * d + (length / SLIVER_ASPECT) * normal
        out.append(np.array([a, b, apex]))
    w = 40.0 / SLIVER_ASPECT
    for row in (5.5, 17.5):
        out.append(np.array([[1.5, row], [41.5, row], [20.0, row + w]]))   # flat top on centres
        out.append(np.array([[1.5, row], [41.5, row], [20.0, row - w]]))   # flat bottom
    for col in (6.5, 33.5):
        out.append(np.array([[col, 0.5], [col, 40.5], [col + w, 17.0]]))   # left edge on centres
        out.append(np.array([[col, 0.5], [col, 40.5], [col - w, 17.0]]))   # right edge
    out.append(np.array([[2.5, 3.5], [40.5, 41.5], [21.5 + w, 22.5 - w]]))  # diagonal
    out.append(np.array([[2.5, 3.5], [40.5, 41.5], [21.5 - w, 22.5 + w]]))
    more = []
    for tri in out:
        more += [tri, tri[[0, 2, 1]]]
    return more


def sliver_coverage(n=120, seed=1):
    """Slivers of aspect 1e6 drawn alone by the kernel against their exact coverage."""
    width, height = 64, 48
    rng = np.random.default_rng(seed)
    tris = _slivers(rng, n, width, height)
    outside = wrong = drawn = 0
    details = []
    for k, tri in enumerate(tris):
        mask = next(drawn_alone(tri, [[0, 1, 2]], width, height))
        ref = exact_cover(tri, width, height)
        closed = exact_cover(tri, width, height, closed=True)
        drawn += int(mask.sum())
        out_here = int((mask & ~closed).sum())
        wrong_here = int((mask != ref).sum())
        outside += out_here
        wrong += wrong_here
        if wrong_here and len(details) < 6:
            details.append(f"sliver {k} {tri.tolist()}: drawn != exact top-left cover at "
                           f"{_pixels(mask != ref)} ({out_here} outside the closed cover)")
    figure = (f"{outside} pixels outside, {wrong} differing from exact cover; "
              f"{len(tris)} slivers, {drawn} pixels")
    return _result("slivers, aspect 1e6", "drawn = exact top-left cover, nothing outside",
                   figure, outside == 0 and wrong == 0, details)


def _fan(apex, rim_start, rim_end, n):
    """A fan of n slivers from ``apex`` to n + 1 points evenly spaced from rim_start to
    rim_end (the rim is a row or a column: its points are exactly collinear)."""
    apex = np.asarray(apex, dtype=np.float64)
    t = np.linspace(0.0, 1.0, n + 1)
    rim = np.asarray(rim_start) + t[:, None] * (np.asarray(rim_end) - np.asarray(rim_start))
    if rim_start[1] == rim_end[1]:
        rim[:, 1] = rim_start[1]
    else:
        rim[:, 0] = rim_start[0]
    xy = np.vstack([apex, rim])
    tris = np.array([[0, 1 + k, 2 + k] for k in range(n)], dtype=np.int32)
    return xy, tris


#: Fans of aspect-1e6 slivers: (label, apex, rim start, rim end, slivers). Far apexes
#: with rims on a row or column of pixel centres (the rim a flat top, flat bottom, left
#: or right edge of the union), and apexes on a pixel centre with far rims.
SLIVER_FANS = (
    ("apex far above, rim on row 40.5", (31.7, -2000.0), (-3.0, 40.5), (67.0, 40.5), 35000),
    ("apex far below, rim on row 7.5", (30.2, 2050.0), (-3.0, 7.5), (67.0, 7.5), 35000),
    ("apex far left, rim on column 50.5", (-2000.0, 20.3), (50.5, -3.0), (50.5, 51.0), 27000),
    ("apex far right, rim on column 9.5", (2100.0, 27.9), (9.5, -3.0), (9.5, 51.0), 27000),
    ("apex on centre (32.5, 24.5), wedge up", (32.5, 24.5), (-967.5, -1e4), (1032.5, -1e4),
     200000),
    ("apex on centre (32.5, 24.5), wedge right", (32.5, 24.5), (1e4, -975.5), (1e4, 1024.5),
     200000),
)


def sliver_fans():
    """Each fan drawn in one kernel call (unlit, painter's): the pixels drawn must be the
    union's exact cover and the fragments as many (so none drawn twice)."""
    width, height = 64, 48
    cracks = doubles = outside = covered = slivers = 0
    details = []
    for label, apex, r0, r1, n in SLIVER_FANS:
        xy, tris = _fan(apex, r0, r1, n)
        colour, _, counts = kernel_draw(xy, tris, width, height)
        drawn = colour[..., 0] != 0.0
        union = exact_cover([xy[0], xy[1], xy[-1]], width, height)
        crack = int((union & ~drawn).sum())
        out = int((drawn & ~union).sum())
        double = int(counts[scanline.COUNT_FRAGMENTS]) - int(drawn.sum())
        cracks += crack
        outside += out
        doubles += double
        covered += int(union.sum())
        slivers += n
        if crack or out or double:
            details.append(f"{label}: {crack} cracks at {_pixels(union & ~drawn)}, {out} "
                           f"outside at {_pixels(drawn & ~union)}, {double} extra fragments")
    figure = (f"{cracks} cracks, {doubles} extra draws, {outside} outside; "
              f"{slivers} slivers over {covered} pixels")
    return _result("sliver fans, aspect 1e6", "a fan covers its union exactly once", figure,
                   cracks == 0 and doubles == 0 and outside == 0, details)


# ----------------------------------------------------------------------------- coverage

COVERAGE_SIZE = (64, 48)
#: Coverage triangles have coordinates on this grid, so the float64 reference is exact.
GRID = 1.0 / 256.0


def coverage_check(tri, width=COVERAGE_SIZE[0], height=COVERAGE_SIZE[1]):
    """(drawn, reference): the pixels the kernel draws for ``tri`` alone and the pixel
    centres inside it under the top-left rule (float64 reference; ``tri`` on GRID)."""
    tri = np.asarray(tri, dtype=np.float64)
    drawn = next(drawn_alone(tri, [[0, 1, 2]], width, height))
    return drawn, reference_cover(tri, width, height)


def random_triangle(rng, width=COVERAGE_SIZE[0], height=COVERAGE_SIZE[1]):
    """A random triangle on GRID: vertices anywhere from 16 pixels outside the image,
    some on pixel centres or pixel corners, some sharing an x or a y (axis-aligned and
    flat edges), sizes from a pixel to larger than the image."""
    scale = rng.choice([1.5, 6.0, 25.0, 90.0])
    c = rng.uniform([-8, -8], [width + 8, height + 8])
    pts = c + rng.uniform(-scale, scale, (3, 2))
    pts = np.round(pts / GRID) * GRID
    for k in range(3):
        r = rng.random()
        if r < 0.25:
            pts[k] = np.floor(pts[k]) + 0.5      # on a pixel centre
        elif r < 0.35:
            pts[k] = np.round(pts[k])            # on a pixel corner
    r = rng.random()
    if r < 0.2:
        pts[1, 1] = pts[0, 1]                    # a flat edge
    elif r < 0.3:
        pts[1, 0] = pts[0, 0]                    # a vertical edge
    return np.clip(pts, -16.0, width + 16.0)


def coverage_random(n=400, seed=7):
    """A fixed-seed sample of random triangles (the tests add hypothesis)."""
    width, height = COVERAGE_SIZE
    rng = np.random.default_rng(seed)
    wrong = pixels = 0
    details = []
    for k in range(n):
        tri = random_triangle(rng)
        drawn, ref = coverage_check(tri)
        pixels += int(ref.sum())
        bad = int((drawn != ref).sum())
        wrong += bad
        if bad and len(details) < 6:
            details.append(f"triangle {tri.tolist()}: drawn != reference at "
                           f"{_pixels(drawn != ref)}")
    figure = f"{wrong} pixels differ; {n} triangles, {pixels} pixels"
    return _result("coverage, random triangles",
                   "drawn = top-left reference (float64 edge functions)", figure,
                   wrong == 0, details)


# ----------------------------------------------------------------------------- watertight


def _directions(rng, n):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _mesh_view(primitive, direction, cull, distance, size=64):
    up = [0.0, 1.0, 0.0] if abs(direction[1]) < 0.9 else [1.0, 0.0, 0.0]
    data = {
        "image": {"width": size, "height": size},
        "camera": {"eye": list(map(float, distance * direction)),
                   "target": [0.0, 0.0, 0.0], "up": up, "fov": 50},
        "render": {"cull": cull, "visibility": "painter"},
        "objects": [{"primitive": primitive, "material": _unlit((1, 1, 1))}],
    }
    return capture(_scene(data, "watertight"))


def _silhouette(g):
    """Pixel centres inside the closed cover of some projected triangle (float64), and
    those within 1e-6 pixels of an edge of one (ambiguous, not judged)."""
    w, h = g.width, g.height
    px, py = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    inside = np.zeros((h, w), bool)
    near = np.zeros((h, w), bool)
    for tri in g.tris:
        p = g.screen[tri, :2]
        (x0, y0), (x1, y1), (x2, y2) = p
        area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
        if area == 0:
            continue
        s = 1.0 if area > 0 else -1.0
        here = np.ones((h, w), bool)
        close = np.zeros((h, w), bool)
        for (ax, ay), (bx, by) in _edges(p):
            d = s * ((bx - ax) * (py - ay) - (by - ay) * (px - ax)) / math.hypot(bx - ax,
                                                                                  by - ay)
            here &= d >= -1e-6
            close |= np.abs(d) < 1e-6
        inside |= here
        near |= here & close
    return inside, near


def _watertight(primitive, views, seed, convex, distance):
    rng = np.random.default_rng(seed)
    bad_pixels = judged = 0
    details = []
    for direction in _directions(rng, views):
        counts = {}
        for cull in ("back", "front", "none"):
            g = _mesh_view(primitive, direction, cull, distance)
            counts[cull] = draw_counts(g.screen, g.tris, g.width, g.height)
            if cull == "none":
                silhouette, ambiguous = _silhouette(g)
        front, back, both = counts["back"], counts["front"], counts["none"]
        judge = ~ambiguous
        ok = (both == front + back) & ((front > 0) == silhouette)
        if convex:
            ok &= np.where(silhouette, (front == 1) & (back == 1), (front == 0) & (back == 0))
        else:
            ok &= (front == back) & ((front >= 1) == silhouette)
        bad = judge & ~ok
        bad_pixels += int(bad.sum())
        judged += int((judge & silhouette).sum())
        if bad.any() and len(details) < 6:
            r, c = _pixels(bad, 1)[0]
            details.append(f"view from {np.round(direction, 4).tolist()}: {int(bad.sum())} "
                           f"bad pixels, first ({r}, {c}): front {front[r, c]}, back "
                           f"{back[r, c]}, none {both[r, c]}, in silhouette {silhouette[r, c]}")
    return bad_pixels, judged, details


def watertight_sphere(views=5, seed=3):
    """A UV sphere seen from random directions, every triangle drawn alone by the
    kernel: each pixel of the silhouette (the float64 union of the projected triangles)
    is drawn by exactly one triangle with cull back, one with cull front and two with
    cull none; no pixel outside it is drawn."""
    bad, judged, details = _watertight({"type": "sphere", "segments": 24, "rings": 12},
                                       views, seed, True, 3.0)
    figure = f"{bad} bad pixels; {views} views, {judged} silhouette pixels"
    return _result("watertight sphere, random views",
                   "silhouette: 1 front draw (cull back), 2 draws (cull none)", figure,
                   bad == 0, details)


def watertight_torus(views=5, seed=4):
    """A torus seen from random directions: a ray may enter it twice, so the property
    is that every silhouette pixel is drawn as often by front faces (cull back) as by
    back faces (cull front), at least once, and cull none draws the sum."""
    bad, judged, details = _watertight({"type": "torus", "minor_radius": 0.35,
                                        "segments": 32, "rings": 16}, views, seed, False, 3.6)
    figure = f"{bad} bad pixels; {views} views, {judged} silhouette pixels"
    return _result("watertight torus, random views",
                   "silhouette: front draws = back draws >= 1, none = sum", figure,
                   bad == 0, details)


# ----------------------------------------------------------------------------- depth

DEPTH_RATIOS = (1e2, 1e3, 1e4, 1e5, 1e6, 1e7)
DEPTH_GAPS = (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7)
#: The relative depth gap at which parallel surfaces must never swap.
DEPTH_GAP_REQUIRED = 1e-3
#: Smaller gaps, to report where z-fighting sets in (not asserted).
DEPTH_ONSET_GAPS = (1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13, 1e-14)


def _planes_scene(ratio, gap, near_first, far=1000.0):
    """Two parallel planes tilted 30 degrees about y, filling the view, at depths d and
    d (1 + gap) along the axis with d = far / 2 (where z/w resolves depth worst); near
    plane red, far plane green, unlit, z-buffer."""
    d = 0.5 * far
    size = 4.0 * d

    def plane(depth, colour):
        return {"primitive": {"type": "plane"},
                "transform": {"translate": [0.0, 0.0, -depth], "rotate": [90.0, 30.0, 0.0],
                              "scale": [size, 1.0, size]},
                "material": _unlit(colour)}

    objects = [plane(d, (1, 0, 0)), plane(d * (1.0 + gap), (0, 1, 0))]
    if not near_first:
        objects.reverse()
    return _scene({
        "image": {"width": 64, "height": 48},
        "camera": {"eye": [0, 0, 0], "target": [0, 0, -1], "fov": 60,
                   "near": far / ratio, "far": far},
        "render": {"cull": "none"},
        "objects": objects,
    }, "depth")


def depth_fighting(ratio, gap):
    """Fraction of pixels where the farther plane shows (the worse of both draw orders)."""
    worst = 0.0
    for near_first in (True, False):
        image = pipeline.render(_planes_scene(ratio, gap, near_first), threads=1)
        red = (image[..., 0] == 255) & (image[..., 1] == 0)
        worst = max(worst, float(1.0 - red.mean()))
    return worst


def depth_precision():
    """Near/far ratios 1e2 .. 1e7, two parallel planes at relative depth gaps 1e-2 ..
    1e-7, both draw orders: with a gap of 1e-3 (and more) the nearer plane wins on
    every pixel; the figure is the z-fighting fraction against the gap."""
    table = {r: [depth_fighting(r, g) for g in DEPTH_GAPS] for r in DEPTH_RATIOS}
    required = [i for i, g in enumerate(DEPTH_GAPS) if g >= DEPTH_GAP_REQUIRED]
    swapped = max(table[r][i] for r in DEPTH_RATIOS for i in required)
    worst = [max(table[r][i] for r in DEPTH_RATIOS) for i in range(len(DEPTH_GAPS))]
    figure = ("z-fight fraction by gap (worst ratio): "
              + ", ".join(f"{g:.0e}: {f:.3g}" for g, f in zip(DEPTH_GAPS, worst)))
    details = ["far/near  " + "  ".join(f"gap {g:.0e}" for g in DEPTH_GAPS)]
    for r in DEPTH_RATIOS:
        details.append(f"{r:8.0e}  " + "  ".join(f"{f:9.4f}" for f in table[r]))
    onset = []
    for r in DEPTH_RATIOS:
        fighting = [g for g in DEPTH_ONSET_GAPS if depth_fighting(r, g) > 0.0]
        onset.append(f"{r:.0e}: {max(fighting):.0e}" if fighting else f"{r:.0e}: none")
    details.append("largest gap with z-fighting (down to 1e-14), by far/near: "
                   + ", ".join(onset))
    return _result("depth: near/far 1e2..1e7, parallel planes",
                   "gap 1e-3: the nearer plane wins on every pixel", figure, swapped == 0.0,
                   details)


# ----------------------------------------------------------------------------- the eye


def _world_triangles(scene):
    """(K, 3, 3) world-space triangles of every object and (K, 3) their unlit colours."""
    tris, colours = [], []
    for obj in scene.objects:
        t = obj.transform
        model = transforms.model_matrix(t.translate, t.rotate, t.scale)
        pos = obj.mesh.positions @ model[:3, :3].T + model[:3, 3]
        tris.append(pos[obj.mesh.faces])
        colours.append(np.repeat(obj.material.diffuse[None, :], len(obj.mesh.faces), 0))
    return np.concatenate(tris), np.concatenate(colours)


def _to8(colour):
    return np.floor(255.0 * np.clip(colour, 0.0, 1.0) + 0.5).astype(np.uint8)


def _compare_to_raycast(scene, image):
    """(pixels differing from the ray-cast reference away from its colour boundaries,
    pixels differing on them, the reference 8-bit image)."""
    tris, colours = _world_triangles(scene)
    ref = _to8(raycast(scene.camera, scene.image.width, scene.image.height, tris, colours,
                       scene.image.background))
    differ = np.any(ref != image, axis=2)
    edge = _boundary(ref)
    return differ & ~edge, differ & edge, ref


def _lit(data, point):
    """The scene ``data`` with every material phong and specular, lit by an ambient, a
    directional and a point light at ``point``."""
    lit = dict(data)
    lit["objects"] = [dict(o, material={"shading": "phong", "specular": 0.5,
                                        "diffuse": o["material"]["diffuse"]})
                      for o in data["objects"]]
    lit["lights"] = [{"type": "ambient", "color": [0.3, 0.3, 0.3]},
                     {"type": "directional", "direction": [0.3, -1.0, -0.4]},
                     {"type": "point", "position": list(point), "attenuation": [1, 0.1, 0.01]}]
    return lit


#: Triangles meeting the eye's plane (w = 0) or lying behind it (w < 0), with the eye at
#: (0, 1, 0) looking down -z, near 0.5: {name: (vertices, unlit colour)}.
EYE_TRIANGLES = {
    "vertex at the eye": ([(0.0, 1.0, 0.0), (-2.0, 2.0, -6.0), (2.0, 2.5, -6.0)], (1.0, 0.2, 0.2)),
    "vertex on the eye plane, off axis": ([(3.0, 1.0, 0.0), (-1.0, 0.7, -3.0), (0.5, 0.5, -3.0)],
                                          (0.2, 1.0, 0.2)),
    "crossing the eye plane": ([(-1.5, 0.6, 3.0), (1.5, 0.6, 3.0), (0.2, 1.4, -4.0)],
                               (0.2, 0.2, 1.0)),
    "two vertices on the near plane": ([(-0.3, 1.1, -0.5), (0.25, 1.15, -0.5), (0.1, 1.5, -2.0)],
                                       (1.0, 1.0, 0.2)),
    "behind the eye": ([(-1.0, 0.5, 2.0), (1.0, 0.5, 2.0), (0.0, 1.8, 2.0)], (1.0, 0.2, 1.0)),
}
#: Triangles that must draw nothing: behind the eye (their naive projection lands on
#: the screen), or all three vertices in the eye's plane.
BEHIND_TRIANGLES = [
    [(-1.0, 0.5, 2.0), (1.0, 0.5, 2.0), (0.0, 1.8, 2.0)],
    [(-3.0, -2.0, 0.5), (3.0, -2.0, 0.5), (0.0, 3.0, 0.01)],
    [(-1.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 2.0, 0.0)],          # w = 0 at every vertex
    [(0.0, 1.0, 0.0), (1.0, 0.0, 1e-300), (-1.0, 0.0, 1e-300)],      # the eye and w < 0 by a hair
]


def eye_plane():
    """A ground plane reaching behind the eye (a row of vertices at w = 0, rows at
    w < 0) and the EYE_TRIANGLES, unlit, against the ray-cast reference; the same scene
    lit (phong, all light types) must be finite and cover the same pixels; triangles
    behind the eye or in its plane alone draw nothing."""
    details = []
    with _tempdir() as tmp:
        objects = [{"primitive": {"type": "plane", "size": 100.0, "subdivisions": 10},
                    "material": _unlit((0.6, 0.6, 0.6))}]
        for k, (label, (verts, colour)) in enumerate(EYE_TRIANGLES.items()):
            _write_obj(tmp / f"eye{k}.obj", verts, [(0, 1, 2)])
            objects.append({"mesh": f"eye{k}.obj", "material": _unlit(colour)})
        camera = {"eye": [0.0, 1.0, 0.0], "target": [0.0, 1.0, -1.0], "fov": 60,
                  "near": 0.5, "far": 100.0}
        data = {"image": {"width": 64, "height": 48}, "camera": camera,
                "render": {"cull": "none"}, "objects": objects}
        scene = _scene(data, "eye_plane", tmp)
        colour, image = render_buffers(scene)
        off, on, ref = _compare_to_raycast(scene, image)
        behind = EYE_TRIANGLES["behind the eye"][1]
        behind_drawn = int(np.all(image == _to8(np.array(behind)), axis=2).sum())
        lit_colour, _ = render_buffers(_scene(_lit(data, (0.5, 3.0, -2.0)), "eye_plane_lit",
                                              tmp))
        nonfinite = _nonfinite_count(colour, lit_colour)
        coverage_diff = int(((lit_colour.max(axis=2) > 0) != (colour.max(axis=2) > 0)).sum())
        # Alone, behind or in the eye's plane: nothing.
        for k, verts in enumerate(BEHIND_TRIANGLES):
            _write_obj(tmp / f"behind{k}.obj", verts, [(0, 1, 2)])
        alone = dict(data, objects=[{"mesh": f"behind{k}.obj", "material": _unlit((1, 1, 1))}
                                    for k in range(len(BEHIND_TRIANGLES))])
        alone_colour, _ = render_buffers(_scene(alone, "behind", tmp))
        alone_lit, _ = render_buffers(_scene(_lit(alone, (0.0, 1.0, 1.0)), "behind_lit", tmp))
        behind_only = int((alone_colour.max(axis=2) != 0).sum())
        nonfinite += _nonfinite_count(alone_colour, alone_lit)
    if off.any():
        details.append(f"differs from the ray-cast reference at {_pixels(off)}")
    if coverage_diff:
        details.append(f"the lit scene covers {coverage_diff} pixels differently")
    passed = (not off.any() and behind_drawn == 0 and behind_only == 0 and nonfinite == 0
              and coverage_diff == 0)
    figure = (f"{int(off.sum())} off-edge / {int(on.sum())} edge pixels differ from ray cast, "
              f"{behind_drawn + behind_only} behind drawn, {nonfinite} NaN")
    return _result("eye: w = 0, w < 0, near plane",
                   "= ray cast (but at edges), none behind, no NaN", figure, passed, details)


def _room(eye, target, near):
    """Six unlit inward-facing walls of the box [-1, 1]^3, each its own colour."""
    walls = [((0, -1, 0), (0, 0, 0)), ((0, 1, 0), (180, 0, 0)), ((0, 0, -1), (90, 0, 0)),
             ((0, 0, 1), (-90, 0, 0)), ((-1, 0, 0), (0, 0, -90)), ((1, 0, 0), (0, 0, 90))]
    colours = [(0.2, 0.2, 0.2), (1, 1, 1), (1, 0.2, 0.2), (0.2, 1, 0.2), (0.2, 0.2, 1),
               (1, 1, 0.2)]
    return {"image": {"width": 64, "height": 48},
            "camera": {"eye": list(eye), "target": list(target), "fov": 70, "near": near,
                       "far": 20.0},
            "objects": [{"primitive": {"type": "plane", "size": 2.0, "subdivisions": 3},
                         "transform": {"translate": list(t), "rotate": list(r)},
                         "material": _unlit(c)} for (t, r), c in zip(walls, colours)]}


def camera_inside():
    """The camera inside closed meshes: a sphere seen from inside is all back faces
    (cull back: nothing; inside_out or cull none: every pixel, one colour); a room of
    six walls with the camera 0.03 from one wall and near 0.05 (the wall crosses the
    near plane) equals the ray-cast reference; lit versions are finite."""
    details = []
    wrong = 0
    base = {"image": {"width": 64, "height": 48},
            "camera": {"eye": [0.1, -0.2, 0.3], "target": [1.0, 0.5, -2.0], "fov": 90,
                       "near": 0.05, "far": 50.0},
            "objects": [{"primitive": {"type": "sphere", "radius": 5.0},
                         "material": _unlit((0.4, 0.8, 1.0))}]}
    expect_full = _to8(np.array([0.4, 0.8, 1.0]))
    cases = (("sphere, cull back", {"cull": "back"}, False, False),
             ("sphere inside_out, cull back", {"cull": "back"}, True, True),
             ("sphere, cull none", {"cull": "none"}, False, True),
             ("sphere inside_out, cull front", {"cull": "front"}, True, False))
    nonfinite = 0
    for label, render, inside_out, full in cases:
        data = dict(base, render=render,
                    objects=[dict(base["objects"][0], inside_out=inside_out)])
        colour, image = render_buffers(_scene(data, "inside"))
        lit, _ = render_buffers(_scene(_lit(data, (0.1, -0.2, 0.3)), "inside_lit"))
        nonfinite += _nonfinite_count(colour, lit)
        expected = np.broadcast_to(expect_full if full else np.zeros(3, np.uint8), image.shape)
        bad = int(np.any(image != expected, axis=2).sum())
        wrong += bad
        if bad:
            details.append(f"{label}: {bad} pixels not {'the sphere' if full else 'background'}"
                           f" at {_pixels(np.any(image != expected, axis=2))}")
    room = _room((0.3, -0.2, -0.97), (-0.6, 0.1, -1.5), 0.05)
    scene = _scene(room, "room")
    colour, image = render_buffers(scene)
    off, on, _ = _compare_to_raycast(scene, image)
    nonfinite += _nonfinite_count(colour)
    if off.any():
        details.append(f"room: differs from the ray-cast reference at {_pixels(off)}")
    figure = (f"{wrong} wrong sphere pixels, room {int(off.sum())} off-edge / {int(on.sum())} "
              f"edge pixels differ, {nonfinite} NaN")
    return _result("camera inside a mesh", "expected coverage, room = ray cast, no NaN",
                   figure, wrong == 0 and not off.any() and nonfinite == 0, details)


# ----------------------------------------------------------------------------- scale


def _huge_triangles(rng, n, width, height):
    """Window-space triangles with vertices about 1e9 pixels away whose edges cross the
    image: wedges from a far apex through two on-screen points, plus hand-made ones
    with edges through rows, columns and diagonals of pixel centres."""
    out = [
        np.array([[-1e9, -1e9], [3e9, -1e9], [-1e9, 3e9]]),                     # covers all
        np.array([[-1e9 + 0.5, 10.5], [1e9 + 0.5, 10.5], [0.5, 1e9]]),          # flat top on row
        np.array([[-1e9 + 0.5, 30.5], [0.5, -1e9], [1e9 + 0.5, 30.5]]),         # flat bottom
        np.array([[20.5, -1e9], [20.5, 1e9], [1e9, 3.0]]),          # left edge on a column
        np.array([[0.5 - 1e9, 0.5 - 1e9], [0.5 + 1e9, 0.5 + 1e9], [-1e9, 1e9]]),  # diagonal
    ]
    for _ in range(n):
        p1 = rng.uniform([0, 0], [width, height])
        p2 = rng.uniform([0, 0], [width, height])
        theta = rng.uniform(0, 2 * np.pi)
        apex = 0.5 * (p1 + p2) + rng.uniform(3e8, 1e9) * np.array([math.cos(theta),
                                                                   math.sin(theta)])
        out.append(np.array([apex, 2 * p1 - apex, 2 * p2 - apex]))
    more = []
    for tri in out:
        more += [tri, tri[[0, 2, 1]]]
    return more


def huge_triangles_kernel(n=20, seed=11):
    """Triangles with vertices at 1e9 pixels through the kernel (its scissor), against
    their exact coverage; gouraud with one colour at every vertex gives that colour."""
    width, height = 64, 48
    rng = np.random.default_rng(seed)
    tris = _huge_triangles(rng, n, width, height)
    wrong = pixels = off_colour = 0
    details = []
    rgb = np.array([0.25, 0.5, 0.75])
    for tri in tris:
        drawn = next(drawn_alone(tri, [[0, 1, 2]], width, height))
        ref = exact_cover(tri, width, height)
        bad = int((drawn != ref).sum())
        wrong += bad
        pixels += int(ref.sum())
        colour, _, _ = kernel_draw(tri, [[0, 1, 2]], width, height,
                                   attrs=np.tile(rgb, (3, 1)))
        shown = colour[ref]
        off_colour += int((~np.isfinite(shown) | (np.abs(shown - rgb) > 1e-7)).any(axis=1).sum())
        if bad and len(details) < 6:
            details.append(f"triangle {tri.tolist()}: drawn != exact cover at "
                           f"{_pixels(drawn != ref)}")
    figure = f"{wrong} pixels differ, {off_colour} off colour; {len(tris)} triangles, {pixels} px"
    return _result("huge triangles (1e9 px), kernel", "drawn = exact cover, colour exact",
                   figure, wrong == 0 and off_colour == 0, details)


def _project(scene, points):
    """Window coordinates (float64) of world points, as the pipeline maps them."""
    cam = scene.camera
    w, h = scene.image.width, scene.image.height
    m = transforms.projection_matrix(cam, w / h) @ transforms.look_at(cam.eye, cam.target,
                                                                      cam.up)
    c = np.c_[np.asarray(points, dtype=np.float64), np.ones(len(points))] @ m.T
    return np.c_[(c[:, 0] / c[:, 3] + 1.0) * 0.5 * w, (1.0 - c[:, 1] / c[:, 3]) * 0.5 * h]


def _near_line(a, b, width, height, margin):
    px, py = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    d = b - a
    return np.abs(d[0] * (py - a[1]) - d[1] * (px - a[0])) / np.hypot(*d) < margin


def huge_triangles_pipeline():
    """World triangles whose vertices land about 1e9 pixels off screen (clipped at the
    guard band) against the well-scaled quads covering the same band of the screen:
    the same image, but for pixel centres within 1e-4 pixels of an edge."""
    camera = {"eye": [0.0, 0.0, 5.0], "target": [0.0, 0.0, 0.0], "fov": 60}
    bands_ = (((-1e8, 0.05), (0.3, 0.41), (-0.2, -0.37)),      # a band across the screen
              ((0.07, 1.2e8), (-0.45, 0.3), (0.62, -0.2)),     # a band down the screen
              ((-9e7, -8e7), (1.1, -0.9), (-0.8, 1.0)))        # a diagonal one
    differ = ambiguous = covered = 0
    details = []
    with _tempdir() as tmp:
        for k, (apex, p1, p2) in enumerate(bands_):
            a, p1, p2 = (np.array([x, y, 0.0]) for x, y in (apex, p1, p2))
            b, c = 2 * p1 - a, 2 * p2 - a
            # The same two lines, cut at |x| or |y| = 6 (just off screen), as two triangles.
            axis = 0 if abs(a[0]) > abs(a[1]) else 1

            def on(p, q, at):
                return p + (at - p[axis]) / (q[axis] - p[axis]) * (q - p)

            l1, r1, l2, r2 = on(a, b, -6.0), on(a, b, 6.0), on(a, c, -6.0), on(a, c, 6.0)
            _write_obj(tmp / f"huge{k}.obj", [a, b, c], [(0, 1, 2)])
            _write_obj(tmp / f"small{k}.obj", [l1, r1, r2, l2], [(0, 1, 2), (0, 2, 3)])
            images = []
            for mesh in (f"huge{k}.obj", f"small{k}.obj"):
                data = {"image": {"width": 64, "height": 48}, "camera": camera,
                        "render": {"cull": "none"},
                        "objects": [{"mesh": mesh, "material": _unlit((1, 1, 1))}]}
                scene = _scene(data, "huge", tmp)
                colour, image = render_buffers(scene)
                images.append(image)
            screen = _project(scene, [a, b, c])
            unsure = (_near_line(screen[0], screen[1], 64, 48, 1e-4)
                      | _near_line(screen[0], screen[2], 64, 48, 1e-4))
            bad = np.any(images[0] != images[1], axis=2)
            differ += int((bad & ~unsure).sum())
            ambiguous += int(unsure.sum())
            covered += int((images[1].max(axis=2) > 0).sum())
            if (bad & ~unsure).any():
                details.append(f"band {k} (apex {apex}): differs from the well-scaled quads "
                               f"at {_pixels(bad & ~unsure)}")
    figure = (f"{differ} pixels differ ({ambiguous} ambiguous excluded); 3 bands, "
              f"{covered} px covered")
    return _result("huge triangles (1e9 px), pipeline", "same image as the well-scaled quads",
                   figure, differ == 0, details)


def _rosette(centre, radius, n=6, phase=0.3):
    angles = phase + 2 * np.pi * np.arange(n) / n
    rim = np.asarray(centre) + radius * np.c_[np.cos(angles), np.sin(angles)]
    xy = np.vstack([centre, rim])
    tris = np.array([[0, 1 + k, 1 + (k + 1) % n] for k in range(n)])
    return xy, tris


TINY = 1e-6


def tiny_triangles():
    """Triangles 1e-6 pixels across: alone, against their exact coverage (a tiny
    triangle around a pixel centre covers it); closed rosettes of them around a point,
    drawing the same pixels as the well-scaled rosette (radius 0.3) around it; and a
    sphere 1e-6 pixels across through the pipeline, drawing the same image as one 0.3
    pixels across."""
    width, height = 64, 48
    details = []
    wrong = 0
    singles = [
        np.array([[40.5 - TINY, 20.5 - TINY / 2], [40.5 + TINY, 20.5 - TINY / 2],
                  [40.5, 20.5 + TINY]]),
        np.array([[12.5 - TINY / 2, 30.5 - TINY / 3], [12.5 + TINY / 2, 30.5 - TINY / 3],
                  [12.5, 30.5 + 2 * TINY / 3]]),
        np.array([[5.5, 5.5], [5.5 + TINY, 5.5], [5.5, 5.5 + TINY]]),      # vertex on a centre
        np.array([[33.3, 9.7], [33.3 + TINY, 9.7], [33.3, 9.7 + TINY]]),   # no centre inside
    ]
    for tri in singles:
        for t in (tri, tri[[0, 2, 1]]):
            drawn = next(drawn_alone(t, [[0, 1, 2]], width, height))
            ref = exact_cover(t, width, height)
            if (drawn != ref).any():
                wrong += int((drawn != ref).sum())
                details.append(f"triangle {t.tolist()}: exact cover {_pixels(ref)}, drawn "
                               f"{_pixels(drawn)}")
    centres = [(10.5, 7.5), (20.5 + 3e-7, 11.5 - 2e-7), (30.3, 15.8), (50.5, 40.5)]
    for centre in centres:
        counts = []
        for radius in (TINY, 0.3):
            xy, tris = _rosette(centre, radius)
            counts.append(draw_counts(xy, tris, width, height))
        if not np.array_equal(counts[0], counts[1]):
            wrong += int((counts[0] != counts[1]).sum())
            details.append(f"rosette at {centre}: radius 1e-6 draws {_pixels(counts[0] > 0)} "
                           f"(max {counts[0].max()}), radius 0.3 draws {_pixels(counts[1] > 0)}")
    # A sphere through the pipeline, its centre on the ray of pixel centre (31.5, 23.5).
    per_unit = 47 / (2 * 5 * math.tan(math.radians(30)))
    for rotate in ([0.0, 0.0, 0.0], [17.0, 23.0, 5.0]):
        images = []
        for pixels_across in (TINY, 0.3):
            data = {"image": {"width": 63, "height": 47},
                    "camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "fov": 60},
                    "objects": [{"primitive": {"type": "sphere",
                                               "radius": pixels_across / 2 / per_unit},
                                 "transform": {"rotate": rotate},
                                 "material": _unlit((1, 1, 1))}]}
            images.append(render_buffers(_scene(data, "tiny_sphere"))[1])
        if not np.array_equal(images[0], images[1]):
            wrong += int(np.any(images[0] != images[1], axis=2).sum())
            details.append(f"sphere (rotate {rotate}): 1e-6 px across draws "
                           f"{_pixels(images[0].max(axis=2) > 0)}, 0.3 px across draws "
                           f"{_pixels(images[1].max(axis=2) > 0)}")
    figure = f"{wrong} pixels differ; {len(singles) * 2} triangles, 4 rosettes, 2 spheres"
    return _result("tiny triangles (1e-6 px)", "exact cover; same image as well-scaled",
                   figure, wrong == 0, details)


def _world_scene(k, offset=0.0):
    """A lit scene (phong, gouraud, flat; ambient, directional and point lights) with
    every length multiplied by k and then moved by ``offset`` along x."""
    o = np.array([offset, 0.0, 0.0])

    def at(p):
        return list(map(float, k * np.asarray(p, dtype=np.float64) + o))

    def obj(primitive, translate, scale, material, rotate=(0, 0, 0)):
        return {"primitive": primitive, "material": material,
                "transform": {"translate": at(translate), "rotate": list(rotate),
                              "scale": [k * s for s in scale]}}

    return {
        "image": {"width": 64, "height": 48},
        "camera": {"eye": at([2.5, 1.8, 4.2]), "target": at([0.0, 0.2, 0.0]), "fov": 50,
                   "near": 0.1 * k, "far": 50.0 * k},
        "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
                   {"type": "directional", "direction": [-1.0, -2.0, -1.5],
                    "color": [0.6, 0.6, 0.6]},
                   {"type": "point", "position": at([2.0, 3.0, 2.0]),
                    "color": [0.8, 0.8, 0.8], "attenuation": [1.0, 0.0, 0.0]}],
        "objects": [
            obj({"type": "sphere"}, [0, 0.2, 0], [1, 1, 1],
                {"shading": "phong", "specular": 0.5, "shininess": 40}),
            obj({"type": "box"}, [-1.5, -0.3, 0.5], [0.8, 0.8, 0.8],
                {"shading": "gouraud", "diffuse": [0.9, 0.4, 0.2], "specular": 0.3}),
            obj({"type": "plane", "size": 6.0}, [0, -0.8, 0], [1, 1, 1],
                {"shading": "flat", "diffuse": [0.3, 0.7, 0.3]}),
            obj({"type": "torus"}, [1.5, -0.2, -0.5], [0.7, 0.7, 0.7],
                {"shading": "phong", "diffuse": [0.2, 0.4, 0.9], "specular": 0.8}, (60, 0, 20)),
        ],
    }


#: Tolerance of the world-scale comparison: 8-bit levels per channel, and the fraction
#: of pixels allowed to differ at all (pixels whose centre lies on an edge to rounding).
WORLD_SCALE_LEVELS = 1
WORLD_SCALE_FRACTION = 0.002


def world_scale():
    """The same scene with every length (objects, camera, near/far, lights) times 1e7
    and 1e-7, and moved 1e7 along x, against the scene at scale 1."""
    _, base = render_buffers(_scene(_world_scene(1.0), "world"))
    details = []
    worst_level, worst_fraction = 0, 0.0
    nonfinite = 0
    for label, k, offset in (("x 1e7", 1e7, 0.0), ("x 1e-7", 1e-7, 0.0),
                             ("moved 1e7", 1.0, 1e7)):
        colour, image = render_buffers(_scene(_world_scene(k, offset), "world"))
        nonfinite += _nonfinite_count(colour)
        diff = np.abs(image.astype(int) - base.astype(int))
        level = int(diff.max())
        fraction = float(np.any(diff > 0, axis=2).mean())
        worst_level = max(worst_level, level)
        worst_fraction = max(worst_fraction, fraction)
        over = np.any(diff > WORLD_SCALE_LEVELS, axis=2)
        details.append(f"{label}: max difference {level} levels, {fraction:.4%} of pixels "
                       f"differ, {int(over.sum())} over {WORLD_SCALE_LEVELS} at {_pixels(over)}")
    passed = (worst_level <= WORLD_SCALE_LEVELS and worst_fraction <= WORLD_SCALE_FRACTION
              and nonfinite == 0)
    figure = (f"max {worst_level} levels, {worst_fraction:.3%} px differ, {nonfinite} NaN "
              f"(allowed {WORLD_SCALE_LEVELS}, {WORLD_SCALE_FRACTION:.1%})")
    return _result("world scale 1e7, 1e-7, offset 1e7", "same image as scale 1", figure,
                   passed, details)


# ----------------------------------------------------------------------------- shading

MIN_LENGTH = 1e-20      # the contract's "no direction" length (renderer/tolerances.py)


def _unit(v):
    v = np.asarray(v, dtype=np.float64)
    m = np.abs(v).max()
    if m == 0:
        return v * 0.0
    v = v / m
    return v / math.sqrt(float(v @ v))


def phong_reference(p, n, v, material, lights):
    """The contract's Phong model (renderer/shading.py's docstring) in float64 numpy,
    from the scene's own lights and material: p, n, v (..., 3) positions, unit normals,
    unit view vectors. D = ambient ka + sum C kd max(N.L, 0), S = sum C ks max(R.V, 0)^n
    where N.L > 0 (0^0 = 1), point lights attenuated by 1 / (c + l d + q d^2) and giving
    no light from where they stand (d < 1e-20). Returns D + S (..., 3)."""
    kd, ka, ks = material.diffuse, material.ambient, material.specular
    shin = material.shininess
    out = np.zeros(p.shape)
    for light in lights:
        c = np.asarray(light.color, dtype=np.float64)
        if light.type == "ambient":
            out += c * ka
            continue
        if light.type == "directional":
            L = np.broadcast_to(_unit(-np.asarray(light.direction)), p.shape)
            att = np.ones(p.shape[:-1])
        else:
            e = np.asarray(light.position) - p
            dist = np.sqrt((e * e).sum(axis=-1))
            with np.errstate(divide="ignore", invalid="ignore"):
                L = np.where((dist >= MIN_LENGTH)[..., None], e / dist[..., None], 0.0)
                a = light.attenuation
                att = 1.0 / (a[0] + a[1] * dist + a[2] * dist * dist)
        ndl = (n * L).sum(axis=-1)
        lit = ndl > 0
        if light.type == "point":
            att = np.where(dist >= MIN_LENGTH, att, 0.0)   # no light from where it stands
        r = 2.0 * ndl[..., None] * n - L
        rdv = np.maximum((r * v).sum(axis=-1), 0.0)
        spec = np.where(lit, np.power(rdv, shin), 0.0) if np.any(ks > 0) else 0.0 * ndl
        diff = np.where(lit, ndl, 0.0)
        with np.errstate(invalid="ignore"):
            out += (att * diff)[..., None] * c * kd + (att * spec)[..., None] * c * ks
    return out


def _ortho_plane(rotate, material, lights, width=64, height=48):
    """A plane facing the orthographic camera (eye (0, 0, 5), height 2) turned by
    ``rotate`` (after the 90 degrees that make it face +z), and per pixel centre the
    world point it shows and its unit normal (float64, ray against the plane)."""
    rot = [90.0 + rotate[0], rotate[1], rotate[2]]
    data = {"image": {"width": width, "height": height},
            "camera": {"projection": "orthographic", "eye": [0, 0, 5], "target": [0, 0, 0],
                       "height": 2.0},
            "lights": lights,
            "objects": [{"primitive": {"type": "plane", "size": 6.0},
                         "transform": {"rotate": rot}, "material": material}]}
    model = transforms.model_matrix(np.zeros(3), np.array(rot), np.ones(3))
    n = _unit(model[:3, :3] @ np.array([0.0, 1.0, 0.0]))
    aspect = width / height
    xs = (2.0 * (np.arange(width) + 0.5) / width - 1.0) * aspect
    ys = 1.0 - 2.0 * (np.arange(height) + 0.5) / height
    gx, gy = np.meshgrid(xs, ys)
    gz = -(n[0] * gx + n[1] * gy) / n[2]
    return data, np.stack([gx, gy, gz], axis=-1), n


_SHADING_LIGHTS = [
    {"type": "ambient", "color": [0.1, 0.1, 0.1]},
    {"type": "directional", "direction": [-0.2, -0.3, -1.0], "color": [0.7, 0.7, 0.7]},
    {"type": "point", "position": [0.3, 0.2, 0.6], "attenuation": [1.0, 0.5, 0.25]},
    {"type": "point", "position": [-0.2, 0.1, -0.5], "color": [0.5, 0.5, 0.5]},
]
#: Largest difference allowed between the float colour buffer and the float64 formula.
SHADING_TOLERANCE = 1e-5


def _shading_error(rotate, material, lights):
    data, p, n = _ortho_plane(rotate, material, lights)
    scene = _scene(data, "shading")
    colour, _ = render_buffers(scene)
    obj = scene.objects[0]
    v = np.broadcast_to(_unit(np.asarray(scene.camera.eye) - scene.camera.target), p.shape)
    ref = phong_reference(p, np.broadcast_to(n, p.shape), v, obj.material, scene.lights)
    err = np.abs(colour.astype(np.float64) - ref)
    return colour, ref, err


def shading_shininess():
    """Phong per pixel with shininess 0 (S = C ks wherever N.L > 0), 1 and 1e4 on a
    plane under an orthographic camera, flat and tilted: finite and equal to the
    formula within SHADING_TOLERANCE."""
    worst = 0.0
    nonfinite = 0
    details = []
    for shininess in (0.0, 1.0, 1e4):
        for rotate in ((0.0, 0.0, 0.0), (-25.0, 20.0, 10.0)):
            material = {"shading": "phong", "diffuse": [0.7, 0.5, 0.3],
                        "specular": [0.6, 0.6, 0.6], "shininess": shininess}
            colour, ref, err = _shading_error(rotate, material, _SHADING_LIGHTS)
            nonfinite += _nonfinite_count(colour)
            e = float(np.nanmax(err)) if np.isfinite(err).any() else math.inf
            worst = max(worst, e)
            if not e <= SHADING_TOLERANCE:
                where = np.unravel_index(int(np.nanargmax(err)), err.shape)[:2]
                details.append(f"shininess {shininess:g}, tilt {rotate}: error {e:.3g} at "
                               f"{where}: got {colour[where].tolist()}, formula "
                               f"{ref[where].round(6).tolist()}")
    figure = f"max error {worst:.2g} (allowed {SHADING_TOLERANCE:g}), {nonfinite} NaN; 6 renders"
    return _result("shading: shininess 0, 1, 1e4", "finite, = Phong formula", figure,
                   worst <= SHADING_TOLERANCE and nonfinite == 0, details)


def _grid_mesh(n=4, size=2.0):
    """A flat n x n grid of quads in the plane z = 0, counter-clockwise seen from +z."""
    t = np.linspace(-size / 2, size / 2, n + 1)
    gx, gy = np.meshgrid(t, t)
    verts = np.c_[gx.ravel(), gy.ravel(), np.zeros(gx.size)]
    faces = []
    for r in range(n):
        for c in range(n):
            a, b, d, e = r * (n + 1) + c, r * (n + 1) + c + 1, (r + 1) * (n + 1) + c, \
                (r + 1) * (n + 1) + c + 1
            faces += [(a, b, e), (a, e, d)]
    return verts, faces


def shading_zero_normals():
    """An OBJ with ``vn 0 0 0`` at every corner (and at every other one) shades exactly
    as the same OBJ without normals (the loader's rule: a zero-length vn gets the
    smooth normal), flat, gouraud and phong; normals that cancel in the interpolation
    (vn (0, 0, 1) and (0, 0, -1) at neighbours) give finite colours."""
    verts, faces = _grid_mesh()
    nv = len(verts)
    differ = nonfinite = 0
    details = []
    with _tempdir() as tmp:
        _write_obj(tmp / "none.obj", verts, faces)
        _write_obj(tmp / "zero.obj", verts, faces, normals=np.zeros((nv, 3)))
        half = np.zeros((nv, 3))
        half[::2] = (0.0, 0.0, 1.0)
        _write_obj(tmp / "half.obj", verts, faces, normals=half)
        flip = np.zeros((nv, 3))
        flip[:, 2] = np.where(np.arange(nv) % 2 == 0, 1.0, -1.0)
        _write_obj(tmp / "cancel.obj", verts, faces, normals=flip)
        for mode in ("flat", "gouraud", "phong"):
            buffers = {}
            for mesh in ("none", "zero", "half", "cancel"):
                data = {"image": {"width": 48, "height": 40},
                        "camera": {"eye": [0.4, -0.6, 3.0], "target": [0, 0, 0], "fov": 50},
                        "lights": _SHADING_LIGHTS,
                        "objects": [{"mesh": f"{mesh}.obj",
                                     "material": {"shading": mode, "specular": 0.5,
                                                  "shininess": 20}}]}
                buffers[mesh] = render_buffers(_scene(data, "zero_normals", tmp))[0]
                nonfinite += _nonfinite_count(buffers[mesh])
            for mesh in ("zero", "half"):
                if not np.array_equal(buffers[mesh], buffers["none"]):
                    bad = np.any(buffers[mesh] != buffers["none"], axis=2)
                    differ += int(bad.sum())
                    details.append(f"{mode}, {mesh}.obj differs from no vn at {_pixels(bad)}")
    figure = f"{differ} pixels differ from no-vn, {nonfinite} NaN; 12 renders"
    return _result("shading: zero-length normals (vn 0 0 0)",
                   "finite; = smooth normals (loader's rule)", figure,
                   differ == 0 and nonfinite == 0, details)


def shading_light_at_surface():
    """A point light exactly at a surface point: on a plane facing the camera and on a
    tilted one (the light at the point a pixel centre shows), phong; and at a mesh
    vertex, gouraud, with constant, linear and quadratic attenuation. Every colour
    finite and equal to the formula (the light lies in the surface, so N.L = 0: it adds
    nothing anywhere, and at its own point the contract says no light)."""
    worst = 0.0
    nonfinite = errors = 0
    details = []
    material = {"shading": "phong", "diffuse": [0.7, 0.5, 0.3], "specular": 0.6,
                "shininess": 30}
    for rotate in ((0.0, 0.0, 0.0), (-25.0, 20.0, 10.0)):
        _, p, _ = _ortho_plane(rotate, material, [])
        at = p[13, 20]
        for attenuation in ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]):
            lights = [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
                      {"type": "point", "position": at.tolist(), "attenuation": attenuation}]
            try:
                colour, ref, err = _shading_error(rotate, material, lights)
            except Exception as exc:     # noqa: BLE001 - a crash is the finding
                errors += 1
                details.append(f"phong, tilt {rotate}, attenuation {attenuation}: "
                               f"{type(exc).__name__}: {exc}")
                continue
            nonfinite += _nonfinite_count(colour)
            e = float(np.max(np.where(np.isfinite(err), err, np.inf)))
            worst = max(worst, e)
            if not e <= SHADING_TOLERANCE:
                where = np.unravel_index(int(np.argmax(np.where(np.isfinite(err), err,
                                                                np.inf))), err.shape)[:2]
                details.append(f"phong, tilt {rotate}, attenuation {attenuation}, light at "
                               f"pixel (13, 20): error {e:.3g} at {tuple(map(int, where))}: "
                               f"got {colour[where].tolist()}, formula "
                               f"{ref[where].round(6).tolist()}")
    # Gouraud: the light exactly at a vertex of the mesh.
    with _tempdir() as tmp:
        verts, faces = _grid_mesh()
        _write_obj(tmp / "grid.obj", verts, faces)
        for attenuation in ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]):
            data = {"image": {"width": 48, "height": 40},
                    "camera": {"eye": [0.0, -1.0, 3.0], "target": [0, 0, 0], "fov": 60},
                    "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
                               {"type": "point", "position": verts[12].tolist(),
                                "attenuation": attenuation}],
                    "objects": [{"mesh": "grid.obj", "material": dict(material,
                                                                      shading="gouraud")}]}
            try:
                colour, _ = render_buffers(_scene(data, "light_at_vertex", tmp))
            except Exception as exc:     # noqa: BLE001
                errors += 1
                details.append(f"gouraud, light at vertex {verts[12].tolist()}, attenuation "
                               f"{attenuation}: {type(exc).__name__}: {exc}")
                continue
            nonfinite += _nonfinite_count(colour)
            # Only the ambient term: 0.1 * diffuse wherever the mesh is drawn.
            drawn = colour.max(axis=2) > 0
            e = float(np.abs(colour[drawn] - 0.1 * np.array([0.7, 0.5, 0.3])).max())
            worst = max(worst, e)
            if not e <= SHADING_TOLERANCE:
                details.append(f"gouraud, attenuation {attenuation}: error {e:.3g}")
    figure = f"max error {worst:.2g}, {nonfinite} NaN, {errors} renders raised; 7 renders"
    return _result("shading: point light at the surface", "finite, = formula, no crash",
                   figure, worst <= SHADING_TOLERANCE and nonfinite == 0 and errors == 0,
                   details)


# ----------------------------------------------------------------------------- input errors


def _cli(*args):
    """Run the ``scanline`` command line as a user does, in a process of its own:
    (exit code, lines of standard output and error). A process rather than an import,
    so that diagnostics never import the command line that imports them."""
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "renderer.cli.main", *map(str, args)],
                          stdin=subprocess.DEVNULL, capture_output=True, text=True,
                          timeout=300)
    return done.returncode, (done.stdout + done.stderr).strip().splitlines()


def _one_line_error(code, lines, *fragments):
    return (code == 2 and len(lines) == 1 and lines[0].startswith("error: ")
            and all(f in lines[0] for f in fragments))


def _scene_yaml(path, data):
    import yaml

    path.write_text(yaml.safe_dump(data, sort_keys=False))


def light_direction_zero():
    """A directional light with direction [0, 0, 0] is a scene error: one line naming
    the file and key, exit 2, from ``scanline render`` and ``scanline validate``, and a
    SceneError from the loader."""
    details = []
    ok = True
    shown = ""
    with _tempdir() as tmp:
        data = {"image": {"width": 16, "height": 12},
                "lights": [{"type": "directional", "direction": [0, 0, 0]}],
                "objects": [{"primitive": {"type": "sphere"}}]}
        path = tmp / "zero_light.yaml"
        _scene_yaml(path, data)
        for args in (("render", path, "-o", tmp / "out.png"), ("validate", path)):
            code, lines = _cli(*args)
            text = " | ".join(lines).replace(str(tmp) + "/", "")
            if not _one_line_error(code, lines, "zero_light.yaml", "lights[0].direction",
                                   "non-zero"):
                ok = False
                details.append(f"scanline {args[0]}: exit {code}, output {text!r}")
            shown = text
        if (tmp / "out.png").exists():
            ok = False
            details.append("an image was written")
        try:
            scene_from_dict(data, source="zero_light.yaml")
            ok = False
            details.append("scene_from_dict accepted the zero direction")
        except SceneError as err:
            if "lights[0].direction" not in str(err):
                ok = False
                details.append(f"SceneError does not name the key: {err}")
    return _result("zero light direction", "scene error: one line, exit 2",
                   f"exit 2: {shown}" if ok else "not a one-line exit-2 error", ok, details)


def light_direction_scale():
    """Directional lights whose direction is tiny (1e-200) or huge (1e200) but not zero:
    either a scene error, or the same light as the unit direction (the contract
    normalises it): finite colours and the same image."""
    base = {"image": {"width": 48, "height": 40},
            "camera": {"eye": [0, 0, 4], "target": [0, 0, 0]},
            "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
                       {"type": "directional", "direction": [1.0, -2.0, -1.0]}],
            "objects": [{"primitive": {"type": "sphere"},
                         "material": {"shading": "phong", "specular": 0.5}}]}
    ref, _ = render_buffers(_scene(base, "light_scale"))
    details = []
    bad = 0
    for k in (1e-200, 1e-170, 1e170, 1e200):
        data = dict(base, lights=[base["lights"][0],
                                  {"type": "directional", "direction": [k, -2 * k, -k]}])
        try:
            scene = _scene(data, "light_scale")
        except SceneError:
            continue                        # refusing it is allowed
        with np.errstate(all="ignore"):
            colour, _ = render_buffers(scene)
        nan = _nonfinite_count(colour)
        finite = np.isfinite(colour)
        err = float(np.abs(colour - ref)[finite].max()) if finite.any() else 0.0
        if nan or not err <= 1e-6:
            bad += 1
            with np.errstate(all="ignore"):
                packed = shading.light_tables(scene.lights)[1][0, :3].tolist()
            details.append(f"direction {k:g} * [1, -2, -1]: {nan} of {colour.size} values "
                           f"NaN, finite ones off by up to {err:.3g} from the unit "
                           f"direction's image (packed L = {packed})")
    figure = f"{bad} of 4 scales wrong"
    return _result("light direction 1e-200 .. 1e200", "finite, = unit direction (or error)",
                   figure, bad == 0, details)


#: OBJ files with a non-finite value: (file text, expected message after the file name).
NONFINITE_OBJ = {
    "nan_vertex.obj": ("v 0 0 0\nv nan 1 0\nv 1 0 0\nf 1 2 3\n", "line 2: vertex 2 is not finite"),
    "inf_vertex.obj": ("# a comment\n\nv 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n",
                       "line 5: vertex 3 is not finite"),
    "neg_inf_vertex.obj": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv -inf 0 0\nf 1 2 3\nf 2 3 4\n",
                           "line 4: vertex 4 is not finite"),
    "overflow_vertex.obj": ("v 0 0 0\nv 1e400 0 0\nv 0 1 0\nf 1 2 3\n",
                            "line 2: vertex 2 is not finite"),
    "nan_normal.obj": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn NaN 0 1\nf 1//1 2//2 3//1\n",
                       "line 5: normal 2 is not finite"),
}


def nonfinite_vertices():
    """OBJ files with NaN or inf coordinates: a MeshError naming the file, line and
    vertex; through a scene, a SceneError naming the object's mesh key too; through
    ``scanline render``, that one line and exit 2."""
    from ..meshes import load_mesh

    bad = 0
    details = []
    with _tempdir() as tmp:
        for name, (text, expected) in NONFINITE_OBJ.items():
            (tmp / name).write_text(text)
            want = f"{name}: {expected}"
            try:
                load_mesh(tmp / name)
                got = "loaded without error"
            except MeshError as err:
                got = str(err)
            data = {"objects": [{"mesh": name}]}
            try:
                scene_from_dict(data, source="nonfinite.yaml", base_dir=tmp)
                scene_got = "loaded without error"
            except SceneError as err:
                scene_got = str(err)
            _scene_yaml(tmp / "nonfinite.yaml", data)
            code, lines = _cli("render", tmp / "nonfinite.yaml", "-o", tmp / "out.png")
            scene_want = f"nonfinite.yaml: objects[0].mesh: {want}"
            ok = (got == want and scene_got == scene_want
                  and _one_line_error(code, lines, scene_want))
            if not ok:
                bad += 1
                shown = " | ".join(lines).replace(str(tmp) + "/", "")
                details.append(f"{name}: load_mesh {got!r}, scene {scene_got!r}, CLI exit "
                               f"{code} {shown!r}; expected {want!r}")
    first, (_, message) = next(iter(NONFINITE_OBJ.items()))
    figure = (f"{len(NONFINITE_OBJ) - bad} of {len(NONFINITE_OBJ)} files right, "
              f"e.g. '{first}: {message}'")
    return _result("NaN / inf in mesh vertices", "error names file, line, vertex; exit 2",
                   figure, bad == 0, details)


# ----------------------------------------------------------------------------- textures

_FILTERS = ("nearest", "bilinear", "trilinear")
_WRAPS = ("repeat", "mirror", "clamp")


def _texture_table(images):
    """Every image under every filter and wrap, packed: (pack arrays, index by
    (image index, filter, wrap))."""
    found, index = [], {}
    for k, image in enumerate(images):
        for f in _FILTERS:
            for w in _WRAPS:
                index[k, f, w] = len(found)
                found.append(textures.make_texture(image, f, w, name=f"image {k}"))
    return textures.pack(found).arrays, index


def _sample(arrays, t, u, v, d=(0.0, 0.0, 0.0, 0.0)):
    return np.array(textures.sample(*arrays, t, float(u), float(v), *map(float, d)))


def _frac(x):
    return x - math.floor(x)


def _wrapped(x, wrap):
    """Where wrap mode ``wrap`` sends coordinate x (GL's rule, float64)."""
    if wrap == "repeat":
        return _frac(x)
    if wrap == "mirror":
        return _frac(x) if math.floor(x) % 2 == 0 else 1.0 - _frac(x)
    return min(max(x, 0.0), 1.0)


#: Integer parts added to fractional texture coordinates (up to 1e6, negative too).
UV_OFFSETS = (0.0, 1.0, 7.0, -1.0, -2.0, -1000.0, 65536.0, 999999.0, -1e6, 1e6)


def texture_large_uv(n=12, seed=5):
    """u, v up to 1e6 and negative: the sampler at u, v against itself at the
    coordinates the wrap mode sends them to (repeat: the fractional part; mirror: it or
    one minus it; clamp: [0, 1]) for nearest, bilinear and trilinear (a fixed level of
    detail between levels 1 and 2), on a 16 x 16 and a 5 x 3 image. Allowed: 8 ulp of
    max(|u|, |v|, 1) times the size, the rounding that u itself carries (u W - 1/2 is
    rounded at that ulp); nearest must pick the same texel. And a textured quad through
    the pipeline with its UVs moved by 1e6, -1e6, ... against the same quad at 0."""
    rng = np.random.default_rng(seed)
    images = [rng.random((16, 16, 3)).astype(np.float32), rng.random((3, 5, 3)).astype(np.float32)]
    arrays, index = _texture_table(images)
    worst = 0.0          # error over the allowed rounding
    derivs = (3.0 / 16, 0.5 / 16, 0.2 / 16, 2.5 / 16)
    details = []
    for _ in range(n):
        fu, fv = rng.random(2)
        for ou, ov in zip(UV_OFFSETS, np.roll(UV_OFFSETS, 3)):
            u, v = ou + fu, ov + fv
            for (k, f, w), t in index.items():
                d = derivs if f == "trilinear" else (0.0, 0.0, 0.0, 0.0)
                got = _sample(arrays, t, u, v, d)
                want = _sample(arrays, t, _wrapped(u, w), _wrapped(v, w), d)
                size = max(images[k].shape[:2])
                allowed = 8.0 * float(np.spacing(max(abs(u), abs(v), 1.0) * size))
                if f == "nearest":
                    allowed = 0.0
                err = float(np.abs(got - want).max())
                ratio = err / allowed if allowed else (math.inf if err else 0.0)
                worst = max(worst, ratio)
                if ratio > 1.0 and len(details) < 6:
                    details.append(f"{images[k].shape[1]}x{images[k].shape[0]} {f} {w} at "
                                   f"({u!r}, {v!r}): {got.tolist()} vs {want.tolist()} "
                                   f"(allowed {allowed:.2g})")
    pipe_err, pipe_details = _large_uv_pipeline(rng)
    details += pipe_details
    passed = worst <= 1.0 and pipe_err <= 1e-4
    figure = (f"sampler: worst {worst:.2f} of the allowed rounding; pipeline max diff "
              f"{pipe_err:.2g} (<= 1e-4); {n * len(UV_OFFSETS) * len(index)} samples")
    return _result("textures: u, v to +-1e6", "sample like their fractional part", figure,
                   passed, details)


def _write_png(path, texels):
    """An (h, w, 3) texel array in [0, 1], rows bottom to top, as an 8-bit PNG."""
    from PIL import Image

    rgb = np.floor(np.asarray(texels)[::-1] * 255.0 + 0.5).astype(np.uint8)
    Image.fromarray(rgb, "RGB").save(path)


def _large_uv_pipeline(rng):
    base = np.array([[0.2, 0.1], [1.7, 0.3], [1.5, 1.9], [0.1, 1.4]])
    quad = [(-1.0, -0.8, 0.0), (1.1, -0.9, 0.0), (0.9, 1.0, 0.0), (-1.2, 0.8, 0.0)]
    buffers = {}
    details = []
    with _tempdir() as tmp:
        _write_png(tmp / "t.png", 0.2 + 0.7 * rng.random((16, 16, 3)))
        for offset in ((0.0, 0.0), (1e6, -1e6), (-1e6 + 3.0, 12345.0), (65536.0, 65536.0)):
            name = f"quad_{len(buffers)}.obj"
            _write_obj(tmp / name, quad, [(0, 1, 2), (0, 2, 3)], uvs=base + offset)
            for filt in _FILTERS:
                data = {"image": {"width": 64, "height": 48},
                        "camera": {"eye": [0.6, -1.8, 2.2], "target": [0, 0, 0], "fov": 55},
                        "render": {"cull": "none"},
                        "objects": [{"mesh": name, "material": {
                            "shading": "unlit", "diffuse": [1, 1, 1],
                            "texture": {"image": "t.png", "filter": filt}}}]}
                buffers[offset, filt] = render_buffers(_scene(data, "large_uv", tmp))[0]
    worst = 0.0
    for (offset, filt), colour in buffers.items():
        err = float(np.abs(colour - buffers[(0.0, 0.0), filt]).max()) if _finite(colour) \
            else math.inf
        worst = max(worst, err)
        if err > 1e-4:
            details.append(f"quad UVs moved by {offset}, {filt}: differs by {err:.3g}")
    return worst, details


def texture_lod_extremes():
    """Level of detail for rho from 1e-300 to 1e300 (magnification to grazing angles):
    finite, and the trilinear sample finite and inside the texels' range; through the
    pipeline, a textured plane at a grazing angle (rho to the horizon) and under a camera
    1e-4 above it (rho ~ 1e-5): finite colours inside the texels' range."""
    rng = np.random.default_rng(9)
    image = (0.2 + 0.7 * rng.random((16, 16, 3))).astype(np.float32)
    arrays, index = _texture_table([image])
    t = index[0, "trilinear", "repeat"]
    lo, hi = float(image.min()), float(image.max())
    details = []
    bad = 0
    for e in (-300, -200, -160, -100, -10, -1, 0, 1, 10, 100, 160, 200, 300):
        rho = 10.0 ** e
        for d in ((rho / 16, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, rho / 16),
                  (rho / 16 / 3, rho / 16 / 2, -rho / 16 / 5, rho / 16)):
            lam = float(textures.lod(*arrays, t, *d))
            colour = _sample(arrays, t, 0.37, 0.61, d)
            ok = math.isfinite(lam) and _finite(colour) and bool(
                np.all((colour >= lo - 1e-7) & (colour <= hi + 1e-7)))
            if not ok:
                bad += 1
                if len(details) < 6:
                    details.append(f"rho {rho:g} (derivatives {d}): lambda {lam}, expected "
                                   f"log2(rho) = {math.log2(max(map(abs, d)) * 16):.4g}; "
                                   f"sample {colour.tolist()}")
    nonfinite = outside = 0
    with _tempdir() as tmp:
        _write_png(tmp / "t.png", image)
        texels = np.floor(image * 255.0 + 0.5) / 255.0
        lo8, hi8 = texels.min(axis=(0, 1)), texels.max(axis=(0, 1))
        views = (("grazing", [0.0, 0.02, 40.0], [0.0, 0.0, -60.0], 200.0, 200.0),
                 ("magnified", [0.013, 1e-4, 0.021], [0.0, 0.0, 0.0], 1.0, 1.0))
        for label, eye, target, size, scale in views:
            data = {"image": {"width": 64, "height": 48},
                    "camera": {"eye": eye, "target": target, "fov": 60,
                               "near": min(1e-5, 1e-5 * size), "far": 1000.0},
                    "render": {"cull": "none"},
                    "objects": [{"primitive": {"type": "plane", "size": size},
                                 "material": {"shading": "unlit", "diffuse": [1, 1, 1],
                                              "texture": {"image": "t.png",
                                                          "scale": [scale, scale]}}}]}
            colour, _ = render_buffers(_scene(data, "lod", tmp))
            covered = colour.max(axis=2) > 0
            nonfinite += _nonfinite_count(colour)
            shown = colour[covered]
            out = int(np.any((shown < lo8 - 1e-6) | (shown > hi8 + 1e-6), axis=1).sum())
            outside += out
            if out or not covered.any():
                details.append(f"{label}: {out} of {int(covered.sum())} covered pixels "
                               f"outside the texels' range")
    figure = (f"{bad} of 39 lod/sample checks bad; renders: {nonfinite} NaN, {outside} px "
              f"out of range")
    return _result("textures: lod, rho 1e-300 .. 1e300", "lambda and colours finite, in range",
                   figure, bad == 0 and nonfinite == 0 and outside == 0, details)


def texture_1x1():
    """1 x 1 textures sample to their texel everywhere (any u, v including 1e300, inf
    and NaN, any derivatives, every filter and wrap); 1 x 7 and 7 x 1 ones stay in
    their range; a phong sphere textured 1 x 1 equals the untextured sphere whose
    diffuse and ambient are the texel (float buffers within 1e-6)."""
    texel = np.array([[[0.3, 0.6, 0.9]]], np.float32)
    rng = np.random.default_rng(13)
    thin = [(0.2 + 0.7 * rng.random((1, 7, 3))).astype(np.float32),
            (0.2 + 0.7 * rng.random((7, 1, 3))).astype(np.float32)]
    arrays, index = _texture_table([texel] + thin)
    coords = (0.0, 0.25, 1.0, -1.0, 1e6 + 0.3, -1e6 - 0.7, 1e300, -1e300, math.inf,
              -math.inf, math.nan)
    derivs = ((0.0, 0.0, 0.0, 0.0), (1e-300, 0.0, 0.0, 1e-300), (0.3, 0.1, 0.0, 2.0),
              (1e6, 0.0, 0.0, 1e6), (1e300, 1e300, 1e300, 1e300))
    worst = 0.0
    bad = 0
    details = []
    for (k, f, w), t in index.items():
        image = ([texel] + thin)[k]
        lo, hi = image.min(axis=(0, 1)), image.max(axis=(0, 1))
        pairs = list(zip(coords, coords)) + list(zip(coords, coords[3:] + coords[:3]))
        for u, v in pairs:
            for d in derivs:
                got = _sample(arrays, t, u, v, d)
                if k == 0:
                    err = float(np.abs(got - texel[0, 0]).max()) if _finite(got) else math.inf
                    worst = max(worst, err)
                    wrong = not err <= 1e-12
                else:
                    wrong = not (_finite(got) and np.all(got >= lo - 1e-7)
                                 and np.all(got <= hi + 1e-7))
                if wrong:
                    bad += 1
                    if len(details) < 6:
                        details.append(f"{image.shape[1]}x{image.shape[0]} {f} {w} at "
                                       f"({u}, {v}), derivatives {d}: {got.tolist()}")
    pipe = 0.0
    with _tempdir() as tmp:
        _write_png(tmp / "one.png", np.array([[[0.8, 0.4, 0.2]]]))
        c = np.array([204, 102, 51], np.float32) / np.float32(255.0)   # the loaded texel
        lights = [{"type": "ambient", "color": [0.2, 0.2, 0.2]},
                  {"type": "point", "position": [2.0, 2.0, 3.0]}]
        base = {"image": {"width": 48, "height": 40},
                "camera": {"eye": [0.5, 0.8, 3.0], "target": [0, 0, 0], "fov": 50},
                "lights": lights}
        plain = dict(base, objects=[{"primitive": {"type": "sphere"}, "material": {
            "shading": "phong", "diffuse": c.astype(float).tolist(), "specular": 0.5}}])
        ref, _ = render_buffers(_scene(plain, "tex1x1", tmp))
        for f in _FILTERS:
            data = dict(base, objects=[{"primitive": {"type": "sphere"}, "material": {
                "shading": "phong", "diffuse": [1, 1, 1], "specular": 0.5,
                "texture": {"image": "one.png", "filter": f}}}])
            colour, _ = render_buffers(_scene(data, "tex1x1", tmp))
            err = float(np.abs(colour - ref).max()) if _finite(colour) else math.inf
            pipe = max(pipe, err)
            if err > 1e-6:
                details.append(f"sphere with a 1x1 {f} texture: differs by {err:.3g}")
    figure = (f"1x1 max error {worst:.2g}, {bad} bad samples of "
              f"{len(index) * 2 * len(coords) * len(derivs)}; sphere {pipe:.2g} (<= 1e-6)")
    return _result("textures: 1x1 (and 1xN)", "samples = the texel; sphere = untextured",
                   figure, bad == 0 and pipe <= 1e-6, details)


def _precision_scenes(tmp):
    """(label, scene) pairs for precision_samples: one scene with each kind of shading, a
    trilinear texture and a procedural one (one kernel variant to compile per sample
    type), and the same scene supersampled."""
    _write_png(tmp / "grad.png", np.linspace(0, 1, 8 * 8 * 3).reshape(8, 8, 3))
    lights = [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
              {"type": "directional", "direction": [-1, -1, -1], "color": [0.8, 0.8, 0.7]},
              {"type": "point", "position": [1.5, 1.0, 2.0], "color": [0.5, 0.5, 0.6]}]
    objects = [
        ({"type": "sphere", "radius": 0.6}, [-1.2, 0.6, 0],
         {"shading": "phong", "specular": 0.6, "shininess": 40}),
        ({"type": "torus", "major_radius": 0.5, "minor_radius": 0.2}, [0.2, 0.7, 0],
         {"shading": "gouraud", "specular": 0.4}),
        ({"type": "cube", "size": 0.8}, [1.3, 0.5, 0], {"shading": "flat"}),
        ({"type": "plane", "size": 4.0}, [0, -0.4, 0],
         {"shading": "phong", "texture": {"image": "grad.png", "filter": "trilinear",
                                          "scale": [6, 6]}}),
        ({"type": "sphere", "radius": 0.5}, [0, -0.1, 0.8],
         {"shading": "phong", "texture": {"procedural": "marble"}}),
    ]
    data = {"image": {"width": 96, "height": 64},
            "camera": {"eye": [0.4, 1.6, 4.0], "target": [0, 0.1, 0], "fov": 50},
            "lights": lights,
            "objects": [{"primitive": prim, "transform": {"translate": at}, "material": mat}
                        for prim, at, mat in objects]}
    sampled = dict(data, render={"samples": 3})
    return [("every shading", _scene(data, "precision", tmp)),
            ("every shading, 3x3 samples", _scene(sampled, "precision", tmp))]


def precision_samples():
    """Single against double precision: the kernels compute in float64 and store each
    colour sample as float32. With a float64 sample buffer instead, every float32 sample
    is exactly the float64 one rounded to float32 (so within 2^-24 relative) and the
    8-bit images differ by at most 1 level (only where 255 c lies within about 1e-5 of a
    rounding boundary)."""
    not_rounded = 0
    worst_level = 0
    differing = 0
    pixels = 0
    details = []
    with _tempdir() as tmp:
        for label, scene in _precision_scenes(tmp):
            c32, img32 = render_buffers(scene)
            c64, img64 = render_buffers(scene, np.float64)
            if np.mean(np.any(img32 != img32[0, 0], axis=2)) < 0.05:
                not_rounded += 1     # a scene that shows nothing would prove nothing
                details.append(f"{label}: the object covers under 5% of the image")
            bad = int(np.sum(c32 != c64.astype(np.float32)))
            level = int(np.abs(img32.astype(int) - img64.astype(int)).max())
            not_rounded += bad
            worst_level = max(worst_level, level)
            differing += int(np.any(img32 != img64, axis=2).sum())
            pixels += img32.shape[0] * img32.shape[1]
            if bad or level > 1:
                details.append(f"{label}: {bad} float32 samples are not the float64 ones "
                               f"rounded, 8-bit images differ by up to {level}")
    figure = (f"{not_rounded} samples not the rounded float64 ones; 8-bit: max "
              f"{worst_level} level (allowed 1), {differing} of {pixels} px differ; 2 scenes")
    return _result("precision: float32 samples vs float64", "float32 = rounded float64; "
                   "images within 1 level", figure, not_rounded == 0 and worst_level <= 1,
                   details)


# ============================================================================= running

#: Every case, in the order the table lists them.
CASES = (
    degenerate_kernel, degenerate_pipeline, sliver_coverage, sliver_fans, coverage_random,
    watertight_sphere, watertight_torus, depth_precision, eye_plane, camera_inside,
    huge_triangles_kernel, huge_triangles_pipeline, tiny_triangles, world_scale,
    shading_shininess, shading_zero_normals, shading_light_at_surface, light_direction_zero,
    light_direction_scale, nonfinite_vertices, texture_large_uv, texture_lod_extremes,
    texture_1x1, precision_samples,
)


def run_case(case):
    """Run one case; an exception becomes a failed Result naming it (for the table)."""
    import warnings

    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            return case()
    except Exception as exc:     # noqa: BLE001 - reported as the case's verdict
        doc = (case.__doc__ or "").strip().splitlines()
        return _result(case.__name__.replace("_", " "), doc[0] if doc else "runs",
                       f"raised {type(exc).__name__}: {exc}", False)
