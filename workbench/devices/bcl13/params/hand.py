"""BCL-13 humanoid soft robotic hand parameters (002 §II-A, Fig. 2c, Fig. 3): 13 pneumatic joints.

002 prints **no dimension, mass, pressure or stiffness**; every number below is an ASSUMPTION,
documented per field and in ``urdf/bcl13/README.md`` (sections "Size", "Pneumatic joint model"
and "The 700 g bottle (sizes k)": the derivations of the link lengths, kappa and k).

Joint numbering (002 Fig. 2c, Table I), the order of every 13-tuple below ("B order"): B-1..B-3
thumb CMC, MCP, IP flexion (from L-1..L-3); B-4..B-6 index MCP, PIP, DIP (L-5..L-7); B-7..B-9
middle (L-9..L-11); B-10..B-12 ring (L-13..L-15); B-13 thumb opposition in the palm (L-4). A
per-joint field's entry i is the value of joint B-(i+1) and of the link that joint moves (B-13
moves the short thumb base link in the palm, B-1 the thumb metacarpal, ...).

Pneumatic joint: tau = kappa p - k (theta - rest) - b thetadot, chamber volume V = V0 + kappa
theta (virtual work); the no-load angle is theta = rest + kappa p / k (:func:`equilibrium_angle`)
and kappa = k (upper - rest) / p_op, so theta(operating_pressure) = upper.

This module imports nothing of the workbench but :mod:`workbench.core.quantity` (bottom layer).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from workbench.core.quantity import quantity, relation, validate, vector

__all__ = [
    "FINGER_OF_JOINT",
    "JOINT_COUNT",
    "BCL13Params",
    "equilibrium_angle",
    "joint_labels",
    "pressure_for_angle",
]

JOINT_COUNT = 13
_DEG = math.pi / 180.0

#: Digit (or "palm") and anatomical joint of B-1..B-13, in B order (002 Fig. 2c, Table I).
FINGER_OF_JOINT: tuple[tuple[str, str], ...] = (
    ("thumb", "CMC flexion"),
    ("thumb", "MCP flexion"),
    ("thumb", "IP flexion"),
    ("index", "MCP flexion"),
    ("index", "PIP flexion"),
    ("index", "DIP flexion"),
    ("middle", "MCP flexion"),
    ("middle", "PIP flexion"),
    ("middle", "DIP flexion"),
    ("ring", "MCP flexion"),
    ("ring", "PIP flexion"),
    ("ring", "DIP flexion"),
    ("palm", "thumb opposition"),
)


def joint_labels() -> tuple[str, ...]:
    """The paper's joint labels in B order: ("B-1", ..., "B-13")."""
    return tuple(f"B-{i + 1}" for i in range(JOINT_COUNT))


def _per_joint(
    default: tuple[float, ...],
    *,
    unit: str,
    low: float = -math.inf,
    high: float = math.inf,
    low_open: bool = False,
    high_open: bool = False,
    source: str,
) -> Any:
    """A 13-tuple field in B order (entry i: joint B-(i+1)), every entry on one interval."""
    return vector(
        tuple(default),
        unit=unit,
        length=JOINT_COUNT,
        low=low,
        high=high,
        low_open=low_open,
        high_open=high_open,
        source=source,
    )


def _b(thumb: tuple, finger: tuple, opposition: float) -> tuple[float, ...]:
    """A B-order 13-tuple from the thumb's 3 values, one finger's 3 (index = middle = ring) and
    B-13's."""
    return (*thumb, *finger, *finger, *finger, opposition)


