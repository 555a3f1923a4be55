"""Write the example scenes' own textures as PNG files next to this script.

Run it from anywhere:  python scenes/textures/make_textures.py

It needs numpy and Pillow only and is deterministic: the one random element (the
colour of each brick) comes from a generator with a fixed seed, so running it twice
writes the same bytes.

Conventions (SCENE_FORMAT.md): texture u runs left to right and v bottom to top, so
v = 0 is the image's LAST row. Numpy arrays here are indexed [row, column] with row 0
at the TOP of the image, which is why "v" below is computed from the row index flipped.

Files:
  checker.png         256 x 256, 8 x 8 squares, black and white
  checker_npot.png    200 x 120, 10 x 6 squares of 20 px, two colours (not a power of two)
  bricks.png          256 x 256 running-bond bricks, tileable, colour
  bricks_height.png   256 x 256 grey height of the bricks: mortar 0, brick faces 1, bevels
  bricks_normal.png   256 x 256 tangent-space normal map of that height (n * 0.5 + 0.5;
                      +x = +u = image right, +y = +v = image UP, +z out of the surface)
  gradient.png        256 x 256 colour gradient (hue along u, brightness along v)
  specular.png        256 x 256 grey: shiny (white) squares, dull (dark) stripes between
  grid_uv.png         256 x 256 UV test grid: red = u, green = v, 8 x 8 cells with lines;
                      so the corners read black (0, 0), red (1, 0), green (0, 1), yellow (1, 1)
  matcap.png          256 x 256 matcap: a shaded sphere, warm key light, cool rim light
  1x1.png             a single orange texel
"""
import pathlib

import numpy as np
from PIL import Image

HERE = pathlib.Path(__file__).resolve().parent
SEED = 20240611


def save(name, array):
    """Write a float array in [0, 1] ((h, w) grey or (h, w, 3) RGB), row 0 on top."""
    data = np.clip(np.rint(np.asarray(array, dtype=np.float64) * 255.0), 0, 255).astype(np.uint8)
    mode = "L" if data.ndim == 2 else "RGB"
    Image.fromarray(data, mode).save(HERE / name, optimize=True)
    size = (HERE / name).stat().st_size
    print(f"{name:20s} {data.shape[1]:4d} x {data.shape[0]:<4d} {size / 1024:7.1f} KB")


def uv_grid(width, height):
    """u (left to right) and v (bottom to top) at the texel centres, as (h, w) arrays
    indexed [row, column] with row 0 at the top (so v is largest in row 0)."""
    u = (np.arange(width) + 0.5) / width
    v = 1.0 - (np.arange(height) + 0.5) / height
    return np.meshgrid(u, v)


