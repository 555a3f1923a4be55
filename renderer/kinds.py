"""Named kinds: the small integer codes that travel in the kernels' float tables.

A kernel reads its per-material choices from rows of a float64 table (renderer/shading.py
MAT_*), so a choice is a number there; this module gives each number its name, one
registry per kind of choice, so that no code decodes a choice from the sign or the range
of some other value. Values are plain ints (Numba folds them as constants in the
kernels); each registry also maps its names to its values, for messages and tests.
"""

# ----------------------------------------------------------------- texture kinds
# What a material's map column refers to (the *_KIND columns of a material row; the
# column beside it holds the index): nothing, an image of the scene's TexturePack
# (renderer/textures.py), or a row of the scene's procedural table
# (renderer/procedural.py). TEX_NONE is 0, so a row of zeros has no maps.

TEX_NONE = 0
TEX_IMAGE = 1
TEX_PROCEDURAL = 2
TEXTURE_KINDS = {"none": TEX_NONE, "image": TEX_IMAGE, "procedural": TEX_PROCEDURAL}
