"""002 §II-D supervisor: thumbs-up start, release, fist, second-hand stop, dropouts."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, Context, DiagramBuilder, LeafSystem

from workbench.devices.bcl13.params.hand_kinematics import LEAP_DOFS, leap_index
from workbench.devices.bcl13.systems.supervisor import (
    FIST,
    RELEASE,
    STOPPED,
    TRACKING,
    WAITING,
    HandTrackingSupervisor,
    SupervisorConfig,
    digit_curls,
    is_fist,
    is_thumbs_up,
    normalised_flexion,
    supervise,
)

DT = 0.02  # [s] 002 §III-A tracking period
HOLD = round(0.5 / DT)  # 25 frames of thumbs-up to start
OPEN_HOLD = round(0.3 / DT)  # 15 frames of the open hand to leave RELEASE
START_LEN = HOLD + 1 + OPEN_HOLD + 1  # frames of _start: TRACKING from the next one


def pose(finger: float, thumb: float) -> np.ndarray:
    """Leap angles with every finger flexion at ``finger`` and every thumb flexion at ``thumb``
    of its upper limit (abductions 0)."""
    a = np.zeros(len(LEAP_DOFS))
    for i, d in enumerate(LEAP_DOFS):
        if "flexion" in d.joint:
            a[i] = (thumb if d.finger == "thumb" else finger) * d.upper
    return a


FLAT = pose(0.0, 0.0)
HALF = pose(0.4, 0.2)
THUMBS_UP = pose(0.85, 0.0)
FIST_POSE = pose(0.95, 0.6)
LOOSE_FIST = pose(0.7, 0.6)  # between fist_release_curl 0.65 and fist_finger_curl 0.75
UNTRACKED = np.full(len(LEAP_DOFS), np.nan)


class Script:
    """Frames (hand_count, confidence (2), angles (20)) at t_k = k DT."""

    def __init__(self) -> None:
        self.frames: list[tuple[float, np.ndarray, np.ndarray]] = []

    def add(self, angles, k: int = 1, hands: int = 1, conf=(0.9, 0.0)) -> Script:
        for _ in range(k):
            self.frames.append((float(hands), np.asarray(conf, float), np.asarray(angles, float)))
        return self

    def drop(self, k: int = 1) -> Script:
        return self.add(UNTRACKED, k, hands=0, conf=(0.0, 0.0))

    def arrays(self):
        t = DT * np.arange(len(self.frames))
        hc = np.array([f[0] for f in self.frames])
        conf = np.array([f[1] for f in self.frames])
        ang = np.array([f[2] for f in self.frames])
        return t, hc, conf, ang

    def modes(self) -> np.ndarray:
        return supervise(*self.arrays())


def _start(s: Script) -> Script:
    """Thumbs-up held until RELEASE, then released into TRACKING with the flat hand held for
    release_hold (0.3 s)."""
    return s.add(THUMBS_UP, HOLD + 1).add(FLAT, OPEN_HOLD + 1)


# --- gestures
def test_normalised_flexion_and_gestures() -> None:
    f = normalised_flexion(pose(0.5, 0.0))
    i_pip = leap_index("L-6")  # index PIP flexion, range up to 100 deg
    assert f[i_pip] == pytest.approx(0.5)
    assert f[leap_index("L-8")] == 0.0  # index abduction untouched
    assert np.all(normalised_flexion(-0.3 * np.ones(20)) == 0.0)  # extension clips to 0
    np.testing.assert_allclose(digit_curls(THUMBS_UP), [0.0, 0.85, 0.85, 0.85, 0.85])
    assert is_thumbs_up(THUMBS_UP) and not is_fist(THUMBS_UP)
    assert is_fist(FIST_POSE) and not is_thumbs_up(FIST_POSE)
    assert not is_thumbs_up(FLAT) and not is_fist(FLAT) and not is_fist(HALF)
    assert not is_fist(LOOSE_FIST) and is_fist(LOOSE_FIST, releasing=True)
    assert not is_thumbs_up(UNTRACKED) and not is_fist(UNTRACKED)
    with pytest.raises(ValueError, match="20 angles"):
        is_fist(np.zeros(13))
    with pytest.raises(ValueError, match="fist_release_curl"):
        SupervisorConfig(fist_release_curl=0.8)


# --- transitions
def test_waiting_ignores_motion_and_short_thumbs_up() -> None:
    s = Script().add(FLAT, 20).add(HALF, 20).add(FIST_POSE, 20)
    s.add(THUMBS_UP, HOLD - 1).add(FLAT)  # 0.48 s: too short
    s.add(THUMBS_UP, HOLD - 5).drop().add(THUMBS_UP, 10)  # a dropout restarts the count
    assert np.all(s.modes() == WAITING)


def test_thumbs_up_held_starts_then_release_then_tracking() -> None:
    s = Script().add(HALF, 10).add(THUMBS_UP, HOLD + 3).drop(3).add(HALF, 4)
    s.add(FLAT, 5).add(HALF).add(FLAT, OPEN_HOLD + 5)  # a relapse restarts the open count
    m = s.modes()
    k0 = 10  # first thumbs-up frame, t0 = 0.2 s; RELEASE at t0 + 0.5 s
    assert np.all(m[: k0 + HOLD] == WAITING)
    # 3 thumbs-up frames, 3 dropouts, 4 half-open (curl 0.4), 5 open, 1 half-open, then open
    k_open = k0 + HOLD + 3 + 3 + 4 + 5 + 1  # first frame of the last open stretch
    assert np.all(m[k0 + HOLD : k_open + OPEN_HOLD] == RELEASE)
    assert np.all(m[k_open + OPEN_HOLD :] == TRACKING)  # after 0.3 s of the open hand


def test_fist_enters_and_leaves_with_hysteresis() -> None:
    s = _start(Script()).add(FIST_POSE, 5).add(LOOSE_FIST, 5).drop(2).add(HALF, 3)
    m = s.modes()
    k = START_LEN
    assert np.all(m[k - 1] == TRACKING)
    assert np.all(m[k : k + 5] == FIST)
    assert np.all(m[k + 5 : k + 12] == FIST)  # loose fist and dropouts keep FIST
    assert np.all(m[k + 12 :] == TRACKING)
    # a thumbs-up while tracking changes nothing
    assert np.all(_start(Script()).add(THUMBS_UP, 40).modes()[START_LEN - 1 :] == TRACKING)


def test_second_hand_stops_latched_until_new_single_hand_thumbs_up() -> None:
    s = _start(Script()).add(HALF, 5)
    k_stop = len(s.frames)
    s.add(HALF, 1, hands=2, conf=(0.9, 0.8))  # a second hand: stop at once
    s.add(FIST_POSE, 10).add(FLAT, 10)  # one hand again: stays STOPPED (latched)
    s.add(THUMBS_UP, HOLD + 5, hands=2, conf=(0.9, 0.9))  # thumbs-up with two hands: no
    k_restart = len(s.frames)
    s.add(THUMBS_UP, HOLD + 1).add(FLAT, OPEN_HOLD + 4)
    m = s.modes()
    assert np.all(m[k_stop - 5 : k_stop] == TRACKING)
    assert np.all(m[k_stop : k_restart + HOLD] == STOPPED)
    assert m[k_restart + HOLD] == RELEASE
    assert np.all(m[-3:] == TRACKING)
    # from FIST too, and a low-confidence second hand stops as well (conservative default)
    s2 = _start(Script()).add(FIST_POSE, 3).add(FIST_POSE, 1, hands=2, conf=(0.9, 0.05))
    assert s2.modes()[-1] == STOPPED
    relaxed = SupervisorConfig(second_hand_confidence=0.3)
    assert supervise(*s2.arrays(), config=relaxed)[-1] == FIST


# --- the LeafSystem
class _Replay(LeafSystem):
    """Outputs frame floor(t / DT) of a Script (hand_count, confidence, leap_angles)."""

    def __init__(self, script: Script) -> None:
        super().__init__()
        self._f = script.frames
        self.count = self.DeclareVectorOutputPort("hand_count", 1, self._calc(0))
        self.conf = self.DeclareVectorOutputPort("confidence", 2, self._calc(1))
        self.angles = self.DeclareVectorOutputPort("leap_angles", 20, self._calc(2))

    def _calc(self, j: int):
        def calc(context: Context, out: BasicVector) -> None:
            k = min(math.floor(context.get_time() / DT + 1e-6), len(self._f) - 1)
            out.SetFromVector(np.atleast_1d(self._f[k][j]))

        return calc


def _simulate(script: Script) -> tuple[np.ndarray, np.ndarray]:
    """(modes, held angles) after the update of each frame, from a Simulator run."""
    b = DiagramBuilder()
    src = b.AddSystem(_Replay(script))
    sup = b.AddSystem(HandTrackingSupervisor())
    b.Connect(src.count, sup.get_hand_count_input_port())
    b.Connect(src.conf, sup.get_confidence_input_port())
    b.Connect(src.angles, sup.get_leap_angles_input_port())
    sim = Simulator(b.Build())
    ctx = sup.GetMyContextFromRoot(sim.get_mutable_context())
    modes, angles = [], []
    for k in range(len(script.frames)):
        sim.AdvanceTo((k + 0.5) * DT)  # the update at t_k = k DT has run
        modes.append(sup.get_mode_output_port().Eval(ctx)[0])
        angles.append(sup.get_leap_angles_output_port().Eval(ctx).copy())
    return np.array(modes), np.array(angles)


def _mixed_script() -> Script:
    rng = np.random.default_rng(11)
    s = Script().add(HALF, 7).add(THUMBS_UP, HOLD - 3).drop(2).add(THUMBS_UP, HOLD + 2)
    s.add(THUMBS_UP, 4).add(HALF, 3).drop(4).add(FLAT, OPEN_HOLD + 1)
    for _ in range(30):
        s.add(pose(rng.uniform(0, 0.5), rng.uniform(0, 0.3)), 1, conf=(rng.uniform(0.3, 1), 0))
    s.add(FIST_POSE, 6).add(LOOSE_FIST, 3).drop(2).add(HALF, 4)
    s.add(HALF, 2, hands=2, conf=(0.9, 0.7)).add(FLAT, 5).add(THUMBS_UP, HOLD + 2).add(FLAT, 4)
    return s


def test_leaf_system_matches_supervise() -> None:
    s = _mixed_script()
    modes, _ = _simulate(s)
    expected = s.modes()
    assert len(modes) == len(expected)
    np.testing.assert_array_equal(modes, expected)
    assert {WAITING, RELEASE, TRACKING, FIST, STOPPED} <= set(expected.tolist())


def test_dropouts_hold_the_last_valid_angles() -> None:
    s = _start(Script()).add(HALF, 2).drop(3)
    s.add(FLAT, 2, conf=(0.2, 0.0))  # low confidence: a dropout too
    nan_one = HALF.copy()
    nan_one[leap_index("L-9")] = np.nan  # one missing angle: a dropout
    s.add(nan_one, 2).add(FIST_POSE, 1)
    _, angles = _simulate(s)
    k = START_LEN + 1  # last HALF frame (after the thumbs-up and the open hand of _start)
    for j in range(k, k + 8):
        np.testing.assert_array_equal(angles[j], HALF)
    np.testing.assert_array_equal(angles[-1], FIST_POSE)
    assert np.all(np.isfinite(angles))
    # before the first valid frame: zeros (the flat hand)
    _, a0 = _simulate(Script().drop(3).add(HALF, 1))
    np.testing.assert_array_equal(a0[:3], 0.0)
