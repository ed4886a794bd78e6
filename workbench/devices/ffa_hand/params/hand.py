"""Anthropomorphic soft hand of five fabric finger actuators (000): palm and finger mounts.

Source: ``000_1b7499ad8f32de4d.txt``, §"Development of Sensorized Soft Robotic Hand"
("Fabrication of Anthropomorphic Soft Robotic Hand", Table 1, Figures 1-2): a palm carrying five
FFAs, one of each Table 1 type: I (pollex, the thumb) and II-V (index, middle, ring, little).
000 prints the fingers (:mod:`workbench.devices.ffa_hand.params.actuator`) but **no palm
dimension, palm mass or finger placement**: every field below is an ASSUMPTION, stated with its
reason. Palm frame P: origin at the wrist, +z toward the finger bases, +x the palm normal (the
side the fingers curl toward), +y toward the thumb side; fingers II-V on the distal edge pitched
``finger_flexion_offset`` (45 deg) toward the palm normal, the thumb opposed on the palm face
(:meth:`FFAHandParams.mounts`). Why the pitch, the opposed thumb and the wide palm:
``urdf/ffa_hand/README.md``, "Palm frame and finger mounts". Imports nothing of the workbench but
:mod:`workbench.core.quantity` and the actuator's parameters (bottom layer).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from workbench.core.quantity import part, quantity, relation, validate
from workbench.devices.ffa_hand.params.actuator import FFAParams, FingerType, finger_type

__all__ = ["DIGITS", "FFAHandParams", "FingerMount"]

_MM = 1e-3  # [m]
_DEG = math.pi / 180.0
#: URDF (roll, pitch, yaw) of the opposed thumb's R_PF (columns z, -y, x of P; README "Palm frame
#: and finger mounts").
_THUMB_RPY = (math.pi / 2, -math.pi / 2, math.pi / 2)

#: The five digits in finger-major order (thumb first) and their Table 1 types (000 Table 1:
#: I pollex, II digitus secundus, III medius, IV quartus, V minimus manus).
DIGITS: tuple[tuple[str, str], ...] = (
    ("thumb", "I"),
    ("index", "II"),
    ("middle", "III"),
    ("ring", "IV"),
    ("little", "V"),
)


@dataclass(frozen=True)
class FingerMount:
    """Where one FFA sits on the palm.

    Attributes:
        digit: "thumb", "index", "middle", "ring" or "little" (the URDF name prefix).
        finger: the Table 1 row (type I .. V).
        position: [m] p_PoFo_P, origin of the finger frame F (on joint 1's axis at the clamped
            inlet end) in P.
        rpy: [rad] roll, pitch, yaw of R_PF (URDF convention, R = R_z(yaw) R_y(pitch)
            R_x(roll)).
    """

    digit: str
    finger: FingerType
    position: tuple[float, float, float]
    rpy: tuple[float, float, float]


@dataclass(frozen=True)
class FFAHandParams:
    """Palm and finger placement of the five-FFA hand (SI units; README "Palm frame and finger
    mounts")."""

    ffa: FFAParams = part(FFAParams, source="000 Table 1, §Performance")
    palm_length: float = quantity(
        90 * _MM,
        unit="m",
        low=0.0,
        high=0.5,
        low_open=True,
        source="ASSUMPTION: 000 prints no palm size; ~human palm length scaled to the Table 1 "
        "fingers (wrist to finger bases)",
    )
    palm_width: float = quantity(
        136 * _MM,
        unit="m",
        low=0.0,
        high=0.5,
        low_open=True,
        source="ASSUMPTION: four 32 mm FFAs side by side with 2 mm gaps (134 mm) + 1 mm margin "
        "each side",
    )
    palm_thickness: float = quantity(
        20 * _MM,
        unit="m",
        low=0.0,
        high=0.2,
        low_open=True,
        source="ASSUMPTION: a printed palm shell housing the five inlet tubes",
    )
    palm_mass: float = quantity(
        60e-3,
        unit="kg",
        low=0.0,
        high=2.0,
        low_open=True,
        source="ASSUMPTION: 90 x 136 x 20 mm printed shell (245 cm^3) at ~20 % of PLA's "
        "1.24 g/cm^3 (shell + infill), fabric-covered",
    )
    palm_friction: float = quantity(
        0.6,
        unit="",
        low=0.0,
        high=3.0,
        source="ASSUMPTION: palm covered in the fingers' TPU-coated fabric (= FFAParams.friction)",
    )
    finger_gap: float = quantity(
        2 * _MM,
        unit="m",
        low=0.0,
        high=0.05,
        low_open=True,
        source="ASSUMPTION: clearance between neighbouring FFAs (no contact at rest)",
    )
    finger_flexion_offset: float = quantity(
        45 * _DEG,
        unit="rad",
        low=0.0,
        high=math.pi / 2,
        source="ASSUMPTION: fingers II-V mounted pitched 45 deg toward the palm normal, as a "
        "relaxed human MCP joint rests flexed; with 0 deg the 112-166 deg curl of 000 Fig. 8A "
        "never brings the tips back toward the palm (README 'Palm frame and finger mounts')",
    )
    thumb_base_z: float = quantity(
        10 * _MM,
        unit="m",
        low=0.0,
        high=0.5,
        source="ASSUMPTION: thumb inlet near the wrist end of the palm face, its 17 mm thick root "
        "clear of the wrist edge (human thenar position)",
    )
    thumb_y: float = quantity(
        34 * _MM,
        unit="m",
        low=-0.25,
        high=0.25,
        source="ASSUMPTION: thumb opposite the gap between index and middle (y = 1.0 finger "
        "pitch), as a human thumb opposes those two; the fewer-finger poses pinch with them",
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _fingers_fit_the_palm(self) -> str | None:
        """Four FFAs side by side, with their gaps, fit on the palm's width."""
        needed = 4 * self.ffa.width + 3 * self.finger_gap
        if needed > self.palm_width:
            return (
                f"palm_width = {self.palm_width:g} m is too narrow for four FFAs of width "
                f"{self.ffa.width:g} m with finger_gap = {self.finger_gap:g} m: need >= "
                f"{needed:g} m. Widen the palm or narrow the gap."
            )
        return None

    @relation
    def _thumb_on_the_palm_face(self) -> str | None:
        """The thumb sits on the palm face: across, past the wrist edge, and below the fingers."""
        y_max = self.palm_width / 2 - self.ffa.width / 2
        if abs(self.thumb_y) > y_max:
            return (
                f"thumb_y = {self.thumb_y:g} m puts the thumb off the palm face: |thumb_y| must "
                f"be <= palm_width/2 - FFA width/2 = {y_max:g} m."
            )
        if self.thumb_base_z < self.ffa.thickness / 2:
            return (
                f"thumb_base_z = {self.thumb_base_z:g} m puts the thumb's root past the wrist "
                f"edge: it must be >= half the FFA thickness, {self.ffa.thickness / 2:g} m."
            )
        if self.thumb_base_z > self.palm_length:
            return (
                f"thumb_base_z = {self.thumb_base_z:g} m must lie on the palm, in "
                f"[0, palm_length = {self.palm_length:g}] m."
            )
        return None

    # --- derived ------------------------------------------------------------------------------
    @property
    def finger_pitch(self) -> float:
        """[m] distance between neighbouring finger axes: FFA width + finger_gap."""
        return self.ffa.width + self.finger_gap

    @property
    def total_mass(self) -> float:
        """[kg] palm + five FFAs of ``ffa.mass`` each."""
        return self.palm_mass + len(DIGITS) * self.ffa.mass

    def mounts(self) -> tuple[FingerMount, ...]:
        """The five finger mounts, finger-major (thumb, index, middle, ring, little)."""
        s = self.finger_pitch
        out = [
            FingerMount(
                "thumb",
                finger_type("I"),
                (self.palm_thickness / 2, self.thumb_y, self.thumb_base_z),
                # R_PF columns (x_F, y_F, z_F) = (z, -y, x) of P: URDF rpy (pi/2, -pi/2, pi/2)
                _THUMB_RPY,
            )
        ]
        beta = self.finger_flexion_offset
        for (digit, key), k in zip(DIGITS[1:], (1.5, 0.5, -0.5, -1.5), strict=True):
            out.append(
                # R_PF = R_y(beta): URDF (roll, pitch, yaw) = (0, beta, 0)
                FingerMount(digit, finger_type(key), (0.0, k * s, self.palm_length), (0, beta, 0))
            )
        return tuple(out)
