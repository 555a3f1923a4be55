# Texture wrap modes: three squares facing the camera, left to right wrap: repeat,
# clamp, mirror, each with the UV test grid (textures/grid_uv.png: red grows with u,
# green with v, a white block marks the corner u = v = 0) scaled 3 x 3, so u and v run
# from 0 to 3 across each square. repeat: nine identical copies; clamp: one copy in the
# bottom-left ninth and its edge texels smeared over the rest; mirror: copies flipped in
# turn, so neighbours meet at their edges like reflections. Orthographic and unlit.
image: {width: 640, height: 480, background: [0.2, 0.2, 0.22]}
camera: {projection: orthographic, eye: [0, 0, 5], target: [0, 0, 0], height: 3.0}
materials:
  repeat:
    shading: unlit
    diffuse: [1, 1, 1]
    texture: {image: textures/grid_uv.png, wrap: repeat, scale: [3, 3]}
  clamp:
    shading: unlit
    diffuse: [1, 1, 1]
    texture: {image: textures/grid_uv.png, wrap: clamp, scale: [3, 3]}
  mirror:
    shading: unlit
    diffuse: [1, 1, 1]
    texture: {image: textures/grid_uv.png, wrap: mirror, scale: [3, 3]}
objects:
  # The plane lies in XZ facing +Y; rotated 90 degrees about x it faces +Z (the camera)
  # with u to the right and v up.
  - primitive: {type: plane, size: 1.2}
    material: repeat
    transform: {translate: [-1.3, 0, 0], rotate: [90, 0, 0]}
  - primitive: {type: plane, size: 1.2}
    material: clamp
    transform: {translate: [0, 0, 0], rotate: [90, 0, 0]}
  - primitive: {type: plane, size: 1.2}
    material: mirror
    transform: {translate: [1.3, 0, 0], rotate: [90, 0, 0]}