# --- defaults -------------------------------------------------------------------------------
_HL = 0.190  # [m] adult hand length (ASSUMPTION), Buchholz et al. 1992 ratios below
_LENGTHS = (
    0.048,  # thumb metacarpal 0.251 HL = 47.7 mm
    0.037,  # thumb proximal 0.196 HL = 37.2 mm
    0.030,  # thumb distal 0.158 HL = 30.0 mm
    0.046,  # index proximal 0.245 HL = 46.6 mm
    0.027,  # index middle 0.143 HL = 27.2 mm
    0.019,  # index distal 0.097 HL = 18.4 mm (19 mm: the soft tip's cap)
    0.051,  # middle proximal 0.266 HL = 50.5 mm
    0.032,  # middle middle 0.170 HL = 32.3 mm
    0.021,  # middle distal 0.108 HL = 20.5 mm
    0.046,  # ring proximal 0.244 HL = 46.4 mm
    0.031,  # ring middle 0.165 HL = 31.4 mm
    0.020,  # ring distal 0.107 HL = 20.3 mm
    0.020,  # B-13 thumb base arm: opposition axis to the thumb CMC flexion axis (ASSUMPTION)
)
#: [rad] human active flexion ranges (AAOS 1965, as workbench.devices.bcl13.params.hand_kinematics):
#: thumb CMC
#: 50, MCP 60, IP 80 deg; finger MCP 90, PIP 100, DIP 80 deg. B-13: 120 deg about the opposition
#: axis of workbench.devices.bcl13.model (the turn that brings the thumb from beside the palm
#: to the palm normal; the human's 70 deg of palmar abduction, L-4, maps onto it).
_UPPER = _b((50 * _DEG, 60 * _DEG, 80 * _DEG), (90 * _DEG, 100 * _DEG, 80 * _DEG), 120 * _DEG)
#: [N m/rad] joint stiffness from the fist estimate (urdf/bcl13/README.md), rounded up.
_STIFFNESS = _b((0.45, 0.22, 0.04), (0.30, 0.12, 0.03), 0.35)
_MAX_PRESSURE = 150e3  # [Pa] gauge, ASSUMPTION (field max_pressure)
_OPERATING_PRESSURE = 110e3  # [Pa] gauge, ASSUMPTION (field operating_pressure)
_VISCOUS_TIME = 0.05  # [s] b / k of the silicone joints (ASSUMPTION, field damping)


#: The per-joint fields of BCL13Params (13-tuples in B order).
_PER_JOINT_FIELDS = (
    "link_length",
    "link_radius",
    "link_mass",
    "lower",
    "upper",
    "rest_angle",
    "stiffness",
    "damping",
    "torque_per_pressure",
    "dead_volume",
)


