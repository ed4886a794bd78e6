"""A supervisor that raises the hand's supply pressure when slipping is predicted (issue 9).

000 §Abstract: the estimate "can potentially feedback object stability status to the pneumatic
control system ... lower pneumatic pressure (50 kPa) for lightweight objects". Here the supply
starts at the lowest of ``levels`` (000's 50, 80, 120 kPa) and steps up one level each time the
estimator's ``grip_state`` reads SLIPPING (2) for ``confirm`` consecutive samples (ASSUMPTION: 3
samples, 30 ms, against a one-sample misprediction); after a step it waits ``hold_off`` (0.2 s,
ASSUMPTION: the chambers fill in ~0.2 s) before it can step again. Predictions before
``arm_time`` are ignored (default 0: always armed; the grasp-and-lift analysis arms it at the
lift's start, when the grip first carries the object: on the table the fingers' own inflation
moves the taxels and the first windows, which hold the inflation, are the least reliable). It
never lowers the pressure within a grasp (a release is the operator's decision). Outputs:
``supply_pressure`` (1) [Pa gauge], the regulator set point of
:class:`~workbench.physics.pneumatic_chamber.PneumaticChambers` (``supply_pressure_input=True``);
``hold_lift`` (1), 1 during the ``hold_off`` after a step and 0 otherwise, for a rig that pauses
the arm while the chambers fill
(:class:`~workbench.devices.ffa_hand.systems.pausable_trajectory.PausableTrajectory`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np
from pydrake.systems.framework import Context, DiscreteValues, InputPort, LeafSystem, OutputPort

__all__ = ["SLIPPING", "SlipPressureSupervisor"]

SLIPPING = (
    2  #: the grip state that raises the pressure (workbench.devices.ffa_hand.grip_labels.SLIPPING)
)


class SlipPressureSupervisor(LeafSystem):
    """Step the supply up on confirmed slipping (module docstring).

    .. pydrake_system::
        name: SlipPressureSupervisor
        input_ports:
        - grip_state
        output_ports:
        - supply_pressure
        - hold_lift

    Args:
        levels: [Pa gauge] increasing set points, > 0 (000: 50, 80, 120 kPa).
        confirm: consecutive SLIPPING samples that trigger a step (>= 1).
        hold_off: [s] >= 0 after a step before the next.
        period: [s] sample period (> 0; the estimator's).
        arm_time: [s] >= 0: SLIPPING samples before this time are not counted.
    """

    def __init__(
        self,
        levels: Sequence[float] = (50e3, 80e3, 120e3),
        confirm: int = 3,
        hold_off: float = 0.2,
        period: float = 0.01,
        arm_time: float = 0.0,
    ) -> None:
        super().__init__()
        lv = [float(x) for x in levels]
        if (
            not lv
            or any(not (math.isfinite(x) and x > 0) for x in lv)
            or any(b <= a for a, b in itertools.pairwise(lv))
        ):
            raise ValueError(f"levels = {levels!r} Pa must be positive and increasing.")
        if isinstance(confirm, bool) or not isinstance(confirm, int) or confirm < 1:
            raise ValueError(f"confirm = {confirm!r} must be an integer >= 1.")
        if not (math.isfinite(hold_off) and hold_off >= 0):
            raise ValueError(f"hold_off = {hold_off!r} s must be finite and >= 0.")
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period = {period!r} s must be finite and > 0.")
        if not (math.isfinite(arm_time) and arm_time >= 0):
            raise ValueError(f"arm_time = {arm_time!r} s must be finite and >= 0.")
        self._arm = float(arm_time)
        self._levels = np.array(lv)
        self._confirm, self._hold, self._h = confirm, float(hold_off), float(period)
        self._grip = self.DeclareVectorInputPort("grip_state", 1)
        # state: [level index, consecutive slipping samples, time since the last step]
        self._state = self.DeclareDiscreteState(np.array([0.0, 0.0, math.inf]))
        self.DeclarePeriodicDiscreteUpdateEvent(self._h, 0.0, self._update)
        self._out = self.DeclareVectorOutputPort(
            "supply_pressure",
            1,
            self._calc,
            prerequisites_of_calc={self.xd_ticket()},
        )
        self._hold_out = self.DeclareVectorOutputPort(
            "hold_lift",
            1,
            lambda c, o: o.SetFromVector(
                [0.0 if self._settled(c.get_discrete_state(self._state).value()[2]) else 1.0]
            ),
            prerequisites_of_calc={self.xd_ticket()},
        )

    @property
    def levels(self) -> np.ndarray:
        """[Pa gauge] the set points."""
        return self._levels.copy()

    @property
    def hold_off(self) -> float:
        """[s] the wait after a step (``hold_lift`` is 1 during it)."""
        return self._hold

    def _settled(self, since: float) -> bool:
        """The hold-off since the last step is over (one test for hold_lift and the next
        step; the tolerance absorbs the sum of sample periods)."""
        return since >= self._hold - 1e-9

    def get_grip_state_input_port(self) -> InputPort:
        return self._grip

    def get_supply_pressure_output_port(self) -> OutputPort:
        return self._out

    def get_hold_lift_output_port(self) -> OutputPort:
        return self._hold_out

    def step(self, state: np.ndarray, grip_state: float, time: float = math.inf) -> np.ndarray:
        """The next (level, count, since) from ``state`` and one grip-state sample at ``time``
        [s] (default: armed)."""
        level, count, since = (float(v) for v in state)
        since += self._h
        slipping = round(grip_state) == SLIPPING and time >= self._arm - 1e-12
        count = count + 1.0 if slipping else 0.0
        if count >= self._confirm and self._settled(since) and level < self._levels.size - 1:
            level, count, since = level + 1.0, 0.0, 0.0
        return np.array([level, count, since])

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        x = context.get_discrete_state(self._state).value()
        g = float(self._grip.Eval(context)[0])
        discrete_state.get_mutable_vector(self._state).SetFromVector(
            self.step(x, g, context.get_time())
        )

    def _calc(self, context: Context, output) -> None:
        level = int(context.get_discrete_state(self._state).value()[0])
        output.SetFromVector([self._levels[level]])
