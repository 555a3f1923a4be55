# Raw Perlin noise (the `noise` pattern, 1 octave, renderer/procedural.py) at three
# frequencies, left to right: scale 1, 4 and 16 on three unit squares facing the
# camera. At scale 1 a square spans about one and a half noise cells (a few soft
# blobs), at scale 4 six cells across, at scale 16 twenty-six: the same noise, finer
# grained. The squares are unlit, so the grey is the pattern's value t = (noise + 1) / 2;
# the colour map runs black to white over t in [0.15, 0.85], where nearly all of the
# noise lies, for contrast.
image: {width: 960, height: 320, background: [0.1, 0.1, 0.14]}
camera: {eye: [0, 0, 4.6], target: [0, 0, 0], fov: 30}
objects:
  # Planes turned to face the camera (+Z); object x is right and -z up.
  - primitive: {type: plane, size: 1.6}
    material:
      shading: unlit
      texture: {procedural: noise, scale: 1, offset: [0.3, 0.5, 0.7],
                colors: [[0.15, [0, 0, 0]], [0.85, [1, 1, 1]]]}
    transform: {translate: [-1.8, 0, 0], rotate: [90, 0, 0]}
  - primitive: {type: plane, size: 1.6}
    material:
      shading: unlit
      texture: {procedural: noise, scale: 4, offset: [0.3, 0.5, 0.7],
                colors: [[0.15, [0, 0, 0]], [0.85, [1, 1, 1]]]}
    transform: {translate: [0, 0, 0], rotate: [90, 0, 0]}
  - primitive: {type: plane, size: 1.6}
    material:
      shading: unlit
      texture: {procedural: noise, scale: 16, offset: [0.3, 0.5, 0.7],
                colors: [[0.15, [0, 0, 0]], [0.85, [1, 1, 1]]]}
    transform: {translate: [1.8, 0, 0], rotate: [90, 0, 0]}
