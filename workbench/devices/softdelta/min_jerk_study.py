"""The SoftDelta's minimum-jerk joint references of 001 §IV-A, closed form against the QP.

One joint's stroke 0.7854 -> -0.2443 rad in 1.5 s (001 §IV-A): the quintic of
:func:`workbench.physics.min_jerk.min_jerk_quintic`, the same stroke as the QP of
:func:`~workbench.physics.min_jerk.min_jerk_qp` without limits (equal to the quintic to
O(dt^2)), with a speed limit (SPEED_LIMIT_FRACTION of the quintic's peak: it needs more time,
LIMITED_DURATION), and through a via-point above the straight stroke at mid-time. Angles in rad,
times in s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from pydrake.trajectories import PiecewisePolynomial

from workbench.physics.min_jerk import (
    SOFTDELTA_DURATION,
    SOFTDELTA_GRASP,
    SOFTDELTA_LIFTED,
    ConstrainedTrajectory,
    MinJerkTrajectory,
    min_jerk_qp,
    min_jerk_quintic,
    softdelta_cycle,
)

__all__ = [
    "LIMITED_DURATION",
    "SPEED_LIMIT_FRACTION",
    "VIA_POINT_RISE",
    "MinJerkStudy",
    "min_jerk_study",
    "profile_table",
]

#: [-] speed limit for the constrained example: 80 % of the quintic's 1.288 rad/s peak.
SPEED_LIMIT_FRACTION = 0.8
#: [s] duration of the speed-limited stroke: at 0.8 x the quintic's peak a minimum-jerk-like
#: stroke needs more than 1.5 s (rest to rest, the mean speed is bounded too); 1.8 s is feasible.
LIMITED_DURATION = 1.8
#: [rad] the via-point's height above the straight stroke at mid-time.
VIA_POINT_RISE = 0.15


@dataclass(frozen=True)
class MinJerkStudy:
    """The references of one study (one joint).

    Attributes:
        q0, q1: [rad] start and end of the stroke. duration: [s].
        samples: QP intervals.
        stroke: the closed-form quintic. cycle: the 001 §IV-A cycle (down, back), 1 row.
        unconstrained, limited, via: the QP without limits, with |v| <= v_limit over
            LIMITED_DURATION, and through (duration / 2, via_q).
        v_limit: [rad/s]. via_q: [rad].
    """

    q0: float
    q1: float
    duration: float
    samples: int
    stroke: MinJerkTrajectory
    cycle: PiecewisePolynomial
    unconstrained: ConstrainedTrajectory
    limited: ConstrainedTrajectory
    via: ConstrainedTrajectory
    v_limit: float
    via_q: float

    def curves(self) -> tuple[tuple[str, PiecewisePolynomial, float], ...]:
        """(table label, trajectory, end time [s]) of the four strokes."""
        return (
            ("quintic", self.stroke.trajectory, self.duration),
            ("qp_unconstrained", self.unconstrained.trajectory, self.duration),
            ("qp_speed_limited", self.limited.trajectory, LIMITED_DURATION),
            ("qp_via_point", self.via.trajectory, self.duration),
        )

    def qp_deviation(self, points: int = 601) -> float:
        """[rad] max |q_quintic - q_QP| of the QP without limits over the stroke."""
        t = np.linspace(0.0, self.duration, points)
        q_cf = self.stroke.trajectory.vector_values(t)[0]
        q_qp = self.unconstrained.trajectory.vector_values(t)[0]
        return float(np.abs(q_cf - q_qp).max())

    def end_rest_residual(self) -> float:
        """max |v| + max |a| of the quintic at t = 0 and t = duration [rad/s, rad/s^2]."""
        vel = self.stroke.trajectory.derivative(1)
        acc = self.stroke.trajectory.derivative(2)
        ends = (0.0, self.duration)
        return float(
            max(abs(vel.value(x)[0, 0]) for x in ends) + max(abs(acc.value(x)[0, 0]) for x in ends)
        )


def min_jerk_study(samples: int) -> MinJerkStudy:
    """The quintic stroke of 001 §IV-A and the three QPs on ``samples`` intervals."""
    q0, q1, T = SOFTDELTA_LIFTED, SOFTDELTA_GRASP, SOFTDELTA_DURATION
    stroke = min_jerk_quintic([q0], [q1], T)
    v_lim = SPEED_LIMIT_FRACTION * float(stroke.peak_velocity[0])
    via_q = 0.5 * (q0 + q1) + VIA_POINT_RISE
    return MinJerkStudy(
        q0=q0,
        q1=q1,
        duration=T,
        samples=samples,
        stroke=stroke,
        cycle=softdelta_cycle(dwell=0.0, joints=1),
        unconstrained=min_jerk_qp([q0, q1], [0.0, T], samples=samples),
        limited=min_jerk_qp([q0, q1], [0.0, LIMITED_DURATION], v_max=v_lim, samples=samples),
        via=min_jerk_qp([q0, via_q, q1], [0.0, 0.5 * T, T], samples=samples),
        v_limit=v_lim,
        via_q=via_q,
    )


def profile_table(study: MinJerkStudy, points: int = 151) -> pd.DataFrame:
    """q [rad], v [rad/s], a [rad/s^2] of the four strokes at ``points`` times each."""
    rows = []
    for label, traj, end in study.curves():
        for x in np.linspace(0.0, end, points):
            rows.append(
                {
                    "trajectory": label,
                    "t_s": x,
                    "q_rad": traj.value(x)[0, 0],
                    "v_rad_s": traj.derivative(1).value(x)[0, 0],
                    "a_rad_s2": traj.derivative(2).value(x)[0, 0],
                }
            )
    return pd.DataFrame(rows)
