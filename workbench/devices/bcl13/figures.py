"""Figures of the BCL-13 analyses (matplotlib, Agg): one function per figure, returning it.

The analyses in ``analyses/bcl13/`` compute, compare and caption; these functions only draw what
they are given (results of the rigs, tables of :mod:`workbench.devices.bcl13.tables`).
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from workbench.devices.bcl13.params.hand import joint_labels
from workbench.devices.bcl13.rigs.filtering import FIG8_CHANNEL, FilterStudy
from workbench.devices.bcl13.rigs.grasp import SLIP_LIMIT, GraspResult
from workbench.devices.bcl13.rigs.teleop import TeleopLog
from workbench.devices.bcl13.systems.supervisor import MODE_NAMES

__all__ = [
    "FINGER_JOINTS",
    "finger_tracking_figure",
    "grasps_figure",
    "kalman_filter_figure",
    "pressure_and_valves_figure",
    "tracking_success_figure",
]

#: The four digits of 002 Fig. 9 and their B-order joint indices.
FINGER_JOINTS = (
    ("thumb", (0, 1, 2)),
    ("index", (3, 4, 5)),
    ("middle", (6, 7, 8)),
    ("ring", (9, 10, 11)),
)


def finger_tracking_figure(log: TeleopLog) -> Figure:
    """002 Fig. 9: mapped (raw), commanded (filtered) and achieved angle of each finger joint."""
    labels = joint_labels()
    deg = np.degrees
    fig, axes = plt.subplots(4, 3, figsize=(12, 9), sharex=True)
    for row, (finger, joints) in enumerate(FINGER_JOINTS):
        for col, j in enumerate(joints):
            ax = axes[row, col]
            ax.plot(
                log.time, deg(log.command[:, j]), color="tab:orange", lw=0.6, label="mapped (raw)"
            )
            ax.plot(log.time, deg(log.filtered[:, j]), color="tab:blue", lw=1.0, label="commanded")
            ax.plot(log.time, deg(log.angle[:, j]), color="k", lw=1.0, label="achieved")
            ax.set_title(f"{finger} {labels[j]}", fontsize=8)
            if col == 0:
                ax.set_ylabel("angle [deg]")
    axes[0, 0].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    return fig


def pressure_and_valves_figure(log: TeleopLog, joints: Sequence[int] = (3, 4, 5, 12)) -> Figure:
    """Supervisor mode, measured vs reference pressure of ``joints`` (B order, 0-based) and the
    26 valves' activity (002 Fig. 4)."""
    labels = joint_labels()
    fig, (ax1, ax2, ax3) = plt.subplots(3, 1, figsize=(11, 8), sharex=True,
                                        gridspec_kw={"height_ratios": [1, 2, 2]})  # fmt: skip
    ax1.step(log.time, log.mode, where="post", color="k")
    ax1.set_yticks(sorted(MODE_NAMES), [MODE_NAMES[m] for m in sorted(MODE_NAMES)], fontsize=7)
    ax1.set_title("supervisor mode", fontsize=9)
    for j in joints:
        line = ax2.plot(log.time, log.measured_pressure[:, j] / 1e3, lw=0.9, label=labels[j])[0]
        ax2.plot(log.time, log.pressure_reference[:, j] / 1e3, ls="--", lw=0.7,
                 color=line.get_color())  # fmt: skip
    ax2.axhline(log.max_pressure / 1e3, color="r", lw=0.8, label="bearable pressure")
    ax2.axhline(log.pressure_limit / 1e3, color="r", ls=":", lw=0.8, label="saturation limit")
    ax2.set_ylabel("pressure [kPa]")
    ax2.legend(fontsize=7, ncol=3)
    n = log.valve_command.shape[1] // 2
    for j in range(n):
        on_in = log.valve_command[:, j] > 0.5
        on_ex = log.valve_command[:, n + j] > 0.5
        ax3.plot(
            log.valve_time[on_in], np.full(on_in.sum(), j + 0.15), "|", ms=3, color="tab:green"
        )
        ax3.plot(log.valve_time[on_ex], np.full(on_ex.sum(), j - 0.15), "|", ms=3, color="tab:red")
    ax3.set_yticks(range(n), labels, fontsize=7)
    ax3.set_title("valve activity: inlet (green) / exhaust (red) open", fontsize=9)
    ax3.set_xlabel("time [s]")
    return fig


