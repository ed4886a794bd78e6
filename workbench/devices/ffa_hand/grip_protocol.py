"""The one-shot protocol of the grip-state networks of 000: which trials train, validate, test.

Source: 000 §"Development of Grip State Estimation Networks". :func:`split_trials` draws the
:class:`Split` of a :class:`~workbench.devices.ffa_hand.grip_dataset.GripDataset`: per
(object, pressure) cell of the first set (:data:`FIRST_SET`, objects 1-8, 19, 20)
:data:`TRAIN_TRIALS_FIRST` trials train, of the second set (:data:`SECOND_SET`, 9-18)
:data:`TRAIN_TRIALS_SECOND` (one shot), the rest test; 20 % of the first set's training trials
validate (at most one per cell); the references (19, 20) are split like the first set. The
draw is seeded per cell with (seed, object, pressure). :func:`assert_no_leak` refuses a split
whose parts share a trial. How windows are paired with the references is
:mod:`.grip_pairs`, how outputs are scored :mod:`.grip_scoring`; the networks and their training
:mod:`.grip_networks` and :mod:`.grip_training` (pure numpy here, no torch). The protocol and
every DECISION 000 leaves open: ``urdf/ffa_hand/README.md``, "Grip-state protocol".
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from workbench.core.quantity import REQUIRED, count, relation, validate, vector
from workbench.devices.ffa_hand.grip_dataset import GripDataset, trial_name

__all__ = [
    "FIRST_SET",
    "PRESSURES_KPA",
    "QUERY_OBJECTS",
    "REFERENCES",
    "SECOND_SET",
    "TRAIN_TRIALS_FIRST",
    "TRAIN_TRIALS_SECOND",
    "VAL_FRACTION",
    "WINDOW",
    "LeakError",
    "Split",
    "assert_no_leak",
    "split_trials",
]

FIRST_SET: tuple[int, ...] = (1, 2, 3, 4, 5, 6, 7, 8, 19, 20)  # 000 §Development of GSE nets
SECOND_SET: tuple[int, ...] = tuple(range(9, 19))  # objects 9-18, 000 ibid.
REFERENCES: tuple[int, int] = (19, 20)  # high / low grasp success, 000 Fig. 7
QUERY_OBJECTS: tuple[int, ...] = tuple(range(1, 19))  # the 18 objects of Fig. 9
PRESSURES_KPA: tuple[int, ...] = (50, 80, 120)  # [kPa] 000 §Data Collection Experiments
WINDOW = 50  # [samples] lookback window, 000 (after Wyk and Falco, 2018)
TRAIN_TRIALS_FIRST = 4  # training trials per pressure, first set, 000
TRAIN_TRIALS_SECOND = 1  # training trials per pressure, second set (one shot), 000
VAL_FRACTION = 0.2  # of the first set's training trials, 000 "20% validation split"

_PARTS = ("train", "val", "test")
_VAL_STREAM = 0x56414C  # "VAL": separates the validation draw's seed from the cells' seeds

_ROWS = "split_trials: row indices into the dataset"


class LeakError(ValueError):
    """A split or a set of pairs would let a test (or validation) trial into training."""


def _sorted_rows(rows: Iterable[int]) -> tuple[int, ...]:
    return tuple(sorted(int(r) for r in rows))


@dataclass(frozen=True)
class Split:
    """Which trial rows of one dataset train, validate and test (README "Grip-state protocol").

    Attributes:
        seed: the seed of the draw.
        pressures: [kPa] the supply pressures of the protocol (those of the dataset).
        first_set, second_set, references: the object numbers of each role.
        train, val, test: sorted row indices into the dataset of each part; disjoint.
        keys: (object, pressure_kpa, trial) of every row of the dataset the split was drawn
            from, to refuse another dataset (:meth:`check_dataset`).
    """

    seed: int = count(REQUIRED, low=0, high=2**63 - 1, source="the run's seed")
    pressures: tuple[int, ...] = vector(
        REQUIRED, unit="kPa", integer=True, low=0, low_open=True,
        source="the dataset's supply pressures (000: 50, 80, 120 kPa)",
    )  # fmt: skip
    first_set: tuple[int, ...] = vector(
        REQUIRED, unit="", integer=True, low=1, source="000: objects 1-8, 19, 20"
    )
    second_set: tuple[int, ...] = vector(
        REQUIRED, unit="", integer=True, min_length=0, low=1, source="000: objects 9-18"
    )
    references: tuple[int, int] = vector(
        REQUIRED, unit="", length=2, integer=True, low=1, source="000 Fig. 7: objects 19, 20"
    )
    train: tuple[int, ...] = vector(REQUIRED, unit="", min_length=0, integer=True, source=_ROWS)
    val: tuple[int, ...] = vector(REQUIRED, unit="", min_length=0, integer=True, source=_ROWS)
    test: tuple[int, ...] = vector(REQUIRED, unit="", min_length=0, integer=True, source=_ROWS)
    keys: tuple[tuple[int, int, int], ...] = field(default=REQUIRED)

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _no_leak(self) -> str | None:
        """Train, val and test are disjoint valid rows (:func:`assert_no_leak`; raises its
        :class:`LeakError`, a ValueError, so a leak keeps its own type)."""
        assert_no_leak(self)
        return None

    @property
    def query_objects(self) -> tuple[int, ...]:
        """The objects scored in Fig. 9: every protocol object but the references."""
        return tuple(sorted((set(self.first_set) | set(self.second_set)) - set(self.references)))

    def part(self, name: str) -> tuple[int, ...]:
        """Rows of the part ``"train"``, ``"val"`` or ``"test"``."""
        if name not in _PARTS:
            raise ValueError(f"Split.part: part must be one of {_PARTS}, got {name!r}.")
        return getattr(self, name)

    def rows(
        self,
        part: str,
        objects: Iterable[int] | None = None,
        pressures: Iterable[int] | None = None,
    ) -> NDArray[np.int64]:
        """Sorted rows of ``part`` whose object and pressure [kPa] are in the given sets."""
        rows = np.asarray(self.part(part), dtype=np.int64)
        keys = np.asarray(self.keys, dtype=np.int64).reshape(-1, 3)[rows]
        keep = np.ones(rows.shape[0], dtype=bool)
        if objects is not None:
            keep &= np.isin(keys[:, 0], list(objects))
        if pressures is not None:
            keep &= np.isin(keys[:, 1], list(pressures))
        return rows[keep]

    def lstm_rows(self, part: str) -> NDArray[np.int64]:
        """The LSTM's rows: train/val on all protocol objects, test on the query objects only."""
        objects = self.query_objects if part == "test" else self.first_set + self.second_set
        return self.rows(part, objects)

    def pairing_rows(self, part: str) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """(query rows, reference rows) of the Siamese/triplet pairs of ``part``.

        Queries: the part's trials of the query objects (1-18). References: the references'
        training trials for ``"train"`` and ``"val"``, their test trials for ``"test"``.
        """
        queries = self.rows(part, self.query_objects)
        references = self.rows("test" if part == "test" else "train", self.references)
        return queries, references

    def check_dataset(self, dataset: GripDataset) -> None:
        """Raise ValueError unless ``dataset`` has exactly the trials this split was drawn on."""
        if tuple(dataset.keys()) != self.keys:
            raise ValueError(
                "Split: the dataset's trials differ from those the split was drawn from "
                f"({len(dataset)} against {len(self.keys)} trials); draw the split on this "
                "dataset with split_trials()."
            )

    def table(self) -> list[dict[str, int | str]]:
        """One row per trial (object, pressure_kpa, trial, role): a tidy CSV of the split."""
        role = {r: p for p in _PARTS for r in self.part(p)}
        return [
            {"object": k[0], "pressure_kpa": k[1], "trial": k[2], "role": role.get(i, "unused")}
            for i, k in enumerate(self.keys)
        ]


