"""FROG grasp-force bounds (004 §II-E, eqs. 1-6) and the force-closure holding force (§III-A).

Thin script: the physics is in ``workbench.devices.frog.grasp_force``.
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
from workbench.core.sweep import TrialSpec
from workbench.devices.frog.grasp_force import (
    DISTINCT_OPTIMUM_RTOL,
    PlanarGrasp,
    count_distinct,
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


def _draw_grasp(ax: plt.Axes, grasp: PlanarGrasp, title: str) -> None:
    """Top view: finger directions, contact points, cable polygon, inward force arrows."""
    n = grasp.theta.size
    directions = np.array(
        [[math.cos(a), math.sin(a)] for a in (math.pi / 2 + 2 * math.pi * np.arange(n) / n)]
    )
    radius = grasp.contact_distance / grasp.contact_distance.max()
    points = directions * radius[:, None]
    reach = 1.3
    for u in directions:
        ax.plot([0, reach * u[0]], [0, reach * u[1]], color="0.8", lw=1, zorder=0)
    closed = np.vstack([points, points[:1]])
    ax.plot(closed[:, 0], closed[:, 1], color="tab:green", lw=1.5, label="cable")
    ax.scatter(points[:, 0], points[:, 1], color="black", zorder=3, s=18, label="contact")
    scale = 0.45 / grasp.contact_force.max()
    for i, (p, u, f) in enumerate(zip(points, directions, grasp.contact_force, strict=True)):
        tail = p + u * scale * f
        ax.annotate(
            "", xy=p, xytext=tail, arrowprops={"arrowstyle": "->", "color": "tab:red", "lw": 1.5}
        )
        ax.text(
            *(1.5 * u),
            f"finger {i}\nF={f:.1f} N\nθ={math.degrees(grasp.theta[i]):.0f}°",
            ha="center",
            va="center",
            fontsize=7,
        )
    ax.plot(0, 0, "+", color="0.4")
    ax.set_title(f"{title}: ΣF = {grasp.total_force:.2f} N", fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlim(-1.9, 1.9)
    ax.set_ylim(-1.9, 1.9)
    ax.axis("off")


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
    run.compare(
        quantity="minimum total grasp force (hard, distal)",
        measured=exact.min_force,
        paper=70.0,
        unit="N",
        tolerance=1.0,
        source=SOURCE,
    )
    run.compare(
        quantity="maximum total grasp force (hard, distal)",
        measured=exact.max_force,
        paper=83.0,
        unit="N",
        tolerance=1.0,
        source=SOURCE,
    )
    run.compare(
        quantity="holding force, force closure, lower end",
        measured=exact.holding_force_min,
        paper=21.0,
        unit="N",
        tolerance=1.0,
        source="004 §III-A (mu_grasp = 0.3)",
    )
    run.compare(
        quantity="holding force, force closure, upper end",
        measured=exact.holding_force_max,
        paper=25.0,
        unit="N",
        tolerance=1.0,
        source="004 §III-A (mu_grasp = 0.3)",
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

    # --- figures
    fig, axes = plt.subplots(1, 2, figsize=(9, 4.6))
    _draw_grasp(axes[0], exact.grasp_at_min, "minimum-force grasp")
    _draw_grasp(axes[1], exact.grasp_at_max, "maximum-force grasp")
    run.figure(
        fig,
        "extremal_grasps",
        "Top view of the two extremal distal grasps (004 Fig. 5a model): finger directions "
        "(grey), contacts (black), cable (green) and finger contact forces (red, to scale).",
    )

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
    for ax, values, bound, label in (
        (axes[0], multi.stats.local_optima_min, exact.min_force, "minimum"),
        (axes[1], multi.stats.local_optima_max, exact.max_force, "maximum"),
    ):
        rel = np.abs(values - bound) / bound
        ax.hist(np.log10(np.maximum(rel, 1e-17)), bins=40, range=(-17.5, 0), color="tab:blue")
        ax.axvline(np.log10(DISTINCT_OPTIMUM_RTOL), color="0.5", ls=":")
        ax.text(
            np.log10(DISTINCT_OPTIMUM_RTOL) + 0.3,
            0.9,
            "distinct\noptima",
            fontsize=7,
            transform=ax.get_xaxis_transform(),
            va="top",
        )
        ax.set_xlabel("log10 |local optimum - certified bound| / bound (0 shown at -17)")
        ax.set_ylabel("solves")
        ax.set_title(
            f"{label}: {len(values)} successful solves, {count_distinct(values)} distinct optima",
            fontsize=9,
        )
    run.figure(
        fig,
        "multistart_optima",
        f"Local optima found by the {seeds}-seed multistart, as their relative distance "
        "to the certified global bound (everything left of -6 is the same optimum).",
    )

    outcome = run.sweep("sensitivity", perturbed_bounds_trial, _sensitivity_specs(run.quick))
    rows = [{"key": r.key, **r.spec, **r.result} for r in outcome.records]
    sens = pd.DataFrame(rows)
    run.metric(
        "sensitivity_max_rel_diff",
        float(max(sens["rel_diff_min"].max(), sens["rel_diff_max"].max())),
    )
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
    five = sens[sens["finger_count"] == 5].sort_values("bowden_friction")
    for tension, group in five.groupby("cable_tension"):
        for column, style in (("global_min", "-"), ("global_max", "--")):
            axes[0].plot(
                group["bowden_friction"],
                group[column],
                style,
                marker="o",
                label=f"F_t={tension:g} N, {column.split('_')[1]}",
            )
        axes[0].plot(group["bowden_friction"], group["multistart_min"], "x", color="k")
        axes[0].plot(group["bowden_friction"], group["multistart_max"], "x", color="k")
    axes[0].axvline(params.bowden_friction, color="0.6", lw=1)
    axes[0].set_xlabel("Bowden friction coefficient μ [-]")
    axes[0].set_ylabel("total grasp force [N]")
    axes[0].legend(fontsize=7)
    counts = sens[sens["key"].str.startswith("mu=0.075,Ft=10,")].sort_values("finger_count")
    axes[1].plot(
        counts["finger_count"],
        counts["global_min"] / counts["finger_count"],
        "o-",
        label="min / finger",
    )
    axes[1].plot(
        counts["finger_count"],
        counts["global_max"] / counts["finger_count"],
        "s--",
        label="max / finger",
    )
    axes[1].set_xlabel("finger count [-]")
    axes[1].xaxis.get_major_locator().set_params(integer=True)
    axes[1].set_ylabel("grasp force per finger [N]")
    axes[1].legend(fontsize=7)
    run.figure(
        fig,
        "sensitivity",
        "Grasp-force bounds against Bowden friction and cable tension (left; crosses: "
        "multistart) and per finger against finger count (right), from a resumable sweep.",
    )

    # --- tidy tables
    grasp_rows = []
    for extremum, grasp in (("min", exact.grasp_at_min), ("max", exact.grasp_at_max)):
        for i in range(grasp.theta.size):
            grasp_rows.append(
                {
                    "extremum": extremum,
                    "finger": i,
                    "theta_rad": grasp.theta[i],
                    "contact_distance_rel": grasp.contact_distance[i],
                    "contact_force_N": grasp.contact_force[i],
                }
            )
    run.table(pd.DataFrame(grasp_rows), "extremal_grasps", "Per-finger angles, distances, forces.")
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
