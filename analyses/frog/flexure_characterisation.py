"""FROG flexure characterisation on the virtual torsion tester (004 §II-B, Fig. 3b-c).

Thin script: the model is ``workbench.devices.frog.systems.maxwell_joint``, the rig
``workbench.devices.frog.rigs.torsion_tester`` and the identification
``workbench.devices.frog.maxwell_id``.
"""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.frog.maxwell_id import (
    RECOVERY_TOLERANCES,
    identify_maxwell,
    linearity_limit,
    mean_squared_error,
    quasi_static_time_constant,
    recovery_errors,
)
from workbench.devices.frog.params.flexure import FROG_PROXIMAL_FLEXURE, N_BRANCHES
from workbench.devices.frog.rigs.torsion_tester import (
    ChirpSignal,
    StaircaseSignal,
    StepSignal,
    TorsionTester,
)

NAME = "frog-flexure-characterisation"
TITLE = "FROG: viscoelastic flexure characterisation (virtual torsion tester)"
REPRODUCES = "004 §II-B, Fig. 3b-c"
DESCRIPTION = (
    "5-branch Maxwell flexure: chirp identification, pi/4 step MSE, steady-state linearity."
)
ORDER = 20

SOURCE = "004 §II-B"
PAPER_MSE = 1.2e-5  # [N^2 m^2] 004 §II-B, step validation over 500 s
PAPER_LINEAR_LIMIT = 1.25  # [rad] 004 §II-B, Fig. 3b
MAX_ROWS = 4000  # decimation of the sample tables


def _decimate(n: int) -> slice:
    return slice(None, None, max(1, math.ceil(n / MAX_ROWS)))


