# A Wavefront OBJ mesh written by the project (meshes/house.obj): polygons triangulated,
# negative indices, two groups; flat shading with face normals, under a low sun.
image: {width: 640, height: 480, background: [0.55, 0.7, 0.9]}
camera: {eye: [4.5, 3.2, 5.5], target: [0, 0.9, 0], fov: 45}
lights:
  - {type: ambient, color: [0.25, 0.25, 0.3]}
  - {type: directional, direction: [-0.6, -1, -0.35], color: [0.95, 0.9, 0.75]}
objects:
  - mesh: meshes/house.obj
    material: {shading: flat, diffuse: [0.85, 0.75, 0.6]}
  - primitive: {type: plane, size: 12}
    material: {shading: gouraud, diffuse: [0.35, 0.6, 0.3]}
