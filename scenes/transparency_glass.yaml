# Transparency: a window of four coloured glass panes in a wooden frame, in front of a
# brick wall (textures/bricks.png) with an opaque red ball between them. Each pane
# blends over what lies behind it, dst = opacity * src + (1 - opacity) * dst in linear
# colour: the bricks and the ball show through tinted, and each pane's own specular
# highlight adds on top. A pale pane hangs tilted in front of the window, over two of
# the coloured ones and the ball: where it overlaps them the colour is two blends, the
# farther pane first. It is listed first in the file, the window's panes after the
# frame: transparent triangles are drawn after every opaque one, farthest first by
# centroid whatever the file order, tested against the depth of the wall, frame and
# ball and never writing depth, so the ball behind the panes stays visible.
image: {width: 640, height: 480, background: [0.05, 0.05, 0.07]}
camera: {eye: [0.9, 0.35, 4.4], target: [0, 0, 0], fov: 42}
lights:
  - {type: ambient, color: [0.25, 0.25, 0.25]}
  - {type: directional, direction: [0.12, -0.25, -1.0], color: [1.0, 0.97, 0.9]}
materials:
  bricks:
    texture: {image: textures/bricks.png, filter: trilinear, scale: [4, 4]}
    diffuse: [1, 1, 1]
  wood: {diffuse: [0.45, 0.28, 0.14], specular: 0.1, shininess: 16}
  ball: {diffuse: [0.85, 0.12, 0.08], specular: 0.5, shininess: 48}
  red_glass: {diffuse: [0.95, 0.15, 0.12], specular: 0.6, shininess: 40, opacity: 0.45}
  green_glass: {diffuse: [0.15, 0.85, 0.25], specular: 0.6, shininess: 40, opacity: 0.45}
  blue_glass: {diffuse: [0.15, 0.35, 0.95], specular: 0.6, shininess: 40, opacity: 0.45}
  amber_glass: {diffuse: [0.95, 0.7, 0.1], specular: 0.6, shininess: 40, opacity: 0.45}
  pale_glass: {shading: unlit, diffuse: [0.75, 0.9, 1.0], opacity: 0.3}
objects:
  # The pale pane in front, tilted about y (listed first on purpose: see above).
  - primitive: {type: plane, size: 1}
    material: pale_glass
    transform: {translate: [-0.15, -0.35, 1.3], rotate: [90, 25, 0], scale: [1.1, 1, 0.8]}
  # The wall, facing the camera (+Z).
  - primitive: {type: plane, size: 8}
    material: bricks
    transform: {translate: [0, 0, -1.2], rotate: [90, 0, 0]}
  - primitive: {type: sphere, radius: 0.42}
    material: ball
    transform: {translate: [0.3, -0.2, -0.45]}
  # The frame: top, bottom, left, right, the mullion and the transom.
  - primitive: {type: box, size: [2.2, 0.1, 0.1]}
    material: wood
    transform: {translate: [0, 0.85, 0.5]}
  - primitive: {type: box, size: [2.2, 0.1, 0.1]}
    material: wood
    transform: {translate: [0, -0.85, 0.5]}
  - primitive: {type: box, size: [0.1, 1.6, 0.1]}
    material: wood
    transform: {translate: [-1.05, 0, 0.5]}
  - primitive: {type: box, size: [0.1, 1.6, 0.1]}
    material: wood
    transform: {translate: [1.05, 0, 0.5]}
  - primitive: {type: box, size: [0.06, 1.6, 0.06]}
    material: wood
    transform: {translate: [0, 0, 0.5]}
  - primitive: {type: box, size: [2.0, 0.06, 0.06]}
    material: wood
    transform: {translate: [0, 0, 0.5]}
  # The panes, in the frame's plane.
  - primitive: {type: plane, size: 1}
    material: red_glass
    transform: {translate: [-0.5, 0.4, 0.5], rotate: [90, 0, 0], scale: [1.0, 1, 0.8]}
  - primitive: {type: plane, size: 1}
    material: green_glass
    transform: {translate: [0.5, 0.4, 0.5], rotate: [90, 0, 0], scale: [1.0, 1, 0.8]}
  - primitive: {type: plane, size: 1}
    material: blue_glass
    transform: {translate: [-0.5, -0.4, 0.5], rotate: [90, 0, 0], scale: [1.0, 1, 0.8]}
  - primitive: {type: plane, size: 1}
    material: amber_glass
    transform: {translate: [0.5, -0.4, 0.5], rotate: [90, 0, 0], scale: [1.0, 1, 0.8]}
