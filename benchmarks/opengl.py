"""An OpenGL reference renderer of our scenes: moderngl on Mesa's llvmpipe, headless (EGL).

    from benchmarks.opengl import GLRenderer
    gl = GLRenderer()
    ok, reason = gl.available()          # (False, "why") when moderngl or EGL cannot start
    image = gl.render(scene)             # (H, W, 3) uint8, row 0 at the top, like ours
    gl.last_seconds                      # clear + draw + glFinish, no upload or compile

It draws what ``renderer.render`` draws from the same input, so that the two images can
be compared pixel for pixel (benchmarks/compare_gl.py, tests/test_opengl.py):

- the same world-space arrays (``pipeline._gather``), material rows with the effective
  modes (``pipeline._material_table``) and light tables (``shading.light_tables``);
- the same view and projection matrices, with clip-space y negated in the vertex shader
  (SCENE_FORMAT.md, Conventions): GL's window row y is then our image row y, the first
  row glReadPixels returns is the top of the image, and clockwise GL winding is front;
- ``visibility: zbuffer``: depth test GL_LESS, depth cleared to 1.0, a 32-bit float depth
  buffer where the driver takes one; ``painter``: no depth test, faces sorted by the
  eye-space depth of their centroids, farthest first, stably (GL draws the primitives
  of one draw call in order);
- ``render.cull``: GL face culling with front = clockwise after the y flip;
- the contract's shading formula written again here, independently of
  ``renderer.shading``: in GLSL (float32) per vertex for ``gouraud`` and per pixel for
  ``phong`` (normalised vertex normals, interpolated, renormalised), and in numpy
  (float64) per face for ``flat`` (face normal and centroid, read in the fragment shader
  through gl_PrimitiveID); ``unlit`` is the material's diffuse colour;
- one draw call per run of consecutive faces (in drawing order) with one material, by a
  program made for that material's mode and the scene's light counts (like our kernel
  variants), with the material and the lights as uniforms;
- ``perspective_correct: false``: ``noperspective`` varyings;
- ``samples: s``: an s*W x s*H float32 (RGBA32F) framebuffer, each sample clamped to
  [0, 1], box-filtered in float64 and written as floor(255 c + 0.5).

Known differences from ours: llvmpipe snaps vertices to 1/256 pixel and shades in
float32, so edge pixels and the last bit of a colour may differ. With
``perspective_correct: false`` GL is no reference where triangles are clipped: the
contract interpolates clipped vertices in clip space, GL in window space, and llvmpipe
(Mesa 22.3) gives NaN ``noperspective`` varyings on triangles it clips (a constant normal
comes out NaN, and the pixel shows the ambient term only). Textures are not drawn (the
renderer does not draw them yet either).

Needs ``pip install moderngl`` and Mesa's EGL and llvmpipe with the GL dispatch library
(Debian: libegl1 libegl-mesa0 libgl1-mesa-dri libgl1).
"""
import os
import statistics
import time

import numpy as np

from renderer import pipeline, shading, transforms

# Each run of faces with one material is drawn by a program made for that material's
# shading mode and the scene's lights, like our kernel variants (renderer/variants.py):
# light counts and switches are compile-time constants, the material and the lights are
# uniforms. llvmpipe compiles a shader once per state, and constant loop bounds and
# uniform (not per-fragment) material data keep its fragment code short.
_GLSL_HEADER = """#version 430
#define MODE_{mode}
#define N_DIR {n_dir}
#define N_POINT {n_point}
#define ORTHO {ortho}
#define SPECULAR {specular}
#define NEED_POS {need_pos}
#define INTERP {interp}
"""