def assert_no_leak(split: Split) -> None:
    """Raise :class:`LeakError` unless train, val and test are disjoint valid rows.

    Checks: the three parts share no row; every row indexes the dataset; no (object, pressure,
    trial) key repeats; every test trial's object and pressure also has training trials (the
    protocol tests *unseen trials* of *seen* object-pressure cells); the references are among
    the first set.
    """
    n = len(split.keys)
    if len(set(split.keys)) != n:
        raise LeakError("Split: the dataset has repeated (object, pressure, trial) keys.")
    parts = {p: split.part(p) for p in _PARTS}
    for p, rows in parts.items():
        if len(set(rows)) != len(rows) or any(not 0 <= r < n for r in rows):
            raise LeakError(f"Split: part {p!r} has repeated rows or rows outside 0..{n - 1}.")
    for a, b in (("train", "val"), ("train", "test"), ("val", "test")):
        both = sorted(set(parts[a]) & set(parts[b]))
        if both:
            raise LeakError(
                f"Split: trial {trial_name(split.keys[both[0]])} is in both {a!r} and {b!r} "
                f"({len(both)} trials in both)."
            )
    seen = {split.keys[r][:2] for r in parts["train"]}
    for r in parts["test"]:
        if split.keys[r][:2] not in seen:
            raise LeakError(f"Split: test trial {trial_name(split.keys[r])} has no training trial.")
    if not set(split.references) <= set(split.first_set):
        raise LeakError(
            f"Split: references {split.references} must be among the first set {split.first_set}."
        )


