"""Fabric hand grasp-and-lift (000 §Data Collection): one trial and the quick dataset sweep.

"ffa-grasp-lift-trial": one trial of :mod:`workbench.devices.ffa_hand.rigs.grasp_lift` (object 6,
the can, 120 kPa: 0.3 s seat + 1.5 s hold + 1 s lift + 0.3 s hold, SAP at 1 ms, chambers at 1 kHz,
taxels and IMU at 100 Hz), target 5 s wall. "ffa-dataset-quick": the ``--quick`` dataset sweep
(objects 5, 6, 19, 20 x 50/80/120 kPa x 1 trial = 12 trials on the local pool, fresh store,
then the Parquet files), target 120 s. The full 300-trial sweep (target 15 min on 2 cores) is
timed by ``workbench run ffa-dataset`` itself (summary.json wall_time_s).
"ffa-grasp-lift-closed-loop-trial" (issue 9, needs torch): the same trial at 50 kPa with an
(untrained, seeded) grip-state LSTM predicting on every 10 ms sample, the slip supervisor and
the set-down lift clock, so the cost of the feedback is the difference to the first case; target
6 s (the trial's 5 s + ~260 predictions at < 1 ms + margin).
"""

from __future__ import annotations

import importlib.util
import tempfile
from pathlib import Path
from typing import Any

from workbench.core.bench import Case

TRIAL_TARGET = 5.0  # [s] one trial (issue 8)
LOOP_TARGET = 6.0  # [s] one closed-loop trial (issue 9; module docstring)
QUICK_TARGET = 120.0  # [s] the --quick sweep (issue 8)


def _trial(_: Any) -> None:
    from workbench.devices.ffa_hand.rigs.grasp_lift import grasp_lift_trial

    grasp_lift_trial({"object": 6, "pressure_kpa": 120, "trial": 0}, seed=0)


def _closed_loop_trial(_: Any) -> None:
    import torch

    from workbench.devices.ffa_hand.grip_networks import build_network
    from workbench.devices.ffa_hand.grip_predictor import LSTMPredictor
    from workbench.devices.ffa_hand.params.objects import ffa_object
    from workbench.devices.ffa_hand.rigs.grasp_lift import GraspLiftConfig, run_grasp_lift

    torch.manual_seed(0)
    predictor = LSTMPredictor(build_network("lstm"))
    can = ffa_object(6)
    cfg = GraspLiftConfig(obj=can.spec, pose=can.pose, supply_pressure=50e3)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        run_grasp_lift(
            cfg, predictor=predictor, supervisor={"arm_time": cfg.lift_start}, on_slip="set_down"
        )
    finally:
        torch.set_num_threads(threads)


def _quick_dataset(_: Any) -> None:
    from workbench.core.store import TrialStore
    from workbench.core.sweep import run_sweep
    from workbench.devices.ffa_hand.rigs.dataset import (
        QUICK_OBJECTS,
        dataset_specs,
        write_grip_dataset,
    )
    from workbench.devices.ffa_hand.rigs.grasp_lift import grasp_lift_trial

    with tempfile.TemporaryDirectory() as tmp:
        with TrialStore(Path(tmp) / "store.sqlite") as store:
            outcome = run_sweep(
                "grasp_lift",
                grasp_lift_trial,
                dataset_specs(QUICK_OBJECTS, trials=1),
                store,
                seed=0,
                workers=2,
                progress=False,
            )
        write_grip_dataset(outcome.records, Path(tmp) / "ffa_dataset", 0)


def cases(quick: bool) -> list[Case]:
    """One trial (target 5 s), the --quick dataset (target 120 s) and, with torch, one
    closed-loop trial (target 6 s)."""
    loop = [
        Case(
            "ffa-grasp-lift-closed-loop-trial",
            "one closed-loop trial (can, from 50 kPa, LSTM at 100 Hz, supervisor, set-down clock)",
            _closed_loop_trial,
            repeats=1 if quick else 3,
            target=LOOP_TARGET,
            warmup=False,
        )
    ]
    if importlib.util.find_spec("torch") is None:
        loop = []
    return [
        *loop,
        Case(
            "ffa-grasp-lift-trial",
            "one grasp-and-lift trial of the fabric hand (can, 120 kPa, 3.1 s simulated)",
            _trial,
            repeats=1 if quick else 3,
            target=TRIAL_TARGET,
            warmup=False,
        ),
        Case(
            "ffa-dataset-quick",
            "the --quick dataset: 12 trials on 2 workers + Parquet files",
            _quick_dataset,
            repeats=1,
            target=QUICK_TARGET,
            warmup=False,
        ),
    ]
