"""FROG digital twin: the model, its cable, spool motor, flexures and grasp modes (004 §II).

``add_frog`` loads ``package://workbench_models/frog/frog.urdf`` into a plant and sets the flexure
PD gains; ``build_frog_diagram`` wires the whole gripper:

    plant state --> CableTendon --generalized_force--> plant
    SpoolMotor --spool_position/velocity--> CableTendon --tension[0]--> SpoolMotor
    CableTendon --cable_position--> GraspModeController --tension_limit--> SpoolMotor
    flexures: PD JointActuators (Kp = stiffness, implicit under SAP) with desired positions from
    MaxwellJoints.pd_target (``flexure="maxwell"``) or constant rest angles (``"spring"``).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import (
    AddContactMaterial,
    Meshcat,
    MeshcatVisualizer,
    ProximityProperties,
    SceneGraph,
)
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    Joint,
    ModelInstanceIndex,
    PdControllerGains,
    PrismaticJoint,
    QuaternionFloatingJoint,
    SpatialInertia,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import (
    BasicVector,
    Context,
    Diagram,
    DiagramBuilder,
    LeafSystem,
    OutputPort,
)
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Demultiplexer,
    LogVectorOutput,
    MatrixGain,
    Multiplexer,
    VectorLogSink,
)

from workbench.core.models import make_parser
from workbench.devices.frog.model import FrogGeometry
from workbench.devices.frog.params.flexure import (
    FROG_DISTAL_FLEXURE,
    FROG_PROXIMAL_FLEXURE,
    MaxwellParams,
)
from workbench.devices.frog.params.gripper import FrogParams
from workbench.devices.frog.systems.cable_tendon import CableTendon, GuidePoint
from workbench.devices.frog.systems.grasp_mode_controller import MODES, GraspModeController
from workbench.devices.frog.systems.maxwell_joint import MaxwellJoints
from workbench.devices.frog.systems.spool_motor import SpoolMotor
from workbench.physics.crosshead import CrossheadTrajectory
from workbench.physics.object_shapes import object_shape
from workbench.physics.objects import ObjectSpec

__all__ = [
    "FLEXURES",
    "GRASP_DIAMETER_RANGE",
    "MOUNTS",
    "FingerContactForces",
    "FrogConfig",
    "FrogDiagram",
    "FrogHandles",
    "add_frog",
    "build_frog_diagram",
    "central_object_position",
    "object_grasp_width",
    "placement_height",
]

FROG_URL = "package://workbench_models/frog/frog.urdf"
FLEXURES = ("maxwell", "spring")
#: [m] min and ideal max grasp diameter, 004 §II-A (38 mm, 130 mm; 110 mm practical).
GRASP_DIAMETER_RANGE = (38e-3, 130e-3)
OBJECT_STIFFNESS = 1.0e6  # [N/m] ASSUMPTION: a rigid test object (3D-printed/metal fixture)
#: How the grasp object is held: "weld" (fixed fixture), "pull" (vertical crosshead of a tension
#: tester, 004 §III-A Fig. 6a), "free" (a free body, locked until the rig releases it).
MOUNTS = ("weld", "pull", "free")
#: [N/m] crosshead PD stiffness: ASSUMPTION, a stiff load train (2.5 mm lag at the 250 N limit of
#: 004 §III-A); implicit under SAP, so it is stable at the 1 ms step whatever the object mass.
PULL_STIFFNESS = 1.0e5
SUPPORTED_SHAPES = ("sphere", "cylinder", "box", "prism")


def object_grasp_width(obj: ObjectSpec) -> float:
    """[m] the width FROG's range limits apply to: ``obj.grasp_width``, except for a prism, whose
    corners meet the fingers first: its circumscribed diameter 2 a / sqrt(3) (004 §III-A)."""
    if obj.shape == "prism":
        return 2 * obj.size[0] / math.sqrt(3)
    return obj.grasp_width


# ------------------------------------------------------------------------------------ config


@dataclass(frozen=True)
class FrogConfig:
    """Everything ``build_frog_diagram`` needs (SI units; validated on construction).

    Attributes:
        time_step: [s] discrete SAP plant step (also the motor's control period).
        mode: "hard" (f = f_max) or "soft" (f = f_nc(p) + c + eps), 004 §II-C.
        closing_speed: [rad/s] spool speed (2 pi rad/s, 004 §II-B).
        spool_radius: [m] 11.5 mm, 004 §II-A.
        f_max: [N] hard-grasp tension, 004 §II-C.
        offset: c [N] soft-mode offset, 004 §II-C.
        epsilon: eps [N] soft-mode grasp-force margin, 004 §II-C.
        f_nc_position, f_nc_tension: the no-contact closing table f_nc(p) ([m], [N]); required
            for the soft mode (measure it with ``workbench.devices.frog.rigs.closing``).
        cable_stiffness: k_c [N/m] effective series stiffness of cable + Bowden + guides.
            ASSUMPTION, limited by the explicit coupling (see urdf/frog/README.md).
        cable_damping: c_c [N s/m] while taut. ASSUMPTION.
        initial_slack: [m] slack of the cable at the open pose (no tension at the start).
        motor_gain: beta [-] of the spool's tension-limit step (SpoolMotor).
        flexure: "maxwell" (MaxwellJoints, 004 §II-B) or "spring" (linear stand-in).
        proximal_flexure, distal_flexure: MaxwellParams of the flexures (004 §II-B).
        spring_stiffness: [N m/rad] stand-in stiffness (both joints) for ``flexure="spring"``;
            None uses the flexures' relaxed stiffness k_eq.
        flexure_damping: [N m s/rad] PD damping of each flexure (implicit). ASSUMPTION.
        params: FROG planar parameters (capstan mu, theta; l1, l2, l3; finger count).
        geometry: model geometry (must match the committed URDF: only the default is loaded).
        grasp_object: an object to grasp (sphere, cylinder or box), held by a fixture (welded)
            like the holding-force tests of 004 §III-A; None for no object.
        object_position: [m] p_WO of the object's centroid; None places it centrally at the
            distal-pad height (:func:`central_object_position`).
        object_rpy: [rad] roll-pitch-yaw of the object in W.
        object_stiffness: [N/m] point-contact stiffness of the object if its ObjectSpec gives
            none.
        log_period: [s] sampling period of the loggers (200 Hz, the rate of 004 §II-D).
        object_mount: how the object is held (``MOUNTS``): "weld" (fixture), "pull" (a
            prismatic joint along W +z, the crosshead of 004 Fig. 6a, driven by a PD
            JointActuator following :class:`CrossheadTrajectory`; its effort is the load-cell
            force) or "free" (a quaternion floating joint; the rig locks it during the grasp
            and unlocks it to let gravity act).
        pull_speed: [m/s] crosshead speed of the "pull" mount (1 mm/s, 004 §III-A).
        pull_start: [s] time the crosshead starts moving (before it, it holds the object).
        pull_stiffness: Kp [N/m] of the crosshead PD actuator (``PULL_STIFFNESS``).
        pull_damping: Kd [N s/m] of the crosshead; None gives critical damping for the object
            mass, 2 sqrt(Kp m). At constant speed the damping term is zero.
    """

    time_step: float = 1e-3
    mode: str = "hard"
    closing_speed: float = 2 * math.pi
    spool_radius: float = 11.5e-3
    f_max: float = 10.0
    offset: float = 0.3
    epsilon: float = 0.1
    f_nc_position: tuple[float, ...] | None = None
    f_nc_tension: tuple[float, ...] | None = None
    cable_stiffness: float = 400.0
    cable_damping: float = 0.2
    initial_slack: float = 5e-3
    motor_gain: float = 0.5
    flexure: str = "maxwell"
    proximal_flexure: MaxwellParams = FROG_PROXIMAL_FLEXURE
    distal_flexure: MaxwellParams = FROG_DISTAL_FLEXURE
    spring_stiffness: float | None = None
    flexure_damping: float = 2e-3
    params: FrogParams = field(default_factory=FrogParams)
    geometry: FrogGeometry = field(default_factory=FrogGeometry)
    grasp_object: ObjectSpec | None = None
    object_position: tuple[float, float, float] | None = None
    object_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    object_stiffness: float = OBJECT_STIFFNESS
    log_period: float = 5e-3
    object_mount: str = "weld"
    pull_speed: float = 1e-3
    pull_start: float = 6.0
    pull_stiffness: float = PULL_STIFFNESS
    pull_damping: float | None = None

    def __post_init__(self) -> None:
        def positive(name: str, unit: str, high: float = math.inf) -> None:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and 0 < value <= high):
                raise ValueError(
                    f"FrogConfig.{name} = {value!r} {unit} must be finite and in (0, {high:g}] "
                    f"{unit}."
                )

        def nonnegative(name: str, unit: str) -> None:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"FrogConfig.{name} = {value!r} {unit} must be finite and >= 0.")

        positive("time_step", "s", 0.01)
        positive("closing_speed", "rad/s", 100.0)
        positive("spool_radius", "m", 0.1)
        positive("f_max", "N", 100.0)
        positive("cable_stiffness", "N/m")
        positive("log_period", "s", 1.0)
        positive("object_stiffness", "N/m")
        for name in ("offset", "epsilon", "cable_damping", "initial_slack", "flexure_damping"):
            nonnegative(name, "SI")
        if not 0 < self.motor_gain <= 1:
            raise ValueError(f"FrogConfig.motor_gain = {self.motor_gain!r} must be in (0, 1].")
        if self.mode not in MODES:
            raise ValueError(
                f"FrogConfig.mode = {self.mode!r} is unknown; expected one of {', '.join(MODES)}."
            )
        if self.flexure not in FLEXURES:
            raise ValueError(
                f"FrogConfig.flexure = {self.flexure!r} is unknown; expected one of "
                f"{', '.join(FLEXURES)}."
            )
        if self.spring_stiffness is not None:
            positive("spring_stiffness", "N m/rad")
        if self.mode == "soft" and (self.f_nc_position is None or self.f_nc_tension is None):
            raise ValueError(
                "FrogConfig.mode = 'soft' needs the no-contact table: pass f_nc_position [m] and "
                "f_nc_tension [N] (e.g. "
                "workbench.devices.frog.rigs.closing.measure_no_contact_table())."
            )
        if self.params.finger_count != self.geometry.finger_count:
            raise ValueError(
                f"FrogConfig: params.finger_count = {self.params.finger_count} differs from "
                f"geometry.finger_count = {self.geometry.finger_count}."
            )
        if self.geometry != FrogGeometry():
            raise ValueError(
                "FrogConfig.geometry must be the default FrogGeometry(): the committed "
                "urdf/frog/frog.urdf is generated from it. Regenerate the URDF "
                "(python -m workbench.devices.frog.model) for another geometry."
            )
        positive("pull_speed", "m/s", 0.5)
        positive("pull_stiffness", "N/m")
        if not (math.isfinite(self.pull_start) and self.pull_start >= 0):
            raise ValueError(f"FrogConfig.pull_start = {self.pull_start!r} s must be >= 0.")
        if self.pull_damping is not None:
            nonnegative("pull_damping", "N s/m")
        if self.object_mount not in MOUNTS:
            raise ValueError(
                f"FrogConfig.object_mount = {self.object_mount!r} is unknown; expected one of "
                f"{', '.join(MOUNTS)}."
            )
        obj = self.grasp_object
        if obj is None and self.object_mount != "weld":
            raise ValueError(
                f"FrogConfig.object_mount = {self.object_mount!r} needs a grasp_object."
            )
        if obj is not None:
            if obj.shape not in SUPPORTED_SHAPES:
                raise ValueError(
                    f"FrogConfig.grasp_object shape {obj.shape!r} is not supported; use one of "
                    f"{', '.join(SUPPORTED_SHAPES)}."
                )
            if obj.shape == "prism" and self.object_mount == "weld":
                raise ValueError(
                    "FrogConfig.grasp_object: a prism is not supported with the 'weld' mount "
                    "(use object_mount='pull' or 'free')."
                )
            low, high = GRASP_DIAMETER_RANGE
            width = object_grasp_width(obj)
            if not low <= width <= high:
                raise ValueError(
                    f"FrogConfig.grasp_object {obj.name!r}: grasp width {width * 1e3:.1f}"
                    f" mm is outside FROG's grasp range [{low * 1e3:.0f}, {high * 1e3:.0f}] mm "
                    f"(004 §II-A; 110 mm is the practical maximum)."
                )
        if self.object_position is not None and (
            len(self.object_position) != 3 or not all(map(math.isfinite, self.object_position))
        ):
            raise ValueError(
                f"FrogConfig.object_position = {self.object_position!r} must be 3 finite "
                f"coordinates [m] in W."
            )


# ----------------------------------------------------------------------------------- handles


@dataclass(frozen=True)
class FrogHandles:
    """What ``add_frog`` adds to a plant.

    Attributes:
        model_instance: the FROG model instance.
        proximal_joints, distal_joints: joint names per finger (flexures).
        joint_names: all flexure joint names in actuator (and q) order.
        guide_sections: guide points of the bottom (spool side, l1) and top (l2) cable sections.
        pad_frames: names of the distal link bodies (contact pads at l3).
    """

    model_instance: ModelInstanceIndex
    proximal_joints: tuple[str, ...]
    distal_joints: tuple[str, ...]
    joint_names: tuple[str, ...]
    guide_sections: tuple[tuple[GuidePoint, ...], ...]
    pad_frames: tuple[str, ...]


@dataclass
class FrogDiagram:
    """The built FROG diagram and named handles.

    Attributes:
        diagram: the Diagram.
        plant, scene_graph: the SAP MultibodyPlant and its SceneGraph.
        frog: FrogHandles (model instance, joints, guides).
        object_instance: model instance of the grasp object, or None.
        tendon, motor, controller: the CableTendon, SpoolMotor, GraspModeController.
        flexures: the MaxwellJoints system, or None for the spring stand-in.
        contact_forces: the FingerContactForces system.
        tension_log, cable_position_log, state_log, contact_log, limit_log: VectorLogSinks of
            the section tensions [N], cable position p [m], the plant state (q, v), per-link
            contact normal forces [N] and the tension limit f(p) [N].
        config: the FrogConfig used.
        visualizer: the MeshcatVisualizer if built with a Meshcat, else None.
        simulator: set by whoever simulates the diagram (the rigs), else None.
        object_joint: the crosshead PrismaticJoint ("pull"), the QuaternionFloatingJoint
            ("free") or None ("weld", no object).
        crosshead: the CrossheadTrajectory ("pull"), else None.
        pull_force_log: VectorLogSink of the crosshead effort [N] along W +z (the load cell,
            positive pulling the object up; it carries the object weight), else None.
    """

    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: SceneGraph
    frog: FrogHandles
    object_instance: ModelInstanceIndex | None
    tendon: CableTendon
    motor: SpoolMotor
    controller: GraspModeController
    flexures: MaxwellJoints | None
    contact_forces: FingerContactForces
    tension_log: VectorLogSink
    cable_position_log: VectorLogSink
    state_log: VectorLogSink
    contact_log: VectorLogSink
    limit_log: VectorLogSink
    config: FrogConfig
    visualizer: MeshcatVisualizer | None = None
    simulator: Simulator | None = None
    object_joint: Joint | None = None
    crosshead: CrossheadTrajectory | None = None
    pull_force_log: VectorLogSink | None = None

    def joint_angle_indices(self) -> np.ndarray:
        """Indices into the plant positions q of the flexures, actuator order."""
        return np.array(
            [self.plant.GetJointByName(n).position_start() for n in self.frog.joint_names]
        )

    def set_object_locked(self, context: Context, locked: bool) -> None:
        """Lock (fixture holds) or unlock (gravity acts) the "free" object in the root
        ``context``; SAP honours joint locking between steps."""
        if self.config.object_mount != "free" or self.object_joint is None:
            raise ValueError("set_object_locked needs a FrogConfig(object_mount='free') diagram.")
        plant_context = self.plant.GetMyMutableContextFromRoot(context)
        if locked:
            self.object_joint.Lock(plant_context)
        else:
            self.object_joint.Unlock(plant_context)

    def object_position_indices(self) -> np.ndarray:
        """Indices into q of the object's joint: crosshead x [m] ("pull") or (qw, qx, qy, qz,
        x, y, z) ("free")."""
        if self.object_joint is None:
            raise ValueError("the diagram's object is welded or absent: it has no joint.")
        j = self.object_joint
        return np.arange(j.position_start(), j.position_start() + j.num_positions())

    def port(self, name: str) -> OutputPort:
        """An exported output port of the diagram by name."""
        return self.diagram.GetOutputPort(name)


# ---------------------------------------------------------------------------------- building


def central_object_position(geometry: FrogGeometry | None = None) -> tuple[float, float, float]:
    """[m] p_WO on the palm axis at the pad height of a vertical finger, z_f + l3 (004 §II-E)."""
    g = FrogGeometry() if geometry is None else geometry
    return (0.0, 0.0, g.flexure_height + g.l3)


@functools.lru_cache(maxsize=256)
def placement_height(
    obj: ObjectSpec,
    *,
    clearance: float = 2e-3,
    lateral: tuple[float, float] = (0.0, 0.0),
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> float:
    """[m] z of the object's centroid lowered along W z into the open gripper (q = 0) "until
    just before the object contacts any part of the gripper" (004 §III-A): the highest z, coming
    down from above, at which the signed distance to every gripper geometry drops to
    ``clearance`` [m] (ASSUMPTION 2 mm). ``lateral`` [m] is (x, y) of the centroid, ``rpy``
    [rad] its orientation. Resolved to 0.05 mm by bisection."""
    if not (math.isfinite(clearance) and 0 < clearance <= 0.02):
        raise ValueError(f"clearance = {clearance!r} m must be in (0, 0.02] m.")
    g = FrogGeometry()
    z_top = g.flexure_height + g.finger_length + obj.height + 0.02  # above every finger
    config = FrogConfig(
        grasp_object=obj,
        object_mount="pull",
        object_position=(lateral[0], lateral[1], z_top),
        object_rpy=rpy,
    )
    frog = build_frog_diagram(config)
    context = frog.diagram.CreateDefaultContext()
    plant_context = frog.plant.GetMyMutableContextFromRoot(context)
    sg_context = frog.scene_graph.GetMyContextFromRoot(context)
    joint = frog.object_joint
    assert isinstance(joint, PrismaticJoint)

    def distance(z: float) -> float:
        joint.set_translation(plant_context, z - z_top)
        query = frog.scene_graph.get_query_output_port().Eval(sg_context)
        pairs = query.ComputeSignedDistancePairwiseClosestPoints(max_distance=0.05)
        return min((p.distance for p in pairs), default=0.05)

    step = 1e-3
    high = z_top
    low = high - step
    while distance(low) > clearance:
        high, low = low, low - step
        if low < -0.1:
            raise RuntimeError(f"placement_height: {obj.name} never approaches the gripper.")
    while high - low > 5e-5:
        mid = 0.5 * (high + low)
        high, low = (mid, low) if distance(mid) > clearance else (high, mid)
    return high


def add_frog(
    plant: MultibodyPlant,
    *,
    flexure_stiffness: np.ndarray | float,
    flexure_damping: float,
    geometry: FrogGeometry | None = None,
    X_WP: RigidTransform | None = None,
) -> FrogHandles:
    """Add FROG (palm welded at ``X_WP``, default identity) to an unfinalized ``plant``.

    Sets PD gains on every flexure actuator: Kp = ``flexure_stiffness`` [N m/rad] (scalar or one
    per joint, actuator order) and Kd = ``flexure_damping`` [N m s/rad]; under SAP they act
    implicitly. The flexures' desired positions come from the plant's desired-state port.
    """
    g = FrogGeometry() if geometry is None else geometry
    if plant.is_finalized():
        raise ValueError("add_frog needs an unfinalized plant.")
    (instance,) = make_parser(plant).AddModels(url=FROG_URL)
    palm = plant.GetFrameByName("palm", instance)
    plant.WeldFrames(plant.world_frame(), palm, RigidTransform() if X_WP is None else X_WP)
    n = g.finger_count
    proximal = tuple(f"finger{i}_proximal_flexure" for i in range(n))
    distal = tuple(f"finger{i}_distal_flexure" for i in range(n))
    actuators = [
        a
        for a in map(plant.get_joint_actuator, plant.GetJointActuatorIndices())
        if a.model_instance() == instance
    ]
    names = tuple(a.joint().name() for a in actuators)
    kp = np.broadcast_to(np.asarray(flexure_stiffness, dtype=float), (len(actuators),))
    for actuator, k in zip(actuators, kp, strict=True):
        actuator.set_controller_gains(PdControllerGains(p=float(k), d=float(flexure_damping)))
    frame = lambda name: plant.GetFrameByName(name, instance)  # noqa: E731
    bottom = [GuidePoint(frame("finger0_root"), (0.0, 0.0, 0.0))]  # via the flexure axis
    bottom += [GuidePoint(frame(f"finger{i}_proximal"), (0.0, 0.0, g.l1)) for i in range(n)]
    bottom.append(bottom[1])  # the loop closes at finger 0, then enters the Bowden tube
    z_top = g.l2 - g.distal_joint_height
    top = [GuidePoint(frame(f"finger{i}_distal"), (0.0, 0.0, z_top)) for i in range(n)]
    top.append(top[0])  # terminated at finger 0's distal link
    return FrogHandles(
        model_instance=instance,
        proximal_joints=proximal,
        distal_joints=distal,
        joint_names=names,
        guide_sections=(tuple(bottom), tuple(top)),
        pad_frames=tuple(f"finger{i}_distal" for i in range(n)),
    )


def _add_object(
    plant: MultibodyPlant, config: FrogConfig
) -> tuple[ModelInstanceIndex, Joint | None]:
    obj = config.grasp_object
    assert obj is not None
    instance = plant.AddModelInstance(f"object_{obj.name}")
    shape, unit = object_shape(obj)
    body = plant.AddRigidBody(obj.name, instance, SpatialInertia(obj.mass, np.zeros(3), unit))
    props = ProximityProperties()
    stiffness = obj.stiffness if obj.stiffness is not None else config.object_stiffness
    AddContactMaterial(
        dissipation=config.geometry.contact_dissipation,
        point_stiffness=stiffness,
        friction=CoulombFriction(obj.friction, obj.friction),
        properties=props,
    )
    props.AddProperty("material", "relaxation_time", config.geometry.relaxation_time)
    plant.RegisterCollisionGeometry(body, RigidTransform(), shape, f"{obj.name}_collision", props)
    plant.RegisterVisualGeometry(
        body, RigidTransform(), shape, f"{obj.name}_visual", np.array([0.3, 0.6, 0.9, 0.6])
    )
    p_WO = (
        central_object_position(config.geometry)
        if config.object_position is None
        else config.object_position
    )
    X_WO = RigidTransform(RollPitchYaw(*config.object_rpy), np.asarray(p_WO, dtype=float))
    if config.object_mount == "weld":
        # Held by a fixture, like the Instron tests of 004 §III-A.
        plant.WeldFrames(plant.world_frame(), body.body_frame(), X_WO)
        return instance, None
    if config.object_mount == "free":
        joint = plant.AddJoint(
            QuaternionFloatingJoint(f"{obj.name}_free", plant.world_frame(), body.body_frame())
        )
        joint.SetDefaultPose(X_WO)
        return instance, joint
    # "pull": a crosshead along W +z through p_WO (004 Fig. 6a); q = 0 at X_WO. The joint frame
    # J on the object has the world's orientation, so the axis z_J is W +z for any object_rpy.
    frame_W = plant.AddFrame(
        FixedOffsetFrame("crosshead_fixture", plant.world_frame(), RigidTransform(p_WO))
    )
    frame_O = plant.AddFrame(
        FixedOffsetFrame(
            "crosshead_clamp", body.body_frame(), RigidTransform(X_WO.rotation().inverse())
        )
    )
    joint = plant.AddJoint(PrismaticJoint("crosshead", frame_W, frame_O, [0.0, 0.0, 1.0]))
    actuator = plant.AddJointActuator("crosshead", joint)
    kd = (
        2 * math.sqrt(config.pull_stiffness * obj.mass)
        if config.pull_damping is None
        else config.pull_damping
    )
    actuator.set_controller_gains(PdControllerGains(p=config.pull_stiffness, d=kd))
    return instance, joint


class FingerContactForces(LeafSystem):
    """Contact normal force on each finger link, from the plant's contact results.

    .. pydrake_system::
        name: FingerContactForces
        input_ports:
        - contact_results
        output_ports:
        - normal_force

    ``normal_force`` (2 n) [N]: |normal component| of the point-contact force on the proximal
    links (fingers 0..n-1), then on the distal links, summed over that link's contacts.
    """

    def __init__(self, plant: MultibodyPlant, instance: ModelInstanceIndex, n: int) -> None:
        super().__init__()
        self._rows: dict[int, int] = {}
        for i in range(n):
            for k, part in enumerate(("proximal", "distal")):
                body = plant.GetBodyByName(f"finger{i}_{part}", instance)
                self._rows[int(body.index())] = k * n + i
        self._n = n
        self._results_port = self.DeclareAbstractInputPort(
            "contact_results", plant.get_contact_results_output_port().Allocate()
        )
        self.DeclareVectorOutputPort("normal_force", 2 * n, self._calc)

    def _calc(self, context: Context, output: BasicVector) -> None:
        results = self._results_port.Eval(context)
        force = np.zeros(2 * self._n)
        for k in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(k)
            normal = info.point_pair().nhat_BA_W
            fn = abs(float(np.dot(info.contact_force(), normal)))
            for body in (info.bodyA_index(), info.bodyB_index()):
                row = self._rows.get(int(body))
                if row is not None:
                    force[row] += fn
        output.SetFromVector(force)


def _flexure_systems(
    builder: DiagramBuilder, config: FrogConfig, n_joints: int
) -> tuple[np.ndarray, MaxwellJoints | None]:
    """Kp per joint and the MaxwellJoints (or None); joints are ordered proximal, distal per
    finger as in the URDF."""
    params = [
        config.proximal_flexure if j % 2 == 0 else config.distal_flexure for j in range(n_joints)
    ]
    if config.flexure == "maxwell":
        maxwell = builder.AddSystem(MaxwellJoints(params, time_step=config.time_step))
        maxwell.set_name("flexures")
        return np.asarray(maxwell.instantaneous_stiffness, dtype=float), maxwell
    k = config.spring_stiffness
    kp = np.array([p.k_eq if k is None else k for p in params])
    return kp, None


def build_frog_diagram(
    config: FrogConfig | None = None, meshcat: Meshcat | None = None
) -> FrogDiagram:
    """Build the FROG diagram of ``config`` (optionally visualised in ``meshcat``)."""
    config = FrogConfig() if config is None else config
    g = config.geometry
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=config.time_step, discrete_contact_approximation="sap"),
        builder,
    )
    n_joints = 2 * g.finger_count
    kp, maxwell = _flexure_systems(builder, config, n_joints)
    frog = add_frog(plant, flexure_stiffness=kp, flexure_damping=config.flexure_damping, geometry=g)
    expected = tuple(
        name
        for i in range(g.finger_count)
        for name in (frog.proximal_joints[i], frog.distal_joints[i])
    )
    if frog.joint_names != expected:
        raise RuntimeError(f"unexpected FROG actuator order {frog.joint_names}")
    object_instance, object_joint = (
        _add_object(plant, config) if config.grasp_object is not None else (None, None)
    )
    plant.Finalize()

    # Flexures: desired state (q_d, v_d = 0) of the PD actuators.
    q_index = np.array([plant.GetJointByName(n).position_start() for n in frog.joint_names])
    desired = plant.get_desired_state_input_port(frog.model_instance)
    if maxwell is not None:
        select = np.zeros((n_joints, plant.num_multibody_states()))
        select[np.arange(n_joints), q_index] = 1.0
        q_of_state = builder.AddSystem(MatrixGain(select))
        q_of_state.set_name("flexure_angles")
        builder.Connect(plant.get_state_output_port(), q_of_state.get_input_port())
        builder.Connect(q_of_state.get_output_port(), maxwell.get_joint_position_input_port())
        mux = builder.AddSystem(Multiplexer([n_joints, n_joints]))
        zeros = builder.AddSystem(ConstantVectorSource(np.zeros(n_joints)))
        builder.Connect(maxwell.get_pd_target_output_port(), mux.get_input_port(0))
        builder.Connect(zeros.get_output_port(), mux.get_input_port(1))
        builder.Connect(mux.get_output_port(), desired)
        # The knee stiffening (zero below 1.25 rad) is explicit: actuation input beside the PD.
        builder.Connect(
            maxwell.get_knee_torque_output_port(),
            plant.get_actuation_input_port(frog.model_instance),
        )
    else:
        rest = np.array(
            [
                (config.proximal_flexure if j % 2 == 0 else config.distal_flexure).rest_angle
                for j in range(n_joints)
            ]
        )
        source = builder.AddSystem(ConstantVectorSource(np.concatenate([rest, np.zeros(n_joints)])))
        source.set_name("flexure_rest")
        builder.Connect(source.get_output_port(), desired)

    # Cable: rest length = path at the open pose (q = 0) + the initial slack.
    ratio = config.params.capstan_ratio
    q0 = plant.GetPositions(plant.CreateDefaultContext())
    probe = CableTendon(plant, frog.guide_sections, [ratio], config.cable_stiffness, 0.0, 0.0)
    rest_length = float(probe.path_lengths(q0).sum()) + config.initial_slack
    tendon = builder.AddSystem(
        CableTendon(
            plant,
            frog.guide_sections,
            [ratio],
            config.cable_stiffness,
            config.cable_damping,
            rest_length,
        )
    )
    tendon.set_name("cable")
    motor = builder.AddSystem(
        SpoolMotor(
            spool_radius=config.spool_radius,
            speed=config.closing_speed,
            cable_stiffness=config.cable_stiffness,
            period=config.time_step,
            gain=config.motor_gain,
        )
    )
    motor.set_name("spool")
    controller = builder.AddSystem(
        GraspModeController(
            config.mode,
            f_max=config.f_max,
            table_position=config.f_nc_position,
            table_tension=config.f_nc_tension,
            offset=config.offset,
            epsilon=config.epsilon,
        )
    )
    controller.set_name("grasp_mode")
    demux = builder.AddSystem(Demultiplexer(tendon.num_sections))
    builder.Connect(plant.get_state_output_port(), tendon.get_plant_state_input_port())
    builder.Connect(motor.get_spool_position_output_port(), tendon.get_spool_position_input_port())
    builder.Connect(motor.get_spool_velocity_output_port(), tendon.get_spool_velocity_input_port())
    builder.Connect(
        tendon.get_generalized_force_output_port(),
        plant.get_applied_generalized_force_input_port(),
    )
    builder.Connect(tendon.get_tension_output_port(), demux.get_input_port())
    builder.Connect(demux.get_output_port(0), motor.get_tension_input_port())
    builder.Connect(
        tendon.get_cable_position_output_port(), controller.get_cable_position_input_port()
    )
    builder.Connect(
        controller.get_tension_limit_output_port(), motor.get_tension_limit_input_port()
    )
    crosshead = None
    pull_force_log = None
    if config.object_mount == "pull":
        assert object_instance is not None
        crosshead = builder.AddSystem(CrossheadTrajectory(config.pull_speed, config.pull_start))
        crosshead.set_name("crosshead")
        builder.Connect(
            crosshead.get_desired_state_output_port(),
            plant.get_desired_state_input_port(object_instance),
        )
        load_cell = plant.get_net_actuation_output_port(object_instance)
        builder.ExportOutput(load_cell, "pull_force")
        pull_force_log = LogVectorOutput(load_cell, builder, config.log_period)
    contact = builder.AddSystem(FingerContactForces(plant, frog.model_instance, g.finger_count))
    contact.set_name("finger_contact_forces")
    builder.Connect(plant.get_contact_results_output_port(), contact.get_input_port())

    period = config.log_period
    tension_log = LogVectorOutput(tendon.get_tension_output_port(), builder, period)
    cable_log = LogVectorOutput(tendon.get_cable_position_output_port(), builder, period)
    state_log = LogVectorOutput(plant.get_state_output_port(), builder, period)
    contact_log = LogVectorOutput(contact.get_output_port(), builder, period)
    limit_log = LogVectorOutput(controller.get_tension_limit_output_port(), builder, period)
    for port, name in (
        (tendon.get_tension_output_port(), "tension"),
        (tendon.get_cable_position_output_port(), "cable_position"),
        (tendon.get_generalized_force_output_port(), "cable_generalized_force"),
        (motor.get_motor_torque_output_port(), "motor_torque"),
        (plant.get_state_output_port(), "plant_state"),
        (plant.get_contact_results_output_port(), "contact_results"),
        (contact.get_output_port(), "finger_contact_force"),
    ):
        builder.ExportOutput(port, name)
    visualizer = (
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
        if meshcat is not None
        else None
    )
    diagram = builder.Build()
    diagram.set_name("frog")
    return FrogDiagram(
        diagram=diagram,
        plant=plant,
        scene_graph=scene_graph,
        frog=frog,
        object_instance=object_instance,
        tendon=tendon,
        motor=motor,
        controller=controller,
        flexures=maxwell,
        contact_forces=contact,
        tension_log=tension_log,
        cable_position_log=cable_log,
        state_log=state_log,
        contact_log=contact_log,
        limit_log=limit_log,
        config=config,
        visualizer=visualizer,
        object_joint=object_joint,
        crosshead=crosshead,
        pull_force_log=pull_force_log,
    )
