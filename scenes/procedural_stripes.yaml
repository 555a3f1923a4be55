# Procedural stripes (renderer/procedural.py): four spheres, left to right, striped
# along the diagonal axis [1, 1, 0] in object space. The first three are hard
# `stripes` of width 0.4, 0.2 and 0.1 (two colours, a sharp edge where
# sin(pi s / width) changes sign); the fourth is `smooth_stripes` of width 0.2, the
# same period as the second sphere blended sinusoidally from color_b to color_a.
# Phong shading, one directional light and an ambient term.
image: {width: 960, height: 320, background: [0.08, 0.08, 0.12]}
camera: {eye: [0, 0, 7.2], target: [0, 0, 0], fov: 30}
lights:
  - {type: ambient, color: [0.18, 0.18, 0.18]}
  - {type: directional, direction: [-0.6, -0.8, -1], color: [0.9, 0.9, 0.85]}
objects:
  - primitive: {type: sphere, radius: 0.8, segments: 48, rings: 24}
    material:
      shading: phong
      specular: 0.3
      shininess: 40
      texture: {procedural: stripes, axis: [1, 1, 0], width: 0.4,
                color_a: [0.95, 0.85, 0.2], color_b: [0.15, 0.25, 0.6]}
    transform: {translate: [-2.7, 0, 0]}
  - primitive: {type: sphere, radius: 0.8, segments: 48, rings: 24}
    material:
      shading: phong
      specular: 0.3
      shininess: 40
      texture: {procedural: stripes, axis: [1, 1, 0], width: 0.2,
                color_a: [0.95, 0.85, 0.2], color_b: [0.15, 0.25, 0.6]}
    transform: {translate: [-0.9, 0, 0]}
  - primitive: {type: sphere, radius: 0.8, segments: 48, rings: 24}
    material:
      shading: phong
      specular: 0.3
      shininess: 40
      texture: {procedural: stripes, axis: [1, 1, 0], width: 0.1,
                color_a: [0.95, 0.85, 0.2], color_b: [0.15, 0.25, 0.6]}
    transform: {translate: [0.9, 0, 0]}
  - primitive: {type: sphere, radius: 0.8, segments: 48, rings: 24}
    material:
      shading: phong
      specular: 0.3
      shininess: 40
      texture: {procedural: smooth_stripes, axis: [1, 1, 0], width: 0.2,
                color_a: [0.95, 0.85, 0.2], color_b: [0.15, 0.25, 0.6]}
    transform: {translate: [2.7, 0, 0]}
