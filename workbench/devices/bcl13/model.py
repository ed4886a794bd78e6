"""BCL-13 soft hand model: the generator of ``urdf/bcl13/bcl13.urdf`` (002 §II-A, Fig. 2c, Fig. 3).

The URDF is generated from :class:`~workbench.devices.bcl13.params.hand.BCL13Params`
(``python -m workbench.devices.bcl13.model`` rewrites it) and committed;
``tests/bcl13/test_bcl13_model.py`` checks the committed file equals :func:`bcl13_urdf`.
Frames and structure in full: ``urdf/bcl13/README.md``, "Frames (monogram notation) and
structure".

* Palm frame **P** (root link ``palm``): origin at the wrist, +z toward the finger bases, +x the
  palm normal (the side the fingers curl toward), +y toward the thumb side; the palm is the box
  x in [-t/2, t/2], y in [-w/2, w/2], z in [0, L] (palm_thickness, palm_width, palm_length).
* Fingers (B-4..B-12): proximal joints at (0, +s / 0 / -s, L) (s = finger_spacing), the next at
  (0, 0, l_k) of the previous link, every axis +y of its parent (q > 0 flexes +z toward +x).
* Thumb (B-13, then B-1..B-3): the opposition joint beside the palm's thumb-side edge, axis
  -(1, -1, 1)/sqrt(3) of P; B-1..B-3 with oblique flexion axes (2, 1, 0)/sqrt(5) (ASSUMPTION).
* Joints revolute with the params' limits and viscous damping; one actuator per joint whose
  input is the joint torque [N m] (kappa p plus the elastic return, which URDF cannot express),
  effort kappa * max_pressure, no PD gains. Capsule links and a box palm (point contact).
"""

from __future__ import annotations

import math
from pathlib import Path

from workbench.core.urdf_text import inertial, number
from workbench.devices.bcl13.params.hand import FINGER_OF_JOINT, JOINT_COUNT, BCL13Params

__all__ = [
    "DIGITS",
    "actuator_names",
    "bcl13_urdf",
    "joint_names",
    "link_names",
    "tip_frame_names",
    "write_bcl13_urdf",
]

#: Digits in the order of the B numbering and the B indices (0-based) of their bending joints.
DIGITS: tuple[tuple[str, tuple[int, int, int]], ...] = (
    ("thumb", (0, 1, 2)),
    ("index", (3, 4, 5)),
    ("middle", (6, 7, 8)),
    ("ring", (9, 10, 11)),
)
_OPPOSITION = 12  # B-13
#: [rad/s] joint velocity limit in the URDF (Drake does not enforce it in simulation);
#: ASSUMPTION: a soft pneumatic joint sweeps its range in no less than ~0.1 s.
_VELOCITY_LIMIT = 20.0


#: The opposition axis (of P and of thumb_base at q13 = 0): -(1, -1, 1)/sqrt(3). A turn of
#: 120 deg about it maps z -> x, x -> -y, y -> -z: the thumb, along +z of P beside the palm at
#: rest, then points out of the palm (+x) and flexes toward the fingertips (+z).
_OPPOSITION_AXIS = " ".join(_f_axis for _f_axis in ("-0.577350269190", "0.577350269190",
                                                    "-0.577350269190"))  # fmt: skip
#: The thumb's flexion axis in its own frames: (2, 1, 0)/sqrt(5) of thumb_base, oblique like the
#: human thumb's (ASSUMPTION). At rest the thumb (along +z) then flexes toward (1, -2, 0): across
#: the front of the palm; fully opposed (pointing +x of P) toward (0, -1, 2): the fingertips
#: (+z) and the index finger (-y), so the flexed, opposed thumb meets the index and middle.
_THUMB_FLEXION_AXIS = "0.894427191000 0.447213595500 0"
#: [m] gap between the resting thumb and the palm's thumb-side face (ASSUMPTION).
_THUMB_CLEARANCE = 1e-3


def _f(x: float) -> str:
    return number(x, 12)


def joint_names() -> tuple[str, ...]:
    """The 13 URDF joint names in B order (B-1 .. B-13), e.g. "B1_thumb_cmc", "B4_index_mcp",
    "B13_thumb_opposition"."""
    names = []
    for i, (finger, joint) in enumerate(FINGER_OF_JOINT):
        if finger == "palm":
            names.append(f"B{i + 1}_thumb_opposition")
        else:
            names.append(f"B{i + 1}_{finger}_{joint.split()[0].lower()}")
    return tuple(names)


