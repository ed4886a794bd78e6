"""Fabric finger actuator (FFA, 000): static bending model and a URDF generator for one finger.

The physics and its calibration are :mod:`workbench.devices.ffa_hand.params.actuator`'s; this
module evaluates them: every segment sits at

    theta(p) = (k theta_0 + kappa p) / (k + beta (p - p_s)_+)          (:func:`segment_angle`)

(the unique root of :func:`joint_torque`), the bending angle is Theta = N theta
(:func:`bending_angle`) and :func:`tip_position` the tip in the finger frame F (origin on joint
1's axis at the clamped inlet, +z along the straight finger, joints about +y, q > 0 flexing
toward +x). :func:`ffa_urdf` writes the chain (N boxes, joint limits [0, 60 deg] per fold,
damping b = k x ``relaxation_time``, one joint-torque actuator per joint, no PD gains; the
diagram adds the elastic return). Frames, URDF and limits: ``urdf/ffa_hand/README.md``,
"Single-finger model and URDF".
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from workbench.core.urdf_text import inertial, number
from workbench.devices.ffa_hand.params.actuator import (
    FFAParams,
    FingerType,
    finger_type,
    segment_count,
)

__all__ = [
    "DEFAULT_FINGER",
    "JOINT_LOWER",
    "JOINT_UPPER",
    "actuator_names",
    "bending_angle",
    "check_pressure",
    "effort_limit",
    "ffa_urdf",
    "joint_names",
    "joint_torque",
    "segment_angle",
    "segment_angles",
    "tip_position",
]

#: The finger type of the calibration (6 folds, 150 mm; ASSUMPTION in
#: workbench.devices.ffa_hand.params.actuator).
DEFAULT_FINGER = "III"
JOINT_LOWER = 0.0  # [rad] ASSUMPTION: the extension bladder stops a fold at straight
JOINT_UPPER = math.pi / 3  # [rad] ASSUMPTION: folds packed solid; > 27.7 deg no-load maximum
_VELOCITY_LIMIT = 20.0  # [rad/s] URDF velocity limit (not enforced by Drake in simulation)


def check_pressure(params: FFAParams, p_gauge: Any) -> np.ndarray:
    """``p_gauge`` [Pa] as a float array, checked to lie in [0, max_pressure].

    Raises:
        ValueError: for NaN/inf, negative pressures (the FFA is a positive-pressure actuator; a
            vacuum is outside the model) or pressures above ``params.max_pressure`` (the data end
            at 120 kPa), naming the offending value in Pa and kPa.
    """
    p = np.asarray(p_gauge, dtype=float)
    if not np.all(np.isfinite(p)):
        raise ValueError(f"p_gauge = {p_gauge!r} must be finite gauge pressures [Pa].")
    if np.any(p < 0.0):
        bad = float(p[p < 0.0].flat[0]) if p.ndim else float(p)
        raise ValueError(
            f"p_gauge = {bad:g} Pa ({bad / 1e3:g} kPa) is negative; the FFA model covers gauge "
            f"pressures in [0, {params.max_pressure:g}] Pa (0-{params.max_pressure / 1e3:g} kPa)."
        )
    if np.any(p > params.max_pressure):
        bad = float(p[p > params.max_pressure].flat[0]) if p.ndim else float(p)
        raise ValueError(
            f"p_gauge = {bad:g} Pa ({bad / 1e3:g} kPa) exceeds max_pressure = "
            f"{params.max_pressure:g} Pa, the end of the bending data (000 Fig. 8A); pass a "
            f"pressure in [0, {params.max_pressure:g}] Pa or raise FFAParams.max_pressure."
        )
    return p


def _excess(params: FFAParams, p: np.ndarray) -> np.ndarray:
    return np.maximum(p - params.onset_pressure, 0.0)


def segment_angle(params: FFAParams, p_gauge: Any) -> np.ndarray:
    """[rad] the no-load equilibrium angle theta(p) of every segment, same shape as ``p_gauge``."""
    p = check_pressure(params, p_gauge)
    cal = params.calibration()
    k, kappa, beta = cal.stiffness, cal.torque_per_pressure, cal.stiffening
    return (k * cal.rest_angle + kappa * p) / (k + beta * _excess(params, p))


def segment_angles(
    params: FFAParams, p_gauge: Any, finger: str | FingerType = DEFAULT_FINGER
) -> np.ndarray:
    """[rad] joint angles of the finger's N segments at ``p_gauge``: shape (..., N)."""
    n = segment_count(params, finger)
    theta = segment_angle(params, p_gauge)
    return np.repeat(theta[..., None], n, axis=-1)


