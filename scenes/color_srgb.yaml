# Colour management: the image is written in sRGB and its colour textures are read as
# sRGB (decoded to linear light before filtering, so their mipmaps average light, not
# encoded values); lighting is computed in linear light, with a sun ten times brighter
# than clamping could show, brought into range by Reinhard's tone map c / (1 + c) after
# an exposure of -1 stop. The bricks' normal map is data and is not decoded. Left to
# right: a brick wall, a sphere with the UV grid, and unlit plates of linear 0.1, 0.3,
# 1 and 3: the last two would both clip to white, tone mapped they stay apart.
image:
  width: 640
  height: 360
  background: [0.02, 0.025, 0.035]
  color_space: srgb
  tonemap: reinhard
  exposure: -1
camera: {eye: [0, 1.4, 6.2], target: [0, 0.7, 0], fov: 42}
lights:
  - {type: ambient, color: [0.08, 0.09, 0.11]}
  - {type: directional, direction: [0.5, -0.8, -0.6], color: [6.0, 5.6, 5.0]}
  - {type: point, position: [-2.5, 1.5, 2.0], color: [1.5, 0.6, 0.3], attenuation: [1, 0, 0.3]}
objects:
  - primitive: {type: plane, size: 12}
    material: {shading: phong, diffuse: [0.12, 0.12, 0.12]}
  - primitive: {type: box, size: [1.6, 1.6, 0.2]}
    material:
      shading: phong
      texture: {image: textures/bricks.png, filter: trilinear}
      normal_map: textures/bricks_normal.png
      specular: 0.2
      shininess: 24
    transform: {translate: [-1.9, 0.8, 0], rotate: [0, 20, 0]}
  - primitive: {type: sphere, radius: 0.7, segments: 48, rings: 24}
    material:
      shading: phong
      texture: {image: textures/grid_uv.png, filter: trilinear}
      specular: 0.5
      shininess: 64
    transform: {translate: [0.1, 0.7, 0.2], rotate: [0, -30, 0]}
  - primitive: {type: box, size: [0.35, 0.5, 0.05]}
    material: {shading: unlit, diffuse: [0.1, 0.1, 0.1]}
    transform: {translate: [1.4, 0.4, 0.6]}
  - primitive: {type: box, size: [0.35, 0.5, 0.05]}
    material: {shading: unlit, diffuse: [0.3, 0.3, 0.3]}
    transform: {translate: [1.8, 0.4, 0.6]}
  - primitive: {type: box, size: [0.35, 0.5, 0.05]}
    material: {shading: unlit, diffuse: [1.0, 1.0, 1.0]}
    transform: {translate: [2.2, 0.4, 0.6]}
  - primitive: {type: box, size: [0.35, 0.5, 0.05]}
    material: {shading: unlit, diffuse: [3.0, 3.0, 3.0]}
    transform: {translate: [2.6, 0.4, 0.6]}
