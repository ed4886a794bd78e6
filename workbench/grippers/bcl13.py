"""BCL-13 in a plant, and the whole intuitive-control diagram of 002 Fig. 5 (002 §II-C, §II-D).

``add_bcl13`` loads ``urdf/bcl13/bcl13.urdf`` (see :mod:`workbench.grippers.bcl13_model`), welds
the palm frame P at ``X_WP`` and gives every joint actuator PD gains (Kp = k, the joint's
elastic stiffness, Kd = 0: the model file already carries the viscous damping) about the rest
angle. Under SAP the elastic return is then implicit; the actuation input is the chambers'
torque kappa p (:mod:`workbench.systems.pneumatic_chamber`). Joint torque:

    tau = kappa p - k (theta - theta_rest) - b theta_dot      (params.bcl13, module docstring)

``build_bcl13_diagram`` assembles 002 Fig. 5 with the single-joint loop of Fig. 4 thirteen
times (one vector system each):

    recording -> supervisor -> Table I mapping -> Kalman filter -> pressure references
      -> saturation filter + C1 -> inlet/exhaust valves -> chambers -> plant
                                   ^-- pressure sensors <--'

Grasp scene (002 Fig. 10, 11): the hand is held with its palm vertical, facing +x of the world,
the thumb side up (P y = W z) and the fingers pointing along -y of the world (P z = -W y), so a
vertical object in front of the palm is wrapped by fingers curling in horizontal planes and its
weight acts along the bending axes. The object stands on a support table that can be lowered
away (``table_drop_time``): the object is then held by the hand alone (the lift by the 6-axis
manipulator of 002 §III-B, with the hand still).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from pydrake.geometry import (
    AddContactMaterial,
    Box,
    Cylinder,
    Ellipsoid,
    Meshcat,
    MeshcatVisualizer,
    ProximityProperties,
    SceneGraph,
    Sphere,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import (
    Body,
    FixedOffsetFrame,
    ModelInstanceIndex,
    PdControllerGains,
    PrismaticJoint,
    QuaternionFloatingJoint,
    SpatialInertia,
    UnitInertia,
)
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Demultiplexer,
    LogVectorOutput,
    MatrixGain,
    TrajectorySource,
    VectorLogSink,
)
from pydrake.trajectories import PiecewisePolynomial

from workbench.grippers.bcl13_model import actuator_names, bcl13_urdf, joint_names
from workbench.grippers.hand_mapping import JointMapping
from workbench.models import make_parser
from workbench.params.bcl13 import BCL13Params
from workbench.params.objects import ObjectSpec
from workbench.params.pneumatics import (
    PneumaticSupply,
    PressureControllerParams,
    PressureSensorParams,
    SolenoidValve,
)
from workbench.systems.bcl13_supervisor import FIST, TRACKING, HandTrackingSupervisor
from workbench.systems.joint_pressure_reference import JointPressureReference
from workbench.systems.kalman_filter import ConstantVelocityKalmanFilter
from workbench.systems.pneumatic_chamber import PneumaticChambers
from workbench.systems.pressure_controller import PressureController
from workbench.systems.pressure_sensor import PressureSensor
from workbench.systems.sampled_playback import SampledPlayback
from workbench.systems.vector_function import VectorFunction

__all__ = [
    "BCL13_URL",
    "FULL_PRESSURE_MODES",
    "GRASP_HAND_POSITION",
    "R_WP_GRASP",
    "TRACKING_MODES",
    "BCL13Config",
    "BCL13Diagram",
    "BCL13Handles",
    "TrackingStream",
    "add_bcl13",
    "add_object",
    "add_support_table",
    "build_bcl13_diagram",
    "grasp_object_pose",
]

BCL13_URL = "package://workbench_models/bcl13/bcl13.urdf"
#: Supervisor modes in which the joints follow the filtered angles / get the maximum pressure.
TRACKING_MODES = (TRACKING,)
FULL_PRESSURE_MODES = (FIST,)

#: R_WP of the grasp scene: columns x_P = W x (palm normal), y_P = W z (thumb side up),
#: z_P = -W y (fingers).
R_WP_GRASP = RotationMatrix(np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]))
#: [m] p_WP of the grasp scene (the wrist 0.25 m above the floor plane z = 0).
GRASP_HAND_POSITION = (0.0, 0.0, 0.25)

#: [m] support table: half-size (x, y) and thickness (ASSUMPTION: a small stand).
TABLE_HALF_SIZE = (0.06, 0.06)
TABLE_THICKNESS = 0.01
#: [kg] table mass; [N/m], [N s/m] its lift's PD gains (a stiff position-controlled stage).
TABLE_MASS = 0.5
TABLE_STIFFNESS = 2e4
TABLE_DAMPING = 400.0
#: [m] gap between the palm's front face and the object (ASSUMPTION: hand placed by the user).
PALM_GAP = 0.004
#: [s/m], [N/m] object contact dissipation and default point stiffness (rigid object).
OBJECT_DISSIPATION = 10.0
OBJECT_STIFFNESS = 1e4


@dataclass(frozen=True)
class BCL13Handles:
    """What ``add_bcl13`` adds.

    Attributes:
        model_instance: the hand's instance. joint_names: the 13 joints in B order.
        params: the BCL13Params of the model. X_WP: the palm pose.
    """

    model_instance: ModelInstanceIndex
    joint_names: tuple[str, ...]
    params: BCL13Params
    X_WP: RigidTransform

    def state_selector(self, plant: MultibodyPlant) -> np.ndarray:
        """(2n, plant states) matrix: the full plant state -> (theta, theta_dot) in B order
        (Drake's state order is not the B order)."""
        nq = plant.num_positions()
        select = np.zeros((2 * len(self.joint_names), plant.num_multibody_states()))
        n = len(self.joint_names)
        for i, name in enumerate(self.joint_names):
            joint = plant.GetJointByName(name, self.model_instance)
            select[i, joint.position_start()] = 1.0
            select[n + i, nq + joint.velocity_start()] = 1.0
        return select

    def desired_state(self) -> np.ndarray:
        """[rad, rad/s] the PD actuators' desired state: the rest angles, zero velocity."""
        rest = np.asarray(self.params.rest_angle, dtype=float)
        return np.concatenate([rest, np.zeros_like(rest)])


def add_bcl13(
    plant: MultibodyPlant,
    params: BCL13Params | None = None,
    X_WP: RigidTransform | None = None,
) -> BCL13Handles:
    """Add BCL-13 to an unfinalized plant, palm frame P welded at ``X_WP`` (default identity).

    Connect ``plant.get_desired_state_input_port(handles.model_instance)`` to
    ``handles.desired_state()`` (the elastic return's rest) and the instance's actuation input
    to the chamber torques kappa p [N m] (B order).
    """
    if plant.is_finalized():
        raise ValueError("add_bcl13 needs an unfinalized plant.")
    p = BCL13Params() if params is None else params
    parser = make_parser(plant)
    if p == BCL13Params():
        (instance,) = parser.AddModels(url=BCL13_URL)
    else:
        (instance,) = parser.AddModelsFromString(bcl13_urdf(p), "urdf")
    X = RigidTransform() if X_WP is None else X_WP
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("palm", instance), X)
    names = joint_names()
    for actuator_name, k in zip(actuator_names(), p.stiffness, strict=True):
        actuator = plant.GetJointActuatorByName(actuator_name, instance)
        actuator.set_controller_gains(PdControllerGains(p=float(k), d=0.0))
    return BCL13Handles(model_instance=instance, joint_names=names, params=p, X_WP=X)


