# Fill-bound benchmark: 1920x1080, a trilinear-textured ground plane filling the frame,
# Phong lit (a directional light and a point light, specular), two triangles.
image: {width: 1920, height: 1080}
camera: {eye: [0, 2, 6], target: [0, 0, -30], fov: 60, near: 0.1, far: 500}
lights:
  - {type: ambient, color: [0.1, 0.1, 0.1]}
  - {type: directional, direction: [-0.3, -1, -0.5], color: [0.8, 0.8, 0.75]}
  - {type: point, position: [2, 3, 2], color: [0.6, 0.6, 0.7]}
objects:
  - primitive: {type: plane, size: 400, subdivisions: 1}
    material:
      shading: phong
      specular: 0.4
      texture: {image: ../../scenes/textures/checker.png, filter: trilinear, scale: [80, 80]}
