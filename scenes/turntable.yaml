# A turntable: the heavy scene's torus knot at 640x480, the eye orbiting it once over
# 48 frames while the knot turns a quarter turn the other way and the point light
# brightens. `scanline render scenes/turntable.yaml -o turntable.mp4` writes the video;
# -o 'out/frame_{frame:04d}.png' the frames.
image: {width: 640, height: 480, background: [0.05, 0.05, 0.08]}
camera: {eye: [0, 1.5, 6.2], target: [0, 0, 0], fov: 45}
lights:
  - {type: ambient, color: [0.08, 0.08, 0.08]}
  - {type: directional, direction: [-1, -1, -1], color: [0.9, 0.85, 0.8]}
  - {type: point, position: [3, 2, 4], color: [0.2, 0.25, 0.35]}
objects:
  - primitive: {type: torus_knot, p: 2, q: 3, radius: 1.6, tube_radius: 0.5, segments: 2000, tube_segments: 26}
    material: {shading: phong, diffuse: [0.75, 0.35, 0.2], specular: 0.6, shininess: 48}
animation:
  frames: 48
  fps: 24
  orbit: {degrees: 360}
  keys:
    objects[0].transform.rotate: {0: [0, 0, 0], 47: [0, -90, 0]}
    lights[2].color: {0: [0.2, 0.25, 0.35], 47: [0.6, 0.75, 1.0]}
