"""Writing grasp-and-lift trials as a grip dataset folder (:mod:`.grip_dataset` loads it).

:func:`write_dataset` validates every trial result (shapes, finite values, strictly increasing
time, labels and phases in 0..2, unique keys; a malformed trial is named), builds the two Parquet
files from explicit Arrow schemas with fixed writer options and writes ``metadata.json`` with
sorted keys, so identical trials and metadata give byte-identical files (for one pyarrow
version, recorded in the metadata). It writes into a hidden temporary folder beside the target,
``metadata.json`` last, and renames the folder into place: an interrupted write never leaves a
folder that loads (``urdf/ffa_hand/README.md``, "Grip dataset").
"""

from __future__ import annotations

import hashlib
import io
import itertools
import json
import math
import os
import shutil
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from workbench.core.atomic import umask, write_bytes, write_text
from workbench.core.store import json_default
from workbench.devices.ffa_hand.grip_dataset import (
    FORMAT,
    IMU_COLUMNS,
    KEY_COLUMNS,
    LABEL_NAMES,
    METADATA_FILE,
    N_CHAMBERS,
    N_IMU,
    N_TAXELS,
    PHASE_NAMES,
    PRESSURE_COLUMNS,
    SCHEMA_VERSION,
    TAXEL_COLUMNS,
    TIMESERIES_FILE,
    TRIALS_FILE,
    arrow_schemas,
    codes_text,
    column_table,
    trial_name,
)

__all__ = ["write_dataset"]

# Parquet writer options, fixed so the bytes do not depend on library defaults.
_PARQUET_OPTIONS: dict[str, Any] = {
    "compression": "zstd",
    "compression_level": 3,
    "use_dictionary": False,
    "write_statistics": True,
    "version": "2.6",
    "data_page_version": "1.0",
    "row_group_size": 1 << 20,
    "store_schema": True,
}

# Keys write_dataset adds to metadata.json; the caller's metadata must not use them.
_RESERVED = ("format", "schema_version", "columns", "n_trials", "n_samples", "files", "writer")


# --- writing ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Trial:
    object: int
    pressure_kpa: int
    trial: int
    seed: int
    success: bool
    lift_height: float
    max_tilt: float
    time: NDArray[np.float64]
    taxels: NDArray[np.float64]
    imu: NDArray[np.float64]
    pressure: NDArray[np.float64]
    label: NDArray[np.int64]
    phase: NDArray[np.int64]

    @property
    def key(self) -> tuple[int, int, int]:
        return (self.object, self.pressure_kpa, self.trial)


def _int(where: str, name: str, value: object, low: int, high: int) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{where}: {name} must be an int, got {value!r}.")
    if not low <= int(value) < high:
        raise ValueError(f"{where}: {name} = {value}; allowed range [{low}, {high}).")
    return int(value)


def _float(where: str, name: str, value: object, unit: str) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)):
        raise ValueError(f"{where}: {name} must be a number [{unit}], got {value!r}.")
    if not math.isfinite(float(value)):
        raise ValueError(f"{where}: {name} = {value} {unit} must be finite.")
    return float(value)


def _array(where: str, name: str, value: object, shape: tuple[int, ...], unit: str) -> NDArray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{where}: {name} is not a numeric array ({err}).") from err
    want = "(" + ", ".join("T" if n < 0 else str(n) for n in shape) + ")"
    if arr.ndim != len(shape) or any(
        n >= 0 and m != n for m, n in zip(arr.shape, shape, strict=True)
    ):
        raise ValueError(f"{where}: {name} has shape {arr.shape}, expected {want} [{unit}].")
    if not np.all(np.isfinite(arr)):
        bad = int(np.argwhere(~np.isfinite(arr))[0, 0])
        raise ValueError(f"{where}: {name} [{unit}] must be finite; sample {bad} is {arr[bad]!r}.")
    return arr


def _codes(where: str, name: str, value: object, names: Sequence[str]) -> NDArray[np.int64]:
    arr = np.asarray(value)
    if arr.ndim != 1 or not (arr.size == 0 or np.issubdtype(arr.dtype, np.integer)):
        raise ValueError(
            f"{where}: {name} must be a 1-D list of ints, got dtype {arr.dtype}, shape {arr.shape}."
        )
    arr = arr.astype(np.int64)
    bad = np.flatnonzero((arr < 0) | (arr >= len(names)))
    if bad.size:
        raise ValueError(
            f"{where}: {name}[{bad[0]}] = {arr[bad[0]]}; allowed 0..{len(names) - 1} "
            f"({codes_text(names)})."
        )
    return arr


