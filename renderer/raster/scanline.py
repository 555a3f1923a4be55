"""The raster kernel: one triangle at a time, as the classic scanline rasteriser draws it.

``raster_kernel(variant)`` builds the band kernel of a scene's Variant. It reads top to
bottom as the stages of the pipeline, each a small function of its own here:

1. **triangle setup** (:func:`sort_by_y`, :func:`plane_gradient`): the vertices sorted
   by y (a on top, c at the bottom, b in between), what the material runs, and the plane
   gradients of every interpolant the triangle uses;
2. **edge walking** (:func:`edge_setup`, :func:`span_ends`): the long edge a-c and the
   short edges a-b then b-c walked one scanline at a time by their slopes dx/dy, and the
   ends of each span settled by the exact edge functions;
3. **span interpolation** (:func:`span_offset`, :func:`perspective_w`,
   :func:`attribute`, :func:`uv_derivatives`, :func:`unit_vector`,
   :func:`view_toward`): every interpolant at every pixel centre of the span, divided by
   q = 1/w, the texture coordinates' derivatives, the unit normal, the unit view vector;
4. **depth test** (:func:`depth_test`);
5. **lighting** (:func:`triangle_light`, :func:`vertex_light`, shading.light_span a
   span at a time and :func:`span_light`, or shading.light_terms a pixel at a time);
6. **texel fetch** (textures.lod_span and textures.sample_span a span at a time,
   textures.sample_level, textures.sample, procedural.evaluate_at), and the colour
   written.

Pixel centres sit at (i + 0.5, j + 0.5). The fill rule is the top-left rule: a scanline
j is covered when y_top <= j + 0.5 < y_bottom, a pixel when x_L <= i + 0.5 < x_R. The
walked x of an edge is within rounding of the true edge, so the pixels at the ends of a
span are settled by the edge's own edge function, evaluated at their centres: a centre
exactly on an edge shared by two triangles is on the left edge of one (in) and the right
edge of the other (out), whatever the rounding of the slopes, so a closed mesh has no
cracks and no pixel drawn twice.

Interpolants are planes over the screen: f(x, y) = f_a + df/dx (x - x_a) + df/dy (y - y_a)
with gradients from the triangle's three vertices. Depth is z/w (NDC depth, linear in
screen space). Attributes arrive divided by w, together with q = 1/w, and are divided back
per pixel: perspective-correct interpolation (Heckbert and Moreton, "Interpolation for
polygon texture mapping and shading", 1991). With ``perspective_correct: false`` they
arrive undivided and are used as interpolated (affine).

One index space: a :class:`SpanRows` names the rows of a span. Row r of the interpolant
arrays (value at a, d/dx, d/dy, value on the scanline) and row r of the span table hold
the same quantity (depth and q, then the attribute slots of the variant's Layout), and
the scratch rows of a span (x - x_a, w, the derivatives, the view vector, ...) follow,
named there too.

One span path: each span stage computes one value of one pixel, with no branch and no
loop. A span is drawn in chunks of at most SPAN_CHUNK pixels (their rows of the span
table stay in L1); a long chunk runs each stage over the whole chunk, a pass per stage
(:func:`interpolate_span`), which LLVM vectorises; a short one (where a pass per stage
costs more than it saves) runs the same stages a pixel at a time and skips the pixels
that fail the depth test. Both give the same bits.

The scene's choices (the shading kinds present, perspective or affine, z-buffer or
painter) are closure constants of the kernel, so each scene gets one compiled with exactly
the branches it uses (see renderer/variants.py): a stage the variant does not run is
never called, so never compiled. Inside a stage, the flags it needs arrive as the
Variant itself (a tuple of constants) and fold away once the stage is inlined.

Inputs: the kernel keeps its flat signature (the pipeline, renderer/precompile.py and
the tests call it so). Bundles are used where they cost nothing: ``interp`` = (fa,
dfdx, dfdy, cur), the interpolant planes of the current triangle (the thread's own
arrays), the SpanRows ``R`` and the Variant ``V`` (tuples of constants), the eye and
view direction as tuples of numbers. Every other stage takes the few arrays it reads,
or only numbers, and the per-pixel and per-triangle schedules are written out in the
kernel, calling the stages directly. That is for speed, measured: an inlined function
that takes arrays increfs them on entry and decrefs them on exit (Numba's reference
counting, atomic operations), and Numba removes such pairs only where nothing branches
or loops between them; on the arrays the threads share (screen, materials, the depth
buffer, the lights, the textures) the atomics also contend between cores. A
straight-line stage called per pixel costs nothing; functions with loops or calls,
called per pixel or per triangle with bundles of arrays, made heavy.yaml 1.4 times
slower and a flat and gouraud mesh 17 times slower in raster and shade.

Compile time: each stage is compiled, optimised and cached as a library of its own before
LLVM inlines it (a floor of about 0.1 s a function), so the stages only compiled code
calls have no CPython wrapper (``no_cpython_wrapper``), which is part of that floor.
Numba's IR inlining (``inline="always"``) instead was measured and does not pay: it
types and lowers every inlined body inside each kernel variant, and the kernel's own
compile grows by about what the stages' floors save (by more with the texture and
procedural functions inlined: a textured variant took 5 times as long).

Maps are named by kind (renderer/kinds.py) in the material table: a kind column and an
index column per map.
"""
import functools
import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .. import procedural, shading, textures
from ..kinds import TEX_IMAGE, TEX_NONE, TEX_PROCEDURAL
from ..shading import (MAT_ALPHA_CUTOFF, MAT_ALPHA_MAP, MAT_ALPHA_MAP_KIND, MAT_BLEND,
                       MAT_OPACITY)
from ..shading import (GOURAUD, MAT_BUMP_MAP, MAT_BUMP_MAP_KIND, MAT_BUMP_STRENGTH,
                       MAT_LIGHT_MAP, MAT_LIGHT_MAP_S, MAT_LIGHT_MAP_S_KIND, MAT_MODE,
                       MAT_NORMAL_MAP, MAT_NORMAL_MAP_KIND, MAT_NORMAL_MATRIX,
                       MAT_NORMAL_SPACE, MAT_SPECULAR_MAP, MAT_SPECULAR_MAP_KIND,
                       MAT_TEXTURE, MAT_TEXTURE_KIND, MATCAP, NORMAL_TANGENT, PHONG,
                       PHONG_MAP)
from ..tolerances import BAND_ROWS, MIN_NORMAL_LENGTH, MIN_SCREEN_AREA
from . import resolve
from .predicates import edge_sign

# Per-thread counters, by index.
COUNT_FRAGMENTS, COUNT_SHADED = 0, 1

_MAX_INTERP = 32
#: Spans at least this long run each span stage over the whole span (vectorised) and are
#: lit by shading.light_span; shorter ones run the same stages pixel by pixel. Both give
#: the same bits.
_SPAN_VECTOR_MIN = 16
#: A span is drawn in chunks of at most this many pixels, each through every span stage
#: before the next: the chunk's rows of the span table (30 to 40 rows of float64, 15 to
#: 20 kB) stay in the core's L1 cache between the stages' passes, where a whole
#: 1920-pixel span's rows (0.5 MB) would stream through L2 in every pass. Measured
#: (perf samples in the kernel, fill_plain, fill_textured, clipping): 32, 64 and 128
#: within the noise of each other, all faster than whole spans; 64 the best of them.
SPAN_CHUNK = 64

