# Affine texture mapping: textures_perspective.yaml with `perspective_correct: false`,
# so u and v are interpolated linearly on screen instead of in 1/w. The same large
# checkered square (one quad, two triangles: plane subdivisions 1) tilted away from the
# camera now warps: the squares do not shrink with distance, and since each triangle
# maps the checker affinely on its own, its lines stay straight within a triangle but
# kink where the two triangles meet, along the quad's diagonal.
image: {width: 640, height: 480, background: [0.15, 0.15, 0.18]}
camera: {eye: [0.6, 3, 5], target: [0.6, -0.9, -1.5], fov: 52}
materials:
  checker:
    shading: unlit
    diffuse: [1, 1, 1]
    texture: {image: textures/checker.png, filter: trilinear, scale: [2, 2]}
objects:
  - primitive: {type: plane, size: 6, subdivisions: 1}
    material: checker
    transform: {translate: [0, 0, -1.5], rotate: [0, 25, 0]}
render: {perspective_correct: false}
