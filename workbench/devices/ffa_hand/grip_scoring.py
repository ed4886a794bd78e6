"""Scoring the grip-state networks of 000: stability estimates and Fig. 9 accuracies (numpy).

Stability estimate (:func:`stability_from_siamese`, :func:`stability_from_triplet`): from a
query window's probabilities of "similar" to the two references (judged similar at p >=
``threshold``) and the references' known states s1, s2: (1) s1 == s2: similar to either -> s1,
to neither -> :data:`UNKNOWN`; (2) s1 != s2, similar to one -> its state; (3) to neither -> the
third state 3 - s1 - s2; (4) to both -> the more probable reference's state (a tie: the less
stable). Accuracy, on the test windows of the 18 query objects, per Fig. 9 cell (object,
pressure[, reference]): :func:`lstm_accuracy` (3-class, argmax), :func:`siamese_accuracy` and
:func:`triplet_accuracy` (binary per pair, as 000), :func:`state_accuracy` (the pair networks'
estimates scored like the LSTM); the overall accuracy is the mean over cells (each weighs the
same), the pooled one beside it (:class:`AccuracyTable`). Why: ``urdf/ffa_hand/README.md``,
"Grip-state protocol".
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from workbench.devices.ffa_hand.grip_pairs import Pairs, Triplets, WindowIndex
from workbench.devices.ffa_hand.grip_protocol import REFERENCES

__all__ = [
    "UNKNOWN",
    "AccuracyTable",
    "lstm_accuracy",
    "siamese_accuracy",
    "siamese_probabilities",
    "stability_from_siamese",
    "stability_from_triplet",
    "state_accuracy",
    "triplet_accuracy",
]

UNKNOWN = -1  # stability estimate the pair outputs cannot decide (rule 1)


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
