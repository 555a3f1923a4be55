# The four shading modes side by side, left to right: unlit, flat, gouraud, phong.
# Perspective camera, one directional light and an ambient term.
image: {width: 640, height: 480, background: [0.08, 0.08, 0.12]}
camera: {eye: [0, 0.6, 6], target: [0, 0, 0], fov: 50}
lights:
  - {type: ambient, color: [0.12, 0.12, 0.12]}
  - {type: directional, direction: [-1, -1.2, -1], color: [0.95, 0.95, 0.9]}
materials:
  base: {diffuse: [0.85, 0.45, 0.25], specular: 0.6, shininess: 40}
objects:
  - primitive: {type: sphere, radius: 0.8, segments: 24, rings: 12}
    material: {shading: unlit, diffuse: [0.85, 0.45, 0.25]}
    transform: {translate: [-2.7, 0, 0]}
  - primitive: {type: sphere, radius: 0.8, segments: 24, rings: 12}
    material: {shading: flat, diffuse: [0.85, 0.45, 0.25], specular: 0.6, shininess: 40}
    transform: {translate: [-0.9, 0, 0]}
  - primitive: {type: sphere, radius: 0.8, segments: 24, rings: 12}
    material: {shading: gouraud, diffuse: [0.85, 0.45, 0.25], specular: 0.6, shininess: 40}
    transform: {translate: [0.9, 0, 0]}
  - primitive: {type: sphere, radius: 0.8, segments: 24, rings: 12}
    material: base
    transform: {translate: [2.7, 0, 0]}
