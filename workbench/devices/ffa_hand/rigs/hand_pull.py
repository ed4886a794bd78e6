"""Pull tests of the five-FFA hand (000 §Characterization, Fig. 3G/H; §Performance, Fig. 8C/D).

**The paper's test.** "The test cylinder was positioned at the palm of the hand and the FFAs were
pressurized to 120 kPa to fully enclose the cylinder. The cylinder was then pulled upward at a
fixed velocity of 8 mm/s", as the single-FFA pull test
(:mod:`workbench.devices.ffa_hand.rigs.finger_pull`): the
force at the point of release is the maximum resistive grip force. Two grip conditions, (i)
vertical (Fig. 3G; 50 mm: 26.53 +- 0.87 N) and (ii) horizontal (Fig. 3H; 50 mm: 6.2 +- 0.38 N,
75 mm: 7.1 +- 0.58 N) (:data:`PAPER_HAND_FORCE`). The Fig. 3 captions are not in the text: the
geometry below is our reading (ASSUMPTIONs).

**Geometry** (palm frame P of :mod:`workbench.devices.ffa_hand.params.hand`: +z wrist -> finger
bases, +x the
palm normal, +y toward the index). In both grips the cylinder's axis lies along y_P, across the
palm and parallel to every finger's (and the opposed thumb's) joint axes, so that all five
digits wrap it in their bending planes, and it rests against the palm face:

* centre x_P = t/2 + ``clearance`` + r (t the palm thickness), y_P = 0 (centred on the finger
  stack), z_P = L - r (its distal side flush with the palm's distal edge, under the pitched
  finger roots, as :func:`workbench.devices.ffa_hand.rigs.grasp_lift.placement`), then slid along
  z_P by the
  smallest multiple of :data:`SEAT_STEP`, alternating sides, that clears the *straight* hand
  (every joint at 0) by ``clearance`` (:func:`workbench.devices.ffa_hand.rigs.grasp_lift.seat`'s
  rule; the
  thumb at the wrist and the pitched fingers bound the opening: 50 mm stays at z_P = 65 mm,
  75 mm moves up to clear the thumb). Each digit then starts at the largest uniform curl <= its
  rest curl theta_0 that overlaps nothing (bisection), so the 0 kPa curl preloads the cylinder
  without an initial overlap.
* (i) **vertical grip** (ASSUMPTION): the cylinder is pulled along its own axis, +y_P (toward
  the index): the hand holds a vertical bar in its fist and the grip is friction-limited. The
  rigid-segment fingers have no compliance along their joint axes, so the cylinder slides
  through every contact from the first millimetre and the load cell reads
  sum_i mu N_i (the regularised Coulomb force of SAP), falling finger by finger as the trailing
  end passes them.
* (ii) **horizontal grip** (ASSUMPTION): the cylinder is pulled across its axis, along the palm
  normal +x_P, out of the fingers' and thumb's wrap (a horizontal bar lifted out of a palm-up
  hand): the folds over it must open to let it out, as in the single-FFA test.

The cylinder is ``cylinder_length`` = 160 mm long (ASSUMPTION: longer than the 136 mm palm, so it
spans all four fingers; not printed) and rigid (point stiffness ``contact_stiffness`` = 2e4 N/m,
as the single-FFA rig). It sits on a crosshead: a PrismaticJoint along the pull from a fixture
frame (whose pose in the world carries the seat), driven by a PD JointActuator (Kp = 1e5 N/m,
critical damping; implicit under SAP) following
:class:`~workbench.physics.crosshead.CrossheadTrajectory`; the actuator effort is the load-cell
force (positive pulling). The hand's palm is welded to the world, oriented so that the pull is
world +z ("upward"). Gravity is off, as in the single-FFA rig (the bending law is calibrated on
photographs that include the sag, the real load cell is zeroed with the cylinder hanging).

**Pneumatics.** :func:`workbench.devices.ffa_hand.diagram.wire_ffa_hand`: a regulated supply at the
test
pressure, every digit's inlet open from t = 0 (the chamber rises to the supply pressure in
~0.2 s, no pressure loop and no safe limit, unlike the single-FFA rig's 113.6 kPa cut); at 0 kPa
no valve opens and the digits stay vented at their rest curl. The crosshead holds for
``inflate_time`` = 1 s, then moves at 8 mm/s.

**Friction** (the one parameter that decides these forces). Every hand-cylinder contact (folds,
taxel pads, palm) uses ``FFAParams.pull_friction`` (1.004), the fabric-on-test-cylinder
coefficient **calibrated on the single-FFA point** (6.05 N at 120 kPa, :mod:`workbench.rigs.
ffa_pull`), on both sides of each pair so that Drake's combination equals it; the hand's own
``FFAParams.friction`` (0.6) and ``palm_friction`` are replaced in this rig only. Nothing is
fitted to the hand's forces: **6.2, 7.1 and 26.53 N are held-out predictions.** Like the
calibration, the forces belong to the 0.5 ms SAP step (``time_step``): a coarser step gives a
smaller force (single FFA: -11 % at 1 ms).

**Release** (as :mod:`workbench.devices.ffa_hand.rigs.finger_pull`). The cylinder is *free of the
hand* when it has had
no hand contact over the last ``exit_travel`` = 5 mm of travel (checked every ``check_travel`` = 0.5
mm: a hand-cylinder normal force above 1 mN, or a load-cell reading above :data:`LOAD_THRESHOLD` =
10 mN after the first millimetre; the many point contacts of the hand chatter, so an instant without
contact at a check does not mean the cylinder is free, and with gravity off and the crosshead at
constant speed nothing but hand contact loads the load cell) and its trailing surface along the pull
(x_P - r horizontally, y_P - length/2 vertically) is beyond the farthest corner of every hand box
along the pull. The maximum resistive grip force is the peak load-cell force up to the last contact
(``peak_force``; ``extension_at_peak``, ``release_extension``). A hand that never touches releases
nothing: ``released`` False. The test also stops at ``max_extension`` or above ``force_limit``
(``limit_reached``).

**Result against 000 Fig. 8C-D** (120 kPa, default rig: 0.5 ms, 8 mm/s; every digit's chamber
at 120.0 kPa at the pull start and at the peak):

=================  ========  =======  =============  ============================
case               peak (N)  at (mm)  paper (N)      grip normal before pull (N)
=================  ========  =======  =============  ============================
horizontal, 50 mm  45.0      6.2      6.2 +- 0.38    3.3
horizontal, 75 mm  40.1      32.0     7.1 +- 0.58    23.1
vertical, 50 mm    3.80      28.0     26.53 +- 0.87  3.4
=================  ========  =======  =============  ============================

Every value **disagrees**, and so does the ordering (vertical > horizontal in 000). The seated
50 mm cylinder is squeezed with only ~3.4 N (mostly the opposed thumb: the fingers' inflated curl
is ~90 mm across and barely reaches it), so the friction-limited axial pull gives mu N ~ 3.4-3.8
N; pulled across its axis, the five digits wrapped over it must be pushed open, each like the
single-FFA test (6 N) and more (several digits, the thumb opposing), ~40-45 N. The reverse
reading of Fig. 3G/H (000 calls the single-FFA out-of-the-curl test the "vertical" resistive
grip force) would compare 45.0 N with 26.53 N and 3.8 N with 6.2 N: the paper's ordering,
within a factor of 2; :data:`GRIP_PULL` is the one place to change for it. At 0 kPa (vented,
rest curl) the horizontal 50 mm pull still needs 11.3 N (1 ms, 16 mm/s): the 112 deg rest curl
of a finger pitched 45 deg hooks the cylinder.

**Timing** (this machine, 2 cores, shared with other jobs; 60-100 s per test under load 6): one
test simulates 1 s of inflation plus the travel to the end (horizontal ~120 mm, vertical ~150 mm:
the cylinder slides its length through the fist) at ~1.7-2.7 s wall per simulated second:
horizontal 50 mm 27 s, vertical 50 mm ~50 s at the default 0.5 ms / 8 mm/s (the < 20 s aim is not
met); 10.5 s (horizontal) and ~15 s (vertical) at 1 ms / 16 mm/s / 0.5 s inflation. About 1.4 s per
simulated second is SAP at 0.5 ms and ~1 s the Python
:class:`~workbench.physics.pneumatic_chamber.PneumaticChambers` update (1 kHz, 4 sub-steps), which
runs whatever the plant step.
"""

