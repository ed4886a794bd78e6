"""SoftHandler: SoftDelta (or the Rigid Delta) + F/T sensor + SoftGripper, in the grid-benchmark
cell: plate, pinned stand and one free sphere (001 §III, §IV-A).

Assembly (world W: z up, origin at the centre of the frame bottom, 001 §III):

* the delta of :mod:`workbench.devices.softdelta.diagram` (no point payload: the sensor and gripper
  are real bodies), soft (qbmove VSAs, preset 0 = soft, 001 §IV-A) or rigid (Maxon + PD);
* ``ft_sensor``: ATI mini 45 (91.7 g, 001 §IV-A.2; 45 mm x 15.7 mm datasheet size) welded under
  the platform disc; the gripper's mount frame G welded under the sensor. The sensor reading is
  the reaction force of that weld (:class:`workbench.physics.ft_sensor.ForceTorqueSensor`);
* the SoftGripper (:mod:`workbench.devices.softgripper.diagram`), spool command from a trajectory;
* the plate (top at the height that leaves ``fingertip_clearance`` under the pre-closed
  fingertips at the grasp pose q_i = -0.2443 rad, 001 §IV-A.3), the stand (a pin seat at the
  sphere's grid offset) and the sphere (free body, resting on the stand).

The sphere's offset changes the geometry, so a diagram is built per trial (tens of ms).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import (
    AddContactMaterial,
    Box,
    Cylinder,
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
from pydrake.multibody.tree import RigidBody, SpatialInertia, UnitInertia
from pydrake.systems.framework import Diagram, DiagramBuilder, OutputPort
from pydrake.systems.primitives import LogVectorOutput, MatrixGain, VectorLogSink

from workbench.core.quantity import choice, flag, part, quantity, relation, validate, vector
from workbench.devices.softdelta import kinematics as kin
from workbench.devices.softdelta.diagram import (
    ROBOTS,
    SoftDeltaConfig,
    SoftDeltaDiagram,
    SoftDeltaHandles,
    add_softdelta,
    add_softdelta_actuation,
    wire_softdelta,
)
from workbench.devices.softdelta.params.delta import FT_SENSOR_MASS, GRASP_Q, LIFTED_Q
from workbench.devices.softgripper.diagram import (
    SoftGripperHandles,
    add_softgripper,
    connect_spool_command,
)
from workbench.devices.softgripper.model import lowest_point
from workbench.devices.softgripper.params import SoftGripperParams
from workbench.devices.softhandler.params.cell import SPHERES, GridCell, SphereSpec, sphere
from workbench.physics.ft_sensor import ForceTorqueSensor

__all__ = [
    "GRASP_Q",
    "LIFTED_Q",
    "SENSOR_HEIGHT",
    "SENSOR_RADIUS",
    "SoftHandlerConfig",
    "SoftHandlerDiagram",
    "SoftHandlerHandles",
    "SoftHandlerPorts",
    "add_softhandler",
    "build_softhandler_diagram",
    "delta_view",
    "mount_height_below_platform",
    "plate_top_height",
    "wire_softhandler",
]

# GRASP_Q, LIFTED_Q: the SoftDelta's grasp and lifted poses [rad] (001 §IV-A.3), the cell's two
# stops, re-exported so the package's registry entry needs no import of another device.
#: [m] ATI mini 45: 45 mm diameter, 15.7 mm thick (datasheet; mass 91.7 g from 001 §IV-A.2).
SENSOR_RADIUS = 0.0225
SENSOR_HEIGHT = 0.0157
#: [s] F/T sampling period: 500 Hz (ASSUMPTION: a DAQ rate well above the 20 Hz bandwidth
#: applied to the readings, see workbench.devices.softhandler.rigs.grid).
FT_PERIOD = 2e-3
#: [m] platform disc half thickness (the sensor bolts on its bottom face; softdelta URDF: 10 mm).
PLATFORM_HALF_THICKNESS = 0.005


def mount_height_below_platform() -> float:
    """[m] depth of the gripper mount frame G below the platform origin (disc + sensor)."""
    return PLATFORM_HALF_THICKNESS + SENSOR_HEIGHT


def plate_top_height(config: SoftDeltaConfig, gripper: SoftGripperParams, cell: GridCell) -> float:
    """[m] z in W of the plate top: ``fingertip_clearance`` below the lowest point of the
    pre-closed fingers with the robot at the grasp pose (001 §IV-A.3)."""
    p_grasp = kin.forward(np.full(3, GRASP_Q), config.geometry)
    z_mount = config.geometry.base_height + p_grasp[2] - mount_height_below_platform()
    return z_mount + lowest_point(gripper, gripper.pre_closure) - cell.fingertip_clearance


@dataclass(frozen=True)
class SoftHandlerConfig:
    """One benchmark cell (SI units).

    Attributes:
        robot: "soft" or "rigid" (001 §IV-A.2).
        sphere: name of the sphere (:data:`workbench.devices.softhandler.params.cell.SPHERES`).
        offset: [m] (dx, dy) of the sphere from the end-effector axis, in W, inside the grid.
        time_step: [s] SAP step of the plant (and of the VSA update).
        gripper: SoftGripperParams. cell: GridCell. geometry etc.: in ``delta``.
        delta: SoftDeltaConfig template (robot and masses are set from here).
        with_object: False builds the cell without sphere and stand (ILC learning, viewing).
    """

    robot: str = choice("soft", ROBOTS, source="001 §IV-A.2 (SoftDelta vs Rigid Delta)")
    sphere: str = choice("big-heavy", tuple(SPHERES), source="001 §IV-A (six spheres)")
    offset: tuple[float, float] = vector(
        (0.0, 0.0), unit="m", length=2, source="001 §IV-A.1 (a node of the 9 x 9 grid)"
    )
    time_step: float = quantity(
        1e-3,
        unit="s",
        low=0.0,
        high=1e-2,
        low_open=True,
        source="ASSUMPTION: 1e-3 s is the tested step of the explicit VSA spring",
    )
    gripper: SoftGripperParams = part(SoftGripperParams, source="001 §III-A")
    cell: GridCell = part(GridCell, source="001 §IV-A")
    delta: SoftDeltaConfig = part(SoftDeltaConfig, source="001 §III-B, §IV-A.2")
    with_object: bool = flag(True, source="the benchmark trial grasps its sphere, 001 §IV-A.3")

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _offset_inside_the_grid(self) -> str | None:
        limit = self.cell.max_offset + 1e-9
        if all(abs(float(v)) <= limit for v in self.offset):
            return None
        return (
            f"offset = {self.offset!r} m must be (dx, dy) inside the grid, |dx|, |dy| <= "
            f"{self.cell.max_offset:g} m (001 §IV-A.1)."
        )

    @property
    def sphere_spec(self) -> SphereSpec:
        return sphere(self.sphere)

    def delta_config(self) -> SoftDeltaConfig:
        """The delta's config: robot from here, no point payload (real bodies), time step."""
        from dataclasses import replace

        preset = 0.0 if self.robot == "soft" else self.delta.preset
        return replace(
            self.delta,
            robot=self.robot,
            preset=preset,
            gripper_mass=0.0,
            sensor_mass=0.0,
            time_step=self.time_step,
        )


