"""One fabric finger actuator (FFA, 000) on the bending rig, driven by a closed pressure loop.

The rig of 000 §Performance (Fig. 2) clamps one FFA horizontally and photographs the tip line at
each pressure. ``build_ffa_finger_diagram`` puts the URDF chain of
:func:`workbench.devices.ffa_hand.finger_model.ffa_urdf` on a fixture and closes the pneumatic loop
of
:mod:`workbench.physics.pneumatics` around it:

    pressure schedule (piecewise constant) -> saturation filter + C1 -> inlet/exhaust valves
      -> chamber -> FFABendingTorque -> plant
                 ^-- pressure sensor <--'   plant state -> (sum theta, sum theta_dot) -> chamber

**Chamber coupling (virtual work).** The FFA has one bladder for all N segments, so the chamber
is one channel of :class:`~workbench.physics.pneumatic_chamber.PneumaticChambers` whose
``joint_angle`` input is the summed segment angle Sigma = sum_k theta_k (= the tip-line angle).
The pneumatic torque on each segment is kappa p (kappa per segment,
:mod:`workbench.devices.ffa_hand.params.actuator`),
so a virtual displacement does work sum_k kappa p dtheta_k = kappa p dSigma, and this must equal
p dV. Hence

    V = V0 + kappa_total Sigma,   kappa_total = dV/dSigma = kappa

(the per-segment kappa, since the input is the *sum*; equivalently V = V0 + N kappa mean(theta)).
The backing-layer torque -beta (p - p_s)_+ theta is the stiffening of the backing, not a volume
change, and does no pneumatic work. The chamber's own ``joint_torque`` output (kappa p on Sigma)
is therefore not used; :class:`~workbench.devices.ffa_hand.systems.ffa_actuator.FFABendingTorque`
turns the
chamber pressure into the segment torques kappa p - beta (p - p_s)_+ theta_k, and each joint's
actuator is PD-controlled (Kp = k, Kd = 0, desired theta_0: the elastic return, implicit under
SAP) with the URDF's viscous damping b = k x 20 ms.

**Fixture.** Frame F of the finger (its base, +z along the straight finger, joints about +y,
flexing toward +x) is welded at ``X_WF``: z_F = W x (horizontal), y_F = -W y, x_F = W z, so the
finger curls upward in the x-z plane (ASSUMPTION: 000 Fig. 2 does not fix the side; the angle
does not depend on it with gravity off). A visual-only clamp block sits behind the base.
Gravity is off by default, as in :func:`workbench.devices.ffa_hand.rigs.bending.drake_settle`: the
static
model is calibrated on photographs that already contain the real finger's sag.

**Pressure limit.** The controller's saturation limit L (:func:`saturation_limit`) is chosen so
that the chamber stays at or below the actuator's ``max_pressure`` (the end of the data, 120 kPa):
L = max_pressure - (reading error + fill rate(L) x loop delay), the reasoning of
:func:`workbench.devices.bcl13.diagram.saturation_limit`. :func:`overshoot_bound` is max_pressure -
L.
A 120 kPa reference is thus saturated (recorded in the ``saturated`` log).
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

from workbench.core.models import make_parser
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
        gravity: gravity on (default off, module docstring).
        fixture_height: [m] height of the clamp above the world origin.
        supply, valve, sensor, controller: pneumatic parameters (params.pneumatics); the
            controller's pressure limit is replaced by :func:`saturation_limit`.
        seed: the pressure sensor's noise seed.
        log_period: [s] period of the logged signals.
    """

    params: FFAParams = field(default_factory=FFAParams)
    finger: str = DEFAULT_FINGER
    time_step: float = 1e-3
    schedule: tuple[tuple[float, float], ...] = DEFAULT_SCHEDULE
    duration: float = 7.5
    dead_volume: float = 20e-6
    gravity: bool = False
    fixture_height: float = 0.3
    supply: PneumaticSupply = field(default_factory=PneumaticSupply)
    valve: SolenoidValve = field(default_factory=SolenoidValve)
    sensor: PressureSensorParams = field(default_factory=PressureSensorParams)
    controller: PressureControllerParams = field(default_factory=PressureControllerParams)
    seed: int = 0
    log_period: float = 0.01

    def __post_init__(self) -> None:
        if not isinstance(self.params, FFAParams):
            raise ValueError(f"params = {self.params!r} must be an FFAParams.")
        finger_type(self.finger)  # raises for an unknown type
        segment_count(self.params, self.finger)
        if not (isinstance(self.time_step, (int, float)) and 0 < self.time_step <= 5e-3):
            raise ValueError(f"time_step = {self.time_step!r} s must be in (0, 0.005] s.")
        sched = tuple(tuple(float(x) for x in row) for row in self.schedule)
        if not sched or any(len(row) != 2 for row in sched):
            raise ValueError(
                f"schedule = {self.schedule!r} must be a non-empty sequence of (start time [s], "
                "reference [Pa]) pairs."
            )
        object.__setattr__(self, "schedule", sched)  # normalised: a tuple of float pairs
        times = [t for t, _ in sched]
        if times[0] != 0.0 or any(b <= a for a, b in itertools.pairwise(times)):
            raise ValueError(
                f"schedule start times {times!r} s must begin at 0 and strictly increase."
            )
        pmax = self.params.max_pressure
        for t, r in sched:
            if not (math.isfinite(r) and 0.0 <= r <= pmax):
                raise ValueError(
                    f"schedule reference {r!r} Pa at t = {t:g} s must lie in [0, {pmax:g}] Pa "
                    f"(0-{pmax / 1e3:g} kPa, the FFA's data range, FFAParams.max_pressure)."
                )
        if not (math.isfinite(self.duration) and self.duration > times[-1]):
            raise ValueError(
                f"duration = {self.duration!r} s must be finite and after the last schedule "
                f"start {times[-1]:g} s."
            )
        if not (math.isfinite(self.dead_volume) and 0.0 < self.dead_volume <= 1e-3):
            raise ValueError(
                f"dead_volume = {self.dead_volume!r} m^3 must be in (0, 1e-3] m^3 (0-1 litre)."
            )
        if not math.isfinite(self.fixture_height):
            raise ValueError(f"fixture_height = {self.fixture_height!r} m must be finite.")
        if not (math.isfinite(self.log_period) and self.log_period > 0):
            raise ValueError(f"log_period = {self.log_period!r} s must be > 0.")
        if self.supply.supply_pressure <= pmax:
            raise ValueError(
                f"supply pressure {self.supply.supply_pressure:g} Pa must exceed the FFA's "
                f"max_pressure {pmax:g} Pa (gauge)."
            )
        saturation_limit(self)  # raises if the loop leaves no positive limit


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
    """One FFA clamped on the bending rig under the pressure loop (module docstring).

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
    times = [float(t) for t, _ in cfg.schedule]
    refs = [float(r) for _, r in cfg.schedule]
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
