# A texture whose sides are not powers of two (textures/checker_npot.png, 200 x 120:
# 10 x 6 squares of 20 texels) with trilinear filtering. Its mipmap chain halves odd
# sizes too (25 -> 12, 15 -> 7, ...), each level box-filtered with exact area weights,
# so the checkered ground fades smoothly toward the horizon to the image's mean colour,
# an even olive grey (half blue, half yellow), without moire or seams between levels.
# The thin box standing on it (its front face sized 5:3 like the image) shows the
# texture once, magnified and undistorted. Unlit, so the image is the texture alone.
image: {width: 640, height: 480, background: [0.6, 0.7, 0.85]}
camera: {eye: [0, 1.2, 4.5], target: [0, 0.5, -2], fov: 50, far: 200}
materials:
  ground:
    shading: unlit
    diffuse: [1, 1, 1]
    # The 40-unit plane tiles the 5:3 image 12 x 20 times, so its squares are square.
    texture: {image: textures/checker_npot.png, filter: trilinear, scale: [12, 20]}
  picture:
    shading: unlit
    diffuse: [1, 1, 1]
    texture: {image: textures/checker_npot.png, filter: trilinear}
objects:
  - primitive: {type: plane, size: 40, subdivisions: 16}
    material: ground
    transform: {translate: [0, 0, -16]}
  - primitive: {type: box, size: [2.0, 1.2, 0.05]}
    material: picture
    transform: {translate: [0, 0.75, 0]}
