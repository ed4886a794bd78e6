"""Haptic robotic hand parameters (003 §II-A): 3 fingers x 3 Dynamixel joints, fingertip pads.

Source: ``003_01b0e4e06cd5c456.txt`` §II-A and §IV. Stated there: three fingers "referring to the
design of the BarrettHand", three Dynamixel XL330-M288-T motors per finger (18 g, up to 0.6 N m);
the bottom motor of each finger turns about a vertical axis, the other two about horizontal axes;
fingertip position 003 eq. 1 with link lengths l1, l2, l3 and d "the displacement between motor 1
and 2"; a FlexiForce A201-25 sensor at each fingertip; the experiment pose q = (0, 120, -30) deg
for every finger (§IV). 003 prints no dimension: every length and mass below is an ASSUMPTION
built from the XL330's size (20 x 34 x 26 mm, XL330 e-manual) and documented per field and in
``urdf/haptic_hand/README.md``.

Frames (monogram notation): H is the palm frame, origin at the centre of the palm's top face,
z up. Finger i's base frame F_i is H turned by its azimuth phi_i about z and moved to
p_HoFio_H = r_b (cos phi_i, sin phi_i, 0): F_i's origin lies on joint 1's axis at the palm's top
face, x_Fi points radially outward. In F_i the fingertip (pad centre) is 003 eq. 1:
p = ((l1 + l2 c2 + l3 c23) c1, (l1 + l2 c2 + l3 c23) s1, d + l2 s2 + l3 s23), so q = 0 is the
finger stretched horizontally outward and q2 > 0 lifts it; at the experiment pose the distal link
stands vertical with its pad facing the palm axis (a bottle squeezed between three fingers).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from workbench.core.quantity import count, quantity, relation, validate

__all__ = ["EXPERIMENT_POSE", "HapticHandParams"]

#: [rad] the fixed squeezing gesture of 003 §IV: q1 = 0, q2 = 120 deg, q3 = -30 deg (all fingers).
EXPERIMENT_POSE: tuple[float, float, float] = (0.0, math.radians(120.0), math.radians(-30.0))

_XL330 = "XL330-M288-T: 20 x 34 x 26 mm, 18 g, horn axis ~10 mm from one end (XL330 e-manual)"


@dataclass(frozen=True)
class HapticHandParams:
    """Geometry, masses, joints, motors, pads and contact of the haptic hand (SI units)."""

    finger_count: int = count(3, low=3, high=3, source="003 §II-A (three fingers)")
    # --- layout: BarrettHand-like, 003 §II-A ------------------------------------------------
    azimuth_0: float = quantity(
        math.pi,
        unit="rad",
        low=-math.pi,
        high=math.pi,
        source="ASSUMPTION: finger 0 is the BarrettHand's opposing 'thumb' (finger 3 in [13]), "
        "on -x of H",
    )
    azimuth_1: float = quantity(
        math.pi / 3,
        unit="rad",
        low=-math.pi,
        high=math.pi,
        source="ASSUMPTION: fingers 1 and 2 face the thumb at +-60 deg, i.e. the BarrettHand's "
        "symmetric spread: three fingers 120 deg apart, so q1 = 0 (003 §IV) closes on the axis",
    )
    azimuth_2: float = quantity(
        -math.pi / 3,
        unit="rad",
        low=-math.pi,
        high=math.pi,
        source="ASSUMPTION: mirror of finger 1 (BarrettHand spread)",
    )
    base_radius: float = quantity(
        35e-3,
        unit="m",
        low=0.0,
        high=0.2,
        low_open=True,
        source="ASSUMPTION: joint 1 axes on a 35 mm circle; three motor-1 footprints (20 x 34 mm, "
        "horn 10 mm from the outer end) then clear each other by ~9 mm at the palm centre",
    )
    # --- 003 eq. 1 lengths -------------------------------------------------------------------
    l1: float = quantity(
        24e-3,
        unit="m",
        low=0.0,
        high=0.2,
        source="ASSUMPTION: joint 1 axis to joint 2 axis, horizontal (003 eq. 1): motor 2 lies "
        f"radially on motor 1's horn with its inner end on joint 1's axis, 34 - 10 mm ({_XL330})",
    )
    l2: float = quantity(
        45e-3,
        unit="m",
        low=0.0,
        high=0.2,
        low_open=True,
        source="ASSUMPTION: joint 2 to joint 3 (003 eq. 1): motor 3's body (34 mm, horn 10 mm "
        "from its end) plus an 11 mm bracket to motor 2's horn",
    )
    l3: float = quantity(
        35e-3,
        unit="m",
        low=0.0,
        high=0.2,
        low_open=True,
        source="ASSUMPTION: joint 3 to the pad centre (003 eq. 1): a printed fingertip clearing "
        "motor 3's 17 mm half-length plus the 9.53 mm pad and a 5 mm margin, rounded",
    )
    d: float = quantity(
        15e-3,
        unit="m",
        low=-0.2,
        high=0.2,
        source="ASSUMPTION: 'displacement between motor 1 and 2' (003 eq. 1), vertical, from the "
        "palm's top face (motor 1's horn) to joint 2's axis: 2 mm horn + 3 mm bracket + 10 mm, "
        "half of motor 2's 20 mm width lying flat",
    )
    # --- palm ----------------------------------------------------------------------------------
    palm_radius: float = quantity(
        50e-3,
        unit="m",
        low=0.0,
        high=0.3,
        low_open=True,
        source="ASSUMPTION: disc around the three motor-1 footprints (35 + 10 mm + 5 mm rim)",
    )
    palm_height: float = quantity(
        30e-3,
        unit="m",
        low=0.0,
        high=0.2,
        low_open=True,
        source="ASSUMPTION: motor 1 stands in the palm (26 mm tall, axis vertical) + 4 mm plate",
    )
    palm_mass: float = quantity(
        0.150,
        unit="kg",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: three motor 1s (3 x 18 g, 003 §II-A) + ~96 g printed palm and plate",
    )
    # --- link masses (each carries the next motor) --------------------------------------------
    link1_mass: float = quantity(
        0.022,
        unit="kg",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: motor 2 (18 g, 003 §II-A) + 4 g bracket",
    )
    link2_mass: float = quantity(
        0.024,
        unit="kg",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: motor 3 (18 g, 003 §II-A) + 6 g bracket",
    )
    link3_mass: float = quantity(
        0.008,
        unit="kg",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: printed fingertip + FlexiForce sensor (< 1 g)",
    )
    link_width: float = quantity(
        20e-3, unit="m", low=0.0, high=0.05, low_open=True, source="XL330 width, 20 mm"
    )
    link_thickness: float = quantity(
        16e-3,
        unit="m",
        low=0.0,
        high=0.05,
        low_open=True,
        source="ASSUMPTION: link 2 / fingertip box thickness (motor 3 is 20 mm, tip tapers)",
    )
    # --- joints (003 §II-A, Fig. 1) -------------------------------------------------------------
    q1_lower: float = quantity(
        -math.pi / 3,
        unit="rad",
        low=-math.pi,
        high=0.0,
        source="ASSUMPTION: +-60 deg about the vertical before a finger's bracket meets its "
        "neighbour's (120 deg apart)",
    )
    q1_upper: float = quantity(
        math.pi / 3, unit="rad", low=0.0, high=math.pi, source="ASSUMPTION: see q1_lower"
    )
    q2_lower: float = quantity(
        -math.pi / 6,
        unit="rad",
        low=-math.pi,
        high=0.0,
        source="ASSUMPTION: 30 deg below horizontal, motor 3 on the bracket stop",
    )
    q2_upper: float = quantity(
        5 * math.pi / 6,
        unit="rad",
        low=0.0,
        high=math.pi,
        source="ASSUMPTION: 150 deg, past the experiment's 120 deg (003 §IV)",
    )
    q3_lower: float = quantity(
        -math.pi / 2,
        unit="rad",
        low=-math.pi,
        high=0.0,
        source="ASSUMPTION: +-90 deg before the fingertip meets link 2 (includes -30 deg, 003 §IV)",
    )
    q3_upper: float = quantity(
        math.pi / 2, unit="rad", low=0.0, high=math.pi, source="ASSUMPTION: see q3_lower"
    )
    joint_damping: float = quantity(
        0.01,
        unit="N m s/rad",
        low=0.0,
        source="ASSUMPTION: viscous back-drive friction of the 288:1 gear train",
    )
    # --- motors: XL330-M288-T ---------------------------------------------------------------------
    stall_torque: float = quantity(
        0.6,
        unit="N m",
        low=0.0,
        low_open=True,
        source="003 §II-A ('up to 0.6 Nm'), XL330-M288-T stall torque at 5 V; the URDF effort",
    )
    no_load_speed: float = quantity(
        103 * 2 * math.pi / 60,
        unit="rad/s",
        low=0.0,
        low_open=True,
        source="XL330-M288-T e-manual: 103 rpm no load at 5 V; the URDF velocity",
    )
    gear_ratio: float = quantity(
        288.35, unit="", low=1.0, source="XL330-M288-T e-manual (288.35 : 1)"
    )
    rotor_inertia: float = quantity(
        1e-8,
        unit="kg m^2",
        low=0.0,
        source="ASSUMPTION: coreless rotor of a 12 mm motor class (~0.1 g cm^2); reflected "
        "J N^2 ~ 8.3e-4 kg m^2 on each joint",
    )
    # --- FlexiForce A201-25 pads ------------------------------------------------------------
    pad_diameter: float = quantity(
        9.53e-3,
        unit="m",
        low=0.0,
        high=0.03,
        low_open=True,
        source="FlexiForce A201 datasheet: 9.53 mm sensing area diameter (003 Fig. 1)",
    )
    pad_thickness: float = quantity(
        0.2e-3,
        unit="m",
        low=0.0,
        high=0.005,
        low_open=True,
        source="FlexiForce A201 datasheet: 0.203 mm thick",
    )
    pad_mass: float = quantity(
        0.3e-3,
        unit="kg",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: the sensor film's share under the fingertip (~0.3 g)",
    )
    pad_range: float = quantity(
        111.0,
        unit="N",
        low=0.0,
        low_open=True,
        source="FlexiForce A201-25: 25 lbf = 111 N full scale (datasheet); 003 §III-A dead zone "
        "below 2 N",
    )
    # --- contact (point contact, SAP) ------------------------------------------------------
    pad_contact_stiffness: float = quantity(
        1e5,
        unit="N/m",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: stiff laminated sensor on a printed tip; 4 N (003 §IV) presses "
        "0.04 mm, a fifth of the 0.2 mm pad",
    )
    link_contact_stiffness: float = quantity(
        5e4, unit="N/m", low=0.0, low_open=True, source="ASSUMPTION: printed PLA link shells"
    )
    contact_dissipation: float = quantity(
        10.0, unit="s/m", low=0.0, source="ASSUMPTION: Hunt-Crossley, plastics"
    )
    pad_friction: float = quantity(
        0.5, unit="", low=0.0, high=3.0, source="ASSUMPTION: polyester sensor film on plastic"
    )
    link_friction: float = quantity(
        0.4, unit="", low=0.0, high=3.0, source="ASSUMPTION: PLA on plastic"
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _joint_ranges(self) -> str | None:
        for k in (1, 2, 3):
            lo, hi = getattr(self, f"q{k}_lower"), getattr(self, f"q{k}_upper")
            if not lo < hi:
                return f"q{k}_lower = {lo:g} rad must be below q{k}_upper = {hi:g} rad."
        return None

    @property
    def azimuths(self) -> tuple[float, float, float]:
        """[rad] phi_i of finger i's base frame F_i about z of the palm frame H."""
        return (self.azimuth_0, self.azimuth_1, self.azimuth_2)

    @property
    def lengths(self) -> tuple[float, float, float]:
        """[m] (l1, l2, l3) of 003 eq. 1."""
        return (self.l1, self.l2, self.l3)

    @property
    def joint_lower(self) -> tuple[float, float, float]:
        """[rad] lower limits of (q1, q2, q3)."""
        return (self.q1_lower, self.q2_lower, self.q3_lower)

    @property
    def joint_upper(self) -> tuple[float, float, float]:
        """[rad] upper limits of (q1, q2, q3)."""
        return (self.q1_upper, self.q2_upper, self.q3_upper)

    @property
    def pad_radius(self) -> float:
        """[m] radius of the pad's sensing disc."""
        return 0.5 * self.pad_diameter

    @property
    def total_mass(self) -> float:
        """[kg] palm + three fingers."""
        return self.palm_mass + self.finger_count * (
            self.link1_mass + self.link2_mass + self.link3_mass + self.pad_mass
        )
