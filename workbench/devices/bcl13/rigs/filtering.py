"""The 002 §III-A filter study (Fig. 8): raw vs Kalman-filtered Leap angle, and its trade-off.

The paper filters the tracked joint angles with the constant-velocity Kalman filter of
002 eqs. 1-4 (dt = 20 ms, sigma^2 = 1e5, R = 0.1) "to negotiate between tracking accuracy and
smoothing" and shows the middle finger's "MIP" joint (read here as its PIP, the middle joint:
L-10, which drives B-8). Here the recording is synthetic, so the true angle is known and both
sides of the trade-off are measured:

* noise: the RMS of estimate - truth over the frames where the true angle is still (the
  tracker's jitter and tremor, what makes the robot hand tremble);
* lag: the delay tau minimising the RMS of estimate(t) - truth(t - tau) over the frames where
  it moves (1 ms resolution); and the total RMS error against the truth.

White-noise check: for the steady-state filter, jitter of variance s^2 leaves s^2 sum_k h_k^2
in the position estimate (h the filter's impulse response, :func:`white_noise_gain`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.signal

from workbench.core.arrays import readonly
from workbench.devices.bcl13.params.hand_kinematics import leap_index
from workbench.devices.bcl13.rigs.leap_synthetic import TrackerModel, synthesize
from workbench.devices.bcl13.systems.kalman_filter import (
    PAPER_DT,
    PAPER_R,
    PAPER_SIGMA2,
    kalman_filter,
    steady_state_gain,
)

__all__ = [
    "FIG8_CHANNEL",
    "FIG8_SCRIPT",
    "FilterStudy",
    "filter_study",
    "white_noise_gain",
]

#: The Leap channel of 002 Fig. 8: the middle finger's middle (PIP) joint.
FIG8_CHANNEL = "L-10"
#: Gestures of the study: still, index-middle bending twice, still.
FIG8_SCRIPT: tuple[tuple[str, float], ...] = (
    ("open", 2.0),
    ("index_middle", 3.0),
    ("index_middle", 3.0),
    ("open", 2.0),
)
#: [rad/s] the true angle counts as still below this rate, moving above 5x it.
_STILL_RATE = 0.02


def white_noise_gain(
    dt: float = PAPER_DT, sigma2: float = PAPER_SIGMA2, R: float = PAPER_R
) -> float:
    """sum_k h_k^2 of the steady-state filter's measurement -> position impulse response: the
    factor by which it scales the variance of white measurement noise."""
    K, _ = steady_state_gain(dt, sigma2, R)
    F = np.array([[1.0, dt], [0.0, 1.0]])
    A = (np.eye(2) - np.outer(K, [1.0, 0.0])) @ F
    # x+_k = A x+_{k-1} + K z_k  =>  position output y_k = [1 0] x+_k
    system = scipy.signal.dlti(A, K.reshape(2, 1), np.array([[1.0, 0.0]]), np.zeros((1, 1)), dt=dt)
    _, (h,) = scipy.signal.dimpulse(system, n=2000)
    return float(np.sum(h[:, 0] ** 2))


@dataclass(frozen=True)
class FilterStudy:
    """One synthetic recording filtered with the paper's settings and a sigma^2 sweep.

    Attributes:
        time: (N,) [s]; truth, raw, filtered: (N,) [rad] true, tracked and filtered angle of
            FIG8_CHANNEL (raw NaN in dropouts).
        still, moving: (N,) masks of the still and moving true-angle frames (tracked ones).
        noise_raw, noise_filtered: [rad] RMS error over the still frames.
        rms_raw, rms_filtered: [rad] RMS error over all tracked frames.
        lag_filtered: [s] delay of the filtered angle behind the truth.
        sweep: rows (sigma^2, noise [rad], lag [s], rms [rad]) for the sweep values.
    """

    time: np.ndarray
    truth: np.ndarray
    raw: np.ndarray
    filtered: np.ndarray
    still: np.ndarray
    moving: np.ndarray
    noise_raw: float
    noise_filtered: float
    rms_raw: float
    rms_filtered: float
    lag_filtered: float
    sweep: tuple[tuple[float, float, float, float], ...]


def _lag(estimate: np.ndarray, time: np.ndarray, truth: np.ndarray, mask: np.ndarray) -> float:
    """[s] the delay tau in [0, 0.3] s (1 ms grid) minimising the mean square of
    estimate(t) - truth(t - tau) over ``mask`` (truth linearly interpolated)."""
    t = time[mask]
    e = estimate[mask]
    taus = np.arange(0.0, 0.3 + 1e-9, 1e-3)
    costs = [np.nanmean((e - np.interp(t - tau, time, truth)) ** 2) for tau in taus]
    return float(taus[int(np.argmin(costs))])


def _scores(
    estimate: np.ndarray,
    time: np.ndarray,
    truth: np.ndarray,
    still: np.ndarray,
    moving: np.ndarray,
) -> tuple[float, float, float]:
    err = estimate - truth
    tracked = np.isfinite(err)
    noise = float(np.sqrt(np.mean(err[still & tracked] ** 2)))
    rms = float(np.sqrt(np.mean(err[tracked] ** 2)))
    return noise, _lag(estimate, time, truth, moving & tracked), rms


def filter_study(
    *,
    seed: int,
    sigma2_values: Sequence[float] = (1e2, 1e3, 1e4, 1e5, 1e6, 1e7),
    tracker: TrackerModel | None = None,
    script: Sequence[tuple[str, float]] = FIG8_SCRIPT,
) -> FilterStudy:
    """Synthesise ``script`` (right hand, best region), filter FIG8_CHANNEL with the paper's
    settings and with each sigma^2 of ``sigma2_values`` (R and dt the paper's)."""
    syn = synthesize(script, seed=seed, tracker=tracker, rate=1.0 / PAPER_DT)
    col = leap_index(FIG8_CHANNEL)
    t = np.asarray(syn.recording.time)
    truth = np.asarray(syn.truth[:, col])
    raw = np.asarray(syn.recording.angles[:, col])
    rate = np.abs(np.gradient(truth, t))
    tracked = np.isfinite(raw)
    still = (rate < _STILL_RATE) & tracked
    moving = (rate > 5 * _STILL_RATE) & tracked
    if not (np.any(still) and np.any(moving)):
        raise ValueError("the script needs still and moving stretches of the Fig. 8 channel.")
    filtered = np.asarray(kalman_filter(raw).position)
    noise_raw, _, rms_raw = _scores(raw, t, truth, still, moving)
    noise_f, lag_f, rms_f = _scores(filtered, t, truth, still, moving)
    sweep = []
    for s2 in sigma2_values:
        est = np.asarray(kalman_filter(raw, sigma2=float(s2)).position)
        sweep.append((float(s2), *_scores(est, t, truth, still, moving)))
    return FilterStudy(
        time=readonly(t),
        truth=readonly(truth),
        raw=readonly(raw),
        filtered=readonly(filtered),
        still=readonly(still),
        moving=readonly(moving),
        noise_raw=noise_raw,
        noise_filtered=noise_f,
        rms_raw=rms_raw,
        rms_filtered=rms_f,
        lag_filtered=lag_f,
        sweep=tuple(sweep),
    )
