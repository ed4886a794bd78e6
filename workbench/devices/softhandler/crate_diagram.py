"""SoftHandler crate cell of 001 §V (Experiment 1): the soft SoftHandler over a pick and a place
crate, apples as free spheres.

Assembly (world W: z up, origin at the centre of the frame bottom, 001 §III): the soft
SoftHandler of :mod:`workbench.devices.softhandler.diagram` (preset 0, the stiffness minimum,
001 §V.1); two 600 x 400 x 100 mm crates (001 §V.1) placed as in
:class:`~workbench.devices.softhandler.params.crate.CrateGeometry`, boxes welded to the world; a
stand under both crates; the frame bottom z = 0 (3 x 3 m) that catches what falls off; the
apples, free solid spheres logged as "softhandler.apple_positions" (3 n) [m] in W. Contact:
point contact (SAP) with the grid benchmark's stiffness and dissipation, friction (ASSUMPTION)
APPLE_FRICTION and CRATE_FRICTION, each apple's angular velocity damped (APPLE_ROLLING_DAMPING).

Reachability: the platform reaches the whole workspace disc with kappa_B <= REACH_KAPPA only
down to p_z = -0.696 m in B (:func:`grasp_platform_height`), where the pre-closed fingertips
hang 80 mm above a crate floor on the frame bottom; the crates therefore stand on a stand of
height :func:`crate_lift` (ASSUMPTION; the finding in ``urdf/softdelta/README.md``, "Crate cell
and its reachability"). Crate frame C is W translated up by the stand height: the crate, scene
and perception modules work in C, and :func:`build_crate_cell` places the apples at
p_W = p_C + (0, 0, lift).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from pydrake.geometry import (
    AddContactMaterial,
    Box,
    Meshcat,
    MeshcatVisualizer,
    ProximityProperties,
    SceneGraph,
    Sphere,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import (
    QuaternionFloatingJoint,
    RigidBody,
    SpatialInertia,
    UnitInertia,
)
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, MatrixGain, VectorLogSink

from workbench.devices.softdelta import kinematics as kin
from workbench.devices.softdelta.diagram import SoftDeltaConfig, SoftDeltaDiagram
from workbench.devices.softdelta.params.delta import SoftDeltaGeometry
from workbench.devices.softgripper.diagram import SoftGripperHandles
from workbench.devices.softgripper.model import finger_points, lowest_point
from workbench.devices.softgripper.params import SoftGripperParams
from workbench.devices.softhandler.diagram import (
    SoftHandlerConfig,
    add_softhandler,
    delta_view,
    mount_height_below_platform,
    wire_softhandler,
)
from workbench.devices.softhandler.params.crate import CrateGeometry

__all__ = [
    "APPLE_FRICTION",
    "APPLE_ROLLING_DAMPING",
    "CRATE_FRICTION",
    "REACH_KAPPA",
    "CrateCell",
    "build_crate_cell",
    "crate_lift",
    "finger_reach",
    "fingertip_offset",
    "grasp_platform_height",
    "is_well_conditioned",
]

#: [-] apple skin friction (ASSUMPTION: the grid benchmark's sphere, GridCell.sphere_friction).
APPLE_FRICTION = 0.6
#: [-] crate / stand plastic friction (ASSUMPTION: the grid benchmark's plate, GridCell).
CRATE_FRICTION = 0.4
#: [-] largest serial condition number kappa_B accepted for a planned pose (ASSUMPTION: 5, a
#: leg at most ~1/5 of the way from stretched; the grid grasp pose has 1.3, and near the
#: workspace boundary the soft joints' stiffness mapped to the platform collapses).
REACH_KAPPA = 5.0
#: [N m s/rad] viscous damping of each apple's angular velocity in W. ASSUMPTION: an apple is
#: not a rigid sphere (flattened at the stem and calyx, soft skin), so it does not roll on across
#: the crate after a push; this stands in for that rolling resistance. A rolling 85 mm, 240 g
#: sphere (inertia about the contact point 7/5 m r^2 = 6.1e-4 kg m^2) then stops in ~0.2 s
#: (time constant); a rigid-sphere apple rolls on indefinitely and ends in the crate corners.
APPLE_ROLLING_DAMPING = 3e-3
#: [s] publish period of the apple position log.
APPLE_LOG_PERIOD = 0.02
#: azimuths tested on the rim of the workspace disc (the platform workspace is 3-fold symmetric).
_RIM_SAMPLES = 72


def fingertip_offset(gripper: SoftGripperParams) -> float:
    """[m] height of the pre-closed fingertips' lowest point below the platform origin."""
    return mount_height_below_platform() - lowest_point(gripper, gripper.pre_closure)


