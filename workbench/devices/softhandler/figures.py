"""Figure builders of the SoftHandler analyses: the grid benchmark (001 Figs. 7, 8, 10) and the
crate emptying (001 §V-VI).

Inputs are the frames of :mod:`workbench.devices.softhandler.grid_metrics` and the
:class:`~workbench.devices.softhandler.rigs.crate_run.CrateRunResult`; each builder returns a
``matplotlib.figure.Figure`` (no pyplot state, renders with Agg). Grid axes in mm, crate axes in m.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Rectangle

from workbench.devices.softhandler.grid_metrics import (
    FIG8_PANELS,
    GRID_HALF_NODES,
    GRID_PITCH,
    ROBOTS,
    SPHERES,
)
from workbench.devices.softhandler.rigs.crate_outcomes import OUTCOME_CLASSES
from workbench.devices.softhandler.rigs.crate_run import CrateRunResult

__all__ = [
    "OUTCOME_COLOURS",
    "plot_crate_run",
    "plot_force_comparison",
    "plot_success_curves",
    "plot_success_maps",
]

_CMAP = "viridis_r"  # darker = larger, as in 001 Fig. 7
_ROBOT_STYLE = {
    "soft": dict(color="tab:blue", marker="o"),
    "rigid": dict(color="tab:red", marker="s"),
}
_LIM_MM = (GRID_HALF_NODES + 0.7) * GRID_PITCH * 1e3


def _grid_axes(ax, title: str) -> None:
    ax.set_xlim(-_LIM_MM, _LIM_MM)
    ax.set_ylim(-_LIM_MM, _LIM_MM)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=8)
    ticks = np.array([-GRID_HALF_NODES, 0, GRID_HALF_NODES]) * GRID_PITCH * 1e3
    ax.set_xticks(ticks)
    ax.set_yticks(ticks)
    ax.tick_params(labelsize=6)


def plot_success_maps(frame: pd.DataFrame) -> Figure:
    """001 Fig. 7 maps: 2 robots x 6 spheres of 9 x 9 nodes; circle = success coloured by
    ``peak_force`` [N] (one shared colour bar), cross = failure; x, y = (dx, dy) [mm]."""
    ok_forces = frame.loc[frame["success"], "peak_force"]
    vmax = float(ok_forces.max()) if len(ok_forces) else 1.0
    norm = Normalize(vmin=0.0, vmax=max(vmax, 1e-9))
    fig = Figure(figsize=(15, 5.6), layout="constrained")
    axes = fig.subplots(len(ROBOTS), len(SPHERES), sharex=True, sharey=True, squeeze=False)
    mappable = None
    for i, robot in enumerate(ROBOTS):
        for j, sphere in enumerate(SPHERES):
            ax = axes[i, j]
            g = frame[(frame["robot"] == robot) & (frame["sphere"] == sphere)]
            ok, ko = g[g["success"]], g[~g["success"]]
            mappable = ax.scatter(
                ok["dx"] * 1e3,
                ok["dy"] * 1e3,
                c=ok["peak_force"],
                cmap=_CMAP,
                norm=norm,
                marker="o",
                s=28,
                edgecolors="k",
                linewidths=0.3,
            )
            ax.scatter(ko["dx"] * 1e3, ko["dy"] * 1e3, marker="x", s=18, c="k", linewidths=0.8)
            _grid_axes(ax, f"{robot} / {sphere}")
            if j == 0:
                ax.set_ylabel("dy [mm]", fontsize=7)
            if i == len(ROBOTS) - 1:
                ax.set_xlabel("dx [mm]", fontsize=7)
    cbar = fig.colorbar(mappable, ax=axes, shrink=0.8)
    cbar.set_label("peak |f| [N]")
    return fig


def plot_success_curves(curves: pd.DataFrame) -> Figure:
    """001 Fig. 8 (a-l): success [%] within radius r [mm], soft vs rigid, one panel per
    :data:`FIG8_PANELS` letter; ``curves`` from :func:`grid_metrics.success_vs_radius`."""
    fig = Figure(figsize=(13, 8.5), layout="constrained")
    axes = fig.subplots(3, 4, sharex=True, sharey=True).ravel()
    for ax, (panel, group) in zip(axes, FIG8_PANELS.items(), strict=True):
        sub = curves[curves["panel"] == panel]
        for robot in ROBOTS:
            c = sub[sub["robot"] == robot].sort_values("radius")
            if len(c):
                ax.plot(
                    c["radius"] * 1e3, c["success_pct"], label=robot, ms=3, **_ROBOT_STYLE[robot]
                )
        ax.set_title(f"({panel}) {group}", fontsize=9)
        ax.set_ylim(-3, 103)
        ax.grid(alpha=0.3)
    for ax in axes[8:]:
        ax.set_xlabel("max displacement r [mm]")
    for ax in axes[::4]:
        ax.set_ylabel("success [%]")
    axes[0].legend(fontsize=8)
    return fig


def plot_force_comparison(comparison: pd.DataFrame) -> Figure:
    """001 Fig. 10: per node, circle coloured by P_n [N] (001 eq. 10), cross where no sphere
    was grasped; ``comparison`` from :func:`grid_metrics.force_model_comparison`."""
    ok = comparison.dropna(subset=["P"])
    ko = comparison[comparison["P"].isna()]
    fig = Figure(figsize=(5.5, 4.6), layout="constrained")
    ax = fig.subplots()
    sc = ax.scatter(
        ok["dx"] * 1e3,
        ok["dy"] * 1e3,
        c=ok["P"],
        cmap=_CMAP,
        marker="o",
        s=60,
        edgecolors="k",
        linewidths=0.3,
    )
    ax.scatter(ko["dx"] * 1e3, ko["dy"] * 1e3, marker="x", s=40, c="k")
    _grid_axes(ax, "||f~ - fbar||_xy per node (001 eq. 10)")
    ax.set_xlabel("dx [mm]")
    ax.set_ylabel("dy [mm]")
    fig.colorbar(sc, ax=ax).set_label("P_n [N]")
    return fig


#: colour of each 001 §VI outcome class in the crate figure.
OUTCOME_COLOURS = {
    "success": "tab:green",
    "miss": "tab:orange",
    "slip": "tab:red",
    "double": "tab:purple",
}


def plot_crate_run(result: CrateRunResult, paper_breakdown: Mapping[str, int]) -> Figure:
    """Left: top view of the crates (W), the initial apples, the workspace disc (dotted), the
    cluster frame of each cycle coloured by outcome, the final apple centres. Right: outcome
    breakdown against ``paper_breakdown`` (cycles per 001 §VI class)."""
    fig = Figure(figsize=(11.0, 5.0))
    ax, bx = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.6, 1]})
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
        ax.plot(p[0], p[1], "x", color=OUTCOME_COLOURS[cls], ms=9, mew=2)
        ax.annotate(
            f"{c.index}:{cls}",
            (p[0], p[1]),
            fontsize=7,
            xytext=(4, 4),
            textcoords="offset points",
            color=OUTCOME_COLOURS[cls],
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
    paper = [paper_breakdown[cls] for cls in OUTCOME_CLASSES]
    colours = [OUTCOME_COLOURS[c] for c in OUTCOME_CLASSES]
    bx.bar(k - 0.2, ours, 0.4, color=colours, label="workbench")
    bx.bar(k + 0.2, paper, 0.4, color="lightgrey", edgecolor="k", label="001 §V-VI (Exp. 1)")
    bx.set_xticks(k, OUTCOME_CLASSES)
    bx.set_ylabel("cycles")
    s = result.summary
    bx.set_title(
        f"{len(result.apples)} apples: {s.cycles} cycles, {s.items_moved} moved", fontsize=9
    )
    bx.legend(fontsize=8)
    fig.tight_layout()
    return fig
