"""Start/stop supervisor of the 002 intuitive grasping control (002 §II-D), gestures from Leap.

002 §II-D: the system starts after a thumbs-up, instructs the user to release the hand, then
tracks; a fist is "the robust grasping command, which enables the maximum pressure"; more than
one hand in view stops it and sets every joint's pressure to zero. Modes, evaluated at every
tracking frame (20 ms, 002 §III-A; the rules in full: ``urdf/bcl13/README.md``, "Supervisor"):

* WAITING (0) -> RELEASE after a thumbs-up held ``thumbs_up_hold`` in valid frames;
* RELEASE (4) -> TRACKING after the released open hand (every curl <= ``release_curl``) held
  ``release_hold``;
* TRACKING (1) <-> FIST (2): a fist enters, its release (hysteresis ``fist_release_curl``) leaves;
* STOPPED (3), from any mode when a second hand is reported (confidence >=
  ``second_hand_confidence``); latched until a new one-hand thumbs-up (-> RELEASE).

A frame is *valid* with exactly one hand, confidence >= ``min_confidence`` and 20 finite angles;
invalid frames change no mode but the STOPPED trigger, and ``leap_angles`` holds the last valid
frame (the flat hand before the first). Gestures: a digit's curl is the mean normalised flexion
(angle / upper limit, clipped to [0, 1]) of its flexion DOFs; thresholds in
:class:`SupervisorConfig`. :func:`supervise` is the offline form of :func:`supervisor_step`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from pydrake.systems.framework import (
    BasicVector,
    Context,
    DiscreteValues,
    InputPort,
    LeafSystem,
    OutputPort,
)

from workbench.core.quantity import quantity, relation, validate
from workbench.devices.bcl13.params.hand_kinematics import FINGERS, LEAP_DOFS

__all__ = [
    "FIST",
    "MODE_NAMES",
    "RELEASE",
    "STOPPED",
    "TRACKING",
    "WAITING",
    "HandTrackingSupervisor",
    "SupervisorConfig",
    "SupervisorState",
    "digit_curls",
    "initial_state",
    "is_fist",
    "is_thumbs_up",
    "normalised_flexion",
    "supervise",
    "supervisor_step",
]

WAITING, TRACKING, FIST, STOPPED, RELEASE = 0, 1, 2, 3, 4
MODE_NAMES = {
    WAITING: "WAITING",
    TRACKING: "TRACKING",
    FIST: "FIST",
    STOPPED: "STOPPED",
    RELEASE: "RELEASE",
}

_N = len(LEAP_DOFS)
_UPPER = np.array([d.upper for d in LEAP_DOFS])
#: Column indices of the flexion DOFs of each digit (FINGERS order).
_DIGIT_FLEXIONS = tuple(
    np.array([i for i, d in enumerate(LEAP_DOFS) if d.finger == f and "flexion" in d.joint])
    for f in FINGERS
)


@dataclass(frozen=True)
class SupervisorConfig:
    """Thresholds and timing of :class:`HandTrackingSupervisor` (002 §II-D).

    Attributes:
        period: [s] tracking frame period (002 §III-A dt = 20 ms).
        thumbs_up_hold: [s] how long a thumbs-up must be held to start.
        min_confidence: [-] tracked-hand confidence below which a frame is a dropout.
        second_hand_confidence: [-] confidence from which a second hand stops the system.
        thumbs_up_finger_curl, thumbs_up_thumb_curl: [-] thumbs-up: finger curls >= the first,
            thumb curl <= the second.
        fist_finger_curl, fist_thumb_curl: [-] fist: finger curls >= the first, thumb curl >=
            the second.
        fist_release_curl: [-] FIST is left when the smallest finger curl is below this.
        release_curl: [-] RELEASE ends (-> TRACKING) when every digit's curl is below this ...
        release_hold: [s] ... for this long.
    """

    period: float = quantity(
        0.02, unit="s", low=1e-4, high=1.0, source="002 §III-A: update rate dt = 20 ms"
    )
    thumbs_up_hold: float = quantity(
        0.5,
        unit="s",
        low=0.0,
        high=60.0,
        source="ASSUMPTION: 0.5 s hold (002 §II-D gives no time)",
    )
    min_confidence: float = quantity(
        0.5,
        unit="",
        low=0.0,
        high=1.0,
        source="ASSUMPTION: Leap hand confidence 0..1, frames below 0.5 treated as dropouts",
    )
    second_hand_confidence: float = quantity(
        0.0,
        unit="",
        low=0.0,
        high=1.0,
        source="002 §II-D: any second hand recognised stops (conservative)",
    )
    thumbs_up_finger_curl: float = quantity(
        0.6, unit="", low=0.0, high=1.0, source="ASSUMPTION: fingers >= 60 % curled"
    )
    thumbs_up_thumb_curl: float = quantity(
        0.25, unit="", low=0.0, high=1.0, source="ASSUMPTION: thumb <= 25 % curled (extended)"
    )
    fist_finger_curl: float = quantity(
        0.75,
        unit="",
        low=0.0,
        high=1.0,
        source="ASSUMPTION: 002 §II-D 'fully curled' read as >= 75 % of the flexion range",
    )
    fist_thumb_curl: float = quantity(
        0.4, unit="", low=0.0, high=1.0, source="ASSUMPTION: thumb >= 40 % curled over fingers"
    )
    fist_release_curl: float = quantity(
        0.65, unit="", low=0.0, high=1.0, source="ASSUMPTION: 0.1 hysteresis below the fist"
    )
    release_curl: float = quantity(
        0.2,
        unit="",
        low=0.0,
        high=1.0,
        source="ASSUMPTION: 'release your hand' (002 §II-D) read as every digit <= 20 % curled",
    )
    release_hold: float = quantity(
        0.3,
        unit="s",
        low=0.0,
        high=10.0,
        source="ASSUMPTION: 0.3 s, longer than the Kalman filter's settling (|pole| 0.64 per "
        "20 ms frame: 1e-4 of a step left after 0.3 s)",
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _fist_hysteresis(self) -> str | None:
        if self.fist_release_curl > self.fist_finger_curl:
            return (
                f"fist_release_curl = {self.fist_release_curl!r} must not exceed "
                f"fist_finger_curl = {self.fist_finger_curl!r} (hysteresis)."
            )
        return None

    @relation
    def _gestures_differ(self) -> str | None:
        if self.thumbs_up_thumb_curl >= self.fist_thumb_curl:
            return (
                f"thumbs_up_thumb_curl = {self.thumbs_up_thumb_curl!r} must be below "
                f"fist_thumb_curl = {self.fist_thumb_curl!r} (the gestures must differ)."
            )
        return None


def _angles(leap_angles: ArrayLike) -> np.ndarray:
    a = np.asarray(leap_angles, dtype=float)
    if a.shape != (_N,):
        raise ValueError(f"leap_angles must be {_N} angles [rad] (L-1..L-20), got {a.shape}.")
    return a


def normalised_flexion(leap_angles: ArrayLike) -> np.ndarray:
    """(20) angle / upper limit of each LEAP_DOFS range, clipped to [0, 1]; NaN stays NaN."""
    a = _angles(leap_angles)
    with np.errstate(invalid="ignore"):
        return np.clip(a / _UPPER, 0.0, 1.0)


def digit_curls(leap_angles: ArrayLike) -> np.ndarray:
    """(5) mean normalised flexion of each digit's flexion DOFs (thumb, index ... little)."""
    f = normalised_flexion(leap_angles)
    return np.array([f[idx].mean() for idx in _DIGIT_FLEXIONS])


