"""Figure builders of the SoftDelta analyses (001 §III-B, §III-C, §IV-A, §IV-B, §V).

Each builder returns a ``matplotlib.figure.Figure`` (no pyplot state, renders with Agg) from the
results of the device's modules: the stiffness maps (:mod:`.grasp_stiffness`), the static
displacement rig (:mod:`.rigs.displacement`), the minimum-jerk references (:mod:`.min_jerk_study`)
and the joint tracking (:mod:`.rigs.tracking`, :mod:`.joint_step_id`). Offsets in mm, angles in
deg or mrad as labelled.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from workbench.devices.softdelta.joint_step_id import JointModel, JointStepRecord
from workbench.devices.softdelta.min_jerk_study import LIMITED_DURATION, MinJerkStudy
from workbench.devices.softdelta.rigs.displacement import DisplacementResult
from workbench.devices.softdelta.rigs.tracking import IlcResult, PidResult

__all__ = [
    "plot_ilc_convergence",
    "plot_min_jerk_profiles",
    "plot_static_validation",
    "plot_step_identification",
    "plot_stiffness_maps",
    "plot_tracking",
]


def plot_stiffness_maps(table: pd.DataFrame, presets: Mapping[str, float]) -> Figure:
    """Horizontal eigenvalues and K_zz [N/m] over the 9 x 9 grid, one row per preset;
    ``table`` from :func:`~workbench.devices.softdelta.grasp_stiffness.preset_stiffness_maps`."""
    fig = Figure(figsize=(12, 7.5), layout="constrained")
    axes = fig.subplots(len(presets), 3, squeeze=False)
    extent = [-45, 45, -45, 45]
    fields = [
        ("lambda_xy_min_N_per_m", "min horizontal eigenvalue"),
        ("lambda_xy_max_N_per_m", "max horizontal eigenvalue"),
        ("Kzz_N_per_m", "K_zz"),
    ]
    for row, name in enumerate(presets):
        sub = table[table.preset == name]
        for col, (field, label) in enumerate(fields):
            ax = axes[row, col]
            img = ax.imshow(
                sub[field].to_numpy().reshape(9, 9), origin="lower", extent=extent, cmap="viridis"
            )
            ax.set_title(f"{name} (p = {presets[name]:g} rad): {label}", fontsize=9)
            ax.set_xlabel("dx [mm]")
            ax.set_ylabel("dy [mm]")
            fig.colorbar(img, ax=ax, label="N/m")
    return fig


def plot_static_validation(results: Mapping[str, DisplacementResult]) -> Figure:
    """Per preset: the P_n map (001 eq. 10), the forces holding each offset (plant black,
    K_C dx orange, x-y) and P_n against |dx| with the paper's values."""
    first = next(iter(results.values()))
    grid = first.commanded
    n_side = round(float(np.sqrt(len(grid))))
    half = float(np.abs(grid[:, 0]).max() * 1e3)
    fig = Figure(figsize=(14, 4.3 * len(results)), layout="constrained")
    axes = fig.subplots(len(results), 3, squeeze=False)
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
        # 001 §IV-B: P_n mean 1.24 N, peak 3.74 N at |dx| = 57 mm
        ax.axhline(1.24, color="tab:red", ls="--", lw=1, label="paper mean 1.24 N")
        ax.plot([57.0], [3.74], "*", color="tab:red", ms=10, label="paper peak 3.74 N")
        ax.set_xlabel("|dx| [mm]")
        ax.set_ylabel("P_n [N]")
        ax.set_title(f"{name}: model error vs displacement", fontsize=9)
        ax.legend(fontsize=8)
    return fig


