"""Fabric hand: the grip-state networks (LSTM, Siamese, triplet) with the one-shot protocol, and a
trained LSTM as feedback to the pressure controller (000 §Development of / §Analysis of Grip State
Estimation Networks, Fig. 9; the closed loop is the workbench's, 000 leaves it as future work).

Thin script: the dataset is the ``ffa-dataset`` sweep (shared store, ``owner="ffa-dataset"``, so
its trials are reused), the protocol ``workbench.devices.ffa_hand.grip_protocol`` (+ ``grip_pairs``,
``grip_scoring``), the training, scoring and closed-loop trials
``workbench.devices.ffa_hand.grip_study``, the figures ``workbench.devices.ffa_hand.figures``.
The closed loop runs each object in four conditions (``grip_study.LOOP_CONDITIONS``): 50 kPa
open loop; LSTM feedback from 50 kPa with the lift continuing; LSTM feedback from 50 kPa where,
on each step up, the arm sets the object back down while the chambers fill and lifts again
(``on_slip="set_down"``); 120 kPa open loop. Full run: the 300 trials, 3 training seeds per
network, windows at stride :data:`FULL_STRIDE`, :data:`FULL_EPOCHS` epochs. ``--quick``: a
reduced protocol that still runs every step (first set 5, 6, 19, 20 x 3 pressures x 5 trials,
second set 9, 13 x 3 x 2 trials; 1 seed, stride 10, 2 epochs; closed loop on objects 20 and 19).
Needs the ``learning`` extra (torch).
"""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pandas as pd

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.ffa_hand.grip_dataset import load_dataset
from workbench.devices.ffa_hand.params.objects import ffa_object
from workbench.devices.ffa_hand.rigs.dataset import dataset_specs, write_grip_dataset
from workbench.devices.ffa_hand.rigs.grasp_lift import grasp_lift_trial

NAME = "grip-state-networks"
TITLE = "Fabric hand: grip-state networks (LSTM, Siamese, triplet) and grip-state feedback"
REPRODUCES = (
    "000 §Development of Grip State Estimation Networks, §Analysis of Grip State Estimation "
    "Networks and Fig. 9 (accuracy per query object, pressure and reference)"
)
DESCRIPTION = (
    "Train the three grip-state networks on the one-shot protocol, score them per Fig. 9 cell, "
    "and use the LSTM as slip feedback to the hand's pressure."
)
ORDER = 83

PAPER_ACCURACY = {"triplet": 89.96, "lstm": 88.00, "siamese": 85.16}  # [%] 000 §Analysis
FULL_SEEDS = (0, 1, 2)
# [samples] window starts every 2nd sample: at stride 5 one 8-epoch training took 24-42 s (1
# thread, busy 2-core machine), so stride 2 (2.5x the windows) stays under ~3 min
FULL_STRIDE = 2
FULL_EPOCHS = 8
FULL_TRAINING_NOTE = "(the full run's stride 2 was chosen to keep each training under ~3 min)."
QUICK_STRIDE = 10
QUICK_EPOCHS = 2
QUICK_FIRST = (5, 6, 19, 20)
QUICK_SECOND = (9, 13)
QUICK_LOOP_OBJECTS = (20, 19)

SOURCE_ACC = (
    "000 §Analysis of Grip State Estimation Networks: overall accuracy triplet 89.96 %, LSTM "
    "88.00 %, Siamese 85.16 %"
)
SOURCE_P50 = "000 §Analysis of Grip State Estimation Networks / Fig. 9: accuracy lower at 50 kPa"
SOURCE_O5 = "000 §Analysis of Grip State Estimation Networks / Fig. 9: object 5 the hardest"
ON_SLIP_TEXT = {
    "continue": "keeps lifting (pressure feedback only)",
    "set_down": "runs the lift back to the table while the chambers fill, then lifts again",
}
SOURCE_LOOP = (
    "issue 9 (000 leaves grip-state feedback as future work): starting at 50 kPa with feedback "
    "drops fewer objects than 50 kPa open loop while using less pressure than always-120 kPa"
)
NOTE_P50 = (
    "'lower at 50 kPa' read as at least 0.5 percentage points lower (000 prints no value; equal "
    "accuracy does not count)"
)
LOOP_TABLE = (
    "Closed loop: each object in four conditions (one trial each, same seed): lifted, "
    "lift [m], mean (over the recording) and final supply set point [kPa], time of the "
    "first step up [s] (NaN: none), number of samples the LSTM predicted slipping (-1: "
    "no estimator), last recorded sample [s] (later than 3.09 s when the lift was "
    "set down and lifted again), truncated (the set-downs hit the rig's time budget)."
)


