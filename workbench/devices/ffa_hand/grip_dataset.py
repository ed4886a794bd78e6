"""Grasp-and-lift dataset of the sensorised fabric hand (000 §"Data Collection Experiments"):
its schema, and loading a dataset folder back, validated, as arrays for the grip-state networks.

000 grasps 20 objects at 3 supply pressures (50, 80, 120 kPa), 5 trials each: 300 time series at
100 Hz of the taxel voltages, the object's IMU acceleration and a per-sample grip-state label.
:mod:`.grip_dataset_writer` writes such trials (the ``ffa-dataset`` sweep's results) to a
folder; :func:`load_dataset` loads it (:class:`GripDataset`). A folder (schema version
:data:`SCHEMA_VERSION`) holds ``timeseries.parquet`` (one row per sample: object,
pressure_kpa, trial, sample, time, taxel_00..taxel_19 [V], imu_x/y/z [m/s^2], pressure_0..4
[Pa], label, phase), ``trials.parquet`` (one row per trial: seed, n_samples, success,
lift_height, max_tilt) and ``metadata.json`` (the writer's metadata, column units, counts and the
sha256 of each Parquet file; written last). Rows are sorted by (object, pressure_kpa, trial,
sample). Units, definitions, determinism and atomicity: ``urdf/ffa_hand/README.md``, "Grip
dataset". Regenerate a dataset with ``workbench run ffa-dataset``.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "FINGERS",
    "LABEL_NAMES",
    "N_CHAMBERS",
    "N_IMU",
    "N_TAXELS",
    "PHASE_NAMES",
    "REGENERATE",
    "SCHEMA_VERSION",
    "DatasetError",
    "GripDataset",
    "arrow_schemas",
    "check_window",
    "codes_text",
    "column_table",
    "load_dataset",
    "trial_name",
]

SCHEMA_VERSION = 1
REGENERATE = "workbench run ffa-dataset"  # the command that writes the dataset

FINGERS: tuple[str, ...] = ("thumb", "index", "middle", "ring", "little")
TAXELS_PER_FINGER = 4
N_TAXELS = len(FINGERS) * TAXELS_PER_FINGER  # 20, finger-major
N_IMU = 3  # accelerometer axes x, y, z in the object frame
N_CHAMBERS = 5  # one pneumatic chamber per finger
LABEL_NAMES: tuple[str, ...] = ("stable", "shifting", "slipping")  # = grip_labels.STATE_NAMES
PHASE_NAMES: tuple[str, ...] = ("hold_on_table", "lift", "hold_lifted")

TIMESERIES_FILE = "timeseries.parquet"
TRIALS_FILE = "trials.parquet"
METADATA_FILE = "metadata.json"
FORMAT = "workbench.grip_dataset"

TAXEL_COLUMNS = tuple(f"taxel_{i:02d}" for i in range(N_TAXELS))
IMU_COLUMNS = ("imu_x", "imu_y", "imu_z")
PRESSURE_COLUMNS = tuple(f"pressure_{i}" for i in range(N_CHAMBERS))
KEY_COLUMNS = ("object", "pressure_kpa", "trial")


class DatasetError(ValueError):
    """A grip dataset folder is missing, incomplete, corrupt or of another schema version."""


# --- schema -------------------------------------------------------------------------------------


def arrow_schemas() -> tuple[Any, Any]:
    """(time-series, trials) Arrow schemas of the two Parquet files."""
    import pyarrow as pa

    series = pa.schema(
        [(name, pa.int32()) for name in (*KEY_COLUMNS, "sample")]
        + [("time", pa.float64())]
        + [(name, pa.float64()) for name in (*TAXEL_COLUMNS, *IMU_COLUMNS, *PRESSURE_COLUMNS)]
        + [("label", pa.int8()), ("phase", pa.int8())]
    )
    trials = pa.schema(
        [(name, pa.int32()) for name in KEY_COLUMNS]
        + [
            ("seed", pa.int64()),
            ("n_samples", pa.int32()),
            ("success", pa.bool_()),
            ("lift_height", pa.float64()),
            ("max_tilt", pa.float64()),
        ]
    )
    return series, trials


def column_table() -> dict[str, dict[str, str]]:
    """Unit and meaning of every column (written to metadata.json)."""
    cols: dict[str, dict[str, str]] = {
        "object": {"unit": "1", "description": "object number (000 Fig. 5)"},
        "pressure_kpa": {"unit": "kPa", "description": "supply pressure of the trial"},
        "trial": {"unit": "1", "description": "trial index at this object and pressure"},
        "sample": {"unit": "1", "description": "sample index within the trial, from 0"},
        "time": {"unit": "s", "description": "simulation time of the sample"},
    }
    for i, name in enumerate(TAXEL_COLUMNS):
        finger, k = FINGERS[i // TAXELS_PER_FINGER], i % TAXELS_PER_FINGER
        cols[name] = {"unit": "V", "description": f"taxel voltage, {finger} taxel {k}"}
    for axis, name in zip("xyz", IMU_COLUMNS, strict=True):
        cols[name] = {
            "unit": "m/s^2",
            "description": f"IMU specific force (includes gravity) along the object frame {axis}",
        }
    for i, name in enumerate(PRESSURE_COLUMNS):
        cols[name] = {"unit": "Pa", "description": f"gauge pressure of chamber {i} ({FINGERS[i]})"}
    cols["label"] = {"unit": "1", "description": "grip state: " + codes_text(LABEL_NAMES)}
    cols["phase"] = {"unit": "1", "description": "phase: " + codes_text(PHASE_NAMES)}
    cols["seed"] = {"unit": "1", "description": "random seed of the trial"}
    cols["n_samples"] = {"unit": "1", "description": "samples in the trial"}
    cols["success"] = {"unit": "1", "description": "the object was lifted and held"}
    cols["lift_height"] = {"unit": "m", "description": "height the object was lifted"}
    cols["max_tilt"] = {"unit": "rad", "description": "largest tilt of the object"}
    return cols


def codes_text(names: Sequence[str]) -> str:
    """``0 stable, 1 shifting, 2 slipping``: the codes of ``names``."""
    return ", ".join(f"{i} {name}" for i, name in enumerate(names))


def trial_name(key: tuple[int, int, int]) -> str:
    """``(object 5, 80 kPa, trial 3)``: a trial's key in messages."""
    return f"(object {key[0]}, {key[1]} kPa, trial {key[2]})"


