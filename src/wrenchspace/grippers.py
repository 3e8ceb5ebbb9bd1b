"""Grippers. :class:`ParallelJawGripper`: two jaws with rectangular compliant pads.

Each jaw carries a pad of ``pad_width x pad_height`` whose compliant layer of thickness
``pad_thickness`` is a Winkler (mattress) foundation: a point of the pad pressed in by
``delta`` pushes back with the pressure ``p = E delta / t`` (``E`` the layer's elastic
modulus, ``t`` its thickness; ``k = E / t`` is the stiffness per area). The pads can be
pressed in by at most ``max_depth``; the jaws open to ``max_opening`` and close with at most
``max_force`` (6DFC paper, sec. IV-A: ``0 <= f_C <= f_C,max``).

The default, :data:`YUMI`, is modelled on the ABB YuMi (IRB 14000) smart gripper used for
the 6DFC and REACH datasets. Its force and stroke are ABB's published figures (product
specification "IRB 14000 gripper": gripping force up to 20 N, stroke 0-50 mm, i.e. 25 mm per
finger); the pad numbers are this project's assumptions for a typical silicone fingertip
(about 30 Shore A, Young's modulus about 1 MPa, a 3 mm layer on a 20 mm x 20 mm finger face),
not ABB figures. Give your own with a gripper JSON file (:func:`read_gripper`)::

    {"name": "my-gripper", "pad_width": 0.02, "pad_height": 0.02,
     "pad_thickness": 0.003, "modulus": 1.0e6, "max_depth": 0.0015,
     "max_opening": 0.05, "max_force": 20.0, "finger_thickness": 0.008,
     "finger_length": 0.03, "palm_depth": 0.03, "finger_tip": 0.0,
     "palm_distance": null, "palm_width": null}

``"stiffness"`` (Pa/m) may replace ``"modulus"``; lengths are metres, forces newtons.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _validate
from .errors import InvalidInputError

__all__ = [
    "BELLOWS_20MM",
    "YUMI",
    "Hand",
    "ParallelJawGripper",
    "SuctionCup",
    "TactilePad",
    "three_finger_hand",
]


@dataclass(frozen=True)
class ParallelJawGripper:
    """A parallel-jaw gripper with compliant pads (units SI).

    Attributes:
        pad_width: pad size across the jaw (perpendicular to the closing axis and the
            approach), metres.
        pad_height: pad size along the approach direction, metres.
        pad_thickness: thickness ``t`` of the compliant layer, metres.
        modulus: elastic modulus ``E`` of the layer, pascals.
        max_depth: largest pad deformation depth, metres (``<= pad_thickness``).
        max_opening: largest distance between the pads, metres.
        max_force: largest closing force ``f_C,max``, newtons.
        finger_thickness: thickness of each jaw behind its pad (along the closing axis),
            metres; with the pad, the jaw's body for collision checks.
        finger_length: how far each finger reaches back from its pad's lower edge (against
            the approach direction), metres.
        palm_depth: depth of the palm behind the fingers, metres.
        finger_tip: how far each finger reaches beyond its pad's upper edge (towards the
            object), metres.
        palm_distance: distance from the pads' centres back to the palm's face (against
            the approach), metres; ``None``: where the fingers end,
            ``pad_height / 2 + finger_length``.
        palm_width: the palm's size across the jaws (along ``approach x axis``), metres;
            ``None``: the pads' width.
        name: a label.

    For collision checks (:mod:`wrenchspace.sampling`, :mod:`wrenchspace.closing`) the
    gripper is five boxes in the grasp frame (x: closing axis, z: approach,
    :meth:`boxes`): each pad spans ``|x| in [opening/2, opening/2 + pad_thickness]``,
    ``|y| <= pad_width/2``, ``|z| <= pad_height/2``; the finger it is mounted on lies
    behind it, ``finger_thickness`` thick, and reaches from the pad's upper edge to
    ``finger_length`` below its lower edge; the palm joins the fingers there,
    ``palm_depth`` deep.
    """

    pad_width: float = 0.02
    pad_height: float = 0.02
    pad_thickness: float = 0.003
    modulus: float = 1.0e6
    max_depth: float = 0.0015
    max_opening: float = 0.05
    max_force: float = 20.0
    finger_thickness: float = 0.008
    finger_length: float = 0.03
    palm_depth: float = 0.03
    finger_tip: float = 0.0
    palm_distance: float | None = None
    palm_width: float | None = None
    name: str = "yumi"

    def __post_init__(self) -> None:
        for f in (
            "pad_width",
            "pad_height",
            "pad_thickness",
            "modulus",
            "max_depth",
            "max_opening",
            "finger_thickness",
            "finger_length",
            "palm_depth",
        ):
            object.__setattr__(
                self, f, _validate.real(f, getattr(self, f), minimum=0, strict=True)
            )
        object.__setattr__(self, "max_force", _validate.force("max_force", self.max_force))
        object.__setattr__(
            self, "finger_tip", _validate.real("finger_tip", self.finger_tip, minimum=0)
        )
        if self.palm_width is not None:
            object.__setattr__(
                self,
                "palm_width",
                _validate.real("palm_width", self.palm_width, minimum=0, strict=True),
            )
        if self.palm_distance is not None:
            d = _validate.real("palm_distance", self.palm_distance, minimum=0, strict=True)
            if d < 0.5 * self.pad_height + self.finger_length * (1 - 1e-12):
                raise InvalidInputError(
                    f"palm_distance: must be >= pad_height / 2 + finger_length "
                    f"({0.5 * self.pad_height + self.finger_length:g} m: the fingers end "
                    f"there), got {self.palm_distance!r}"
                )
            object.__setattr__(self, "palm_distance", d)
        if self.max_depth > self.pad_thickness:
            raise InvalidInputError(
                f"max_depth: must be <= pad_thickness ({self.pad_thickness:g} m), "
                f"got {self.max_depth!r}"
            )

    def named_boxes(self, opening: float | None = None) -> dict[str, tuple[NDArray, NDArray]]:
        """The gripper's boxes in the grasp frame at ``opening`` (default ``max_opening``),
        each ``(low, high)`` corners: ``pad0``, ``pad1``; ``finger0``, ``finger1``, the
        fingers the pads are mounted on (``finger_thickness`` behind each pad, from
        ``finger_length`` below the pad's lower edge to ``finger_tip`` beyond its upper
        edge); and the ``palm`` that joins them, ``palm_distance`` behind the pads'
        centres."""
        o = 0.5 * (self.max_opening if opening is None else opening)
        t, f = self.pad_thickness, self.finger_thickness
        w, h = 0.5 * self.pad_width, 0.5 * self.pad_height
        low, top = -h - self.finger_length, h + self.finger_tip
        palm = self.palm_face
        pw = 0.5 * (self.pad_width if self.palm_width is None else self.palm_width)
        return {
            "pad0": (np.array([-o - t, -w, -h]), np.array([-o, w, h])),
            "pad1": (np.array([o, -w, -h]), np.array([o + t, w, h])),
            "finger0": (np.array([-o - t - f, -w, low]), np.array([-o - t, w, top])),
            "finger1": (np.array([o + t, -w, low]), np.array([o + t + f, w, top])),
            "palm": (
                np.array([-o - t - f, -pw, -palm - self.palm_depth]),
                np.array([o + t + f, pw, -palm]),
            ),
        }

    def boxes(self, opening: float | None = None) -> list[tuple[NDArray, NDArray]]:
        """The boxes of :meth:`named_boxes`, as a list."""
        return list(self.named_boxes(opening).values())

    @property
    def palm_face(self) -> float:
        """Distance from the pads' centres back to the palm's face, metres."""
        if self.palm_distance is None:
            return 0.5 * self.pad_height + self.finger_length
        return self.palm_distance

    @property
    def jaw_thickness(self) -> float:
        """Thickness of a jaw's body behind its pad face (pad and finger), metres."""
        return self.pad_thickness + self.finger_thickness

    def opening_for(self, grasp: Any) -> float:
        """The opening the jaws start from for ``grasp`` (its own, or ``max_opening``)."""
        opening = getattr(grasp, "opening", None)
        if opening is None:
            return self.max_opening
        if opening > self.max_opening * (1.0 + 1e-12):
            raise InvalidInputError(
                f"opening: must be <= the gripper's max_opening ({self.max_opening:g} m), "
                f"got {opening!r}"
            )
        return float(opening)

    @property
    def stiffness(self) -> float:
        """Stiffness per pad area ``k = E / t``, Pa/m."""
        return self.modulus / self.pad_thickness

    def to_dict(self) -> dict[str, Any]:
        """The parameters as a JSON-ready dict (the gripper file format)."""
        return asdict(self)


