"""n qbmove Advanced VSAs: sinh antagonistic springs (001 §III-B eq. 1) and limited motors.

Sign: ``joint_torque`` is the spring torque ON the link,
tau = -[k1 sinh(a1 (q - theta1)) + k2 sinh(a2 (q - theta2))], and ``joint_stiffness`` is
sigma = -d tau/dq of 001 §III-B eq. 1 (see :mod:`workbench.devices.softdelta.params.qbmove`).

Motor model (discrete, period h), per motor i of each joint, commanded angle c_i:

    theta_i <- theta_i + clip((c_i - theta_i)(1 - exp(-h / T_m)), -omega_max h, omega_max h)

(the exact step of a first-order position loop with time constant T_m, speed-limited to the
5.5 rad/s of 001 Fig. 4d), then the current limit: if the spring branch torque
|k_i sinh(a_i (q - theta_i))| exceeds ``motor_torque_limit`` the motor is back-driven to the
angle where it equals the limit (quasi-static slip). The preset is saturated at
``params.max_preset`` (the datasheet 83.5 N m/rad, 001 Fig. 4d), as the firmware does.

The spring torque itself is NOT clipped: a spring cannot be; the device bounds its output only
through the motors' current limit. Exceeding the 5.5 N m nominal output torque is recorded.
"""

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

from workbench.devices.softdelta.params.qbmove import QbMoveParams

__all__ = ["SATURATION_KINDS", "QbMoveVSA"]

#: Columns of :meth:`QbMoveVSA.saturation_flags`, one row per joint.
SATURATION_KINDS: tuple[str, ...] = (
    "speed_motor1",
    "speed_motor2",
    "torque_motor1",
    "torque_motor2",
    "preset",
    "output_over_nominal",
)