def check_window(where: str, length: object, stride: object) -> None:
    """Raise ValueError unless the window ``length`` and ``stride`` [samples] are ints >= 1."""
    for name, value in (("length", length), ("stride", stride)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise ValueError(f"{where}: {name} must be an int >= 1 [samples], got {value!r}.")


# --- loading ------------------------------------------------------------------------------------


def _stack(parts: list[NDArray]) -> NDArray | tuple[NDArray, ...]:
    """One array (N, T, ...) when all parts have the same length T, else a tuple of parts."""
    if len({p.shape[0] for p in parts}) <= 1 and parts:
        return np.stack(parts)
    return tuple(parts)


def _parts(value: NDArray | tuple[NDArray, ...]) -> list[NDArray]:
    return list(value)


def _pick(values: object, name: str, present: NDArray) -> NDArray | None:
    if values is None:
        return None
    items = [values] if isinstance(values, (int, np.integer)) else list(values)
    if any(isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)) for v in items):
        raise ValueError(f"select: {name} must be ints, got {values!r}.")
    unknown = sorted(set(int(v) for v in items) - set(present.tolist()))
    if unknown:
        raise ValueError(
            f"select: {name} {unknown} not in the dataset (it has {sorted(set(present.tolist()))})."
        )
    return np.isin(present, items)


