"""One fabric finger actuator (FFA, 000) on the bending rig, driven by a closed pressure loop.

The rig of 000 §Performance (Fig. 2) clamps one FFA horizontally and photographs the tip line at
each pressure. ``build_ffa_finger_diagram`` puts the URDF chain of
:func:`workbench.devices.ffa_hand.finger_model.ffa_urdf` on a fixture and closes the pneumatic
loop of :mod:`workbench.physics.pneumatics` around it:

    pressure schedule (piecewise constant) -> saturation filter + C1 -> inlet/exhaust valves
      -> chamber -> FFABendingTorque -> plant
                 ^-- pressure sensor <--'   plant state -> (sum theta, sum theta_dot) -> chamber

The chamber sees V = V0 + kappa Sigma (Sigma = sum_k theta_k, virtual work); gravity is off by
default (the law is calibrated on photographs that include the sag); the controller's limit
(:func:`saturation_limit`) keeps the chamber at or below ``max_pressure``. The logged signals
are exported as ``ffa_hand.<name>`` (:data:`FINGER_PORTS`). Chamber coupling, fixture and
pressure limit: ``urdf/ffa_hand/README.md``, "Single finger on the bending rig".
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydrake.geometry import Box, Meshcat, MeshcatVisualizer, SceneGraph
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import ModelInstanceIndex, PdControllerGains
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem, OutputPort
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Demultiplexer,
    LogVectorOutput,
    MatrixGain,
    TrajectorySource,
    VectorLogSink,
)
from pydrake.trajectories import PiecewisePolynomial

from workbench.core.models import make_parser
from workbench.core.quantity import count, flag, part, quantity, relation, validate
from workbench.devices.ffa_hand.finger_model import (
    DEFAULT_FINGER,
    actuator_names,
    ffa_urdf,
    joint_names,
)
from workbench.devices.ffa_hand.params.actuator import FFAParams, finger_type, segment_count
from workbench.devices.ffa_hand.systems.ffa_actuator import FFABendingTorque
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
    "CHAMBER_SUBSTEPS",
    "CHAMBER_TIME_STEP",
    "DEFAULT_SCHEDULE",
    "FINGER_PORTS",
    "ExtrasHook",
    "FFAFingerConfig",
    "FFAFingerDiagram",
    "build_ffa_finger_diagram",
    "fixture_pose",
    "overshoot_bound",
    "saturation_limit",
]

#: (start time [s], reference [Pa gauge]): 000's 0-120 kPa in 30 kPa steps, 1.5 s each.
DEFAULT_SCHEDULE: tuple[tuple[float, float], ...] = tuple((1.5 * i, 30e3 * i) for i in range(5))
#: [s] chamber update period; sub-steps per update (0.25 ms: the fill takes ~0.2 s).
CHAMBER_TIME_STEP = 1e-3
CHAMBER_SUBSTEPS = 4
#: The exported output ports of :func:`build_ffa_finger_diagram` (``FFAFingerDiagram.port``):
#: the logged signals (``FFAFingerDiagram.loggers``) under the device's name, and the plant state.
FINGER_PORTS = (
    "ffa_hand.pressure_reference",
    "ffa_hand.chamber_pressure",
    "ffa_hand.measured_pressure",
    "ffa_hand.valve_command",
    "ffa_hand.saturated",
    "ffa_hand.tip_angle",
    "ffa_hand.joint_state",
    "plant_state",
)
#: [m] the clamp block (visual only): length along the finger, width, height.
_CLAMP_SIZE = (0.04, 0.05, 0.03)


def fixture_pose(height: float) -> RigidTransform:
    """X_WF of the clamped finger base: z_F = W x, y_F = -W y, x_F = W z, at ``height`` [m]."""
    R_WF = RotationMatrix(np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]]))
    return RigidTransform(R_WF, [0.0, 0.0, height])


@dataclass(frozen=True)
class FFAFingerConfig:
    """One FFA on the bending rig with its pressure loop (SI units).

    Attributes:
        params: the actuator (:class:`~workbench.devices.ffa_hand.params.actuator.FFAParams`).
        finger: Table 1 type, "I" .. "V" or "thumb" .. "little" (default the calibrated "III").
        time_step: [s] plant (SAP) step in (0, 5e-3].
        schedule: ((t_0, r_0), (t_1, r_1), ...) piecewise-constant pressure reference: r_i [Pa
            gauge] from t_i [s] on; t_0 = 0, strictly increasing, r_i in [0, max_pressure].
        duration: [s] > last start time: the schedule's end (the last reference is held).
        dead_volume: [m^3] V0 of the chamber at Sigma = 0 (ASSUMPTION: 20 ml, the flexion
            bladder's 228 mm x 22 mm channel partly open at the pre-curl, ~13 ml, plus ~0.5 m
            of 4 mm bore supply tube, ~6 ml; 000 prints no volume).
        gravity: gravity on (default off, README "Single finger on the bending rig").
        fixture_height: [m] height of the clamp above the world origin.
        supply, valve, sensor, controller: pneumatic parameters (params.pneumatics); the
            controller's pressure limit is replaced by :func:`saturation_limit`.
        seed: the pressure sensor's noise seed.
        log_period: [s] period of the logged signals.
    """

    params: FFAParams = part(FFAParams, source="000 Table 1, §Performance")
    finger: str = DEFAULT_FINGER
    time_step: float = quantity(
        1e-3, unit="s", low=0.0, high=5e-3, low_open=True,
        source="ASSUMPTION: SAP at 1 ms (the chamber's update period)",
    )  # fmt: skip
    schedule: tuple[tuple[float, float], ...] = DEFAULT_SCHEDULE
    duration: float = quantity(
        7.5, unit="s", low=0.0, low_open=True,
        source="the default schedule's five 1.5 s steps",
    )  # fmt: skip
    dead_volume: float = quantity(
        20e-6, unit="m^3", low=0.0, high=1e-3, low_open=True,
        source="ASSUMPTION: ~13 ml of the folded bladder's channel + ~6 ml of supply tube",
    )  # fmt: skip
    gravity: bool = flag(False, source="off: the bending law is calibrated on photographs")
    fixture_height: float = quantity(0.3, unit="m", source="ASSUMPTION: the clamp 0.3 m up")
    supply: PneumaticSupply = part(PneumaticSupply, source="PneumaticSupply")
    valve: SolenoidValve = part(SolenoidValve, source="SolenoidValve")
    sensor: PressureSensorParams = part(PressureSensorParams, source="PressureSensorParams")
    controller: PressureControllerParams = part(
        PressureControllerParams, source="PressureControllerParams"
    )
    seed: int = count(0, low=0, high=2**63 - 1, source="the run's seed (the sensor's noise)")
    log_period: float = quantity(
        0.01, unit="s", low=0.0, low_open=True, source="000: recorded at 100 Hz"
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _known_finger(self) -> str | None:
        """``finger`` is a Table 1 type (I .. V or thumb .. little) of whole folds."""
        try:
            finger_type(self.finger)
            segment_count(self.params, self.finger)
        except ValueError as err:
            return f"finger = {self.finger!r}: {err}"
        return None

    @relation
    def _schedule_steps(self) -> str | None:
        """The schedule: (start [s], reference [Pa]) pairs from t = 0, strictly increasing,
        every reference in [0, max_pressure], all before ``duration``."""
        try:
            sched = self.references
        except (TypeError, ValueError):
            sched = ()
        if not sched or any(len(row) != 2 for row in sched):
            return (
                f"schedule = {self.schedule!r} must be a non-empty sequence of (start time [s], "
                "reference [Pa]) pairs."
            )
        times = [t for t, _ in sched]
        if times[0] != 0.0 or any(b <= a for a, b in itertools.pairwise(times)):
            return f"schedule start times {times!r} s must begin at 0 and strictly increase."
        pmax = self.params.max_pressure
        for t, r in sched:
            if not (math.isfinite(r) and 0.0 <= r <= pmax):
                return (
                    f"schedule reference {r!r} Pa at t = {t:g} s must lie in [0, {pmax:g}] Pa "
                    f"(0-{pmax / 1e3:g} kPa, the FFA's data range, FFAParams.max_pressure)."
                )
        if not self.duration > times[-1]:
            return (
                f"duration = {self.duration!r} s must be finite and after the last schedule "
                f"start {times[-1]:g} s."
            )
        return None

    @relation
    def _supply_above_range(self) -> str | None:
        """The supply exceeds the FFA's max_pressure, and the loop leaves a positive limit."""
        pmax = self.params.max_pressure
        if self.supply.supply_pressure <= pmax:
            return (
                f"supply.supply_pressure = {self.supply.supply_pressure:g} Pa must exceed the "
                f"FFA's max_pressure {pmax:g} Pa (gauge)."
            )
        try:
            saturation_limit(self)
        except ValueError as err:
            return str(err)
        return None

    @property
    def references(self) -> tuple[tuple[float, ...], ...]:
        """The schedule as a tuple of float rows ((start [s], reference [Pa]), ...)."""
        return tuple(tuple(float(x) for x in row) for row in self.schedule)