# Triangle kinds: what a triangle's material interpolates.
KIND_CONST = 0   # one colour per triangle (unlit, flat)
KIND_VCOLOR = 1  # colours interpolated (gouraud)
KIND_PIXEL = 2   # shaded per pixel (phong, phong_map, matcap)

#: The first two rows: depth z/w and q = 1/w. The attribute slots follow.
ROW_Z, ROW_Q, ROW_ATTR = 0, 1, 2


class SpanRows(NamedTuple):
    """The rows of a span, one index space for interpolants and span table (-1: absent).

    Rows z and q are interpolants only (the depth is tested as it is interpolated); the
    attribute rows are ROW_ATTR + the Layout's slot; the scratch rows follow.
    """

    z: int
    q: int
    col_d: int
    col_s: int
    uv: int
    obj: int
    normal: int
    pos: int
    tangent: int
    interp: int        # interpolant rows: [0, interp)
    const_range: tuple   # the interpolant rows of each triangle kind, past z and q
    vcolor_range: tuple
    pixel_range: tuple
    dx: int            # x - x_a of each pixel centre
    w: int             # 1/q (1 where nothing is divided)
    duv: int           # 4 rows: du/dx, dv/dx, du/dy, dv/dy
    view_vec: int      # 3 rows: the unit view vector
    light: int         # 6 rows: D and S of shading.light_span
    light_scratch: int  # 4 rows: shading.light_span's scratch
    lod: int           # 2 rows: textures.lod_span's mip level and blend weight
    size: int
    shadow: int = -1   # 1 row: a light's lit fraction in shading.light_span (shadows only)
    texel: int = -1    # 3 rows: the colour texture's texel, by textures.sample_span
    texel_scratch: int = -1   # 6 rows: textures.sample_span's scratch


def span_rows(layout, shadow=False):
    """The SpanRows of a variant's attribute Layout (with a shadow row if ``shadow``)."""

    def row(slot):
        return ROW_ATTR + slot if slot >= 0 else -1

    def rows(pair):
        return (ROW_ATTR + pair[0], ROW_ATTR + pair[1])

    at = ROW_ATTR + layout.size
    scratch = {}
    for name, height in (("dx", 1), ("w", 1), ("duv", 4), ("view_vec", 3), ("light", 6),
                         ("light_scratch", 4), ("lod", 2), ("shadow", 1 if shadow else 0),
                         ("texel", 3), ("texel_scratch", 6)):
        scratch[name] = at if height else -1
        at += height
    return SpanRows(z=ROW_Z, q=ROW_Q, col_d=row(layout.col_d), col_s=row(layout.col_s),
                    uv=row(layout.uv), obj=row(layout.obj), normal=row(layout.normal),
                    pos=row(layout.pos), tangent=row(layout.tangent),
                    interp=ROW_ATTR + layout.size, const_range=rows(layout.const_range),
                    vcolor_range=rows(layout.vcolor_range),
                    pixel_range=rows(layout.pixel_range), size=at, **scratch)


@njit(cache=True, no_cpython_wrapper=True)
def _kind(mode):
    """The triangle kind (KIND_*) of a shading mode."""
    if mode == GOURAUD:
        return KIND_VCOLOR
    if mode == PHONG or mode == PHONG_MAP or mode == MATCAP:
        return KIND_PIXEL
    return KIND_CONST


@njit(cache=True, no_cpython_wrapper=True)
def first_centre_at_or_after(v):
    """The smallest integer n with n + 0.5 >= v: the first pixel row (or column) whose
    centre is not before coordinate v. ceil(v - 0.5) up to its rounding, then made exact
    by comparing with the centre itself (n + 0.5 is exact)."""
    n = np.ceil(v - 0.5)   # a float: one conversion to int at the end, not a round trip
    if n - 0.5 >= v:
        n -= 1.0
    elif n + 0.5 < v:
        n += 1.0
    return int(n)


@njit(cache=True, nogil=True)
def clear_band(b, colour, depth, r, g, bl, zbuffer):
    """Clear the rows of band b: colour to (r, g, bl) (the background as the buffer
    holds it: float samples, or the 8-bit pixels of a bytes_out variant), depth (when
    ``zbuffer``) to +inf. The raster kernel clears each band just before it draws it,
    so the clearing is parallel and the band's rows (0.6 MB at 1920 wide) are still in
    the core's cache when its triangles test and write them."""
    height, width = colour.shape[0], colour.shape[1]
    for j in range(b * BAND_ROWS, min((b + 1) * BAND_ROWS, height)):
        row = colour[j]
        for i in range(width):
            row[i, 0] = r
            row[i, 1] = g
            row[i, 2] = bl
        if zbuffer:
            drow = depth[j]
            for i in range(width):
                drow[i] = np.inf


