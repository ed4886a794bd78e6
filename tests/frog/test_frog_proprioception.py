"""FROG grasp-type proprioception rig and analysis (004 §II-D, §III-B): placement rule, seeded
trials, stiffness after contact, classifier pipeline, the analysis in --quick mode, bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from workbench.core.cli import main as cli_main
from workbench.devices.frog.diagram import FrogConfig
from workbench.devices.frog.grasp_type import GraspTypeClassifier, max_stiffness
from workbench.devices.frog.model import FrogGeometry
from workbench.devices.frog.params.objects import TEST, TRAINING
from workbench.devices.frog.rigs.proprioception import (
    HEIGHT_VARIATION,
    LATERAL_VARIATION,
    RESULT_KEYS,
    YAW_VARIATION,
    classifier_specs,
    clean_grasps,
    find_object,
    grasp_type_trial,
    no_contact_trace,
    object_centre_height,
    observed_grasp_type,
    placed_fixture,
    run_hard_grasp,
    trial_pose,
)

G = FrogGeometry()


@pytest.fixture(scope="module")
def free_closing():
    return no_contact_trace(duration=3.0)


def test_placement_heights_follow_the_finger_geometry() -> None:
    ball = find_object("baseball").obj
    can = find_object("can_of_tuna").obj
    z_f, h_d = G.flexure_height, G.distal_joint_height
    assert object_centre_height(ball, "distal") == pytest.approx(z_f + G.l3)  # pad height
    bottom = object_centre_height(can, "distal") - can.height / 2
    assert bottom == pytest.approx(z_f + h_d + 5e-3)  # above the distal flexure
    top = object_centre_height(can, "proximal") + can.height / 2
    assert top == pytest.approx(z_f + h_d - 8e-3)  # below it: the distal links curl over
    # 'both' sphere: tangent to the straight proximal link 40 mm along it; a wider sphere sits
    # higher (it meets a finger that still leans outwards)
    small = object_centre_height(find_object("plastic_pear").obj, "both")
    large = object_centre_height(find_object("softball").obj, "both")
    assert z_f + 0.035 < small < large < z_f + h_d + 0.010


@pytest.mark.parametrize(
    ("name", "grasp_type"), [("baseball", "distal"), ("container_of_wet_wipes", "both")]
)
def test_placement_gives_the_intended_contacts(name, grasp_type, free_closing) -> None:
    config = FrogConfig()
    run = run_hard_grasp(config, placed_fixture(find_object(name).obj, grasp_type))
    observed, fingers = observed_grasp_type(run)
    assert observed == grasp_type and fingers == [grasp_type] * 5
    touch = run.touching()
    assert touch["distal"].all()
    assert touch["proximal"].all() == (grasp_type == "both")
    assert run.tension[:, 0].max() >= 9.8  # the hard grasp reached its 10 N limit
    # after contact the actuator sees a much stiffer finger than the free closing (Fig. 4c)
    k_contact = max_stiffness(run.cable_position, run.tension[:, 0], 10.0)
    k_free = np.nanmax(free_closing.stiffness[40:])  # after the first filter window
    assert k_free < 20.0 and k_contact > 10 * k_free
    assert k_contact < config.cable_stiffness * 1.05  # capped by the cable in series


def test_trial_is_deterministic_and_returns_the_documented_keys() -> None:
    params = {"set": "test", "object": "large_roll_of_tape", "intended": "distal", "trial": 0}
    first = grasp_type_trial(dict(params), seed=7)
    second = grasp_type_trial(dict(params), seed=7)
    assert first == second
    assert tuple(first) == RESULT_KEYS
    assert json.loads(json.dumps(first)) == first
    assert first["observed"] == "distal" and 150.0 < first["max_stiffness"] < 420.0
    dx, dy, dz, yaw = trial_pose(7)
    assert first["object_rpy"] == [0.0, 0.0, yaw]
    z0 = object_centre_height(find_object("large_roll_of_tape").obj, "distal")
    assert first["object_position"] == pytest.approx([dx, dy, z0 + dz])
    trace = first["trace"]
    assert len(trace["time"]) == len(trace["tension"]) == len(trace["stiffness"])


def test_pose_variation_is_seeded_and_bounded() -> None:
    poses = np.array([trial_pose(s) for s in range(200)])
    assert trial_pose(3) == trial_pose(3) and trial_pose(3) != trial_pose(4)
    for column, bound in zip(
        poses.T,
        (LATERAL_VARIATION, LATERAL_VARIATION, HEIGHT_VARIATION, YAW_VARIATION),
        strict=True,
    ):
        assert np.abs(column).max() <= bound and np.abs(column).max() > 0.8 * bound


def test_dataset_specs_cover_tables_1_and_2() -> None:
    train, test = classifier_specs("train"), classifier_specs("test")
    assert len(test) == 150  # 30 (object, type) combinations x 5, 004 §III-B
    assert len(train) == 3 * sum(len(t.grasp_types) for t in TRAINING) == 45
    assert {s.params["object"] for s in test} == {t.obj.name for t in TEST}
    assert len({s.key for s in train + test}) == 195


def test_classifier_pipeline_on_synthetic_results() -> None:
    def row(dataset, obj, observed, k):
        return {"set": dataset, "object": obj, "observed": observed, "max_stiffness": k}

    rng = np.random.default_rng(0)
    centres = {"proximal": 120.0, "distal": 260.0, "both": 380.0}
    results = [
        row("train", "a", t, float(c + rng.normal(0, 8)))
        for t, c in centres.items()
        for _ in range(6)
    ]
    results += [row("train", "a", "mixed", 500.0), row("train", "a", "unstable", 10.0)]
    results += [row("test", "apple", "proximal", 125.0), row("test", "mug", "distal", 370.0)]
    results += [row("test", "mug", "distal", None)]
    _objects, types, k = clean_grasps(results, "train")
    assert len(k) == 18 and "mixed" not in types and "unstable" not in types
    test_objects, test_types, test_k = clean_grasps(results, "test")
    assert test_objects == ["apple", "mug"]  # the grasp without a stiffness is left out
    report = GraspTypeClassifier().fit(k, types).evaluate(test_k, test_types, test_objects)
    assert report.confusion.sum() == 2 and report.accuracy == pytest.approx(0.5)
    assert report.per_object == {"apple": (1, 1), "mug": (0, 1)}


def test_analysis_quick(tmp_path) -> None:
    code = cli_main(
        ["run", "frog-grasp-type-classifier", "--quick", "--out", str(tmp_path), "--no-progress"]
    )
    assert code == 0
    (run_dir,) = (tmp_path / "frog-grasp-type-classifier").iterdir()
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["status"] == "ok"
    by_quantity = {c["quantity"]: c for c in summary["comparisons"]}
    overall = by_quantity["overall grasp-type accuracy on the test set"]
    assert overall["paper"] == pytest.approx(100 / 1.5) and overall["role"] == "held_out"
    assert overall["verdict"] in ("agrees", "disagrees")
    assert (overall["verdict"] == "agrees") == (abs(overall["measured"] - 100 / 1.5) <= 10.0)
    confusion = np.array(summary["metrics"]["confusion_rows_true_cols_predicted"])
    assert confusion.sum() >= 6
    assert overall["measured"] == pytest.approx(100 * np.trace(confusion) / confusion.sum())
    for t, paper in (("proximal", 100.0), ("distal", 59.0), ("both", 70.0)):
        assert by_quantity[f"accuracy on '{t}' test grasps"]["paper"] == pytest.approx(paper)
    assert by_quantity["training data points"]["measured"] >= 25
    table = pd.read_csv(run_dir / "table2_per_object.csv")
    assert table["paper_correct"].sum() == 100 and table["paper_trials"].sum() == 150
    overall_table = pd.read_csv(run_dir / "table2_overall.csv")
    assert len(overall_table) == 21
    for name in ("fig4b_tension", "fig4c_stiffness", "fig4d_stiffness_distributions", "confusion"):
        assert (run_dir / f"{name}.png").stat().st_size > 1000
    grasps = pd.read_csv(run_dir / "grasps.csv")
    assert len(grasps) == 37 and (grasps["observed"] == grasps["intended"]).mean() > 0.7


@pytest.mark.parametrize(
    ("params", "needle"),
    [
        ({"set": "test", "object": "teapot", "intended": "distal", "trial": 0}, "not in the test"),
        ({"set": "test", "object": "mug", "intended": "palm", "trial": 0}, "'palm' is unknown"),
        ({"set": "test", "object": "mug", "intended": "both", "trial": 0}, "not 'both'"),
        ({"set": "test", "object": "mug", "intended": "distal", "trial": -1}, "trial"),
        ({"set": "test", "object": "mug", "intended": "distal", "trial": 1.5}, "trial"),
        ({"set": "val", "object": "mug", "intended": "distal", "trial": 0}, "'val' is unknown"),
        ({"set": "train", "object": "mug", "intended": "distal", "trial": 0}, "train set"),
        ({"set": "test", "object": "mug", "intended": "distal"}, "miss"),
    ],
)
def test_bad_trial_params(params, needle) -> None:
    with pytest.raises(ValueError, match=needle):
        grasp_type_trial(params, seed=0)


def test_bad_inputs_elsewhere() -> None:
    mug = find_object("mug").obj
    with pytest.raises(ValueError, match="grasp type 'side' is unknown"):
        object_centre_height(mug, "side")
    with pytest.raises(ValueError, match="trials = 0"):
        classifier_specs("test", trials=0)
    with pytest.raises(ValueError, match="dataset = 'x'"):
        classifier_specs("x")
    with pytest.raises(ValueError, match="seed"):
        trial_pose(-1)
    with pytest.raises(ValueError, match="mode = 'hard'"):
        soft = FrogConfig(mode="soft", f_nc_position=(0.0, 1.0), f_nc_tension=(0.0, 1.0))
        run_hard_grasp(soft)
    with pytest.raises(ValueError, match="max_duration"):
        run_hard_grasp(FrogConfig(), placed_fixture(mug, "distal"), max_duration=math.nan)
