# A terrain from Perlin noise: meshes/terrain.obj, a 96 x 96 cell height field written
# by meshes/make_terrain.py (5 octaves of renderer.procedural.perlin summed, heights
# rescaled to [0, 0.8], a flat lake below 28% of the height), with smooth normals, lit
# by a low sun from the left so ridges and valleys read in the shading. Its colour is a
# function of height: the `marble` pattern with no turbulence along the y axis is a
# plain sine of y, t = (1 + sin(frequency (y + offset))) / 2, which with frequency
# pi / 0.8 and offset -0.4 rises from 0 at y = 0 to 1 at y = 0.8 (t = (1 - cos(pi h)) / 2
# at the height fraction h), through a colour map of water, sand, grass, rock and snow
# placed at h = 0.29, 0.32, 0.6, 0.72 and 0.88. Phong shading.
image: {width: 640, height: 480, background: [0.6, 0.72, 0.88]}
camera: {eye: [0, 2.5, 4.3], target: [0, 0.15, 0.1], fov: 45}
lights:
  - {type: ambient, color: [0.25, 0.27, 0.32]}
  - {type: directional, direction: [1, -0.55, -0.3], color: [1.0, 0.95, 0.85]}
objects:
  - mesh: meshes/terrain.obj
    material:
      shading: phong
      specular: 0.08
      shininess: 16
      texture:
        procedural: marble
        axis: [0, 1, 0]
        frequency: 3.9269908169872414
        turbulence: 0
        offset: [0, -0.4, 0]
        colors:
          - [0.185, [0.18, 0.36, 0.62]]   # the lake (t = 0.181 at its level)
          - [0.195, [0.82, 0.76, 0.55]]   # sand
          - [0.215, [0.82, 0.76, 0.55]]
          - [0.232, [0.42, 0.62, 0.26]]   # grass, h = 0.32
          - [0.655, [0.2, 0.42, 0.16]]    # h = 0.6
          - [0.818, [0.45, 0.4, 0.35]]    # rock, h = 0.72
          - [0.922, [0.6, 0.58, 0.56]]    # h = 0.82
          - [0.965, [0.96, 0.96, 0.98]]   # snow, h = 0.88