# The contract's Phong reflection model (SCENE_FORMAT.md, "Shading"), in world space.
_GLSL_SHADE = """
uniform vec3 u_kd;            // diffuse
uniform vec3 u_ka;            // ambient
uniform vec3 u_ks;            // specular
uniform float u_shininess;
uniform vec3 u_ambient;       // the sum of the ambient lights
uniform vec3 u_eye;
uniform vec3 u_view_dir;      // unit eye - target: V of orthographic cameras
#if N_DIR > 0
uniform vec3 u_dir_l[N_DIR];  // unit vector toward the light, -normalize(direction)
uniform vec3 u_dir_c[N_DIR];
#endif
#if N_POINT > 0
uniform vec3 u_pt_pos[N_POINT];
uniform vec3 u_pt_c[N_POINT];
uniform vec3 u_pt_att[N_POINT];  // c, l, q
#endif

vec3 unit_or_zero(vec3 x) {
    float n = length(x);
    return n > 0.0 ? x / n : vec3(0.0);
}

vec3 view_vector(vec3 p) {
#if ORTHO
    return u_view_dir;
#else
    return unit_or_zero(u_eye - p);
#endif
}

// C * (diffuse * max(N.L, 0) + specular * max(R.V, 0)^shininess), specular where N.L > 0.
vec3 one_light(vec3 n, vec3 l, vec3 v, vec3 c) {
    float ndl = dot(n, l);
    if (ndl <= 0.0) return vec3(0.0);
    vec3 term = u_kd * ndl;
#if SPECULAR
    vec3 r = 2.0 * ndl * n - l;
    float rdv = max(dot(r, v), 0.0);
    // pow(0, y) is undefined in GLSL for y <= 0; the contract's x^0 is 1.
    float spec = u_shininess == 0.0 ? 1.0 : (rdv > 0.0 ? pow(rdv, u_shininess) : 0.0);
    term += u_ks * spec;
#endif
    return c * term;
}

vec3 shade(vec3 p, vec3 n, vec3 v) {
    vec3 colour = u_ambient * u_ka;
#if N_DIR > 0
    for (int k = 0; k < N_DIR; ++k)
        colour += one_light(n, u_dir_l[k], v, u_dir_c[k]);
#endif
#if N_POINT > 0
    for (int k = 0; k < N_POINT; ++k) {
        vec3 e = u_pt_pos[k] - p;
        float d = length(e);
        vec3 att = u_pt_att[k];
        colour += one_light(n, unit_or_zero(e), v, u_pt_c[k] / (att.x + att.y * d + att.z * d * d));
    }
#endif
    return colour;
}
"""

_VERTEX = """
layout(location = 0) in vec3 in_pos;   // world space
uniform mat4 u_clip;                   // P * V with its y row negated
#if defined(MODE_GOURAUD) || defined(MODE_PHONG)
layout(location = 1) in vec3 in_nrm;   // world space, not yet normalised
#endif
#if defined(MODE_GOURAUD)
INTERP out vec3 v_colour;
#elif defined(MODE_PHONG)
INTERP out vec3 v_nrm;
#if NEED_POS
INTERP out vec3 v_pos;
#endif
#endif

void main() {
    gl_Position = u_clip * vec4(in_pos, 1.0);
#if defined(MODE_GOURAUD)
    v_colour = shade(in_pos, unit_or_zero(in_nrm), view_vector(in_pos));
#elif defined(MODE_PHONG)
    v_nrm = unit_or_zero(in_nrm);
#if NEED_POS
    v_pos = in_pos;
#endif
#endif
}
"""

_FRAGMENT = """
layout(location = 0) out vec4 out_colour;   // float32 target: no clamping here
#if defined(MODE_FLAT)
// Face colours in drawing order; gl_PrimitiveID counts from 0 in each draw call.
layout(std430, binding = 0) readonly buffer FaceColours { vec4 face_colours[]; };
uniform int u_face_base;
#elif defined(MODE_GOURAUD)
INTERP in vec3 v_colour;
#elif defined(MODE_PHONG)
INTERP in vec3 v_nrm;
#if NEED_POS
INTERP in vec3 v_pos;
#endif
#endif

void main() {
#if defined(MODE_UNLIT)
    out_colour = vec4(u_kd, 1.0);
#elif defined(MODE_FLAT)
    out_colour = vec4(face_colours[u_face_base + gl_PrimitiveID].xyz, 1.0);
#elif defined(MODE_GOURAUD)
    out_colour = vec4(v_colour, 1.0);
#else
#if NEED_POS
    vec3 p = v_pos;
#else
    vec3 p = vec3(0.0);   // unused: directional lights, and V constant or no specular
#endif
    out_colour = vec4(shade(p, unit_or_zero(v_nrm), view_vector(p)), 1.0);
#endif
}
"""

