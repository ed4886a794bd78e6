"""The toy finger in a SAP plant: a rod on a revolute joint with a torsion spring."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Box, Meshcat, MeshcatVisualizer
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import RevoluteJoint, RevoluteSpring, SpatialInertia, UnitInertia
from pydrake.systems.framework import DiagramBuilder

from workbench.core.devices import BuiltDevice

from .params import ToyFingerParams


def build_toy_finger_diagram(
    params: ToyFingerParams, meshcat: Meshcat | None = None
) -> BuiltDevice:
    """Rod of ``params.length`` [m], hinged at the world origin about W y, upright at q = 0."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=1e-3, discrete_contact_approximation="sap"), builder
    )
    half = params.length / 2
    inertia = UnitInertia.SolidBox(0.01, 0.01, params.length)
    rod = plant.AddRigidBody(
        "rod",
        SpatialInertia(
            params.mass, np.array([0.0, 0.0, half]), inertia.ShiftFromCenterOfMass([0, 0, -half])
        ),
    )
    plant.RegisterVisualGeometry(
        rod,
        RigidTransform([0.0, 0.0, half]),
        Box(0.01, 0.01, params.length),
        "rod",
        [0.8, 0.5, 0.2, 1],
    )
    hinge = plant.AddJoint(
        RevoluteJoint(
            "hinge", plant.world_frame(), rod.body_frame(), [0.0, 1.0, 0.0], params.damping
        )
    )
    plant.AddForceElement(RevoluteSpring(hinge, 0.0, params.stiffness))
    hinge.set_default_angle(params.initial_angle)
    plant.Finalize()
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    return BuiltDevice(builder.Build(), plant)
