# Texture filtering at a grazing angle: three checkered strips run from the camera to
# the horizon, each with its own filter, left to right: nearest, bilinear, trilinear.
# The checker (textures/checker.png, 8 x 8 squares) repeats once per world unit, so far
# away many texels fall in one pixel: nearest and bilinear break up into moire and
# sparkle there (bilinear only softens the near squares' edges), while trilinear's
# mipmaps fade the distance to an even grey (and blur it a little, being isotropic).
# Unlit, so the image is the texture alone.
image: {width: 960, height: 320, background: [0.55, 0.7, 0.9]}
camera: {eye: [0, 0.9, 3], target: [0, 0, -1], fov: 40, far: 200}
materials:
  nearest:
    shading: unlit
    diffuse: [1, 1, 1]
    texture: {image: textures/checker.png, filter: nearest, scale: [2, 80]}
  bilinear:
    shading: unlit
    diffuse: [1, 1, 1]
    texture: {image: textures/checker.png, filter: bilinear, scale: [2, 80]}
  trilinear:
    shading: unlit
    diffuse: [1, 1, 1]
    texture: {image: textures/checker.png, filter: trilinear, scale: [2, 80]}
objects:
  # Each strip is the unit plane stretched to 2 x 80 world units, its far end at z = -78.
  - primitive: {type: plane, size: 1, subdivisions: 8}
    material: nearest
    transform: {translate: [-2.3, 0, -38], scale: [2, 1, 80]}
  - primitive: {type: plane, size: 1, subdivisions: 8}
    material: bilinear
    transform: {translate: [0, 0, -38], scale: [2, 1, 80]}
  - primitive: {type: plane, size: 1, subdivisions: 8}
    material: trilinear
    transform: {translate: [2.3, 0, -38], scale: [2, 1, 80]}
