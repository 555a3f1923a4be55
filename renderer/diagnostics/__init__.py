"""Diagnostics: the measurements behind ``scanline stability`` and ``scanline accuracy``.

Nothing in the rendering core imports this package: it measures the renderer from the
outside, through the same public stages a scene goes through.

- ``stability`` (a package): stiff and extreme cases (coverage, watertightness, depth precision,
  huge and tiny geometry, shading and texture extremes), each checking a property
  against a reference computed independently of the kernels;
- ``accuracy`` (a package): error against run time for every quality knob of a scene, against a
  converged or analytic reference.

The OpenGL reference renderer that tests and benchmarks compare with lives beside the
benchmarks that use it (``benchmarks/opengl.py``, installed as
``renderer.benchmarks.opengl``).
"""