#: The default gripper (see the module docstring for the numbers' sources).
YUMI = ParallelJawGripper()


#: The most perimeter vertices of a cup's spring model (the Dex-Net 3.0 model uses 8, the
#: default 16): each adds a ray fan and springs; 10^7 allocated 1.56 GiB and died.
CUP_VERTICES_MAX = 256


@dataclass(frozen=True)
class SuctionCup:
    """A compliant suction cup (Dex-Net 3.0 supplement, sec. III and IV-B; SI units).

    Attributes:
        radius: radius ``r`` of the contact ring, metres.
        height: height ``h`` of the cup's virtual cone (apex above the ring), metres.
        vertices: number ``n`` of perimeter vertices of the spring model.
        perimeter_stiffness: stiffness of the perimeter springs (each perimeter vertex to
            the next), N/m (for spring energies).
        flexion_stiffness: stiffness of the flexion springs (each perimeter vertex to the
            one after the next, which resist the ring's bending), N/m.
        cone_stiffness: stiffness of the cone springs (the apex to each perimeter vertex),
            N/m.
        vacuum: vacuum force ``V``, newtons (pressure difference times the ring's area).
        kappa: material constant ``kappa`` of the elastic restoring torque, newtons:
            ``||tau_e|| <= pi r kappa``.
        max_stretch: largest relative change of a spring's length for a seal (10 %).
        max_force: largest pushing force of the arm along the approach, newtons.
        name: a label.

    The default, :data:`BELLOWS_20MM`, is modelled on a common 20 mm single-bellows cup:
    ring radius 10 mm and a 60 kPa (-0.6 bar) venturi vacuum, so ``V = 60 kPa * pi r^2 =
    18.8 N`` (typical catalogue values for such cups). ``h``, ``kappa`` and the spring
    stiffnesses are this project's assumptions, not manufacturer figures; the 10 % stretch
    limit is the supplement's. A cup file is JSON with these fields.
    """

    radius: float = 0.01
    height: float = 0.01
    vertices: int = 16
    perimeter_stiffness: float = 1000.0
    flexion_stiffness: float = 1000.0
    cone_stiffness: float = 1000.0
    vacuum: float = 18.85
    kappa: float = 1.0
    max_stretch: float = 0.1
    max_force: float = 50.0
    name: str = "bellows-20mm"

    def __post_init__(self) -> None:
        for f in (
            "radius",
            "height",
            "perimeter_stiffness",
            "flexion_stiffness",
            "cone_stiffness",
            "vacuum",
            "kappa",
            "max_stretch",
            "max_force",
        ):
            object.__setattr__(
                self, f, _validate.real(f, getattr(self, f), minimum=0, strict=True)
            )
        object.__setattr__(
            self,
            "vertices",
            _validate.integer("vertices", self.vertices, minimum=3, maximum=CUP_VERTICES_MAX),
        )

    def to_dict(self) -> dict[str, Any]:
        """The parameters as a JSON-ready dict (the cup file format)."""
        return asdict(self)


