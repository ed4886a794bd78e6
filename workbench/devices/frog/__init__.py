"""FROG (004): 5-finger cable-driven gripper with viscoelastic flexures, hard and soft grasps.

Public API: :mod:`.diagram` (``add_frog``, ``build_frog_diagram``, the device ``FrogConfig`` and
the test's ``FrogFixture``), the rigs in :mod:`.rigs`, the certified grasp-force bounds
(:mod:`.grasp_force`), the grasp-type classifier (:mod:`.grasp_type`), the Maxwell identification
(:mod:`.maxwell_id`, :mod:`.flexure_study`) and the analyses' :mod:`.tables` and :mod:`.figures`.
Sources and assumptions: ``urdf/frog/README.md``.
"""

from __future__ import annotations

from workbench.core.devices import BuiltDevice, Device
from workbench.devices.frog.params.gripper import FrogParams


def build(params: FrogParams | None = None, *, meshcat=None) -> BuiltDevice:
    """The open gripper in hard mode, no object (no fixture): it closes on its own (004 §II-C)."""
    from workbench.devices.frog.diagram import FrogConfig, build_frog_diagram

    config = FrogConfig() if params is None else FrogConfig(params=params)
    frog = build_frog_diagram(config, meshcat=meshcat)
    return BuiltDevice(diagram=frog.diagram, plant=frog.plant, handles=frog)


DEVICE = Device(
    name="frog",
    title="FROG, cable-driven 5-finger soft gripper",
    paper="004",
    params=FrogParams,
    build=build,
    scene="package://workbench_models/frog/scene.dmd.yaml",
)
