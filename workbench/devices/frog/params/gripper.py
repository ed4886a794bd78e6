"""FROG parameters: the planar grasp-force model of 004 §II-E.

Source: ``004_b9dc77b1b7853f0a.txt`` (Xie et al., "Strong Compliant Grasps Using a Cable-Driven
Soft Gripper"). Lengths are moment arms measured along a (vertical) finger from its proximal
flexure, 004 Fig. 5b.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from workbench.core.quantity import count, quantity, validate


@dataclass(frozen=True)
class FrogParams:
    """Grasp-force parameters of the FROG gripper (SI units).

    Attributes:
        l1: [m] height of the proximal-link cable guide (moment arm of the bottom cable section).
        l2: [m] height of the distal-link cable guide (moment arm of the top cable section).
        l3: [m] height of the object contact, the middle of the distal link.
        bowden_friction: [-] Coulomb coefficient between cable and Bowden sheath.
        bowden_wrap_angle: [rad] total angle the cable wraps inside the Bowden tube.
        cable_tension: [N] tension of the bottom cable section at the motor (hard grasp f_max).
        finger_count: [-] number of fingers, evenly spaced around the palm.
        grasp_friction: [-] friction coefficient between finger and object (holding force).
    """

    l1: float = quantity(
        31e-3, unit="m", low=0.0, high=0.5, low_open=True, source="004 §II-E (l1 = 31 mm)"
    )
    l2: float = quantity(
        73e-3, unit="m", low=0.0, high=0.5, low_open=True, source="004 §II-E (l2 = 73 mm)"
    )
    l3: float = quantity(
        63e-3, unit="m", low=0.0, high=0.5, low_open=True, source="004 §II-E (l3 = 63 mm)"
    )
    bowden_friction: float = quantity(
        0.075, unit="", low=0.0, high=1.0, source="004 §II-E, from its ref. [27]"
    )
    bowden_wrap_angle: float = quantity(
        math.pi, unit="rad", low=0.0, high=4 * math.pi, source="004 §II-E (theta = pi by design)"
    )
    cable_tension: float = quantity(
        10.0,
        unit="N",
        low=0.0,
        high=1000.0,
        low_open=True,
        source="004 §II-C (hard grasp f_max = 10 N)",
    )
    # ASSUMPTION: at least 5 fingers. The force-positivity bounds of 004 §II-E give
    # pi/2 - 2*pi/n <= theta_i <= pi/2; for n <= 4 the lower bound is <= 0 and admits
    # cable segments that run through the palm centre (zero or infinite contact distance).
    finger_count: int = count(5, low=5, high=24, source="004 §II-A (5 fingers)")
    grasp_friction: float = quantity(
        0.3, unit="", low=0.0, high=3.0, source="004 §III-A (Carbon EPU 40 on Onyx, mu_grasp = 0.3)"
    )

    def __post_init__(self) -> None:
        validate(self)

    @property
    def capstan_ratio(self) -> float:
        """F_t1 / F_t2 = exp(mu * theta) across the Bowden tube, 004 §II-E (Euler-Eytelwein)."""
        return math.exp(self.bowden_friction * self.bowden_wrap_angle)

    @property
    def force_gain(self) -> float:
        """alpha [-] of 004 §II-E eq. 4: F_c,i = alpha * F_t * (radial cable factor).

        Moment balance about the proximal flexure of a rigid, vertical finger (distal joint on
        its backstop, zero flexure stiffness, 004 eq. 1): F_c * l3 = F_a1 * l1 + F_a2 * l2, with
        the top section carrying F_t2 = F_t1 / exp(mu * theta), hence
        alpha = (l1 + l2 / e^(mu theta)) / l3.
        """
        return (self.l1 + self.l2 / self.capstan_ratio) / self.l3
