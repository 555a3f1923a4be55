# Textured meshes: a brick torus (phong) and a brick sphere (gouraud) standing on a
# checkered ground plane that runs off toward the horizon. textures/bricks.png is
# trilinear-filtered and scaled so the bricks keep their shape around each surface:
# the torus tiles it 6 times around its axis and 2 times around its tube, the sphere
# 8 times around and 4 times from pole to pole. The ground's checker (trilinear, 20 x 20
# tiles of 8 x 8 squares) fades to grey in the distance instead of aliasing.
image: {width: 640, height: 480, background: [0.55, 0.68, 0.85]}
camera: {eye: [0.2, 1.7, 5.8], target: [0, 0.85, 0], fov: 50, far: 200}
lights:
  - {type: ambient, color: [0.22, 0.22, 0.25]}
  - {type: directional, direction: [0.5, -1, -0.6], color: [0.9, 0.87, 0.8]}
materials:
  ground:
    shading: phong
    diffuse: [0.85, 0.85, 0.85]
    texture: {image: textures/checker.png, filter: trilinear, scale: [20, 20]}
  bricks_torus:
    shading: phong
    diffuse: [1, 1, 1]
    specular: 0.15
    shininess: 20
    texture: {image: textures/bricks.png, filter: trilinear, scale: [6, 2]}
  bricks_sphere:
    shading: gouraud
    diffuse: [1, 1, 1]
    texture: {image: textures/bricks.png, filter: trilinear, scale: [8, 4]}
objects:
  - primitive: {type: plane, size: 60, subdivisions: 16}
    material: ground
  - primitive: {type: torus, major_radius: 1.0, minor_radius: 0.38, segments: 96, rings: 32}
    material: bricks_torus
    transform: {translate: [-0.9, 1.45, -0.3], rotate: [70, 25, 0]}
  - primitive: {type: sphere, radius: 0.7, segments: 48, rings: 24}
    material: bricks_sphere
    transform: {translate: [1.5, 0.7, 0.4], rotate: [0, -20, 0]}
