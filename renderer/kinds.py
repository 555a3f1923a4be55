"""Every kind of name a scene may use, one registry each, and the integer the kernels
store for it.

A registry is either a tuple of names (the order is the order messages list them in)
or, where a kernel stores the choice in a table, a dict {name: integer} whose values
are the kernels' constants, also named here (``PHONG``, ``WRAP_CLAMP``, ...). The scene
loader checks names against these registries; ``renderer.shading``, ``renderer.textures``,
``renderer.procedural`` and ``renderer.meshes.primitives`` import them rather than
spelling the names again. The integer values are part of the kernels' tables and must
not change.

This module imports nothing: the scene loader reads it on every ``scanline render``
before Numba is imported.

Each block below belongs to one part of the renderer; keep additions in their own block.
"""

# --- scene: camera, lights, render settings -----------------------------------------

#: ``camera.projection``: gluPerspective, glOrtho, or a pinhole camera as OpenCV gives it
#: (K, R, t).
PROJECTIONS = ("perspective", "orthographic", "opencv")
#: ``image.color_space``: how texels are read and pixels written (linear: as version 1).
COLOR_SPACES = ("linear", "srgb")
#: ``image.tonemap``: clamp (version 1) or Reinhard's c / (1 + c) per channel.
TONEMAPS = ("clamp", "reinhard")
#: ``lights[].type``.
LIGHT_TYPES = ("ambient", "directional", "point")
#: ``render.visibility``.
VISIBILITY_MODES = ("zbuffer", "painter")
#: ``render.cull``: the values are ``renderer.geometry``'s CULL_* constants.
CULL_NONE, CULL_BACK, CULL_FRONT = 0, 1, 2
CULL_MODES = {"back": CULL_BACK, "front": CULL_FRONT, "none": CULL_NONE}

# --- shading: materials ---------------------------------------------------------------

#: ``materials.*.shading``, as stored in a material row's MAT_MODE column.
#: PHONG_MAP and MATCAP light per pixel by one lookup of the normal in a 2D map.
UNLIT, FLAT, GOURAUD, PHONG, PHONG_MAP, MATCAP = 0, 1, 2, 3, 4, 5
SHADING_MODES = {"unlit": UNLIT, "flat": FLAT, "gouraud": GOURAUD, "phong": PHONG,
                 "phong_map": PHONG_MAP, "matcap": MATCAP}
#: The shading modes that compute a normal per pixel: the only ones where a normal map or
#: a bump map has an effect.
PER_PIXEL_SHADING = ("phong", "phong_map", "matcap")
#: ``normal_map.space``, as stored in a material row's MAT_NORMAL_SPACE column.
NORMAL_TANGENT, NORMAL_OBJECT = 0, 1
NORMAL_MAP_SPACES = {"tangent": NORMAL_TANGENT, "object": NORMAL_OBJECT}

# --- textures: sampling ---------------------------------------------------------------

#: ``*.wrap`` (GL_REPEAT, GL_CLAMP_TO_EDGE, GL_MIRRORED_REPEAT), as stored in a texture
#: row's TEX_WRAP column.
WRAP_REPEAT, WRAP_CLAMP, WRAP_MIRROR = 0, 1, 2
TEXTURE_WRAPS = {"repeat": WRAP_REPEAT, "clamp": WRAP_CLAMP, "mirror": WRAP_MIRROR}
#: ``*.filter``, as stored in a texture row's TEX_FILTER column.
FILTER_NEAREST, FILTER_BILINEAR, FILTER_TRILINEAR = 0, 1, 2
TEXTURE_FILTERS = {"nearest": FILTER_NEAREST, "bilinear": FILTER_BILINEAR,
                   "trilinear": FILTER_TRILINEAR}

# --- procedural textures and primitives -----------------------------------------------

#: ``{procedural: NAME}``: each pattern's id, slot 0 of its parameter row (0 is no
#: pattern). ``renderer.procedural.PATTERNS`` describes each one's parameters.
STRIPES, SMOOTH_STRIPES, CHECKER, NOISE, MARBLE, WOOD = 1, 2, 3, 4, 5, 6
PROCEDURAL_TEXTURES = {"stripes": STRIPES, "smooth_stripes": SMOOTH_STRIPES,
                       "checker": CHECKER, "noise": NOISE, "marble": MARBLE, "wood": WOOD}
#: ``primitive.type``: ``renderer.meshes.PRIMITIVES`` holds each one's builder and
#: parameters, in this order.
PRIMITIVE_TYPES = ("cube", "box", "sphere", "plane", "cylinder", "torus", "torus_knot")
#: The kinds of a typed parameter (``renderer.params.Param.kind``) of a primitive or a
#: procedural texture: ``colour`` is 3 numbers >= 0, ``colourmap`` a list of 2 to 8 stops
#: [t, [r, g, b]] (procedural textures only).
PARAM_KINDS = ("float", "int", "vec3", "colour", "colourmap")

# --- raster: texture kinds ------------------------------------------------------------
# What a material's map column refers to (the *_KIND columns of a material row; the
# column beside it holds the index): nothing, an image of the scene's TexturePack
# (renderer/textures.py), or a row of the scene's procedural table
# (renderer/procedural.py). TEX_NONE is 0, so a row of zeros has no maps.

TEX_NONE = 0
TEX_IMAGE = 1
TEX_PROCEDURAL = 2
TEXTURE_KINDS = {"none": TEX_NONE, "image": TEX_IMAGE, "procedural": TEX_PROCEDURAL}

# --- outputs: renderer.render(scene, outputs=...), scanline render --aov -------------

#: The outputs a render can return (SCENE_FORMAT.md, "Outputs"), in the contract's order.
OUTPUT_NAMES = ("color", "linear", "depth", "normal", "object_id", "uv", "alpha")