def run(run: Run) -> None:
    true = FROG_PROXIMAL_FLEXURE
    run.record_params("flexure_true", true)
    rate = 10.0 if run.quick else 50.0  # [Hz] quick: coarser sampling, same band
    chirp_signal = ChirpSignal.quick() if run.quick else ChirpSignal()
    stair_signal = StaircaseSignal(increment=0.1) if run.quick else StaircaseSignal()
    tester = TorsionTester(true, sample_rate=rate)
    run.record_params(
        "rig",
        {
            "sample_rate_Hz": rate,
            "torque_noise_Nm": tester.torque_noise,
            "servo_time_constant_s": tester.servo_time_constant,
            "chirp": chirp_signal.__dict__,
            "staircase": stair_signal.__dict__,
        },
    )

    # --- identification from the chirp, validation on the step (independent noise draws)
    chirp = tester.run_chirp(chirp_signal, seed=run.seed)
    fit = identify_maxwell(
        chirp.time, chirp.angle, chirp.torque, starts=3 if run.quick else 4, seed=run.seed
    )
    run.record_params("flexure_identified", fit.params)
    chirp_model = tester.simulate(chirp.angle, params=fit.params)
    step = tester.run_step(StepSignal(), seed=run.seed + 1)
    step_model = tester.simulate(step.angle, params=fit.params, relaxed_at=0.0)
    mse = mean_squared_error(step.torque, step_model)
    model_mse = mean_squared_error(step.torque_true, step_model)
    stair = tester.run_staircase(stair_signal, seed=run.seed + 2)
    linear = linearity_limit(stair.angles, stair.torque)
    tau_qs = quasi_static_time_constant(fit.params)
    qs_index = fit.params.tau_branch.index(tau_qs) if tau_qs in fit.params.tau_branch else None
    qs_std = math.nan if qs_index is None else fit.relative_std[f"tau_{qs_index + 1}"]

    # --- paper vs workbench
    run.compare(
        quantity="step-validation MSE, pi/4 step over 500 s",
        measured=mse,
        paper=PAPER_MSE,
        unit="N^2 m^2",
        tolerance=0.1e-5,
        kind="at_most",
        role="calibrated",
        source=SOURCE,
        note=f"ASSUMPTION: the sensor noise ({tester.torque_noise:g} N m) was chosen so that a "
        f"perfect model scores ~{tester.torque_noise**2:.2e}, the paper's order; agreement is "
        f"not evidence. The model error alone (noise-free truth vs prediction) is "
        f"{model_mse:.1e} N^2 m^2.",
    )
    run.compare(
        quantity="end of the linear steady-state range",
        measured=linear.limit,
        paper=PAPER_LINEAR_LIMIT,
        unit="rad",
        tolerance=0.1,
        role="calibrated",
        source="004 §II-B, Fig. 3b",
        note=f"Angle where the staircase torque leaves the line fitted on [0, {linear.fit_max:g}] "
        f"rad by more than {100 * linear.threshold:g} %. The model's knee was placed at 1.25 rad "
        f"(ASSUMPTION), so this checks the rig and the detector, not the physics.",
    )
    run.compare(
        quantity="second-largest identified time constant (quasi-static 5 s closing)",
        measured=tau_qs,
        paper=5.0 / 3.0,
        unit="s",
        kind="at_most",
        role="calibrated",
        source=SOURCE,
        note="004: the 5 s closing is 'more than 3 times larger than all but the largest time "
        "constant'. The true fast time constants were chosen below 5/3 s; this checks that the "
        "identification (which searched the fast branches up to 10 s) recovers the property. "
        f"Branches under 1 % of the instantaneous stiffness are ignored. This time constant is "
        f"weakly determined (Cramer-Rao relative std {qs_std:.0%}): other noise seeds can place "
        f"it on either side of 5/3 s.",
    )
    run.metric("quasi_static_tau_crlb_relative_std", qs_std)
    run.compare(
        quantity="largest identified time constant",
        measured=fit.params.tau_branch[-1],
        paper=100.0,
        unit="s",
        tolerance=20.0,
        role="calibrated",
        source=SOURCE,
        note="004: 500 s is 'roughly 5x the longest time constant'; the true value was set to "
        "100 s (ASSUMPTION).",
    )

    # --- identified vs true
    errors = recovery_errors(true, fit.params)
    for name, (error, tol) in errors.items():
        run.metric(f"recovery_error_{name}", error)
        run.metric(f"recovery_tolerance_{name}", tol)
    run.metric("recovered_within_tolerance", all(e <= t for e, t in errors.values()))
    run.metric("step_mse_N2m2", mse)
    run.metric("step_model_error_mse_N2m2", model_mse)
    run.metric("fit_rms_Nm", fit.rms)
    run.metric("fit_cost", fit.cost)
    run.metric("fit_iterations", fit.iterations)
    run.metric("fit_starts", fit.starts)
    run.metric("identified_k_eq", fit.params.k_eq)
    run.metric("identified_k_branch", list(fit.params.k_branch))
    run.metric("identified_tau_branch", list(fit.params.tau_branch))
    run.metric("linear_slope_Nm_per_rad", linear.slope)
    run.note(
        f"Chirp {chirp_signal.f_start:g}-{chirp_signal.f_end:g} Hz over {chirp_signal.duration:g} "
        f"s at {rate:g} Hz ({chirp.time.size} samples), noise {tester.torque_noise:g} N m; fit RMS "
        f"{fit.rms:.2e} N m. Recovered within the stated tolerances: "
        + ", ".join(f"{n} {e:.2%} (<= {t:.0%})" for n, (e, t) in errors.items())
        + "."
    )
    run.note(
        "The four fast branches (true tau 0.15-1.2 s) are not identifiable one by one from a chirp "
        "whose fastest content is 0.25 Hz: their Cramer-Rao standard deviations are tens of "
        "percent or more (table identified_params). The data fix k_eq, the slow branch and the "
        "relaxation stiffness G(t) for t >= 5 s, which is what the 5 s closing depends on."
    )

    # --- tables
    crlb = fit.relative_std
    rows = [
        {
            "parameter": "k_eq",
            "unit": "N m/rad",
            "true": true.k_eq,
            "identified": fit.params.k_eq,
            "crlb_relative_std": crlb["k_eq"],
        }
    ]
    for i in range(N_BRANCHES):
        for key, unit, t_val, f_val in (
            ("k", "N m/rad", true.k_branch[i], fit.params.k_branch[i]),
            ("tau", "s", true.tau_branch[i], fit.params.tau_branch[i]),
        ):
            rows.append(
                {
                    "parameter": f"{key}_{i + 1}",
                    "unit": unit,
                    "true": t_val,
                    "identified": f_val,
                    "crlb_relative_std": crlb[f"{key}_{i + 1}"],
                }
            )
    params_table = pd.DataFrame(rows)
    params_table["relative_error"] = params_table["identified"] / params_table["true"] - 1
    tol_by_param = {
        "k_eq": RECOVERY_TOLERANCES["k_eq"],
        f"k_{N_BRANCHES}": RECOVERY_TOLERANCES["k_slow"],
        f"tau_{N_BRANCHES}": RECOVERY_TOLERANCES["tau_slow"],
    }
    params_table["stated_tolerance"] = params_table["parameter"].map(tol_by_param)
    run.table(
        params_table,
        "identified_params",
        "True vs identified parameters, Cramer-Rao relative std, stated tolerance (blank: not "
        "identifiable individually).",
    )
    d = _decimate(chirp.time.size)
    run.table(
        pd.DataFrame(
            {
                "time_s": chirp.time[d],
                "angle_rad": chirp.angle[d],
                "torque_measured_Nm": chirp.torque[d],
                "torque_true_Nm": chirp.torque_true[d],
                "torque_identified_Nm": chirp_model[d],
            }
        ),
        "chirp_samples",
        f"Chirp record, every {d.step}th sample.",
    )
    d = _decimate(step.time.size)
    run.table(
        pd.DataFrame(
            {
                "time_s": step.time[d],
                "angle_rad": step.angle[d],
                "torque_measured_Nm": step.torque[d],
                "torque_true_Nm": step.torque_true[d],
                "torque_identified_Nm": step_model[d],
            }
        ),
        "step_samples",
        f"pi/4 step record, every {d.step}th sample.",
    )
    line = linear.slope * stair.angles + linear.intercept
    run.table(
        pd.DataFrame(
            {
                "angle_rad": stair.angles,
                "torque_measured_Nm": stair.torque,
                "torque_true_Nm": stair.torque_true,
                "linear_fit_Nm": line,
                "relative_departure": np.abs(stair.torque - line) / np.maximum(np.abs(line), 1e-12),
            }
        ),
        "staircase",
        "Steady-state torque at the end of each hold (mean of its last "
        f"{stair_signal.average:g} s).",
    )

    # --- figures
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.plot(stair.angles, stair.torque, "o", color="tab:blue", label="measured (end of hold)")
    grid = np.linspace(0, stair.angles[-1], 200)
    ax.plot(grid, linear.slope * grid + linear.intercept, "--", color="k", label="linear fit")
    ax.plot(grid, true.steady_state_torque(grid), color="0.6", lw=1, label="true model")
    ax.axvline(linear.limit, color="tab:red", lw=1, label=f"limit {linear.limit:.2f} rad")
    ax.axvline(PAPER_LINEAR_LIMIT, color="tab:red", ls=":", lw=1, label="paper 1.25 rad")
    ax.set_xlabel("flexure angle [rad]")
    ax.set_ylabel("steady-state torque [N m]")
    ax.legend(fontsize=7)
    run.figure(
        fig,
        "steady_state_torque",
        "004 Fig. 3b: steady-state torque against angle, with the line fitted below 1 rad; the "
        "torque leaves it near 1.25 rad.",
    )

    fig, axes = plt.subplots(2, 1, figsize=(6.5, 5), sharex=True, height_ratios=(3, 1))
    axes[0].plot(step.time, step.torque, color="0.7", lw=0.5, label="measured")
    axes[0].plot(step.time, step_model, color="tab:blue", lw=1.5, label="identified model")
    axes[0].plot(step.time, step.torque_true, "--", color="k", lw=0.8, label="true (noise-free)")
    axes[0].set_ylabel("torque [N m]")
    axes[0].set_title(f"pi/4 step: MSE {mse:.2e} N²m² (paper 1.2e-5)", fontsize=9)
    axes[0].legend(fontsize=7)
    axes[1].plot(step.time, step.torque - step_model, color="0.5", lw=0.5)
    axes[1].set_ylabel("residual [N m]")
    axes[1].set_xlabel("time [s]")
    for ax in axes:
        ax.set_xscale("symlog", linthresh=1.0)
    run.figure(
        fig,
        "step_response",
        "004 Fig. 3c: step response measured on the virtual tester vs predicted by the identified "
        "model over 500 s (log time axis above 1 s).",
    )

    fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    d = _decimate(chirp.time.size)
    axes[0].plot(chirp.time[d], chirp.angle[d], color="tab:green", lw=0.6)
    axes[0].set_ylabel("angle [rad]")
    axes[1].plot(chirp.time[d], chirp.torque[d], ".", ms=1, color="0.6", label="measured")
    axes[1].plot(chirp.time, chirp_model, color="tab:blue", lw=0.6, label="identified model")
    axes[1].set_ylabel("torque [N m]")
    axes[1].set_xlabel("time [s]")
    axes[1].legend(fontsize=7, loc="upper right")
    run.figure(
        fig,
        "chirp_fit",
        "Exponential chirp (0.25-0.0005 Hz, 0.35 rad about pi/4) and the fitted 5-branch model.",
    )

    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    t = np.geomspace(0.01, 1000, 400)
    ax.semilogx(t, true.relaxation_stiffness(t), color="k", label="true")
    ax.semilogx(t, fit.params.relaxation_stiffness(t), "--", color="tab:blue", label="identified")
    ax.axvspan(5, 500, color="tab:green", alpha=0.1, label="stated tolerance band")
    ax.axvline(1 / (2 * math.pi * chirp_signal.f_start), color="0.5", ls=":", lw=1)
    ax.set_xlabel("time after a step [s]")
    ax.set_ylabel("relaxation stiffness G(t) [N m/rad]")
    ax.legend(fontsize=7)
    run.figure(
        fig,
        "relaxation_stiffness",
        "G(t) = k_eq + sum k_i exp(-t/tau_i), true vs identified; dotted: 1/(2 pi 0.25 Hz), the "
        "fastest time scale the chirp excites.",
    )


if __name__ == "__main__":
    raise SystemExit(main(NAME))
