"""FROG grasp-type proprioception: stiffness feature and k-NN classifier (004 §II-D, §III-B).

Thin script: the grasps are ``workbench.devices.frog.rigs.proprioception`` (placement rule, seeded
pose
variation, observed type), the feature and classifier ``workbench.devices.frog.grasp_type``.
"""

from __future__ import annotations

import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.core.sweep import TrialSpec
from workbench.devices.frog.diagram import FrogConfig
from workbench.devices.frog.grasp_type import FILTER_WINDOW, GRASP_TYPES, GraspTypeClassifier
from workbench.devices.frog.rigs.proprioception import (
    HEIGHT_VARIATION,
    LATERAL_VARIATION,
    TRIALS_PER_TYPE,
    YAW_VARIATION,
    classifier_specs,
    clean_grasps,
    grasp_type_trial,
    no_contact_trace,
)

NAME = "frog-grasp-type-classifier"
TITLE = "FROG: grasp-type proprioception from actuator stiffness (k-NN)"
REPRODUCES = "004 §II-D, §III-B, Fig. 4b-d, Table II"
DESCRIPTION = "Max filtered df/dp of hard grasps, k-NN (k = 5) of proximal/distal/both."
ORDER = 30

SOURCE = "004 §III-B, Table II"
#: PAPER VALUES, 004 Table II: (correct, trials) per test object and grasp type.
PAPER_TABLE_II: dict[str, dict[str, tuple[int, int]]] = {
    "bottle_of_bleach": {"both": (5, 5)},
    "computer_mouse": {"distal": (0, 5)},
    "container_of_play_doh": {"distal": (4, 5), "both": (3, 5)},
    "container_of_wet_wipes": {"distal": (4, 5), "both": (5, 5)},
    "foam_block": {"distal": (0, 5)},
    "large_roll_of_tape": {"distal": (4, 5)},
    "milk_frothing_pitcher": {"distal": (4, 5)},
    "mug": {"distal": (3, 5)},
    "multimeter": {"distal": (0, 5)},
    "plastic_apple": {"proximal": (5, 5), "distal": (5, 5)},
    "plastic_orange": {"proximal": (5, 5), "distal": (5, 5)},
    "plastic_toy_pig": {"distal": (2, 5), "both": (0, 5)},
    "plastic_wine_glass": {"distal": (4, 5), "both": (4, 5)},
    "small_can_of_wd40": {"distal": (0, 5)},
    "small_hand_clamp": {"distal": (2, 5)},
    "small_roll_of_tape": {"distal": (5, 5)},
    "softball": {"distal": (5, 5), "both": (4, 5)},
    "spam_can": {"distal": (5, 5)},
    "stacked_construction_blocks": {"proximal": (5, 5), "distal": (0, 5)},
    "tape_measure": {"proximal": (5, 5), "distal": (4, 5)},
    "water_bottle": {"distal": (3, 5)},
}
PAPER_TYPE_TOTALS = {"proximal": (20, 20), "distal": (59, 100), "both": (21, 30)}  # Table II
PAPER_OVERALL = (100, 150)  # 004 §III-B: 67 %
PAPER_TRAINING_POINTS = 35  # 004 §II-D, Table I
ACCURACY_TOLERANCE = 10.0  # [percentage points] ours: ~1 sigma of a 150-trial binomial is 4
TYPE_TOLERANCE = 15.0  # [percentage points] ours: per-type counts are 20-100 trials
#: --quick: training 2 grasps per (object, type) (30 grasps, >= 5 per clean class), test 1 per
#: type on four objects (7 grasps).
QUICK_TRAIN_TRIALS = 2
QUICK_TEST_OBJECTS = ("plastic_apple", "container_of_wet_wipes", "mug", "softball")
#: Sensitivity (full mode only): stiffer cable at a smaller step (explicit coupling limit,
#: urdf/frog/README.md: omega dt ~ 0.65 at 400 N/m, 1 ms; 4x stiffer needs dt / 2, we take / 4).
SENSITIVITY = {"cable_stiffness": 1600.0, "time_step": 2.5e-4}
SENSITIVITY_OBJECTS = ("baseball", "metal_tumbler", "plastic_peach")
COLOURS = {"proximal": "tab:blue", "distal": "tab:orange", "both": "tab:green"}