def is_thumbs_up(leap_angles: ArrayLike, config: SupervisorConfig | None = None) -> bool:
    """Fingers curled, thumb extended (thresholds of ``config``); False if any angle is NaN."""
    c = SupervisorConfig() if config is None else config
    curls = digit_curls(leap_angles)
    if not np.all(np.isfinite(curls)):
        return False
    return bool(np.all(curls[1:] >= c.thumbs_up_finger_curl) and curls[0] <= c.thumbs_up_thumb_curl)


def is_fist(
    leap_angles: ArrayLike, config: SupervisorConfig | None = None, releasing: bool = False
) -> bool:
    """Fingers and thumb curled (thresholds of ``config``); False if any angle is NaN. With
    ``releasing=True`` (already in FIST) the finger threshold is ``fist_release_curl``."""
    c = SupervisorConfig() if config is None else config
    curls = digit_curls(leap_angles)
    if not np.all(np.isfinite(curls)):
        return False
    finger = c.fist_release_curl if releasing else c.fist_finger_curl
    return bool(np.all(curls[1:] >= finger) and curls[0] >= c.fist_thumb_curl)


@dataclass(frozen=True)
class SupervisorState:
    """mode, time at which the current thumbs-up began (NaN if none), held angles (20)."""

    mode: int
    thumbs_up_since: float
    angles: np.ndarray


