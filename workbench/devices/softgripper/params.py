"""Pisa/IIT SoftGripper parameters (001 §III-A): 4 fingers x 3 compliant rolling joints, 1 tendon.

Source: ``001_43a195cea5624a3a.txt`` §III-A. Stated there: 4 fingers in a cross, each of four
phalanges joined by three compliant rolling joints (12 DoF); fingers 96 mm long, leaning 30 deg out
from the palm axis; palm diameter 80 mm, ~160 mm tip to tip when open; one Dyneema tendon through a
differential pulley system distributes one motor's motion to all 12 joints; Maxon DCX22S with a
GPX22 83:1 gearhead, position controlled by the board; a rubber-padded glove; 590 g in total.
Everything else below is an ASSUMPTION, documented per field and in ``urdf/softgripper/README.md``.

Frames (monogram notation): G is the gripper mount frame, origin at the centre of the top face of
the housing (where the F/T sensor bolts on), z up along the palm axis, x toward finger 0. Finger i
lies at azimuth i pi/2 about z (fingers 0/2 along x, 1/3 along y: "aligned with the grid lines",
001 §IV-A.1). The model (:mod:`workbench.devices.softgripper.model`): rigid proximal phalanges,
revolute rolling joints (ASSUMPTION: the ~1 mm shift of the rolling axis is ignored) with elastic
returns, one tendon constraint l = s - r sum_j q_j <= 0, so a finger that touches stops while
the others keep closing (the differential of 001 §III-A).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from workbench.core.quantity import count, quantity, relation, validate

__all__ = ["SoftGripperParams"]


@dataclass(frozen=True)
class SoftGripperParams:
    """Geometry, masses, joints, tendon, motor and contact of the SoftGripper (SI units)."""

    finger_count: int = count(4, low=2, high=8, source="001 §III-A (4 fingers in a cross)")
    palm_radius: float = quantity(
        40e-3, unit="m", low=0.0, high=0.2, low_open=True, source="001 §III-A (80 mm palm)"
    )
    finger_base_radius: float = quantity(
        32e-3,
        unit="m",
        low=0.0,
        high=0.2,
        low_open=True,
        source="ASSUMPTION: 2 (32 + 96 sin 30 deg) mm = 160 mm tip to tip open, 001 §III-A",
    )
    housing_height: float = quantity(
        50e-3,
        unit="m",
        low=0.0,
        high=0.3,
        low_open=True,
        source="ASSUMPTION: motor, gearhead and board under the palm, 001 §III-A / Fig. 3d",
    )
    lean: float = quantity(
        math.pi / 6,
        unit="rad",
        low=0.0,
        high=math.pi / 2,
        source="001 §III-A (fingers lean 30 deg out of the vertical to the palm)",
    )
    phalanx_1: float = quantity(
        30e-3, unit="m", low=0.0, high=0.1, low_open=True, source="ASSUMPTION (sum 96 mm)"
    )
    phalanx_2: float = quantity(
        24e-3, unit="m", low=0.0, high=0.1, low_open=True, source="ASSUMPTION (sum 96 mm)"
    )
    phalanx_3: float = quantity(
        22e-3, unit="m", low=0.0, high=0.1, low_open=True, source="ASSUMPTION (sum 96 mm)"
    )
    phalanx_4: float = quantity(
        20e-3, unit="m", low=0.0, high=0.1, low_open=True, source="ASSUMPTION (sum 96 mm, 001)"
    )
    phalanx_width: float = quantity(
        18e-3, unit="m", low=0.0, high=0.05, low_open=True, source="ASSUMPTION (glove-padded)"
    )
    phalanx_thickness: float = quantity(
        14e-3, unit="m", low=0.0, high=0.05, low_open=True, source="ASSUMPTION (glove-padded)"
    )
    total_mass: float = quantity(
        0.590, unit="kg", low=0.0, low_open=True, source="001 §III-A (590 g)"
    )
    finger_mass: float = quantity(
        0.035,
        unit="kg",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: 3D-printed phalanges + pins + glove; the housing takes the rest",
    )
    joint_stiffness: float = quantity(
        0.05,
        unit="N m/rad",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: elastic bands of the rolling joints; free closure to ~1 rad per joint "
        "at ~10 N tendon tension",
    )
    joint_damping: float = quantity(
        2e-3, unit="N m s/rad", low=0.0, source="ASSUMPTION: joint friction, light damping"
    )
    joint_open_limit: float = quantity(
        -0.35,
        unit="rad",
        low=-math.pi / 2,
        high=0.0,
        source="ASSUMPTION: over-extension a rolling joint tolerates before its stop (the elastic "
        "return brings it back, 001 §III-A)",
    )
    joint_close_limit: float = quantity(
        1.4, unit="rad", low=0.0, high=math.pi, low_open=True, source="ASSUMPTION: fully curled"
    )
    tendon_moment_arm: float = quantity(
        6e-3,
        unit="m",
        low=0.0,
        high=0.03,
        low_open=True,
        source="ASSUMPTION: pulley radius of each rolling joint, equal for all 12 (synchronous "
        "closure with equal springs, 001 §III-A)",
    )
    tendon_stiffness: float = quantity(
        5e4,
        unit="N/m",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: Dyneema tendon with its routing (~1 mm^2, ~1 m)",
    )
    tendon_damping: float = quantity(
        50.0, unit="N s/m", low=0.0, source="ASSUMPTION: tendon and pulley friction"
    )
    pulley_radius: float = quantity(
        5e-3, unit="m", low=0.0, high=0.05, low_open=True, source="ASSUMPTION: motor pulley"
    )
    gear_ratio: float = quantity(83.0, unit="", low=1.0, source="001 §III-A (GPX22 gearhead, 83:1)")
    gearhead_efficiency: float = quantity(
        0.75, unit="", low=0.0, high=1.0, low_open=True, source="ASSUMPTION: 3-stage planetary"
    )
    motor_torque: float = quantity(
        11e-3,
        unit="N m",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: DCX22S nominal torque class (15 W, 001 §III-A)",
    )
    motor_speed: float = quantity(
        1100.0,
        unit="rad/s",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: DCX22S ~10,500 rpm no-load",
    )
    rotor_inertia: float = quantity(
        4.4e-7, unit="kg m^2", low=0.0, source="ASSUMPTION: DCX22S rotor (~4.4 g cm^2)"
    )
    spool_kp: float = quantity(
        2e4,
        unit="N/m",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: board position loop on the wound length (stiff, implicit PD)",
    )
    spool_kd: float = quantity(
        2e3,
        unit="N s/m",
        low=0.0,
        source="ASSUMPTION: ~critical with the 121 kg reflected rotor mass (2 sqrt(2e4 * 121))",
    )
    pre_closure: float = quantity(
        0.2,
        unit="rad",
        low=0.0,
        high=1.0,
        source="ASSUMPTION: pre-closure per joint to avoid finger singularities, 001 §IV-A.3",
    )
    friction: float = quantity(
        1.0,
        unit="",
        low=0.0,
        high=3.0,
        source="ASSUMPTION: rubber-padded glove on plastic/steel, 001 §III-A",
    )
    contact_stiffness: float = quantity(
        2e4, unit="N/m", low=0.0, low_open=True, source="ASSUMPTION: padded glove (point contact)"
    )
    contact_dissipation: float = quantity(
        10.0, unit="s/m", low=0.0, source="ASSUMPTION: Hunt-Crossley, rubber"
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _housing_has_mass(self) -> str | None:
        if self.finger_mass * self.finger_count < self.total_mass:
            return None
        return (
            f"finger_count x finger_mass = {self.finger_count * self.finger_mass:g} kg must be "
            f"below total_mass = {self.total_mass:g} kg (the housing takes the rest)."
        )

    @property
    def phalanges(self) -> tuple[float, float, float, float]:
        """[m] phalanx lengths, palm side first."""
        return (self.phalanx_1, self.phalanx_2, self.phalanx_3, self.phalanx_4)

    @property
    def finger_length(self) -> float:
        """[m] straight finger length (96 mm by default, 001 §III-A)."""
        return float(sum(self.phalanges))

    @property
    def joint_count(self) -> int:
        """Compliant rolling joints: 3 per finger (12 for 4 fingers, 001 §III-A)."""
        return 3 * self.finger_count

    @property
    def open_span(self) -> float:
        """[m] tip-to-tip distance of opposite open fingers: 2 (r_b + L sin(lean))."""
        return 2.0 * (self.finger_base_radius + self.finger_length * math.sin(self.lean))

    @property
    def max_tension(self) -> float:
        """[N] tendon tension at the motor's nominal torque: tau_m N eta / r_p."""
        return self.motor_torque * self.gear_ratio * self.gearhead_efficiency / self.pulley_radius

    @property
    def max_winding_speed(self) -> float:
        """[m/s] tendon speed at the motor's no-load speed: omega_m r_p / N."""
        return self.motor_speed * self.pulley_radius / self.gear_ratio

    @property
    def reflected_mass(self) -> float:
        """[kg] rotor inertia seen on the wound length: J (N / r_p)^2."""
        return self.rotor_inertia * (self.gear_ratio / self.pulley_radius) ** 2

    def winding_for(self, joint_angle: float) -> float:
        """[m] wound length that closes all 12 joints to ``joint_angle`` [rad] (taut tendon,
        no load): s = r sum_j q_j = 12 r q."""
        return self.tendon_moment_arm * self.joint_count * joint_angle
