"""Write terrain.obj, the height field of scenes/procedural_terrain.yaml, next to this
script.

Run it from anywhere:  python scenes/meshes/make_terrain.py

A square grid of CELLS x CELLS cells over [-SIZE / 2, SIZE / 2] in x and z, its heights
a fractal sum of Ken Perlin's improved noise (``renderer.procedural.perlin``, OCTAVES
octaves, each twice the frequency and half the amplitude of the one before), rescaled
to [0, HEIGHT], then flattened below SEA_LEVEL (a fraction of HEIGHT) into a lake.
Normals are the area-weighted smooth normals of ``renderer.meshes.smooth_normals``, UVs
run over [0, 1] with u along +x and v along -z (as the plane primitive's). The noise
has no random element, so running it twice writes the same bytes.

``write_obj`` prints 17 significant digits; to keep the file small every coordinate is
first rounded to a multiple of 2^-QUANTUM_BITS, a binary fraction that prints with at
most QUANTUM_BITS decimals (trailing zeros dropped). Normals so rounded are off unit
length by under 1e-3; the OBJ reader normalises them again.
"""
import pathlib
import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent.parent))  # the project, when it is not installed

from renderer.meshes import Mesh, smooth_normals  # noqa: E402
from renderer.meshes.obj import write_obj  # noqa: E402
from renderer.procedural import perlin  # noqa: E402

CELLS = 96
SIZE = 4.0
HEIGHT = 0.8
FREQUENCY = 0.8          # noise cells per unit of x and z in the first octave
OCTAVES = 5
NOISE_Y = 0.37           # the slice of the 3D noise (off the lattice, where it is 0)
OFFSET = (11.3, 4.7)     # where in the noise the grid starts (x, z)
SEA_LEVEL = 0.28         # fraction of HEIGHT below which the ground is a flat lake
QUANTUM_BITS = 10


def heights(x, z):
    """The fractal noise at (x, z), rescaled to [0, HEIGHT], the lake flattened."""
    total = np.zeros_like(x)
    f = FREQUENCY
    amplitude = 1.0
    for _ in range(OCTAVES):
        total += amplitude * perlin(x * f + OFFSET[0], NOISE_Y, z * f + OFFSET[1])
        f *= 2.0
        amplitude *= 0.5
    h = (total - total.min()) / (total.max() - total.min())
    return HEIGHT * np.maximum(h, SEA_LEVEL)


def quantise(values):
    return np.round(np.asarray(values) * 2.0 ** QUANTUM_BITS) / 2.0 ** QUANTUM_BITS


def build():
    n = CELLS
    t = np.arange(n + 1) / n
    v, u = np.meshgrid(t, t, indexing="ij")          # row j (along -z), column i (+x)
    x = (u - 0.5) * SIZE
    z = (0.5 - v) * SIZE
    positions = quantise(np.stack((x, heights(x, z), z), axis=-1).reshape(-1, 3))
    uvs = quantise(np.stack((u, v), axis=-1).reshape(-1, 2))
    # Cell (row j, column i): corners a = (j, i), b = (j, i + 1), c = (j + 1, i),
    # d = (j + 1, i + 1); row j + 1 is further along -z, so (a, b, c) and (b, d, c) run
    # counter-clockwise seen from +y.
    j, i = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = (j * (n + 1) + i).ravel()
    b, c = a + 1, a + n + 1
    d = c + 1
    faces = np.concatenate((np.stack((a, b, c), 1), np.stack((b, d, c), 1))).astype(np.int32)
    normals = smooth_normals(positions, faces)
    assert np.all(normals[:, 1] > 0.0), "a face is wound clockwise seen from above"
    mesh = Mesh(positions=positions, normals=quantise(normals), uvs=uvs, faces=faces,
                name="terrain")
    return mesh


def main():
    mesh = build()
    path = HERE / "terrain.obj"
    write_obj(mesh, path)
    print(f"{path.name}: {len(mesh.positions)} vertices, {len(mesh.faces)} faces, "
          f"{path.stat().st_size / 1e6:.2f} MB")


if __name__ == "__main__":
    main()
