# The textured plane of `scanline accuracy`: one unlit checkerboard (textures/checker.png,
# 8 x 8 squares, repeated 20 times each way: squares 0.75 world units) 120 units square,
# turned 30 degrees about y and receding from just in front of the camera to near the
# horizon. Near the camera its squares are magnified (sharp edges: nearest is right
# there, bilinear and trilinear blur them a little); towards the horizon up to 30
# squares fall across one pixel (nearest and bilinear alias into moire, trilinear's
# isotropic mipmaps blur the pattern to grey). Because it is one unlit plane wholly in
# front of the camera, `scanline accuracy` measures every setting against its exact
# box-filtered image (renderer/diagnostics/accuracy/textured.py: textured_plane_image),
# not against another render. Two of the plane's edges are on screen, so its coverage matters too.
image: {width: 640, height: 480, background: [0.55, 0.7, 0.9]}
camera: {eye: [0, 1.2, 0], target: [0, 0.6, -6], fov: 50, far: 400}
materials:
  checker:
    shading: unlit
    diffuse: [1, 1, 1]
    texture: {image: textures/checker.png, filter: trilinear, scale: [20, 20]}
objects:
  # Its nearest corner (local (-60, 0, 60)) lies on the ground 0.34 units ahead of the eye.
  - primitive: {type: plane, size: 120}
    material: checker
    transform: {translate: [22, 0, -82.3], rotate: [0, 30, 0]}
