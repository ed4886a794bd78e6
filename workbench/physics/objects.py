"""Test objects: simple, documented stand-ins for the papers' household objects.

An object is a primitive (sphere, cylinder, box, triangular prism or ellipsoid) with a mass, a
friction coefficient, an optional compliance (a soft object in series with the gripper) and an
optional crush force (fragile objects). Sizes are SI; each stand-in says where its numbers come
from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from workbench.core.quantity import REQUIRED, choice, quantity, relation, validate, vector

SHAPES = ("sphere", "cylinder", "box", "prism", "ellipsoid")
#: Number of dimensions in ``ObjectSpec.size`` per shape (see ObjectSpec).
DIMENSIONS = {"sphere": 1, "cylinder": 2, "box": 3, "prism": 2, "ellipsoid": 3}


@dataclass(frozen=True)
class ObjectSpec:
    """A rigid or compliant test object (body frame O at the centroid, z up).

    Attributes:
        name: identifier (snake_case).
        shape: "sphere" (size = (diameter,)), "cylinder" (diameter, height), "box" (x, y, z
            edge lengths), "prism" (triangle side, height; an equilateral prism, axis z) or
            "ellipsoid" (x, y, z diameters).
        size: [m] dimensions as above.
        mass: [kg].
        friction: [-] Coulomb coefficient against the gripper (static = dynamic).
        stiffness: [N/m] contact stiffness of the object surface (point contact); None for the
            workbench default of a rigid object.
        crush_force: [N] peak total contact force above which the object is damaged; None if
            it cannot be damaged.
        source: where the numbers come from (paper section, or ASSUMPTION: why).
    """

    __validate_label__ = "name"

    name: str
    shape: str = choice(REQUIRED, SHAPES, source="the shapes the scenes can build")
    size: tuple[float, ...] = vector(
        REQUIRED, unit="m", low=0.0, high=1.0, low_open=True, source="each object's source field"
    )
    mass: float = quantity(
        REQUIRED, unit="kg", low=0.0, high=50.0, low_open=True, source="each object's source field"
    )
    friction: float = quantity(
        0.5, unit="-", low=0.0, high=3.0, source="ASSUMPTION: default when an object gives none"
    )
    stiffness: float | None = quantity(
        None,
        unit="N/m",
        low=0.0,
        low_open=True,
        optional=True,
        source="None: the workbench default of a rigid object",
    )
    crush_force: float | None = quantity(
        None,
        unit="N",
        low=0.0,
        low_open=True,
        optional=True,
        source="None: the object cannot be damaged",
    )
    source: str = "ASSUMPTION"

    @relation
    def _size_matches_shape(self) -> str | None:
        expected = DIMENSIONS[self.shape]
        if len(self.size) != expected:
            return (
                f"a {self.shape} needs {expected} dimension(s) in (0, 1] m, got size = "
                f"{self.size!r}."
            )
        return None

    def __post_init__(self) -> None:
        validate(self)

    @property
    def grasp_width(self) -> float:
        """[m] the width a top-down radial grasp closes on (diameter, or the smaller side)."""
        if self.shape in ("sphere", "cylinder"):
            return self.size[0]
        if self.shape in ("box", "ellipsoid"):
            return min(self.size[0], self.size[1])
        return self.size[0] * math.sqrt(3) / 2  # prism: height of the triangle

    @property
    def height(self) -> float:
        """[m] vertical extent."""
        if self.shape == "sphere":
            return self.size[0]
        return self.size[-1]
