"""Benchmarks and the OpenGL reference renderer, installed as ``renderer.benchmarks``.

``suite`` is what ``scanline bench`` measures (each scene in a process of its own, beside
llvmpipe); ``opengl`` draws our scenes with moderngl on Mesa's llvmpipe for the tests and
benchmarks that compare with OpenGL; ``core``, ``textures``, ``procedural`` and
``compare_gl`` are focused harnesses run as ``python -m renderer.benchmarks.NAME``.
"""
