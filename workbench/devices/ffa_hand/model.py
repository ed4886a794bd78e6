"""Five-FFA anthropomorphic soft hand (000): the generator of ``urdf/ffa_hand/ffa_hand.urdf``.

The URDF is generated from :class:`~workbench.devices.ffa_hand.params.hand.FFAHandParams`
(``python -m workbench.devices.ffa_hand.model`` rewrites it) and committed;
``tests/ffa_hand/test_ffa_hand_model.py`` checks the committed file equals :func:`ffa_hand_urdf`.
The root link ``palm`` is the palm frame P (welded by the caller); each finger is the segment
chain of :mod:`workbench.devices.ffa_hand.finger_model` at its mount X_PF. Links
``<digit>_segment_<k>``, joints ``<digit>_joint_<k>`` (finger-major, :func:`joint_names`),
actuators ``<digit>_joint_<k>_actuator`` (:func:`actuator_names`, joint torque [N m], no PD
gains), tip frames ``<digit>_tip``. Boxes with equal visual and collision shapes, point contact
at Drake's default stiffness, Coulomb friction ``FFAParams.friction`` and ``palm_friction``.
Frames, joints and geometry: ``urdf/ffa_hand/README.md``, "Hand URDF generator".
"""

from __future__ import annotations

from pathlib import Path

from workbench.core.urdf_text import inertial, number
from workbench.devices.ffa_hand.finger_model import (
    JOINT_LOWER,
    JOINT_UPPER,
    effort_limit,
)
from workbench.devices.ffa_hand.finger_model import (
    actuator_names as _finger_actuator_names,
)
from workbench.devices.ffa_hand.finger_model import (
    joint_names as _finger_joint_names,
)
from workbench.devices.ffa_hand.params.actuator import segment_count
from workbench.devices.ffa_hand.params.hand import DIGITS, FFAHandParams, FingerMount

__all__ = [
    "actuator_names",
    "ffa_hand_urdf",
    "finger_tip_frames",
    "joint_names",
    "link_names",
    "write_ffa_hand_urdf",
]

#: [rad/s] URDF velocity limit (not enforced by Drake in simulation), as ffa_model.
_VELOCITY_LIMIT = 20.0


def _f(x: float) -> str:
    return number(x, 12)


def _params(params: FFAHandParams | None) -> FFAHandParams:
    return FFAHandParams() if params is None else params


def _prefix(digit: str) -> str:
    return f"{digit}_"


def joint_names(params: FFAHandParams | None = None) -> tuple[str, ...]:
    """All segment joints, finger-major (thumb, index, middle, ring, little), proximal first:
    ``thumb_joint_1`` .. ``thumb_joint_4``, ``index_joint_1`` .. ``little_joint_5``."""
    p = _params(params)
    return tuple(
        name for m in p.mounts() for name in _finger_joint_names(p.ffa, m.finger, _prefix(m.digit))
    )


def actuator_names(params: FFAHandParams | None = None) -> tuple[str, ...]:
    """One actuator per joint, in :func:`joint_names` order: ``<joint name>_actuator``."""
    p = _params(params)
    return tuple(
        name
        for m in p.mounts()
        for name in _finger_actuator_names(p.ffa, m.finger, _prefix(m.digit))
    )


def link_names(params: FFAHandParams | None = None) -> tuple[str, ...]:
    """The segment links in :func:`joint_names` order (the child link of each joint)."""
    p = _params(params)
    return tuple(
        f"{m.digit}_segment_{k + 1}"
        for m in p.mounts()
        for k in range(segment_count(p.ffa, m.finger))
    )


def finger_tip_frames() -> tuple[str, ...]:
    """The five fingertip frames, finger-major: ``thumb_tip`` .. ``little_tip``."""
    return tuple(f"{digit}_tip" for digit, _ in DIGITS)


def _contact(mu: float) -> str:
    return (
        "      <drake:proximity_properties>\n"
        f'        <drake:mu_dynamic value="{_f(mu)}"/>\n'
        f'        <drake:mu_static value="{_f(mu)}"/>\n'
        "      </drake:proximity_properties>\n"
    )


def _box_link(
    name: str,
    mass: float,
    size: tuple[float, float, float],
    centre: tuple,
    material: str,
    mu: float,
) -> str:
    """A link holding one box (visual = collision) of ``size`` (x, y, z) centred at ``centre``."""
    sx, sy, sz = size
    moments = (
        mass * (sy**2 + sz**2) / 12,
        mass * (sx**2 + sz**2) / 12,
        mass * (sx**2 + sy**2) / 12,
    )
    geometry = (
        f'      <origin xyz="{_f(centre[0])} {_f(centre[1])} {_f(centre[2])}" rpy="0 0 0"/>\n'
        f'      <geometry><box size="{_f(sx)} {_f(sy)} {_f(sz)}"/></geometry>\n'
    )
    return (
        f'  <link name="{name}">\n'
        + inertial(mass, centre, moments)
        + f'    <visual name="{name}_visual">\n{geometry}'
        + f'      <material name="{material}"/>\n    </visual>\n'
        + f'    <collision name="{name}_collision">\n{geometry}{_contact(mu)}    </collision>\n'
        + "  </link>\n"
    )


