"""The fabric hand's figures (matplotlib, Agg): Fig. 7, 8A-D and 9 of 000 and the closed loop.

One function per figure of ``analyses/ffa_hand/``; each takes the numbers the analysis already
has (tables, sweep results, trial recordings) and returns the Figure, which the analysis saves
with its caption. Nothing here is compared with the paper.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from workbench.devices.ffa_hand.rigs.bending import PAPER_BENDING_ANGLE, bending_rig
from workbench.devices.ffa_hand.rigs.dataset import PRESSURES_KPA
from workbench.devices.ffa_hand.rigs.finger_pull import PAPER_MAX_FORCE
from workbench.devices.ffa_hand.rigs.grasp_lift import GraspLiftResult

__all__ = [
    "bending_figure",
    "closed_loop_figure",
    "example_traces_figure",
    "fig9_figure",
    "hand_pull_figure",
    "single_pull_figure",
    "success_figure",
]

_DEG = math.pi / 180.0
#: Shading of the grip-state labels: shifting orange, slipping red.
_LABEL_COLOURS = {0: "#d9f0d3", 1: "#fee8c8", 2: "#fcbba1"}


# --- ffa-characterisation (000 Fig. 8) ----------------------------------------------------------


def bending_figure(rig: Any, settle: Any) -> plt.Figure:
    """Fig. 8A: the calibrated model (fine grid), the Drake chain, the virtual rig and the
    printed angles; ``rig`` a :func:`~workbench.devices.ffa_hand.rigs.bending.bending_rig`
    result, ``settle`` a :func:`~workbench.devices.ffa_hand.rigs.bending.drake_settle` one."""
    fig, ax = plt.subplots(figsize=(6, 4))
    fine = np.linspace(0.0, 120e3, 121)
    fine_model = bending_rig(pressures=fine, samples=1, noise_deg=0.0).model
    ax.plot(fine / 1e3, fine_model / _DEG, "k-", lw=1, label="model (calibrated on 0/75/120)")
    ax.plot(rig.pressures / 1e3, settle.tip_angle / _DEG, "bs", mfc="none", label="Drake chain")
    ax.errorbar(rig.pressures / 1e3 + 1.0, rig.mean / _DEG, yerr=rig.std / _DEG, fmt="o",
                color="tab:blue", ms=4, capsize=3, label="virtual rig (3 samples)")  # fmt: skip
    pm = np.array([p for p in PAPER_BENDING_ANGLE]) / 1e3
    mv = np.array([v[0] for v in PAPER_BENDING_ANGLE.values()]) / _DEG
    sv = np.array([v[1] for v in PAPER_BENDING_ANGLE.values()]) / _DEG
    ax.errorbar(pm - 1.0, mv, yerr=np.nan_to_num(sv), fmt="D", color="tab:red", ms=5, capsize=3,
                label="000 (printed)")  # fmt: skip
    ax.set_xlabel("pressure [kPa]")
    ax.set_ylabel("bending angle [deg]")
    ax.legend(fontsize=7)
    ax.set_title("Fig. 8A: FFA bending angle (30/60/90 kPa: predictions)", fontsize=9)
    return fig


def single_pull_figure(
    chamber: np.ndarray, peaks: np.ndarray, fit: Any, results: Sequence[Mapping[str, Any]]
) -> plt.Figure:
    """Fig. 8B: peak force [N] vs chamber pressure [Pa] with the exponential ``fit`` (or None)
    and the force-extension curves of the sweep ``results`` (:func:`...finger_pull.pull_trial`)."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    ax1.plot(chamber / 1e3, peaks, "o-", label="model (peak force)")
    if fit is not None:
        grid = np.linspace(0.0, 120e3, 100)
        ax1.plot(grid / 1e3, fit(grid), "k:", lw=1, label="best a(e^{bp} - 1)")
    ax1.errorbar([120], [PAPER_MAX_FORCE[0]], yerr=[PAPER_MAX_FORCE[1]], fmt="D", color="tab:red",
                 capsize=3, label="000 (120 kPa, calibrated)")  # fmt: skip
    ax1.set_xlabel("chamber pressure [kPa]")
    ax1.set_ylabel("maximum resistive grip force [N]")
    ax1.legend(fontsize=7)
    for r in results:
        ax2.plot(1e3 * np.asarray(r["curve_extension_m"]), r["curve_force_N"], lw=0.8,
                 label=f"{r['pressure_reference_Pa'] / 1e3:g} kPa")  # fmt: skip
    ax2.set_xlabel("crosshead extension [mm]")
    ax2.set_ylabel("load-cell force [N]")
    ax2.legend(fontsize=7)
    fig.suptitle("Fig. 8B: single-FFA pull test (50 mm cylinder, 8 mm/s)", fontsize=9)
    return fig


