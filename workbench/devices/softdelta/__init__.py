"""SoftDelta (001): a delta robot on three qbmove variable-stiffness actuators.

Public API: :mod:`.model` (the URDF generator), :mod:`.diagram` (``add_softdelta``,
``build_softdelta_diagram``, ``SoftDeltaConfig``; ports ``softdelta.<name>``),
:mod:`.kinematics`, the Cartesian stiffness (:mod:`.stiffness`, :mod:`.grasp_stiffness`), ILC
(:mod:`.ilc`), the rigs in :mod:`.rigs` (each with its own config, e.g.
``rigs.displacement.DisplacementRigConfig``) and the analyses' figures (:mod:`.figures`).
Sources and assumptions: ``urdf/softdelta/README.md``.
"""

from __future__ import annotations

from workbench.core.devices import BuiltDevice, Device
from workbench.devices.softdelta.params.delta import LIFTED_Q, SoftDeltaGeometry


def build(params: SoftDeltaGeometry | None = None, *, meshcat=None) -> BuiltDevice:
    """The soft robot held at its lifted pose q_i = 0.7854 rad against the payload's weight."""
    import numpy as np

    from workbench.devices.softdelta.diagram import SoftDeltaConfig, build_softdelta_diagram

    config = SoftDeltaConfig() if params is None else SoftDeltaConfig(geometry=params)
    delta = build_softdelta_diagram(config, meshcat=meshcat)
    command = delta.hold_command(LIFTED_Q)

    def prepare(context) -> None:
        delta.set_initial_state(context, LIFTED_Q)
        delta.diagram.GetInputPort("softdelta.equilibrium_preset").FixValue(context, command)
        delta.diagram.GetInputPort("softdelta.platform_force").FixValue(context, np.zeros(3))

    return BuiltDevice(delta.diagram, delta.plant, prepare, delta)


DEVICE = Device(
    name="softdelta",
    title="SoftDelta, variable-stiffness delta robot",
    paper="001",
    params=SoftDeltaGeometry,
    build=build,
    scene="package://workbench_models/softdelta/scene.dmd.yaml",
)