@dataclass
class SoftHandlerDiagram:
    """The built cell.

    Exported inputs: "softdelta.equilibrium_preset" (soft) or "softdelta.desired_state" (rigid),
    "softgripper.spool_command" (2: s_d [m], ds_d [m/s]). Exported outputs: those of the
    SoftDelta ("softdelta.joint_state", ...), "softhandler.plant_state", "softhandler.ft_force" /
    "softhandler.ft_torque" (3 each, on the gripper at G, in G = W axes),
    "softhandler.sphere_position" (3) [m] in W.

    Attributes:
        diagram, plant, scene_graph: the Diagram, plant and SceneGraph.
        delta: a SoftDeltaDiagram view of the same diagram and plant (hold_command,
            set_initial_state, ...).
        gripper: SoftGripperHandles. sphere_body: the sphere (None without object).
        config: the SoftHandlerConfig. plate_top: [m]. sphere_rest: [m] (3,) resting centre.
        ft_log, sphere_log: VectorLogSinks of "softhandler.ft_force" and
            "softhandler.sphere_position".
    """

    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: SceneGraph
    delta: SoftDeltaDiagram
    gripper: SoftGripperHandles
    sphere_body: RigidBody | None
    config: SoftHandlerConfig
    plate_top: float
    sphere_rest: np.ndarray
    ft_log: VectorLogSink
    sphere_log: VectorLogSink | None
    visualizer: MeshcatVisualizer | None = None

    def port(self, name: str) -> OutputPort:
        """An exported output port by its full name, e.g. ``"softhandler.ft_force"``."""
        return self.diagram.GetOutputPort(name)


def _proximity(friction: float, cell: GridCell) -> ProximityProperties:
    props = ProximityProperties()
    AddContactMaterial(
        dissipation=cell.contact_dissipation,
        point_stiffness=cell.contact_stiffness,
        friction=CoulombFriction(friction, friction),
        properties=props,
    )
    return props