def initial_state() -> SupervisorState:
    return SupervisorState(WAITING, math.nan, np.zeros(_N))


def supervisor_step(
    state: SupervisorState,
    time: float,
    hand_count: float,
    confidence: ArrayLike,
    leap_angles: ArrayLike,
    config: SupervisorConfig,
) -> SupervisorState:
    """One tracking frame of the mode logic (module docstring; urdf/bcl13/README.md,
    "Supervisor")."""
    conf = np.asarray(confidence, dtype=float).reshape(-1)
    if conf.shape != (2,):
        raise ValueError(f"confidence must be 2 values (first, second hand), got {conf!r}.")
    a = _angles(leap_angles)
    count = round(float(hand_count)) if math.isfinite(float(hand_count)) else 0
    c0 = conf[0] if math.isfinite(conf[0]) else 0.0
    c1 = conf[1] if math.isfinite(conf[1]) else 0.0
    second = count >= 2 and c1 >= config.second_hand_confidence
    valid = count == 1 and c0 >= config.min_confidence and bool(np.all(np.isfinite(a)))
    angles = a.copy() if valid else state.angles
    mode, since = state.mode, state.thumbs_up_since
    if second:
        return SupervisorState(STOPPED, math.nan, angles)
    if mode in (WAITING, STOPPED):
        if valid and is_thumbs_up(a, config):
            since = time if math.isnan(since) else since
            if time - since >= config.thumbs_up_hold - 1e-9:
                mode, since = RELEASE, math.nan
        else:
            since = math.nan
    elif mode == RELEASE:
        if valid and float(np.max(digit_curls(a))) < config.release_curl:
            since = time if math.isnan(since) else since  # open since (reuses the field)
            if time - since >= config.release_hold - 1e-9:
                mode, since = TRACKING, math.nan
        else:
            since = math.nan
    elif mode == TRACKING:
        if valid and is_fist(a, config):
            mode = FIST
    elif mode == FIST and valid and not is_fist(a, config, releasing=True):
        mode = TRACKING
    return SupervisorState(mode, since, angles)


def supervise(
    time: ArrayLike,
    hand_count: ArrayLike,
    confidence: ArrayLike,
    angles: ArrayLike,
    config: SupervisorConfig | None = None,
) -> np.ndarray:
    """Offline supervisor: the mode after each frame.

    Args:
        time: (K) [s] frame times, increasing.
        hand_count: (K) hands reported per frame.
        confidence: (K, 2) confidence of the first and second hand.
        angles: (K, 20) [rad] Leap angles (NaN where untracked).
        config: SupervisorConfig.

    Returns:
        (K) int modes.
    """
    c = SupervisorConfig() if config is None else config
    t = np.asarray(time, dtype=float).reshape(-1)
    hc = np.asarray(hand_count, dtype=float).reshape(-1)
    conf = np.asarray(confidence, dtype=float).reshape(-1, 2)
    ang = np.asarray(angles, dtype=float).reshape(-1, _N)
    if not (len(t) == len(hc) == len(conf) == len(ang)):
        raise ValueError("time, hand_count, confidence and angles must have the same length K.")
    if np.any(np.diff(t) <= 0.0):
        raise ValueError("time must be strictly increasing.")
    s = initial_state()
    modes = np.empty(len(t), dtype=int)
    for k in range(len(t)):
        s = supervisor_step(s, t[k], hc[k], conf[k], ang[k], c)
        modes[k] = s.mode
    return modes