def bending_angle(
    params: FFAParams, p_gauge: Any, finger: str | FingerType = DEFAULT_FINGER
) -> np.ndarray:
    """[rad] the tip-line angle Theta = N theta(p) of ``finger`` at gauge pressure ``p_gauge``
    [Pa] (vectorised; same shape as ``p_gauge``). The default finger is the calibrated type."""
    return segment_count(params, finger) * segment_angle(params, p_gauge)


def joint_torque(params: FFAParams, theta: Any, p_gauge: Any) -> np.ndarray:
    """[N m] net torque on a segment at joint angle ``theta`` [rad] and pressure ``p_gauge`` [Pa]
    (broadcast): kappa p - k (theta - theta_0) - beta (p - p_s)_+ theta."""
    p = check_pressure(params, p_gauge)
    t = np.asarray(theta, dtype=float)
    cal = params.calibration()
    return (
        cal.torque_per_pressure * p
        - cal.stiffness * (t - cal.rest_angle)
        - cal.stiffening * _excess(params, p) * t
    )


def tip_position(
    params: FFAParams, p_gauge: Any, finger: str | FingerType = DEFAULT_FINGER
) -> np.ndarray:
    """[m] p_FoT_F, the tip point in the finger frame F at ``p_gauge``: shape (..., 3)."""
    phi = np.cumsum(segment_angles(params, p_gauge, finger), axis=-1)
    l_seg = params.fold_base
    x = l_seg * np.sin(phi).sum(axis=-1)
    z = l_seg * np.cos(phi).sum(axis=-1)
    return np.stack([x, np.zeros_like(x), z], axis=-1)


def effort_limit(params: FFAParams) -> float:
    """[N m] the largest |joint_torque| over theta in [JOINT_LOWER, JOINT_UPPER] and p in
    [0, max_pressure]: the torque is affine in theta and piecewise affine in p, so the extremes
    are at the corners and the onset pressure."""
    ps = min(max(params.onset_pressure, 0.0), params.max_pressure)
    corners = [
        abs(float(joint_torque(params, t, p)))
        for t in (JOINT_LOWER, JOINT_UPPER)
        for p in (0.0, ps, params.max_pressure)
    ]
    return max(corners)


def joint_names(params: FFAParams, finger: str | FingerType, prefix: str = "") -> tuple[str, ...]:
    """The N joint names, proximal first: ``<prefix>joint_1`` .. ``<prefix>joint_N``."""
    return tuple(f"{prefix}joint_{k + 1}" for k in range(segment_count(params, finger)))


def actuator_names(
    params: FFAParams, finger: str | FingerType, prefix: str = ""
) -> tuple[str, ...]:
    """The N actuator names: ``<joint name>_actuator``."""
    return tuple(f"{j}_actuator" for j in joint_names(params, finger, prefix))


def _f(x: float) -> str:
    return number(x, 12)


def _contact(params: FFAParams) -> str:
    return (
        "      <drake:proximity_properties>\n"
        f'        <drake:mu_dynamic value="{_f(params.friction)}"/>\n'
        f'        <drake:mu_static value="{_f(params.friction)}"/>\n'
        "      </drake:proximity_properties>\n"
    )


