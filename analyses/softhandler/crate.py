"""SoftHandler crate emptying, Experiment 1 of 001 §V: 10 apples, IK + low-gain PID, soft preset.

Thin script: the physics is in ``workbench.devices.softhandler.crate_diagram`` and
``workbench.devices.softhandler.rigs.crate_run``.
"""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.patches import Circle, Rectangle

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.softhandler.params.crate import EXPERIMENT_1_APPLES
from workbench.devices.softhandler.rigs.crate_outcomes import OUTCOME_CLASSES, PAPER_EXPERIMENT_1
from workbench.devices.softhandler.rigs.crate_run import CycleTiming, run_crate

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
COLOURS = {"success": "tab:green", "miss": "tab:orange", "slip": "tab:red", "double": "tab:purple"}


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
    # binomial standard error of the paper's own estimate, 10 / 12 cycles: sqrt(p (1 - p) / 12)
    se = math.sqrt(PAPER_EXPERIMENT_1.success_rate * (1 - PAPER_EXPERIMENT_1.success_rate) / 12)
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
    se_c = se / PAPER_EXPERIMENT_1.success_rate**2  # delta method on 1 / p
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
        errors = np.array([np.linalg.norm(c.grasp_error) for c in result.cycles])
        run.compare(
            quantity="end-effector positioning error at the grasp (mean)",
            measured=1e3 * float(errors.mean()),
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
    merged_misses = sum(
        1 for c in result.cycles if c.classification == "miss" and c.outcome.target.is_merged
    )
    run.metric("misses_on_merged_clusters", merged_misses)
    run.metric("stop_reason", result.stop_reason)
    run.metric("breakdown", {k: int(result.classifications.count(k)) for k in OUTCOME_CLASSES})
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
        f"{merged_misses} of {s.misses} misses went to a merged cluster (two or more touching "
        "apples seen as one, the frame between them: the vision error of 001 §VI). The apples "
        "are drawn in the reachable half disc of the pick crate only (random_apples "
        "reachable_only=True), which packs them denser than in the paper's whole crate. "
        f"Wall time {result.wall_time_per_cycle:.1f} s per 10 s cycle."
    )
    if result.remaining_ids:
        run.note(f"Apples {list(result.remaining_ids)} were still in the pick crate at the stop.")
    if result.unreachable_ids:
        run.note(f"Apples {list(result.unreachable_ids)} were perceived but out of reach.")

    rows = []
    for c in result.cycles:
        o = c.outcome
        rows.append(
            {
                "cycle": c.index,
                "target_x_m": float(o.target.position[0]),
                "target_y_m": float(o.target.position[1]),
                "target_z_m": float(o.target.position[2]),
                "cluster_ids": " ".join(map(str, o.target.object_ids)),
                "merged": o.target.is_merged,
                "outcome": o.classification,
                "lifted": " ".join(map(str, o.lifted_ids)),
                "delivered": " ".join(map(str, o.delivered_ids)),
                "dropped": " ".join(map(str, o.dropped_ids)),
                "duration_s": o.duration,
                "wall_time_s": c.wall_time,
            }
        )
    run.table(pd.DataFrame(rows), "cycles", "One row per pick-and-place cycle (W frame, m, s).")

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11.0, 5.0), gridspec_kw={"width_ratios": [1.6, 1]})
    g = result.geometry
    for name, (cx, cy) in (("pick", g.pick_centre), ("place", g.place_centre)):
        ax.add_patch(
            Rectangle((cx - g.length / 2, cy - g.width / 2), g.length, g.width, fill=False, lw=1.5)
        )
        ax.text(cx - g.length / 2 + 0.01, cy + g.width / 2 - 0.03, f"{name} crate", fontsize=8)
    ax.add_patch(Circle((0, 0), g.workspace_radius, fill=False, ls=":", color="grey"))
    for i, a in enumerate(result.apples):
        ax.add_patch(Circle(tuple(a.position[:2]), a.radius, color="tab:red", alpha=0.25))
        ax.text(a.position[0], a.position[1], str(i), fontsize=7, ha="center", va="center")
    final = result.apple_positions[-1]
    ax.plot(final[:, 0], final[:, 1], "k.", ms=4, label="final apple centres")
    for c in result.cycles:
        p = c.outcome.target.position
        cls = c.classification
        ax.plot(p[0], p[1], "x", color=COLOURS[cls], ms=9, mew=2)
        ax.annotate(
            f"{c.index}:{cls}",
            (p[0], p[1]),
            fontsize=7,
            xytext=(4, 4),
            textcoords="offset points",
            color=COLOURS[cls],
        )
    ax.set_aspect("equal")
    ax.set_xlim(-0.35, 0.35)
    ax.set_ylim(-0.45, 0.45)
    ax.set_xlabel("x_W [m]")
    ax.set_ylabel("y_W [m]")
    ax.set_title("top view: initial apples (red), cluster frames (x) per cycle", fontsize=9)
    ax.legend(fontsize=7, loc="lower right")
    k = np.arange(len(OUTCOME_CLASSES))
    ours = [result.classifications.count(cls) for cls in OUTCOME_CLASSES]
    paper = [PAPER_BREAKDOWN[cls] for cls in OUTCOME_CLASSES]
    bx.bar(k - 0.2, ours, 0.4, color=[COLOURS[c] for c in OUTCOME_CLASSES], label="workbench")
    bx.bar(k + 0.2, paper, 0.4, color="lightgrey", edgecolor="k", label="001 §V-VI (Exp. 1)")
    bx.set_xticks(k, OUTCOME_CLASSES)
    bx.set_ylabel("cycles")
    bx.set_title(f"{n} apples: {s.cycles} cycles, {s.items_moved} moved", fontsize=9)
    bx.legend(fontsize=8)
    fig.tight_layout()
    run.figure(
        fig,
        "crate_run",
        "Left: top view of the crates (W), the initial apples, the workspace disc (dotted), the "
        "cluster frame sent to the planner in each cycle, coloured by outcome, and the final "
        "apple centres. Right: outcome breakdown (001 §VI classes) against the paper's "
        "Experiment 1 (12 cycles, 10 successes, the 2 failures vision misses).",
    )
    assert len(result.cycles) >= 1 or result.stop_reason == "unreachable"


if __name__ == "__main__":
    raise SystemExit(main(NAME))