def _shape(obj: ObjectSpec) -> tuple[object, UnitInertia]:
    """Drake shape and unit inertia about the centroid of ``obj`` (frame O, z up)."""
    if obj.shape == "sphere":
        r = obj.size[0] / 2
        return Sphere(r), UnitInertia.SolidSphere(r)
    if obj.shape == "cylinder":
        r, h = obj.size[0] / 2, obj.size[1]
        return Cylinder(r, h), UnitInertia.SolidCylinder(r, h, [0, 0, 1])
    if obj.shape == "ellipsoid":
        a, b, c = (s / 2 for s in obj.size)
        return Ellipsoid(a, b, c), UnitInertia.SolidEllipsoid(a, b, c)
    if obj.shape == "box":
        return Box(*obj.size), UnitInertia.SolidBox(*obj.size)
    raise ValueError(
        f"object {obj.name!r}: shape {obj.shape!r} is not supported in the BCL-13 scene; "
        "use sphere, cylinder, ellipsoid or box."
    )


def grasp_object_pose(
    obj: ObjectSpec, params: BCL13Params | None = None, X_WP: RigidTransform | None = None
) -> RigidTransform:
    """X_WO: ``obj`` upright in front of the palm, centred on the middle finger's proximal
    phalanx (z_P = palm length + half the proximal link), PALM_GAP from the palm's face.

    With the grasp hand pose the object's z axis is vertical (W z = P y).
    """
    p = BCL13Params() if params is None else params
    X = RigidTransform(R_WP_GRASP, GRASP_HAND_POSITION) if X_WP is None else X_WP
    half_depth = obj.grasp_width / 2  # along x_P (the palm normal)
    middle_proximal = p.link_length[6]  # B-7, the middle finger's proximal link
    p_PO = np.array(
        [p.palm_thickness / 2 + PALM_GAP + half_depth, 0.0, p.palm_length + 0.5 * middle_proximal]
    )
    # O's z along W z (= P y); O's x along the palm normal.
    R_PO = RotationMatrix(np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]))
    return X @ RigidTransform(R_PO, p_PO)