from __future__ import annotations

import dataclasses
import math
import time as _time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydrake.geometry import (
    AddContactMaterial,
    Box,
    Cylinder,
    Meshcat,
    MeshcatVisualizer,
    ProximityProperties,
    SceneGraph,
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
    SpatialInertia,
    UnitInertia,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink

from workbench.core.arrays import readonly
from workbench.devices.ffa_hand.diagram import (
    DIGIT_NAMES,
    FFAHandConfig,
    FFAHandHandles,
    add_ffa_hand,
    wire_ffa_hand,
)
from workbench.devices.ffa_hand.model import joint_names
from workbench.devices.ffa_hand.params.actuator import segment_count
from workbench.devices.ffa_hand.params.hand import DIGITS, FFAHandParams
from workbench.devices.ffa_hand.rigs.finger_pull import contact_normal_force
from workbench.physics.crosshead import CrossheadTrajectory

__all__ = [
    "GRIPS",
    "GRIP_PULL",
    "PAPER_HAND_FORCE",
    "PULL_SPEED",
    "SEAT_STEP",
    "TEST_PRESSURE",
    "HandPullConfig",
    "HandPullDiagram",
    "HandPullResult",
    "build_hand_pull_diagram",
    "hand_pull_test",
    "hand_pull_trial",
    "nominal_position",
    "pull_direction",
    "seat",
]

#: The two grip conditions of 000 Fig. 3G (vertical) and 3H (horizontal).
GRIPS: tuple[str, ...] = ("vertical", "horizontal")
#: ASSUMPTION (module docstring): each grip's pull relative to the cylinder's axis, "axial"
#: (along it, friction-limited) or "transverse" (across it, out of the digits' wrap).
GRIP_PULL: dict[str, str] = {"vertical": "axial", "horizontal": "transverse"}
PULL_SPEED = 8e-3  # [m/s] 000 §Characterization: "pulled upward at a fixed velocity of 8 mm/s"
TEST_PRESSURE = 120e3  # [Pa] 000 §Characterization: "the FFAs were pressurized to 120 kPa"
#: (grip, diameter [m]) -> (mean, spread) [N], 000 §Performance (Fig. 8C, 8D), at 120 kPa.
PAPER_HAND_FORCE: dict[tuple[str, float], tuple[float, float]] = {
    ("horizontal", 0.050): (6.2, 0.38),
    ("horizontal", 0.075): (7.1, 0.58),
    ("vertical", 0.050): (26.53, 0.87),
}
#: [m] step and largest slide of the cylinder along z_P when seating it (as ffa_grasp_lift).
SEAT_STEP, SEAT_MAX_SHIFT = 0.002, 0.06
#: [N] a contact normal force above this counts as touching (as ffa_pull).
CONTACT_THRESHOLD = 1e-3
#: [N] a load-cell reading above this also counts as touching, once the crosshead has travelled
#: _LOAD_CHECK_START [m] (past the PD's start transient, ~5 ms): module docstring, "Release".
LOAD_THRESHOLD = 0.01
_LOAD_CHECK_START = 1e-3
_HAND_HEIGHT = 0.3  # [m] height of the palm origin above the world origin (immaterial)
#: R_WP per pull: the pull direction (x_P transverse, y_P axial) is world +z.
_R_WP = {
    # columns x_P = W z, y_P = W y, z_P = -W x
    "transverse": RotationMatrix(np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])),
    # columns x_P = W x, y_P = W z, z_P = -W y
    "axial": RotationMatrix(np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])),
}


