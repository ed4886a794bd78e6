"""A compliant hold of a free body at a pose until a release time (an operator handing it over).

Before ``release_time`` the body feels a spatial spring-damper to its target pose X_WT plus a
feedforward force carrying its weight (the operator holds it still); after, nothing. The target
can travel in: from X_WA (approach) at ``approach[0]`` to X_WT at ``approach[1]`` (translation
by a smoothstep, orientation of X_WT), bringing the object into the hand:

    f_W = -k (p_WB - p_WT) - d v_WB + m g_up,    tau_W = -k_r theta u - d_r w_WB,

with theta u the rotation vector of R_WB R_WT^T (applied at the body origin, world frame).
Explicit: keep sqrt(k / m) h and sqrt(k_r / I) h well below 1 at the diagram step h.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce, SpatialVelocity
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import Context, LeafSystem

__all__ = ["HandoverSpring"]


class HandoverSpring(LeafSystem):
    """Holds body ``body_index`` at X_WT until ``release_time`` [s].

    .. pydrake_system::
        name: HandoverSpring
        input_ports:
        - body_poses
        - body_spatial_velocities
        output_ports:
        - spatial_force

    Inputs: the plant's ``body_poses`` and ``body_spatial_velocities`` output ports. Output: a
    list with one ExternallyAppliedSpatialForce (connect to the plant's applied spatial force
    input).

    Args:
        body_index: the held body. X_WT: its target pose. mass: [kg] its mass (weight carried).
        gravity: [m/s^2] the world's gravity vector.
        stiffness, damping: [N/m], [N s/m] translational spring and damper.
        rotational_stiffness, rotational_damping: [N m/rad], [N m s/rad].
        release_time: [s] from this time on the output is empty.
        approach: optional (X_WA, t0 [s], t1 [s]): the target starts at X_WA's position and
            reaches X_WT's between t0 < t1 <= release_time.
    """

    def __init__(
        self,
        body_index: BodyIndex,
        X_WT: RigidTransform,
        mass: float,
        gravity: np.ndarray,
        stiffness: float,
        damping: float,
        rotational_stiffness: float,
        rotational_damping: float,
        release_time: float,
        approach: tuple[RigidTransform, float, float] | None = None,
    ) -> None:
        super().__init__()
        for name, value in (
            ("mass", mass),
            ("stiffness", stiffness),
            ("damping", damping),
            ("rotational_stiffness", rotational_stiffness),
            ("rotational_damping", rotational_damping),
        ):
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} = {value!r} must be finite and >= 0.")
        if not (math.isfinite(release_time) and release_time >= 0):
            raise ValueError(f"release_time = {release_time!r} s must be finite and >= 0.")
        if approach is not None:
            _, t0, t1 = approach
            if not (0.0 <= t0 < t1 <= release_time):
                raise ValueError(
                    f"approach times ({t0!r}, {t1!r}) s must satisfy 0 <= t0 < t1 <= "
                    f"release_time = {release_time!r} s."
                )
        self._approach = approach
        self._body = body_index
        self._X_WT = X_WT
        self._weight = -float(mass) * np.asarray(gravity, dtype=float)
        self._k, self._d = float(stiffness), float(damping)
        self._kr, self._dr = float(rotational_stiffness), float(rotational_damping)
        self._release = float(release_time)
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()])
        )
        self._velocities = self.DeclareAbstractInputPort(
            "body_spatial_velocities", AbstractValue.Make([SpatialVelocity()])
        )
        self.DeclareAbstractOutputPort(
            "spatial_force",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc,
        )

    @property
    def release_time(self) -> float:
        """[s] when the hold ends."""
        return self._release

    def target_position(self, time: float) -> np.ndarray:
        """[m] p_WT at ``time`` [s] (the approach, then the hand-over pose)."""
        p_T = self._X_WT.translation()
        if self._approach is None:
            return p_T
        X_WA, t0, t1 = self._approach
        u = min(max((time - t0) / (t1 - t0), 0.0), 1.0)
        s = u * u * (3.0 - 2.0 * u)  # smoothstep: starts and ends at rest
        return (1.0 - s) * X_WA.translation() + s * p_T

    def _calc(self, context: Context, output: AbstractValue) -> None:
        if context.get_time() >= self._release:
            output.set_value([])
            return
        X_WB = self._poses.Eval(context)[int(self._body)]
        V_WB = self._velocities.Eval(context)[int(self._body)]
        dp = X_WB.translation() - self.target_position(context.get_time())
        f = -self._k * dp - self._d * V_WB.translational() + self._weight
        R_err = X_WB.rotation().multiply(self._X_WT.rotation().inverse())
        aa = R_err.ToAngleAxis()
        tau = -self._kr * aa.angle() * aa.axis() - self._dr * V_WB.rotational()
        force = ExternallyAppliedSpatialForce()
        force.body_index = self._body
        force.p_BoBq_B = np.zeros(3)
        force.F_Bq_W = SpatialForce(tau=tau, f=f)
        output.set_value([force])
