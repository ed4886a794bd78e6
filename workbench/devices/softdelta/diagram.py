"""SoftDelta and its rigid counterpart as SAP MultibodyPlants (001 §III-B, §IV-A.2).

``add_softdelta`` loads the model of :mod:`workbench.devices.softdelta.model`, welds the point
payload to the platform and adds the three forearm distance constraints (elbow point to platform
joint point, length L_b, SAP); ``add_softdelta_actuation`` gives the rigid robot its PD gains;
``wire_softdelta`` adds the actuation systems around the finalized plant;
``build_softdelta_diagram`` is the robot alone, exporting its ports as ``softdelta.<name>``.
A test rig (e.g. :mod:`workbench.devices.softdelta.rigs.displacement`) joins through the
:class:`SoftDeltaRig` hook, so this module imports no rig.

Actuation: "soft" = three QbMoveVSA (001 §III-B eq. 1) whose explicit spring torque enters the
plant's actuation input; "rigid" = Maxon DCX22S + GPX22HP 231:1 (001 §IV-A.2) as JointActuators
with stiff PD gains (implicit under SAP), effort-limited at the gearhead output. The board's PID
is modelled as PD (ASSUMPTION, ``urdf/softdelta/README.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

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
from workbench.core.quantity import choice, part, quantity, relation, validate
from workbench.devices.softdelta import kinematics as kin
from workbench.devices.softdelta.model import (
    ARM_LIMITS,
    SOFTDELTA_URL,
    XY_LIMIT,
    Z_LIMITS,
    softdelta_urdf,
)
from workbench.devices.softdelta.params.delta import (
    FT_SENSOR_MASS,
    GRIPPER_MASS,
    SoftDeltaGeometry,
)
from workbench.devices.softdelta.params.qbmove import QbMoveParams, spring_torque
from workbench.devices.softdelta.systems.qbmove_vsa import QbMoveVSA

__all__ = [
    "ROBOTS",
    "PlatformForce",
    "SoftDeltaConfig",
    "SoftDeltaDiagram",
    "SoftDeltaHandles",
    "SoftDeltaPorts",
    "SoftDeltaRig",
    "actuator_rows",
    "add_softdelta",
    "add_softdelta_actuation",
    "build_softdelta_diagram",
    "initial_state",
    "wire_softdelta",
]

ROBOTS = ("soft", "rigid")

# ------------------------------------------------------------------------------------ config


@dataclass(frozen=True)
class SoftDeltaConfig:
    """What the SoftDelta is: robot, actuation, payload (SI units; validated on construction).

    A test rig's settings are not here: they belong to the rig (e.g.
    :class:`workbench.devices.softdelta.rigs.displacement.DisplacementRigConfig`).

    Attributes:
        robot: "soft" (three qbmove Advanced VSAs, 001 §III-B) or "rigid" (Maxon DCX22S +
            GPX22HP 231:1 under PID, 001 §IV-A.2).
        time_step: [s] discrete SAP plant step (also the VSA motor update period).
        preset: [rad] qbmove preset p in [0, qbmove.max_preset] (theta1 - theta2 = 2 p).
        gripper_mass, sensor_mass: [kg] point payload carried by the platform.
        payload_offset: [m] payload centre of mass below the platform origin.
        geometry: the SoftDeltaGeometry (kinematics of both robots, 001 §IV-A.2 "equal size").
        qbmove: QbMoveParams of the three VSAs.
        kp, kd: rigid joint PD gains [N m/rad], [N m s/rad].
        motor_rated_torque, motor_peak_torque: [N m] rigid drive at the 231:1 output (the peak
            is the effort limit; the rated torque is recorded only).
        motor_speed_limit: [rad/s] rigid drive output speed (recorded; a PD set point is not
            speed-limited here).
    """

    robot: str = choice(
        "soft", ROBOTS, source="001 §III-B (soft: qbmove VSAs), §IV-A.2 (rigid: Maxon + PID)"
    )
    time_step: float = quantity(
        1e-3,
        unit="s",
        low=0.0,
        high=1e-2,
        low_open=True,
        source="ASSUMPTION: 1e-3 s is the tested step of the explicit VSA spring",
    )
    preset: float = quantity(
        0.0,
        unit="rad",
        low=0.0,
        source="001 §IV-A (0 = soft); at most QbMoveParams.max_preset (83.5 N m/rad)",
    )
    gripper_mass: float = quantity(
        GRIPPER_MASS, unit="kg", low=0.0, source="001 §III-A (Pisa/IIT SoftGripper, 590 g)"
    )
    sensor_mass: float = quantity(
        FT_SENSOR_MASS, unit="kg", low=0.0, source="001 §IV-A.2 (ATI mini 45, 91.7 g)"
    )
    payload_offset: float = quantity(
        0.1,
        unit="m",
        low=0.0,
        source="ASSUMPTION: half the tool length (no effect on the statics: the platform only "
        "translates)",
    )
    geometry: SoftDeltaGeometry = part(SoftDeltaGeometry, source="001 §IV-A.2 (equal size)")
    qbmove: QbMoveParams = part(QbMoveParams, source="001 §III-B eq. 1, Fig. 4d")
    kp: float = quantity(
        300.0,
        unit="N m/rad",
        low=0.0,
        low_open=True,
        source="ASSUMPTION 'stiff PID': ~3x the qbmove's maximum tangent stiffness (99 N m/rad), "
        "3 mrad error per N m",
    )
    kd: float = quantity(
        8.0,
        unit="N m s/rad",
        low=0.0,
        source="ASSUMPTION: ~critical for the ~0.06 kg m^2 reflected platform inertia "
        "(2 sqrt(300 * 0.06) = 8.5)",
    )
    motor_rated_torque: float = quantity(
        1.6,
        unit="N m",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: ~10 mN m DCX22S (15 W class, 001 §IV-A.2) x 231 x 0.7 (4-stage "
        "gearhead efficiency); recorded only",
    )
    motor_peak_torque: float = quantity(
        3.0,
        unit="N m",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: the GPX22HP's ~3 N m intermittent output torque (effort limit)",
    )
    motor_speed_limit: float = quantity(
        4.5,
        unit="rad/s",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: DCX22S no-load ~10,000 rpm / 231; recorded only",
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _preset_below_saturation(self) -> str | None:
        pmax = self.qbmove.max_preset
        if self.preset <= pmax:
            return None
        return (
            f"preset = {self.preset!r} rad must be in [0, {pmax:.4g}] rad (0 = soft, 001 §IV-A; "
            f"the qbmove saturates its preset at {self.qbmove.stiffness_max:g} N m/rad)."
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

    Exported inputs (all named ``softdelta.<name>``): "equilibrium_preset" (soft, 6:
    (q_eq_i, p_i) [rad] per leg) or "desired_state" (rigid, 6: q_d [rad], v_d [rad/s]);
    "platform_force" (3) [N] in W. Exported outputs: "joint_state" (6: q [rad], v [rad/s] of the
    arms), "platform_position" (3) p_BoPo_B [m], "joint_stiffness" (3) [N m/rad] (VSA sigma, or
    Kp for rigid), "joint_torque" (3) [N m] actuator torque on the arms, "plant_state". A rig
    adds its own ports under its own name (e.g. "displacement_rig.force").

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
        """An exported output port by its full name, e.g. ``"softdelta.joint_state"``."""
        return self.diagram.GetOutputPort(name)

    def command(self, q_eq: np.ndarray | float, preset: float | None = None) -> np.ndarray:
        """The 6-vector for "softdelta.equilibrium_preset" (soft) or "softdelta.desired_state"
        (rigid, v_d = 0)."""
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


def add_softdelta_actuation(
    plant: MultibodyPlant, delta: SoftDeltaHandles, config: SoftDeltaConfig
) -> None:
    """Before Finalize: the rigid robot's PD gains and effort limits on the arm actuators.

    Drake allows PD and plain actuators in one model instance (a rig may add PD actuators on
    the platform coordinates); the instance's desired state then covers all of them (arms
    ignored if they have no gains), and the actuation input of a PD actuator is a feedforward.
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


