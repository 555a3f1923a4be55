"""Stability cases: coverage of random triangles against the top-left reference."""
import numpy as np

from .references import _pixels, _result, drawn_alone, reference_cover


# ----------------------------------------------------------------------------- coverage

COVERAGE_SIZE = (64, 48)
#: Coverage triangles have coordinates on this grid, so the float64 reference is exact.
GRID = 1.0 / 256.0


def coverage_check(tri, width=COVERAGE_SIZE[0], height=COVERAGE_SIZE[1]):
    """(drawn, reference): the pixels the kernel draws for ``tri`` alone and the pixel
    centres inside it under the top-left rule (float64 reference; ``tri`` on GRID)."""
    tri = np.asarray(tri, dtype=np.float64)
    drawn = next(drawn_alone(tri, [[0, 1, 2]], width, height))
    return drawn, reference_cover(tri, width, height)


def random_triangle(rng, width=COVERAGE_SIZE[0], height=COVERAGE_SIZE[1]):
    """A random triangle on GRID: vertices anywhere from 16 pixels outside the image,
    some on pixel centres or pixel corners, some sharing an x or a y (axis-aligned and
    flat edges), sizes from a pixel to larger than the image."""
    scale = rng.choice([1.5, 6.0, 25.0, 90.0])
    c = rng.uniform([-8, -8], [width + 8, height + 8])
    pts = c + rng.uniform(-scale, scale, (3, 2))
    pts = np.round(pts / GRID) * GRID
    for k in range(3):
        r = rng.random()
        if r < 0.25:
            pts[k] = np.floor(pts[k]) + 0.5      # on a pixel centre
        elif r < 0.35:
            pts[k] = np.round(pts[k])            # on a pixel corner
    r = rng.random()
    if r < 0.2:
        pts[1, 1] = pts[0, 1]                    # a flat edge
    elif r < 0.3:
        pts[1, 0] = pts[0, 0]                    # a vertical edge
    return np.clip(pts, -16.0, width + 16.0)


def coverage_random(n=400, seed=7):
    """A fixed-seed sample of random triangles (the tests add hypothesis)."""
    width, height = COVERAGE_SIZE
    rng = np.random.default_rng(seed)
    wrong = pixels = 0
    details = []
    for k in range(n):
        tri = random_triangle(rng)
        drawn, ref = coverage_check(tri)
        pixels += int(ref.sum())
        bad = int((drawn != ref).sum())
        wrong += bad
        if bad and len(details) < 6:
            details.append(f"triangle {tri.tolist()}: drawn != reference at "
                           f"{_pixels(drawn != ref)}")
    figure = f"{wrong} pixels differ; {n} triangles, {pixels} pixels"
    return _result("coverage, random triangles",
                   "drawn = top-left reference (float64 edge functions)", figure,
                   wrong == 0, details)
