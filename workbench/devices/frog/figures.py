"""Figures of the FROG analyses (matplotlib, Agg): one function per figure, returning it.

The analyses in ``analyses/frog/`` compute, compare and caption; these functions only draw what
they are given (results of the rigs, tables of :mod:`workbench.devices.frog.tables`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from workbench.devices.frog.grasp_force import (
    DISTINCT_OPTIMUM_RTOL,
    GraspForceBounds,
    PlanarGrasp,
    count_distinct,
)
from workbench.devices.frog.grasp_type import GRASP_TYPES
from workbench.devices.frog.maxwell_id import LinearityFit
from workbench.devices.frog.params.flexure import MaxwellParams
from workbench.devices.frog.rigs.closing import GraspRun, NoContactTable
from workbench.devices.frog.rigs.proprioception import ClosingTrace
from workbench.devices.frog.rigs.torsion_tester import StaircaseRecord, TorsionRecord

__all__ = [
    "CLOSING_QUANTITIES",
    "GRASP_TYPE_COLOURS",
    "chirp_fit_figure",
    "closing_figure",
    "confusion_figure",
    "extremal_grasps_figure",
    "fragile_peaks_figure",
    "grasp_force_sensitivity_figure",
    "grasp_time_series_figure",
    "holding_curves_figure",
    "multistart_optima_figure",
    "peak_holding_figure",
    "quasi_static_figure",
    "relaxation_stiffness_figure",
    "steady_state_torque_figure",
    "step_response_figure",
    "stiffness_distribution_figure",
    "tension_vs_position_figure",
]

GRASP_TYPE_COLOURS = {"proximal": "tab:blue", "distal": "tab:orange", "both": "tab:green"}
MODE_COLOURS = (("hard", "tab:red"), ("soft", "tab:blue"))
#: Unit and label of the quantities :func:`closing_figure` draws.
CLOSING_QUANTITIES = {
    "tension": ("N", "cable tension"),
    "stiffness": ("N/m", "filtered stiffness k = df/dp"),
}


# ------------------------------------------------------------------ grasp-force bounds (§II-E)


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


def extremal_grasps_figure(bounds: GraspForceBounds) -> Figure:
    """Top views of the minimum- and maximum-force distal grasps (004 Fig. 5a model)."""
    fig, axes = plt.subplots(1, 2, figsize=(9, 4.6))
    _draw_grasp(axes[0], bounds.grasp_at_min, "minimum-force grasp")
    _draw_grasp(axes[1], bounds.grasp_at_max, "maximum-force grasp")
    return fig


def multistart_optima_figure(multi: GraspForceBounds, exact: GraspForceBounds) -> Figure:
    """Histograms of the multistart local optima's relative distance to the certified bounds."""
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
    return fig


def grasp_force_sensitivity_figure(sens: pd.DataFrame, bowden_friction: float) -> Figure:
    """Bounds against Bowden friction and tension (5 fingers), and per finger against n."""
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
    axes[0].axvline(bowden_friction, color="0.6", lw=1)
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
    return fig


# ------------------------------------------------------------------------ grasp modes (§II-C)


def tension_vs_position_figure(
    table: NoContactTable, hard: GraspRun, offset: float, epsilon: float, f_max: float
) -> Figure:
    """The no-contact closing f_nc(p), the soft limit f_nc + c + eps (``offset``, ``epsilon``
    [N]), the hard limit ``f_max`` [N] and a hard grasp, against cable position (Fig. 4b)."""
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    p_mm = 1e3 * table.position
    ax.plot(
        1e3 * table.raw_position,
        table.raw_tension,
        color="tab:green",
        lw=0.8,
        alpha=0.5,
        label="no contact, raw",
    )
    ax.plot(p_mm, table.tension, color="tab:green", label="f_nc(p) table")
    ax.plot(
        p_mm,
        table.tension + offset + epsilon,
        "--",
        color="tab:blue",
        label="soft limit f_nc + c + eps",
    )
    ax.axhline(f_max, color="tab:red", ls=":", label="hard limit f_max")
    ax.plot(
        1e3 * hard.cable_position,
        hard.tension[:, 0],
        color="tab:orange",
        label="hard grasp, 70 mm sphere",
    )
    ax.set_xlabel("cable position p [mm]")
    ax.set_ylabel("tension (spool side) [N]")
    ax.legend(fontsize=7)
    return fig


