"""FROG grasp-type proprioception (004 §II-D): actuator stiffness and a k-NN classifier.

During a hard grasp the motor spools at constant speed; the instantaneous stiffness seen by the
actuator is k(p) = df/dp (cable tension f [N] against cable position p [m]). Contacts on more
finger links stiffen the fingers, so the maximum of the low-pass-filtered k tells the grasp type:
"proximal", "distal" or "both" (004 Fig. 4a, 4d). The classifier is a k-nearest-neighbours vote
(k = 5) on that one feature.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

GRASP_TYPES: tuple[str, ...] = ("proximal", "distal", "both")

#: Moving-average window of the stiffness filter, 004 §II-D (20 samples = 0.1 s at 200 Hz).
FILTER_WINDOW = 20
#: Neighbours of the k-NN vote, 004 §II-D.
NEIGHBOURS = 5


def instantaneous_stiffness(
    cable_position: np.ndarray,
    tension: np.ndarray,
    *,
    window: int = FILTER_WINDOW,
    min_step: float = 1e-7,
) -> np.ndarray:
    """Filtered k(p) = df/dp [N/m] at each sample interval, 004 §II-D.

    The derivative is taken between successive samples as the ratio of the causal moving
    averages (the last ``window`` intervals, as a real-time filter sees them) of df and dp.
    At constant motor speed this equals the moving average of df/dp, and it stays finite when
    the motor stalls. Intervals whose filtered dp is below ``min_step`` [m] give NaN.

    Args:
        cable_position: [m] wound cable length, shape (N,), sampled at a fixed rate.
        tension: [N] cable tension at the same samples.
        window: moving-average length in samples (>= 1).
        min_step: [m] smallest filtered position step that yields a stiffness.

    Returns:
        Shape (N - 1,): the filtered stiffness of each interval [N/m].
    """
    p = np.asarray(cable_position, dtype=float)
    f = np.asarray(tension, dtype=float)
    if p.ndim != 1 or p.shape != f.shape:
        raise ValueError(
            f"cable_position and tension must be 1-D arrays of one length, got shapes "
            f"{p.shape} and {f.shape}."
        )
    if not isinstance(window, int) or window < 1:
        raise ValueError(f"window = {window!r} must be an integer >= 1 (samples).")
    if p.size < window + 1:
        raise ValueError(f"need at least window + 1 = {window + 1} samples, got {p.size}.")
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(f))):
        raise ValueError("cable_position and tension must be finite.")
    dp, df = _trailing_mean(np.diff(p), window), _trailing_mean(np.diff(f), window)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(dp > min_step, df / dp, np.nan)
    return k


def _trailing_mean(x: np.ndarray, window: int) -> np.ndarray:
    """Mean of the last ``window`` values at each index (fewer at the start)."""
    total = np.cumsum(np.concatenate(([0.0], x)))
    upper = np.arange(1, x.size + 1)
    lower = np.maximum(upper - window, 0)
    return (total[upper] - total[lower]) / (upper - lower)


def max_stiffness(
    cable_position: np.ndarray,
    tension: np.ndarray,
    tension_limit: float,
    *,
    window: int = FILTER_WINDOW,
    saturation_margin: float = 0.02,
) -> float:
    """[N/m] the grasp feature: the maximum filtered stiffness before the tension saturates.

    Only samples before the tension first reaches ``(1 - saturation_margin) * tension_limit``
    count: from there on the current limit, not the fingers, sets the tension, and a stalled
    motor chattering at the limit gives tiny filtered dp and meaningless df/dp even where the
    tension dips below it again (004 §II-D uses the maximum rather than the final stiffness for
    the same reason).
    """
    if not tension_limit > 0:
        raise ValueError(f"tension_limit = {tension_limit!r} N must be > 0.")
    k = instantaneous_stiffness(cable_position, tension, window=window)
    unsaturated = np.asarray(tension, dtype=float)[1:] < (1 - saturation_margin) * tension_limit
    below = np.logical_and.accumulate(unsaturated)  # up to the first saturated sample
    valid = below & np.isfinite(k)
    if not valid.any():
        raise ValueError("no sample below the tension limit with a moving motor: no stiffness.")
    return float(np.max(k[valid]))


@dataclass(frozen=True)
class ClassifierReport:
    """Evaluation of the grasp-type classifier on a test set.

    Attributes:
        labels: grasp types in the order of the confusion matrix rows/columns.
        confusion: counts, rows = true type, columns = predicted type.
        accuracy: overall fraction correct.
        per_object: {object name: (correct, trials)}, per object and true type in
            ``per_object_type``.
        per_object_type: {(object, type): (correct, trials)}.
    """

    labels: tuple[str, ...]
    confusion: np.ndarray
    accuracy: float
    per_object: dict[str, tuple[int, int]]
    per_object_type: dict[tuple[str, str], tuple[int, int]]


class GraspTypeClassifier:
    """k-NN (k = 5) on the maximum actuator stiffness, 004 §II-D; scikit-learn underneath."""

    def __init__(self, neighbours: int = NEIGHBOURS) -> None:
        if not isinstance(neighbours, int) or neighbours < 1:
            raise ValueError(f"neighbours = {neighbours!r} must be an integer >= 1.")
        self.neighbours = neighbours
        self._model = None

    def fit(self, stiffness: Sequence[float], grasp_type: Sequence[str]) -> GraspTypeClassifier:
        """Train on maximum stiffnesses [N/m] with their grasp types."""
        from sklearn.neighbors import KNeighborsClassifier

        x = self._features(stiffness)
        y = list(grasp_type)
        unknown = sorted(set(y) - set(GRASP_TYPES))
        if unknown:
            raise ValueError(f"unknown grasp types {unknown}; expected {GRASP_TYPES}.")
        if len(y) != x.shape[0]:
            raise ValueError(f"{x.shape[0]} stiffnesses but {len(y)} labels.")
        if len(y) < self.neighbours:
            raise ValueError(f"need at least {self.neighbours} training grasps, got {len(y)}.")
        self._model = KNeighborsClassifier(n_neighbors=self.neighbours).fit(x, y)
        return self

    def predict(self, stiffness: Sequence[float]) -> np.ndarray:
        """Grasp type of each maximum stiffness [N/m]."""
        if self._model is None:
            raise RuntimeError("GraspTypeClassifier.predict called before fit.")
        return self._model.predict(self._features(stiffness))

    def evaluate(
        self, stiffness: Sequence[float], grasp_type: Sequence[str], objects: Sequence[str]
    ) -> ClassifierReport:
        """Confusion matrix, accuracy and per-object accuracy on a labelled test set."""
        predicted = self.predict(stiffness)
        truth = np.asarray(list(grasp_type))
        names = list(objects)
        if not (len(names) == truth.size == predicted.size):
            raise ValueError("stiffness, grasp_type and objects must have one length.")
        index = {t: i for i, t in enumerate(GRASP_TYPES)}
        confusion = np.zeros((len(GRASP_TYPES), len(GRASP_TYPES)), dtype=int)
        per_object: dict[str, list[int]] = {}
        per_type: dict[tuple[str, str], list[int]] = {}
        for name, true, guess in zip(names, truth, predicted, strict=True):
            confusion[index[true], index[guess]] += 1
            hit = int(true == guess)
            per_object.setdefault(name, [0, 0])
            per_type.setdefault((name, true), [0, 0])
            for tally in (per_object[name], per_type[(name, true)]):
                tally[0] += hit
                tally[1] += 1
        return ClassifierReport(
            labels=GRASP_TYPES,
            confusion=confusion,
            accuracy=float(np.trace(confusion) / max(confusion.sum(), 1)),
            per_object={k: (v[0], v[1]) for k, v in per_object.items()},
            per_object_type={k: (v[0], v[1]) for k, v in per_type.items()},
        )

    @staticmethod
    def _features(stiffness: Sequence[float]) -> np.ndarray:
        x = np.asarray(stiffness, dtype=float).reshape(-1, 1)
        if not np.all(np.isfinite(x)):
            raise ValueError("stiffness values must be finite (N/m).")
        return x