def plot_min_jerk_profiles(study: MinJerkStudy) -> Figure:
    """The 001 §IV-A cycle, then q, v, a of the quintic and the three QPs."""
    T, v_lim = study.duration, study.v_limit
    fig = Figure(figsize=(16, 3.8), layout="constrained")
    axes = fig.subplots(1, 4)
    cycle = study.cycle
    tc = np.linspace(cycle.start_time(), cycle.end_time(), 701)
    axes[0].plot(tc, cycle.vector_values(tc)[0], "k")
    axes[0].set_title("001 §IV-A cycle: down 1.5 s, back 1.5 s", fontsize=9)
    axes[0].set_xlabel("t [s]")
    axes[0].set_ylabel("q [rad]")
    curves = (
        ("quintic", study.stroke.trajectory, T, "k", "-"),
        ("QP, no limit", study.unconstrained.trajectory, T, "tab:cyan", "--"),
        (
            f"QP, |v| <= {v_lim:.2f} rad/s",
            study.limited.trajectory,
            LIMITED_DURATION,
            "tab:orange",
            "-",
        ),
        ("QP, via-point", study.via.trajectory, T, "tab:purple", "-"),
    )
    for ax, order, label in zip(
        axes[1:], (0, 1, 2), ("q [rad]", "v [rad/s]", "a [rad/s^2]"), strict=True
    ):
        for name, traj, end, colour, style in curves:
            x = np.linspace(0.0, end, 401)
            curve = traj if order == 0 else traj.derivative(order)
            ax.plot(x, curve.vector_values(x)[0], style, color=colour, label=name)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(label)
    axes[1].plot([0.5 * T], [study.via_q], "o", color="tab:purple")
    axes[2].axhline(v_lim, color="tab:orange", ls=":", lw=1)
    axes[2].axhline(-v_lim, color="tab:orange", ls=":", lw=1)
    axes[1].legend(fontsize=7)
    return fig


def plot_ilc_convergence(ilc: IlcResult, pid: PidResult) -> Figure:
    """Tracking RMS and max |e| [mrad] per ILC iteration (log), the PID's RMS as a line."""
    it = np.arange(len(ilc.rms))
    fig = Figure(figsize=(6.0, 3.6))
    ax = fig.subplots()
    ax.semilogy(it, 1e3 * ilc.rms, "o-", label="ILC RMS")
    ax.semilogy(it, 1e3 * ilc.max_error, "s--", label="ILC max |e|")
    ax.axhline(1e3 * pid.rms, color="tab:red", ls=":", label="IK + PID RMS")
    ax.set_xlabel("ILC iteration t")
    ax.set_ylabel("joint tracking error [mrad]")
    ax.legend(fontsize=8)
    return fig


def plot_tracking(ilc: IlcResult, pid: PidResult) -> Figure:
    """Joint 1 reference and response [deg]: ILC first and last iteration, IK + PID."""
    fig = Figure(figsize=(7.0, 5.2))
    axes = fig.subplots(2, 1, sharex=True)
    t = ilc.first.time
    axes[0].plot(t, np.degrees(ilc.first.q_ref[:, 0]), "k", lw=2, label="reference q^")
    for trial, label in (
        (ilc.first, "ILC iteration 0"),
        (ilc.last, f"ILC iteration {len(ilc.rms) - 1}"),
        (pid.trial, "IK + PID"),
    ):
        axes[0].plot(t, np.degrees(trial.q[:, 0]), lw=1, label=label)
        axes[1].plot(t, np.degrees(trial.error[:, 0]), lw=1, label=label)
    axes[0].set_ylabel("joint 1 angle [deg]")
    axes[1].set_ylabel("error q^ - q [deg]")
    axes[1].set_xlabel("time [s]")
    axes[0].legend(fontsize=7)
    return fig


def plot_step_identification(model: JointModel, rec: JointStepRecord) -> Figure:
    """The step response [mrad] of leg 1 and the identified model's (001 §III-C)."""
    fig = Figure(figsize=(6.0, 3.4))
    ax = fig.subplots()
    ax.plot(rec.time, 1e3 * (rec.q - rec.q_op), label="plant (leg 1)")
    ax.plot(rec.time, 1e3 * model.step_response(rec.time, rec.du), "--", label="identified model")
    ax.set_xlabel("time since step [s]")
    ax.set_ylabel("q - q_op [mrad]")
    ax.legend(fontsize=8)
    return fig