def _specs(quick: bool) -> list[TrialSpec]:
    if quick:
        return classifier_specs("train", trials=QUICK_TRAIN_TRIALS) + classifier_specs(
            "test", trials=1, objects=QUICK_TEST_OBJECTS
        )
    return classifier_specs("train") + classifier_specs("test")


def _sensitivity_specs() -> list[TrialSpec]:
    specs = classifier_specs("train", trials=1, objects=SENSITIVITY_OBJECTS)
    return [TrialSpec(f"sensitivity/{s.key}", {**dict(s.params), **SENSITIVITY}) for s in specs]


def _percent(correct: int, total: int) -> float:
    return 100.0 * correct / total if total else float("nan")


def _stiffness_figure(run: Run, traces: list[dict], example: str) -> None:
    free = no_contact_trace()
    for quantity, unit, name, fig_id in (
        ("tension", "N", "cable tension", "fig4b_tension"),
        ("stiffness", "N/m", "filtered stiffness k = df/dp", "fig4c_stiffness"),
    ):
        fig, ax = plt.subplots(figsize=(5.5, 3.6))
        p_free = free.cable_position * 1e3
        y_free = free.tension if quantity == "tension" else free.stiffness
        x_free = p_free if quantity == "tension" else p_free[1:]
        ax.plot(x_free, y_free, color="tab:green", lw=2, label="no contact")
        for i, trace in enumerate(traces):
            p = np.array(trace["cable_position"], dtype=float) * 1e3
            y = np.array([np.nan if v is None else v for v in trace[quantity]], dtype=float)
            ax.plot(
                p,
                y,
                color="tab:orange",
                alpha=0.5,
                lw=1,
                label=f"{example} ('both')" if i == 0 else None,
            )
        ax.set_xlabel("cable position p [mm]")
        ax.set_ylabel(f"{name} [{unit}]")
        if quantity == "stiffness":
            ax.set_ylim(0, 450)
        ax.legend(fontsize=8)
        run.figure(
            fig,
            fig_id,
            f"004 Fig. {fig_id[4]}: {name} against cable position in a hard closing without "
            f"contact (green) and in {len(traces)} seeded grasps of the {example} with both "
            f"links in contact (orange; {FILTER_WINDOW}-sample moving average at 200 Hz). The "
            "model is deterministic, so repeated free closings coincide (the paper's 10 trials "
            "overlap too).",
        )


