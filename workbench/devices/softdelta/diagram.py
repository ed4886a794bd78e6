"""SoftDelta and its rigid counterpart as SAP MultibodyPlants (001 §III-B, §IV-A.2).

Model (``urdf/softdelta/softdelta.urdf``, generated here from SoftDeltaGeometry): the base is
welded at X_WB = (0, 0, base_height); three upper arms on revolute joints ``leg{i}_joint`` whose
angle is the q_i of :mod:`workbench.devices.softdelta.kinematics` (0 rad = arm pi/4 below the
base plane, positive lifts); the platform rides an x-y-z prismatic chain (``platform_x/y/z``,
positions = p_BoPo_B [m]) that keeps it translating, which is what the parallelogram forearms do
(001 §III-B). Each parallelogram is then equivalent to one distance constraint, elbow point to
platform joint point, length L_b: ``add_softdelta`` adds three ``AddDistanceConstraint`` (SAP).

Actuation: "soft" = three QbMoveVSA (001 §III-B eq. 1) whose explicit spring torque enters the
plant's actuation input; "rigid" = Maxon DCX22S + GPX22HP 231:1 (001 §IV-A.2) as JointActuators
with stiff PD gains (implicit under SAP), effort-limited at the gearhead output. The board's PID
(001 §IV-A.2) is modelled as PD: the integral term is omitted (ASSUMPTION), so under a static
load tau the joint sits tau / Kp from its set point (a few mrad with the defaults).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat, MeshcatVisualizer, SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    ExternallyAppliedSpatialForce,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import (
    Joint,
    ModelInstanceIndex,
    PdControllerGains,
    SpatialInertia,
)
from pydrake.systems.framework import (
    Context,
    Diagram,
    DiagramBuilder,
    LeafSystem,
    OutputPort,
)
from pydrake.systems.primitives import (
    ConstantVectorSource,
    LogVectorOutput,
    MatrixGain,
    Multiplexer,
    VectorLogSink,
)
from scipy.optimize import brentq

from workbench.core.models import make_parser
from workbench.core.urdf_text import inertial, number
from workbench.devices.softdelta import kinematics as kin
from workbench.devices.softdelta.params.delta import (
    ARM_MASS,
    ELBOW_MASS,
    FT_SENSOR_MASS,
    GRIPPER_MASS,
    PLATFORM_MASS,
    SoftDeltaGeometry,
)
from workbench.devices.softdelta.params.qbmove import QbMoveParams, spring_torque
from workbench.devices.softdelta.systems.qbmove_vsa import QbMoveVSA

__all__ = [
    "ROBOTS",
    "SOFTDELTA_URL",
    "PlatformForce",
    "SoftDeltaConfig",
    "SoftDeltaDiagram",
    "SoftDeltaHandles",
    "SoftDeltaPorts",
    "add_softdelta",
    "add_softdelta_actuation",
    "build_softdelta_diagram",
    "initial_state",
    "softdelta_urdf",
    "wire_softdelta",
    "write_softdelta_urdf",
]

SOFTDELTA_URL = "package://workbench_models/softdelta/softdelta.urdf"
ROBOTS = ("soft", "rigid")
GRAVITY = 9.81  # [m/s^2] Drake's default |g|

#: [kg] and [kg m^2] each intermediate body of the prismatic chain: massless in the real robot,
#: small so it does not change the dynamics (< 0.1 % of the platform mass) yet keeps M regular.
CHAIN_MASS = 1e-4
CHAIN_INERTIA = 1e-8
#: [N m s/rad] viscous damping of each actuated joint: bearing + output-shaft friction,
#: ASSUMPTION (001 eq. 1 has none; without it the soft robot would ring forever).
ARM_DAMPING = 0.3
#: [N s/m] viscous damping of each prismatic coordinate: friction of the 12 passive revolutes of
#: the parallelograms, ASSUMPTION (small: a 1 kg platform has a 1 s time constant).
CHAIN_DAMPING = 1.0
#: [rad] arm joint limits (hard stops, ASSUMPTION: well outside the workspace used in 001 §IV).
ARM_LIMITS = (-1.5, 1.5)
#: [m] prismatic limits of p_BoPo_B: x, y in +-0.35 (inside the 1 m frame), z from just above the
#: frame bottom to 0.2 m below the base (ASSUMPTION: stops only reached without constraints).
XY_LIMIT = 0.35
Z_LIMITS = (-0.94, -0.2)


def _f(x: float) -> str:
    """A number for the URDF: 12 significant digits (angles exact to 1e-12 rad), -0 as 0."""
    return number(x, 12)


def _inertial(m: float, com: tuple[float, float, float], i: tuple[float, float, float]) -> str:
    return inertial(m, com, i, 12)


def arm_inertia(g: SoftDeltaGeometry) -> tuple[float, float, tuple[float, float, float]]:
    """(mass [kg], com x [m], central inertia (ixx, iyy, izz) [kg m^2]) of an arm link.

    Arm frame: origin on the joint axis, x along the arm to the elbow. Thin rod ARM_MASS plus a
    point ELBOW_MASS at x = L_a.
    """
    la = g.upper_arm_length
    m = ARM_MASS + ELBOW_MASS
    xc = (ARM_MASS * la / 2 + ELBOW_MASS * la) / m
    i_perp = ARM_MASS * la**2 / 12 + ARM_MASS * (la / 2 - xc) ** 2 + ELBOW_MASS * (la - xc) ** 2
    return m, xc, (1e-6, i_perp, i_perp)


def softdelta_urdf(geometry: SoftDeltaGeometry | None = None) -> str:
    """The SoftDelta URDF (no constraints, no payload: :func:`add_softdelta` adds both).

    Leg i joint frame: at s_i = R u_i, rpy = (0, joint_zero_angle, phi_i), so its x points along
    the arm at q = 0 (pi/4 below the base plane); axis -y (= -v_i), so q > 0 lifts the arm and
    theta_i = joint_zero_angle - q_i as in :mod:`workbench.devices.softdelta.kinematics`.
    """
    g = SoftDeltaGeometry() if geometry is None else geometry
    m_arm, xc, i_arm = arm_inertia(g)
    la, r = g.upper_arm_length, g.platform_radius
    out = [
        '<?xml version="1.0"?>\n',
        "<!-- GENERATED by `python -m workbench.devices.softdelta.diagram` from SoftDeltaGeometry; "
        "do\n"
        "     not edit by hand. Sources and assumptions: urdf/softdelta/README.md. SI units.\n"
        "     The forearm parallelograms are distance constraints added in code. -->\n",
        '<robot name="softdelta">\n',
        '  <material name="alu"><color rgba="0.7 0.7 0.75 1"/></material>\n',
        '  <material name="qb"><color rgba="0.15 0.15 0.15 1"/></material>\n',
        '  <material name="plat"><color rgba="0.9 0.5 0.2 1"/></material>\n',
        '  <link name="base">\n'
        + _inertial(1.0, (0, 0, 0), (0.01, 0.01, 0.02))
        + '    <visual name="base_visual">\n'
        f'      <geometry><cylinder radius="{_f(g.base_radius + 0.03)}" length="0.01"/>'
        "</geometry>\n"
        '      <material name="qb"/>\n    </visual>\n  </link>\n',
    ]
    for i, phi in enumerate(g.leg_azimuths, start=1):
        s = (g.base_radius * math.cos(phi), g.base_radius * math.sin(phi), 0.0)
        out.append(
            f'  <link name="leg{i}_arm">\n'
            + _inertial(m_arm, (xc, 0, 0), i_arm)
            + f'    <visual name="leg{i}_arm_visual">\n'
            f'      <origin xyz="{_f(la / 2)} 0 0" rpy="0 {_f(math.pi / 2)} 0"/>\n'
            f'      <geometry><cylinder radius="0.01" length="{_f(la)}"/></geometry>\n'
            '      <material name="alu"/>\n    </visual>\n'
            f'    <visual name="leg{i}_elbow_visual">\n      <origin xyz="{_f(la)} 0 0"/>\n'
            '      <geometry><sphere radius="0.015"/></geometry>\n'
            '      <material name="qb"/>\n    </visual>\n  </link>\n'
            f'  <joint name="leg{i}_joint" type="revolute">\n'
            f'    <parent link="base"/>\n    <child link="leg{i}_arm"/>\n'
            f'    <origin xyz="{_f(s[0])} {_f(s[1])} 0" rpy="0 {_f(g.joint_zero_angle)} '
            f'{_f(phi)}"/>\n'
            '    <axis xyz="0 -1 0"/>\n'
            f'    <limit lower="{_f(ARM_LIMITS[0])}" upper="{_f(ARM_LIMITS[1])}" effort="100" '
            'velocity="100"/>\n'
            f'    <dynamics damping="{_f(ARM_DAMPING)}"/>\n  </joint>\n'
            f'  <transmission name="leg{i}_transmission">\n'
            "    <type>transmission_interface/SimpleTransmission</type>\n"
            f'    <joint name="leg{i}_joint">\n'
            "      <hardwareInterface>EffortJointInterface</hardwareInterface>\n    </joint>\n"
            f'    <actuator name="leg{i}_actuator"/>\n  </transmission>\n'
        )
    chain = [("platform_x", "1 0 0"), ("platform_y", "0 1 0")]
    parent = "base"
    for name, axis in chain:
        out.append(
            f'  <link name="{name}_slider">\n'
            + _inertial(CHAIN_MASS, (0, 0, 0), (CHAIN_INERTIA,) * 3)
            + "  </link>\n"
            f'  <joint name="{name}" type="prismatic">\n    <parent link="{parent}"/>\n'
            f'    <child link="{name}_slider"/>\n    <axis xyz="{axis}"/>\n'
            f'    <limit lower="{_f(-XY_LIMIT)}" upper="{_f(XY_LIMIT)}" effort="0" '
            'velocity="100"/>\n'
            f'    <dynamics damping="{_f(CHAIN_DAMPING)}"/>\n  </joint>\n'
        )
        parent = f"{name}_slider"
    i_plat = PLATFORM_MASS * r**2 / 4  # thin disc of radius r, ASSUMPTION
    out.append(
        '  <link name="platform">\n'
        + _inertial(PLATFORM_MASS, (0, 0, 0), (i_plat, i_plat, 2 * i_plat))
        + '    <visual name="platform_visual">\n'
        f'      <geometry><cylinder radius="{_f(r)}" length="0.01"/></geometry>\n'
        '      <material name="plat"/>\n    </visual>\n  </link>\n'
        '  <joint name="platform_z" type="prismatic">\n'
        f'    <parent link="{parent}"/>\n    <child link="platform"/>\n'
        '    <axis xyz="0 0 1"/>\n'
        f'    <limit lower="{_f(Z_LIMITS[0])}" upper="{_f(Z_LIMITS[1])}" effort="0" '
        'velocity="100"/>\n'
        f'    <dynamics damping="{_f(CHAIN_DAMPING)}"/>\n  </joint>\n'
    )
    out.append("</robot>\n")
    return "".join(out)


def write_softdelta_urdf(path: Path | None = None) -> Path:
    """Write :func:`softdelta_urdf` (default geometry) to ``urdf/softdelta/softdelta.urdf``."""
    from workbench.core import atomic
    from workbench.core.paths import model_dir

    target = model_dir() / "softdelta" / "softdelta.urdf" if path is None else Path(path)
    return atomic.write_text(target, softdelta_urdf())


# ------------------------------------------------------------------------------------ config


def _positive(name: str, value: float, unit: str, allow_zero: bool = False) -> None:
    ok = isinstance(value, (int, float)) and math.isfinite(value)
    ok = ok and (value >= 0.0 if allow_zero else value > 0.0)
    if not ok:
        bound = "[0, inf)" if allow_zero else "(0, inf)"
        raise ValueError(f"SoftDeltaConfig.{name} = {value!r} {unit} must be finite in {bound}.")


@dataclass(frozen=True)
class SoftDeltaConfig:
    """Everything ``build_softdelta_diagram`` needs (SI units; validated on construction).

    Attributes:
        robot: "soft" (three qbmove Advanced VSAs, 001 §III-B) or "rigid" (Maxon DCX22S +
            GPX22HP 231:1 under PID, 001 §IV-A.2).
        time_step: [s] discrete SAP plant step (also the VSA motor update period).
        preset: [rad] qbmove preset p >= 0 (theta1 - theta2 = 2 p); 0 is "soft" (001 §IV-A).
        gripper_mass: [kg] Pisa/IIT SoftGripper, 590 g (001 §III-A).
        sensor_mass: [kg] ATI mini 45 F/T sensor, 91.7 g (001 §IV-A.2).
        payload_offset: [m] payload centre of mass below the platform origin. ASSUMPTION: half
            the tool length (it does not affect the statics: the platform only translates).
        geometry: the SoftDeltaGeometry (kinematics of both robots, 001 §IV-A.2 "equal size").
        qbmove: QbMoveParams of the three VSAs.
        kp: [N m/rad] rigid joint proportional gain. ASSUMPTION "stiff PID": 300 N m/rad, ~3x
            the qbmove's maximum tangent stiffness (99 N m/rad), 3 mrad error per N m.
        kd: [N m s/rad] rigid joint derivative gain. ASSUMPTION: ~critical for the ~0.06 kg m^2
            reflected platform inertia (2 sqrt(300 * 0.06) = 8.5).
        motor_rated_torque: [N m] DCX22S continuous torque at the 231:1 output. ASSUMPTION:
            ~10 mN m motor (15 W class, same power as the qbmove, 001 §IV-A.2) x 231 x 0.7
            (4-stage gearhead efficiency) = 1.6 N m. Recorded only.
        motor_peak_torque: [N m] effort limit of the rigid joints. ASSUMPTION: the GPX22HP's
            ~3 N m intermittent output torque.
        motor_speed_limit: [rad/s] DCX22S no-load ~10,000 rpm / 231 = 4.5 rad/s. ASSUMPTION;
            recorded (a PD set point is not speed-limited here).
        displacement_rig: add the static-displacement rig (001 §IV-B validation): PD-controlled
            JointActuators on the platform's x, y, z coordinates (implicit under SAP), exported
            input "rig_position" (3) p_BoPo_B set point [m] and output "rig_force" (3) [N], the
            force the rig applies on the platform, expressed in B (= W up to the base offset).
        rig_stiffness: [N/m] rig PD proportional gain (default 1e5: 0.1 mm error at 10 N; the
            error does not matter, the rig reports the actual position).
        rig_damping: [N s/m] rig PD derivative gain (default 1e3, ~1.6x critical for the
            ~1 kg platform + payload + reflected arm inertia: 2 sqrt(1e5 * 1) = 632).
    """

    robot: str = "soft"
    time_step: float = 1e-3
    preset: float = 0.0
    gripper_mass: float = GRIPPER_MASS
    sensor_mass: float = FT_SENSOR_MASS
    payload_offset: float = 0.1
    geometry: SoftDeltaGeometry = field(default_factory=SoftDeltaGeometry)
    qbmove: QbMoveParams = field(default_factory=QbMoveParams)
    kp: float = 300.0
    kd: float = 8.0
    motor_rated_torque: float = 1.6
    motor_peak_torque: float = 3.0
    motor_speed_limit: float = 4.5
    displacement_rig: bool = False
    rig_stiffness: float = 1e5
    rig_damping: float = 1e3

    def __post_init__(self) -> None:
        if self.robot not in ROBOTS:
            raise ValueError(f"SoftDeltaConfig.robot = {self.robot!r}; expected one of {ROBOTS}.")
        _positive("time_step", self.time_step, "s")
        if self.time_step > 1e-2:
            raise ValueError(
                f"SoftDeltaConfig.time_step = {self.time_step!r} s must be <= 1e-2 s (1e-3 s "
                "is the tested step of the explicit VSA spring)."
            )
        for name in ("gripper_mass", "sensor_mass", "payload_offset", "kd"):
            _positive(name, getattr(self, name), "SI", allow_zero=True)
        if not isinstance(self.displacement_rig, bool):
            raise ValueError(
                f"SoftDeltaConfig.displacement_rig = {self.displacement_rig!r} must be a bool."
            )
        names = ("kp", "motor_rated_torque", "motor_peak_torque", "motor_speed_limit")
        for name in (*names, "rig_stiffness", "rig_damping"):
            _positive(name, getattr(self, name), "SI")
        pmax = self.qbmove.max_preset
        if not (isinstance(self.preset, (int, float)) and 0.0 <= self.preset <= pmax):
            raise ValueError(
                f"SoftDeltaConfig.preset = {self.preset!r} rad must be in [0, {pmax:.4g}] rad "
                "(0 = soft, 001 §IV-A; the qbmove saturates its preset at 83.5 N m/rad)."
            )

    @property
    def payload_mass(self) -> float:
        """[kg] gripper + F/T sensor carried by the platform (001 §III-A, §IV-A.2)."""
        return self.gripper_mass + self.sensor_mass


# ----------------------------------------------------------------------------------- handles


@dataclass(frozen=True)
class SoftDeltaHandles:
    """What ``add_softdelta`` adds to a plant.

    Attributes:
        model_instance: the SoftDelta model instance.
        arm_joints: the three actuated revolute joints (q_i of 001 §III-B), leg order.
        platform_joints: the prismatic x, y, z joints (positions p_BoPo_B [m]).
        platform_frame: body frame P of the platform (origin = platform centre, parallel to B).
        base_frame: body frame B of the base (origin at the base centre, welded at base_height).
        elbow_frames: frames at the elbow points e_i, fixed on the arms.
        constraint_ids: the three distance constraints (forearms).
        payload_body: the welded payload (gripper + F/T sensor) body.
    """

    model_instance: ModelInstanceIndex
    arm_joints: tuple[Joint, ...]
    platform_joints: tuple[Joint, ...]
    platform_frame: object
    base_frame: object
    elbow_frames: tuple[object, ...]
    constraint_ids: tuple[object, ...]
    payload_body: object


def add_softdelta(plant: MultibodyPlant, config: SoftDeltaConfig) -> SoftDeltaHandles:
    """Add the SoftDelta (base welded at X_WB = (0, 0, base_height)) to an unfinalized SAP plant.

    Loads the model (the package URL for the default geometry, else the generated text), welds a
    point-mass payload to the platform and adds the three forearm distance constraints: elbow
    point (L_a, 0, 0) of arm i to platform point r u_i, distance L_b (rigid, SAP).
    """
    if plant.is_finalized():
        raise ValueError("add_softdelta needs an unfinalized plant.")
    g = config.geometry
    parser = make_parser(plant)
    if g == SoftDeltaGeometry():
        (instance,) = parser.AddModels(url=SOFTDELTA_URL)
    else:
        (instance,) = parser.AddModelsFromString(softdelta_urdf(g), "urdf")
    base = plant.GetBodyByName("base", instance)
    X_WB = RigidTransform([0.0, 0.0, g.base_height])
    plant.WeldFrames(plant.world_frame(), base.body_frame(), X_WB)
    platform = plant.GetBodyByName("platform", instance)
    payload = plant.AddRigidBody(
        "payload",
        instance,
        SpatialInertia.SolidSphereWithMass(max(config.payload_mass, 1e-9), 0.04),
    )
    plant.WeldFrames(
        platform.body_frame(), payload.body_frame(), RigidTransform([0, 0, -config.payload_offset])
    )
    arms = tuple(plant.GetJointByName(f"leg{i}_joint", instance) for i in (1, 2, 3))
    chain = tuple(plant.GetJointByName(f"platform_{a}", instance) for a in "xyz")
    elbows = []
    ids = []
    for i, (joint, phi) in enumerate(zip(arms, g.leg_azimuths, strict=True), start=1):
        arm = joint.child_body()
        elbows.append(
            plant.AddFrame(
                _fixed_frame(f"leg{i}_elbow", arm.body_frame(), [g.upper_arm_length, 0, 0])
            )
        )
        p_PQ = [g.platform_radius * math.cos(phi), g.platform_radius * math.sin(phi), 0.0]
        ids.append(
            plant.AddDistanceConstraint(
                arm, [g.upper_arm_length, 0.0, 0.0], platform, p_PQ, g.forearm_length
            )
        )
    return SoftDeltaHandles(
        model_instance=instance,
        arm_joints=arms,
        platform_joints=chain,
        platform_frame=platform.body_frame(),
        base_frame=base.body_frame(),
        elbow_frames=tuple(elbows),
        constraint_ids=tuple(ids),
        payload_body=payload,
    )


def _fixed_frame(name: str, parent: object, p: list[float]) -> object:
    from pydrake.multibody.tree import FixedOffsetFrame

    return FixedOffsetFrame(name, parent, RigidTransform(p))


# ----------------------------------------------------------------------------------- systems


class PlatformForce(LeafSystem):
    """External force on the platform origin, for static-displacement tests.

    .. pydrake_system::
        name: PlatformForce
        input_ports:
        - force
        output_ports:
        - spatial_forces

    ``force`` (3) [N] f_Po_W applied at the platform origin Po, expressed in W (no torque: the
    prismatic chain would absorb it). ``spatial_forces``: list of ExternallyAppliedSpatialForce
    for the plant's applied_spatial_force input.
    """

    def __init__(self, body_index: object) -> None:
        super().__init__()
        self._body = body_index
        self._force_port = self.DeclareVectorInputPort("force", 3)
        self.DeclareAbstractOutputPort(
            "spatial_forces",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc,
        )

    def _calc(self, context: Context, output: AbstractValue) -> None:
        f = np.asarray(self._force_port.Eval(context), dtype=float)
        item = ExternallyAppliedSpatialForce()
        item.body_index = self._body
        item.p_BoBq_B = np.zeros(3)
        item.F_Bq_W = SpatialForce(np.zeros(3), f)
        output.set_value([item])


# ----------------------------------------------------------------------------------- diagram


@dataclass
class SoftDeltaDiagram:
    """The built SoftDelta diagram and named handles.

    Exported inputs: "equilibrium_preset" (soft, 6: (q_eq_i, p_i) [rad] per leg) or
    "desired_state" (rigid, 6: q_d [rad], v_d [rad/s]); "platform_force" (3) [N] in W.
    Exported outputs: "joint_state" (6: q [rad], v [rad/s] of the arms), "platform_position"
    (3) p_BoPo_B [m], "joint_stiffness" (3) [N m/rad] (VSA sigma, or Kp for rigid),
    "joint_torque" (3) [N m] actuator torque on the arms, "plant_state". With
    ``displacement_rig``: input "rig_position" (3) [m], output "rig_force" (3) [N].

    Attributes:
        diagram, plant, scene_graph: the Diagram, the SAP plant, its SceneGraph.
        delta: SoftDeltaHandles.
        config: the SoftDeltaConfig.
        vsa: the QbMoveVSA ("soft") or None.
        joint_log, platform_log, torque_log, stiffness_log: VectorLogSinks of the exported
            outputs of the same names.
        visualizer: MeshcatVisualizer or None.
    """

    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: SceneGraph
    delta: SoftDeltaHandles
    config: SoftDeltaConfig
    vsa: QbMoveVSA | None
    joint_log: VectorLogSink
    platform_log: VectorLogSink
    torque_log: VectorLogSink
    stiffness_log: VectorLogSink
    visualizer: MeshcatVisualizer | None = None

    def port(self, name: str) -> OutputPort:
        """An exported output port by name."""
        return self.diagram.GetOutputPort(name)

    def command(self, q_eq: np.ndarray | float, preset: float | None = None) -> np.ndarray:
        """The 6-vector for "equilibrium_preset" (soft) or "desired_state" (rigid, v_d = 0)."""
        q = np.broadcast_to(np.asarray(q_eq, dtype=float), (3,))
        if self.config.robot == "rigid":
            return np.concatenate([q, np.zeros(3)])
        p = self.config.preset if preset is None else preset
        return np.column_stack([q, np.full(3, p)]).ravel()

    def set_initial_state(self, context: Context, q: np.ndarray | float) -> None:
        """Set arms to ``q`` [rad], the platform to forward(q) (constraints satisfied), zero
        velocities and, for "soft", the motors at q +- preset (unloaded at the joints)."""
        q_arm, p = initial_state(self.config, q)
        plant_context = self.plant.GetMyMutableContextFromRoot(context)
        for joint, qi in zip(self.delta.arm_joints, q_arm, strict=True):
            joint.set_angle(plant_context, float(qi))
        for joint, pi in zip(self.delta.platform_joints, p, strict=True):
            joint.set_translation(plant_context, float(pi))
        self.plant.SetVelocities(plant_context, np.zeros(self.plant.num_velocities()))
        if self.vsa is not None:
            pre = self.config.preset
            theta = np.column_stack([q_arm + pre, q_arm - pre]).ravel()
            self.vsa.set_motor_angles(self.vsa.GetMyMutableContextFromRoot(context), theta)

    def constraint_violation(self, context: Context) -> float:
        """[m] max_i | |e_i - (p + r u_i)| - L_b | at ``context`` (root)."""
        plant_context = self.plant.GetMyContextFromRoot(context)
        g = self.config.geometry
        worst = 0.0
        for elbow, phi in zip(self.delta.elbow_frames, g.leg_azimuths, strict=True):
            p_WE = elbow.CalcPoseInWorld(plant_context).translation()
            X_WP = self.delta.platform_frame.CalcPoseInWorld(plant_context)
            p_WQ = X_WP.multiply(
                [g.platform_radius * math.cos(phi), g.platform_radius * math.sin(phi), 0.0]
            )
            worst = max(worst, abs(float(np.linalg.norm(p_WE - p_WQ)) - g.forearm_length))
        return worst

    def hold_torque(self, q: np.ndarray | float) -> np.ndarray:
        """[N m] joint torques holding the robot still at arm angles ``q`` against gravity:
        -(g_arm + J^T g_platform) with g from the plant at the consistent configuration and
        J = dp/dq of :func:`softdelta_kinematics.jacobian` (001 §III-B eq. 4)."""
        q_arm, p = initial_state(self.config, q)
        ctx = self.plant.CreateDefaultContext()
        for joint, qi in zip(self.delta.arm_joints, q_arm, strict=True):
            joint.set_angle(ctx, float(qi))
        for joint, pi in zip(self.delta.platform_joints, p, strict=True):
            joint.set_translation(ctx, float(pi))
        tau_g = self.plant.CalcGravityGeneralizedForces(ctx)
        g_arm = np.array([tau_g[j.velocity_start()] for j in self.delta.arm_joints])
        g_plat = np.array([tau_g[j.velocity_start()] for j in self.delta.platform_joints])
        jac = kin.jacobian(q_arm, self.config.geometry)
        return -(g_arm + jac.T @ g_plat)

    def hold_command(self, q: np.ndarray | float) -> np.ndarray:
        """The command that holds the loaded robot still at arm angles ``q`` [rad].

        "soft": "equilibrium_preset" (q_eq_i, p) with q_eq_i solving
        spring_torque(q_i, q_eq + p, q_eq - p) = hold_torque_i (001 eq. 1 against gravity, arms
        included; the spring torque increases with q_eq, so the root is unique). "rigid":
        "desired_state" with q_d = q + hold_torque / Kp, v_d = 0 (the PD torque Kp (q_d - q) is
        then the hold torque at q).

        Raises:
            ValueError: the springs cannot hold the pose within +-1.5 rad of deflection.
        """
        q_arm = np.array(np.broadcast_to(np.asarray(q, dtype=float), (3,)))
        hold = self.hold_torque(q_arm)
        if self.config.robot == "rigid":
            return self.command(q_arm + hold / self.config.kp)
        vp, pre = self.config.qbmove, self.config.preset
        q_eq = np.empty(3)
        for i in range(3):

            def residual(x: float, i: int = i) -> float:
                return float(spring_torque(q_arm[i], x + pre, x - pre, vp)) - float(hold[i])

            lo, hi = q_arm[i] - 1.5, q_arm[i] + 1.5
            if residual(lo) * residual(hi) > 0.0:
                raise ValueError(
                    f"leg {i + 1}: the VSA at preset {pre:g} rad cannot hold {hold[i]:.3g} N m "
                    f"at q = {q_arm[i]:.4g} rad within 1.5 rad of spring deflection."
                )
            q_eq[i] = brentq(residual, lo, hi, xtol=1e-13)
        return self.command(q_eq)


def initial_state(config: SoftDeltaConfig, q: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """(arm angles q [rad] (3,), platform position p_BoPo_B = forward(q) [m] (3,)).

    Raises:
        UnreachablePose, SingularPose: as :func:`softdelta_kinematics.forward`.
        ValueError: q outside the joint stops, or forward(q) outside the prismatic stops.
    """
    q_arm = np.array(np.broadcast_to(np.asarray(q, dtype=float), (3,)))
    if not np.all((q_arm > ARM_LIMITS[0]) & (q_arm < ARM_LIMITS[1])):
        raise ValueError(f"q = {q_arm.tolist()} rad must lie inside the stops {ARM_LIMITS} rad.")
    p = kin.forward(q_arm, config.geometry)
    low = np.array([-XY_LIMIT, -XY_LIMIT, Z_LIMITS[0]])
    high = np.array([XY_LIMIT, XY_LIMIT, Z_LIMITS[1]])
    if not np.all((p > low) & (p < high)):
        raise ValueError(
            f"q = {q_arm.tolist()} rad puts the platform at p_BoPo_B = {p.round(4).tolist()} m, "
            f"outside the prismatic stops [{low.tolist()}, {high.tolist()}] m of the model; "
            "choose joint angles nearer the workspace centre (e.g. the grasp pose -0.2443 rad)."
        )
    return q_arm, p


def _selector(plant: MultibodyPlant, joints: tuple[Joint, ...], with_v: bool) -> np.ndarray:
    nq, nv = plant.num_positions(), plant.num_velocities()
    rows = [j.position_start() for j in joints]
    rows_v = [nq + j.velocity_start() for j in joints] if with_v else []
    sel = np.zeros((len(rows) + len(rows_v), nq + nv))
    for k, c in enumerate(rows + rows_v):
        sel[k, c] = 1.0
    return sel


def _add_rig(
    builder: DiagramBuilder,
    plant: MultibodyPlant,
    delta: SoftDeltaHandles,
    desired: object,
    rigid: bool,
) -> tuple[dict, OutputPort]:
    """Inputs "rig_position" (3) and, for "rigid", "desired_state" (6); the "rig_force" output.

    The instance's desired state is (q_d, v_d) over its actuators in index order (arms, then
    the rig): the rig's q_d = rig_position, v_d = 0; the arms' entries carry the rigid robot's
    (q_d, v_d) or zeros (soft: those actuators have no PD gains).
    """
    indices = plant.GetJointActuatorIndices(delta.model_instance)
    n = len(indices)
    slot = {int(plant.get_joint_actuator(i).joint().index()): k for k, i in enumerate(indices)}
    arm_slots = [slot[int(j.index())] for j in delta.arm_joints]
    rig_slots = [slot[int(j.index())] for j in delta.platform_joints]
    n_in = 9 if rigid else 3
    gain = np.zeros((2 * n, n_in))
    rig_col = 6 if rigid else 0
    for k, s_ in enumerate(rig_slots):
        gain[s_, rig_col + k] = 1.0
    if rigid:
        for k, s_ in enumerate(arm_slots):
            gain[s_, k] = 1.0  # q_d of the arms
            gain[n + s_, 3 + k] = 1.0  # v_d of the arms
    mapper = builder.AddNamedSystem("rig_desired_state", MatrixGain(gain))
    builder.Connect(mapper.get_output_port(), desired)
    if rigid:
        mux = builder.AddNamedSystem("rig_mux", Multiplexer([6, 3]))
        builder.Connect(mux.get_output_port(), mapper.get_input_port())
        inputs = {"desired_state": mux.get_input_port(0), "rig_position": mux.get_input_port(1)}
    else:
        inputs = {"rig_position": mapper.get_input_port()}
    rows = _actuator_rows(plant, delta.platform_joints)
    force = builder.AddNamedSystem(
        "rig_force_selector", MatrixGain(np.eye(plant.num_actuators())[rows])
    )
    builder.Connect(plant.get_net_actuation_output_port(), force.get_input_port())
    return inputs, force.get_output_port()


def add_softdelta_actuation(
    plant: MultibodyPlant, delta: SoftDeltaHandles, config: SoftDeltaConfig
) -> None:
    """Before Finalize: the rigid robot's PD gains and effort limits on the arm actuators, and
    the displacement rig's PD actuators on the platform coordinates (``displacement_rig``).

    Drake allows PD and plain actuators in one model instance; the instance's desired state then
    covers all of them (arms ignored if they have no gains), and the actuation input of a PD
    actuator is a feedforward.
    """
    if plant.is_finalized():
        raise ValueError("add_softdelta_actuation needs an unfinalized plant.")
    if config.robot == "rigid":
        for joint in delta.arm_joints:
            (index,) = [  # (per-instance index lists exist only after Finalize)
                i
                for i in plant.GetJointActuatorIndices()
                if plant.get_joint_actuator(i).joint().index() == joint.index()
            ]
            actuator = plant.get_joint_actuator(index)
            actuator.set_controller_gains(PdControllerGains(p=config.kp, d=config.kd))
            actuator.set_effort_limit(config.motor_peak_torque)
    if config.displacement_rig:
        for joint in delta.platform_joints:
            rig = plant.AddJointActuator(f"{joint.name()}_rig", joint)
            rig.set_controller_gains(
                PdControllerGains(p=config.rig_stiffness, d=config.rig_damping)
            )


@dataclass(frozen=True)
class SoftDeltaPorts:
    """Ports of the SoftDelta systems in a builder (see :func:`wire_softdelta`).

    Attributes:
        inputs: name -> InputPort to connect or export ("equilibrium_preset" (soft) or
            "desired_state" (rigid), "platform_force", "rig_position" with the rig).
        outputs: name -> OutputPort ("joint_state", "platform_position", "joint_stiffness",
            "joint_torque", "rig_force" with the rig).
        vsa: the QbMoveVSA ("soft") or None.
    """

    inputs: dict
    outputs: dict
    vsa: QbMoveVSA | None


def _actuator_rows(plant: MultibodyPlant, joints: tuple[Joint, ...]) -> list[int]:
    """Actuation-vector indices of the actuators on ``joints`` (in that order)."""
    by_joint = {}
    for i in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(i)
        by_joint.setdefault(int(actuator.joint().index()), actuator.input_start())
    return [by_joint[int(j.index())] for j in joints]


def wire_softdelta(
    builder: DiagramBuilder,
    plant: MultibodyPlant,
    delta: SoftDeltaHandles,
    config: SoftDeltaConfig,
    actuation_sources: list | None = None,
    platform_force: bool = True,
) -> SoftDeltaPorts:
    """After Finalize: the SoftDelta's systems around ``plant`` in ``builder``.

    Soft: plant state -> selector -> QbMoveVSA.joint_state; QbMoveVSA.joint_torque -> the arm
    rows of the plant's actuation input (explicit spring; stability number ~0.13 at 1 ms, see
    QbMoveVSA). Rigid: PD JointActuators (set by :func:`add_softdelta_actuation`), implicit.
    The plant's actuation input is driven here by a sum of the VSA torque and
    ``actuation_sources`` [(OutputPort, rows)]: other devices' feedforward into their actuator
    rows (zeros where nobody drives). ``platform_force`` adds the "platform_force" input
    (:class:`PlatformForce`, an abstract output evaluated every step: leave it out where no one
    pushes the platform).
    """
    n_u = plant.num_actuators()
    state = plant.get_state_output_port()
    joint_sel = builder.AddNamedSystem(
        "joint_state_selector", MatrixGain(_selector(plant, delta.arm_joints, True))
    )
    builder.Connect(state, joint_sel.get_input_port())
    plat_sel = builder.AddNamedSystem(
        "platform_selector", MatrixGain(_selector(plant, delta.platform_joints, False))
    )
    builder.Connect(state, plat_sel.get_input_port())
    inputs = {}
    if platform_force:
        force = builder.AddNamedSystem(
            "platform_force",
            PlatformForce(plant.GetBodyByName("platform", delta.model_instance).index()),
        )
        builder.Connect(force.get_output_port(), plant.get_applied_spatial_force_input_port())
        inputs["platform_force"] = force.get_input_port()
    arm_rows = _actuator_rows(plant, delta.arm_joints)
    sources = list(actuation_sources or [])
    vsa = None
    if config.robot == "soft":
        vsa = builder.AddNamedSystem(
            "qbmove_vsa",
            QbMoveVSA(config.qbmove, 3, config.time_step, equilibrium_preset_input=True),
        )
        builder.Connect(joint_sel.get_output_port(), vsa.get_joint_state_input_port())
        sources.insert(0, (vsa.get_joint_torque_output_port(), arm_rows))
        inputs["equilibrium_preset"] = vsa.get_command_input_port()
        torque = vsa.get_joint_torque_output_port()
        stiffness = vsa.get_joint_stiffness_output_port()
    else:
        arm_effort = builder.AddNamedSystem("arm_effort", MatrixGain(np.eye(n_u)[arm_rows]))
        builder.Connect(plant.get_net_actuation_output_port(), arm_effort.get_input_port())
        torque = arm_effort.get_output_port()
        stiffness = builder.AddNamedSystem(
            "pd_stiffness", ConstantVectorSource(np.full(3, config.kp))
        ).get_output_port()
    if sources:
        sizes = [port.size() for port, _ in sources]
        mux = builder.AddNamedSystem("actuation_sources", Multiplexer(sizes))
        gain = np.zeros((n_u, sum(sizes)))
        col = 0
        for k, (port, rows) in enumerate(sources):
            builder.Connect(port, mux.get_input_port(k))
            for j, row in enumerate(rows):
                gain[row, col + j] = 1.0
            col += port.size()
        pad = builder.AddNamedSystem("actuation", MatrixGain(gain))
        builder.Connect(mux.get_output_port(), pad.get_input_port())
        builder.Connect(pad.get_output_port(), plant.get_actuation_input_port())
    desired = plant.get_desired_state_input_port(delta.model_instance)
    outputs = {
        "joint_state": joint_sel.get_output_port(),
        "platform_position": plat_sel.get_output_port(),
        "joint_stiffness": stiffness,
        "joint_torque": torque,
    }
    if config.displacement_rig:
        rig_inputs, rig_force = _add_rig(builder, plant, delta, desired, config.robot == "rigid")
        inputs.update(rig_inputs)
        outputs["rig_force"] = rig_force
    elif config.robot == "rigid":
        inputs["desired_state"] = desired
    return SoftDeltaPorts(inputs=inputs, outputs=outputs, vsa=vsa)


def build_softdelta_diagram(
    config: SoftDeltaConfig | None = None, meshcat: Meshcat | None = None
) -> SoftDeltaDiagram:
    """Build the SoftDelta ("soft") or Rigid Delta ("rigid") diagram (001 §III-B, §IV-A.2):
    :func:`add_softdelta`, :func:`add_softdelta_actuation`, Finalize, :func:`wire_softdelta`,
    with every input and output of the ports exported under its name (+ "plant_state")."""
    config = SoftDeltaConfig() if config is None else config
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=config.time_step, discrete_contact_approximation="sap"),
        builder,
    )
    delta = add_softdelta(plant, config)
    add_softdelta_actuation(plant, delta, config)
    plant.Finalize()
    ports = wire_softdelta(builder, plant, delta, config)
    for name, port in ports.inputs.items():
        builder.ExportInput(port, name)
    for name, port in ports.outputs.items():
        builder.ExportOutput(port, name)
    builder.ExportOutput(plant.get_state_output_port(), "plant_state")
    logs = {
        name: LogVectorOutput(ports.outputs[name], builder)
        for name in ("joint_state", "platform_position", "joint_torque", "joint_stiffness")
    }
    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    diagram.set_name(f"softdelta_{config.robot}")
    return SoftDeltaDiagram(
        diagram=diagram,
        plant=plant,
        scene_graph=scene_graph,
        delta=delta,
        config=config,
        vsa=ports.vsa,
        joint_log=logs["joint_state"],
        platform_log=logs["platform_position"],
        torque_log=logs["joint_torque"],
        stiffness_log=logs["joint_stiffness"],
        visualizer=visualizer,
    )


if __name__ == "__main__":
    print(write_softdelta_urdf())
