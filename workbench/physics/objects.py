"""Test objects: simple, documented stand-ins for the papers' household objects.

An object is a primitive (sphere, cylinder, box, triangular prism or ellipsoid) with a mass, a
friction coefficient, an optional compliance (a soft object in series with the gripper) and an
optional crush force (fragile objects). Sizes are SI; each stand-in says where its numbers come
from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

SHAPES = ("sphere", "cylinder", "box", "prism", "ellipsoid")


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

    name: str
    shape: str
    size: tuple[float, ...]
    mass: float
    friction: float = 0.5
    stiffness: float | None = None
    crush_force: float | None = None
    source: str = "ASSUMPTION"

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise ValueError(
                f"ObjectSpec {self.name!r}: shape {self.shape!r} is not one of {SHAPES}."
            )
        expected = {"sphere": 1, "cylinder": 2, "box": 3, "prism": 2, "ellipsoid": 3}[self.shape]
        if len(self.size) != expected or not all(
            math.isfinite(s) and 0 < s <= 1.0 for s in self.size
        ):
            raise ValueError(
                f"ObjectSpec {self.name!r}: a {self.shape} needs {expected} dimension(s) in "
                f"(0, 1] m, got size = {self.size!r}."
            )
        if not (math.isfinite(self.mass) and 0 < self.mass <= 50.0):
            raise ValueError(
                f"ObjectSpec {self.name!r}: mass = {self.mass!r} kg is outside (0, 50] kg."
            )
        if not (math.isfinite(self.friction) and 0 <= self.friction <= 3.0):
            raise ValueError(
                f"ObjectSpec {self.name!r}: friction = {self.friction!r} is outside [0, 3]."
            )
        for field, value in (("stiffness", self.stiffness), ("crush_force", self.crush_force)):
            if value is not None and not (math.isfinite(value) and value > 0):
                raise ValueError(f"ObjectSpec {self.name!r}: {field} = {value!r} must be > 0.")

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