@dataclass(frozen=True, eq=False)
class GripDataset:
    """A loaded grip dataset: N trials, per-sample arrays and per-trial index arrays.

    Per-sample fields are arrays (N, T, ...) when every trial has T samples, else tuples of N
    arrays (T_i, ...) (see :attr:`ragged`). Trials are in (object, pressure_kpa, trial) order.

    Attributes:
        taxels: [V] (N, T, 20) float32 taxel voltages, finger-major (thumb..little x 4).
        imu: [m/s^2] (N, T, 3) float64 IMU specific force in the object frame (incl. gravity).
        chamber_pressure: [Pa] (N, T, 5) float64 chamber gauge pressures (alias ``pressure``).
        labels: (N, T) int64 grip state 0 stable, 1 shifting, 2 slipping.
        phase: (N, T) int64 phase 0 hold on table, 1 lift, 2 hold lifted.
        time: [s] (N, T) float64 from the start of each trial.
        object, pressure_kpa [kPa], trial, seed, n_samples: (N,) int64 per trial.
        success: (N,) bool; lift_height: [m] (N,) float64; max_tilt: [rad] (N,) float64.
        metadata: the dataset's metadata.json (of the whole dataset, also after :meth:`select`).
    """

    taxels: NDArray[np.float32] | tuple[NDArray[np.float32], ...]
    imu: NDArray[np.float64] | tuple[NDArray[np.float64], ...]
    chamber_pressure: NDArray[np.float64] | tuple[NDArray[np.float64], ...]
    labels: NDArray[np.int64] | tuple[NDArray[np.int64], ...]
    phase: NDArray[np.int64] | tuple[NDArray[np.int64], ...]
    time: NDArray[np.float64] | tuple[NDArray[np.float64], ...]
    object: NDArray[np.int64]
    pressure_kpa: NDArray[np.int64]
    trial: NDArray[np.int64]
    seed: NDArray[np.int64]
    n_samples: NDArray[np.int64]
    success: NDArray[np.bool_]
    lift_height: NDArray[np.float64]
    max_tilt: NDArray[np.float64]
    metadata: dict[str, Any] = field(default_factory=dict)

    _PER_SAMPLE = ("taxels", "imu", "chamber_pressure", "labels", "phase", "time")
    _PER_TRIAL = (
        "object",
        "pressure_kpa",
        "trial",
        "seed",
        "n_samples",
        "success",
        "lift_height",
        "max_tilt",
    )

    def __len__(self) -> int:
        return int(self.object.shape[0])

    @property
    def pressure(self) -> NDArray[np.float64] | tuple[NDArray[np.float64], ...]:
        """[Pa] the chamber pressures (alias of :attr:`chamber_pressure`)."""
        return self.chamber_pressure

    @property
    def ragged(self) -> bool:
        """True when the trials differ in length: per-sample fields are then tuples of arrays."""
        return isinstance(self.taxels, tuple)

    def keys(self) -> list[tuple[int, int, int]]:
        """(object, pressure_kpa, trial) of each trial, in order."""
        return list(
            zip(self.object.tolist(), self.pressure_kpa.tolist(), self.trial.tolist(), strict=True)
        )

    def select(
        self,
        objects: int | Iterable[int] | None = None,
        pressures: int | Iterable[int] | None = None,
        trials: int | Iterable[int] | None = None,
    ) -> GripDataset:
        """The trials whose object, supply pressure [kPa] and trial index are in the given sets.

        ``None`` keeps all values. Raises ValueError for a value not in the dataset or an empty
        selection.
        """
        keep = np.ones(len(self), dtype=bool)
        for values, name, present in (
            (objects, "objects", self.object),
            (pressures, "pressures", self.pressure_kpa),
            (trials, "trials", self.trial),
        ):
            mask = _pick(values, name, present)
            if mask is not None:
                keep &= mask
        index = np.flatnonzero(keep)
        if index.size == 0:
            raise ValueError(
                f"select(objects={objects!r}, pressures={pressures!r}, trials={trials!r}) "
                "matches no trial."
            )
        fields: dict[str, Any] = {
            name: _stack([_parts(getattr(self, name))[i] for i in index])
            for name in self._PER_SAMPLE
        }
        fields.update({name: getattr(self, name)[index] for name in self._PER_TRIAL})
        return GripDataset(**fields, metadata=json.loads(json.dumps(self.metadata)))

    def windows(
        self, length: int = 50, stride: int = 1
    ) -> tuple[NDArray[np.float32], NDArray[np.int64], NDArray[np.int64]]:
        """Taxel windows for the networks; no window crosses two trials.

        Windows start at samples 0, stride, 2 stride, ... of each trial while they fit.

        Returns:
            X: (M, length, 20) float32 taxel voltages [V]; y: (M,) int64 label of each window's
            last sample; row: (M,) int64 index of the window's trial in this dataset (use
            ``self.object[row]`` etc. for its key).

        Raises:
            ValueError: length or stride not an int >= 1, or a trial shorter than ``length``.
        """
        check_window("windows", length, stride)
        short = np.flatnonzero(self.n_samples < length)
        if short.size:
            i = int(short[0])
            raise ValueError(
                f"windows: trial {trial_name(self.keys()[i])} has {self.n_samples[i]} samples, "
                f"shorter than the window of {length}; use a shorter window or drop the trial "
                "with select()."
            )
        xs, ys, rows = [], [], []
        for i, (tax, lab) in enumerate(zip(_parts(self.taxels), _parts(self.labels), strict=True)):
            view = np.lib.stride_tricks.sliding_window_view(tax, length, axis=0)[::stride]
            xs.append(np.moveaxis(view, -1, 1))  # (m, 20, length) -> (m, length, 20)
            ys.append(lab[length - 1 :: stride][: view.shape[0]])
            rows.append(np.full(view.shape[0], i, dtype=np.int64))
        return (
            np.ascontiguousarray(np.concatenate(xs), dtype=np.float32),
            np.concatenate(ys).astype(np.int64),
            np.concatenate(rows),
        )