def hand_pull_figure(
    by_case: Mapping[tuple[str, float], Mapping[str, Any]], table: pd.DataFrame
) -> plt.Figure:
    """Fig. 8C-D: the force-extension curves per (grip, diameter [m]) and the peak forces of
    ``table`` (columns grip, diameter_mm, peak_force_N, paper_N, paper_spread_N)."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for (grip, d), r in sorted(by_case.items()):
        ax1.plot(1e3 * np.asarray(r["curve_extension_m"]), r["curve_force_N"], lw=0.8,
                 label=f"{grip}, {d * 1e3:.0f} mm")  # fmt: skip
    ax1.set_xlabel("crosshead extension [mm]")
    ax1.set_ylabel("load-cell force [N]")
    ax1.legend(fontsize=7)
    rows = table.to_dict(orient="records")
    x = np.arange(len(rows))
    ax2.bar(x - 0.2, table.peak_force_N, 0.4, label="model")
    ax2.bar(x + 0.2, table.paper_N, 0.4, yerr=table.paper_spread_N, capsize=3, label="000")
    ax2.set_xticks(x, [f"{r['grip']}\n{r['diameter_mm']:.0f} mm" for r in rows], fontsize=7)
    ax2.set_ylabel("maximum resistive grip force [N]")
    ax2.legend(fontsize=7)
    fig.suptitle("Fig. 8C-D: hand pull tests at 120 kPa (held-out predictions)", fontsize=9)
    return fig


# --- ffa-dataset (000 Fig. 7) -------------------------------------------------------------------


def success_figure(table: pd.DataFrame) -> plt.Figure:
    """Fig. 7: success rate per object and pressure (the rows of
    :func:`~workbench.devices.ffa_hand.rigs.dataset.success_table`)."""
    objects = sorted(table.object.unique())
    fig, ax = plt.subplots(figsize=(12, 3.6))
    n = len(PRESSURES_KPA)
    width = 0.8 / n
    x = np.arange(len(objects))
    for k, p in enumerate(PRESSURES_KPA):
        rows = table[table.pressure_kpa == p].set_index("object").reindex(objects)
        offset = (k - (n - 1) / 2) * width
        ax.bar(x + offset, 100 * rows.success_rate, width=width, label=f"{p} kPa")
    names = table.drop_duplicates("object").set_index("object").name.reindex(objects)
    ax.set_xticks(x, [f"{o}\n{n.replace('_', ' ')}" for o, n in names.items()], fontsize=6)
    ax.set_ylabel("grasp-and-lift success [%]")
    ax.set_ylim(0, 105)
    ax.legend(fontsize=7, ncol=3)
    return fig


def example_traces_figure(examples: Sequence[tuple[str, Mapping[str, Any]]]) -> plt.Figure:
    """Taxel voltages, IMU and chamber pressures of (title, trial result) pairs, the samples
    labelled shifting or slipping shaded."""
    fig, axes = plt.subplots(3, len(examples), figsize=(6 * len(examples), 7), squeeze=False)
    for col, (title, res) in enumerate(examples):
        t = np.asarray(res["time"])
        labels = np.asarray(res["label"])
        for ax in axes[:, col]:
            for k in range(len(t) - 1):
                if labels[k] != 0:
                    ax.axvspan(t[k], t[k + 1], color=_LABEL_COLOURS[int(labels[k])], lw=0)
        v = np.asarray(res["taxel_voltage"])
        for i in range(v.shape[1]):
            axes[0, col].plot(t, v[:, i], lw=0.7)
        axes[0, col].set_ylabel("taxel voltage [V]")
        axes[0, col].set_title(title, fontsize=8)
        a = np.asarray(res["imu_accel"])
        for i, axis in enumerate("xyz"):
            axes[1, col].plot(t, a[:, i], lw=0.8, label=f"A_{axis}")
        axes[1, col].set_ylabel("IMU specific force [m/s^2]")
        axes[1, col].legend(fontsize=6)
        axes[2, col].plot(t, np.asarray(res["chamber_pressure"]) / 1e3, lw=0.8)
        axes[2, col].set_ylabel("chamber pressure [kPa]")
        axes[2, col].set_xlabel("time [s]")
    return fig


# --- grip-state-networks (000 Fig. 9, the closed loop) ------------------------------------------


def fig9_figure(
    cells: pd.DataFrame,
    objects: Sequence[int],
    references: tuple[int, int],
    networks: Sequence[str],
) -> plt.Figure:
    """Fig. 9 A-F: accuracy [%] per query object, bars per network (mean over seeds), a panel
    per pressure (columns) and reference (rows); the LSTM's cells carry reference 0."""
    mean = cells.groupby(["network", "object", "pressure_kpa", "reference"]).accuracy.mean()
    fig, axes = plt.subplots(2, len(PRESSURES_KPA), figsize=(15, 6), squeeze=False, sharey=True)
    width = 0.8 / len(networks)
    x = np.arange(len(objects))
    letters = "ABCDEF"
    for i, ref in enumerate(references):
        for j, p in enumerate(PRESSURES_KPA):
            ax = axes[i, j]
            for k, net in enumerate(networks):
                r = 0 if net == "lstm" else ref  # the LSTM has no reference: same in both rows
                acc = [100 * mean.get((net, o, p, r), np.nan) for o in objects]
                ax.bar(x + (k - 1) * width, acc, width=width, label=net)
            ax.set_title(f"{letters[3 * i + j]}: {p} kPa, reference object {ref}", fontsize=8)
            ax.set_xticks(x, [str(o) for o in objects], fontsize=6)
            ax.set_ylim(0, 105)
            if j == 0:
                ax.set_ylabel("accuracy [%]")
            if i == 1:
                ax.set_xlabel("query object")
    axes[0, 0].legend(fontsize=7, ncol=3)
    return fig