def actuator_names() -> tuple[str, ...]:
    """The 13 actuator names in B order: "<joint name>_chamber"."""
    return tuple(f"{j}_chamber" for j in joint_names())


def link_names() -> tuple[str, ...]:
    """The 13 link names in B order: the child link of each joint (B-13 moves ``thumb_base``)."""
    names = [""] * JOINT_COUNT
    for finger, idx in DIGITS:
        for k, i in enumerate(idx, start=1):
            names[i] = f"{finger}_link{k}"
    names[_OPPOSITION] = "thumb_base"
    return tuple(names)


def tip_frame_names() -> tuple[str, ...]:
    """The fingertip frames (thumb, index, middle, ring): at the distal link's tip point."""
    return tuple(f"{finger}_tip" for finger, _ in DIGITS)


def _cylinder_inertia(m: float, r: float, length: float) -> tuple[float, float, float]:
    """(ixx, iyy, izz) of a solid cylinder along z."""
    i_t = m * (3 * r**2 + length**2) / 12
    return (i_t, i_t, m * r**2 / 2)


def _contact(p: BCL13Params) -> str:
    return (
        "      <drake:proximity_properties>\n"
        f'        <drake:point_contact_stiffness value="{_f(p.contact_stiffness)}"/>\n'
        f'        <drake:hunt_crossley_dissipation value="{_f(p.contact_dissipation)}"/>\n'
        f'        <drake:mu_dynamic value="{_f(p.friction)}"/>\n'
        f'        <drake:mu_static value="{_f(p.friction)}"/>\n'
        "      </drake:proximity_properties>\n"
    )


def _shape(name: str, kind: str, xyz: tuple, rpy: tuple, geometry: str, extra: str) -> str:
    return (
        f'    <{kind} name="{name}">\n'
        f'      <origin xyz="{_f(xyz[0])} {_f(xyz[1])} {_f(xyz[2])}" '
        f'rpy="{_f(rpy[0])} {_f(rpy[1])} {_f(rpy[2])}"/>\n'
        f"      <geometry>{geometry}</geometry>\n{extra}    </{kind}>\n"
    )


def _pair(link: str, xyz: tuple, rpy: tuple, geometry: str, material: str, p: BCL13Params) -> str:
    return _shape(
        f"{link}_visual", "visual", xyz, rpy, geometry, f'      <material name="{material}"/>\n'
    ) + _shape(f"{link}_collision", "collision", xyz, rpy, geometry, _contact(p))


def _capsule_link(
    name: str, mass: float, r: float, start: float, end: float, along_y: bool, p: BCL13Params
) -> str:
    """A link whose capsule's segment runs from ``start`` to ``end`` along its z (or y) axis."""
    seg = end - start
    mid = 0.5 * (start + end)
    ixx, iyy, izz = _cylinder_inertia(mass, r, seg + 2 * r)
    if along_y:
        xyz, rpy, moments = (0.0, mid, 0.0), (-math.pi / 2, 0.0, 0.0), (ixx, izz, iyy)
    else:
        xyz, rpy, moments = (0.0, 0.0, mid), (0.0, 0.0, 0.0), (ixx, iyy, izz)
    capsule = f'<capsule radius="{_f(r)}" length="{_f(seg)}"/>'
    return (
        f'  <link name="{name}">\n'
        + inertial(mass, xyz, moments)
        + _pair(name, xyz, rpy, capsule, "silicone", p)
        + "  </link>\n"
    )


def _joint(
    name: str, parent: str, child: str, xyz: tuple, axis: str, i: int, p: BCL13Params
) -> str:
    return (
        f"  <!-- B-{i + 1}: {FINGER_OF_JOINT[i][0]} {FINGER_OF_JOINT[i][1]}; kappa = "
        f"{p.torque_per_pressure[i]:.4g} m^3, k = {p.stiffness[i]:.4g} N m/rad -->\n"
        f'  <joint name="{name}" type="revolute">\n'
        f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
        f'    <origin xyz="{_f(xyz[0])} {_f(xyz[1])} {_f(xyz[2])}"/>\n'
        f'    <axis xyz="{axis}"/>\n'
        f'    <limit lower="{_f(p.lower[i])}" upper="{_f(p.upper[i])}" '
        f'effort="{_f(p.effort_limit[i])}" velocity="{_f(_VELOCITY_LIMIT)}"/>\n'
        f'    <dynamics damping="{_f(p.damping[i])}"/>\n  </joint>\n'
    )


