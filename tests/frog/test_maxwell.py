"""Maxwell flexure (004 §II-B): LeafSystem vs analytic solution, rig, identification, analysis."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from workbench.core.cli import main
from workbench.devices.frog.maxwell_id import (
    RECOVERY_TOLERANCES,
    identify_maxwell,
    linearity_limit,
    mean_squared_error,
    quasi_static_time_constant,
    reaction_torque,
    recovery_errors,
)
from workbench.devices.frog.params.flexure import (
    FROG_DISTAL_FLEXURE,
    FROG_FLEXURE_NOMINAL,
    FROG_FLEXURE_STIFFNESS_SCALE,
    FROG_PROXIMAL_FLEXURE,
    MaxwellParams,
)
from workbench.devices.frog.rigs.torsion_tester import (
    ChirpSignal,
    StaircaseSignal,
    StepSignal,
    TorsionTester,
)
from workbench.devices.frog.systems.maxwell_joint import MaxwellJoints

P = MaxwellParams()
QUICK_RATE = 10.0  # [Hz] the analysis' quick sampling
STEP_MSE_BOUND = 1.3e-5  # [N^2 m^2] paper 1.2e-5 + the analysis' tolerance


def _hand_step_torque(p: MaxwellParams, t: float, q0: float) -> float:
    """tau(t) = -(k_eq + sum k_i e^{-t/tau_i}) q0, typed out from 004 §II-B's model."""
    return (
        -(
            p.k_eq
            + sum(k * math.exp(-t / tau) for k, tau in zip(p.k_branch, p.tau_branch, strict=True))
        )
        * q0
    )


# --- (a) the LeafSystem
@pytest.mark.parametrize("h", [1e-3, 0.01, 0.25, 2.0])
def test_step_response_is_the_analytic_solution(h: float) -> None:
    q0 = 0.7
    system = MaxwellJoints(P, h)
    context = system.CreateDefaultContext()
    system.get_joint_position_input_port().FixValue(context, [q0])
    torque = system.get_torque_output_port()
    assert torque.Eval(context)[0] == pytest.approx(-P.instantaneous_stiffness * q0, rel=1e-12)
    simulator = Simulator(system, context)
    for m in (1, 3, 10, 57, 400):
        simulator.AdvanceTo(m * h)
        expected = _hand_step_torque(P, m * h, q0)
        assert torque.Eval(context)[0] == pytest.approx(expected, rel=1e-9), (h, m)


def test_pd_target_reproduces_torque_without_feedthrough() -> None:
    params = [P, dataclasses.replace(P, rest_angle=0.2, k_eq=0.1, knee_stiffening=0.0)]
    system = MaxwellJoints(params, 0.05)
    context = system.CreateDefaultContext()
    q = np.array([0.4, -0.3])
    system.get_joint_position_input_port().FixValue(context, q)
    Simulator(system, context).AdvanceTo(1.3)
    system.get_joint_position_input_port().FixValue(context, [0.9, 0.1])  # state from older q
    q = np.array([0.9, 0.1])
    kp = system.instantaneous_stiffness
    np.testing.assert_allclose(kp, [0.137, 0.177], rtol=1e-12)
    pd = kp * (system.get_pd_target_output_port().Eval(context) - q)
    np.testing.assert_allclose(pd, system.get_torque_output_port().Eval(context), rtol=1e-12)
    # hand: -k_eq (q - q_r) - sum k_i (q - x_i) with the branch positions in the context
    x = system.branch_positions(context)
    hand = [
        -p.k_eq * (qj - p.rest_angle) - np.dot(p.k_branch, qj - xj)
        for p, qj, xj in zip(params, q, x, strict=True)
    ]
    np.testing.assert_allclose(system.get_torque_output_port().Eval(context), hand, rtol=1e-12)
    u = system.get_joint_position_input_port().get_index()
    assert system.HasDirectFeedthrough(u, system.get_torque_output_port().get_index())
    assert not system.HasDirectFeedthrough(u, system.get_pd_target_output_port().get_index())
    assert system.HasDirectFeedthrough(u, system.get_knee_torque_output_port().get_index())