def pull_direction(grip: str) -> np.ndarray:
    """(3) unit pull direction in the palm frame P: +x_P for a transverse pull (horizontal
    grip), +y_P, the cylinder's axis, for an axial pull (vertical grip)."""
    if GRIP_PULL[_check_grip(grip)] == "transverse":
        return np.array([1.0, 0.0, 0.0])
    return np.array([0.0, 1.0, 0.0])


def _check_grip(grip: object) -> str:
    if not isinstance(grip, str) or grip not in GRIPS:
        raise ValueError(
            f"grip = {grip!r} must be one of {GRIPS} (000 Fig. 3G vertical: pulled along the "
            "cylinder axis; Fig. 3H horizontal: pulled across it, out of the fingers' wrap)."
        )
    return grip


def _check_number(name: str, value: object, unit: str, low: float, high: float,
                  low_open: bool = True) -> float:  # fmt: skip
    ok = (
        isinstance(value, (int, float, np.floating))
        and not isinstance(value, bool)
        and math.isfinite(float(value))
    )
    if ok:
        v = float(value)  # type: ignore[arg-type]
        ok = (v > low if low_open else v >= low) and v <= high
    if not ok:
        bracket = "(" if low_open else "["
        raise ValueError(f"{name} = {value!r} {unit} must be a number in {bracket}{low:g}, "
                         f"{high:g}] {unit}.")  # fmt: skip
    return float(value)  # type: ignore[arg-type]


