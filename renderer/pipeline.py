"""The pipeline, end to end: a Scene becomes an (H, W, 3) uint8 image.

scene -> geometry (transform, cull, clip) -> bands -> raster and shade -> resolve.
This module is orchestration in plain Python: one call per object to gather the scene's
arrays, then one compiled call per stage over all triangles.
"""
import dataclasses
import functools
import os
import threading
import time
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numba import njit

from . import (geometry, kernel_cache, kinds, lightmaps, precompile, procedural, shading,
               shadows, tangents, textures, threadpool, transforms, variants, workspace)
from .raster import bands, resolve, scanline
from .tolerances import BAND_ROWS


@dataclass
class RenderStats:
    """What one render did: triangle counts, pixels and seconds per stage."""

    counts: dict = field(default_factory=dict)
    seconds: dict = field(default_factory=dict)

    def lines(self):
        out = [f"{name}: {value:,}" for name, value in self.counts.items()]
        out += [f"time {name}: {1000 * s:.1f} ms" for name, s in self.seconds.items()]
        return out

    def nothing_drawn(self):
        """Why the render drew no pixel, in a sentence a user can act on; None when it
        drew some (or the counts are not filled in)."""
        c = self.counts
        if not c or c.get("pixels shaded", 0) > 0:
            return None
        total = c["triangles in"]
        outside = c["frustum culled"] + c["clipped away"]
        if total and c["drawn"] == 0 and outside == total:
            return (f"all {total:,} triangles are outside the view volume: is the camera "
                    "looking away from the objects, or are near and far too close?")
        if total and c["drawn"] == 0 and c["backface culled"] > 0:
            return (f"{c['backface culled']:,} of {total:,} triangles were culled as back "
                    f"faces and the rest lie outside the view: is the camera inside or "
                    "behind the objects, or their winding reversed (render.cull: none, "
                    "objects[i].inside_out)?")
        if c["drawn"] == 0:
            return f"all {total:,} triangles are degenerate (no area on screen)"
        return (f"{c['drawn']:,} triangles were drawn but none covers a pixel centre: "
                "are the objects smaller than a pixel?")


@njit(cache=True, nogil=True)
def transform_rows(points, matrix, lo, hi, out):
    """out[lo:hi] = the rows [lo, hi) of points (V, 3) times a (4, 4) matrix (w = 1 in),
    the first out.shape[1] coordinates.

    A plain loop rather than a BLAS product, so that equal input rows give bit-equal
    output rows wherever they stand (watertight seams between duplicated vertices).
    """
    cols = out.shape[1]
    for i in range(lo, hi):
        x, y, z = points[i, 0], points[i, 1], points[i, 2]
        for r in range(cols):
            out[i, r] = (matrix[r, 0] * x + matrix[r, 1] * y + matrix[r, 2] * z
                         + matrix[r, 3])


def default_threads():
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()


class ObjectMatrices(NamedTuple):
    """An object transform's matrices: ``model``, ``linear`` (its 3x3 part in a 4x4, for
    directions), ``normal`` (the inverse transpose of that part in a 4x4) and
    ``normal3`` (that part alone), whether ``model`` is the identity, and the sign of
    the 3x3 part's determinant (-1: it mirrors)."""

    model: np.ndarray
    linear: np.ndarray
    normal: np.ndarray
    normal3: np.ndarray
    identity: bool
    handedness: float


def object_matrices(transform):
    """The ObjectMatrices of a scene Transform, computed once per value of translate,
    rotate and scale (their float64 bytes: -0.0 is not 0.0), not once per frame: an
    animation's or a batch's changed objects get their own. The arrays are shared
    between renders: read them, never write them."""
    key = tuple(np.asarray(v, dtype=np.float64).tobytes()
                for v in (transform.translate, transform.rotate, transform.scale))
    return _matrices_of(key)


@functools.lru_cache(maxsize=4096)
def _matrices_of(key):
    translate, rotate, scale = (np.frombuffer(k, dtype=np.float64) for k in key)
    model = transforms.model_matrix(translate, rotate, scale)
    linear = np.identity(4)
    linear[:3, :3] = model[:3, :3]
    normal3 = transforms.normal_matrix(model)
    normal = np.identity(4)
    normal[:3, :3] = normal3
    return ObjectMatrices(model, linear, normal, normal3,
                          bool(np.array_equal(model, np.identity(4))),
                          float(np.sign(np.linalg.det(model[:3, :3]))))