def test_relaxed_state_leaves_only_the_equilibrium_spring() -> None:
    p = dataclasses.replace(P, rest_angle=0.1)
    system = MaxwellJoints(p, 1e-3, num_joints=3)
    context = system.CreateDefaultContext()
    q = np.array([0.5, -0.2, 1.4])  # the last is past the 1.25 rad knee
    system.get_joint_position_input_port().FixValue(context, q)
    np.testing.assert_allclose(system.branch_positions(context), 0.1)  # default: relaxed at q_r
    system.set_relaxed(context, q)
    d = q - 0.1
    knee = 0.5 * np.sign(d) * np.maximum(np.abs(d) - 1.25, 0.0) ** 2
    assert knee[2] == pytest.approx(0.5 * 0.05**2)
    np.testing.assert_allclose(
        system.get_torque_output_port().Eval(context), -0.06 * d - knee, rtol=1e-12
    )
    np.testing.assert_allclose(system.get_knee_torque_output_port().Eval(context), -knee)
    np.testing.assert_allclose(
        system.tangent_stiffness(q), 0.137 + 2 * 0.5 * np.array([0, 0, 0.05])
    )
    # relaxed at q stays put: the exact update maps x = q to itself
    Simulator(system, context).AdvanceTo(10.0)
    np.testing.assert_allclose(
        system.branch_positions(context), np.repeat(q, 5)[:, None].reshape(3, 5)
    )


def test_exact_update_is_stable_for_huge_time_steps() -> None:
    system = MaxwellJoints(P, 1e4)  # h >> every tau: one step relaxes the flexure fully
    context = system.CreateDefaultContext()
    system.get_joint_position_input_port().FixValue(context, [0.5])
    Simulator(system, context).AdvanceTo(1e4)
    assert system.get_torque_output_port().Eval(context)[0] == pytest.approx(
        _hand_step_torque(P, 1e4, 0.5), rel=1e-9
    )


# --- (b) the rig
def test_rig_step_and_staircase_against_hand_values() -> None:
    tester = TorsionTester(P, sample_rate=QUICK_RATE, torque_noise=0.0)
    step = tester.run_step(StepSignal(duration=50.0))
    hand = [-_hand_step_torque(P, t, math.pi / 4) for t in step.time]
    np.testing.assert_allclose(step.torque_true, hand, rtol=1e-9)
    np.testing.assert_array_equal(step.torque, step.torque_true)  # zero noise
    # the numpy twin used by the fit agrees with the LeafSystem
    np.testing.assert_allclose(
        reaction_torque(P, step.angle, 0.1, relaxed_at=0.0), step.torque_true, rtol=1e-12
    )
    stair = tester.run_staircase(StaircaseSignal(increment=0.1, hold=600.0), sample_rate=5.0)
    # hand: steady torque + what the slow branch still holds of the last 0.1 rad increment,
    # averaged over the window's samples 560.0 .. 599.8 s after the step (fast branches: e^-466)
    window = np.arange(560.0, 600.0, 0.2)
    leftover = 0.02 * 0.1 * np.exp(-window / 100.0).mean()
    hand = P.steady_state_torque(stair.angles) + np.where(stair.angles > 0, leftover, 0.0)
    np.testing.assert_allclose(stair.torque, hand, atol=2e-8)  # + e^-11.6 from older steps
    below = stair.angles <= 1.25
    slope = np.diff(stair.torque[below]) / 0.1
    np.testing.assert_allclose(slope[1:], 0.06, rtol=1e-5)  # linear below the knee
    above = ~below
    assert np.all(stair.torque[above] > 0.06 * stair.angles[above] * 1.01)


def test_staircase_is_linear_below_the_knee_and_the_limit_is_found() -> None:
    stair = TorsionTester(P).run_staircase(StaircaseSignal(increment=0.05), seed=4)
    fit = linearity_limit(stair.angles, stair.torque)
    assert fit.slope == pytest.approx(P.k_eq, rel=0.01)
    # departure 2 %: 0.5 d^2 = 0.02 * 0.06 (1.25 + d) -> d = 0.0556, limit 1.3056 rad (the
    # interpolation between the 1.30 and 1.35 rad points lands a little below)
    assert 1.28 <= fit.limit <= 1.31
    assert abs(fit.limit - 1.25) <= 0.1