def add_object(
    plant: MultibodyPlant, obj: ObjectSpec, X_WO: RigidTransform
) -> tuple[ModelInstanceIndex, Body]:
    """A free rigid ``obj`` at ``X_WO`` (point contact: its stiffness, or OBJECT_STIFFNESS)."""
    instance = plant.AddModelInstance(f"object_{obj.name}")
    shape, unit = _shape(obj)
    body = plant.AddRigidBody(obj.name, instance, SpatialInertia(obj.mass, np.zeros(3), unit))
    props = ProximityProperties()
    AddContactMaterial(
        dissipation=OBJECT_DISSIPATION,
        point_stiffness=OBJECT_STIFFNESS if obj.stiffness is None else obj.stiffness,
        friction=CoulombFriction(obj.friction, obj.friction),
        properties=props,
    )
    plant.RegisterCollisionGeometry(body, RigidTransform(), shape, f"{obj.name}_collision", props)
    plant.RegisterVisualGeometry(
        body, RigidTransform(), shape, f"{obj.name}_visual", np.array([0.9, 0.6, 0.2, 0.9])
    )
    joint = plant.AddJoint(
        QuaternionFloatingJoint(f"{obj.name}_free", plant.world_frame(), body.body_frame())
    )
    joint.SetDefaultPose(X_WO)
    return instance, body


def add_support_table(
    plant: MultibodyPlant, top_center_W: np.ndarray, friction: float = 0.5
) -> tuple[ModelInstanceIndex, PrismaticJoint]:
    """A table whose top face is centred at ``top_center_W`` [m], on a vertical prismatic
    joint (q = 0 there, q < 0 lowers it) held by a PD actuator (TABLE_STIFFNESS,
    TABLE_DAMPING); drive its desired state to lower it away from the object."""
    instance = plant.AddModelInstance("support_table")
    hx, hy = TABLE_HALF_SIZE
    box = Box(2 * hx, 2 * hy, TABLE_THICKNESS)
    body = plant.AddRigidBody(
        "support_table", instance, SpatialInertia.SolidBoxWithMass(TABLE_MASS, *box.size())
    )
    centre = np.asarray(top_center_W, dtype=float) - np.array([0, 0, TABLE_THICKNESS / 2])
    frame = plant.AddFrame(
        FixedOffsetFrame("support_table_rest", plant.world_frame(), RigidTransform(centre))
    )
    joint = plant.AddJoint(
        PrismaticJoint("support_table_lift", frame, body.body_frame(), [0.0, 0.0, 1.0])
    )
    actuator = plant.AddJointActuator("support_table_lift", joint)
    actuator.set_controller_gains(PdControllerGains(p=TABLE_STIFFNESS, d=TABLE_DAMPING))
    props = ProximityProperties()
    AddContactMaterial(
        dissipation=OBJECT_DISSIPATION,
        point_stiffness=OBJECT_STIFFNESS,
        friction=CoulombFriction(friction, friction),
        properties=props,
    )
    plant.RegisterCollisionGeometry(body, RigidTransform(), box, "support_table", props)
    plant.RegisterVisualGeometry(body, RigidTransform(), box, "support_table_visual",
                                 np.array([0.55, 0.45, 0.35, 1.0]))  # fmt: skip
    return instance, joint


