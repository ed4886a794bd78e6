"""The sensorised fabric pneumatic hand (000): five fabric finger actuators, 5 x 4 taxels.

Public API: :mod:`.diagram` (``add_ffa_hand``, ``wire_ffa_hand``, ``build_ffa_hand_diagram``,
``FFAHandConfig``; ports ``ffa_hand.*``), the single finger (:mod:`.finger_diagram`), the
characterisation, grasp-and-lift and dataset rigs (:mod:`.rigs`), the grip dataset
(:mod:`.grip_dataset`, :mod:`.grip_dataset_writer`), the grip-state protocol (:mod:`.grip_protocol`,
:mod:`.grip_pairs`, :mod:`.grip_scoring`), the networks (:mod:`.grip_networks`,
:mod:`.grip_training`, :mod:`.grip_study`) and the figures (:mod:`.figures`). Sources and
assumptions: ``urdf/ffa_hand/README.md``.
"""

from __future__ import annotations

from workbench.core.devices import BuiltDevice, Device
from workbench.devices.ffa_hand.params.hand import FFAHandParams


def build(params: FFAHandParams | None = None, *, meshcat=None) -> BuiltDevice:
    """The hand in the air, every finger inflating to the default 120 kPa supply."""
    from workbench.devices.ffa_hand.diagram import FFAHandConfig, build_ffa_hand_diagram

    config = FFAHandConfig() if params is None else FFAHandConfig(params=params)
    hand = build_ffa_hand_diagram(config, meshcat=meshcat)
    return BuiltDevice(hand.diagram, hand.plant, None, hand)


DEVICE = Device(
    name="ffa_hand",
    title="Fabric pneumatic hand with taxels and grip-state networks",
    paper="000",
    params=FFAHandParams,
    build=build,
    scene="package://workbench_models/ffa_hand/scene.dmd.yaml",
)
