"""SoftDelta joint tracking: ILC convergence (001 §III-C eq. 5) against IK + PID (001 §V).

Thin script: the physics is in ``workbench.devices.softdelta.joint_step_id``,
``workbench.devices.softdelta.ilc`` and ``workbench.devices.softdelta.rigs.tracking``, the
figures in ``workbench.devices.softdelta.figures``.
"""

from __future__ import annotations

import dataclasses
import math

import pandas as pd

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.softdelta.diagram import SoftDeltaConfig
from workbench.devices.softdelta.figures import (
    plot_ilc_convergence,
    plot_step_identification,
    plot_tracking,
)
from workbench.devices.softdelta.joint_step_id import identify_joint_model
from workbench.devices.softdelta.rigs.tracking import (
    PID_KD,
    PID_KI,
    PID_KP,
    run_ilc,
    run_pid,
    tracking_table,
)

NAME = "softdelta-ilc"
TITLE = "SoftDelta joint tracking: ILC convergence vs IK + low-gain PID"
REPRODUCES = "001 §III-C eq. 5 (ILC), §V (PID: RMS more than doubled, 0.0166 N m/rad, 23.58 mm)"
DESCRIPTION = "Step-identify the joints, learn the 3 s min-jerk cycle by ILC, compare with PID."
ORDER = 45

#: ILC learning updates (quick: a first look at the convergence).
ITERATIONS = 10
QUICK_ITERATIONS = 3


def run(run: Run) -> None:
    config = SoftDeltaConfig()
    iterations = QUICK_ITERATIONS if run.quick else ITERATIONS
    model, rec = identify_joint_model(config=config)
    ilc = run_ilc(iterations=iterations, config=config, model=model, progress=run.options.progress)
    pid = run_pid(config=config)
    run.record_params("joint_model", model)
    run.record_params(
        "controllers",
        {
            "lqr_gain": ilc.lqr.gain,
            "lqr_q": ilc.lqr.q_weight,
            "lqr_r": ilc.lqr.r_weight,
            "k_up": ilc.design.k_up,
            "alpha": ilc.design.alpha,
            "q_filter_cutoff_hz": ilc.design.cutoff,
            "rho": ilc.design.rho,
            "pid_kp_ki_kd": (PID_KP, PID_KI, PID_KD),
            "iterations": iterations,
            "time_step": config.time_step,
        },
    )
    ratio = pid.rms / ilc.rms[-1]
    run.compare(
        quantity="tracking RMS, IK + PID over converged ILC",
        measured=ratio,
        paper=2.0,
        unit="",
        kind="at_least",
        role="reproduced",
        source="001 §V (PID RMS 'more than doubled' vs the ILC of §IV-A)",
        note=f"ILC after {iterations} updates; the ILC's iteration 0 (model-inverse u^0) gives "
        f"{pid.rms / ilc.rms[0]:.2f}x.",
    )
    run.compare(
        quantity="PID joint stiffness variation sigma Kp (unloaded sigma)",
        measured=pid.added_stiffness_unloaded,
        paper=0.0166,
        unit="N m/rad",
        kind="reference",
        role="calibrated",
        source="001 §V (theoretical maximum stiffness variation)",
        note=f"Kp = {PID_KP} is derived from this value with the unloaded soft stiffness "
        "a (k1 + k2) = 0.0333 N m/rad. With the loaded stiffness along the trajectory "
        f"the added stiffness is {pid.added_stiffness_max:.2f} N m/rad max, "
        f"{pid.added_stiffness_mean:.2f} mean (sigma rises ~200x under the gravity load).",
    )
    run.compare(
        quantity="PID mean end-effector positioning error",
        measured=1e3 * pid.positioning_error_mean,
        paper=23.58,
        unit="mm",
        kind="reference",
        role="held_out",
        source="001 §V",
        note="The paper's value is averaged over pick-and-place trials with objects on the real "
        "robot; here one 3 s unloaded min-jerk cycle on the model.",
    )
    run.metric("step_id_natural_frequency_rad_s", model.natural_frequency)
    run.metric("step_id_damping_ratio", model.damping_ratio)
    run.metric("step_id_static_gain", model.static_gain)
    run.metric("step_id_offset_rad", model.offset)
    run.metric("ilc_rms_rad", ilc.rms.tolist())
    run.metric("ilc_added_stiffness_max_N_m_per_rad", ilc.added_stiffness_max)
    run.metric("pid_rms_rad", pid.rms)
    run.metric("pid_added_stiffness_loaded_max_N_m_per_rad", pid.added_stiffness_max)
    run.note(
        f"Decoupled joint model from a {rec.du} rad step at q = {model.q_op:.3f} rad: "
        f"wn = {model.natural_frequency:.2f} rad/s, zeta = {model.damping_ratio:.3f}, "
        f"K = {model.static_gain:.3f}, gravity offset {model.offset:.3f} rad. LQR K_fb = "
        f"({ilc.lqr.gain[0]:.4f}, {ilc.lqr.gain[1]:.4f}); K_up = ({ilc.design.k_up[0]:.3f}, "
        f"{ilc.design.k_up[1]:.4f}); Q filter {ilc.design.cutoff:.2f} Hz (rho = "
        f"{ilc.design.rho:.3f})."
    )

    run.figure(
        plot_ilc_convergence(ilc, pid),
        "ilc_convergence",
        "Tracking error per ILC iteration (001 eq. 5) on the 3 s min-jerk cycle, log scale; "
        "IK feedforward + PID for comparison (001 §V).",
    )
    run.figure(
        plot_tracking(ilc, pid),
        "tracking",
        "Joint 1 reference and response: ILC first/last, IK + PID.",
    )
    run.figure(
        plot_step_identification(model, rec),
        "step_identification",
        "Step response used to identify the joint model.",
    )
    run.table(tracking_table(ilc, pid), "ilc_iterations", "Per ILC iteration; iteration -1 is PID.")
    run.table(
        pd.DataFrame([dataclasses.asdict(model)]),
        "joint_model",
        "Identified decoupled joint model (rad, s).",
    )
    assert math.isfinite(ratio)


if __name__ == "__main__":
    raise SystemExit(main(NAME))
