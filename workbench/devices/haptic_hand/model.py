"""Haptic robotic hand model: the generator of ``urdf/haptic_hand/haptic_hand.urdf`` (003 §II-A).

The URDF is generated from :class:`~workbench.devices.haptic_hand.params.hand.HapticHandParams`
(``python -m workbench.devices.haptic_hand.model`` rewrites it) and committed;
``tests/haptic_hand/test_haptic_hand.py`` checks the committed file equals :func:`haptic_hand_urdf`.

Links and frames (monogram notation; in full: ``urdf/haptic_hand/README.md``, "Structure and
frames"): ``palm`` (frame H, a disc below z = 0); ``finger{i}_link1`` revolute about z at F_i
(carries motor 2); ``finger{i}_link2`` at (l1, 0, d) in link 1, axis -y (carries motor 3);
``finger{i}_link3`` at (l2, 0, 0) in link 2, axis -y; ``finger{i}_pad`` welded to link 3 at
(l3, 0, 0): the pad centre is the fingertip point p of 003 eq. 1, its normal +z of link 3
(collision: a flat ellipsoid, ``finger{i}_pad_collision``). Each joint has an actuator
``finger{i}_motor{k}`` (the XL330's output torque; rotor inertia reflected by the gear ratio;
no PD gains); effort and velocity limits are the stall torque and no-load speed.
"""

from __future__ import annotations

import math
from pathlib import Path

from workbench.core.urdf_text import inertial, number
from workbench.devices.haptic_hand.params.hand import HapticHandParams

__all__ = [
    "actuator_names",
    "haptic_hand_urdf",
    "joint_names",
    "write_haptic_hand_urdf",
]

#: [m] XL330 body (length along the link, depth along the joint axis, width), XL330 e-manual.
_MOTOR = (34e-3, 26e-3, 20e-3)
#: [m] XL330 horn axis from the motor's end (ASSUMPTION, as XL-series drawings).
_HORN = 10e-3
#: [m] fingertip box cross-section (width along the joint axis, thickness), ASSUMPTION.
_TIP = (14e-3, 10e-3)
#: [m] the fingertip box reaches this far beyond the pad's outer edge (ASSUMPTION).
_TIP_MARGIN = 2e-3


def _f(x: float) -> str:
    return number(x, 12)


def joint_names(params: HapticHandParams | None = None) -> tuple[str, ...]:
    """The 9 joint names, finger-major: finger{i}_joint{1,2,3}."""
    p = HapticHandParams() if params is None else params
    return tuple(f"finger{i}_joint{k}" for i in range(p.finger_count) for k in (1, 2, 3))


def actuator_names(params: HapticHandParams | None = None) -> tuple[str, ...]:
    """The 9 actuator names, in joint order: finger{i}_motor{1,2,3}."""
    p = HapticHandParams() if params is None else params
    return tuple(f"finger{i}_motor{k}" for i in range(p.finger_count) for k in (1, 2, 3))


def _box_inertia(m: float, sx: float, sy: float, sz: float) -> tuple[float, float, float]:
    return (m * (sy**2 + sz**2) / 12, m * (sx**2 + sz**2) / 12, m * (sx**2 + sy**2) / 12)


def _contact(stiffness: float, friction: float, p: HapticHandParams) -> str:
    return (
        "      <drake:proximity_properties>\n"
        f'        <drake:point_contact_stiffness value="{_f(stiffness)}"/>\n'
        f'        <drake:hunt_crossley_dissipation value="{_f(p.contact_dissipation)}"/>\n'
        f'        <drake:mu_dynamic value="{_f(friction)}"/>\n'
        f'        <drake:mu_static value="{_f(friction)}"/>\n'
        "      </drake:proximity_properties>\n"
    )


def _shape(name: str, kind: str, xyz: tuple, geometry: str, extra: str) -> str:
    return (
        f'    <{kind} name="{name}">\n'
        f'      <origin xyz="{_f(xyz[0])} {_f(xyz[1])} {_f(xyz[2])}"/>\n'
        f"      <geometry>{geometry}</geometry>\n{extra}    </{kind}>\n"
    )


