"""The rasteriser: scanline kernels (``scanline``) and the binning of triangles into
bands of rows that threads render in parallel (``bands``)."""
