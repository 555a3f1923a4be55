# Phong maps and matcaps, the lighting looked up by the normal: three equal tori, left
# to right: `phong` (the reflection model evaluated per pixel), `phong_map` (the same
# material's lighting precomputed into a 256 x 256 map indexed by the view-space normal,
# one lookup per pixel), and `matcap` (the same lookup in an artist's image,
# textures/matcap.png: warm key light, cool rim). The first two should look nearly
# alike: a phong map assumes a distant viewer, so only the highlights differ a little.
# Directional and ambient lights only (a phong map leaves point lights out).
image: {width: 640, height: 480, background: [0.12, 0.12, 0.14]}
camera: {eye: [0, 0.8, 8], target: [0, 0, 0], fov: 40}
lights:
  - {type: ambient, color: [0.1, 0.1, 0.1]}
  - {type: directional, direction: [-0.6, -0.8, -1], color: [0.9, 0.88, 0.82]}
  - {type: directional, direction: [1, 0.2, -0.3], color: [0.25, 0.3, 0.4]}
materials:
  phong:
    shading: phong
    diffuse: [0.75, 0.3, 0.2]
    specular: 0.7
    shininess: 40
  phong_map:
    shading: phong_map
    phong_map_size: 256
    diffuse: [0.75, 0.3, 0.2]
    specular: 0.7
    shininess: 40
  matcap:
    shading: matcap
    matcap: textures/matcap.png
objects:
  - primitive: {type: torus, major_radius: 0.75, minor_radius: 0.32, segments: 64, rings: 32}
    material: phong
    transform: {translate: [-2.3, 0, 0], rotate: [55, 0, 15]}
  - primitive: {type: torus, major_radius: 0.75, minor_radius: 0.32, segments: 64, rings: 32}
    material: phong_map
    transform: {translate: [0, 0, 0], rotate: [55, 0, 15]}
  - primitive: {type: torus, major_radius: 0.75, minor_radius: 0.32, segments: 64, rings: 32}
    material: matcap
    transform: {translate: [2.3, 0, 0], rotate: [55, 0, 15]}