def grasp_time_series_figure(hard: GraspRun, soft: GraspRun) -> Figure:
    """Total distal contact force and spool-side tension over time, hard and soft."""
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4), sharex=True)
    for ax, grasp, label in ((axes[0], hard, "hard"), (axes[1], soft, "soft")):
        ax.plot(grasp.time, grasp.distal_force.sum(axis=1), label="total distal contact force")
        ax.plot(grasp.time, grasp.tension[:, 0], label="tension (spool side)")
        ax.set_title(f"{label} grasp, 70 mm sphere", fontsize=9)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("force [N]")
        ax.legend(fontsize=7)
    return fig


# ------------------------------------------------------------------- flexure (§II-B, Fig. 3)


def steady_state_torque_figure(
    stair: StaircaseRecord, linear: LinearityFit, true: MaxwellParams, paper_limit: float
) -> Figure:
    """Staircase torque against angle with the fitted line and the linear limit (Fig. 3b)."""
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.plot(stair.angles, stair.torque, "o", color="tab:blue", label="measured (end of hold)")
    grid = np.linspace(0, stair.angles[-1], 200)
    ax.plot(grid, linear.slope * grid + linear.intercept, "--", color="k", label="linear fit")
    ax.plot(grid, true.steady_state_torque(grid), color="0.6", lw=1, label="true model")
    ax.axvline(linear.limit, color="tab:red", lw=1, label=f"limit {linear.limit:.2f} rad")
    ax.axvline(paper_limit, color="tab:red", ls=":", lw=1, label="paper 1.25 rad")
    ax.set_xlabel("flexure angle [rad]")
    ax.set_ylabel("steady-state torque [N m]")
    ax.legend(fontsize=7)
    return fig


def step_response_figure(step: TorsionRecord, step_model: np.ndarray, mse: float) -> Figure:
    """Measured vs identified step response and the residual, log time above 1 s (Fig. 3c)."""
    fig, axes = plt.subplots(2, 1, figsize=(6.5, 5), sharex=True, height_ratios=(3, 1))
    axes[0].plot(step.time, step.torque, color="0.7", lw=0.5, label="measured")
    axes[0].plot(step.time, step_model, color="tab:blue", lw=1.5, label="identified model")
    axes[0].plot(step.time, step.torque_true, "--", color="k", lw=0.8, label="true (noise-free)")
    axes[0].set_ylabel("torque [N m]")
    axes[0].set_title(f"pi/4 step: MSE {mse:.2e} N²m² (paper 1.2e-5)", fontsize=9)
    axes[0].legend(fontsize=7)
    axes[1].plot(step.time, step.torque - step_model, color="0.5", lw=0.5)
    axes[1].set_ylabel("residual [N m]")
    axes[1].set_xlabel("time [s]")
    for ax in axes:
        ax.set_xscale("symlog", linthresh=1.0)
    return fig


def chirp_fit_figure(chirp: TorsionRecord, chirp_model: np.ndarray, every: slice) -> Figure:
    """The chirp angle and torque (samples ``every``) with the identified model's torque."""
    fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    d = every
    axes[0].plot(chirp.time[d], chirp.angle[d], color="tab:green", lw=0.6)
    axes[0].set_ylabel("angle [rad]")
    axes[1].plot(chirp.time[d], chirp.torque[d], ".", ms=1, color="0.6", label="measured")
    axes[1].plot(chirp.time, chirp_model, color="tab:blue", lw=0.6, label="identified model")
    axes[1].set_ylabel("torque [N m]")
    axes[1].set_xlabel("time [s]")
    axes[1].legend(fontsize=7, loc="upper right")
    return fig