@njit(cache=True, no_cpython_wrapper=True)
def _mapped_normal(nx, ny, nz, tx, ty, tz, hand, mat, u, v, dudx, dvdx, dudy, dvdy, ox, oy,
                   oz, texels, levels, tex_table, tex_scales, proc, normal_map, bump_map,
                   tangent):
    """The shading normal after a material's normal map or bump map (if it has one).

    n : unit interpolated normal;  t, hand : the interpolated tangent and handedness
    (zero without ``tangent``). Tangent space: n' = T m_x + B m_y + N m_z with
    m = 2 texel - 1 and B = handedness * N x T, T made orthogonal to N (Gram-Schmidt). Object space:
    n' = (normal matrix) m. Bump map: n' = N - strength (dh/du T + dh/dv B), h the map's
    luminance (Blinn, "Simulation of wrinkled surfaces", 1978). A procedural bump map
    is a height field over object space: its gradient g goes to world space by the
    normal matrix and n' = N - strength (g - (g.N) N), its surface part.

    The outputs pass calls this a pixel at a time. The raster kernel writes the same
    schedule out in its own body, calling the stages below directly: a function that
    takes arrays and uses them inside branches (this one) makes Numba count their
    references at every call, two atomic operations per array, which were a third of a
    normal-mapped frame; the stages take numbers, or one array used unconditionally.
    """
    nm, nm_id, bm, bm_id = _map_kinds(mat, normal_map, bump_map)
    if nm == TEX_IMAGE:
        r, g, b = textures.sample(texels, levels, tex_table, tex_scales, nm_id, u, v,
                                  dudx, dvdx, dudy, dvdy)
        if int(mat[MAT_NORMAL_SPACE]) == NORMAL_TANGENT:
            return _tangent_normal(nx, ny, nz, tx, ty, tz, hand, r, g, b, tangent)
        return _object_normal(mat, r, g, b)
    if bm == TEX_IMAGE:
        hu, hv = textures.sample_height_gradient(texels, levels, tex_table, tex_scales,
                                                 bm_id, u, v)
        return _height_bumped(nx, ny, nz, tx, ty, tz, hand, hu, hv, mat[MAT_BUMP_STRENGTH],
                              tangent)
    if bm == TEX_PROCEDURAL:
        gx, gy, gz = procedural.height_gradient_at(proc, bm_id, ox, oy, oz)
        return _gradient_bumped(mat, nx, ny, nz, gx, gy, gz)
    return nx, ny, nz


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _map_kinds(mat, normal_map, bump_map):
    """(kind, index) of a material's normal map and of its bump map (TEX_NONE, -1 where
    the variant has none): which of _mapped_normal's stages its pixels run."""
    nm = int(mat[MAT_NORMAL_MAP_KIND]) if normal_map else TEX_NONE
    bm = int(mat[MAT_BUMP_MAP_KIND]) if bump_map else TEX_NONE
    return (nm, int(mat[MAT_NORMAL_MAP]) if normal_map else -1,
            bm, int(mat[MAT_BUMP_MAP]) if bump_map else -1)


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _tangent_frame(nx, ny, nz, tx, ty, tz, hand, tangent):
    """T made orthogonal to N (Gram-Schmidt) and B = handedness * N x T; without
    ``tangent``, T as given (zero) and B zero."""
    bx = by = bz = 0.0
    if tangent:
        d = tx * nx + ty * ny + tz * nz
        tx, ty, tz = shading.normalize3(tx - d * nx, ty - d * ny, tz - d * nz)
        sign = 1.0 if hand >= 0.0 else -1.0
        bx = sign * (ny * tz - nz * ty)
        by = sign * (nz * tx - nx * tz)
        bz = sign * (nx * ty - ny * tx)
    return tx, ty, tz, bx, by, bz


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _tangent_normal(nx, ny, nz, tx, ty, tz, hand, r, g, b, tangent):
    """A tangent-space normal map's texel (r, g, b) to the shading normal."""
    tx, ty, tz, bx, by, bz = _tangent_frame(nx, ny, nz, tx, ty, tz, hand, tangent)
    mx, my, mz = 2.0 * r - 1.0, 2.0 * g - 1.0, 2.0 * b - 1.0
    return shading.normalize3(tx * mx + bx * my + nx * mz, ty * mx + by * my + ny * mz,
                              tz * mx + bz * my + nz * mz)


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _object_normal(mat, r, g, b):
    """An object-space normal map's texel (r, g, b) to the shading normal, by the
    material's normal matrix."""
    mx, my, mz = 2.0 * r - 1.0, 2.0 * g - 1.0, 2.0 * b - 1.0
    o = MAT_NORMAL_MATRIX
    return shading.normalize3(mat[o] * mx + mat[o + 1] * my + mat[o + 2] * mz,
                              mat[o + 3] * mx + mat[o + 4] * my + mat[o + 5] * mz,
                              mat[o + 6] * mx + mat[o + 7] * my + mat[o + 8] * mz)


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _height_bumped(nx, ny, nz, tx, ty, tz, hand, hu, hv, strength, tangent):
    """An image bump map's height gradient (dh/du, dh/dv) to the shading normal."""
    tx, ty, tz, bx, by, bz = _tangent_frame(nx, ny, nz, tx, ty, tz, hand, tangent)
    return shading.normalize3(nx - strength * (hu * tx + hv * bx),
                              ny - strength * (hu * ty + hv * by),
                              nz - strength * (hu * tz + hv * bz))


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _gradient_bumped(mat, nx, ny, nz, gx, gy, gz):
    """A procedural bump map's object-space height gradient g to the shading normal."""
    o = MAT_NORMAL_MATRIX
    wx = mat[o] * gx + mat[o + 1] * gy + mat[o + 2] * gz
    wy = mat[o + 3] * gx + mat[o + 4] * gy + mat[o + 5] * gz
    wz = mat[o + 6] * gx + mat[o + 7] * gy + mat[o + 8] * gz
    d = wx * nx + wy * ny + wz * nz
    k = mat[MAT_BUMP_STRENGTH]
    return shading.normalize3(nx - k * (wx - d * nx), ny - k * (wy - d * ny),
                              nz - k * (wz - d * nz))


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _light_map(nx, ny, nz, mat, view_rot, texels, levels, tex_table, tex_scales):
    """D and S of a phong map or matcap: one lookup at the view-space normal.

    The map is indexed like a sphere map: (u, v) = (0.5 + 0.5 n_x, 0.5 + 0.5 n_y) with
    n in view space (x right, y up, z toward the viewer); see renderer/lightmaps.py.
    Sampled bilinear from level 0 with clamping, whatever the map's filter: a phong map's D
    and S are two textures of one size, so the weights and addresses serve both.
    """
    vx = view_rot[0, 0] * nx + view_rot[0, 1] * ny + view_rot[0, 2] * nz
    vy = view_rot[1, 0] * nx + view_rot[1, 1] * ny + view_rot[1, 2] * nz
    tid = int(mat[MAT_LIGHT_MAP])
    sid = int(mat[MAT_LIGHT_MAP_S])
    row = tex_table[tid, textures.TEX_FIRST_LEVEL]
    base = levels[row, textures.LEVEL_OFFSET]
    width = levels[row, textures.LEVEL_WIDTH]
    height = levels[row, textures.LEVEL_HEIGHT]
    x = min(max((0.5 + 0.5 * vx) * width - 0.5, 0.0), width - 1.0)
    y = min(max((0.5 + 0.5 * vy) * height - 0.5, 0.0), height - 1.0)
    i0 = min(int(x), width - 2) if width > 1 else 0
    j0 = min(int(y), height - 2) if height > 1 else 0
    a = x - i0
    c = y - j0
    i1 = min(i0 + 1, width - 1)
    j1 = min(j0 + 1, height - 1)
    w00, w10, w01, w11 = (1 - a) * (1 - c), a * (1 - c), (1 - a) * c, a * c
    k00, k10 = j0 * width + i0, j0 * width + i1
    k01, k11 = j1 * width + i0, j1 * width + i1
    dr, dg, db = _four_taps(texels, base, k00, k10, k01, k11, w00, w10, w01, w11)
    # The S map read without a branch (a matcap has none: D's texels stand in, and S is
    # 0): see _mapped_normal for why a branch that uses arrays costs here.
    has_s = int(mat[MAT_LIGHT_MAP_S_KIND]) == TEX_IMAGE
    base = levels[tex_table[sid if has_s else tid, textures.TEX_FIRST_LEVEL],
                  textures.LEVEL_OFFSET]
    sr, sg, sb = _four_taps(texels, base, k00, k10, k01, k11, w00, w10, w01, w11)
    return dr, dg, db, sr if has_s else 0.0, sg if has_s else 0.0, sb if has_s else 0.0


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def _four_taps(texels, base, k00, k10, k01, k11, w00, w10, w01, w11):
    """The bilinear blend (r, g, b) of the texels base + k.. weighted w.. (_light_map's)."""
    return ((w00 * texels[base + k00, 0] + w10 * texels[base + k10, 0]
             + w01 * texels[base + k01, 0] + w11 * texels[base + k11, 0]),
            (w00 * texels[base + k00, 1] + w10 * texels[base + k10, 1]
             + w01 * texels[base + k01, 1] + w11 * texels[base + k11, 1]),
            (w00 * texels[base + k00, 2] + w10 * texels[base + k10, 2]
             + w01 * texels[base + k01, 2] + w11 * texels[base + k11, 2]))


# ------------------------------------------------------------------ triangle setup


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def sort_by_y(ia, ya, ib, yb, ic, yc):
    """The vertex indices sorted by their y: a on top, c at the bottom."""
    if yb < ya:
        ia, ib = ib, ia
        ya, yb = yb, ya
    if yc < yb:
        ib, ic = ic, ib
        yb, yc = yc, yb
        if yb < ya:
            ia, ib = ib, ia
    return ia, ib, ic


@njit(cache=True, forceinline=True, no_cpython_wrapper=True, error_model="numpy")
def plane_gradient(va, vb, vc, e1x, e1y, e2x, e2y, inv):
    """Triangle setup of one interpolant: its gradients (d/dx, d/dy) over the screen from
    its values at the vertices a, b, c; e1 = b - a, e2 = c - a, inv = 1 / (e1 x e2)."""
    return (((vb - va) * e2y - (vc - va) * e1y) * inv,
            ((vc - va) * e1x - (vb - va) * e2x) * inv)


