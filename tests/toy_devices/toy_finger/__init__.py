"""A toy device: one finger link on a sprung revolute joint, swinging under gravity.

It exists to show that a device is a folder: nothing outside this folder names it, and
``tests/test_devices.py`` finds it by discovery (``WORKBENCH_DEVICE_PATH`` or
``discover_devices(extra_folders=...)``), builds it and steps it like every other device.
"""

from __future__ import annotations

from workbench.core.devices import BuiltDevice, Device

from .params import ToyFingerParams


def build(params: ToyFingerParams | None = None, *, meshcat=None) -> BuiltDevice:
    """The finger released from ``params.initial_angle``."""
    from .diagram import build_toy_finger_diagram

    return build_toy_finger_diagram(ToyFingerParams() if params is None else params, meshcat)


DEVICE = Device(
    name="toy_finger",
    title="Toy sprung finger (test device)",
    paper="",
    params=ToyFingerParams,
    build=build,
)