class TrackingStream(Protocol):
    """A hand-tracking recording (e.g. :class:`workbench.rigs.leap_recording.LeapRecording`):
    time (N,) [s], hand_count (N,), confidence (N, 2) and angles (N, 20) [rad], Leap order."""

    @property
    def time(self) -> np.ndarray: ...
    @property
    def hand_count(self) -> np.ndarray: ...
    @property
    def confidence(self) -> np.ndarray: ...
    @property
    def angles(self) -> np.ndarray: ...


@dataclass(frozen=True)
class BCL13Config:
    """The intuitive-control diagram of 002 Fig. 5 (SI units).

    Attributes:
        params: the hand.
        time_step: [s] plant (SAP) step; the chambers and the controller run at their own
            periods (PressureControllerParams, PneumaticChambers).
        grasp_object: an object to grasp in front of the palm (None: free air).
        table_drop_time: [s] when the support table starts lowering (None: it stays).
        table_drop: [m] how far it lowers, in TABLE_DROP_DURATION.
        kalman: (dt [s], sigma^2, R) of the filter (002 §III-A: 0.02, 1e5, 0.1).
        supply, valve, sensor, controller: pneumatic parameters (params.pneumatics); the
            controller's pressure limit is replaced by ``params.max_pressure``.
        seed: the pressure sensors' noise seed.
        log_period: [s] period of the logged signals (the controller's signals are logged at
            the controller period).
    """

    params: BCL13Params = field(default_factory=BCL13Params)
    time_step: float = 1e-3
    grasp_object: ObjectSpec | None = None
    table_drop_time: float | None = None
    table_drop: float = 0.05
    kalman: tuple[float, float, float] = (0.02, 1e5, 0.1)
    supply: PneumaticSupply = field(default_factory=PneumaticSupply)
    valve: SolenoidValve = field(default_factory=SolenoidValve)
    sensor: PressureSensorParams = field(default_factory=PressureSensorParams)
    controller: PressureControllerParams = field(default_factory=PressureControllerParams)
    seed: int = 0
    log_period: float = 0.01

    def __post_init__(self) -> None:
        if not (math.isfinite(self.time_step) and 0 < self.time_step <= 5e-3):
            raise ValueError(f"time_step = {self.time_step!r} s must be in (0, 0.005] s.")
        if self.table_drop_time is not None and not (
            math.isfinite(self.table_drop_time) and self.table_drop_time >= 0
        ):
            raise ValueError(f"table_drop_time = {self.table_drop_time!r} s must be >= 0.")
        if not (math.isfinite(self.table_drop) and 0 < self.table_drop <= 0.2):
            raise ValueError(f"table_drop = {self.table_drop!r} m must be in (0, 0.2] m.")
        if self.table_drop_time is not None and self.grasp_object is None:
            raise ValueError("table_drop_time needs a grasp_object (the table carries it).")
        if not (math.isfinite(self.log_period) and self.log_period > 0):
            raise ValueError(f"log_period = {self.log_period!r} s must be > 0.")
        if self.supply.supply_pressure <= self.params.max_pressure:
            raise ValueError(
                f"supply pressure {self.supply.supply_pressure:g} Pa must exceed the joints' "
                f"max_pressure {self.params.max_pressure:g} Pa (gauge)."
            )


#: Chamber sub-steps per 1 ms update (0.5 ms: the fill of a 2.5 ml chamber takes ~25 ms;
#: tests/test_bcl13_pipeline.py checks the pressure trace against 8 sub-steps).
CHAMBER_SUBSTEPS = 2
#: [s] the support table lowers by ``table_drop`` in this time (a 0.1 m/s stage).
TABLE_DROP_DURATION = 0.5


