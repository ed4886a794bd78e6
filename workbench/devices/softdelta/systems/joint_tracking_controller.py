"""Joint-level tracking controller of the soft SoftDelta: feedforward + PID (001 §III-C).

Per joint i (decentralised, 001 §III-C), with e = q^ - q, de = dq^ - dq and z = integral of e::

    u_i(t) = u_ff,i(t) + Kp,i e_i + Kd,i de_i + Ki,i z_i            [rad]

u is the VSA equilibrium command q_eq,i (the qbmove is position controlled by its board); the
preset p_i is held fixed (0 = soft, 001 §IV-A). Both controllers of 001 §III-C are this law:

* ILC (001 eq. 5): u_ff = the learned feedforward u^{t-1} + K_up e^{t-1}, (Kp, Kd) = K_fb from
  LQR, Ki = 0 (:mod:`workbench.devices.softdelta.ilc`);
* IK + PID (001 §III-C end, §V): u_ff = q^ (the inverse-kinematics joint reference), low PID gains.

The integral is discrete state, updated by forward Euler every ``time_step``: z <- z + h e.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import (
    BasicVector,
    Context,
    DiagramBuilder,
    DiscreteValues,
    InputPort,
    LeafSystem,
    OutputPort,
)
from pydrake.systems.primitives import MatrixGain, Multiplexer, TrajectorySource
from pydrake.trajectories import Trajectory

__all__ = ["JointTrackingController", "add_feedforward_pd"]


def _gain(name: str, value: object, n: int, unit: str) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.size == 1:
        arr = np.full(n, float(arr[0]))
    if arr.shape != (n,) or not np.all(np.isfinite(arr) & (arr >= 0.0)):
        raise ValueError(
            f"{name} = {value!r} {unit} must be a scalar or {n} finite values >= 0 (one per joint)."
        )
    return arr


class JointTrackingController(LeafSystem):
    """Feedforward + PID on the VSA equilibrium commands (001 §III-C, eq. 5).

    .. pydrake_system::
        name: JointTrackingController
        input_ports:
        - joint_state
        output_ports:
        - equilibrium_preset
        - tracking_error

    ``joint_state`` (2n) [rad, rad/s]: (q, dq) of the n arms. ``equilibrium_preset`` (2n) [rad]:
    (u_i, p_i) per joint at indices 2i, 2i + 1, for the QbMoveVSA / SoftDelta input of the same
    name (direct feedthrough of joint_state). ``tracking_error`` (2n): (e [rad], de [rad/s]),
    e = q^(t) - q, de = dq^(t) - dq.

    Args:
        reference: q^(t) [rad], n rows (e.g. ``min_jerk.softdelta_cycle``); dq^ is its time
            derivative. Outside its time span it is held at the end values.
        feedforward: u_ff(t) [rad], n rows (a PiecewisePolynomial of a sampled table for ILC, or
            the reference itself for IK + PID).
        kp: [rad/rad] proportional gains, scalar or (n,), >= 0.
        kd: [rad s/rad] derivative gains, >= 0.
        ki: [rad/(rad s)] integral gains, >= 0.
        preset: [rad] VSA preset p >= 0 held on every joint (0 = soft).
        time_step: [s] period of the integral update (use the plant's), > 0.
    """

    def __init__(
        self,
        reference: Trajectory,
        feedforward: Trajectory,
        kp: float | np.ndarray = 0.0,
        kd: float | np.ndarray = 0.0,
        ki: float | np.ndarray = 0.0,
        preset: float = 0.0,
        time_step: float = 1e-3,
    ) -> None:
        super().__init__()
        for name, traj in (("reference", reference), ("feedforward", feedforward)):
            if not isinstance(traj, Trajectory) or traj.cols() != 1:
                raise ValueError(
                    f"{name} must be a column-vector pydrake Trajectory, got {traj!r}."
                )
        n = reference.rows()
        if n < 1 or feedforward.rows() != n:
            raise ValueError(
                f"feedforward has {feedforward.rows()} rows but reference has {n}; they must match "
                "(one row per joint)."
            )
        if not (isinstance(preset, (int, float)) and math.isfinite(preset) and preset >= 0.0):
            raise ValueError(f"preset = {preset!r} rad must be finite and >= 0 (0 = soft).")
        h = float(time_step) if isinstance(time_step, (int, float)) else float("nan")
        if not (math.isfinite(h) and h > 0.0):
            raise ValueError(f"time_step = {time_step!r} s must be finite and > 0.")
        self._n = n
        self._h = h
        self._ref = reference
        self._dref = reference.MakeDerivative(1)
        self._ff = feedforward
        self._kp = _gain("kp", kp, n, "rad/rad")
        self._kd = _gain("kd", kd, n, "rad s/rad")
        self._ki = _gain("ki", ki, n, "rad/(rad s)")
        self._preset = float(preset)
        self._state_port = self.DeclareVectorInputPort("joint_state", 2 * n)
        self._z_index = self.DeclareDiscreteState(np.zeros(n))
        self.DeclarePeriodicDiscreteUpdateEvent(period_sec=h, offset_sec=0.0, update=self._update)
        self._command_port = self.DeclareVectorOutputPort(
            "equilibrium_preset", 2 * n, self._calc_command
        )
        self._error_port = self.DeclareVectorOutputPort("tracking_error", 2 * n, self._calc_error)

    @property
    def num_joints(self) -> int:
        return self._n

    @property
    def gains(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(Kp, Kd, Ki), each (n,)."""
        return self._kp.copy(), self._kd.copy(), self._ki.copy()

    def get_joint_state_input_port(self) -> InputPort:
        return self._state_port

    def get_command_output_port(self) -> OutputPort:
        return self._command_port

    def get_tracking_error_output_port(self) -> OutputPort:
        return self._error_port

    def set_integral(self, context: Context, z: np.ndarray) -> None:
        """Set the error integral z (n) [rad s] (e.g. a bumpless start holding a pose)."""
        z = np.asarray(z, dtype=float)
        if z.shape != (self._n,) or not np.all(np.isfinite(z)):
            raise ValueError(f"z = {z!r} must be {self._n} finite values [rad s].")
        context.SetDiscreteState(self._z_index, z)

    def _error(self, context: Context) -> tuple[np.ndarray, np.ndarray]:
        x = self._state_port.Eval(context)
        t = context.get_time()
        e = self._ref.value(t)[:, 0] - x[: self._n]
        de = self._dref.value(t)[:, 0] - x[self._n :]
        return e, de

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        e, _ = self._error(context)
        z = context.get_discrete_state(self._z_index).value()
        discrete_state.get_mutable_vector(self._z_index).SetFromVector(z + self._h * e)

    def _calc_command(self, context: Context, output: BasicVector) -> None:
        e, de = self._error(context)
        z = context.get_discrete_state(self._z_index).value()
        u = self._ff.value(context.get_time())[:, 0] + self._kp * e + self._kd * de + self._ki * z
        output.SetFromVector(np.column_stack([u, np.full(self._n, self._preset)]).ravel())

    def _calc_error(self, context: Context, output: BasicVector) -> None:
        e, de = self._error(context)
        output.SetFromVector(np.concatenate([e, de]))


def add_feedforward_pd(
    builder: DiagramBuilder,
    reference: Trajectory,
    feedforward: Trajectory,
    kp: float | np.ndarray,
    kd: float | np.ndarray,
    name: str = "feedforward_pd",
) -> tuple[InputPort, OutputPort]:
    """The same law as :class:`JointTrackingController` with Ki = 0 and preset 0, from Drake
    primitives (no Python per step; the ILC replay of 001 eq. 5 in long sweeps):

        (u_i, 0) = u_ff,i(t) + Kp,i (q^_i - q_i) + Kd,i (dq^_i - dq_i)

    Returns (the ``joint_state`` input (2n), the ``equilibrium_preset`` output (2n)) for the
    caller to connect. Gains are validated as in the LeafSystem.
    """
    n = reference.rows()
    if feedforward.rows() != n or reference.cols() != 1 or feedforward.cols() != 1:
        raise ValueError(
            f"reference ({reference.rows()} x {reference.cols()}) and feedforward "
            f"({feedforward.rows()} x {feedforward.cols()}) must be column vectors of equal rows."
        )
    k_p, k_d = _gain("kp", kp, n, "rad/rad"), _gain("kd", kd, n, "rad s/rad")
    ref = builder.AddNamedSystem(f"{name}_reference", TrajectorySource(reference, 1))
    ff = builder.AddNamedSystem(f"{name}_feedforward", TrajectorySource(feedforward))
    mux = builder.AddNamedSystem(f"{name}_mux", Multiplexer([n, 2 * n, 2 * n]))
    k = np.hstack([np.diag(k_p), np.diag(k_d)])  # (n, 2n) on (q, dq)
    rows = np.hstack([np.eye(n), k, -k])  # u = u_ff + K x^ - K x
    gain = np.zeros((2 * n, 5 * n))
    gain[0::2] = rows  # (u_i, preset 0) interleaved, the QbMoveVSA layout
    law = builder.AddNamedSystem(name, MatrixGain(gain))
    builder.Connect(ff.get_output_port(), mux.get_input_port(0))
    builder.Connect(ref.get_output_port(), mux.get_input_port(1))
    builder.Connect(mux.get_output_port(), law.get_input_port())
    return mux.get_input_port(2), law.get_output_port()
