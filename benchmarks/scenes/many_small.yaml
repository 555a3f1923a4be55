# Many small triangles: 1920x1080, a torus of 1,048,576 triangles (1024 segments by 512
# rings) filling most of the frame, Gouraud shading, one directional light. Most of the
# front-facing triangles cover under 4 pixels, so the cost is per triangle (vertex stage,
# clipping and culling, binning, edge setup), not per pixel. `scanline bench` measures
# its triangles per second.
image: {width: 1920, height: 1080, background: [0.05, 0.05, 0.08]}
camera: {eye: [0, 2.2, 2.6], target: [0, 0, 0], fov: 50}
lights:
  - {type: ambient, color: [0.08, 0.08, 0.08]}
  - {type: directional, direction: [-1, -1.5, -1], color: [0.9, 0.88, 0.85]}
objects:
  - primitive: {type: torus, major_radius: 1.2, minor_radius: 0.5, segments: 1024, rings: 512}
    material: {shading: gouraud, diffuse: [0.3, 0.6, 0.75], specular: 0.3, shininess: 24}