_MODE_NAMES = {shading.UNLIT: "UNLIT", shading.FLAT: "FLAT", shading.GOURAUD: "GOURAUD",
               shading.PHONG: "PHONG"}

GL_DEPTH_COMPONENT32F = 0x8CAC
GL_RENDERBUFFER = 0x8D41


def flat_colours(pos, faces, face_mat, materials, eye, view_dir, ortho, ambient,
                 dirlights, ptlights):
    """The contract's formula once per face, at its centroid with its face normal (float64).

    pos (V, 3), faces (F, 3), face_mat (F,), materials (M, MAT_SIZE), light tables as
    ``shading.light_tables`` returns them. Returns (F, 3) float64 colours (unclamped).
    Written with numpy, apart from renderer.shading, so that GL checks our numbers.
    """
    p0, p1, p2 = pos[faces[:, 0]], pos[faces[:, 1]], pos[faces[:, 2]]
    centroid = (p0 + p1 + p2) / 3.0
    n = _unit(np.cross(p1 - p0, p2 - p0))
    v = np.broadcast_to(view_dir, centroid.shape) if ortho else _unit(eye - centroid)
    m = materials[face_mat]
    kd = m[:, shading.MAT_DIFFUSE:shading.MAT_DIFFUSE + 3]
    ka = m[:, shading.MAT_AMBIENT:shading.MAT_AMBIENT + 3]
    ks = m[:, shading.MAT_SPECULAR:shading.MAT_SPECULAR + 3]
    sh = m[:, shading.MAT_SHININESS]
    colour = ambient * ka

    def add(l, c):
        ndl = np.sum(n * l, axis=1)
        lit = ndl > 0.0
        r = 2.0 * ndl[:, None] * n - l
        rdv = np.maximum(np.sum(r * v, axis=1), 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            spec = np.where(sh == 0.0, 1.0, rdv ** sh)
        term = kd * np.where(lit, ndl, 0.0)[:, None] + ks * np.where(lit, spec, 0.0)[:, None]
        return c * term

    for light in dirlights:
        colour = colour + add(light[:3], light[3:6])
    for light in ptlights:
        e = light[:3] - centroid
        d = np.linalg.norm(e, axis=1)
        att = 1.0 / (light[6] + light[7] * d + light[8] * d * d)
        colour = colour + add(_unit(e), light[3:6] * att[:, None])
    return colour


def f4(values):
    """float32 bytes, as GL uniforms and buffers take them."""
    return np.ascontiguousarray(values, dtype=np.float32).tobytes()


def _unit(x):
    n = np.linalg.norm(x, axis=-1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(n > 0.0, x / np.where(n > 0.0, n, 1.0), 0.0)


def resolve(samples, s):
    """(s*H, s*W, 3) float32 samples -> (H, W, 3) uint8: clamp each sample to [0, 1] (NaN
    as 0), box filter in float64, floor(255 c + 0.5) (SCENE_FORMAT.md, "Shading")."""
    c = np.nan_to_num(samples.astype(np.float64), nan=0.0, posinf=1.0, neginf=0.0)
    c = np.clip(c, 0.0, 1.0)
    h, w = c.shape[0] // s, c.shape[1] // s
    c = c.reshape(h, s, w, s, 3).sum(axis=(1, 3)) * (1.0 / (s * s))
    return np.floor(255.0 * c + 0.5).astype(np.uint8)


class GLRenderer:
    """Draws scenes with OpenGL (moderngl, EGL, Mesa llvmpipe by default).

    require_llvmpipe : refuse (``available()`` says why) any GL but Mesa's llvmpipe, and
                       ask Mesa for software rendering (LIBGL_ALWAYS_SOFTWARE=1).
    threads          : llvmpipe's raster threads (LP_NUM_THREADS), read when the first
                       context of the process is made; None leaves Mesa's default (cores).
    """

    def __init__(self, require_llvmpipe=True, threads=None):
        self.require_llvmpipe = require_llvmpipe
        self.threads = threads
        self.ctx = None
        self.info = {}
        self.depth_bits = None       # 32 (float) or 24, of the last render
        self.last_seconds = None     # median of the timed frames of the last render
        self.last_times = []
        self.last_draws = 0          # draw calls (runs of one material) of the last render
        self._reason = None
        self._programs = {}

    # --- context ----------------------------------------------------------------------

    def available(self):
        """(True, "llvmpipe (...)") or (False, why moderngl or EGL cannot start)."""
        if self.ctx is not None:
            return True, self.info.get("GL_RENDERER", "")
        if self._reason is not None:
            return False, self._reason
        try:
            import moderngl
        except ImportError as err:
            self._reason = f"moderngl is not installed ({err}); pip install moderngl"
            return False, self._reason
        if self.require_llvmpipe:
            os.environ.setdefault("LIBGL_ALWAYS_SOFTWARE", "1")
        if self.threads:
            os.environ["LP_NUM_THREADS"] = str(int(self.threads))
        try:
            ctx = moderngl.create_standalone_context(backend="egl", require=430)
        except Exception as err:  # glcontext raises plain Exceptions for EGL failures
            self._reason = (f"cannot create a headless OpenGL 4.3 context through EGL: "
                            f"{str(err).strip() or type(err).__name__} (Debian: libegl1 "
                            f"libegl-mesa0 libgl1-mesa-dri libgl1)")
            return False, self._reason
        info = dict(ctx.info)
        renderer_name = str(info.get("GL_RENDERER", ""))
        if self.require_llvmpipe and "llvmpipe" not in renderer_name:
            ctx.release()
            self._reason = f"the EGL context renders with {renderer_name!r}, not llvmpipe"
            return False, self._reason
        self.ctx, self.info, self._moderngl = ctx, info, moderngl
        return True, renderer_name

    def _require(self):
        ok, reason = self.available()
        if not ok:
            raise RuntimeError(f"OpenGL is not available: {reason}")

    def _program(self, key):
        """The program of one variant key (see _variant), compiled once per renderer."""
        if key not in self._programs:
            mode, n_dir, n_point, ortho, specular, need_pos, persp = key
            header = _GLSL_HEADER.format(
                mode=_MODE_NAMES[mode], n_dir=n_dir, n_point=n_point, ortho=int(ortho),
                specular=int(specular), need_pos=int(need_pos),
                interp="smooth" if persp else "noperspective")
            self._programs[key] = self.ctx.program(
                vertex_shader=header + _GLSL_SHADE + _VERTEX,
                fragment_shader=header + _GLSL_SHADE + _FRAGMENT)
        return self._programs[key]

    def _depth_buffer(self, size):
        """A depth renderbuffer, re-specified as GL_DEPTH_COMPONENT32F where possible
        (moderngl makes 24-bit ones; ours is float64, so more bits are closer)."""
        rb = self.ctx.depth_renderbuffer(size)
        self.depth_bits = 24
        try:
            import ctypes
            egl = ctypes.CDLL("libEGL.so.1")
            egl.eglGetProcAddress.restype = ctypes.c_void_p
            egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
            bind_p = egl.eglGetProcAddress(b"glBindRenderbuffer")
            storage_p = egl.eglGetProcAddress(b"glRenderbufferStorage")
            if not (bind_p and storage_p):
                return rb
            bind = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_uint)(bind_p)
            storage = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_uint, ctypes.c_int,
                                       ctypes.c_int)(storage_p)
            bind(GL_RENDERBUFFER, rb.glo)
            storage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, size[0], size[1])
            bind(GL_RENDERBUFFER, 0)
            if self.ctx.error == "GL_NO_ERROR":
                self.depth_bits = 32
        except (OSError, AttributeError):
            pass
        return rb

    # --- drawing ----------------------------------------------------------------------

    def render(self, scene, repeats=1, dtype="f4"):
        """Draw ``scene``; returns (H, W, 3) uint8, row 0 at the top.

        One untimed frame first (llvmpipe compiles its shader variants at the first
        draw), then ``repeats`` timed frames (clear, draw, glFinish); ``last_seconds`` is
        their median and ``last_times`` all of them. Uploads and compiles are not timed.
        ``dtype``: "f4" an RGBA32F framebuffer (the comparison: clamping and rounding in
        numpy by our rule); "f1" RGBA8, GL's own clamp and rounding, for timing only.
        """
        self._require()
        ctx, mgl = self.ctx, self._moderngl
        s = scene.render.samples
        width, height = scene.image.width, scene.image.height
        bw, bh = width * s, height * s
        dims = np.ravel(self.info.get("GL_MAX_VIEWPORT_DIMS", (16384, 16384)))
        limit = min(int(self.info.get("GL_MAX_RENDERBUFFER_SIZE", 16384)),
                    *(int(v) for v in dims))
        if bw > limit or bh > limit:
            raise ValueError(f"{bw}x{bh} samples exceed this GL's limit of {limit} a side")

        # The same input as renderer.pipeline.render.
        cam = scene.camera
        view = transforms.look_at(cam.eye, cam.target, cam.up)
        proj = transforms.projection_matrix(cam, width / height)
        eye = np.asarray(cam.eye, dtype=np.float64)
        view_dir = eye - np.asarray(cam.target, dtype=np.float64)
        view_dir = view_dir / np.linalg.norm(view_dir)
        ortho = cam.projection == "orthographic"
        perspective_correct = bool(scene.render.perspective_correct)
        ambient, dirlights, ptlights = shading.light_tables(scene.lights)
        materials = pipeline._material_table(scene)
        pos, nrm, _uvs, _tangents, vert_mat, faces, face_mat = pipeline._gather(scene)

        if scene.render.visibility == "painter":
            # Eye-space depth of each centroid, farthest first, stably (ties: file order).
            centroid = pos[faces].mean(axis=1)
            eye_depth = -(centroid @ view[2, :3] + view[2, 3])
            order = np.argsort(-eye_depth, kind="stable")
            faces, face_mat = faces[order], face_mat[order]
        modes = materials[face_mat, shading.MAT_MODE].astype(np.int64)
        face_colour = np.zeros((max(len(faces), 1), 4), np.float32)
        is_flat = modes == shading.FLAT
        if is_flat.any():
            face_colour[np.flatnonzero(is_flat), :3] = flat_colours(
                pos, faces[is_flat], face_mat[is_flat], materials, eye, view_dir, ortho,
                ambient, dirlights, ptlights)

        # Runs of consecutive faces (in drawing order) with one material: one draw each.
        cuts = np.flatnonzero(np.diff(face_mat)) + 1
        starts = np.concatenate([[0], cuts]).astype(np.int64) if len(faces) else []
        ends = np.concatenate([cuts, [len(faces)]]).astype(np.int64) if len(faces) else []

        flip = np.diag([1.0, -1.0, 1.0, 1.0])
        shared = {"u_clip": f4((flip @ proj @ view).T), "u_ambient": f4(ambient),
                  "u_eye": f4(eye), "u_view_dir": f4(view_dir),
                  "u_dir_l": f4(dirlights[:, 0:3]), "u_dir_c": f4(dirlights[:, 3:6]),
                  "u_pt_pos": f4(ptlights[:, 0:3]), "u_pt_c": f4(ptlights[:, 3:6]),
                  "u_pt_att": f4(ptlights[:, 6:9])}

        owned = []
        previous = ctx.fbo if ctx.fbo is not None else ctx.detect_framebuffer(0)

        def own(obj):
            owned.append(obj)
            return obj

        try:
            vbo_pos = own(ctx.buffer(f4(pos)))
            vbo_nrm = own(ctx.buffer(f4(nrm)))
            ibo = own(ctx.buffer(np.ascontiguousarray(faces, np.int32).tobytes()))
            ssbo = own(ctx.buffer(face_colour.tobytes()))
            vaos = {}
            draws = []   # (program, vao, per-run uniforms, first index, index count)
            for a, b in zip(starts, ends):
                m = materials[face_mat[a]]
                mode = int(m[shading.MAT_MODE])
                spec = bool(m[shading.MAT_SPECULAR:shading.MAT_SPECULAR + 3].max() > 0.0)
                lit = mode in (shading.GOURAUD, shading.PHONG)
                need_pos = mode == shading.PHONG and (
                    len(ptlights) > 0 or (not ortho and spec))
                key = (mode, len(dirlights) if lit else 0, len(ptlights) if lit else 0,
                       ortho, spec and lit, need_pos, perspective_correct)
                prog = self._program(key)
                if key not in vaos:
                    content = [(vbo_pos, "3f", "in_pos")]
                    if "in_nrm" in prog:
                        content.append((vbo_nrm, "3f", "in_nrm"))
                    vaos[key] = own(ctx.vertex_array(prog, content, index_buffer=ibo,
                                                     index_element_size=4))
                    for name, data in shared.items():
                        if name in prog:
                            prog[name].write(data)
                run = {"u_kd": f4(m[shading.MAT_DIFFUSE:shading.MAT_DIFFUSE + 3]),
                       "u_ka": f4(m[shading.MAT_AMBIENT:shading.MAT_AMBIENT + 3]),
                       "u_ks": f4(m[shading.MAT_SPECULAR:shading.MAT_SPECULAR + 3]),
                       "u_shininess": f4([m[shading.MAT_SHININESS]]),
                       "u_face_base": np.array([a], np.int32).tobytes()}
                run = {name: data for name, data in run.items() if name in prog}
                draws.append((prog, vaos[key], run, 3 * int(a), 3 * int(b - a)))

            colour = own(ctx.renderbuffer((bw, bh), components=4, dtype=dtype))
            depth = own(self._depth_buffer((bw, bh)))
            fbo = own(ctx.framebuffer(color_attachments=[colour], depth_attachment=depth))
            fbo.use()
            ctx.viewport = (0, 0, bw, bh)
            ssbo.bind_to_storage_buffer(0)
            flags = 0
            if scene.render.visibility == "zbuffer":
                flags |= mgl.DEPTH_TEST
                ctx.depth_func = "<"
            if scene.render.cull != "none":
                flags |= mgl.CULL_FACE
                ctx.cull_face = scene.render.cull
            ctx.enable_only(flags)
            # Contract front = counter-clockwise in NDC, y up (renderer.geometry._keep:
            # NDC area > 0); with y negated that is GL's clockwise.
            ctx.front_face = "cw"
            background = [float(c) for c in scene.image.background]

            def frame():
                fbo.clear(*background, 1.0, depth=1.0)
                for prog, vao, run, first, count in draws:
                    for name, data in run.items():
                        prog[name].write(data)
                    vao.render(mgl.TRIANGLES, vertices=count, first=first)
                ctx.finish()

            frame()
            self.last_times = []
            for _ in range(max(1, int(repeats))):
                start = time.perf_counter()
                frame()
                self.last_times.append(time.perf_counter() - start)
            self.last_seconds = statistics.median(self.last_times)
            self.last_draws = len(draws)
            data = fbo.read(components=4, dtype="f4", alignment=1)
        finally:
            previous.use()   # moderngl rebinds its current framebuffer: not a released one
            for obj in reversed(owned):
                obj.release()
        samples = np.frombuffer(data, np.float32).reshape(bh, bw, 4)[:, :, :3]
        return resolve(samples, s)

    def close(self):
        for prog in self._programs.values():
            prog.release()
        self._programs.clear()
        if self.ctx is not None:
            self.ctx.release()
            self.ctx = None
