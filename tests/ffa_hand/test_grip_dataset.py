"""Grip dataset writer and loader: round trip, determinism, validation, select and windows."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from workbench.devices.ffa_hand import grip_dataset as gd
from workbench.devices.ffa_hand import grip_dataset_writer as gdw
from workbench.devices.ffa_hand.grip_dataset import DatasetError, load_dataset
from workbench.devices.ffa_hand.grip_dataset_writer import write_dataset
from workbench.devices.ffa_hand.grip_labels import STATE_NAMES

FILES = ("timeseries.parquet", "trials.parquet", "metadata.json")
OBJECTS = (1, 2, 9)
PRESSURES = (50, 120)
TRIALS = (0, 1)


def make_trial(obj: int, kpa: int, trial: int, n: int = 60) -> dict:
    """A synthetic trial result with seeded random values of the rig's schema."""
    seed = 1000 * obj + 10 * kpa + trial
    rng = np.random.default_rng(seed)
    label = np.zeros(n, dtype=int)
    label[rng.integers(n // 3, n) :] = 1
    label[rng.integers(2 * n // 3, n) :] = 2
    phase = np.repeat([0, 1, 2], [n // 3, n // 3, n - 2 * (n // 3)])
    return {
        "object": obj,
        "pressure_kpa": kpa,
        "trial": trial,
        "seed": seed,
        "time": (np.arange(n) * 0.01).tolist(),
        "taxel_voltage": rng.uniform(0.0, 3.3, (n, 20)).tolist(),
        "imu_accel": (rng.normal(0.0, 0.1, (n, 3)) + np.array([0.0, 0.0, 9.81])).tolist(),
        "chamber_pressure": rng.uniform(0.0, kpa * 1e3, (n, 5)).tolist(),
        "label": label.tolist(),
        "phase": phase.tolist(),
        "success": bool(rng.integers(2)),
        "lift_height": float(rng.uniform(0.0, 0.05)),
        "max_tilt": float(rng.uniform(0.0, 0.3)),
        "wall_time": float(rng.uniform(1.0, 2.0)),  # ignored by the writer
    }


def make_trials(n: int = 60) -> list[dict]:
    trials = [make_trial(o, p, t, n) for o in OBJECTS for p in PRESSURES for t in TRIALS]
    return trials[::-1]  # unsorted on purpose


META = {
    "objects": {"1": "wineglass", "2": "banana", "9": "chips"},
    "pressures_kpa": list(PRESSURES),
    "sensor_layout": {"fingers": list(gd.FINGERS), "taxels_per_finger": 4},
    "provenance": {"git_commit": "abc", "seed": 0},
}


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[dict]]:
    trials = make_trials()
    out = write_dataset(trials, tmp_path_factory.mktemp("ds") / "dataset", META)
    return out, trials


@pytest.fixture
def copy(written: tuple[Path, list[dict]], tmp_path: Path) -> Path:
    """A private copy of the written dataset, to damage."""
    dst = tmp_path / "copy"
    dst.mkdir()
    for name in FILES:
        (dst / name).write_bytes((written[0] / name).read_bytes())
    return dst


def _rewrite(folder: Path, name: str, table: pa.Table) -> None:
    """Replace a Parquet file and update its checksum, as a careless editor would."""
    pq.write_table(table, folder / name)
    meta = json.loads((folder / "metadata.json").read_text())
    meta["files"][name]["sha256"] = hashlib.sha256((folder / name).read_bytes()).hexdigest()
    (folder / "metadata.json").write_text(json.dumps(meta))


def _set(table: pa.Table, column: str, row: int, value: object) -> pa.Table:
    values = table.column(column).to_pylist()
    values[row] = value
    i = table.column_names.index(column)
    return table.set_column(i, table.field(i), pa.array(values, type=table.field(i).type))


# --- round trip ---------------------------------------------------------------------------------


def test_round_trip_values_exact(written: tuple[Path, list[dict]]) -> None:
    out, trials = written
    ds = load_dataset(out)
    expected = sorted(trials, key=lambda r: (r["object"], r["pressure_kpa"], r["trial"]))
    assert len(ds) == 12 and not ds.ragged
    assert ds.keys() == [(r["object"], r["pressure_kpa"], r["trial"]) for r in expected]
    assert ds.taxels.shape == (12, 60, 20) and ds.taxels.dtype == np.float32
    assert ds.imu.shape == (12, 60, 3) and ds.chamber_pressure.shape == (12, 60, 5)
    assert ds.labels.dtype == np.int64 and ds.labels.shape == (12, 60)
    assert ds.pressure is ds.chamber_pressure
    for i, r in enumerate(expected):
        np.testing.assert_array_equal(ds.taxels[i], np.float32(r["taxel_voltage"]))
        np.testing.assert_array_equal(ds.imu[i], np.array(r["imu_accel"]))
        np.testing.assert_array_equal(ds.chamber_pressure[i], np.array(r["chamber_pressure"]))
        np.testing.assert_array_equal(ds.time[i], np.array(r["time"]))
        np.testing.assert_array_equal(ds.labels[i], r["label"])
        np.testing.assert_array_equal(ds.phase[i], r["phase"])
        assert ds.seed[i] == r["seed"] and ds.success[i] == r["success"]
        assert ds.lift_height[i] == r["lift_height"] and ds.max_tilt[i] == r["max_tilt"]
        assert ds.n_samples[i] == 60
    # Exact float64 values in the long-format file itself, in sorted row order.
    table = pq.read_table(out / "timeseries.parquet")
    assert table.column_names[:5] == ["object", "pressure_kpa", "trial", "sample", "time"]
    assert table.column_names[-2:] == ["label", "phase"]
    np.testing.assert_array_equal(
        table.column("taxel_07").to_numpy(),
        np.concatenate([np.array(r["taxel_voltage"])[:, 7] for r in expected]),
    )
    assert "wall_time" not in pq.read_table(out / "trials.parquet").column_names


def test_metadata_contents(written: tuple[Path, list[dict]]) -> None:
    out, _ = written
    meta = json.loads((out / "metadata.json").read_text())
    for key, value in META.items():
        assert meta[key] == value
    assert meta["schema_version"] == gd.SCHEMA_VERSION
    assert meta["n_trials"] == 12 and meta["n_samples"] == 12 * 60
    assert meta["columns"]["taxel_05"]["unit"] == "V"
    assert "index taxel 1" in meta["columns"]["taxel_05"]["description"]
    assert meta["columns"]["imu_z"]["unit"] == "m/s^2"
    assert meta["columns"]["pressure_0"]["unit"] == "Pa"
    for name in FILES[:2]:
        digest = hashlib.sha256((out / name).read_bytes()).hexdigest()
        assert meta["files"][name]["sha256"] == digest
    assert load_dataset(out).metadata == meta
    assert gd.LABEL_NAMES == STATE_NAMES
    assert sorted(p.name for p in out.iterdir()) == sorted(FILES)
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".")]  # no temp left


def test_ragged_lengths_load_as_tuples(tmp_path: Path) -> None:
    trials = [make_trial(1, 50, 0, 60), make_trial(1, 50, 1, 55)]
    ds = load_dataset(write_dataset(trials, tmp_path / "d", {}))
    assert ds.ragged and isinstance(ds.taxels, tuple)
    assert [x.shape for x in ds.taxels] == [(60, 20), (55, 20)]
    np.testing.assert_array_equal(ds.n_samples, [60, 55])
    np.testing.assert_array_equal(ds.labels[1], trials[1]["label"])
    # A selection of equal-length trials stacks again.
    assert ds.select(trials=1).taxels.shape == (1, 55, 20)


# --- determinism --------------------------------------------------------------------------------


def test_byte_identical_and_path_independent(tmp_path: Path) -> None:
    a = write_dataset(make_trials(), tmp_path / "first", META)
    b = write_dataset(list(reversed(make_trials())), tmp_path / "x" / "other_name", META)
    for name in FILES:
        data = (a / name).read_bytes()
        assert data == (b / name).read_bytes(), name
        for token in ("first", "other_name", str(tmp_path)):
            assert token.encode() not in data, (name, token)
    # Rewriting over an existing dataset replaces it, same bytes.
    before = {name: (a / name).read_bytes() for name in FILES}
    write_dataset(make_trials(), a, META)
    assert before == {name: (a / name).read_bytes() for name in FILES}


def test_byte_identical_across_processes(tmp_path: Path) -> None:
    """No per-process state (hash seeds, clocks) reaches the files."""
    script = (
        "import sys; sys.path.insert(0, sys.argv[2]); import test_grip_dataset as t; "
        "from pathlib import Path; t.write_dataset(t.make_trials(), Path(sys.argv[1]), t.META)"
    )
    here = str(Path(__file__).parent)
    subprocess.run([sys.executable, "-c", script, str(tmp_path / "p"), here], check=True)
    write_dataset(make_trials(), tmp_path / "q", META)
    for name in FILES:
        assert (tmp_path / "p" / name).read_bytes() == (tmp_path / "q" / name).read_bytes()


# --- loader errors ------------------------------------------------------------------------------


def test_missing_folder(tmp_path: Path) -> None:
    with pytest.raises(DatasetError, match=r"no such folder.*workbench run ffa-dataset"):
        load_dataset(tmp_path / "nope")


@pytest.mark.parametrize("name", FILES)
def test_missing_file(copy: Path, name: str) -> None:
    (copy / name).unlink()
    with pytest.raises(DatasetError, match=f"missing {name}.*workbench run ffa-dataset"):
        load_dataset(copy)


@pytest.mark.parametrize("name", FILES[:2])
def test_corrupt_bytes_fail_checksum(copy: Path, name: str) -> None:
    data = bytearray((copy / name).read_bytes())
    data[len(data) // 2] ^= 0xFF
    (copy / name).write_bytes(bytes(data))
    with pytest.raises(DatasetError, match=f"{name} has sha256 .* corrupt or was edited"):
        load_dataset(copy)


def test_edited_value_fails_checksum(copy: Path) -> None:
    table = pq.read_table(copy / "timeseries.parquet")
    pq.write_table(_set(table, "taxel_03", 5, 9.0), copy / "timeseries.parquet")
    with pytest.raises(DatasetError, match=r"timeseries.parquet has sha256"):
        load_dataset(copy)


def test_unreadable_parquet(copy: Path) -> None:
    (copy / "trials.parquet").write_bytes(b"not a parquet file")
    meta = json.loads((copy / "metadata.json").read_text())
    meta["files"]["trials.parquet"]["sha256"] = hashlib.sha256(b"not a parquet file").hexdigest()
    (copy / "metadata.json").write_text(json.dumps(meta))
    with pytest.raises(DatasetError, match=r"trials.parquet is not readable Parquet"):
        load_dataset(copy)


def test_unreadable_metadata(copy: Path) -> None:
    (copy / "metadata.json").write_text("{truncated")
    with pytest.raises(DatasetError, match=r"metadata.json is not readable JSON"):
        load_dataset(copy)


@pytest.mark.parametrize("column", ["taxel_19", "label", "imu_y"])
def test_missing_column(copy: Path, column: str) -> None:
    table = pq.read_table(copy / "timeseries.parquet")
    _rewrite(copy, "timeseries.parquet", table.drop_columns([column]))
    with pytest.raises(DatasetError, match=f"lacks the columns \\['{column}'\\]"):
        load_dataset(copy)


def test_wrong_column_type(copy: Path) -> None:
    table = pq.read_table(copy / "trials.parquet")
    i = table.column_names.index("seed")
    table = table.set_column(i, "seed", table.column("seed").cast(pa.float64()))
    _rewrite(copy, "trials.parquet", table)
    with pytest.raises(DatasetError, match=r"'seed' has type double, expected int64"):
        load_dataset(copy)


@pytest.mark.parametrize("version", [2, None])
def test_wrong_schema_version(copy: Path, version: int | None) -> None:
    meta = json.loads((copy / "metadata.json").read_text())
    meta["schema_version"] = version
    (copy / "metadata.json").write_text(json.dumps(meta))
    with pytest.raises(DatasetError, match=r"schema version .*reads version 1"):
        load_dataset(copy)


def test_nan_value(copy: Path) -> None:
    table = pq.read_table(copy / "timeseries.parquet")
    _rewrite(copy, "timeseries.parquet", _set(table, "imu_x", 61, float("nan")))
    # Row 61 is sample 1 of the second trial in sorted order: (object 1, 50 kPa, trial 1).
    with pytest.raises(
        DatasetError, match=r"'imu_x' is NaN or inf at trial \(object 1, 50 kPa, trial 1"
    ):
        load_dataset(copy)


def test_nan_trial_scalar(copy: Path) -> None:
    table = pq.read_table(copy / "trials.parquet")
    _rewrite(copy, "trials.parquet", _set(table, "max_tilt", 0, float("nan")))
    with pytest.raises(DatasetError, match=r"'max_tilt' is NaN"):
        load_dataset(copy)


def test_label_out_of_range(copy: Path) -> None:
    table = pq.read_table(copy / "timeseries.parquet")
    _rewrite(copy, "timeseries.parquet", _set(table, "label", 3, 3))
    with pytest.raises(DatasetError, match=r"label 3 at trial .*sample 3; allowed 0..2"):
        load_dataset(copy)


def test_trial_table_missing_row(copy: Path) -> None:
    table = pq.read_table(copy / "trials.parquet")
    _rewrite(copy, "trials.parquet", table.slice(1))
    with pytest.raises(DatasetError, match=r"records 12 trials .* files hold 11 trials"):
        load_dataset(copy)


def test_trial_table_wrong_key(copy: Path) -> None:
    table = pq.read_table(copy / "trials.parquet")
    _rewrite(copy, "trials.parquet", _set(table, "trial", 1, 3))  # (1, 50, 1) -> (1, 50, 3)
    with pytest.raises(DatasetError, match=r"inconsistent trial tables"):
        load_dataset(copy)


def test_trial_table_wrong_length(copy: Path) -> None:
    table = pq.read_table(copy / "trials.parquet")
    n = table.column("n_samples").to_pylist()
    table = _set(_set(table, "n_samples", 0, n[0] - 1), "n_samples", 1, n[1] + 1)
    _rewrite(copy, "trials.parquet", table)
    with pytest.raises(DatasetError, match=r"inconsistent trial tables"):
        load_dataset(copy)


def test_interrupted_write_leaves_no_dataset(tmp_path: Path, monkeypatch) -> None:
    calls = []

    def boom(path: Path, text: str) -> None:
        calls.append(path)
        raise KeyboardInterrupt

    monkeypatch.setattr(gdw, "write_text", boom)
    with pytest.raises(KeyboardInterrupt):
        write_dataset(make_trials(), tmp_path / "d", META)
    assert calls and calls[0].name == "metadata.json"
    assert list(tmp_path.iterdir()) == []  # neither the dataset nor the temp folder


# --- select and windows -------------------------------------------------------------------------


def test_select(written: tuple[Path, list[dict]]) -> None:
    ds = load_dataset(written[0])
    sub = ds.select(objects=[2, 9], pressures=120)
    assert sub.keys() == [(2, 120, 0), (2, 120, 1), (9, 120, 0), (9, 120, 1)]
    assert sub.taxels.shape == (4, 60, 20)
    i = ds.keys().index((9, 120, 1))
    np.testing.assert_array_equal(sub.taxels[3], ds.taxels[i])
    np.testing.assert_array_equal(sub.labels[3], ds.labels[i])
    assert sub.seed[3] == ds.seed[i]
    assert len(ds.select(trials=[0])) == 6 and len(ds.select()) == 12
    with pytest.raises(ValueError, match=r"objects \[4\] not in the dataset"):
        ds.select(objects=[1, 4])
    with pytest.raises(ValueError, match=r"must be ints"):
        ds.select(pressures=[50.0])


@pytest.mark.parametrize(("length", "stride"), [(50, 1), (10, 7), (60, 3)])
def test_windows(written: tuple[Path, list[dict]], length: int, stride: int) -> None:
    ds = load_dataset(written[0]).select(objects=[1, 9])
    X, y, row = ds.windows(length=length, stride=stride)
    per = len(range(0, 60 - length + 1, stride))
    assert X.shape == (len(ds) * per, length, 20) and X.dtype == np.float32
    assert y.shape == row.shape == (len(ds) * per,)
    np.testing.assert_array_equal(row, np.repeat(np.arange(len(ds)), per))
    for m in (0, per - 1, per, len(y) - 1):  # first/last window of trials: none crosses
        i, s = int(row[m]), (m % per) * stride
        np.testing.assert_array_equal(X[m], ds.taxels[i, s : s + length])
        assert y[m] == ds.labels[i, s + length - 1]


def test_windows_errors(tmp_path: Path) -> None:
    ds = load_dataset(
        write_dataset([make_trial(1, 50, 0, 60), make_trial(3, 80, 2, 40)], tmp_path / "d", {})
    )
    X, _, row = ds.windows(length=40, stride=5)
    assert X.shape == (5 + 1, 40, 20) and row.tolist() == [0] * 5 + [1]
    with pytest.raises(ValueError, match=r"\(object 3, 80 kPa, trial 2\) has 40 samples, shorter"):
        ds.windows(length=50)
    with pytest.raises(ValueError, match=r"stride must be an int >= 1"):
        ds.windows(stride=0)


# --- write validation ---------------------------------------------------------------------------


def _bad(**changes: object) -> list[dict]:
    trials = make_trials(20)
    trials[3].update(changes)  # trials[3] is (object 9, 50 kPa, trial 0)
    return trials


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        (
            {"taxel_voltage": np.zeros((20, 19))},
            r"taxel_voltage has shape \(20, 19\), expected \(20, 20\)",
        ),
        ({"imu_accel": np.zeros((19, 3))}, r"imu_accel has shape \(19, 3\)"),
        ({"chamber_pressure": np.zeros(20)}, r"chamber_pressure has shape \(20,\)"),
        ({"label": [0] * 19 + [3]}, r"label\[19\] = 3; allowed 0..2"),
        ({"label": [0] * 19}, "label has 19 samples, time has 20"),
        ({"label": [0.0] * 20}, "label must be a 1-D list of ints"),
        ({"phase": [-1] * 20}, r"phase\[0\] = -1"),
        ({"taxel_voltage": np.full((20, 20), np.nan)}, r"taxel_voltage \[V\] must be finite"),
        ({"time": [0.0] * 20}, "time must increase strictly"),
        ({"lift_height": float("inf")}, "lift_height = inf m must be finite"),
        ({"success": 1}, "success must be a bool"),
        ({"seed": -1}, r"seed = -1; allowed range \[0, 9223372036854775808\)"),
        ({"object": True}, "object must be an int"),
    ],
)
def test_write_validation_names_the_trial(tmp_path: Path, changes: dict, message: str) -> None:
    trials = _bad(**changes)
    with pytest.raises(ValueError, match=message) as err:
        write_dataset(trials, tmp_path / "d", META)
    if "object" not in changes:
        assert "trials[3] (object 9, 50 kPa, trial 0)" in str(err.value)
    assert not (tmp_path / "d").exists()


def test_write_validation_other(tmp_path: Path) -> None:
    trials = make_trials(20)
    with pytest.raises(ValueError, match=r"duplicate trial \(object 2, 120 kPa, trial 1\)"):
        write_dataset([*trials, make_trial(2, 120, 1, 20)], tmp_path / "d", META)
    with pytest.raises(ValueError, match=r"lacks the keys \['label'\]"):
        write_dataset([{k: v for k, v in trials[0].items() if k != "label"}], tmp_path / "d", {})
    with pytest.raises(ValueError, match=r"non-empty sequence"):
        write_dataset([], tmp_path / "d", META)
    with pytest.raises(ValueError, match=r"reserved keys \['schema_version'\]"):
        write_dataset(trials, tmp_path / "d", {"schema_version": 9})
    with pytest.raises(ValueError, match=r"not JSON-serialisable"):
        write_dataset(trials, tmp_path / "d", {"x": object()})
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "figure.png").write_bytes(b"")
    with pytest.raises(ValueError, match=r"refusing to replace"):
        write_dataset(trials, tmp_path / "busy", META)
    assert (tmp_path / "busy" / "figure.png").exists()


def test_module_does_not_import_torch() -> None:
    code = (
        "import sys, workbench.devices.ffa_hand.grip_dataset, "
        "workbench.devices.ffa_hand.grip_dataset_writer; assert 'torch' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
