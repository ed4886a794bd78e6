"""Text pieces shared by the URDF generators (FROG, SoftDelta, SoftGripper): numbers, inertials.

Each generator keeps its own precision (committed model files are compared byte for byte with
the generator's output by the tests), so the number of significant digits is an argument.
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["inertial", "number"]


def number(x: float, digits: int = 12) -> str:
    """``x`` with ``digits`` significant digits for a URDF attribute; -0 is printed as 0."""
    s = f"{x:.{digits}g}"
    return "0" if s in ("-0", "0") else s


def inertial(mass: float, com: Sequence[float], inertia: Sequence[float], digits: int = 12) -> str:
    """An ``<inertial>`` element: mass [kg], centre of mass in the link frame [m] and the
    principal moments (ixx, iyy, izz) about it [kg m^2] (products of inertia zero)."""
    f = lambda x: number(x, digits)  # noqa: E731
    return (
        f'    <inertial>\n      <origin xyz="{f(com[0])} {f(com[1])} {f(com[2])}"/>\n'
        f'      <mass value="{f(mass)}"/>\n'
        f'      <inertia ixx="{f(inertia[0])}" iyy="{f(inertia[1])}" izz="{f(inertia[2])}" '
        'ixy="0" ixz="0" iyz="0"/>\n    </inertial>\n'
    )
