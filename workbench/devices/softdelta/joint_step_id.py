"""Decoupled second-order joint model of the soft SoftDelta from a step response (001 §III-C).

001 §III-C: "We consider each joint as decoupled, and we identify the dynamic parameters
through a step response approach"; the model gives the first ILC feedforward u^0 (001 eq. 5).
Per joint, input u = VSA equilibrium command q_eq [rad], output the link angle q [rad]::

    q'' = wn^2 [K (u - u_op) - (q - q_op)] - 2 zeta wn q'                           (1)

around an operating point (q_op, u_op) in static equilibrium, with the static (gravity) map::

    u_ss(q) = q + delta(q),   delta(q) = c0 + c1 (q - q_op) + c2 (q - q_op)^2   [rad]  (2)

delta, the spring deflection that holds the robot against gravity at rest (~0.7 rad here), is
not monotone in q, hence the quadratic; at rest dq/du = 1 / (1 + c1) = K (tested). One
simulation of the coupled plant, the three legs commanded together: static holds at the lifted,
grasp and mid-stroke poses give c0, c1, c2 (eq. 2), then a step Delta u at the mid-stroke hold
gives (wn, zeta, K) by least squares on the exact step response of (1). Procedure and start
values: ``urdf/softdelta/README.md``, "Joint step identification".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg
import scipy.optimize

from workbench.devices.softdelta.params.delta import GRASP_Q, LIFTED_Q

if TYPE_CHECKING:
    from workbench.devices.softdelta.diagram import SoftDeltaConfig

__all__ = ["JointModel", "JointStepRecord", "fit_step_response", "identify_joint_model", "step"]

#: [rad] default step of the equilibrium command at the operating point (small: linear regime).
DEFAULT_STEP = 0.05
#: [s] default settling time of each static hold (the measured response settles in ~0.8 s).
DEFAULT_SETTLE = 1.5
#: [s] default length of the recorded step response.
DEFAULT_RECORD = 2.0


@dataclass(frozen=True)
class JointModel:
    """Identified decoupled joint model, eqs. (1)-(2) of the module docstring.

    Attributes:
        natural_frequency: wn [rad/s].
        damping_ratio: zeta [-].
        static_gain: K = dq/du at rest [rad/rad] (from the step fit).
        q_op: [rad] operating-point link angle (mid-stroke hold).
        u_op: [rad] equilibrium command holding q_op at rest.
        offset: c0 [rad], static deflection u - q at q_op (gravity offset).
        offset_slope: c1 [rad/rad], d delta/dq at q_op (from the static holds).
        offset_curvature: c2 [rad/rad^2].
        fit_rms: [rad] RMS residual of the step fit.
        step: [rad] the Delta u used.
    """

    natural_frequency: float
    damping_ratio: float
    static_gain: float
    q_op: float
    u_op: float
    offset: float
    offset_slope: float
    offset_curvature: float
    fit_rms: float
    step: float

    @property
    def input_gain(self) -> float:
        """b = K wn^2 [1/s^2]: q'' per rad of u (B = [0, b] of the state-space form)."""
        return self.static_gain * self.natural_frequency**2

    def state_space(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) of x = (q - q_op, q'), input u - u_op (eq. 1)."""
        wn, z = self.natural_frequency, self.damping_ratio
        a = np.array([[0.0, 1.0], [-(wn**2), -2.0 * z * wn]])
        return a, np.array([[0.0], [self.input_gain]])

    def static_command(self, q: np.ndarray | float) -> np.ndarray:
        """u_ss(q) = q + c0 + c1 (q - q_op) + c2 (q - q_op)^2 [rad] (eq. 2)."""
        dq = np.asarray(q, dtype=float) - self.q_op
        return dq + self.q_op + self.offset + self.offset_slope * dq + self.offset_curvature * dq**2

    def step_response(self, t: np.ndarray, du: float) -> np.ndarray:
        """[rad] q(t) - q_op after a step du [rad] at t = 0 from rest (exact, eq. 1)."""
        return _step_response(
            np.asarray(t, dtype=float),
            self.natural_frequency,
            self.damping_ratio,
            self.static_gain,
            du,
        )


