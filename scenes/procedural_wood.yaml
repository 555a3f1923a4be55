# Wood: the `wood` pattern on a cylinder and a box. The rings are concentric about the
# pattern's axis (here the y axis of each object, its trunk), t = fract(ring_frequency d
# + noise_strength noise(p)) with d the distance from the axis, so the cylinder's cap
# shows the growth rings as circles that wander with the noise, and its side and the
# box's faces, cut along the trunk, show them as long grain (where the noise lifts a
# ring across a face it closes into a dark oval, like a knot). Phong shading, a little
# specular like a varnish.
image: {width: 640, height: 480, background: [0.14, 0.13, 0.12]}
camera: {eye: [0, 2.4, 5.6], target: [0, 0.1, 0], fov: 40}
lights:
  - {type: ambient, color: [0.22, 0.21, 0.2]}
  - {type: directional, direction: [-0.4, -1, -0.7], color: [0.95, 0.92, 0.85]}
materials:
  wood:
    shading: phong
    specular: 0.25
    shininess: 30
    texture: {procedural: wood, scale: 1, ring_frequency: 6, noise_strength: 0.6,
              offset: [0.3, 0.1, 0.2]}
objects:
  - primitive: {type: cylinder, radius: 0.9, height: 1.8, segments: 96}
    material: wood
    transform: {translate: [-1.2, 0, 0], rotate: [0, 30, 0]}
  - primitive: {type: box, size: [1.3, 1.6, 1.3]}
    material: wood
    transform: {translate: [1.3, -0.1, 0], rotate: [0, -30, 0]}
