"""Closed-loop grip-state feedback (issue 9): the windowed estimator, the slip supervisor on a
scripted slip, the regulator set point as an input, and the loop on the grasp-and-lift rig with
a scripted predictor."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from workbench.devices.ffa_hand.params.objects import ffa_object
from workbench.devices.ffa_hand.rigs.grasp_lift import GraspLiftConfig, run_grasp_lift
from workbench.devices.ffa_hand.systems.grip_pressure_supervisor import SlipPressureSupervisor
from workbench.devices.ffa_hand.systems.grip_state_estimator import UNKNOWN, GripStateEstimator
from workbench.physics.pneumatic_chamber import PneumaticChambers
from workbench.physics.pneumatics import PneumaticSupply, SolenoidValve


def test_supervisor_steps_up_on_a_confirmed_slip_and_never_down() -> None:
    """Scripted grip states: a single slipping sample does nothing; three in a row step
    50 -> 80 kPa; the hold-off blocks the next step for 0.2 s; then 80 -> 120 kPa; stable
    samples afterwards keep 120 kPa."""
    sup = SlipPressureSupervisor(confirm=3, hold_off=0.2, period=0.01)
    x = np.array([0.0, 0.0, np.inf])
    levels = []
    script = [0] * 5 + [2] + [0] * 3 + [2] * 3 + [2] * 15 + [2] * 10 + [0] * 10
    for g in script:
        x = sup.step(x, g)
        levels.append(sup.levels[int(x[0])])
    levels = np.array(levels)
    assert np.all(levels[:11] == 50e3)  # one slipping sample (index 5) is not enough
    assert levels[11] == 80e3  # the third consecutive slipping sample (index 11)
    # hold-off: 0.2 s = 20 samples after the step, though slipping continues
    assert np.all(levels[11:31] == 80e3)
    assert levels[31] == 120e3
    assert np.all(levels[31:] == 120e3)
    assert np.all(np.diff(levels) >= 0)


def test_supervisor_ignores_slips_before_arm_time_and_holds_the_lift_after_a_step() -> None:
    """Constant SLIPPING from t = 0 with arm_time 0.1 s: the first step comes on the third armed
    sample (the update at t = 0.12 s, which a logger sees from its next sample, 0.13 s: Drake
    publishes a time's loggers before that time's discrete updates), the second 0.2 s later;
    hold_lift is 1 for the 0.2 s after each step."""
    builder = DiagramBuilder()
    src = builder.AddSystem(ConstantVectorSource([2.0]))
    sup = builder.AddSystem(SlipPressureSupervisor(confirm=3, hold_off=0.2, arm_time=0.1))
    builder.Connect(src.get_output_port(), sup.get_grip_state_input_port())
    p_log = LogVectorOutput(sup.get_supply_pressure_output_port(), builder, 0.01)
    h_log = LogVectorOutput(sup.get_hold_lift_output_port(), builder, 0.01)
    sim = Simulator(builder.Build())
    sim.AdvanceTo(0.8)
    ctx = sim.get_context()
    t = p_log.FindLog(ctx).sample_times()
    p, hold = p_log.FindLog(ctx).data()[0], h_log.FindLog(ctx).data()[0]
    first = t[np.argmax(p > 50e3)]
    second = t[np.argmax(p > 80e3)]
    assert first == pytest.approx(0.13) and second == pytest.approx(0.33)
    assert p[-1] == 120e3
    np.testing.assert_array_equal(hold, ((t >= 0.13 - 1e-9) & (t < 0.53 - 1e-9)).astype(float))
    assert (
        SlipPressureSupervisor(arm_time=0.1).step(np.array([0.0, 0.0, np.inf]), 2, 0.05)[1] == 0.0
    )  # a slip before arm_time is not counted


def test_supervisor_errors() -> None:
    with pytest.raises(ValueError, match="levels"):
        SlipPressureSupervisor(levels=(80e3, 50e3))
    with pytest.raises(ValueError, match="confirm"):
        SlipPressureSupervisor(confirm=0)
    with pytest.raises(ValueError, match="hold_off"):
        SlipPressureSupervisor(hold_off=-1.0)
    with pytest.raises(ValueError, match="arm_time"):
        SlipPressureSupervisor(arm_time=float("nan"))


def test_estimator_waits_for_a_full_window_then_predicts_on_it() -> None:
    """The predictor sees the last 50 samples oldest first; before the window is full the state
    is UNKNOWN."""
    seen = []

    def predictor(window: np.ndarray) -> np.ndarray:
        seen.append(window.copy())
        # "slipping" when the newest sample's first taxel is above 1 V
        return np.array([0.0, 0.0, 1.0]) if window[-1, 0] > 1.0 else np.array([1.0, 0.0, 0.0])

    builder = DiagramBuilder()
    t = np.arange(0.0, 1.0, 0.01)
    values = np.zeros((20, t.size))
    values[0] = np.where(t >= 0.7, 2.0, 0.5)
    values[1] = t  # a ramp to check the ordering
    src = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(t, values)))
    est = builder.AddSystem(GripStateEstimator(predictor))
    builder.Connect(src.get_output_port(), est.get_taxel_voltage_input_port())
    log = LogVectorOutput(est.get_grip_state_output_port(), builder, 0.01)
    sim = Simulator(builder.Build())
    sim.AdvanceTo(0.95)
    states = log.FindLog(sim.get_context()).data()[0]
    times = log.FindLog(sim.get_context()).sample_times()
    assert np.all(states[times < 0.49] == UNKNOWN)
    assert np.all(states[(times > 0.51) & (times < 0.7)] == 0)
    assert np.all(states[times > 0.72] == 2)
    np.testing.assert_allclose(np.diff(seen[0][:, 1]), 0.01, atol=1e-12)  # oldest first
    with pytest.raises(ValueError, match="predictor"):
        GripStateEstimator("not callable")  # type: ignore[arg-type]


def test_chamber_follows_a_regulator_set_point_input() -> None:
    """With supply_pressure_input, an open inlet fills the chamber to the set point, and a higher
    set point fills it further (the fixed supply is ignored)."""
    builder = DiagramBuilder()
    ch = builder.AddSystem(
        PneumaticChambers(
            [20e-6],
            [0.0],
            PneumaticSupply(supply_pressure=200e3),
            SolenoidValve(),
            supply_pressure_input=True,
        )
    )
    set_point = builder.AddSystem(
        TrajectorySource(
            PiecewisePolynomial.ZeroOrderHold([0.0, 1.0, 2.0], np.array([[50e3, 80e3, 80e3]]))
        )
    )
    builder.Connect(set_point.get_output_port(), ch.get_supply_pressure_input_port())
    for port, value in (
        (ch.get_valve_command_input_port(), [1.0, 0.0]),
        (ch.get_joint_angle_input_port(), [0.0]),
        (ch.get_joint_velocity_input_port(), [0.0]),
    ):
        builder.Connect(builder.AddSystem(ConstantVectorSource(value)).get_output_port(), port)
    log = LogVectorOutput(ch.get_chamber_pressure_output_port(), builder, 0.01)
    sim = Simulator(builder.Build())
    sim.AdvanceTo(2.0)
    p = log.FindLog(sim.get_context()).data()[0]
    t = log.FindLog(sim.get_context()).sample_times()
    assert p[np.argmin(abs(t - 0.99))] == pytest.approx(50e3, rel=0.01)
    assert p[-1] == pytest.approx(80e3, rel=0.01)
    assert p.max() <= 80e3 + 1.0
    fixed = PneumaticChambers([20e-6], [0.0])
    with pytest.raises(RuntimeError, match="supply_pressure_input"):
        fixed.get_supply_pressure_input_port()


def test_closed_loop_rig_raises_the_supply_on_a_scripted_slip() -> None:
    """The loop on the grasp-and-lift rig with a scripted predictor that reports slipping once
    the lift has started (t >= 1.8 s): the set point starts at 50 kPa and steps to 80 and
    120 kPa (hold-off 0.2 s), and the active chambers follow it."""
    clock = {"n": 0}

    def scripted(window: np.ndarray) -> np.ndarray:
        clock["n"] += 1  # one call per 10 ms sample after the window filled (t = 0.49 s on)
        t = 0.49 + 0.01 * (clock["n"] - 1)
        return np.array([0.0, 0.0, 1.0]) if t >= 1.8 else np.array([1.0, 0.0, 0.0])

    can = ffa_object(6)
    cfg = GraspLiftConfig(obj=can.spec, pose=can.pose, supply_pressure=50e3)
    r = run_grasp_lift(cfg, predictor=scripted)
    assert r.supply_set_point is not None and r.grip_state is not None
    before = r.time < 1.8
    assert np.all(r.supply_set_point[before] == 50e3)
    assert r.supply_set_point[-1] == 120e3
    assert set(np.unique(r.supply_set_point)) == {50e3, 80e3, 120e3}
    assert r.chamber_pressure[before & (r.time > 1.5)].max() <= 50e3 + 100.0
    assert r.chamber_pressure[-1].max() > 100e3  # filling toward 120 kPa at the end


def test_closed_loop_rig_sets_the_object_down_and_lifts_again_on_a_scripted_slip() -> None:
    """on_slip="set_down" with a scripted slip 0.1 s into the lift, one step 50 -> 120 kPa: the
    lift's task clock runs back to the lift's start, waits, then completes; the trial runs past
    the nominal end so that the hold lifted is as long as without the set-down; the phases follow
    the task clock. The drink can is lifted."""
    clock = {"n": 0}

    def scripted(window: np.ndarray) -> np.ndarray:
        clock["n"] += 1
        t = 0.49 + 0.01 * (clock["n"] - 1)
        return np.array([0.0, 0.0, 1.0]) if abs(t - 1.9) < 0.005 else np.array([1.0, 0.0, 0.0])

    can = ffa_object(6)
    cfg = GraspLiftConfig(obj=can.spec, pose=can.pose, supply_pressure=50e3)
    with pytest.raises(ValueError, match="on_slip"):
        run_grasp_lift(cfg, predictor=scripted, on_slip="drop")
    with pytest.raises(ValueError, match="needs a predictor"):
        run_grasp_lift(cfg, on_slip="set_down")
    with pytest.raises(ValueError, match="need a predictor"):
        run_grasp_lift(cfg, supervisor={"confirm": 1})
    r = run_grasp_lift(
        cfg,
        predictor=scripted,
        supervisor={"levels": (50e3, 120e3), "confirm": 1, "arm_time": cfg.lift_start},
        on_slip="set_down",
    )
    assert r.task_time is not None
    step = r.time[np.argmax(r.supply_set_point > 50e3)]
    assert step == pytest.approx(1.91, abs=0.011)
    after = r.time > step
    # back down (the 10 ms log may miss the instant at the start: within 10 ms of it, with the
    # rate ramping at 10 /s, the clock moves <= 10 /s x (0.01 s)^2 / 2 = 0.5 ms)
    assert r.task_time[after].min() == pytest.approx(cfg.lift_start, abs=1e-3)
    assert r.task_time[-1] == pytest.approx(cfg.duration, abs=0.011)  # same end in task time
    assert r.time[-1] > cfg.duration + 0.2  # the set-down took real time
    assert not r.truncated
    rise = r.object_position[:, 2] - r.object_position[0, 2]
    down = after & (r.task_time < cfg.lift_start + 1e-3)
    assert rise[down].max() < 2e-3  # the can was back on the table (it had risen < 1 mm)
    assert r.success and rise[r.phase == 2].min() > 0.04  # then lifted and held

    # "pause": the clock stands still while the chambers fill, then the lift completes
    clock["n"] = 0
    p = run_grasp_lift(
        cfg,
        predictor=scripted,
        supervisor={"levels": (50e3, 120e3), "confirm": 1, "arm_time": cfg.lift_start},
        on_slip="pause",
    )
    assert p.task_time is not None and not p.truncated
    held = (p.time > step + 0.12) & (p.time < step + 0.2)  # after the 0.1 s ramp, in the hold
    assert np.ptp(p.task_time[held]) < 1e-9
    assert np.all(np.diff(p.task_time) >= -1e-12)  # a pause never runs the clock back
    # the clock lags by the hold: ramp down 0.05 s + stop 0.1 s + ramp up 0.05 s = 0.2 s, so the
    # last sample (0.01 s before the end) comes 0.2 s later than without feedback
    assert p.time[-1] == pytest.approx(cfg.duration - 0.01 + 0.2, abs=0.015)
    assert p.success
