# Turbulence beside plain noise, on two squares facing the camera. Left: the `noise`
# pattern, 4 octaves of signed noise summed, (sum + 1) / 2 through a grey ramp: soft,
# rounded blobs. Right: Perlin's turbulence, the sum of |noise| over 4 octaves, seen
# through the `marble` pattern with frequency 0, so t = (1 + sin(turbulence * sum)) / 2
# is the turbulence alone (the registry has no separate turbulence pattern): the
# absolute values fold the noise at its zeros into sharp dark creases, the billowy
# look of fire and clouds. Same scale (3) and offset on both. Unlit; 2x2 samples per
# pixel keep the thin creases from stair-stepping.
image: {width: 960, height: 480, background: [0.1, 0.1, 0.14]}
render: {samples: 2}
camera: {eye: [0, 0, 5.0], target: [0, 0, 0], fov: 30}
objects:
  # Planes turned to face the camera (+Z); object x is right and -z up.
  - primitive: {type: plane, size: 2.0}
    material:
      shading: unlit
      texture: {procedural: noise, scale: 3, octaves: 4, offset: [0.3, 0.5, 0.7]}
    transform: {translate: [-1.2, 0, 0], rotate: [90, 0, 0]}
  - primitive: {type: plane, size: 2.0}
    material:
      shading: unlit
      # frequency 0: no veins, t = (1 + sin(1.5 turbulence(p, 4))) / 2, which rises
      # from 0.5 (where the turbulence is 0) to 1 as it grows to about 1.
      texture: {procedural: marble, scale: 3, frequency: 0, turbulence: 1.5, octaves: 4,
                offset: [0.3, 0.5, 0.7],
                colors: [[0.5, [0.0, 0.0, 0.0]], [1.0, [1.0, 1.0, 1.0]]]}
    transform: {translate: [1.2, 0, 0], rotate: [90, 0, 0]}
