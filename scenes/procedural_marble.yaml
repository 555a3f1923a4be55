# Marble on a curved mesh: a (2, 3) torus knot (the project's own primitive, standing in
# for a teapot) textured with the `marble` pattern: veins across the x axis,
# t = (1 + sin(frequency s + turbulence * turbulence(p, 5))) / 2, through a colour map
# of light stone with dark grey-green veins. The pattern is solid (a function of the
# object-space position), so the veins run through the tube unbroken and continue
# where the knot passes over itself. Phong shading with a white specular highlight.
image: {width: 640, height: 480, background: [0.12, 0.12, 0.15]}
camera: {eye: [0, 1.6, 5.2], target: [0, 0, 0], fov: 40}
lights:
  - {type: ambient, color: [0.2, 0.2, 0.2]}
  - {type: directional, direction: [-0.5, -0.9, -0.8], color: [0.9, 0.88, 0.84]}
  - {type: directional, direction: [0.8, -0.2, -0.4], color: [0.25, 0.27, 0.3]}
objects:
  - primitive: {type: torus_knot, p: 2, q: 3, radius: 1.1, tube_radius: 0.36,
                segments: 384, tube_segments: 32}
    material:
      shading: phong
      specular: 0.7
      shininess: 60
      texture: {procedural: marble, scale: 1.5, frequency: 5, turbulence: 3, octaves: 5,
                colors: [[0.0, [0.95, 0.94, 0.9]], [0.7, [0.85, 0.85, 0.82]],
                         [0.92, [0.45, 0.5, 0.47]], [1.0, [0.2, 0.24, 0.22]]]}
    transform: {rotate: [15, 20, 0]}