def test_rig_records_are_seeded() -> None:
    tester = TorsionTester(P, sample_rate=QUICK_RATE)
    a = tester.run_step(StepSignal(duration=20.0), seed=3)
    b = tester.run_step(StepSignal(duration=20.0), seed=3)
    c = tester.run_step(StepSignal(duration=20.0), seed=4)
    np.testing.assert_array_equal(a.torque, b.torque)
    assert not np.array_equal(a.torque, c.torque)
    assert np.std(a.torque - a.torque_true) == pytest.approx(3.4e-3, rel=0.2)


def test_chirp_signal_values() -> None:
    s = ChirpSignal()
    assert s.angle(0.0) == pytest.approx(math.pi / 4)
    t = np.linspace(0, s.duration, 400_001)
    q = s.angle(t)
    assert q.max() == pytest.approx(math.pi / 4 + 0.35, abs=1e-4)
    assert q.min() == pytest.approx(math.pi / 4 - 0.35, abs=1e-4)
    # instantaneous frequency f0 (f1/f0)^(t/T): slope at t = 0 is A 2 pi f0; at the end the
    # (falling) sine period is 1 / f1 = 2000 s, so over 1 s the angle moves <= A 2 pi f1
    dt = 1e-6
    assert (s.angle(dt) - s.angle(0.0)) / dt == pytest.approx(0.35 * 2 * math.pi * 0.25, rel=1e-4)
    slope_end = abs(s.angle(s.duration) - s.angle(s.duration - 1.0))
    assert slope_end <= 0.35 * 2 * math.pi * 0.0005 * 1.01


# --- (c) identification
@pytest.fixture(scope="module")
def quick_fit():
    tester = TorsionTester(P, sample_rate=QUICK_RATE)
    chirp = tester.run_chirp(ChirpSignal.quick(), seed=0)
    fit = identify_maxwell(chirp.time, chirp.angle, chirp.torque, starts=3, seed=0)
    return tester, chirp, fit


def test_identification_recovers_the_true_parameters(quick_fit) -> None:
    tester, _, fit = quick_fit
    errors = recovery_errors(P, fit.params)
    assert set(errors) == set(RECOVERY_TOLERANCES)
    for name, (error, tol) in errors.items():
        assert error <= tol, (name, error, tol)
    assert fit.rms == pytest.approx(3.4e-3, rel=0.03)  # the residual is the sensor noise
    assert fit.relative_std["k_eq"] < 0.002 and fit.relative_std["tau_5"] < 0.03
    assert quasi_static_time_constant(fit.params) <= 5 / 3
    assert fit.iterations > 0 and fit.starts == 3 and len(fit.start_costs) == 3
    step = tester.run_step(StepSignal(), seed=1)
    predicted = tester.simulate(step.angle, params=fit.params, relaxed_at=0.0)
    mse = mean_squared_error(step.torque, predicted)
    assert 0.9 * 3.4e-3**2 < mse < STEP_MSE_BOUND
    assert mean_squared_error(step.torque_true, predicted) < 1e-7  # model error << noise


def test_identification_is_deterministic(quick_fit) -> None:
    tester, chirp, fit = quick_fit
    again = tester.run_chirp(ChirpSignal.quick(), seed=0)
    np.testing.assert_array_equal(again.torque, chirp.torque)
    refit = identify_maxwell(again.time, again.angle, again.torque, starts=3, seed=0)
    assert refit.params == fit.params and refit.cost == fit.cost


def test_quasi_static_time_constant_ignores_inactive_branches() -> None:
    p = MaxwellParams(k_branch=(0.02, 0.015, 0.012, 1e-9, 0.02), tau_branch=(0.1, 0.3, 0.7, 9, 90))
    assert quasi_static_time_constant(p) == 0.7
    assert quasi_static_time_constant(P) == 1.2


