"""scanline: a Numba-compiled scanline rasteriser.

    import renderer
    scene = renderer.load_scene("scenes/spheres.yaml")
    image = renderer.render(scene)          # (H, W, 3) uint8, row 0 at the top

The package reads like the pipeline: ``scene`` (the YAML contract) -> ``geometry``
(transform, cull, clip) -> ``raster`` (scanline kernels, bands) -> ``shading`` ->
``images`` (writing and comparing). ``variants`` is the one place where a scene's
choices become the compile-time flags of the kernels it gets. ``kinds`` holds each kind
of name a scene may use (one registry each, with the kernels' integers), ``params`` the
one ``Param`` of primitives and procedural textures, ``tolerances`` every epsilon.
"""
__version__ = "0.1.0"

from . import kernel_cache as _kernel_cache

_kernel_cache.check()


def load_scene(path, overrides=()):
    """Read and validate a scene file; ``overrides`` are "key.path=value" strings."""
    from .scene import load_scene as _load

    return _load(path, overrides)


def render(scene, threads=None, stats=None, outputs=None):
    """Render a Scene to an (H, W, 3) uint8 array; with ``outputs`` (names such as
    ("color", "depth", "object_id")), a dict name -> array; see renderer.pipeline.render
    and renderer.outputs."""
    from .pipeline import render as _render

    if outputs is None:
        return _render(scene, threads=threads, stats=stats)
    return _render(scene, threads=threads, stats=stats, outputs=outputs)


__all__ = ["load_scene", "render", "__version__"]
