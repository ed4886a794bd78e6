"""FROG grasp-force bounds (004 §II-E, eqs. 1-6) and the force-closure holding force (§III-A).

Thin script: the physics is in ``workbench.devices.frog.grasp_force``, the figures and tables in
``workbench.devices.frog.figures`` and ``workbench.devices.frog.tables``.
"""

from __future__ import annotations

import pandas as pd

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.core.sweep import TrialSpec
from workbench.devices.frog import figures, tables
from workbench.devices.frog.grasp_force import (
    GraspForceBounds,
    frog_grasp_force_bounds,
    perturbed_bounds_trial,
)
from workbench.devices.frog.params.gripper import FrogParams

NAME = "frog-grasp-force-bounds"
TITLE = "FROG: hard-grasp force bounds and holding force"
REPRODUCES = "004 §II-E eqs. 1-6 (70-83 N), §III-A (21-25 N holding force)"
DESCRIPTION = "Min/max total distal-grasp force over object shapes: certified global vs multistart."
ORDER = 10

SOURCE = "004 §II-E"
HOLDING = "004 §III-A (mu_grasp = 0.3)"


def _sensitivity_specs(quick: bool) -> list[TrialSpec]:
    """Bowden friction x cable tension at 5 fingers, and finger counts at the paper's values."""
    seeds = 30 if quick else 200
    frictions = (0.0, 0.075, 0.3) if quick else (0.0, 0.05, 0.075, 0.1, 0.15, 0.2, 0.3)
    tensions = (10.0,) if quick else (5.0, 10.0)
    counts = (6, 7) if quick else (6, 7, 8, 9)
    specs = [
        TrialSpec(
            f"mu={mu:g},Ft={ft:g},n=5",
            {"bowden_friction": mu, "cable_tension": ft, "finger_count": 5, "seeds": seeds},
        )
        for ft in tensions
        for mu in frictions
    ]
    specs += [
        TrialSpec(f"mu=0.075,Ft=10,n={n}", {"finger_count": n, "seeds": seeds}) for n in counts
    ]
    return specs


def run(run: Run) -> None:
    params = FrogParams()
    run.record_params("frog", params)
    seeds = 500 if run.quick else 10_000
    exact = frog_grasp_force_bounds(params, method="global")
    multi = frog_grasp_force_bounds(
        params,
        method="multistart",
        seeds=seeds,
        seed=run.seed,
        workers=run.options.workers,
        progress=run.options.progress,
    )

    # --- paper vs workbench (values from the certified global bounds)
    for quantity, measured, paper, source in (
        ("minimum total grasp force (hard, distal)", exact.min_force, 70.0, SOURCE),
        ("maximum total grasp force (hard, distal)", exact.max_force, 83.0, SOURCE),
        ("holding force, force closure, lower end", exact.holding_force_min, 21.0, HOLDING),
        ("holding force, force closure, upper end", exact.holding_force_max, 25.0, HOLDING),
    ):
        run.compare(
            quantity=quantity,
            measured=measured,
            paper=paper,
            unit="N",
            tolerance=1.0,
            source=source,
        )
    spread = 100 * (exact.max_force - exact.min_force) / exact.min_force
    run.compare(
        quantity="grasp-force variation with object shape, (max - min) / min",
        measured=spread,
        paper=20.0,
        unit="%",
        tolerance=3.0,
        source=SOURCE,
        note="The paper says 'around a 20% variance'; the tolerance of 3 points is ours.",
    )
    for shape, observed in (("40 mm cylinder", 18.0), ("40 mm triangular prism", 17.0)):
        run.compare(
            quantity=f"holding force, {shape}: predicted lower end vs observed",
            measured=exact.holding_force_min,
            paper=observed,
            unit="N",
            kind="reference",
            source="004 §III-A (measured, Instron)",
            note="Measured on hardware; the planar model ignores flexure stiffness and "
            "cable friction in the guides, which the paper expects to lower forces.",
        )

    # --- the two methods must agree (workbench self-consistency)
    rel_min = abs(multi.min_force - exact.min_force) / exact.min_force
    rel_max = abs(multi.max_force - exact.max_force) / exact.max_force
    run.metric("multistart_seeds", seeds)
    run.metric("multistart_solver", multi.stats.solver)
    run.metric("multistart_failures", multi.stats.failures)
    run.metric("distinct_local_optima_min", multi.stats.distinct_optima_min)
    run.metric("distinct_local_optima_max", multi.stats.distinct_optima_max)
    run.metric("multistart_vs_global_rel_diff_min", rel_min)
    run.metric("multistart_vs_global_rel_diff_max", rel_max)
    run.metric("multistart_wall_time_s", multi.stats.wall_time)
    run.metric("global_wall_time_s", exact.stats.wall_time)
    run.metric("global_certificate", exact.stats.certificate)
    run.note(
        f"Global bounds: {exact.stats.certificate}. Multistart ({seeds} seeds, "
        f"{multi.stats.solver}): min {multi.min_force:.6f} N, max {multi.max_force:.6f} N, "
        f"relative difference to the global bounds {rel_min:.1e} / {rel_max:.1e}; "
        f"{multi.stats.distinct_optima_min} / {multi.stats.distinct_optima_max} distinct local "
        f"optima, {multi.stats.failures} failed solves."
    )
    run.note(
        "The minimum-force grasp alternates cable angles pi/2 and pi/10 around the fingers, one "
        "at 3*pi/10; in that order the contact distances differ by at most a factor 3.24, inside "
        "FROG's 38-130 mm grasp range (ratio 3.42): the grasp range does not exclude the bound."
    )

    _figures_and_tables(run, params, exact, multi, seeds)


def _figures_and_tables(
    run: Run, params: FrogParams, exact: GraspForceBounds, multi: GraspForceBounds, seeds: int
) -> None:
    """The extremal grasps, the multistart optima and the parameter sensitivity sweep."""
    run.figure(
        figures.extremal_grasps_figure(exact),
        "extremal_grasps",
        "Top view of the two extremal distal grasps (004 Fig. 5a model): finger directions "
        "(grey), contacts (black), cable (green) and finger contact forces (red, to scale).",
    )
    run.figure(
        figures.multistart_optima_figure(multi, exact),
        "multistart_optima",
        f"Local optima found by the {seeds}-seed multistart, as their relative distance "
        "to the certified global bound (everything left of -6 is the same optimum).",
    )
    outcome = run.sweep("sensitivity", perturbed_bounds_trial, _sensitivity_specs(run.quick))
    sens = pd.DataFrame([{"key": r.key, **r.spec, **r.result} for r in outcome.records])
    run.metric(
        "sensitivity_max_rel_diff",
        float(max(sens["rel_diff_min"].max(), sens["rel_diff_max"].max())),
    )
    run.figure(
        figures.grasp_force_sensitivity_figure(sens, params.bowden_friction),
        "sensitivity",
        "Grasp-force bounds against Bowden friction and cable tension (left; crosses: "
        "multistart) and per finger against finger count (right), from a resumable sweep.",
    )
    run.table(
        tables.extremal_grasp_table(exact),
        "extremal_grasps",
        "Per-finger angles, distances, forces.",
    )
    run.table(
        pd.DataFrame(
            {
                "local_optimum_min_N": pd.Series(multi.stats.local_optima_min),
                "local_optimum_max_N": pd.Series(multi.stats.local_optima_max),
            }
        ),
        "multistart_optima",
        "Total force of each successful multistart solve.",
    )
    run.table(sens, "sensitivity", "Global and multistart bounds for perturbed parameters.")


if __name__ == "__main__":
    raise SystemExit(main(NAME))