@dataclass(frozen=True)
class JointStepRecord:
    """Raw data of :func:`step` (all legs commanded together; leg 1 is fitted).

    Attributes:
        holds_u, holds_q: [rad] static holds (command, settled angle of leg 1), shape (m,).
        time: [s] time since the step, shape (N,).
        q: [rad] leg-1 angle after the step, shape (N,).
        q_all: [rad] all three legs after the step, shape (N, 3).
        q_op, u_op: [rad] the operating point before the step.
        du: [rad] the step.
    """

    holds_u: np.ndarray
    holds_q: np.ndarray
    time: np.ndarray
    q: np.ndarray
    q_all: np.ndarray
    q_op: float
    u_op: float
    du: float


def _step_response(t: np.ndarray, wn: float, zeta: float, gain: float, du: float) -> np.ndarray:
    # exact solution of (1) by the matrix exponential of the augmented [x; u] system
    a = np.array([[0.0, 1.0, 0.0], [-(wn**2), -2.0 * zeta * wn, gain * wn**2], [0.0, 0.0, 0.0]])
    x0 = np.array([0.0, 0.0, du])
    dt = np.diff(t, prepend=t[0])
    if np.allclose(dt[1:], dt[1]) and t.size > 2:
        phi = scipy.linalg.expm(a * dt[1])
        out = np.empty(t.size)
        x = scipy.linalg.expm(a * t[0]) @ x0
        for k in range(t.size):
            out[k] = x[0]
            x = phi @ x
        return out
    return np.array([(scipy.linalg.expm(a * tk) @ x0)[0] for tk in t])


