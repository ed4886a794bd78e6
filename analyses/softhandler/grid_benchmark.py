"""SoftHandler vs Rigid Delta: the 9 x 9 grid grasp benchmark (001 §IV-A, §IV-B, Fig. 7, 8, 10).

Thin script: the trial is ``workbench.devices.softhandler.rigs.grid``, the statistics and figures
``workbench.devices.softhandler.grid_metrics`` / ``grid_figures``. 972 trials (81 nodes x 6 spheres
x 2 robots)
through the resumable sweep runner; ``--quick``: a 3 x 3 grid (0, +-30 mm) x 2 spheres x 2 robots.
No parameter is calibrated on the paper's table: every comparison is a held-out prediction.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import numpy as np
import pandas as pd

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.softdelta.params.delta import GRASP_Q
from workbench.devices.softdelta.stiffness import (
    PAYLOAD_MASS,
    cartesian_stiffness,
    loaded_joint_torque,
    loaded_vsa_stiffness,
)
from workbench.devices.softhandler import grid_figures, grid_metrics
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


def _soft_stiffness() -> np.ndarray:
    """K_C [N/m] at the grasp pose, soft preset, loaded by the platform payload (001 §IV-B:
    'given (1), (2), a configuration q and the wrench due to the end-effector weight')."""
    q = np.full(3, GRASP_Q)
    tau = loaded_joint_torque(q, mass=PAYLOAD_MASS)
    sigma = loaded_vsa_stiffness(np.zeros(3), tau)
    return np.asarray(cartesian_stiffness(q, sigma, tau).K)


def _holes(frame: pd.DataFrame, robot: str, radius: float = 0.02) -> int:
    """Failed trials within ``radius`` [m] of the centre ("holes" of 001 §IV-A.5)."""
    sub = frame[(frame.robot == robot) & (frame.distance <= radius + 1e-9)]
    return int((~sub.success.astype(bool)).sum())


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
    records = [dict(r.result) for r in outcome.records]
    frame = grid_metrics.trials_frame(records)
    run.table(frame.drop(columns=["extra"], errors="ignore"), "trials", "One row per trial.")
    run.metric("trial wall time, median [s]", float(frame["wall_time"].median()))
    run.metric("trial real-time factor, median [-]", float(frame["real_time_factor"].median()))

    # Fig. 7: maps and table
    fig = grid_figures.plot_success_maps(frame)
    run.figure(fig, "fig7_maps", "Success (circle, colour = peak force) and failure (cross) "
               "per node, robot and sphere (001 Fig. 7).")  # fmt: skip
    table = grid_metrics.fig7_table(frame)
    paper = grid_metrics.FIG7_PAPER
    rows = []
    for (robot, weight), values in table.iterrows():
        for size in grid_metrics.SIZES:
            if np.isnan(values[(size, "success_pct")]):
                continue
            row = {"robot": robot, "weight": weight, "size": size}
            for stat in ("success_pct", "mean", "std", "max"):
                row[f"{stat}_workbench"] = values[(size, stat)]
                row[f"{stat}_paper"] = paper.loc[(robot, weight), (size, stat)]
            rows.append(row)
            run.compare(
                quantity=f"{robot} {weight} {size}: success",
                measured=float(values[(size, "success_pct")]),
                paper=float(paper.loc[(robot, weight), (size, "success_pct")]),
                unit="%",
                tolerance=15.0,
                role="held_out",
                source="001 Fig. 7 table",
                note="Quick mode: 9 nodes within 42 mm, not the 81 of the paper."
                if run.quick
                else "",
            )
    run.table(pd.DataFrame(rows), "fig7_table", "001 Fig. 7 table, workbench beside paper.")

    # averages and qualitative claims (001 §IV-A.5)
    mean_success = {r: 100.0 * grid_metrics.success_within(frame, r) for r in ("soft", "rigid")}
    for robot, value in mean_success.items():
        run.compare(
            quantity=f"{robot}: success averaged over spheres and displacements",
            measured=value,
            paper=grid_metrics.PAPER_MEAN_SUCCESS[robot],
            unit="%",
            tolerance=10.0,
            role="held_out",
            source="001 §IV-A.5 / Fig. 8(l)",
        )
    by_sphere = frame.groupby(["sphere", "robot"]).success.mean().unstack()
    soft_better = int((by_sphere["soft"] > by_sphere["rigid"]).sum())
    run.compare(
        quantity="spheres for which the soft robot succeeds more often",
        measured=soft_better,
        paper=float(len(by_sphere)),
        unit="spheres",
        kind="at_least",
        role="held_out",
        source="001 §IV-A.5 ('higher grasping success rate ... independently from size and "
        "weight')",
    )
    force_rows = table.xs("mean", axis=1, level="stat")
    comparable = [
        (w, s)
        for w in grid_metrics.WEIGHTS
        for s in ("medium", "big")
        if s in force_rows.columns
        and not np.isnan(force_rows.loc[("soft", w), s])
        and not np.isnan(force_rows.loc[("rigid", w), s])
    ]
    lower = sum(
        force_rows.loc[("soft", w), s] < force_rows.loc[("rigid", w), s] for w, s in comparable
    )
    if comparable:
        run.compare(
            quantity="medium/big sphere cases with a lower mean peak force on the soft robot",
            measured=float(lower),
            paper=float(len(comparable)),
            unit="cases",
            kind="at_least",
            role="held_out",
            source="001 §IV-A.5 (Fig. 7: forces of the rigid robot larger for medium and big)",
        )
    for robot in ("soft", "rigid"):
        run.metric(f"{robot}: failed trials within 20 mm of the centre", _holes(frame, robot))
    run.note(
        "001 §IV-A.5: the soft robot's success region has no holes near the centre; failed "
        f"trials within 20 mm: soft {_holes(frame, 'soft')}, rigid {_holes(frame, 'rigid')}."
    )

    # Fig. 8 and eq. 6
    curves = grid_metrics.success_vs_radius(frame)
    run.table(curves, "fig8_curves", "Success within radius r, per panel (001 Fig. 8).")
    fig = grid_figures.plot_success_curves(curves)
    run.figure(fig, "fig8_curves", "Success [%] within the displacement radius r, soft vs "
               "rigid, panels a-l as in 001 Fig. 8.")  # fmt: skip
    gammas = {r: grid_metrics.success_within(frame, r, GAMMA_RADIUS) for r in ("soft", "rigid")}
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

    # Fig. 10: K_C estimate vs measured peak forces (soft robot)
    k_c = _soft_stiffness()
    run.metric("K_C at the grasp pose, soft preset [N/m]", k_c.tolist())
    comparison = grid_metrics.force_model_comparison(frame, k_c)
    run.table(comparison, "fig10_force_model", "eq. 9 average of f* vs K_C dx per node.")
    fig = grid_figures.plot_force_comparison(comparison)
    run.figure(fig, "fig10_force_model", "P_n (001 eq. 10) per node; cross: no sphere grasped.")
    try:
        summary = grid_metrics.force_model_summary(comparison)
    except ValueError as err:
        run.note(f"Fig. 10 summary not available: {err}")
    else:
        for what, unit, scale in (("mean", "N", 1.0), ("peak", "N", 1.0)):
            run.compare(
                quantity=f"P_n (eq. 10) {what}",
                measured=getattr(summary, what) * scale,
                paper=grid_metrics.PAPER_FORCE_METRIC[what],
                unit=unit,
                kind="reference",
                role="held_out",
                source="001 §IV-B, Fig. 10",
            )
        run.metric("P_n peak distance [mm]", summary.peak_distance * 1e3)
    # Fig. 9: the big heavy sphere at (30, -30) mm, rigid vs soft, as Meshcat recordings
    if not run.quick:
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
    else:
        run.note("Quick mode: the Fig. 9 Meshcat recordings are made by the full run only.")


if __name__ == "__main__":
    main(NAME)
