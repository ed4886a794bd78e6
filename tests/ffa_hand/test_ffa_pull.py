"""The single-FFA pull test (000 §Characterization, Fig. 3A-F; Fig. 8B): system-level values.

One pull curve at the paper's pressures (default rig, 0.5 ms step) is simulated once per module
(~45 s). The 120 kPa point is the **calibration** point of ``FFAParams.pull_friction``
(:func:`workbench.devices.ffa_hand.rigs.finger_pull.calibrate_friction`), so agreement there is no
evidence; the
30/60/90 kPa forces are predictions. The model saturates above ~75 kPa instead of rising
exponentially as 000 reports: the paper's shape is an ``xfail(strict=True)`` test below.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from workbench.devices.ffa_hand.finger_diagram import (
    FFAFingerConfig,
    overshoot_bound,
    saturation_limit,
)
from workbench.devices.ffa_hand.params.actuator import FFAParams
from workbench.devices.ffa_hand.rigs.finger_pull import (
    PAPER_MAX_FORCE,
    PAPER_PRESSURES,
    PullConfig,
    PullCurve,
    calibrate_friction,
    cylinder_position,
    finger_points,
    fit_exponential,
    pull_curve,
    pull_test,
    pull_trial,
)

#: [N] |F(120 kPa) - 6.05 N| allowed: the calibration's tolerance (0.02 N) plus the rounding of
#: the committed coefficient (1.0038 -> 1.004, dF/dmu ~ 10 N: 0.002 N), rounded up.
CALIBRATION_TOL = 0.05
#: [N] "small" at 0 kPa: below 1 % of the 6.05 N maximum.
ZERO_FORCE_TOL = 0.06
#: relative |F(120) - F(90)| / F(90) within which the model's force is flat (saturated).
SATURATION_TOL = 0.05


@pytest.fixture(scope="module")
def curve() -> PullCurve:
    return pull_curve(PAPER_PRESSURES)


def _force(curve: PullCurve, kpa: float) -> float:
    i = int(np.argmin(np.abs(np.asarray(curve.pressures) - kpa * 1e3)))
    return float(curve.peak_force[i])


# --- diagram: the pull curve -----------------------------------------------------------------
def test_force_grows_with_pressure_to_90kpa_then_saturates(curve: PullCurve) -> None:
    f = [_force(curve, p) for p in (0, 30, 60, 90, 120)]
    # strictly increasing over 0..90 kPa (held-out predictions)
    assert f[0] < f[1] < f[2] < f[3], f
    assert f[2] > 10 * f[1]  # the steep rise between 30 and 60 kPa (0.21 -> 5.07 N)
    # 90 -> 120 kPa: flat within 5 % (the model's saturation, module docstring of the rig)
    assert abs(f[4] - f[3]) / f[3] < SATURATION_TOL, f


@pytest.mark.xfail(
    strict=True,
    reason="000 Fig. 8B: the force 'increases exponentially' up to 120 kPa; the model saturates "
    "above ~75 kPa (bending law's curl peak and pressure-independent fold stiffness), so "
    "F(120) is not above F(90) and F(60) / F(120) = 0.84, not < 0.5.",
)
def test_paper_exponential_growth_to_120kpa(curve: PullCurve) -> None:
    f60, f90, f120 = (_force(curve, p) for p in (60, 90, 120))
    assert f120 > f90 and f60 < 0.5 * f120


def test_120kpa_is_the_calibrated_6_05_newton(curve: PullCurve) -> None:
    # CALIBRATED point (pull_friction fitted on it): agreement is by construction.
    assert _force(curve, 120) == pytest.approx(PAPER_MAX_FORCE[0], abs=CALIBRATION_TOL)


def test_chamber_pressure_reached(curve: PullCurve) -> None:
    cfg = FFAFingerConfig()
    limit = saturation_limit(cfg)
    assert limit == pytest.approx(113.6e3, abs=0.1e3)
    for result in curve.results:
        top = min(result.pressure_reference + overshoot_bound(cfg), 120e3)
        assert result.chamber_pressure <= top + 1.0
        assert result.chamber_pressure_at_peak <= 120e3 + 1.0
    # the 120 kPa reference is cut by the safe limit: the chamber sits just below it
    r120 = curve.results[-1]
    assert 0.95 * limit < r120.chamber_pressure < limit
    # lower references are reached (within the sensor-limited loop error, ~2.5 kPa)
    for result in curve.results[1:-1]:
        assert abs(result.chamber_pressure - result.pressure_reference) < 3e3


def test_zero_pressure_force_is_small(curve: PullCurve) -> None:
    r0 = curve.results[0]
    assert r0.pressure_reference == 0.0
    # the 112 deg rest curl does not reach over the cylinder: no contact at all
    assert r0.contact_before_pull == 0.0
    assert not r0.released
    assert abs(r0.peak_force) < ZERO_FORCE_TOL
    assert np.all(np.abs(r0.force) < ZERO_FORCE_TOL)


def test_release_detected(curve: PullCurve) -> None:
    for result in curve.results[2:]:  # 60, 90, 120 kPa: a real grip
        assert result.released and not result.limit_reached
        assert result.contact_before_pull > 0.5  # the inflated finger closed on the cylinder
        assert 0.0 < result.extension_at_peak < result.release_extension
        # after the release the load cell reads (almost) nothing
        after = result.force[result.extension > result.release_extension + 1e-3]
        assert after.size > 0 and np.all(np.abs(after) < 0.02 * result.peak_force)
        # the peak is the maximum of the trace up to the release
        before = result.force[result.extension <= result.release_extension]
        assert result.peak_force == pytest.approx(float(before.max()))


def test_exponential_fit_reports_the_saturation(curve: PullCurve) -> None:
    fit = curve.fit
    assert fit is not None
    # the best a (e^{bp} - 1) is (almost) a straight line: no exponential rise
    assert fit.b * 120e3 < 0.1
    assert fit.rms > 0.5


# --- system: placement and helpers -------------------------------------------------------------
def test_default_placement_rests_in_the_palm() -> None:
    cfg = PullConfig()
    params = cfg.params
    x, z = cylinder_position(cfg)
    assert x == 0.0
    need = cfg.cylinder_diameter / 2 + params.thickness / 2 + cfg.clearance
    rest = finger_points(params, 0.0)
    # hand check: fold 1 is the line from the clamp at angle theta_0; distance of (0, z) to it
    theta0 = params.calibration().rest_angle
    assert z * math.cos(theta0) == pytest.approx(need, abs=1e-6)
    assert rest.shape == (7, 2)
    assert cylinder_position(PullConfig(cylinder_offset=(0.01, 0.05))) == (0.01, 0.05)


def test_fit_exponential_recovers_a_known_curve() -> None:
    p = np.array([0.0, 30e3, 60e3, 90e3, 120e3])
    f = 0.4 * np.expm1(2.3e-5 * p)
    fit = fit_exponential(p, f)
    assert fit.a == pytest.approx(0.4, rel=1e-4)
    assert fit.b == pytest.approx(2.3e-5, rel=1e-4)
    assert fit.rms < 1e-6
    np.testing.assert_allclose(fit(p), f, atol=1e-6)


def test_pull_trial_is_json() -> None:
    # coarse settings (1 ms step, 16 mm/s) keep this trial short; values checked for consistency
    out = pull_trial({"pressure": 90e3, "time_step": 1e-3, "speed": 16e-3}, seed=3)
    text = json.dumps(out)
    back = json.loads(text)
    assert back["pressure_reference_Pa"] == 90e3
    assert back["seed"] == 3
    assert back["pull_friction"] == FFAParams().pull_friction
    assert back["released"] is True
    assert back["peak_force_N"] == pytest.approx(max(back["curve_force_N"]), rel=0.05)
    assert 1.0 < back["peak_force_N"] < 20.0
    assert len(back["curve_extension_m"]) == len(back["curve_force_N"])


# --- errors ------------------------------------------------------------------------------------
@pytest.mark.parametrize("pressure", [-1.0, 121e3, math.nan, math.inf])
def test_bad_pressure(pressure: float) -> None:
    with pytest.raises(ValueError, match=r"p_gauge|pressure"):
        pull_test(pressure)


def test_bad_pressure_type() -> None:
    with pytest.raises(ValueError, match="must be a number"):
        pull_test(True)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="must be a number"):
        pull_test("60e3")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("speed", 0.0, "speed"),
        ("speed", 1.0, "speed"),
        ("time_step", 0.01, "time_step"),
        ("cylinder_diameter", -0.05, "cylinder_diameter"),
        ("clearance", -1e-3, "clearance"),
        ("cylinder_offset", (0.0,), "cylinder_offset"),
        ("cylinder_offset", (0.0, math.nan), "cylinder_offset"),
        ("finger", "VI", "finger type"),
        ("params", "ffa", "FFAParams"),
        ("seed", 1.5, "seed"),
    ],
)
def test_bad_config(field: str, value: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        PullConfig(**{field: value})


def test_bad_trial_and_fit_and_calibration_inputs() -> None:
    with pytest.raises(ValueError, match="'pressure'"):
        pull_trial({}, seed=0)
    with pytest.raises(ValueError, match="unknown params"):
        pull_trial({"pressure": 0.0, "colour": "red"}, seed=0)
    with pytest.raises(ValueError, match="seed"):
        pull_trial({"pressure": 0.0}, seed=-1)
    with pytest.raises(ValueError, match="fit_exponential"):
        fit_exponential([0.0, 1e3], [0.0, 1.0])
    with pytest.raises(ValueError, match="bracket"):
        calibrate_friction(bracket=(1.5, 0.6))
    with pytest.raises(ValueError, match="target"):
        calibrate_friction(target=-1.0)
    with pytest.raises(ValueError, match="pull_friction"):
        FFAParams(pull_friction=-0.1)


def test_force_curve_samples_the_monotone_extension() -> None:
    """The sweep trials' force curve: every 0.5 mm of the running-maximum extension, linear
    between samples (a step back in extension is skipped)."""
    from workbench.devices.ffa_hand.rigs.crosshead import CURVE_STEP, force_curve

    extension = np.array([0.0, 1e-3, 0.8e-3, 2e-3])
    force = np.array([0.0, 2.0, 9.0, 4.0])
    grid, curve = force_curve(extension, force)
    np.testing.assert_allclose(grid, np.arange(5) * CURVE_STEP)
    np.testing.assert_allclose(curve, [0.0, 1.0, 2.0, 3.0, 4.0])