@dataclass(frozen=True)
class HandPullConfig:
    """The virtual hand pull rig (SI units; module docstring for every ASSUMPTION).

    Attributes:
        hand: the hand (:class:`~workbench.devices.ffa_hand.params.hand.FFAHandParams`); its
        ``ffa``'s
            ``pull_friction`` is the hand-cylinder coefficient.
        speed: [m/s] crosshead speed in (0, 0.1] (8 mm/s, 000).
        inflate_time: [s] > 0, inflation at a fixed cylinder before the pull starts.
        cylinder_length: [m] along y_P (ASSUMPTION 160 mm > the 136 mm palm).
        cylinder_mass: [kg] (ASSUMPTION 0.1 kg; gravity off, only its inertia matters).
        clearance: [m] >= 0, gap to the palm face and to the straight hand at the seat.
        crosshead_stiffness: [N/m] Kp of the crosshead PD actuator; crosshead_damping [N s/m]
            its Kd (None: critical for the cylinder mass).
        contact_stiffness: [N/m] point stiffness of the cylinder surface (as ffa_pull).
        force_limit: [N] the test stops above this load (a jammed hand).
        exit_travel: [m] no contact over this extension after the last contact: released.
        max_extension: [m] the test stops after this crosshead travel.
        check_travel: [m] crosshead travel between contact checks.
        time_step: [s] plant (SAP) step (0.5 ms: the step ``pull_friction`` was calibrated at).
        log_period: [s] load-cell and chamber sampling period.
        seed: integer >= 0 (the taxels' noise; the test's forces do not depend on it).
    """

    hand: FFAHandParams = field(default_factory=FFAHandParams)
    speed: float = PULL_SPEED
    inflate_time: float = 1.0
    cylinder_length: float = 0.16
    cylinder_mass: float = 0.1
    clearance: float = 2e-3
    crosshead_stiffness: float = 1e5
    crosshead_damping: float | None = None
    contact_stiffness: float = 2e4
    force_limit: float = 200.0
    exit_travel: float = 5e-3
    max_extension: float = 0.25
    check_travel: float = 0.5e-3
    time_step: float = 0.5e-3
    log_period: float = 5e-3
    seed: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.hand, FFAHandParams):
            raise ValueError(f"HandPullConfig.hand = {self.hand!r} must be an FFAHandParams.")

        def check(name: str, unit: str, low: float, high: float, low_open: bool = True) -> None:
            _check_number(f"HandPullConfig.{name}", getattr(self, name), unit, low, high, low_open)

        check("speed", "m/s", 0.0, 0.1)
        check("inflate_time", "s", 0.0, 60.0)
        check("cylinder_length", "m", 0.0, 1.0)
        check("cylinder_mass", "kg", 0.0, 10.0)
        check("clearance", "m", 0.0, 0.02, low_open=False)
        check("crosshead_stiffness", "N/m", 0.0, 1e8)
        check("contact_stiffness", "N/m", 0.0, 1e8)
        check("force_limit", "N", 0.0, 1e4)
        check("exit_travel", "m", 0.0, 0.1)
        check("max_extension", "m", 0.0, 1.0)
        check("check_travel", "m", 0.0, 0.01)
        check("time_step", "s", 0.0, 2e-3)
        check("log_period", "s", 0.0, 0.1)
        if self.crosshead_damping is not None:
            check("crosshead_damping", "N s/m", 0.0, 1e6, low_open=False)
        if (
            isinstance(self.seed, bool)
            or not isinstance(self.seed, (int, np.integer))
            or (self.seed < 0)
        ):
            raise ValueError(f"HandPullConfig.seed = {self.seed!r} must be an integer >= 0.")
        if self.cylinder_length <= self.hand.palm_width:
            raise ValueError(
                f"HandPullConfig.cylinder_length = {self.cylinder_length:g} m must exceed the "
                f"palm width {self.hand.palm_width:g} m (the cylinder spans all four fingers)."
            )


@dataclass
class HandPullDiagram:
    """The built rig: diagram, plant, hand handles, the cylinder and its crosshead, loggers;
    ``nominal_centre`` [m] is p_PC before the seat's slide."""

    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: SceneGraph
    hand: FFAHandHandles
    cylinder_body: Body
    cylinder_instance: ModelInstanceIndex
    crosshead_joint: PrismaticJoint
    fixture_frame: FixedOffsetFrame
    X_WP: RigidTransform
    nominal_centre: np.ndarray
    grip: str
    diameter: float
    pressure: float
    loggers: dict[str, VectorLogSink]
    config: HandPullConfig


def _pull_hand_params(hand: FFAHandParams) -> FFAHandParams:
    """The hand with every fabric surface at ``pull_friction`` (module docstring)."""
    mu = hand.ffa.pull_friction
    return dataclasses.replace(
        hand, ffa=dataclasses.replace(hand.ffa, friction=mu), palm_friction=mu
    )


def nominal_position(config: HandPullConfig, diameter: float) -> np.ndarray:
    """(3) [m] p_PC, the cylinder centre in P before the seat's slide (module docstring)."""
    p = config.hand
    r = diameter / 2
    return np.array([p.palm_thickness / 2 + config.clearance + r, 0.0, p.palm_length - r])