def _require_torch():
    try:
        import torch
    except ImportError as exc:
        raise RuntimeError(
            'grip-state-networks needs the `learning` extra (torch): pip install ".[learning]"'
        ) from exc
    return torch


def _workload(run: Run) -> tuple[list, dict, tuple[int, ...], int, int]:
    """(dataset specs, protocol sets, training seeds, window stride, epochs) of this run."""
    if not run.quick:
        return dataset_specs(), {}, FULL_SEEDS, FULL_STRIDE, FULL_EPOCHS
    run.note(
        "--quick: a reduced protocol that runs every step: first set objects 5, 6, 19, 20 x "
        "3 pressures x 5 trials (4 train, 1 test), second set 9, 13 x 3 x 2 trials (1 train, "
        "1 test), 72 trials; 1 training seed, windows at stride 10, 2 epochs; closed loop on "
        "objects 20 and 19. Its accuracies say nothing about the paper's numbers."
    )
    specs = dataset_specs(QUICK_FIRST, trials=5) + dataset_specs(QUICK_SECOND, trials=2)
    sets = {"first_set": QUICK_FIRST, "second_set": QUICK_SECOND}
    return specs, sets, (0,), QUICK_STRIDE, QUICK_EPOCHS


def _accuracy_claims(run: Run, study, seeds: tuple[int, ...]) -> None:
    """Per network: the overall accuracy, lower at 50 kPa, object 5 the hardest; then the
    spread over seeds decides which differences between networks are claimed."""
    from workbench.devices.ffa_hand.grip_study import NETWORKS

    per_net = study.overall.groupby("network").overall
    mean, spread = per_net.mean(), per_net.std(ddof=1) if len(seeds) > 1 else None
    for kind in NETWORKS:
        sd = "" if spread is None else f" (sd over {len(seeds)} seeds {spread[kind]:.2f})"
        measure = "LSTM: 3-class state accuracy" if kind == "lstm" else (
            "binary similar/dissimilar per-pair accuracy")  # fmt: skip
        run.compare(quantity=f"{kind}: overall accuracy (mean over Fig. 9 cells)",
                    measured=float(mean[kind]), paper=PAPER_ACCURACY[kind], unit="%",
                    kind="approx", tolerance=5.0, role="reproduced", source=SOURCE_ACC,
                    note=f"mean over {len(seeds)} training seed(s){sd}; " + measure)  # fmt: skip
        mine = study.cells[study.cells.network == kind]
        by_p = mine.groupby("pressure_kpa").accuracy.mean() * 100
        run.compare(quantity=f"{kind}: accuracy at 120 kPa minus at 50 kPa",
                    measured=float(by_p.get(120, np.nan) - by_p.get(50, np.nan)), paper=0.5,
                    unit="percentage points", kind="at_least", role="reproduced",
                    source=SOURCE_P50, note=NOTE_P50)  # fmt: skip
        by_o = mine.groupby("object").accuracy.mean()
        if 5 in by_o.index:
            run.compare(quantity=f"{kind}: object 5's rank by accuracy (1 = lowest)",
                        measured=float(int(by_o.rank(method="min")[5])), paper=1.0, unit="",
                        kind="at_most", role="reproduced", source=SOURCE_O5,
                        note=f"of {by_o.size} query objects")  # fmt: skip
    run.note(
        "Baseline: predicting 'stable' for every test window scores "
        f"{run.metrics['lstm_always_stable_baseline_pct']:.2f} % by the LSTM's measure (most "
        "windows are stable), so the LSTM's accuracy is to be read against that, not 33 %."
    )
    text = ", ".join(
        f"{k} {mean[k]:.2f} %" + ("" if spread is None else f" +- {spread[k]:.2f}")
        for k in NETWORKS
    )
    if spread is None:
        run.note(f"Overall accuracy: {text} (one seed: no spread, so no difference between "
                 "networks is claimed).")  # fmt: skip
        return
    claims = []
    for i, a in enumerate(NETWORKS):
        for b in NETWORKS[i + 1 :]:
            diff, bar = float(mean[a] - mean[b]), float(max(spread[a], spread[b]))
            verdict = "exceeds" if abs(diff) > bar else "does not exceed"
            claims.append(f"{a} - {b} = {diff:+.2f} pp {verdict} the spread {bar:.2f}")
    run.note(
        f"Overall accuracy (mean +- sd over seeds {list(seeds)}): {text}. A difference "
        "between two networks is claimed only when it exceeds the larger of their two "
        "seed standard deviations: " + "; ".join(claims) + "."
    )


