"""SoftHandler vs Rigid Delta: the 9 x 9 grid grasp benchmark (001 §IV-A, §IV-B, Fig. 7, 8, 10).

Thin script: the trial is ``workbench.devices.softhandler.rigs.grid``, the statistics and figures
``workbench.devices.softhandler.grid_metrics`` / ``figures``. 972 trials (81 nodes x 6 spheres x 2
robots) through the resumable sweep runner; ``--quick``: a 3 x 3 grid (0, +-30 mm) x 2 spheres x 2
robots. No parameter is calibrated on the paper's table: every comparison is a held-out prediction.
"""

from __future__ import annotations

import pandas as pd

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.softdelta.grasp_stiffness import grasp_stiffness
from workbench.devices.softhandler import figures, grid_metrics
from workbench.devices.softhandler.diagram import SoftHandlerConfig
from workbench.devices.softhandler.params.cell import TrialTiming
from workbench.devices.softhandler.rigs.grid import (
    FT_BANDWIDTH,
    grid_specs,
    grid_trial,
    learned_feedforward,
    run_grasp_trial,
)

NAME = "softhandler-grid-benchmark"
TITLE = "SoftHandler vs Rigid Delta: grid grasp benchmark (success and peak force)"
REPRODUCES = (
    "001 §IV-A Fig. 7 (maps, table), Fig. 8 (success vs displacement), eq. 6 at 30 mm, "
    "§IV-B Fig. 10 (K_C force estimate vs measured)"
)
DESCRIPTION = "Grasp 6 spheres at 81 offsets with the soft and the rigid delta (972 trials)."
ORDER = 50

GAMMA_RADIUS = 0.030  # [m] 001 §IV-A.5: "a maximum displacement error of 30 mm"
FIG9_OFFSET = (0.03, -0.03)  # [m] 001 Fig. 9: grid position [30, -30] mm
ROBOTS = ("soft", "rigid")


def run(run: Run) -> None:
    timing = TrialTiming()
    specs = grid_specs(run.quick)
    run.record_params(
        "grid_benchmark",
        {
            "trials": len(specs),
            "timing_s": {k: getattr(timing, k) for k in ("settle", "descent", "closing", "lift")},
            "ft_bandwidth_hz": FT_BANDWIDTH,
            "lift_threshold_m": timing.lift_threshold,
        },
    )
    # learn the soft robot's ILC feedforward once, before the pool forks (001 §III-C eq. 5)
    _, gains, ilc_rms = learned_feedforward(timing)
    run.metric("ILC feedforward: final tracking RMS [rad]", ilc_rms)
    run.metric("ILC feedback gains (Kp [rad/rad], Kd [rad s/rad])", list(gains))

    outcome = run.sweep("grid", grid_trial, specs)
    frame = grid_metrics.trials_frame([dict(r.result) for r in outcome.records])
    run.table(frame.drop(columns=["extra"], errors="ignore"), "trials", "One row per trial.")
    run.metric("trial wall time, median [s]", float(frame["wall_time"].median()))
    run.metric("trial real-time factor, median [-]", float(frame["real_time_factor"].median()))

    table = _fig7(run, frame)
    _section_5_claims(run, frame, table)
    _fig8_and_eq6(run, frame)
    _fig10(run, frame)
    _fig9(run)


def _fig7(run: Run, frame: pd.DataFrame) -> pd.DataFrame:
    """001 Fig. 7: the maps and the table, success per (robot, weight, size) against the
    paper's; returns the workbench's table."""
    run.figure(figures.plot_success_maps(frame), "fig7_maps", "Success (circle, colour = peak "
               "force) and failure (cross) per node, robot and sphere (001 Fig. 7).")  # fmt: skip
    table = grid_metrics.fig7_table(frame)
    fig7 = grid_metrics.fig7_comparison(table)
    quick_note = "Quick mode: 9 nodes within 42 mm, not the 81 of the paper." if run.quick else ""
    for row in fig7.itertuples():
        run.compare(
            quantity=f"{row.robot} {row.weight} {row.size}: success",
            measured=float(row.success_pct_workbench),
            paper=float(row.success_pct_paper),
            unit="%",
            tolerance=15.0,
            role="held_out",
            source="001 Fig. 7 table",
            note=quick_note,
        )
    run.table(fig7, "fig7_table", "001 Fig. 7 table, workbench beside paper.")
    return table


