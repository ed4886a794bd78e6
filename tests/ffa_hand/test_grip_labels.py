"""000 grip-state labelling from the object's IMU: 5 % rate-of-change shift, fluctuation slip."""

from __future__ import annotations

import numpy as np
import pytest

from workbench.devices.ffa_hand.grip_labels import (
    G0,
    SHIFTING,
    SLIPPING,
    STABLE,
    exceedances,
    label_grip_states,
    relative_change,
)

DT = 0.01  # [s] 000: 100 Hz
N = 300
NOISE = 0.006  # [m/s^2] rms, MEMS accelerometer at ~50 Hz bandwidth
SHIFT_K = 80
SLIP_K = 150


def synthetic_imu_trace(
    kind: str, seed: int = 0, *, n: int = N, step: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """(time (n), accel (n, 3)) of an object held still (gravity on z) plus seeded noise.

    kind: "stable" (noise only); "step" (A_x jumps by ``step`` m/s^2 at SHIFT_K); "slip" (the
    step, then from SLIP_K a 10 Hz, 2 m/s^2 oscillation of A_z for 0.3 s); "tilt" (from
    SHIFT_K the gravity vector rotates 0.5 rad about y over 0.1 s: a monotone ramp).
    """
    rng = np.random.default_rng(seed)
    t = DT * np.arange(n)
    a = np.tile([0.0, 0.0, G0], (n, 1)) + NOISE * rng.standard_normal((n, 3))
    if kind in ("step", "slip"):
        a[SHIFT_K:, 0] += step
    if kind == "slip":
        k = np.arange(SLIP_K, min(SLIP_K + 30, n))
        a[k, 2] += 2.0 * np.sin(2 * np.pi * 10.0 * (t[k] - t[SLIP_K]))
    if kind == "tilt":
        theta = 0.5 * np.clip((t - t[SHIFT_K]) / 0.1, 0.0, 1.0)
        a[:, 0] += G0 * np.sin(theta)
        a[:, 2] += G0 * (np.cos(theta) - 1.0)
    return t, a


@pytest.mark.parametrize("seed", range(5))
def test_stable_trace_is_all_stable(seed: int) -> None:
    t, a = synthetic_imu_trace("stable", seed)
    labels = label_grip_states(t, a)
    assert labels.dtype.kind == "i"
    np.testing.assert_array_equal(labels, np.full(N, STABLE))


@pytest.mark.parametrize("seed", range(3))
def test_single_step_shifts_from_that_sample_and_latches(seed: int) -> None:
    t, a = synthetic_imu_trace("step", seed)
    labels = label_grip_states(t, a)
    np.testing.assert_array_equal(labels[:SHIFT_K], STABLE)
    np.testing.assert_array_equal(labels[SHIFT_K:], SHIFTING)


def test_monotone_tilt_is_shifting_not_slipping() -> None:
    t, a = synthetic_imu_trace("tilt")
    ex = exceedances(a)
    assert np.count_nonzero(ex) >= 3  # several consecutive exceedances, one direction
    labels = label_grip_states(t, a)
    first = int(np.argmax(ex))
    assert first in (SHIFT_K, SHIFT_K + 1)
    np.testing.assert_array_equal(labels[:first], STABLE)
    np.testing.assert_array_equal(labels[first:], SHIFTING)


@pytest.mark.parametrize("seed", range(3))
def test_shift_then_oscillation_slips_from_the_fluctuation(seed: int) -> None:
    t, a = synthetic_imu_trace("slip", seed)
    labels = label_grip_states(t, a)
    # A_z(SLIP_K) = g; the first oscillation change 2 sin(0.2 pi) = 1.18 m/s^2 = 12 % of g
    start = SLIP_K + 1
    np.testing.assert_array_equal(labels[:SHIFT_K], STABLE)
    np.testing.assert_array_equal(labels[SHIFT_K:start], SHIFTING)
    np.testing.assert_array_equal(labels[start:], SLIPPING)  # latches after the oscillation


def test_oscillation_from_stable_is_shift_then_slip() -> None:
    t, a = synthetic_imu_trace("stable")
    k = np.arange(SLIP_K, SLIP_K + 30)
    a[k, 2] += 2.0 * np.sin(2 * np.pi * 10.0 * (t[k] - t[SLIP_K]))
    labels = label_grip_states(t, a)
    np.testing.assert_array_equal(labels[: SLIP_K + 1], STABLE)
    assert labels[SLIP_K + 1] == SHIFTING  # the shift sample itself is never SLIPPING
    np.testing.assert_array_equal(labels[SLIP_K + 2 :], SLIPPING)


def test_threshold_is_five_percent_relative_per_sample() -> None:
    t = DT * np.arange(4)
    for rel, expect in ((0.049, STABLE), (0.051, SHIFTING)):
        a = np.tile([0.0, 0.0, G0], (4, 1))
        a[2:, 2] *= 1.0 - rel  # a drop of rel x |A_z|
        labels = label_grip_states(t, a)
        assert labels.tolist() == [STABLE, STABLE, expect, expect]
    a = np.tile([0.0, 0.0, G0], (4, 1))
    a[2:, 2] *= 1.06
    assert label_grip_states(t, a, threshold=0.1).tolist() == [STABLE] * 4
    r = relative_change(a)
    np.testing.assert_allclose(r[2], [0.0, 0.0, 0.06], atol=1e-12)
    np.testing.assert_array_equal(r[0], 0.0)


def test_floor_guards_near_zero_axes() -> None:
    t = DT * np.arange(3)
    a = np.array([[0.001, 0.0, G0], [0.001, 0.0, G0], [0.01, 0.0, G0]])  # x: +900 %
    assert label_grip_states(t, a).tolist() == [STABLE] * 3  # 0.009 < 5 % of 0.98 m/s^2
    assert label_grip_states(t, a, g_floor=1e-4).tolist() == [STABLE, STABLE, SHIFTING]
    assert relative_change(a)[2, 0] == pytest.approx(0.009 / (0.1 * G0))
    b = a.copy()
    b[2, 0] = 0.001 + 0.06 * 0.1 * G0  # 6 % of the floor
    assert label_grip_states(t, b)[2] == SHIFTING


def test_fluctuation_needs_enough_exceedances_in_the_window() -> None:
    t, a = synthetic_imu_trace("step")
    # two alternating exceedances after the shift: below min_exceedances = 3
    a[SLIP_K, 2] += 1.0
    labels = label_grip_states(t, a)
    np.testing.assert_array_equal(labels[SHIFT_K:], SHIFTING)  # up at SLIP_K, down after
    assert label_grip_states(t, a, min_exceedances=2)[SLIP_K] == SLIPPING
    # spread the same changes beyond the window: no fluctuation
    assert np.all(label_grip_states(t, a, min_exceedances=2, window=0.005) <= SHIFTING)


def test_settle_time_returns_shift_to_stable_but_slip_latches() -> None:
    t, a = synthetic_imu_trace("step")
    labels = label_grip_states(t, a, settle_time=0.5)
    settle_k = SHIFT_K + 50  # first sample 0.5 s after the exceedance at SHIFT_K
    np.testing.assert_array_equal(labels[SHIFT_K:settle_k], SHIFTING)
    np.testing.assert_array_equal(labels[settle_k:], STABLE)
    t, a = synthetic_imu_trace("slip")
    labels = label_grip_states(t, a, settle_time=0.5)
    # settled at SHIFT_K + 50 < SLIP_K: the oscillation is a new shift, then a slip that latches
    np.testing.assert_array_equal(labels[settle_k : SLIP_K + 1], STABLE)
    assert labels[SLIP_K + 1] == SHIFTING
    np.testing.assert_array_equal(labels[SLIP_K + 2 :], SLIPPING)
    labels = label_grip_states(t, a, settle_time=1.0)  # no settling before the oscillation
    np.testing.assert_array_equal(labels[SHIFT_K : SLIP_K + 1], SHIFTING)
    np.testing.assert_array_equal(labels[SLIP_K + 1 :], SLIPPING)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"accel": np.zeros((5, 2))}, r"expected \(N, 3\)"),
        ({"accel": np.zeros((0, 3)), "time": np.zeros(0)}, "N >= 1"),
        ({"accel": np.full((5, 3), np.nan)}, "sample 0"),
        ({"time": np.arange(4) * DT}, "one per row"),
        ({"time": np.array([0.0, 0.01, 0.01, 0.03, 0.04])}, r"time\[2\] = 0.01 s"),
        ({"time": np.array([0.0, np.inf, 0.02, 0.03, 0.04])}, "finite"),
        ({"threshold": 0.0}, "threshold = 0.0"),
        ({"threshold": "5%"}, "threshold"),
        ({"g_floor": -1.0}, "g_floor"),
        ({"window": 0.0}, "window"),
        ({"min_exceedances": 1}, "min_exceedances"),
        ({"min_exceedances": 2.5}, "min_exceedances"),
        ({"settle_time": -0.1}, "settle_time"),
    ],
)
def test_bad_inputs_rejected(kwargs: dict, match: str) -> None:
    args = {"time": np.arange(5) * DT, "accel": np.tile([0.0, 0.0, G0], (5, 1))}
    args.update(kwargs)
    time, accel = args.pop("time"), args.pop("accel")
    with pytest.raises(ValueError, match=match):
        label_grip_states(time, accel, **args)
