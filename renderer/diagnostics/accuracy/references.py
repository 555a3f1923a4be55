"""Analytic references: exact pixel coverage of polygons, the unlit plane's exact image,
and the closed-form image of a Lambertian sphere under an orthographic camera.
"""
import numpy as np

from ... import transforms, variants


# ------------------------------------------------------------------ analytic references


def clip_polygon(poly, x0, y0, x1, y1):
    """Sutherland-Hodgman: the convex-or-not polygon (N, 2) clipped to a rectangle."""
    pts = [tuple(p) for p in poly]
    for axis, bound, keep_low in ((0, x0, False), (0, x1, True), (1, y0, False),
                                  (1, y1, True)):
        if not pts:
            break

        def inside(p):
            return p[axis] <= bound if keep_low else p[axis] >= bound

        out = []
        for k in range(len(pts)):
            cur, prev = pts[k], pts[k - 1]
            cin, pin = inside(cur), inside(prev)
            if cin != pin:
                t = (bound - prev[axis]) / (cur[axis] - prev[axis])
                out.append((prev[0] + t * (cur[0] - prev[0]), prev[1] + t * (cur[1] - prev[1])))
            if cin:
                out.append(cur)
        pts = out
    return np.array(pts, dtype=np.float64).reshape(-1, 2)


def polygon_area(poly):
    """Signed area (shoelace) of a polygon (N, 2): positive counter-clockwise in x-right,
    y-up axes."""
    if len(poly) < 3:
        return 0.0
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def convex_hull(points):
    """Counter-clockwise convex hull (Andrew's monotone chain) of (N, 2) points."""
    pts = sorted(set(map(tuple, np.asarray(points, dtype=np.float64))))
    if len(pts) <= 2:
        return np.array(pts).reshape(-1, 2)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def pixel_coverage(poly, width, height):
    """Exact fraction of each pixel square [i, i+1] x [j, j+1] inside the convex polygon
    ``poly`` (N, 2) in pixel units: (height, width) float64.

    Pixels whose four corners are all inside are 1; pixels separated from the polygon by
    one of its edges or by its bounding box are 0; the rest (the boundary) are clipped
    with Sutherland-Hodgman and measured.
    """
    cov = np.zeros((height, width))
    poly = np.asarray(poly, dtype=np.float64)
    if len(poly) < 3 or abs(polygon_area(poly)) == 0.0:
        return cov
    if polygon_area(poly) < 0:
        poly = poly[::-1]
    lo = np.maximum(np.floor(poly.min(axis=0)).astype(int), 0)
    hi = np.minimum(np.ceil(poly.max(axis=0)).astype(int), [width, height])
    if hi[0] <= lo[0] or hi[1] <= lo[1]:
        return cov
    ii, jj = np.meshgrid(np.arange(lo[0], hi[0]), np.arange(lo[1], hi[1]))
    corners = [(ii, jj), (ii + 1, jj), (ii, jj + 1), (ii + 1, jj + 1)]
    all_in = np.ones(ii.shape, bool)
    outside = np.zeros(ii.shape, bool)
    for k in range(len(poly)):
        a, b = poly[k], poly[(k + 1) % len(poly)]
        sides = [(b[0] - a[0]) * (cy - a[1]) - (b[1] - a[1]) * (cx - a[0]) for cx, cy in corners]
        all_in &= np.all([s >= 0 for s in sides], axis=0)
        outside |= np.all([s <= 0 for s in sides], axis=0)
    block = np.where(all_in, 1.0, 0.0)
    for j, i in zip(*np.nonzero(~all_in & ~outside)):
        x, y = ii[j, i], jj[j, i]
        block[j, i] = abs(polygon_area(clip_polygon(poly, x, y, x + 1, y + 1)))
    cov[lo[1]:hi[1], lo[0]:hi[0]] = block
    return cov


def _screen(scene, points):
    """World points (N, 3) to pixel coordinates (N, 2) and clip w (N,), as the pipeline."""
    cam = scene.camera
    width, height = scene.image.width, scene.image.height
    view = transforms.look_at(cam.eye, cam.target, cam.up)
    proj = transforms.projection_matrix(cam, width / height)
    h = np.c_[points, np.ones(len(points))] @ (proj @ view).T
    w = h[:, 3]
    x = (h[:, 0] / w + 1.0) * 0.5 * width
    y = (1.0 - h[:, 1] / w) * 0.5 * height
    return np.c_[x, y], w, h[:, 2] / w


