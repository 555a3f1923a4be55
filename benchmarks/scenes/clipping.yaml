# Clipping-heavy: the camera inside a long tunnel, a capped cylinder of 32,768 segments
# (131,072 triangles) turned inside out (`inside_out: true`) and laid along z. Every
# triangle of the wall runs the tunnel's whole length, from behind the eye to far ahead,
# so each of the 65,536 wall triangles crosses the near plane and is clipped in clip
# space (Sutherland-Hodgman) into a fan of new triangles before it is drawn; the cap
# behind the eye is culled, the cap ahead is a fan of thin triangles at the end. Phong,
# a point light at the eye fading down the tunnel.
image: {width: 1920, height: 1080, background: [0.0, 0.0, 0.0]}
camera: {eye: [0.25, -0.15, 8], target: [0, 0, -20], fov: 70, near: 0.1, far: 100}
lights:
  - {type: ambient, color: [0.05, 0.05, 0.06]}
  - {type: point, position: [0.0, 0.3, 7.0], color: [1.0, 0.92, 0.8], attenuation: [1, 0.2, 0.08]}
objects:
  - primitive: {type: cylinder, radius: 1.0, height: 40, segments: 32768}
    material: {shading: phong, diffuse: [0.55, 0.6, 0.7], specular: 0.3, shininess: 30}
    transform: {rotate: [90, 0, 0]}
    inside_out: true
