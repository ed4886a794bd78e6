"""BCL-13 (002): a 13-DOF pneumatic hand driven by hand tracking through a Kalman filter.

Public API: :mod:`.diagram` (``add_bcl13``, ``build_bcl13_diagram``, ``BCL13Config``, exported
ports ``PORTS`` under ``bcl13.``), the grasp rig's handed-over object
(:class:`.params.handover.BCL13Handover`), the Table I mapping (:mod:`.hand_mapping`), recordings
and the synthetic tracker (:mod:`.rigs.leap_recording`, :mod:`.rigs.leap_synthetic`), the
teleoperation and grasp rigs, and the analyses' :mod:`.figures` and :mod:`.tables`. Sources and
assumptions: ``urdf/bcl13/README.md``.
"""

from __future__ import annotations

from workbench.core.devices import BuiltDevice, Device
from workbench.devices.bcl13.params.hand import BCL13Params


def build(params: BCL13Params | None = None, *, meshcat=None) -> BuiltDevice:
    """The whole pipeline playing the demo gesture recording (open, close, open)."""
    from workbench.devices.bcl13.diagram import BCL13Config, build_bcl13_diagram
    from workbench.devices.bcl13.rigs.teleop import demo_recording

    config = BCL13Config() if params is None else BCL13Config(params=params)
    hand = build_bcl13_diagram(demo_recording().recording, config, meshcat=meshcat)
    return BuiltDevice(hand.diagram, hand.plant, None, hand)


def record_pipeline(meshcat, *, duration=None, recording=None) -> None:
    """``workbench view bcl13 --record``: a recording (or the demo) played through the pipeline."""
    from workbench.devices.bcl13.rigs.teleop import record_pipeline as record

    record(meshcat, duration=duration, recording=recording)


DEVICE = Device(
    name="bcl13",
    title="BCL-13, 13-DOF pneumatic hand under hand tracking",
    paper="002",
    params=BCL13Params,
    build=build,
    scene="package://workbench_models/bcl13/scene.dmd.yaml",
    record_pipeline=record_pipeline,
)
