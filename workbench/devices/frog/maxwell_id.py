"""Identify a 5-branch generalized-Maxwell flexure from torsion-test data (004 §II-B).

Method (variable projection): the reaction torque is linear in (k_eq, k_1..k_5, k_eq q_r) once
the time constants are fixed,

    y_k = k_eq (q_k - q_r) + sum_i k_i (q_k - x_i,k),   x_i,k+1 = a_i x_i,k + (1 - a_i) q_k,

with a_i = exp(-h / tau_i) (the same exact zero-order-hold recursion as ``MaxwellJoints``, run
here with ``scipy.signal.lfilter``). For given log tau the stiffnesses are the non-negative least
squares solution; ``scipy.optimize.least_squares`` searches the 5 log time constants from several
seeded starts and keeps the lowest cost. The record must start from a relaxed flexure
(x_i,0 = q_0), as the rig's chirp does; the rest angle q_r is the rig's zero (known, passed in).
Four fast branches are searched in [2h, 10 s], one slow branch in [10 s, T/2]; only k_eq, the
slow branch and G(t >= 5 s) are identifiable (Cramer-Rao bounds, :data:`RECOVERY_TOLERANCES`).
Why: urdf/frog/README.md, "Maxwell identification".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.optimize
import scipy.signal

from workbench.devices.frog.params.flexure import N_BRANCHES, MaxwellParams

# Stated recovery tolerances (relative unless noted), tested in tests/frog/test_maxwell.py. At the
# default noise (3.4e-3 N m) the Cramer-Rao standard deviations for the quick chirp (3000 s, 10 Hz)
# are k_eq 0.04 %, k_5 0.8 %, tau_5 1.9 %, G(t >= 5 s) 0.2 %; each tolerance is >= 5 of them.
RECOVERY_TOLERANCES: dict[str, float] = {
    "k_eq": 0.01,  # relative
    "k_slow": 0.05,  # relative, slowest branch stiffness
    "tau_slow": 0.10,  # relative, slowest time constant
    "relaxation_5_500s": 0.01,  # max relative error of G(t) on t in [5, 500] s
}
FAST_SLOW_SPLIT = 10.0  # [s] upper bound of the fast branches, lower bound of the slow one
MIN_DURATION = 200.0  # [s] shorter records cannot constrain a ~100 s time constant
MIN_SAMPLES = 200


@dataclass(frozen=True)
class MaxwellFit:
    """Result of :func:`identify_maxwell`.

    Attributes:
        params: identified MaxwellParams (knee fields as passed: the chirp stays below the knee).
        rms: [N m] root-mean-square residual (an estimate of the sensor noise).
        cost: [N^2 m^2] 0.5 * sum of squared residuals of the best start.
        iterations: function evaluations of the best start.
        starts: number of starts tried.
        start_costs: [N^2 m^2] final cost of each start.
        relative_std: Cramer-Rao relative standard deviation of each parameter, keys
            "k_eq", "k_1".."k_5", "tau_1".."tau_5" (from the Jacobian at the optimum and ``rms``).
        time_step: [s] sample period of the data.
    """

    params: MaxwellParams
    rms: float
    cost: float
    iterations: int
    starts: int
    start_costs: tuple[float, ...]
    relative_std: dict[str, float]
    time_step: float


def _branch_states(angle: np.ndarray, h: float, tau: np.ndarray, relaxed_at: float) -> np.ndarray:
    """(m, N) dashpot positions x_i,k from the exact ZOH recursion (004 §II-B)."""
    out = np.empty((tau.size, angle.size))
    for i, t in enumerate(tau):
        a = math.exp(-h / t)
        b, den = [0.0, 1.0 - a], [1.0, -a]
        zi = scipy.signal.lfiltic(b, den, y=[relaxed_at], x=[relaxed_at])
        out[i] = scipy.signal.lfilter(b, den, angle, zi=zi)[0]
    return out


def reaction_torque(
    params: MaxwellParams, angle: np.ndarray, time_step: float, relaxed_at: float | None = None
) -> np.ndarray:
    """[N m] reaction torque of ``params`` for samples ``angle`` [rad] every ``time_step`` [s].

    The numpy twin of the rig's Drake simulation, used inside the fit (tests check they agree).
    """
    angle = np.asarray(angle, dtype=float)
    start = angle[0] if relaxed_at is None else relaxed_at
    x = _branch_states(angle, time_step, np.asarray(params.tau_branch), start)
    k = np.asarray(params.k_branch)[:, None]
    return (
        params.k_eq * (angle - params.rest_angle)
        + np.asarray(params.knee_torque(angle))
        + (k * (angle[None, :] - x)).sum(axis=0)
    )


def _design(angle: np.ndarray, h: float, tau: np.ndarray, rest: float) -> np.ndarray:
    """Columns: q - q_r, q - x_1 .. q - x_m (coefficients k_eq, k_1 .. k_m)."""
    x = _branch_states(angle, h, tau, angle[0])
    return np.column_stack([angle - rest, *(angle[None, :] - x)])


def _solve_linear(phi: np.ndarray, y: np.ndarray) -> np.ndarray:
    q, r = np.linalg.qr(phi)  # same minimiser, on a 6 x 6 system
    beta, _ = scipy.optimize.nnls(r, q.T @ y)
    return beta


def _check_data(time: np.ndarray, angle: np.ndarray, torque: np.ndarray) -> float:
    time, angle, torque = (np.asarray(v, dtype=float) for v in (time, angle, torque))
    if not (time.ndim == angle.ndim == torque.ndim == 1 and time.size == angle.size == torque.size):
        raise ValueError(
            f"time, angle and torque must be 1-D arrays of one length; got shapes {time.shape}, "
            f"{angle.shape}, {torque.shape}."
        )
    if time.size < MIN_SAMPLES:
        raise ValueError(
            f"{time.size} samples is too few to identify {1 + 2 * N_BRANCHES} parameters; "
            f"need >= {MIN_SAMPLES}."
        )
    if not all(np.all(np.isfinite(v)) for v in (time, angle, torque)):
        raise ValueError("time, angle and torque must be finite (no NaN or inf samples).")
    steps = np.diff(time)
    h = float(steps.mean())
    if h <= 0 or np.max(np.abs(steps - h)) > 1e-6 * h:
        raise ValueError("time must be uniformly sampled and increasing (resample the record).")
    duration = time[-1] - time[0]
    if duration < MIN_DURATION:
        raise ValueError(
            f"record duration {duration:g} s is too short: >= {MIN_DURATION:g} s is needed to "
            f"constrain the slowest time constant (004 §II-B: ~100 s)."
        )
    return h


def identify_maxwell(
    time: np.ndarray,
    angle: np.ndarray,
    torque: np.ndarray,
    *,
    starts: int = 4,
    seed: int = 0,
    rest_angle: float = 0.0,
    knee_angle: float = MaxwellParams.knee_angle,
    knee_stiffening: float = MaxwellParams.knee_stiffening,
) -> MaxwellFit:
    """Fit the 5-branch model to a record that starts relaxed and stays below the knee.

    Args:
        time: [s] uniformly spaced sample instants.
        angle: [rad] flexure angle at each instant (zero-order held between samples).
        torque: [N m] measured reaction torque.
        starts: number of starts, >= 1: the first is log-spaced over the identifiable band, the
            others are drawn from ``seed``.
        seed: seed of the random starts.
        rest_angle: [rad] angle at which the flexure is unloaded (the rig's zero).
        knee_angle, knee_stiffening: copied into the result (not identifiable from this data).

    Raises:
        ValueError: for malformed or too-short data, or a record that reaches the knee.
    """
    h = _check_data(time, angle, torque)
    if not isinstance(starts, int) or isinstance(starts, bool) or starts < 1:
        raise ValueError(f"starts = {starts!r} must be an integer >= 1.")
    angle = np.asarray(angle, dtype=float)
    y = np.asarray(torque, dtype=float)
    if np.max(np.abs(angle - rest_angle)) > knee_angle:
        raise ValueError(
            f"the record reaches |q - q_r| = {np.max(np.abs(angle - rest_angle)):.3f} rad, above "
            f"knee_angle = {knee_angle:g} rad; identify the linear model from data below the knee."
        )
    duration = float(time[-1] - time[0])
    split = math.log(FAST_SLOW_SPLIT)
    lo = np.r_[np.full(N_BRANCHES - 1, math.log(2 * h)), split]  # searched log tau bounds
    hi = np.r_[np.full(N_BRANCHES - 1, split), math.log(duration / 2)]

    def taus(log_tau: np.ndarray) -> np.ndarray:
        return np.exp(np.r_[np.sort(log_tau[:-1]), log_tau[-1]])

    def residual(log_tau: np.ndarray) -> np.ndarray:
        phi = _design(angle, h, taus(log_tau), rest_angle)
        return phi @ _solve_linear(phi, y) - y

    rng = np.random.default_rng(seed)
    guesses = [np.log([0.2, 0.5, 1.0, 2.0, 100.0])]
    for _ in range(starts - 1):
        fast = np.sort(rng.uniform(math.log(0.05), math.log(5.0), N_BRANCHES - 1))
        slow = rng.uniform(math.log(20.0), math.log(min(1000.0, duration / 2)), 1)
        guesses.append(np.concatenate([fast, slow]))
    best, costs = None, []
    for guess in guesses:
        sol = scipy.optimize.least_squares(
            residual,
            np.clip(guess, lo + 1e-9, hi - 1e-9),
            bounds=(lo, hi),
            x_scale=1.0,
            diff_step=1e-4,
            xtol=1e-10,
            ftol=1e-12,
            max_nfev=200,
        )
        costs.append(float(sol.cost))
        if best is None or sol.cost < best.cost:
            best = sol
    assert best is not None
    tau = taus(best.x)
    beta = _solve_linear(_design(angle, h, tau, rest_angle), y)
    k_eq = float(beta[0])
    # A branch the data do not support is returned nearly inactive (MaxwellParams needs k > 0).
    k_branch = tuple(float(max(k, 1e-9)) for k in beta[1 : 1 + N_BRANCHES])
    for i in range(1, tau.size):  # keep tau strictly increasing if two starts merged
        tau[i] = max(tau[i], tau[i - 1] * (1 + 1e-6))
    params = MaxwellParams(
        k_eq=k_eq,
        k_branch=k_branch,
        tau_branch=tuple(float(t) for t in tau),
        rest_angle=rest_angle,
        knee_angle=knee_angle,
        knee_stiffening=knee_stiffening,
    )
    rms = float(np.sqrt(np.mean(best.fun**2)))
    return MaxwellFit(
        params=params,
        rms=rms,
        cost=float(best.cost),
        iterations=int(best.nfev),
        starts=len(guesses),
        start_costs=tuple(costs),
        relative_std=_cramer_rao(params, angle, h, rms),
        time_step=h,
    )


def _cramer_rao(params: MaxwellParams, angle: np.ndarray, h: float, sigma: float) -> dict:
    """Relative standard deviations sigma^2 (J^T J)^-1 in log parameters (central differences)."""
    theta = np.log(np.r_[params.k_eq, params.k_branch, params.tau_branch])
    names = ["k_eq", *(f"k_{i + 1}" for i in range(N_BRANCHES))]
    names += [f"tau_{i + 1}" for i in range(N_BRANCHES)]

    def model(th: np.ndarray) -> np.ndarray:
        p = np.exp(th)
        tau = np.sort(p[1 + N_BRANCHES :]) * (1 + 1e-9 * np.arange(N_BRANCHES))
        trial = MaxwellParams(
            k_eq=p[0],
            k_branch=tuple(p[1 : 1 + N_BRANCHES]),
            tau_branch=tuple(tau),
            rest_angle=params.rest_angle,
            knee_stiffening=0.0,
        )
        return reaction_torque(trial, angle, h)

    step = 1e-5
    jac = np.empty((angle.size, theta.size))
    for j in range(theta.size):
        d = np.zeros_like(theta)
        d[j] = step
        jac[:, j] = (model(theta + d) - model(theta - d)) / (2 * step)
    cov = sigma**2 * np.linalg.pinv(jac.T @ jac)
    return {n: float(math.sqrt(max(c, 0.0))) for n, c in zip(names, np.diag(cov), strict=True)}


def mean_squared_error(measured: np.ndarray, predicted: np.ndarray) -> float:
    """[N^2 m^2] mean of (measured - predicted)^2 (004 §II-B step validation)."""
    measured, predicted = np.asarray(measured, float), np.asarray(predicted, float)
    if measured.shape != predicted.shape or measured.size == 0:
        raise ValueError(
            f"measured {measured.shape} and predicted {predicted.shape} must be non-empty arrays "
            f"of one shape."
        )
    return float(np.mean((measured - predicted) ** 2))


def recovery_errors(
    true: MaxwellParams, identified: MaxwellParams
) -> dict[str, tuple[float, float]]:
    """Each stated recovery quantity: (error, tolerance) per :data:`RECOVERY_TOLERANCES`."""
    t = np.geomspace(5.0, 500.0, 400)
    g_true, g_fit = true.relaxation_stiffness(t), identified.relaxation_stiffness(t)
    errors = {
        "k_eq": abs(identified.k_eq / true.k_eq - 1),
        "k_slow": abs(identified.k_branch[-1] / true.k_branch[-1] - 1),
        "tau_slow": abs(identified.tau_branch[-1] / true.tau_branch[-1] - 1),
        "relaxation_5_500s": float(np.max(np.abs(g_fit / g_true - 1))),
    }
    return {name: (float(e), RECOVERY_TOLERANCES[name]) for name, e in errors.items()}


@dataclass(frozen=True)
class LinearityFit:
    """Straight-line fit to steady-state torque and where the data leave it (004 Fig. 3b).

    Attributes:
        slope: [N m/rad] of the line fitted on angles <= fit_max.
        intercept: [N m].
        limit: [rad] first angle above fit_max where |torque - line| / line exceeds threshold
            (linear interpolation between staircase points); NaN if never.
        threshold: relative departure that ends the linear range.
        fit_max: [rad] upper end of the fitted range.
    """

    slope: float
    intercept: float
    limit: float
    threshold: float
    fit_max: float


def linearity_limit(
    angles: np.ndarray,
    torque: np.ndarray,
    *,
    fit_max: float = 1.0,
    threshold: float = 0.02,
) -> LinearityFit:
    """Fit a line to steady-state torque [N m] at ``angles`` [rad] <= fit_max; find its limit."""
    angles, torque = np.asarray(angles, float), np.asarray(torque, float)
    if angles.shape != torque.shape or angles.ndim != 1:
        raise ValueError("angles and torque must be 1-D arrays of one length.")
    if not (0 < threshold < 1):
        raise ValueError(f"threshold = {threshold!r} must be in (0, 1).")
    inside = angles <= fit_max
    if inside.sum() < 3 or not np.any(angles > fit_max):
        raise ValueError(
            f"need >= 3 angles <= fit_max = {fit_max:g} rad and some above it to find the limit."
        )
    slope, intercept = np.polyfit(angles[inside], torque[inside], 1)
    above = np.flatnonzero(angles > fit_max)
    line = slope * angles + intercept
    departure = np.abs(torque - line) / np.abs(line)
    limit = math.nan
    previous = np.flatnonzero(inside)[-1]
    for i in above:
        if departure[i] > threshold:
            d0, d1 = departure[previous], departure[i]
            a0, a1 = angles[previous], angles[i]
            limit = float(a0 + (threshold - d0) * (a1 - a0) / (d1 - d0)) if d1 > d0 else a1
            break
        previous = i
    return LinearityFit(float(slope), float(intercept), limit, threshold, fit_max)


def quasi_static_time_constant(params: MaxwellParams, min_fraction: float = 0.01) -> float:
    """[s] second-largest time constant among branches carrying >= ``min_fraction`` of the
    instantaneous stiffness (004 §II-B: the 5 s closing must exceed 3x this).

    A branch below the fraction is one the data do not support (the fit parks it at a bound with
    a negligible k); it cannot store a visible torque.
    """
    floor = min_fraction * params.instantaneous_stiffness
    active = [t for k, t in zip(params.k_branch, params.tau_branch, strict=True) if k >= floor]
    return float(sorted(active)[-2]) if len(active) >= 2 else 0.0