@dataclass
class BCL13Diagram:
    """The built diagram and named handles.

    Attributes:
        diagram, plant, scene_graph: the Drake objects. hand: BCL13Handles.
        object_body: the grasped object's body (None in free air); table_joint: the support's
            lift (None in free air).
        systems: name -> LeafSystem ("playback", "supervisor", "mapping", "kalman",
            "pressure_reference", "controller", "chambers", "sensor").
        loggers: name -> VectorLogSink ("mode", "command", "filtered", "pressure_reference",
            "measured_pressure", "chamber_pressure", "valve_command", "saturated",
            "joint_state" (theta, theta_dot in B order), and "object_state" (q 7, v 6) with an
            object).
        duration: [s] the recording's last sample time.
    """

    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: SceneGraph
    hand: BCL13Handles
    object_body: Body | None
    table_joint: PrismaticJoint | None
    systems: dict[str, LeafSystem]
    loggers: dict[str, VectorLogSink]
    duration: float


def _table_reference(config: BCL13Config) -> PiecewisePolynomial:
    """[m, m/s] the table's desired (q, v): 0 until the drop, then down by table_drop."""
    if config.table_drop_time is None:
        return PiecewisePolynomial(np.zeros((2, 1)))
    t0 = config.table_drop_time
    t1 = t0 + TABLE_DROP_DURATION
    speed = -config.table_drop / TABLE_DROP_DURATION
    knots = np.array([[0.0, 0.0, -config.table_drop, -config.table_drop], [0.0, speed, speed, 0.0]])
    # velocity ramps 0 -> speed at t0 and speed -> 0 at t1 within 1 ms (a trapezoid)
    return PiecewisePolynomial.FirstOrderHold([t0 - 1e-3, t0, t1, t1 + 1e-3], knots)