def relaxation_stiffness_figure(
    true: MaxwellParams, identified: MaxwellParams, f_start: float
) -> Figure:
    """G(t) true vs identified; dotted: 1 / (2 pi ``f_start`` [Hz]), the chirp's fastest time."""
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    t = np.geomspace(0.01, 1000, 400)
    ax.semilogx(t, true.relaxation_stiffness(t), color="k", label="true")
    ax.semilogx(t, identified.relaxation_stiffness(t), "--", color="tab:blue", label="identified")
    ax.axvspan(5, 500, color="tab:green", alpha=0.1, label="stated tolerance band")
    ax.axvline(1 / (2 * math.pi * f_start), color="0.5", ls=":", lw=1)
    ax.set_xlabel("time after a step [s]")
    ax.set_ylabel("relaxation stiffness G(t) [N m/rad]")
    ax.legend(fontsize=7)
    return fig


# ------------------------------------------------------------ grasp-type proprioception (§II-D)


def closing_figure(
    free: ClosingTrace, traces: Sequence[dict], example: str, quantity: str
) -> Figure:
    """``quantity`` ("tension" [N] or "stiffness" [N/m]) against cable position: the free
    closing (green) and the seeded 'both' grasps of ``example`` (orange), 004 Fig. 4b-c."""
    unit, name = CLOSING_QUANTITIES[quantity]
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    p_free = free.cable_position * 1e3
    y_free = free.tension if quantity == "tension" else free.stiffness
    x_free = p_free if quantity == "tension" else p_free[1:]
    ax.plot(x_free, y_free, color="tab:green", lw=2, label="no contact")
    for i, trace in enumerate(traces):
        p = np.array(trace["cable_position"], dtype=float) * 1e3
        y = np.array([np.nan if v is None else v for v in trace[quantity]], dtype=float)
        ax.plot(
            p,
            y,
            color="tab:orange",
            alpha=0.5,
            lw=1,
            label=f"{example} ('both')" if i == 0 else None,
        )
    ax.set_xlabel("cable position p [mm]")
    ax.set_ylabel(f"{name} [{unit}]")
    if quantity == "stiffness":
        ax.set_ylim(0, 450)
    ax.legend(fontsize=8)
    return fig


def stiffness_distribution_figure(
    train: pd.DataFrame, largest: float, cable_stiffness: float
) -> Figure:
    """Histograms of the training max stiffness [N/m] per observed type (004 Fig. 4d), bins up
    to ``largest`` [N/m]; dotted: the cable's series stiffness [N/m]."""
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    bins = np.linspace(0, max(450.0, largest * 1.05), 46)
    for t in GRASP_TYPES:
        values = train.loc[train["type"] == t, "max_stiffness"]
        ax.hist(
            values, bins=bins, alpha=0.6, color=GRASP_TYPE_COLOURS[t], label=f"{t} ({len(values)})"
        )
    ax.axvline(cable_stiffness, color="0.4", ls=":", lw=1)
    ax.text(cable_stiffness, 0.95, " k_c", transform=ax.get_xaxis_transform())
    ax.set_xlabel("maximum filtered stiffness [N/m]")
    ax.set_ylabel("training grasps")
    ax.legend(fontsize=8)
    return fig


def confusion_figure(confusion: np.ndarray) -> Figure:
    """The test confusion matrix (rows true, columns predicted)."""
    fig, ax = plt.subplots(figsize=(4.2, 3.6))
    ax.imshow(confusion, cmap="Blues")
    for (i, j), v in np.ndenumerate(confusion):
        ax.text(j, i, str(v), ha="center", va="center")
    ax.set_xticks(range(3), GRASP_TYPES)
    ax.set_yticks(range(3), GRASP_TYPES)
    ax.set_xlabel("predicted")
    ax.set_ylabel("true (observed contacts)")
    return fig


# ------------------------------------------------------------------ holding force (§III-A, C)


