"""BCL-13 humanoid soft robotic hand parameters (002 §II-A, Fig. 2c, Fig. 3): 13 pneumatic joints.

Source: ``002_871c7c7c2aa6cbab.txt`` §II-A: "BCL-13 has 13 DOFs with 4 fingers (Fig. 3(b)). Each
finger has 3 fully actuated joints ... can reach a human finger's workspace ... One palm DOF is
designed to enable the thumb to oppose towards the other fingers"; §II-C: one pressure-based
controller per joint with a saturation filter; §III-B: the fist (maximum pressure in every joint)
holds a 700 g water bottle (Fig. 11h). 002 prints **no dimension, mass, pressure or stiffness**;
every number below is an ASSUMPTION, documented per field and in ``urdf/bcl13/README.md``.

Joint numbering (002 Fig. 2c, Table I), the order of every 13-tuple below ("B order"):

* B-1, B-2, B-3: thumb bending (CMC, MCP, IP flexion; mapped from L-1..L-3),
* B-4, B-5, B-6: index bending (MCP, PIP, DIP; from L-5..L-7),
* B-7, B-8, B-9: middle bending (from L-9..L-11),
* B-10, B-11, B-12: ring bending (from L-13..L-15),
* B-13: thumb opposition in the palm (from L-4, the thumb CMC palmar abduction).

A per-joint field's entry i is the value of joint B-(i+1) and of the link that joint moves
(B-13 moves the short thumb base link in the palm, B-1 the thumb metacarpal, ...).

Size (ASSUMPTION): BCL-13 is human-sized ("humanoid", 002 §I, Fig. 3). Link lengths are the
joint-to-joint (and last joint to fingertip) lengths of an adult hand of length HL = 190 mm with
the segment/hand-length ratios of Buchholz, Armstrong & Goldstein, "Anthropometric data for
describing the kinematics of the human hand", Ergonomics 35(3):261-273, 1992 (thumb metacarpal
0.251, proximal 0.196, distal 0.158; index 0.245/0.143/0.097; middle 0.266/0.170/0.108; ring
0.244/0.165/0.107), rounded to the mm.

Pneumatic joint model (used by the chamber system and by the URDF's effort limits): a joint at
gauge pressure p feels the torque tau = kappa p, kappa = ``torque_per_pressure`` [N m/Pa = m^3];
by virtual work p dV = tau dtheta, the chamber volume is V = V0 + kappa theta with V0 =
``dead_volume``. The soft joint is elastic about ``rest_angle`` (the unpressurised finger
straightens): tau_elastic = -k (theta - rest) - b thetadot. The no-load static angle is therefore
theta = rest + kappa p / k (:func:`equilibrium_angle`), and kappa is sized so that
theta(operating_pressure) = ``upper`` exactly: kappa = k (upper - rest) / p_op. The operating
pressure (110 kPa) is the highest the pressure loop commands; the joints bear ``max_pressure``
(150 kPa), and the loop's worst overshoot above its limit fits between the two
(:func:`workbench.devices.bcl13.diagram.saturation_limit`). The fist estimate below holds at p_op.

Fist torque estimate (sizes the stiffness k, §III-B, Fig. 11h). A 700 g bottle (W = 6.87 N) of
diameter 65 mm is wrapped by 4 digits (thumb, index, middle, ring), 3 phalanx contacts each, axis
along gravity so friction carries the weight: sum(N) >= W / mu = 13.7 N for silicone on PET at
the low end mu = 0.5 (8.6 N at mu = 0.8); with a safety factor 1.5 (palm reaction ignored, which is
conservative) the 12 contacts need F = 20.6 N / 12 = 1.72 N each. In the finger plane the links
are tangent to the circle R + r = 32.5 + 10 mm at their midpoints, where the normal force acts
through the bottle axis; the moment arm of contact k about joint j is the distance from joint j to
that line. Summed over the contacts distal to each joint (computed for the lengths below):
index 116 / 47 / 9.5 mm, middle 119 / 53 / 10.5 mm, ring 115 / 52 / 10 mm, thumb 112 / 61 / 15 mm,
so the required torques are tau_req = F sum(arms): fingers ~(0.20, 0.09, 0.018) N m, thumb
~(0.19, 0.105, 0.026) N m (proximal > middle > distal). The wrap blocks the fingers at about
(45, 50, 33) deg, where a joint at p_max still has tau = kappa p_max - k theta = k (upper - theta),
i.e. k (0.79, 0.87, 0.82) rad; the thumb, whose human range is short, is assumed blocked at half of
it (deflections 0.44, 0.52, 0.70 rad). So k >= tau_req / deflection: fingers (0.26, 0.10, 0.022),
thumb (0.44, 0.20, 0.037) N m/rad; the values below round these up (margin 1.0-1.4). The
opposition joint B-13 must hold the thumb's 3 x 1.72 N against it at ~30 mm from its axis:
0.15 N m at half its range (1.05 rad): k >= 0.14 N m/rad (0.35 used: it also keeps the opposed
thumb's gravity sag below 2 deg). Gravity sag with these k (palm horizontal facing down, half
pressure, the link masses below): below 2 deg, the largest on B-13 (measured through Drake in
``tests/bcl13/test_bcl13_model.py``).

This module imports nothing of the workbench but :mod:`workbench.core.quantity` (bottom layer).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from workbench.core.quantity import Domain, quantity, validate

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
_PER_JOINT_KEY = "workbench_bcl13_per_joint"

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
    """A 13-tuple field (B order) whose every entry lies in one declared interval."""
    if len(default) != JOINT_COUNT:
        raise ValueError(f"per-joint default has {len(default)} entries, expected {JOINT_COUNT}")
    domain = Domain(unit, low, high, low_open, high_open, source)
    return dataclasses.field(default=tuple(default), metadata={_PER_JOINT_KEY: domain})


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
#: [N m/rad] joint stiffness from the fist estimate (module docstring), rounded up.
_STIFFNESS = _b((0.45, 0.22, 0.04), (0.30, 0.12, 0.03), 0.35)
_MAX_PRESSURE = 150e3  # [Pa] gauge, ASSUMPTION (field max_pressure)
_OPERATING_PRESSURE = 110e3  # [Pa] gauge, ASSUMPTION (field operating_pressure)
_VISCOUS_TIME = 0.05  # [s] b / k of the silicone joints (ASSUMPTION, field damping)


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
        "mm (module docstring); B-13: a 20 mm arm from the opposition axis to the thumb base",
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
        source="ASSUMPTION sized by the 700 g bottle fist (002 §III-B, Fig. 11h): module docstring",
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
        for f in dataclasses.fields(self):
            domain: Domain | None = f.metadata.get(_PER_JOINT_KEY)
            if domain is None:
                continue
            value = getattr(self, f.name)
            if not isinstance(value, tuple) or len(value) != JOINT_COUNT:
                raise ValueError(
                    f"BCL13Params.{f.name} = {value!r} must be a tuple of {JOINT_COUNT} real "
                    f"numbers in B order (B-1 .. B-13), each in {domain.describe()} "
                    f"(source: {domain.source})."
                )
            for label, x in zip(joint_labels(), value, strict=True):
                ok = isinstance(x, (int, float)) and not isinstance(x, bool)
                if not (ok and domain.contains(float(x))):
                    unit = f" {domain.unit}" if domain.unit else ""
                    raise ValueError(
                        f"BCL13Params.{f.name}[{label}] = {x!r}{unit} is outside its valid range "
                        f"{domain.describe()} (source: {domain.source})."
                    )
        if not self.operating_pressure < self.max_pressure:
            raise ValueError(
                f"BCL13Params.operating_pressure = {self.operating_pressure:g} Pa must be below "
                f"max_pressure = {self.max_pressure:g} Pa (the margin for the loop's overshoot)."
            )
        for label, lo, hi, rest in zip(
            joint_labels(), self.lower, self.upper, self.rest_angle, strict=True
        ):
            if not lo < hi:
                raise ValueError(
                    f"BCL13Params: joint {label} lower = {lo:g} rad must be below upper = "
                    f"{hi:g} rad."
                )
            if not lo <= rest <= hi:
                raise ValueError(
                    f"BCL13Params: joint {label} rest_angle = {rest:g} rad must lie in its "
                    f"range [{lo:g}, {hi:g}] rad."
                )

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
