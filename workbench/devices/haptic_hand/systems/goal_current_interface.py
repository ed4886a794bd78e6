"""Current commands through the Dynamixel's current-based position mode (003 §II-C, §IV).

003 §II-C drives the XL330s in "current-based position control mode with reference current and
encoder positions": the motor's position loop runs to a goal position with its current clamped
to the goal current. A signed current command I_j becomes (goal position, goal current):

    goal_position_j = q_pose_j + sign(I_j) offset,   goal_current_j = |I_j|

with the offset so large that the position loop saturates at the goal current while the finger
presses the object (offset K_pos > current limit): the motor then gives the torque of |I_j| in the
direction of I_j. Joints listed in ``hold`` (e.g. the base joint, whose torque J^T F is 0 for a
force in the finger's plane) instead get goal = q_pose and the fixed ``hold_current`` clamp: they
hold the pose with the position loop.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike
from pydrake.systems.framework import BasicVector, Context, InputPort, LeafSystem, OutputPort

__all__ = ["GoalCurrentInterface"]


class GoalCurrentInterface(LeafSystem):
    """Signed current commands -> (goal position, goal current) of current-based position mode.

    .. pydrake_system::
        name: GoalCurrentInterface
        input_ports:
        - current_command
        output_ports:
        - goal_position
        - goal_current

    ``current_command`` (n) [A]; ``goal_position`` (n) [rad]; ``goal_current`` (n) [A] >= 0.

    Args:
        pose: [rad] (n,) the posture held (003 §IV: q = (0, 120, -30) deg per finger).
        offset: [rad] > 0, the goal beyond the pose in the command's direction.
        hold: indices of the joints that hold their pose instead.
        hold_current: [A] >= 0, the clamp of the held joints.
    """

    def __init__(
        self,
        pose: ArrayLike,
        offset: float,
        hold: Sequence[int] = (),
        hold_current: float = 0.3,
    ) -> None:
        super().__init__()
        q = np.asarray(pose, dtype=float).ravel()
        n = q.size
        if n < 1 or not np.all(np.isfinite(q)):
            raise ValueError(f"pose = {pose!r} rad must be finite joint angles.")
        if not (math.isfinite(offset) and offset > 0):
            raise ValueError(f"offset = {offset!r} rad must be finite and > 0.")
        if not (math.isfinite(hold_current) and hold_current >= 0):
            raise ValueError(f"hold_current = {hold_current!r} A must be finite and >= 0.")
        mask = np.zeros(n, dtype=bool)
        for j in hold:
            if isinstance(j, (bool, np.bool_)) or not (
                isinstance(j, (int, np.integer)) and 0 <= j < n
            ):
                raise ValueError(f"hold index {j!r} is not a joint in 0..{n - 1}.")
            mask[int(j)] = True
        self._q, self._offset, self._hold, self._i_hold = (
            q,
            float(offset),
            mask,
            float(hold_current),
        )
        self._in = self.DeclareVectorInputPort("current_command", n)
        self._goal = self.DeclareVectorOutputPort("goal_position", n, self._calc_goal)
        self._current = self.DeclareVectorOutputPort("goal_current", n, self._calc_current)

    def get_current_command_input_port(self) -> InputPort:
        return self._in

    def get_goal_position_output_port(self) -> OutputPort:
        return self._goal

    def get_goal_current_output_port(self) -> OutputPort:
        return self._current

    def _calc_goal(self, context: Context, output: BasicVector) -> None:
        i = np.asarray(self._in.Eval(context), dtype=float)
        goal = self._q + np.sign(i) * self._offset
        output.SetFromVector(np.where(self._hold, self._q, goal))

    def _calc_current(self, context: Context, output: BasicVector) -> None:
        i = np.asarray(self._in.Eval(context), dtype=float)
        output.SetFromVector(np.where(self._hold, self._i_hold, np.abs(i)))
