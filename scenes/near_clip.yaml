# The camera inside a mesh, and a mesh crossing the near plane. The eye stands inside
# the tube of a torus (turned inside out with `inside_out: true`, so its normals face in and
# its inner faces are front faces) and looks along the tunnel; a cube straddles the
# near plane just ahead of the eye. Both are clipped in homogeneous clip space before
# the divide, so nothing behind the eye is drawn and the cut cube has no holes.
image: {width: 640, height: 480, background: [0.02, 0.02, 0.05]}
camera: {eye: [6, 0, 0], target: [5.2, 0, -3], fov: 70, near: 0.3, far: 50}
lights:
  - {type: ambient, color: [0.08, 0.08, 0.1]}
  - {type: point, position: [6, 0.4, -0.5], color: [1, 0.95, 0.85], attenuation: [0.3, 0.2, 0.15]}
objects:
  - primitive: {type: torus, major_radius: 6, minor_radius: 1.5, segments: 96, rings: 32}
    material: {shading: phong, diffuse: [0.3, 0.6, 0.8], specular: 0.4, shininess: 20}
    inside_out: true           # an extension of the format: seen from inside
  - primitive: {type: cube, size: 0.6}
    material: {shading: flat, diffuse: [0.95, 0.55, 0.2]}
    transform: {translate: [6.05, -0.35, -0.4], rotate: [20, 30, 0]}
  - primitive: {type: sphere, radius: 0.5}
    material: {shading: phong, diffuse: [0.9, 0.3, 0.3], specular: 0.5}
    transform: {translate: [5.0, -0.5, -3.4]}
