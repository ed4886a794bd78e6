"""FROG grasp-type proprioception: stiffness feature and k-NN classifier (004 §II-D, §III-B).

Thin script: the grasps are ``workbench.devices.frog.rigs.proprioception`` (placement rule, seeded
pose variation, observed type), the feature and classifier ``workbench.devices.frog.grasp_type``,
the tables and figures ``workbench.devices.frog.tables`` and ``workbench.devices.frog.figures``.
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.core.sweep import TrialSpec
from workbench.devices.frog import figures, tables
from workbench.devices.frog.diagram import FrogConfig
from workbench.devices.frog.grasp_type import (
    FILTER_WINDOW,
    GRASP_TYPES,
    ClassifierReport,
    GraspTypeClassifier,
)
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


def _specs(quick: bool) -> list[TrialSpec]:
    if quick:
        return classifier_specs("train", trials=QUICK_TRAIN_TRIALS) + classifier_specs(
            "test", trials=1, objects=QUICK_TEST_OBJECTS
        )
    return classifier_specs("train") + classifier_specs("test")


def _sensitivity_specs() -> list[TrialSpec]:
    specs = classifier_specs("train", trials=1, objects=SENSITIVITY_OBJECTS)
    return [TrialSpec(f"sensitivity/{s.key}", {**dict(s.params), **SENSITIVITY}) for s in specs]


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
    run.table(
        tables.classifier_grasps_table(results),
        "grasps",
        "Every simulated grasp: intended and observed type, max k.",
    )

    train_obj, train_y, train_k = clean_grasps(results, "train")
    test_obj, test_y, test_k = clean_grasps(results, "test")
    clf = GraspTypeClassifier().fit(train_k, train_y)
    report = clf.evaluate(test_k, test_y, test_obj)
    predicted = list(clf.predict(test_k)) if test_k else []

    train = pd.DataFrame({"object": train_obj, "type": train_y, "max_stiffness": train_k})
    _feature_metrics(run, train, train_k + test_k, report)

    # --- paper vs workbench
    correct = int(np.trace(report.confusion))
    total = int(report.confusion.sum())
    run.compare(
        quantity="overall grasp-type accuracy on the test set",
        measured=tables.percent(correct, total),
        paper=tables.percent(*PAPER_OVERALL),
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
            measured=tables.percent(int(report.confusion[i, i]), n_t),
            paper=tables.percent(*PAPER_TYPE_TOTALS[t]),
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

    _tables(run, report, results, (test_obj, test_y, predicted, test_k))
    _figures(run, results, train, train_k + test_k, report)
    if not run.quick:  # sensitivity: stiffer cable at a smaller step (full mode only)
        _sensitivity(run)
    run.note(
        "Grasp types come from where the fixture-welded object sits (placement rule in "
        "workbench.devices.frog.rigs.proprioception); the true label is the observed contact set "
        "at the end of the grasp, and mixed or unstable grasps are left out as in 004 §II-D."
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


def _feature_metrics(
    run: Run, train: pd.DataFrame, all_k: list[float], report: ClassifierReport
) -> None:
    """Separation of the feature on the training data; the confusion matrix as metrics."""
    ranges = train.groupby("type")["max_stiffness"].agg(["min", "median", "max", "count"])
    for t, row in ranges.iterrows():
        run.metric(f"train_stiffness_{t}_N_per_m", [row["min"], row["median"], row["max"]])
        run.metric(f"train_points_{t}", int(row["count"]))
    run.metric("cable_stiffness_N_per_m", FrogConfig().cable_stiffness)
    run.metric("max_stiffness_all_grasps_N_per_m", float(np.max(all_k)))
    run.metric("confusion_rows_true_cols_predicted", report.confusion.tolist())
    run.metric("confusion_labels", list(report.labels))


def _tables(
    run: Run, report: ClassifierReport, results: list[dict], test: tuple[list, ...]
) -> None:
    """Table II beside the workbench, the confusion matrix and the test predictions."""
    run.table(
        tables.classifier_table2(report, results, PAPER_TABLE_II),
        "table2_per_object",
        "004 Table II beside the workbench. paper_* columns are the PAPER'S values; "
        "workbench_trials counts usable grasps whose observed type is grasp_type, "
        "workbench_intended_trials the grasps placed for it, workbench_realised how many of "
        "those came out as intended.",
    )
    run.table(
        tables.classifier_table2_overall(report, PAPER_TABLE_II),
        "table2_overall",
        "Per-object totals (paper values from Table II).",
    )
    run.table(
        tables.confusion_table(report),
        "confusion",
        "Test confusion matrix: rows true (observed) type, columns predicted.",
    )
    test_obj, test_y, predicted, test_k = test
    run.table(
        pd.DataFrame({"object": test_obj, "true": test_y, "predicted": predicted, "k": test_k}),
        "test_predictions",
        "Each usable test grasp with its max stiffness [N/m] and prediction.",
    )


def _figures(
    run: Run,
    results: list[dict],
    train: pd.DataFrame,
    all_k: list[float],
    report: ClassifierReport,
) -> None:
    """004 Fig. 4b-c (free closing vs 'both' grasps), Fig. 4d and the confusion matrix."""
    example, traces = tables.example_both_traces(results)
    example = example or "(no 'both' grasp)"
    free = no_contact_trace()
    for quantity, fig_id in (("tension", "fig4b_tension"), ("stiffness", "fig4c_stiffness")):
        run.figure(
            figures.closing_figure(free, traces, example, quantity),
            fig_id,
            f"004 Fig. {fig_id[4]}: {figures.CLOSING_QUANTITIES[quantity][1]} against cable "
            f"position in a hard closing without contact (green) and in {len(traces)} seeded "
            f"grasps of the {example} with both links in contact (orange; {FILTER_WINDOW}-sample "
            "moving average at 200 Hz). The model is deterministic, so repeated free closings "
            "coincide (the paper's 10 trials overlap too).",
        )
    run.figure(
        figures.stiffness_distribution_figure(
            train, max(all_k, default=0), FrogConfig().cable_stiffness
        ),
        "fig4d_stiffness_distributions",
        "004 Fig. 4d: maximum stiffness by observed grasp type (training set). The dotted "
        "line is the cable's series stiffness k_c, which caps what the actuator can see.",
    )
    run.figure(
        figures.confusion_figure(report.confusion),
        "confusion",
        f"Test confusion matrix, accuracy {100 * report.accuracy:.0f}%.",
    )


def _sensitivity(run: Run) -> None:
    """The training grasps of SENSITIVITY_OBJECTS with a stiffer cable at a smaller step."""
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


if __name__ == "__main__":
    raise SystemExit(main(NAME))