def _section_5_claims(run: Run, frame: pd.DataFrame, table: pd.DataFrame) -> None:
    """001 §IV-A.5: mean success per robot, the soft robot better for every sphere, lower
    forces for the medium and big spheres, no holes near the centre."""
    for robot in ROBOTS:
        run.compare(
            quantity=f"{robot}: success averaged over spheres and displacements",
            measured=100.0 * grid_metrics.success_within(frame, robot),
            paper=grid_metrics.PAPER_MEAN_SUCCESS[robot],
            unit="%",
            tolerance=10.0,
            role="held_out",
            source="001 §IV-A.5 / Fig. 8(l)",
        )
    soft_better, spheres = grid_metrics.soft_better_spheres(frame)
    run.compare(
        quantity="spheres for which the soft robot succeeds more often",
        measured=soft_better,
        paper=float(spheres),
        unit="spheres",
        kind="at_least",
        role="held_out",
        source="001 §IV-A.5 ('higher grasping success rate ... independently from size and "
        "weight')",
    )
    lower, cases = grid_metrics.lower_soft_force_cases(table)
    if cases:
        run.compare(
            quantity="medium/big sphere cases with a lower mean peak force on the soft robot",
            measured=float(lower),
            paper=float(cases),
            unit="cases",
            kind="at_least",
            role="held_out",
            source="001 §IV-A.5 (Fig. 7: forces of the rigid robot larger for medium and big)",
        )
    holes = {robot: grid_metrics.holes(frame, robot) for robot in ROBOTS}
    for robot in ROBOTS:
        run.metric(f"{robot}: failed trials within 20 mm of the centre", holes[robot])
    run.note(
        "001 §IV-A.5: the soft robot's success region has no holes near the centre; failed "
        f"trials within 20 mm: soft {holes['soft']}, rigid {holes['rigid']}."
    )


def _fig8_and_eq6(run: Run, frame: pd.DataFrame) -> None:
    """001 Fig. 8 (success within radius r) and eq. 6 at 30 mm (§IV-A.5)."""
    curves = grid_metrics.success_vs_radius(frame)
    run.table(curves, "fig8_curves", "Success within radius r, per panel (001 Fig. 8).")
    run.figure(figures.plot_success_curves(curves), "fig8_curves", "Success [%] within the "
               "displacement radius r, soft vs rigid, panels a-l as in 001 Fig. 8.")  # fmt: skip
    gammas = {r: grid_metrics.success_within(frame, r, GAMMA_RADIUS) for r in ROBOTS}
    for robot, gamma in gammas.items():
        run.compare(
            quantity=f"gamma_{robot[0].upper()}: success within 30 mm",
            measured=gamma,
            paper=grid_metrics.PAPER_GAMMA_30MM[robot],
            unit="",
            tolerance=0.1,
            role="held_out",
            source="001 §IV-A.5, eq. 6 (Fig. 8(l))",
        )
    if gammas["rigid"] > 0.0:
        ratio = grid_metrics.cycle_time_ratio(gammas["soft"], gammas["rigid"])
        run.compare(
            quantity="eq. 6: how much faster the rigid robot must cycle",
            measured=100.0 * ratio.required_speedup,
            paper=38.0,
            unit="%",
            tolerance=15.0,
            role="held_out",
            source="001 §IV-A.5, eq. 6",
            note=f"T_R < {ratio.bound_ratio:.3f} T_S (paper 0.725).",
        )


def _fig10(run: Run, frame: pd.DataFrame) -> None:
    """001 Fig. 10: the K_C estimate against the measured peak forces (soft robot, §IV-B)."""
    k_c = grasp_stiffness()
    run.metric("K_C at the grasp pose, soft preset [N/m]", k_c.tolist())
    comparison = grid_metrics.force_model_comparison(frame, k_c)
    run.table(comparison, "fig10_force_model", "eq. 9 average of f* vs K_C dx per node.")
    run.figure(figures.plot_force_comparison(comparison), "fig10_force_model",
               "P_n (001 eq. 10) per node; cross: no sphere grasped.")  # fmt: skip
    try:
        summary = grid_metrics.force_model_summary(comparison)
    except ValueError as err:
        run.note(f"Fig. 10 summary not available: {err}")
        return
    for what in ("mean", "peak"):
        run.compare(
            quantity=f"P_n (eq. 10) {what}",
            measured=getattr(summary, what),
            paper=grid_metrics.PAPER_FORCE_METRIC[what],
            unit="N",
            kind="reference",
            role="held_out",
            source="001 §IV-B, Fig. 10",
        )
    run.metric("P_n peak distance [mm]", summary.peak_distance * 1e3)


def _fig9(run: Run) -> None:
    """001 Fig. 9: the big heavy sphere at (30, -30) mm, rigid vs soft, as Meshcat recordings
    (full run only)."""
    if run.quick:
        run.note("Quick mode: the Fig. 9 Meshcat recordings are made by the full run only.")
        return
    for robot in ("rigid", "soft"):
        path = run.attachment_path(
            f"fig9_{robot}.html",
            f"001 Fig. 9: {robot} robot, big heavy sphere at (30, -30) mm (Meshcat)",
        )
        trial = run_grasp_trial(
            SoftHandlerConfig(robot=robot, sphere="big-heavy", offset=FIG9_OFFSET),
            record_html=path,
        )
        run.metric(f"Fig. 9 {robot}: success", bool(trial.success))


if __name__ == "__main__":
    raise SystemExit(main(NAME))
