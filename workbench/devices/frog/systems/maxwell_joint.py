"""Generalized-Maxwell viscoelastic flexure joints as a discrete LeafSystem (004 §II-B).

Each joint has an equilibrium spring and ``N_BRANCHES`` Maxwell branches (spring k_i in series
with a dashpot of time constant tau_i). The dashpot positions x_i are the discrete state, advanced
every ``time_step`` h by the exact solution of tau_i dx_i/dt = q - x_i with q held over the step:

    x_i <- a_i x_i + (1 - a_i) q,   a_i = exp(-h / tau_i)

which is unconditionally stable for any h > 0 and exact for piecewise-constant q.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from workbench.devices.frog.params.flexure import MaxwellParams


class MaxwellJoints(LeafSystem):
    """n viscoelastic flexure joints (generalized Maxwell model of 004 §II-B).

    .. pydrake_system::
        name: MaxwellJoints
        input_ports:
        - joint_position
        output_ports:
        - torque
        - pd_target
        - knee_torque

    ``torque`` (n) [N m] is the restoring torque the flexure applies to its joint,
    ``-k_eq (q - q_r) - tau_knee(q - q_r) - sum_i k_i (q - x_i)``; direct feedthrough from
    ``joint_position``. At the sample instants t_k = k h it equals the continuous-time model
    driven by the zero-order-held input exactly (the state then holds x(t_k)).

    ``pd_target`` (n) [rad] is q_d = (k_eq q_r + sum_i k_i x_i) / (k_eq + sum_i k_i): a PD
    actuator with Kp = :attr:`instantaneous_stiffness` (and Kd = 0) applies
    Kp (q_d - q) = the linear part of ``torque``, implicitly under SAP. It depends on the state
    only (no direct feedthrough), so a plant can close the loop through it. The knee stiffening is
    NOT folded in: apply ``knee_torque`` (n) [N m] (direct feedthrough, zero below the knee) as an
    explicit actuation input beside the PD actuator.

    State: discrete, ``n * N_BRANCHES`` dashpot positions [rad], joint-major
    (joint j, branch i at index j * N_BRANCHES + i); default relaxed at the rest angles.

    Args:
        params: one MaxwellParams shared by all joints, or a sequence with one per joint.
        time_step: [s] period of the discrete update, > 0 (use the plant's time step).
        num_joints: number of joints when ``params`` is a single MaxwellParams (default 1).
    """

    def __init__(
        self,
        params: MaxwellParams | Sequence[MaxwellParams],
        time_step: float,
        num_joints: int | None = None,
    ) -> None:
        super().__init__()
        if isinstance(params, MaxwellParams):
            n = 1 if num_joints is None else num_joints
            if not isinstance(n, int) or isinstance(n, bool) or n < 1:
                raise ValueError(f"num_joints = {num_joints!r} must be an integer >= 1.")
            joints = [params] * n
        else:
            joints = list(params)
            if not joints or not all(isinstance(p, MaxwellParams) for p in joints):
                raise ValueError(
                    f"params = {params!r} must be a MaxwellParams or a non-empty sequence of "
                    f"MaxwellParams (one per joint)."
                )
            if num_joints is not None and num_joints != len(joints):
                raise ValueError(
                    f"num_joints = {num_joints!r} disagrees with the {len(joints)} MaxwellParams "
                    f"given; pass one per joint or omit num_joints."
                )
        h = float(time_step) if isinstance(time_step, (int, float)) else float("nan")
        if not (np.isfinite(h) and h > 0.0):
            raise ValueError(f"time_step = {time_step!r} s must be finite and in (0, inf) s.")
        self._params = tuple(joints)
        self._h = h
        self._n = n = len(joints)
        self._k_eq = np.array([p.k_eq for p in joints])
        self._k = np.array([p.k_branch for p in joints])  # (n, m) [N m/rad]
        self._tau = np.array([p.tau_branch for p in joints])  # (n, m) [s]
        self._a = np.exp(-h / self._tau)  # 004 §II-B: exact decay of each branch over one step
        self._q_rest = np.array([p.rest_angle for p in joints])
        self._knee = np.array([p.knee_angle for p in joints])
        self._k_knee = np.array([p.knee_stiffening for p in joints])
        self._m = self._k.shape[1]

        self._q_port = self.DeclareVectorInputPort("joint_position", n)
        self._x_index = self.DeclareDiscreteState(np.repeat(self._q_rest, self._m))
        self.DeclarePeriodicDiscreteUpdateEvent(period_sec=h, offset_sec=0.0, update=self._update)
        self._torque_port = self.DeclareVectorOutputPort(
            "torque",
            n,
            self._calc_torque,
            prerequisites_of_calc={self.xd_ticket(), self._q_port.ticket()},
        )
        self._pd_target_port = self.DeclareVectorOutputPort(
            "pd_target", n, self._calc_pd_target, prerequisites_of_calc={self.xd_ticket()}
        )
        self._knee_port = self.DeclareVectorOutputPort(
            "knee_torque", n, self._calc_knee, prerequisites_of_calc={self._q_port.ticket()}
        )

    # --- properties
    @property
    def num_joints(self) -> int:
        return self._n

    @property
    def time_step(self) -> float:
        """[s] period of the exact-exponential update."""
        return self._h

    @property
    def params(self) -> tuple[MaxwellParams, ...]:
        """One MaxwellParams per joint."""
        return self._params

    @property
    def instantaneous_stiffness(self) -> np.ndarray:
        """(n) [N m/rad] k_eq + sum_i k_i: the PD gain Kp that reproduces ``torque`` with
        ``pd_target`` (the knee term excluded)."""
        return self._k_eq + self._k.sum(axis=1)

    def tangent_stiffness(self, q: Sequence[float] | np.ndarray) -> np.ndarray:
        """(n) [N m/rad] -d torque / d q at joint angles ``q`` [rad], knee term linearised."""
        d = self._check_q(q, "q") - self._q_rest
        return self.instantaneous_stiffness + 2.0 * self._k_knee * np.maximum(
            np.abs(d) - self._knee, 0.0
        )

    # --- ports
    def get_joint_position_input_port(self):
        return self._q_port

    def get_torque_output_port(self):
        return self._torque_port

    def get_pd_target_output_port(self):
        return self._pd_target_port

    def get_knee_torque_output_port(self):
        return self._knee_port

    # --- state helpers
    def set_relaxed(self, context: Context, q0: float | Sequence[float] | np.ndarray) -> None:
        """Set every dashpot of joint j to ``q0[j]`` [rad] (a scalar applies to all joints): the
        flexure has been held at q0 long enough for all branches to relax."""
        q0 = np.asarray(q0, dtype=float)
        q0 = self._check_q(np.full(self._n, float(q0)) if q0.ndim == 0 else q0, "q0")
        context.SetDiscreteState(self._x_index, np.repeat(q0, self._m))

    def branch_positions(self, context: Context) -> np.ndarray:
        """(n, N_BRANCHES) [rad] dashpot positions x_i held in ``context``."""
        return context.get_discrete_state(self._x_index).value().reshape(self._n, self._m).copy()

    # --- internals
    def _check_q(self, q, name: str) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape != (self._n,) or not np.all(np.isfinite(q)):
            raise ValueError(
                f"{name} = {q!r} must be {self._n} finite joint angles [rad] (one per joint)."
            )
        return q

    def _x(self, context: Context) -> np.ndarray:
        return context.get_discrete_state(self._x_index).value().reshape(self._n, self._m)

    def _update(self, context: Context, discrete_state) -> None:
        q = self._q_port.Eval(context)
        x = self._x(context)
        # 004 §II-B: tau_i dx_i/dt = q - x_i, solved exactly for q held over [t, t + h].
        x_next = self._a * x + (1.0 - self._a) * q[:, None]
        discrete_state.get_mutable_vector(self._x_index).SetFromVector(x_next.ravel())

    def _knee_torque(self, q: np.ndarray) -> np.ndarray:
        d = q - self._q_rest
        return -self._k_knee * np.sign(d) * np.maximum(np.abs(d) - self._knee, 0.0) ** 2

    def _calc_torque(self, context: Context, output: BasicVector) -> None:
        q = self._q_port.Eval(context)
        x = self._x(context)
        # 004 §II-B generalized Maxwell: equilibrium spring + branches (restoring, hence minus).
        tau = (
            -self._k_eq * (q - self._q_rest)
            + self._knee_torque(q)
            - (self._k * (q[:, None] - x)).sum(axis=1)
        )
        output.SetFromVector(tau)

    def _calc_pd_target(self, context: Context, output: BasicVector) -> None:
        x = self._x(context)
        num = self._k_eq * self._q_rest + (self._k * x).sum(axis=1)
        output.SetFromVector(num / self.instantaneous_stiffness)

    def _calc_knee(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self._knee_torque(self._q_port.Eval(context)))