def run(run: Run) -> None:
    run.record_params("frog", FrogConfig())
    run.record_params(
        "pose_variation",
        {
            "height_m": HEIGHT_VARIATION,
            "lateral_m": LATERAL_VARIATION,
            "yaw_rad": YAW_VARIATION,
            "trials_per_type": {"train": QUICK_TRAIN_TRIALS, "test": 1}
            if run.quick
            else TRIALS_PER_TYPE,
        },
    )
    start = time.perf_counter()
    outcome = run.sweep("grasps", grasp_type_trial, _specs(run.quick))
    run.metric("dataset_sweep_wall_time_s", round(time.perf_counter() - start, 1))
    run.metric("dataset_workers", run.options.workers)
    results = [r.result for r in outcome.records]
    grasps = pd.DataFrame(
        [{k: v for k, v in r.items() if k not in ("trace", "finger_types")} for r in results]
    )
    grasps["finger_types"] = [",".join(r["finger_types"]) for r in results]
    run.table(grasps, "grasps", "Every simulated grasp: intended and observed type, max k.")

    train_obj, train_y, train_k = clean_grasps(results, "train")
    test_obj, test_y, test_k = clean_grasps(results, "test")
    clf = GraspTypeClassifier().fit(train_k, train_y)
    report = clf.evaluate(test_k, test_y, test_obj)
    predicted = list(clf.predict(test_k)) if test_k else []

    # --- separation of the feature (training data)
    train = pd.DataFrame({"object": train_obj, "type": train_y, "max_stiffness": train_k})
    ranges = train.groupby("type")["max_stiffness"].agg(["min", "median", "max", "count"])
    for t, row in ranges.iterrows():
        run.metric(f"train_stiffness_{t}_N_per_m", [row["min"], row["median"], row["max"]])
        run.metric(f"train_points_{t}", int(row["count"]))
    run.metric("cable_stiffness_N_per_m", FrogConfig().cable_stiffness)
    run.metric("max_stiffness_all_grasps_N_per_m", float(np.max(train_k + test_k)))
    run.metric("confusion_rows_true_cols_predicted", report.confusion.tolist())
    run.metric("confusion_labels", list(report.labels))

    # --- paper vs workbench
    correct = int(np.trace(report.confusion))
    total = int(report.confusion.sum())
    run.compare(
        quantity="overall grasp-type accuracy on the test set",
        measured=_percent(correct, total),
        paper=_percent(*PAPER_OVERALL),
        unit="%",
        tolerance=ACCURACY_TOLERANCE,
        role="held_out",
        source=SOURCE,
        note=f"{correct}/{total} usable test grasps (paper 100/150). Tolerance ours.",
    )
    for t in GRASP_TYPES:
        i = GRASP_TYPES.index(t)
        n_t = int(report.confusion[i].sum())
        run.compare(
            quantity=f"accuracy on '{t}' test grasps",
            measured=_percent(int(report.confusion[i, i]), n_t),
            paper=_percent(*PAPER_TYPE_TOTALS[t]),
            unit="%",
            tolerance=TYPE_TOLERANCE,
            role="held_out",
            source=SOURCE,
            note=f"{int(report.confusion[i, i])}/{n_t} (paper "
            f"{PAPER_TYPE_TOTALS[t][0]}/{PAPER_TYPE_TOTALS[t][1]}).",
        )
    n_test = sum(1 for r in results if r["set"] == "test")
    run.compare(
        quantity="usable test grasps (clean type, stable)",
        measured=total,
        paper=float(PAPER_OVERALL[1]),
        unit="trials",
        kind="reference" if run.quick else "approx",
        tolerance=15.0,
        source=SOURCE,
        note=f"of {n_test} simulated; mixed and unstable grasps are excluded as in 004 §III-B "
        "(the paper reports 150 counted trials, not how many it discarded). Tolerance ours.",
    )
    run.compare(
        quantity="training data points",
        measured=len(train_k),
        paper=float(PAPER_TRAINING_POINTS),
        unit="points",
        kind="reference",
        source="004 §II-D, Table I",
    )

    # --- per object beside Table II (paper values labelled as such)
    intended = pd.DataFrame(results)
    rows = []
    for name, per_type in PAPER_TABLE_II.items():
        for t in GRASP_TYPES:
            got = report.per_object_type.get((name, t), (0, 0))
            tried = intended[
                (intended["set"] == "test")
                & (intended["object"] == name)
                & (intended["intended"] == t)
            ]
            if t not in per_type and got[1] == 0 and tried.empty:
                continue
            paper = per_type.get(t)
            rows.append(
                {
                    "object": name,
                    "grasp_type": t,
                    "paper_correct": None if paper is None else paper[0],
                    "paper_trials": None if paper is None else paper[1],
                    "workbench_correct": got[0],
                    "workbench_trials": got[1],
                    "workbench_intended_trials": len(tried),
                    "workbench_realised": int((tried["observed"] == t).sum()),
                }
            )
    table = pd.DataFrame(rows)
    run.table(
        table,
        "table2_per_object",
        "004 Table II beside the workbench. paper_* columns are the PAPER'S values; "
        "workbench_trials counts usable grasps whose observed type is grasp_type, "
        "workbench_intended_trials the grasps placed for it, workbench_realised how many of "
        "those came out as intended.",
    )
    per_object = pd.DataFrame(
        [
            {
                "object": name,
                "paper_correct": sum(v[0] for v in per_type.values()),
                "paper_trials": sum(v[1] for v in per_type.values()),
                "workbench_correct": report.per_object.get(name, (0, 0))[0],
                "workbench_trials": report.per_object.get(name, (0, 0))[1],
            }
            for name, per_type in PAPER_TABLE_II.items()
        ]
    )
    run.table(per_object, "table2_overall", "Per-object totals (paper values from Table II).")
    run.table(
        pd.DataFrame(
            report.confusion,
            index=[f"true_{t}" for t in GRASP_TYPES],
            columns=[f"pred_{t}" for t in GRASP_TYPES],
        ).reset_index(names="true"),
        "confusion",
        "Test confusion matrix: rows true (observed) type, columns predicted.",
    )
    run.table(
        pd.DataFrame({"object": test_obj, "true": test_y, "predicted": predicted, "k": test_k}),
        "test_predictions",
        "Each usable test grasp with its max stiffness [N/m] and prediction.",
    )

    # --- figures: Fig. 4b-c, Fig. 4d, confusion
    both_train = [r for r in results if r["set"] == "train" and r["observed"] == "both"]
    example = "baseball" if any(r["object"] == "baseball" for r in both_train) else None
    if example is None and both_train:
        example = both_train[0]["object"]
    traces = [r["trace"] for r in both_train if r["object"] == example]
    _stiffness_figure(run, traces, example or "(no 'both' grasp)")

    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    bins = np.linspace(0, max(450.0, max(train_k + test_k, default=0) * 1.05), 46)
    for t in GRASP_TYPES:
        values = train.loc[train["type"] == t, "max_stiffness"]
        ax.hist(values, bins=bins, alpha=0.6, color=COLOURS[t], label=f"{t} ({len(values)})")
    ax.axvline(FrogConfig().cable_stiffness, color="0.4", ls=":", lw=1)
    ax.text(FrogConfig().cable_stiffness, 0.95, " k_c", transform=ax.get_xaxis_transform())
    ax.set_xlabel("maximum filtered stiffness [N/m]")
    ax.set_ylabel("training grasps")
    ax.legend(fontsize=8)
    run.figure(
        fig,
        "fig4d_stiffness_distributions",
        "004 Fig. 4d: maximum stiffness by observed grasp type (training set). The dotted "
        "line is the cable's series stiffness k_c, which caps what the actuator can see.",
    )

    fig, ax = plt.subplots(figsize=(4.2, 3.6))
    ax.imshow(report.confusion, cmap="Blues")
    for (i, j), v in np.ndenumerate(report.confusion):
        ax.text(j, i, str(v), ha="center", va="center")
    ax.set_xticks(range(3), GRASP_TYPES)
    ax.set_yticks(range(3), GRASP_TYPES)
    ax.set_xlabel("predicted")
    ax.set_ylabel("true (observed contacts)")
    run.figure(fig, "confusion", f"Test confusion matrix, accuracy {100 * report.accuracy:.0f}%.")

    # --- sensitivity: stiffer cable at a smaller step (full mode only)
    if not run.quick:
        sens = run.sweep("sensitivity", grasp_type_trial, _sensitivity_specs())
        srows = [
            {
                "object": r.result["object"],
                "intended": r.result["intended"],
                "observed": r.result["observed"],
                "max_stiffness": r.result["max_stiffness"],
                **SENSITIVITY,
            }
            for r in sens.records
        ]
        run.table(
            pd.DataFrame(srows),
            "sensitivity_stiff_cable",
            f"Sensitivity: k_c = {SENSITIVITY['cable_stiffness']:g} N/m at a "
            f"{SENSITIVITY['time_step'] * 1e3:g} ms step (default 400 N/m, 1 ms).",
        )
        by_type = pd.DataFrame(srows).groupby("observed")["max_stiffness"].agg(["min", "max"])
        run.note(
            f"Sensitivity (k_c = {SENSITIVITY['cable_stiffness']:g} N/m, "
            f"{SENSITIVITY['time_step'] * 1e3:g} ms step): max stiffness per observed type "
            + ", ".join(f"{t} {r['min']:.0f}-{r['max']:.0f} N/m" for t, r in by_type.iterrows())
            + ". A stiffer cable spreads the feature, but the object shape still moves a "
            "'distal' grasp across the 'both' range."
        )

    run.note(
        "Grasp types come from where the fixture-welded object sits (placement rule in "
        "workbench.devices.frog.rigs.proprioception); the true label is the observed contact set "
        "at the "
        "end of the grasp, and mixed or unstable grasps are left out as in 004 §II-D."
    )
    run.note(
        "The cable (k_c = 400 N/m, the explicit-coupling limit at 1 ms) is in series with the "
        "fingers, so no grasp can look stiffer than k_c to the actuator: once both links touch, "
        "the fingers are nearly rigid and k approaches k_c, but a distal contact already "
        "reaches 200-350 N/m, so 'distal' and 'both' overlap; a 'both' contact also forms late, "
        "when the tension is close to the 10 N limit, leaving few samples after it."
    )
    run.note(
        "The model has no finger twist, no bellows and rigid links, so the non-radially "
        "symmetric objects that fail on hardware (mouse, multimeter, toy pig, blocks) are not "
        "penalised for twist here; the foam block (2 N/mm per contact) is in series with the "
        "much softer cable, so its compliance barely lowers the stiffness."
    )


if __name__ == "__main__":
    raise SystemExit(main(NAME))