_REQUIRED = (
    "object",
    "pressure_kpa",
    "trial",
    "seed",
    "time",
    "taxel_voltage",
    "imu_accel",
    "chamber_pressure",
    "label",
    "phase",
    "success",
    "lift_height",
    "max_tilt",
)


def _check_trial(index: int, result: object) -> _Trial:
    where = f"trials[{index}]"
    if not isinstance(result, Mapping):
        raise ValueError(
            f"{where} must be a mapping (a trial result), got {type(result).__name__}."
        )
    missing = [k for k in _REQUIRED if k not in result]
    if missing:
        raise ValueError(
            f"{where} lacks the keys {missing}; a trial result needs {list(_REQUIRED)}."
        )
    key = (
        _int(where, "object", result["object"], 1, 2**31),
        _int(where, "pressure_kpa", result["pressure_kpa"], 1, 2**31),
        _int(where, "trial", result["trial"], 0, 2**31),
    )
    where = f"trials[{index}] {trial_name(key)}"
    time = _array(where, "time", result["time"], (-1,), "s")
    n = time.shape[0]
    if n < 1:
        raise ValueError(f"{where}: time is empty; a trial needs at least one sample.")
    if np.any(np.diff(time) <= 0.0):
        bad = int(np.flatnonzero(np.diff(time) <= 0.0)[0]) + 1
        raise ValueError(
            f"{where}: time must increase strictly; sample {bad} is {time[bad]} s after "
            f"{time[bad - 1]} s."
        )
    success = result["success"]
    if not isinstance(success, (bool, np.bool_)):
        raise ValueError(f"{where}: success must be a bool, got {success!r}.")
    label = _codes(where, "label", result["label"], LABEL_NAMES)
    phase = _codes(where, "phase", result["phase"], PHASE_NAMES)
    for name, arr in (("label", label), ("phase", phase)):
        if arr.shape != (n,):
            raise ValueError(f"{where}: {name} has {arr.shape[0]} samples, time has {n}.")
    return _Trial(
        object=key[0],
        pressure_kpa=key[1],
        trial=key[2],
        seed=_int(where, "seed", result["seed"], 0, 2**63),
        success=bool(success),
        lift_height=_float(where, "lift_height", result["lift_height"], "m"),
        max_tilt=_float(where, "max_tilt", result["max_tilt"], "rad"),
        time=time,
        taxels=_array(where, "taxel_voltage", result["taxel_voltage"], (n, N_TAXELS), "V"),
        imu=_array(where, "imu_accel", result["imu_accel"], (n, N_IMU), "m/s^2"),
        pressure=_array(
            where, "chamber_pressure", result["chamber_pressure"], (n, N_CHAMBERS), "Pa"
        ),
        label=label,
        phase=phase,
    )


def _parquet_bytes(table: Any) -> bytes:
    import pyarrow.parquet as pq

    buffer = io.BytesIO()
    pq.write_table(table, buffer, **_PARQUET_OPTIONS)
    return buffer.getvalue()


def _tables(trials: Sequence[_Trial]) -> tuple[Any, Any]:
    import pyarrow as pa

    series_schema, trials_schema = arrow_schemas()
    n = np.array([t.time.shape[0] for t in trials])
    cols: dict[str, NDArray] = {
        name: np.repeat([getattr(t, name) for t in trials], n) for name in KEY_COLUMNS
    }
    cols["sample"] = np.concatenate([np.arange(k) for k in n])
    cols["time"] = np.concatenate([t.time for t in trials])
    for names, attr in (
        (TAXEL_COLUMNS, "taxels"),
        (IMU_COLUMNS, "imu"),
        (PRESSURE_COLUMNS, "pressure"),
    ):
        block = np.concatenate([getattr(t, attr) for t in trials])
        cols.update({name: block[:, j] for j, name in enumerate(names)})
    cols["label"] = np.concatenate([t.label for t in trials])
    cols["phase"] = np.concatenate([t.phase for t in trials])
    series = pa.table(
        [pa.array(cols[f.name], type=f.type) for f in series_schema], schema=series_schema
    )
    rows: dict[str, Any] = {
        name: [getattr(t, name) for t in trials]
        for name in (*KEY_COLUMNS, "seed", "success", "lift_height", "max_tilt")
    }
    rows["n_samples"] = n
    table = pa.table(
        [pa.array(rows[f.name], type=f.type) for f in trials_schema], schema=trials_schema
    )
    return series, table


