# A procedural bump map: two identical spheres, left plain, right with
# bump_map: {procedural: noise, ...}, normals tilted by the gradient of 2 octaves of
# Perlin noise at scale 5 in object space. The geometry and the colour are the same; the
# bumps are only in the lighting, dents and knobs catching the light from the upper left
# and the specular highlight broken up on the right. Phong shading.
image: {width: 640, height: 480, background: [0.08, 0.08, 0.12]}
camera: {eye: [0, 0, 6], target: [0, 0, 0], fov: 35}
lights:
  - {type: ambient, color: [0.12, 0.12, 0.12]}
  - {type: directional, direction: [0.7, -0.6, -0.6], color: [1.0, 0.97, 0.92]}
objects:
  - primitive: {type: sphere, radius: 1.1, segments: 64, rings: 32}
    material: {shading: phong, diffuse: [0.75, 0.5, 0.35], specular: 0.5, shininess: 40}
    transform: {translate: [-1.35, 0, 0]}
  - primitive: {type: sphere, radius: 1.1, segments: 64, rings: 32}
    material:
      shading: phong
      diffuse: [0.75, 0.5, 0.35]
      specular: 0.5
      shininess: 40
      bump_map: {procedural: noise, scale: 5, octaves: 2, strength: 0.025}
    transform: {translate: [1.35, 0, 0]}