def _add_cell(plant: MultibodyPlant, config: SoftHandlerConfig, plate_top: float):
    """Plate, stand and sphere; returns (sphere body or None, sphere rest centre)."""
    cell = config.cell
    world = plant.world_body()
    plate_props = _proximity(cell.plate_friction, cell)
    X_plate = RigidTransform([0.0, 0.0, plate_top - cell.plate_thickness / 2])
    # the floor (top at z = 0, the frame bottom of 001 §III, extended to 3 x 3 m) catches what
    # falls off the plate
    floor = Box(3.0, 3.0, 0.02)
    X_floor = RigidTransform([0.0, 0.0, -0.01])
    plant.RegisterCollisionGeometry(world, X_floor, floor, "frame_bottom", plate_props)
    plate = Box(cell.plate_size, cell.plate_size, cell.plate_thickness)
    plant.RegisterCollisionGeometry(world, X_plate, plate, "plate", plate_props)
    plant.RegisterVisualGeometry(world, X_plate, plate, "plate_visual", [0.8, 0.75, 0.65, 1.0])
    spec = config.sphere_spec
    dx, dy = (float(v) for v in config.offset)
    rest = np.array([dx, dy, plate_top + cell.stand_height + spec.radius])
    if not config.with_object:
        return None, rest
    X_stand = RigidTransform([dx, dy, plate_top + cell.stand_height / 2])
    stand = Cylinder(cell.stand_radius, cell.stand_height)
    plant.RegisterCollisionGeometry(world, X_stand, stand, "stand", plate_props)
    plant.RegisterVisualGeometry(world, X_stand, stand, "stand_visual", [0.3, 0.3, 0.3, 1.0])
    instance = plant.AddModelInstance("sphere")
    body = plant.AddRigidBody(
        "sphere",
        instance,
        SpatialInertia(spec.mass, np.zeros(3), UnitInertia.SolidSphere(spec.radius)),
    )
    shape = Sphere(spec.radius)
    plant.RegisterCollisionGeometry(
        body, RigidTransform(), shape, "sphere", _proximity(cell.sphere_friction, cell)
    )
    plant.RegisterVisualGeometry(body, RigidTransform(), shape, "sphere_visual", [0.1, 0.4, 0.9, 1])
    plant.SetDefaultFloatingBaseBodyPose(body, RigidTransform(rest))
    return body, rest


@dataclass(frozen=True)
class SoftHandlerHandles:
    """What :func:`add_softhandler` adds: the delta, the F/T sensor body and the gripper."""

    delta: SoftDeltaHandles
    sensor: RigidBody
    gripper: SoftGripperHandles


@dataclass(frozen=True)
class SoftHandlerPorts:
    """The wired robot (see :func:`wire_softhandler`): ``inputs`` / ``outputs`` by exported name
    (the SoftDelta's "softdelta.*", "softgripper.spool_command", "softhandler.ft_force",
    "softhandler.ft_torque"), the VSA (soft) or None."""

    inputs: dict
    outputs: dict
    vsa: object | None


def add_softhandler(
    plant: MultibodyPlant, delta_config: SoftDeltaConfig, gripper: SoftGripperParams
) -> SoftHandlerHandles:
    """Before Finalize: the delta (and its actuation), the F/T sensor under the platform disc
    and the gripper's mount frame G welded under the sensor (module docstring)."""
    delta = add_softdelta(plant, delta_config)
    add_softdelta_actuation(plant, delta, delta_config)
    platform = plant.GetBodyByName("platform", delta.model_instance)
    sensor = plant.AddRigidBody(
        "ft_sensor",
        delta.model_instance,
        # solid cylinder about its centre, shifted to the body origin at its top face
        SpatialInertia.SolidCylinderWithMass(
            FT_SENSOR_MASS, SENSOR_RADIUS, SENSOR_HEIGHT, [0.0, 0.0, 1.0]
        ).Shift([0.0, 0.0, SENSOR_HEIGHT / 2]),
    )
    plant.WeldFrames(
        platform.body_frame(),
        sensor.body_frame(),
        RigidTransform([0.0, 0.0, -PLATFORM_HALF_THICKNESS]),
    )
    plant.RegisterVisualGeometry(
        sensor,
        RigidTransform([0.0, 0.0, -SENSOR_HEIGHT / 2]),
        Cylinder(SENSOR_RADIUS, SENSOR_HEIGHT),
        "ft_sensor_visual",
        [0.7, 0.7, 0.7, 1.0],
    )
    hand = add_softgripper(
        plant, sensor.body_frame(), RigidTransform([0.0, 0.0, -SENSOR_HEIGHT]), gripper
    )
    return SoftHandlerHandles(delta=delta, sensor=sensor, gripper=hand)