def kalman_filter_figure(study: FilterStudy, sweep: pd.DataFrame, paper_sigma2: float) -> Figure:
    """002 Fig. 8: raw vs filtered vs true angle, and the sigma^2 sweep's noise-lag trade-off
    (``sweep``: :func:`workbench.devices.bcl13.tables.sigma2_sweep_table`)."""
    deg = np.degrees
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 3.8), gridspec_kw={"width_ratios": [2, 1]})
    ax.plot(study.time, deg(study.raw), ".", ms=2.5, color="tab:orange", label="tracked (raw)")
    ax.plot(study.time, deg(study.filtered), color="tab:blue", lw=1.2, label="Kalman filtered")
    ax.plot(study.time, deg(study.truth), "k--", lw=0.8, label="true angle (synthetic)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{FIG8_CHANNEL} middle-finger PIP angle [deg]")
    ax.legend(fontsize=8)
    ax2.plot(sweep.lag_s * 1e3, deg(sweep.noise_rad), "o-", color="tab:gray")
    for r in sweep.itertuples():
        ax2.annotate(f"{r.sigma2:g}", (r.lag_s * 1e3, deg(r.noise_rad)), fontsize=7,
                     xytext=(3, 3), textcoords="offset points")  # fmt: skip
    paper = sweep[sweep.sigma2 == paper_sigma2]
    ax2.plot(
        paper.lag_s * 1e3, deg(paper.noise_rad), "o", color="tab:blue", label="paper's sigma^2"
    )
    ax2.axhline(deg(study.noise_raw), color="tab:orange", ls=":", label="raw")
    ax2.set_xlabel("lag behind the true angle [ms]")
    ax2.set_ylabel("RMS error while still [deg]")
    ax2.set_title("sigma^2 sweep (R = 0.1)", fontsize=9)
    ax2.legend(fontsize=7)
    return fig


def tracking_success_figure(
    table: pd.DataFrame, panels: Sequence[tuple[str, str, str, str]]
) -> Figure:
    """002 Fig. 7: the success rate (circle size, % annotated) per test point of each of
    ``panels`` ((panel, pose, hand, palm); ``table``: one row per panel and point)."""
    fig, axes = plt.subplots(1, 4, figsize=(14, 3.6), sharey=True)
    for ax, (panel, pose, hand, palm) in zip(axes, panels, strict=True):
        rows = table[table.panel == panel]
        x, y, rate = rows.x_m.to_numpy(), rows.y_m.to_numpy(), rows.success.to_numpy()
        ax.scatter(x * 100, y * 100, s=40 + 900 * rate,
                   c=rate, cmap="viridis", vmin=0, vmax=1, edgecolor="k")  # fmt: skip
        for xi, yi, r in zip(x, y, rate, strict=True):
            ax.annotate(f"{100 * r:.0f}", (xi * 100, yi * 100), ha="center", va="center",
                        fontsize=6, color="w" if r < 0.5 else "k")  # fmt: skip
        ax.set_title(f"({panel}) {pose}, {hand} hand, palm {palm}", fontsize=8)
        ax.set_xlabel("x [cm]")
        ax.set_xlim(-28, 28)
        ax.set_ylim(-16, 16)
    axes[0].set_ylabel("y [cm]")
    return fig


def grasps_figure(traces: Sequence[tuple[str, str, GraspResult]], first: pd.DataFrame) -> Figure:
    """The object's height after it is let go (``traces``: (label, gesture, result)) and the
    hand's net force on it just before, in the palm frame (``first``: the grasps table of one
    seed)."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4))
    for label, gesture, result in traces:
        log = result.log
        assert log.object_position is not None
        t = log.time - result.release_time
        sink = log.object_position[:, 2] - np.interp(result.release_time, log.time,
                                                     log.object_position[:, 2])  # fmt: skip
        keep = (t > -1.0) & (t < 0.6)
        ax1.plot(t[keep], 1e3 * sink[keep], label=f"{label} ({gesture})")
    ax1.axvline(0.0, color="k", lw=0.8)
    ax1.axhline(-1e3 * SLIP_LIMIT, color="r", ls=":", lw=0.8, label="held limit")
    ax1.set_xlabel("time after the object is let go [s]")
    ax1.set_ylabel("object height change [mm]")
    ax1.set_ylim(-300, 20)
    ax1.legend(fontsize=7)
    x = np.arange(len(first))
    for k, (axis, color) in enumerate((("x", "tab:red"), ("y", "tab:green"), ("z", "tab:blue"))):
        ax2.bar(x + (k - 1) * 0.25, first[f"hand_force_{axis}_N"], width=0.25, color=color,
                label=f"{axis}_P")  # fmt: skip
    ax2.set_xticks(x, [f"{o}\n({g})" for o, g in zip(first.object, first.gesture, strict=True)],
                   fontsize=6)  # fmt: skip
    ax2.set_ylabel("hand's net force on the object before release [N]")
    ax2.axhline(0.0, color="k", lw=0.6)
    ax2.legend(fontsize=7)
    return fig
