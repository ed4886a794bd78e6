"""Training/testing protocol of the grip-state networks of 000 (pure numpy, no torch).

Source: 000 §"Development of Grip State Estimation Networks" and §"Analysis of Grip State
Estimation Networks" (Fig. 9). This module decides *which* trials and windows each network sees
and *how* its outputs are scored; the networks and their training live elsewhere
(``grip_networks``, ``grip_training``) and consume the arrays built here.

The protocol (000, with the decisions 000 leaves open marked DECISION)
-----------------------------------------------------------------------
Objects and trials. 000 grasps 20 objects at 3 supply pressures, 5 trials each.

- First set :data:`FIRST_SET` = objects 1-8, 19, 20: :data:`TRAIN_TRIALS_FIRST` = 4 trials per
  pressure train ("with 20% validation split"), the remaining trial(s) test.
- Second set :data:`SECOND_SET` = objects 9-18: :data:`TRAIN_TRIALS_SECOND` = 1 trial per
  pressure trains (one shot), the remaining trials test ("unseen force readings").
- References :data:`REFERENCES` = (19, 20): object 19 has one of the highest grasp success
  rates, object 20 the lowest (000 Fig. 7). The 18 other objects are the query objects.
- Windows of :data:`WINDOW` = 50 samples of the 20 taxels; a window's state is the label of its
  last sample (``GripDataset.windows``). Windows never cross two trials (000: "time series data
  of different grasping trials were not concatenated").

DECISION, which trials train: a seeded draw, not the lowest indices. Per (object, pressure)
cell the trial indices are permuted by a generator seeded with ``(seed, object, pressure)``;
the first 4 (first set) or 1 (second set) train, the rest test. Why: trial indices are the
order of recording, and the lowest indices would always train on the first grasps; the per-cell
seed makes each cell's draw independent of which other objects the dataset holds, and the same
seed gives the same split.

DECISION, validation: 20 % of the first set's *training trials* (not windows), at most one
trial from any (object, pressure) cell: of the 30 first-set cells (10 objects x 3 pressures x 4
training trials = 120 trials), ``round(0.2 * 120) = 24`` cells, drawn with the seed, each give
one of their 4 training trials to validation (so such a cell trains on 3). Why by trial: the
windows of one trial overlap (stride 1, 49 of 50 samples shared), so a window split, or Keras'
``validation_split`` (the last 20 % of the windows), would validate on samples the network
trained on. Why at most one per cell: every cell keeps >= 3 training trials. The second set
has no validation trials: its single training trial per pressure is all 000 gives it.

Networks.

- LSTM (3-class): trains on the training trials of all 20 objects (000 lists 19 and 20 in its
  first set), validates on the validation trials, tests on the test trials of the 18 query
  objects (Fig. 9 excludes 19 and 20). :meth:`Split.lstm_rows`.
- Siamese and triplet: "the first set of objects would only include eight items" (1-8), so
  their query objects are 1-18 and objects 19, 20 are used only as references.
  :meth:`Split.pairing_rows`.

DECISION, reference trials (000 is silent): the references' trials are split like any first-set
object (4 train, 1 test per pressure, some training trials to validation). Training pairs use
the references' training trials, test pairs the references' test trials, validation pairs the
references' *training* trials (the validation monitors generalisation over unseen *query*
trials; the references' validation trials are then left unused by the pair networks, so no
network trains on a trial the split calls validation). So no trial, query or reference, is in
both a training pair and a test pair: a test pair is entirely unseen by the network.

Pairs and triplets (:func:`siamese_pairs`, :func:`triplets`).

- Time-aligned: a query window starting at sample ``s`` is paired with the window starting at
  the same sample ``s`` of a reference trial at the SAME supply pressure. Why: every 000 trial
  follows one timeline (hold on the table 1.5 s, lift within 1 s, at 100 Hz), so sample ``s`` is
  the same moment of the task in each trial, and at the same pressure the hand grips with the
  same strength; the pair then differs in the object and its grip state only. The trials' time
  stamps are checked to agree on the overlap (:class:`ValueError` otherwise).
- Which reference trial: the i-th query trial (in dataset row order) at pressure p uses the
  (i mod n)-th of the n reference trials of that reference object at p (round robin), for the
  whole trial, so a query trial is compared with one whole reference trial (episodic). At test
  there is one reference trial per pressure, so every query trial uses it.
- Both references cycled (000: "the network always receives two different pairs of sensor
  readings for the same query object ... with either one of the two reference objects"): every
  query window gives two consecutive Siamese pairs, first with object 19 (reference 1) then
  with object 20 (reference 2); a triplet holds the query window and both reference windows.
- Targets: a pair is *similar* (target 1) when the query window's grip state equals the
  reference window's grip state (the labels of the windows' last samples), else *dissimilar*
  (0). A triplet's target is (similar to reference 1, similar to reference 2), two 0/1 values.

Stability estimate (:func:`stability_from_siamese`, :func:`stability_from_triplet`). Both take
for each query window the probability of "similar" to reference 1 and to reference 2 (Siamese:
of its two pairs; triplet: its two sigmoid outputs) and the two reference windows' known
states; "judged similar" means probability >= ``threshold`` (0.5). With s1, s2 the reference
states:

1. s1 == s2 == s: judged similar to either -> s; to neither -> :data:`UNKNOWN` (-1): the query is
   "not s", and the two other states cannot be told apart from these outputs.
2. s1 != s2, judged similar to exactly one -> that reference's state.
3. s1 != s2, similar to neither -> the third state ``3 - s1 - s2`` (states are 0, 1, 2, so
   dissimilar to two different states leaves exactly one).
4. s1 != s2, similar to both (contradictory) -> the state of the reference with the higher
   probability; on an exact tie the less stable (larger) state, the conservative choice for a
   pressure controller (it raises the pressure rather than miss a slip).

Accuracy (:func:`lstm_accuracy`, :func:`siamese_accuracy`, :func:`triplet_accuracy`,
:func:`state_accuracy`), counted on test windows of the 18 query objects only:

- Fig. 9 cell = (query object, pressure, reference). Siamese: fraction of that cell's test pairs
  whose similar/dissimilar decision (p >= threshold) equals the target. Triplet: fraction of the
  cell's test triplets whose decision for that reference is right. LSTM: fraction of the test
  windows of (object, pressure) whose predicted state (argmax) is the label; the LSTM has no
  reference, so its cell value is the same in both panels (A-C and D-F) and its cells carry
  reference ``0``.
- DECISION, overall accuracy = the mean over the Fig. 9 cells, each (object, pressure
  [, reference]) weighing the same. Why: it summarises the bars of Fig. 9, and pooling windows
  would weigh the second-set objects 4x (4 test trials per pressure against 1 of the first set).
  The pooled fraction over all windows is reported beside it (:attr:`AccuracyTable.pooled`).
- The LSTM's accuracy is a 3-class state accuracy, the Siamese and triplet ones (as in 000) a
  binary per-pair accuracy; they are different quantities, which 000 compares anyway. For a
  like-for-like comparison, :func:`state_accuracy` scores the pair networks' stability estimates
  as the LSTM is scored (an :data:`UNKNOWN` estimate counts wrong).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from workbench.devices.ffa_hand.grip_dataset import GripDataset

__all__ = [
    "FIRST_SET",
    "PRESSURES_KPA",
    "QUERY_OBJECTS",
    "REFERENCES",
    "SECOND_SET",
    "TRAIN_TRIALS_FIRST",
    "TRAIN_TRIALS_SECOND",
    "UNKNOWN",
    "VAL_FRACTION",
    "WINDOW",
    "AccuracyTable",
    "LeakError",
    "Pairs",
    "Split",
    "Triplets",
    "WindowIndex",
    "assert_no_leak",
    "gather_windows",
    "lstm_accuracy",
    "lstm_windows",
    "siamese_accuracy",
    "siamese_pairs",
    "siamese_probabilities",
    "split_trials",
    "stability_from_siamese",
    "stability_from_triplet",
    "state_accuracy",
    "triplet_accuracy",
    "triplets",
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
UNKNOWN = -1  # stability estimate the pair outputs cannot decide (rule 1 above)

_PARTS = ("train", "val", "test")
_VAL_STREAM = 0x56414C  # "VAL": separates the validation draw's seed from the cells' seeds


class LeakError(ValueError):
    """A split or a set of pairs would let a test (or validation) trial into training."""


def _sorted_rows(rows: Iterable[int]) -> tuple[int, ...]:
    return tuple(sorted(int(r) for r in rows))


def _name(key: tuple[int, int, int]) -> str:
    return f"(object {key[0]}, {key[1]} kPa, trial {key[2]})"


@dataclass(frozen=True)
class Split:
    """Which trial rows of one dataset train, validate and test (see the module docstring).

    Attributes:
        seed: the seed of the draw.
        pressures: [kPa] the supply pressures of the protocol (those of the dataset).
        first_set, second_set, references: the object numbers of each role.
        train, val, test: sorted row indices into the dataset of each part; disjoint.
        keys: (object, pressure_kpa, trial) of every row of the dataset the split was drawn
            from, to refuse another dataset (:meth:`check_dataset`).
    """

    seed: int
    pressures: tuple[int, ...]
    first_set: tuple[int, ...]
    second_set: tuple[int, ...]
    references: tuple[int, int]
    train: tuple[int, ...]
    val: tuple[int, ...]
    test: tuple[int, ...]
    keys: tuple[tuple[int, int, int], ...]

    def __post_init__(self) -> None:
        assert_no_leak(self)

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
                f"Split: trial {_name(split.keys[both[0]])} is in both {a!r} and {b!r} "
                f"({len(both)} trials in both)."
            )
    seen = {split.keys[r][:2] for r in parts["train"]}
    for r in parts["test"]:
        if split.keys[r][:2] not in seen:
            raise LeakError(f"Split: test trial {_name(split.keys[r])} has no training trial.")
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
    """Draw the 000 split of ``dataset``'s trials (see the module docstring for every rule).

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


