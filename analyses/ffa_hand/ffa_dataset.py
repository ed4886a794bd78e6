"""Fabric hand: the 300-trial grasp-and-lift dataset and the Fig. 7 success of the 20 objects
(000 §Data Collection Experiments, §Analysis of Grip State Estimation Networks, Fig. 7).

Thin script: the trial is ``workbench.devices.ffa_hand.rigs.grasp_lift``, the specs, metadata and
success table ``workbench.devices.ffa_hand.rigs.dataset``, the files
``workbench.devices.ffa_hand.grip_dataset``. Full run: 20
objects x 50/80/120 kPa x 5 seeded trials through the resumable sweep runner, written to
``ffa_dataset/`` in the run folder (load it with
``workbench.devices.ffa_hand.grip_dataset.load_dataset``).
``--quick``: objects 5, 6, 19, 20 x 3 pressures x 1 trial. No parameter is fitted to these
outcomes, but the stand-ins of objects 5, 6, 19 and 20 were chosen to have the properties the
paper reports, so their comparisons carry the role "calibrated" (consistency, not evidence);
"most objects lifted" is the prediction.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.ffa_hand import figures
from workbench.devices.ffa_hand.grip_dataset import LABEL_NAMES
from workbench.devices.ffa_hand.params.objects import FFA_OBJECTS
from workbench.devices.ffa_hand.rigs.dataset import (
    QUICK_OBJECTS,
    TRIALS,
    dataset_specs,
    pressures_lowest,
    success_table,
    write_grip_dataset,
)
from workbench.devices.ffa_hand.rigs.grasp_lift import grasp_lift_trial

NAME = "ffa-dataset"
TITLE = "Fabric hand: grasp-and-lift dataset (20 objects x 3 pressures x 5 trials) and success"
REPRODUCES = (
    "000 §Data Collection Experiments (300 trials, taxels + IMU at 100 Hz, labels), "
    "§Analysis of Grip State Estimation Networks and Fig. 7 (success per object and pressure)"
)
DESCRIPTION = "Grasp and lift 20 objects at 50/80/120 kPa (300 trials); write the Parquet dataset."
ORDER = 82

SOURCE_MOST = (
    "000 §Analysis of Grip State Estimation Networks: 'Most of the 20 objects can be gripped and "
    "lifted successfully at three pneumatic pressure levels'"
)
SOURCE_REFS = (
    "000 §Development of Grip State Estimation Networks: 'object 19 exhibited one of the highest "
    "grasp success rate at all pneumatic pressure level and object 20 exhibited lowest'"
)
SOURCE_HIGH = (
    "000 §Analysis of Grip State Estimation Networks: 'object 5, 6, and 20 which require higher "
    "grasping strength to be lifted'"
)


def _reference_claims(
    run: Run, table: pd.DataFrame, per_object: pd.Series, pose4: set[int], exceptions: set[int]
) -> None:
    """The properties the stand-ins of 5, 6, 19 and 20 were chosen for (role "calibrated"):
    19 among the best, 20 the worst at every pressure, 5, 6, 20 better at 120 than 50 kPa."""
    chosen = (
        "the stand-ins of objects 5, 6, 19 and 20 were chosen to have the properties the paper "
        "reports (workbench.devices.ffa_hand.params.objects), so agreement is consistency, not "
        "evidence"
    )
    modelled = per_object[[o for o in per_object.index if o not in pose4]]
    if 19 in modelled.index:
        rank = int(modelled.rank(ascending=False, method="min")[19])
        run.compare(
            quantity="object 19's rank by mean success (1 = best; ties share the best rank)",
            measured=float(rank),
            paper=float(min(5, modelled.size)),
            unit="",
            kind="at_most",
            role="calibrated",
            source=SOURCE_REFS,
            note="'one of the highest' read as within the best five; " + chosen,
        )
    if 20 in modelled.index:
        lowest = pressures_lowest(table, 20, exclude=pose4)
        run.compare(
            quantity="pressures at which object 20 has the lowest success (and below the best)",
            measured=float(lowest),
            paper=3.0,
            unit="",
            kind="approx",
            tolerance=0.0,
            role="calibrated",
            source=SOURCE_REFS,
            note=chosen,
        )
    needs_high = [o for o in sorted(exceptions) if o in per_object.index]
    if needs_high:
        rate = table.set_index(["object", "pressure_kpa"]).success_rate
        higher = sum(bool(rate[(o, 120)] > rate[(o, 50)]) for o in needs_high)
        run.compare(
            quantity="of objects 5, 6, 20: those lifted more often at 120 than at 50 kPa",
            measured=float(higher),
            paper=float(len(needs_high)),
            unit="objects",
            kind="approx",
            tolerance=0.0,
            role="calibrated",
            source=SOURCE_HIGH,
            note=chosen,
        )


def run(run: Run) -> None:
    objects = list(QUICK_OBJECTS) if run.quick else None
    trials = 1 if run.quick else TRIALS
    specs = dataset_specs(objects, trials=trials)
    outcome = run.sweep("grasp_lift", grasp_lift_trial, specs)
    records = outcome.records
    dataset = write_grip_dataset(records, run.path / "ffa_dataset", run.seed)
    run.metric("dataset", str(dataset))
    run.metric("trials", len(records))
    table = success_table(records)
    run.table(
        table,
        "success",
        "Per object and pressure: trials, successes, success rate, mean lift [m], largest tilt "
        "[rad] and the fraction of samples per grip-state label.",
    )
    run.figure(figures.success_figure(table), "success_fig7",
               "Grasp-and-lift success of each object at 50, 80 and 120 kPa (000 Fig. 7's "
               "bars; the paper prints no values).")  # fmt: skip

    per_object = table.groupby("object").success_rate.mean()
    worst = table.groupby("object").success_rate.min()
    pose4 = {o.number for o in FFA_OBJECTS if o.pose == 4}
    exceptions = {5, 6, 20}
    run.note(
        "Pose-4 objects (" + ", ".join(str(n) for n in sorted(pose4)) + ") are taken from the "
        "side in this model (workbench.devices.ffa_hand.rigs.grasp_lift, 'Deviation'): a lying "
        "object's long "
        "axis lies in the fingers' curl plane, so their outcomes measure that limitation and "
        "they are left out of the verdicts below (their trials are in the dataset)."
    )
    general = [o for o in worst.index if o not in pose4 | exceptions]
    if general:
        run.compare(
            quantity="objects (not pose 4, not 5/6/20) lifted in every trial at all pressures",
            measured=100.0 * float((worst[general] == 1.0).mean()),
            paper=50.0,
            unit="%",
            kind="at_least",
            role="reproduced",
            source=SOURCE_MOST,
            note=f"'most' read as more than half; {len(general)} objects in this run",
        )
    _reference_claims(run, table, per_object, pose4, exceptions)

    labels = np.concatenate([np.asarray(r.result["label"]) for r in records])
    for k, name in enumerate(LABEL_NAMES):
        run.metric(f"label_fraction_{name}", float(np.mean(labels == k)))
    wall = [float(r.result["wall_time"]) for r in records if "wall_time" in r.result]
    if wall:
        run.metric("trial_wall_time_median_s", float(np.median(wall)))
    ok = [r for r in records if r.result["success"]]
    failed = [r for r in records if not r.result["success"]]
    examples = [
        (f"{r.key}: {'lifted' if r.result['success'] else 'dropped'}", r.result)
        for r in (ok[:1] + failed[:1])
    ]
    if examples:
        run.figure(figures.example_traces_figure(examples), "example_traces",
                   "Example trials: the 20 taxel voltages, the object's IMU and the chamber "
                   "pressures; shading marks samples labelled shifting (orange) and slipping "
                   "(red) by the 5 % rule.")  # fmt: skip
    run.note(
        f"{len(records)} trials ({outcome.computed} computed, {outcome.resumed} resumed). Label "
        "fractions over all samples: "
        + ", ".join(f"{n} {100 * np.mean(labels == k):.1f} %" for k, n in enumerate(LABEL_NAMES))
        + ". The dataset folder holds timeseries.parquet, trials.parquet and metadata.json "
        "(object table, pressures, seeds, sensor layout, provenance)."
    )


if __name__ == "__main__":
    raise SystemExit(main(NAME))
