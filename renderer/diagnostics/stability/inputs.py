"""Stability cases: input errors (a zero or scaled light direction, NaN and inf in
mesh vertices) refused with one clear line.
"""
import numpy as np

from ... import shading
from ...errors import MeshError, SceneError
from ...scene import scene_from_dict
from .references import _nonfinite_count, _result, _scene, _tempdir, render_buffers


# ----------------------------------------------------------------------------- input errors


def _cli(*args):
    """Run the ``scanline`` command line as a user does, in a process of its own:
    (exit code, lines of standard output and error). A process rather than an import,
    so that diagnostics never import the command line that imports them."""
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "renderer.cli.main", *map(str, args)],
                          stdin=subprocess.DEVNULL, capture_output=True, text=True,
                          timeout=300)
    return done.returncode, (done.stdout + done.stderr).strip().splitlines()


def _one_line_error(code, lines, *fragments):
    return (code == 2 and len(lines) == 1 and lines[0].startswith("error: ")
            and all(f in lines[0] for f in fragments))


def _scene_yaml(path, data):
    import yaml

    path.write_text(yaml.safe_dump(data, sort_keys=False))


def light_direction_zero():
    """A directional light with direction [0, 0, 0] is a scene error: one line naming
    the file and key, exit 2, from ``scanline render`` and ``scanline validate``, and a
    SceneError from the loader."""
    details = []
    ok = True
    shown = ""
    with _tempdir() as tmp:
        data = {"image": {"width": 16, "height": 12},
                "lights": [{"type": "directional", "direction": [0, 0, 0]}],
                "objects": [{"primitive": {"type": "sphere"}}]}
        path = tmp / "zero_light.yaml"
        _scene_yaml(path, data)
        for args in (("render", path, "-o", tmp / "out.png"), ("validate", path)):
            code, lines = _cli(*args)
            text = " | ".join(lines).replace(str(tmp) + "/", "")
            if not _one_line_error(code, lines, "zero_light.yaml", "lights[0].direction",
                                   "non-zero"):
                ok = False
                details.append(f"scanline {args[0]}: exit {code}, output {text!r}")
            shown = text
        if (tmp / "out.png").exists():
            ok = False
            details.append("an image was written")
        try:
            scene_from_dict(data, source="zero_light.yaml")
            ok = False
            details.append("scene_from_dict accepted the zero direction")
        except SceneError as err:
            if "lights[0].direction" not in str(err):
                ok = False
                details.append(f"SceneError does not name the key: {err}")
    return _result("zero light direction", "scene error: one line, exit 2",
                   f"exit 2: {shown}" if ok else "not a one-line exit-2 error", ok, details)


def light_direction_scale():
    """Directional lights whose direction is tiny (1e-200) or huge (1e200) but not zero:
    either a scene error, or the same light as the unit direction (the contract
    normalises it): finite colours and the same image."""
    base = {"image": {"width": 48, "height": 40},
            "camera": {"eye": [0, 0, 4], "target": [0, 0, 0]},
            "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
                       {"type": "directional", "direction": [1.0, -2.0, -1.0]}],
            "objects": [{"primitive": {"type": "sphere"},
                         "material": {"shading": "phong", "specular": 0.5}}]}
    ref, _ = render_buffers(_scene(base, "light_scale"))
    details = []
    bad = 0
    for k in (1e-200, 1e-170, 1e170, 1e200):
        data = dict(base, lights=[base["lights"][0],
                                  {"type": "directional", "direction": [k, -2 * k, -k]}])
        try:
            scene = _scene(data, "light_scale")
        except SceneError:
            continue                        # refusing it is allowed
        with np.errstate(all="ignore"):
            colour, _ = render_buffers(scene)
        nan = _nonfinite_count(colour)
        finite = np.isfinite(colour)
        err = float(np.abs(colour - ref)[finite].max()) if finite.any() else 0.0
        if nan or not err <= 1e-6:
            bad += 1
            with np.errstate(all="ignore"):
                packed = shading.light_tables(scene.lights)[1][0, :3].tolist()
            details.append(f"direction {k:g} * [1, -2, -1]: {nan} of {colour.size} values "
                           f"NaN, finite ones off by up to {err:.3g} from the unit "
                           f"direction's image (packed L = {packed})")
    figure = f"{bad} of 4 scales wrong"
    return _result("light direction 1e-200 .. 1e200", "finite, = unit direction (or error)",
                   figure, bad == 0, details)


#: OBJ files with a non-finite value: (file text, expected message after the file name).
NONFINITE_OBJ = {
    "nan_vertex.obj": ("v 0 0 0\nv nan 1 0\nv 1 0 0\nf 1 2 3\n", "line 2: vertex 2 is not finite"),
    "inf_vertex.obj": ("# a comment\n\nv 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n",
                       "line 5: vertex 3 is not finite"),
    "neg_inf_vertex.obj": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv -inf 0 0\nf 1 2 3\nf 2 3 4\n",
                           "line 4: vertex 4 is not finite"),
    "overflow_vertex.obj": ("v 0 0 0\nv 1e400 0 0\nv 0 1 0\nf 1 2 3\n",
                            "line 2: vertex 2 is not finite"),
    "nan_normal.obj": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn NaN 0 1\nf 1//1 2//2 3//1\n",
                       "line 5: normal 2 is not finite"),
}


def nonfinite_vertices():
    """OBJ files with NaN or inf coordinates: a MeshError naming the file, line and
    vertex; through a scene, a SceneError naming the object's mesh key too; through
    ``scanline render``, that one line and exit 2."""
    from ...meshes import load_mesh

    bad = 0
    details = []
    with _tempdir() as tmp:
        for name, (text, expected) in NONFINITE_OBJ.items():
            (tmp / name).write_text(text)
            want = f"{name}: {expected}"
            try:
                load_mesh(tmp / name)
                got = "loaded without error"
            except MeshError as err:
                got = str(err)
            data = {"objects": [{"mesh": name}]}
            try:
                scene_from_dict(data, source="nonfinite.yaml", base_dir=tmp)
                scene_got = "loaded without error"
            except SceneError as err:
                scene_got = str(err)
            _scene_yaml(tmp / "nonfinite.yaml", data)
            code, lines = _cli("render", tmp / "nonfinite.yaml", "-o", tmp / "out.png")
            scene_want = f"nonfinite.yaml: objects[0].mesh: {want}"
            ok = (got == want and scene_got == scene_want
                  and _one_line_error(code, lines, scene_want))
            if not ok:
                bad += 1
                shown = " | ".join(lines).replace(str(tmp) + "/", "")
                details.append(f"{name}: load_mesh {got!r}, scene {scene_got!r}, CLI exit "
                               f"{code} {shown!r}; expected {want!r}")
    first, (_, message) = next(iter(NONFINITE_OBJ.items()))
    figure = (f"{len(NONFINITE_OBJ) - bad} of {len(NONFINITE_OBJ)} files right, "
              f"e.g. '{first}: {message}'")
    return _result("NaN / inf in mesh vertices", "error names file, line, vertex; exit 2",
                   figure, bad == 0, details)
