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
#: The relative tolerance within which the accuracy command takes two computed values of
#: exact geometry as equal: a plane's affine UV fit against its positions, the area its
#: faces cover in UV space against their hull's.
EXACT_GEOMETRY_RTOL = 1e-9
#: ``camera.up`` is rejected when the sine of its angle to the view direction is below
#: this: gluLookAt's basis (a normalised cross product) is meaningless there.
MIN_UP_SINE = 1e-9
#: An opencv camera's ``R`` is a rotation when every entry of R R^T - I is within this
#: and det R within it of +1: loose enough for a matrix printed with six decimals
#: (each entry off by 5e-7), tight enough that the view is not visibly sheared.
ROTATION_TOLERANCE = 1e-5
#: A face whose UV determinant |s1 t2 - s2 t1| is at most this fraction of |(s1, t1)|
#: |(s2, t2)| (the sine of the angle between its UV edges) is degenerate in UV space
#: and contributes nothing to the tangents.
MIN_UV_SINE = 1e-12
#: A vertex whose tangent after Gram-Schmidt is shorter than this fraction of the sum
#: of the lengths of the dP/du it accumulated (cancelled, or parallel to the normal) has
#: no usable tangent and gets a fallback perpendicular to its normal.
MIN_TANGENT_FRACTION = 1e-9
#: A procedural bump map's central differences are this far apart in pattern space
#: (GRADIENT_STEP / scale in object space).
GRADIENT_STEP = 1e-4
#: The texture level of detail lambda = log2(rho^2) / 2 is taken from rho^2 only when
#: rho^2 lies strictly between these (no overflow or underflow in forming it, not NaN);
#: outside, the base level is used.
MIN_LOD_RHO2 = 1e-300
MAX_LOD_RHO2 = 1e300
#: The squared radius below which a light map's texel centre is not pushed onto the unit
#: circle by r = sqrt(max(r^2, this)): keeps the division finite at the centre texel.
MIN_LIGHT_MAP_R2 = 1e-300
#: A length below which a scene's size, a shadow map's fitting radius or a point light's
#: far distance is taken as this instead: keeps the divisions that follow finite for a
#: scene of one point.
MIN_SCENE_LENGTH = 1e-30
#: A directional light's shadow window is at least this fraction of the scene's radius
#: wide (a caster seen edge-on has no width), and at least SHADOW_MIN_WINDOW_FRACTION of
#: its own extent on its narrow side.
SHADOW_MIN_EXTENT = 1e-9
SHADOW_MIN_WINDOW_FRACTION = 1e-6
#: A directional light's map depth range is the casters' widened by this fraction of
#: itself (or of the scene's radius) at each end, so that no caster lies on a clip plane.
SHADOW_DEPTH_PAD = 1e-3
#: A point light's cube faces put their near plane at this fraction of the far one: 1e5
#: is well within the float64 depth the maps are drawn in.
POINT_SHADOW_NEAR = 1e-5
#: The ray-cast shadow reference (diagnostics): a shadow ray starts this fraction of the
#: scene's size past its surface point; a pixel faces the light where the geometric N.L
#: exceeds SHADOW_FACING (an edge-on face gets no diffuse light whatever its shadow
#: says, and its ray grazes its own surface); the triangle grid is padded by
#: SHADOW_GRID_PAD of its extent.
SHADOW_RAY_START = 1e-7
SHADOW_FACING = 1e-6
SHADOW_GRID_PAD = 1e-6
#: The floor of a vector norm that is divided by (a zero vector stays zero).
MIN_NORM = 1e-300
