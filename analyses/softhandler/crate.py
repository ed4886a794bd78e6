"""SoftHandler crate emptying, Experiment 1 of 001 §V: 10 apples, IK + low-gain PID, soft preset.

Thin script: the physics is in ``workbench.devices.softhandler.crate_diagram`` and
``workbench.devices.softhandler.rigs.crate_run``, the figure in ``...softhandler.figures``.
"""

from __future__ import annotations

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.softhandler import figures
from workbench.devices.softhandler.params.crate import EXPERIMENT_1_APPLES
from workbench.devices.softhandler.rigs.crate_outcomes import (
    PAPER_EXPERIMENT_1,
    paper_standard_errors,
)
from workbench.devices.softhandler.rigs.crate_run import (
    CrateRunResult,
    CycleTiming,
    cycle_table,
    run_crate,
)

NAME = "softhandler-crate"
TITLE = "SoftHandler crate emptying (Experiment 1): apples, IK + low-gain PID"
REPRODUCES = "001 §V.3 Experiment 1 (83 %, 1.2 cycles per apple, ~120 s), §VI failure modes"
DESCRIPTION = "Empty a crate of 10 free apples into a second crate; success, cycles, failures."
ORDER = 60

#: apples and cycle budget in quick mode (a first look: a few cycles).
QUICK_APPLES = 3
QUICK_MAX_CYCLES = 4
#: 001 §V.3 / §VI: 12 cycles for 10 apples, all failures vision misses (ignoring them the
#: success rate is 100 %): 10 successes, 2 misses, 0 slips, 0 doubles.
PAPER_BREAKDOWN = {"success": 10, "miss": 2, "slip": 0, "double": 0}
PAPER_CYCLES = 12


def _record_run(run: Run, result: CrateRunResult) -> None:
    """The run's metrics and notes: stop, breakdown, ids, stand height, times, merged misses."""
    merged, misses = result.merged_misses, result.summary.misses
    run.metric("misses_on_merged_clusters", merged)
    run.metric("stop_reason", result.stop_reason)
    run.metric("breakdown", result.breakdown)
    run.metric("unreachable_ids", list(result.unreachable_ids))
    run.metric("remaining_ids", list(result.remaining_ids))
    run.metric("stand_height_m", result.lift)
    run.metric("sim_time_s", result.sim_time)
    run.metric("wall_time_s", result.wall_time)
    run.metric("wall_time_per_cycle_s", result.wall_time_per_cycle)
    run.note(
        f"The crates stand {1e3 * result.lift:.0f} mm above the frame bottom (ASSUMPTION): the "
        "delta's platform reaches the whole 0.3 m workspace disc only down to p_z = -0.696 m, "
        "where the pre-closed fingertips hang 4 mm above the lifted crate floor (the grid "
        "benchmark's fingertip clearance, 001 §IV-A.3)."
    )
    run.note(
        f"{merged} of {misses} misses went to a merged cluster (two or more touching "
        "apples seen as one, the frame between them: the vision error of 001 §VI). The apples "
        "are drawn in the reachable half disc of the pick crate only (random_apples "
        "reachable_only=True), which packs them denser than in the paper's whole crate. "
        f"Wall time {result.wall_time_per_cycle:.1f} s per 10 s cycle."
    )
    if result.remaining_ids:
        run.note(f"Apples {list(result.remaining_ids)} were still in the pick crate at the stop.")
    if result.unreachable_ids:
        run.note(f"Apples {list(result.unreachable_ids)} were perceived but out of reach.")


def run(run: Run) -> None:
    n = QUICK_APPLES if run.quick else EXPERIMENT_1_APPLES
    max_cycles = QUICK_MAX_CYCLES if run.quick else 2 * n + 2
    result = run_crate(n, seed=run.seed, max_cycles=max_cycles, progress=run.options.progress)
    s = result.summary
    run.record_params("cycle_timing", CycleTiming())
    run.record_params("crate_geometry", result.geometry)
    run.record_params(
        "run", {"apples": n, "max_cycles": max_cycles, "seed": run.seed, "stand": result.lift}
    )
    # standard errors of the paper's own estimate, 10 apples in 12 cycles
    se, se_c = paper_standard_errors(PAPER_EXPERIMENT_1, PAPER_CYCLES)
    full = not run.quick
    if s.cycles:
        run.compare(
            quantity="grasping success rate",
            measured=s.success_rate,
            paper=PAPER_EXPERIMENT_1.success_rate,
            unit="",
            tolerance=round(2 * se, 2) if full else 0.0,
            kind="approx" if full else "reference",
            role="held_out",
            source="001 §V.3 (Experiment 1: 83 %)",
            note=f"{s.successful_cycles} of {s.cycles} cycles; tolerance 2 x the binomial "
            f"standard error of the paper's 12-cycle estimate ({se:.3f}). Nothing was calibrated "
            "on it."
            + ("" if full else f" Quick mode: {n} apples, <= {max_cycles} cycles; no verdict."),
        )
    if s.items_moved:
        run.compare(
            quantity="cycles per apple",
            measured=s.cycles_per_item,
            paper=PAPER_EXPERIMENT_1.cycles_per_item,
            unit="",
            tolerance=round(2 * se_c, 2) if full else 0.0,
            kind="approx" if full else "reference",
            role="held_out",
            source="001 §V.3 (Experiment 1: 1.2)",
            note=f"{s.cycles} cycles for {s.items_moved} apples moved; tolerance 2 x the "
            f"delta-method standard error of 1 / p ({se_c:.3f}).",
        )
    else:
        run.note("No apple was moved: cycles per apple is undefined (infinite).")
    if result.cycles:
        run.compare(
            quantity="end-effector positioning error at the grasp (mean)",
            measured=1e3 * result.mean_grasp_error,
            paper=23.58,
            unit="mm",
            kind="reference",
            role="held_out",
            source="001 §V.1 (IK + low-gain PID, mean over the experiments)",
            note="|platform - planned grasp pose| when the gripper starts closing; the model's "
            "feedforward includes the static gravity hold command (crate_run docstring), and "
            "contact with neighbouring apples adds to it.",
        )
    run.compare(
        quantity="time to empty the crate (simulated)",
        measured=result.sim_time,
        paper=PAPER_EXPERIMENT_1.duration,
        unit="s",
        kind="reference",
        role="held_out",
        source="001 §V.3 (~120 s); the cycle time is set to the ~10 s of 001 §VI",
        note=f"{len(result.cycles)} cycles of {CycleTiming().total:g} s (ASSUMPTION timing); "
        f"stop: {result.stop_reason}.",
    )
    _record_run(run, result)
    run.table(cycle_table(result), "cycles", "One row per pick-and-place cycle (W frame, m, s).")
    run.figure(
        figures.plot_crate_run(result, PAPER_BREAKDOWN),
        "crate_run",
        "Left: top view of the crates (W), the initial apples, the workspace disc (dotted), the "
        "cluster frame sent to the planner in each cycle, coloured by outcome, and the final "
        "apple centres. Right: outcome breakdown (001 §VI classes) against the paper's "
        "Experiment 1 (12 cycles, 10 successes, the 2 failures vision misses).",
    )
    assert len(result.cycles) >= 1 or result.stop_reason == "unreachable"


if __name__ == "__main__":
    raise SystemExit(main(NAME))