# ------------------------------------------------------------------ edge walking


@njit(cache=True, forceinline=True, no_cpython_wrapper=True, error_model="numpy")
def edge_setup(ax, ay, bx, by, cx, cy, j_first, j_end):
    """The edges: the long one a-c, the short ones a-b (upper) and b-c (lower), each
    started at its first scanline in rows [j_first, j_end), to be stepped by dx/dy.
    Returns (s_ac, x_ac, j_mid, s_ab, x_ab, s_bc, x_bc): the slopes and first x, and the
    first row below b."""
    s_ac = (cx - ax) / (cy - ay)
    x_ac = ax + (j_first + 0.5 - ay) * s_ac
    j_mid = first_centre_at_or_after(by)
    s_ab = 0.0
    x_ab = 0.0
    if j_first < j_mid:
        s_ab = (bx - ax) / (by - ay)
        x_ab = ax + (j_first + 0.5 - ay) * s_ab
    s_bc = 0.0
    x_bc = 0.0
    j_low = max(j_mid, j_first)
    if j_low < j_end:
        s_bc = (cx - bx) / (cy - by)
        x_bc = bx + (j_low + 0.5 - by) * s_bc
    return s_ac, x_ac, j_mid, s_ab, x_ab, s_bc, x_bc


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def span_ends(xl, xr, lpx, lpy, lqx, lqy, rpx, rpy, rqx, rqy, yc, ax, width):
    """[i_first, i_end): the pixels of row centre ``yc`` between the left edge lp-lq
    (walked x ``xl``) and the right edge rp-rq (``xr``).

    The walked x is within rounding of the edge; the exact signs of the edge functions
    settle the end pixels: a centre on a left edge is in (sign >= 0), one on a right edge
    is out (sign < 0 is in). Both are monotonic in x along the row, so the steps end; the
    estimates are clamped to the image first (the scissor).
    """
    if xl != xl:  # NaN from a slope of a near-horizontal needle: the
        xl = ax   # edge functions below find the true end either way
    if xr != xr:
        xr = ax
    i_first = min(max(first_centre_at_or_after(max(xl, -1.0)), 0), width)
    while i_first > 0 and edge_sign(lpx, lpy, lqx, lqy, i_first - 0.5, yc) >= 0:
        i_first -= 1
    while i_first < width and edge_sign(lpx, lpy, lqx, lqy, i_first + 0.5, yc) < 0:
        i_first += 1
    i_end = min(max(first_centre_at_or_after(min(xr, width + 1.0)), 0), width)
    while i_end > i_first and edge_sign(rpx, rpy, rqx, rqy, i_end - 0.5, yc) >= 0:
        i_end -= 1
    while i_end < width and edge_sign(rpx, rpy, rqx, rqy, i_end + 0.5, yc) < 0:
        i_end += 1
    return i_first, i_end


# ------------------------------------------------------------------ span stages
# Each computes one value of one pixel k of the span, in rows of the span table, with no
# branch and no loop: a long span runs each over the whole span, a pass per stage
# (interpolate_span), which LLVM vectorises; a short one runs them pixel by pixel (in the
# kernel: see the module docstring for why there). One implementation of each stage, the
# same operations either way.


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def span_offset(span, R, k, i_first, ax):
    """x - x_a at pixel k's centre, into row R.dx."""
    span[R.dx, k] = (i_first + k) + 0.5 - ax


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def depth_test(span, R, k, dflat, d0, z0, dz, vis):
    """Depth test: pixel k's depth z0 + dz (x - x_a) against the z-buffer (flat, from
    index ``d0``), kept where nearer; vis[k] says whether."""
    z = z0 + dz * span[R.dx, k]
    old = dflat[d0 + k]
    ok = not z >= old
    vis[k] = ok
    dflat[d0 + k] = z if ok else old


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def depth_probe(span, R, k, dflat, d0, z0, dz, vis):
    """The depth test of depth_test without the write: for transparent triangles
    (tested, never written) and alpha-cut ones (written by depth_write once the
    fragment has passed the cutoff). The same arithmetic, so the same bits."""
    z = z0 + dz * span[R.dx, k]
    vis[k] = not z >= dflat[d0 + k]


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def depth_write(span, R, k, dflat, d0, z0, dz):
    """Write pixel k's depth, as depth_test computed it (an alpha-cut fragment kept)."""
    dflat[d0 + k] = z0 + dz * span[R.dx, k]


@njit(cache=True, forceinline=True, no_cpython_wrapper=True, error_model="numpy")
def perspective_w(span, R, k, q0, dq):
    """w = 1/q at pixel k, into row R.w (the row holds 1 where nothing is divided)."""
    span[R.w, k] = 1.0 / (q0 + dq * span[R.dx, k])


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def attribute(span, R, r, k, a0, da):
    """Interpolant row r at pixel k: the plane a0 + da (x - x_a), divided by q."""
    span[r, k] = (a0 + da * span[R.dx, k]) * span[R.w, k]


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def uv_derivatives(span, R, k, dux, dvx, duy, dvy, dqx, dqy):
    """du/dx, dv/dx, du/dy, dv/dy at pixel k, into rows R.duv..R.duv+3. u = U / q with
    U = u q and q screen-linear, so by the quotient rule du/dx = (dU/dx - u dq/dx) / q,
    exactly. (Affine: the plane's own gradients, the same at every pixel.)"""
    w = span[R.w, k]
    u = span[R.uv, k]
    v = span[R.uv + 1, k]
    span[R.duv, k] = (dux - u * dqx) * w
    span[R.duv + 1, k] = (dvx - v * dqx) * w
    span[R.duv + 2, k] = (duy - u * dqy) * w
    span[R.duv + 3, k] = (dvy - v * dqy) * w


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def uv_gradients(span, R, k, dux, dvx, duy, dvy):
    """The affine texture coordinates' derivatives: the planes' gradients."""
    span[R.duv, k] = dux
    span[R.duv + 1, k] = dvx
    span[R.duv + 2, k] = duy
    span[R.duv + 3, k] = dvy


@njit(cache=True, forceinline=True, no_cpython_wrapper=True, error_model="numpy")
def unit_vector(span, row, k):
    """Rows row..row+2 of pixel k made unit length: shading.normalize3, without its
    branch (a vector shorter than MIN_NORMAL_LENGTH gives 0)."""
    x = span[row, k]
    y = span[row + 1, k]
    z = span[row + 2, k]
    length = math.sqrt(x * x + y * y + z * z)
    inv = 1.0 / length
    small = length < MIN_NORMAL_LENGTH
    span[row, k] = 0.0 if small else x * inv
    span[row + 1, k] = 0.0 if small else y * inv
    span[row + 2, k] = 0.0 if small else z * inv


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def view_toward(span, R, k, ex, ey, ez, need_pos):
    """The view vector of a perspective camera at pixel k, eye - position (the eye
    itself where lighting needs no position), into rows R.view_vec..+2; unit_vector
    then makes it unit (shading.view_vector)."""
    x = ex
    y = ey
    z = ez
    if need_pos:
        x = ex - span[R.pos, k]
        y = ey - span[R.pos + 1, k]
        z = ez - span[R.pos + 2, k]
    span[R.view_vec, k] = x
    span[R.view_vec + 1, k] = y
    span[R.view_vec + 2, k] = z


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def view_along(span, R, k, vx, vy, vz):
    """The view vector of an orthographic camera: the view direction, at every pixel."""
    span[R.view_vec, k] = vx
    span[R.view_vec + 1, k] = vy
    span[R.view_vec + 2, k] = vz