def build_hand_pull_diagram(
    grip: str,
    diameter: float,
    pressure: float = TEST_PRESSURE,
    config: HandPullConfig | None = None,
    meshcat: Meshcat | None = None,
) -> HandPullDiagram:
    """The rig (module docstring) with the cylinder at its nominal place (see :func:`seat`)."""
    cfg = HandPullConfig() if config is None else config
    grip = _check_grip(grip)
    d = _check_number("diameter", diameter, "m", 0.0, 0.15)
    pmax = cfg.hand.ffa.max_pressure
    p_ref = _check_number("pressure", pressure, "Pa", 0.0, pmax, low_open=False)
    hand = _pull_hand_params(cfg.hand)

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=cfg.time_step, discrete_contact_approximation="sap"),
        builder,
    )
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    X_WP = RigidTransform(_R_WP[GRIP_PULL[grip]], [0.0, 0.0, _HAND_HEIGHT])
    hand_instance = add_ffa_hand(plant, plant.world_frame(), X_WP, hand)

    # the cylinder: body frame C aligned with P, its axis along y_C = y_P
    instance = plant.AddModelInstance("pull_cylinder")
    r, length, mass = d / 2, cfg.cylinder_length, cfg.cylinder_mass
    body = plant.AddRigidBody(
        "cylinder",
        instance,
        SpatialInertia(mass, np.zeros(3), UnitInertia.SolidCylinder(r, length, [0.0, 1.0, 0.0])),
    )
    shape = Cylinder(r, length)
    X_CG = RigidTransform(RotationMatrix.MakeXRotation(math.pi / 2))  # z_G along y_C
    props = ProximityProperties()
    mu = hand.ffa.pull_friction  # both sides: Drake's pair mu = 2 mu1 mu2/(mu1+mu2) = mu
    AddContactMaterial(
        point_stiffness=cfg.contact_stiffness, friction=CoulombFriction(mu, mu), properties=props
    )
    plant.RegisterCollisionGeometry(body, X_CG, shape, "cylinder_collision", props)
    grey = np.array([0.7, 0.7, 0.7, 0.8])
    plant.RegisterVisualGeometry(body, X_CG, shape, "cylinder_visual", grey)
    p_PC = nominal_position(cfg, d)
    fixture = plant.AddFrame(
        FixedOffsetFrame(
            "crosshead_fixture", plant.world_frame(), X_WP.multiply(RigidTransform(p_PC))
        )
    )
    joint = plant.AddJoint(
        PrismaticJoint("crosshead", fixture, body.body_frame(), pull_direction(grip))
    )
    actuator = plant.AddJointActuator("crosshead", joint)
    kd = (
        2 * math.sqrt(cfg.crosshead_stiffness * mass)
        if cfg.crosshead_damping is None
        else cfg.crosshead_damping
    )
    actuator.set_controller_gains(PdControllerGains(p=cfg.crosshead_stiffness, d=kd))
    plant.Finalize()

    hand_cfg = FFAHandConfig(
        params=hand,
        # 0 kPa: no valve opens (the supply value is then immaterial)
        supply_pressure=p_ref if p_ref > 0 else pmax,
        active_digits=DIGIT_NAMES if p_ref > 0 else (),
        inflate_time=0.0,
        seed=int(cfg.seed),
    )
    handles = wire_ffa_hand(builder, plant, hand_instance, hand_cfg)
    crosshead = builder.AddSystem(CrossheadTrajectory(cfg.speed, cfg.inflate_time))
    crosshead.set_name("crosshead")
    builder.Connect(
        crosshead.get_desired_state_output_port(), plant.get_desired_state_input_port(instance)
    )
    loggers = {
        "load_cell": LogVectorOutput(
            plant.get_net_actuation_output_port(instance), builder, cfg.log_period
        ),
        "cylinder_state": LogVectorOutput(
            plant.get_state_output_port(instance), builder, cfg.log_period
        ),
        "chamber_pressure": LogVectorOutput(handles.chamber_pressure, builder, cfg.log_period),
    }
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    return HandPullDiagram(
        diagram=diagram,
        plant=plant,
        scene_graph=scene_graph,
        hand=handles,
        cylinder_body=body,
        cylinder_instance=instance,
        crosshead_joint=joint,
        fixture_frame=fixture,
        X_WP=X_WP,
        nominal_centre=p_PC,
        grip=grip,
        diameter=d,
        pressure=p_ref,
        loggers=loggers,
        config=cfg,
    )


