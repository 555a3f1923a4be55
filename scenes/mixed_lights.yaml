# Every kind of light at once: an ambient term, a directional light and two coloured
# point lights, one with distance attenuation, on Phong-shaded objects over a floor.
# The bright blue point light sums to several times white near the torus: Reinhard's
# tone map (after half a stop of exposure) keeps that pool of light and the torus's
# shading, which clamping turned into flat white.
image: {width: 640, height: 480, background: [0, 0, 0], tonemap: reinhard, exposure: 0.5}
camera: {eye: [0, 3, 7], target: [0, 0.5, 0], fov: 45}
lights:
  - {type: ambient, color: [0.05, 0.05, 0.07]}
  - {type: directional, direction: [1, -2, -0.5], color: [0.35, 0.35, 0.3]}
  - {type: point, position: [-2.5, 1.5, 1.5], color: [1.0, 0.3, 0.2]}
  - {type: point, position: [2.0, 1.0, 2.0], color: [3.0, 3.5, 6.0], attenuation: [1, 0.5, 0.25]}
materials:
  floor: {shading: phong, diffuse: [0.7, 0.7, 0.7], specular: 0.2, shininess: 16}
  ivory: {shading: phong, diffuse: [0.9, 0.88, 0.8], specular: 0.8, shininess: 64}
objects:
  - primitive: {type: plane, size: 10, subdivisions: 4}
    material: floor
  - primitive: {type: sphere, radius: 0.9, segments: 48, rings: 24}
    material: ivory
    transform: {translate: [-0.8, 0.9, 0]}
  - primitive: {type: torus, major_radius: 0.7, minor_radius: 0.25, segments: 64, rings: 24}
    material: ivory
    transform: {translate: [1.3, 0.6, 0.5], rotate: [60, 0, 20]}
