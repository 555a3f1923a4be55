# Specialised kernels, every feature on: the same torus knot and camera as
# kernels_flat.yaml, per-pixel Phong with a trilinear colour texture, a tangent-space
# normal map, a specular map, a directional light and two point lights (one attenuated).
# Its kernel variant interpolates UVs, tangents, normals and world positions and computes
# a level of detail per pixel; `scanline bench --full` times it beside kernels_flat.yaml.
image: {width: 1920, height: 1080, background: [0.05, 0.05, 0.08]}
camera: {eye: [0, 0, 6.2], target: [0, 0, 0], fov: 45}
lights:
  - {type: ambient, color: [0.08, 0.08, 0.08]}
  - {type: directional, direction: [-1, -1, -1], color: [0.7, 0.66, 0.62]}
  - {type: point, position: [3, 2, 4], color: [0.4, 0.5, 0.7]}
  - {type: point, position: [-3, -1, 3], color: [0.8, 0.6, 0.4], attenuation: [1, 0.1, 0.02]}
objects:
  - primitive: {type: torus_knot, p: 2, q: 3, radius: 1.6, tube_radius: 0.5, segments: 2000, tube_segments: 26}
    material:
      shading: phong
      diffuse: [1, 1, 1]
      specular: 0.8
      shininess: 48
      # u runs along the knot (about 30 units long), v around the tube (about 3).
      texture: {image: ../../scenes/textures/bricks.png, filter: trilinear, scale: [40, 4]}
      normal_map: {image: ../../scenes/textures/bricks_normal.png, space: tangent, scale: [40, 4]}
      specular_map: {image: ../../scenes/textures/specular.png, filter: trilinear, scale: [40, 4]}