def _overlapping(
    plant: MultibodyPlant, plant_context, bodies: set[int], margin: float = 0.0
) -> bool:
    """True if a collision geometry of ``bodies`` is within ``margin`` [m] of (or overlaps) one
    of another body."""
    query = plant.get_geometry_query_input_port().Eval(plant_context)
    inspector = query.inspector()
    if margin > 0:
        pairs = query.ComputeSignedDistancePairwiseClosestPoints(margin)
        hits = [(p.id_A, p.id_B) for p in pairs if p.distance < margin]
    else:
        hits = [(p.id_A, p.id_B) for p in query.ComputePointPairPenetration()]
    for id_a, id_b in hits:
        a = int(plant.GetBodyFromFrameId(inspector.GetFrameId(id_a)).index())
        b = int(plant.GetBodyFromFrameId(inspector.GetFrameId(id_b)).index())
        if (a in bodies) != (b in bodies):
            return True
    return False


def seat(built: HandPullDiagram, context, iterations: int = 12) -> tuple[np.ndarray, float]:
    """Seat the cylinder and the digits in ``context`` (module docstring, "Geometry").

    1. Every joint straight: slide the fixture along z_P by the smallest multiple of
       :data:`SEAT_STEP`, alternating sides, that keeps the cylinder ``clearance`` from every
       hand body; ValueError beyond :data:`SEAT_MAX_SHIFT` (it does not fit in the hand).
    2. Per digit, the largest uniform curl <= theta_0 that overlaps nothing (bisection).

    Returns ((5) start curls [rad/segment], thumb .. little; the slide [m] along z_P).
    """
    plant = built.plant
    cfg = built.config
    plant_context = plant.GetMyMutableContextFromRoot(context)
    theta0 = cfg.hand.ffa.calibration().rest_angle
    joints = [plant.GetJointByName(j, built.hand.instance) for j in joint_names(cfg.hand)]
    for j in joints:
        j.set_angle(plant_context, 0.0)
    cyl = {int(built.cylinder_body.index())}
    shift = None
    steps = round(SEAT_MAX_SHIFT / SEAT_STEP)
    for k in [0, *[s * m for m in range(1, steps + 1) for s in (1, -1)]]:
        p_PC = built.nominal_centre + np.array([0.0, 0.0, k * SEAT_STEP])
        built.fixture_frame.SetPoseInParentFrame(
            plant_context, built.X_WP.multiply(RigidTransform(p_PC))
        )
        if not _overlapping(plant, plant_context, cyl, cfg.clearance):
            shift = k * SEAT_STEP
            break
    if shift is None:
        raise ValueError(
            f"a {built.diameter * 1e3:g} mm cylinder does not fit between the straight thumb and "
            f"fingers at any slide up to +-{SEAT_MAX_SHIFT * 1e3:g} mm along the palm."
        )
    start = 0
    seats = np.zeros(len(DIGITS))
    for f, (_, key) in enumerate(DIGITS):
        n = segment_count(cfg.hand.ffa, key)
        finger = joints[start : start + n]
        start += n
        bodies = {int(j.child_body().index()) for j in finger}

        def set_all(q: float, finger=finger) -> None:
            for j in finger:
                j.set_angle(plant_context, q)

        set_all(theta0)
        if not _overlapping(plant, plant_context, bodies):
            seats[f] = theta0
            continue
        lo, hi = 0.0, theta0
        for _ in range(iterations):
            mid = 0.5 * (lo + hi)
            set_all(mid)
            if _overlapping(plant, plant_context, bodies):
                hi = mid
            else:
                lo = mid
        set_all(lo)
        seats[f] = lo
    return seats, float(shift)


@dataclass(frozen=True)
class HandPullResult:
    """One hand pull test (module docstring). Samples from the pull start.

    Attributes:
        grip: "vertical" or "horizontal". diameter: [m]. pressure_reference: [Pa] the supply.
        chamber_pressure: (5) [Pa] per digit (thumb .. little) at the pull start.
        chamber_pressure_at_peak: (5) [Pa] at the peak force.
        time: [s] since the pull start (k,); extension: [m] cylinder travel along the pull (k,).
        force: [N] load-cell force (crosshead effort, positive pulling) (k,).
        peak_force: [N] the maximum resistive grip force: max of ``force`` up to the release.
        extension_at_peak: [m] where it occurs.
        released: the cylinder came free of the hand. release_extension: [m] extension at the
            last hand contact (NaN if never touched).
        contact_before_pull: [N] total hand-cylinder normal force at the pull start.
        check_extension: [m] extension at every contact check (every ``check_travel``);
            normal_force: [N] the total hand-cylinder normal force there; check_force: [N] the
            load cell there.
        limit_reached: the force exceeded ``force_limit`` and stopped the test.
        seat: (5) [rad/segment] the digits' start curl. seat_shift: [m] slide along z_P.
        cylinder_position: (3) [m] p_PC of the seated cylinder centre in P.
        pull_friction: the hand-cylinder Coulomb coefficient used.
        wall_time: [s] build + simulation.
    """

    grip: str
    diameter: float
    pressure_reference: float
    chamber_pressure: np.ndarray
    chamber_pressure_at_peak: np.ndarray
    time: np.ndarray
    extension: np.ndarray
    force: np.ndarray
    peak_force: float
    extension_at_peak: float
    released: bool
    release_extension: float
    contact_before_pull: float
    check_extension: np.ndarray
    normal_force: np.ndarray
    check_force: np.ndarray
    limit_reached: bool
    seat: np.ndarray
    seat_shift: float
    cylinder_position: np.ndarray
    pull_friction: float
    wall_time: float