def _int_seed(seed: object) -> int:
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"split_trials: seed must be an int >= 0, got {seed!r}.")
    return int(seed)


def split_trials(
    dataset: GripDataset,
    seed: int,
    *,
    first_set: Sequence[int] = FIRST_SET,
    second_set: Sequence[int] = SECOND_SET,
    references: tuple[int, int] = REFERENCES,
    train_first: int = TRAIN_TRIALS_FIRST,
    train_second: int = TRAIN_TRIALS_SECOND,
    val_fraction: float = VAL_FRACTION,
) -> Split:
    """Draw the 000 split of ``dataset``'s trials (README "Grip-state protocol" for every rule).

    The protocol's pressures are those of the dataset; every object of both sets must have at
    least ``train_first + 1`` (first set) or ``train_second + 1`` (second set) trials at every
    one of them (>= 1 trial left to test). Trials of other objects are left unused.

    Raises:
        ValueError: a bad seed or argument, or the dataset lacks objects, pressures or trials the
            protocol needs (the message names each missing cell and the trials it has).
    """
    seed = _int_seed(seed)
    first, second = tuple(int(o) for o in first_set), tuple(int(o) for o in second_set)
    if set(first) & set(second):
        raise ValueError(
            f"split_trials: first and second sets overlap: {set(first) & set(second)}."
        )
    if len(references) != 2 or not set(references) <= set(first):
        raise ValueError(
            f"split_trials: references must be two objects of the first set {first}, got "
            f"{references!r}."
        )
    for name, value in (("train_first", train_first), ("train_second", train_second)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise ValueError(f"split_trials: {name} must be an int >= 1 [trials], got {value!r}.")
    if not 0.0 <= float(val_fraction) < 1.0:
        raise ValueError(f"split_trials: val_fraction must be in [0, 1), got {val_fraction!r}.")

    keys = tuple(dataset.keys())
    pressures = tuple(sorted(set(int(p) for p in dataset.pressure_kpa)))
    cells: dict[tuple[int, int], list[int]] = {}
    for row, (o, p, _) in enumerate(keys):
        cells.setdefault((o, p), []).append(row)
    problems, absent = [], []
    for objects, need, label in (
        (first, train_first + 1, "first"),
        (second, train_second + 1, "second"),
    ):
        for o in objects:
            have = [len(cells.get((o, p), [])) for p in pressures]
            if not any(have):
                absent.append(o)
                continue
            problems += [
                f"(object {o}, {p} kPa) has {h} of >= {need} ({label} set)"
                for p, h in zip(pressures, have, strict=True)
                if h < need
            ]
    if absent or problems:
        parts = []
        if absent:
            parts.append(f"objects {absent} are missing entirely")
        if problems:
            more = f" and {len(problems) - 8} more cells" if len(problems) > 8 else ""
            parts.append("; ".join(problems[:8]) + more)
        raise ValueError(
            f"split_trials: the 000 protocol needs >= {train_first + 1} trials per pressure for "
            f"the first-set objects {list(first)} ({train_first} train + >= 1 test) and >= "
            f"{train_second + 1} for the second-set objects {list(second)} ({train_second} train "
            f"+ >= 1 test), at every pressure of the dataset {list(pressures)} kPa; this dataset "
            f"has {len(keys)} trials: {'; '.join(parts)}. Write a full dataset (20 objects x 3 "
            "pressures x 5 trials) with `workbench run ffa-dataset`."
        )

    train: dict[tuple[int, int], list[int]] = {}
    test: list[int] = []
    for objects, n_train in ((first, train_first), (second, train_second)):
        for o in objects:
            for p in pressures:
                rows = cells[(o, p)]  # in trial order (the dataset is sorted)
                rng = np.random.default_rng([seed, o, p])
                order = [rows[i] for i in rng.permutation(len(rows))]
                train[(o, p)] = sorted(order[:n_train])
                test += order[n_train:]

    first_cells = [(o, p) for o in first for p in pressures]
    n_val = round(val_fraction * train_first * len(first_cells))
    n_val = min(n_val, len(first_cells)) if train_first > 1 else 0
    rng = np.random.default_rng([seed, _VAL_STREAM])
    val = []
    for i in sorted(rng.choice(len(first_cells), size=n_val, replace=False).tolist()):
        cell = train[first_cells[i]]
        val.append(cell.pop(int(rng.integers(len(cell)))))
    return Split(
        seed=seed,
        pressures=pressures,
        first_set=first,
        second_set=second,
        references=(int(references[0]), int(references[1])),
        train=_sorted_rows(r for rows in train.values() for r in rows),
        val=_sorted_rows(val),
        test=_sorted_rows(test),
        keys=keys,
    )