def _loop_claims(run: Run, loop: pd.DataFrame, objects: list[int]) -> pd.DataFrame:
    """Feedback drops fewer objects than 50 kPa open loop, with less than 120 kPa on average."""
    from workbench.devices.ffa_hand.grip_study import LOOP_CONDITIONS, loop_summary

    summary = loop_summary(loop)
    run.table(summary, "closed_loop_summary", "Drops and mean set point per condition.")
    d = summary.set_index("condition")
    drops50 = int(d.loc["open loop 50 kPa", "drops"])
    for condition, _, feedback, on_slip in LOOP_CONDITIONS:
        if not feedback:
            continue
        drops_fb = int(d.loc[condition, "drops"])
        run.compare(quantity=f"objects dropped: 50 kPa open loop minus {condition}",
                    measured=float(drops50 - drops_fb), paper=1.0, unit="objects",
                    kind="at_least", role="reproduced", source=SOURCE_LOOP,
                    note=f"{drops50} vs {drops_fb} drops of {len(objects)} objects "
                    f"({', '.join(str(o) for o in objects)}); 'fewer' read as at least one "
                    f"fewer; on a step up the arm {ON_SLIP_TEXT[on_slip]}")  # fmt: skip
        run.compare(quantity=f"mean supply set point, {condition}",
                    measured=float(d.loc[condition, "mean_set_point_kpa"]), paper=119.0,
                    unit="kPa", kind="at_most", role="reproduced", source=SOURCE_LOOP,
                    note="always-120 kPa uses 120 kPa throughout; 'less' read as at least 1 kPa "
                    "less on average (time average over each recording, then over the "
                    "objects)")  # fmt: skip
    return d


def _loop_note(
    run: Run, loop: pd.DataFrame, d: pd.DataFrame, objects: list[int], seed: int, per_call: float
) -> None:
    """What the closed loop did: drops per condition, slips predicted, objects it saved."""
    from workbench.devices.ffa_hand.grip_study import saved_by_feedback

    saved = saved_by_feedback(loop)
    slips = int(loop[loop.slipping_predictions >= 0].slipping_predictions.sum())
    run.note(
        f"Closed loop: the LSTM (seed {seed}) runs on the live taxel stream at 100 Hz "
        f"({1e3 * per_call:.2f} ms per window) -> GripStateEstimator -> "
        "SlipPressureSupervisor (50 -> 80 -> 120 kPa after 3 consecutive slipping "
        "predictions, 0.2 s hold-off, armed from the lift's start: on the table the first "
        "windows hold the fingers' own inflation). Drops: "
        + ", ".join(f"{c} {int(v)}" for c, v in d.drops.items())
        + f" (of {len(objects)} objects); the network predicted slipping on {slips} "
        "samples over the feedback trials. Lifted with feedback but dropped at 50 kPa open "
        "loop: "
        + "; ".join(f"{c}: {v if v else 'none'}" for c, v in saved.items())
        + f"; trials cut by the time budget: {int(loop.truncated.sum())}."
    )


