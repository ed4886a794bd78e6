"""The controller's side of the FlexiForce: sampled voltage back to force (003 eq. 4, Fig. 8)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, Context, InputPort, LeafSystem, OutputPort

from workbench.devices.haptic_hand.params.sensors import FlexiForceParams, force_from_voltage

__all__ = ["VoltageToForce"]


class VoltageToForce(LeafSystem):
    """F = (-b + sqrt(b^2 - 4 a (c - V))) / (2 a) per pad (003 eq. 4, the root with F >= 0).

    .. pydrake_system::
        name: VoltageToForce
        input_ports:
        - voltage
        output_ports:
        - force

    ``voltage`` (n) [V]: the readings (e.g. FlexiForceSensor.voltage). ``force`` (n) [N]; a
    reading at or below the dead-zone voltage gives 0 N (the sensor "does not return a value"
    below 2 N, 003 §III-A).

    Args:
        params: FlexiForceParams (the eq. 4 coefficients the controller believes).
        num_pads: n >= 1.
    """

    def __init__(self, params: FlexiForceParams | None = None, num_pads: int = 3) -> None:
        super().__init__()
        if not (isinstance(num_pads, int) and num_pads >= 1):
            raise ValueError(f"num_pads = {num_pads!r} must be an integer >= 1.")
        self._p = FlexiForceParams() if params is None else params
        self._in = self.DeclareVectorInputPort("voltage", num_pads)
        self._out = self.DeclareVectorOutputPort("force", num_pads, self._calc)

    def get_voltage_input_port(self) -> InputPort:
        return self._in

    def get_force_output_port(self) -> OutputPort:
        return self._out

    def _calc(self, context: Context, output: BasicVector) -> None:
        v = np.asarray(self._in.Eval(context), dtype=float)
        output.SetFromVector(np.asarray(force_from_voltage(v, self._p), dtype=float))