@dataclass(frozen=True)
class SoftDeltaPorts:
    """Ports of the SoftDelta systems in a builder (see :func:`wire_softdelta`), by their
    exported names.

    Attributes:
        inputs: name -> InputPort to connect or export ("softdelta.equilibrium_preset" (soft)
            or "softdelta.desired_state" (rigid), "softdelta.platform_force").
        outputs: name -> OutputPort ("softdelta.joint_state", "softdelta.platform_position",
            "softdelta.joint_stiffness", "softdelta.joint_torque").
        vsa: the QbMoveVSA ("soft") or None.
    """

    inputs: dict
    outputs: dict
    vsa: QbMoveVSA | None


def actuator_rows(plant: MultibodyPlant, joints: tuple[Joint, ...]) -> list[int]:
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
    rows (zeros where nobody drives). ``platform_force`` adds the "softdelta.platform_force" input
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
        inputs["softdelta.platform_force"] = force.get_input_port()
    arm_rows = actuator_rows(plant, delta.arm_joints)
    sources = list(actuation_sources or [])
    vsa = None
    if config.robot == "soft":
        vsa = builder.AddNamedSystem(
            "qbmove_vsa",
            QbMoveVSA(config.qbmove, 3, config.time_step, equilibrium_preset_input=True),
        )
        builder.Connect(joint_sel.get_output_port(), vsa.get_joint_state_input_port())
        sources.insert(0, (vsa.get_joint_torque_output_port(), arm_rows))
        inputs["softdelta.equilibrium_preset"] = vsa.get_command_input_port()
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
    outputs = {
        "softdelta.joint_state": joint_sel.get_output_port(),
        "softdelta.platform_position": plat_sel.get_output_port(),
        "softdelta.joint_stiffness": stiffness,
        "softdelta.joint_torque": torque,
    }
    if config.robot == "rigid":
        inputs["softdelta.desired_state"] = plant.get_desired_state_input_port(delta.model_instance)
    return SoftDeltaPorts(inputs=inputs, outputs=outputs, vsa=vsa)


