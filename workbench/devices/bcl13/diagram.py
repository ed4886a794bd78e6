"""BCL-13 in a plant, and the whole intuitive-control diagram of 002 Fig. 5 (002 §II-C, §II-D).

``add_bcl13`` loads ``urdf/bcl13/bcl13.urdf`` (see :mod:`workbench.devices.bcl13.model`), welds
the palm frame P at ``X_WP`` and gives every joint actuator PD gains (Kp = k, the joint's
elastic stiffness, Kd = 0: the model file already carries the viscous damping) about the rest
angle. Under SAP the elastic return is then implicit; the actuation input is the chambers'
torque kappa p (:mod:`workbench.physics.pneumatic_chamber`). Joint torque:

    tau = kappa p - k (theta - theta_rest) - b theta_dot      (params.bcl13, module docstring)

``build_bcl13_diagram`` assembles 002 Fig. 5 with the single-joint loop of Fig. 4 thirteen
times (one vector system each):

    recording -> supervisor -> Table I mapping -> Kalman filter -> pressure references
      -> saturation filter + C1 -> inlet/exhaust valves -> chambers -> plant
                                   ^-- pressure sensors <--'

Grasp scene (002 Fig. 10, 11): the hand is held with its palm vertical, facing +x of the world,
the thumb side up (P y = W z) and the fingers pointing along -y of the world (P z = -W y), so a
vertical object in front of the palm is wrapped by fingers curling in horizontal planes and its
weight acts along the bending axes. The object is handed over (002 Fig. 10b: "a mango was sent
to the grasping region"): the operator's hand, a compliant 6-DOF spring carrying its weight
(HANDOVER_STIFFNESS), holds it in the grasp region until ``release_time``; then only the hand
holds it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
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
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Demultiplexer,
    LogVectorOutput,
    MatrixGain,
    VectorLogSink,
)

from workbench.core.models import make_parser
from workbench.devices.bcl13.hand_mapping import JointMapping
from workbench.devices.bcl13.model import actuator_names, bcl13_urdf, joint_names
from workbench.devices.bcl13.params.hand import BCL13Params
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
    "R_WP_GRASP",
    "TRACKING_MODES",
    "BCL13Config",
    "BCL13Diagram",
    "BCL13Handles",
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

#: [m] gap between the palm's front face and the object (ASSUMPTION: hand placed by the user).
PALM_GAP = 0.002
#: [m] how far out along the palm normal a handed-over object starts (approach_times).
APPROACH_OFFSET = 0.12
#: [N/m] the operator's hold of a handed-over object (ASSUMPTION: a relaxed human hand holding
#: an object still, 1-2 kN/m; critically damped; explicit: sqrt(k/m) h = 0.05 at 0.7 kg, 1 ms).
HANDOVER_STIFFNESS = 1500.0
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
    theta, is
    tangent to the object (radius R, finger radius r) at its midpoint. In the finger plane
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
    """The intuitive-control diagram of 002 Fig. 5 (SI units).

    Attributes:
        params: the hand.
        time_step: [s] plant (SAP) step; the chambers and the controller run at their own
            periods (PressureControllerParams, PneumaticChambers).
        grasp_object: an object to grasp in front of the palm (None: free air), held by the
            operator's hand
            (:class:`~workbench.devices.bcl13.systems.handover_spring.HandoverSpring`)
            until ``release_time``.
        release_time: [s] when the operator lets the object go (None: never).
        approach_times: [s] (t0, t1): the operator brings the object in from APPROACH_OFFSET
            out along the palm normal between t0 and t1 (None: it starts in place).
        object_along: [m] z_P of the object's centre (None: :func:`grasp_object_pose`'s).
        object_gap: [m] between the palm's face and the object.
        kalman: (dt [s], sigma^2, R) of the filter (002 §III-A: 0.02, 1e5, 0.1).
        supply, valve, sensor, controller: pneumatic parameters (params.pneumatics); the
            controller's pressure limit is replaced by :func:`saturation_limit` (below
            ``params.max_pressure`` by the loop's worst overshoot).
        seed: the pressure sensors' noise seed.
        log_period: [s] period of the logged signals (the controller's signals are logged at
            the controller period).
    """

    params: BCL13Params = field(default_factory=BCL13Params)
    time_step: float = 1e-3
    grasp_object: ObjectSpec | None = None
    release_time: float | None = None
    approach_times: tuple[float, float] | None = None
    object_along: float | None = None
    object_gap: float = PALM_GAP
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
        if self.release_time is not None and not (
            math.isfinite(self.release_time) and self.release_time >= 0
        ):
            raise ValueError(f"release_time = {self.release_time!r} s must be finite and >= 0.")
        if not (math.isfinite(self.log_period) and self.log_period > 0):
            raise ValueError(f"log_period = {self.log_period!r} s must be > 0.")
        if self.supply.supply_pressure <= self.params.max_pressure:
            raise ValueError(
                f"supply pressure {self.supply.supply_pressure:g} Pa must exceed the joints' "
                f"max_pressure {self.params.max_pressure:g} Pa (gauge)."
            )
        if saturation_limit(self) < self.params.operating_pressure:
            raise ValueError(
                f"the pressure loop's safe limit {saturation_limit(self):g} Pa is below the "
                f"hand's operating_pressure {self.params.operating_pressure:g} Pa: the joints "
                "could not reach their upper limits; use faster valves, a faster loop or a "
                "lower operating pressure."
            )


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
    systems: dict[str, LeafSystem]
    loggers: dict[str, VectorLogSink]
    duration: float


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


def build_bcl13_diagram(
    stream: TrackingStream, config: BCL13Config | None = None, meshcat: Meshcat | None = None
) -> BCL13Diagram:
    """002 Fig. 5 on the model: ``stream`` -> supervisor -> Table I mapping -> Kalman filter ->
    pressure references -> 13 pressure loops (Fig. 4) -> BCL-13 (+ a handed-over object)."""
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
    object_body = handover = object_instance = None
    if cfg.grasp_object is not None:
        X_WO = grasp_object_pose(cfg.grasp_object, p, X_WP, cfg.object_along, cfg.object_gap)
        # the approach pose: out along the palm normal, where the operator starts
        X_WA = RigidTransform(
            X_WO.rotation(), X_WO.translation() + APPROACH_OFFSET * X_WP.rotation().col(0)
        )
        X_start = X_WO if cfg.approach_times is None else X_WA
        object_instance, object_body = add_object(plant, cfg.grasp_object, X_start)
    plant.Finalize()

    builder.Connect(
        builder.AddSystem(ConstantVectorSource(hand.desired_state())).get_output_port(),
        plant.get_desired_state_input_port(hand.model_instance),
    )
    if object_body is not None:
        obj = cfg.grasp_object
        assert obj is not None
        # rotational gains from the smallest principal moment: explicit damping d h / I < 2
        # about every axis (the largest moment would make the spin about a thin axis unstable)
        i_min = float(
            np.min(object_body.default_rotational_inertia().CalcPrincipalMomentsOfInertia())
        )
        k_rot = HANDOVER_STIFFNESS * i_min / obj.mass  # same natural frequency as translation
        handover = builder.AddSystem(
            HandoverSpring(
                object_body.index(),
                X_WO,
                obj.mass,
                plant.gravity_field().gravity_vector(),
                stiffness=HANDOVER_STIFFNESS,
                damping=2 * math.sqrt(HANDOVER_STIFFNESS * obj.mass),
                rotational_stiffness=k_rot,
                rotational_damping=2 * math.sqrt(k_rot * i_min),
                release_time=math.inf if cfg.release_time is None else cfg.release_time,
                approach=None if cfg.approach_times is None else (X_WA, *cfg.approach_times),
            )
        )
        builder.Connect(plant.get_body_poses_output_port(), handover.GetInputPort("body_poses"))
        builder.Connect(
            plant.get_body_spatial_velocities_output_port(),
            handover.GetInputPort("body_spatial_velocities"),
        )
        builder.Connect(handover.get_output_port(), plant.get_applied_spatial_force_input_port())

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
    limit = saturation_limit(cfg)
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
        kalman.GetOutputPort("filtered_position"),
        reference.GetInputPort("joint_angle_reference"),
    )
    builder.Connect(supervisor.GetOutputPort("mode"), reference.GetInputPort("mode"))
    controller = builder.AddSystem(
        PressureController(dataclasses.replace(cfg.controller, pressure_limit=limit), n)
    )
    chambers = builder.AddSystem(
        PneumaticChambers(
            p.dead_volume,
            p.torque_per_pressure,
            cfg.supply,
            cfg.valve,
            time_step=CHAMBER_TIME_STEP,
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
        systems=systems,
        loggers=loggers,
        duration=float(rec_time[-1]),
    )