def _fail(path: Path, what: str) -> DatasetError:
    return DatasetError(f"grip dataset {str(path)!r}: {what} Regenerate it with `{REGENERATE}`.")


def _read_parquet(path: Path, name: str, schema: Any) -> dict[str, NDArray]:
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path / name)
    except (OSError, pa.ArrowException) as err:
        raise _fail(path, f"{name} is not readable Parquet ({err}).") from err
    missing = [f.name for f in schema if f.name not in table.column_names]
    if missing:
        raise _fail(path, f"{name} lacks the columns {missing}.")
    for f in schema:
        got = table.schema.field(f.name).type
        if got != f.type:
            raise _fail(path, f"{name} column {f.name!r} has type {got}, expected {f.type}.")
    out = {}
    for f in schema:
        column = table.column(f.name)
        if column.null_count:
            raise _fail(path, f"{name} column {f.name!r} has {column.null_count} null values.")
        out[f.name] = column.to_numpy()
    return out


def _check_finite(path: Path, name: str, cols: Mapping[str, NDArray], keys: NDArray) -> None:
    for col, values in cols.items():
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            key = tuple(int(k) for k in keys[bad[0]])
            raise _fail(path, f"{name} column {col!r} is NaN or inf at trial {trial_name(key)}.")


def load_dataset(path: Path) -> GripDataset:
    """Load and validate the dataset folder ``path`` written by :func:`write_dataset`.

    Raises:
        DatasetError: folder or file missing, checksum mismatch (a corrupt or edited file),
            unreadable Parquet, missing columns or wrong types, wrong schema version, NaN or
            inf values, labels or phases outside 0..2, or trial tables that do not agree.
    """
    path = Path(path)
    if not path.is_dir():
        raise _fail(path, "no such folder.")
    missing = [n for n in (TIMESERIES_FILE, TRIALS_FILE, METADATA_FILE) if not (path / n).is_file()]
    if missing:
        raise _fail(path, f"missing {', '.join(missing)} (an incomplete or interrupted write?).")
    try:
        meta = json.loads((path / METADATA_FILE).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise _fail(path, f"{METADATA_FILE} is not readable JSON ({err}).") from err
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise _fail(path, f"{METADATA_FILE} is not the metadata of a grip dataset.")
    if meta.get("schema_version") != SCHEMA_VERSION:
        raise _fail(
            path,
            f"schema version {meta.get('schema_version')!r}, this workbench reads version "
            f"{SCHEMA_VERSION}.",
        )
    for name in (TIMESERIES_FILE, TRIALS_FILE):
        files = meta.get("files")
        entry = files.get(name) if isinstance(files, dict) else None
        want = entry.get("sha256") if isinstance(entry, dict) else None
        got = hashlib.sha256((path / name).read_bytes()).hexdigest()
        if got != want:
            raise _fail(
                path,
                f"{name} has sha256 {got}, {METADATA_FILE} records {want}: it is corrupt "
                "or was edited.",
            )

    series_schema, trials_schema = arrow_schemas()
    ts = _read_parquet(path, TIMESERIES_FILE, series_schema)
    tr = _read_parquet(path, TRIALS_FILE, trials_schema)
    tkeys = np.stack([tr[k] for k in KEY_COLUMNS], axis=1).astype(np.int64)
    skeys = np.stack([ts[k] for k in KEY_COLUMNS], axis=1).astype(np.int64)
    _check_finite(path, TRIALS_FILE, {k: tr[k] for k in ("lift_height", "max_tilt")}, tkeys)
    floats = ("time", *TAXEL_COLUMNS, *IMU_COLUMNS, *PRESSURE_COLUMNS)
    _check_finite(path, TIMESERIES_FILE, {k: ts[k] for k in floats}, skeys)
    for col, names in (("label", LABEL_NAMES), ("phase", PHASE_NAMES)):
        bad = np.flatnonzero((ts[col] < 0) | (ts[col] >= len(names)))
        if bad.size:
            raise _fail(
                path,
                f"{TIMESERIES_FILE} {col} {ts[col][bad[0]]} at trial "
                f"{trial_name(tuple(skeys[bad[0]].tolist()))}, sample {ts['sample'][bad[0]]}; "
                f"allowed 0..{len(names) - 1} ({codes_text(names)}).",
            )

    _check_tables(path, meta, tkeys, tr["n_samples"].astype(np.int64), skeys, ts["sample"])
    n = tr["n_samples"].astype(np.int64)
    cuts = np.cumsum(n)[:-1]

    def split(cols: Sequence[str], dtype: type) -> NDArray | tuple[NDArray, ...]:
        block = np.stack([ts[c] for c in cols], axis=-1).astype(dtype)
        return _stack(np.split(block if len(cols) > 1 else block[:, 0], cuts))

    return GripDataset(
        taxels=split(TAXEL_COLUMNS, np.float32),
        imu=split(IMU_COLUMNS, np.float64),
        chamber_pressure=split(PRESSURE_COLUMNS, np.float64),
        labels=split(("label",), np.int64),
        phase=split(("phase",), np.int64),
        time=split(("time",), np.float64),
        object=tkeys[:, 0].copy(),
        pressure_kpa=tkeys[:, 1].copy(),
        trial=tkeys[:, 2].copy(),
        seed=tr["seed"].astype(np.int64),
        n_samples=n,
        success=tr["success"].astype(bool),
        lift_height=tr["lift_height"].astype(np.float64),
        max_tilt=tr["max_tilt"].astype(np.float64),
        metadata=meta,
    )


def _check_tables(
    path: Path,
    meta: Mapping[str, Any],
    tkeys: NDArray[np.int64],
    n: NDArray[np.int64],
    skeys: NDArray[np.int64],
    sample: NDArray,
) -> None:
    """The trial table, the time series and metadata.json describe the same trials."""
    if tkeys.shape[0] == 0:
        raise _fail(path, f"{TRIALS_FILE} has no trials.")
    order = np.lexsort(tkeys.T[::-1])
    if np.any(order != np.arange(len(order))) or np.any(np.all(np.diff(tkeys, axis=0) == 0, 1)):
        raise _fail(
            path,
            f"{TRIALS_FILE} is not sorted by (object, pressure_kpa, trial) or has "
            "duplicate trials.",
        )
    if np.any(n < 1):
        raise _fail(path, f"{TRIALS_FILE} has a trial with n_samples < 1.")
    if meta.get("n_trials") != tkeys.shape[0] or meta.get("n_samples") != skeys.shape[0]:
        raise _fail(
            path,
            f"{METADATA_FILE} records {meta.get('n_trials')} trials and {meta.get('n_samples')} "
            f"samples; the files hold {tkeys.shape[0]} trials and {skeys.shape[0]} samples.",
        )
    if int(n.sum()) != skeys.shape[0]:
        raise _fail(
            path,
            f"{TRIALS_FILE} n_samples sum to {int(n.sum())}, {TIMESERIES_FILE} has "
            f"{skeys.shape[0]} rows.",
        )
    want_keys = np.repeat(tkeys, n, axis=0)
    want_sample = np.arange(skeys.shape[0]) - np.repeat(np.cumsum(n) - n, n)
    bad = np.flatnonzero(np.any(want_keys != skeys, axis=1) | (want_sample != sample))
    if bad.size:
        i = int(bad[0])
        raise _fail(
            path,
            f"{TIMESERIES_FILE} row {i} is trial {trial_name(tuple(skeys[i].tolist()))} sample "
            f"{sample[i]}; {TRIALS_FILE} expects trial {trial_name(tuple(want_keys[i].tolist()))} "
            f"sample {want_sample[i]} (inconsistent trial tables).",
        )