class SoftDeltaRig(Protocol):
    """A test rig built into the SoftDelta's diagram by :func:`build_softdelta_diagram`.

    ``add_to_plant`` runs before Finalize, after :func:`add_softdelta_actuation` (e.g. PD
    actuators on the platform coordinates); ``wire`` runs after :func:`wire_softdelta` and
    returns the ports to export: the SoftDelta's, updated where the rig takes one over (e.g. the
    instance's desired state), plus the rig's own under the rig's name.
    """

    def add_to_plant(self, plant: MultibodyPlant, delta: SoftDeltaHandles) -> None: ...

    def wire(
        self,
        builder: DiagramBuilder,
        plant: MultibodyPlant,
        delta: SoftDeltaHandles,
        ports: SoftDeltaPorts,
    ) -> SoftDeltaPorts: ...


def build_softdelta_diagram(
    config: SoftDeltaConfig | None = None,
    meshcat: Meshcat | None = None,
    rig: SoftDeltaRig | None = None,
) -> SoftDeltaDiagram:
    """Build the SoftDelta ("soft") or Rigid Delta ("rigid") diagram (001 §III-B, §IV-A.2):
    :func:`add_softdelta`, :func:`add_softdelta_actuation`, the ``rig``'s actuators, Finalize,
    :func:`wire_softdelta` and the ``rig``'s systems, with every port exported under its name
    (+ "softdelta.plant_state")."""
    config = SoftDeltaConfig() if config is None else config
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=config.time_step, discrete_contact_approximation="sap"),
        builder,
    )
    delta = add_softdelta(plant, config)
    add_softdelta_actuation(plant, delta, config)
    if rig is not None:
        rig.add_to_plant(plant, delta)
    plant.Finalize()
    ports = wire_softdelta(builder, plant, delta, config)
    if rig is not None:
        ports = rig.wire(builder, plant, delta, ports)
    for name, port in ports.inputs.items():
        builder.ExportInput(port, name)
    for name, port in ports.outputs.items():
        builder.ExportOutput(port, name)
    builder.ExportOutput(plant.get_state_output_port(), "softdelta.plant_state")
    logs = {
        name: LogVectorOutput(ports.outputs[f"softdelta.{name}"], builder)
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