#: The default suction cup (see :class:`SuctionCup` for the numbers' sources).
BELLOWS_20MM = SuctionCup()


@dataclass(frozen=True, eq=False)
class TactilePad:
    """A tactile pad: a ``rows x cols`` grid of taxels with centre spacing ``pitch``.

    In the pad frame the grid is centred on the origin, columns along x, rows along y, and
    the sensing surface faces +z (towards the object). A curved pad (``radius > 0``) bends
    about the pad's y axis with that radius (the surface stays tangent to the plane at the
    origin; its centre of curvature lies at ``-radius`` along z).

    Attributes:
        name: a label.
        rows, cols: taxel counts.
        pitch: ``(along x, along y)`` centre spacing, metres.
        radius: curvature radius, metres; 0 for a flat pad.
    """

    name: str
    rows: int
    cols: int
    pitch: tuple[float, float] = (0.0034, 0.0034)
    radius: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "rows", _validate.integer("rows", self.rows, minimum=1))
        object.__setattr__(self, "cols", _validate.integer("cols", self.cols, minimum=1))
        p = _validate.vector("pitch", self.pitch, 2)
        if not np.all(p > 0):
            raise InvalidInputError(f"pitch: must be > 0, got {p.tolist()}")
        object.__setattr__(self, "pitch", (float(p[0]), float(p[1])))
        object.__setattr__(self, "radius", _validate.real("radius", self.radius, minimum=0))

    def local_taxels(self) -> tuple[NDArray, NDArray]:
        """``(rows * cols, 3)`` taxel centres and outward unit normals in the pad frame,
        row-major (row ``i``, column ``j`` at index ``i * cols + j``); computed once."""
        cached = self.__dict__.get("_taxels")
        if cached is not None:
            return cached
        out = self._make_taxels()
        object.__setattr__(self, "_taxels", out)
        return out

    def _make_taxels(self) -> tuple[NDArray, NDArray]:
        x = (np.arange(self.cols) - 0.5 * (self.cols - 1)) * self.pitch[0]
        y = (np.arange(self.rows) - 0.5 * (self.rows - 1)) * self.pitch[1]
        gx, gy = np.meshgrid(x, y)
        X, Y = gx.ravel(), gy.ravel()
        if self.radius > 0:
            phi = X / self.radius  # arc length -> angle about y
            P = np.column_stack([self.radius * np.sin(phi), Y, self.radius * (np.cos(phi) - 1.0)])
            N = np.column_stack([np.sin(phi), np.zeros_like(phi), np.cos(phi)])
        else:
            P = np.column_stack([X, Y, np.zeros_like(X)])
            N = np.tile([0.0, 0.0, 1.0], (len(X), 1))
        return P, N