@njit(cache=True, forceinline=True, no_cpython_wrapper=True, error_model="numpy")
def interpolate_span(span, R, V, n, i_first, ax, zbuf, dflat, d0, vis, interp, lo, hi,
                     need_w, has_uv, lit, view, eye3, view3, ortho, zwrite=True):
    """Span interpolation and depth test of a long span: each stage over the whole span,
    a pass per stage (the kernel runs the same stages pixel by pixel on short spans).
    Without ``zwrite`` the depth is tested and not written (depth_probe).
    ``interp`` bundles the triangle's planes (the thread's own arrays); the eye and the
    view direction come as numbers (eye3, view3), not the shared arrays (see the module
    docstring)."""
    _, dfdx, dfdy, cur = interp
    for k in range(n):
        span_offset(span, R, k, i_first, ax)
    if zbuf:
        z0 = cur[R.z]
        dz = dfdx[R.z]
        if zwrite:
            for k in range(n):
                depth_test(span, R, k, dflat, d0, z0, dz, vis)
        else:
            for k in range(n):
                depth_probe(span, R, k, dflat, d0, z0, dz, vis)
    if need_w:
        q0 = cur[R.q]
        dq = dfdx[R.q]
        for k in range(n):
            perspective_w(span, R, k, q0, dq)
    else:
        for k in range(n):
            span[R.w, k] = 1.0
    for r in range(lo, hi):
        a0 = cur[r]
        da = dfdx[r]
        for k in range(n):
            attribute(span, R, r, k, a0, da)
    if has_uv and V.need_lod:
        iu = R.uv
        dux, dvx = dfdx[iu], dfdx[iu + 1]
        duy, dvy = dfdy[iu], dfdy[iu + 1]
        if V.perspective_correct:
            dqx, dqy = dfdx[R.q], dfdy[R.q]
            for k in range(n):
                uv_derivatives(span, R, k, dux, dvx, duy, dvy, dqx, dqy)
        else:
            for k in range(n):
                uv_gradients(span, R, k, dux, dvx, duy, dvy)
    if lit:
        for k in range(n):
            unit_vector(span, R.normal, k)
    if view:
        if ortho:
            for k in range(n):
                view_along(span, R, k, view3[0], view3[1], view3[2])
        else:
            ex, ey, ez = eye3
            for k in range(n):
                view_toward(span, R, k, ex, ey, ez, V.need_pos)
                unit_vector(span, R.view_vec, k)


# ------------------------------------------------------------------ per pixel


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def pixel_inputs(span, R, k, has_uv, has_obj, need_lod):
    """Pixel k's object-space position, texture coordinates and their derivatives
    (zeros where the triangle has none)."""
    ox = oy = oz = 0.0
    if has_obj:
        ox = span[R.obj, k]
        oy = span[R.obj + 1, k]
        oz = span[R.obj + 2, k]
    u = v = 0.0
    dudx = dvdx = dudy = dvdy = 0.0
    if has_uv:
        u = span[R.uv, k]
        v = span[R.uv + 1, k]
        if need_lod:
            dudx = span[R.duv, k]
            dvdx = span[R.duv + 1, k]
            dudy = span[R.duv + 2, k]
            dvdy = span[R.duv + 3, k]
    return ox, oy, oz, u, v, dudx, dvdx, dudy, dvdy


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def triangle_light(tri_colour, t):
    """Lighting of a constant-colour triangle: its D and S (float64, exactly: D + S is
    summed in float64)."""
    return (float(tri_colour[t, 0]), float(tri_colour[t, 1]), float(tri_colour[t, 2]),
            float(tri_colour[t, 3]), float(tri_colour[t, 4]), float(tri_colour[t, 5]))


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def vertex_light(span, R, k, has_s):
    """Lighting of a gouraud triangle: the interpolated D (and S, when apart) of pixel k."""
    sr = sg = sb = 0.0
    if has_s:
        sr = span[R.col_s, k]
        sg = span[R.col_s + 1, k]
        sb = span[R.col_s + 2, k]
    return span[R.col_d, k], span[R.col_d + 1, k], span[R.col_d + 2, k], sr, sg, sb


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def span_light(span, R, k):
    """Lighting a span at a time: pixel k's D and S as shading.light_span left them."""
    rd = R.light
    return (span[rd, k], span[rd + 1, k], span[rd + 2, k], span[rd + 3, k],
            span[rd + 4, k], span[rd + 5, k])


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def span_vec3(span, row, k):
    """The 3-vector in rows row..row+2 of pixel k (a normal, a position, a view vector)."""
    return span[row, k], span[row + 1, k], span[row + 2, k]


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def pixel_tangent(span, R, k, need_tangent):
    """Pixel k's interpolated tangent and handedness (zeros without tangents)."""
    if need_tangent:
        return span[R.tangent, k], span[R.tangent + 1, k], span[R.tangent + 2, k], \
            span[R.tangent + 3, k]
    return 0.0, 0.0, 0.0, 0.0


@njit(cache=True, forceinline=True, no_cpython_wrapper=True)
def pixel_position(span, R, k, need_pos):
    """Pixel k's world position (zeros where lighting needs none)."""
    if need_pos:
        return span[R.pos, k], span[R.pos + 1, k], span[R.pos + 2, k]
    return 0.0, 0.0, 0.0


