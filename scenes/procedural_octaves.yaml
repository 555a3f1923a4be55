# Fractal noise: the `noise` pattern at scale 2 with 1, 2, 4 and 6 octaves, left to
# right, on four squares facing the camera. Each octave adds the noise at twice the
# frequency and half the amplitude, so the broad shapes stay the same and ever finer
# detail is laid on top: 2 octaves roughen the blobs' edges, 4 make them cloudy, and 6
# add a last fine grain (its finest octave is 64 cycles across a square, about 4 pixels
# a cycle). Unlit, a blue-to-white colour map over the value.
image: {width: 1200, height: 360, background: [0.1, 0.1, 0.14]}
camera: {eye: [0, 0, 3.0], target: [0, 0, 0], fov: 27}
materials:
  octaves_1:
    shading: unlit
    texture: {procedural: noise, scale: 2, octaves: 1, offset: [0.3, 0.5, 0.7],
              colors: [[0.2, [0.05, 0.1, 0.35]], [0.5, [0.3, 0.55, 0.8]], [0.8, [1, 1, 1]]]}
  octaves_2:
    shading: unlit
    texture: {procedural: noise, scale: 2, octaves: 2, offset: [0.3, 0.5, 0.7],
              colors: [[0.2, [0.05, 0.1, 0.35]], [0.5, [0.3, 0.55, 0.8]], [0.8, [1, 1, 1]]]}
  octaves_4:
    shading: unlit
    texture: {procedural: noise, scale: 2, octaves: 4, offset: [0.3, 0.5, 0.7],
              colors: [[0.2, [0.05, 0.1, 0.35]], [0.5, [0.3, 0.55, 0.8]], [0.8, [1, 1, 1]]]}
  octaves_6:
    shading: unlit
    texture: {procedural: noise, scale: 2, octaves: 6, offset: [0.3, 0.5, 0.7],
              colors: [[0.2, [0.05, 0.1, 0.35]], [0.5, [0.3, 0.55, 0.8]], [0.8, [1, 1, 1]]]}
objects:
  # Planes turned to face the camera (+Z); object x is right and -z up.
  - primitive: {type: plane, size: 1.0}
    material: octaves_1
    transform: {translate: [-1.62, 0, 0], rotate: [90, 0, 0]}
  - primitive: {type: plane, size: 1.0}
    material: octaves_2
    transform: {translate: [-0.54, 0, 0], rotate: [90, 0, 0]}
  - primitive: {type: plane, size: 1.0}
    material: octaves_4
    transform: {translate: [0.54, 0, 0], rotate: [90, 0, 0]}
  - primitive: {type: plane, size: 1.0}
    material: octaves_6
    transform: {translate: [1.62, 0, 0], rotate: [90, 0, 0]}
