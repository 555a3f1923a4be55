# Outputs beyond colour: a scene to render with its depth, normals and masks, e.g.
#   scanline render scenes/outputs.yaml -o outputs.png --samples 3 --aov depth=depth.exr
#     --aov normal=normal.png --aov object_id=ids.png --aov alpha=alpha.png
# A ground plane, a normal-mapped brick wall, a phong sphere sunk into a flat-shaded box
# (they interpenetrate), and a torus in front of them all: every object its own id, the
# wall's normals turned by its map, the box's facets flat, depth from 3 to 12 units.
image: {width: 480, height: 320, background: [0.08, 0.09, 0.12]}
camera: {eye: [0.6, 1.6, 5.2], target: [0, 0.7, 0], fov: 50}
lights:
  - {type: ambient, color: [0.15, 0.15, 0.17]}
  - {type: directional, direction: [-0.5, -1, -0.7], color: [1.0, 0.96, 0.9]}
materials:
  wall:
    shading: phong
    diffuse: [1, 1, 1]
    texture: {image: textures/bricks.png, filter: trilinear, scale: [2, 1]}
    normal_map: {image: textures/bricks_normal.png, space: tangent}
objects:
  - primitive: {type: plane, size: 10, subdivisions: 4}
    material: {shading: phong, diffuse: [0.55, 0.6, 0.5]}
  - primitive: {type: plane, size: 3}
    material: wall
    transform: {translate: [-0.4, 1.0, -2.2], rotate: [90, 0, 0], scale: [2, 1, 1]}
  - primitive: {type: cube, size: 1.1}
    material: {shading: flat, diffuse: [0.3, 0.5, 0.9]}
    transform: {translate: [1.0, 0.55, -0.4], rotate: [0, 30, 0]}
  - primitive: {type: sphere, radius: 0.6, segments: 48, rings: 24}
    material: {shading: phong, diffuse: [0.9, 0.35, 0.2], specular: 0.5, shininess: 40}
    transform: {translate: [0.55, 1.05, 0.0]}
  - primitive: {type: torus, major_radius: 0.45, minor_radius: 0.16, segments: 64, rings: 24}
    material: {shading: gouraud, diffuse: [0.85, 0.75, 0.3], specular: 0.3}
    transform: {translate: [-0.9, 0.55, 0.8], rotate: [70, 0, 20]}
