"""Static-displacement rig (001 §IV-B): simulated plant force vs K_C dx (001 eqs. 4, 7, 10)."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from workbench.devices.softdelta import kinematics as kin
from workbench.devices.softdelta.diagram import SoftDeltaConfig, build_softdelta_diagram
from workbench.devices.softdelta.params.delta import GRASP_Q
from workbench.devices.softdelta.params.qbmove import spring_torque
from workbench.devices.softdelta.rigs.displacement import (
    DisplacementResult,
    DisplacementRigConfig,
    build_displacement_diagram,
    static_displacement_test,
)

STEP = 1e-3  # [m] small offsets: +-x, +-z (central differences cancel the quadratic term)
SMALL = np.array([[STEP, 0, 0], [-STEP, 0, 0], [0, 0, STEP], [0, 0, -STEP]])
STIFF = 0.9  # [rad] preset near saturation (83.5 N m/rad)


@functools.cache
def _small(robot: str, preset: float) -> DisplacementResult:
    return static_displacement_test(SoftDeltaConfig(robot=robot, preset=preset), SMALL)


def _central(r: DisplacementResult) -> tuple[np.ndarray, np.ndarray]:
    """(measured central difference, actual displacement) for the x and z pairs."""
    return (r.measured[0::2] - r.measured[1::2]) / 2, (
        r.displacement[0::2] - r.displacement[1::2]
    ) / 2


@pytest.mark.parametrize(
    "robot, preset",
    [("soft", 0.0), ("soft", STIFF), ("rigid", 0.0)],
    ids=["soft", "stiff", "rigid"],
)
def test_linear_response_is_k_c_with_the_arms_weight(robot: str, preset: float) -> None:
    r = _small(robot, preset)
    assert np.all(np.abs(r.reference_force) < 1e-3)  # the command alone holds the loaded pose
    f, dx = _central(r)
    k_arms = r.stiffness_with_arms
    # central differences of the plant against eq. 4 with the arm gravity folded in: the
    # remaining error is the cubic term and SAP's constraint regularisation
    np.testing.assert_allclose(f, dx @ k_arms.T, rtol=2e-3, atol=2e-3 * np.abs(f).max())
    # 001 eq. 4 as printed (massless links) is off by what the arms' weight adds: its error is
    # several times that of the extended model (measured: soft 4.5 % vs 0.02 % of the force,
    # stiff 0.16 % vs 0.04 %)
    gap_printed = np.abs(f - dx @ r.stiffness.T).max()
    gap_arms = np.abs(f - dx @ k_arms.T).max()
    assert gap_printed > 3.0 * gap_arms
    assert np.all(r.settling < 1e-3)


def test_soft_arm_gravity_is_a_few_percent_of_the_vsa_stiffness() -> None:
    r = _small("soft", 0.0)
    # the loaded soft VSA: sigma = a k cosh(...) ~ 7.2 N m/rad at the grasp pose (0.0333 unloaded)
    assert 5.0 < r.joint_stiffness[0] < 10.0
    ratio = r.arm_gravity_stiffness / r.joint_stiffness
    assert np.all((ratio > 0.01) & (ratio < 0.1))


def test_hold_command_balances_the_springs_and_gravity() -> None:
    delta = build_softdelta_diagram(SoftDeltaConfig(preset=0.4))
    command = delta.hold_command(GRASP_Q)
    q_eq, pre = command[0::2], command[1::2]
    tau = spring_torque(np.full(3, GRASP_Q), q_eq + pre, q_eq - pre, delta.config.qbmove)
    np.testing.assert_allclose(tau, delta.hold_torque(GRASP_Q), rtol=1e-9)
    assert np.all(pre == 0.4)
    rigid = build_softdelta_diagram(SoftDeltaConfig(robot="rigid"))
    q_d = rigid.hold_command(GRASP_Q)[:3]
    np.testing.assert_allclose(rigid.config.kp * (q_d - GRASP_Q), rigid.hold_torque(GRASP_Q))


def test_model_error_grows_with_displacement() -> None:
    diagonal = np.array([[d, d, 0.0] for d in (0.01, 0.02, 0.03, 0.04)])  # 14 .. 57 mm
    r = static_displacement_test(SoftDeltaConfig(), diagonal)
    np.testing.assert_allclose(r.distance, np.hypot(diagonal[:, 0], diagonal[:, 1]))
    assert np.all(np.diff(r.metric) > 0.0)  # 001 §IV-B: grows with the displacement
    assert np.all(np.diff(r.metric_with_arms) > 0.0)
    # the restoring force opposes the displacement: the rig pushes along +dx
    assert np.all(np.einsum("ij,ij->i", r.measured, diagonal) > 0.0)
    # nearly linear near the pose (measured 4.1 % at 14 mm), then the sinh springs stiffen: the
    # corner error is many times the first (measured 0.03 N -> 1.24 N, 29 % of the force)
    f_xy = np.linalg.norm(r.measured[:, :2], axis=1)
    assert r.metric_with_arms[0] < 0.05 * f_xy[0]
    assert r.metric_with_arms[-1] > 10.0 * r.metric_with_arms[0]


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"displacements": np.zeros((3, 2))}, "displacements"),
        ({"displacements": np.array([[np.nan, 0, 0]])}, "displacements"),
        ({"displacements": np.zeros((1, 3)), "settle_time": 0.05}, "settle_time"),
    ],
)
def test_bad_input_is_rejected(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        static_displacement_test(SoftDeltaConfig(), **kwargs)


def test_unreachable_offset_is_rejected_before_simulating() -> None:
    with pytest.raises(kin.UnreachablePose):
        static_displacement_test(SoftDeltaConfig(), np.array([[0.0, 0.0, -0.5]]))


def test_rig_settings_belong_to_the_rig_not_the_device() -> None:
    fields = set(SoftDeltaConfig.__dataclass_fields__)
    assert not any("rig" in name for name in fields)
    with pytest.raises(ValueError, match=r"DisplacementRigConfig.stiffness = 0.0 N/m is outside"):
        DisplacementRigConfig(stiffness=0.0)
    with pytest.raises(ValueError, match=r"DisplacementRigConfig.damping = nan N s/m"):
        DisplacementRigConfig(damping=float("nan"))
    # the robot alone has no rig actuators; the rig adds one PD actuator per platform coordinate
    alone = build_softdelta_diagram(SoftDeltaConfig())
    assert alone.plant.num_actuators() == 3
    rigged = build_displacement_diagram(SoftDeltaConfig(), DisplacementRigConfig(stiffness=2e5))
    assert rigged.plant.num_actuators() == 6
    for joint in rigged.delta.platform_joints:
        gains = rigged.plant.GetJointActuatorByName(f"{joint.name()}_rig").get_controller_gains()
        assert (gains.p, gains.d) == (2e5, 1e3)


@pytest.mark.parametrize("robot", ["soft", "rigid"])
def test_ports_are_named_by_their_owner(robot: str) -> None:
    def names(d, kind: str) -> set[str]:
        n = getattr(d.diagram, f"num_{kind}_ports")()
        return {getattr(d.diagram, f"get_{kind}_port")(i).get_name() for i in range(n)}

    command = "softdelta.equilibrium_preset" if robot == "soft" else "softdelta.desired_state"
    outputs = {
        "softdelta.joint_state",
        "softdelta.platform_position",
        "softdelta.joint_stiffness",
        "softdelta.joint_torque",
        "softdelta.plant_state",
    }
    alone = build_softdelta_diagram(SoftDeltaConfig(robot=robot))
    assert names(alone, "input") == {command, "softdelta.platform_force"}
    assert names(alone, "output") == outputs
    rigged = build_displacement_diagram(SoftDeltaConfig(robot=robot))
    assert names(rigged, "input") == {
        command,
        "softdelta.platform_force",
        "displacement_rig.position",
    }
    assert names(rigged, "output") == outputs | {"displacement_rig.force"}
