"""Seating an object in the fabric hand before a trial: the overlap query and the finger search.

The grasp-and-lift rig (:mod:`.grasp_lift`) and the hand pull rig (:mod:`.hand_pull`) start
every trial the same way: with every joint straight they move the object (or the cylinder's
fixture) to the first of their candidate places that clears the hand (:func:`first_clear`), then
start each digit at the largest uniform curl <= its rest curl theta_0 that overlaps nothing
(:func:`seat_fingers`, bisection), so the 0 kPa curl preloads the object without an initial
overlap (``urdf/ffa_hand/README.md``, "Seating").
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import TypeVar

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Joint, ModelInstanceIndex

from workbench.devices.ffa_hand.model import joint_names
from workbench.devices.ffa_hand.params.actuator import segment_count
from workbench.devices.ffa_hand.params.hand import DIGITS, FFAHandParams

__all__ = ["first_clear", "overlapping", "seat_fingers", "straighten"]

Move = TypeVar("Move")


def overlapping(
    plant: MultibodyPlant,
    plant_context,
    bodies: set[int],
    others: set[int] | None = None,
    margin: float = 0.0,
) -> bool:
    """True if a collision geometry of ``bodies`` overlaps (or, with ``margin`` > 0 [m], comes
    within ``margin`` of) one of another body, of ``others`` if given."""
    query = plant.get_geometry_query_input_port().Eval(plant_context)
    inspector = query.inspector()
    if margin > 0:
        pairs = query.ComputeSignedDistancePairwiseClosestPoints(margin)
        hits = [(p.id_A, p.id_B) for p in pairs if p.distance < margin]
    else:
        hits = [(p.id_A, p.id_B) for p in query.ComputePointPairPenetration()]
    for id_a, id_b in hits:
        a = int(plant.GetBodyFromFrameId(inspector.GetFrameId(id_a)).index())
        b = int(plant.GetBodyFromFrameId(inspector.GetFrameId(id_b)).index())
        if (a in bodies) == (b in bodies):
            continue
        other = b if a in bodies else a
        if others is None or other in others:
            return True
    return False


def straighten(
    plant: MultibodyPlant, plant_context, params: FFAHandParams, instance: ModelInstanceIndex
) -> list[Joint]:
    """Set every joint of the hand ``instance`` to 0 (straight) and return them, finger-major."""
    joints = [plant.GetJointByName(j, instance) for j in joint_names(params)]
    for j in joints:
        j.set_angle(plant_context, 0.0)
    return joints


def first_clear(
    moves: Iterable[Move], place: Callable[[Move], None], clear: Callable[[], bool]
) -> Move | None:
    """The first of ``moves`` after whose ``place`` the object is ``clear``; None if none is."""
    for move in moves:
        place(move)
        if clear():
            return move
    return None


def seat_fingers(
    plant: MultibodyPlant,
    plant_context,
    joints: Sequence[Joint],
    params: FFAHandParams,
    iterations: int = 12,
    seated: str | None = None,
) -> np.ndarray:
    """Thumb to little, each digit at the largest uniform curl <= theta_0 that overlaps nothing
    (neither the object nor a digit already seated; those not yet seated are straight), by
    ``iterations`` bisection steps. With ``seated`` (the object's name for the message) a digit
    whose straight pose already overlaps raises RuntimeError; without it, it seats at 0.

    Returns (5) [rad/segment] the start curls, thumb .. little (left set in ``plant_context``).
    """
    theta0 = params.ffa.calibration().rest_angle
    start = 0
    seats = np.zeros(len(DIGITS))
    for f, (digit, key) in enumerate(DIGITS):
        n = segment_count(params.ffa, key)
        finger = joints[start : start + n]
        start += n
        bodies = {int(j.child_body().index()) for j in finger}

        def set_all(q: float, finger=finger) -> None:
            for j in finger:
                j.set_angle(plant_context, q)

        set_all(theta0)
        if not overlapping(plant, plant_context, bodies):
            seats[f] = theta0
            continue
        if seated is not None:
            set_all(0.0)
            if overlapping(plant, plant_context, bodies):
                raise RuntimeError(
                    f"{digit}: the straight finger overlaps the object, the table or another "
                    f"finger after the object's move; {seated} has no seat."
                )
        lo, hi = 0.0, theta0
        for _ in range(iterations):
            mid = 0.5 * (lo + hi)
            set_all(mid)
            if overlapping(plant, plant_context, bodies):
                hi = mid
            else:
                lo = mid
        set_all(lo)
        seats[f] = lo
    return seats
