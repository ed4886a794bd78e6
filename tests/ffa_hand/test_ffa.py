"""FFA (000): Table 1 data, the calibrated bending model, the URDF chain and the bending rig."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant

from workbench.core.models import make_parser
from workbench.devices.ffa_hand.finger_model import (
    actuator_names,
    bending_angle,
    effort_limit,
    ffa_urdf,
    joint_names,
    joint_torque,
    segment_angle,
    segment_angles,
    tip_position,
)
from workbench.devices.ffa_hand.params.actuator import (
    TABLE_1,
    FFAParams,
    finger_type,
    fold_height,
    segment_count,
)
from workbench.devices.ffa_hand.rigs.bending import (
    PAPER_BENDING_ANGLE,
    SETTLE_TOLERANCE,
    bending_rig,
    drake_settle,
)

DEG = math.pi / 180
P = FFAParams()


# --- Table 1 and geometry -------------------------------------------------------------------------
def test_table_1_as_printed():
    rows = [
        (r.key, r.name, r.folds_printed, r.actuation_length, r.actual_length, r.actual_length_std)
        for r in TABLE_1
    ]
    assert rows == [
        ("I", "Pollex", 4, pytest.approx(0.100), pytest.approx(0.105), pytest.approx(0.0093)),
        ("II", "Digitus secundus manus", 6, pytest.approx(0.150), pytest.approx(0.150),
         pytest.approx(0.0166)),
        ("III", "Digitus medius manus", 6, pytest.approx(0.150), pytest.approx(0.157),
         pytest.approx(0.0147)),
        ("IV", "Digitus quartus manus", 6, pytest.approx(0.150), pytest.approx(0.146),
         pytest.approx(0.015)),
        ("V", "Digitus minimus manus", 150, pytest.approx(0.125), pytest.approx(0.124),
         pytest.approx(0.0127)),
    ]  # fmt: skip
    assert (P.fold_length, P.fold_base, P.mass) == (0.038, 0.025, pytest.approx(0.0168))


def test_segment_count_from_actuation_length():
    # N = actuation length / fold base; equals the printed folds except row V's misprint (150).
    assert [segment_count(P, r.key) for r in TABLE_1] == [4, 6, 6, 6, 5]
    for r in TABLE_1[:4]:
        assert segment_count(P, r) == r.folds_printed
    assert finger_type("thumb").key == "I" and finger_type("little").key == "V"


def test_fold_height_circular_arch():
    h = fold_height(0.038, 0.025)
    # alpha / sin(alpha) = 38 / 25 and h = R (1 - cos alpha): check the arch by hand.
    h_ref = math.nan
    for a in np.linspace(0.01, math.pi / 2, 200001):
        if a / math.sin(a) >= 0.038 / 0.025:
            r = 0.038 / (2 * a)
            h_ref = r * (1 - math.cos(a))
            break
    assert h == pytest.approx(h_ref, rel=1e-4)
    assert 0.011 < h < 0.0125


# --- calibration and the curve ----------------------------------------------------------------
@pytest.mark.parametrize(("kpa", "deg"), [(0, 112.33), (75, 166.39), (120, 157.76)])
def test_calibrated_points_reproduced(kpa, deg):
    # calibrated on these three printed points: reproduction is a check of the solve, not evidence
    assert math.degrees(float(bending_angle(P, kpa * 1e3))) == pytest.approx(deg, abs=0.5)
    assert math.degrees(float(bending_angle(P, kpa * 1e3))) == pytest.approx(deg, abs=1e-9)


def test_calibration_hand_values():
    cal = P.calibration()
    # below onset: a = (166.39 - 112.33) / 75 deg/kPa; above: c = (112.33 + 120 a - 157.76) /
    # (157.76 * 45) 1/kPa (params docstring)
    a = (166.39 - 112.33) / 75
    c = (112.33 + 120 * a - 157.76) / (157.76 * 45)
    assert math.degrees(cal.flex_gain) * 1e3 == pytest.approx(a, rel=1e-12)
    assert cal.stiffening_gain * 1e3 == pytest.approx(c, rel=1e-12)
    assert cal.rest_angle == pytest.approx(112.33 * DEG / 6)
    assert cal.stiffness == pytest.approx(6 * cal.torque_per_pressure / cal.flex_gain)
    assert cal.torque_per_pressure == pytest.approx(0.022 * fold_height(0.038, 0.025) ** 2 / 2)


def test_maximum_near_75_kpa_rise_then_fall():
    p = np.linspace(0, 120e3, 1201)
    theta = bending_angle(P, p)
    assert p[np.argmax(theta)] == pytest.approx(75e3, abs=100)
    d = np.diff(theta)
    assert np.all(d[p[1:] <= 75e3] > 0) and np.all(d[p[:-1] >= 75e3] < 0)
    # derivative sign change between 60 and 90 kPa
    eps = 1.0
    slope = lambda x: float(bending_angle(P, x + eps) - bending_angle(P, x - eps))  # noqa: E731
    assert slope(60e3) > 0 > slope(90e3)


def test_held_out_predictions_reported():
    # 000 does not print Fig. 8A's 30/60/90 kPa values: these are the model's predictions only.
    pred = {kpa: math.degrees(float(bending_angle(P, kpa * 1e3))) for kpa in (30, 60, 90)}
    print("FFA bending-angle predictions (deg):", {k: round(v, 2) for k, v in pred.items()})
    assert all(float(k) * 1e3 not in PAPER_BENDING_ANGLE for k in pred)
    # hand values of the closed form
    assert pred[30] == pytest.approx(112.33 + 30 * (166.39 - 112.33) / 75)
    assert pred[60] == pytest.approx(112.33 + 60 * (166.39 - 112.33) / 75)
    c = P.calibration().stiffening_gain
    assert pred[90] == pytest.approx((112.33 + 90 * (166.39 - 112.33) / 75) / (1 + c * 15e3))
    assert 112.33 < pred[30] < pred[60] < 166.39 and pred[90] < 166.39


def test_equilibrium_is_root_of_torque_and_vectorised():
    p = np.array([[0.0, 30e3], [75e3, 120e3]])
    theta = segment_angle(P, p)
    assert theta.shape == (2, 2)
    np.testing.assert_allclose(joint_torque(P, theta, p), 0.0, atol=1e-12)
    assert segment_angles(P, p, "I").shape == (2, 2, 4)
    np.testing.assert_allclose(bending_angle(P, p, "I"), 4 * theta)


def test_tip_position_hand_calculation():
    # straight-line check: each segment turned by k theta, length 25 mm
    theta = float(segment_angle(P, 60e3))
    phi = theta * np.arange(1, 7)
    expected = 0.025 * np.array([np.sin(phi).sum(), 0.0, np.cos(phi).sum()])
    np.testing.assert_allclose(tip_position(P, 60e3), expected, atol=1e-15)
    # at zero curl the tip would be at the actuation length along +z
    flat = dataclasses.replace(P, rest_bending_angle=1e-9)
    assert tip_position(flat, 0.0)[2] == pytest.approx(0.150)


# --- bad inputs -----------------------------------------------------------------------------
def test_negative_pressure_rejected():
    with pytest.raises(ValueError, match=r"-1000 Pa \(-1 kPa\) is negative"):
        bending_angle(P, -1e3)


def test_pressure_above_max_rejected():
    with pytest.raises(ValueError, match="exceeds max_pressure"):
        bending_angle(P, [0.0, 130e3])
    with pytest.raises(ValueError, match="finite"):
        bending_angle(P, math.nan)


def test_unknown_finger_type_rejected():
    with pytest.raises(ValueError, match=r"unknown FFA finger type 'VI'.*'I'/'thumb'"):
        bending_angle(P, 0.0, "VI")
    with pytest.raises(ValueError, match="unknown FFA finger type"):
        ffa_urdf(P, "pinky")


def test_bad_params_rejected():
    with pytest.raises(ValueError, match=r"FFAParams.mass = -0.01 kg is outside"):
        FFAParams(mass=-0.01)
    with pytest.raises(ValueError, match="onset_pressure"):
        FFAParams(onset_pressure=90e3)
    with pytest.raises(ValueError, match="must be > 0"):
        FFAParams(high_bending_angle=200 * DEG)  # rises after the peak: no straightening


def test_rig_input_checks():
    with pytest.raises(ValueError, match="samples"):
        bending_rig(P, samples=0)
    with pytest.raises(ValueError, match="noise_deg"):
        bending_rig(P, noise_deg=-1.0)
    with pytest.raises(ValueError, match="negative"):
        bending_rig(P, pressures=(0.0, -30e3))


# --- URDF -----------------------------------------------------------------------------------
@pytest.mark.parametrize("finger", ["I", "III", "V"])
def test_urdf_parses_in_drake(finger):
    n = segment_count(P, finger)
    plant = MultibodyPlant(time_step=1e-3)
    (model,) = make_parser(plant).AddModelsFromString(ffa_urdf(P, finger, prefix="f_"), "urdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("f_base", model))
    plant.Finalize()
    assert plant.num_positions(model) == n and plant.num_actuators(model) == n
    mass = sum(plant.GetBodyByName(f"f_segment_{k}", model).default_mass() for k in range(1, n + 1))
    assert mass == pytest.approx(0.0168)
    for j, a in zip(joint_names(P, finger, "f_"), actuator_names(P, finger, "f_"), strict=True):
        joint = plant.GetJointByName(j, model)
        assert joint.default_damping() == pytest.approx(P.damping)
        act = plant.GetJointActuatorByName(a, model)
        assert act.joint().name() == j and not act.has_controller()
        assert act.effort_limit() == pytest.approx(effort_limit(P))
    assert plant.HasFrameNamed("f_tip", model)


# --- rigs -----------------------------------------------------------------------------------
def test_bending_rig_seeded_noise():
    a = bending_rig(P, seed=3)
    b = bending_rig(P, seed=3)
    np.testing.assert_array_equal(a.samples, b.samples)
    assert a.samples.shape == (5, 3)
    np.testing.assert_allclose(a.model, bending_angle(P, a.pressures))
    # zero noise: the rig reads the model exactly
    z = bending_rig(P, noise_deg=0.0)
    np.testing.assert_allclose(z.mean, z.model)
    np.testing.assert_allclose(z.std, 0.0, atol=1e-12)
    # printed values only at 0 and 120 kPa of the rig grid
    assert np.isnan(a.paper_mean[1:4]).all()
    assert a.paper_mean[0] == pytest.approx(112.33 * DEG)
    assert a.paper_mean[4] == pytest.approx(157.76 * DEG)
    # noise statistics: many samples recover the noise std
    big = bending_rig(P, pressures=(60e3,), samples=20000, seed=1, noise_deg=4.0)
    assert math.degrees(float(big.std[0])) == pytest.approx(4.0, rel=0.03)
    assert math.degrees(float(big.mean[0] - big.model[0])) == pytest.approx(0.0, abs=0.1)


@pytest.mark.parametrize("finger", ["III", "I"])
def test_drake_settle_equals_static_model(finger):
    r = drake_settle(P, finger=finger)
    assert r.max_angle_error < SETTLE_TOLERANCE
    np.testing.assert_allclose(r.joint_sum, r.model_angle, atol=SETTLE_TOLERANCE)
    np.testing.assert_allclose(r.tip_position, r.model_tip_position, atol=1e-6)
    assert np.all(r.max_speed < 1e-4)
    np.testing.assert_allclose(
        r.joint_angles, segment_angles(P, r.pressures, finger), atol=SETTLE_TOLERANCE
    )
