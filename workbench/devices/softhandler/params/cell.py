"""SoftHandler grid-benchmark cell parameters: spheres, stand, plate, trial timing (001 §IV-A).

Source: ``001_43a195cea5624a3a.txt`` §IV-A. Stated: six spheres (small, medium, big x light,
heavy) on a pinned stand that positions but does not hold them, a 9 x 9 grid of 10 mm pitch on a
plate under the robot, fingers aligned with the grid lines; the robot starts lifted with the
gripper pre-closed, descends by a minimum-jerk joint trajectory 0.7854 -> -0.2443 rad in 1.5 s
until the fingertips nearly touch the plate, the gripper closes, the robot lifts back. The paper
gives the sphere and stand dimensions only in Fig. 6(b, c), which is not in the text; the issue
fixes the extremes: 40 mm / 20 g (small light) and 80 mm / 1200 g (big heavy).

Choice of the spheres between (ASSUMPTION): medium = 60 mm; one density per weight class, set by
the two given spheres: light 20 g / (pi/6 0.04^3 m^3) = 597 kg/m^3 (wood), heavy 1200 g /
(pi/6 0.08^3 m^3) = 4476 kg/m^3 (a sand- or shot-filled shell). Masses: small 20 / 150 g, medium
67 / 506 g, big 160 / 1200 g (light / heavy).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from workbench.core.quantity import REQUIRED, count, quantity, validate

__all__ = [
    "SIZES",
    "SPHERES",
    "WEIGHTS",
    "GridCell",
    "SphereSpec",
    "TrialTiming",
    "sphere",
]

#: sphere diameters [m] by size class (small and big from the issue / 001 §IV-A; medium ASSUMED).
SIZES: dict[str, float] = {"small": 0.040, "medium": 0.060, "big": 0.080}
#: densities [kg/m^3] by weight class, fixed by small-light 20 g and big-heavy 1200 g.
WEIGHTS: dict[str, float] = {
    "light": 0.020 / (math.pi / 6 * 0.040**3),
    "heavy": 1.200 / (math.pi / 6 * 0.080**3),
}


@dataclass(frozen=True)
class SphereSpec:
    """One benchmark sphere (SI units).

    Attributes:
        name: "<size>-<weight>", e.g. "big-heavy".
        diameter: [m]. mass: [kg].
    """

    __validate_label__ = "name"

    name: str
    diameter: float = quantity(
        REQUIRED, unit="m", low=0.0, high=1.0, low_open=True, source="001 §IV-A, the six spheres"
    )
    mass: float = quantity(
        REQUIRED, unit="kg", low=0.0, high=50.0, low_open=True, source="001 §IV-A, the six spheres"
    )

    def __post_init__(self) -> None:
        validate(self)

    @property
    def radius(self) -> float:
        """[m]."""
        return 0.5 * self.diameter

    @property
    def size(self) -> str:
        return self.name.split("-")[0]

    @property
    def weight(self) -> str:
        return self.name.split("-")[1]


def _make(size: str, weight: str) -> SphereSpec:
    d = SIZES[size]
    return SphereSpec(f"{size}-{weight}", d, WEIGHTS[weight] * math.pi / 6 * d**3)


#: the six spheres of 001 §IV-A, small to big, light before heavy.
SPHERES: dict[str, SphereSpec] = {
    s.name: s for s in (_make(size, weight) for size in SIZES for weight in WEIGHTS)
}


def sphere(name: str) -> SphereSpec:
    """The sphere called ``name``; ValueError listing the six names otherwise."""
    if name not in SPHERES:
        raise ValueError(f"unknown sphere {name!r}; expected one of {sorted(SPHERES)}.")
    return SPHERES[name]


@dataclass(frozen=True)
class GridCell:
    """Plate, stand and contact of the benchmark cell (SI units, world frame W, z up)."""

    grid_pitch: float = quantity(
        0.010, unit="m", low=0.0, high=0.05, low_open=True, source="001 §IV-A.1 (10 mm)"
    )
    grid_nodes: int = count(9, low=1, high=21, source="001 §IV-A.1 (9 x 9 grid)")
    fingertip_clearance: float = quantity(
        4e-3,
        unit="m",
        low=0.0,
        high=0.05,
        source="ASSUMPTION: 'until the fingertips are nearly touching the plate', 001 §IV-A.3; "
        "the plate top is placed this far below the pre-closed fingertips at the grasp pose",
    )
    plate_size: float = quantity(
        0.40, unit="m", low=0.1, high=1.0, source="ASSUMPTION: plate under the workspace"
    )
    plate_thickness: float = quantity(
        0.01, unit="m", low=0.0, high=0.1, low_open=True, source="ASSUMPTION"
    )
    stand_radius: float = quantity(
        8e-3,
        unit="m",
        low=0.0,
        high=0.02,
        low_open=True,
        source="ASSUMPTION: a pin seat (001 Fig. 6b not in the text); the sphere rests on its "
        "flat top and rolls off under a push (positions, does not hold)",
    )
    stand_height: float = quantity(
        6e-3, unit="m", low=0.0, high=0.05, low_open=True, source="ASSUMPTION (low pin seat)"
    )
    sphere_friction: float = quantity(
        0.6, unit="", low=0.0, high=2.0, source="ASSUMPTION: painted sphere on plastic/rubber"
    )
    plate_friction: float = quantity(
        0.4, unit="", low=0.0, high=2.0, source="ASSUMPTION: sphere on the plate and stand"
    )
    contact_stiffness: float = quantity(
        2e4, unit="N/m", low=0.0, low_open=True, source="ASSUMPTION: point contact, hard objects"
    )
    contact_dissipation: float = quantity(
        10.0, unit="s/m", low=0.0, source="ASSUMPTION: Hunt-Crossley"
    )

    def __post_init__(self) -> None:
        validate(self)

    @property
    def max_offset(self) -> float:
        """[m] largest node offset per axis (0.04 m for 9 nodes at 10 mm)."""
        return 0.5 * (self.grid_nodes - 1) * self.grid_pitch


@dataclass(frozen=True)
class TrialTiming:
    """Phases of one grasp trial (001 §IV-A.3), seconds from the start (lifted, at rest)."""

    settle: float = quantity(
        0.1,
        unit="s",
        low=0.02,
        high=10.0,
        source="ASSUMPTION: at rest, lifted, before the descent; the F/T sensor is zeroed at its "
        "end (the gripper hanging still)",
    )
    descent: float = quantity(1.5, unit="s", low=0.1, high=10.0, source="001 §IV-A.3 (1.5 s)")
    closing: float = quantity(
        1.0,
        unit="s",
        low=0.1,
        high=10.0,
        source="ASSUMPTION: the gripper's closing ramp (0.87 s at 0.8 x the motor's no-load "
        "speed) plus settling, held at the grasp pose",
    )
    lift: float = quantity(1.5, unit="s", low=0.1, high=10.0, source="001 §IV-A.3 (1.5 s back)")
    hold: float = quantity(
        0.3,
        unit="s",
        low=0.0,
        high=10.0,
        source="ASSUMPTION: held at the top before success is judged",
    )
    lift_threshold: float = quantity(
        0.05,
        unit="m",
        low=0.0,
        high=0.3,
        low_open=True,
        source="ASSUMPTION: success = sphere centre at least this far above its resting height "
        "at the end (the lift raises the gripper by ~0.28 m)",
    )

    def __post_init__(self) -> None:
        validate(self)

    @property
    def total(self) -> float:
        """[s] trial duration."""
        return self.settle + self.descent + self.closing + self.lift + self.hold

    @property
    def bottom(self) -> float:
        """[s] end of the descent (the gripper starts closing)."""
        return self.settle + self.descent

    @property
    def lift_start(self) -> float:
        """[s] end of the contact and grasp phase (001 §IV-A.4), start of the lift."""
        return self.settle + self.descent + self.closing
