"""Haptic hand: fingertip force tracking on a compliant bottle (003 §IV, Fig. 8-10).

Thin script: the loop is ``workbench.devices.haptic_hand.rigs.force_tracking``; the network is
trained on the lever rig of ``workbench.devices.haptic_hand.rigs.calibration`` (003 §III-B) with
the run's seed; figures and tables in ``workbench.devices.haptic_hand.figures`` and ``.tables``.
"""

from __future__ import annotations

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.haptic_hand import figures, tables
from workbench.devices.haptic_hand.motor_model import fit_motor_model
from workbench.devices.haptic_hand.rigs.calibration import lever_calibration
from workbench.devices.haptic_hand.rigs.force_tracking import run_force_tracking
from workbench.devices.haptic_hand.systems.force_pid import PAPER_GAINS

NAME = "haptic-hand-force-tracking"
TITLE = "Haptic hand: force tracking of 3.6 N and 4 N with the network feedforward and PID"
REPRODUCES = "003 §IV Fig. 9 (3.6 N) and Fig. 10 (4 N): tracked within 2 s, small noisy error"
DESCRIPTION = "Squeeze a compliant bottle at q = (0, 120, -30) deg; with and without the network."
ORDER = 71

REFERENCES = (3.6, 4.0)  # [N] 003 §IV


def run(run: Run) -> None:
    quick = run.quick
    duration = 3.0 if quick else 5.0
    data = lever_calibration(30 if quick else 60, seed=run.seed)
    model = fit_motor_model(
        data.torque_measured, data.current, seed=run.seed, max_epochs=300 if quick else 1000
    )
    run.record_params(
        "force_tracking",
        {"references_N": REFERENCES, "duration_s": duration, "gains_A_per_N": PAPER_GAINS},
    )
    results = []
    for figure_no, reference in zip((9, 10), REFERENCES, strict=True):
        with_net = run_force_tracking(reference, model, duration=duration, seed=run.seed)
        without = run_force_tracking(reference, None, duration=duration, seed=run.seed)
        run.figure(
            figures.force_tracking_figure(with_net, without, reference),
            f"fig{figure_no}_tracking_{reference:g}N",
            f"Force tracking of {reference:g} N (003 Fig. {figure_no}): with the network "
            "feedforward (left) and with the PID alone (right).",
        )
        results += [with_net, without]
        run.compare(
            quantity=f"{reference:g} N: rise time (10-90 %) with the network",
            measured=with_net.rise_time,
            paper=2.0,
            unit="s",
            kind="at_most",
            role="reproduced",
            source=f"003 §IV Fig. {figure_no} ('tracking of different forces in 2 seconds')",
        )
        run.compare(
            quantity=f"{reference:g} N: steady-state error with the network",
            measured=with_net.steady_state_error,
            paper=0.0,
            unit="N",
            kind="reference",
            source=f"003 §IV Fig. {figure_no} ('small acceptable errors')",
        )
        run.compare(
            quantity=f"{reference:g} N: RMS error after the rise with the network",
            measured=with_net.rms_error,
            paper=0.0,
            unit="N",
            kind="reference",
            source=f"003 §IV Fig. {figure_no}",
        )
    table = tables.force_tracking_table(results, duration)
    run.table(table, "force_tracking", "Rise time, steady-state and RMS errors, RTF.")
    no_net = table[~table.network]
    run.note(
        "Without the network the paper's gains (Kp 40 mA/N, Ki 1 mA/(N s), Kd 1 mA s/N) do not "
        "lift the pad force out of the sensor's 2 N dead zone within the run: the sensor then "
        "reads 0 N and the integral grows by only 1 mA per N s. Steady-state error without the "
        f"network: {no_net.steady_state_error_N.round(2).tolist()} N."
    )


if __name__ == "__main__":
    raise SystemExit(main(NAME))
