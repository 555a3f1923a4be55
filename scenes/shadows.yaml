# Shadow maps: a flat-shaded house, a phong torus knot and a gouraud sphere on a phong
# ground, under a low sun (an orthographic map fitted to what the camera can see) and a
# point light (a cube of six maps), both shadowed with 3 x 3 PCF.
image: {width: 640, height: 480, background: [0.55, 0.7, 0.9]}
camera: {eye: [5.5, 4.0, 6.5], target: [0, 0.8, 0], fov: 45}
lights:
  - {type: ambient, color: [0.18, 0.18, 0.22]}
  - {type: directional, direction: [-0.7, -1, -0.35], color: [0.75, 0.7, 0.6], shadow: true}
  - {type: point, position: [-1.5, 3.2, 2.8], color: [0.45, 0.45, 0.55],
     shadow: {resolution: 1024, filter: pcf, kernel: 3}}
objects:
  - mesh: meshes/house.obj
    transform: {translate: [-1.6, 0, -1.2], rotate: [0, 20, 0]}
    material: {shading: flat, diffuse: [0.85, 0.75, 0.6]}
  - primitive: {type: torus_knot, radius: 0.6, tube_radius: 0.18, segments: 400, tube_segments: 16}
    transform: {translate: [1.4, 1.3, 0.6], rotate: [70, 0, 0]}
    material: {shading: phong, diffuse: [0.8, 0.35, 0.2], specular: 0.5, shininess: 48}
  - primitive: {type: sphere, radius: 0.5}
    transform: {translate: [0.2, 0.5, 2.0]}
    material: {shading: gouraud, diffuse: [0.3, 0.45, 0.85], specular: 0.3}
  - primitive: {type: plane, size: 12}
    material: {shading: phong, diffuse: [0.7, 0.72, 0.65]}