def _box_pair(link: str, xyz: tuple, size: tuple, material: str, contact: str) -> str:
    box = f'<box size="{_f(size[0])} {_f(size[1])} {_f(size[2])}"/>'
    return _shape(
        f"{link}_visual", "visual", xyz, box, f'      <material name="{material}"/>\n'
    ) + _shape(f"{link}_collision", "collision", xyz, box, contact)


def _joint(
    name: str,
    parent: str,
    child: str,
    xyz: tuple,
    rpy: tuple,
    axis: str,
    lo: float,
    hi: float,
    p: HapticHandParams,
) -> str:
    return (
        f'  <joint name="{name}" type="revolute">\n'
        f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
        f'    <origin xyz="{_f(xyz[0])} {_f(xyz[1])} {_f(xyz[2])}" '
        f'rpy="{_f(rpy[0])} {_f(rpy[1])} {_f(rpy[2])}"/>\n'
        f'    <axis xyz="{axis}"/>\n'
        f'    <limit lower="{_f(lo)}" upper="{_f(hi)}" effort="{_f(p.stall_torque)}" '
        f'velocity="{_f(p.no_load_speed)}"/>\n'
        f'    <dynamics damping="{_f(p.joint_damping)}"/>\n  </joint>\n'
    )


def _actuator(name: str, joint: str, p: HapticHandParams) -> str:
    return (
        f'  <transmission name="{name}_transmission">\n'
        "    <type>transmission_interface/SimpleTransmission</type>\n"
        f'    <joint name="{joint}">\n'
        "      <hardwareInterface>EffortJointInterface</hardwareInterface>\n    </joint>\n"
        f'    <actuator name="{name}">\n'
        f'      <drake:rotor_inertia value="{_f(p.rotor_inertia)}"/>\n'
        f'      <drake:gear_ratio value="{_f(p.gear_ratio)}"/>\n'
        "    </actuator>\n  </transmission>\n"
    )


