"""The hand pull tests (000 Fig. 3G/H, Fig. 8C/D): system-level values of the virtual rig.

Three pull tests are simulated once per module on coarse settings (1 ms step, 16 mm/s, 0.5 s
inflation: ~35 s together) instead of the rig's default 0.5 ms / 8 mm/s (~25-50 s each): the
assertions below are about the physics (pressure, friction, release), which these settings keep.
No hand force is calibrated: the paper's 6.2 / 7.1 / 26.53 N are held out. The paper's ordering
(vertical > horizontal at 50 mm) disagrees with the model under the rig's grip ASSUMPTIONs: an
``xfail(strict=True)`` test below carries the measured numbers.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from workbench.devices.ffa_hand.rigs.hand_pull import (
    GRIP_PULL,
    GRIPS,
    PAPER_HAND_FORCE,
    HandPullConfig,
    HandPullResult,
    hand_pull_test,
    hand_pull_trial,
    nominal_position,
    pull_direction,
)

#: coarse, fast settings shared by the module (module docstring)
FAST = {"time_step": 1e-3, "speed": 16e-3, "inflate_time": 0.5}
D50 = 0.05


@pytest.fixture(scope="module")
def horizontal() -> HandPullResult:
    return hand_pull_test("horizontal", D50, 120e3, HandPullConfig(**FAST))


@pytest.fixture(scope="module")
def horizontal_0kpa() -> HandPullResult:
    return hand_pull_test("horizontal", D50, 0.0, HandPullConfig(**FAST))


@pytest.fixture(scope="module")
def vertical() -> dict:
    """The vertical grip through the JSON sweep trial (a round trip through json)."""
    out = hand_pull_trial({"grip": "vertical", "diameter": D50, **FAST}, seed=3)
    return json.loads(json.dumps(out))


# --- pressure --------------------------------------------------------------------------------
def test_zero_pressure_holds_far_less_than_120kpa(
    horizontal: HandPullResult, horizontal_0kpa: HandPullResult
) -> None:
    # vented digits stay at their rest curl: they still hook the cylinder a little (the 112 deg
    # rest curl of a 45 deg pitched finger reaches over it), but far less than inflated
    assert horizontal_0kpa.peak_force < 0.5 * horizontal.peak_force
    assert horizontal_0kpa.contact_before_pull < 0.5 * horizontal.contact_before_pull
    np.testing.assert_allclose(horizontal_0kpa.chamber_pressure, 0.0, atol=1.0)


def test_regulated_supply_reaches_120kpa(horizontal: HandPullResult) -> None:
    # every digit's chamber sits at the regulated supply after the 0.5 s inflation, and rises
    # above it only by the compression the open inlet vents back (a few Pa)
    assert horizontal.pressure_reference == 120e3
    np.testing.assert_allclose(horizontal.chamber_pressure, 120e3, rtol=2e-3)
    assert np.all(horizontal.chamber_pressure_at_peak < 120e3 * 1.01)


# --- grips -------------------------------------------------------------------------------------
def test_axial_pull_is_friction_limited(vertical: dict) -> None:
    # the fingers cannot move along their joint axes: the cylinder slides through every
    # contact from the start, and the load cell reads mu x the grip's normal force (hand
    # calculation: pull_friction x the total normal force, averaged over the first 45 mm while
    # the whole stack still grips: the point contacts chatter, so single samples scatter)
    mu = vertical["pull_friction"]
    x = np.asarray(vertical["check_extension_m"])
    n = np.asarray(vertical["check_normal_force_N"])
    f = np.asarray(vertical["check_force_N"])
    window = (x > 2e-3) & (x < 45e-3)
    assert vertical["contact_before_pull_N"] > 0.5 and n[window].mean() > 0.5
    assert f[window].mean() == pytest.approx(mu * n[window].mean(), rel=0.25)


@pytest.mark.xfail(
    strict=True,
    reason="000 §Performance: vertical 26.53 N > horizontal 6.2 N at 50 mm. Model (grip "
    "ASSUMPTIONs of workbench.devices.ffa_hand.rigs.hand_pull; default 0.5 ms, 8 mm/s): vertical "
    "(axial, "
    "friction-limited) 3.80 N, horizontal (transverse, out of the wrap) 45.0 N; coarse settings "
    "of this module 4.53 N and 47.0 N. The hand squeezes the seated 50 mm cylinder with only "
    "~3.4 N of normal force (mostly the thumb), while five digits hooked over it must be opened "
    "to pull it out across its axis. The reverse reading (vertical = out of the wrap, as 000 "
    "calls the single-FFA out-of-curl test 'vertical') gives the paper's ordering.",
)
def test_paper_vertical_grip_beats_horizontal(horizontal: HandPullResult, vertical: dict) -> None:
    assert vertical["peak_force_N"] > horizontal.peak_force


def test_transverse_pull_hooks_the_digits(horizontal: HandPullResult, vertical: dict) -> None:
    # pulling across the axis must open the digits wrapped over the cylinder: the force grows
    # well above the friction of the squeeze alone (mu N before the pull)
    assert horizontal.peak_force > 3.0 * horizontal.pull_friction * horizontal.contact_before_pull
    assert horizontal.peak_force > 2.0 * vertical["peak_force_N"]


# --- release -----------------------------------------------------------------------------------
@pytest.mark.parametrize("which", ["horizontal", "horizontal_0kpa"])
def test_force_falls_to_zero_after_release(which: str, request: pytest.FixtureRequest) -> None:
    r: HandPullResult = request.getfixturevalue(which)
    assert r.released and not r.limit_reached
    assert 0.0 <= r.extension_at_peak <= r.release_extension
    after = r.force[r.extension > r.release_extension + 1e-3]
    assert after.size > 0 and np.all(np.abs(after) < 0.02 * r.peak_force)
    before = r.force[r.extension <= r.release_extension]
    assert r.peak_force == pytest.approx(float(before.max()))


def test_vertical_trial_released_and_json(vertical: dict) -> None:
    assert vertical["grip"] == "vertical" and vertical["seed"] == 3
    assert vertical["released"] is True and vertical["limit_reached"] is False
    x = np.asarray(vertical["curve_extension_m"])
    f = np.asarray(vertical["curve_force_N"])
    assert x.shape == f.shape
    # the trailing end has passed every finger: nothing pulls any more
    assert np.all(np.abs(f[x > vertical["release_extension_m"] + 1e-3]) < 0.05)
    # the axial cylinder slides a long way through the fist (more than half its length)
    # before the last digit lets go of its trailing end
    assert vertical["release_extension_m"] > HandPullConfig().cylinder_length / 2
    # the 0.5 mm curve samples the 5 ms load-cell log: its maximum is near the logged peak
    assert 0.8 * vertical["peak_force_N"] < f.max() <= vertical["peak_force_N"] + 1e-9
    assert len(vertical["chamber_pressure_Pa"]) == 5


# --- geometry ----------------------------------------------------------------------------------
def test_seat_against_the_palm(horizontal: HandPullResult) -> None:
    cfg = HandPullConfig()
    hand = cfg.hand
    x, y, z = horizontal.cylinder_position
    # against the palm face by the clearance, centred on the stack, distal side flush with the
    # palm's distal edge (50 mm clears the straight hand there: no slide)
    assert x == pytest.approx(hand.palm_thickness / 2 + cfg.clearance + D50 / 2)
    assert y == 0.0
    assert horizontal.seat_shift == 0.0
    assert z == pytest.approx(hand.palm_length - D50 / 2)
    theta0 = hand.ffa.calibration().rest_angle
    assert np.all((horizontal.seat >= 0.0) & (horizontal.seat <= theta0 + 1e-12))
    np.testing.assert_allclose(nominal_position(cfg, D50), horizontal.cylinder_position)


def test_pull_directions_and_paper_table() -> None:
    assert set(GRIP_PULL) == set(GRIPS)
    np.testing.assert_array_equal(pull_direction("horizontal"), [1.0, 0.0, 0.0])
    np.testing.assert_array_equal(pull_direction("vertical"), [0.0, 1.0, 0.0])
    assert set(PAPER_HAND_FORCE) == {
        ("horizontal", 0.05),
        ("horizontal", 0.075),
        ("vertical", 0.05),
    }


# --- errors ------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("args", "match"),
    [
        (("diagonal", D50), "grip"),
        ((None, D50), "grip"),
        (("vertical", -0.05), "diameter"),
        (("vertical", 0.5), "diameter"),
        (("vertical", math.nan), "diameter"),
        (("vertical", D50, -1.0), "pressure"),
        (("vertical", D50, 121e3), "pressure"),
        (("vertical", D50, math.inf), "pressure"),
        (("vertical", D50, True), "pressure"),
        (("vertical", D50, "120e3"), "pressure"),
    ],
)
def test_bad_test_inputs(args: tuple, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        hand_pull_test(*args)


def test_cylinder_that_does_not_fit() -> None:
    with pytest.raises(ValueError, match="does not fit"):
        hand_pull_test("horizontal", 0.12)


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("speed", 0.0, "speed"),
        ("speed", 1.0, "speed"),
        ("time_step", 0.01, "time_step"),
        ("cylinder_length", 0.1, "palm width"),
        ("clearance", -1e-3, "clearance"),
        ("crosshead_damping", -1.0, "crosshead_damping"),
        ("seed", -1, "seed"),
        ("seed", 1.5, "seed"),
        ("hand", "hand", "FFAHandParams"),
    ],
)
def test_bad_config(field: str, value: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        HandPullConfig(**{field: value})


def test_bad_trial_inputs() -> None:
    with pytest.raises(ValueError, match="'grip'"):
        hand_pull_trial({"diameter": D50}, seed=0)
    with pytest.raises(ValueError, match="unknown params"):
        hand_pull_trial({"grip": "vertical", "diameter": D50, "colour": "red"}, seed=0)
    with pytest.raises(ValueError, match="seed"):
        hand_pull_trial({"grip": "vertical", "diameter": D50}, seed=-1)
    with pytest.raises(ValueError, match="pull_friction"):
        hand_pull_trial({"grip": "vertical", "diameter": D50, "friction": -0.1}, seed=0)
