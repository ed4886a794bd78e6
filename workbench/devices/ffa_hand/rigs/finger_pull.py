"""Single-FFA pull test (000 §Characterization, Fig. 3A-F; §Performance, Fig. 8B), virtual.

**The paper's test.** A 50 mm cylinder is "secured to the load cell of the Instron machine via a
customized base"; the FFA is pressurised around it (0-120 kPa in 30 kPa steps, 3 samples) and
the cylinder is "pulled upward at a fixed velocity of 8 mm/s. The recorded force at the point of
release was the maximum resistive grip force." Fig. 8B: it "increases exponentially against the
air pressure"; 6.05 +- 0.63 N at 120 kPa (the only printed value, :data:`PAPER_MAX_FORCE`). The
Fig. 3 captions are not in the text, so the geometry below is our reading (ASSUMPTIONs).

**Rig** (:func:`build_pull_diagram`). The finger of
:func:`~workbench.devices.ffa_hand.finger_diagram.build_ffa_finger_diagram` (pressure loop, chamber,
sensor, controller and FFABendingTorque unchanged) with its ``add_extras`` hook adding a rigid
cylinder on a crosshead: a PrismaticJoint along W +z driven by a PD JointActuator (Kp = 1e5 N/m,
critical damping; implicit under SAP) following
:class:`~workbench.physics.crosshead.CrossheadTrajectory`; the actuator effort is the load-cell
force (positive pulling the cylinder up), as in :mod:`workbench.devices.frog.rigs.pull_tester`.

* Clamp (as the bending rig): the finger base is horizontal along W +x and the finger curls
  upward in the W x-z plane (fixture_pose). The cylinder's axis is along W y, parallel to the
  fold hinges, so the finger wraps it in its bending plane. "Upward" is W +z: the pull lifts the
  cylinder out of the curl against the distal folds lying over it (a "vertical" grip: pulled
  across the cylinder axis, out of the enclosure, not along it).
* Placement (ASSUMPTION, :func:`cylinder_position`): the axis vertically above the clamp's
  front edge (x = 0, on joint 1's axis) and as low as the unpressurised finger allows (clear of
  its folds by 0.5 mm: resting in its palm), z = 35.9 mm above the clamp line. Only x matters
  much (the pull moves the cylinder along z anyway; z = 45 mm gives the same peaks within 2 %).
  The cylinder (80 mm long, 0.1 kg) has point contact (2e4 N/m) with the finger's box folds.
* Sequence (:func:`pull_test`): the pressure reference steps to the test pressure at t = 0; the
  finger inflates for ``inflate_time`` = 1 s with the crosshead holding (the chamber fills in
  ~0.2 s, the folds relax in 20 ms) and closes on the cylinder (``contact_before_pull``); then
  the crosshead moves at 8 mm/s.
* Release: the cylinder is *free of the finger* when it has had no finger contact over the last
  ``exit_travel`` = 5 mm of travel and its lowest point is above the highest corner of every
  fold. The maximum resistive grip force is the peak load-cell force up to that release
  (``peak_force``; ``extension_at_peak``, ``release_extension`` = travel at the last contact).
  A finger that never touches (0 kPa) releases nothing: ``released`` False, force 0.
* Gravity off (the finger model is calibrated on photographs that include its sag; the finger
  weighs 0.16 N, 2.7 % of 6.05 N, and the real load cell is zeroed with the cylinder hanging),
  so no tare is needed.
* Pressure: the 120 kPa reference is cut by the controller's safe limit to 113.6 kPa; the
  chamber reaches 111.2 kPa at the pull start and 112.5 kPa at the peak (``chamber_pressure``,
  ``chamber_pressure_at_peak``): the force at "120 kPa" is the force at ~112 kPa.

**Physics first (order of magnitude).** Each fold resists opening with the stiffness
K(p) = k + beta (p - p_s)_+ = 0.74 N m/rad up to 75 kPa, 0.90 N m/rad at 113.6 kPa
(:mod:`workbench.devices.ffa_hand.params.actuator`), on top of the preload torque with which the
pressure closed it
onto the cylinder. To let a 50 mm cylinder out, the distal folds over it must open by tens of
degrees, Delta theta ~ 0.2-0.3 rad in each of the last three joints: tau ~ K Delta theta ~
0.2 N m per joint, acting at a lever L ~ 25-50 mm from those joints, a contact force
N ~ tau / L ~ 4-8 N. The load cell sees its vertical part plus the friction along the inclined
fold, F = N (cos a + mu sin a) for a fold face inclined at a: O(1-10 N). So the model's
absolute torque scale (kappa from the fold geometry, an ASSUMPTION) already puts the paper's
6 N in range, and friction decides where: with friction the cylinder drags the folds open
(stick) instead of sliding past them, until the fold's inclination leaves the friction cone.
Simulated (0.5 ms step, 120 kPa): mu = 0.6 (FFAParams.friction, the uncalibrated ASSUMPTION)
2.14 N; 0.94 5.35 N; 1.0 6.06 N; 1.17 7.77 N; 1.5 10.98 N. The uncalibrated model misses the
6.05 N by -65 %; friction governs the force (dF/dmu ~ 10 N near mu = 1), hence the one
calibrated parameter.

**Calibration** (:func:`calibrate_friction`, run ``python -m
workbench.devices.ffa_hand.rigs.finger_pull``). One
parameter, ``FFAParams.pull_friction`` (the fabric-on-test-cylinder Coulomb coefficient; Drake's
pair coefficient 2 mu_A mu_B / (mu_A + mu_B) equals it because both the folds and the cylinder
get it in this rig; ``FFAParams.friction`` of the hand is untouched), is fitted to the single
printed point, 6.05 N at the 120 kPa reference: secant steps on log F(mu) from the bracket
(0.6, 1.5), bisection-safeguarded, until |F - 6.05 N| <= 0.02 N. Result 1.0038 (6 pull tests,
~1 min); committed as 1.004 in :mod:`workbench.devices.ffa_hand.params.actuator` with that source.
The 120 kPa
value therefore is **no evidence**; 0, 30, 60 and 90 kPa are held-out predictions. The value is
tied to the rig's 0.5 ms step: SAP's friction regularisation makes the peak grow as the step
shrinks, 5.39 N at 1 ms, 6.06 N at 0.5 ms, 6.59 N at 0.25 ms at
pull_friction 1.004 (not converged: about -9 % per step doubling); a finer step would calibrate
to a lower coefficient. The calibrated value is an effective coefficient of this discretisation.

**Result against 000 Fig. 8B** (pull_friction 1.004, default rig):

=========  =============  ============  ==================================================
reference  chamber (kPa)  peak (N)      paper
=========  =============  ============  ==================================================
0 kPa      0              0 (no touch)  ~0 (curve starts at the origin)
30 kPa     31.0           0.21          not printed
60 kPa     60.0           5.07          not printed
90 kPa     92.5           6.13          not printed
120 kPa    111.2          6.06          6.05 +- 0.63 (calibrated)
=========  =============  ============  ==================================================

The shape **disagrees** with "increases exponentially": the model's force rises steeply between
30 and 60 kPa and then saturates, 90 and 120 kPa equal within 1.2 % (90 kPa even slightly
higher); it is concave above 60 kPa (F(60) / F(120) = 0.84, where an exponential rise gives
< 0.5), and the least-squares a (e^{b p} - 1) (:func:`fit_exponential`) degenerates to its
straight-line limit (b -> 0, rms 1.06 N). Cause: the bending law's curl peaks at 75 kPa and
the backing layer straightens the finger above it (Fig. 8A), which makes the hook over the
cylinder shallower, while the backing stiffening adds only 22 % stiffness at 113.6 kPa; and the
model's elastic stiffness k does not depend on pressure (a deflated fabric finger is floppy and
stiffens as it inflates), so nothing makes the force grow faster at high pressure. The
saturation is not a placement artefact (checked at mu = 1.244): x = +7.5 or +10 mm gives the
same flat top (90 to 120 kPa within +2.5 %), x = -12.5 mm (the centre of the curl's circle) a
falling one (-15 %). A
pressure-dependent fold stiffness would be the next model change, not a different friction.
The 0 kPa zero is geometric: the 112 deg rest curl does not reach over the cylinder.

**Timing.** One pull test simulates ~15 s (1 s inflation + ~14 s of travel until the cylinder is
free) at the 0.5 ms SAP step in ~11 s wall on this machine (2 cores, idle; median of 2 in
benchmarks/bench_ffa_pull.py); about 6.5 s at a 1 ms step (which would need its own
calibration, see above).

Sweeps: :func:`pull_trial` (JSON, like ``holding_trial``); seeds vary the pressure sensor's
noise only.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydrake.geometry import AddContactMaterial, Cylinder, Meshcat, ProximityProperties
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PdControllerGains,
    PrismaticJoint,
    SpatialInertia,
    UnitInertia,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from workbench.core.arrays import readonly
from workbench.devices.ffa_hand.finger_diagram import (
    ExtrasHook,
    FFAFingerConfig,
    FFAFingerDiagram,
    build_ffa_finger_diagram,
)
from workbench.devices.ffa_hand.finger_model import DEFAULT_FINGER, check_pressure, segment_angle
from workbench.devices.ffa_hand.params.actuator import FFAParams, segment_count
from workbench.physics.crosshead import CrossheadTrajectory

__all__ = [
    "CYLINDER_DIAMETER",
    "PAPER_MAX_FORCE",
    "PAPER_PRESSURES",
    "PULL_SPEED",
    "ExponentialFit",
    "PullConfig",
    "PullCurve",
    "PullResult",
    "build_pull_diagram",
    "calibrate_friction",
    "contact_normal_force",
    "cylinder_position",
    "finger_points",
    "fit_exponential",
    "pull_curve",
    "pull_test",
    "pull_trial",
]

_FIXTURE_HEIGHT = 0.3  # [m] clamp height above the world origin (FFAFingerConfig default)
CYLINDER_DIAMETER = 50e-3  # [m] 000 §Characterization: "a cylinder with diameter of 50 mm"
PULL_SPEED = 8e-3  # [m/s] 000 §Characterization: "pulled upward at a fixed velocity of 8 mm/s"
#: [Pa] 000 §Characterization: 0-120 kPa "at incremental steps of 30 kPa".
PAPER_PRESSURES: tuple[float, ...] = (0.0, 30e3, 60e3, 90e3, 120e3)
#: [N] (mean, spread) at 120 kPa, 000 §Performance (Fig. 8B): "6.05 +- 0.63 N".
PAPER_MAX_FORCE: tuple[float, float] = (6.05, 0.63)


@dataclass(frozen=True)
class PullConfig:
    """The virtual pull rig (SI units; module docstring for every ASSUMPTION).

    Attributes:
        params: the actuator (:class:`~workbench.devices.ffa_hand.params.actuator.FFAParams`).
        finger: Table 1 type (default the calibrated "III", 6 folds).
        speed: [m/s] crosshead speed in (0, 0.1] (8 mm/s, 000).
        inflate_time: [s] > 0, inflation at a fixed cylinder before the pull starts.
        cylinder_diameter: [m] (50 mm, 000); cylinder_length: [m] along the joint axes
            (ASSUMPTION: 80 mm, longer than the 32 mm finger width; not printed).
        cylinder_mass: [kg] (ASSUMPTION: 0.1 kg; gravity off, only its inertia matters).
        clearance: [m] >= 0, gap between the cylinder and the rest finger at placement.
        cylinder_offset: (x, z) [m] of the cylinder axis from the clamp (base along W +x,
            W +z up); None: :func:`cylinder_position`'s default placement.
        crosshead_stiffness: [N/m] Kp of the crosshead PD actuator; crosshead_damping [N s/m]
            its Kd (None: critical for the cylinder mass).
        contact_stiffness: [N/m] point-contact stiffness of the cylinder surface (ASSUMPTION:
            2e4 N/m, in series with the folds' default; depths up to ~1 mm at a few N).
        force_limit: [N] the test stops above this load (a jammed finger).
        exit_travel: [m] no contact over this extension after the last contact: released.
        max_extension: [m] the test stops after this crosshead travel.
        check_travel: [m] crosshead travel between contact checks.
        time_step: [s] plant (SAP) step.
        log_period: [s] load-cell sampling period.
        seed: the pressure sensor's noise seed.
    """

    params: FFAParams = field(default_factory=FFAParams)
    finger: str = DEFAULT_FINGER
    speed: float = PULL_SPEED
    inflate_time: float = 1.0
    cylinder_diameter: float = CYLINDER_DIAMETER
    cylinder_length: float = 0.08
    cylinder_mass: float = 0.1
    clearance: float = 0.5e-3
    cylinder_offset: tuple[float, float] | None = None
    crosshead_stiffness: float = 1e5
    crosshead_damping: float | None = None
    contact_stiffness: float = 2e4
    force_limit: float = 60.0
    exit_travel: float = 5e-3
    max_extension: float = 0.15
    check_travel: float = 0.5e-3
    time_step: float = 0.5e-3
    log_period: float = 5e-3
    seed: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.params, FFAParams):
            raise ValueError(f"PullConfig.params = {self.params!r} must be an FFAParams.")
        segment_count(self.params, self.finger)  # raises for an unknown type

        def check(name: str, unit: str, low: float, high: float, low_open: bool = True) -> None:
            v = getattr(self, name)
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            ok = ok and (v > low if low_open else v >= low) and v <= high
            if not ok:
                bracket = "(" if low_open else "["
                raise ValueError(
                    f"PullConfig.{name} = {v!r} {unit} must be in {bracket}{low:g}, {high:g}] "
                    f"{unit}."
                )

        check("speed", "m/s", 0.0, 0.1)
        check("inflate_time", "s", 0.0, 60.0)
        check("cylinder_diameter", "m", 0.0, 0.2)
        check("cylinder_length", "m", 0.0, 0.5)
        check("cylinder_mass", "kg", 0.0, 10.0)
        check("clearance", "m", 0.0, 0.02, low_open=False)
        if self.cylinder_offset is not None:
            off = tuple(self.cylinder_offset)
            if len(off) != 2 or not all(
                isinstance(v, (int, float)) and math.isfinite(v) and abs(v) <= 0.5 for v in off
            ):
                raise ValueError(
                    f"PullConfig.cylinder_offset = {self.cylinder_offset!r} must be None or "
                    "(x, z) [m], finite, |x|, |z| <= 0.5 m."
                )
            object.__setattr__(self, "cylinder_offset", (float(off[0]), float(off[1])))
        check("crosshead_stiffness", "N/m", 0.0, 1e8)
        check("contact_stiffness", "N/m", 0.0, 1e8)
        check("force_limit", "N", 0.0, 1e4)
        check("exit_travel", "m", 0.0, 0.1)
        check("max_extension", "m", 0.0, 1.0)
        check("check_travel", "m", 0.0, 0.01)
        check("time_step", "s", 0.0, 5e-3)
        check("log_period", "s", 0.0, 0.1)
        if self.crosshead_damping is not None:
            check("crosshead_damping", "N s/m", 0.0, 1e6, low_open=False)
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)):
            raise ValueError(f"PullConfig.seed = {self.seed!r} must be an integer.")


def finger_points(params: FFAParams, pressure: float, finger: str = DEFAULT_FINGER) -> np.ndarray:
    """[m] (N + 1, 2) joint points and tip (x, z) of the free (no-load) finger at ``pressure``
    [Pa], relative to the clamp, in the rig's plane (base along W +x, curling toward W +z)."""
    n = segment_count(params, finger)
    phi = np.cumsum(np.full(n, float(segment_angle(params, pressure))))
    steps = params.fold_base * np.stack([np.cos(phi), np.sin(phi)], axis=1)
    return np.vstack([np.zeros(2), np.cumsum(steps, axis=0)])


def _distance_to_finger(point: np.ndarray, pts: np.ndarray) -> float:
    """[m] distance from ``point`` (x, z) to the polyline ``pts`` (the joint line)."""
    a, b = pts[:-1], pts[1:]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", point - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
    return float(np.linalg.norm(point - (a + t[:, None] * ab), axis=1).min())


def cylinder_position(config: PullConfig | None = None) -> tuple[float, float]:
    """(x, z) [m] of the cylinder axis from the clamp at placement (module docstring,
    "Geometry"): ``config.cylinder_offset`` if given, else x = 0 (the pull line through the
    clamp's front edge, joint 1's axis) and z the lowest height at which the cylinder clears the
    unpressurised finger's folds by ``clearance`` (resting in the palm of the rest pose)."""
    cfg = PullConfig() if config is None else config
    if cfg.cylinder_offset is not None:
        return cfg.cylinder_offset
    p = cfg.params
    rest = finger_points(p, 0.0, cfg.finger)
    need = cfg.cylinder_diameter / 2 + p.thickness / 2 + cfg.clearance
    lo, hi = 0.0, need + p.fold_base * len(rest)  # z = 0 is on fold 1; hi clears every fold
    if _distance_to_finger(np.array([0.0, hi]), rest) < need:
        raise ValueError("cylinder_position: no clear placement above the clamp edge.")
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if _distance_to_finger(np.array([0.0, mid]), rest) >= need:
            hi = mid
        else:
            lo = mid
    return 0.0, float(hi)


@dataclass(frozen=True)
class PullResult:
    """One pull test at one pressure (module docstring). Samples from the pull start.

    Attributes:
        pressure_reference: [Pa] the requested test pressure.
        chamber_pressure: [Pa] chamber pressure at the pull start (what the loop reached).
        chamber_pressure_at_peak: [Pa] chamber pressure at the peak force.
        time: [s] since the pull start (k,); extension: [m] cylinder travel along W +z (k,).
        force: [N] load-cell force (crosshead effort along W +z) (k,).
        peak_force: [N] the maximum resistive grip force: max of ``force`` up to the release.
        extension_at_peak: [m] where it occurs.
        released: the cylinder came free of the finger (no contact over ``exit_travel``).
        release_extension: [m] extension at the last finger contact (NaN if never touched).
        contact_before_pull: [N] total finger-cylinder normal force at the pull start.
        limit_reached: the force exceeded ``force_limit`` (jammed) and stopped the test.
        pressure_limit: [Pa] the controller's saturation limit.
    """

    pressure_reference: float
    chamber_pressure: float
    chamber_pressure_at_peak: float
    time: np.ndarray
    extension: np.ndarray
    force: np.ndarray
    peak_force: float
    extension_at_peak: float
    released: bool
    release_extension: float
    contact_before_pull: float
    limit_reached: bool
    pressure_limit: float


def _add_cylinder(cfg: PullConfig, x_c: float, z_c: float) -> ExtrasHook:
    """The finger diagram's ``ExtrasHook`` adding the cylinder on its W +z
    crosshead, axis at (x_c, z_c) [m] from the clamp; handles "instance", "body", "joint",
    "params", "crosshead", "load_cell_log", "cylinder_state_log"."""
    store: dict[str, Any] = {}

    def add(plant: MultibodyPlant) -> Callable[[DiagramBuilder, MultibodyPlant], dict[str, Any]]:
        instance = plant.AddModelInstance("pull_cylinder")
        radius, length, mass = cfg.cylinder_diameter / 2, cfg.cylinder_length, cfg.cylinder_mass
        body = plant.AddRigidBody(
            "cylinder",
            instance,
            SpatialInertia(
                mass, np.zeros(3), UnitInertia.SolidCylinder(radius, length, [0.0, 1.0, 0.0])
            ),
        )
        shape = Cylinder(radius, length)
        X_BG = RigidTransform(RotationMatrix.MakeXRotation(math.pi / 2))  # axis along W y
        props = ProximityProperties()
        mu = cfg.params.pull_friction  # both sides: Drake's pair mu = 2 mu1 mu2/(mu1+mu2) = mu
        AddContactMaterial(
            point_stiffness=cfg.contact_stiffness,
            friction=CoulombFriction(mu, mu),
            properties=props,
        )
        plant.RegisterCollisionGeometry(body, X_BG, shape, "cylinder_collision", props)
        plant.RegisterVisualGeometry(
            body, X_BG, shape, "cylinder_visual", np.array([0.7, 0.7, 0.7, 0.8])
        )
        p_WC = [x_c, 0.0, _FIXTURE_HEIGHT + z_c]  # clamp at (0, 0, _FIXTURE_HEIGHT)
        frame_W = plant.AddFrame(
            FixedOffsetFrame("crosshead_fixture", plant.world_frame(), RigidTransform(p_WC))
        )
        joint = plant.AddJoint(
            PrismaticJoint("crosshead", frame_W, body.body_frame(), [0.0, 0.0, 1.0])
        )
        actuator = plant.AddJointActuator("crosshead", joint)
        kd = (
            2 * math.sqrt(cfg.crosshead_stiffness * mass)
            if cfg.crosshead_damping is None
            else cfg.crosshead_damping
        )
        actuator.set_controller_gains(PdControllerGains(p=cfg.crosshead_stiffness, d=kd))
        store.update(instance=instance, body=body, joint=joint, params=cfg.params)

        def connect(builder: DiagramBuilder, plant: MultibodyPlant) -> dict[str, Any]:
            crosshead = builder.AddSystem(CrossheadTrajectory(cfg.speed, cfg.inflate_time))
            crosshead.set_name("crosshead")
            builder.Connect(
                crosshead.get_desired_state_output_port(),
                plant.get_desired_state_input_port(instance),
            )
            load_cell = plant.get_net_actuation_output_port(instance)
            return {
                "crosshead": crosshead,
                "load_cell_log": LogVectorOutput(load_cell, builder, cfg.log_period),
                "cylinder_state_log": LogVectorOutput(
                    plant.get_state_output_port(instance), builder, cfg.log_period
                ),
                **store,
            }

        return connect

    return add


def contact_normal_force(plant: MultibodyPlant, plant_context, body) -> float:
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


def _finger_top(plant: MultibodyPlant, plant_context, rig: FFAFingerDiagram) -> float:
    """[m] the highest world z of the finger's segment boxes (their 8 corners)."""
    p = rig.extras["params"]
    t, w, l_seg = p.thickness, p.width, p.fold_base
    corners = np.array(
        [[sx * t / 2, sy * w / 2, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (0.0, l_seg)]
    ).T
    top = -math.inf
    for name in rig.joint_names:
        link = name.replace("joint_", "segment_")
        X_WS = plant.GetFrameByName(link, rig.model_instance).CalcPoseInWorld(plant_context)
        top = max(top, float((X_WS.multiply(corners))[2].max()))
    return top


#: [N] a contact normal force above this counts as touching.
CONTACT_THRESHOLD = 1e-3


def build_pull_diagram(
    pressure: float, config: PullConfig | None = None, meshcat: Meshcat | None = None
) -> FFAFingerDiagram:
    """The finger (``finger_diagram.build_ffa_finger_diagram``, reference
    ``pressure`` [Pa] from t = 0) with the cylinder on its crosshead (``extras``); Meshcat
    optional."""
    cfg = PullConfig() if config is None else config
    p = float(check_pressure(cfg.params, pressure))
    x_c, z_c = cylinder_position(cfg)
    duration = cfg.inflate_time + cfg.max_extension / cfg.speed + 1.0
    finger_cfg = FFAFingerConfig(
        params=dataclasses.replace(cfg.params, friction=cfg.params.pull_friction),
        finger=cfg.finger,
        time_step=cfg.time_step,
        schedule=((0.0, p),),
        duration=duration,
        gravity=False,
        fixture_height=_FIXTURE_HEIGHT,
        seed=cfg.seed,
        log_period=cfg.log_period,
    )
    return build_ffa_finger_diagram(
        finger_cfg, meshcat=meshcat, add_extras=_add_cylinder(cfg, x_c, z_c)
    )


def pull_test(pressure: float, config: PullConfig | None = None) -> PullResult:
    """Inflate the finger to ``pressure`` [Pa gauge, 0..max_pressure] around the cylinder and
    pull the cylinder along W +z at ``config.speed`` until it is released (module docstring)."""
    cfg = PullConfig() if config is None else config
    if isinstance(pressure, bool) or not isinstance(pressure, (int, float, np.floating)):
        raise ValueError(f"pressure = {pressure!r} must be a number [Pa gauge].")
    p_ref = float(check_pressure(cfg.params, pressure))
    rig = build_pull_diagram(p_ref, cfg)
    plant = rig.plant
    body, joint = rig.extras["body"], rig.extras["joint"]
    simulator = Simulator(rig.diagram)
    simulator.Initialize()
    context = simulator.get_context()
    plant_context = plant.GetMyContextFromRoot(context)
    simulator.AdvanceTo(cfg.inflate_time)
    contact0 = contact_normal_force(plant, plant_context, body)
    touched = contact0 > CONTACT_THRESHOLD
    last_contact = 0.0 if touched else math.nan
    limit_reached = released = False
    load_cell = plant.get_net_actuation_output_port(rig.extras["instance"])
    dt_check = cfg.check_travel / cfg.speed
    z0 = _FIXTURE_HEIGHT + cylinder_position(cfg)[1]  # cylinder axis height at x = 0
    t = cfg.inflate_time
    while True:
        t += dt_check
        simulator.AdvanceTo(t)
        x = float(joint.get_translation(plant_context))
        if contact_normal_force(plant, plant_context, body) > CONTACT_THRESHOLD:
            touched, last_contact = True, x
        if float(load_cell.Eval(plant_context)[0]) > cfg.force_limit:
            limit_reached = True
            break
        if x - (last_contact if touched else 0.0) >= cfg.exit_travel and (
            z0 + x - cfg.cylinder_diameter / 2 > _finger_top(plant, plant_context, rig)
        ):
            released = touched  # free of the finger (never touched: nothing to release)
            break
        if x >= cfg.max_extension:
            break
    log = rig.extras["load_cell_log"].FindLog(context)
    times = log.sample_times()
    keep = times >= cfg.inflate_time - 1e-9
    state = rig.extras["cylinder_state_log"].FindLog(context)
    extension = np.interp(times[keep], state.sample_times(), state.data()[0])
    force = log.data()[0, keep]
    window = extension <= (last_contact if released else np.inf) + 1e-12
    if not window.any():
        window[:] = True
    k = int(np.argmax(np.where(window, force, -np.inf)))
    chamber = rig.loggers["chamber_pressure"].FindLog(context)
    t_ch, p_ch = chamber.sample_times(), chamber.data()[0]
    t_peak = float(times[keep][k])
    return PullResult(
        pressure_reference=p_ref,
        chamber_pressure=float(np.interp(cfg.inflate_time, t_ch, p_ch)),
        chamber_pressure_at_peak=float(np.interp(t_peak, t_ch, p_ch)),
        time=readonly(times[keep] - cfg.inflate_time),
        extension=readonly(extension),
        force=readonly(force),
        peak_force=float(force[k]),
        extension_at_peak=float(extension[k]),
        released=released,
        release_extension=float(last_contact),
        contact_before_pull=float(contact0),
        limit_reached=limit_reached,
        pressure_limit=float(rig.pressure_limit),
    )


@dataclass(frozen=True)
class ExponentialFit:
    """F(p) = a (exp(b p) - 1) fitted by least squares (module docstring).

    Attributes:
        a: [N]; b: [1/Pa]; rms: [N] root-mean-square residual over the fitted points.
    """

    a: float
    b: float
    rms: float

    def __call__(self, pressure: Any) -> np.ndarray:
        return self.a * np.expm1(self.b * np.asarray(pressure, dtype=float))


def fit_exponential(pressures: Sequence[float], forces: Sequence[float]) -> ExponentialFit:
    """Least-squares F = a (e^{b p} - 1) through (pressures [Pa], forces [N]): for each b on a
    grid (then refined by golden section) a is linear; b > 0 means a convex, exponential-like
    rise, b -> 0 a straight line. Needs >= 2 points with p > 0."""
    p = np.asarray(pressures, dtype=float)
    f = np.asarray(forces, dtype=float)
    if p.shape != f.shape or p.ndim != 1 or np.count_nonzero(p > 0) < 2:
        raise ValueError(
            f"fit_exponential: need equal-length 1-D pressures and forces with >= 2 positive "
            f"pressures, got {p.shape} and {f.shape}."
        )

    def solve(b: float) -> tuple[float, float]:
        g = np.expm1(b * p) if abs(b) > 1e-15 else b * p
        gg = float(g @ g)
        a = float(g @ f) / gg if gg > 0 else 0.0
        return a, float(np.sum((a * g - f) ** 2))

    scale = 1.0 / max(float(p.max()), 1e-12)
    grid = np.linspace(1e-3, 30.0, 300) * scale
    sse = [solve(b)[1] for b in grid]
    i = int(np.argmin(sse))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    golden = (math.sqrt(5) - 1) / 2
    for _ in range(80):
        m1, m2 = hi - golden * (hi - lo), lo + golden * (hi - lo)
        if solve(m1)[1] < solve(m2)[1]:
            hi = m2
        else:
            lo = m1
    b = 0.5 * (lo + hi)
    a, err = solve(b)
    return ExponentialFit(a=a, b=float(b), rms=math.sqrt(err / len(p)))


@dataclass(frozen=True)
class PullCurve:
    """Pull tests over pressures (000 Fig. 8B).

    Attributes:
        pressures: [Pa] references (m,); chamber_pressure: [Pa] reached (m,).
        peak_force: [N] (m,); released: (m,) bools; fit: the exponential fit of peak vs chamber
            pressure (None with fewer than 2 positive pressures).
        results: the individual :class:`PullResult` s.
    """

    pressures: np.ndarray
    chamber_pressure: np.ndarray
    peak_force: np.ndarray
    released: tuple[bool, ...]
    fit: ExponentialFit | None
    results: tuple[PullResult, ...]


def pull_curve(
    pressures: Sequence[float] = PAPER_PRESSURES, config: PullConfig | None = None
) -> PullCurve:
    """:func:`pull_test` at each pressure [Pa] (000's 0-120 kPa in 30 kPa steps by default)."""
    ps = [float(v) for v in pressures]
    if not ps:
        raise ValueError("pull_curve: pressures must be a non-empty sequence [Pa].")
    results = tuple(pull_test(p, config) for p in ps)
    chamber = np.array([r.chamber_pressure for r in results])
    peaks = np.array([r.peak_force for r in results])
    fit = fit_exponential(chamber, peaks) if np.count_nonzero(chamber > 1e3) >= 2 else None
    return PullCurve(
        pressures=readonly(ps),
        chamber_pressure=readonly(chamber),
        peak_force=readonly(peaks),
        released=tuple(r.released for r in results),
        fit=fit,
        results=results,
    )


#: Keys of :func:`pull_trial`'s ``params`` that set :class:`PullConfig` fields.
_TRIAL_CONFIG_KEYS = ("speed", "time_step", "cylinder_diameter", "inflate_time")


def pull_trial(params: dict, seed: int) -> dict:
    """Sweep trial: ``params`` = {"pressure": Pa, optional "friction" (pull_friction), "finger",
    and any of ``speed``, ``time_step``, ``cylinder_diameter``, ``inflate_time``}; ``seed`` is
    the pressure sensor's noise seed. JSON values, the force curve every 0.5 mm."""
    if not isinstance(params, dict) or "pressure" not in params:
        raise ValueError(f"pull_trial: params = {params!r} must be a dict with 'pressure' [Pa].")
    unknown = set(params) - {"pressure", "friction", "finger", *_TRIAL_CONFIG_KEYS}
    if unknown:
        raise ValueError(
            f"pull_trial: unknown params {sorted(unknown)}; allowed: pressure, friction, finger, "
            f"{', '.join(_TRIAL_CONFIG_KEYS)}."
        )
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"pull_trial: seed = {seed!r} must be an integer >= 0.")
    ffa = FFAParams()
    if "friction" in params:
        ffa = dataclasses.replace(ffa, pull_friction=float(params["friction"]))
    changes = {k: float(params[k]) for k in _TRIAL_CONFIG_KEYS if k in params}
    if "finger" in params:
        changes["finger"] = str(params["finger"])
    cfg = PullConfig(params=ffa, seed=int(seed), **changes)
    r = pull_test(float(params["pressure"]), cfg)
    x = np.maximum.accumulate(r.extension)
    grid = np.arange(0.0, max(float(x[-1]), 0.0) + 0.25e-3, 0.5e-3)
    keep = np.concatenate([[True], np.diff(x) > 0])
    curve = np.interp(grid, x[keep], r.force[keep])
    return {
        "pressure_reference_Pa": r.pressure_reference,
        "chamber_pressure_Pa": r.chamber_pressure,
        "chamber_pressure_at_peak_Pa": r.chamber_pressure_at_peak,
        "peak_force_N": r.peak_force,
        "extension_at_peak_m": r.extension_at_peak,
        "released": r.released,
        "release_extension_m": None if math.isnan(r.release_extension) else r.release_extension,
        "contact_before_pull_N": r.contact_before_pull,
        "limit_reached": r.limit_reached,
        "pull_friction": cfg.params.pull_friction,
        "seed": int(seed),
        "curve_extension_m": [float(v) for v in grid],
        "curve_force_N": [float(v) for v in curve],
    }


def calibrate_friction(
    target: float = PAPER_MAX_FORCE[0],
    pressure: float = PAPER_PRESSURES[-1],
    config: PullConfig | None = None,
    *,
    bracket: tuple[float, float] = (0.6, 1.5),
    tolerance: float = 0.02,
    max_iterations: int = 12,
) -> tuple[float, list[tuple[float, float]]]:
    """The ``pull_friction`` whose :func:`pull_test` peak at ``pressure`` [Pa] equals ``target``
    [N] (module docstring, "Calibration"): secant steps on log F(mu) (F grows monotonically with
    mu), safeguarded by bisection inside the bracket once the target is bracketed.

    Returns:
        (mu, history): the coefficient and every (mu, peak force [N]) evaluated.

    Raises:
        ValueError: bad target/bracket, or no mu in [0, 3] reaches the target.
    """
    cfg = PullConfig() if config is None else config
    if not (math.isfinite(target) and target > 0):
        raise ValueError(f"calibrate_friction: target = {target!r} N must be > 0.")
    lo, hi = (float(v) for v in bracket)
    if not 0.0 < lo < hi <= 3.0:
        raise ValueError(
            f"calibrate_friction: bracket = {bracket!r} must satisfy 0 < lo < hi <= 3."
        )

    def force(mu: float) -> float:
        params = dataclasses.replace(cfg.params, pull_friction=mu)
        peak = pull_test(pressure, dataclasses.replace(cfg, params=params)).peak_force
        history.append((mu, peak))
        return peak

    history: list[tuple[float, float]] = []
    f_lo, f_hi = force(lo), force(hi)
    low_mu, high_mu = (lo, f_lo), (hi, f_hi)  # best brackets seen
    a, fa, b, fb = lo, f_lo, hi, f_hi
    for _ in range(max_iterations):
        if abs(fb - target) <= tolerance:
            return b, history
        la, lb = math.log(max(fa, 1e-6)), math.log(max(fb, 1e-6))
        mu = b + (math.log(target) - lb) * (b - a) / (lb - la) if lb != la else 0.5 * (a + b)
        if low_mu[1] < target < high_mu[1] and not low_mu[0] < mu < high_mu[0]:
            mu = 0.5 * (low_mu[0] + high_mu[0])  # bracketed: stay inside
        mu = min(max(mu, 1e-3), 3.0)
        fm = force(mu)
        if fm < target and mu > low_mu[0]:
            low_mu = (mu, fm)
        if fm > target and mu < high_mu[0]:
            high_mu = (mu, fm)
        a, fa, b, fb = b, fb, mu, fm
        if mu >= 3.0 and fm < target:
            raise ValueError(
                f"calibrate_friction: even mu = 3 gives {fm:.3g} N < target {target:g} N."
            )
    if abs(fb - target) <= tolerance:
        return b, history
    raise ValueError(
        f"calibrate_friction: no convergence in {max_iterations} steps: history {history!r}."
    )


if (
    __name__ == "__main__"
):  # python -m workbench.devices.ffa_hand.rigs.finger_pull: the calibration and the curve
    import json
    import time

    start = time.perf_counter()
    mu, hist = calibrate_friction()
    print(json.dumps({"pull_friction": mu, "history": hist}, indent=1))
    params = dataclasses.replace(FFAParams(), pull_friction=mu)
    curve = pull_curve(PAPER_PRESSURES, PullConfig(params=params))
    for p, pc, f, rel in zip(
        curve.pressures, curve.chamber_pressure, curve.peak_force, curve.released, strict=True
    ):
        print(f"{p / 1e3:5.0f} kPa (chamber {pc / 1e3:6.1f} kPa): {f:6.3f} N released={rel}")
    if curve.fit is not None:
        fit = curve.fit
        print(f"fit a = {fit.a:.4g} N, b = {fit.b * 1e3:.4g} /kPa, rms {fit.rms:.3g} N")
    print(f"wall {time.perf_counter() - start:.1f} s")