def holding_curves_figure(curves: pd.DataFrame, objects: Sequence[str]) -> Figure:
    """Mean holding force against extension (std shaded) per object, hard and soft (Fig. 6b)."""
    cols = 3
    nrows = int(np.ceil(len(objects) / cols))
    fig, axes = plt.subplots(nrows, cols, figsize=(10, 2.8 * nrows), squeeze=False)
    for ax, name in zip(axes.ravel(), objects, strict=False):
        for mode, color in MODE_COLOURS:
            sel = curves[(curves["object"] == name) & (curves["mode"] == mode)]
            if sel.empty:
                continue
            stats = sel.groupby("extension_m")["force_N"].agg(["mean", "std"]).reset_index()
            x = stats["extension_m"] * 1e3
            ax.plot(x, stats["mean"], color=color, label=mode)
            ax.fill_between(
                x,
                stats["mean"] - stats["std"].fillna(0),
                stats["mean"] + stats["std"].fillna(0),
                color=color,
                alpha=0.25,
            )
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("extension [mm]")
        ax.set_ylabel("holding force [N]")
        ax.legend(fontsize=7)
    for ax in axes.ravel()[len(objects) :]:
        ax.axis("off")
    fig.tight_layout()
    return fig


def peak_holding_figure(
    peaks: pd.DataFrame, objects: Sequence[str], paper: Sequence[float]
) -> Figure:
    """Peak holding force per object and mode (mean, std bars) beside the paper's (stars)."""
    fig, ax = plt.subplots(figsize=(9, 3.6))
    xs = np.arange(len(objects))
    for k, (mode, color) in enumerate(MODE_COLOURS):
        sel = peaks[peaks["mode"] == mode].set_index("object").reindex(objects)
        ax.bar(xs + (k - 0.5) * 0.35, sel["mean"], 0.35, yerr=sel["std"], color=color, label=mode)
    ax.plot(xs - 0.175, paper, "k*", ms=10, label="paper (hard)")
    ax.set_xticks(xs, objects, rotation=30, fontsize=7)
    ax.set_ylabel("peak holding force [N]")
    ax.set_yscale("log")
    ax.legend(fontsize=7)
    return fig


def quasi_static_figure(convergence: pd.DataFrame, regrasp: pd.DataFrame) -> Figure:
    """Peak holding force against pull speed; mean holding force of the regrasp measurements."""
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
    axes[0].semilogx(convergence["speed_m_s"] * 1e3, convergence["peak_force_N"], "o-")
    axes[0].set_xlabel("pull speed [mm/s]")
    axes[0].set_ylabel("peak holding force [N]")
    axes[0].set_title("70 mm cylinder, hard", fontsize=9)
    axes[1].plot(regrasp["protocol_time_s"] / 60, regrasp["holding_force_N"], "o-")
    axes[1].set_xlabel("protocol time [min]")
    axes[1].set_ylabel("mean holding force [N]")
    axes[1].set_title("40 mm cylinder, soft: regrasps", fontsize=9)
    axes[1].set_ylim(bottom=0)
    return fig


def fragile_peaks_figure(
    summary: pd.DataFrame, objects: Sequence[str], crush: Sequence[float]
) -> Figure:
    """Peak total contact force per object, soft and hard, against the crush force (Fig. 7)."""
    fig, ax = plt.subplots(figsize=(7, 3.6))
    xs = np.arange(len(objects))
    for k, (mode, color) in enumerate((("soft", "tab:blue"), ("hard", "tab:red"))):
        sel = summary[summary["mode"] == mode].set_index("object").reindex(objects)
        ax.bar(xs + (k - 0.5) * 0.35, sel["peak_max_N"], 0.35, color=color, label=f"{mode} peak")
    ax.hlines(crush, xs - 0.4, xs + 0.4, colors="k", linestyles="--", label="crush threshold")
    ax.set_xticks(xs, objects, fontsize=8)
    ax.set_yscale("log")
    ax.set_ylabel("peak total contact force [N]")
    ax.legend(fontsize=7)
    return fig