def fit_step_response(t: np.ndarray, y: np.ndarray, du: float) -> tuple[float, float, float, float]:
    """(wn [rad/s], zeta, K [rad/rad], RMS residual [rad]) of eq. (1) fitted to y(t).

    ``y`` [rad] is q - q_op after a step ``du`` [rad] at t = 0 from rest; least squares over all
    samples, started from the estimates of the module docstring.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.shape != y.shape or t.ndim != 1 or t.size < 10:
        raise ValueError(f"t and y must be 1-D of equal length >= 10, got {t.shape}, {y.shape}.")
    if not (math.isfinite(du) and du != 0.0):
        raise ValueError(f"du = {du!r} rad must be finite and non-zero.")
    y_end = float(np.mean(y[-max(1, y.size // 20) :]))
    k0 = y_end / du
    if not k0 > 0.0:
        raise ValueError(f"the step response ends at {y_end:g} rad for du = {du:g} rad: no gain.")
    peak = float(np.max(y / np.sign(du)) * np.sign(du))
    zeta0 = 1.0
    if abs(peak) > abs(y_end) * 1.01:
        log_dec = math.log(abs(y_end) / (abs(peak) - abs(y_end)))
        zeta0 = log_dec / math.sqrt(4 * math.pi**2 + log_dec**2)
    i63 = int(np.argmax(np.abs(y) >= 0.63 * abs(y_end)))
    wn0 = 2.15 / max(t[i63], t[1] - t[0])

    def residual(x: np.ndarray) -> np.ndarray:
        return _step_response(t, x[0], x[1], x[2], du) - y

    sol = scipy.optimize.least_squares(
        residual,
        [wn0, min(max(zeta0, 0.05), 4.0), k0],
        bounds=([0.1, 0.01, 0.01 * k0], [200.0, 5.0, 100.0 * k0]),
        x_scale=[wn0, 1.0, k0],
    )
    if not sol.success:
        raise RuntimeError(f"fit_step_response: least squares failed: {sol.message}")
    wn, zeta, gain = (float(v) for v in sol.x)
    return wn, zeta, gain, float(np.sqrt(np.mean(sol.fun**2)))


def step(
    du: float = DEFAULT_STEP,
    settle: float = DEFAULT_SETTLE,
    record: float = DEFAULT_RECORD,
    config: SoftDeltaConfig | None = None,
) -> JointStepRecord:
    """Run the experiment of the module docstring on the soft SoftDelta plant.

    Args:
        du: [rad] step of the equilibrium command at the operating point, 0 < |du| <= 0.2.
        settle: [s] settling time of each static hold, >= 0.5.
        record: [s] length of the recorded step response, >= 0.5.
        config: a SoftDeltaConfig with robot="soft" (default SoftDeltaConfig()).
    """
    from pydrake.systems.analysis import Simulator

    from workbench.devices.softdelta.diagram import SoftDeltaConfig, build_softdelta_diagram

    if not (isinstance(du, (int, float)) and math.isfinite(du) and 0.0 < abs(du) <= 0.2):
        raise ValueError(f"du = {du!r} rad must satisfy 0 < |du| <= 0.2 rad (linear regime).")
    for name, value in (("settle", settle), ("record", record)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0.5):
            raise ValueError(f"{name} = {value!r} s must be finite and >= 0.5 s.")
    config = SoftDeltaConfig() if config is None else config
    if config.robot != "soft":
        raise ValueError(f"step needs robot='soft' (the VSA plant), got {config.robot!r}.")
    d = build_softdelta_diagram(config)
    ctx = d.diagram.CreateDefaultContext()
    d.set_initial_state(ctx, LIFTED_Q)
    cmd = d.diagram.GetInputPort("softdelta.equilibrium_preset")
    d.diagram.GetInputPort("softdelta.platform_force").FixValue(ctx, np.zeros(3))
    sim = Simulator(d.diagram, ctx)
    sim.Initialize()

    def hold(u: float) -> float:
        cmd.FixValue(ctx, d.command(u))
        sim.AdvanceTo(ctx.get_time() + settle)
        return float(d.port("softdelta.joint_state").Eval(ctx)[0])

    q_mid = 0.5 * (LIFTED_Q + GRASP_Q)
    delta = LIFTED_Q - hold(LIFTED_Q)  # sag from the unloaded start
    holds_u, holds_q = [], []
    for target in (LIFTED_Q, GRASP_Q, q_mid):
        if len(holds_q) >= 2:  # linear estimate of delta(q) from the holds so far
            c1, c0 = np.polyfit(holds_q, np.subtract(holds_u, holds_q), 1)
            delta = float(c0 + c1 * target)
        u = target + delta
        q = hold(u)
        holds_u.append(u)
        holds_q.append(q)
        delta = u - q
    q_op, u_op = holds_q[-1], holds_u[-1]
    cmd.FixValue(ctx, d.command(u_op + du))
    t_step = ctx.get_time()
    n_log = d.joint_log.FindLog(ctx).num_samples()
    sim.AdvanceTo(t_step + record)
    log = d.joint_log.FindLog(ctx)
    times = log.sample_times()[n_log:] - t_step
    q_all = log.data()[:3, n_log:].T
    keep = times >= 0.0
    return JointStepRecord(
        holds_u=np.array(holds_u),
        holds_q=np.array(holds_q),
        time=times[keep],
        q=q_all[keep, 0].copy(),
        q_all=q_all[keep],
        q_op=q_op,
        u_op=u_op,
        du=float(du),
    )


def identify_joint_model(
    du: float = DEFAULT_STEP,
    settle: float = DEFAULT_SETTLE,
    record: float = DEFAULT_RECORD,
    config: SoftDeltaConfig | None = None,
) -> tuple[JointModel, JointStepRecord]:
    """Identify :class:`JointModel` from :func:`step` (holds -> eq. 2, step -> eq. 1)."""
    rec = step(du, settle, record, config)
    c2, c1, c0 = np.polyfit(rec.holds_q - rec.q_op, rec.holds_u - rec.holds_q, 2)
    wn, zeta, gain, rms = fit_step_response(rec.time, rec.q - rec.q_op, rec.du)
    model = JointModel(
        natural_frequency=wn,
        damping_ratio=zeta,
        static_gain=gain,
        q_op=rec.q_op,
        u_op=rec.u_op,
        offset=float(c0),
        offset_slope=float(c1),
        offset_curvature=float(c2),
        fit_rms=rms,
        step=rec.du,
    )
    return model, rec