def haptic_hand_urdf(params: HapticHandParams | None = None) -> str:
    """The haptic hand URDF text (palm, 3 fingers x 3 revolute joints, a pad on each tip)."""
    p = HapticHandParams() if params is None else params
    link_contact = _contact(p.link_contact_stiffness, p.link_friction, p)
    out = [
        '<?xml version="1.0"?>\n',
        "<!-- GENERATED by `python -m workbench.devices.haptic_hand.model` from\n"
        "     HapticHandParams; do not edit by hand. Sources and assumptions:\n"
        "     urdf/haptic_hand/README.md. SI units. -->\n",
        '<robot name="haptic_hand" xmlns:drake="http://drake.mit.edu">\n',
        '  <material name="palm"><color rgba="0.25 0.25 0.28 1"/></material>\n',
        '  <material name="motor"><color rgba="0.1 0.1 0.1 1"/></material>\n',
        '  <material name="printed"><color rgba="0.9 0.9 0.85 1"/></material>\n',
        '  <material name="pad"><color rgba="0.8 0.5 0.1 1"/></material>\n',
    ]
    # palm: a uniform disc (motor 1s inside), welded in use, so its inertia hardly matters.
    r, h, m = p.palm_radius, p.palm_height, p.palm_mass
    i_xx = m * (3 * r**2 + h**2) / 12
    disc = f'<cylinder radius="{_f(r)}" length="{_f(h)}"/>'
    out += [
        '  <link name="palm">\n',
        inertial(m, (0, 0, -h / 2), (i_xx, i_xx, m * r**2 / 2)),
        _shape("palm_visual", "visual", (0, 0, -h / 2), disc, '      <material name="palm"/>\n'),
        _shape("palm_collision", "collision", (0, 0, -h / 2), disc, link_contact),
        "  </link>\n",
    ]
    actuators = []
    ml, md, mw = _MOTOR
    t_w, t_t = _TIP
    for i, phi in enumerate(p.azimuths):
        names = [f"finger{i}_link{k}" for k in (1, 2, 3)]
        # link 1: motor 2 lying radially, its horn (joint 2) _HORN from its outer end.
        c1 = (p.l1 + _HORN - ml / 2, 0.0, p.d)
        # link 2: bracket from joint 2 + motor 3, its horn (joint 3) _HORN from its outer end.
        len2 = p.l2 + _HORN
        c2 = (len2 / 2, 0.0, 0.0)
        # link 3: fingertip box under the pad (its +z face on the pad's back face).
        len3 = p.l3 + p.pad_radius + _TIP_MARGIN
        c3 = (len3 / 2, 0.0, -p.pad_thickness / 2 - t_t / 2)
        boxes = [
            (c1, (ml, md, mw), "motor"),
            (c2, (len2, md, mw), "printed"),
            (c3, (len3, t_w, t_t), "printed"),
        ]
        masses = (p.link1_mass, p.link2_mass, p.link3_mass)
        for name, (c, size, material), mass in zip(names, boxes, masses, strict=True):
            out += [
                f'  <link name="{name}">\n',
                inertial(mass, c, _box_inertia(mass, *size)),
                _box_pair(name, c, size, material, link_contact),
                "  </link>\n",
            ]
        pad = f"finger{i}_pad"
        i_pad_axis = p.pad_mass * p.pad_radius**2 / 2
        i_pad = p.pad_mass * (3 * p.pad_radius**2 + p.pad_thickness**2) / 12
        cyl = f'<cylinder radius="{_f(p.pad_radius)}" length="{_f(p.pad_thickness)}"/>'
        # collision: a flat ellipsoid of the same footprint and thickness. A disc's flat face
        # against a convex or flat object has no single deepest point and point contact picks a
        # rim point, up to one pad radius off the centre (measured: 3.17 N instead of 3.6 N at
        # joint 3's moment arm); the lens's deepest point is at its centre.
        lens = (
            f'<drake:ellipsoid a="{_f(p.pad_radius)}" b="{_f(p.pad_radius)}" '
            f'c="{_f(p.pad_thickness / 2)}"/>'
        )
        out += [
            f'  <link name="{pad}">\n',
            inertial(p.pad_mass, (0, 0, 0), (i_pad, i_pad, i_pad_axis)),
            _shape(f"{pad}_visual", "visual", (0, 0, 0), cyl, '      <material name="pad"/>\n'),
            _shape(
                f"{pad}_collision",
                "collision",
                (0, 0, 0),
                lens,
                _contact(p.pad_contact_stiffness, p.pad_friction, p),
            ),
            "  </link>\n",
        ]
        base = (p.base_radius * math.cos(phi), p.base_radius * math.sin(phi), 0.0)
        joints = [
            ("palm", names[0], base, (0.0, 0.0, phi), "0 0 1"),
            (names[0], names[1], (p.l1, 0.0, p.d), (0.0, 0.0, 0.0), "0 -1 0"),
            (names[1], names[2], (p.l2, 0.0, 0.0), (0.0, 0.0, 0.0), "0 -1 0"),
        ]
        for k, (parent, child, xyz, rpy, axis) in enumerate(joints, start=1):
            joint = f"finger{i}_joint{k}"
            lo, hi = p.joint_lower[k - 1], p.joint_upper[k - 1]
            out.append(_joint(joint, parent, child, xyz, rpy, axis, lo, hi, p))
            actuators.append(_actuator(f"finger{i}_motor{k}", joint, p))
        out.append(
            f'  <joint name="{pad}_weld" type="fixed">\n'
            f'    <parent link="{names[2]}"/>\n    <child link="{pad}"/>\n'
            f'    <origin xyz="{_f(p.l3)} 0 0"/>\n  </joint>\n'
        )
    return "".join(out + actuators + ["</robot>\n"])


def write_haptic_hand_urdf(path: Path | None = None) -> Path:
    """Write :func:`haptic_hand_urdf` (default parameters) to ``urdf/haptic_hand/``."""
    from workbench.core import atomic
    from workbench.core.paths import model_dir

    target = model_dir() / "haptic_hand" / "haptic_hand.urdf" if path is None else Path(path)
    return atomic.write_text(target, haptic_hand_urdf())


if __name__ == "__main__":
    print(write_haptic_hand_urdf())
