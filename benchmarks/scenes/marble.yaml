# Marble filling the frame: 1920x1080, a wall of procedural marble (Perlin turbulence of
# 6 octaves, evaluated per pixel at the object-space position) covering every pixel,
# Phong lit by a directional and a point light. Per-pixel cost of procedural texturing:
# `scanline bench` shows it beside the image-textured fill-bound scene.
image: {width: 1920, height: 1080, background: [0, 0, 0]}
camera: {eye: [0, 0, 2.4], target: [0, 0, 0], fov: 45}
lights:
  - {type: ambient, color: [0.15, 0.15, 0.15]}
  - {type: directional, direction: [-0.3, -0.4, -1], color: [0.7, 0.7, 0.68]}
  - {type: point, position: [0.8, 0.6, 1.5], color: [0.4, 0.4, 0.42]}
objects:
  # A plane turned to face the camera (+Z), 4 units wide: the frame shows 3.5 x 2.
  - primitive: {type: plane, size: 4}
    transform: {rotate: [90, 0, 0]}
    material:
      shading: phong
      specular: 0.3
      shininess: 40
      texture: {procedural: marble, scale: 1.5, octaves: 6}
