"""Parameters of the toy finger (every field declared with its unit, range and source)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from workbench.core.quantity import quantity, validate


@dataclass(frozen=True)
class ToyFingerParams:
    """A uniform rod hinged at one end about W y, a torsion spring holding it upright."""

    length: float = quantity(0.05, unit="m", low=0, low_open=True, high=1, source="ASSUMPTION")
    mass: float = quantity(0.02, unit="kg", low=0, low_open=True, high=10, source="ASSUMPTION")
    stiffness: float = quantity(0.05, unit="N m/rad", low=0, high=100, source="ASSUMPTION")
    damping: float = quantity(1e-4, unit="N m s/rad", low=0, high=10, source="ASSUMPTION")
    initial_angle: float = quantity(
        0.5, unit="rad", low=-math.pi, high=math.pi, source="ASSUMPTION"
    )

    def __post_init__(self) -> None:
        validate(self)