def _hand_boxes(built: HandPullDiagram) -> list[tuple[Body, np.ndarray]]:
    """(body, (3, 8) box corners in the body frame) of every hand collision box."""
    plant = built.plant
    inspector = built.scene_graph.model_inspector()
    out = []
    for index in plant.GetBodyIndices(built.hand.instance):
        body = plant.get_body(index)
        for gid in plant.GetCollisionGeometriesForBody(body):
            shape = inspector.GetShape(gid)
            if not isinstance(shape, Box):
                continue
            h = np.array([shape.width(), shape.depth(), shape.height()]) / 2
            corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
            X_BG = inspector.GetPoseInFrame(gid)
            out.append((body, X_BG.multiply((corners * h).T)))
    return out


def _hand_top(plant: MultibodyPlant, plant_context, boxes) -> float:
    """[m] the highest world z (the pull direction) of any hand box corner."""
    return max(
        float(plant.EvalBodyPoseInWorld(plant_context, body).multiply(c)[2].max())
        for body, c in boxes
    )


def hand_pull_test(
    grip: str,
    diameter: float,
    pressure: float = TEST_PRESSURE,
    config: HandPullConfig | None = None,
    meshcat: Meshcat | None = None,
) -> HandPullResult:
    """Inflate the hand to ``pressure`` [Pa gauge, 0..max_pressure] around a cylinder of
    ``diameter`` [m] held in ``grip`` ("vertical" or "horizontal") and pull it along world +z at
    ``config.speed`` until it is released (module docstring).

    Raises:
        ValueError: bad grip, diameter, pressure or config; a cylinder that does not fit.
    """
    start_wall = _time.perf_counter()
    cfg = HandPullConfig() if config is None else config
    built = build_hand_pull_diagram(grip, diameter, pressure, cfg, meshcat)
    plant = built.plant
    body, joint = built.cylinder_body, built.crosshead_joint
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    seats, shift = seat(built, context)
    plant_context = plant.GetMyContextFromRoot(context)
    boxes = _hand_boxes(built)
    simulator.Initialize()
    simulator.AdvanceTo(cfg.inflate_time)
    contact0 = contact_normal_force(plant, plant_context, body)
    touched = contact0 > CONTACT_THRESHOLD
    last_contact = 0.0 if touched else math.nan
    limit_reached = released = False
    load_cell = plant.get_net_actuation_output_port(built.cylinder_instance)
    dt_check = cfg.check_travel / cfg.speed
    r = built.diameter / 2
    trailing = r if GRIP_PULL[built.grip] == "transverse" else cfg.cylinder_length / 2
    z0 = float(
        built.fixture_frame.CalcPoseInWorld(plant_context).translation()[2]
    )  # centre height at x = 0
    t = cfg.inflate_time
    checks: list[tuple[float, float, float]] = []  # (extension, normal force, load cell)
    while True:
        t += dt_check
        simulator.AdvanceTo(t)
        x = float(joint.get_translation(plant_context))
        normal = contact_normal_force(plant, plant_context, body)
        load = float(load_cell.Eval(plant_context)[0])
        checks.append((x, normal, load))
        # touching: a normal force at this instant, or (past the start transient) a load-cell
        # reading, which only hand contact makes here (the point contacts chatter between checks)
        if normal > CONTACT_THRESHOLD or (x > _LOAD_CHECK_START and abs(load) > LOAD_THRESHOLD):
            touched, last_contact = True, x
        if load > cfg.force_limit:
            limit_reached = True
            break
        if x - (last_contact if touched else 0.0) >= cfg.exit_travel and (
            z0 + x - trailing > _hand_top(plant, plant_context, boxes)
        ):
            released = touched
            break
        if x >= cfg.max_extension:
            break
    log = built.loggers["load_cell"].FindLog(context)
    times = log.sample_times()
    keep = times >= cfg.inflate_time - 1e-9
    state = built.loggers["cylinder_state"].FindLog(context)
    extension = np.interp(times[keep], state.sample_times(), state.data()[0])
    force = log.data()[0, keep]
    window = extension <= (last_contact if released else np.inf) + 1e-12
    if not window.any():
        window[:] = True
    k = int(np.argmax(np.where(window, force, -np.inf)))
    chamber = built.loggers["chamber_pressure"].FindLog(context)
    t_ch, p_ch = chamber.sample_times(), chamber.data()
    t_peak = float(times[keep][k])

    def at(t_: float) -> np.ndarray:
        return np.array([np.interp(t_, t_ch, row) for row in p_ch])

    return HandPullResult(
        grip=built.grip,
        diameter=built.diameter,
        pressure_reference=built.pressure,
        chamber_pressure=readonly(at(cfg.inflate_time)),
        chamber_pressure_at_peak=readonly(at(t_peak)),
        time=readonly(times[keep] - cfg.inflate_time),
        extension=readonly(extension),
        force=readonly(force),
        peak_force=float(force[k]),
        extension_at_peak=float(extension[k]),
        released=released,
        release_extension=float(last_contact),
        contact_before_pull=float(contact0),
        check_extension=readonly([c[0] for c in checks]),
        normal_force=readonly([c[1] for c in checks]),
        check_force=readonly([c[2] for c in checks]),
        limit_reached=limit_reached,
        seat=readonly(seats),
        seat_shift=shift,
        cylinder_position=readonly(built.nominal_centre + np.array([0.0, 0.0, shift])),
        pull_friction=float(cfg.hand.ffa.pull_friction),
        wall_time=_time.perf_counter() - start_wall,
    )


