"""SoftDelta joint references: the minimum-jerk stroke of 001 §IV-A, closed form and QP.

Thin script: the trajectories are ``workbench.physics.min_jerk``, the study
``workbench.devices.softdelta.min_jerk_study``, the figure ``...softdelta.figures``.
"""

from __future__ import annotations

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.softdelta.figures import plot_min_jerk_profiles
from workbench.devices.softdelta.min_jerk_study import (
    LIMITED_DURATION,
    min_jerk_study,
    profile_table,
)
from workbench.devices.softdelta.params.qbmove import QbMoveParams

NAME = "softdelta-min-jerk"
TITLE = "SoftDelta: minimum-jerk joint references, closed form and constrained QP"
REPRODUCES = "001 §IV-A: minimum jerk 0.7854 -> -0.2443 rad in 1.5 s and back"
DESCRIPTION = (
    "Quintic stroke, the QP without limits (= quintic), with a speed limit and a via-point."
)
ORDER = 43


def run(run: Run) -> None:
    samples = 150 if run.quick else 400
    study = min_jerk_study(samples)
    q0, q1, T, v_lim = study.q0, study.q1, study.duration, study.v_limit
    stroke, unconstrained, limited = study.stroke, study.unconstrained, study.limited
    vsa = QbMoveParams()
    run.record_params(
        "min_jerk",
        {"q0_rad": q0, "q1_rad": q1, "duration_s": T, "samples": samples, "v_max_rad_s": v_lim},
    )

    q_cf = stroke.trajectory.vector_values([0.0, T])[0]
    deviation = study.qp_deviation()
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
        measured=study.end_rest_residual(),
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

    run.table(profile_table(study), "min_jerk_profiles", "Joint references (one joint).")
    run.figure(
        plot_min_jerk_profiles(study),
        "min_jerk_profiles",
        "Minimum-jerk references: the paper's cycle; stroke position, velocity and acceleration "
        "for the quintic, the QP without limits (on top of it), with a speed limit and with a "
        "via-point.",
    )


if __name__ == "__main__":
    raise SystemExit(main(NAME))
