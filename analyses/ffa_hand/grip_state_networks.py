"""Fabric hand: the grip-state networks (LSTM, Siamese, triplet) with the one-shot protocol, and a
trained LSTM as feedback to the pressure controller (000 §Development of / §Analysis of Grip State
Estimation Networks, Fig. 9; the closed loop is the workbench's, 000 leaves it as future work).

Thin script: the dataset is the ``ffa-dataset`` sweep (shared store, ``owner="ffa-dataset"``, so
its trials are reused), the protocol ``workbench.devices.ffa_hand.grip_protocol``, the networks and
their
training ``workbench.devices.ffa_hand.grip_networks`` / ``grip_training``, the closed loop
``workbench.devices.ffa_hand.rigs.grasp_lift.run_grasp_lift(config, predictor=...)`` with
``workbench.devices.ffa_hand.grip_predictor.LSTMPredictor``. The closed loop runs each object in
four
conditions (:data:`LOOP_CONDITIONS`): 50 kPa open loop; LSTM feedback from 50 kPa with the lift
continuing; LSTM feedback from 50 kPa where, on each step up, the arm sets the object back down
while the chambers fill and lifts again (``on_slip="set_down"``); 120 kPa open loop. Full run:
the 300 trials, 3 training seeds per network, windows at stride :data:`FULL_STRIDE`,
:data:`FULL_EPOCHS` epochs. ``--quick``: a
reduced protocol that still runs every step (first set 5, 6, 19, 20 x 3 pressures x 5 trials,
second set 9, 13 x 3 x 2 trials; 1 seed, stride 10, 2 epochs; closed loop on objects 20 and 19).
Needs the ``learning`` extra (torch).
"""

from __future__ import annotations

import hashlib
import json
import math
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.ffa_hand.grip_dataset import load_dataset
from workbench.devices.ffa_hand.params.objects import ffa_object, trial_spec
from workbench.devices.ffa_hand.rigs.dataset import PRESSURES_KPA, dataset_specs, write_grip_dataset
from workbench.devices.ffa_hand.rigs.grasp_lift import (
    GraspLiftConfig,
    GraspLiftResult,
    grasp_lift_trial,
    run_grasp_lift,
)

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

NETWORKS = ("lstm", "siamese", "triplet")
PAPER_ACCURACY = {"triplet": 89.96, "lstm": 88.00, "siamese": 85.16}  # [%] 000 §Analysis
FULL_SEEDS = (0, 1, 2)
# [samples] window starts every 2nd sample: at stride 5 one 8-epoch training took 24-42 s (1
# thread, busy 2-core machine), so stride 2 (2.5x the windows) stays under ~3 min
FULL_STRIDE = 2
FULL_EPOCHS = 8
QUICK_STRIDE = 10
QUICK_EPOCHS = 2
BATCH_SIZE = 256
QUICK_FIRST = (5, 6, 19, 20)
QUICK_SECOND = (9, 13)
QUICK_LOOP_OBJECTS = (20, 19)

SOURCE_ACC = (
    "000 §Analysis of Grip State Estimation Networks: overall accuracy triplet 89.96 %, LSTM "
    "88.00 %, Siamese 85.16 %"
)
SOURCE_P50 = "000 §Analysis of Grip State Estimation Networks / Fig. 9: accuracy lower at 50 kPa"
SOURCE_O5 = "000 §Analysis of Grip State Estimation Networks / Fig. 9: object 5 the hardest"
#: The closed-loop conditions: (name, starting supply [kPa], LSTM feedback, the arm's on_slip)
LOOP_CONDITIONS = (
    ("open loop 50 kPa", 50, False, "continue"),
    ("feedback, lift continues", 50, True, "continue"),
    ("feedback, set down and lift again", 50, True, "set_down"),
    ("open loop 120 kPa", 120, False, "continue"),
)
ON_SLIP_TEXT = {
    "continue": "keeps lifting (pressure feedback only)",
    "set_down": "runs the lift back to the table while the chambers fill, then lifts again",
}
SOURCE_LOOP = (
    "issue 9 (000 leaves grip-state feedback as future work): starting at 50 kPa with feedback "
    "drops fewer objects than 50 kPa open loop while using less pressure than always-120 kPa"
)


