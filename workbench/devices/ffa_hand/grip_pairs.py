"""Windows, Siamese pairs and triplets of the grip-state protocol (000; pure numpy, no torch).

The LSTM's samples are windows of :data:`~workbench.devices.ffa_hand.grip_protocol.WINDOW` = 50
samples of the 20 taxels inside one trial, never across two (:func:`lstm_windows`); a window's
state is the label of its last sample. The pair networks' query windows are time-aligned with
the window at the same sample of a reference trial at the same supply pressure, the i-th query
trial at a pressure using the (i mod n)-th reference trial there (round robin), with both
references (19, 20): :func:`triplets`, :func:`siamese_pairs` (each query window with reference 1,
then reference 2); a pair is similar (target 1) when the two windows' states are equal. The
arrays hold indices (:class:`WindowIndex`); :func:`gather_windows` copies the windows per batch.
Why time-aligned, why round robin: ``urdf/ffa_hand/README.md``, "Grip-state protocol".
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from workbench.devices.ffa_hand.grip_dataset import GripDataset, check_window, trial_name
from workbench.devices.ffa_hand.grip_protocol import REFERENCES, WINDOW

__all__ = [
    "Pairs",
    "Triplets",
    "WindowIndex",
    "gather_windows",
    "lstm_windows",
    "siamese_pairs",
    "triplets",
]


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
    check_window("gather_windows", length, 1)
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
    check_window("lstm_windows", length, stride)
    rows = _rows("lstm_windows", dataset, rows)
    n = dataset.n_samples[rows]
    if np.any(n < length):
        i = int(rows[np.flatnonzero(n < length)[0]])
        raise ValueError(
            f"lstm_windows: trial {trial_name(dataset.keys()[i])} has {dataset.n_samples[i]} "
            f"samples, shorter than the window of {length}."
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


class _WindowSet:
    """What :class:`Pairs` and :class:`Triplets` share: their query windows and rows."""

    query: WindowIndex
    length: int

    def _indices(self) -> tuple[WindowIndex, ...]:
        raise NotImplementedError

    def __len__(self) -> int:
        return len(self.query)

    @property
    def rows(self) -> set[int]:
        """Every dataset row (query or reference trial) these windows use."""
        return {int(r) for w in self._indices() for r in w.row}

    def query_windows(self, dataset: GripDataset, index: slice | NDArray | None = None) -> NDArray:
        """(m, length, 20) float32 query windows [V] (all, or those selected by ``index``)."""
        return _gather(dataset, self.query, self.length, index)


@dataclass(frozen=True, eq=False)
class Triplets(_WindowSet):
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

    def _indices(self) -> tuple[WindowIndex, ...]:
        return (self.query, *self.reference)

    def reference_windows(
        self, dataset: GripDataset, k: int, index: slice | NDArray | None = None
    ) -> NDArray:
        """(m, length, 20) float32 windows [V] of reference ``k`` (0 or 1)."""
        return _gather(dataset, self.reference[k], self.length, index)


@dataclass(frozen=True, eq=False)
class Pairs(_WindowSet):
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

    def _indices(self) -> tuple[WindowIndex, ...]:
        return (self.query, self.reference)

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
    trials. See README "Grip-state protocol" for the targets and why windows are aligned.

    Raises:
        ValueError: a query row of a reference object, a reference row of another object, no
            reference trial at a query's pressure, or trials whose time stamps disagree.
    """
    check_window("triplets", length, stride)
    q_rows = _rows("triplets", dataset, query_rows)
    r_rows = _rows("triplets", dataset, reference_rows)
    refs = (int(references[0]), int(references[1]))
    keys = dataset.keys()
    bad = [keys[r] for r in q_rows if keys[r][0] in refs]
    if bad:
        raise ValueError(
            f"triplets: query trial {trial_name(bad[0])} is of a reference object {refs}."
        )
    bad = [keys[r] for r in r_rows if keys[r][0] not in refs]
    if bad:
        raise ValueError(
            f"triplets: reference trial {trial_name(bad[0])} is not of the references {refs}."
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
                    f"rows, needed by query trial {trial_name(keys[q])}."
                )
            chosen.append(trials[i % len(trials)])
        n = min(labels[r].shape[0] for r in (q, *chosen))
        for r in chosen:
            if not np.allclose(times[q][:n], times[r][:n], rtol=0.0, atol=1e-6):
                raise ValueError(
                    f"triplets: the time stamps of query trial {trial_name(keys[q])} and "
                    f"reference trial {trial_name(keys[r])} disagree, so their windows cannot be "
                    "time-aligned."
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
