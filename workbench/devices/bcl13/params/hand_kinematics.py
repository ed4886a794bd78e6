"""Kinematic models of the hand in 002 §II-B, Fig. 2, as data: human (23 DOF), Leap (20 DOF).

Source: ``002_871c7c7c2aa6cbab.txt`` §II-B, Fig. 2(a, b) and Table I. The paper numbers the DOFs
but prints no names; the names below follow the numbering implied by Table I
(``urdf/bcl13/README.md``, "Hand kinematic models"):

* Human (Fig. 2a, 23 DOF): thumb H-1..H-5 (CMC, MCP, IP flexion, CMC abduction = opposition,
  MCP abduction), index H-6..H-9, middle H-10..H-13, ring H-14..H-17, little H-18..H-21 (MCP,
  PIP, DIP flexion, MCP abduction), and two palm DOFs H-22, H-23.
* Leap (Fig. 2b, 20 DOF): the human model without H-5, H-22 and H-23 (002 §II-B), renumbered
  L-1..L-20 in the same order (Table I rows 1-4 and 6-21).

Ranges of motion (ASSUMPTION: the paper gives none): active ranges of a healthy adult hand (AAOS
1965; Hume et al. 1990). Flexion positive (toward the palm), extension negative; abduction
positive away from the middle finger (thumb: palmar abduction); zero is the flat hand. The Leap
DOFs keep the human ranges.

This module imports nothing of the workbench but :mod:`workbench.core.quantity` (bottom layer).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from workbench.core.quantity import REQUIRED, quantity, relation, validate

__all__ = [
    "FINGERS",
    "HUMAN_DOFS",
    "LEAP_DOFS",
    "HandDof",
    "leap_index",
]

_DEG = math.pi / 180.0

#: Digit names in the order of the numbering (thumb first).
FINGERS = ("thumb", "index", "middle", "ring", "little")


@dataclass(frozen=True)
class HandDof:
    """One DOF of a hand kinematic model.

    Attributes:
        label: the paper's label, e.g. "H-6" or "L-5".
        finger: digit name (FINGERS) or "palm".
        joint: anatomical joint and motion, e.g. "MCP flexion".
        lower, upper: [rad] range of motion (ASSUMPTION, urdf/bcl13/README.md).
    """

    __validate_label__ = "label"

    label: str
    finger: str
    joint: str
    lower: float = quantity(
        REQUIRED,
        unit="rad",
        source="ASSUMPTION: AAOS 1965 / Hume et al. 1990 active ranges (urdf/bcl13/README.md)",
    )
    upper: float = quantity(
        REQUIRED,
        unit="rad",
        source="ASSUMPTION: AAOS 1965 / Hume et al. 1990 active ranges (urdf/bcl13/README.md)",
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _lower_below_upper(self) -> str | None:
        if not self.lower < self.upper:
            return f"lower = {self.lower} rad must be below upper = {self.upper} rad."
        return None


def _dof(label: str, finger: str, joint: str, lower_deg: float, upper_deg: float) -> HandDof:
    return HandDof(label, finger, joint, lower_deg * _DEG, upper_deg * _DEG)


# (joint, lower [deg], upper [deg]) per digit, in the numbering order.
_THUMB = (
    ("CMC flexion", -15.0, 50.0),  # AAOS 1965: CMC flexion 15 / extension ~50 (radial plane)
    ("MCP flexion", 0.0, 60.0),  # AAOS 1965: thumb MCP 0-50..60
    ("IP flexion", -10.0, 80.0),  # AAOS 1965: thumb IP 0-80, hyperextension ~10
    ("CMC abduction", 0.0, 70.0),  # AAOS 1965: palmar abduction 0-70 (opposition)
    ("MCP abduction", -10.0, 10.0),  # small lateral play of the thumb MCP (H-5 only)
)
_FINGER = (
    ("MCP flexion", -20.0, 90.0),  # AAOS 1965: MCP 0-90, hyperextension ~20; Hume 1990: 61 (ADL)
    ("PIP flexion", 0.0, 100.0),  # AAOS 1965: PIP 0-100; Hume 1990: 60 (ADL)
    ("DIP flexion", -5.0, 80.0),  # AAOS 1965: DIP 0-90 (80 used), hyperextension ~5
    ("MCP abduction", -20.0, 20.0),  # AAOS 1965: about 20 deg to each side
)


def _human() -> tuple[HandDof, ...]:
    dofs: list[HandDof] = []
    for finger in FINGERS:
        for joint, lo, hi in _THUMB if finger == "thumb" else _FINGER:
            dofs.append(_dof(f"H-{len(dofs) + 1}", finger, joint, lo, hi))
    # 002 §II-B: "the remaining 2 DOFs in the palm at the base of ring and little finger":
    # the CMC flexions that cup the palm (ASSUMPTION: ~10 deg ring, ~20 deg little).
    dofs.append(_dof("H-22", "palm", "ring CMC flexion", 0.0, 10.0))
    dofs.append(_dof("H-23", "palm", "little CMC flexion", 0.0, 20.0))
    return tuple(dofs)


#: The 23-DOF human hand of 002 Fig. 2(a), H-1..H-23 in order.
HUMAN_DOFS: tuple[HandDof, ...] = _human()

#: Human DOFs the Leap model drops (002 §II-B, Table I rows 5, 22, 23).
_LEAP_DROPS = ("H-5", "H-22", "H-23")

#: The 20-DOF Leap hand of 002 Fig. 2(b), L-1..L-20 in order, each the human DOF of the same
#: Table I row (ranges kept).
LEAP_DOFS: tuple[HandDof, ...] = tuple(
    HandDof(f"L-{i + 1}", d.finger, d.joint, d.lower, d.upper)
    for i, d in enumerate(d for d in HUMAN_DOFS if d.label not in _LEAP_DROPS)
)


def leap_index(label: str) -> int:
    """0-based column of a Leap DOF label ("L-5" or "L5") in a 20-vector of Leap angles.

    Raises:
        ValueError: not a label L-1..L-20.
    """
    text = label.strip().upper().replace("L-", "L")
    if not (text.startswith("L") and text[1:].isdigit() and 1 <= int(text[1:]) <= len(LEAP_DOFS)):
        raise ValueError(f"{label!r} is not a Leap DOF label; expected L-1 .. L-{len(LEAP_DOFS)}.")
    return int(text[1:]) - 1
