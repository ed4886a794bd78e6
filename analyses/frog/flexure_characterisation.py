"""FROG flexure characterisation on the virtual torsion tester (004 §II-B, Fig. 3b-c).

Thin script: the protocol is ``workbench.devices.frog.flexure_study`` (rig
``workbench.devices.frog.rigs.torsion_tester``, identification
``workbench.devices.frog.maxwell_id``), tables and figures ``workbench.devices.frog.tables`` and
``workbench.devices.frog.figures``.
"""

from __future__ import annotations

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.frog import figures, tables
from workbench.devices.frog.flexure_study import FlexureCharacterisation, characterise_flexure
from workbench.devices.frog.maxwell_id import recovery_errors
from workbench.devices.frog.params.flexure import FROG_PROXIMAL_FLEXURE
from workbench.devices.frog.rigs.torsion_tester import ChirpSignal, StaircaseSignal, TorsionTester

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
    # identification from the chirp, validation on the step (independent noise draws)
    c = characterise_flexure(
        tester, chirp_signal, stair_signal, seed=run.seed, starts=3 if run.quick else 4
    )
    fit, linear = c.fit, c.linear
    run.record_params("flexure_identified", fit.params)

    # --- paper vs workbench
    run.compare(
        quantity="step-validation MSE, pi/4 step over 500 s",
        measured=c.mse,
        paper=PAPER_MSE,
        unit="N^2 m^2",
        tolerance=0.1e-5,
        kind="at_most",
        role="calibrated",
        source=SOURCE,
        note=f"ASSUMPTION: the sensor noise ({tester.torque_noise:g} N m) was chosen so that a "
        f"perfect model scores ~{tester.torque_noise**2:.2e}, the paper's order; agreement is "
        f"not evidence. The model error alone (noise-free truth vs prediction) is "
        f"{c.model_mse:.1e} N^2 m^2.",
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
        measured=c.tau_quasi_static,
        paper=5.0 / 3.0,
        unit="s",
        kind="at_most",
        role="calibrated",
        source=SOURCE,
        note="004: the 5 s closing is 'more than 3 times larger than all but the largest time "
        "constant'. The true fast time constants were chosen below 5/3 s; this checks that the "
        "identification (which searched the fast branches up to 10 s) recovers the property. "
        f"Branches under 1 % of the instantaneous stiffness are ignored. This time constant is "
        f"weakly determined (Cramer-Rao relative std {c.tau_quasi_static_std:.0%}): other noise "
        f"seeds can place it on either side of 5/3 s.",
    )
    run.metric("quasi_static_tau_crlb_relative_std", c.tau_quasi_static_std)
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

    errors = _recovery_metrics(run, c)
    run.note(
        f"Chirp {chirp_signal.f_start:g}-{chirp_signal.f_end:g} Hz over {chirp_signal.duration:g} "
        f"s at {rate:g} Hz ({c.chirp.time.size} samples), noise {tester.torque_noise:g} N m; fit "
        f"RMS {fit.rms:.2e} N m. Recovered within the stated tolerances: "
        + ", ".join(f"{n} {e:.2%} (<= {t:.0%})" for n, (e, t) in errors.items())
        + "."
    )
    run.note(
        "The four fast branches (true tau 0.15-1.2 s) are not identifiable one by one from a chirp "
        "whose fastest content is 0.25 Hz: their Cramer-Rao standard deviations are tens of "
        "percent or more (table identified_params). The data fix k_eq, the slow branch and the "
        "relaxation stiffness G(t) for t >= 5 s, which is what the 5 s closing depends on."
    )
    _tables(run, c, stair_signal.average)
    _figures(run, c, chirp_signal.f_start)


def _recovery_metrics(run: Run, c: FlexureCharacterisation) -> dict[str, tuple[float, float]]:
    """Identified vs true: recovery errors against their tolerances, the fit's numbers."""
    fit, linear = c.fit, c.linear
    errors = recovery_errors(FROG_PROXIMAL_FLEXURE, fit.params)
    for name, (error, tol) in errors.items():
        run.metric(f"recovery_error_{name}", error)
        run.metric(f"recovery_tolerance_{name}", tol)
    run.metric("recovered_within_tolerance", all(e <= t for e, t in errors.values()))
    run.metric("step_mse_N2m2", c.mse)
    run.metric("step_model_error_mse_N2m2", c.model_mse)
    run.metric("fit_rms_Nm", fit.rms)
    run.metric("fit_cost", fit.cost)
    run.metric("fit_iterations", fit.iterations)
    run.metric("fit_starts", fit.starts)
    run.metric("identified_k_eq", fit.params.k_eq)
    run.metric("identified_k_branch", list(fit.params.k_branch))
    run.metric("identified_tau_branch", list(fit.params.tau_branch))
    run.metric("linear_slope_Nm_per_rad", linear.slope)
    return errors


def _tables(run: Run, c: FlexureCharacterisation, average: float) -> None:
    """The tables of the characterisation ``c`` (``average`` [s]: the staircase window)."""
    run.table(
        tables.flexure_params_table(FROG_PROXIMAL_FLEXURE, c.fit),
        "identified_params",
        "True vs identified parameters, Cramer-Rao relative std, stated tolerance (blank: not "
        "identifiable individually).",
    )
    for record, model, name, label in (
        (c.chirp, c.chirp_model, "chirp_samples", "Chirp record"),
        (c.step, c.step_model, "step_samples", "pi/4 step record"),
    ):
        every = tables.decimation(record.time.size, MAX_ROWS)
        run.table(
            tables.torsion_record_table(record, model, every),
            name,
            f"{label}, every {every.step}th sample.",
        )
    run.table(
        tables.staircase_table(c.stair, c.linear),
        "staircase",
        f"Steady-state torque at the end of each hold (mean of its last {average:g} s).",
    )


def _figures(run: Run, c: FlexureCharacterisation, f_start: float) -> None:
    """004 Fig. 3b-c, the chirp fit and G(t) (``f_start`` [Hz]: the chirp's top frequency)."""
    true = FROG_PROXIMAL_FLEXURE
    run.figure(
        figures.steady_state_torque_figure(c.stair, c.linear, true, PAPER_LINEAR_LIMIT),
        "steady_state_torque",
        "004 Fig. 3b: steady-state torque against angle, with the line fitted below 1 rad; the "
        "torque leaves it near 1.25 rad.",
    )
    run.figure(
        figures.step_response_figure(c.step, c.step_model, c.mse),
        "step_response",
        "004 Fig. 3c: step response measured on the virtual tester vs predicted by the identified "
        "model over 500 s (log time axis above 1 s).",
    )
    run.figure(
        figures.chirp_fit_figure(
            c.chirp, c.chirp_model, tables.decimation(c.chirp.time.size, MAX_ROWS)
        ),
        "chirp_fit",
        "Exponential chirp (0.25-0.0005 Hz, 0.35 rad about pi/4) and the fitted 5-branch model.",
    )
    run.figure(
        figures.relaxation_stiffness_figure(true, c.fit.params, f_start),
        "relaxation_stiffness",
        "G(t) = k_eq + sum k_i exp(-t/tau_i), true vs identified; dotted: 1/(2 pi 0.25 Hz), the "
        "fastest time scale the chirp excites.",
    )


if __name__ == "__main__":
    raise SystemExit(main(NAME))