class QbMoveVSA(LeafSystem):
    """n qbmove Advanced VSAs (001 §III-B eq. 1, Fig. 4d limits) as a discrete LeafSystem.

    .. pydrake_system::
        name: QbMoveVSA
        input_ports:
        - motor_command (or equilibrium_preset)
        - joint_state
        output_ports:
        - joint_torque
        - joint_stiffness
        - motor_angles
        - saturation

    Inputs: ``motor_command`` (2n) [rad] commanded (theta1_j, theta2_j) at indices 2j, 2j+1; or,
    with ``equilibrium_preset_input=True``, ``equilibrium_preset`` (2n) [rad] (q_eq_j, p_j),
    theta1 = q_eq + p, theta2 = q_eq - p, p >= 0 (p < 0 raises ValueError). ``joint_state`` (2n)
    [rad, rad/s] the plant's (q, v); v is unused (001 eq. 1 has no damping).

    Outputs: ``joint_torque`` (n) [N m] spring torque on the link (direct feedthrough of q),
    ``joint_stiffness`` (n) [N m/rad] sigma = -d tau/dq, ``motor_angles`` (2n) [rad] the state,
    ``saturation`` (n) number of limits active in the last update per joint (see
    :data:`SATURATION_KINDS` and :meth:`saturation_flags`).

    Stability: the torque is explicit on the plant. Each branch torque is held below tau_m by the
    back-drive, so sigma <= :attr:`max_tangent_stiffness` (99.0 N m/rad with the defaults) and a
    symplectic-Euler plant step h is stable for omega h = sqrt(sigma/J) h < 2
    (:meth:`stability_number`).

    Args:
        params: QbMoveParams shared by all joints.
        num_joints: n >= 1 (3 for the SoftDelta, 001 §III-B).
        time_step: [s] period of the motor update, > 0 (use the plant's).
        equilibrium_preset_input: declare ``equilibrium_preset`` instead of ``motor_command``.
    """

    def __init__(
        self,
        params: QbMoveParams,
        num_joints: int = 3,
        time_step: float = 1e-3,
        equilibrium_preset_input: bool = False,
    ) -> None:
        super().__init__()
        if not isinstance(params, QbMoveParams):
            raise ValueError(f"params = {params!r} must be a QbMoveParams.")
        if not isinstance(num_joints, int) or isinstance(num_joints, bool) or num_joints < 1:
            raise ValueError(f"num_joints = {num_joints!r} must be an integer >= 1.")
        h = float(time_step) if isinstance(time_step, (int, float)) else float("nan")
        if not (math.isfinite(h) and h > 0.0):
            raise ValueError(f"time_step = {time_step!r} s must be finite and in (0, inf) s.")
        self._p = params
        self._n = n = num_joints
        self._h = h
        self._eqp = bool(equilibrium_preset_input)
        self._k = np.array([params.k1, params.k2])
        self._a = np.array([params.a1, params.a2])
        self._k_list = (float(params.k1), float(params.k2))
        self._a_list = (float(params.a1), float(params.a2))
        self._alpha = 1.0 - math.exp(-h / params.motor_time_constant)  # exact first-order step
        self._dmax = params.motor_speed_limit * h  # [rad] per step
        self._pmax = params.max_preset
        # largest |q - theta_i| the motor can hold: k_i sinh(a_i d) = tau_m
        self._defl_max = np.arcsinh(params.motor_torque_limit / self._k) / self._a

        name = "equilibrium_preset" if self._eqp else "motor_command"
        self._command_port = self.DeclareVectorInputPort(name, 2 * n)
        self._state_port = self.DeclareVectorInputPort("joint_state", 2 * n)
        self._theta_index = self.DeclareDiscreteState(np.zeros(2 * n))
        self._flags_index = self.DeclareDiscreteState(np.zeros(n * len(SATURATION_KINDS)))
        self.DeclarePeriodicDiscreteUpdateEvent(period_sec=h, offset_sec=0.0, update=self._update)
        q_ticket = self._state_port.ticket()
        self._torque_port = self.DeclareVectorOutputPort(
            "joint_torque",
            n,
            self._calc_torque,
            prerequisites_of_calc={self.xd_ticket(), q_ticket},
        )
        self._stiffness_port = self.DeclareVectorOutputPort(
            "joint_stiffness",
            n,
            self._calc_stiffness,
            prerequisites_of_calc={self.xd_ticket(), q_ticket},
        )
        self._motor_port = self.DeclareStateOutputPort("motor_angles", self._theta_index)
        self._saturation_port = self.DeclareVectorOutputPort(
            "saturation", n, self._calc_saturation, prerequisites_of_calc={self.xd_ticket()}
        )

    # --- properties
    @property
    def num_joints(self) -> int:
        return self._n

    @property
    def time_step(self) -> float:
        """[s] motor update period."""
        return self._h

    @property
    def params(self) -> QbMoveParams:
        return self._p

    @property
    def max_tangent_stiffness(self) -> float:
        """[N m/rad] largest sigma the device reaches with the motors within their torque limit."""
        return self._p.max_tangent_stiffness

    def stability_number(self, inertia: float, time_step: float | None = None) -> float:
        """omega h = sqrt(max_tangent_stiffness / J) h for link inertia J [kg m^2] (stable < 2)."""
        if not (math.isfinite(inertia) and inertia > 0.0):
            raise ValueError(f"inertia = {inertia!r} kg m^2 must be finite and > 0.")
        h = self._h if time_step is None else float(time_step)
        return math.sqrt(self.max_tangent_stiffness / inertia) * h

    # --- ports
    def get_command_input_port(self) -> InputPort:
        """``motor_command`` or ``equilibrium_preset`` (2n), per the constructor flag."""
        return self._command_port

    def get_joint_state_input_port(self) -> InputPort:
        return self._state_port

    def get_joint_torque_output_port(self) -> OutputPort:
        return self._torque_port

    def get_joint_stiffness_output_port(self) -> OutputPort:
        return self._stiffness_port

    def get_motor_angles_output_port(self) -> OutputPort:
        return self._motor_port

    def get_saturation_output_port(self) -> OutputPort:
        return self._saturation_port

    # --- state helpers
    def set_motor_angles(self, context: Context, theta: np.ndarray) -> None:
        """Set the motor angles (2n) [rad], (theta1_j, theta2_j) at 2j, 2j+1."""
        theta = np.asarray(theta, dtype=float)
        if theta.shape != (2 * self._n,) or not np.all(np.isfinite(theta)):
            raise ValueError(f"theta = {theta!r} must be {2 * self._n} finite motor angles [rad].")
        context.SetDiscreteState(self._theta_index, theta)

    def saturation_flags(self, context: Context) -> np.ndarray:
        """(n, len(SATURATION_KINDS)) bool: which limit was active in the last update."""
        flags = context.get_discrete_state(self._flags_index).value()
        return flags.reshape(self._n, len(SATURATION_KINDS)) > 0.5

    # --- internals
    def _theta(self, context: Context) -> np.ndarray:
        return context.get_discrete_state(self._theta_index).value().reshape(self._n, 2)

    def _q(self, context: Context) -> np.ndarray:
        return self._state_port.Eval(context)[: self._n]

    def _branch(self, q: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """(n, 2) [N m] k_i sinh(a_i (q - theta_i)), 001 §III-B eq. 1 (paper sign)."""
        return self._k * np.sinh(self._a * (q[:, None] - theta))

    def _commanded(self, context: Context) -> tuple[list[float], list[float], list[bool]]:
        """Commanded motor angles (c1, c2 per joint, flat lists) and the preset-saturation flag
        per joint (scalar code: this runs every step, numpy's per-call cost dominates at n=3)."""
        u = self._command_port.Eval(context).tolist()
        n, pmax = self._n, self._pmax
        c1, c2, sat = [0.0] * n, [0.0] * n, [False] * n
        for j in range(n):
            a, b = u[2 * j], u[2 * j + 1]
            if not (math.isfinite(a) and math.isfinite(b)):
                raise ValueError(f"{self._command_port.get_name()} = {u!r} must be finite.")
            if self._eqp:
                eq, pre = a, b
                if pre < 0.0:
                    raise ValueError(
                        f"equilibrium_preset: preset = {pre!r} rad must be >= 0 (p = 0 is soft, "
                        f"001 §IV-A; the device saturates p at {pmax:.4g} rad)."
                    )
            else:
                eq, pre = 0.5 * (a + b), 0.5 * (a - b)
            clipped = min(max(pre, -pmax), pmax)  # firmware preset saturation
            c1[j], c2[j], sat[j] = eq + clipped, eq - clipped, abs(pre) > pmax
        return c1, c2, sat

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        c1, c2, preset_sat = self._commanded(context)
        q = self._state_port.Eval(context).tolist()
        theta = context.get_discrete_state(self._theta_index).value().tolist()
        alpha, dmax = self._alpha, self._dmax
        k, a, dlim = self._k.tolist(), self._a.tolist(), self._defl_max.tolist()
        nominal = self._p.output_torque_nominal
        new_theta, flags = [0.0] * (2 * self._n), []
        for j in range(self._n):
            row_speed, row_torque, tau = [False, False], [False, False], 0.0
            for i, c in enumerate((c1[j], c2[j])):
                th = theta[2 * j + i]
                step = (c - th) * alpha
                row_speed[i] = abs(step) > dmax
                th += min(max(step, -dmax), dmax)
                # current limit: a motor cannot hold more than tau_m; it is back-driven (slips)
                defl = q[j] - th
                if abs(defl) > dlim[i]:
                    row_torque[i] = True
                    th = q[j] - math.copysign(dlim[i], defl)
                new_theta[2 * j + i] = th
                tau -= k[i] * math.sinh(a[i] * (q[j] - th))
            flags += [*row_speed, *row_torque, preset_sat[j], abs(tau) > nominal]
        discrete_state.get_mutable_vector(self._theta_index).SetFromVector(new_theta)
        discrete_state.get_mutable_vector(self._flags_index).SetFromVector(
            [float(f) for f in flags]
        )

    def _calc_torque(self, context: Context, output: BasicVector) -> None:
        # 001 §III-B eq. 1, torque on the link (restoring, hence minus); scalar code: this is
        # evaluated every plant step
        q = self._state_port.Eval(context).tolist()
        theta = context.get_discrete_state(self._theta_index).value().tolist()
        (k1, k2), (a1, a2) = self._k_list, self._a_list
        output.SetFromVector(
            [
                -(k1 * math.sinh(a1 * (q[j] - theta[2 * j]))
                  + k2 * math.sinh(a2 * (q[j] - theta[2 * j + 1])))
                for j in range(self._n)
            ]
        )  # fmt: skip

    def _calc_stiffness(self, context: Context, output: BasicVector) -> None:
        q, theta = self._q(context), self._theta(context)
        # 001 §III-B eq. 1: sigma = sum_i a_i k_i cosh(a_i (q - theta_i)) = -d tau/dq
        sigma = (self._a * self._k * np.cosh(self._a * (q[:, None] - theta))).sum(axis=1)
        output.SetFromVector(sigma)

    def _calc_saturation(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self.saturation_flags(context).sum(axis=1).astype(float))
