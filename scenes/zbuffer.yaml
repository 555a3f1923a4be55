# The same scene as painter.yaml with a z-buffer: the boards intersect cleanly.
image: {width: 480, height: 360, background: [0.1, 0.1, 0.1]}
camera: {eye: [0, 1.5, 5], target: [0, 0, 0], fov: 45}
render: {visibility: zbuffer, cull: none}
objects:
  - primitive: {type: cube, size: 1.0}
    material: {shading: flat, diffuse: [0.85, 0.2, 0.2]}
    transform: {scale: [3, 0.2, 1.4], rotate: [0, 25, 20]}
  - primitive: {type: cube, size: 1.0}
    material: {shading: flat, diffuse: [0.2, 0.45, 0.9]}
    transform: {scale: [3, 0.2, 1.4], rotate: [0, -25, -20]}
  - primitive: {type: sphere, radius: 0.5, segments: 32, rings: 16}
    material: {shading: gouraud, diffuse: [0.9, 0.85, 0.3]}
    transform: {translate: [0, 0, 1.2]}
