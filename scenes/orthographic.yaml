# Orthographic projection (glOrtho): parallel edges stay parallel, sizes do not shrink
# with distance. The default headlight (no `lights` key) lights the scene.
image: {width: 640, height: 480, background: [0.95, 0.95, 0.95]}
camera:
  projection: orthographic
  eye: [6, 5, 8]
  target: [0, 0.3, 0]
  height: 5.0
  near: 1.0
  far: 30.0
objects:
  - primitive: {type: cube, size: 1.2}
    material: {shading: flat, diffuse: [0.8, 0.25, 0.2]}
    transform: {translate: [-1.6, 0.6, 0], rotate: [0, 20, 0]}
  - primitive: {type: cylinder, radius: 0.6, height: 1.5, segments: 32}
    material: {shading: phong, diffuse: [0.2, 0.55, 0.85], specular: 0.4, shininess: 24}
    transform: {translate: [0.4, 0.75, -1.2]}
  - primitive: {type: torus, major_radius: 0.8, minor_radius: 0.3, segments: 48, rings: 24}
    material: {shading: gouraud, diffuse: [0.9, 0.75, 0.2], specular: 0.3}
    transform: {translate: [1.4, 0.3, 1.3]}
  - primitive: {type: plane, size: 6, subdivisions: 1}
    material: {shading: flat, diffuse: [0.6, 0.6, 0.6]}