def _value_key(value):
    """A hashable key of a scene value: exact for numbers (their float64 bytes)."""
    if value is None or isinstance(value, str):
        return value
    return np.asarray(value, dtype=np.float64).tobytes()


def camera_matrices(camera, width, height):
    """transforms.camera_matrices, computed once per value of the camera's fields and
    the image size rather than once per frame (an orbit's frames each get their own);
    copies, so no render can change another's."""
    key = (width, height) + tuple(_value_key(getattr(camera, f.name))
                                  for f in dataclasses.fields(camera))
    found = _cameras.get(key)
    if found is None:
        if len(_cameras) >= 256:
            _cameras.clear()
        found = _cameras[key] = transforms.camera_matrices(camera, width, height)
    return tuple(a.copy() for a in found)


_cameras = {}


def _transform_into(points, matrix, out, pool, parts):
    """out = the rows of points (V, 3) times a (4, 4) matrix (see transform_rows), in
    ``pool``'s threads for many rows."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    geometry.run_chunks(pool, parts, points.shape[0],
                        lambda lo, hi: transform_rows(points, matrix, lo, hi, out),
                        None)
    return out


def _gather(scene, need_tangent=False, pool=None, parts=1, ws=None):
    """Concatenate every object into world-space arrays (transformed in ``pool``'s
    threads when given).

    Returns pos (V, 3), nrm (V, 3), uvs (V, 2) (zeros for meshes without), tangents
    (V, 4) (world tangent and handedness, zeros unless ``need_tangent``), vert_mat (V,)
    int32, faces (F, 3) int32, face_mat (F,) int32. ``ws``: the Workspace the arrays
    are kept in (written in place, object by object, with no concatenation; zeros
    nobody writes are its ``zeros``); new arrays without. A scene of one object
    without a transform gets its mesh's own arrays, not copies.
    """
    empty = ws.empty if ws is not None else geometry._fresh
    zeros = ws.zeros if ws is not None else _fresh_zeros
    objects = scene.objects
    nvs = [obj.mesh.positions.shape[0] for obj in objects]
    nfs = [obj.mesh.faces.shape[0] for obj in objects]
    nv, nf = sum(nvs), sum(nfs)
    one = len(objects) == 1
    if not one:
        pos = empty("world positions", (nv, 3), np.float64)
        nrm = empty("world normals", (nv, 3), np.float64)
        uvs = empty("vertex uvs", (nv, 2), np.float64)
        faces = empty("faces", (nf, 3), np.int32)
    vert_mat = empty("vertex objects", nv, np.int32)
    face_mat = empty("face objects", nf, np.int32)
    tans = np.zeros((nv, 4)) if need_tangent else zeros("tangents", (nv, 4))
    a = fa = 0
    for index, obj in enumerate(objects):
        mesh = obj.mesh
        m = object_matrices(obj.transform)
        b, fb = a + nvs[index], fa + nfs[index]
        positions = np.ascontiguousarray(mesh.positions, dtype=np.float64)
        mesh_faces = mesh.faces.astype(np.int32, copy=False)
        if obj.inside_out:
            # Seen from inside: the inner side becomes the front (the winding reversed,
            # the normals negated below), lit from within.
            mesh_faces = mesh_faces[:, ::-1]
        if one:
            if m.identity:
                # No transform (most meshes as loaded): the mesh's own arrays, not copies.
                # The product would give the same numbers but for the sign of zeros.
                pos = positions
                nrm = np.ascontiguousarray(mesh.normals, dtype=np.float64)
            else:
                pos = _transform_into(positions, m.model,
                                      empty("world positions", (nv, 3), np.float64),
                                      pool, parts)
                nrm = _transform_into(mesh.normals, m.normal,
                                      empty("world normals", (nv, 3), np.float64),
                                      pool, parts)
            if obj.inside_out:   # negated into a kept buffer, never the mesh's own
                nrm = np.negative(nrm, out=(nrm if not m.identity else
                                            empty("world normals", (nv, 3), np.float64)))
            uvs = (np.asarray(mesh.uvs, dtype=np.float64) if mesh.uvs is not None
                   else zeros("uvs", (nv, 2)))
            if mesh_faces.flags.c_contiguous:
                faces = mesh_faces
            else:   # reversed (inside out)
                faces = empty("faces", (nf, 3), np.int32)
                faces[:] = mesh_faces
        else:
            if m.identity:   # copied, not multiplied (as for one object)
                pos[a:b] = positions
                nrm[a:b] = mesh.normals
            else:
                _transform_into(positions, m.model, pos[a:b], pool, parts)
                _transform_into(mesh.normals, m.normal, nrm[a:b], pool, parts)
            if obj.inside_out:
                np.negative(nrm[a:b], out=nrm[a:b])
            uvs[a:b] = mesh.uvs if mesh.uvs is not None else 0.0
            faces[fa:fb] = mesh_faces
            if a:
                faces[fa:fb] += a
        if need_tangent and mesh.uvs is not None and _needs_tangents(obj.material):
            flip = -1.0 if obj.inside_out else 1.0
            local = tangents.vertex_tangents(positions, mesh.normals, mesh.uvs, mesh.faces)
            tans[a:b, :3] = _transform_into(np.ascontiguousarray(local[:, :3]), m.linear,
                                            np.empty((b - a, 3)), None, 1)
            # A mirroring model matrix (or an inside-out object) flips the bitangent.
            tans[a:b, 3] = local[:, 3] * m.handedness * flip
        vert_mat[a:b] = index
        face_mat[fa:fb] = index
        a, fa = b, fb
    return pos, nrm, uvs, tans, vert_mat, faces, face_mat


def _fresh_zeros(name, shape, dtype=np.float64):
    """np.zeros with a Workspace.zeros signature: new zeros each call."""
    return np.zeros(shape, dtype)


def _needs_tangents(material):
    normal_map = getattr(material, "normal_map", None)
    return (getattr(material, "bump_map", None) is not None
            or (normal_map is not None and normal_map.space == "tangent"))


def _material_table(scene):
    """One material row per object (index = object index), with effective modes."""
    table = shading.material_table([obj.material for obj in scene.objects])
    for row, (mode, colour) in zip(table, variants.effective_modes(scene)):
        row[shading.MAT_MODE] = shading.SHADING_MODES[mode]
        if colour is not None:
            row[shading.MAT_DIFFUSE:shading.MAT_DIFFUSE + 3] = colour
    return table


def _load(spec, wrap=None, srgb=False):
    return textures.load_texture(spec.image, spec.filter, wrap or spec.wrap, spec.scale,
                                 srgb=srgb, alpha=getattr(spec, "alpha", False))


def _texture_pack(scene, table, view_rot, ambient, dirlights):
    """Load (or compute) every texture the scene's materials use and pack them.

    Fills the map columns of the material ``table``: each map's kind (renderer/kinds.py)
    and index, an image of the TexturePack (phong maps are computed here from the
    material and the scene's lights) or a row of the returned procedural table; and every
    row's normal matrix (object-space normal maps, procedural bump maps). Returns the
    TexturePack and the (P, procedural.PARAMS_SIZE) float64 procedural table.
    """
    found, rows = [], []
    # Colour textures (texture, matcap) of an srgb scene are decoded to linear; the
    # other maps are data.
    srgb = scene.image.color_space == "srgb"

    def put(row, column, spec, wrap=None, colour=False):
        """Map ``column`` of material ``row`` (and its kind column) refers to ``spec``."""
        if variants.is_procedural(spec):
            rows.append(procedural.pack(spec.name, spec.params))
            kind, index = kinds.TEX_PROCEDURAL, len(rows) - 1
        else:
            found.append(spec if isinstance(spec, textures.Texture)
                         else _load(spec, wrap, srgb and colour))
            kind, index = kinds.TEX_IMAGE, len(found) - 1
        row[shading.MAT_MAP_KIND[column]] = kind
        row[column] = index

    for obj, row in zip(scene.objects, table):
        m = obj.material
        nmat = object_matrices(obj.transform).normal3 * (-1.0 if obj.inside_out else 1.0)
        row[shading.MAT_NORMAL_MATRIX:shading.MAT_NORMAL_MATRIX + 9] = nmat.ravel()
        if getattr(m, "texture", None) is not None:
            put(row, shading.MAT_TEXTURE, m.texture, colour=True)
            colour = found[-1] if row[shading.MAT_TEXTURE_KIND] == kinds.TEX_IMAGE else None
            if colour is not None and colour.alpha is not None:
                # A texture with alpha: its colour premultiplied, and its alpha map.
                put(row, shading.MAT_ALPHA_MAP, colour.alpha)
        if getattr(m, "specular_map", None) is not None:
            put(row, shading.MAT_SPECULAR_MAP, m.specular_map)
        normal_map = getattr(m, "normal_map", None)
        if normal_map is not None:
            put(row, shading.MAT_NORMAL_MAP, normal_map.texture)
            if normal_map.space == "object":
                row[shading.MAT_NORMAL_SPACE] = shading.NORMAL_OBJECT
        bump_map = getattr(m, "bump_map", None)
        if bump_map is not None:
            put(row, shading.MAT_BUMP_MAP, bump_map.texture)
            row[shading.MAT_BUMP_STRENGTH] = bump_map.strength
        mode = int(row[shading.MAT_MODE])
        if mode == shading.PHONG_MAP:
            size = getattr(m, "phong_map_size", 256)
            d, s = lightmaps.phong_map(row, view_rot, ambient, dirlights, size)
            put(row, shading.MAT_LIGHT_MAP,
                textures.make_texture(d, "bilinear", "clamp", name="phong map D"))
            put(row, shading.MAT_LIGHT_MAP_S,
                textures.make_texture(s, "bilinear", "clamp", name="phong map S"))
        elif mode == shading.MATCAP:
            put(row, shading.MAT_LIGHT_MAP, m.matcap, wrap="clamp", colour=True)
    table_rows = (np.array(rows, dtype=np.float64) if rows
                  else np.zeros((0, procedural.PARAMS_SIZE)))
    return textures.pack(found), table_rows


def farthest_first(pos, faces, view):
    """The painter's order of ``faces``: by the eye-space depth of each centroid,
    farthest first, stably (ties keep file order); int64 face indices."""
    centroid = pos[faces].mean(axis=1)
    eye_depth = -(centroid @ view[2, :3] + view[2, 3])
    return np.argsort(-eye_depth, kind="stable").astype(np.int64)


def transparent_last(scene, faces, face_mat, pos, view):
    """The z-buffer's drawing order with transparent materials (SCENE_FORMAT.md,
    Transparency): every opaque face first, in file order, then the transparent ones
    farthest first by centroid eye depth, stably. Clipping and binning keep this order
    (renderer/geometry.py, renderer/raster/bands.py), so each pixel blends its
    transparent surfaces back to front over the opaque ones.

    With ``visibility: painter`` there is no depth buffer to hold the opaque surfaces'
    depth against: there, transparent triangles take their place in the one painter's
    order of all triangles (farthest first), blended as they are drawn, so that a nearer
    opaque surface still covers a pane behind it."""
    blended = np.array([obj.material.transparent for obj in scene.objects], dtype=bool)
    clear = blended[face_mat]
    opaque = np.flatnonzero(~clear)
    glass = np.flatnonzero(clear)
    glass = glass[farthest_first(pos, faces[glass], view)]
    return np.concatenate([opaque, glass]).astype(np.int64)


def buffer_bytes_per_sample(variant):
    """Bytes of render buffers per sample: float32 colour (none where the kernel writes
    the 8-bit image itself: bytes_out), float64 depth if used."""
    return (0 if variant.bytes_out else 12) + (8 if variant.zbuffer else 0)


#: Bands drawn by one call of the raster kernel: between calls a thread checks whether
#: the render was interrupted. 4 bands of 3840 pixels are under 0.3 s of the slowest
#: example's work; the calls cost microseconds.
BANDS_PER_CALL = 4

#: The type of the colour sample buffer: the kernels compute in float64 and store each
#: sample rounded to float32 (half the memory; 2^-24 relative, far below 1/255).
SAMPLE_DTYPE = np.float32


def render(scene, threads=None, stats=None, sample_dtype=None, outputs=None):
    """Render a Scene to an (H, W, 3) uint8 array (row 0 at the top); with ``outputs``
    (names from renderer.outputs.NAMES), a dict name -> array of those outputs instead.

    threads      : number of threads (default: the cores this process may use)
    stats        : a RenderStats to fill, or None
    sample_dtype : the colour sample buffer's type, given where the caller wants one
                   kept (the stability suite): np.float32, or np.float64 to keep every
                   sample in double precision. None: SAMPLE_DTYPE, or no sample buffer
                   at all where the kernel writes the 8-bit image itself
                   (variants.writes_bytes; the same bits as the buffer and its resolve)
    outputs      : None (the image), or names such as ("color", "depth"): the outputs
                   beyond colour are computed by renderer/outputs.py, only when asked

    A cached kernel that cannot be read (a corrupt or truncated file) is dropped and
    compiled again (kernel_cache.recovering). Ctrl-C stops the raster threads within a
    few bands (see _render).
    """
    names = None if outputs is None else _outputs().check_names(outputs)
    return kernel_cache.recovering(
        lambda: _render_once(scene, threads, stats, sample_dtype, names))


def _outputs():
    """renderer.outputs, imported when a render asks for outputs beyond colour."""
    from . import outputs

    return outputs


def _render_once(scene, threads, stats, sample_dtype, wanted=None):
    t0 = time.perf_counter()
    width, height = scene.image.width, scene.image.height
    variant = variants.variant_for(scene, wanted)
    keep_samples = sample_dtype is not None
    if not keep_samples:
        sample_dtype = np.dtype(SAMPLE_DTYPE)
    else:   # a sample buffer asked for: kept whole, and resolved
        sample_dtype = np.dtype(sample_dtype)
        variant = variant._replace(bytes_out=False)
    cam = scene.camera
    view, proj, eye, view_dir = camera_matrices(cam, width, height)
    ortho = cam.projection == "orthographic"
    ambient, dirlights, ptlights = shading.light_tables(scene.lights)
    materials = _material_table(scene)

    threads = max(1, threads or default_threads())
    pool = threadpool.pool(threads)   # kept from one render to the next
    with workspace.borrowed() as ws:
        extra = {}   # the outputs beyond colour, when ``wanted`` asks for some
        image, counters, counts, seconds = _render(scene, variant, view, proj, eye,
                                                   view_dir, ortho, ambient, dirlights,
                                                   ptlights, materials, threads, pool, t0,
                                                   sample_dtype, ws, wanted, extra,
                                                   keep_samples)
    if stats is not None:
        names = geometry.STAT_NAMES
        stats.counts.update({names[k]: int(counters[k]) for k in range(len(names))})
        stats.counts["fragments"] = int(counts[:, scanline.COUNT_FRAGMENTS].sum())
        stats.counts["pixels shaded"] = int(counts[:, scanline.COUNT_SHADED].sum())
        stats.seconds.update(seconds)
    if wanted is None:
        return image
    extra["color"] = image
    return {name: extra[name] for name in wanted}


def _render(scene, variant, view, proj, eye, view_dir, ortho, ambient, dirlights, ptlights,
            materials, threads, pool, t0, sample_dtype, ws, names=None, extra=None,
            keep_samples=False):
    """The stages of render: (image, geometry counters, raster counts, seconds). The
    scratch arrays come from workspace ``ws``; the image is a new array. The outputs in
    ``names`` other than color go into the dict ``extra`` (renderer/outputs.py).
    ``keep_samples``: the caller reads the whole sample buffer (through the resolve: the
    stability suite), so it is not drawn band by band into band buffers."""
    s = scene.render.samples
    width, height = scene.image.width, scene.image.height
    bw, bh = width * s, height * s
    pos, nrm, uvs, tans, vert_mat, faces, face_mat = _gather(scene, variant.need_tangent,
                                                             pool, threads, ws)
    nv = pos.shape[0]
    # Object-space positions, where procedural textures are evaluated.
    opos = (np.concatenate([obj.mesh.positions for obj in scene.objects]).astype(np.float64)
            if variant.procedural else ws.zeros("object positions", (nv, 3)))
    view_rot = np.ascontiguousarray(view[:3, :3])
    pack, proc = _texture_pack(scene, materials, view_rot, ambient, dirlights)
    mvp = proj @ view
    # Shadow maps (renderer/shadows.py), drawn before the camera's geometry; a scene
    # without shadows passes None (its kernels are compiled without them) and empty tables.
    shadow = None
    shadow_seconds = 0.0
    if variant.has_shadow:
        ts = time.perf_counter()
        cut = (uvs, materials, pack.arrays) if variant.alpha_test else None
        shadow = shadows.build(scene, pos, faces, face_mat, mvp, pool, threads, ws.empty,
                               cut)
        shadow_seconds = time.perf_counter() - ts
    shadow_tables = shadow if shadow is not None else shadows.empty_tables()
    lay = variant.layout()
    bpersp = variant.perspective_correct
    clip = ws.empty("clip", (nv, 4))
    attrs = ws.empty("attrs", (nv, lay.size))
    codes = ws.empty("codes", nv, np.int32)
    ndc = ws.empty("ndc", (nv, 2))
    screen = ws.empty("screen", (nv, 4))
    sattrs = ws.empty("sattrs", (nv, lay.size))

    def vertices(lo, hi):   # every per-vertex pass over one share of the vertices
        geometry.project_and_code(pos, mvp, lo, hi, clip, codes, ndc)
        geometry.vertex_attributes(pos, nrm, uvs, tans, opos, vert_mat, materials, eye,
                                   view_dir, ortho, ambient, dirlights, ptlights, lay.col_d,
                                   lay.col_s, lay.uv, lay.obj, lay.normal, lay.pos,
                                   lay.tangent, lo, hi, attrs, shadow)
        geometry.screen_vertices(clip, attrs, bw, bh, bpersp, lo, hi, screen, sattrs)

    geometry.run_chunks(pool, threads, nv, vertices, None)
    if variant.zbuffer and variant.blend:
        order = transparent_last(scene, faces, face_mat, pos, view)
    elif variant.zbuffer:
        order = ws.iota(faces.shape[0])
    else:
        # Painter's algorithm: eye-space depth of each centroid, farthest first, stably.
        # (Transparent triangles take their place in it: see transparent_last.)
        order = farthest_first(pos, faces, view)
    tris, tri_colour, tri_mat, new_clip, new_attrs, counters = geometry.cull_and_clip(
        clip, attrs, faces, face_mat, order, pos, materials,
        geometry.CULL_MODES[scene.render.cull], eye, view_dir, ortho, ambient, dirlights,
        ptlights, variant.has_flat, pool, threads, codes, ndc, variant.has_const,
        variant.zbuffer and not variant.blend, ws.empty, shadow)
    nk = new_clip.shape[0]
    if nk:   # the vertices made by clipping go after the others
        # Into kept buffers (a concatenation's fresh pages cost more than the copy: 70
        # ms a frame for the clipping benchmark's 17 MB).
        all_screen = ws.empty("screen and clipped", (nv + nk, 4))
        all_sattrs = ws.empty("sattrs and clipped", (nv + nk, lay.size))
        all_screen[:nv] = screen
        all_sattrs[:nv] = sattrs
        screen, sattrs = all_screen, all_sattrs
        geometry.screen_vertices(new_clip, new_attrs, bw, bh, bpersp, 0, nk, screen[nv:],
                                 sattrs[nv:])
    t1 = time.perf_counter()

    band_start, band_tris = bands.bin_triangles(screen, tris, bh, pool, threads, ws.empty)
    image = np.empty((height, width, 3), np.uint8)
    n_bands = band_start.shape[0] - 1
    workers = max(1, min(threads, n_bands))
    # Where each band's pixel rows lie in that band alone (s divides its rows), a
    # thread resolves its bands as soon as it has drawn them, while their samples are
    # still in its cache; otherwise the rows are resolved after every band is drawn.
    fused = BAND_ROWS % s == 0 and not variant.bytes_out
    # Band buffers: resolved band by band, and with nothing reading the samples after
    # (no output beyond colour, no caller asking for them), each thread draws its bands
    # into buffers of one band's rows, its own, that stay in its cache from the clear to
    # the resolve; the whole sample buffers of a supersampled 1920x1080 image are 660 MB
    # of memory traffic a frame (float32 RGB and float64 depth, 16 samples a pixel).
    banded = fused and not keep_samples and not (names and set(names) - {"color"})
    # Cleared band by band in the threads: the samples, or the image itself where the
    # kernel writes it (bytes_out: one sample a pixel, resolved as it is written).
    if variant.bytes_out:
        colour = image
    elif banded:
        colour = [ws.empty(f"colour band {k}", (min(BAND_ROWS, bh), bw, 3), sample_dtype)
                  for k in range(workers)]
    else:
        colour = ws.empty("colour", (bh, bw, 3), sample_dtype)
    if not variant.zbuffer:
        depth = np.zeros((1, 1))
    elif banded:
        depth = [ws.empty(f"depth band {k}", (min(BAND_ROWS, bh), bw)) for k in range(workers)]
    else:
        depth = ws.empty("depth", (bh, bw))
    background = np.asarray(scene.image.background, dtype=np.float64)
    rule = resolve.pixel_rule(variant.srgb, variant.reinhard, scene.image.exposure)
    t2 = time.perf_counter()

    counts = np.zeros((workers, 2), np.int64)
    precompile.wait(variant)   # a child compiling this kernel (see precompile.py), if any
    kernel = scanline.raster_kernel(variant)

    stop = threading.Event()
    if variant.maps_colour:   # version 2's colour pipeline (raster/resolve.py)
        mapped = resolve.mapped_kernel(variant.srgb, variant.reinhard)
        exposure_scale = 2.0 ** scene.image.exposure

    def output(j0, j1, samples=None):
        """Resolve the pixel rows [j0, j1) from the sample buffer, or from ``samples``,
        a band buffer holding those rows' samples from its first row."""
        source, out, a, b = ((colour, image, j0, j1) if samples is None
                             else (samples, image[j0:j1], 0, j1 - j0))
        if variant.maps_colour:
            mapped(source, s, exposure_scale, out, a, b)
        else:
            resolve.resolve_rows(source, s, out, a, b)

    rows_per_band = BAND_ROWS // s
    resolve_seconds = [0.0] * workers

    def draw(k):
        # A few bands a call (band buffers: one), so that an interrupt (Ctrl-C, SIGTERM:
        # the main thread sets ``stop``) ends the raster stage within a few bands' time,
        # not at its end.
        own = np.arange(k, n_bands, workers, dtype=np.int64)
        step = 1 if banded else BANDS_PER_CALL
        samples, zbuf = (colour[k], depth[k] if variant.zbuffer else depth) if banded \
            else (colour, depth)
        for first in range(0, own.shape[0], step):
            if stop.is_set():
                return
            chunk = own[first:first + step]
            kernel(chunk, band_start, band_tris, screen, sattrs,
                   tris, tri_colour, tri_mat, materials, samples, zbuf, bh, True,
                   background, rule, eye, view_dir, ortho, view_rot, ambient, dirlights,
                   ptlights, *pack.arrays, proc, counts[k], *shadow_tables)
            if fused:
                ts = time.perf_counter()
                for b in chunk.tolist():
                    output(b * rows_per_band, min((b + 1) * rows_per_band, height),
                           samples if banded else None)
                resolve_seconds[k] += time.perf_counter() - ts

    def output_share(k):
        rows = np.linspace(0, height, workers + 1).astype(np.int64)
        output(rows[k], rows[k + 1])

    if pool is None or workers == 1:
        draw(0)
    else:
        # This thread only waits here, so that Ctrl-C reaches it at once.
        pool.map(draw, range(workers), stop=stop.set, here=False)
    t3 = time.perf_counter()
    if not (fused or variant.bytes_out):
        if pool is None or workers == 1:
            output_share(0)
        else:
            pool.map(output_share, range(workers))
    t4 = time.perf_counter()
    # Resolved band by band in the raster threads, the output stage is the longest
    # time a thread spent resolving, taken out of the raster stage's.
    fused_output = max(resolve_seconds) if fused else 0.0
    seconds = {"geometry": t1 - t0 - shadow_seconds, "setup": t2 - t1,
               "raster and shade": t3 - t2 - fused_output, "output": t4 - t3 + fused_output}
    if shadow is not None:
        seconds["shadow maps"] = shadow_seconds
    if names and set(names) - {"color"}:
        # Outputs beyond colour, from the arrays of this render (renderer/outputs.py);
        # a render that asks for none never gets here, so compiles none of it.
        out = _outputs()
        parts = {}
        extra.update(out.compute(
            names, scene, variants.output_flags(variant, names), proj, clip, codes, ndc,
            order, (pos, nrm, uvs, tans, vert_mat, faces, face_mat), opos, materials, pack,
            proc, colour, s, screen, tris, tri_mat, geometry.CULL_MODES[scene.render.cull],
            eye, view_dir, ortho, ambient, dirlights, ptlights, variant.zbuffer, pool,
            threads, parts, ws.empty, alpha_test=variant.alpha_test))
        seconds["outputs"] = time.perf_counter() - t4
        seconds.update(parts)
    return image, counters, counts, seconds