class HandTrackingSupervisor(LeafSystem):
    """002 §II-D start (thumbs-up), fist and stop (second hand) logic at the tracking rate.

    .. pydrake_system::
        name: HandTrackingSupervisor
        input_ports:
        - hand_count
        - confidence
        - leap_angles
        output_ports:
        - mode
        - leap_angles

    Inputs: ``hand_count`` (1) number of hands the Leap reports; ``confidence`` (2) confidence
    in [0, 1] of the first (tracked) and the second hand; ``leap_angles`` (20) [rad] L-1..L-20
    (LEAP_DOFS order), NaN when untracked.

    Outputs (held between frames): ``mode`` (1) WAITING 0, TRACKING 1, FIST 2, STOPPED 3,
    RELEASE 4; ``leap_angles`` (20) [rad] the angles of the last valid frame (zeros before the
    first), held through dropouts. A downstream map drives the joints from the angles only in
    TRACKING, at the pressure limit in FIST and at zero pressure otherwise.

    Args:
        config: SupervisorConfig (period, hold time, thresholds).
    """

    def __init__(self, config: SupervisorConfig | None = None) -> None:
        super().__init__()
        config = SupervisorConfig() if config is None else config
        if not isinstance(config, SupervisorConfig):
            raise ValueError(f"config = {config!r} must be a SupervisorConfig.")
        self._config = config
        self._count_port = self.DeclareVectorInputPort("hand_count", 1)
        self._confidence_port = self.DeclareVectorInputPort("confidence", 2)
        self._angles_in_port = self.DeclareVectorInputPort("leap_angles", _N)
        # state: [mode, thumbs_up_active, thumbs_up_since] and the held angles
        self._mode_index = self.DeclareDiscreteState(np.array([float(WAITING), 0.0, 0.0]))
        self._angles_index = self.DeclareDiscreteState(np.zeros(_N))
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=config.period, offset_sec=0.0, update=self._update
        )
        self._mode_port = self.DeclareVectorOutputPort(
            "mode", 1, self._calc_mode, prerequisites_of_calc={self.xd_ticket()}
        )
        self._angles_out_port = self.DeclareStateOutputPort("leap_angles", self._angles_index)

    @property
    def config(self) -> SupervisorConfig:
        return self._config

    def get_hand_count_input_port(self) -> InputPort:
        return self._count_port

    def get_confidence_input_port(self) -> InputPort:
        return self._confidence_port

    def get_leap_angles_input_port(self) -> InputPort:
        return self._angles_in_port

    def get_mode_output_port(self) -> OutputPort:
        return self._mode_port

    def get_leap_angles_output_port(self) -> OutputPort:
        return self._angles_out_port

    def mode(self, context: Context) -> int:
        return int(context.get_discrete_state(self._mode_index).value()[0])

    def _state(self, context: Context) -> SupervisorState:
        x = context.get_discrete_state(self._mode_index).value()
        since = float(x[2]) if x[1] > 0.5 else math.nan
        angles = context.get_discrete_state(self._angles_index).value().copy()
        return SupervisorState(int(x[0]), since, angles)

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        s = supervisor_step(
            self._state(context),
            context.get_time(),
            float(self._count_port.Eval(context)[0]),
            self._confidence_port.Eval(context),
            self._angles_in_port.Eval(context),
            self._config,
        )
        active = not math.isnan(s.thumbs_up_since)
        x = [float(s.mode), 1.0 if active else 0.0, s.thumbs_up_since if active else 0.0]
        discrete_state.get_mutable_vector(self._mode_index).SetFromVector(x)
        discrete_state.get_mutable_vector(self._angles_index).SetFromVector(s.angles)

    def _calc_mode(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector([float(self.mode(context))])
