"""SoftHandler (001): the SoftDelta carrying the SoftGripper over a plate, one sphere per cell.

Public API: :mod:`.diagram` (``add_softhandler``, ``build_softhandler_diagram``,
``SoftHandlerConfig``), the grid benchmark (:mod:`.rigs.grid`, :mod:`.grid_metrics`), the crate
scenario (:mod:`.crate_diagram`, :mod:`.rigs.crate_run`) and the analyses' figures
(:mod:`.figures`). It may import the SoftDelta and the SoftGripper, the two devices it carries;
their ports keep their names (``softdelta.*``, ``softgripper.*``), the cell's are
``softhandler.*``. Narratives: ``urdf/softdelta/README.md``, "SoftHandler".
"""

from __future__ import annotations

from workbench.core.devices import BuiltDevice, Device
from workbench.devices.softhandler.params.cell import GridCell


def build(params: GridCell | None = None, *, meshcat=None) -> BuiltDevice:
    """The soft cell at the centre offset, lifted, gripper open, the big heavy sphere below."""
    import numpy as np

    from workbench.devices.softhandler.diagram import (
        LIFTED_Q,
        SoftHandlerConfig,
        build_softhandler_diagram,
    )

    config = SoftHandlerConfig() if params is None else SoftHandlerConfig(cell=params)
    handler = build_softhandler_diagram(config, meshcat=meshcat)
    command = handler.delta.hold_command(LIFTED_Q)

    def prepare(context) -> None:
        handler.delta.set_initial_state(context, LIFTED_Q)
        handler.diagram.GetInputPort("softdelta.equilibrium_preset").FixValue(context, command)
        handler.diagram.GetInputPort("softgripper.spool_command").FixValue(context, np.zeros(2))

    return BuiltDevice(handler.diagram, handler.plant, prepare, handler)


DEVICE = Device(
    name="softhandler",
    title="SoftHandler cell: SoftDelta + SoftGripper, grid and crate",
    paper="001",
    params=GridCell,
    build=build,
    scene="package://workbench_models/softdelta/scene.dmd.yaml",
)