def write_dataset(trials: Sequence[Mapping], out_dir: Path, metadata: Mapping) -> Path:
    """Write trial results as a dataset folder ``out_dir``; return its path.

    Args:
        trials: trial result mappings (keys and units: :mod:`.grip_dataset`), in any
            order; written sorted by (object, pressure_kpa, trial). Keys outside the schema
            (``wall_time``, ...) are ignored.
        out_dir: the dataset folder. Replaced if it is an existing dataset (or empty folder);
            any other existing path is refused.
        metadata: JSON-serialisable mapping with string keys (object table, pressures, seeds,
            sensor layout, provenance), written to metadata.json with the schema fields added.

    Raises:
        ValueError: no trials, a malformed trial (naming it: shapes, label or phase outside
            0..2, non-finite values, non-increasing time), duplicate (object, pressure_kpa,
            trial) keys, metadata not JSON-serialisable or using a reserved key, or ``out_dir``
            an existing path that is not a dataset.
    """
    import pyarrow

    if isinstance(trials, Mapping) or not isinstance(trials, Sequence) or len(trials) == 0:
        raise ValueError("trials must be a non-empty sequence of trial result mappings.")
    if not isinstance(metadata, Mapping) or not all(isinstance(k, str) for k in metadata):
        raise ValueError("metadata must be a mapping with str keys.")
    clash = sorted(set(metadata) & set(_RESERVED))
    if clash:
        raise ValueError(f"metadata uses the reserved keys {clash}; write_dataset sets them.")
    try:
        user = json.loads(json.dumps(dict(metadata), allow_nan=False, default=json_default))
    except (TypeError, ValueError) as err:
        raise ValueError(f"metadata is not JSON-serialisable ({err}).") from err

    checked = sorted((_check_trial(i, r) for i, r in enumerate(trials)), key=lambda t: t.key)
    for a, b in itertools.pairwise(checked):
        if a.key == b.key:
            raise ValueError(f"duplicate trial {trial_name(a.key)}: each key must appear once.")

    series, table = _tables(checked)
    blobs = {TIMESERIES_FILE: _parquet_bytes(series), TRIALS_FILE: _parquet_bytes(table)}
    meta = {
        **user,
        "format": FORMAT,
        "schema_version": SCHEMA_VERSION,
        "columns": column_table(),
        "n_trials": len(checked),
        "n_samples": int(series.num_rows),
        "files": {
            name: {"sha256": hashlib.sha256(data).hexdigest(), "bytes": len(data)}
            for name, data in blobs.items()
        },
        "writer": {"pyarrow": pyarrow.__version__, "parquet": dict(_PARQUET_OPTIONS)},
    }
    meta_text = json.dumps(meta, indent=2, sort_keys=True, allow_nan=False) + "\n"

    out_dir = Path(out_dir)
    _check_replaceable(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", suffix=".tmp", dir=out_dir.parent))
    try:
        os.chmod(tmp, 0o777 & ~umask())  # mkdtemp makes 0700; give the usual permissions
        for name, data in blobs.items():
            write_bytes(tmp / name, data)
        write_text(tmp / METADATA_FILE, meta_text)  # last: a folder without it never loads
        _swap_into_place(tmp, out_dir)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out_dir


def _check_replaceable(out_dir: Path) -> None:
    if not out_dir.exists() and not out_dir.is_symlink():
        return
    if not out_dir.is_dir() or out_dir.is_symlink():
        raise ValueError(f"{str(out_dir)!r} exists and is not a dataset folder; choose another.")
    names = {p.name for p in out_dir.iterdir()}
    if names and not names <= {TIMESERIES_FILE, TRIALS_FILE, METADATA_FILE}:
        raise ValueError(
            f"{str(out_dir)!r} exists and holds files other than a grip dataset "
            f"({sorted(names)[:5]}); refusing to replace it. Choose a new folder."
        )


def _swap_into_place(tmp: Path, out_dir: Path) -> None:
    """Rename the finished folder ``tmp`` to ``out_dir``, replacing an old dataset there."""
    old = None
    if out_dir.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", suffix=".old", dir=out_dir.parent))
        os.replace(out_dir, old / "dataset")
    os.replace(tmp, out_dir)
    fd = os.open(out_dir.parent, os.O_RDONLY)
    try:
        os.fsync(fd)  # make the rename durable
    finally:
        os.close(fd)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
