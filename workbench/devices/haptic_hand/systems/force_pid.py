"""Fingertip force PID with a feedforward current (003 §IV eq. 7, Fig. 8).

003 eq. 7 per motor: I = I_d + Kp F_e + Ki int F_e dt + Kd dF_e/dt, F_e = F_d - F the force
error of the finger's sensor, I_d the feedforward current of the motor model (the network of
003 §III-B applied to the joint torque tau_d = J^T F_d of eq. 3).

The paper writes the PID for a scalar force error and gives no joint-space form. Here finger f's
correction c_f = Kp e_f + Ki z_f + Kd de_f is applied to its joints along the unit direction
w_j = tau_d,j / max_k |tau_d,k| (the joint-torque direction that raises the force along F_d,
eq. 3): I_j = I_d,j + w_j c_f. Joints that do not load the force direction (tau_d,j = 0) get no
correction. Discrete, period h: z <- z + h e (forward Euler), de = (e - e_prev) / h (backward
difference; 0 on the first sample).

Units (003 eq. 7 leaves them out): current in A, force in N, so Kp [A/N], Ki [A/(N s)],
Kd [A s/N]. The paper's Kp = 40, Ki = 1, Kd = 1 are in the Dynamixel's current units (mA, the
XL330's 1 mA per unit): Kp = 0.040 A/N, Ki = 0.001 A/(N s), Kd = 0.001 A s/N.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from pydrake.systems.framework import (
    BasicVector,
    Context,
    DiscreteValues,
    InputPort,
    LeafSystem,
    OutputPort,
)
from pydrake.trajectories import Trajectory

__all__ = ["PAPER_GAINS", "ForcePid", "correction_directions"]

#: (Kp [A/N], Ki [A/(N s)], Kd [A s/N]): 003 §IV eq. 7's 40, 1, 1 in mA units.
PAPER_GAINS = (0.040, 0.001, 0.001)


def correction_directions(joint_torques: ArrayLike) -> np.ndarray:
    """w = tau_d / max|tau_d| per finger: rows = fingers, columns = that finger's joints."""
    tau = np.atleast_2d(np.asarray(joint_torques, dtype=float))
    if not np.all(np.isfinite(tau)):
        raise ValueError(f"joint_torques = {tau!r} N m must be finite.")
    peak = np.max(np.abs(tau), axis=1, keepdims=True)
    if np.any(peak == 0.0):
        raise ValueError("a finger's desired joint torques are all zero: no force direction.")
    return tau / peak


class ForcePid(LeafSystem):
    """003 eq. 7 for n fingers of m joints each.

    .. pydrake_system::
        name: ForcePid
        input_ports:
        - measured_force
        output_ports:
        - current_command
        - force_error

    ``measured_force`` (n) [N]: the fingertip forces the controller sees (from the sensor
    voltages by the inverse of 003 eq. 4). ``current_command`` (n m) [A], finger-major: I_d + w c.
    ``force_error`` (n) [N]: F_d(t) - F.

    Args:
        reference: F_d(t) [N], n rows (a Drake trajectory; held at its end values outside).
        feedforward: I_d [A], finger-major: (n m) constant currents, or a Trajectory with n m
            rows (the motor model of tau_d(t) = J^T F_d(t), 003 Fig. 8).
        directions: w (n, m) correction directions (:func:`correction_directions`).
        gains: (Kp [A/N], Ki [A/(N s)], Kd [A s/N]), each >= 0.
        time_step: [s] controller period h > 0.
    """

    def __init__(
        self,
        reference: Trajectory,
        feedforward: ArrayLike | Trajectory,
        directions: ArrayLike,
        gains: tuple[float, float, float] = PAPER_GAINS,
        time_step: float = 1e-3,
    ) -> None:
        super().__init__()
        w = np.atleast_2d(np.asarray(directions, dtype=float))
        n, m = w.shape
        if not isinstance(reference, Trajectory) or reference.rows() != n or reference.cols() != 1:
            raise ValueError(f"reference must be a Trajectory with {n} rows (one per finger).")
        if isinstance(feedforward, Trajectory):
            if feedforward.rows() != n * m or feedforward.cols() != 1:
                raise ValueError(f"feedforward must be a Trajectory with {n * m} rows [A].")
            ff = feedforward
        else:
            values = np.asarray(feedforward, dtype=float).ravel()
            if values.shape != (n * m,) or not np.all(np.isfinite(values)):
                raise ValueError(
                    f"feedforward must be {n * m} finite currents [A], got {values!r}."
                )
            ff = values
        if not np.all(np.isfinite(w)) or np.any(np.abs(w) > 1.0 + 1e-12):
            raise ValueError(f"directions must be finite with |w| <= 1, got {w!r}.")
        g = tuple(float(x) for x in gains)
        if len(g) != 3 or not all(math.isfinite(x) and x >= 0.0 for x in g):
            raise ValueError(f"gains = {gains!r} must be (Kp, Ki, Kd), finite and >= 0.")
        if not (isinstance(time_step, (int, float)) and math.isfinite(time_step) and time_step > 0):
            raise ValueError(f"time_step = {time_step!r} s must be finite and > 0.")
        self._n, self._m = n, m
        self._ref, self._ff, self._w = reference, ff, w
        self._kp, self._ki, self._kd = g
        self._h = float(time_step)
        self._force_port = self.DeclareVectorInputPort("measured_force", n)
        # state: integral z (n), previous error (n), started flag (1)
        self._state = self.DeclareDiscreteState(np.zeros(2 * n + 1))
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=self._h, offset_sec=0.0, update=self._update
        )
        self._command = self.DeclareVectorOutputPort(
            "current_command", n * m, self._calc_command, prerequisites_of_calc={self.xd_ticket()}
        )
        self._error = self.DeclareVectorOutputPort(
            "force_error", n, self._calc_error, prerequisites_of_calc={self.xd_ticket()}
        )

    def get_measured_force_input_port(self) -> InputPort:
        return self._force_port

    def get_current_command_output_port(self) -> OutputPort:
        return self._command

    def get_force_error_output_port(self) -> OutputPort:
        return self._error

    def _e(self, context: Context) -> np.ndarray:
        return self._ref.value(context.get_time())[:, 0] - self._force_port.Eval(context)

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        x = context.get_discrete_state(self._state).value()
        n = self._n
        e = self._e(context)
        out = np.concatenate([x[:n] + self._h * e, e, [1.0]])
        discrete_state.get_mutable_vector(self._state).SetFromVector(out)

    def _correction(self, context: Context) -> np.ndarray:
        """c_f [A] from the state (integral and previous error of the last update)."""
        x = context.get_discrete_state(self._state).value()
        n = self._n
        z, e_prev, started = x[:n], x[n : 2 * n], x[2 * n]
        e = self._e(context)
        de = (e - e_prev) / self._h if started > 0.5 else np.zeros(n)
        return self._kp * e + self._ki * z + self._kd * de

    def _calc_command(self, context: Context, output: BasicVector) -> None:
        c = self._correction(context)
        ff = self._ff
        if isinstance(ff, Trajectory):
            ff = ff.value(context.get_time())[:, 0]
        output.SetFromVector(ff + (self._w * c[:, None]).ravel())

    def _calc_error(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self._e(context))
