"""A tension-limited direct-drive spool (FROG's gimbal motor, 004 §II-A, §II-C)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import (
    BasicVector,
    Context,
    DiscreteValues,
    InputPort,
    LeafSystem,
    OutputPort,
)

__all__ = ["SpoolMotor"]


class SpoolMotor(LeafSystem):
    """A direct-drive spool winding at a set speed under a tension limit f(p).

    .. pydrake_system::
        name: SpoolMotor
        input_ports:
        - tension_limit
        - tension
        output_ports:
        - spool_position
        - spool_velocity
        - motor_torque

    State: wound cable length p [m] and the last step's winding rate [m/s] (discrete, period
    ``period``). Every cycle (004 §II-C) the controller's limit f [N] and the measured spool-side
    tension T [N] give the step

        dp = min(omega r dt, beta (f - T) / k_c)

    so the spool winds at the commanded speed omega r while T < f, slows as T approaches f and,
    when T > f, pays out (is back-driven) by beta (T - f) / k_c: a current-limited direct drive
    cannot hold more than f (004 §II-C). It never winds faster than omega r.

    Stability: against a stalled finger the tension responds to winding as dT = k dp with
    k <= k_c (finger compliance in series), so T_next - f = (1 - beta k / k_c)(T - f): a
    contraction for 0 < beta <= 1 (beta = 1 would be dead-beat against a rigid finger; the
    default 0.5 leaves margin for the cable/finger dynamics between cycles).

    ``motor_torque`` = T r [N m] (direct feedthrough of ``tension``).

    Args:
        spool_radius: r [m] (11.5 mm, 004 §II-A).
        speed: omega [rad/s] commanded spool speed (2 pi rad/s, 004 §II-B).
        cable_stiffness: k_c [N/m] the cable stiffness the back-drive step assumes.
        period: dt [s] control period.
        gain: beta [-] in (0, 1], fraction of the tension error corrected per cycle.
        initial_position: p(0) [m].
    """

    def __init__(
        self,
        spool_radius: float,
        speed: float,
        cable_stiffness: float,
        period: float,
        gain: float = 0.5,
        initial_position: float = 0.0,
    ) -> None:
        super().__init__()
        for name, value, unit in (
            ("spool_radius", spool_radius, "m"),
            ("cable_stiffness", cable_stiffness, "N/m"),
            ("period", period, "s"),
        ):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"SpoolMotor {name} = {value!r} {unit} must be finite and > 0.")
        if not (math.isfinite(speed) and speed >= 0):
            raise ValueError(f"SpoolMotor speed = {speed!r} rad/s must be finite and >= 0.")
        if not (0 < gain <= 1):
            raise ValueError(f"SpoolMotor gain = {gain!r} must be in (0, 1].")
        self._r = float(spool_radius)
        self._speed = float(speed)
        self._k = float(cable_stiffness)
        self._dt = float(period)
        self._gain = float(gain)
        self._limit_port = self.DeclareVectorInputPort("tension_limit", 1)
        self._tension_port = self.DeclareVectorInputPort("tension", 1)
        self._state = self.DeclareDiscreteState(np.array([float(initial_position)]))
        self._rate = self.DeclareDiscreteState(np.zeros(1))
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=self._dt, offset_sec=0.0, update=self._update
        )
        self._position_port = self.DeclareStateOutputPort("spool_position", self._state)
        self._velocity_port = self.DeclareStateOutputPort("spool_velocity", self._rate)
        self._torque_port = self.DeclareVectorOutputPort(
            "motor_torque",
            BasicVector(1),
            lambda context, out: out.SetAtIndex(
                0, self._r * float(self._tension_port.Eval(context)[0])
            ),
            prerequisites_of_calc={self._tension_port.ticket()},
        )

    @property
    def winding_speed(self) -> float:
        """[m/s] omega r, the commanded cable speed."""
        return self._speed * self._r

    def step(self, tension_limit: float, tension: float) -> float:
        """dp [m] of one cycle for limit f [N] and tension T [N] (see the class docstring)."""
        return min(self.winding_speed * self._dt, self._gain * (tension_limit - tension) / self._k)

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        f = float(self._limit_port.Eval(context)[0])
        tension = float(self._tension_port.Eval(context)[0])
        p = context.get_discrete_state(self._state).GetAtIndex(0)
        dp = self.step(f, tension)
        discrete_state.get_mutable_vector(self._state).SetAtIndex(0, p + dp)
        discrete_state.get_mutable_vector(self._rate).SetAtIndex(0, dp / self._dt)

    def get_tension_limit_input_port(self) -> InputPort:
        return self._limit_port

    def get_tension_input_port(self) -> InputPort:
        return self._tension_port

    def get_spool_position_output_port(self) -> OutputPort:
        return self._position_port

    def get_spool_velocity_output_port(self) -> OutputPort:
        return self._velocity_port

    def get_motor_torque_output_port(self) -> OutputPort:
        return self._torque_port