def closed_loop_figure(
    traces: Mapping[tuple[int, str], GraspLiftResult],
    number: int,
    conditions: Sequence[tuple[str, int, bool, str]],
) -> plt.Figure:
    """Object ``number``'s rise, supply set point and chamber pressure, and the LSTM's
    predicted grip state, per (condition, start pressure [kPa], feedback, on_slip)."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for condition, p_kpa, feedback, _ in conditions:
        r = traces[(number, condition)]
        z = 1e3 * (r.object_position[:, 2] - r.object_position[0, 2])
        (line,) = axes[0].plot(r.time, z, label=condition)
        sp = r.supply_set_point
        setpoint = np.full(r.time.size, p_kpa * 1e3) if sp is None else sp
        axes[1].plot(r.time, setpoint / 1e3, color=line.get_color(), ls="--", lw=0.8)
        axes[1].plot(r.time, r.chamber_pressure.max(axis=1) / 1e3, color=line.get_color())
        if feedback:  # the first feedback trace wide and pale, so one on top leaves it seen
            first = condition == conditions[1][0]
            axes[2].step(
                r.time,
                r.grip_state,
                where="post",
                color=line.get_color(),
                lw=4 if first else 1.5,
                alpha=0.45 if first else 1.0,
            )
    open_loop = traces[(number, conditions[0][0])]
    lift_start = open_loop.time[np.argmax(open_loop.phase == 1)]
    for ax in axes:
        ax.axvline(lift_start, color="k", ls=":", lw=0.8)
    axes[0].set_ylabel("object rise [mm]")
    axes[0].legend(fontsize=7)
    axes[1].set_ylabel("pressure [kPa]\n(dashed: set point)")
    axes[2].set_ylabel("predicted state")
    axes[2].set_yticks([-1, 0, 1, 2], ["window filling", "stable", "shifting", "slipping"])
    axes[2].set_xlabel("time [s]")
    return fig
