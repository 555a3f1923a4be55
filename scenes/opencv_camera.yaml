# A calibrated camera, as OpenCV gives it: intrinsics K in pixels (the principal point
# off the image centre) and the pose R, t (x_cam = R x_world + t, camera x right, y down,
# z forward), the way a photogrammetry or robotics pipeline would hand it over. Objects
# stand on a checkerboard like a calibration target; the camera is 6.3 units away, up
# and to the right. The same view as eye [3.2, 2.4, 4], target [0.2, 0.3, 0], whose
# basis R's rows are, but with K's principal point, which no fov can give.
image: {width: 640, height: 480, background: [0.06, 0.07, 0.09]}
camera:
  projection: opencv
  K: [[600, 0, 331.7], [0, 600, 228.4], [0, 0, 1]]
  R: [[0.8, 0.0, -0.6], [0.232339, -0.921982, 0.309786], [-0.553189, -0.387232, -0.737586]]
  t: [-0.16, 0.230127, 5.649906]
  near: 0.5
  far: 50
lights:
  - {type: ambient, color: [0.12, 0.12, 0.14]}
  - {type: directional, direction: [-0.5, -1.5, -0.8], color: [0.9, 0.88, 0.82]}
objects:
  - primitive: {type: plane, size: 4}
    material:
      shading: phong
      diffuse: {procedural: checker, size: 0.5, offset: [0, 0.25, 0], color_a: [0.9, 0.9, 0.9], color_b: [0.05, 0.05, 0.05]}
      specular: 0.1
  - primitive: {type: cube, size: 0.8}
    material: {shading: phong, diffuse: [0.8, 0.25, 0.2], specular: 0.4, shininess: 48}
    transform: {translate: [-0.9, 0.4, -0.3], rotate: [0, 25, 0]}
  - primitive: {type: sphere, radius: 0.5, segments: 48, rings: 24}
    material: {shading: phong, diffuse: [0.2, 0.45, 0.85], specular: 0.6, shininess: 64}
    transform: {translate: [0.8, 0.5, 0.4]}
  - primitive: {type: cylinder, radius: 0.25, height: 1.2}
    material: {shading: gouraud, diffuse: [0.85, 0.75, 0.3], specular: 0.3}
    transform: {translate: [0.3, 0.6, -0.9]}