def _finger(p: FFAHandParams, mount: FingerMount) -> tuple[list[str], str, list[str]]:
    """(links and joints, tip frame, transmissions) of one FFA on the palm."""
    ffa = p.ffa
    row = mount.finger
    n = segment_count(ffa, row)
    prefix = _prefix(mount.digit)
    joints = _finger_joint_names(ffa, row, prefix)
    actuators = _finger_actuator_names(ffa, row, prefix)
    l_seg = ffa.fold_base
    size = (ffa.thickness, ffa.width, l_seg)
    effort = effort_limit(ffa)
    body = [
        f"  <!-- {mount.digit}: FFA type {row.key} ({row.name}), {n} segments of "
        f"{l_seg * 1e3:g} mm, {ffa.mass * 1e3:g} g -->\n"
    ]
    parent = "palm"
    xyz, rpy = mount.position, mount.rpy
    for k in range(n):
        link = f"{prefix}segment_{k + 1}"
        body.append(
            _box_link(link, ffa.mass / n, size, (0.0, 0.0, l_seg / 2), "ffa_fabric", ffa.friction)
        )
        body.append(
            f'  <joint name="{joints[k]}" type="revolute">\n'
            f'    <parent link="{parent}"/>\n    <child link="{link}"/>\n'
            f'    <origin xyz="{_f(xyz[0])} {_f(xyz[1])} {_f(xyz[2])}" '
            f'rpy="{_f(rpy[0])} {_f(rpy[1])} {_f(rpy[2])}"/>\n'
            '    <axis xyz="0 1 0"/>\n'
            f'    <limit lower="{_f(JOINT_LOWER)}" upper="{_f(JOINT_UPPER)}" '
            f'effort="{_f(effort)}" velocity="{_f(_VELOCITY_LIMIT)}"/>\n'
            f'    <dynamics damping="{_f(ffa.damping)}"/>\n  </joint>\n'
        )
        parent, xyz, rpy = link, (0.0, 0.0, l_seg), (0.0, 0.0, 0.0)
    tip = f'  <frame name="{prefix}tip" link="{parent}" xyz="0 0 {_f(l_seg)}" rpy="0 0 0"/>\n'
    transmissions = [
        f'  <transmission name="{a}_transmission">\n'
        "    <type>transmission_interface/SimpleTransmission</type>\n"
        f'    <joint name="{j}">\n'
        "      <hardwareInterface>EffortJointInterface</hardwareInterface>\n    </joint>\n"
        f'    <actuator name="{a}"/>\n  </transmission>\n'
        for j, a in zip(joints, actuators, strict=True)
    ]
    return body, tip, transmissions


def ffa_hand_urdf(params: FFAHandParams | None = None) -> str:
    """The URDF text of the hand: the palm (root link ``palm``) and five FFA segment chains."""
    p = _params(params)
    t, w, length = p.palm_thickness, p.palm_width, p.palm_length
    cal = p.ffa.calibration()
    out = [
        '<?xml version="1.0"?>\n',
        "<!-- GENERATED by `python -m workbench.devices.ffa_hand.model` from FFAHandParams;\n"
        "     do not edit by hand. Sources and assumptions: urdf/ffa_hand/README.md. SI units.\n"
        "     Palm frame P: +z wrist -> finger bases, +x palm normal (fingers curl toward it),\n"
        "     +y toward the thumb side. Actuator inputs are joint torques [N m]: pneumatic +\n"
        f"     elastic (kappa = {cal.torque_per_pressure:.4g} m^3,"
        f" k = {cal.stiffness:.4g} N m/rad,\n"
        f"     theta_0 = {cal.rest_angle:.4g} rad, beta = {cal.stiffening:.4g} N m/(rad Pa),\n"
        f"     p_s = {cal.onset_pressure:g} Pa); see "
        f"workbench/devices/ffa_hand/params/actuator.py. -->\n",
        '<robot name="ffa_hand" xmlns:drake="http://drake.mit.edu">\n',
        '  <material name="palm"><color rgba="0.85 0.85 0.88 1"/></material>\n',
        '  <material name="ffa_fabric"><color rgba="0.20 0.35 0.75 1"/></material>\n',
        f"  <!-- palm: {length * 1e3:g} x {w * 1e3:g} x {t * 1e3:g} mm (length z x width y x "
        f"thickness x), {p.palm_mass * 1e3:g} g (ASSUMPTION) -->\n",
        _box_link(
            "palm", p.palm_mass, (t, w, length), (0.0, 0.0, length / 2), "palm", p.palm_friction
        ),
    ]
    body: list[str] = []
    tips: list[str] = []
    transmissions: list[str] = []
    for mount in p.mounts():
        b, tip, tr = _finger(p, mount)
        body += b
        tips.append(tip)
        transmissions += tr
    return "".join(out + body + tips + transmissions + ["</robot>\n"])


def write_ffa_hand_urdf(path: Path | None = None) -> Path:
    """Write :func:`ffa_hand_urdf` (default parameters) to ``urdf/ffa_hand/ffa_hand.urdf``."""
    from workbench.core import atomic
    from workbench.core.paths import model_dir

    target = model_dir() / "ffa_hand" / "ffa_hand.urdf" if path is None else Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    return atomic.write_text(target, ffa_hand_urdf())


if __name__ == "__main__":
    print(write_ffa_hand_urdf())