def checker(width, height, square, dark, light):
    rows, cols = np.mgrid[0:height, 0:width]
    odd = ((rows // square) + (cols // square)) % 2 == 1
    return np.where(odd[..., None], np.asarray(light, float), np.asarray(dark, float))


# --- bricks -------------------------------------------------------------------------

BRICK_W, BRICK_H = 64, 32        # brick pitch in texels (with the mortar)
MORTAR = 4                       # mortar joint width in texels
BEVEL = 5                        # texels over which a brick's edge rises to its face
SIZE = 256                       # 4 bricks across, 8 courses: tiles seamlessly


def brick_layout():
    """Per texel: distance (texels) to the nearest mortar joint inside a brick (0 in the
    mortar), and the index of the brick it belongs to. Row 0 is the top course."""
    rows, cols = np.mgrid[0:SIZE, 0:SIZE]
    course = rows // BRICK_H
    shifted = (cols + (course % 2) * (BRICK_W // 2)) % SIZE   # running bond: half offset
    column = shifted // BRICK_W
    # Position inside the brick's cell, the joint centred on the cell's edges.
    x = (shifted % BRICK_W) + 0.5
    y = (rows % BRICK_H) + 0.5
    half = MORTAR / 2.0
    to_edge = np.minimum.reduce([x - half, BRICK_W - half - x, y - half, BRICK_H - half - y])
    distance = np.clip(to_edge, 0.0, None)
    brick = course * (SIZE // BRICK_W) + column
    return distance, brick


def brick_height(distance):
    """Mortar 0, brick face 1, a smooth bevel of BEVEL texels in between."""
    t = np.clip(distance / BEVEL, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)       # smoothstep


def bricks_colour(distance, brick):
    rng = np.random.default_rng(SEED)
    n_bricks = (SIZE // BRICK_H) * (SIZE // BRICK_W)
    base = np.array([0.62, 0.25, 0.16])
    tint = base * rng.uniform(0.75, 1.15, size=(n_bricks, 1)) \
        + rng.uniform(-0.04, 0.04, size=(n_bricks, 3))
    colour = tint[brick]
    # A gentle darkening toward each brick's edges, then the mortar.
    face = np.clip(distance / BEVEL, 0.0, 1.0)[..., None]
    colour = colour * (0.8 + 0.2 * face)
    mortar = np.array([0.72, 0.70, 0.64])
    in_mortar = (distance <= 0.0)[..., None]
    colour = np.where(in_mortar, mortar, colour)
    # A fine grain (the same generator, so still deterministic), tileable as it is per texel.
    grain = rng.normal(0.0, 0.035, size=distance.shape)[..., None]
    return np.clip(colour * (1.0 + grain), 0.0, 1.0)


def normal_map(height, depth):
    """Tangent-space normals of a height field (row 0 on top), tileable (wrapped
    differences), encoded n * 0.5 + 0.5.

    ``depth`` is the height of the brick faces above the mortar, in texels. The surface
    is z = depth * h(x, y) with x = column (= +u, right) and y = +v (UP): since rows run
    top to bottom, dh/dy = (h[row - 1] - h[row + 1]) / 2, the row above minus the row
    below. The normal is (-dz/dx, -dz/dy, 1) normalised: at a brick's top edge the face
    slopes down toward the joint above, so its normal leans up (+y, green > 0.5).
    """
    dhdx = (np.roll(height, -1, axis=1) - np.roll(height, 1, axis=1)) / 2.0
    dhdy = (np.roll(height, 1, axis=0) - np.roll(height, -1, axis=0)) / 2.0
    n = np.stack([-depth * dhdx, -depth * dhdy, np.ones_like(height)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return n * 0.5 + 0.5


# --- the others ---------------------------------------------------------------------


def hsv_to_rgb(h, s, v):
    """Vectorised HSV (all in [0, 1]) to RGB."""
    i = np.floor(h * 6.0).astype(int) % 6
    f = h * 6.0 - np.floor(h * 6.0)
    p, q, t = v * (1 - s), v * (1 - f * s), v * (1 - (1 - f) * s)
    choices = [(v, t, p), (q, v, p), (p, v, t), (p, q, v), (t, p, v), (v, p, q)]
    out = np.zeros(h.shape + (3,))
    for k, (r, g, b) in enumerate(choices):
        mask = i == k
        out[mask] = np.stack([r, g, b], axis=-1)[mask]
    return out


def gradient():
    u, v = uv_grid(256, 256)
    # Hue from blue (u = 0) through magenta and red to yellow (u = 1); darker at v = 0.
    hue = (0.62 + 0.55 * u) % 1.0
    return hsv_to_rgb(hue, 0.85 + 0.0 * u, 0.35 + 0.65 * v)


def specular():
    rows, cols = np.mgrid[0:256, 0:256]
    # 4 x 4 shiny squares 48 texels wide, separated by dull stripes 16 texels wide.
    shiny = ((rows % 64) >= 8) & ((rows % 64) < 56) & ((cols % 64) >= 8) & ((cols % 64) < 56)
    return np.where(shiny, 1.0, 0.08)


def grid_uv():
    u, v = uv_grid(256, 256)
    image = np.stack([u, v, np.full_like(u, 0.25)], axis=-1)
    rows, cols = np.mgrid[0:256, 0:256]
    thin = ((rows % 32) < 2) | ((cols % 32) < 2)
    image[thin] = 0.5 * image[thin] + 0.5          # light grid lines every 1/8
    heavy = (np.abs(rows - 127.5) < 2) | (np.abs(cols - 127.5) < 2)
    image[heavy] = 1.0                              # white lines at u = 0.5 and v = 0.5
    # A white block in the cell at the origin (u, v in [0, 1/8]: bottom left of the image)
    # and a small one in the cell to its right, so mirrored copies read mirrored.
    image[(rows >= 256 - 26) & (rows < 256 - 8) & (cols >= 8) & (cols < 26)] = 1.0
    image[(rows >= 256 - 20) & (rows < 256 - 12) & (cols >= 40) & (cols < 48)] = 1.0
    return image


def matcap(size=256):
    """A lit sphere seen head on: pixel (x right, y UP, z toward the viewer) is the unit
    normal the renderer looks up there (v = 0.5 + 0.5 n_y, image up = +y). Texels outside
    the disc take the rim's colour so bilinear filtering at the silhouette stays clean."""
    c = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    x, y = np.meshgrid(c, -c)                       # row 0 on top: y = +1 there
    r = np.sqrt(x * x + y * y)
    outside = r > 0.995
    x = np.where(outside, x / r * 0.995, x)
    y = np.where(outside, y / r * 0.995, y)
    z = np.sqrt(np.clip(1.0 - x * x - y * y, 0.0, None))
    n = np.stack([x, y, z], axis=-1)

    def unit(vector):
        vector = np.asarray(vector, float)
        return vector / np.linalg.norm(vector)

    view = np.array([0.0, 0.0, 1.0])
    key = unit([-0.55, 0.65, 0.55])                 # warm key, upper left front
    fill = unit([0.7, -0.3, 0.4])                   # faint cool fill, lower right
    base = np.array([0.55, 0.42, 0.36])             # clay
    ndk = np.clip(n @ key, 0.0, None)[..., None]
    ndf = np.clip(n @ fill, 0.0, None)[..., None]
    colour = 0.06 + base * (0.10 + 1.05 * ndk * np.array([1.0, 0.86, 0.68]))
    colour += base * 0.25 * ndf * np.array([0.55, 0.65, 0.9])
    reflect = 2.0 * (n @ key)[..., None] * n - key
    highlight = np.clip(reflect @ view, 0.0, None) ** 40
    colour += 0.75 * highlight[..., None] * np.array([1.0, 0.93, 0.8])
    rim = (1.0 - np.clip(n @ view, 0.0, 1.0)) ** 3
    colour += 0.85 * rim[..., None] * np.array([0.30, 0.55, 1.0])
    return np.clip(colour, 0.0, 1.0)


def main():
    save("checker.png", checker(256, 256, 32, (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)))
    save("checker_npot.png", checker(200, 120, 20, (0.12, 0.22, 0.45), (0.95, 0.78, 0.35)))
    distance, brick = brick_layout()
    height = brick_height(distance)
    save("bricks.png", bricks_colour(distance, brick))
    save("bricks_height.png", height)
    save("bricks_normal.png", normal_map(height, depth=4.0))
    save("gradient.png", gradient())
    save("specular.png", specular())
    save("grid_uv.png", grid_uv())
    save("matcap.png", matcap())
    save("1x1.png", np.array([[[0.9, 0.55, 0.2]]]))


if __name__ == "__main__":
    main()