#: Keys of :func:`hand_pull_trial`'s ``params`` that set :class:`HandPullConfig` fields.
_TRIAL_CONFIG_KEYS = ("speed", "time_step", "inflate_time", "cylinder_length")


def hand_pull_trial(params: Mapping[str, Any], seed: int) -> dict[str, Any]:
    """Sweep trial: ``params`` = {"grip", "diameter" [m], optional "pressure" [Pa] (120 kPa),
    "friction" (pull_friction), and any of ``speed``, ``time_step``, ``inflate_time``,
    ``cylinder_length``}; ``seed`` seeds the taxel noise. JSON values, the force curve every
    0.5 mm of extension, and at every contact check the extension, the grip's total normal
    force and the load cell."""
    if not isinstance(params, Mapping) or "grip" not in params or "diameter" not in params:
        raise ValueError(
            f"hand_pull_trial: params = {params!r} must be a mapping with 'grip' and "
            "'diameter' [m]."
        )
    allowed = {"grip", "diameter", "pressure", "friction", *_TRIAL_CONFIG_KEYS}
    unknown = set(params) - allowed
    if unknown:
        raise ValueError(
            f"hand_pull_trial: unknown params {sorted(unknown)}; allowed: {sorted(allowed)}."
        )
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"hand_pull_trial: seed = {seed!r} must be an integer >= 0.")
    hand = FFAHandParams()
    if "friction" in params:
        hand = dataclasses.replace(
            hand, ffa=dataclasses.replace(hand.ffa, pull_friction=float(params["friction"]))
        )
    changes = {k: float(params[k]) for k in _TRIAL_CONFIG_KEYS if k in params}
    cfg = HandPullConfig(hand=hand, seed=int(seed), **changes)
    res = hand_pull_test(
        params["grip"],
        params["diameter"],
        params.get("pressure", TEST_PRESSURE),
        cfg,
    )
    x = np.maximum.accumulate(res.extension)
    grid = np.arange(0.0, max(float(x[-1]), 0.0) + 0.25e-3, 0.5e-3)
    keep = np.concatenate([[True], np.diff(x) > 0])
    curve = np.interp(grid, x[keep], res.force[keep])
    return {
        "grip": res.grip,
        "diameter_m": res.diameter,
        "pressure_reference_Pa": res.pressure_reference,
        "chamber_pressure_Pa": [float(v) for v in res.chamber_pressure],
        "chamber_pressure_at_peak_Pa": [float(v) for v in res.chamber_pressure_at_peak],
        "peak_force_N": res.peak_force,
        "extension_at_peak_m": res.extension_at_peak,
        "released": res.released,
        "release_extension_m": (
            None if math.isnan(res.release_extension) else res.release_extension
        ),
        "contact_before_pull_N": res.contact_before_pull,
        "limit_reached": res.limit_reached,
        "seat_rad": [float(v) for v in res.seat],
        "seat_shift_m": res.seat_shift,
        "cylinder_position_P_m": [float(v) for v in res.cylinder_position],
        "pull_friction": res.pull_friction,
        "seed": int(seed),
        "wall_time_s": res.wall_time,
        "curve_extension_m": [float(v) for v in grid],
        "curve_force_N": [float(v) for v in curve],
        "check_extension_m": [float(v) for v in res.check_extension],
        "check_normal_force_N": [float(v) for v in res.normal_force],
        "check_force_N": [float(v) for v in res.check_force],
    }
