"""Every epsilon and numerical limit of the renderer, named once (after trimesh's ``tol``)."""

#: Triangles whose screen-space doubled area is below this (pixels^2) are drawn as nothing:
#: only where 1 / area would overflow. A tiny triangle (1e-6 px) still owns the centres
#: inside it, so closed meshes of tiny triangles keep no holes.
MIN_SCREEN_AREA = 1e-300
#: A point light closer to the surface point than this, relative to the size of their
#: coordinates, sits on the surface: it has no direction and lights nothing (rounding of
#: the interpolated position would otherwise give it an arbitrary one).
LIGHT_AT_SURFACE = 1e-9
#: Clip-space guard band: besides near and far, triangles are clipped against
#: |x| <= GUARD_BAND * w and |y| <= GUARD_BAND * w, not against the viewport's own side
#: planes. Triangles that overhang the viewport but stay inside the band are rasterised
#: with a scissor (spans and scanlines clamped to the image), so no new vertices are made
#: for them; the band keeps window coordinates bounded for triangles far larger than the
#: screen.
GUARD_BAND = 4.0
#: Normals shorter than this are treated as absent (shaded with N = 0: ambient only).
MIN_NORMAL_LENGTH = 1e-20
#: Rows per raster band: the image is cut into bands of this many rows that threads take
#: in turn; a band is the unit of parallel work, and fixed so images do not depend on the
#: thread count.
BAND_ROWS = 16