def ffa_urdf(
    params: FFAParams | None = None, finger: str | FingerType = DEFAULT_FINGER, prefix: str = ""
) -> str:
    """The URDF text of one FFA of type ``finger`` (Table 1 key or alias) as an N-segment chain.

    Args:
        params: the actuator (default :class:`FFAParams`).
        finger: "I" .. "V" or "thumb", "index", "middle", "ring", "little".
        prefix: prepended to every link, joint, frame and actuator name (for several fingers in
            one model instance).

    Raises:
        ValueError: for an unknown finger type.
    """
    p = FFAParams() if params is None else params
    row = finger_type(finger)
    n = segment_count(p, row)
    cal = p.calibration()
    l_seg, w, t = p.fold_base, p.width, p.thickness
    m = p.mass / n
    moments = (m * (w**2 + l_seg**2) / 12, m * (t**2 + l_seg**2) / 12, m * (t**2 + w**2) / 12)
    box = f'<box size="{_f(t)} {_f(w)} {_f(l_seg)}"/>'
    effort = effort_limit(p)
    robot = f"{prefix}ffa_{row.key}"
    out = [
        '<?xml version="1.0"?>\n',
        f"<!-- GENERATED by workbench.devices.ffa_hand.finger_model.ffa_urdf: fabric finger "
        f"actuator (000),\n"
        f"     type {row.key} ({row.name}), {n} segments of {l_seg * 1e3:g} mm (fold bases),\n"
        f"     {p.mass * 1e3:g} g in total. Frame F: +z along the straight finger, joint axes +y,\n"
        "     q > 0 flexes toward +x. Actuator inputs are joint torques [N m]: pneumatic +\n"
        f"     elastic (kappa = {cal.torque_per_pressure:.4g} m^3,\n"
        f"     k = {cal.stiffness:.4g} N m/rad,"
        f" theta_0 = {cal.rest_angle:.4g} rad, beta = {cal.stiffening:.4g} N m/(rad Pa),\n"
        f"     p_s = {cal.onset_pressure:g} Pa); see "
        f"workbench/devices/ffa_hand/params/actuator.py. SI units. -->\n",
        f'<robot name="{robot}" xmlns:drake="http://drake.mit.edu">\n',
        '  <material name="ffa_fabric"><color rgba="0.20 0.35 0.75 1"/></material>\n',
        f"  <!-- {prefix}base: the clamped inlet end (weld it; no mass of its own) -->\n",
        f'  <link name="{prefix}base"/>\n',
    ]
    parent = f"{prefix}base"
    joint_xyz = 0.0
    names = joint_names(p, row, prefix)
    for k in range(n):
        link = f"{prefix}segment_{k + 1}"
        centre = (0.0, 0.0, l_seg / 2)
        geometry = (
            f'      <origin xyz="0 0 {_f(centre[2])}" rpy="0 0 0"/>\n'
            f"      <geometry>{box}</geometry>\n"
        )
        out.append(
            f'  <link name="{link}">\n'
            + inertial(m, centre, moments)
            + f'    <visual name="{link}_visual">\n{geometry}'
            + '      <material name="ffa_fabric"/>\n    </visual>\n'
            + f'    <collision name="{link}_collision">\n{geometry}{_contact(p)}    </collision>\n'
            + "  </link>\n"
        )
        out.append(
            f'  <joint name="{names[k]}" type="revolute">\n'
            f'    <parent link="{parent}"/>\n    <child link="{link}"/>\n'
            f'    <origin xyz="0 0 {_f(joint_xyz)}" rpy="0 0 0"/>\n'
            '    <axis xyz="0 1 0"/>\n'
            f'    <limit lower="{_f(JOINT_LOWER)}" upper="{_f(JOINT_UPPER)}" '
            f'effort="{_f(effort)}" velocity="{_f(_VELOCITY_LIMIT)}"/>\n'
            f'    <dynamics damping="{_f(p.damping)}"/>\n  </joint>\n'
        )
        parent, joint_xyz = link, l_seg
    out.append(f'  <frame name="{prefix}tip" link="{parent}" xyz="0 0 {_f(l_seg)}" rpy="0 0 0"/>\n')
    for joint, actuator in zip(names, actuator_names(p, row, prefix), strict=True):
        out.append(
            f'  <transmission name="{actuator}_transmission">\n'
            "    <type>transmission_interface/SimpleTransmission</type>\n"
            f'    <joint name="{joint}">\n'
            "      <hardwareInterface>EffortJointInterface</hardwareInterface>\n    </joint>\n"
            f'    <actuator name="{actuator}"/>\n  </transmission>\n'
        )
    out.append("</robot>\n")
    return "".join(out)
