# The same knot shaded with a phong map (256x256): one lookup per pixel.
image: {width: 1920, height: 1080, background: [0.05, 0.05, 0.08]}
camera: {eye: [0, 0, 6.2], target: [0, 0, 0], fov: 45}
lights:
  - {type: ambient, color: [0.08, 0.08, 0.08]}
  - {type: directional, direction: [-1, -1, -1], color: [0.9, 0.85, 0.8]}
  - {type: directional, direction: [1, -0.3, -0.6], color: [0.3, 0.4, 0.6]}
objects:
  - primitive: {type: torus_knot, p: 2, q: 3, radius: 1.6, tube_radius: 0.5, segments: 2000, tube_segments: 26}
    material: {shading: phong_map, phong_map_size: 256, diffuse: [0.75, 0.35, 0.2], specular: 0.6, shininess: 48}
