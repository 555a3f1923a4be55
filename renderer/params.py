"""``Param``: one typed parameter of a primitive or a procedural texture.

Both registries (``renderer.meshes.PRIMITIVES`` and ``renderer.procedural.PATTERNS``)
describe their parameters with this one class, so the scene loader checks them with one
function (``renderer.scene.nodes._parameter``) and the documentation test lists them the
same way. Like ``renderer.kinds`` this module imports nothing heavy.
"""
from __future__ import annotations

from dataclasses import dataclass

from .kinds import PARAM_KINDS


@dataclass(frozen=True)
class Param:
    """One typed parameter.

    Attributes
    ----------
    default : float, int, tuple of 3 floats, or tuple of (t, (r, g, b)) stops
    kind : str
        One of ``renderer.kinds.PARAM_KINDS``: ``"float"``, ``"int"``, ``"vec3"``,
        ``"colour"`` (3 numbers >= 0) or ``"colourmap"`` (2 to 8 stops [t, [r, g, b]],
        t ascending in [0, 1]).
    min, max : float or None
        Bounds (vec3: of every component); None for no bound.
    exclusive : bool
        The bounds are strict (> min, < max); inclusive otherwise.
    unit : bool
        vec3 only: a direction, non-zero (normalised by ``renderer.procedural.pack``).
    slot : int or None
        Procedural textures only: where ``renderer.procedural.pack`` writes it (float and
        int at ``slot``, vec3 at ``slot`` to ``slot + 2``; a colour is the stop whose t
        is at ``slot``, its colour after it; a colour map at ``SLOT_STOP_COUNT``).
    doc : str
        One line for the documentation.
    """

    default: object
    kind: str
    min: float | None = None
    max: float | None = None
    exclusive: bool = False
    unit: bool = False
    slot: int | None = None
    doc: str = ""

    def __post_init__(self):
        if self.kind not in PARAM_KINDS:
            raise ValueError(f"parameter kind {self.kind!r} is not one of {', '.join(PARAM_KINDS)}")