@dataclass(frozen=True, eq=False)
class Hand:
    """A multi-finger hand with tactile pads.

    Attributes:
        name: a label.
        pads: the pads (their poses come with each snapshot, from the hand's kinematics).
        torque_limits: pad name -> the torque limit of the joint that drives it, N m (a
            snapshot gives the full ``tau_bar`` per contact; this is the documented default).
    """

    name: str
    pads: tuple[TactilePad, ...]
    torque_limits: dict[str, float]

    def pad(self, name: str) -> TactilePad:
        """The pad called ``name``."""
        for p in self.pads:
            if p.name == name:
                return p
        raise InvalidInputError(
            f"pad: no pad {name!r}; pads: {', '.join(p.name for p in self.pads)}"
        )


def three_finger_hand() -> Hand:
    """The default hand, modelled on the three-finger hand of Krug et al. 2016 (a Schunk
    SDH-2 with Weiss tactile sensors): per finger a proximal pad of 6 x 14 and a distal pad
    of 6 x 13 taxels at 3.4 mm pitch; the distal pads are curved (radius 60 mm, our
    assumption). Joint torque limits in the paper: 1.6 N m proximal, 1.1 N m distal."""
    pads, limits = [], {}
    for f in (1, 2, 3):
        pads.append(TactilePad(f"finger{f}_proximal", 14, 6))
        pads.append(TactilePad(f"finger{f}_distal", 13, 6, radius=0.06))
        limits[f"finger{f}_proximal"], limits[f"finger{f}_distal"] = 1.6, 1.1
    return Hand("three-finger", tuple(pads), limits)