def saturation_limit(config: FFAFingerConfig) -> float:
    """[Pa gauge] the controller's limit that keeps the chamber at or below
    ``params.max_pressure``: :func:`~workbench.physics.pressure_controller.safe_pressure_limit`
    at the chamber's dead volume (joints at >= 0)."""
    return safe_pressure_limit(
        config.params.max_pressure,
        config.dead_volume,
        config.supply,
        config.valve,
        config.sensor,
        config.controller.control_period,
        CHAMBER_TIME_STEP,
    )


def overshoot_bound(config: FFAFingerConfig) -> float:
    """[Pa] how far the chamber may rise above :func:`saturation_limit` (= max_pressure - L)."""
    return config.params.max_pressure - saturation_limit(config)


@dataclass
class FFAFingerDiagram:
    """The built diagram and named handles.

    Attributes:
        diagram, plant, scene_graph: the Drake objects.
        model_instance: the finger's instance. joint_names: its N joints, proximal first.
        X_WF: the clamp pose. pressure_limit: [Pa] the controller's saturation limit.
        systems: name -> LeafSystem ("controller", "chambers", "sensor", "torque").
        loggers: name -> VectorLogSink: "pressure_reference", "chamber_pressure",
            "measured_pressure", "valve_command", "saturated", "tip_angle" (sum theta [rad],
            the tip-line angle) and "joint_state" (theta, theta_dot, proximal first).
        duration: [s] the schedule's end.
        extras: the handles returned by ``add_extras``'s connect step (empty without it).
    """

    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: SceneGraph
    model_instance: ModelInstanceIndex
    joint_names: tuple[str, ...]
    X_WF: RigidTransform
    pressure_limit: float
    systems: dict[str, LeafSystem]
    loggers: dict[str, VectorLogSink]
    duration: float
    extras: dict[str, Any] = field(default_factory=dict)

    def port(self, name: str) -> OutputPort:
        """An exported output port by its full name (:data:`FINGER_PORTS`, e.g.
        ``"ffa_hand.tip_angle"``)."""
        return self.diagram.GetOutputPort(name)


