"""BCL-13 (002 Fig. 5): the whole intuitive-control pipeline at 50 Hz input.

"bcl13-pipeline-20s": a 20 s synthetic recording (thumbs-up start, open/close, index-middle,
mango wrap, fist, open, second hand; :mod:`workbench.devices.bcl13.rigs.leap_synthetic`, seed 0)
through
supervisor, Table I mapping, Kalman filter, 13 pressure loops (chambers at 1 kHz) and the SAP
plant at 1 ms, logging included; the recording is made in the untimed setup. Target 20 s wall
(real-time factor >= 1).
"""

from __future__ import annotations

from typing import Any

from workbench.core.bench import Case

SCRIPT = (
    ("open", 0.5),
    ("thumbs_up", 1.5),
    ("open", 1.5),
    ("open_close", 4.0),
    ("index_middle", 3.0),
    ("mango", 3.0),
    ("fist", 3.0),
    ("open", 1.5),
    ("second_hand", 2.0),
)  # 20 s
TARGET = 20.0  # [s] wall for 20 s simulated


def _recording() -> Any:
    from workbench.devices.bcl13.rigs.leap_synthetic import synthesize

    return synthesize(SCRIPT, seed=0).recording


def _pipeline(recording: Any) -> None:
    from workbench.devices.bcl13.rigs.teleop import run_teleoperation

    run_teleoperation(recording, duration=20.0)


def cases(quick: bool) -> list[Case]:
    """The 20 s pipeline run (target 20 s: real-time factor >= 1)."""
    return [
        Case(
            "bcl13-pipeline-20s",
            "20 s of 50 Hz hand tracking through the whole BCL-13 pipeline (002 Fig. 4, 5)",
            _pipeline,
            repeats=1 if quick else 3,
            target=TARGET,
            setup=_recording,
            warmup=False,
        )
    ]