def _world(obj):
    t = obj.transform
    model = transforms.model_matrix(t.translate, t.rotate, t.scale)
    p = np.asarray(obj.mesh.positions, dtype=np.float64)
    return (np.c_[p, np.ones(len(p))] @ model.T)[:, :3], model


def _has_maps(material):
    return any(getattr(material, k, None) is not None
               for k in ("texture", "specular_map", "normal_map", "bump_map", "matcap"))


def _analytic_plane(scene):
    """Coverage image of one unlit, untextured plane, or None when the scene is not one."""
    if len(scene.objects) != 1:
        return None
    obj = scene.objects[0]
    (mode, colour), = variants.effective_modes(scene)
    if obj.primitive is None or obj.primitive[0] != "plane" or mode != "unlit" \
            or _has_maps(obj.material):
        return None
    colour = obj.material.diffuse if colour is None else colour
    world, _ = _world(obj)
    xy, w, z = _screen(scene, world)
    if np.any(w <= 0) or np.any(np.abs(z) > 1):
        return None   # partly behind the camera or clipped by near/far: not handled
    # Facing: the first face's winding on screen (y down: clockwise on screen is CCW in NDC).
    f = obj.mesh.faces[0]
    front = polygon_area(xy[f] * [1, -1]) > 0
    if obj.inside_out:
        front = not front
    cull = scene.render.cull
    hull = convex_hull(xy)
    if (cull == "back" and not front) or (cull == "front" and front):
        hull = hull[:0]
    cov = pixel_coverage(hull, scene.image.width, scene.image.height)[..., None]
    bg = np.asarray(scene.image.background, dtype=np.float64)
    return bg * (1.0 - cov) + np.asarray(colour, dtype=np.float64) * cov, "analytic: plane coverage"


def sphere_image(scene, subsamples=1):
    """Closed-form image (H, W, 3) float64 of a Lambertian sphere scene, averaged over
    ``subsamples`` x ``subsamples`` ordered points per pixel (1: the pixel centres), each
    point clamped to [0, 1] as the renderer clamps samples; None when the scene is not
    one diffuse sphere under an orthographic camera with ambient and one directional
    light (no point lights, no specular, no maps, uniform scale)."""
    if len(scene.objects) != 1 or scene.camera.projection != "orthographic":
        return None
    obj = scene.objects[0]
    m = obj.material
    kinds = [light.type for light in scene.lights]
    scale = np.asarray(obj.transform.scale, dtype=np.float64)
    if (obj.primitive is None or obj.primitive[0] != "sphere" or obj.inside_out
            or m.shading not in ("phong", "gouraud", "phong_map") or _has_maps(m)
            or np.max(m.specular) > 0 or kinds.count("directional") != 1
            or "point" in kinds or not np.allclose(np.abs(scale), abs(scale[0]))):
        return None
    ambient = sum((l.color for l in scene.lights if l.type == "ambient"), np.zeros(3))
    light = next(l for l in scene.lights if l.type == "directional")
    L = -np.asarray(light.direction, dtype=np.float64)
    L /= np.linalg.norm(L)
    centre = np.asarray(obj.transform.translate, dtype=np.float64)
    radius = obj.primitive[1]["radius"] * abs(scale[0])
    cam = scene.camera
    width, height = scene.image.width, scene.image.height
    view = transforms.look_at(cam.eye, cam.target, cam.up)
    proj = transforms.projection_matrix(cam, width / height)
    inv = np.linalg.inv(proj @ view)
    s = int(subsamples)
    xs = (np.arange(width * s) + 0.5) / (width * s) * 2.0 - 1.0
    ys = 1.0 - (np.arange(height * s) + 0.5) / (height * s) * 2.0
    X, Y = np.meshgrid(xs, ys)

    def unproject(zndc):
        p = np.stack([X, Y, np.full_like(X, zndc), np.ones_like(X)], -1) @ inv.T
        return p[..., :3] / p[..., 3:]

    o = unproject(-1.0)
    d = unproject(1.0) - o
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    oc = o - centre
    b = np.sum(oc * d, -1)
    disc = b * b - (np.sum(oc * oc, -1) - radius * radius)
    hit = disc >= 0
    t = -b - np.sqrt(np.where(hit, disc, 0.0))
    n = (o + t[..., None] * d - centre) / radius
    ndl = np.maximum(n @ L, 0.0)
    lit = ambient * m.ambient + light.color * m.diffuse * ndl[..., None]
    bg = np.asarray(scene.image.background, dtype=np.float64)
    img = np.clip(np.where(hit[..., None], lit, bg), 0.0, 1.0)
    return img.reshape(height, s, width, s, 3).mean(axis=(1, 3))
