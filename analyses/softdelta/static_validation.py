"""SoftDelta static-displacement validation: K_C dx against the simulated plant over the grid
(001 §IV-B eqs. 4, 7, 10, Fig. 10).

Thin script: the rig is ``workbench.devices.softdelta.rigs.displacement``.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from scipy.stats import spearmanr

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.softdelta.diagram import SoftDeltaConfig
from workbench.devices.softdelta.rigs.displacement import SETTLE_TIME, static_displacement_test
from workbench.devices.softdelta.stiffness import grid_displacements

NAME = "softdelta-static-validation"
TITLE = "SoftDelta: Cartesian stiffness model vs simulated static displacement (001 eq. 10)"
REPRODUCES = "001 §IV-B: P_n of eq. 10 (paper: mean 1.24 N, peak 3.74 N at 57 mm, growing)"
DESCRIPTION = "Hold the platform at each of the 81 grid offsets; compare the force with K_C dx."
ORDER = 42

#: [rad] presets validated: the grid benchmark's soft setting (001 §IV-A) and a stiff one.
PRESETS = {"soft": 0.0, "stiff": 0.9}


def _grid(quick: bool) -> np.ndarray:
    """9 x 9 at 10 mm (001 §IV-A.1); quick: 5 x 5 at 20 mm (same corners, ~57 mm)."""
    return grid_displacements(0.02, 5) if quick else grid_displacements(0.01, 9)


def run(run: Run) -> None:
    grid = _grid(run.quick)
    presets = {"soft": PRESETS["soft"]} if run.quick else PRESETS
    run.record_params(
        "static_validation",
        {"presets_rad": presets, "nodes": len(grid), "settle_time_s": SETTLE_TIME},
    )
    rows, results = [], {}
    for name, preset in presets.items():
        r = static_displacement_test(
            SoftDeltaConfig(preset=preset), grid, progress=run.options.progress
        )
        results[name] = r
        for n in range(len(grid)):
            rows.append(
                {
                    "preset": name,
                    "dx_mm": grid[n, 0] * 1e3,
                    "dy_mm": grid[n, 1] * 1e3,
                    "distance_mm": r.distance[n] * 1e3,
                    "measured_fx_N": r.measured[n, 0],
                    "measured_fy_N": r.measured[n, 1],
                    "measured_fz_N": r.measured[n, 2],
                    "estimated_fx_N": r.estimated[n, 0],
                    "estimated_fy_N": r.estimated[n, 1],
                    "P_n_N": r.metric[n],
                    "P_n_with_arms_N": r.metric_with_arms[n],
                }
            )
    table = pd.DataFrame(rows)
    run.table(table, "static_validation", "Simulated force vs K_C dx per grid node (001 eq. 10).")

    n_side = round(float(np.sqrt(len(grid))))
    half = float(np.abs(grid[:, 0]).max() * 1e3)
    fig, axes = plt.subplots(
        len(presets), 3, figsize=(14, 4.3 * len(presets)), constrained_layout=True, squeeze=False
    )
    for row, (name, r) in enumerate(results.items()):
        ax = axes[row, 0]
        img = ax.imshow(
            r.metric.reshape(n_side, n_side),
            origin="lower",
            extent=[-half, half, -half, half],
            cmap="magma",
        )
        fig.colorbar(img, ax=ax, label="P_n [N]")
        ax.set_title(f"{name}: P_n (001 eq. 10), printed eq. 4", fontsize=9)
        ax.set_xlabel("dx [mm]")
        ax.set_ylabel("dy [mm]")
        ax = axes[row, 1]
        # arrows: the largest force spans 0.9 of the grid pitch (both models, same scale)
        pitch = 2.0 * half / (n_side - 1)
        arrow = max(float(np.abs(r.measured[:, :2]).max()), 1e-9) / (0.9 * pitch)
        for forces, colour, label in (
            (r.measured, "k", "plant"),
            (r.estimated, "tab:orange", "K_C dx"),
        ):
            ax.quiver(
                grid[:, 0] * 1e3, grid[:, 1] * 1e3, forces[:, 0], forces[:, 1], color=colour,
                angles="xy", scale_units="xy", scale=arrow, width=0.004, label=label,
            )  # fmt: skip
        ax.set_xlim(-half - pitch, half + pitch)
        ax.set_ylim(-half - pitch, half + pitch)
        ax.set_aspect("equal")
        ax.set_title(f"{name}: force to hold the offset (x-y)", fontsize=9)
        ax.set_xlabel("dx [mm]")
        ax.legend(loc="upper left", fontsize=8)
        ax = axes[row, 2]
        ax.plot(r.distance * 1e3, r.metric, "o", ms=4, label="001 eq. 4 (massless links)")
        ax.plot(r.distance * 1e3, r.metric_with_arms, "x", ms=4, label="eq. 4 + arms' weight")
        ax.axhline(1.24, color="tab:red", ls="--", lw=1, label="paper mean 1.24 N")
        ax.plot([57.0], [3.74], "*", color="tab:red", ms=10, label="paper peak 3.74 N")
        ax.set_xlabel("|dx| [mm]")
        ax.set_ylabel("P_n [N]")
        ax.set_title(f"{name}: model error vs displacement", fontsize=9)
        ax.legend(fontsize=8)
    run.figure(
        fig,
        "static_validation",
        "Static displacement over the grid: P_n map, forces (plant black, K_C dx orange) and "
        "P_n against |dx| with the paper's values (measured on hardware with grasping, so a "
        "reference only).",
    )
    plt.close(fig)

    soft = results["soft"]
    corner = int(np.argmax(soft.distance))
    peak = int(np.argmax(soft.metric))
    rho = float(spearmanr(soft.distance, soft.metric).statistic)
    note = (
        "Paper: hardware F/T force while grasping spheres at each offset, averaged over six "
        "objects (001 eq. 9); here a static push on the model, so only the trend is a claim."
    )
    run.compare(
        quantity="soft: mean P_n over the grid",
        measured=float(soft.metric.mean()),
        paper=1.24,
        unit="N",
        kind="reference",
        source="001 §IV-B, Fig. 10",
        note=note,
    )
    run.compare(
        quantity="soft: peak P_n",
        measured=float(soft.metric.max()),
        paper=3.74,
        unit="N",
        kind="reference",
        source="001 §IV-B, Fig. 10",
        note=note,
    )
    run.compare(
        quantity="soft: |dx| at the peak P_n",
        measured=float(soft.distance[peak] * 1e3),
        paper=57.0,
        unit="mm",
        tolerance=1.0,
        source="001 §IV-B (peak at 57 mm)",
        note=f"The grid corners are at {soft.distance[corner] * 1e3:.1f} mm.",
    )
    run.compare(
        quantity="soft: Spearman correlation of P_n with |dx| (error grows with displacement)",
        measured=rho,
        paper=0.8,
        unit="",
        kind="at_least",
        source="001 §IV-B ('the difference ... increases with the displacement')",
        note="The paper states the trend, not a number: 0.8 is the workbench's threshold.",
    )
    for name, r in results.items():
        run.metric(f"{name}: mean P_n [N]", float(r.metric.mean()))
        run.metric(f"{name}: peak P_n [N]", float(r.metric.max()))
        run.metric(f"{name}: mean P_n with the arms' weight [N]", float(r.metric_with_arms.mean()))
        run.metric(f"{name}: K_C at the grasp pose [N/m]", np.asarray(r.stiffness).tolist())
        run.metric(f"{name}: max settling residual [N]", float(r.settling.max()))


if __name__ == "__main__":
    main(NAME)