#: Optional extra-body hook of :func:`build_ffa_finger_diagram`: called with the plant before
#: ``Finalize`` (add bodies, joints, actuators, geometry), it returns a connect step called with
#: the builder and the finalized plant before ``Build`` (add and wire systems), which returns
#: named handles (stored in ``FFAFingerDiagram.extras``).
ExtrasHook = Callable[[MultibodyPlant], Callable[[DiagramBuilder, MultibodyPlant], dict[str, Any]]]


def build_ffa_finger_diagram(
    config: FFAFingerConfig | None = None,
    meshcat: Meshcat | None = None,
    *,
    add_extras: ExtrasHook | None = None,
) -> FFAFingerDiagram:
    """One FFA clamped on the bending rig under the pressure loop (README "Single finger on the
    bending rig").

    ``add_extras`` (optional, :data:`ExtrasHook`) adds bodies around the finger, e.g. the
    cylinder and crosshead of :mod:`workbench.devices.ffa_hand.rigs.finger_pull`."""
    cfg = FFAFingerConfig() if config is None else config
    p = cfg.params
    cal = p.calibration()
    n = segment_count(p, cfg.finger)
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=cfg.time_step, discrete_contact_approximation="sap"),
        builder,
    )
    if not cfg.gravity:
        plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    (instance,) = make_parser(plant).AddModelsFromString(ffa_urdf(p, cfg.finger), "urdf")
    X_WF = fixture_pose(cfg.fixture_height)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base", instance), X_WF)
    # the clamp block behind the base (visual only: no contact with the finger)
    X_FC = RigidTransform([0.0, 0.0, -_CLAMP_SIZE[0] / 2])
    plant.RegisterVisualGeometry(
        plant.world_body(),
        X_WF @ X_FC,
        Box(_CLAMP_SIZE[2], _CLAMP_SIZE[1], _CLAMP_SIZE[0]),
        "ffa_clamp_visual",
        np.array([0.5, 0.5, 0.5, 1.0]),
    )
    for name in joint_names(p, cfg.finger):  # start at the 0 kPa rest pose
        plant.GetJointByName(name, instance).set_default_angle(cal.rest_angle)
    for name in actuator_names(p, cfg.finger):
        plant.GetJointActuatorByName(name, instance).set_controller_gains(
            PdControllerGains(p=cal.stiffness, d=0.0)
        )
    connect_extras = add_extras(plant) if add_extras is not None else None
    plant.Finalize()
    names = joint_names(p, cfg.finger)
    desired = np.concatenate([np.full(n, cal.rest_angle), np.zeros(n)])
    builder.Connect(
        builder.AddSystem(ConstantVectorSource(desired)).get_output_port(),
        plant.get_desired_state_input_port(instance),
    )

    # pressure schedule -> controller
    times = [t for t, _ in cfg.references]
    refs = [r for _, r in cfg.references]
    breaks = [*times, max(cfg.duration, times[-1] + 1e-3)]
    samples = np.array([[*refs, refs[-1]]])
    schedule = builder.AddSystem(
        TrajectorySource(PiecewisePolynomial.ZeroOrderHold(breaks, samples))
    )
    limit = saturation_limit(cfg)
    controller = builder.AddSystem(
        PressureController(dataclasses.replace(cfg.controller, pressure_limit=limit), 1)
    )
    chambers = builder.AddSystem(
        PneumaticChambers(
            [cfg.dead_volume],
            [cal.torque_per_pressure],  # kappa_total = kappa on the summed angle (docstring)
            cfg.supply,
            cfg.valve,
            time_step=CHAMBER_TIME_STEP,
            substeps=CHAMBER_SUBSTEPS,
        )
    )
    sensor = builder.AddSystem(PressureSensor(cfg.sensor, 1, seed=cfg.seed))
    torque = builder.AddSystem(FFABendingTorque.from_params(p, [cfg.finger]))
    builder.Connect(schedule.get_output_port(), controller.get_pressure_reference_input_port())
    builder.Connect(
        sensor.get_measured_pressure_output_port(), controller.get_measured_pressure_input_port()
    )
    builder.Connect(
        controller.get_valve_command_output_port(), chambers.get_valve_command_input_port()
    )
    builder.Connect(
        chambers.get_chamber_pressure_output_port(), sensor.get_chamber_pressure_input_port()
    )
    builder.Connect(
        chambers.get_chamber_pressure_output_port(), torque.get_chamber_pressure_input_port()
    )

    # plant state -> (theta, theta_dot) -> segment angles, and (Sigma, Sigma_dot) -> chamber
    joints = [plant.GetJointByName(j, instance).index() for j in names]
    select = plant.MakeStateSelectorMatrix(joints)  # (2n, states)
    joint_state = builder.AddSystem(MatrixGain(select))
    builder.Connect(plant.get_state_output_port(), joint_state.get_input_port())
    split = builder.AddSystem(Demultiplexer([n, n]))
    builder.Connect(joint_state.get_output_port(), split.get_input_port())
    builder.Connect(split.get_output_port(0), torque.get_segment_angles_input_port())
    summing = np.kron(np.eye(2), np.ones((1, n)))  # (2, 2n): [sum theta; sum theta_dot]
    total = builder.AddSystem(MatrixGain(summing @ select))
    builder.Connect(plant.get_state_output_port(), total.get_input_port())
    total_split = builder.AddSystem(Demultiplexer([1, 1]))
    builder.Connect(total.get_output_port(), total_split.get_input_port())
    builder.Connect(total_split.get_output_port(0), chambers.get_joint_angle_input_port())
    builder.Connect(total_split.get_output_port(1), chambers.get_joint_velocity_input_port())
    builder.Connect(
        torque.get_segment_torque_output_port(), plant.get_actuation_input_port(instance)
    )

    period = cfg.log_period
    logged = {
        "pressure_reference": (schedule.get_output_port(), period),
        "chamber_pressure": (chambers.get_chamber_pressure_output_port(), CHAMBER_TIME_STEP),
        "measured_pressure": (sensor.get_measured_pressure_output_port(), period),
        "valve_command": (controller.get_valve_command_output_port(), period),
        "saturated": (controller.get_saturated_output_port(), period),
        "tip_angle": (total_split.get_output_port(0), period),
        "joint_state": (joint_state.get_output_port(), period),
    }
    loggers = {
        name: LogVectorOutput(port, builder, publish_period=rate)
        for name, (port, rate) in logged.items()
    }
    for name, (port, _) in logged.items():  # "ffa_hand.chamber_pressure", ... (FINGER_PORTS)
        builder.ExportOutput(port, f"ffa_hand.{name}")
    builder.ExportOutput(plant.get_state_output_port(), "plant_state")
    extras = connect_extras(builder, plant) if connect_extras is not None else {}
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    return FFAFingerDiagram(
        diagram=diagram,
        plant=plant,
        scene_graph=scene_graph,
        model_instance=instance,
        joint_names=names,
        X_WF=X_WF,
        pressure_limit=limit,
        systems={
            "controller": controller,
            "chambers": chambers,
            "sensor": sensor,
            "torque": torque,
        },
        loggers=loggers,
        duration=cfg.duration,
        extras=extras,
    )
