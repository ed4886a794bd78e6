"""n Dynamixel XL330-M288-T motors: current-based position control or current mode (003 §II-C).

003 §II-C drives the motors in "current-based position control mode with reference current and
encoder positions" (Dynamixel Operating Mode 5); ``current_mode=True`` declares the direct
current interface of the 003 force controller (eq. 7; Operating Mode 0) instead. Per motor, at
each update (period h, ``time_step``), with (q, v) from ``joint_state``:

    position mode:  I_req = K_p (q_goal - q) - K_d v,   clamped to |I| <= min(I_goal, I_lim)
    current mode:   I_req = I_cmd,                        clamped to |I| <= I_lim
    voltage limit:  if I v > 0 (motoring), |I| <= I_lim max(0, 1 - |v| / omega_0)

(the DC-motor line V = R I + k_e omega with the stall current at the limit, e-Manual: 0.60 N m
at 6.0 V, 1.74 A; omega_0 = 123 rev/min). The current is held until the next update and the
horn torque is tau(I) of :func:`workbench.devices.haptic_hand.params.sensors.torque_from_current`
(003 §III-B). Each active clamp is recorded (:data:`SATURATION_KINDS`); a negative goal current or
a non-finite input is a ValueError. Update period 1 ms (ASSUMPTION, the motor's own loop);
details: ``urdf/haptic_hand/README.md``, "Dynamixel motor model".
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

from workbench.devices.haptic_hand.params.sensors import DynamixelXL330Params, torque_from_current

__all__ = ["SATURATION_KINDS", "DynamixelXL330"]

#: Columns of :meth:`DynamixelXL330.saturation_flags`, one row per motor.
SATURATION_KINDS: tuple[str, ...] = ("goal_current", "current_limit", "voltage_limit")


class DynamixelXL330(LeafSystem):
    """n XL330-M288-T motors, position loop + current clamp + nonlinear torque map (discrete).

    .. pydrake_system::
        name: DynamixelXL330
        input_ports:
        - goal_position (or current_command)
        - goal_current (position mode only)
        - joint_state
        output_ports:
        - joint_torque
        - current
        - saturation

    Inputs: position mode: ``goal_position`` (n) [rad], ``goal_current`` (n) [A] >= 0, the clamp
    of the position loop's current; current mode (``current_mode=True``): ``current_command`` (n)
    [A] signed. ``joint_state`` (2n) [rad, rad/s] the plant's (q, v) of the driven joints.

    Outputs: ``joint_torque`` (n) [N m] tau(I), for the plant's actuation input; ``current`` (n)
    [A] the held current (the Present Current the host reads); ``saturation`` (n) number of
    clamps active at the last update (see :data:`SATURATION_KINDS`, :meth:`saturation_flags`).

    Stability: the torque is explicit on the plant; the loop stiffness is at most
    K_p dtau/dI = K_p tau_s / I_s (0.944 N m/rad with the defaults), so a link of inertia J
    (including ``params.reflected_inertia``) is stable for omega h = sqrt(K_p tau_s / (I_s J)) h
    < 2 (:meth:`stability_number`).

    Args:
        params: DynamixelXL330Params shared by all motors.
        num_motors: n >= 1 (3 per 003 finger, 9 for the hand).
        time_step: [s] update period h > 0 (ASSUMPTION default 1 ms, the motor's loop).
        current_mode: declare ``current_command`` instead of the position-mode inputs.
    """

    def __init__(
        self,
        params: DynamixelXL330Params | None = None,
        num_motors: int = 3,
        time_step: float = 1e-3,
        current_mode: bool = False,
    ) -> None:
        super().__init__()
        params = DynamixelXL330Params() if params is None else params
        if not isinstance(params, DynamixelXL330Params):
            raise ValueError(f"params = {params!r} must be a DynamixelXL330Params.")
        if not isinstance(num_motors, int) or isinstance(num_motors, bool) or num_motors < 1:
            raise ValueError(f"num_motors = {num_motors!r} must be an integer >= 1.")
        h = float(time_step) if isinstance(time_step, (int, float)) else float("nan")
        if not (math.isfinite(h) and h > 0.0):
            raise ValueError(f"time_step = {time_step!r} s must be finite and in (0, inf) s.")
        self._p = params
        self._n = n = num_motors
        self._h = h
        self._current_mode = bool(current_mode)

        if self._current_mode:
            self._command_port = self.DeclareVectorInputPort("current_command", n)
            self._goal_current_port: InputPort | None = None
        else:
            self._command_port = self.DeclareVectorInputPort("goal_position", n)
            self._goal_current_port = self.DeclareVectorInputPort("goal_current", n)
        self._state_port = self.DeclareVectorInputPort("joint_state", 2 * n)
        self._current_index = self.DeclareDiscreteState(np.zeros(n))
        self._flags_index = self.DeclareDiscreteState(np.zeros(n * len(SATURATION_KINDS)))
        self.DeclarePeriodicDiscreteUpdateEvent(period_sec=h, offset_sec=0.0, update=self._update)
        self._torque_port = self.DeclareVectorOutputPort(
            "joint_torque", n, self._calc_torque, prerequisites_of_calc={self.xd_ticket()}
        )
        self._current_port = self.DeclareStateOutputPort("current", self._current_index)
        self._saturation_port = self.DeclareVectorOutputPort(
            "saturation", n, self._calc_saturation, prerequisites_of_calc={self.xd_ticket()}
        )

    # --- properties
    @property
    def params(self) -> DynamixelXL330Params:
        return self._p

    @property
    def num_motors(self) -> int:
        return self._n

    @property
    def time_step(self) -> float:
        """[s] update period."""
        return self._h

    @property
    def current_mode(self) -> bool:
        return self._current_mode

    def stability_number(self, inertia: float, time_step: float | None = None) -> float:
        """omega h = sqrt(K_p tau_s / (I_s J)) h for joint inertia J [kg m^2] (stable < 2)."""
        if not (math.isfinite(inertia) and inertia > 0.0):
            raise ValueError(f"inertia = {inertia!r} kg m^2 must be finite and > 0.")
        h = self._h if time_step is None else float(time_step)
        stiffness = self._p.position_p_gain * self._p.tangent_torque_constant
        return math.sqrt(stiffness / inertia) * h

    # --- ports
    def get_command_input_port(self) -> InputPort:
        """``goal_position`` (position mode) or ``current_command`` (current mode)."""
        return self._command_port

    def get_goal_current_input_port(self) -> InputPort:
        if self._goal_current_port is None:
            raise ValueError(
                "goal_current is a position-mode input; this motor is in current mode."
            )
        return self._goal_current_port

    def get_joint_state_input_port(self) -> InputPort:
        return self._state_port

    def get_joint_torque_output_port(self) -> OutputPort:
        return self._torque_port

    def get_current_output_port(self) -> OutputPort:
        return self._current_port

    def get_saturation_output_port(self) -> OutputPort:
        return self._saturation_port

    # --- state helpers
    def set_current(self, context: Context, current: np.ndarray) -> None:
        """Set the held current (n) [A]; |I| <= current_limit."""
        i = np.asarray(current, dtype=float)
        lim = self._p.current_limit
        if i.shape != (self._n,) or not np.all(np.isfinite(i)) or np.any(np.abs(i) > lim):
            raise ValueError(f"current = {current!r} must be {self._n} finite values in ±{lim} A.")
        context.SetDiscreteState(self._current_index, i)

    def saturation_flags(self, context: Context) -> np.ndarray:
        """(n, len(SATURATION_KINDS)) bool: which clamp was active at the last update."""
        flags = context.get_discrete_state(self._flags_index).value()
        return flags.reshape(self._n, len(SATURATION_KINDS)) > 0.5

    # --- internals
    def _requested(self, context: Context, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(I_req, cap) [A]: the loop's current before clamping and its clamp magnitude."""
        p, n = self._p, self._n
        u = np.array(self._command_port.Eval(context), dtype=float)
        if not np.all(np.isfinite(u)):
            raise ValueError(f"{self._command_port.get_name()} = {u!r} must be finite.")
        if self._current_mode:
            return u, np.full(n, p.current_limit)
        assert self._goal_current_port is not None
        goal = np.array(self._goal_current_port.Eval(context), dtype=float)
        if not np.all(np.isfinite(goal)) or np.any(goal < 0.0):
            raise ValueError(
                f"goal_current = {goal!r} A must be finite and >= 0: it is the current limit of "
                f"the position loop (Goal Current(102)); the hardware clamps it at "
                f"{p.current_limit:g} A."
            )
        q = np.array(self._state_port.Eval(context)[:n], dtype=float)
        i_req = p.position_p_gain * (u - q) - p.position_d_gain * v
        return i_req, goal

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        p, n = self._p, self._n
        x = np.array(self._state_port.Eval(context), dtype=float)
        if not np.all(np.isfinite(x)):
            raise ValueError(f"joint_state = {x!r} must be finite.")
        v = x[n:]
        i_req, goal = self._requested(context, v)
        lim = p.current_limit
        cap = np.minimum(goal, lim)
        goal_sat = (np.abs(i_req) > goal) & (goal <= lim)
        hw_sat = np.abs(i_req) > lim if self._current_mode else (np.abs(i_req) > cap) & (goal > lim)
        i = np.clip(i_req, -cap, cap)
        motoring = i * v > 0.0
        avail = lim * np.maximum(0.0, 1.0 - np.abs(v) / p.no_load_speed)
        volt_sat = motoring & (np.abs(i) > avail)
        i = np.where(volt_sat, np.sign(i) * avail, i)
        flags = np.stack([goal_sat, hw_sat, volt_sat], axis=1).astype(float).ravel()
        discrete_state.get_mutable_vector(self._current_index).SetFromVector(i)
        discrete_state.get_mutable_vector(self._flags_index).SetFromVector(flags)

    def _calc_torque(self, context: Context, output: BasicVector) -> None:
        i = context.get_discrete_state(self._current_index).value()
        output.SetFromVector(np.asarray(torque_from_current(i, self._p), dtype=float).reshape(-1))

    def _calc_saturation(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self.saturation_flags(context).sum(axis=1).astype(float))
