"""Haptic hand finger kinematics (003 §II-A, eqs. 1-3): fingertip position, Jacobian, J^T F.

Pure numpy, no Drake. Frames as in :mod:`workbench.devices.haptic_hand.params.hand`: F_i is finger
i's base
frame (origin on joint 1's axis at the palm's top face, z up, x radially outward at q1 = 0), H the
palm frame. ``q`` [rad] is one finger's (q1, q2, q3); the fingertip is the pad centre Pc.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from workbench.devices.haptic_hand.params.hand import HapticHandParams

__all__ = ["forward", "forward_in_palm", "jacobian", "joint_torques"]

_DEFAULT = HapticHandParams()


def _vector3(x: ArrayLike, name: str, unit: str) -> NDArray[np.float64]:
    arr = np.asarray(x, dtype=float)
    if arr.shape != (3,):
        raise ValueError(f"{name} must have shape (3,) [{unit}], got shape {arr.shape}.")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} = {arr.tolist()} [{unit}] contains non-finite values.")
    return arr


def _joint_angles(q: ArrayLike, p: HapticHandParams) -> NDArray[np.float64]:
    """``q`` checked: shape (3,), finite, inside the joint limits (ValueError naming the joint)."""
    q = _vector3(q, "q", "rad")
    for k in range(3):
        lo, hi = p.joint_lower[k], p.joint_upper[k]
        if not lo <= q[k] <= hi:
            raise ValueError(
                f"q{k + 1} = {q[k]:.6g} rad ({math.degrees(q[k]):.4g} deg) is outside the joint "
                f"limits [{lo:.6g}, {hi:.6g}] rad ([{math.degrees(lo):.4g}, "
                f"{math.degrees(hi):.4g}] deg) of HapticHandParams.q{k + 1}_lower/upper."
            )
    return q


def _finger_index(finger: int, p: HapticHandParams) -> int:
    if isinstance(finger, bool) or not isinstance(finger, (int, np.integer)):
        raise ValueError(f"finger = {finger!r} must be an integer in [0, {p.finger_count - 1}].")
    if not 0 <= finger < p.finger_count:
        raise ValueError(f"finger = {finger} is out of range; valid: 0 .. {p.finger_count - 1}.")
    return int(finger)


def forward(
    q: ArrayLike,
    params: HapticHandParams | None = None,
    finger: int = 0,
    frame: Literal["finger", "palm"] = "finger",
) -> NDArray[np.float64]:
    """Finger ``finger``'s pad centre Pc [m] for its joint angles ``q`` [rad] (003 eq. 1).

    ``frame="finger"``: p_FoPc_F in the finger's base frame F (the same for every finger),
    p = ((l1 + l2 c2 + l3 c23) c1, (l1 + l2 c2 + l3 c23) s1, d + l2 s2 + l3 s23).
    ``frame="palm"``: p_HoPc_H = p_HoFo_H + R_HF p_FoPc_F with R_HF = R_z(phi_i) and
    p_HoFo_H = r_b (cos phi_i, sin phi_i, 0).
    """
    p = _DEFAULT if params is None else params
    i = _finger_index(finger, p)
    if frame not in ("finger", "palm"):
        raise ValueError(f"frame = {frame!r} must be 'finger' (F_i) or 'palm' (H).")
    q1, q2, q3 = _joint_angles(q, p)
    r = p.l1 + p.l2 * math.cos(q2) + p.l3 * math.cos(q2 + q3)  # radial reach, 003 eq. 1
    z = p.d + p.l2 * math.sin(q2) + p.l3 * math.sin(q2 + q3)
    x, y = r * math.cos(q1), r * math.sin(q1)
    if frame == "finger":
        return np.array([x, y, z])
    c, s = math.cos(p.azimuths[i]), math.sin(p.azimuths[i])
    return np.array([p.base_radius * c + c * x - s * y, p.base_radius * s + s * x + c * y, z])


def forward_in_palm(
    q: ArrayLike, params: HapticHandParams | None = None, finger: int = 0
) -> NDArray[np.float64]:
    """p_HoPc_H [m]: ``forward(q, params, finger, frame="palm")``."""
    return forward(q, params, finger, frame="palm")


def jacobian(q: ArrayLike, params: HapticHandParams | None = None) -> NDArray[np.float64]:
    """J = d p_FoPc_F / dq [m/rad], shape (3, 3), in the finger's base frame F (003 eq. 2).

    The first column is derived from 003 eq. 1: d x / d q1 = -r s1, d y / d q1 = r c1 with the
    radial reach r = l1 + l2 c2 + l3 c23 (as 003 eq. 2 defines r beneath it; the printed first
    entry reads "-r s1", consistent with this derivation). The other columns are 003 eq. 2.
    """
    p = _DEFAULT if params is None else params
    q1, q2, q3 = _joint_angles(q, p)
    s1, c1 = math.sin(q1), math.cos(q1)
    s2, c2 = math.sin(q2), math.cos(q2)
    s23, c23 = math.sin(q2 + q3), math.cos(q2 + q3)
    r = p.l1 + p.l2 * c2 + p.l3 * c23
    l2, l3 = p.l2, p.l3
    return np.array(
        [
            [-r * s1, -(l2 * s2 + l3 * s23) * c1, -l3 * s23 * c1],
            [r * c1, -(l2 * s2 + l3 * s23) * s1, -l3 * s23 * s1],
            [0.0, l2 * c2 + l3 * c23, l3 * c23],
        ]
    )


def joint_torques(
    q: ArrayLike, force: ArrayLike, params: HapticHandParams | None = None
) -> NDArray[np.float64]:
    """tau = J(q)^T F [N m] (003 eq. 3): the joint torques that balance, statically, a force
    ``force`` = f_Pc_F [N] applied *by* the fingertip (F in the finger's base frame F); the
    torque the motors must give to push with F. Shape (3,)."""
    p = _DEFAULT if params is None else params
    f = _vector3(force, "force", "N")
    return jacobian(q, p).T @ f