def _require_torch():
    try:
        import torch
    except ImportError as exc:
        raise RuntimeError(
            'grip-state-networks needs the `learning` extra (torch): pip install ".[learning]"'
        ) from exc
    return torch


def _examples(ds, split, kind: str, part: str, stride: int):
    """(inputs, targets, provenance) of one network kind and protocol part."""
    from workbench.devices.ffa_hand import grip_protocol as gp

    if kind == "lstm":
        x, y, index = gp.lstm_windows(ds, split.lstm_rows(part), stride=stride)
        return x, y, index
    queries, refs = split.pairing_rows(part)
    if kind == "siamese":
        pairs = gp.siamese_pairs(ds, queries, refs, stride=stride)
        return (pairs.query_windows(ds), pairs.reference_windows(ds)), pairs.target, pairs
    trip = gp.triplets(ds, queries, refs, stride=stride)
    inputs = (trip.query_windows(ds), trip.reference_windows(ds, 0), trip.reference_windows(ds, 1))
    return inputs, trip.target.astype(np.float32), trip


def _accuracy(kind: str, probabilities: np.ndarray, index):
    from workbench.devices.ffa_hand import grip_protocol as gp

    if kind == "lstm":
        return gp.lstm_accuracy(probabilities, index)
    if kind == "siamese":
        return gp.siamese_accuracy(probabilities[:, 1], index)
    return gp.triplet_accuracy(probabilities, index)


def _fig9(cells: pd.DataFrame, objects: list[int], references: tuple[int, int]) -> plt.Figure:
    mean = cells.groupby(["network", "object", "pressure_kpa", "reference"]).accuracy.mean()
    fig, axes = plt.subplots(2, len(PRESSURES_KPA), figsize=(15, 6), squeeze=False, sharey=True)
    width = 0.8 / len(NETWORKS)
    x = np.arange(len(objects))
    letters = "ABCDEF"
    for i, ref in enumerate(references):
        for j, p in enumerate(PRESSURES_KPA):
            ax = axes[i, j]
            for k, net in enumerate(NETWORKS):
                r = 0 if net == "lstm" else ref  # the LSTM has no reference: same in both rows
                acc = [100 * mean.get((net, o, p, r), np.nan) for o in objects]
                ax.bar(x + (k - 1) * width, acc, width=width, label=net)
            ax.set_title(f"{letters[3 * i + j]}: {p} kPa, reference object {ref}", fontsize=8)
            ax.set_xticks(x, [str(o) for o in objects], fontsize=6)
            ax.set_ylim(0, 105)
            if j == 0:
                ax.set_ylabel("accuracy [%]")
            if i == 1:
                ax.set_xlabel("query object")
    axes[0, 0].legend(fontsize=7, ncol=3)
    return fig


def _loop_example(loop: pd.DataFrame, objects: list[int]) -> int:
    """The object to plot: the first that set-down feedback lifted and 50 kPa open loop
    dropped, else the first object."""
    ok = loop.set_index(["object", "condition"]).success
    for o in objects:
        if ok[(o, "feedback, set down and lift again")] and not ok[(o, "open loop 50 kPa")]:
            return o
    return objects[0]


def _loop_figure(traces: dict[tuple[int, str], GraspLiftResult], number: int) -> plt.Figure:
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for condition, p_kpa, feedback, _ in LOOP_CONDITIONS:
        r = traces[(number, condition)]
        z = 1e3 * (r.object_position[:, 2] - r.object_position[0, 2])
        (line,) = axes[0].plot(r.time, z, label=condition)
        sp = r.supply_set_point
        setpoint = np.full(r.time.size, p_kpa * 1e3) if sp is None else sp
        axes[1].plot(r.time, setpoint / 1e3, color=line.get_color(), ls="--", lw=0.8)
        axes[1].plot(r.time, r.chamber_pressure.max(axis=1) / 1e3, color=line.get_color())
        if feedback:  # the first feedback trace wide and pale, so one on top leaves it seen
            first = condition == LOOP_CONDITIONS[1][0]
            axes[2].step(
                r.time,
                r.grip_state,
                where="post",
                color=line.get_color(),
                lw=4 if first else 1.5,
                alpha=0.45 if first else 1.0,
            )
    open_loop = traces[(number, LOOP_CONDITIONS[0][0])]
    lift_start = open_loop.time[np.argmax(open_loop.phase == 1)]
    for ax in axes:
        ax.axvline(lift_start, color="k", ls=":", lw=0.8)
    axes[0].set_ylabel("object rise [mm]")
    axes[0].legend(fontsize=7)
    axes[1].set_ylabel("pressure [kPa]\n(dashed: set point)")
    axes[2].set_ylabel("predicted state")
    axes[2].set_yticks([-1, 0, 1, 2], ["window filling", "stable", "shifting", "slipping"])
    axes[2].set_xlabel("time [s]")
    return fig


