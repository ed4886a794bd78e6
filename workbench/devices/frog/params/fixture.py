"""What a FROG test does, apart from the gripper: the grasp object, its fixture, the pull tester.

:class:`FrogFixture` is the rig side of a scene (``build_frog_diagram(config, fixture)``):
which object is grasped, where it is placed and how it is held ("weld": a fixed fixture,
"pull": the crosshead of a tension tester, 004 §III-A Fig. 6a, "free": a free body locked until
the rig releases it, 004 §III-C). :class:`PullTester` is the crosshead of the "pull" mount.
The device itself (cable, motor, flexures, grasp modes) is ``FrogConfig``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from workbench.core.quantity import choice, part, quantity, relation, validate, vector
from workbench.physics.objects import ObjectSpec

__all__ = [
    "GRASP_DIAMETER_RANGE",
    "MOUNTS",
    "OBJECT_STIFFNESS",
    "PULL_STIFFNESS",
    "SUPPORTED_SHAPES",
    "FrogFixture",
    "PullTester",
    "object_grasp_width",
]

#: [m] min and ideal max grasp diameter, 004 §II-A (38 mm, 130 mm; 110 mm practical).
GRASP_DIAMETER_RANGE = (38e-3, 130e-3)
OBJECT_STIFFNESS = 1.0e6  # [N/m] ASSUMPTION: a rigid test object (3D-printed/metal fixture)
#: How the grasp object is held: "weld" (fixed fixture), "pull" (vertical crosshead of a tension
#: tester, 004 §III-A Fig. 6a), "free" (a free body, locked until the rig releases it).
MOUNTS = ("weld", "pull", "free")
#: [N/m] crosshead PD stiffness: ASSUMPTION, a stiff load train (2.5 mm lag at the 250 N limit of
#: 004 §III-A); implicit under SAP, so it is stable at the 1 ms step whatever the object mass.
PULL_STIFFNESS = 1.0e5
SUPPORTED_SHAPES = ("sphere", "cylinder", "box", "prism")


def object_grasp_width(obj: ObjectSpec) -> float:
    """[m] the width FROG's range limits apply to: ``obj.grasp_width``, except for a prism, whose
    corners meet the fingers first: its circumscribed diameter 2 a / sqrt(3) (004 §III-A)."""
    if obj.shape == "prism":
        return 2 * obj.size[0] / math.sqrt(3)
    return obj.grasp_width


@dataclass(frozen=True)
class PullTester:
    """The crosshead of the "pull" mount: a prismatic joint along W +z through the object's
    placement, driven by a PD JointActuator following a ``CrossheadTrajectory``; its effort is
    the load-cell force (004 §III-A, Fig. 6a).

    Attributes:
        speed: [m/s] crosshead speed (1 mm/s, 004 §III-A).
        start: [s] time the crosshead starts moving (before it, it holds the object).
        stiffness: Kp [N/m] of the crosshead PD actuator (``PULL_STIFFNESS``).
        damping: Kd [N s/m]; None gives critical damping for the object mass, 2 sqrt(Kp m). At
            constant speed the damping term is zero.
    """

    speed: float = quantity(
        1e-3, unit="m/s", low=0.0, high=0.5, low_open=True, source="004 §III-A (1 mm/s)"
    )
    start: float = quantity(
        6.0,
        unit="s",
        low=0.0,
        source="ASSUMPTION: the 5 s closing of 004 §II-B + 1 s to settle before the pull",
    )
    stiffness: float = quantity(
        PULL_STIFFNESS,
        unit="N/m",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: a stiff load train (2.5 mm lag at the 250 N limit, 004 §III-A)",
    )
    damping: float | None = quantity(
        None,
        unit="N s/m",
        low=0.0,
        optional=True,
        source="ASSUMPTION: None is critical damping 2 sqrt(Kp m) for the object mass",
    )

    def __post_init__(self) -> None:
        validate(self)


@dataclass(frozen=True)
class FrogFixture:
    """The grasp object of a FROG scene and what holds it (SI units; validated on construction).

    Attributes:
        grasp_object: the object (sphere, cylinder, box or prism within FROG's grasp range).
        position: [m] p_WO of the object's centroid; None places it centrally at the distal-pad
            height (``workbench.devices.frog.diagram.central_object_position``).
        rpy: [rad] roll-pitch-yaw of the object in W.
        object_stiffness: [N/m] point-contact stiffness of the object if its ObjectSpec gives
            none.
        mount: how the object is held (``MOUNTS``): "weld" (a fixture, like the holding-force
            tests of 004 §III-A), "pull" (the crosshead of ``pull``) or "free" (a quaternion
            floating joint; the rig locks it during the grasp and unlocks it to let gravity act).
        pull: the pull tester of the "pull" mount (unused by the others).
    """

    grasp_object: ObjectSpec | None = part(
        ObjectSpec, optional=True, source="the object under test, 004 §III-A-C"
    )
    position: tuple[float, float, float] | None = vector(
        None,
        unit="m",
        length=3,
        optional=True,
        source="ASSUMPTION: None is on the palm axis at the distal-pad height, 004 §II-E",
    )
    rpy: tuple[float, float, float] = vector(
        (0.0, 0.0, 0.0), unit="rad", length=3, source="ASSUMPTION: upright, unrotated"
    )
    object_stiffness: float = quantity(
        OBJECT_STIFFNESS,
        unit="N/m",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: a rigid test object (3D-printed/metal fixture)",
    )
    mount: str = choice(
        "weld", MOUNTS, source="004 §III-A (fixture, Instron crosshead), §III-C (lifted, free)"
    )
    pull: PullTester = part(PullTester)

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _has_object(self) -> str | None:
        if self.grasp_object is None:
            return (
                f"mount = {self.mount!r} needs a grasp_object (for a scene without an object "
                "pass fixture=None to build_frog_diagram)."
            )
        return None

    @relation
    def _shape_is_supported(self) -> str | None:
        obj = self.grasp_object
        if obj is None:
            return None
        if obj.shape not in SUPPORTED_SHAPES:
            return (
                f"grasp_object shape {obj.shape!r} is not supported; use one of "
                f"{', '.join(SUPPORTED_SHAPES)}."
            )
        if obj.shape == "prism" and self.mount == "weld":
            return (
                "grasp_object: a prism is not supported with the 'weld' mount (use "
                "mount='pull' or 'free')."
            )
        return None

    @relation
    def _width_in_grasp_range(self) -> str | None:
        obj = self.grasp_object
        if obj is None:
            return None
        low, high = GRASP_DIAMETER_RANGE
        width = object_grasp_width(obj)
        if not low <= width <= high:
            return (
                f"grasp_object {obj.name!r}: grasp width {width * 1e3:.1f} mm is outside FROG's "
                f"grasp range [{low * 1e3:.0f}, {high * 1e3:.0f}] mm (004 §II-A; 110 mm is the "
                "practical maximum)."
            )
        return None
