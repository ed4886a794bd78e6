"""SoftDelta joint references: the minimum-jerk stroke of 001 §IV-A, closed form and QP.

Thin script: the trajectories are ``workbench.physics.min_jerk``.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.softdelta.params.qbmove import QbMoveParams
from workbench.physics.min_jerk import (
    SOFTDELTA_DURATION,
    SOFTDELTA_GRASP,
    SOFTDELTA_LIFTED,
    min_jerk_qp,
    min_jerk_quintic,
    softdelta_cycle,
)

NAME = "softdelta-min-jerk"
TITLE = "SoftDelta: minimum-jerk joint references, closed form and constrained QP"
REPRODUCES = "001 §IV-A: minimum jerk 0.7854 -> -0.2443 rad in 1.5 s and back"
DESCRIPTION = (
    "Quintic stroke, the QP without limits (= quintic), with a speed limit and a via-point."
)
ORDER = 43

#: [rad/s] speed limit for the constrained example: 80 % of the quintic's 1.288 rad/s peak.
SPEED_LIMIT_FRACTION = 0.8
#: [s] duration of the speed-limited stroke: at 0.8 x the quintic's peak a minimum-jerk-like
#: stroke needs more than 1.5 s (rest to rest, the mean speed is bounded too); 1.8 s is feasible.
LIMITED_DURATION = 1.8


def run(run: Run) -> None:
    samples = 150 if run.quick else 400
    q0, q1, T = SOFTDELTA_LIFTED, SOFTDELTA_GRASP, SOFTDELTA_DURATION
    stroke = min_jerk_quintic([q0], [q1], T)
    cycle = softdelta_cycle(dwell=0.0, joints=1)
    unconstrained = min_jerk_qp([q0, q1], [0.0, T], samples=samples)
    v_lim = SPEED_LIMIT_FRACTION * float(stroke.peak_velocity[0])
    limited = min_jerk_qp([q0, q1], [0.0, LIMITED_DURATION], v_max=v_lim, samples=samples)
    via_q = 0.5 * (q0 + q1) + 0.15  # [rad] a via-point above the straight stroke at mid-time
    via = min_jerk_qp([q0, via_q, q1], [0.0, 0.5 * T, T], samples=samples)
    vsa = QbMoveParams()
    run.record_params(
        "min_jerk",
        {"q0_rad": q0, "q1_rad": q1, "duration_s": T, "samples": samples, "v_max_rad_s": v_lim},
    )

    t = np.linspace(0.0, T, 601)
    q_cf = stroke.trajectory.vector_values(t)[0]
    q_qp = unconstrained.trajectory.vector_values(t)[0]
    deviation = float(np.abs(q_cf - q_qp).max())
    vel = stroke.trajectory.derivative(1)
    acc = stroke.trajectory.derivative(2)
    run.compare(
        quantity="stroke start q(0)",
        measured=float(q_cf[0]),
        paper=q0,
        unit="rad",
        tolerance=1e-9,
        source="001 §IV-A",
    )
    run.compare(
        quantity="stroke end q(1.5 s)",
        measured=float(q_cf[-1]),
        paper=q1,
        unit="rad",
        tolerance=1e-9,
        source="001 §IV-A",
    )
    run.compare(
        quantity="rest at both ends: max |v|, |a| at t = 0 and 1.5 s",
        measured=float(
            max(abs(vel.value(x)[0, 0]) for x in (0.0, T))
            + max(abs(acc.value(x)[0, 0]) for x in (0.0, T))
        ),
        paper=0.0,
        unit="rad/s, rad/s^2",
        tolerance=1e-9,
        source="001 §IV-A (minimum jerk, rest to rest)",
    )
    run.compare(
        quantity="quintic peak speed vs the qbmove nominal speed",
        measured=float(stroke.peak_velocity[0]),
        paper=vsa.motor_speed_limit,
        unit="rad/s",
        kind="at_most",
        source="001 Fig. 4d (5.5 rad/s nominal)",
        note="The paper's stroke must be feasible for the actuator.",
    )
    run.metric("QP without limits vs closed form: max |dq| [rad]", deviation)
    run.metric("QP without limits: jerk cost [rad^2/s^5]", float(unconstrained.cost[0]))
    run.metric("speed-limited QP: max knot speed [rad/s]", float(limited.max_velocity[0]))
    run.metric("speed-limited QP: solve time [s]", float(limited.solve_time))
    run.note(
        f"The QP with no active limit reproduces the quintic to {deviation:.2e} rad "
        f"({samples} intervals). With |v| <= {v_lim:.3f} rad/s the stroke needs more time: it "
        f"is solved in {LIMITED_DURATION} s and peaks at {float(limited.max_velocity[0]):.3f} "
        "rad/s."
    )

    rows = []
    for label, traj, end in (
        ("quintic", stroke.trajectory, T),
        ("qp_unconstrained", unconstrained.trajectory, T),
        ("qp_speed_limited", limited.trajectory, LIMITED_DURATION),
        ("qp_via_point", via.trajectory, T),
    ):
        for x in np.linspace(0.0, end, 151):
            rows.append(
                {
                    "trajectory": label,
                    "t_s": x,
                    "q_rad": traj.value(x)[0, 0],
                    "v_rad_s": traj.derivative(1).value(x)[0, 0],
                    "a_rad_s2": traj.derivative(2).value(x)[0, 0],
                }
            )
    run.table(pd.DataFrame(rows), "min_jerk_profiles", "Joint references (one joint).")

    fig, axes = plt.subplots(1, 4, figsize=(16, 3.8), constrained_layout=True)
    tc = np.linspace(cycle.start_time(), cycle.end_time(), 701)
    axes[0].plot(tc, cycle.vector_values(tc)[0], "k")
    axes[0].set_title("001 §IV-A cycle: down 1.5 s, back 1.5 s", fontsize=9)
    axes[0].set_xlabel("t [s]")
    axes[0].set_ylabel("q [rad]")
    curves = (
        ("quintic", stroke.trajectory, T, "k", "-"),
        ("QP, no limit", unconstrained.trajectory, T, "tab:cyan", "--"),
        (f"QP, |v| <= {v_lim:.2f} rad/s", limited.trajectory, LIMITED_DURATION, "tab:orange", "-"),
        ("QP, via-point", via.trajectory, T, "tab:purple", "-"),
    )
    for ax, order, label in zip(
        axes[1:], (0, 1, 2), ("q [rad]", "v [rad/s]", "a [rad/s^2]"), strict=True
    ):
        for name, traj, end, colour, style in curves:
            x = np.linspace(0.0, end, 401)
            curve = traj if order == 0 else traj.derivative(order)
            ax.plot(x, curve.vector_values(x)[0], style, color=colour, label=name)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(label)
    axes[1].plot([0.5 * T], [via_q], "o", color="tab:purple")
    axes[2].axhline(v_lim, color="tab:orange", ls=":", lw=1)
    axes[2].axhline(-v_lim, color="tab:orange", ls=":", lw=1)
    axes[1].legend(fontsize=7)
    run.figure(
        fig,
        "min_jerk_profiles",
        "Minimum-jerk references: the paper's cycle; stroke position, velocity and acceleration "
        "for the quintic, the QP without limits (on top of it), with a speed limit and with a "
        "via-point.",
    )
    plt.close(fig)


if __name__ == "__main__":
    main(NAME)
