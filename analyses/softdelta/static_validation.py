"""SoftDelta static-displacement validation: K_C dx against the simulated plant over the grid
(001 §IV-B eqs. 4, 7, 10, Fig. 10).

Thin script: the rig is ``workbench.devices.softdelta.rigs.displacement``, the figure in
``workbench.devices.softdelta.figures``.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import spearmanr

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.softdelta.diagram import SoftDeltaConfig
from workbench.devices.softdelta.figures import plot_static_validation
from workbench.devices.softdelta.rigs.displacement import (
    SETTLE_TIME,
    displacement_table,
    static_displacement_test,
)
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
    results = {
        name: static_displacement_test(
            SoftDeltaConfig(preset=preset), grid, progress=run.options.progress
        )
        for name, preset in presets.items()
    }
    table = displacement_table(results)
    run.table(table, "static_validation", "Simulated force vs K_C dx per grid node (001 eq. 10).")
    run.figure(
        plot_static_validation(results),
        "static_validation",
        "Static displacement over the grid: P_n map, forces (plant black, K_C dx orange) and "
        "P_n against |dx| with the paper's values (measured on hardware with grasping, so a "
        "reference only).",
    )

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
    raise SystemExit(main(NAME))
