"""The 3-finger haptic hand (003): Dynamixel XL330 joints, FlexiForce fingertip pads.

Public API: :mod:`.diagram` (``add_haptic_hand``, ``build_haptic_hand_diagram``,
``add_bottle``), :mod:`.kinematics`, the sensor and motor systems (:mod:`.systems`), the motor
network (:mod:`.motor_model`), the calibration and force-tracking rigs
(``build_force_tracking_diagram``: exported ports under ``haptic_hand.``) and the analyses'
:mod:`.figures` and :mod:`.tables`. Sources and assumptions: ``urdf/haptic_hand/README.md``.
"""

from __future__ import annotations

from workbench.core.devices import BuiltDevice, Device
from workbench.devices.haptic_hand.params.hand import HapticHandParams


def build(params: HapticHandParams | None = None, *, meshcat=None) -> BuiltDevice:
    """The hand with its motors unpowered: the fingers settle under gravity."""
    from workbench.devices.haptic_hand.diagram import build_haptic_hand_diagram

    hand = build_haptic_hand_diagram(params, meshcat=meshcat)
    return BuiltDevice(hand.diagram, hand.plant, None, hand)


DEVICE = Device(
    name="haptic_hand",
    title="3-finger haptic hand with fingertip force sensing",
    paper="003",
    params=HapticHandParams,
    build=build,
    scene="package://workbench_models/haptic_hand/scene.dmd.yaml",
)
