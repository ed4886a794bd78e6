"""Single-FFA pull test (000 §Characterization, Fig. 8B): one pull at the 120 kPa reference.

"ffa-pull-120kpa": the default rig of :mod:`workbench.devices.ffa_hand.rigs.finger_pull` (SAP plant
at 0.5 ms,
chamber at 1 kHz, pressure loop, logging): 1 s inflation, then the 50 mm cylinder pulled at
8 mm/s until it is free of the finger, ~15 s simulated. Target 10 s wall (real-time factor
>= 1.5).
"""

from __future__ import annotations

from typing import Any

from workbench.core.bench import Case

PRESSURE = 120e3  # [Pa] the paper's maximum (saturated to ~113.6 kPa by the controller)
TARGET = 10.0  # [s] wall for one pull test


def _pull(_: Any) -> None:
    from workbench.devices.ffa_hand.rigs.finger_pull import pull_test

    pull_test(PRESSURE)


def cases(quick: bool) -> list[Case]:
    """One 120 kPa pull test (target 10 s)."""
    return [
        Case(
            "ffa-pull-120kpa",
            "one FFA pull test at 120 kPa, 50 mm cylinder, 8 mm/s: ~15 s simulated at 0.5 ms",
            _pull,
            repeats=1 if quick else 3,
            target=TARGET,
            warmup=False,
        )
    ]
