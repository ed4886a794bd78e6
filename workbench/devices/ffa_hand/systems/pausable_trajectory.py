"""A trajectory replayed on a task clock that a ``hold`` input stops (issue 9 closed loop).

The grasp-and-lift rig's lift follows a reference q(tau) on a task clock tau: dtau/dt = r, the
rate r in [0, 1] ramping toward 0 while ``hold`` > 0.5 and toward 1 otherwise, at most
1 / ``ramp_time`` per second (an instant stop would jolt the object through the stiff lift
servo). The output is the desired state [q(tau), r dq/dtau(tau)]. With ``rewind`` a hold runs
the clock back (r -> -1) to the trajectory's start instead, where it waits for the hold to
clear. Discrete state (``period``): the lag t - tau [s], r and the rewinding flag; output
``task_time`` is tau [s]. It lets
:class:`~workbench.devices.ffa_hand.systems.grip_pressure_supervisor.SlipPressureSupervisor`
(output ``hold_lift``) pause the lift, or set the object down and lift again, while the
chambers fill. Ends, rewinds and sampling: ``urdf/ffa_hand/README.md``, "Pausable trajectory".
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import Context, DiscreteValues, InputPort, LeafSystem, OutputPort
from pydrake.trajectories import PiecewisePolynomial

__all__ = ["PausableTrajectory"]


class PausableTrajectory(LeafSystem):
    """q(tau) on a task clock stopped by ``hold`` (README "Pausable trajectory").

    .. pydrake_system::
        name: PausableTrajectory
        input_ports:
        - hold
        output_ports:
        - state
        - task_time

    Args:
        trajectory: q(t) (n rows, one column), at least once differentiable.
        ramp_time: [s] > 0, time for the rate to go from 1 to 0 or back.
        period: [s] > 0, the update period of the clock (the plant's step).
        rewind: on a rising ``hold``, run the clock back (rate -> -1) to the trajectory's start
            and wait there until ``hold`` clears, instead of pausing where it is.
    """

    def __init__(
        self,
        trajectory: PiecewisePolynomial,
        ramp_time: float = 0.1,
        period: float = 1e-3,
        rewind: bool = False,
    ) -> None:
        super().__init__()
        if trajectory.cols() != 1:
            raise ValueError(f"trajectory must be a column (n x 1), got {trajectory.cols()} cols.")
        for name, value in (("ramp_time", ramp_time), ("period", period)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r} s must be finite and > 0.")
        self._q = trajectory
        self._dq = trajectory.derivative(1)
        self._n = trajectory.rows()
        self._t0, self._t1 = trajectory.start_time(), trajectory.end_time()
        self._h, self._step = float(period), float(period) / float(ramp_time)
        self._hold = self.DeclareVectorInputPort("hold", 1)
        self._rewind = bool(rewind)
        # [lag t - tau, rate r, rewinding (0/1)]
        self._xd = self.DeclareDiscreteState(np.array([0.0, 1.0, 0.0]))
        self.DeclarePeriodicDiscreteUpdateEvent(self._h, 0.0, self._update)
        deps = {self.time_ticket(), self.xd_ticket()}
        self._state_out = self.DeclareVectorOutputPort(
            "state", 2 * self._n, self._calc_state, prerequisites_of_calc=deps
        )
        self._tau_out = self.DeclareVectorOutputPort(
            "task_time",
            1,
            lambda c, o: o.SetFromVector([self.task_time(c)]),
            prerequisites_of_calc=deps,
        )

    def get_hold_input_port(self) -> InputPort:
        return self._hold

    def get_state_output_port(self) -> OutputPort:
        return self._state_out

    def get_task_time_output_port(self) -> OutputPort:
        return self._tau_out

    def task_time(self, context: Context) -> float:
        """tau = t - lag [s]."""
        return context.get_time() - float(context.get_discrete_state(self._xd).value()[0])

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        lag, rate, rewinding = (float(v) for v in context.get_discrete_state(self._xd).value())
        hold = float(self._hold.Eval(context)[0])
        if not math.isfinite(hold):
            raise ValueError(f"hold = {hold!r} must be finite.")
        t = context.get_time()
        tau = t - lag
        held = hold > 0.5
        if self._rewind and held and tau > self._t0 and not rewinding:
            rewinding = 1.0
            if tau > self._t1:
                # past the end the reference stands at q(t1) at rest: rewind from there, and
                # the rate may restart from 0 (no velocity step: dq/dtau(t1) = 0)
                lag, rate = t - self._t1, 0.0
        target = -1.0 if rewinding else (0.0 if held else 1.0)
        rate = min(rate + self._step, target) if rate < target else max(rate - self._step, target)
        # lag grows by (1 - r) h: tau advances by r h over the period that starts now
        lag += (1.0 - rate) * self._h
        if rewinding and t + self._h - lag <= self._t0:
            # back at the start (at rest there: the rise starts from rest): wait for the hold
            lag, rate, rewinding = t + self._h - self._t0, 0.0, 0.0
        discrete_state.get_mutable_vector(self._xd).SetFromVector([lag, rate, rewinding])

    def _calc_state(self, context: Context, output) -> None:
        rate = float(context.get_discrete_state(self._xd).value()[1])  # in [-1, 1]
        tau = self.task_time(context)
        inside = self._t0 <= tau <= self._t1
        tau_c = min(max(tau, self._t0), self._t1)
        q = self._q.value(tau_c).reshape(-1)
        v = self._dq.value(tau_c).reshape(-1) * rate if inside else np.zeros(self._n)
        output.SetFromVector(np.concatenate([q, v]))
