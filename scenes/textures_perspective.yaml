# Perspective-correct texture mapping: a large checkered square (one quad, two
# triangles: plane subdivisions 1) tilted away from the camera. The checker's lines stay
# straight and its squares shrink smoothly with distance. textures_affine.yaml is the
# same scene with affine (screen-linear) interpolation, for comparison.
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
