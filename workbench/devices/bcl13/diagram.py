"""BCL-13 in a plant, and the whole intuitive-control diagram of 002 Fig. 5 (002 §II-C, §II-D).

``add_bcl13`` loads ``urdf/bcl13/bcl13.urdf`` (see :mod:`workbench.devices.bcl13.model`), welds
the palm frame P at ``X_WP`` and gives every joint actuator PD gains (Kp = k, Kd = 0) about the
rest angle, so under SAP the elastic return is implicit and the actuation input is the chambers'
torque kappa p: tau = kappa p - k (theta - theta_rest) - b theta_dot (params/hand.py).

``build_bcl13_diagram(stream, config, handover)`` assembles 002 Fig. 5 with the single-joint
loop of Fig. 4 thirteen times (one vector system each):

    recording -> supervisor -> Table I mapping -> Kalman filter -> pressure references
      -> saturation filter + C1 -> inlet/exhaust valves -> chambers -> plant
                                   ^-- pressure sensors <--'

around the handed-over object of a :class:`~workbench.devices.bcl13.params.handover.
BCL13Handover` (None: free air), in the grasp scene (``urdf/bcl13/README.md``, "Grasp scene").
Exported ports (``PORTS``): the hand's signals under ``bcl13.`` (``bcl13.joint_state``, ...),
the scene's ``plant_state`` and ``contact_results``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from pydrake.geometry import (
    Meshcat,
    MeshcatVisualizer,
    SceneGraph,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import (
    Body,
    ModelInstanceIndex,
    PdControllerGains,
)
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem, OutputPort
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Demultiplexer,
    LogVectorOutput,
    MatrixGain,
    VectorLogSink,
)

from workbench.core.models import make_parser
from workbench.core.quantity import count, part, quantity, relation, validate, vector
from workbench.devices.bcl13.hand_mapping import JointMapping
from workbench.devices.bcl13.model import actuator_names, bcl13_urdf, joint_names
from workbench.devices.bcl13.params.hand import BCL13Params
from workbench.devices.bcl13.params.handover import PALM_GAP, BCL13Handover
from workbench.devices.bcl13.systems.handover_spring import HandoverSpring
from workbench.devices.bcl13.systems.joint_pressure_reference import JointPressureReference
from workbench.devices.bcl13.systems.kalman_filter import ConstantVelocityKalmanFilter
from workbench.devices.bcl13.systems.sampled_playback import SampledPlayback
from workbench.devices.bcl13.systems.supervisor import FIST, TRACKING, HandTrackingSupervisor
from workbench.devices.bcl13.systems.vector_function import VectorFunction
from workbench.physics.object_shapes import add_free_object
from workbench.physics.objects import ObjectSpec
from workbench.physics.pneumatic_chamber import PneumaticChambers
from workbench.physics.pneumatics import (
    PneumaticSupply,
    PressureControllerParams,
    PressureSensorParams,
    SolenoidValve,
)
from workbench.physics.pressure_controller import PressureController, safe_pressure_limit
from workbench.physics.pressure_sensor import PressureSensor

__all__ = [
    "BCL13_URL",
    "FULL_PRESSURE_MODES",
    "GRASP_HAND_POSITION",
    "PALM_GAP",
    "PORTS",
    "R_WP_GRASP",
    "TRACKING_MODES",
    "BCL13Config",
    "BCL13Diagram",
    "BCL13Handles",
    "BCL13Handover",
    "TrackingStream",
    "add_bcl13",
    "add_object",
    "build_bcl13_diagram",
    "grasp_object_pose",
    "saturation_limit",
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

#: [m] how far out along the palm normal a handed-over object starts (approach_times).
APPROACH_OFFSET = 0.12
#: [N/m] the operator's hold of a handed-over object (ASSUMPTION: a relaxed human hand holding
#: an object still, 1-2 kN/m; critically damped; explicit: sqrt(k/m) h = 0.05 at 0.7 kg, 1 ms).
HANDOVER_STIFFNESS = 1500.0
#: [s/m], [N/m] object contact dissipation and default point stiffness (rigid object).
OBJECT_DISSIPATION = 10.0
OBJECT_STIFFNESS = 1e4
#: The exported output ports of a BCL-13 diagram (``BCL13Diagram.port``): the hand's signals
#: (the ``loggers`` of the same name, joints in B order) and the scene's.
PORTS = (
    "bcl13.mode",
    "bcl13.joint_angle_command",
    "bcl13.filtered_joint_angle",
    "bcl13.pressure_reference",
    "bcl13.measured_pressure",
    "bcl13.chamber_pressure",
    "bcl13.valve_command",
    "bcl13.saturated",
    "bcl13.joint_state",
    "bcl13.joint_torque",
    "plant_state",
    "contact_results",
)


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
        joints = [
            plant.GetJointByName(name, self.model_instance).index() for name in self.joint_names
        ]
        return plant.MakeStateSelectorMatrix(joints)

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


def grasp_object_pose(
    obj: ObjectSpec,
    params: BCL13Params | None = None,
    X_WP: RigidTransform | None = None,
    along: float | None = None,
    gap: float = PALM_GAP,
) -> RigidTransform:
    """X_WO: ``obj`` upright in front of the palm, ``gap`` [m] from the palm's face, its centre
    ``along`` [m] from the wrist along z_P.

    Default ``along``: the power-grasp seat (ASSUMPTION, the geometry of the fist estimate in
    :mod:`workbench.devices.bcl13.params.hand`): the middle finger's proximal phalanx, flexed by
    theta, is tangent to the object (radius R, finger radius r) at its midpoint. In the finger plane
    (x_P, z_P), with the finger base at (0, L) and the phalanx of length l along
    (sin theta, cos theta), the centre lies at the midpoint plus (R + r) along the inward
    normal (cos theta, -sin theta):

        x_c = (l/2) sin theta + (R + r) cos theta,
        z_c = L + (l/2) cos theta - (R + r) sin theta,

    and x_c is fixed by the palm (t/2 + gap + R). The larger root theta (the more wrapped
    finger) is used; if x_c exceeds the reach sqrt((l/2)^2 + (R + r)^2), theta =
    atan2(l/2, R + r) (the closest the phalanx comes).

    With the grasp hand pose the object's z axis is vertical (W z = P y).
    """
    p = BCL13Params() if params is None else params
    X = RigidTransform(R_WP_GRASP, GRASP_HAND_POSITION) if X_WP is None else X_WP
    half_depth = obj.size[0] / 2  # along x_P = x_O (diameter, or the x size)
    x_c = p.palm_thickness / 2 + gap + half_depth
    if along is None:
        half_l = p.link_length[6] / 2  # B-7, the middle finger's proximal phalanx
        arm = half_depth + p.link_radius[6]
        reach = math.hypot(half_l, arm)
        phase = math.atan2(half_l, arm)  # x_c = reach cos(theta - phase)
        theta = phase + math.acos(min(x_c / reach, 1.0))
        z_c = p.palm_length + half_l * math.cos(theta) - arm * math.sin(theta)
    else:
        z_c = float(along)
    p_PO = np.array([x_c, 0.0, z_c])
    # O's z along W z (= P y); O's x along the palm normal.
    R_PO = RotationMatrix(np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]))
    return X @ RigidTransform(R_PO, p_PO)


def add_object(
    plant: MultibodyPlant, obj: ObjectSpec, X_WO: RigidTransform
) -> tuple[ModelInstanceIndex, Body]:
    """A free rigid ``obj`` at ``X_WO`` (point contact: its stiffness, or OBJECT_STIFFNESS)."""
    if obj.shape == "prism":
        raise ValueError(f"object {obj.name!r}: a prism is not supported in the BCL-13 scene.")
    return add_free_object(
        plant,
        obj,
        X_WO,
        default_stiffness=OBJECT_STIFFNESS,
        dissipation=OBJECT_DISSIPATION,
    )


class TrackingStream(Protocol):
    """A hand-tracking recording (e.g. ``rigs.leap_recording.LeapRecording``).

    time (N,) [s], hand_count (N,), confidence (N, 2) and angles (N, 20) [rad], Leap order.
    """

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
    """What the hand and its intuitive-control pipeline are (002 Fig. 5, SI units; validated on
    construction). What a grasp test does (the handed-over object) is a
    :class:`~workbench.devices.bcl13.params.handover.BCL13Handover`.

    Attributes:
        params: the hand.
        time_step: [s] plant (SAP) step; the chambers and the controller run at their own
            periods (PressureControllerParams, PneumaticChambers).
        kalman: (dt [s], sigma^2 [rad^2/s^4], R [rad^2]) of the filter (002 §III-A: 0.02, 1e5,
            0.1).
        supply, valve, sensor, controller: pneumatic parameters (physics.pneumatics); the
            controller's pressure limit is replaced by :func:`saturation_limit` (below
            ``params.max_pressure`` by the loop's worst overshoot).
        seed: the pressure sensors' noise seed.
        log_period: [s] period of the logged signals (the controller's signals are logged at
            the controller period).
    """

    params: BCL13Params = part(BCL13Params, source="params/hand.py")
    time_step: float = quantity(
        1e-3,
        unit="s",
        low=0.0,
        high=5e-3,
        low_open=True,
        source="ASSUMPTION: 1 ms SAP step (the handover spring is explicit, HANDOVER_STIFFNESS)",
    )
    kalman: tuple[float, float, float] = vector(
        (0.02, 1e5, 0.1),
        unit="(s, rad^2/s^4, rad^2)",
        length=3,
        low=0.0,
        low_open=True,
        source="002 §III-A: dt = 20 ms, sigma^2 = 100000, R = 0.1",
    )
    supply: PneumaticSupply = part(PneumaticSupply, source="physics.pneumatics")
    valve: SolenoidValve = part(SolenoidValve, source="physics.pneumatics")
    sensor: PressureSensorParams = part(PressureSensorParams, source="physics.pneumatics")
    controller: PressureControllerParams = part(
        PressureControllerParams, source="physics.pneumatics (002 §II-C, Fig. 4)"
    )
    seed: int = count(0, low=0, high=2**63 - 1, source="the run's seed (the sensors' noise)")
    log_period: float = quantity(
        0.01,
        unit="s",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: 100 Hz logs (the controller's signals at its own period)",
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _supply_above_max_pressure(self) -> str | None:
        if self.supply.supply_pressure <= self.params.max_pressure:
            return (
                f"supply pressure {self.supply.supply_pressure:g} Pa must exceed the joints' "
                f"max_pressure {self.params.max_pressure:g} Pa (gauge)."
            )
        return None

    @relation
    def _loop_reaches_operating_pressure(self) -> str | None:
        limit = saturation_limit(self)
        if limit < self.params.operating_pressure:
            return (
                f"the pressure loop's safe limit {limit:g} Pa is below the hand's "
                f"operating_pressure {self.params.operating_pressure:g} Pa: the joints could not "
                "reach their upper limits; use faster valves, a faster loop or a lower "
                "operating pressure."
            )
        return None


#: Chamber sub-steps per 1 ms update (0.5 ms: the fill of a 2.5 ml chamber takes ~25 ms;
#: tests/bcl13/test_bcl13_pipeline.py checks the fill against 8 sub-steps).
CHAMBER_SUBSTEPS = 2
#: [s] chamber update period.
CHAMBER_TIME_STEP = 1e-3


@dataclass
class BCL13Diagram:
    """The built diagram and named handles.

    Attributes:
        diagram, plant, scene_graph: the Drake objects. hand: BCL13Handles.
        object_body: the grasped object's body (None in free air).
        systems: name -> LeafSystem ("playback", "supervisor", "mapping", "kalman",
            "pressure_reference", "controller", "chambers", "sensor", and "handover" with an
            object).
        loggers: name -> VectorLogSink ("mode", "command", "filtered", "pressure_reference",
            "measured_pressure", "chamber_pressure", "valve_command", "saturated",
            "joint_state" (theta, theta_dot in B order), and "object_state" (q 7, v 6) with an
            object).
        duration: [s] the recording's last sample time.
        handover: the BCL13Handover of the scene (None in free air).
    """

    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: SceneGraph
    hand: BCL13Handles
    object_body: Body | None
    systems: dict[str, LeafSystem]
    loggers: dict[str, VectorLogSink]
    duration: float
    handover: BCL13Handover | None = None

    def port(self, name: str) -> OutputPort:
        """An exported output port of the diagram by its full name (``PORTS``, e.g.
        ``"bcl13.joint_state"``)."""
        return self.diagram.GetOutputPort(name)


def saturation_limit(config: BCL13Config) -> float:
    """[Pa gauge] the saturation filter's limit that keeps every chamber at or below the
    joints' bearable ``max_pressure`` (002 §II-C: "the maximum input pressure can be restricted
    within the range of bearable pressure"): :func:`~workbench.physics.pressure_controller.
    safe_pressure_limit` for the smallest chamber (V0, theta >= 0)."""
    return safe_pressure_limit(
        config.params.max_pressure,
        float(np.min(config.params.dead_volume)),
        config.supply,
        config.valve,
        config.sensor,
        config.controller.control_period,
        CHAMBER_TIME_STEP,
    )


# ---------------------------------------------------------------------------------- building


def _add_plant_and_hand(
    builder: DiagramBuilder, config: BCL13Config, handover: BCL13Handover | None
) -> tuple[MultibodyPlant, SceneGraph, BCL13Handles, _HandedObject | None]:
    """The SAP plant with the hand in the grasp pose (and the handed-over object), finalized,
    the PD actuators' desired state connected (the elastic return's rest)."""
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=config.time_step, discrete_contact_approximation="sap"),
        builder,
    )
    X_WP = RigidTransform(R_WP_GRASP, GRASP_HAND_POSITION)
    hand = add_bcl13(plant, config.params, X_WP)
    handed = None if handover is None else _add_handed_object(plant, handover, config.params, X_WP)
    plant.Finalize()
    builder.Connect(
        builder.AddSystem(ConstantVectorSource(hand.desired_state())).get_output_port(),
        plant.get_desired_state_input_port(hand.model_instance),
    )
    return plant, scene_graph, hand, handed


@dataclass(frozen=True)
class _HandedObject:
    """The handed-over object in the plant: instance, body, hand-over pose X_WO and approach
    pose X_WA (out along the palm normal, where the operator starts)."""

    instance: ModelInstanceIndex
    body: Body
    X_WO: RigidTransform
    X_WA: RigidTransform


def _add_handed_object(
    plant: MultibodyPlant, handover: BCL13Handover, params: BCL13Params, X_WP: RigidTransform
) -> _HandedObject:
    """The free object of ``handover`` at its hand-over pose (or its approach pose)."""
    obj = handover.grasp_object
    X_WO = grasp_object_pose(obj, params, X_WP, handover.object_along, handover.object_gap)
    X_WA = RigidTransform(
        X_WO.rotation(), X_WO.translation() + APPROACH_OFFSET * X_WP.rotation().col(0)
    )
    X_start = X_WO if handover.approach_times is None else X_WA
    instance, body = add_object(plant, obj, X_start)
    return _HandedObject(instance, body, X_WO, X_WA)


def _add_operator_hand(
    builder: DiagramBuilder,
    plant: MultibodyPlant,
    handover: BCL13Handover,
    handed: _HandedObject,
) -> HandoverSpring:
    """The operator's compliant hold of the object (HANDOVER_STIFFNESS, critically damped)
    until ``handover.release_time``, driving the plant's applied spatial force."""
    mass = handover.grasp_object.mass
    # rotational gains from the smallest principal moment: explicit damping d h / I < 2
    # about every axis (the largest moment would make the spin about a thin axis unstable)
    i_min = float(np.min(handed.body.default_rotational_inertia().CalcPrincipalMomentsOfInertia()))
    k_rot = HANDOVER_STIFFNESS * i_min / mass  # same natural frequency as translation
    approach = handover.approach_times
    spring = builder.AddSystem(
        HandoverSpring(
            handed.body.index(),
            handed.X_WO,
            mass,
            plant.gravity_field().gravity_vector(),
            stiffness=HANDOVER_STIFFNESS,
            damping=2 * math.sqrt(HANDOVER_STIFFNESS * mass),
            rotational_stiffness=k_rot,
            rotational_damping=2 * math.sqrt(k_rot * i_min),
            release_time=math.inf if handover.release_time is None else handover.release_time,
            approach=None if approach is None else (handed.X_WA, *approach),
        )
    )
    builder.Connect(plant.get_body_poses_output_port(), spring.GetInputPort("body_poses"))
    builder.Connect(
        plant.get_body_spatial_velocities_output_port(),
        spring.GetInputPort("body_spatial_velocities"),
    )
    builder.Connect(spring.get_output_port(), plant.get_applied_spatial_force_input_port())
    return spring


def _add_tracking(
    builder: DiagramBuilder, stream: TrackingStream, config: BCL13Config
) -> dict[str, LeafSystem]:
    """Recording playback -> supervisor -> Table I mapping -> Kalman filter (002 §II-B-D,
    §III-A): "playback", "supervisor", "mapping", "kalman"."""
    n = len(config.params.stiffness)
    playback = builder.AddSystem(
        SampledPlayback(
            np.asarray(stream.time, dtype=float),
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
    table = JointMapping.from_table(config.params)
    mapping = builder.AddSystem(
        VectorFunction(table.map, 20, n, "leap_angles", "joint_angle_command")
    )
    builder.Connect(supervisor.GetOutputPort("leap_angles"), mapping.get_input_port())
    dt, sigma2, r = config.kalman
    kalman = builder.AddSystem(ConstantVelocityKalmanFilter(n, dt=dt, sigma2=sigma2, R=r))
    builder.Connect(mapping.get_output_port(), kalman.GetInputPort("measurement"))
    return {"playback": playback, "supervisor": supervisor, "mapping": mapping, "kalman": kalman}


def _add_pressure_loops(
    builder: DiagramBuilder, config: BCL13Config, tracking: dict[str, LeafSystem]
) -> dict[str, LeafSystem]:
    """Pressure references -> saturation filter + C1 -> valves -> chambers, closed through the
    pressure sensors (002 Fig. 4, §II-C): "pressure_reference", "controller", "chambers",
    "sensor"."""
    p = config.params
    n = len(p.stiffness)
    limit = saturation_limit(config)
    reference = builder.AddSystem(
        JointPressureReference(
            p.stiffness,
            p.torque_per_pressure,
            p.rest_angle,
            limit,  # the fist: the highest reference the saturation filter passes
            tracking_modes=TRACKING_MODES,
            full_pressure_modes=FULL_PRESSURE_MODES,
            tracking_limit=p.operating_pressure,  # the joints' range end
        )
    )
    builder.Connect(
        tracking["kalman"].GetOutputPort("filtered_position"),
        reference.GetInputPort("joint_angle_reference"),
    )
    builder.Connect(tracking["supervisor"].GetOutputPort("mode"), reference.GetInputPort("mode"))
    controller = builder.AddSystem(
        PressureController(dataclasses.replace(config.controller, pressure_limit=limit), n)
    )
    chambers = builder.AddSystem(
        PneumaticChambers(
            p.dead_volume,
            p.torque_per_pressure,
            config.supply,
            config.valve,
            time_step=CHAMBER_TIME_STEP,
            substeps=CHAMBER_SUBSTEPS,
        )
    )
    sensor = builder.AddSystem(PressureSensor(config.sensor, n, seed=config.seed))
    builder.Connect(reference.get_output_port(), controller.get_pressure_reference_input_port())
    builder.Connect(
        sensor.GetOutputPort("measured_pressure"), controller.get_measured_pressure_input_port()
    )
    builder.Connect(
        controller.get_valve_command_output_port(), chambers.get_valve_command_input_port()
    )
    builder.Connect(chambers.get_chamber_pressure_output_port(), sensor.get_input_port(0))
    return {
        "pressure_reference": reference,
        "controller": controller,
        "chambers": chambers,
        "sensor": sensor,
    }


def _connect_chambers_to_plant(
    builder: DiagramBuilder,
    plant: MultibodyPlant,
    hand: BCL13Handles,
    chambers: PneumaticChambers,
) -> MatrixGain:
    """Joint angles and rates (B order) into the chambers, their torque kappa p into the hand's
    actuation; returns the plant state -> (theta, theta_dot) selector."""
    n = len(hand.joint_names)
    joint_state = builder.AddSystem(MatrixGain(hand.state_selector(plant)))
    builder.Connect(plant.get_state_output_port(), joint_state.get_input_port())
    demux = builder.AddSystem(Demultiplexer([n, n]))
    builder.Connect(joint_state.get_output_port(), demux.get_input_port())
    builder.Connect(demux.get_output_port(0), chambers.get_joint_angle_input_port())
    builder.Connect(demux.get_output_port(1), chambers.get_joint_velocity_input_port())
    builder.Connect(
        chambers.get_joint_torque_output_port(),
        plant.get_actuation_input_port(hand.model_instance),
    )
    return joint_state


def _signals(systems: dict[str, LeafSystem], joint_state: MatrixGain) -> dict[str, OutputPort]:
    """Logger name -> the output port it samples (and exports as ``bcl13.<port>``)."""
    controller = systems["controller"]
    chambers = systems["chambers"]
    return {
        "mode": systems["supervisor"].GetOutputPort("mode"),
        "command": systems["mapping"].get_output_port(),
        "filtered": systems["kalman"].GetOutputPort("filtered_position"),
        "pressure_reference": systems["pressure_reference"].get_output_port(),
        "measured_pressure": systems["sensor"].GetOutputPort("measured_pressure"),
        "chamber_pressure": chambers.get_chamber_pressure_output_port(),
        "valve_command": controller.get_valve_command_output_port(),
        "saturated": controller.get_saturated_output_port(),
        "joint_state": joint_state.get_output_port(),
    }


#: Logger name -> exported port name of the hand's signals (``PORTS``).
_EXPORTED = {
    "mode": "bcl13.mode",
    "command": "bcl13.joint_angle_command",
    "filtered": "bcl13.filtered_joint_angle",
    "pressure_reference": "bcl13.pressure_reference",
    "measured_pressure": "bcl13.measured_pressure",
    "chamber_pressure": "bcl13.chamber_pressure",
    "valve_command": "bcl13.valve_command",
    "saturated": "bcl13.saturated",
    "joint_state": "bcl13.joint_state",
}


def _add_loggers(
    builder: DiagramBuilder,
    signals: dict[str, OutputPort],
    config: BCL13Config,
    control_period: float,
    object_state: OutputPort | None,
) -> dict[str, VectorLogSink]:
    """A VectorLogSink per signal at ``config.log_period`` (the valve commands at the
    controller's ``control_period`` [s]), and "object_state" with an object."""
    rates = {name: config.log_period for name in signals}
    rates["valve_command"] = control_period
    ports = dict(signals)
    if object_state is not None:
        ports["object_state"] = object_state
        rates["object_state"] = config.log_period
    return {
        name: LogVectorOutput(port, builder, publish_period=rates[name])
        for name, port in ports.items()
    }


def _export_ports(
    builder: DiagramBuilder,
    plant: MultibodyPlant,
    signals: dict[str, OutputPort],
    chambers: PneumaticChambers,
) -> None:
    """The ``PORTS``: the hand's signals under ``bcl13.``, the scene's plant state and contact
    results."""
    for name, port in signals.items():
        builder.ExportOutput(port, _EXPORTED[name])
    builder.ExportOutput(chambers.get_joint_torque_output_port(), "bcl13.joint_torque")
    builder.ExportOutput(plant.get_state_output_port(), "plant_state")
    builder.ExportOutput(plant.get_contact_results_output_port(), "contact_results")


def build_bcl13_diagram(
    stream: TrackingStream,
    config: BCL13Config | None = None,
    handover: BCL13Handover | None = None,
    meshcat: Meshcat | None = None,
) -> BCL13Diagram:
    """002 Fig. 5 on the model: ``stream`` -> supervisor -> Table I mapping -> Kalman filter ->
    pressure references -> 13 pressure loops (Fig. 4) -> BCL-13, around the object of
    ``handover`` (None: free air), optionally visualised in ``meshcat``."""
    cfg = BCL13Config() if config is None else config
    if not isinstance(cfg, BCL13Config):
        raise ValueError(f"config = {type(cfg).__name__} must be a BCL13Config.")
    if handover is not None and not isinstance(handover, BCL13Handover):
        raise ValueError(f"handover = {type(handover).__name__} must be a BCL13Handover or None.")
    builder = DiagramBuilder()
    plant, scene_graph, hand, handed = _add_plant_and_hand(builder, cfg, handover)
    systems: dict[str, LeafSystem] = {}
    if handed is not None:
        assert handover is not None
        spring = _add_operator_hand(builder, plant, handover, handed)
    systems.update(_add_tracking(builder, stream, cfg))
    systems.update(_add_pressure_loops(builder, cfg, systems))
    chambers = systems["chambers"]
    assert isinstance(chambers, PneumaticChambers)
    joint_state = _connect_chambers_to_plant(builder, plant, hand, chambers)
    signals = _signals(systems, joint_state)
    object_state = None if handed is None else plant.get_state_output_port(handed.instance)
    control_period = systems["controller"].control_period  # type: ignore[attr-defined]
    loggers = _add_loggers(builder, signals, cfg, control_period, object_state)
    _export_ports(builder, plant, signals, chambers)
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    diagram.set_name("bcl13")
    if handed is not None:
        systems["handover"] = spring
    return BCL13Diagram(
        diagram=diagram,
        plant=plant,
        scene_graph=scene_graph,
        hand=hand,
        object_body=None if handed is None else handed.body,
        systems=systems,
        loggers=loggers,
        duration=float(np.asarray(stream.time, dtype=float)[-1]),
        handover=handover,
    )