# --- (d) bad input
@pytest.mark.parametrize(
    ("change", "needle"),
    [
        ({"k_eq": 0.0}, r"MaxwellParams.k_eq = 0.0 N m/rad is outside its valid range \(0, 100\]"),
        ({"k_eq": float("nan")}, "k_eq = nan"),
        ({"k_branch": (0.01, 0.01, 0.01, 0.01)}, "k_branch = .* has 4 values"),
        ({"k_branch": (0.01, -0.01, 0.01, 0.01, 0.01)}, r"k_branch\[1\] = -0.01 N m/rad"),
        ({"tau_branch": (0.1, 0.2, 0.2, 1.0, 100.0)}, "strictly increasing"),
        ({"tau_branch": (0.1, 0.2, 0.3, 1.0, float("inf"))}, r"tau_branch\[4\] = inf s"),
        ({"tau_branch": 5.0}, r"tau_branch = 5.0 must be a tuple of 5 values, each in \(0.0001"),
        ({"knee_stiffening": -1.0}, "knee_stiffening = -1.0 N m/rad\\^2"),
        ({"knee_angle": 0.0}, "knee_angle"),
    ],
)
def test_bad_params(change: dict, needle: str) -> None:
    with pytest.raises(ValueError, match=needle):
        MaxwellParams(**change)