def build_bcl13_diagram(
    stream: TrackingStream, config: BCL13Config | None = None, meshcat: Meshcat | None = None
) -> BCL13Diagram:
    """002 Fig. 5 on the model: ``stream`` -> supervisor -> Table I mapping -> Kalman filter ->
    pressure references -> 13 pressure loops (Fig. 4) -> BCL-13 (+ object on a table)."""
    cfg = BCL13Config() if config is None else config
    p = cfg.params
    n = len(p.stiffness)
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=cfg.time_step, discrete_contact_approximation="sap"),
        builder,
    )
    X_WP = RigidTransform(R_WP_GRASP, GRASP_HAND_POSITION)
    hand = add_bcl13(plant, p, X_WP)
    object_body = table_joint = table_instance = None
    object_instance = None
    if cfg.grasp_object is not None:
        X_WO = grasp_object_pose(cfg.grasp_object, p, X_WP)
        object_instance, object_body = add_object(plant, cfg.grasp_object, X_WO)
        top = X_WO.translation() - np.array([0.0, 0.0, cfg.grasp_object.height / 2])
        table_instance, table_joint = add_support_table(plant, top)
    plant.Finalize()

    builder.Connect(
        builder.AddSystem(ConstantVectorSource(hand.desired_state())).get_output_port(),
        plant.get_desired_state_input_port(hand.model_instance),
    )
    if table_instance is not None:
        table_ref = builder.AddSystem(TrajectorySource(_table_reference(cfg)))
        builder.Connect(
            table_ref.get_output_port(), plant.get_desired_state_input_port(table_instance)
        )
        gravity = TABLE_MASS * float(np.linalg.norm(plant.gravity_field().gravity_vector()))
        builder.Connect(  # feedforward: the stage carries its own weight
            builder.AddSystem(ConstantVectorSource([gravity])).get_output_port(),
            plant.get_actuation_input_port(table_instance),
        )

    rec_time = np.asarray(stream.time, dtype=float)
    playback = builder.AddSystem(
        SampledPlayback(
            rec_time,
            {
                "hand_count": np.asarray(stream.hand_count, dtype=float),
                "confidence": np.asarray(stream.confidence, dtype=float),
                "leap_angles": np.asarray(stream.angles, dtype=float),
            },
        )
    )
    supervisor = builder.AddSystem(HandTrackingSupervisor())
    for name in ("hand_count", "confidence", "leap_angles"):
        builder.Connect(playback.channel_port(name), supervisor.GetInputPort(name))
    mapping_table = JointMapping.from_table(p)
    mapping = builder.AddSystem(
        VectorFunction(mapping_table.map, 20, n, "leap_angles", "joint_angle_command")
    )
    builder.Connect(supervisor.GetOutputPort("leap_angles"), mapping.get_input_port())
    dt, sigma2, r = cfg.kalman
    kalman = builder.AddSystem(ConstantVelocityKalmanFilter(n, dt=dt, sigma2=sigma2, R=r))
    builder.Connect(mapping.get_output_port(), kalman.GetInputPort("measurement"))
    reference = builder.AddSystem(
        JointPressureReference(
            p.stiffness,
            p.torque_per_pressure,
            p.rest_angle,
            p.max_pressure,
            tracking_modes=TRACKING_MODES,
            full_pressure_modes=FULL_PRESSURE_MODES,
        )
    )
    builder.Connect(
        kalman.GetOutputPort("filtered_position"),
        reference.GetInputPort("joint_angle_reference"),
    )
    builder.Connect(supervisor.GetOutputPort("mode"), reference.GetInputPort("mode"))
    controller = builder.AddSystem(
        PressureController(dataclasses.replace(cfg.controller, pressure_limit=p.max_pressure), n)
    )
    chambers = builder.AddSystem(
        PneumaticChambers(
            p.dead_volume,
            p.torque_per_pressure,
            cfg.supply,
            cfg.valve,
            substeps=CHAMBER_SUBSTEPS,
        )
    )
    sensor = builder.AddSystem(PressureSensor(cfg.sensor, n, seed=cfg.seed))
    builder.Connect(reference.get_output_port(), controller.get_pressure_reference_input_port())
    builder.Connect(
        sensor.GetOutputPort("measured_pressure"), controller.get_measured_pressure_input_port()
    )
    builder.Connect(
        controller.get_valve_command_output_port(), chambers.get_valve_command_input_port()
    )
    builder.Connect(chambers.get_chamber_pressure_output_port(), sensor.get_input_port(0))
    select = hand.state_selector(plant)  # plant state -> (theta, theta_dot) in B order
    joint_state = builder.AddSystem(MatrixGain(select))
    builder.Connect(plant.get_state_output_port(), joint_state.get_input_port())
    demux = builder.AddSystem(Demultiplexer([n, n]))
    builder.Connect(joint_state.get_output_port(), demux.get_input_port())
    builder.Connect(demux.get_output_port(0), chambers.get_joint_angle_input_port())
    builder.Connect(demux.get_output_port(1), chambers.get_joint_velocity_input_port())
    builder.Connect(
        chambers.get_joint_torque_output_port(),
        plant.get_actuation_input_port(hand.model_instance),
    )

    period = cfg.log_period
    fast = controller.control_period
    logged = {
        "mode": (supervisor.GetOutputPort("mode"), period),
        "command": (mapping.get_output_port(), period),
        "filtered": (kalman.GetOutputPort("filtered_position"), period),
        "pressure_reference": (reference.get_output_port(), period),
        "measured_pressure": (sensor.GetOutputPort("measured_pressure"), period),
        "chamber_pressure": (chambers.get_chamber_pressure_output_port(), period),
        "valve_command": (controller.get_valve_command_output_port(), fast),
        "saturated": (controller.get_saturated_output_port(), period),
        "joint_state": (joint_state.get_output_port(), period),
    }
    if object_instance is not None:
        logged["object_state"] = (plant.get_state_output_port(object_instance), period)
    loggers = {
        name: LogVectorOutput(port, builder, publish_period=rate)
        for name, (port, rate) in logged.items()
    }
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    systems = {
        "playback": playback,
        "supervisor": supervisor,
        "mapping": mapping,
        "kalman": kalman,
        "pressure_reference": reference,
        "controller": controller,
        "chambers": chambers,
        "sensor": sensor,
    }
    return BCL13Diagram(
        diagram=diagram,
        plant=plant,
        scene_graph=scene_graph,
        hand=hand,
        object_body=object_body,
        table_joint=table_joint,
        systems=systems,
        loggers=loggers,
        duration=float(rec_time[-1]),
    )