def run(run: Run) -> None:
    _require_torch()
    from workbench.devices.ffa_hand import figures
    from workbench.devices.ffa_hand import grip_study as study_mod
    from workbench.devices.ffa_hand.grip_predictor import LSTMPredictor
    from workbench.devices.ffa_hand.grip_protocol import split_trials

    # --- a. the dataset (the ffa-dataset sweep's trials) -----------------------------------
    specs, sets, seeds, stride, epochs = _workload(run)
    outcome = run.sweep("grasp_lift", grasp_lift_trial, specs, owner="ffa-dataset")
    dataset_dir = write_grip_dataset(outcome.records, run.path / "ffa_dataset", run.seed)
    ds = load_dataset(dataset_dir)
    files = json.dumps(ds.metadata.get("files", {}), sort_keys=True).encode()
    split = split_trials(ds, run.seed, **sets)
    run.table(pd.DataFrame(split.table()), "split", "Role of every trial (train/val/test).")
    run.metric("dataset", str(dataset_dir))
    run.metric("trials", len(ds))
    run.note(
        f"{len(ds)} trials ({outcome.computed} computed, {outcome.resumed} resumed from the "
        f"ffa-dataset sweep store); protocol seed {run.seed}: {len(split.train)} training, "
        f"{len(split.val)} validation, {len(split.test)} test trials."
    )

    with study_mod.single_thread():
        # --- b. train, test and save every network x seed --------------------------------
        provenance = {"dataset": str(dataset_dir),
                      "dataset_fingerprint": hashlib.sha256(files).hexdigest(),
                      "protocol_seed": run.seed, "first_set": list(split.first_set),
                      "second_set": list(split.second_set)}  # fmt: skip
        study = study_mod.train_networks(
            ds, split, seeds, stride, epochs, run.path / "models", provenance
        )
        run.metric("lstm_always_stable_baseline_pct", study.always_stable)
        run.table(study.cells, "accuracy_cells", "Fig. 9 cells: accuracy per network, training "
                  "seed, query object, pressure [kPa] and reference (0: the LSTM, which has "
                  "none); n scored windows/pairs.")  # fmt: skip
        run.table(study.overall, "accuracy_overall", "Overall accuracy [%] (mean over cells) and "
                  "pooled accuracy per network and seed.")  # fmt: skip
        run.table(study.timing, "training", "Training examples, epochs run and wall time per "
                  "model.")  # fmt: skip
        longest = float(study.timing.train_wall_time_s.max())
        run.metric("train_wall_time_max_s", longest)
        run.note(
            f"Training: windows of 50 samples at stride {stride}, batch {study_mod.BATCH_SIZE}, "
            f"up to {epochs} epochs (early stopping on the protocol's validation trials), 1 "
            "thread, inputs standardised per taxel with the training windows' mean and standard "
            "deviation (a DECISION, workbench.devices.ffa_hand.grip_networks: 000 does not say "
            "how the voltages enter the network); "
            f"longest training {longest:.1f} s "
            + ("(quick settings)." if run.quick else FULL_TRAINING_NOTE)
        )
        model, path, x_te = study.models[("lstm", seeds[0])]
        same, n_probe = study_mod.reload_identical(model, path, x_te)
        run.metric("reload_identical", same)
        run.note(
            f"Weights saved with provenance in models/ ({len(study.models)} files + JSON "
            f"sidecars); {path.name} reloaded and {'predicts identically' if same else 'DIFFERS'} "
            f"on {n_probe} test windows."
        )

        # --- c. comparisons (000 §Analysis, Fig. 9) --------------------------------------
        _accuracy_claims(run, study, seeds)
        refs = split.references
        run.figure(
            figures.fig9_figure(study.cells, list(split.query_objects), refs, study_mod.NETWORKS),
            "accuracy_fig9",
            "000 Fig. 9 A-F: accuracy per query object (bars per network, mean over "
            "seeds), one panel per pressure (columns) and reference object (rows: "
            f"{refs[0]}, {refs[1]}); the LSTM has no reference, its bars repeat.",
        )

        # --- e. closed loop (issue 9) -----------------------------------------------------
        predictor = LSTMPredictor(model)
        per_call = study_mod.predictor_time(predictor, np.asarray(ds.taxels[0][:50], np.float32))
        run.metric("predictor_ms_per_call", 1e3 * per_call)
        objects = study_mod.loop_objects(ds, QUICK_LOOP_OBJECTS if run.quick else None)
        loop, traces = study_mod.closed_loop(predictor, objects, run.seed)
        run.table(loop, "closed_loop", LOOP_TABLE)
        d = _loop_claims(run, loop, objects)
        shown = study_mod.loop_example(loop, objects)
        run.figure(
            figures.closed_loop_figure(traces, shown, study_mod.LOOP_CONDITIONS),
            "closed_loop_traces",
            f"Closed loop on object {shown} ({ffa_object(shown).spec.name}): the object's rise, "
            "the supply set point and the chamber pressure, and the LSTM's predicted grip state "
            "(0 stable, 2 slipping), per condition; dotted: the lift's start.",
        )
        _loop_note(run, loop, d, objects, seeds[0], per_call)


if __name__ == "__main__":
    raise SystemExit(main(NAME))
