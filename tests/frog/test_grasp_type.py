"""Grasp-type proprioception (004 §II-D): stiffness filter and k-NN classifier."""

from __future__ import annotations

import numpy as np
import pytest

from workbench.devices.frog.grasp_type import (
    GraspTypeClassifier,
    instantaneous_stiffness,
    max_stiffness,
)

RATE = 200.0  # [Hz] 004 §II-D
SPEED = 2 * np.pi * 11.5e-3  # [m/s] 2 pi rad/s on the 11.5 mm spool


def _grasp_signal(k_free: float, k_contact: float, p_contact: float, limit: float = 10.0):
    """Tension vs cable position: free closing, contact, then a stall at the tension limit."""
    t = np.arange(0.0, 5.0, 1 / RATE)
    p = SPEED * t
    f = np.where(p < p_contact, k_free * p, k_free * p_contact + k_contact * (p - p_contact))
    stalled = f >= limit
    if stalled.any():
        first = int(np.argmax(stalled))
        p[first:] = p[first]  # the motor stops at the current limit
        f[first:] = limit
    return p, f


def test_stiffness_of_a_piecewise_linear_signal() -> None:
    p, f = _grasp_signal(k_free=20.0, k_contact=600.0, p_contact=0.2)
    k = instantaneous_stiffness(p, f)
    assert k.shape == (p.size - 1,)
    free = p[1:] < 0.15
    np.testing.assert_allclose(k[free][30:], 20.0, rtol=1e-9)  # away from the first window
    assert max_stiffness(p, f, tension_limit=10.0) == pytest.approx(600.0, rel=1e-6)
    assert np.isnan(k[-5:]).all()  # stalled motor: no stiffness


def test_moving_average_window_blurs_the_corner() -> None:
    p, f = _grasp_signal(k_free=20.0, k_contact=600.0, p_contact=0.2)
    k = instantaneous_stiffness(p, f, window=20)
    corner = int(np.argmax(p >= 0.2))
    # 10 samples after the contact the 20-sample window holds half free, half contact intervals
    assert k[corner + 9] == pytest.approx(0.5 * (20.0 + 600.0), rel=0.06)


def test_classifier_separates_clusters_and_reports() -> None:
    rng = np.random.default_rng(0)
    centres = {"proximal": 300.0, "distal": 900.0, "both": 1500.0}
    train_x, train_y = [], []
    for label, centre in centres.items():
        train_x += list(rng.normal(centre, 40.0, 12))
        train_y += [label] * 12
    clf = GraspTypeClassifier().fit(train_x, train_y)
    test_x = [310.0, 880.0, 1480.0, 1200.0]
    test_y = ["proximal", "distal", "both", "distal"]
    objects = ["apple", "apple", "bleach", "mug"]
    report = clf.evaluate(test_x, test_y, objects)
    assert list(clf.predict([290.0, 910.0, 1550.0])) == ["proximal", "distal", "both"]
    assert report.confusion.sum() == 4 and report.accuracy == pytest.approx(0.75)
    assert report.confusion[1, 2] == 1  # the 1200 N/m 'distal' grasp is called 'both'
    assert report.per_object == {"apple": (2, 2), "bleach": (1, 1), "mug": (0, 1)}
    assert report.per_object_type[("mug", "distal")] == (0, 1)


@pytest.mark.parametrize(
    ("call", "needle"),
    [
        (lambda: instantaneous_stiffness(np.zeros(5), np.zeros(4)), "one length"),
        (lambda: instantaneous_stiffness(np.zeros(30), np.zeros(30), window=0), "window = 0"),
        (lambda: instantaneous_stiffness(np.zeros(10), np.zeros(10)), r"at least window \+ 1"),
        (lambda: instantaneous_stiffness(np.full(30, np.nan), np.zeros(30)), "finite"),
        (lambda: max_stiffness(np.zeros(30), np.zeros(30), tension_limit=0.0), "tension_limit"),
        (lambda: max_stiffness(np.zeros(30), np.zeros(30), tension_limit=10.0), "no sample"),
        (lambda: GraspTypeClassifier(neighbours=0), "neighbours = 0"),
        (lambda: GraspTypeClassifier().fit([1.0] * 5, ["palm"] * 5), "unknown grasp types"),
        (lambda: GraspTypeClassifier().fit([1.0] * 3, ["both"] * 3), "at least 5"),
        (lambda: GraspTypeClassifier().fit([1.0] * 5, ["both"] * 4), "5 stiffnesses but 4"),
    ],
)
def test_bad_inputs(call, needle: str) -> None:
    with pytest.raises(ValueError, match=needle):
        call()


def test_predict_before_fit() -> None:
    with pytest.raises(RuntimeError, match="before fit"):
        GraspTypeClassifier().predict([1.0])


def test_max_stiffness_ignores_the_stalled_motor_after_saturation() -> None:
    """Regression: a motor chattering at the limit (tiny dp, tension dipping below it) must not
    count; only the closing before the first saturation does (004 §II-D)."""
    p, f = _grasp_signal(k_free=20.0, k_contact=600.0, p_contact=0.2)
    first = int(np.argmax(f >= 10.0))
    rng = np.random.default_rng(1)
    p[first:] += rng.uniform(-2e-5, 2e-5, p.size - first)  # +-0.02 mm chatter at the stall
    f[first:] = 10.0 - rng.uniform(0.0, 1.0, p.size - first)  # dips far below the limit
    assert max_stiffness(p, f, tension_limit=10.0) == pytest.approx(600.0, rel=1e-6)