def finger_reach(gripper: SoftGripperParams) -> float:
    """[m] radial reach of the pre-closed fingers from the gripper axis (outer phalanx face)."""
    points = finger_points(gripper, gripper.pre_closure)
    return float(points[:, 0].max() + 0.5 * gripper.phalanx_thickness)


def is_well_conditioned(
    p_B: np.ndarray, geometry: SoftDeltaGeometry, max_kappa: float = REACH_KAPPA
) -> bool:
    """Whether platform position(s) p_BoPo_B [m] ((3,) or (N, 3)) are all reachable by
    :func:`softdelta_kinematics.inverse` with kappa_B <= ``max_kappa``."""
    try:
        q = kin.inverse(p_B, geometry)
        _, kappa_b = kin.conditioning(q, geometry)
    except (kin.UnreachablePose, kin.SingularPose):
        return False
    return bool(np.all(np.isfinite(kappa_b) & (kappa_b <= max_kappa)))


def grasp_platform_height(
    geometry: SoftDeltaGeometry, radius: float, max_kappa: float = REACH_KAPPA
) -> float:
    """[m] deepest platform height p_z (in B, < 0) reachable with kappa_B <= ``max_kappa`` at
    every point of the disc of ``radius`` [m] about the robot axis (bisection to 0.1 mm; the
    rim and the axis are tested, the rim is the binding part).

    Raises:
        ValueError: not even p_z = -0.5 m is reachable over the disc.
    """
    phi = np.linspace(0.0, 2 * math.pi, _RIM_SAMPLES, endpoint=False)
    ring = np.column_stack([radius * np.cos(phi), radius * np.sin(phi), np.zeros_like(phi)])
    points = np.vstack([ring, np.zeros(3)])

    def ok(z: float) -> bool:
        return is_well_conditioned(points + np.array([0.0, 0.0, z]), geometry, max_kappa)

    high, low = -0.5, -geometry.base_height
    if not ok(high):
        raise ValueError(
            f"the SoftDelta cannot reach a disc of radius {radius:g} m even at p_z = {high} m in B "
            f"(kappa_B <= {max_kappa:g}); use a smaller CrateGeometry.workspace_radius."
        )
    while high - low > 1e-4:
        mid = 0.5 * (high + low)
        high, low = (mid, low) if ok(mid) else (high, mid)
    return high


def crate_lift(
    delta: SoftDeltaConfig, gripper: SoftGripperParams, geometry: CrateGeometry, clearance: float
) -> tuple[float, float]:
    """(stand height [m], grasp platform height p_z [m] in B): the crates stand so high that at
    the deepest pose reachable over the workspace disc the pre-closed fingertips hang
    ``clearance`` [m] above the inner crate floor (module docstring); 0 if the floor is already
    at or above that height."""
    z_grasp = grasp_platform_height(delta.geometry, geometry.workspace_radius)
    tip_w = delta.geometry.base_height + z_grasp - fingertip_offset(gripper)
    lift = tip_w - clearance - geometry.floor_z
    return max(lift, 0.0), z_grasp


