"""Pisa/IIT SoftGripper (001): 4 tendon-driven fingers of rolling joints with elastic returns.

Public API: :mod:`.diagram` (``add_softgripper``, ``build_softgripper_diagram``,
``connect_spool_command``) and :mod:`.model` (the URDF generator). Sources and assumptions:
``urdf/softgripper/README.md``.
"""

from __future__ import annotations

from workbench.core.devices import BuiltDevice, Device
from workbench.devices.softgripper.params import SoftGripperParams

#: [m] wound tendon length of the default build's closing command, reached at 10 mm/s.
DEMO_WIND = 0.02
DEMO_WIND_SPEED = 0.01


def build(params: SoftGripperParams | None = None, *, meshcat=None) -> BuiltDevice:
    """The gripper hanging fingers down, its spool winding ``DEMO_WIND`` at a constant rate."""
    import numpy as np

    from workbench.devices.softgripper.diagram import SoftGripperConfig, build_softgripper_diagram

    config = SoftGripperConfig() if params is None else SoftGripperConfig(params=params)
    gripper = build_softgripper_diagram(config, meshcat=meshcat)

    def prepare(context) -> None:
        command = np.array([DEMO_WIND, 0.0])
        gripper.diagram.GetInputPort("softgripper.spool_command").FixValue(context, command)

    return BuiltDevice(gripper.diagram, gripper.plant, prepare, gripper)


DEVICE = Device(
    name="softgripper",
    title="Pisa/IIT SoftGripper, tendon-driven",
    paper="001",
    params=SoftGripperParams,
    build=build,
    scene="package://workbench_models/softgripper/scene.dmd.yaml",
)
