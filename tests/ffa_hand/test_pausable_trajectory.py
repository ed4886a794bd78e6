"""The task-clock trajectory of the closed-loop lift (issue 9): identity without a hold, a
pause that lags the clock by the hold's length, a rewind to the start, consistent velocity."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from workbench.devices.ffa_hand.systems.pausable_trajectory import PausableTrajectory
from workbench.physics.min_jerk import min_jerk_quintic

H = 1e-3
RISE = min_jerk_quintic([0.1], [0.15], 1.0, t0=0.2).trajectory  # 50 mm in 1 s from t = 0.2 s
# [m/s] the velocity output uses the rate of the coming step, which the position shows one step
# later: a mismatch up to peak speed x rate change per step = 1.875 x 0.05 m/s x (H / 0.1 s)
V_TOL = 1.1 * 1.875 * 0.05 * H / 0.1


def _run(hold_times, hold_values, t_end, rewind=False):
    """Simulate the clock under a zero-order-hold ``hold`` signal; logs every step."""
    builder = DiagramBuilder()
    hold = PiecewisePolynomial.ZeroOrderHold(list(hold_times), np.array([hold_values], float))
    src = builder.AddSystem(TrajectorySource(hold))
    clock = builder.AddSystem(PausableTrajectory(RISE, ramp_time=0.1, period=H, rewind=rewind))
    builder.Connect(src.get_output_port(), clock.get_hold_input_port())
    state = LogVectorOutput(clock.get_state_output_port(), builder, H)
    tau = LogVectorOutput(clock.get_task_time_output_port(), builder, H)
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(t_end)
    ctx = sim.get_context()
    log = state.FindLog(ctx)
    return log.sample_times(), log.data(), tau.FindLog(ctx).data()[0]


def test_without_a_hold_it_is_the_trajectory():
    t, x, tau = _run([0.0, 2.0], [0.0, 0.0], 1.5)
    np.testing.assert_allclose(tau, t, atol=1e-12)
    inside = (t >= 0.2) & (t <= 1.2)
    q = np.array([RISE.value(s)[0, 0] for s in t[inside]])
    v = np.array([RISE.EvalDerivative(s, 1)[0, 0] for s in t[inside]])
    np.testing.assert_allclose(x[0, inside], q, atol=1e-12)
    np.testing.assert_allclose(x[1, inside], v, atol=1e-12)
    assert x[0, 0] == pytest.approx(0.1) and x[0, -1] == pytest.approx(0.15)
    assert x[1, 0] == 0.0 and x[1, -1] == 0.0  # at rest outside the span


def test_a_pause_lags_the_clock_by_the_hold_and_keeps_velocity_consistent():
    # hold from 0.4 to 0.7 s: ramp down 0.1 s, stop, ramp up 0.1 s -> lag = 0.05 + 0.2 + 0.05
    t, x, tau = _run([0.0, 0.4, 0.7, 3.0], [0.0, 1.0, 0.0, 0.0], 1.8)
    lag = t - tau
    assert lag[-1] == pytest.approx(0.3, abs=2 * H)
    stopped = (t > 0.5 + 2 * H) & (t < 0.7)
    assert np.ptp(tau[stopped]) < 1e-9  # the clock stands still
    assert np.all(np.abs(x[1, stopped]) < 1e-12)
    assert np.all(np.diff(tau) >= -1e-12)  # a pause never runs the clock back
    # the velocity output is the derivative of the position output (central differences)
    dq = np.gradient(x[0], t)
    np.testing.assert_allclose(dq[5:-5], x[1, 5:-5], atol=V_TOL)
    assert x[0, -1] == pytest.approx(0.15)  # the lift still completes (tau past 1.2 s)


def test_a_rewind_runs_back_to_the_start_then_lifts_again():
    # a 20 ms hold pulse at 0.5 s, 0.3 s into the rise: the rewind completes anyway
    t, x, tau = _run([0.0, 0.5, 0.52, 4.0], [0.0, 1.0, 0.0, 0.0], 2.5, rewind=True)
    after = t > 0.5
    assert tau[after].min() == pytest.approx(0.2, abs=1e-12)  # back at the rise's start
    k = int(np.argmin(np.where(after, tau, np.inf)))
    assert x[0, k] == pytest.approx(0.1, abs=1e-9)  # the lift back at its start height
    assert np.all(np.diff(tau[k:]) >= -1e-12) and tau[-1] > 1.2  # then lifts again, to the end
    assert x[0, -1] == pytest.approx(0.15)
    dq = np.gradient(x[0], t)
    np.testing.assert_allclose(dq[5:-5], x[1, 5:-5], atol=V_TOL)


def test_a_rewind_after_the_end_starts_down_at_once():
    # the rise ends at 1.2 s; a hold at 1.6 s must start the descent within the ramp, not after
    # running the clock back through the 0.4 s the reference already stood at the top
    t, x, tau = _run([0.0, 1.6, 1.62, 5.0], [0.0, 1.0, 0.0, 0.0], 2.0, rewind=True)
    at = np.flatnonzero(t >= 1.6)[0]
    assert tau[at + 2] <= 1.2 + 1e-12  # set back to the end at once
    moving = np.flatnonzero((t > 1.6) & (x[0] < 0.15 - 1e-6))
    assert moving.size and t[moving[0]] < 1.6 + 0.1  # down within one ramp


def test_bad_arguments():
    with pytest.raises(ValueError, match="ramp_time"):
        PausableTrajectory(RISE, ramp_time=0.0)
    with pytest.raises(ValueError, match="column"):
        PausableTrajectory(
            PiecewisePolynomial.ZeroOrderHold([0.0, 1.0], np.ones((2, 2))).Transpose()
        )
