# Normal and bump mapping: the same brick wall three times, left to right: the colour
# texture alone (flat), with its tangent-space normal map (textures/bricks_normal.png),
# and with a bump map of the height it was computed from (textures/bricks_height.png).
# A grazing directional light from the upper left skims the walls, so raised bricks
# catch it on their top and left bevels and fall dark on their bottom and right ones;
# the flat wall has no such relief. Phong shading with a little specular.
image: {width: 640, height: 480, background: [0.1, 0.1, 0.12]}
camera: {eye: [0, 0, 4.35], target: [0, 0, 0], fov: 40}
lights:
  - {type: ambient, color: [0.15, 0.15, 0.15]}
  - {type: directional, direction: [0.6, -0.7, -0.3], color: [1.7, 1.62, 1.5]}
materials:
  flat:
    shading: phong
    texture: {image: textures/bricks.png, filter: trilinear}
    diffuse: [1, 1, 1]
    specular: 0.25
    shininess: 24
  normal_mapped:
    shading: phong
    texture: {image: textures/bricks.png, filter: trilinear}
    normal_map: {image: textures/bricks_normal.png, space: tangent}
    diffuse: [1, 1, 1]
    specular: 0.25
    shininess: 24
  bump_mapped:
    shading: phong
    texture: {image: textures/bricks.png, filter: trilinear}
    # The height's gradient is per unit of u and v: 4 texels of relief over a 256-texel
    # image tiled once gives strength 4 / 256.
    bump_map: {image: textures/bricks_height.png, strength: 0.0156}
    diffuse: [1, 1, 1]
    specular: 0.25
    shininess: 24
objects:
  # Planes turned to face the camera (+Z), u to the right and v up.
  - primitive: {type: plane, size: 1.3}
    material: flat
    transform: {translate: [-1.38, 0, 0], rotate: [90, 0, 0]}
  - primitive: {type: plane, size: 1.3}
    material: normal_mapped
    transform: {translate: [0, 0, 0], rotate: [90, 0, 0]}
  - primitive: {type: plane, size: 1.3}
    material: bump_mapped
    transform: {translate: [1.38, 0, 0], rotate: [90, 0, 0]}
