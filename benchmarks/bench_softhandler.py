"""SoftHandler grid benchmark (001 §IV-A): one grasp trial per robot, and the --quick sweep.

Targets from the issue: one trial under 2 s wall (the trial simulates 4.4 s: real-time factor
>= 2.2), the quick benchmark (3 x 3 grid x 2 spheres x 2 robots = 36 trials) under 90 s on
2 cores. The full 972-trial sweep (target 20 min) is timed by the analysis itself
(``workbench run softhandler-grid-benchmark``: the run's wall time in summary.json).
"""

from __future__ import annotations

import tempfile
from typing import Any

from workbench.core.bench import Case

TRIAL_TARGET = 2.0  # [s] wall per trial
QUICK_TARGET = 90.0  # [s] wall for the quick sweep on 2 cores


def _trial_setup(robot: str) -> Any:
    from workbench.devices.softhandler.diagram import SoftHandlerConfig
    from workbench.devices.softhandler.params.cell import TrialTiming
    from workbench.devices.softhandler.rigs.grid import learned_feedforward

    if robot == "soft":
        learned_feedforward(TrialTiming())  # learned once per process, not per trial
    return SoftHandlerConfig(robot=robot, sphere="big-heavy", offset=(0.02, -0.01))


def _trial(config: Any) -> None:
    from workbench.devices.softhandler.rigs.grid import run_grasp_trial

    run_grasp_trial(config)  # builds the cell, simulates 4.4 s, measures


def _quick_sweep(_: Any) -> None:
    from workbench.core.store import TrialStore
    from workbench.core.sweep import run_sweep
    from workbench.devices.softhandler.params.cell import TrialTiming
    from workbench.devices.softhandler.rigs.grid import grid_specs, grid_trial, learned_feedforward

    learned_feedforward.cache_clear()
    learned_feedforward(TrialTiming())  # part of the quick run: learned once, before the fork
    with tempfile.TemporaryDirectory() as tmp, TrialStore(f"{tmp}/quick.sqlite") as store:
        run_sweep("grid", grid_trial, grid_specs(quick=True), store, workers=2, progress=False)


def cases(quick: bool) -> list[Case]:
    """One soft and one rigid trial (target 2 s each); the quick sweep (target 90 s)."""
    out = [
        Case(
            f"softhandler-trial-{robot}",
            f"one grid trial, {robot} robot, big heavy sphere at (20, -10) mm (4.4 s simulated)",
            _trial,
            repeats=1 if quick else 3,
            target=TRIAL_TARGET,
            setup=lambda robot=robot: _trial_setup(robot),
            warmup=False,
        )
        for robot in ("soft", "rigid")
    ]
    out.append(
        Case(
            "softhandler-grid-quick",
            "the --quick benchmark sweep: 36 trials on 2 workers (incl. the ILC learning)",
            _quick_sweep,
            repeats=1,
            target=QUICK_TARGET,
            warmup=False,
        )
    )
    return out