# --- windows ------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class WindowIndex:
    """Provenance of M windows: (M,) int64 arrays of the trial row in the dataset, its object,
    supply pressure [kPa] and trial index, the window's first sample and its state (the label of
    its last sample)."""

    row: NDArray[np.int64]
    object: NDArray[np.int64]
    pressure_kpa: NDArray[np.int64]
    trial: NDArray[np.int64]
    start: NDArray[np.int64]
    state: NDArray[np.int64]

    def __len__(self) -> int:
        return int(self.row.shape[0])


def _parts(x: object) -> Sequence[NDArray]:
    return x if isinstance(x, tuple) else list(x)  # type: ignore[arg-type]


def _check_window(where: str, length: object, stride: object) -> None:
    for name, value in (("length", length), ("stride", stride)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise ValueError(f"{where}: {name} must be an int >= 1 [samples], got {value!r}.")


def _rows(where: str, dataset: GripDataset, rows: Iterable[int]) -> NDArray[np.int64]:
    rows = np.asarray(list(rows), dtype=np.int64).reshape(-1)
    bad = rows[(rows < 0) | (rows >= len(dataset))]
    if bad.size:
        raise ValueError(f"{where}: rows {bad[:5].tolist()} outside 0..{len(dataset) - 1}.")
    return rows


def _index(
    dataset: GripDataset, rows: NDArray[np.int64], starts: NDArray[np.int64], length: int
) -> WindowIndex:
    labels = _parts(dataset.labels)
    state = np.array(
        [labels[r][s + length - 1] for r, s in zip(rows.tolist(), starts.tolist(), strict=True)],
        dtype=np.int64,
    )
    return WindowIndex(
        row=rows,
        object=dataset.object[rows].astype(np.int64),
        pressure_kpa=dataset.pressure_kpa[rows].astype(np.int64),
        trial=dataset.trial[rows].astype(np.int64),
        start=starts,
        state=state,
    )


def gather_windows(
    dataset: GripDataset,
    rows: Sequence[int] | NDArray,
    starts: Sequence[int] | NDArray,
    length: int,
) -> NDArray[np.float32]:
    """(M, length, 20) float32 taxel windows [V]: ``taxels[rows[m]][starts[m] : +length]``.

    Use it per batch on :class:`Pairs` / :class:`Triplets` indices, so the pair arrays never
    hold copies of every window.
    """
    _check_window("gather_windows", length, 1)
    taxels = _parts(dataset.taxels)
    rows = np.asarray(rows, dtype=np.int64).reshape(-1)
    starts = np.asarray(starts, dtype=np.int64).reshape(-1)
    if rows.shape != starts.shape:
        raise ValueError(f"gather_windows: {rows.shape[0]} rows but {starts.shape[0]} starts.")
    out = np.empty((rows.shape[0], length, taxels[0].shape[-1]), dtype=np.float32)
    for m, (r, s) in enumerate(zip(rows.tolist(), starts.tolist(), strict=True)):
        if s < 0 or s + length > taxels[r].shape[0]:
            raise ValueError(
                f"gather_windows: window {m} (row {r}, start {s}, length {length}) does not fit "
                f"the trial's {taxels[r].shape[0]} samples."
            )
        out[m] = taxels[r][s : s + length]
    return out


def lstm_windows(
    dataset: GripDataset, rows: Iterable[int], length: int = WINDOW, stride: int = 1
) -> tuple[NDArray[np.float32], NDArray[np.int64], WindowIndex]:
    """The LSTM's samples of the trials ``rows``: windows within each trial, never across two.

    Windows start at samples 0, stride, 2 stride, ... of each trial while they fit.

    Returns:
        X: (M, length, 20) float32 taxel voltages [V]; y: (M,) int64 state of each window's last
        sample (0 stable, 1 shifting, 2 slipping); the windows' :class:`WindowIndex`.

    Raises:
        ValueError: bad length/stride, a row outside the dataset, or a trial shorter than length.
    """
    _check_window("lstm_windows", length, stride)
    rows = _rows("lstm_windows", dataset, rows)
    n = dataset.n_samples[rows]
    if np.any(n < length):
        i = int(rows[np.flatnonzero(n < length)[0]])
        raise ValueError(
            f"lstm_windows: trial {_name(dataset.keys()[i])} has {dataset.n_samples[i]} samples, "
            f"shorter than the window of {length}."
        )
    win_rows = np.concatenate(
        [
            np.full(len(range(0, int(m) - length + 1, stride)), r)
            for r, m in zip(rows, n, strict=True)
        ]
        or [np.zeros(0)]
    ).astype(np.int64)
    starts = np.concatenate(
        [np.arange(0, int(m) - length + 1, stride) for m in n] or [np.zeros(0)]
    ).astype(np.int64)
    index = _index(dataset, win_rows, starts, length)
    return gather_windows(dataset, win_rows, starts, length), index.state.copy(), index


# --- pairs and triplets -------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Triplets:
    """M triplets (query window, reference-1 window, reference-2 window), all time-aligned.

    Attributes:
        query: provenance of the query windows (:class:`WindowIndex`).
        reference: the two references' window provenance, ``reference[k]`` for
            ``references[k]``; ``reference[k].start == query.start``.
        references: the two reference objects (reference 1, reference 2).
        length: [samples] window length.
        target: (M, 2) int64, ``target[m, k] = 1`` when the query window's state equals the
            state of reference k's window, else 0.
    """

    query: WindowIndex
    reference: tuple[WindowIndex, WindowIndex]
    references: tuple[int, int]
    length: int
    target: NDArray[np.int64]

    def __len__(self) -> int:
        return len(self.query)

    @property
    def rows(self) -> set[int]:
        """Every dataset row (query or reference trial) these triplets use."""
        return {int(r) for w in (self.query, *self.reference) for r in w.row}

    def query_windows(self, dataset: GripDataset, index: slice | NDArray | None = None) -> NDArray:
        """(m, length, 20) float32 query windows [V] (all, or those selected by ``index``)."""
        return _gather(dataset, self.query, self.length, index)

    def reference_windows(
        self, dataset: GripDataset, k: int, index: slice | NDArray | None = None
    ) -> NDArray:
        """(m, length, 20) float32 windows [V] of reference ``k`` (0 or 1)."""
        return _gather(dataset, self.reference[k], self.length, index)


@dataclass(frozen=True, eq=False)
class Pairs:
    """2 M Siamese pairs: each query window with reference 1 (even index), then reference 2.

    Attributes:
        query, reference: provenance of the pair's query and reference windows (same start).
        reference_object: (2 M,) int64 the reference object of each pair.
        length: [samples] window length.
        target: (2 M,) int64, 1 when the query window's state equals the reference window's
            state ("similar"), else 0.
    """

    query: WindowIndex
    reference: WindowIndex
    reference_object: NDArray[np.int64]
    length: int
    target: NDArray[np.int64]

    def __len__(self) -> int:
        return len(self.query)

    @property
    def rows(self) -> set[int]:
        """Every dataset row (query or reference trial) these pairs use."""
        return {int(r) for w in (self.query, self.reference) for r in w.row}

    def query_windows(self, dataset: GripDataset, index: slice | NDArray | None = None) -> NDArray:
        """(m, length, 20) float32 query windows [V] (all, or those selected by ``index``)."""
        return _gather(dataset, self.query, self.length, index)

    def reference_windows(
        self, dataset: GripDataset, index: slice | NDArray | None = None
    ) -> NDArray:
        """(m, length, 20) float32 reference windows [V]."""
        return _gather(dataset, self.reference, self.length, index)


def _gather(
    dataset: GripDataset, w: WindowIndex, length: int, index: slice | NDArray | None
) -> NDArray[np.float32]:
    sel = slice(None) if index is None else index
    return gather_windows(dataset, w.row[sel], w.start[sel], length)


def _take(w: WindowIndex, index: NDArray[np.int64]) -> WindowIndex:
    return WindowIndex(
        **{
            f: getattr(w, f)[index]
            for f in ("row", "object", "pressure_kpa", "trial", "start", "state")
        }
    )


def triplets(
    dataset: GripDataset,
    query_rows: Iterable[int],
    reference_rows: Iterable[int],
    length: int = WINDOW,
    stride: int = 1,
    references: tuple[int, int] = REFERENCES,
) -> Triplets:
    """Time-aligned triplets of the query trials with both references at the same pressure.

    For each query trial (in row order) at pressure p, the k-th reference's trial is the
    (i mod n)-th of its n trials at p among ``reference_rows`` (i: the query trial's rank at
    p). Windows start at 0, stride, ... while they fit the query trial and both reference
    trials. See the module docstring for the targets and why windows are aligned.

    Raises:
        ValueError: a query row of a reference object, a reference row of another object, no
            reference trial at a query's pressure, or trials whose time stamps disagree.
    """
    _check_window("triplets", length, stride)
    q_rows = _rows("triplets", dataset, query_rows)
    r_rows = _rows("triplets", dataset, reference_rows)
    refs = (int(references[0]), int(references[1]))
    keys = dataset.keys()
    bad = [keys[r] for r in q_rows if keys[r][0] in refs]
    if bad:
        raise ValueError(f"triplets: query trial {_name(bad[0])} is of a reference object {refs}.")
    bad = [keys[r] for r in r_rows if keys[r][0] not in refs]
    if bad:
        raise ValueError(
            f"triplets: reference trial {_name(bad[0])} is not of the references {refs}."
        )
    pool = {
        (o, p): sorted(int(r) for r in r_rows if keys[r][0] == o and keys[r][1] == p)
        for o in refs
        for p in set(dataset.pressure_kpa[q_rows].tolist())
    }
    times, labels = _parts(dataset.time), _parts(dataset.labels)
    rank: dict[int, int] = {}
    qs, r1, r2, starts = [], [], [], []
    for q in sorted(q_rows.tolist()):
        p = keys[q][1]
        i = rank.get(p, 0)
        rank[p] = i + 1
        chosen = []
        for o in refs:
            trials = pool[(o, p)]
            if not trials:
                raise ValueError(
                    f"triplets: no trial of reference object {o} at {p} kPa among the reference "
                    f"rows, needed by query trial {_name(keys[q])}."
                )
            chosen.append(trials[i % len(trials)])
        n = min(labels[r].shape[0] for r in (q, *chosen))
        for r in chosen:
            if not np.allclose(times[q][:n], times[r][:n], rtol=0.0, atol=1e-6):
                raise ValueError(
                    f"triplets: the time stamps of query trial {_name(keys[q])} and reference "
                    f"trial {_name(keys[r])} disagree, so their windows cannot be time-aligned."
                )
        s = np.arange(0, n - length + 1, stride, dtype=np.int64)
        qs.append(np.full(s.shape, q))
        r1.append(np.full(s.shape, chosen[0]))
        r2.append(np.full(s.shape, chosen[1]))
        starts.append(s)

    def cat(parts: list[NDArray]) -> NDArray[np.int64]:
        return np.concatenate(parts).astype(np.int64) if parts else np.zeros(0, dtype=np.int64)

    start = cat(starts)
    query = _index(dataset, cat(qs), start, length)
    ref = (_index(dataset, cat(r1), start, length), _index(dataset, cat(r2), start, length))
    target = np.stack([query.state == ref[0].state, query.state == ref[1].state], axis=1)
    return Triplets(
        query=query,
        reference=ref,
        references=refs,
        length=int(length),
        target=target.astype(np.int64).reshape(-1, 2),
    )


def siamese_pairs(
    dataset: GripDataset,
    query_rows: Iterable[int],
    reference_rows: Iterable[int],
    length: int = WINDOW,
    stride: int = 1,
    references: tuple[int, int] = REFERENCES,
) -> Pairs:
    """The Siamese pairs: each query window with reference 1, then with reference 2.

    The windows and reference trials are those of :func:`triplets` with the same arguments;
    pair ``2 m`` is (query m, reference 1), pair ``2 m + 1`` is (query m, reference 2).
    """
    t = triplets(dataset, query_rows, reference_rows, length, stride, references)
    m = len(t)
    twice = np.repeat(np.arange(m, dtype=np.int64), 2)
    ref = WindowIndex(
        **{
            f: np.stack([getattr(t.reference[0], f), getattr(t.reference[1], f)], 1).reshape(-1)
            for f in ("row", "object", "pressure_kpa", "trial", "start", "state")
        }
    )
    return Pairs(
        query=_take(t.query, twice),
        reference=ref,
        reference_object=np.tile(np.asarray(t.references, dtype=np.int64), m),
        length=t.length,
        target=t.target.reshape(-1).copy(),
    )


def siamese_probabilities(
    pairs: Pairs, p_similar: NDArray
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]:
    """Regroup per-pair outputs into per-query-window values (p1, p2, state1, state2).

    ``p_similar`` (2 M,) is the Siamese network's probability of "similar" for each pair of
    ``pairs`` (in order); returns the (M,) probabilities and reference states of reference 1
    and 2, ready for :func:`stability_from_siamese`.
    """
    p = _probabilities("siamese_probabilities", p_similar, (len(pairs),))
    state = pairs.reference.state.reshape(-1, 2)
    return p[0::2], p[1::2], state[:, 0].copy(), state[:, 1].copy()


# --- stability estimate and accuracy ------------------------------------------------------------


def _probabilities(where: str, p: object, shape: tuple[int, ...]) -> NDArray[np.float64]:
    arr = np.asarray(p, dtype=np.float64)
    if arr.shape != shape:
        raise ValueError(f"{where}: probabilities have shape {arr.shape}, expected {shape}.")
    if not np.all((arr >= 0.0) & (arr <= 1.0)):
        raise ValueError(f"{where}: probabilities must be in [0, 1].")
    return arr


def _states(where: str, s: object, shape: tuple[int, ...]) -> NDArray[np.int64]:
    arr = np.asarray(s)
    if arr.shape != shape or not (arr.size == 0 or np.issubdtype(arr.dtype, np.integer)):
        raise ValueError(f"{where}: states must be ints of shape {shape}, got {arr.shape}.")
    if np.any((arr < 0) | (arr > 2)):
        raise ValueError(f"{where}: states must be 0 stable, 1 shifting or 2 slipping.")
    return arr.astype(np.int64)


def _stability(
    where: str, p1: object, p2: object, s1: object, s2: object, threshold: float
) -> NDArray[np.int64]:
    p1a = np.asarray(p1, dtype=np.float64)
    p1a = _probabilities(where, p1a, p1a.shape)
    p2a = _probabilities(where, p2, p1a.shape)
    s1a, s2a = _states(where, s1, p1a.shape), _states(where, s2, p1a.shape)
    if not 0.0 < threshold < 1.0:
        raise ValueError(f"{where}: threshold must be in (0, 1), got {threshold!r}.")
    sim1, sim2 = p1a >= threshold, p2a >= threshold
    same = s1a == s2a
    by_p = np.where(p1a > p2a, s1a, np.where(p2a > p1a, s2a, np.maximum(s1a, s2a)))
    out = np.where(sim1 & ~sim2, s1a, np.where(sim2 & ~sim1, s2a, by_p))  # rules 2 and 4
    out = np.where(~sim1 & ~sim2, 3 - s1a - s2a, out)  # rule 3
    out = np.where(same, np.where(sim1 | sim2, s1a, UNKNOWN), out)  # rule 1
    return out.astype(np.int64)


def stability_from_siamese(
    p_similar_19: object,
    p_similar_20: object,
    state_19: object,
    state_20: object,
    threshold: float = 0.5,
) -> NDArray[np.int64]:
    """Estimated grip state of each query window from its two Siamese pairs.

    Args:
        p_similar_19, p_similar_20: probability of "similar" of the query window's pair with
            reference 1 (object 19) and reference 2 (object 20) (:func:`siamese_probabilities`).
        state_19, state_20: the known states of the two reference windows.
        threshold: "judged similar" when p >= threshold.

    Returns:
        int64 states 0/1/2 or :data:`UNKNOWN`, by the four rules of the module docstring.
    """
    return _stability(
        "stability_from_siamese", p_similar_19, p_similar_20, state_19, state_20, threshold
    )


def stability_from_triplet(
    p_similar: object, state_1: object, state_2: object, threshold: float = 0.5
) -> NDArray[np.int64]:
    """Estimated grip state of each query window from the triplet network's two outputs.

    Args:
        p_similar: (M, 2) sigmoid outputs, probability of "similar" to reference 1 and 2.
        state_1, state_2: (M,) known states of the reference windows (``Triplets.reference``).
        threshold: "judged similar" when p >= threshold.

    Returns:
        (M,) int64 states or :data:`UNKNOWN`, by the same rules as :func:`stability_from_siamese`.
    """
    p = np.asarray(p_similar, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"stability_from_triplet: p_similar must be (M, 2), got {p.shape}.")
    return _stability("stability_from_triplet", p[:, 0], p[:, 1], state_1, state_2, threshold)


@dataclass(frozen=True, eq=False)
class AccuracyTable:
    """Accuracy per Fig. 9 cell and overall.

    Attributes:
        object, pressure_kpa, reference: (C,) int64 key of each cell (reference 0: the LSTM,
            whose cells do not depend on a reference).
        n, correct: (C,) int64 scored windows/pairs and correct ones per cell.
        accuracy: (C,) float64 ``correct / n``.
        overall: mean of ``accuracy`` over the cells (each cell weighs the same).
        pooled: ``sum(correct) / sum(n)`` (each window/pair weighs the same).
    """

    object: NDArray[np.int64]
    pressure_kpa: NDArray[np.int64]
    reference: NDArray[np.int64]
    n: NDArray[np.int64]
    correct: NDArray[np.int64]
    accuracy: NDArray[np.float64]
    overall: float
    pooled: float

    def cell(self, obj: int, pressure_kpa: int, reference: int = 0) -> float:
        """Accuracy of one cell; KeyError if absent."""
        hit = np.flatnonzero(
            (self.object == obj)
            & (self.pressure_kpa == pressure_kpa)
            & (self.reference == reference)
        )
        if hit.size == 0:
            raise KeyError((obj, pressure_kpa, reference))
        return float(self.accuracy[hit[0]])

    def rows(self) -> list[dict[str, int | float]]:
        """Tidy rows (object, pressure_kpa, reference, n, correct, accuracy) for a CSV."""
        return [
            {
                "object": int(o),
                "pressure_kpa": int(p),
                "reference": int(r),
                "n": int(n),
                "correct": int(c),
                "accuracy": float(a),
            }
            for o, p, r, n, c, a in zip(
                self.object,
                self.pressure_kpa,
                self.reference,
                self.n,
                self.correct,
                self.accuracy,
                strict=True,
            )
        ]


def _table(
    correct: NDArray[np.bool_],
    obj: NDArray[np.int64],
    pressure: NDArray[np.int64],
    reference: NDArray[np.int64],
    exclude: Iterable[int],
) -> AccuracyTable:
    keep = ~np.isin(obj, list(exclude))
    if not np.any(keep):
        raise ValueError("accuracy: no window of a query object to score.")
    keys = np.stack([obj[keep], pressure[keep], reference[keep]], axis=1)
    cells, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    n = np.bincount(inverse, minlength=cells.shape[0]).astype(np.int64)
    hits = np.bincount(inverse, weights=correct[keep], minlength=cells.shape[0]).astype(np.int64)
    acc = hits / n
    return AccuracyTable(
        object=cells[:, 0].copy(),
        pressure_kpa=cells[:, 1].copy(),
        reference=cells[:, 2].copy(),
        n=n,
        correct=hits,
        accuracy=acc,
        overall=float(acc.mean()),
        pooled=float(hits.sum() / n.sum()),
    )


def state_accuracy(
    predicted: object, index: WindowIndex, exclude: Iterable[int] = REFERENCES
) -> AccuracyTable:
    """Fraction of windows whose predicted state equals their label, per (object, pressure).

    Args:
        predicted: (M,) int predicted states (LSTM argmax, or a pair network's stability
            estimate; :data:`UNKNOWN` counts wrong).
        index: the windows' provenance (their true states in ``index.state``).
        exclude: objects not scored (the references, as in Fig. 9).
    """
    pred = np.asarray(predicted)
    if pred.shape != (len(index),) or not (pred.size == 0 or np.issubdtype(pred.dtype, np.integer)):
        raise ValueError(
            f"state_accuracy: predicted must be {len(index)} ints, got shape {pred.shape}."
        )
    return _table(
        pred == index.state,
        index.object,
        index.pressure_kpa,
        np.zeros(len(index), dtype=np.int64),
        exclude,
    )


def lstm_accuracy(
    probabilities: object, index: WindowIndex, exclude: Iterable[int] = REFERENCES
) -> AccuracyTable:
    """The LSTM's Fig. 9 accuracy from its (M, 3) softmax outputs (argmax = predicted state)."""
    p = np.asarray(probabilities, dtype=np.float64)
    if p.shape != (len(index), 3):
        raise ValueError(f"lstm_accuracy: probabilities must be ({len(index)}, 3), got {p.shape}.")
    return state_accuracy(np.argmax(p, axis=1), index, exclude)


def siamese_accuracy(
    p_similar: object, pairs: Pairs, threshold: float = 0.5, exclude: Iterable[int] = REFERENCES
) -> AccuracyTable:
    """Fig. 9 accuracy of the Siamese network per (query object, pressure, reference).

    A pair's decision is "similar" when ``p_similar >= threshold``; it is correct when it
    equals the pair's target.
    """
    p = _probabilities("siamese_accuracy", p_similar, (len(pairs),))
    correct = (p >= threshold) == (pairs.target == 1)
    return _table(
        correct, pairs.query.object, pairs.query.pressure_kpa, pairs.reference_object, exclude
    )


def triplet_accuracy(
    p_similar: object, trip: Triplets, threshold: float = 0.5, exclude: Iterable[int] = REFERENCES
) -> AccuracyTable:
    """Fig. 9 accuracy of the triplet network per (query object, pressure, reference).

    ``p_similar`` (M, 2): the two sigmoid outputs; the decision for reference k is correct when
    ``(p_similar[:, k] >= threshold) == target[:, k]``. Each triplet counts once in the cell of
    each reference.
    """
    p = _probabilities("triplet_accuracy", p_similar, (len(trip), 2))
    correct = (p >= threshold) == (trip.target == 1)
    m = len(trip)
    return _table(
        correct.reshape(-1),
        np.repeat(trip.query.object, 2),
        np.repeat(trip.query.pressure_kpa, 2),
        np.tile(np.asarray(trip.references, dtype=np.int64), m),
        exclude,
    )
