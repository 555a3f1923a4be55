# A point light's cube of shadow maps: a lamp just above a torus, a cylinder and a cube
# on a tiled floor casts shadows in every direction (all six faces of the cube are used),
# with hard edges (filter none) at 1024 texels a face.
image: {width: 640, height: 480, background: [0.05, 0.05, 0.08]}
camera: {eye: [0, 5.5, 6.5], target: [0, 0.4, 0], fov: 50}
lights:
  - {type: ambient, color: [0.08, 0.08, 0.1]}
  - {type: point, position: [0.2, 2.2, 0.3], color: [1.0, 0.92, 0.8], attenuation: [0.3, 0.0, 0.12],
     shadow: {resolution: 1024, filter: none}}
objects:
  - primitive: {type: torus, major_radius: 0.6, minor_radius: 0.2}
    transform: {translate: [-1.6, 0.2, 0.2], rotate: [0, 0, 0]}
    material: {shading: phong, diffuse: [0.85, 0.4, 0.25], specular: 0.4, shininess: 32}
  - primitive: {type: cylinder, radius: 0.35, height: 1.6}
    transform: {translate: [1.6, 0.8, -0.6]}
    material: {shading: phong, diffuse: [0.3, 0.6, 0.85], specular: 0.3}
  - primitive: {type: cube, size: 0.8}
    transform: {translate: [0.6, 0.4, 1.7], rotate: [0, 30, 0]}
    material: {shading: phong, diffuse: [0.9, 0.85, 0.4]}
  - primitive: {type: plane, size: 10, subdivisions: 1}
    material: {shading: phong, diffuse: [0.75, 0.75, 0.75]}
