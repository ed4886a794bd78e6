"""Kalman filter of 002 §III-A eqs. 1-4 over long recordings.

"kalman-filter-1h-20ch": :func:`workbench.devices.bcl13.systems.kalman_filter.kalman_filter` on one
hour of 20
Leap angles at 50 Hz (180000 x 20) with realistic whole-frame tracking dropouts (bursts at 0.2/s,
mean 3 frames, shared by all channels as a Leap dropout blanks the whole hand); the data are made
in the untimed setup. Target 1 s on a 2-core machine.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from workbench.core.bench import Case

RATE = 50.0  # [Hz] 002 §III-A dt = 20 ms
DURATION = 3600.0  # [s]
CHANNELS = 20  # the 20 Leap DOFs, 002 Fig. 2(b)
TARGET = 1.0  # [s]


def _data() -> Any:
    rng = np.random.default_rng(7)
    n = int(DURATION * RATE)
    t = np.arange(n) / RATE
    z = 0.6 + 0.5 * np.sin(2 * np.pi * 0.3 * t[:, None] + np.arange(CHANNELS))
    z += 0.035 * rng.standard_normal((n, CHANNELS))  # ~2 deg jitter
    starts = np.flatnonzero(rng.random(n) < 0.2 / RATE)
    for s, length in zip(starts, rng.geometric(1 / 3, starts.size), strict=True):
        z[s : s + length] = np.nan
    return z


def _filter(z: Any) -> None:
    from workbench.devices.bcl13.systems.kalman_filter import kalman_filter

    kalman_filter(z)


def cases(quick: bool) -> list[Case]:
    """The one-hour, 20-channel offline filter (target 1 s)."""
    return [
        Case(
            "kalman-filter-1h-20ch",
            "kalman_filter (002 eqs. 1-4) on 1 h x 20 Leap angles at 50 Hz with dropouts",
            _filter,
            repeats=1 if quick else 5,
            target=TARGET,
            setup=_data,
        )
    ]
