"""What a BCL-13 grasp test does, apart from the hand: the object handed over and let go.

:class:`BCL13Handover` is the rig side of a grasp scene (``build_bcl13_diagram(stream, config,
handover)``, 002 Fig. 10b: "a mango was sent to the grasping region"): which object the operator
brings in front of the palm, where it is held, when it is brought in and when it is let go. The
operator's hand is a compliant spring carrying the object's weight
(:class:`~workbench.devices.bcl13.systems.handover_spring.HandoverSpring`). The hand itself
(joints, pneumatics, filter) is ``BCL13Config``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from workbench.core.quantity import part, quantity, relation, validate, vector
from workbench.devices.bcl13.params.objects import MANGO
from workbench.physics.objects import ObjectSpec

__all__ = ["PALM_GAP", "BCL13Handover"]

#: [m] gap between the palm's front face and the object (ASSUMPTION: hand placed by the user).
PALM_GAP = 0.002


@dataclass(frozen=True)
class BCL13Handover:
    """The object handed to the hand in the grasp scene (SI units; validated on construction).

    Attributes:
        grasp_object: the object, held in front of the palm by the operator's hand until
            ``release_time`` (any shape but a prism).
        release_time: [s] when the operator lets the object go (None: never).
        approach_times: [s] (t0, t1): the operator brings the object in from
            ``workbench.devices.bcl13.diagram.APPROACH_OFFSET`` out along the palm normal
            between t0 and t1 <= release_time (None: it starts in place).
        object_along: [m] z_P of the object's centre (None: the power-grasp seat of
            ``workbench.devices.bcl13.diagram.grasp_object_pose``).
        object_gap: [m] between the palm's face and the object.
    """

    grasp_object: ObjectSpec = part(
        ObjectSpec, default=MANGO, source="002 Fig. 10b: 'a mango was sent to the grasping region'"
    )
    release_time: float | None = quantity(
        None,
        unit="s",
        low=0.0,
        optional=True,
        source="ASSUMPTION: None, the operator never lets go (the rig sets it)",
    )
    approach_times: tuple[float, float] | None = vector(
        None,
        unit="s",
        length=2,
        low=0.0,
        optional=True,
        source="ASSUMPTION: None, the object starts in place (the rig sets it)",
    )
    object_along: float | None = quantity(
        None,
        unit="m",
        optional=True,
        source="ASSUMPTION: None is the power-grasp seat (grasp_object_pose)",
    )
    object_gap: float = quantity(
        PALM_GAP,
        unit="m",
        low=0.0,
        source="ASSUMPTION: 2 mm, the hand placed close to the object by the user",
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _shape_is_supported(self) -> str | None:
        if self.grasp_object.shape == "prism":
            return (
                f"grasp_object {self.grasp_object.name!r}: a prism is not supported in the "
                "BCL-13 scene."
            )
        return None

    @relation
    def _approach_before_release(self) -> str | None:
        if self.approach_times is None:
            return None
        t0, t1 = self.approach_times
        release = math.inf if self.release_time is None else self.release_time
        if not t0 < t1 <= release:
            return (
                f"approach_times = {self.approach_times!r} s must satisfy t0 < t1 <= "
                f"release_time = {self.release_time!r} s."
            )
        return None
