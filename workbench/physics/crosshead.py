"""The moving crosshead of a virtual tension tester (Instron 5944, 004 §III-A, Fig. 6a)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, Context, LeafSystem, OutputPort

__all__ = ["CrossheadTrajectory"]


class CrossheadTrajectory(LeafSystem):
    """Desired crosshead state: hold, then move at a constant speed (a tension test's ramp).

    .. pydrake_system::
        name: CrossheadTrajectory
        output_ports:
        - desired_state

    ``desired_state`` = (x_d, v_d) [m, m/s] of the crosshead joint: (0, 0) for t < t_start,
    then (speed (t - t_start), speed). It feeds the desired-state port of a PD ``JointActuator``
    (implicit under SAP), whose effort is the load-cell force.

    Args:
        speed: [m/s] crosshead speed, > 0 (1 mm/s in 004 §III-A).
        start_time: [s] time the crosshead starts moving, >= 0.
    """

    def __init__(self, speed: float, start_time: float) -> None:
        super().__init__()
        if not (math.isfinite(speed) and speed > 0):
            raise ValueError(f"CrossheadTrajectory: speed = {speed!r} m/s must be finite and > 0.")
        if not (math.isfinite(start_time) and start_time >= 0):
            raise ValueError(
                f"CrossheadTrajectory: start_time = {start_time!r} s must be finite and >= 0."
            )
        self._speed = float(speed)
        self._start = float(start_time)
        self._out = self.DeclareVectorOutputPort("desired_state", 2, self._calc)

    @property
    def speed(self) -> float:
        """[m/s] crosshead speed."""
        return self._speed

    @property
    def start_time(self) -> float:
        """[s] time the crosshead starts moving."""
        return self._start

    def desired(self, t: float) -> tuple[float, float]:
        """(x_d [m], v_d [m/s]) at time t [s]."""
        if t < self._start:
            return 0.0, 0.0
        return self._speed * (t - self._start), self._speed

    def get_desired_state_output_port(self) -> OutputPort:
        return self._out

    def _calc(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(np.array(self.desired(context.get_time())))