def _actuator(name: str, joint: str) -> str:
    return (
        f'  <transmission name="{name}_transmission">\n'
        "    <type>transmission_interface/SimpleTransmission</type>\n"
        f'    <joint name="{joint}">\n'
        "      <hardwareInterface>EffortJointInterface</hardwareInterface>\n    </joint>\n"
        f'    <actuator name="{name}"/>\n  </transmission>\n'
    )


def bcl13_urdf(params: BCL13Params | None = None) -> str:
    """The BCL-13 URDF text: palm, thumb (opposition + 3 bending joints), index, middle, ring."""
    p = BCL13Params() if params is None else params
    t, w, length = p.palm_thickness, p.palm_width, p.palm_length
    m = p.palm_mass
    box = f'<box size="{_f(t)} {_f(w)} {_f(length)}"/>'
    palm_inertia = (
        m * (w**2 + length**2) / 12,
        m * (t**2 + length**2) / 12,
        m * (t**2 + w**2) / 12,
    )
    out = [
        '<?xml version="1.0"?>\n',
        "<!-- GENERATED by `python -m workbench.devices.bcl13.model` from BCL13Params;\n"
        "     do not edit by hand. Sources and assumptions: urdf/bcl13/README.md. SI units.\n"
        "     Palm frame P: +z wrist -> finger bases, +x palm normal (fingers curl toward it),\n"
        "     +y toward the thumb side. Actuator inputs are joint torques [N m]. -->\n",
        '<robot name="bcl13" xmlns:drake="http://drake.mit.edu">\n',
        '  <material name="palm"><color rgba="0.85 0.85 0.88 1"/></material>\n',
        '  <material name="silicone"><color rgba="0.95 0.93 0.82 0.95"/></material>\n',
        '  <link name="palm">\n',
        inertial(m, (0, 0, length / 2), palm_inertia),
        _pair("palm", (0, 0, length / 2), (0, 0, 0), box, "palm", p),
        "  </link>\n",
    ]
    joints = joint_names()
    links = link_names()
    body: list[str] = []
    frames: list[str] = []
    # thumb base (B-13): the carpometacarpal knuckle, a capsule along the thumb (+z of its
    # frame) from the opposition axis to B-1, beside the palm's thumb-side edge (clear of it).
    o = _OPPOSITION
    body.append(
        _capsule_link(links[o], p.link_mass[o], p.link_radius[o], 0.0, p.link_length[o], False, p)
    )
    thumb_y = w / 2 + max(p.link_radius[0:3]) + _THUMB_CLEARANCE
    body.append(
        _joint(joints[o], "palm", links[o], (0.0, thumb_y, p.thumb_base_z), _OPPOSITION_AXIS, o, p)
    )
    bases = {
        "thumb": ("thumb_base", (0.0, 0.0, p.link_length[o])),
        "index": ("palm", (0.0, p.finger_spacing, length)),
        "middle": ("palm", (0.0, 0.0, length)),
        "ring": ("palm", (0.0, -p.finger_spacing, length)),
    }
    for finger, idx in DIGITS:
        parent, xyz = bases[finger]
        for k, i in enumerate(idx):
            r, lk = p.link_radius[i], p.link_length[i]
            distal = k == 2
            # distal: the capsule's rounded end is the fingertip (segment 0 .. l - r).
            end = lk - r if distal else lk
            body.append(_capsule_link(links[i], p.link_mass[i], r, 0.0, end, False, p))
            axis = _THUMB_FLEXION_AXIS if finger == "thumb" else "0 1 0"
            body.append(_joint(joints[i], parent, links[i], xyz, axis, i, p))
            parent, xyz = links[i], (0.0, 0.0, lk)
        frames.append(
            f'  <frame name="{finger}_tip" link="{parent}" xyz="0 0 {_f(xyz[2])}" rpy="0 0 0"/>\n'
        )
    actuators = [_actuator(a, j) for a, j in zip(actuator_names(), joints, strict=True)]
    return "".join(out + body + frames + actuators + ["</robot>\n"])


def write_bcl13_urdf(path: Path | None = None) -> Path:
    """Write :func:`bcl13_urdf` (default parameters) to ``urdf/bcl13/bcl13.urdf``."""
    from workbench.core import atomic
    from workbench.core.paths import model_dir

    target = model_dir() / "bcl13" / "bcl13.urdf" if path is None else Path(path)
    return atomic.write_text(target, bcl13_urdf())


if __name__ == "__main__":
    print(write_bcl13_urdf())