@functools.lru_cache(maxsize=None)
def raster_kernel(variant):
    """The band kernel of one ``Variant``, compiled with its flags as constants.

    The flags and the span rows are closure constants: Numba folds them and prunes the
    branches they switch off (a stage the variant does not run is never called), and
    keys its on-disk cache on the kernel's name, which names the variant, so each
    variant compiles once per machine (renderer/variants.py names the flags). The stages
    are module functions inlined into it; they get the flags they need as the Variant
    itself, constant once inlined. The output stage's flags are not the raster
    kernel's: variants differing only in them share one kernel (``Variant.raster``).
    """
    if variant != variant.raster():
        return raster_kernel(variant.raster())
    V = variant
    R = span_rows(variant.layout(), variant.has_shadow)
    HAS_SHADOW = variant.has_shadow
    HAS_VCOLOR = variant.has_vcolor
    HAS_PIXEL = variant.has_pixel
    PERSP = variant.perspective_correct
    ZBUF = variant.zbuffer
    TEXTURED = variant.textured
    SPEC_MAP = variant.has_specular_map
    LIGHT_MAP = variant.has_light_map
    NORMAL_MAP = variant.has_normal_map
    BUMP_MAP = variant.has_bump_map
    BUMPY = NORMAL_MAP or BUMP_MAP
    TANGENT = variant.need_tangent
    NEED_POS = variant.need_pos
    NEED_UV = variant.need_uv
    NEED_LOD = variant.need_lod
    PROCEDURAL = variant.procedural
    # Transparency: blending (no depth write), the alpha test, the alpha map's fetch.
    BLEND = variant.blend
    ALPHA_TEST = variant.alpha_test
    ALPHA_MAP = variant.alpha_map
    OPACITY = BLEND or ALPHA_TEST
    BYTES = variant.bytes_out   # colour is the (H, W, 3) uint8 image, written as resolved
    # (by resolve.pixel_byte, with the image's colour rule an argument: every colour
    # space, tone map and exposure shares the kernel)
    R_UV, R_OBJ = R.uv, R.obj
    HAS_S = R.col_s >= 0
    R0_LO, R0_HI = R.const_range
    R1_LO, R1_HI = R.vcolor_range
    R2_LO, R2_HI = R.pixel_range
    S_ROWS = R.size

    def raster_bands(bands, band_start, band_tris, screen, sattrs, tris, tri_colour,
                     tri_mat, materials, colour, depth, rows, clear, background, pixel_rule,
                     eye,
                     view_dir, ortho, view_rot, ambient, dirlights, ptlights, texels, levels,
                     tex_table, tex_scales, proc, counts, shadow_lights, shadow_faces,
                     shadow_texels):
        """Draw the triangles of each band in ``bands``, in their listed (drawing) order,
        after clearing the band if ``clear`` (see clear_band).

        bands      : (B,) int64 band indices (band b = rows [b * BAND_ROWS, (b+1) * BAND_ROWS))
        band_start : (NB + 1,) int64 offsets into band_tris;  band_tris : (S,) int32
        screen     : (N, 4) float64 x_w, y_w, z/w, q = 1/w per vertex
        sattrs     : (N, A) float64 attributes (the variant's Layout) times q
                     (perspective) or as they are (affine)
        tris       : (T, 3) int32;  tri_colour : (T, 6) float32 D and S;  tri_mat : (T,) int32
        materials  : (M, shading.MAT_SIZE) float64 material rows
        colour     : (H, W, 3) float32 samples, written (a bytes_out variant: the uint8
                     image, each pixel written by resolve.pixel_byte)
        depth      : (H, W) float64 (unused without ZBUF)
        rows       : H, the rows of samples; colour and depth hold all of them, or (with
                     fewer rows: BAND_ROWS) the rows of the one band being drawn, band
                     b's row y at row y - b * BAND_ROWS (see pipeline._render: band
                     buffers, which stay in the core's cache until they are resolved)
        clear      : clear each band's rows first (else draw over what the buffers hold)
        background : (3,) float64, the colour the rows are cleared to
        pixel_rule : (4,) float64 resolve.pixel_rule of the image: how a bytes_out
                     variant writes its pixels (unread by the others)
        view_rot   : (3, 3) float64 world to view rotation (for phong maps and matcaps)
        texels, levels, tex_table, tex_scales : the scene's TexturePack arrays
        proc       : (P, procedural.PARAMS_SIZE) float64 procedural texture rows (a map of
                     kind TEX_PROCEDURAL indexes them)
        counts     : (2,) int64 COUNT_* totals, added to
        shadow_lights, shadow_faces, shadow_texels : renderer/shadows.py's tables (read
                     only with the variant's has_shadow; empty otherwise)

        The signature stays flat (the pipeline, renderer/precompile.py and the tests call
        it so); see the module docstring for the bundles built here.
        """
        height = rows
        banded = colour.shape[0] < rows   # band buffers (see ``rows``)
        width = colour.shape[1]
        dflat = depth.reshape(-1)
        # Shadows: the tables the lighting calls take, or None (pruned at compile time).
        shadow = (shadow_lights, shadow_faces, shadow_texels) if HAS_SHADOW else None
        # The interpolants of the current triangle, by SpanRows row: value at vertex a,
        # d/dx, d/dy, and the value on the current scanline at x_a.
        interp = (np.zeros(_MAX_INTERP), np.zeros(_MAX_INTERP), np.zeros(_MAX_INTERP),
                  np.zeros(_MAX_INTERP))
        fa, dfdx, dfdy, cur = interp
        # The rows of one span, named by R (SpanRows).
        span = np.zeros((S_ROWS, SPAN_CHUNK))
        vis = np.ones(SPAN_CHUNK, np.bool_)
        fragments = 0
        shaded = 0
        # The material row is re-taken only when the material changes: a row view updates
        # the table's reference count, an atomic the threads would contend for.
        last_mat = 0
        mat = materials[0]
        if BYTES:
            rule = (pixel_rule[0] != 0.0, pixel_rule[1], pixel_rule[2] != 0.0,
                    pixel_rule[3] != 0.0)
            bg_r = resolve.pixel_byte(background[0], rule)
            bg_g = resolve.pixel_byte(background[1], rule)
            bg_b = resolve.pixel_byte(background[2], rule)
        else:
            bg_r, bg_g, bg_b = background[0], background[1], background[2]
        for b in bands:
            if clear:
                clear_band(0 if banded else b, colour, depth, bg_r, bg_g, bg_b, ZBUF)
            y0 = b * BAND_ROWS
            y1 = min(y0 + BAND_ROWS, height)
            base = y0 if banded else 0   # the buffers' first row
            for s in range(band_start[b], band_start[b + 1]):
                # -------- triangle setup
                # Unsigned indices: no negative-index wrap on every gather (see
                # geometry.UNSIGNED_INDICES); the bins and faces are in range.
                t = np.uint64(band_tris[s])
                i0, i1, i2 = np.uint64(tris[t, 0]), np.uint64(tris[t, 1]), np.uint64(tris[t, 2])
                ia, ib, ic = sort_by_y(i0, screen[i0, 1], i1, screen[i1, 1], i2,
                                       screen[i2, 1])
                ax, ay = screen[ia, 0], screen[ia, 1]
                bx, by = screen[ib, 0], screen[ib, 1]
                cx, cy = screen[ic, 0], screen[ic, 1]
                area2 = (bx - ax) * (cy - ay) - (cx - ax) * (by - ay)
                if abs(area2) < MIN_SCREEN_AREA:
                    continue
                j_first = max(first_centre_at_or_after(ay), y0)
                j_end = min(first_centre_at_or_after(cy), y1)
                if j_first >= j_end:
                    continue
                # What the material runs: its triangle kind (so its interpolant rows),
                # the kind and index of its colour texture and specular map, whether its
                # colour texture is a trilinear image (whose level of detail long spans
                # take a span at a time), whether a map changes its normal per pixel.
                if tri_mat[t] != last_mat:
                    last_mat = tri_mat[t]
                    mat = materials[last_mat]
                mode = int(mat[MAT_MODE])
                kind = _kind(mode)
                tex_kind = int(mat[MAT_TEXTURE_KIND]) if TEXTURED else TEX_NONE
                tex_id = int(mat[MAT_TEXTURE]) if TEXTURED else -1
                lod_span = (NEED_LOD and tex_kind == TEX_IMAGE
                            and tex_table[tex_id, textures.TEX_FILTER]
                            == textures.FILTER_TRILINEAR)
                tex_by_span = (TEXTURED and tex_kind == TEX_IMAGE
                               and textures.span_sampled(levels, tex_table, tex_id))
                spec_kind = int(mat[MAT_SPECULAR_MAP_KIND]) if SPEC_MAP else TEX_NONE
                spec_id = int(mat[MAT_SPECULAR_MAP]) if SPEC_MAP else -1
                nm_kind, nm_id, bm_kind, bm_id = _map_kinds(mat, NORMAL_MAP, BUMP_MAP)
                nm_tangent = not BUMPY or int(mat[MAT_NORMAL_SPACE]) == NORMAL_TANGENT
                bump_strength = mat[MAT_BUMP_STRENGTH] if BUMP_MAP else 0.0
                bumpy_mat = BUMPY and (nm_kind != TEX_NONE or bm_kind != TEX_NONE)
                # Transparency: a blended material tests depth and never writes it; an
                # alpha-cut one writes it for the fragments it keeps; the opacity, its
                # cutoff and the alpha map (premultiplied colour, see textures.py).
                blend_mat = BLEND and mat[MAT_BLEND] != 0.0
                cut_mat = ALPHA_TEST and mat[MAT_ALPHA_CUTOFF] >= 0.0
                zwrite = not (blend_mat or cut_mat)
                opacity = mat[MAT_OPACITY] if OPACITY else 1.0
                cutoff = mat[MAT_ALPHA_CUTOFF] if ALPHA_TEST else -1.0
                alpha_kind = int(mat[MAT_ALPHA_MAP_KIND]) if ALPHA_MAP else TEX_NONE
                alpha_id = int(mat[MAT_ALPHA_MAP]) if ALPHA_MAP else -1
                if kind == KIND_CONST:
                    lo, hi = R0_LO, R0_HI
                elif kind == KIND_VCOLOR:
                    lo, hi = R1_LO, R1_HI
                else:
                    lo, hi = R2_LO, R2_HI
                # A constant colour's D and S, read once a triangle: the colour buffer is
                # float32 like tri_colour, so LLVM, not knowing that they never overlap,
                # would read them again after every pixel's write.
                cdr = cdg = cdb = csr = csg = csb = 0.0
                if kind == KIND_CONST:
                    cdr, cdg, cdb, csr, csg, csb = triangle_light(tri_colour, t)
                has_uv = NEED_UV and lo <= R_UV < hi
                has_obj = PROCEDURAL and lo <= R_OBJ < hi
                need_w = PERSP and (kind != KIND_CONST or has_uv or has_obj)
                lit = HAS_PIXEL and kind == KIND_PIXEL
                view = lit and not (LIGHT_MAP and (mode == PHONG_MAP or mode == MATCAP))
                # The planes of depth, q and the interpolant rows [lo, hi).
                inv = 1.0 / area2
                e1x, e1y = bx - ax, by - ay
                e2x, e2y = cx - ax, cy - ay
                for r in range(hi):
                    if ROW_ATTR <= r < lo:
                        continue
                    if r == ROW_Z:
                        va, vb, vc = screen[ia, 2], screen[ib, 2], screen[ic, 2]
                    elif r == ROW_Q:
                        va, vb, vc = screen[ia, 3], screen[ib, 3], screen[ic, 3]
                    else:
                        a = r - ROW_ATTR
                        va, vb, vc = sattrs[ia, a], sattrs[ib, a], sattrs[ic, a]
                    fa[r] = va
                    dfdx[r], dfdy[r] = plane_gradient(va, vb, vc, e1x, e1y, e2x, e2y, inv)

                # -------- edge walking
                long_left = area2 > 0.0
                s_ac, x_ac, j_mid, s_ab, x_ab, s_bc, x_bc = edge_setup(ax, ay, bx, by, cx,
                                                                       cy, j_first, j_end)
                for jb in range(j_first - base, j_end - base):   # the row in the buffers
                    j = jb + base
                    if j < j_mid:
                        x_short = x_ab
                        x_ab += s_ab
                    else:
                        x_short = x_bc
                        x_bc += s_bc
                    # The edges of this row, top vertex first: long a-c, short a-b or b-c.
                    if j < j_mid:
                        spx, spy, sqx, sqy = ax, ay, bx, by
                    else:
                        spx, spy, sqx, sqy = bx, by, cx, cy
                    if long_left:
                        xl, xr = x_ac, x_short
                        lpx, lpy, lqx, lqy = ax, ay, cx, cy
                        rpx, rpy, rqx, rqy = spx, spy, sqx, sqy
                    else:
                        xl, xr = x_short, x_ac
                        lpx, lpy, lqx, lqy = spx, spy, sqx, sqy
                        rpx, rpy, rqx, rqy = ax, ay, cx, cy
                    x_ac += s_ac
                    yc = j + 0.5
                    i_first, i_end = span_ends(xl, xr, lpx, lpy, lqx, lqy, rpx, rpy, rqx,
                                               rqy, yc, ax, width)
                    if i_first >= i_end:
                        continue

                    # -------- span interpolation and depth test, SPAN_CHUNK pixels at a
                    # time: a chunk's rows of the span table stay in the core's L1 cache
                    # from one stage's pass to the next.
                    dy0 = yc - ay
                    for r in range(hi):
                        cur[r] = fa[r] + dfdy[r] * dy0
                    c_next = i_first
                    while c_next < i_end:   # (a while: no trip count for a span of one)
                        c_first = c_next
                        n = min(SPAN_CHUNK, i_end - c_first)
                        c_next = c_first + n
                        fragments += n
                        long_span = n >= _SPAN_VECTOR_MIN
                        d0 = jb * width + c_first
                        if long_span:
                            interpolate_span(span, R, V, n, c_first, ax, ZBUF, dflat, d0, vis,
                                             interp, lo, hi, need_w, has_uv, lit, view,
                                             (eye[0], eye[1], eye[2]),
                                             (view_dir[0], view_dir[1], view_dir[2]), ortho,
                                             zwrite)
                        else:
                            for k in range(n):   # the same stages, pixel by pixel
                                span_offset(span, R, k, c_first, ax)
                                if ZBUF:
                                    if OPACITY and not zwrite:
                                        depth_probe(span, R, k, dflat, d0, cur[R.z],
                                                    dfdx[R.z], vis)
                                    else:
                                        depth_test(span, R, k, dflat, d0, cur[R.z], dfdx[R.z],
                                                   vis)
                                    if not vis[k]:
                                        continue
                                if need_w:
                                    perspective_w(span, R, k, cur[R.q], dfdx[R.q])
                                else:
                                    span[R.w, k] = 1.0
                                for r in range(lo, hi):
                                    attribute(span, R, r, k, cur[r], dfdx[r])
                                if has_uv and NEED_LOD:
                                    if PERSP:
                                        uv_derivatives(span, R, k, dfdx[R_UV], dfdx[R_UV + 1],
                                                       dfdy[R_UV], dfdy[R_UV + 1], dfdx[R.q],
                                                       dfdy[R.q])
                                    else:
                                        uv_gradients(span, R, k, dfdx[R_UV], dfdx[R_UV + 1],
                                                     dfdy[R_UV], dfdy[R_UV + 1])
                                if lit:
                                    unit_vector(span, R.normal, k)
                                if view:
                                    if ortho:
                                        view_along(span, R, k, view_dir[0], view_dir[1],
                                                   view_dir[2])
                                    else:
                                        # bool(): interpolate_span's types, one compile
                                        view_toward(span, R, k, eye[0], eye[1], eye[2],
                                                    bool(NEED_POS))
                                        unit_vector(span, R.view_vec, k)
                        # -------- lighting and level of detail a span at a time
                        # (the same arithmetic, vectorised), unless the normal comes from a
                        # map per pixel.
                        span_lit = view and long_span and not bumpy_mat
                        if span_lit:
                            shading.light_span(span, n, R.normal, R.pos, R.view_vec, R.light,
                                               R.light_scratch, mat, ambient, dirlights,
                                               ptlights, V.need_pos, shadow, R.shadow)
                        level_span = NEED_LOD and lod_span and long_span
                        if level_span:
                            textures.lod_span(span, n, R.duv, R.lod, tex_table, levels,
                                              tex_scales, tex_id)
                        # -------- the colour texture's texels a span at a time (the
                        # same bits as sample_level, vectorised where it can be).
                        texel_span = TEXTURED and tex_by_span and long_span
                        if texel_span:
                            textures.sample_span(span, n, R.uv, R.lod, level_span, R.texel,
                                                 R.texel_scratch, texels, levels, tex_table,
                                                 tex_scales, tex_id)

                        # -------- per visible pixel: lighting, texel fetch, the colour
                        for k in range(n):
                            if ZBUF and not vis[k]:
                                continue
                            i = c_first + k
                            ox, oy, oz, u, v, dudx, dvdx, dudy, dvdy = pixel_inputs(
                                span, R, k, has_uv, has_obj, NEED_LOD)
                            # -------- opacity: the material's times the alpha map's; the
                            # alpha test discards below the cutoff, and writes the depth of
                            # a fragment it keeps.
                            op = opacity
                            ta = 1.0
                            if ALPHA_MAP and alpha_kind == TEX_IMAGE:
                                if level_span:   # the colour's level: same sizes
                                    ta, _, _ = textures.sample_level(
                                        texels, levels, tex_table, tex_scales, alpha_id, u, v,
                                        int(span[R.lod, k]), span[R.lod + 1, k])
                                else:
                                    ta, _, _ = textures.sample(texels, levels, tex_table,
                                                               tex_scales, alpha_id, u, v,
                                                               dudx, dvdx, dudy, dvdy)
                                op *= ta
                            if ALPHA_TEST and cut_mat:
                                if op < cutoff:
                                    continue
                                if ZBUF:
                                    depth_write(span, R, k, dflat, d0, cur[R.z], dfdx[R.z])
                            shaded += 1
                            # Lighting: the light D (multiplied by the texture) and S.
                            if kind == KIND_CONST:
                                dr, dg, db, sr, sg, sb = cdr, cdg, cdb, csr, csg, csb
                            elif HAS_VCOLOR and kind == KIND_VCOLOR:
                                dr, dg, db, sr, sg, sb = vertex_light(span, R, k, HAS_S)
                            else:
                                dr = dg = db = sr = sg = sb = 0.0
                                if HAS_PIXEL and span_lit:
                                    dr, dg, db, sr, sg, sb = span_light(span, R, k)
                                elif HAS_PIXEL:
                                    # A pixel at a time: light_terms at the (mapped) normal,
                                    # or a phong map or matcap lookup (the leaf stages called
                                    # from here: see the module docstring).
                                    nx, ny, nz = span_vec3(span, R.normal, k)
                                    if BUMPY:   # _mapped_normal, written out
                                        tx, ty, tz, hand = pixel_tangent(span, R, k, TANGENT)
                                        if nm_kind == TEX_IMAGE:
                                            mr, mg, mb = textures.sample(
                                                texels, levels, tex_table, tex_scales, nm_id,
                                                u, v, dudx, dvdx, dudy, dvdy)
                                            if nm_tangent:
                                                nx, ny, nz = _tangent_normal(
                                                    nx, ny, nz, tx, ty, tz, hand, mr, mg, mb,
                                                    TANGENT)
                                            else:
                                                nx, ny, nz = _object_normal(mat, mr, mg, mb)
                                        elif bm_kind == TEX_IMAGE:
                                            hu, hv = textures.sample_height_gradient(
                                                texels, levels, tex_table, tex_scales, bm_id,
                                                u, v)
                                            nx, ny, nz = _height_bumped(
                                                nx, ny, nz, tx, ty, tz, hand, hu, hv,
                                                bump_strength, TANGENT)
                                        elif PROCEDURAL and bm_kind == TEX_PROCEDURAL:
                                            gx, gy, gz = procedural.height_gradient_at(
                                                proc, bm_id, ox, oy, oz)
                                            nx, ny, nz = _gradient_bumped(mat, nx, ny, nz, gx,
                                                                          gy, gz)
                                    if LIGHT_MAP and (mode == PHONG_MAP or mode == MATCAP):
                                        dr, dg, db, sr, sg, sb = _light_map(
                                            nx, ny, nz, mat, view_rot, texels, levels,
                                            tex_table, tex_scales)
                                    else:
                                        px, py, pz = pixel_position(span, R, k, NEED_POS)
                                        vx, vy, vz = span_vec3(span, R.view_vec, k)
                                        dr, dg, db, sr, sg, sb = shading.light_terms(
                                            px, py, pz, nx, ny, nz, vx, vy, vz, mat, ambient,
                                            dirlights, ptlights, shadow)
                            # -------- texel fetch: the colour texture multiplies D, the
                            # specular map S.
                            if TEXTURED and tex_kind != TEX_NONE:
                                if texel_span:
                                    tr, tg, tb = span_vec3(span, R.texel, k)
                                elif level_span:   # at the level lod_span found
                                    tr, tg, tb = textures.sample_level(
                                        texels, levels, tex_table, tex_scales, tex_id, u, v,
                                        int(span[R.lod, k]), span[R.lod + 1, k])
                                elif tex_kind == TEX_IMAGE:
                                    tr, tg, tb = textures.sample(texels, levels, tex_table,
                                                                 tex_scales, tex_id, u, v, dudx,
                                                                 dvdx, dudy, dvdy)
                                elif PROCEDURAL:
                                    tr, tg, tb = procedural.evaluate_at(proc, tex_id, ox, oy, oz)
                                else:
                                    tr = tg = tb = 1.0
                                if ALPHA_MAP and alpha_kind == TEX_IMAGE:
                                    # Premultiplied texels: the colour is P / alpha.
                                    un = 1.0 / ta if ta > 0.0 else 0.0
                                    tr *= un
                                    tg *= un
                                    tb *= un
                                dr *= tr
                                dg *= tg
                                db *= tb
                            if SPEC_MAP and spec_kind != TEX_NONE:
                                if spec_kind == TEX_IMAGE:
                                    kr, kg, kb = textures.sample(texels, levels, tex_table,
                                                                 tex_scales, spec_id, u, v, dudx,
                                                                 dvdx, dudy, dvdy)
                                elif PROCEDURAL:
                                    kr, kg, kb = procedural.evaluate_at(proc, spec_id, ox, oy,
                                                                        oz)
                                else:
                                    kr = kg = kb = 1.0
                                sr *= kr
                                sg *= kg
                                sb *= kb
                            if BLEND and blend_mat:
                                # dst = opacity src + (1 - opacity) dst, in linear colour
                                # (unclamped: the resolve stage clamps), per sample.
                                keep = 1.0 - op
                                colour[jb, i, 0] = op * (dr + sr) + keep * colour[jb, i, 0]
                                colour[jb, i, 1] = op * (dg + sg) + keep * colour[jb, i, 1]
                                colour[jb, i, 2] = op * (db + sb) + keep * colour[jb, i, 2]
                            elif BYTES:
                                # The pixel as the resolve would write it from the
                                # float32 sample: the last write is the pixel's.
                                colour[jb, i, 0] = resolve.pixel_byte(dr + sr, rule)
                                colour[jb, i, 1] = resolve.pixel_byte(dg + sg, rule)
                                colour[jb, i, 2] = resolve.pixel_byte(db + sb, rule)
                            else:
                                colour[jb, i, 0] = dr + sr
                                colour[jb, i, 1] = dg + sg
                                colour[jb, i, 2] = db + sb
        counts[COUNT_FRAGMENTS] += fragments
        counts[COUNT_SHADED] += shaded

    # Each variant gets its own name: Numba names compiled functions by qualname and a
    # per-process counter, so two variants compiled in different processes could share
    # a symbol, and loaded from the disk cache into one process, bind to each other's
    # environment. error_model numpy: a division by zero gives inf, never an exception.
    raster_bands.__name__ = raster_bands.__qualname__ = "raster_bands_" + variant_key(variant)
    return njit(cache=True, nogil=True, error_model="numpy")(raster_bands)


def variant_key(variant):
    """A short name for a variant: its flags as bits, in hexadecimal."""
    return format(sum(1 << k for k, flag in enumerate(variant) if flag), "x")