def wire_softhandler(
    builder: DiagramBuilder,
    plant: MultibodyPlant,
    handles: SoftHandlerHandles,
    delta_config: SoftDeltaConfig,
) -> SoftHandlerPorts:
    """After Finalize: the SoftDelta's systems, the spool command mapping and the F/T sensor."""
    ports = wire_softdelta(builder, plant, handles.delta, delta_config, platform_force=False)
    inputs = dict(ports.inputs)
    outputs = dict(ports.outputs)
    inputs["softgripper.spool_command"] = connect_spool_command(builder, plant, handles.gripper)
    ft = builder.AddNamedSystem("ft_sensor", ForceTorqueSensor(handles.gripper.mount_joint.index()))
    builder.Connect(plant.get_reaction_forces_output_port(), ft.get_input_port())
    outputs["softhandler.ft_force"] = ft.get_force_output_port()
    outputs["softhandler.ft_torque"] = ft.get_torque_output_port()
    return SoftHandlerPorts(inputs=inputs, outputs=outputs, vsa=ports.vsa)


def delta_view(
    builder: DiagramBuilder,
    diagram_parts: tuple,
    handles: SoftHandlerHandles,
    delta_config: SoftDeltaConfig,
    ports: SoftHandlerPorts,
) -> tuple:
    """(log sinks, a function building the SoftDeltaDiagram view once the diagram is built)."""
    logs = {
        name: LogVectorOutput(ports.outputs[f"softdelta.{name}"], builder, publish_period=0.01)
        for name in ("joint_state", "platform_position", "joint_torque", "joint_stiffness")
    }
    plant, scene_graph = diagram_parts

    def view(diagram: Diagram, visualizer: MeshcatVisualizer | None) -> SoftDeltaDiagram:
        return SoftDeltaDiagram(
            diagram=diagram,
            plant=plant,
            scene_graph=scene_graph,
            delta=handles.delta,
            config=delta_config,
            vsa=ports.vsa,
            joint_log=logs["joint_state"],
            platform_log=logs["platform_position"],
            torque_log=logs["joint_torque"],
            stiffness_log=logs["joint_stiffness"],
            visualizer=visualizer,
        )

    return logs, view


def build_softhandler_diagram(
    config: SoftHandlerConfig | None = None, meshcat: Meshcat | None = None
) -> SoftHandlerDiagram:
    """Build the SoftHandler (or Rigid Delta + SoftGripper) cell of 001 §IV-A."""
    config = SoftHandlerConfig() if config is None else config
    delta_config = config.delta_config()
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=config.time_step, discrete_contact_approximation="sap"),
        builder,
    )
    handles = add_softhandler(plant, delta_config, config.gripper)
    plate_top = plate_top_height(delta_config, config.gripper, config.cell)
    sphere_body, rest = _add_cell(plant, config, plate_top)
    plant.Finalize()

    ports = wire_softhandler(builder, plant, handles, delta_config)
    for name, port in ports.inputs.items():
        builder.ExportInput(port, name)
    for name, port in ports.outputs.items():
        builder.ExportOutput(port, name)
    state = plant.get_state_output_port()
    builder.ExportOutput(state, "softhandler.plant_state")
    ft_log = LogVectorOutput(
        ports.outputs["softhandler.ft_force"], builder, publish_period=FT_PERIOD
    )
    sphere_log = None
    if sphere_body is not None:
        nq, nv = plant.num_positions(), plant.num_velocities()
        start = sphere_body.floating_positions_start()
        sel = np.zeros((3, nq + nv))
        sel[:, start + 4 : start + 7] = np.eye(3)  # free body q = (quaternion, p_WB)
        pos = builder.AddNamedSystem("sphere_position", MatrixGain(sel))
        builder.Connect(state, pos.get_input_port())
        builder.ExportOutput(pos.get_output_port(), "softhandler.sphere_position")
        sphere_log = LogVectorOutput(pos.get_output_port(), builder, publish_period=0.01)
    _, view = delta_view(builder, (plant, scene_graph), handles, delta_config, ports)
    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    diagram.set_name(f"softhandler_{config.robot}")
    return SoftHandlerDiagram(
        diagram=diagram,
        plant=plant,
        scene_graph=scene_graph,
        delta=view(diagram, visualizer),
        gripper=handles.gripper,
        sphere_body=sphere_body,
        config=config,
        plate_top=plate_top,
        sphere_rest=rest,
        ft_log=ft_log,
        sphere_log=sphere_log,
        visualizer=visualizer,
    )
