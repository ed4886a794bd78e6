"""SoftDelta geometry: the delta-robot kinematic chains of 001 §III-B.

Source: ``001_43a195cea5624a3a.txt`` (SoftHandler paper). The link sizes are given only in
001 Fig. 4(b), which is not reproduced in the text, so every length below is an ASSUMPTION chosen
to satisfy the constraints the text does state:

* the robot hangs in a 1 x 1 x 1 m frame (001 §III);
* joint zero: the upper arm makes pi/4 with the base plane, positive angles lift it (001 §III-B);
* grasp configuration q_i = -0.2443 rad puts the gripper fingertips near the plate on the frame
  bottom; the lifted start configuration is q_i = 0.7854 rad (001 §IV-A.3, §IV-B);
* the 9 x 9 grid with 10 mm pitch (max offset ~57 mm) around the grasp pose (001 §IV-A.1) is
  reachable and far from singularities.

Frames (monogram notation): W is the frame (cage) world, origin at the centre of its bottom face,
z up. B is the robot base frame, origin at the base centre (where the normals to the three
actuated joint axes meet, 001 §IV-A.1), z up, x toward the shoulder of leg 1, X_WB a pure
translation by ``base_height`` along z. P is the translating platform frame, parallel to B.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from workbench.core.quantity import quantity, relation, validate

#: [rad] grasp configuration of each actuated joint, 001 §IV-A.3 and §IV-B (q_i = -0.2443 rad).
GRASP_Q: float = -0.2443
#: [rad] arm joint limits (hard stops, ASSUMPTION: well outside the workspace used in 001 §IV);
#: the kinematics reject angles outside them.
ARM_LIMITS = (-1.5, 1.5)
#: [rad] lifted (start) configuration of each actuated joint, 001 §IV-A.3 (0.7854 rad = pi/4).
LIFTED_Q: float = 0.7854
#: [m] edge of the cubic frame that carries the robot, 001 §III (1 x 1 x 1 m structure).
FRAME_SIZE: float = 1.0

# --- masses: one source for the plant (workbench.devices.softdelta.diagram) and the statics
# (workbench.devices.softdelta.stiffness). 001 gives no link masses (documented in
# urdf/softdelta/README.md).
#: [kg] SoftGripper, 001 §III-A ("total weight of the gripper is 590g").
GRIPPER_MASS: float = 0.590
#: [kg] ATI mini 45 F/T sensor, 001 §IV-A.2 (91.7 g).
FT_SENSOR_MASS: float = 0.0917
#: [kg] upper arm: a 0.25 m carbon/aluminium tube with its clamp (ASSUMPTION).
ARM_MASS: float = 0.15
#: [kg] half of one parallelogram forearm pair (2 rods + 2 cross pins, ~0.1 kg) lumped at the
#: elbow; the other half is in PLATFORM_MASS (ASSUMPTION, standard delta-robot lumping).
ELBOW_MASS: float = 0.05
#: [kg] platform disc (0.1 kg, ASSUMPTION) + the three other forearm halves (3 x 0.05 kg).
PLATFORM_MASS: float = 0.25
#: [kg] everything the platform carries without the arms: platform + gripper + F/T sensor.
PLATFORM_LOAD: float = PLATFORM_MASS + GRIPPER_MASS + FT_SENSOR_MASS

_MIN_AZIMUTH_GAP = math.pi / 6  # [rad] ASSUMPTION: legs closer than 30 deg are not a delta


@dataclass(frozen=True)
class SoftDeltaGeometry:
    """Link dimensions and joint convention of the SoftDelta (SI units, frames as in the module).

    Leg i (azimuth phi_i about z_B) has its actuated revolute axis along the tangent
    v_i = z_B x u_i, u_i = (cos phi_i, sin phi_i, 0), through the shoulder s_i = R u_i. With
    theta_i = joint_zero_angle - q_i the angle of the upper arm *below* the base plane, the elbow
    is e_i = s_i + L_a (cos theta_i u_i - sin theta_i z_B): at q_i = 0 the arm points pi/4 below
    the base plane, outward (001 §III-B, Fig. 4(b)), and q_i > 0 lifts it (001 §III-B). The
    parallelogram forearm of length L_b joins e_i to the platform joint p + r u_i.

    Attributes:
        base_radius: [m] R, distance of each actuated joint axis from the base centre.
        platform_radius: [m] r, distance of each forearm-platform joint from the platform centre.
        upper_arm_length: [m] L_a, actuated joint axis to elbow (parallelogram) axis.
        forearm_length: [m] L_b, length of the parallelogram forearm, elbow to platform axis.
        leg_azimuth_1, leg_azimuth_2, leg_azimuth_3: [rad] phi_i of the legs about z_B.
        joint_zero_angle: [rad] angle of the upper arm below the base plane at q_i = 0.
        base_height: [m] height of the base plane (joint axes) above the frame bottom, p_WoBo_W.
        tool_length: [m] platform centre to fingertips along -z (F/T sensor + SoftGripper).
    """

    # ASSUMPTION: 0.12 m. Three qbmove Advanced cubes (~66 mm edge, 001 §III-B) sit on a base
    # triangle; their output shafts then lie ~0.1-0.15 m from the centre.
    base_radius: float = quantity(
        0.12, unit="m", low=0.0, high=0.5, low_open=True, source="ASSUMPTION: fits 3 qbmoves"
    )
    # ASSUMPTION: 0.05 m. The platform carries the ATI mini 45 (45 mm diameter, 001 §IV-A.2)
    # and the SoftGripper palm (80 mm diameter, 001 §III-A): a ~0.1 m disc.
    platform_radius: float = quantity(
        0.05, unit="m", low=0.0, high=0.5, low_open=True, source="ASSUMPTION: holds 80 mm palm"
    )
    # ASSUMPTION: 0.25 m. With R + L_a = 0.37 m the elbows stay 0.13 m inside the 1 m frame
    # walls at every q (001 §III), and the arm gives ~0.28 m of lift between the grasp and the
    # lifted configuration.
    upper_arm_length: float = quantity(
        0.25, unit="m", low=0.0, high=1.0, low_open=True, source="ASSUMPTION: elbows in frame"
    )
    # ASSUMPTION: 0.55 m. Puts the platform 0.727 m below the base at q_i = -0.2443 rad, so the
    # fingertips (tool_length below) are ~8 mm above the frame bottom: "nearly touching the
    # plate" (001 §IV-A.3); the forearms are then ~21 deg from vertical, far from singular.
    forearm_length: float = quantity(
        0.55, unit="m", low=0.0, high=1.5, low_open=True, source="ASSUMPTION: grasp at plate"
    )
    leg_azimuth_1: float = quantity(
        0.0, unit="rad", low=-2 * math.pi, high=2 * math.pi, source="001 §III-B (identical legs)"
    )
    leg_azimuth_2: float = quantity(
        2 * math.pi / 3,
        unit="rad",
        low=-2 * math.pi,
        high=2 * math.pi,
        source="001 §III-B (identical legs, 120 deg apart)",
    )
    leg_azimuth_3: float = quantity(
        4 * math.pi / 3,
        unit="rad",
        low=-2 * math.pi,
        high=2 * math.pi,
        source="001 §III-B (identical legs, 120 deg apart)",
    )
    joint_zero_angle: float = quantity(
        math.pi / 4,
        unit="rad",
        low=-math.pi / 2,
        high=math.pi / 2,
        source="001 §III-B (0 rad = pi/4 between base and actuator link)",
    )
    # ASSUMPTION: 0.95 m. The qbmoves hang under the top plate of the 1 m frame (001 §III);
    # their shafts sit ~50 mm below the top.
    base_height: float = quantity(
        0.95,
        unit="m",
        low=0.0,
        high=FRAME_SIZE,
        low_open=True,
        source="ASSUMPTION: under the top of the 1 m frame",
    )
    # ASSUMPTION: 0.215 m = ATI mini 45 (15.7 mm thick, datasheet; 91.7 g, 001 §IV-A.2) plus a
    # ~0.2 m SoftGripper (palm housing + 96 mm fingers leaning 30 deg, 001 §III-A).
    tool_length: float = quantity(
        0.215, unit="m", low=0.0, high=FRAME_SIZE, source="ASSUMPTION: F/T sensor + gripper"
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _legs_surround_the_platform(self) -> str | None:
        az = sorted(a % (2 * math.pi) for a in self.leg_azimuths)
        gaps = [az[1] - az[0], az[2] - az[1], az[0] + 2 * math.pi - az[2]]
        if min(gaps) >= _MIN_AZIMUTH_GAP and max(gaps) <= math.pi:
            return None
        return (
            f"leg azimuths (leg_azimuth_1, _2, _3) = "
            f"{tuple(round(a, 4) for a in self.leg_azimuths)} rad leave angular gaps "
            f"{tuple(round(g, 4) for g in gaps)} rad; every gap must be in "
            f"[{_MIN_AZIMUTH_GAP:.4f}, {math.pi:.4f}] rad (legs distinct and surrounding the "
            "platform, 001 §III-B). Use e.g. (0, 2 pi/3, 4 pi/3)."
        )

    @property
    def leg_azimuths(self) -> tuple[float, float, float]:
        """[rad] (phi_1, phi_2, phi_3) of the legs about z_B."""
        return (self.leg_azimuth_1, self.leg_azimuth_2, self.leg_azimuth_3)