@dataclass
class CrateCell:
    """The built crate cell (see the module docstring for frames).

    Exported inputs: "softdelta.equilibrium_preset" (6: (q_eq_i, p_i) [rad]),
    "softgripper.spool_command" (2: s_d [m], ds_d [m/s]). Exported outputs: the SoftHandler's
    ("softdelta.joint_state", "softdelta.platform_position", "softhandler.ft_force", ...),
    "softhandler.plant_state", "softhandler.apple_positions" (3 n) [m] in W.

    Attributes:
        diagram, plant, scene_graph: the Diagram, plant and SceneGraph.
        delta: SoftDeltaDiagram view (hold_command, set_initial_state, vsa).
        gripper: SoftGripperHandles. apple_bodies: one free body per apple.
        apples: the apples as given: (position in C [m], diameter [m], mass [kg]) each.
        geometry: CrateGeometry (in C).
        config: SoftHandlerConfig (soft). lift: [m] stand height (p_W = p_C + (0, 0, lift)).
        grasp_platform_z: [m] deepest planned platform height p_z in B (module docstring).
        apple_log: VectorLogSink of "softhandler.apple_positions" (every APPLE_LOG_PERIOD).
    """

    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: SceneGraph
    delta: SoftDeltaDiagram
    gripper: SoftGripperHandles
    apple_bodies: tuple[RigidBody, ...]
    apples: tuple[tuple[np.ndarray, float, float], ...]
    geometry: CrateGeometry
    config: SoftHandlerConfig
    lift: float
    grasp_platform_z: float
    apple_log: VectorLogSink
    visualizer: MeshcatVisualizer | None = None

    @property
    def floor_w(self) -> float:
        """[m] z in W of the inner crate floor."""
        return self.lift + self.geometry.floor_z

    @property
    def wall_top_w(self) -> float:
        """[m] z in W of the crate rims."""
        return self.lift + self.geometry.height

    def apple_positions(self, context) -> np.ndarray:
        """(n, 3) [m] apple centres in W from a root ``context``."""
        pc = self.plant.GetMyContextFromRoot(context)
        return np.array(
            [self.plant.EvalBodyPoseInWorld(pc, b).translation() for b in self.apple_bodies]
        )


def _props(friction: float, dissipation: float, stiffness: float) -> ProximityProperties:
    props = ProximityProperties()
    AddContactMaterial(
        dissipation=dissipation,
        point_stiffness=stiffness,
        friction=CoulombFriction(friction, friction),
        properties=props,
    )
    return props


