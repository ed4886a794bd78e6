"""BCL-13 grasps of 002 §III-B (Fig. 10, Fig. 11): an object handed to the hand, grasped by a
gesture, then held by the hand alone.

Protocol (ASSUMPTION: the paper shows the grasps, not a protocol): the object is handed over
in the grasp region in front of the palm (grasp scene of :mod:`workbench.devices.bcl13.diagram`: a
compliant spring stands in for the operator's hand); the operator's synthetic tracked hand shows the
thumbs-up (start), opens (release, tracking starts), then makes the grasp gesture ("fist": the
robust grasp of heavy objects, maximum pressure in every joint; "mango": the whole-hand wrap)
and keeps it. ``CLOSE_TIME`` after the gesture starts the object is let go; the run goes on for
``hold`` seconds more.

Held (decided here): at the end the object's centre is within ``SLIP_LIMIT`` of where it was
let go (a dropped object falls away without bound).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from pydrake.multibody.tree import UniformGravityFieldElement

from workbench.core.arrays import readonly
from workbench.devices.bcl13.diagram import (
    HANDOVER_STIFFNESS,
    PALM_GAP,
    R_WP_GRASP,
    BCL13Config,
    BCL13Handover,
    grasp_object_pose,
)
from workbench.devices.bcl13.rigs.leap_synthetic import synthesize
from workbench.devices.bcl13.rigs.teleop import TeleopLog, run_teleoperation
from workbench.physics.objects import ObjectSpec

__all__ = [
    "CLOSE_TIME",
    "GRASP_GESTURES",
    "SLIP_LIMIT",
    "GraspResult",
    "max_payload",
    "run_grasp",
]

#: Gestures that grasp: "fist" (002 §II-D: maximum pressure) and "mango" (whole-hand wrap).
GRASP_GESTURES = ("fist", "mango")
#: [s] from the start of the grasp gesture to the hand-over release.
CLOSE_TIME = 2.0
#: [m] the object may move this much after release and still count as held (ASSUMPTION).
SLIP_LIMIT = 0.01
#: (gesture, duration [s]) before the grasp gesture: open, thumbs-up (start), open (release),
#: pre-shape (thumb out in opposition) while the object is brought in (APPROACH).
_LEAD_IN = (("open", 0.5), ("thumbs_up", 1.5), ("open", 0.8), ("preshape", 2.0))
#: [s] the object travels in during this window of the pre-shape segment (from its start).
APPROACH = (1.1, 1.8)


@dataclass(frozen=True)
class GraspResult:
    """One grasp-and-hold run.

    Attributes:
        object: the ObjectSpec; gesture: "fist" or "mango".
        held: the object stayed within SLIP_LIMIT of where it was let go.
        slip: [m] distance of its centre at the end from where it was let go.
        sink: [m] how far it sank (> 0 down) in that time.
        release_time: [s] when it was let go.
        weight: [N] the object's weight (mass times the plant's gravity).
        hand_force_palm: [N] net force of the hand on the object just before release, in the palm
            frame P (x palm normal, y thumb side, z toward the fingers): the operator's spring
            balances it, so it is HANDOVER_STIFFNESS times the object's displacement from the
            hand-over pose (at rest: damping and the carried weight cancel out). A grasp that
            holds needs it near zero: what it does not balance pushes the object out when let go.
        log: the run's TeleopLog.
    """

    object: ObjectSpec
    gesture: str
    held: bool
    slip: float
    sink: float
    release_time: float
    weight: float
    hand_force_palm: np.ndarray
    log: TeleopLog


def run_grasp(
    obj: ObjectSpec,
    gesture: str = "fist",
    *,
    seed: int = 0,
    hold: float = 1.5,
    config: BCL13Config | None = None,
    along: float | None = None,
    gap: float = PALM_GAP,
) -> GraspResult:
    """Grasp ``obj`` with ``gesture`` and hold it for ``hold`` [s] after it is let go; the
    object is handed over ``gap`` [m] from the palm, its centre ``along`` [m] from the wrist
    (None: the power-grasp seat, :func:`~workbench.devices.bcl13.diagram.grasp_object_pose`)."""
    if gesture not in GRASP_GESTURES:
        raise ValueError(f"gesture = {gesture!r} is not one of {GRASP_GESTURES}.")
    if not (math.isfinite(hold) and hold > 0):
        raise ValueError(f"hold = {hold!r} s must be finite and > 0.")
    lead = sum(d for _, d in _LEAD_IN)
    release = lead + CLOSE_TIME
    recording = synthesize((*_LEAD_IN, (gesture, CLOSE_TIME + hold)), seed=seed).recording
    cfg = BCL13Config() if config is None else config
    pre = sum(d for _, d in _LEAD_IN[:-1])  # start of the pre-shape
    handover = BCL13Handover(
        grasp_object=obj,
        release_time=release,
        approach_times=(pre + APPROACH[0], pre + APPROACH[1]),
        object_along=along,
        object_gap=gap,
    )
    log = run_teleoperation(recording, cfg, handover=handover)
    assert log.object_position is not None
    p = log.object_position
    p_release = np.array([np.interp(release, log.time, p[:, k]) for k in range(3)])
    slip = float(np.linalg.norm(p[-1] - p_release))
    before = np.array([np.interp(release - 0.02, log.time, p[:, k]) for k in range(3)])
    p_handover = grasp_object_pose(
        obj, cfg.params, along=handover.object_along, gap=handover.object_gap
    ).translation()
    force_W = HANDOVER_STIFFNESS * (before - p_handover)
    force_P = R_WP_GRASP.inverse().multiply(force_W)
    return GraspResult(
        object=obj,
        gesture=gesture,
        held=bool(slip < SLIP_LIMIT),
        slip=slip,
        sink=float(p_release[2] - p[-1, 2]),
        release_time=release,
        weight=obj.mass * UniformGravityFieldElement.kDefaultStrength,
        hand_force_palm=readonly(np.asarray(force_P)),
        log=log,
    )


def max_payload(
    obj: ObjectSpec,
    gesture: str = "fist",
    *,
    low: float = 0.1,
    high: float = 3.0,
    resolution: float = 0.05,
    seed: int = 0,
    on_trial: Callable[[float, GraspResult], None] | None = None,
) -> tuple[float, list[tuple[float, bool]]]:
    """[kg] the heaviest version of ``obj`` (same shape and friction) the hand holds, by
    bisection of its mass in [low, high] to ``resolution`` [kg]; returns (mass, trials), mass 0
    if it does not hold even ``low``.

    Raises:
        ValueError: bad bounds.
    """
    if not (0 < low < high and resolution > 0):
        raise ValueError(
            f"need 0 < low < high and resolution > 0; got {low}, {high}, {resolution} kg."
        )
    trials: list[tuple[float, bool]] = []

    def holds(mass: float) -> bool:
        result = run_grasp(dataclasses.replace(obj, mass=mass), gesture, seed=seed)
        trials.append((mass, result.held))
        if on_trial is not None:
            on_trial(mass, result)
        return result.held

    if not holds(low):
        return 0.0, trials
    if holds(high):
        return high, trials
    while high - low > resolution:
        mid = 0.5 * (low + high)
        low, high = (mid, high) if holds(mid) else (low, mid)
    return low, trials
