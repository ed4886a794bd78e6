"""SoftDelta Cartesian stiffness (001 §III-B eqs. 1-4), force estimate (001 §IV-B eqs. 7, 10) and
the inverse design of the VSA presets as a MathematicalProgram.

Frames and units: B is the base frame of :mod:`workbench.params.softdelta` (z up, the platform
hangs at p_z < 0); x = p_BoPo_B [m]; q [rad] the actuated joint angles; J = dp/dq [m/rad] from
:mod:`workbench.grippers.softdelta_kinematics` (not dw_e/dq as printed in 001 eq. 4).

Sign conventions (derived here, tested in ``tests/test_delta_stiffness.py``):

* ``tau`` [N m]: torque of the VSA springs ON the links, as returned by
  :func:`workbench.params.qbmove.spring_torque`; sigma_i = -d tau_i / d q_i > 0 (001 eq. 1).
* ``f_ext`` [N]: external force applied ON the platform (payload weight, contact). Virtual work
  with massless links: tau^T dq + f_ext^T dp = 0 for all dq, so tau = -J^T f_ext.
* ``w_e`` = J^-T tau = -f_ext [N]: the force the platform exerts on its environment (001 eq. 4).
* K_C = -d w_e / d x = +d f_ext / d x [N/m] (001 eq. 4): positive definite for a stable platform;
  holding the platform displaced by dx needs the extra external force K_C dx (001 eq. 7).

Derivation of 001 eq. 4 with tau = tau(q(x)), d tau/dx = -K_J J^-1 (K_J = diag(sigma), eq. 3):

    K_C = J^-T K_J J^-1 - (d J^-T / d x) tau                                    (001 eq. 4)
    (d J^-T / d x_k) tau = sum_j (d J^-T / d q_j) tau (J^-1)_jk,
    d J^-T / d q_j = -J^-T (d J / d q_j)^T J^-T,

so the geometric term is K_G = J^-T M J^-1 with M_ij = sum_l w_l d J_li / d q_j =
sum_l w_l d^2 p_l / d q_i d q_j: a contracted Hessian, hence symmetric. For a translating
platform K_C is therefore symmetric under load too (asymmetry only from round-off). dJ/dq is
analytic: differentiating the loop closure A J = diag(b) of the kinematics module gives
A dJ/dq_j = d diag(b)/dq_j - (dA/dq_j) J.

Design: for a fixed pose and payload, q (IK) and tau = -J^T m g are fixed, so K_C is affine in
sigma: K_C = K_G + sum_i sigma_i c_i c_i^T (c_i = row i of J^-1). Matching a target stiffness is a
convex QP in sigma (bounding-box constraints), eigenvalue bounds are LMIs (a convex SDP); the
presets follow from sigma by the monotone map preset -> sigma of the loaded VSA.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from workbench.arrays import readonly
from workbench.grippers import softdelta_kinematics as kin
from workbench.optimization.errors import SolverFailure
from workbench.params.qbmove import QbMoveParams
from workbench.params.softdelta import GRASP_Q, SoftDeltaGeometry

__all__ = [
    "GRAVITY",
    "PAYLOAD_MASS",
    "CartesianStiffness",
    "PresetDesign",
    "StiffnessMap",
    "cartesian_stiffness",
    "design_presets",
    "force_estimate",
    "force_metric",
    "grid_displacements",
    "joint_hessian_terms",
    "loaded_joint_torque",
    "loaded_vsa_stiffness",
    "preset_for_loaded_stiffness",
    "stiffness_map",
]

#: [m/s^2] gravity in B (z up).
GRAVITY: NDArray[np.float64] = np.array([0.0, 0.0, -9.81])
GRIPPER_MASS = 0.590  # [kg] SoftGripper, 001 §III-A ("total weight of the gripper is 590g")
FT_SENSOR_MASS = 0.0917  # [kg] ATI mini 45, 001 §IV-A.2 (91.7 g)
#: [kg] ASSUMPTION: moving platform (plate + joints); not given in 001. Forearms neglected.
PLATFORM_MASS = 0.1
#: [kg] default payload hanging at the platform: gripper + F/T sensor + platform.
PAYLOAD_MASS: float = GRIPPER_MASS + FT_SENSOR_MASS + PLATFORM_MASS

_DEFAULT_GEOMETRY = SoftDeltaGeometry()
_BISECTION_STEPS = 70


# --------------------------------------------------------------------------------------------
# Kinematic kernel (batched)
# --------------------------------------------------------------------------------------------


def _kernel(
    q: NDArray[np.float64], g: SoftDeltaGeometry, p: NDArray[np.float64] | None = None
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """(p, J, J^-1, dJ) for q of shape (N, 3); dJ[n, j] = dJ/dq_j (N, 3, 3, 3) [m/rad^2]."""
    if p is None:
        p, jac = kin.forward_and_jacobian(q, g)
    else:
        jac = None
    phi = np.array(g.leg_azimuths)
    u = np.stack([np.cos(phi), np.sin(phi), np.zeros(3)], axis=1)  # (leg, xyz)
    la = g.upper_arm_length
    theta = g.joint_zero_angle - q
    c, s = np.cos(theta), np.sin(theta)
    # forearm vectors a_i = p + r u_i - e_i, e_i = (R + L_a c) u_i - L_a s z
    a = p[:, None, :] + ((g.platform_radius - g.base_radius) - la * c)[..., None] * u
    a[..., 2] += la * s
    de = la * s[..., None] * u  # de_i/dq_i = L_a (s u_i + c z)
    de[..., 2] = la * c
    dde = -la * c[..., None] * u  # d^2 e_i/dq_i^2 = L_a (-c u_i + s z)
    dde[..., 2] = la * s
    b = np.einsum("nix,nix->ni", a, de)  # [m^2/rad]
    kappa_b = np.max(la * g.forearm_length / np.abs(b), axis=-1)
    if np.any(~(kappa_b <= kin.MAX_CONDITION)):
        k = int(np.flatnonzero(~(kappa_b <= kin.MAX_CONDITION))[0])
        raise kin.SingularPose(
            f"q = {q[k].tolist()} rad is too close to a serial singularity (kappa_B = "
            f"{kappa_b[k]:.4g} > {kin.MAX_CONDITION:g}): J^-1 of 001 eq. 4 is unbounded."
        )
    ainv = np.linalg.inv(a)
    if jac is None:
        jac = ainv * b[:, None, :]
    jinv = a / b[..., None]
    d = np.einsum("nix,nxk->nik", de, jac)  # D[i, k] = de_i . J[:, k]
    jtj = np.einsum("nxj,nxk->njk", jac, jac)
    diag_extra = np.einsum("nix,nix->ni", a, dde) - np.einsum("nix,nix->ni", de, de)
    eye = np.eye(3)
    # RHS[j, i, k] = d_ik (D[i, j] + d_ij extra_i) - JtJ[j, k] + d_ij D[i, k]
    rhs = np.einsum("nij,ik->njik", d, eye)
    rhs += np.einsum("ni,ij,ik->njik", diag_extra, eye, eye)
    rhs -= jtj[:, :, None, :]
    rhs += np.einsum("ij,nik->njik", eye, d)
    dj = np.einsum("nli,njik->njlk", ainv, rhs)
    return p, jac, jinv, dj


def joint_hessian_terms(
    dj: NDArray[np.float64], wrench: NDArray[np.float64]
) -> NDArray[np.float64]:
    """M_ij = sum_l w_l dJ_li/dq_j [N m/rad] (N, 3, 3): the joint-space geometric stiffness."""
    return np.einsum("njli,nl->nij", dj, wrench)


def _as_vec(x: ArrayLike, name: str, unit: str, n: int | None = None) -> NDArray[np.float64]:
    arr = np.asarray(x, dtype=float)
    ok_shape = arr.shape == (3,) or (arr.ndim == 2 and arr.shape[1] == 3)
    if n is not None and arr.ndim == 2 and arr.shape[0] != n:
        ok_shape = False
    if not ok_shape:
        want = "(3,)" if n is None else f"(3,) or ({n}, 3)"
        raise ValueError(f"{name} must have shape {want} [{unit}], got shape {arr.shape}.")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} = {arr.tolist()} [{unit}] contains non-finite values.")
    return arr


def _check_stiffness(sigma: NDArray[np.float64]) -> None:
    if np.any(sigma <= 0.0):
        raise ValueError(
            f"joint_stiffness = {sigma.tolist()} N m/rad must be > 0 (sigma = -d tau/dq of a "
            "restoring spring, 001 eq. 1). Use qbmove.spring_stiffness() to compute it."
        )


# --------------------------------------------------------------------------------------------
# Cartesian stiffness
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class CartesianStiffness:
    """K_C of the SoftDelta at one configuration (001 eq. 4), frame B.

    Attributes:
        K: [N/m] (3, 3) K_C = K_J_term + K_G_term = d f_ext / d x.
        elastic: [N/m] J^-T K_J J^-1, the joint-spring term.
        geometric: [N/m] -(d J^-T / d x) tau, the load term (0 when tau = 0).
        symmetric: [N/m] (K + K^T) / 2.
        eigenvalues: [N/m] of ``symmetric``, ascending.
        jacobian: [m/rad] J = dp/dq.
        position: [m] p_BoPo_B.
        wrench: [N] w_e = J^-T tau, force the platform exerts on its environment.
    """

    K: NDArray[np.float64]
    elastic: NDArray[np.float64]
    geometric: NDArray[np.float64]
    symmetric: NDArray[np.float64]
    eigenvalues: NDArray[np.float64]
    jacobian: NDArray[np.float64]
    position: NDArray[np.float64]
    wrench: NDArray[np.float64]

    @property
    def asymmetry(self) -> float:
        """[-] ||K - K^T||_F / ||K||_F."""
        return float(np.linalg.norm(self.K - self.K.T) / np.linalg.norm(self.K))


def _stiffness_batch(
    q: NDArray, sigma: NDArray, tau: NDArray, g: SoftDeltaGeometry, p: NDArray | None = None
) -> tuple[NDArray, ...]:
    p, jac, jinv, dj = _kernel(q, g, p)
    w = np.einsum("nji,nj->ni", jinv, tau)  # w_e = J^-T tau
    elastic = np.einsum("nji,nj,njk->nik", jinv, sigma, jinv)
    m = joint_hessian_terms(dj, w)
    geometric = np.einsum("nji,njl,nlk->nik", jinv, m, jinv)
    return p, jac, w, elastic, geometric


def cartesian_stiffness(
    q: ArrayLike,
    joint_stiffness: ArrayLike,
    joint_torque: ArrayLike,
    geometry: SoftDeltaGeometry | None = None,
) -> CartesianStiffness:
    """K_C [N/m] at joint angles ``q`` [rad] (001 eq. 4) for joint stiffnesses sigma [N m/rad]
    (001 eq. 3) and spring torques on the links ``joint_torque`` [N m] (e.g. from
    :func:`loaded_joint_torque`).

    Raises:
        ValueError: wrong shapes, non-finite values or sigma <= 0.
        UnreachablePose, SingularPose: from the kinematics.
    """
    g = _DEFAULT_GEOMETRY if geometry is None else geometry
    qa = _as_vec(q, "q", "rad")
    sigma = _as_vec(joint_stiffness, "joint_stiffness", "N m/rad")
    tau = _as_vec(joint_torque, "joint_torque", "N m")
    if qa.ndim != 1 or sigma.ndim != 1 or tau.ndim != 1:
        raise ValueError("cartesian_stiffness takes one configuration; use stiffness_map().")
    _check_stiffness(sigma)
    p, jac, w, el, ge = _stiffness_batch(qa[None], sigma[None], tau[None], g)
    k = el[0] + ge[0]
    sym = 0.5 * (k + k.T)
    return CartesianStiffness(
        K=readonly(k),
        elastic=readonly(el[0]),
        geometric=readonly(ge[0]),
        symmetric=readonly(sym),
        eigenvalues=readonly(np.linalg.eigvalsh(sym)),
        jacobian=readonly(jac[0]),
        position=readonly(p[0]),
        wrench=readonly(w[0]),
    )


def loaded_joint_torque(
    q: ArrayLike,
    mass: float = PAYLOAD_MASS,
    geometry: SoftDeltaGeometry | None = None,
) -> NDArray[np.float64]:
    """Spring torques on the links [N m] holding a payload ``mass`` [kg] at the platform:
    tau = -J^T (m g), g = (0, 0, -9.81) m/s^2 (f_ext = m g; 001 eq. 4 statics). Shape of q."""
    g = _DEFAULT_GEOMETRY if geometry is None else geometry
    if not (math.isfinite(mass) and mass >= 0.0):
        raise ValueError(f"mass = {mass!r} kg must be finite and >= 0.")
    qa = _as_vec(q, "q", "rad")
    jac = kin.jacobian(qa, g)
    return -np.einsum("...xi,x->...i", jac, mass * GRAVITY)


# --------------------------------------------------------------------------------------------
# Maps over the grid, force estimate (001 §IV-B)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class StiffnessMap:
    """K_C at N platform positions (001 eq. 4), frame B.

    Attributes:
        positions: [m] (N, 3) p_BoPo_B. joint_angles: [rad] (N, 3).
        joint_torque: [N m] (N, 3). K, elastic, geometric: [N/m] (N, 3, 3).
        eigenvalues: [N/m] (N, 3) of the symmetric parts, ascending.
    """

    positions: NDArray[np.float64]
    joint_angles: NDArray[np.float64]
    joint_torque: NDArray[np.float64]
    K: NDArray[np.float64]
    elastic: NDArray[np.float64]
    geometric: NDArray[np.float64]
    eigenvalues: NDArray[np.float64]


def grid_displacements(spacing: float = 0.01, n: int = 9) -> NDArray[np.float64]:
    """(n*n, 3) [m] XY offsets of the n x n grid of pitch ``spacing`` centred on the grasp pose
    (001 §IV-A.1: 9 x 9, 10 mm, max |dx| ~ 57 mm); x varies fastest, z = 0."""
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"n = {n!r} must be a positive int (grid points per side).")
    if not (math.isfinite(spacing) and spacing > 0.0):
        raise ValueError(f"spacing = {spacing!r} m must be finite and > 0 (001: 0.01 m).")
    t = (np.arange(n) - (n - 1) / 2) * spacing
    xx, yy = np.meshgrid(t, t)
    return np.stack([xx.ravel(), yy.ravel(), np.zeros(n * n)], axis=1)


def stiffness_map(
    positions: ArrayLike | None = None,
    joint_stiffness: ArrayLike = (10.0, 10.0, 10.0),
    joint_torque: ArrayLike | None = None,
    *,
    joint_angles: ArrayLike | None = None,
    mass: float = PAYLOAD_MASS,
    geometry: SoftDeltaGeometry | None = None,
) -> StiffnessMap:
    """K_C [N/m] at many platform positions [m] (or joint angles [rad]), batched (001 eq. 4).

    Default: the 9 x 9 grid around the grasp pose q_i = GRASP_Q (001 §IV-B). ``joint_stiffness``
    [N m/rad] and ``joint_torque`` [N m] are (3,) or (N, 3); without ``joint_torque`` the loaded
    equilibrium of ``mass`` [kg] is used at every point (:func:`loaded_joint_torque`).
    """
    g = _DEFAULT_GEOMETRY if geometry is None else geometry
    if positions is not None and joint_angles is not None:
        raise ValueError("give positions [m] or joint_angles [rad], not both.")
    if joint_angles is not None:
        q = np.atleast_2d(_as_vec(joint_angles, "joint_angles", "rad"))
        p = None
    else:
        if positions is None:
            p0 = kin.forward(np.full(3, GRASP_Q), g)
            positions = p0 + grid_displacements()
        p = np.atleast_2d(_as_vec(positions, "positions", "m"))
        q = kin.inverse(p, g)
    n = q.shape[0]
    sigma = np.broadcast_to(_as_vec(joint_stiffness, "joint_stiffness", "N m/rad", n), (n, 3))
    _check_stiffness(sigma)
    if joint_torque is None:
        if not (math.isfinite(mass) and mass >= 0.0):
            raise ValueError(f"mass = {mass!r} kg must be finite and >= 0.")
        p_fk, jac = kin.forward_and_jacobian(q, g)
        tau = -np.einsum("nxi,x->ni", jac, mass * GRAVITY)
        p = p_fk if p is None else p
    else:
        tau = np.broadcast_to(_as_vec(joint_torque, "joint_torque", "N m", n), (n, 3))
    p_out, _, _, el, ge = _stiffness_batch(q, sigma, tau, g, p)
    k = el + ge
    eig = np.linalg.eigvalsh(0.5 * (k + np.swapaxes(k, 1, 2)))
    return StiffnessMap(
        positions=readonly(p_out),
        joint_angles=readonly(q),
        joint_torque=readonly(tau),
        K=readonly(k),
        elastic=readonly(el),
        geometric=readonly(ge),
        eigenvalues=readonly(eig),
    )


def force_estimate(stiffness: ArrayLike, displacement: ArrayLike) -> NDArray[np.float64]:
    """f~ = K_C dx [N] (001 eq. 7): extra external force on the platform holding it displaced by
    ``displacement`` [m] ((3,) or (N, 3)); the platform pushes the object with -f~.
    ``stiffness`` [N/m] is (3, 3) or (N, 3, 3)."""
    k = np.asarray(stiffness, dtype=float)
    dx = np.asarray(displacement, dtype=float)
    if k.shape[-2:] != (3, 3) or k.ndim not in (2, 3):
        raise ValueError(f"stiffness must have shape (3, 3) or (N, 3, 3) [N/m], got {k.shape}.")
    if dx.ndim not in (1, 2) or dx.shape[-1] != 3:
        raise ValueError(f"displacement must have shape (3,) or (N, 3) [m], got {dx.shape}.")
    return np.einsum("...ij,...j->...i", k, dx)


def force_metric(estimated: ArrayLike, measured: ArrayLike) -> NDArray[np.float64]:
    """P_n = ||(f~_x - f_x, f~_y - f_y)|| [N] per grid node (001 eq. 10); inputs (N, 3) [N]
    (estimate of eq. 7, averaged peak measurement of eq. 9); z is ignored as in 001 §IV-B."""
    est, mea = np.asarray(estimated, dtype=float), np.asarray(measured, dtype=float)
    if est.shape != mea.shape or est.ndim not in (1, 2) or est.shape[-1] not in (2, 3):
        raise ValueError(
            f"estimated {est.shape} and measured {mea.shape} forces must have the same shape "
            "(N, 3) or (N, 2) [N]."
        )
    return np.hypot(est[..., 0] - mea[..., 0], est[..., 1] - mea[..., 1])


# --------------------------------------------------------------------------------------------
# Loaded VSA: preset <-> stiffness (001 eq. 1)
# --------------------------------------------------------------------------------------------


def _loaded_state(
    preset: NDArray, tau: NDArray, vp: QbMoveParams
) -> tuple[NDArray, NDArray, NDArray]:
    """(sigma [N m/rad], motor-1 torque, motor-2 torque [N m]) of a VSA with motor angles
    q_eq +- preset whose springs give ``tau`` on the link (link deflection d = q - q_eq solved
    by bisection; spring torque decreases in d)."""
    amin = min(vp.a1, vp.a2)
    half = preset + np.arcsinh(np.abs(tau) / (vp.k1 + vp.k2)) / amin + 1e-9
    lo, hi = -half, half
    for _ in range(_BISECTION_STEPS):
        mid = 0.5 * (lo + hi)
        t = -(vp.k1 * np.sinh(vp.a1 * (mid - preset)) + vp.k2 * np.sinh(vp.a2 * (mid + preset)))
        above = t > tau  # torque still too large: deflect further
        lo, hi = np.where(above, mid, lo), np.where(above, hi, mid)
    d = 0.5 * (lo + hi)
    x1, x2 = vp.a1 * (d - preset), vp.a2 * (d + preset)
    sigma = vp.a1 * vp.k1 * np.cosh(x1) + vp.a2 * vp.k2 * np.cosh(x2)
    return sigma, vp.k1 * np.sinh(x1), vp.k2 * np.sinh(x2)


def loaded_vsa_stiffness(
    preset: ArrayLike, joint_torque: ArrayLike, params: QbMoveParams | None = None
) -> NDArray[np.float64]:
    """sigma [N m/rad] (001 eq. 1) of each VSA at preset [rad] while its springs hold
    ``joint_torque`` [N m]; increasing in the preset."""
    vp = QbMoveParams() if params is None else params
    pre = np.asarray(preset, dtype=float)
    if np.any(~np.isfinite(pre) | (pre < 0.0)):
        raise ValueError(f"preset = {pre.tolist()} rad must be finite and >= 0.")
    return _loaded_state(pre, np.asarray(joint_torque, dtype=float), vp)[0]


def _max_loaded_preset(tau: NDArray, vp: QbMoveParams) -> NDArray:
    """[rad] largest preset <= max_preset with both motor torques <= motor_torque_limit."""
    top = np.full_like(tau, vp.max_preset)

    def ok(pre: NDArray) -> NDArray:
        _, m1, m2 = _loaded_state(pre, tau, vp)
        return np.maximum(np.abs(m1), np.abs(m2)) <= vp.motor_torque_limit

    if not np.all(ok(np.zeros_like(tau))):
        raise ValueError(
            f"joint torques {tau.tolist()} N m exceed what the qbmove motors can hold even at "
            f"the soft preset (motor_torque_limit {vp.motor_torque_limit:g} N m): lighten the "
            "payload or move the pose."
        )
    lo, hi = np.zeros_like(tau), top.copy()
    good_top = ok(top)
    for _ in range(_BISECTION_STEPS):
        mid = 0.5 * (lo + hi)
        fine = ok(mid)
        lo, hi = np.where(fine, mid, lo), np.where(fine, hi, mid)
    return np.where(good_top, top, lo)


def preset_for_loaded_stiffness(
    sigma: ArrayLike, joint_torque: ArrayLike, params: QbMoveParams | None = None
) -> NDArray[np.float64]:
    """[rad] preset giving stiffness ``sigma`` [N m/rad] under ``joint_torque`` [N m]: inverse of
    the monotone :func:`loaded_vsa_stiffness` (bisection). Raises ValueError out of range."""
    vp = QbMoveParams() if params is None else params
    s = np.asarray(sigma, dtype=float)
    tau = np.broadcast_to(np.asarray(joint_torque, dtype=float), s.shape)
    p_hi = _max_loaded_preset(tau, vp)
    s_lo = _loaded_state(np.zeros_like(s), tau, vp)[0]
    s_hi = _loaded_state(p_hi, tau, vp)[0]
    slack = 1e-9 * s_hi
    if np.any(~np.isfinite(s) | (s < s_lo - slack) | (s > s_hi + slack)):
        raise ValueError(
            f"sigma = {s.tolist()} N m/rad is outside the loaded range [{s_lo.tolist()}, "
            f"{s_hi.tolist()}] N m/rad (001 eq. 1 with tau = {tau.tolist()} N m, preset and motor "
            "torque limits of QbMoveParams)."
        )
    lo, hi = np.zeros_like(s), p_hi.copy()
    for _ in range(_BISECTION_STEPS):
        mid = 0.5 * (lo + hi)
        below = _loaded_state(mid, tau, vp)[0] < s
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    return 0.5 * (lo + hi)


# --------------------------------------------------------------------------------------------
# Inverse design (MathematicalProgram)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PresetDesign:
    """VSA presets realising a Cartesian stiffness at a pose (001 eqs. 1-4).

    Attributes:
        presets: [rad] (3,) p_i = (theta1 - theta2)/2 per VSA.
        motor_angles: [rad] (3, 2) (theta1, theta2) per VSA, with the equilibrium q_eq chosen so
            that the springs hold the payload at the IK joint angles.
        joint_stiffness: [N m/rad] (3,) sigma_i. joint_angles: [rad] (3,) IK of the pose.
        joint_torque: [N m] (3,) loaded spring torques. stiffness: the achieved K_C.
        residual: [N/m] ||K_C - K_des||_F (0 for the bounds form). relative_residual: [-].
        solver: name of the solver. solution_result: its SolutionResult.
    """

    presets: NDArray[np.float64]
    motor_angles: NDArray[np.float64]
    joint_stiffness: NDArray[np.float64]
    joint_angles: NDArray[np.float64]
    joint_torque: NDArray[np.float64]
    stiffness: CartesianStiffness
    residual: float
    relative_residual: float
    solver: str
    solution_result: object


def design_presets(
    position: ArrayLike,
    desired_stiffness: ArrayLike | None = None,
    *,
    eigenvalue_bounds: tuple[float, float] | None = None,
    params: QbMoveParams | None = None,
    mass: float = PAYLOAD_MASS,
    geometry: SoftDeltaGeometry | None = None,
    max_relative_error: float | None = 0.05,
    solver: object | None = None,
) -> PresetDesign:
    """Presets of the three VSAs that best achieve a Cartesian stiffness at ``position`` [m].

    With ``desired_stiffness`` K_des [N/m] (3, 3): minimise ||K_C(sigma) - K_des||_F^2, a convex
    QP since K_C is affine in sigma (001 eq. 4). With ``eigenvalue_bounds`` (lo, hi) [N/m]:
    lo I <= K_C(sigma) <= hi I as LMIs (both forms may be combined); alone it minimises
    sum(sigma), the softest admissible robot. sigma_i lies between the soft preset and the
    largest preset allowed by ``max_preset`` and the motor torque limit under the payload
    ``mass`` [kg]; presets then follow by the monotone loaded map.

    Raises:
        ValueError: bad input; target unreachable (residual above ``max_relative_error`` or
            bounds beyond the attainable eigenvalues), with the shortfall in N/m.
        SolverFailure: the program did not solve.
    """
    from pydrake.solvers import MakeSolver, MathematicalProgram, SolverId

    g = _DEFAULT_GEOMETRY if geometry is None else geometry
    vp = QbMoveParams() if params is None else params
    p = _as_vec(position, "position", "m")
    if p.ndim != 1:
        raise ValueError(f"position must have shape (3,) [m], got {p.shape}.")
    if desired_stiffness is None and eigenvalue_bounds is None:
        raise ValueError("give desired_stiffness (3, 3) [N/m] and/or eigenvalue_bounds [N/m].")
    k_des = None
    if desired_stiffness is not None:
        k_des = np.asarray(desired_stiffness, dtype=float)
        if k_des.shape != (3, 3) or not np.all(np.isfinite(k_des)):
            raise ValueError(
                f"desired_stiffness must be a finite (3, 3) matrix [N/m], got {k_des.shape}."
            )
        k_des = 0.5 * (k_des + k_des.T)  # K_C is symmetric (module docstring)
    if eigenvalue_bounds is not None:
        lo_e, hi_e = (float(x) for x in eigenvalue_bounds)
        if not (0.0 <= lo_e <= hi_e and math.isfinite(hi_e)):
            raise ValueError(
                f"eigenvalue_bounds = {eigenvalue_bounds!r} N/m must satisfy 0 <= lo <= hi < inf."
            )
    q = kin.inverse(p, g)
    tau = loaded_joint_torque(q, mass, g)
    _, _, jinv, dj = _kernel(q[None], g)
    jinv = jinv[0]
    w = jinv.T @ tau
    k_geo = jinv.T @ joint_hessian_terms(dj, w[None])[0] @ jinv
    k_geo = 0.5 * (k_geo + k_geo.T)
    basis = [np.outer(jinv[i], jinv[i]) for i in range(3)]  # d K_C / d sigma_i
    p_hi = _max_loaded_preset(tau, vp)
    s_lo = _loaded_state(np.zeros(3), tau, vp)[0]
    s_hi = _loaded_state(p_hi, tau, vp)[0]

    def k_of(sigma: NDArray) -> NDArray:
        return k_geo + sum(s * b for s, b in zip(sigma, basis, strict=True))

    if eigenvalue_bounds is not None:  # K_C is Loewner-increasing in sigma: necessary checks
        top = np.linalg.eigvalsh(k_of(s_hi))[0]
        bottom = np.linalg.eigvalsh(k_of(s_lo))[-1]
        if lo_e > top:
            raise ValueError(
                f"eigenvalue lower bound {lo_e:g} N/m is unreachable at p = {p.tolist()} m: the "
                f"stiffest presets give lambda_min = {top:.6g} N/m, {lo_e - top:.4g} N/m short."
            )
        if hi_e < bottom:
            raise ValueError(
                f"eigenvalue upper bound {hi_e:g} N/m is unreachable at p = {p.tolist()} m: the "
                f"softest presets give lambda_max = {bottom:.6g} N/m, {bottom - hi_e:.4g} N/m "
                "too stiff."
            )

    prog = MathematicalProgram()
    sigma = prog.NewContinuousVariables(3, "sigma")
    prog.AddBoundingBoxConstraint(s_lo, s_hi, sigma)
    scale = 1.0
    if k_des is not None:
        scale = max(float(np.linalg.norm(k_des)), 1e-9)
        # minimise ||sum_i sigma_i B_i + K_G - K_des||_F^2 / scale^2: Q = 2 <B_i, B_j> / scale^2
        gram = np.array([[np.sum(bi * bj) for bj in basis] for bi in basis])
        lin = np.array([np.sum(bi * (k_geo - k_des)) for bi in basis])
        prog.AddQuadraticCost(2.0 * gram / scale**2, 2.0 * lin / scale**2, sigma, is_convex=True)
    else:
        prog.AddLinearCost(np.ones(3) / max(float(np.sum(s_hi)), 1e-9), 0.0, sigma)
    if eigenvalue_bounds is not None:
        eye = np.eye(3)
        prog.AddLinearMatrixInequalityConstraint([k_geo - lo_e * eye, *basis], sigma)
        prog.AddLinearMatrixInequalityConstraint([hi_e * eye - k_geo, *[-b for b in basis]], sigma)
    if solver is None:
        from pydrake.solvers import ChooseBestSolver

        chosen = MakeSolver(ChooseBestSolver(prog))
    elif isinstance(solver, SolverId):
        chosen = MakeSolver(solver)
    else:
        chosen = solver
    result = chosen.Solve(prog)
    if not result.is_success():
        if eigenvalue_bounds is not None and "Infeasible" in str(result.get_solution_result()):
            raise ValueError(
                f"eigenvalue_bounds {eigenvalue_bounds!r} N/m are unreachable at p = "
                f"{p.tolist()} m within the preset/torque limits (infeasible LMIs)."
            )
        raise SolverFailure(
            f"design_presets at p = {p.tolist()} m did not solve",
            solution_result=result.get_solution_result(),
        )
    s_opt = np.clip(result.GetSolution(sigma), s_lo, s_hi)
    if k_des is not None and eigenvalue_bounds is None:
        s_opt = _polish(s_opt, gram, lin, s_lo, s_hi)
    k_fit = k_of(s_opt)
    residual = 0.0 if k_des is None else float(np.linalg.norm(k_fit - k_des))
    rel = residual / scale
    if k_des is not None and max_relative_error is not None and rel > max_relative_error:
        raise ValueError(
            f"desired_stiffness is unreachable at p = {p.tolist()} m: the best presets leave "
            f"||K_C - K_des||_F = {residual:.4g} N/m ({100 * rel:.3g}% of ||K_des||, allowed "
            f"{100 * max_relative_error:.3g}%); attainable sigma in [{s_lo.round(4).tolist()}, "
            f"{s_hi.round(4).tolist()}] N m/rad, best sigma = {s_opt.round(4).tolist()}."
        )
    presets = preset_for_loaded_stiffness(s_opt, tau, vp)
    # equilibrium: springs give tau at the IK angles q: q_eq = q - d (d from the loaded state)
    d = _deflection(presets, tau, vp)
    q_eq = q - d
    motors = np.stack([q_eq + presets, q_eq - presets], axis=1)
    return PresetDesign(
        presets=readonly(presets),
        motor_angles=readonly(motors),
        joint_stiffness=readonly(s_opt),
        joint_angles=readonly(q),
        joint_torque=readonly(tau),
        stiffness=cartesian_stiffness(q, s_opt, tau, g),
        residual=residual,
        relative_residual=rel,
        solver=chosen.solver_id().name(),
        solution_result=result.get_solution_result(),
    )


def _polish(s: NDArray, gram: NDArray, lin: NDArray, s_lo: NDArray, s_hi: NDArray) -> NDArray:
    """Exact optimum of the box-constrained QP on the active set of the solver's answer
    (interior-point solutions are accurate to ~1e-4 only); kept if it stays feasible and
    does not raise the cost."""
    span = s_hi - s_lo
    free = (s - s_lo > 1e-6 * span) & (s_hi - s > 1e-6 * span)
    if not np.any(free):
        return s
    x = s.copy()
    fixed = ~free
    rhs = -lin[free] - gram[np.ix_(free, fixed)] @ x[fixed]
    x[free] = np.linalg.solve(gram[np.ix_(free, free)], rhs)

    def cost(v: NDArray) -> float:
        return float(0.5 * v @ gram @ v + lin @ v)

    ok = np.all(x >= s_lo) and np.all(x <= s_hi) and cost(x) <= cost(s) + 1e-12 * abs(cost(s))
    return x if ok else s


def _deflection(preset: NDArray, tau: NDArray, vp: QbMoveParams) -> NDArray:
    """[rad] link deflection q - q_eq at which the springs give ``tau`` (from the motor
    torques of :func:`_loaded_state`: q - theta1 = asinh(m1/k1)/a1)."""
    _, m1, _ = _loaded_state(preset, tau, vp)
    return np.arcsinh(m1 / vp.k1) / vp.a1 + preset
