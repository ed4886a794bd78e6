"""FFA actuation: the segment torque law (system) and the finger on the bending rig under its
pressure loop (diagram), against the static model of 000 Fig. 8A."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from workbench.devices.ffa_hand.finger_diagram import (
    FINGER_PORTS,
    FFAFingerConfig,
    build_ffa_finger_diagram,
    overshoot_bound,
    saturation_limit,
)
from workbench.devices.ffa_hand.finger_model import bending_angle, joint_torque
from workbench.devices.ffa_hand.params.actuator import FFAParams
from workbench.devices.ffa_hand.systems.ffa_actuator import (
    FFABendingTorque,
    explicit_stiffness_ratio,
)

DEG = math.pi / 180.0
#: [rad] settled tip-line angle vs the static model at the chamber's pressure: the pressure is
#: held by shut valves and 1.5 s is 75 relaxation times (20 ms) of the overdamped segments.
ANGLE_TOL = 0.01 * DEG
#: [deg/kPa] the static model's slope below onset (0.7208) rounded up: at the sensor's reading
#: the model may differ by slope x (3 sigma + one count), the reading's error bound.
SLOPE = 0.73
#: [s] averaging window at the end of each step.
WINDOW = 0.2


# --- system: torque law hand values ------------------------------------------------------------
def test_torque_law_hand_values() -> None:
    sys_ = FFABendingTorque([2, 3], torque_per_pressure=2e-6, stiffening=4e-6, onset_pressure=75e3)
    ctx = sys_.CreateDefaultContext()
    sys_.get_chamber_pressure_input_port().FixValue(ctx, [50e3, 100e3])
    theta = [0.1, 0.2, 0.3, 0.4, 0.5]
    sys_.get_segment_angles_input_port().FixValue(ctx, theta)
    tau = sys_.get_segment_torque_output_port().Eval(ctx)
    # finger 0, 50 kPa below onset: kappa p = 2e-6 * 5e4 = 0.1 N m, no backing term
    # finger 1, 100 kPa: 0.2 - 4e-6 * 25e3 * theta = 0.2 - 0.1 theta
    np.testing.assert_allclose(tau, [0.1, 0.1, 0.17, 0.16, 0.15], rtol=0, atol=1e-12)


def test_torque_law_plus_elastic_is_model_law() -> None:
    params = FFAParams()
    cal = params.calibration()
    sys_ = FFABendingTorque.from_params(params, ["III"])
    assert sys_.segments_per_finger == (6,)
    ctx = sys_.CreateDefaultContext()
    theta = np.linspace(0.2, 0.5, 6)
    for p in (0.0, 60e3, 75e3, 120e3):
        sys_.get_chamber_pressure_input_port().FixValue(ctx, [p])
        sys_.get_segment_angles_input_port().FixValue(ctx, theta)
        tau = np.asarray(sys_.get_segment_torque_output_port().Eval(ctx))
        elastic = -cal.stiffness * (theta - cal.rest_angle)  # the PD part in the plant
        np.testing.assert_allclose(tau + elastic, joint_torque(params, theta, p), atol=1e-12)


def test_torque_rejects_bad_arguments() -> None:
    with pytest.raises(ValueError, match="segments_per_finger"):
        FFABendingTorque([], 1e-6, 1e-6, 75e3)
    with pytest.raises(ValueError, match="stiffening"):
        FFABendingTorque([6], 1e-6, -1.0, 75e3)
    with pytest.raises(ValueError, match="finite"):
        FFABendingTorque([1], 1e-6, 1e-6, 75e3).torque(np.array([math.nan]), np.zeros(1))


def test_explicit_backing_stiffness_is_stable_at_1ms() -> None:
    params = FFAParams()
    cal = params.calibration()
    k_e = cal.stiffening * (params.max_pressure - cal.onset_pressure)  # 0.19 N m/rad
    r = explicit_stiffness_ratio(1e-3, k_e, params.damping, cal.stiffness)
    assert r == pytest.approx(0.0124, rel=0.01)
    assert r < 2.0 / 100  # > 100x inside the overdamped bound r < 2
    # undamped criterion of the lightest segment about its joint: h omega < 2
    m = params.mass / 6
    inertia = m * (params.thickness**2 + params.fold_base**2) / 12 + m * (params.fold_base / 2) ** 2
    assert 1e-3 * math.sqrt(k_e / inertia) < 1.0


# --- config -----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"time_step": 0.0}, "time_step"),
        ({"schedule": ((0.5, 0.0),)}, "begin at 0"),
        ({"schedule": ((0.0, 150e3),)}, "reference"),
        ({"schedule": ((0.0, 0.0), (2.0, 1e3)), "duration": 1.0}, "duration"),
        ({"dead_volume": -1.0}, "dead_volume"),
        ({"finger": "VI"}, "unknown FFA finger type"),
    ],
)
def test_config_validation(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        FFAFingerConfig(**kwargs)


def test_saturation_limit_keeps_the_chamber_in_the_data_range() -> None:
    cfg = FFAFingerConfig()
    limit = saturation_limit(cfg)
    assert 100e3 < limit < cfg.params.max_pressure
    assert limit + overshoot_bound(cfg) == pytest.approx(cfg.params.max_pressure)


# --- diagram ----------------------------------------------------------------------------------
def _run(cfg: FFAFingerConfig) -> tuple[object, dict]:
    d = build_ffa_finger_diagram(cfg)
    sim = Simulator(d.diagram)
    sim.AdvanceTo(cfg.duration)
    ctx = sim.get_context()
    logs = {name: sink.FindLog(ctx) for name, sink in d.loggers.items()}
    return (d, ctx), logs


def _window_mean(log, t_end: float) -> float:
    t = log.sample_times()
    mask = (t > t_end - WINDOW) & (t <= t_end)
    assert mask.sum() >= 10
    return float(log.data()[0, mask].mean())


@pytest.fixture(scope="module")
def staircase():
    cfg = FFAFingerConfig()  # 0, 30, 60, 90, 120 kPa for 1.5 s each, h = 1 ms
    (d, ctx), logs = _run(cfg)
    ends = [t for t, _ in cfg.schedule[1:]] + [cfg.duration]
    rows = []
    for (_, ref), t_end in zip(cfg.schedule, ends, strict=True):
        t1 = t_end - 0.01  # before the next step's first update
        rows.append(
            (
                ref,
                _window_mean(logs["chamber_pressure"], t1),
                _window_mean(logs["measured_pressure"], t1),
                _window_mean(logs["tip_angle"], t1),
            )
        )
    return cfg, d, ctx, logs, np.array(rows)


def test_no_nan(staircase) -> None:
    _, _, _, logs, _ = staircase
    for name, log in logs.items():
        assert np.all(np.isfinite(log.data())), name


def test_settled_angle_matches_static_model_at_measured_pressure(staircase) -> None:
    cfg, _, _, _, rows = staircase
    params = cfg.params
    for ref, p_chamber, p_sensor, angle in rows:
        # the dead band and the loop latency move the pressure a little off the reference
        assert abs(p_chamber - min(ref, saturation_limit(cfg))) < 8e3
        model = float(bending_angle(params, p_chamber))
        assert abs(angle - model) < ANGLE_TOL, (ref, angle / DEG, model / DEG)
        # at the sensor's reading: within the model slope x the reading error
        err = 3 * cfg.sensor.noise_std + cfg.sensor.resolution
        model_s = float(bending_angle(params, min(max(p_sensor, 0.0), params.max_pressure)))
        assert abs(angle - model_s) < SLOPE * DEG * err / 1e3


def test_tip_frame_agrees_with_logged_tip_angle(staircase) -> None:
    _, d, ctx, logs, _ = staircase
    plant = d.plant
    pc = plant.GetMyContextFromRoot(ctx)
    base = plant.GetFrameByName("base", d.model_instance)
    tip = plant.GetFrameByName("tip", d.model_instance)
    r = plant.CalcRelativeTransform(pc, base, tip).rotation().matrix()
    angle = math.atan2(r[0, 2], r[2, 2])
    total = float(plant.GetPositions(pc, d.model_instance).sum())
    angle += 2 * math.pi * round((total - angle) / (2 * math.pi))
    assert angle == pytest.approx(total, abs=1e-9)
    assert logs["tip_angle"].data()[0, -1] == pytest.approx(total, abs=1e-4)


def test_curve_is_non_monotonic_with_peak_near_75kpa(staircase) -> None:
    _, _, _, _, rows = staircase
    p, angle = rows[:, 1], rows[:, 3]
    assert np.all(np.diff(angle[:4]) > 0)  # rises 0 -> 90 kPa
    assert angle[4] < angle[3] - 1.0 * DEG  # falls at 120 kPa (000: 166.39 -> 157.76 deg)
    assert int(np.argmax(angle)) == 3
    # peak: the rising line (30, 60 kPa steps, linear below onset) meets the falling chord
    # (90, 120 kPa steps); 000 §Performance: the maximum lies between 60 and 80 kPa (75 kPa)
    s_up = (angle[2] - angle[1]) / (p[2] - p[1])
    s_down = (angle[4] - angle[3]) / (p[4] - p[3])
    p_peak = (angle[3] - angle[2] + s_up * p[2] - s_down * p[3]) / (s_up - s_down)
    assert 70e3 < p_peak < 80e3
    assert s_up == pytest.approx(0.7208 * DEG / 1e3, rel=1e-3)


def test_pressure_stays_below_limit_plus_overshoot(staircase) -> None:
    cfg, d, _, logs, _ = staircase
    p = logs["chamber_pressure"].data()[0]
    assert p.max() <= d.pressure_limit + overshoot_bound(cfg)  # = max_pressure, 120 kPa
    assert p.max() > d.pressure_limit  # the bound is used, not vacuous
    assert p.min() >= -1.0  # [Pa] never below atmosphere (exhaust to atmosphere only)
    sat = logs["saturated"]
    # the 120 kPa reference is above the limit: the saturation filter records it
    assert np.all(sat.data()[0, sat.sample_times() > 6.1] == 1.0)
    assert np.all(sat.data()[0, sat.sample_times() < 5.9] == 0.0)


def test_time_step_convergence_of_the_explicit_backing_torque() -> None:
    # 0 -> 120 kPa: the fastest transient, with the largest explicit stiffness
    runs = []
    for h in (1e-3, 2.5e-4):
        cfg = FFAFingerConfig(time_step=h, schedule=((0.0, 0.0), (0.1, 120e3)), duration=0.6)
        _, logs = _run(cfg)
        runs.append(logs["tip_angle"].data()[0])
    n = min(len(r) for r in runs)
    a, b = runs[0][:n], runs[1][:n]
    assert np.all(np.isfinite(a)) and np.all(np.isfinite(b))
    # transient (a 47 deg swing in ~0.2 s): 0.57 deg apart at most, measured; the 1 ms
    # sampling of the chamber-plant coupling, not the backing term, dominates it
    assert np.max(np.abs(a - b)) < 1.0 * DEG
    assert abs(a[-1] - b[-1]) < 0.01 * DEG


def test_exported_ports_are_the_logged_signals(staircase) -> None:
    """The finger diagram exports its logged signals as ``ffa_hand.<logger name>``; at the end
    of the staircase the exported tip angle is the plant's summed joint angle."""
    _, d, ctx, _, _ = staircase
    names = [d.diagram.get_output_port(i).get_name() for i in range(d.diagram.num_output_ports())]
    assert tuple(names) == FINGER_PORTS
    assert {f"ffa_hand.{k}" for k in d.loggers} == set(FINGER_PORTS) - {"plant_state"}
    q = d.plant.GetPositions(d.plant.GetMyContextFromRoot(ctx))
    assert float(d.port("ffa_hand.tip_angle").Eval(ctx)[0]) == pytest.approx(q.sum(), abs=1e-12)
