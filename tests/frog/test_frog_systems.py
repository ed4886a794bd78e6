"""FROG LeafSystems against hand calculations: CableTendon, SpoolMotor, GraspModeController."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant

from workbench.devices.frog.diagram import add_frog
from workbench.devices.frog.params.gripper import FrogParams
from workbench.devices.frog.systems.cable_tendon import CableTendon
from workbench.devices.frog.systems.grasp_mode_controller import GraspModeController
from workbench.devices.frog.systems.spool_motor import SpoolMotor

K_C = 400.0  # [N/m]
C_C = 0.2  # [N s/m]
RATIO = math.exp(0.075 * math.pi)  # 004 §II-E, mu = 0.075, theta = pi


@pytest.fixture(scope="module")
def frog_plant():
    plant = MultibodyPlant(1e-3)
    handles = add_frog(plant, flexure_stiffness=0.1, flexure_damping=0.0)
    plant.Finalize()
    return plant, handles


def _tendon(frog_plant, rest_length: float, damping: float = 0.0) -> CableTendon:
    plant, handles = frog_plant
    return CableTendon(plant, handles.guide_sections, [RATIO], K_C, damping, rest_length)


def _q(plant: MultibodyPlant, proximal: float, distal: float) -> np.ndarray:
    q = np.zeros(plant.num_positions())
    q[0::2], q[1::2] = proximal, distal  # joints: proximal, distal per finger (URDF order)
    return q


def _eval(tendon: CableTendon, q: np.ndarray, p: float, v=None, p_dot=None):
    ctx = tendon.CreateDefaultContext()
    v = np.zeros_like(q) if v is None else v
    tendon.get_plant_state_input_port().FixValue(ctx, np.concatenate([q, v]))
    tendon.get_spool_position_input_port().FixValue(ctx, [p])
    if p_dot is not None:
        tendon.get_spool_velocity_input_port().FixValue(ctx, [p_dot])
    return (
        tendon.get_tension_output_port().Eval(ctx),
        tendon.get_generalized_force_output_port().Eval(ctx),
        tendon.get_cable_position_output_port().Eval(ctx),
    )


def test_joint_order_is_proximal_distal_per_finger(frog_plant) -> None:
    plant, handles = frog_plant
    names = [
        plant.get_joint(j).name()
        for j in plant.GetJointIndices()
        if plant.get_joint(j).num_positions()
    ]
    assert names == list(handles.joint_names)
    assert names[:2] == ["finger0_proximal_flexure", "finger0_distal_flexure"]


def test_capstan_ratio_between_sections(frog_plant) -> None:
    plant, _ = frog_plant
    q = _q(plant, 0.3, 0.1)
    tendon = _tendon(frog_plant, rest_length=0.0)
    tension, _, _ = _eval(tendon, q, p=0.0)
    assert pytest.approx(1.2657, abs=1e-4) == RATIO  # e^(0.075 pi) = 1.26569, by hand
    assert tension[0] / tension[1] == pytest.approx(RATIO, rel=1e-12)
    assert tension[0] / tension[1] == pytest.approx(FrogParams().capstan_ratio, rel=1e-12)


def test_tension_is_stiffness_times_stretch_plus_damping(frog_plant) -> None:
    plant, _ = frog_plant
    q = _q(plant, 0.2, 0.05)
    length = float(_tendon(frog_plant, 0.0).path_lengths(q).sum())
    tendon = _tendon(frog_plant, rest_length=length + 0.010, damping=C_C)
    # p = 25 mm wound, 10 mm slack: stretch 15 mm -> 400 N/m * 0.015 m = 6 N (v = 0)
    tension, _, cable = _eval(tendon, q, p=0.025)
    assert tension[0] == pytest.approx(6.0, rel=1e-9)
    assert cable[0] == 0.025
    # + c_c * p_dot with the spool winding at 72.3 mm/s (2 pi rad/s on 11.5 mm)
    tension, _, _ = _eval(tendon, q, p=0.025, p_dot=2 * math.pi * 11.5e-3)
    assert tension[0] == pytest.approx(6.0 + C_C * 2 * math.pi * 11.5e-3, rel=1e-9)
    # paying out fast while taut: the damping cannot make a cable push (T >= 0)
    tension, _, _ = _eval(tendon, q, p=0.025, p_dot=-1e3)
    assert np.all(tension == 0.0)


def test_slack_cable_has_no_tension_and_no_force(frog_plant) -> None:
    plant, _ = frog_plant
    q = _q(plant, 0.2, 0.05)
    length = float(_tendon(frog_plant, 0.0).path_lengths(q).sum())
    tendon = _tendon(frog_plant, rest_length=length + 0.010, damping=C_C)
    v = np.full(plant.num_velocities(), 5.0)  # even when the fingers move fast
    tension, force, _ = _eval(tendon, q, p=0.009, v=v, p_dot=1.0)
    assert np.all(tension == 0.0)
    assert np.all(force == 0.0)


@pytest.mark.parametrize(("proximal", "distal"), [(0.0, 0.0), (0.35, 0.2), (0.6, 0.9)])
def test_generalized_force_is_virtual_work_of_path_length(frog_plant, proximal, distal) -> None:
    """tau = -sum_s T_s dL_s/dq, the gradient taken by central finite differences."""
    plant, _ = frog_plant
    rng = np.random.default_rng(7)
    q = _q(plant, proximal, distal) + rng.uniform(0, 0.05, plant.num_positions())
    tendon = _tendon(frog_plant, rest_length=0.0)
    tension, force, _ = _eval(tendon, q, p=0.0)
    h = 1e-6
    grad = np.zeros((2, q.size))
    for j in range(q.size):
        dq = np.zeros_like(q)
        dq[j] = h
        grad[:, j] = (tendon.path_lengths(q + dq) - tendon.path_lengths(q - dq)) / (2 * h)
    expected = -(tension @ grad)
    np.testing.assert_allclose(force, expected, rtol=1e-6, atol=1e-9)
    # each finger's proximal flexure is closed by the cable (negative dL/dq: closing shortens it)
    assert np.all(force[0::2] > 0)


def test_open_pose_moment_arms_match_004_geometry(frog_plant) -> None:
    """At the open pose (lean pi/6) a finger traverse shortens the bottom section by
    2 cos(3 pi / 10) * l1 * cos(pi / 6) per radian of proximal flexure (004 §II-E, eqs. 1-3)."""
    plant, _ = frog_plant
    grad = _tendon(frog_plant, 0.0).path_gradients(np.zeros(plant.num_positions()))
    radial = 2 * math.cos(3 * math.pi / 10)
    np.testing.assert_allclose(grad[0, 0::2], -radial * 31e-3 * math.cos(math.pi / 6), rtol=1e-8)
    np.testing.assert_allclose(grad[1, 0::2], -radial * 73e-3 * math.cos(math.pi / 6), rtol=1e-8)
    np.testing.assert_allclose(grad[0, 1::2], 0.0, atol=1e-15)  # bottom guides below distal joint
    np.testing.assert_allclose(grad[1, 1::2], -radial * 28e-3 * math.cos(math.pi / 6), rtol=1e-8)


def test_tendon_rejects_bad_arguments(frog_plant) -> None:
    plant, handles = frog_plant
    with pytest.raises(ValueError, match="capstan_ratios"):
        CableTendon(plant, handles.guide_sections, [0.5], K_C, 0.0, 0.0)
    with pytest.raises(ValueError, match="stiffness"):
        CableTendon(plant, handles.guide_sections, [RATIO], 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="section"):
        CableTendon(plant, [handles.guide_sections[0][:1]], [], K_C, 0.0, 0.0)


# --- spool motor ------------------------------------------------------------------------------

R = 11.5e-3  # [m] 004 §II-A
DT = 1e-3


def _motor_step(motor: SpoolMotor, limit: float, tension: float, p0: float = 0.1):
    ctx = motor.CreateDefaultContext()
    ctx.SetDiscreteState(0, [p0])
    motor.get_tension_limit_input_port().FixValue(ctx, [limit])
    motor.get_tension_input_port().FixValue(ctx, [tension])
    update = motor.EvalUniquePeriodicDiscreteUpdate(ctx)
    torque = motor.get_motor_torque_output_port().Eval(ctx)[0]
    return update.get_vector(0).GetAtIndex(0), update.get_vector(1).GetAtIndex(0), torque


def test_spool_winds_at_commanded_speed_below_the_limit() -> None:
    motor = SpoolMotor(spool_radius=R, speed=2 * math.pi, cable_stiffness=K_C, period=DT)
    p, rate, torque = _motor_step(motor, limit=10.0, tension=2.0)
    assert p - 0.1 == pytest.approx(2 * math.pi * R * DT, rel=1e-12)  # 72.26 um per ms
    assert rate == pytest.approx(2 * math.pi * R, rel=1e-12)
    assert torque == pytest.approx(2.0 * R, rel=1e-12)  # T r


def test_spool_slows_near_the_limit_and_is_back_driven_above_it() -> None:
    motor = SpoolMotor(spool_radius=R, speed=2 * math.pi, cable_stiffness=K_C, period=DT, gain=0.5)
    p, _, _ = _motor_step(motor, limit=10.0, tension=9.99)
    assert p - 0.1 == pytest.approx(0.5 * 0.01 / K_C, rel=1e-12)  # 12.5 um < 72 um
    p, rate, torque = _motor_step(motor, limit=10.0, tension=12.0)
    assert p - 0.1 == pytest.approx(-0.5 * 2.0 / K_C, rel=1e-12)  # pays out 2.5 mm
    assert rate < 0
    assert torque == pytest.approx(12.0 * R)


@pytest.mark.parametrize("finger_stiffness_ratio", [1.0, 0.3])
def test_tension_limit_respected_against_a_stalled_finger(finger_stiffness_ratio: float) -> None:
    """Closed loop with T = k (p - p_taut), k <= k_c: T rises to f and never exceeds it."""
    motor = SpoolMotor(spool_radius=R, speed=2 * math.pi, cable_stiffness=K_C, period=DT)
    k = finger_stiffness_ratio * K_C
    p, limit, history = 0.0, 10.0, []
    for _ in range(3000):
        tension = max(0.0, k * (p - 0.01))
        history.append(tension)
        p += motor.step(limit, tension)
    assert max(history) <= limit * (1 + 1e-12)
    assert history[-1] == pytest.approx(limit, rel=1e-6)


def test_spool_motor_rejects_bad_arguments() -> None:
    with pytest.raises(ValueError, match="spool_radius"):
        SpoolMotor(spool_radius=0.0, speed=1.0, cable_stiffness=K_C, period=DT)
    with pytest.raises(ValueError, match="gain"):
        SpoolMotor(spool_radius=R, speed=1.0, cable_stiffness=K_C, period=DT, gain=1.5)


# --- grasp-mode controller ---------------------------------------------------------------------


def _limit(controller: GraspModeController, p: float) -> float:
    ctx = controller.CreateDefaultContext()
    controller.get_cable_position_input_port().FixValue(ctx, [p])
    return controller.get_tension_limit_output_port().Eval(ctx)[0]


def test_hard_mode_is_f_max() -> None:
    assert _limit(GraspModeController("hard"), 0.123) == 10.0  # 004 §II-C


def test_soft_mode_is_f_nc_plus_c_plus_eps() -> None:
    table_p, table_f = [0.0, 0.1, 0.2], [0.0, 1.0, 2.0]
    controller = GraspModeController("soft", table_position=table_p, table_tension=table_f)
    assert _limit(controller, 0.15) == pytest.approx(1.5 + 0.3 + 0.1, rel=1e-12)
    assert _limit(controller, 0.5) == pytest.approx(2.0 + 0.4, rel=1e-12)  # held past the table
    capped = GraspModeController("soft", f_max=2.0, table_position=table_p, table_tension=table_f)
    assert _limit(capped, 0.2) == 2.0


def test_controller_rejects_bad_input() -> None:
    with pytest.raises(ValueError, match="mode = 'medium' is unknown"):
        GraspModeController("medium")
    with pytest.raises(ValueError, match="no-contact table"):
        GraspModeController("soft")
    with pytest.raises(ValueError, match="strictly increasing"):
        GraspModeController("soft", table_position=[0.0, 0.0], table_tension=[0.0, 1.0])
