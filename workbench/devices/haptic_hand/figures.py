"""Figures of the haptic-hand analyses (matplotlib, Agg): one function per figure, returning it.

The analyses in ``analyses/haptic_hand/`` compute, compare and caption; these functions only draw
what they are given (results of the calibration and force-tracking rigs and the motor network).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from workbench.devices.haptic_hand.motor_model import MotorModel
from workbench.devices.haptic_hand.params.sensors import voltage_from_force
from workbench.devices.haptic_hand.rigs.calibration import LeverData, WeightCalibration
from workbench.devices.haptic_hand.rigs.force_tracking import STEP_TIME, ForceTracking

__all__ = [
    "calibration_figure",
    "force_tracking_figure",
    "lever_data_figure",
    "network_figure",
]


def calibration_figure(cal: WeightCalibration) -> Figure:
    """003 Fig. 4: calibration points (dead-zone points marked), the fitted eq. 4 and the
    paper's eq. 4 the sensor model follows."""
    f = np.linspace(0.0, 18.0, 200)
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.plot(cal.force[cal.used], cal.voltage[cal.used], "gD", label="weights (simulated)")
    ax.plot(cal.force[~cal.used], cal.voltage[~cal.used], "kx", label="in the 2 N dead zone")
    ax.plot(f, np.polyval(cal.coefficients, f), "r-", label="fitted eq. 4")
    ax.plot(f, [voltage_from_force(x) for x in f], "k:", lw=1, label="model (paper's eq. 4)")
    ax.set_xlabel("force [N]")
    ax.set_ylabel("voltage [V]")
    ax.legend(fontsize=8)
    return fig


def lever_data_figure(data: LeverData) -> Figure:
    """003 Fig. 6: the sensor-derived torque and the step current of the lever rig."""
    fig, ax1 = plt.subplots(figsize=(8, 3.5))
    ax1.plot(data.time, data.torque_measured, ".", ms=1.5, color="tab:blue", label="torque F L")
    ax1.set_xlabel("time [s]")
    ax1.set_ylabel("torque [N m]", color="tab:blue")
    ax2 = ax1.twinx()
    ax2.plot(data.time, data.current, "-", lw=0.8, color="tab:orange", label="current")
    ax2.set_ylabel("current [A]", color="tab:orange")
    return fig


def network_figure(data: LeverData, model: MotorModel) -> Figure:
    """003 Fig. 7: true current vs the network's and the linear tau = K I prediction on the
    test split, in time order."""
    test = model.test_index
    order = np.argsort(data.time[test])
    fig, ax = plt.subplots(figsize=(8, 3.5))
    t_test = data.time[test][order]
    ax.plot(t_test, data.current[test][order], "-", color="tab:blue", lw=1, label="true current")
    predicted = model.current(data.torque_measured[test][order])
    ax.plot(t_test, predicted, "-", color="tab:orange", lw=0.8, label="network")
    linear = model.linear_current(data.torque_measured[test][order])
    ax.plot(t_test, linear, ":", color="k", lw=0.8, label="tau = K I")
    ax.set_xlabel("time [s] (test samples)")
    ax.set_ylabel("current [A]")
    ax.legend(fontsize=8)
    return fig


def force_tracking_figure(
    with_net: ForceTracking, without: ForceTracking, reference: float
) -> Figure:
    """003 Fig. 9/10: sensor reading and true pad force of finger 0 against the desired force
    ``reference`` [N], with the network feedforward (left) and the PID alone (right)."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6), sharey=True)
    panels = ((axes[0], with_net, "network + PID"), (axes[1], without, "PID only"))
    for ax, result, label in panels:
        ax.plot(result.time, result.measured[:, 0], color="tab:orange", lw=0.8,
                label="sensor reading (finger 0)")  # fmt: skip
        ax.plot(result.time, result.force[:, 0], color="tab:blue", lw=1.2,
                label="true pad force (finger 0)")  # fmt: skip
        ref = np.where(result.time >= STEP_TIME, reference, 0.0)
        ax.plot(result.time, ref, "k--", lw=1, label="desired force")
        ax.set_title(f"{label}", fontsize=9)
        ax.set_xlabel("time [s]")
    axes[0].set_ylabel("force [N]")
    axes[0].legend(fontsize=7)
    return fig
