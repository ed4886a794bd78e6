"""FROG grasp-type proprioception: one seeded hard grasp, and the whole classifier dataset.

Targets: one grasp-type trial well under its simulated duration (~5 s, real time on 2 cores);
the whole dataset (45 training + 150 test grasps, 004 Table I-II) through the sweep runner on
2 workers in under 600 s (issue: "under 10 minutes on 2 cores"). The dataset case is full mode
only, 1 repeat, with a fresh store in a temporary folder each time.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from workbench.core.bench import Case

TRIAL = {"set": "test", "object": "plastic_apple", "intended": "distal", "trial": 0}
DATASET_TARGET = 600.0  # [s] on 2 workers


def _one_trial(_: None) -> None:
    from workbench.devices.frog.rigs.proprioception import grasp_type_trial

    grasp_type_trial(dict(TRIAL), seed=0)


def _dataset(_: None) -> None:
    from workbench.core.store import TrialStore
    from workbench.core.sweep import run_sweep
    from workbench.devices.frog.rigs.proprioception import classifier_specs, grasp_type_trial

    specs = classifier_specs("train") + classifier_specs("test")
    with tempfile.TemporaryDirectory() as tmp, TrialStore(Path(tmp) / "grasps.sqlite") as store:
        run_sweep("grasps", grasp_type_trial, specs, store, workers=2, progress=False)


def cases(quick: bool) -> list[Case]:
    """One trial (both modes); the 195-grasp dataset on 2 workers (full mode only)."""
    out = [
        Case(
            name="frog-grasp-type-trial",
            description="one seeded hard grasp of the plastic apple (distal), ~4.5 s simulated",
            run=_one_trial,
            repeats=1 if quick else 3,
            target=4.5,
            warmup=False,
        )
    ]
    if not quick:
        out.append(
            Case(
                name="frog-grasp-type-dataset",
                description="45 training + 150 test grasps through run_sweep, 2 workers",
                run=_dataset,
                repeats=1,
                target=DATASET_TARGET,
                warmup=False,
            )
        )
    return out
