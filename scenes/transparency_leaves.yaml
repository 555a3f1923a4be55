# Transparency by alpha: leaves cut out of square planes by the alpha channel of
# textures/leaf.png (made by textures/make_leaf.py) with alpha_cutoff 0.5: a fragment
# whose alpha is below it is discarded, the others are drawn opaque and write depth, so
# leaves that cross one another (the pair at the right) meet along a clean line
# whatever their order, and the branch shows between the leaves. The big leaf in front
# is magnified about three times, bilinear: its alpha is filtered like its colour
# (premultiplied, so the white of the file's transparent texels never fringes it) and
# cut at 0.5, so its outline stays smooth, not stepped by texels. cull: none, so a leaf
# turned away is drawn too (its back lit as its front).
image: {width: 640, height: 480, background: [0.55, 0.7, 0.85]}
camera: {eye: [0, 0, 4.6], target: [0, 0, 0], fov: 45}
lights:
  - {type: ambient, color: [0.3, 0.32, 0.3]}
  - {type: directional, direction: [0.3, -0.6, -1.0], color: [1.0, 0.95, 0.85]}
materials:
  leaf:
    texture: {image: textures/leaf.png, alpha: true}
    diffuse: [1, 1, 1]
    specular: 0.15
    shininess: 20
    alpha_cutoff: 0.5
  leaf_near:
    texture: {image: textures/leaf.png, alpha: true, filter: bilinear}
    diffuse: [1, 1, 1]
    specular: 0.15
    shininess: 20
    alpha_cutoff: 0.5
  bark: {diffuse: [0.35, 0.24, 0.15], specular: 0.05}
objects:
  # The branch, a thin cylinder from lower left to upper right.
  - primitive: {type: cylinder, radius: 0.045, height: 3.6, segments: 24}
    material: bark
    transform: {translate: [-0.1, -0.05, -0.2], rotate: [0, 0, -60]}
  - primitive: {type: plane, size: 1}
    material: leaf
    transform: {translate: [-1.323, -0.401, -0.160], rotate: [65, 18, -5], scale: [0.600, 1, 0.750]}
  - primitive: {type: plane, size: 1}
    material: leaf
    transform: {translate: [-0.713, -0.758, -0.240], rotate: [110, -18, -115], scale: [0.600, 1, 0.750]}
  - primitive: {type: plane, size: 1}
    material: leaf
    transform: {translate: [-0.717, -0.051, -0.160], rotate: [95, 18, -5], scale: [0.600, 1, 0.750]}
  - primitive: {type: plane, size: 1}
    material: leaf
    transform: {translate: [-0.107, -0.408, -0.240], rotate: [65, -18, -115], scale: [0.600, 1, 0.750]}
  - primitive: {type: plane, size: 1}
    material: leaf
    transform: {translate: [-0.111, 0.299, -0.160], rotate: [110, 18, -5], scale: [0.600, 1, 0.750]}
  - primitive: {type: plane, size: 1}
    material: leaf
    transform: {translate: [0.500, -0.058, -0.240], rotate: [95, -18, -115], scale: [0.600, 1, 0.750]}
  - primitive: {type: plane, size: 1}
    material: leaf
    transform: {translate: [0.496, 0.649, -0.160], rotate: [65, 18, -5], scale: [0.600, 1, 0.750]}
  - primitive: {type: plane, size: 1}
    material: leaf
    transform: {translate: [1.106, 0.292, -0.240], rotate: [110, -18, -115], scale: [0.600, 1, 0.750]}
  - primitive: {type: plane, size: 1}
    material: leaf
    transform: {translate: [1.102, 0.999, -0.160], rotate: [95, 18, -5], scale: [0.600, 1, 0.750]}
  # Two leaves crossing each other at right angles, at the right.
  - primitive: {type: plane, size: 1}
    material: leaf
    transform: {translate: [1.3, -0.85, 0.6], rotate: [90, 35, 28], scale: [1.0, 1, 1.3]}
  - primitive: {type: plane, size: 1}
    material: leaf
    transform: {translate: [1.3, -0.85, 0.6], rotate: [90, -35, -28], scale: [1.0, 1, 1.3]}
  # The big leaf in front, magnified.
  - primitive: {type: plane, size: 1}
    material: leaf_near
    transform: {translate: [-1.05, -0.45, 2.2], rotate: [100, -10, 30], scale: [1.2, 1, 1.6]}
render: {cull: none}