def _add_crates(
    plant: MultibodyPlant, geometry: CrateGeometry, lift: float, props: ProximityProperties
) -> None:
    world = plant.world_body()
    colour = [0.85, 0.55, 0.25, 1.0]
    g = geometry
    for name, (cx, cy) in (("pick", g.pick_centre), ("place", g.place_centre)):
        t, h = g.wall_thickness, g.height
        boxes = {
            "floor": (
                (cx, cy, lift + g.floor_thickness / 2),
                (g.length, g.width, g.floor_thickness),
            ),
            "wall_xm": ((cx - g.length / 2 + t / 2, cy, lift + h / 2), (t, g.width, h)),
            "wall_xp": ((cx + g.length / 2 - t / 2, cy, lift + h / 2), (t, g.width, h)),
            "wall_ym": ((cx, cy - g.width / 2 + t / 2, lift + h / 2), (g.length, t, h)),
            "wall_yp": ((cx, cy + g.width / 2 - t / 2, lift + h / 2), (g.length, t, h)),
        }
        for part, (xyz, size) in boxes.items():
            X = RigidTransform(list(xyz))
            shape = Box(*size)
            plant.RegisterCollisionGeometry(world, X, shape, f"{name}_{part}", props)
            plant.RegisterVisualGeometry(world, X, shape, f"{name}_{part}_visual", colour)
    floor = Box(3.0, 3.0, 0.02)
    plant.RegisterCollisionGeometry(
        world, RigidTransform([0, 0, -0.01]), floor, "frame_bottom", props
    )
    if lift > 0.0:
        xs = [g.pick_x - g.length / 2, g.pick_x + g.length / 2, g.place_x - g.length / 2]
        xs += [g.place_x + g.length / 2]
        ys = [g.pick_y - g.width / 2, g.pick_y + g.width / 2, g.place_y - g.width / 2]
        ys += [g.place_y + g.width / 2]
        size = (max(xs) - min(xs), max(ys) - min(ys), lift)
        X = RigidTransform([(max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2, lift / 2])
        plant.RegisterCollisionGeometry(world, X, Box(*size), "stand", props)
        plant.RegisterVisualGeometry(world, X, Box(*size), "stand_visual", [0.5, 0.5, 0.5, 1.0])


def build_crate_cell(
    config: SoftHandlerConfig | None,
    apples: Sequence[tuple[np.ndarray, float, float]],
    geometry: CrateGeometry | None = None,
    meshcat: Meshcat | None = None,
) -> CrateCell:
    """Build the crate cell (module docstring) with ``apples`` ((position (3,) in C [m],
    diameter [m], mass [kg]) each, e.g.
    :func:`workbench.devices.softhandler.rigs.crate_scene.random_apples`) free
    on the pick crate floor.

    Raises:
        ValueError: a rigid robot (001 §V uses the soft SoftHandler), no apples, or an apple
            whose centre is not finite.
    """
    config = SoftHandlerConfig() if config is None else config
    geometry = CrateGeometry() if geometry is None else geometry
    if config.robot != "soft":
        raise ValueError(
            f"build_crate_cell: robot = {config.robot!r}; the crate experiments of 001 §V use the "
            "soft SoftHandler at the minimum stiffness preset (robot='soft')."
        )
    apples = tuple((np.asarray(a[0], dtype=float).copy(), float(a[1]), float(a[2])) for a in apples)
    if not apples:
        raise ValueError("build_crate_cell needs at least one apple.")
    for i, a in enumerate(apples):
        if a[0].shape != (3,) or not np.all(np.isfinite(a[0])) or not (a[1] > 0 and a[2] > 0):
            raise ValueError(
                f"apple {i}: position {a[0]!r} [m] must be 3 finite values, diameter {a[1]!r} m "
                f"and mass {a[2]!r} kg positive."
            )
    config = replace(config, with_object=False)
    delta_config = config.delta_config()
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=config.time_step, discrete_contact_approximation="sap"),
        builder,
    )
    handles = add_softhandler(plant, delta_config, config.gripper)
    cell = config.cell
    lift, z_grasp = crate_lift(delta_config, config.gripper, geometry, cell.fingertip_clearance)
    crate_props = _props(CRATE_FRICTION, cell.contact_dissipation, cell.contact_stiffness)
    _add_crates(plant, geometry, lift, crate_props)
    apple_props = _props(APPLE_FRICTION, cell.contact_dissipation, cell.contact_stiffness)
    bodies, joints = [], []
    for i, (p_C, diameter, mass) in enumerate(apples):
        radius = diameter / 2
        instance = plant.AddModelInstance(f"apple_{i}")
        body = plant.AddRigidBody(
            f"apple_{i}",
            instance,
            SpatialInertia(mass, np.zeros(3), UnitInertia.SolidSphere(radius)),
        )
        shape = Sphere(radius)
        plant.RegisterCollisionGeometry(body, RigidTransform(), shape, f"apple_{i}", apple_props)
        plant.RegisterVisualGeometry(
            body, RigidTransform(), shape, f"apple_{i}_visual", [0.8, 0.1, 0.1, 1]
        )
        joint = plant.AddJoint(
            QuaternionFloatingJoint(
                f"apple_{i}_free",
                plant.world_frame(),
                body.body_frame(),
                angular_damping=APPLE_ROLLING_DAMPING,
            )
        )
        joint.set_default_translation(p_C + np.array([0.0, 0.0, lift]))
        joints.append(joint)
        bodies.append(body)
    plant.Finalize()

    ports = wire_softhandler(builder, plant, handles, delta_config)
    for name, port in ports.inputs.items():
        builder.ExportInput(port, name)
    for name, port in ports.outputs.items():
        builder.ExportOutput(port, name)
    state = plant.get_state_output_port()
    builder.ExportOutput(state, "softhandler.plant_state")
    nq, nv = plant.num_positions(), plant.num_velocities()
    sel = np.zeros((3 * len(bodies), nq + nv))
    for i, joint in enumerate(joints):
        start = joint.position_start()
        sel[3 * i : 3 * i + 3, start + 4 : start + 7] = np.eye(3)  # q = (quaternion, p_WB)
    pos = builder.AddNamedSystem("apple_positions", MatrixGain(sel))
    builder.Connect(state, pos.get_input_port())
    builder.ExportOutput(pos.get_output_port(), "softhandler.apple_positions")
    apple_log = LogVectorOutput(pos.get_output_port(), builder, publish_period=APPLE_LOG_PERIOD)
    _, view = delta_view(builder, (plant, scene_graph), handles, delta_config, ports)
    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    diagram.set_name("softhandler_crate")
    return CrateCell(
        diagram=diagram,
        plant=plant,
        scene_graph=scene_graph,
        delta=view(diagram, visualizer),
        gripper=handles.gripper,
        apple_bodies=tuple(bodies),
        apples=apples,
        geometry=geometry,
        config=config,
        lift=lift,
        grasp_platform_z=z_grasp,
        apple_log=apple_log,
        visualizer=visualizer,
    )