def test_bad_system_arguments() -> None:
    for h in (0.0, -1e-3, float("nan"), "1e-3"):
        with pytest.raises(ValueError, match=r"time_step = .* must be finite and in \(0, inf\)"):
            MaxwellJoints(P, h)
    with pytest.raises(ValueError, match="num_joints = 0 must be an integer >= 1"):
        MaxwellJoints(P, 1e-3, num_joints=0)
    with pytest.raises(ValueError, match="disagrees with the 2 MaxwellParams"):
        MaxwellJoints([P, P], 1e-3, num_joints=3)
    with pytest.raises(ValueError, match="non-empty sequence of MaxwellParams"):
        MaxwellJoints([], 1e-3)
    system = MaxwellJoints(P, 1e-3, num_joints=2)
    with pytest.raises(ValueError, match="must be 2 finite joint angles"):
        system.set_relaxed(system.CreateDefaultContext(), [0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="must be 2 finite joint angles"):
        system.tangent_stiffness([0.1])


@pytest.mark.parametrize(
    ("build", "needle"),
    [
        (lambda: StepSignal(duration=-5.0), r"StepSignal.duration = -5.0 s is outside"),
        (lambda: ChirpSignal(amplitude=-0.35), "ChirpSignal.amplitude = -0.35 rad"),
        (lambda: ChirpSignal(f_start=0.0005, f_end=0.25), "f_end = 0.25 Hz must be below"),
        (lambda: ChirpSignal(duration=0.0), "ChirpSignal.duration = 0.0 s"),
        (lambda: StaircaseSignal(average=400.0), "average = 400.0 s must be shorter"),
        (lambda: StaircaseSignal(increment=2.0), "increment = 2.0 rad must be <= max_angle"),
        (lambda: TorsionTester(P, sample_rate=0.0), "sample_rate = 0.0 Hz"),
        (lambda: TorsionTester(P, torque_noise=-1e-3), "torque_noise = -0.001 N m"),
        (lambda: TorsionTester(P, servo_time_constant=-1.0), "servo_time_constant = -1.0 s"),
        (lambda: TorsionTester(P).run_step(StepSignal(duration=2.0), seed=-1), "seed = -1"),
    ],
)
def test_bad_rig_input(build, needle: str) -> None:
    with pytest.raises(ValueError, match=needle):
        build()


def test_bad_identification_input() -> None:
    t = np.arange(0, 100.0, 0.1)
    q = 0.5 + 0.1 * np.sin(t)
    y = 0.06 * q
    with pytest.raises(ValueError, match=r"record duration 99.9 s is too short: >= 200 s"):
        identify_maxwell(t, q, y)
    with pytest.raises(ValueError, match="too few"):
        identify_maxwell(t[:50], q[:50], y[:50])
    with pytest.raises(ValueError, match="one length"):
        identify_maxwell(t, q, y[:-1])
    t = np.arange(0, 300.0, 0.1)
    with pytest.raises(ValueError, match="uniformly sampled"):
        identify_maxwell(t**1.01, np.full(t.size, 0.5), np.full(t.size, 0.03))
    with pytest.raises(ValueError, match=r"above knee_angle = 1.25 rad"):
        identify_maxwell(t, np.full(t.size, 1.4), np.full(t.size, 0.1))
    with pytest.raises(ValueError, match="starts = 0"):
        identify_maxwell(t, np.full(t.size, 0.5), np.full(t.size, 0.03), starts=0)
    with pytest.raises(ValueError, match="must be non-empty arrays of one shape"):
        mean_squared_error(np.zeros(3), np.zeros(4))


def test_servo_lag_is_a_first_order_filter() -> None:
    tester = TorsionTester(P, sample_rate=QUICK_RATE, torque_noise=0.0, servo_time_constant=0.5)
    step = tester.run_step(StepSignal(duration=5.0))
    t = step.time
    # ZOH-exact first-order lag of a step applied at t = 0: q_k = q0 (1 - e^{-k h / T})
    np.testing.assert_allclose(step.angle, math.pi / 4 * (1 - np.exp(-t / 0.5)), rtol=1e-12)


def test_default_flexures() -> None:
    assert FROG_FLEXURE_NOMINAL == P and FROG_PROXIMAL_FLEXURE == FROG_DISTAL_FLEXURE
    assert P.instantaneous_stiffness == pytest.approx(0.137)
    scale = FROG_FLEXURE_STIFFNESS_SCALE
    assert FROG_PROXIMAL_FLEXURE.instantaneous_stiffness == pytest.approx(0.137 * scale)
    assert FROG_PROXIMAL_FLEXURE.tau_branch == P.tau_branch  # same relaxation spectrum
    with pytest.raises(ValueError, match="scale factor = 0"):
        P.scaled(0)
    assert all(t < 5 / 3 for t in P.tau_branch[:-1]) and P.tau_branch[-1] == 100.0
    assert P.relaxation_stiffness(0.0) == pytest.approx(0.137)
    assert P.steady_state_torque(1.0) == pytest.approx(0.06)


# --- (e) the analysis
def test_analysis_quick(tmp_path: Path) -> None:
    name = "frog-flexure-characterisation"
    assert main(["run", name, "--quick", "--out", str(tmp_path), "--no-progress"]) == 0
    (run_dir,) = [p for p in (tmp_path / name).iterdir() if p.is_dir()]
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["status"] == "ok" and summary["quick"] is True
    rows = {row["quantity"]: row for row in summary["comparisons"]}
    mse = rows["step-validation MSE, pi/4 step over 500 s"]
    assert mse["paper"] == 1.2e-5 and mse["role"] == "calibrated" and mse["verdict"] == "agrees"
    assert math.isfinite(mse["measured"]) and 1.0e-5 < mse["measured"] < STEP_MSE_BOUND
    limit = rows["end of the linear steady-state range"]
    assert limit["verdict"] == "agrees" and abs(limit["measured"] - 1.30) < 0.03
    qs = rows["second-largest identified time constant (quasi-static 5 s closing)"]
    assert qs["verdict"] == "agrees" and qs["measured"] <= 5 / 3
    slow = rows["largest identified time constant"]
    assert slow["verdict"] == "agrees" and abs(slow["measured"] - 100.0) < 10.0
    assert summary["metrics"]["recovered_within_tolerance"] is True
    assert summary["metrics"]["step_model_error_mse_N2m2"] < 1e-7
    files = {f["file"] for f in summary["figures"]} | {t["file"] for t in summary["tables"]}
    assert files == {
        "steady_state_torque.png",
        "step_response.png",
        "chirp_fit.png",
        "relaxation_stiffness.png",
        "identified_params.csv",
        "chirp_samples.csv",
        "step_samples.csv",
        "staircase.csv",
    }
    import pandas as pd

    table = pd.read_csv(run_dir / "identified_params.csv").set_index("parameter")
    assert table.loc["k_eq", "true"] == pytest.approx(FROG_PROXIMAL_FLEXURE.k_eq, rel=1e-12)
    assert abs(table.loc["k_eq", "relative_error"]) <= RECOVERY_TOLERANCES["k_eq"]
