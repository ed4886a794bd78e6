"""The fabric hand's grasp-and-lift dataset: specs, regeneration byte for byte, resume after an
interruption, the loader on the analysis's output, and the Fig. 7 analysis (--quick)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from analysis_runs import reproduce_quick, run_summary

from workbench.core.store import TrialStore
from workbench.core.sweep import run_sweep
from workbench.devices.ffa_hand.grip_dataset import DatasetError, load_dataset
from workbench.devices.ffa_hand.rigs.dataset import dataset_specs, success_table, write_grip_dataset
from workbench.devices.ffa_hand.rigs.grasp_lift import grasp_lift_trial

FILES = ("timeseries.parquet", "trials.parquet", "metadata.json")


def test_specs_cover_20_objects_3_pressures_5_trials() -> None:
    specs = dataset_specs()
    assert len(specs) == 300 == len({s.key for s in specs})
    combos = {(s.params["object"], s.params["pressure_kpa"]) for s in specs}
    assert combos == {(o, p) for o in range(1, 21) for p in (50, 80, 120)}
    assert {s.params["trial"] for s in specs} == set(range(5))
    assert dataset_specs([19], trials=1)[0].key == "obj19_p050_t0"
    with pytest.raises(ValueError, match="objects"):
        dataset_specs([21])
    with pytest.raises(ValueError, match="pressures"):
        dataset_specs([1], pressures_kpa=[150])
    with pytest.raises(ValueError, match="trials"):
        dataset_specs([1], trials=0)


def _sweep(tmp: Path, specs) -> list:
    with TrialStore(tmp / "store.sqlite") as store:
        return run_sweep("grasp_lift", grasp_lift_trial, specs, store, seed=7, workers=1,
                         progress=False).records  # fmt: skip


def test_regeneration_is_byte_identical_and_resume_keeps_finished_trials(tmp_path: Path) -> None:
    """Two trials of the deformable bag (object 5: its shape is drawn from the trial seed) run
    in one go, and again with an interruption after the first (the store keeps it; the rerun
    computes only the second), give byte-identical dataset files."""
    specs = dataset_specs([5], pressures_kpa=[80], trials=2)
    a = _sweep(tmp_path / "a", specs)
    write_grip_dataset(a, tmp_path / "a" / "ds", 7)
    # interrupted: only the first trial finished before the stop
    _sweep(tmp_path / "b", specs[:1])
    with TrialStore(tmp_path / "b" / "store.sqlite") as store:
        outcome = run_sweep("grasp_lift", grasp_lift_trial, specs, store, seed=7, workers=1,
                            progress=False)  # fmt: skip
    assert (outcome.resumed, outcome.computed) == (1, 1)
    write_grip_dataset(outcome.records, tmp_path / "b" / "ds", 7)
    for name in FILES:
        assert (tmp_path / "a" / "ds" / name).read_bytes() == (
            tmp_path / "b" / "ds" / name
        ).read_bytes(), name
    ds = load_dataset(tmp_path / "a" / "ds")
    assert ds.taxels.shape == (2, 280, 20) and ds.imu.shape == (2, 280, 3)
    assert list(ds.trial) == [0, 1] and list(ds.object) == [5, 5]
    assert ds.seed[0] != ds.seed[1]
    # the bag's per-trial shape is drawn from the trial seed
    sizes = [t["object_size_m"] for t in ds.metadata["trials"]]
    assert sizes[0] != sizes[1]
    meta = ds.metadata
    assert [t["seed"] for t in meta["trials"]] == [int(s) for s in ds.seed]
    assert meta["sensor_layout"]["pad_segments"] == [2, 3, 3, 3, 2]
    assert len(meta["objects"]) == 20


@pytest.fixture(scope="module")
def session(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return reproduce_quick(tmp_path_factory, ["ffa-dataset"])


def test_quick_analysis_writes_a_loadable_dataset_and_the_fig7_comparisons(
    session: Path,
) -> None:
    run_dir, summary = run_summary(session, "ffa-dataset")
    assert summary["status"] == "ok"
    ds = load_dataset(run_dir / "ffa_dataset")
    assert len(ds) == 12  # objects 5, 6, 19, 20 x 3 pressures x 1 trial
    assert sorted(set(ds.object)) == [5, 6, 19, 20]
    assert set(np.unique(ds.labels)) <= {0, 1, 2}
    X, y, row = ds.windows(50, stride=10)
    assert X.shape[1:] == (50, 20) and y.shape == row.shape
    quantities = {c["quantity"] for c in summary["comparisons"]}
    assert any("object 19" in q for q in quantities)
    assert any("object 20" in q for q in quantities)
    assert any("5, 6, 20" in q for q in quantities)
    roles = {c["quantity"]: c["role"] for c in summary["comparisons"]}
    for c in summary["comparisons"]:
        assert np.isfinite(c["measured"])
    # the chosen stand-ins' comparisons are consistency checks, the "most objects" a prediction
    assert all(r == "calibrated" for q, r in roles.items() if "object" in q and "most" not in q
               and "every trial" not in q)  # fmt: skip
    assert [r for q, r in roles.items() if "every trial" in q] == ["reproduced"]
    table = (run_dir / "success.csv").read_text().splitlines()
    assert len(table) == 1 + 12  # header + 4 objects x 3 pressures
    # the loader refuses a damaged copy of the run's dataset
    meta = json.loads((run_dir / "ffa_dataset" / "metadata.json").read_text())
    assert meta["provenance"]["code_fingerprint"]
    broken = run_dir / "ffa_dataset" / "trials.parquet"
    broken.write_bytes(broken.read_bytes()[:-10])
    with pytest.raises(DatasetError, match=r"trials\.parquet"):
        load_dataset(run_dir / "ffa_dataset")


def test_success_table_counts() -> None:
    class R:
        def __init__(self, obj: int, p: int, ok: bool, labels: list[int]) -> None:
            self.result = {
                "object": obj,
                "pressure_kpa": p,
                "success": ok,
                "lift_height": 0.05 if ok else 0.0,
                "max_tilt": 0.1,
                "label": labels,
            }

    table = success_table(
        [R(19, 50, True, [0, 0]), R(19, 50, False, [0, 2]), R(20, 120, True, [1, 1])]
    )
    row = table[(table.object == 19) & (table.pressure_kpa == 50)].iloc[0]
    assert (row.trials, row.successes, row.success_rate) == (2, 1, 0.5)
    assert row.stable == pytest.approx(0.75) and row.slipping == pytest.approx(0.25)
    assert table[table.object == 20].iloc[0]["name"] == "glass_bottle"


def test_pressures_lowest_counts_strictly_lowest_pressures() -> None:
    """Hand-made success table: object 20 is alone at the bottom at 50 kPa, tied at the bottom
    (but below the best) at 80 kPa, and everyone is equal at 120 kPa (not "lowest")."""
    import pandas as pd

    from workbench.devices.ffa_hand.rigs.dataset import pressures_lowest

    rows = [(1, 50, 1.0), (2, 50, 0.4), (20, 50, 0.2), (3, 50, 0.0)]
    rows += [(1, 80, 1.0), (2, 80, 0.2), (20, 80, 0.2)]
    rows += [(1, 120, 1.0), (2, 120, 1.0), (20, 120, 1.0)]
    table = pd.DataFrame(rows, columns=["object", "pressure_kpa", "success_rate"])
    assert pressures_lowest(table, 20, exclude={3}) == 2  # 50 (3 left out) and 80 kPa
    assert pressures_lowest(table, 20) == 1  # object 3 is lower at 50 kPa
