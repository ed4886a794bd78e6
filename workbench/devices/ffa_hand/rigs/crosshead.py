"""The crosshead pull test shared by the single-FFA rig (:mod:`.finger_pull`) and the hand's
(:mod:`.hand_pull`): a rigid cylinder on a PD-driven prismatic crosshead, pulled until free.

A rig config (:class:`CrossheadPullConfig`) holds what both tests do; the cylinder and its
crosshead are :func:`add_crosshead_cylinder` + :func:`connect_crosshead`; the test runs
:func:`pull_until_free` and reads the peak force up to the release with :func:`read_pull`
(``urdf/ffa_hand/README.md``, "Pull tests": release rule, load cell, friction).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydrake.geometry import AddContactMaterial, Cylinder, ProximityProperties
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import (
    Body,
    FixedOffsetFrame,
    ModelInstanceIndex,
    PdControllerGains,
    PrismaticJoint,
    SpatialInertia,
    UnitInertia,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink

from workbench.core.arrays import readonly
from workbench.core.quantity import count, quantity, validate
from workbench.physics.crosshead import CrossheadTrajectory

__all__ = [
    "CONTACT_THRESHOLD",
    "PULL_SPEED",
    "CrossheadPullConfig",
    "CrossheadPullResult",
    "PullRecord",
    "add_crosshead_cylinder",
    "connect_crosshead",
    "contact_normal_force",
    "force_curve",
    "pull_until_free",
    "read_pull",
]

PULL_SPEED = 8e-3  # [m/s] 000 §Characterization: "pulled upward at a fixed velocity of 8 mm/s"
#: [N] a contact normal force above this counts as touching.
CONTACT_THRESHOLD = 1e-3
#: [m] crosshead travel after which a load-cell reading also counts as touching (past the PD's
#: start transient, ~5 ms), where the rig asks for it (:func:`pull_until_free`).
LOAD_CHECK_START = 1e-3
#: [m] spacing of the force curve a sweep trial returns (:func:`force_curve`).
CURVE_STEP = 0.5e-3
_GREY = (0.7, 0.7, 0.7, 0.8)


@dataclass(frozen=True)
class CrossheadPullConfig:
    """What a crosshead pull test does (SI units); the rigs add the specimen and the gripper.

    Attributes:
        speed: [m/s] crosshead speed (8 mm/s, 000). inflate_time: [s] inflation at a fixed
            cylinder before the pull starts.
        cylinder_length: [m] along the joint axes. cylinder_mass: [kg] (gravity off: only its
            inertia matters). clearance: [m] gap to the gripper at placement.
        crosshead_stiffness: [N/m] Kp of the crosshead PD actuator; crosshead_damping [N s/m]
            its Kd (None: critical for the cylinder mass).
        contact_stiffness: [N/m] point stiffness of the cylinder surface.
        force_limit: [N] the test stops above this load (a jammed gripper).
        exit_travel: [m] no contact over this extension after the last contact: released.
        max_extension: [m] the test stops after this travel. check_travel: [m] travel between
            contact checks. time_step: [s] plant (SAP) step. log_period: [s] sampling period.
        seed: the sensors' noise seed (the forces do not depend on it).
    """

    speed: float = quantity(
        PULL_SPEED, unit="m/s", low=0.0, high=0.1, low_open=True,
        source="000 §Characterization: 'pulled upward at a fixed velocity of 8 mm/s'",
    )  # fmt: skip
    inflate_time: float = quantity(
        1.0, unit="s", low=0.0, high=60.0, low_open=True,
        source="ASSUMPTION: 1 s, the chamber fills in ~0.2 s and the folds relax in 20 ms",
    )  # fmt: skip
    cylinder_length: float = quantity(
        0.08, unit="m", low=0.0, high=0.5, low_open=True,
        source="ASSUMPTION: 80 mm, longer than the 32 mm finger width; not printed",
    )  # fmt: skip
    cylinder_mass: float = quantity(
        0.1, unit="kg", low=0.0, high=10.0, low_open=True,
        source="ASSUMPTION: 0.1 kg; gravity off, only its inertia matters",
    )  # fmt: skip
    clearance: float = quantity(
        0.5e-3, unit="m", low=0.0, high=0.02,
        source="ASSUMPTION: the cylinder clears the gripper by 0.5 mm at placement",
    )  # fmt: skip
    crosshead_stiffness: float = quantity(
        1e5, unit="N/m", low=0.0, high=1e8, low_open=True,
        source="ASSUMPTION: a stiff position-controlled crosshead (Instron), implicit under SAP",
    )  # fmt: skip
    crosshead_damping: float | None = quantity(
        None, unit="N s/m", low=0.0, high=1e6, optional=True,
        source="None: critical damping 2 sqrt(Kp m) for the cylinder mass",
    )  # fmt: skip
    contact_stiffness: float = quantity(
        2e4, unit="N/m", low=0.0, high=1e8, low_open=True,
        source="ASSUMPTION: 2e4 N/m, in series with the folds' default; ~1 mm depth at a few N",
    )  # fmt: skip
    force_limit: float = quantity(
        60.0, unit="N", low=0.0, high=1e4, low_open=True,
        source="ASSUMPTION: 10 x the paper's 6.05 N: a jammed finger",
    )  # fmt: skip
    exit_travel: float = quantity(
        5e-3, unit="m", low=0.0, high=0.1, low_open=True,
        source="ASSUMPTION: 5 mm without contact after the last one: released",
    )  # fmt: skip
    max_extension: float = quantity(
        0.15, unit="m", low=0.0, high=1.0, low_open=True,
        source="ASSUMPTION: 150 mm, beyond any release of a 50 mm cylinder",
    )  # fmt: skip
    check_travel: float = quantity(
        0.5e-3, unit="m", low=0.0, high=0.01, low_open=True,
        source="ASSUMPTION: a contact check every 0.5 mm of travel",
    )  # fmt: skip
    time_step: float = quantity(
        0.5e-3, unit="s", low=0.0, high=5e-3, low_open=True,
        source="the step pull_friction was calibrated at (FFAParams.pull_friction)",
    )  # fmt: skip
    log_period: float = quantity(
        5e-3, unit="s", low=0.0, high=0.1, low_open=True,
        source="ASSUMPTION: a 200 Hz load cell",
    )  # fmt: skip
    seed: int = count(0, low=0, high=2**63 - 1, source="the run's seed (int64 in the dataset)")

    def __post_init__(self) -> None:
        validate(self)


def contact_normal_force(plant: MultibodyPlant, plant_context, body: Body) -> float:
    """[N] total normal force on ``body``: the sum over its point-contact pairs (in these rigs
    all with the gripper)."""
    results = plant.get_contact_results_output_port().Eval(plant_context)
    index = body.index()
    total = 0.0
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        if index in (info.bodyA_index(), info.bodyB_index()):
            total += abs(float(info.point_pair().nhat_BA_W @ info.contact_force()))
    return total


def add_crosshead_cylinder(
    plant: MultibodyPlant,
    config: CrossheadPullConfig,
    radius: float,
    friction: float,
    X_WF: RigidTransform,
    axis: np.ndarray | list[float],
) -> tuple[ModelInstanceIndex, Body, PrismaticJoint, FixedOffsetFrame]:
    """Add (before Finalize) the rigid cylinder C of ``radius`` [m] (its axis along y_C,
    Coulomb ``friction`` on its surface) on a crosshead: a PrismaticJoint along ``axis`` from
    the fixture frame F at X_WF, with a PD JointActuator (the load cell). Returns (instance,
    body, joint, fixture frame)."""
    instance = plant.AddModelInstance("pull_cylinder")
    length, mass = config.cylinder_length, config.cylinder_mass
    body = plant.AddRigidBody(
        "cylinder",
        instance,
        SpatialInertia(mass, np.zeros(3), UnitInertia.SolidCylinder(radius, length, [0, 1, 0])),
    )
    shape = Cylinder(radius, length)
    X_CG = RigidTransform(RotationMatrix.MakeXRotation(math.pi / 2))  # z_G along y_C
    props = ProximityProperties()
    mu = friction  # both sides get it: Drake's pair mu = 2 mu1 mu2 / (mu1 + mu2) = mu
    AddContactMaterial(
        point_stiffness=config.contact_stiffness,
        friction=CoulombFriction(mu, mu),
        properties=props,
    )
    plant.RegisterCollisionGeometry(body, X_CG, shape, "cylinder_collision", props)
    plant.RegisterVisualGeometry(body, X_CG, shape, "cylinder_visual", np.array(_GREY))
    fixture = plant.AddFrame(FixedOffsetFrame("crosshead_fixture", plant.world_frame(), X_WF))
    joint = plant.AddJoint(PrismaticJoint("crosshead", fixture, body.body_frame(), axis))
    actuator = plant.AddJointActuator("crosshead", joint)
    kd = (
        2 * math.sqrt(config.crosshead_stiffness * mass)
        if config.crosshead_damping is None
        else config.crosshead_damping
    )
    actuator.set_controller_gains(PdControllerGains(p=config.crosshead_stiffness, d=kd))
    return instance, body, joint, fixture


def connect_crosshead(
    builder: DiagramBuilder,
    plant: MultibodyPlant,
    instance: ModelInstanceIndex,
    config: CrossheadPullConfig,
) -> tuple[CrossheadTrajectory, VectorLogSink, VectorLogSink]:
    """Drive the crosshead (hold for ``inflate_time``, then ``speed``) and log the load cell
    (the actuator effort [N], positive pulling) and the cylinder's state. Returns (trajectory,
    load-cell log, cylinder-state log)."""
    crosshead = builder.AddSystem(CrossheadTrajectory(config.speed, config.inflate_time))
    crosshead.set_name("crosshead")
    builder.Connect(
        crosshead.get_desired_state_output_port(), plant.get_desired_state_input_port(instance)
    )
    load_cell = plant.get_net_actuation_output_port(instance)
    return (
        crosshead,
        LogVectorOutput(load_cell, builder, config.log_period),
        LogVectorOutput(plant.get_state_output_port(instance), builder, config.log_period),
    )


@dataclass
class PullRecord:
    """What :func:`pull_until_free` saw.

    Attributes:
        contact_before_pull: [N] total normal force on the cylinder at the pull start.
        touched: the gripper touched the cylinder. last_contact: [m] extension at the last
            contact (NaN if never touched). released: free of the gripper (touched first).
        limit_reached: the load exceeded ``force_limit``.
        checks: (extension [m], normal force [N], load cell [N]) at every contact check.
    """

    contact_before_pull: float
    touched: bool
    last_contact: float
    released: bool = False
    limit_reached: bool = False
    checks: list[tuple[float, float, float]] = field(default_factory=list)


def pull_until_free(
    simulator: Simulator,
    plant: MultibodyPlant,
    body: Body,
    joint: PrismaticJoint,
    instance: ModelInstanceIndex,
    config: CrossheadPullConfig,
    z0: float,
    trailing: float,
    top: Callable[[], float],
    load_threshold: float | None = None,
) -> PullRecord:
    """Inflate, then pull (the simulator already initialised) until the cylinder is free: no
    contact over ``exit_travel`` and its trailing surface z0 + x - ``trailing`` [m] above the
    gripper's ``top()`` [m] (world z, the pull); or until ``force_limit`` or ``max_extension``.
    Touching is a normal force above :data:`CONTACT_THRESHOLD`, or, with ``load_threshold``
    [N], a load-cell reading above it past :data:`LOAD_CHECK_START` (the hand's point contacts
    chatter between checks)."""
    plant_context = plant.GetMyContextFromRoot(simulator.get_context())
    simulator.AdvanceTo(config.inflate_time)
    contact0 = contact_normal_force(plant, plant_context, body)
    touched = contact0 > CONTACT_THRESHOLD
    record = PullRecord(contact0, touched, 0.0 if touched else math.nan)
    load_cell = plant.get_net_actuation_output_port(instance)
    dt_check = config.check_travel / config.speed
    t = config.inflate_time
    while True:
        t += dt_check
        simulator.AdvanceTo(t)
        x = float(joint.get_translation(plant_context))
        normal = contact_normal_force(plant, plant_context, body)
        load = float(load_cell.Eval(plant_context)[0])
        record.checks.append((x, normal, load))
        by_load = load_threshold is not None and x > LOAD_CHECK_START and abs(load) > load_threshold
        if normal > CONTACT_THRESHOLD or by_load:
            record.touched, record.last_contact = True, x
        if load > config.force_limit:
            record.limit_reached = True
            break
        if x - (record.last_contact if record.touched else 0.0) >= config.exit_travel and (
            z0 + x - trailing > top()
        ):
            record.released = record.touched  # never touched: nothing to release
            break
        if x >= config.max_extension:
            break
    return record


@dataclass(frozen=True)
class CrossheadPullResult:
    """What every crosshead pull test measures (samples from the pull start).

    Attributes:
        time: [s] since the pull start (k,); extension: [m] cylinder travel along the pull (k,).
        force: [N] load-cell force (crosshead effort, positive pulling) (k,).
        peak_force: [N] the maximum resistive grip force: max of ``force`` up to the release.
        extension_at_peak: [m] where it occurs.
        released: the cylinder came free of the gripper (no contact over ``exit_travel``).
        release_extension: [m] extension at the last contact (NaN if never touched).
        contact_before_pull: [N] total gripper-cylinder normal force at the pull start.
        limit_reached: the force exceeded ``force_limit`` (jammed) and stopped the test.
    """

    time: np.ndarray
    extension: np.ndarray
    force: np.ndarray
    peak_force: float
    extension_at_peak: float
    released: bool
    release_extension: float
    contact_before_pull: float
    limit_reached: bool


def read_pull(
    load_log: VectorLogSink,
    state_log: VectorLogSink,
    context,
    config: CrossheadPullConfig,
    record: PullRecord,
) -> tuple[dict[str, Any], float]:
    """(the :class:`CrossheadPullResult` fields, the time [s] of the peak): the logs from the
    pull start, and the peak force up to the last contact (the whole pull if not released)."""
    log = load_log.FindLog(context)
    times = log.sample_times()
    keep = times >= config.inflate_time - 1e-9
    state = state_log.FindLog(context)
    extension = np.interp(times[keep], state.sample_times(), state.data()[0])
    force = log.data()[0, keep]
    window = extension <= (record.last_contact if record.released else np.inf) + 1e-12
    if not window.any():
        window[:] = True
    k = int(np.argmax(np.where(window, force, -np.inf)))
    fields = {
        "time": readonly(times[keep] - config.inflate_time),
        "extension": readonly(extension),
        "force": readonly(force),
        "peak_force": float(force[k]),
        "extension_at_peak": float(extension[k]),
        "released": record.released,
        "release_extension": float(record.last_contact),
        "contact_before_pull": float(record.contact_before_pull),
        "limit_reached": record.limit_reached,
    }
    return fields, float(times[keep][k])


def force_curve(extension: np.ndarray, force: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(grid [m], force [N]): the force every :data:`CURVE_STEP` of (monotone) extension."""
    x = np.maximum.accumulate(extension)
    grid = np.arange(0.0, max(float(x[-1]), 0.0) + CURVE_STEP / 2, CURVE_STEP)
    keep = np.concatenate([[True], np.diff(x) > 0])
    return grid, np.interp(grid, x[keep], force[keep])
