# Specialised kernels, the lean end: the heavy scene's torus knot (1920x1080, 104,000
# triangles) flat shaded under one directional light. Its kernel variant interpolates
# nothing but depth and runs no per-pixel lighting (renderer/variants.py); `scanline
# bench --full` times it and its cold compile beside kernels_full.yaml.
image: {width: 1920, height: 1080, background: [0.05, 0.05, 0.08]}
camera: {eye: [0, 0, 6.2], target: [0, 0, 0], fov: 45}
lights:
  - {type: ambient, color: [0.08, 0.08, 0.08]}
  - {type: directional, direction: [-1, -1, -1], color: [0.9, 0.85, 0.8]}
objects:
  - primitive: {type: torus_knot, p: 2, q: 3, radius: 1.6, tube_radius: 0.5, segments: 2000, tube_segments: 26}
    material: {shading: flat, diffuse: [0.75, 0.35, 0.2]}
