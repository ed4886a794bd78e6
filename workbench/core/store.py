"""SQLite store of finished sweep trials.

One row per ``(sweep, key)``. Every :meth:`TrialStore.put` commits at once (WAL journal,
``synchronous=FULL``), so a sweep killed at any moment keeps every trial it finished and never
holds a half-written one. Only the sweep process writes; workers only compute.
"""

from __future__ import annotations

import json
import math
import os
import sqlite3
import threading
from collections.abc import Mapping
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
import pandas as pd

_SCHEMA = """
CREATE TABLE IF NOT EXISTS trials (
    sweep       TEXT    NOT NULL,
    key         TEXT    NOT NULL,
    spec        TEXT    NOT NULL,  -- JSON
    seed        INTEGER NOT NULL,
    result      TEXT    NOT NULL,  -- JSON
    wall_time   REAL    NOT NULL,  -- [s] trial wall time, measured in the worker
    finished_at TEXT    NOT NULL,  -- ISO 8601, UTC
    PRIMARY KEY (sweep, key)
)
"""

_MAX_SEED = 2**63  # SQLite INTEGER is a signed 64-bit value


@dataclass(frozen=True)
class TrialRecord:
    """One stored trial. ``wall_time`` [s]; ``finished_at`` ISO 8601 UTC time of the put."""

    key: str
    spec: dict[str, Any]
    seed: int
    result: dict[str, Any]
    wall_time: float
    finished_at: str


def json_default(value: object) -> object:
    """Encode numpy scalars and arrays as plain JSON; reject anything else."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"object of type {type(value).__name__} is not JSON serialisable")


def _encode(what: str, key: str, value: Mapping) -> str:
    if not isinstance(value, Mapping):
        raise ValueError(
            f"{what} of trial {key!r} must be a mapping (dict), got {type(value).__name__}."
        )
    try:
        return json.dumps(dict(value), sort_keys=True, default=json_default)
    except (TypeError, ValueError) as err:
        raise ValueError(
            f"{what} of trial {key!r} is not JSON-serialisable ({err}); return only str, int, "
            "float, bool, None, lists and dicts of these."
        ) from err


class TrialStore:
    """SQLite store of finished sweep trials, one row per (sweep, key); every put commits at once.

    Args:
        path: database file; parent folders are created.
    """

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._lock = threading.Lock()
        # isolation_level=None: autocommit; each INSERT is its own durable transaction.
        self._conn: sqlite3.Connection | None = sqlite3.connect(
            self.path, isolation_level=None, check_same_thread=False, timeout=30.0
        )
        self._conn.execute("PRAGMA journal_mode=WAL")
        self._conn.execute("PRAGMA synchronous=FULL")
        self._conn.execute(_SCHEMA)

    @property
    def _db(self) -> sqlite3.Connection:
        if self._conn is None:
            raise RuntimeError(f"TrialStore {str(self.path)!r} is closed.")
        return self._conn

    def completed_keys(self, sweep: str) -> set[str]:
        """Keys of the trials of ``sweep`` already stored."""
        with self._lock:
            rows = self._db.execute("SELECT key FROM trials WHERE sweep = ?", (sweep,)).fetchall()
        return {row[0] for row in rows}

    def put(
        self,
        sweep: str,
        key: str,
        spec: Mapping,
        seed: int,
        result: Mapping,
        wall_time: float,
    ) -> bool:
        """Store one finished trial and commit; False (and no change) if the key is already stored.

        Raises:
            ValueError: spec or result not JSON-serialisable, seed outside [0, 2**63), or
                wall_time [s] negative or not finite.
        """
        if not isinstance(sweep, str) or not sweep:
            raise ValueError(f"sweep name must be a non-empty string, got {sweep!r}.")
        if not isinstance(key, str) or not key:
            raise ValueError(f"trial key must be a non-empty string, got {key!r}.")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
            raise ValueError(f"seed of trial {key!r} must be an int, got {seed!r}.")
        if not 0 <= int(seed) < _MAX_SEED:
            raise ValueError(f"seed of trial {key!r} is {seed}; allowed range [0, 2**63).")
        wall_time = float(wall_time)
        if not (math.isfinite(wall_time) and wall_time >= 0.0):
            raise ValueError(f"wall_time of trial {key!r} is {wall_time} s; must be finite, >= 0.")
        spec_json = _encode("spec", key, spec)
        result_json = _encode("result", key, result)
        finished_at = datetime.now(timezone.utc).isoformat(timespec="milliseconds")
        with self._lock:
            cursor = self._db.execute(
                "INSERT OR IGNORE INTO trials VALUES (?, ?, ?, ?, ?, ?, ?)",
                (sweep, key, spec_json, int(seed), result_json, wall_time, finished_at),
            )
        return cursor.rowcount == 1

    def records(self, sweep: str) -> list[TrialRecord]:
        """All stored trials of ``sweep``, sorted by key."""
        with self._lock:
            rows = self._db.execute(
                "SELECT key, spec, seed, result, wall_time, finished_at FROM trials "
                "WHERE sweep = ? ORDER BY key",
                (sweep,),
            ).fetchall()
        return [
            TrialRecord(
                key=key,
                spec=json.loads(spec),
                seed=int(seed),
                result=json.loads(result),
                wall_time=float(wall_time),
                finished_at=finished_at,
            )
            for key, spec, seed, result, wall_time, finished_at in rows
        ]

    def to_frame(self, sweep: str) -> pd.DataFrame:
        """Tidy table, one row per trial: key, seed, wall_time [s], ``spec.*``, ``result.*``."""
        records = self.records(sweep)
        base = pd.DataFrame(
            {
                "key": [r.key for r in records],
                "seed": pd.Series([r.seed for r in records], dtype="int64"),
                "wall_time": pd.Series([r.wall_time for r in records], dtype="float64"),
            }
        )
        if not records:
            return base
        nested = pd.json_normalize([{"spec": r.spec, "result": r.result} for r in records], sep=".")
        return pd.concat([base, nested], axis=1)

    def close(self) -> None:
        """Close the database; further calls raise RuntimeError."""
        with self._lock:
            if self._conn is not None:
                self._conn.close()
                self._conn = None

    def __enter__(self) -> TrialStore:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"TrialStore({str(self.path)!r})"