@dataclass(frozen=True)
class BCL13Params:
    """Geometry, masses, joints, pneumatics and contact of BCL-13 (SI units, B order)."""

    # --- links (one per joint, B order) ---------------------------------------------------------
    link_length: tuple[float, ...] = _per_joint(
        _LENGTHS,
        unit="m",
        low=0.0,
        high=0.15,
        low_open=True,
        source="ASSUMPTION: human-sized (002 §I, Fig. 3); Buchholz et al. 1992 ratios x HL 190 "
        "mm (urdf/bcl13/README.md, 'Size'); B-13: a 20 mm arm from the opposition axis to the "
        "thumb base",
    )
    link_radius: tuple[float, ...] = _per_joint(
        _b((0.011, 0.0105, 0.010), (0.010, 0.0095, 0.009), 0.010),
        unit="m",
        low=0.0,
        high=0.03,
        low_open=True,
        source="ASSUMPTION: capsule radius of the silicone phalanx; human finger width 18-20 mm, "
        "thumb ~22 mm, soft bellows slightly thicker distally tapering",
    )
    link_mass: tuple[float, ...] = _per_joint(
        _b((0.016, 0.012, 0.008), (0.015, 0.010, 0.006), 0.010),
        unit="kg",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: hollow silicone bellows (~1.1 g/cm^3 walls) around a printed core; "
        "about 60-80 % of a solid silicone capsule of the same size",
    )
    # --- joints ---------------------------------------------------------------------------------
    lower: tuple[float, ...] = _per_joint(
        (0.0,) * JOINT_COUNT,
        unit="rad",
        low=-math.pi / 2,
        high=math.pi / 2,
        source="ASSUMPTION: the unpressurised soft finger is straight (the rest angle) and a "
        "bending chamber only flexes; the human hyperextension (hand_kinematics lower < 0) is "
        "not reachable",
    )
    upper: tuple[float, ...] = _per_joint(
        _UPPER,
        unit="rad",
        low=0.0,
        high=math.pi,
        low_open=True,
        source="002 §II-A ('can reach a human finger's workspace'): human active flexion ranges, "
        "AAOS 1965 (thumb CMC 50, MCP 60, IP 80; finger MCP 90, PIP 100, DIP 80 deg), as "
        "workbench.devices.bcl13.params.hand_kinematics; B-13 120 deg: the opposition turn of "
        "bcl13_model",
    )
    rest_angle: tuple[float, ...] = _per_joint(
        (0.0,) * JOINT_COUNT,
        unit="rad",
        low=-math.pi / 2,
        high=math.pi,
        source="ASSUMPTION: the moulded (unpressurised) finger is straight, the thumb beside "
        "the palm",
    )
    stiffness: tuple[float, ...] = _per_joint(
        _STIFFNESS,
        unit="N m/rad",
        low=0.0,
        low_open=True,
        source="ASSUMPTION sized by the 700 g bottle fist (002 §III-B, Fig. 11h): "
        "urdf/bcl13/README.md",
    )
    damping: tuple[float, ...] = _per_joint(
        tuple(_VISCOUS_TIME * k for k in _STIFFNESS),
        unit="N m s/rad",
        low=0.0,
        source="ASSUMPTION: silicone viscoelasticity, b = k x 50 ms (overdamped against the "
        "finger inertia; the pneumatics set the real response time)",
    )
    torque_per_pressure: tuple[float, ...] = _per_joint(
        tuple(
            k * (hi - rest) / _OPERATING_PRESSURE
            for k, hi, rest in zip(_STIFFNESS, _UPPER, (0.0,) * JOINT_COUNT, strict=True)
        ),
        unit="m^3",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: kappa = k (upper - rest) / operating_pressure, so the unloaded joint "
        "reaches its upper limit at the highest commanded pressure; kappa = dV/dtheta = A r, "
        "e.g. 3 cm^2 of bellows at 14 mm for 4.3e-6 m^3 (index MCP)",
    )
    dead_volume: tuple[float, ...] = _per_joint(
        _b((4.0e-6, 3.0e-6, 2.5e-6), (4.0e-6, 3.0e-6, 2.5e-6), 4.0e-6),
        unit="m^3",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: V0, the volume at theta = 0: 0.5 m of 2 mm bore tube (1.6 mL) plus "
        "the unbent chamber (2.4 / 1.4 / 0.9 mL proximal / middle / distal)",
    )
    max_pressure: float = quantity(
        _MAX_PRESSURE,
        unit="Pa",
        low=0.0,
        high=1e6,
        low_open=True,
        source="ASSUMPTION: the bearable gauge pressure the saturation filter protects "
        "(002 §II-C, Fig. 4); 150 kPa, typical of cast silicone bending chambers (burst ~2x "
        "higher)",
    )
    operating_pressure: float = quantity(
        _OPERATING_PRESSURE,
        unit="Pa",
        low=0.0,
        high=1e6,
        low_open=True,
        source="ASSUMPTION: the highest pressure the loop commands (an unloaded joint is then at "
        "its upper limit), below max_pressure by the pressure loop's overshoot margin "
        "(grippers.bcl13.saturation_limit: 112.9 kPa with the default pneumatics)",
    )
    # --- palm (a box, frame P: see workbench.devices.bcl13.model) -------------------------------
    palm_length: float = quantity(
        0.095,
        unit="m",
        low=0.03,
        high=0.2,
        source="ASSUMPTION: wrist to the finger MCP axes, adult hand (~0.5 HL)",
    )
    palm_width: float = quantity(
        0.072,
        unit="m",
        low=0.03,
        high=0.2,
        source="ASSUMPTION: three 20 mm fingers 23 mm apart + 13 mm rims (no little finger)",
    )
    palm_thickness: float = quantity(
        0.030,
        unit="m",
        low=0.005,
        high=0.1,
        source="ASSUMPTION: human palm ~25-30 mm; houses the 13 tube fittings",
    )
    palm_mass: float = quantity(
        0.200,
        unit="kg",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: printed palm shell, 13 tube fittings and tubes to the wrist",
    )
    finger_spacing: float = quantity(
        0.023,
        unit="m",
        low=0.0,
        high=0.05,
        low_open=True,
        source="ASSUMPTION: human MCP spacing ~20-23 mm; index at +s, middle at 0, ring at -s "
        "along y of P",
    )
    thumb_base_z: float = quantity(
        0.030,
        unit="m",
        low=0.0,
        high=0.2,
        source="ASSUMPTION: the opposition axis meets the palm's thumb-side edge 30 mm "
        "from the wrist (human thumb CMC ~ 0.15 HL from the wrist crease)",
    )
    # --- contact (point contact, SAP) -------------------------------------------------------------
    friction: float = quantity(
        0.8,
        unit="",
        low=0.0,
        high=3.0,
        source="ASSUMPTION: silicone skin on dry plastic/PET, 0.5-1.0 (0.8 used; the fist "
        "estimate uses the low end 0.5)",
    )
    contact_stiffness: float = quantity(
        2e3,
        unit="N/m",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: soft silicone skin; 2 N presses 1 mm",
    )
    contact_dissipation: float = quantity(
        10.0, unit="s/m", low=0.0, source="ASSUMPTION: Hunt-Crossley, silicone"
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _per_joint_tuples(self) -> str | None:
        for name in _PER_JOINT_FIELDS:
            value = getattr(self, name)
            if not isinstance(value, tuple):
                return (
                    f"{name} = {value!r} must be a tuple of {JOINT_COUNT} real numbers in B "
                    f"order (B-1 .. B-13), not a {type(value).__name__}."
                )
        return None

    @relation
    def _operating_below_max(self) -> str | None:
        if not self.operating_pressure < self.max_pressure:
            return (
                f"operating_pressure = {self.operating_pressure:g} Pa must be below "
                f"max_pressure = {self.max_pressure:g} Pa (the margin for the loop's overshoot)."
            )
        return None

    @relation
    def _joint_ranges(self) -> str | None:
        for label, lo, hi, rest in zip(
            joint_labels(), self.lower, self.upper, self.rest_angle, strict=True
        ):
            if not lo < hi:
                return f"joint {label} lower = {lo:g} rad must be below upper = {hi:g} rad."
            if not lo <= rest <= hi:
                return (
                    f"joint {label} rest_angle = {rest:g} rad must lie in its range "
                    f"[{lo:g}, {hi:g}] rad."
                )
        return None

    # --- derived ----------------------------------------------------------------------------
    @property
    def effort_limit(self) -> tuple[float, ...]:
        """[N m] kappa * max_pressure per joint (B order): the largest pneumatic torque."""
        return tuple(k * self.max_pressure for k in self.torque_per_pressure)

    @property
    def finger_mass(self) -> float:
        """[kg] the 13 links (4 digits + the thumb base link)."""
        return float(sum(self.link_mass))

    @property
    def total_mass(self) -> float:
        """[kg] palm + all links."""
        return self.palm_mass + self.finger_mass


def _arrays(params: BCL13Params) -> tuple[np.ndarray, ...]:
    return (
        np.asarray(params.rest_angle),
        np.asarray(params.torque_per_pressure),
        np.asarray(params.stiffness),
    )


def _b_vector(x: Any, name: str, unit: str) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim == 0 or a.shape[-1] != JOINT_COUNT:
        raise ValueError(
            f"{name} has shape {a.shape}; expected (..., {JOINT_COUNT}) [{unit}], one entry per "
            f"joint B-1 .. B-13."
        )
    return a


def equilibrium_angle(params: BCL13Params, p_gauge: Any) -> np.ndarray:
    """[rad] no-load static joint angles theta = rest + kappa p / k at gauge pressures ``p_gauge``.

    Args:
        params: the hand.
        p_gauge: [Pa] array of shape (..., 13), B order. Pressures outside [0, max_pressure] are
            clipped to it (the saturation filter, 002 §II-C), not rejected.

    Returns:
        [rad] shape (..., 13). NaN pressures give NaN angles. The joint limits are not applied
        (at operating_pressure the default parameters reach exactly ``upper``).
    """
    p = np.clip(_b_vector(p_gauge, "p_gauge", "Pa"), 0.0, params.max_pressure)
    rest, kappa, k = _arrays(params)
    return rest + kappa * p / k


def pressure_for_angle(params: BCL13Params, theta: Any) -> np.ndarray:
    """[Pa] gauge pressures holding the unloaded joints at ``theta``: p = k (theta - rest) / kappa,
    the inverse of :func:`equilibrium_angle`, clipped to [0, max_pressure].

    Args:
        params: the hand.
        theta: [rad] array of shape (..., 13), B order. NaN gives NaN.
    """
    t = _b_vector(theta, "theta", "rad")
    rest, kappa, k = _arrays(params)
    return np.clip(k * (t - rest) / kappa, 0.0, params.max_pressure)
