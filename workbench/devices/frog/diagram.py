"""FROG digital twin: the model, its cable, spool motor, flexures and grasp modes (004 §II).

``add_frog`` loads ``package://workbench_models/frog/frog.urdf`` into a plant and sets the flexure
PD gains; ``build_frog_diagram(config, fixture)`` wires the gripper of a :class:`FrogConfig`
around the object of a :class:`~workbench.devices.frog.params.fixture.FrogFixture`:

    plant state --> CableTendon --generalized_force--> plant
    SpoolMotor --spool_position/velocity--> CableTendon --tension[0]--> SpoolMotor
    CableTendon --cable_position--> GraspModeController --tension_limit--> SpoolMotor
    flexures: PD JointActuators (Kp = stiffness, implicit under SAP) with desired positions from
    MaxwellJoints.pd_target (``flexure="maxwell"``) or constant rest angles (``"spring"``).

Exported ports (``PORTS``): the gripper's under ``frog.`` (``frog.tension``, ...), the load cell
of the "pull" mount as ``pull_tester.force``, the scene's ``plant_state`` and
``contact_results``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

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
from workbench.core.quantity import choice, part, quantity, relation, validate, vector
from workbench.devices.frog.model import FrogGeometry
from workbench.devices.frog.params.fixture import (
    GRASP_DIAMETER_RANGE,
    MOUNTS,
    FrogFixture,
    PullTester,
    object_grasp_width,
)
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
    "PORTS",
    "FingerContactForces",
    "FrogConfig",
    "FrogDiagram",
    "FrogFixture",
    "FrogHandles",
    "PullTester",
    "add_frog",
    "build_frog_diagram",
    "central_object_position",
    "object_grasp_width",
    "placement_height",
]

FROG_URL = "package://workbench_models/frog/frog.urdf"
FLEXURES = ("maxwell", "spring")
#: The exported output ports of a FROG diagram (``FrogDiagram.port``); "pull_tester.force" only
#: with a "pull" mount.
PORTS = (
    "frog.tension",
    "frog.cable_position",
    "frog.cable_generalized_force",
    "frog.motor_torque",
    "frog.finger_contact_force",
    "plant_state",
    "contact_results",
    "pull_tester.force",
)


# ------------------------------------------------------------------------------------ config


@dataclass(frozen=True)
class FrogConfig:
    """What the FROG gripper is: cable, spool motor, grasp modes, flexures, geometry (SI units;
    validated on construction). What a test does (object, fixture, pull tester) is a
    :class:`~workbench.devices.frog.params.fixture.FrogFixture`.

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
        log_period: [s] sampling period of the loggers: the gripper's 200 Hz data rate, 004 §II-D.
    """

    time_step: float = quantity(
        1e-3,
        unit="s",
        low=0.0,
        high=0.01,
        low_open=True,
        source="ASSUMPTION: 1 ms keeps the explicit cable stable (urdf/frog/README.md)",
    )
    mode: str = choice("hard", MODES, source="004 §II-C (hard and soft grasp modes)")
    closing_speed: float = quantity(
        2 * math.pi,
        unit="rad/s",
        low=0.0,
        high=100.0,
        low_open=True,
        source="004 §II-B (2 pi rad/s)",
    )
    spool_radius: float = quantity(
        11.5e-3, unit="m", low=0.0, high=0.1, low_open=True, source="004 §II-A (11.5 mm)"
    )
    f_max: float = quantity(
        10.0, unit="N", low=0.0, high=100.0, low_open=True, source="004 §II-C (f_max = 10 N)"
    )
    offset: float = quantity(0.3, unit="N", low=0.0, source="004 §II-C (c = 0.3 N)")
    epsilon: float = quantity(0.1, unit="N", low=0.0, source="004 §II-C, §III-A (eps = 0.1 N)")
    f_nc_position: tuple[float, ...] | None = vector(
        None,
        unit="m",
        min_length=2,
        optional=True,
        source="measured by workbench.devices.frog.rigs.closing, 004 §II-C",
    )
    f_nc_tension: tuple[float, ...] | None = vector(
        None,
        unit="N",
        min_length=2,
        low=0.0,
        optional=True,
        source="measured by workbench.devices.frog.rigs.closing, 004 §II-C",
    )
    cable_stiffness: float = quantity(
        400.0,
        unit="N/m",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: the explicit-coupling limit at 1 ms (urdf/frog/README.md)",
    )
    cable_damping: float = quantity(
        0.2, unit="N s/m", low=0.0, source="ASSUMPTION: light damping while taut"
    )
    initial_slack: float = quantity(
        5e-3, unit="m", low=0.0, source="ASSUMPTION: no tension at the open pose"
    )
    motor_gain: float = quantity(
        0.5,
        unit="",
        low=0.0,
        high=1.0,
        low_open=True,
        source="ASSUMPTION: SpoolMotor tension-limit step gain beta",
    )
    flexure: str = choice("maxwell", FLEXURES, source="004 §II-B (generalized Maxwell flexure)")
    proximal_flexure: MaxwellParams = part(
        MaxwellParams, default=FROG_PROXIMAL_FLEXURE, source="004 §II-B, calibrated on Fig. 4b"
    )
    distal_flexure: MaxwellParams = part(
        MaxwellParams,
        default=FROG_DISTAL_FLEXURE,
        source="ASSUMPTION: the proximal flexure (004 tests one design)",
    )
    spring_stiffness: float | None = quantity(
        None,
        unit="N m/rad",
        low=0.0,
        low_open=True,
        optional=True,
        source="ASSUMPTION: None uses the flexures' relaxed stiffness k_eq",
    )
    flexure_damping: float = quantity(
        2e-3, unit="N m s/rad", low=0.0, source="ASSUMPTION: light implicit PD damping"
    )
    params: FrogParams = part(FrogParams, source="004 §II-E")
    geometry: FrogGeometry = part(FrogGeometry, source="urdf/frog/README.md")
    log_period: float = quantity(
        5e-3,
        unit="s",
        low=0.0,
        high=1.0,
        low_open=True,
        source="004 §II-D (200 Hz data rate)",
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _soft_mode_has_table(self) -> str | None:
        if self.mode == "soft" and (self.f_nc_position is None or self.f_nc_tension is None):
            return (
                "mode = 'soft' needs the no-contact table: pass f_nc_position [m] and "
                "f_nc_tension [N] (e.g. "
                "workbench.devices.frog.rigs.closing.measure_no_contact_table())."
            )
        return None

    @relation
    def _finger_counts_agree(self) -> str | None:
        if self.params.finger_count != self.geometry.finger_count:
            return (
                f"params.finger_count = {self.params.finger_count} differs from "
                f"geometry.finger_count = {self.geometry.finger_count}."
            )
        return None

    @relation
    def _geometry_is_the_committed_urdf(self) -> str | None:
        if self.geometry != FrogGeometry():
            return (
                "geometry must be the default FrogGeometry(): the committed urdf/frog/frog.urdf "
                "is generated from it. Regenerate the URDF (python -m "
                "workbench.devices.frog.model) for another geometry."
            )
        return None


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
        fixture: the FrogFixture used, or None (no object).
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
    fixture: FrogFixture | None = None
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
        if self.fixture is None or self.fixture.mount != "free" or self.object_joint is None:
            raise ValueError("set_object_locked needs a FrogFixture(mount='free') diagram.")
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
        """An exported output port of the diagram by its full name (``PORTS``, e.g.
        ``"frog.tension"``)."""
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
    fixture = FrogFixture(obj, position=(lateral[0], lateral[1], z_top), rpy=rpy, mount="pull")
    frog = build_frog_diagram(FrogConfig(), fixture)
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
    plant: MultibodyPlant, fixture: FrogFixture, geometry: FrogGeometry
) -> tuple[ModelInstanceIndex, Joint | None]:
    """Add the fixture's object (contact material of the gripper's ``geometry``) and its
    mount; returns its model instance and joint (None when welded)."""
    obj = fixture.grasp_object
    assert obj is not None
    instance = plant.AddModelInstance(f"object_{obj.name}")
    shape, unit = object_shape(obj)
    body = plant.AddRigidBody(obj.name, instance, SpatialInertia(obj.mass, np.zeros(3), unit))
    props = ProximityProperties()
    stiffness = obj.stiffness if obj.stiffness is not None else fixture.object_stiffness
    AddContactMaterial(
        dissipation=geometry.contact_dissipation,
        point_stiffness=stiffness,
        friction=CoulombFriction(obj.friction, obj.friction),
        properties=props,
    )
    props.AddProperty("material", "relaxation_time", geometry.relaxation_time)
    plant.RegisterCollisionGeometry(body, RigidTransform(), shape, f"{obj.name}_collision", props)
    plant.RegisterVisualGeometry(
        body, RigidTransform(), shape, f"{obj.name}_visual", np.array([0.3, 0.6, 0.9, 0.6])
    )
    p_WO = central_object_position(geometry) if fixture.position is None else fixture.position
    X_WO = RigidTransform(RollPitchYaw(*fixture.rpy), np.asarray(p_WO, dtype=float))
    if fixture.mount == "weld":
        # Held by a fixture, like the Instron tests of 004 §III-A.
        plant.WeldFrames(plant.world_frame(), body.body_frame(), X_WO)
        return instance, None
    if fixture.mount == "free":
        joint = plant.AddJoint(
            QuaternionFloatingJoint(f"{obj.name}_free", plant.world_frame(), body.body_frame())
        )
        joint.SetDefaultPose(X_WO)
        return instance, joint
    # "pull": a crosshead along W +z through p_WO (004 Fig. 6a); q = 0 at X_WO. The joint frame
    # J on the object has the world's orientation, so the axis z_J is W +z for any rpy.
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
    pull = fixture.pull
    kd = 2 * math.sqrt(pull.stiffness * obj.mass) if pull.damping is None else pull.damping
    actuator.set_controller_gains(PdControllerGains(p=pull.stiffness, d=kd))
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
            for k, link in enumerate(("proximal", "distal")):
                body = plant.GetBodyByName(f"finger{i}_{link}", instance)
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


def _connect_flexures(
    builder: DiagramBuilder,
    plant: MultibodyPlant,
    frog: FrogHandles,
    maxwell: MaxwellJoints | None,
    config: FrogConfig,
) -> None:
    """The flexures' desired state (q_d, v_d = 0) of the PD actuators: the MaxwellJoints'
    pd_target (and its knee torque as actuation), or the constant rest angles."""
    n_joints = len(frog.joint_names)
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
        return
    rest = np.array(
        [
            (config.proximal_flexure if j % 2 == 0 else config.distal_flexure).rest_angle
            for j in range(n_joints)
        ]
    )
    source = builder.AddSystem(ConstantVectorSource(np.concatenate([rest, np.zeros(n_joints)])))
    source.set_name("flexure_rest")
    builder.Connect(source.get_output_port(), desired)


def _add_cable_and_motor(
    builder: DiagramBuilder, plant: MultibodyPlant, frog: FrogHandles, config: FrogConfig
) -> tuple[CableTendon, SpoolMotor, GraspModeController]:
    """The cable (rest length = path at the open pose q = 0 + the initial slack), the spool
    motor and the grasp-mode controller, wired to each other and to the plant."""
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
    return tendon, motor, controller


def _add_pull_tester(
    builder: DiagramBuilder,
    plant: MultibodyPlant,
    pull: PullTester,
    object_instance: ModelInstanceIndex,
    log_period: float,
) -> tuple[CrossheadTrajectory, VectorLogSink]:
    """The crosshead trajectory driving the object's PD actuator, and the load cell (its
    effort, exported as "pull_tester.force") with its logger."""
    crosshead = builder.AddSystem(CrossheadTrajectory(pull.speed, pull.start))
    crosshead.set_name("crosshead")
    builder.Connect(
        crosshead.get_desired_state_output_port(),
        plant.get_desired_state_input_port(object_instance),
    )
    load_cell = plant.get_net_actuation_output_port(object_instance)
    builder.ExportOutput(load_cell, "pull_tester.force")
    return crosshead, LogVectorOutput(load_cell, builder, log_period)


def build_frog_diagram(
    config: FrogConfig | None = None,
    fixture: FrogFixture | None = None,
    meshcat: Meshcat | None = None,
) -> FrogDiagram:
    """Build the FROG diagram of ``config`` around the object of ``fixture`` (None: no object),
    optionally visualised in ``meshcat``."""
    config = FrogConfig() if config is None else config
    if not isinstance(config, FrogConfig):
        raise ValueError(f"config = {config!r} must be a FrogConfig.")
    if fixture is not None and not isinstance(fixture, FrogFixture):
        raise ValueError(f"fixture = {fixture!r} must be a FrogFixture or None.")
    g = config.geometry
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=config.time_step, discrete_contact_approximation="sap"),
        builder,
    )
    kp, maxwell = _flexure_systems(builder, config, 2 * g.finger_count)
    frog = add_frog(plant, flexure_stiffness=kp, flexure_damping=config.flexure_damping, geometry=g)
    expected = tuple(
        name
        for i in range(g.finger_count)
        for name in (frog.proximal_joints[i], frog.distal_joints[i])
    )
    if frog.joint_names != expected:
        raise RuntimeError(f"unexpected FROG actuator order {frog.joint_names}")
    object_instance, object_joint = (
        _add_object(plant, fixture, g) if fixture is not None else (None, None)
    )
    plant.Finalize()
    _connect_flexures(builder, plant, frog, maxwell, config)
    tendon, motor, controller = _add_cable_and_motor(builder, plant, frog, config)
    crosshead = pull_force_log = None
    if fixture is not None and fixture.mount == "pull":
        assert object_instance is not None
        crosshead, pull_force_log = _add_pull_tester(
            builder, plant, fixture.pull, object_instance, config.log_period
        )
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
        (tendon.get_tension_output_port(), "frog.tension"),
        (tendon.get_cable_position_output_port(), "frog.cable_position"),
        (tendon.get_generalized_force_output_port(), "frog.cable_generalized_force"),
        (motor.get_motor_torque_output_port(), "frog.motor_torque"),
        (plant.get_state_output_port(), "plant_state"),
        (plant.get_contact_results_output_port(), "contact_results"),
        (contact.get_output_port(), "frog.finger_contact_force"),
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
        fixture=fixture,
        visualizer=visualizer,
        object_joint=object_joint,
        crosshead=crosshead,
        pull_force_log=pull_force_log,
    )
