# Supersampling: 4 x 4 ordered samples per pixel, box-filtered. Thin spokes and
# near-horizontal edges that alias at one sample come out smooth; compare with
# `--samples 1`.
image: {width: 480, height: 360, background: [1, 1, 1]}
camera: {eye: [0, 0, 6], target: [0, 0, 0], fov: 40}
render: {samples: 4}
lights:
  - {type: ambient, color: [0.2, 0.2, 0.2]}
  - {type: directional, direction: [0, 0, -1], color: [0.8, 0.8, 0.8]}
objects:
  - primitive: {type: torus, major_radius: 1.5, minor_radius: 0.04, segments: 128, rings: 8}
    material: {shading: flat, diffuse: [0.1, 0.1, 0.1]}
    transform: {rotate: [90, 0, 0]}
  - primitive: {type: cylinder, radius: 0.02, height: 4, segments: 8}
    material: {shading: flat, diffuse: [0.8, 0.1, 0.1]}
    transform: {rotate: [0, 0, 10]}
  - primitive: {type: cylinder, radius: 0.02, height: 4, segments: 8}
    material: {shading: flat, diffuse: [0.1, 0.5, 0.1]}
    transform: {rotate: [0, 0, 55]}
  - primitive: {type: cylinder, radius: 0.02, height: 4, segments: 8}
    material: {shading: flat, diffuse: [0.1, 0.2, 0.8]}
    transform: {rotate: [0, 0, -40]}
  - primitive: {type: cube, size: 1.0}
    material: {shading: phong, diffuse: [0.9, 0.6, 0.2], specular: 0.5}
    transform: {rotate: [30, 40, 3], scale: 0.8}