def _loop_config(number: int, pressure_kpa: int, seed: int) -> GraspLiftConfig:
    obj = ffa_object(number)
    return GraspLiftConfig(
        obj=trial_spec(obj, seed),
        pose=obj.pose,
        active_digits=tuple(obj.fingers),
        supply_pressure=float(pressure_kpa) * 1e3,
        seed=seed,
    )


def run(run: Run) -> None:
    torch = _require_torch()
    from workbench.devices.ffa_hand.grip_networks import build_network
    from workbench.devices.ffa_hand.grip_predictor import LSTMPredictor
    from workbench.devices.ffa_hand.grip_protocol import split_trials, state_accuracy
    from workbench.devices.ffa_hand.grip_training import load_model, predict, save_model, train

    # --- a. the dataset (the ffa-dataset sweep's trials) -----------------------------------
    if run.quick:
        specs = dataset_specs(QUICK_FIRST, trials=5) + dataset_specs(QUICK_SECOND, trials=2)
        sets = {"first_set": QUICK_FIRST, "second_set": QUICK_SECOND}
        seeds, stride, epochs = (0,), QUICK_STRIDE, QUICK_EPOCHS
        run.note(
            "--quick: a reduced protocol that runs every step: first set objects 5, 6, 19, 20 x "
            "3 pressures x 5 trials (4 train, 1 test), second set 9, 13 x 3 x 2 trials (1 train, "
            "1 test), 72 trials; 1 training seed, windows at stride 10, 2 epochs; closed loop on "
            "objects 20 and 19. Its accuracies say nothing about the paper's numbers."
        )
    else:
        specs = dataset_specs()
        sets = {}
        seeds, stride, epochs = FULL_SEEDS, FULL_STRIDE, FULL_EPOCHS
    outcome = run.sweep("grasp_lift", grasp_lift_trial, specs, owner="ffa-dataset")
    dataset_dir = write_grip_dataset(outcome.records, run.path / "ffa_dataset", run.seed)
    ds = load_dataset(dataset_dir)
    files = json.dumps(ds.metadata.get("files", {}), sort_keys=True).encode()
    data_fp = hashlib.sha256(files).hexdigest()
    split = split_trials(ds, run.seed, **sets)
    run.table(pd.DataFrame(split.table()), "split", "Role of every trial (train/val/test).")
    run.metric("dataset", str(dataset_dir))
    run.metric("trials", len(ds))
    run.note(
        f"{len(ds)} trials ({outcome.computed} computed, {outcome.resumed} resumed from the "
        f"ffa-dataset sweep store); protocol seed {run.seed}: {len(split.train)} training, "
        f"{len(split.val)} validation, {len(split.test)} test trials."
    )

    # --- b. train and test every network x seed --------------------------------------------
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        cells, overall, models, timing = [], [], {}, []
        for kind in NETWORKS:
            x_tr, y_tr, _ = _examples(ds, split, kind, "train", stride)
            x_va, y_va, _ = _examples(ds, split, kind, "val", stride)
            x_te, _, index = _examples(ds, split, kind, "test", stride)
            for seed in seeds:
                result = train(
                    build_network(kind),
                    x_tr,
                    y_tr,
                    epochs=epochs,
                    batch_size=BATCH_SIZE,
                    seed=seed,
                    validation=(x_va, y_va),
                )
                table = _accuracy(kind, predict(result.model, x_te), index)
                cells += [{"network": kind, "seed": seed, **row} for row in table.rows()]
                overall.append(
                    {
                        "network": kind,
                        "seed": seed,
                        "overall": 100 * table.overall,
                        "pooled": 100 * table.pooled,
                    }
                )
                timing.append(
                    {
                        "network": kind,
                        "seed": seed,
                        "n_train": result.n_train,
                        "n_val": result.n_val,
                        "epochs_run": len(result.history),
                        "train_wall_time_s": result.wall_time,
                    }
                )
                # --- d. save with provenance -----------------------------------------------
                path = run.path / "models" / f"{kind}_seed{seed}.pt"
                path.parent.mkdir(exist_ok=True)
                save_model(
                    result.model,
                    path,
                    {
                        "network": kind,
                        "seed": seed,
                        "epochs": epochs,
                        "stride": stride,
                        "batch_size": BATCH_SIZE,
                        "dataset": str(dataset_dir),
                        "dataset_fingerprint": data_fp,
                        "protocol_seed": run.seed,
                        "first_set": list(split.first_set),
                        "second_set": list(split.second_set),
                        **result.provenance(),
                    },
                )
                models[(kind, seed)] = (result.model, path, x_te)
            if kind == "lstm":  # the majority-class baseline: always "stable"
                base = state_accuracy(np.zeros(len(index), dtype=np.int64), index)
                run.metric("lstm_always_stable_baseline_pct", 100 * base.overall)
        cells = pd.DataFrame(cells)
        overall = pd.DataFrame(overall)
        timing = pd.DataFrame(timing)
        run.table(
            cells,
            "accuracy_cells",
            "Fig. 9 cells: accuracy per network, training seed, query object, pressure "
            "[kPa] and reference (0: the LSTM, which has none); n scored windows/pairs.",
        )
        run.table(
            overall,
            "accuracy_overall",
            "Overall accuracy [%] (mean over cells) and pooled accuracy per network and seed.",
        )
        run.table(timing, "training", "Training examples, epochs run and wall time per model.")
        run.metric("train_wall_time_max_s", float(timing.train_wall_time_s.max()))
        run.note(
            f"Training: windows of 50 samples at stride {stride}, batch {BATCH_SIZE}, up to "
            f"{epochs} epochs (early stopping on the protocol's validation trials), 1 thread, "
            "inputs standardised per taxel with the training windows' mean and standard "
            "deviation (a DECISION, workbench.devices.ffa_hand.grip_networks: 000 does not say how "
            "the "
            "voltages enter the network); "
            f"longest training {timing.train_wall_time_s.max():.1f} s "
            + (
                "(the full run's stride 2 was chosen to keep each training under ~3 min)."
                if not run.quick
                else "(quick settings)."
            )
        )

        # reload one model and check it predicts identically
        kind0 = ("lstm", seeds[0])
        model, path, x_te = models[kind0]
        probe = x_te[:256]
        reloaded = load_model(path).model
        same = bool(np.array_equal(predict(model, probe), predict(reloaded, probe)))
        run.metric("reload_identical", same)
        run.note(
            f"Weights saved with provenance in models/ ({len(models)} files + JSON sidecars); "
            f"{path.name} reloaded and {'predicts identically' if same else 'DIFFERS'} on "
            f"{len(probe)} test windows."
        )

        # --- c. comparisons -----------------------------------------------------------------
        per_net = overall.groupby("network").overall
        mean, spread = per_net.mean(), per_net.std(ddof=1) if len(seeds) > 1 else None
        for kind in NETWORKS:
            sd = "" if spread is None else f" (sd over {len(seeds)} seeds {spread[kind]:.2f})"
            run.compare(
                quantity=f"{kind}: overall accuracy (mean over Fig. 9 cells)",
                measured=float(mean[kind]),
                paper=PAPER_ACCURACY[kind],
                unit="%",
                kind="approx",
                tolerance=5.0,
                role="reproduced",
                source=SOURCE_ACC,
                note=f"mean over {len(seeds)} training seed(s){sd}; "
                + (
                    "LSTM: 3-class state accuracy"
                    if kind == "lstm"
                    else "binary similar/dissimilar per-pair accuracy"
                ),
            )
            mine = cells[cells.network == kind]
            by_p = mine.groupby("pressure_kpa").accuracy.mean() * 100
            run.compare(
                quantity=f"{kind}: accuracy at 120 kPa minus at 50 kPa",
                measured=float(by_p.get(120, np.nan) - by_p.get(50, np.nan)),
                paper=0.5,
                unit="percentage points",
                kind="at_least",
                role="reproduced",
                source=SOURCE_P50,
                note="'lower at 50 kPa' read as at least 0.5 percentage points lower (000 "
                "prints no value; equal accuracy does not count)",
            )
            by_o = mine.groupby("object").accuracy.mean()
            if 5 in by_o.index:
                rank = int(by_o.rank(method="min")[5])
                run.compare(
                    quantity=f"{kind}: object 5's rank by accuracy (1 = lowest)",
                    measured=float(rank),
                    paper=1.0,
                    unit="",
                    kind="at_most",
                    role="reproduced",
                    source=SOURCE_O5,
                    note=f"of {by_o.size} query objects",
                )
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
            run.note(
                f"Overall accuracy: {text} (one seed: no spread, so no difference between "
                "networks is claimed)."
            )
        else:
            claims = []
            for i, a in enumerate(NETWORKS):
                for b in NETWORKS[i + 1 :]:
                    diff = float(mean[a] - mean[b])
                    bar = float(max(spread[a], spread[b]))
                    verdict = "exceeds" if abs(diff) > bar else "does not exceed"
                    claims.append(f"{a} - {b} = {diff:+.2f} pp {verdict} the spread {bar:.2f}")
            run.note(
                f"Overall accuracy (mean +- sd over seeds {list(seeds)}): {text}. A difference "
                "between two networks is claimed only when it exceeds the larger of their two "
                "seed standard deviations: " + "; ".join(claims) + "."
            )
        refs = split.references
        run.figure(
            _fig9(cells, list(split.query_objects), refs),
            "accuracy_fig9",
            "000 Fig. 9 A-F: accuracy per query object (bars per network, mean over "
            "seeds), one panel per pressure (columns) and reference object (rows: "
            f"{refs[0]}, {refs[1]}); the LSTM has no reference, its bars repeat.",
        )

        # --- e. closed loop -----------------------------------------------------------------
        predictor = LSTMPredictor(models[("lstm", seeds[0])][0])
        window = np.asarray(ds.taxels[0][:50], dtype=np.float32)
        start = time.perf_counter()
        for _ in range(200):
            predictor(window)
        per_call = (time.perf_counter() - start) / 200
        run.metric("predictor_ms_per_call", 1e3 * per_call)
        if run.quick:
            loop_objects = list(QUICK_LOOP_OBJECTS)
        else:
            at50 = ds.pressure_kpa == 50
            failed = sorted(set(ds.object[at50 & ~ds.success].tolist()))
            ok = [o for o in sorted(set(ds.object[at50].tolist())) if o not in failed]
            loop_objects = failed + ok[:3]
        rows, traces = [], {}
        for number in loop_objects:
            seed = 10_000 + 100 * run.seed + number  # not a dataset trial's seed
            for condition, p_kpa, feedback, on_slip in LOOP_CONDITIONS:
                cfg = _loop_config(number, p_kpa, seed)
                r = run_grasp_lift(
                    cfg,
                    predictor=predictor if feedback else None,
                    supervisor={"arm_time": cfg.lift_start} if feedback else None,
                    on_slip=on_slip,
                )
                sp = r.supply_set_point
                steps = [] if sp is None else np.flatnonzero(np.diff(sp) > 0) + 1
                rows.append(
                    {
                        "condition": condition,
                        "object": number,
                        "seed": seed,
                        "success": bool(r.success),
                        "lift_height_m": float(r.lift_height),
                        "mean_set_point_kpa": float(p_kpa if sp is None else np.mean(sp) / 1e3),
                        "final_set_point_kpa": float(p_kpa if sp is None else sp[-1] / 1e3),
                        "first_step_s": float(r.time[steps[0]]) if len(steps) else math.nan,
                        "slipping_predictions": (
                            -1 if r.grip_state is None else int(np.sum(r.grip_state == 2))
                        ),
                        "trial_end_s": float(r.time[-1]),
                        "truncated": bool(r.truncated),
                    }
                )
                traces[(number, condition)] = r
        loop = pd.DataFrame(rows)
        run.table(
            loop,
            "closed_loop",
            "Closed loop: each object in four conditions (one trial each, same seed): lifted, "
            "lift [m], mean (over the recording) and final supply set point [kPa], time of the "
            "first step up [s] (NaN: none), number of samples the LSTM predicted slipping (-1: "
            "no estimator), last recorded sample [s] (later than 3.09 s when the lift was "
            "set down and lifted again), truncated (the set-downs hit the rig's time budget).",
        )
        summary = (
            loop.groupby("condition", sort=False)
            .agg(
                drops=("success", lambda s: int((~s).sum())),
                trials=("success", "size"),
                mean_set_point_kpa=("mean_set_point_kpa", "mean"),
            )
            .reset_index()
        )
        run.table(summary, "closed_loop_summary", "Drops and mean set point per condition.")
        d = summary.set_index("condition")
        drops50 = int(d.loc["open loop 50 kPa", "drops"])
        for condition, _, feedback, on_slip in LOOP_CONDITIONS:
            if not feedback:
                continue
            drops_fb = int(d.loc[condition, "drops"])
            run.compare(
                quantity=f"objects dropped: 50 kPa open loop minus {condition}",
                measured=float(drops50 - drops_fb),
                paper=1.0,
                unit="objects",
                kind="at_least",
                role="reproduced",
                source=SOURCE_LOOP,
                note=f"{drops50} vs {drops_fb} drops of {len(loop_objects)} objects "
                f"({', '.join(str(o) for o in loop_objects)}); 'fewer' read as at least one "
                f"fewer; on a step up the arm {ON_SLIP_TEXT[on_slip]}",
            )
            run.compare(
                quantity=f"mean supply set point, {condition}",
                measured=float(d.loc[condition, "mean_set_point_kpa"]),
                paper=119.0,
                unit="kPa",
                kind="at_most",
                role="reproduced",
                source=SOURCE_LOOP,
                note="always-120 kPa uses 120 kPa throughout; 'less' read as at least 1 kPa "
                "less on average (time average over each recording, then over the objects)",
            )
        shown = _loop_example(loop, loop_objects)
        run.figure(
            _loop_figure(traces, shown),
            "closed_loop_traces",
            f"Closed loop on object {shown} ({ffa_object(shown).spec.name}): the object's rise, "
            "the supply set point and the chamber pressure, and the LSTM's predicted grip state "
            "(0 stable, 2 slipping), per condition; dotted: the lift's start.",
        )
        fb = loop[loop.slipping_predictions >= 0]
        slips = int(fb.slipping_predictions.sum())
        saved = {
            c: sorted(
                set(loop[(loop.condition == c) & loop.success].object)
                - set(loop[(loop.condition == "open loop 50 kPa") & loop.success].object)
            )
            for c, _, feedback, _ in LOOP_CONDITIONS
            if feedback
        }
        run.note(
            f"Closed loop: the LSTM (seed {seeds[0]}) runs on the live taxel stream at 100 Hz "
            f"({1e3 * per_call:.2f} ms per window) -> GripStateEstimator -> "
            "SlipPressureSupervisor (50 -> 80 -> 120 kPa after 3 consecutive slipping "
            "predictions, 0.2 s hold-off, armed from the lift's start: on the table the first "
            "windows hold the fingers' own inflation). Drops: "
            + ", ".join(f"{c} {int(v)}" for c, v in d.drops.items())
            + f" (of {len(loop_objects)} objects); the network predicted slipping on {slips} "
            "samples over the feedback trials. Lifted with feedback but dropped at 50 kPa open "
            "loop: "
            + "; ".join(f"{c}: {v if v else 'none'}" for c, v in saved.items())
            + f"; trials cut by the time budget: {int(loop.truncated.sum())}."
        )
    finally:
        torch.set_num_threads(threads)


if __name__ == "__main__":
    main(NAME)
