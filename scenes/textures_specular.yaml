# A specular map: how shiny a surface is, varying across it. textures/specular.png
# (white squares, dark stripes) scales `specular` per texel; the diffuse colour is one
# plain blue everywhere. Left, a wall lit by a point light close in front of it: its
# broad highlight covers several squares and stops at every dull stripe. Right, a
# sphere (the map tiled 4 x 2) whose highlights, from the point light and from a
# directional light, break into bright patches cut by the dull stripes. Phong shading.
image: {width: 640, height: 480, background: [0.06, 0.06, 0.08]}
camera: {eye: [0, 0.3, 6], target: [0, 0, 0], fov: 40}
lights:
  - {type: ambient, color: [0.08, 0.08, 0.1]}
  - {type: point, position: [-0.7, 0.1, 1.7], color: [0.9, 0.9, 0.9]}
  - {type: directional, direction: [0.4, -0.45, -1], color: [0.55, 0.55, 0.55]}
materials:
  glazed:
    shading: phong
    diffuse: [0.15, 0.3, 0.55]
    specular: 1.0
    shininess: 16
    specular_map: {image: textures/specular.png, scale: [2, 2]}
  glazed_sphere:
    shading: phong
    diffuse: [0.15, 0.3, 0.55]
    specular: 1.0
    shininess: 20
    specular_map: {image: textures/specular.png, scale: [4, 2]}
objects:
  - primitive: {type: plane, size: 2.4, subdivisions: 8}
    material: glazed
    transform: {translate: [-1.3, 0, 0], rotate: [90, 20, 0]}
  - primitive: {type: sphere, radius: 1.0, segments: 64, rings: 32}
    material: glazed_sphere
    transform: {translate: [1.4, 0, 0], rotate: [0, 0, 0]}
