"""Anthropomorphic soft hand of five fabric finger actuators (000): palm and finger mounts.

Source: ``000_1b7499ad8f32de4d.txt``, §"Development of Sensorized Soft Robotic Hand"
("Fabrication of Anthropomorphic Soft Robotic Hand", Table 1, Figures 1-2): a palm carrying five
FFAs, one of each Table 1 type: I (pollex, the thumb) and II-V (index, middle, ring, little).
000 prints the fingers (Table 1, :mod:`workbench.devices.ffa_hand.params.actuator`) but **no palm
dimension, palm mass
or finger placement**: every field below is an ASSUMPTION, stated with its reason.

**Palm frame P** (monogram notation; the convention of :mod:`workbench.devices.bcl13.model`):
origin at the wrist, the centre of the palm box's proximal face; +z from the wrist toward the
finger bases; +x the palm normal, out of the front face, the side the fingers curl toward; +y
across the palm toward the thumb side (x = y cross z). The palm is the box x in [-t/2, t/2],
y in [-w/2, w/2], z in [0, L].

**Finger mounts** (:meth:`FFAHandParams.mounts`). Every FFA is the segment chain of
:mod:`workbench.devices.ffa_hand.finger_model` in its own frame F (+z along the straight finger,
joint axes
+y, q > 0 flexes toward +x); a mount is the pose X_PF of F in P.

* Index, middle, ring, little (II, III, IV, V): along the palm's distal edge, F at (0, y_f, L)
  with R_PF = R_y(beta), beta = ``finger_flexion_offset``: the straight finger points along
  z_F = (sin beta, 0, cos beta), pitched beta from +z toward the palm normal +x, and flexes
  toward x_F = (cos beta, 0, -sin beta), back toward the palm. Why beta (ASSUMPTION, 45 deg):
  the FFA's tip line turns 112-166 deg (000 Fig. 8A); mounted straight (beta = 0) a 150 mm
  finger's tip ends 100-116 mm in front of the palm plane pointing at most 166 deg from +z, so
  no object can be squeezed against the palm; pitched 45 deg, the tips come back to 64-120 mm
  from the palm mid-plane (54-110 mm from its face; rest .. 166 deg), closing on the 40-100 mm
  objects of 000 Fig. 5. A relaxed human hand rests with its MCP joints flexed by about as
  much. Side by side with a gap ``finger_gap`` between neighbouring FFAs:
  y_f = (1.5, 0.5, -0.5, -1.5) s, pitch s = FFA width + gap (index on the thumb side, +y).
* Thumb (I), opposed: on the palm's front face near the wrist, opposite the index-middle gap, F
  at (t/2, ``thumb_y``, ``thumb_base_z``), the straight thumb standing out of the palm along the
  normal (z_F = +x of P) and flexing toward the fingers (x_F = +z of P; y_F = z_F x x_F = -y of
  P), so R_PF has columns (z, -y, x) of P. ASSUMPTION: 000 shows an anthropomorphic hand but
  gives no placement; a thumb beside the palm (a first version of this model) curls across the
  palm face and opposes nothing in the fingers' curl plane, so objects thinner than the fingers'
  closed curl (~90 mm: a 150 mm FFA curled 166 deg has a 52 mm radius) were held by nothing.
  Opposed, the thumb pushes the object toward the curling fingers, as a human thumb closes a
  power grasp.

**Why the palm is wider than a human palm.** The FFAs are 32 mm wide (``FFAParams.width``,
22 mm channel + 2 x 5 mm seals); four side by side need 4 x 32 + 3 x 2 = 134 mm, so the palm is
136 mm wide. An ~80 mm human-width palm cannot carry them without overlap. The hand is about
1.5-2 x human size anyway (Table 1: a 150 mm index FFA; an adult index finger is ~80 mm).

This module imports nothing of the workbench but :mod:`workbench.params` (bottom layer).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from workbench.core.quantity import quantity, validate
from workbench.devices.ffa_hand.params.actuator import FFAParams, FingerType, finger_type

__all__ = ["DIGITS", "FFAHandParams", "FingerMount"]

_MM = 1e-3  # [m]
_DEG = math.pi / 180.0
#: URDF (roll, pitch, yaw) of the opposed thumb's R_PF (columns z, -y, x of P): module docstring.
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
    """Palm and finger placement of the five-FFA hand (SI units; see the module docstring)."""

    ffa: FFAParams = dataclasses.field(default_factory=FFAParams)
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
        "never brings the tips back toward the palm (module docstring)",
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
        if not isinstance(self.ffa, FFAParams):
            raise ValueError(f"FFAHandParams.ffa = {self.ffa!r} must be an FFAParams instance.")
        needed = 4 * self.ffa.width + 3 * self.finger_gap
        if needed > self.palm_width:
            raise ValueError(
                f"FFAHandParams.palm_width = {self.palm_width:g} m is too narrow for four FFAs of "
                f"width {self.ffa.width:g} m with finger_gap = {self.finger_gap:g} m: need "
                f">= {needed:g} m. Widen the palm or narrow the gap."
            )
        y_max = self.palm_width / 2 - self.ffa.width / 2
        if abs(self.thumb_y) > y_max:
            raise ValueError(
                f"FFAHandParams.thumb_y = {self.thumb_y:g} m puts the thumb off the palm face: "
                f"|thumb_y| must be <= palm_width/2 - FFA width/2 = {y_max:g} m."
            )
        if self.thumb_base_z < self.ffa.thickness / 2:
            raise ValueError(
                f"FFAHandParams.thumb_base_z = {self.thumb_base_z:g} m puts the thumb's root past "
                f"the wrist edge: it must be >= half the FFA thickness, "
                f"{self.ffa.thickness / 2:g} m."
            )
        if self.thumb_base_z > self.palm_length:
            raise ValueError(
                f"FFAHandParams.thumb_base_z = {self.thumb_base_z:g} m must lie on the palm, in "
                f"[0, palm_length = {self.palm_length:g}] m."
            )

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
