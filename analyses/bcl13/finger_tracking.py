"""BCL-13: commanded vs achieved joint angles per finger, pressures and valves (002 Fig. 9, 5, 4).

Thin script: a synthetic gesture recording (``workbench.devices.bcl13.rigs.teleop.DEMO_SCRIPT``:
thumbs-up
start, open/close, index-middle, fist, second hand = stop) through the whole pipeline of
``workbench.devices.bcl13.diagram`` (supervisor, Table I mapping, Kalman filter, 13 pressure loops,
plant).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.bcl13.params.hand import FINGER_OF_JOINT, joint_labels
from workbench.devices.bcl13.rigs.teleop import DEMO_SCRIPT, demo_recording, run_teleoperation
from workbench.devices.bcl13.systems.supervisor import MODE_NAMES, STOPPED

NAME = "bcl13-finger-tracking"
TITLE = "BCL-13: per-finger tracking of the commanded joint angles, pressures and valves"
REPRODUCES = "002 Fig. 9 (finger motion tracking), Fig. 4/5 (pressure loops), §II-D (supervisor)"
DESCRIPTION = "Demo gestures through supervisor, mapping, Kalman filter and 13 pressure loops."
ORDER = 81

_FINGERS = (
    ("thumb", (0, 1, 2)),
    ("index", (3, 4, 5)),
    ("middle", (6, 7, 8)),
    ("ring", (9, 10, 11)),
)


def run(run: Run) -> None:
    syn = demo_recording(seed=run.seed)
    log = run_teleoperation(syn.recording)  # the whole demo, quick too (fist and stop included)
    run.record_params("demo", {"script": DEMO_SCRIPT, "duration_s": log.duration})
    labels = joint_labels()
    deg = np.degrees
    fig, axes = plt.subplots(4, 3, figsize=(12, 9), sharex=True)
    for row, (finger, joints) in enumerate(_FINGERS):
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
    run.figure(fig, "fig9_finger_tracking",
               "Commanded (Kalman-filtered Table I mapping) vs achieved joint angles of the four "
               "fingers (002 Fig. 9); the robot follows only in TRACKING (and FIST).")  # fmt: skip
    plt.close(fig)

    fig, (ax1, ax2, ax3) = plt.subplots(3, 1, figsize=(11, 8), sharex=True,
                                        gridspec_kw={"height_ratios": [1, 2, 2]})  # fmt: skip
    ax1.step(log.time, log.mode, where="post", color="k")
    ax1.set_yticks(sorted(MODE_NAMES), [MODE_NAMES[m] for m in sorted(MODE_NAMES)], fontsize=7)
    ax1.set_title("supervisor mode", fontsize=9)
    for j in (3, 4, 5, 12):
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
    run.figure(fig, "pressure_and_valves",
               "Supervisor mode, measured vs reference pressures (index B-4..B-6, opposition "
               "B-13) and the 26 solenoid valves (002 Fig. 4).")  # fmt: skip
    plt.close(fig)

    rms = log.tracking_rms()
    lag = log.tracking_lag()
    switches = log.valve_switches()
    table = pd.DataFrame(
        {
            "joint": labels,
            "finger": FINGER_OF_JOINT,
            "tracking_rms_deg": deg(rms),
            "lag_s": lag,
            "inlet_openings": switches[:, 0],
            "exhaust_openings": switches[:, 1],
            "max_pressure_kPa": log.chamber_pressure.max(axis=0) / 1e3,
            "fist_pressure_kPa": log.fist_pressure() / 1e3,
        }
    )
    run.table(table, "joint_tracking", "Per joint: tracking RMS and lag in TRACKING, valve "
              "openings, peak chamber pressure, pressure held in FIST.")  # fmt: skip
    run.compare(
        quantity="peak chamber pressure over the run",
        measured=float(log.chamber_pressure.max()) / 1e3,
        paper=log.max_pressure / 1e3,
        unit="kPa",
        kind="at_most",
        role="reproduced",
        source="002 §II-C: the saturation filter keeps the pressure within the bearable range "
        "(bearable pressure 150 kPa: workbench ASSUMPTION, params.bcl13)",
    )
    run.metric("worst joint tracking RMS in TRACKING [deg]", float(deg(rms.max())))
    run.metric(
        "median lag of the achieved behind the commanded angle [s]", float(np.nanmedian(lag))
    )
    run.metric("saturation filter limit [kPa]", log.pressure_limit / 1e3)
    run.metric("real-time factor", log.duration / log.wall_time)
    if np.any(log.mode == STOPPED):
        stop = np.flatnonzero(log.mode == STOPPED)
        settled = log.chamber_pressure[stop[-1]]
        run.metric("chamber pressure at the end of the stop [kPa]", float(settled.max()) / 1e3)
        run.compare(
            quantity="largest chamber pressure at the end of the two-hand stop",
            measured=float(settled.max()) / 1e3,
            paper=0.0,
            unit="kPa",
            kind="approx",
            tolerance=1.0,
            role="reproduced",
            source="002 §II-D: 'the system will automatically stop and set all hand joints' "
            "pressure to zero'",
        )
    run.note(
        "Commanded = the Kalman-filtered Table I mapping sent as the pressure reference through "
        "the static joint relation p = k (theta - rest) / kappa (open loop in angle, as 002; "
        "position feedback is the paper's future work). The paper shows Fig. 9 without numbers; "
        f"the model tracks with RMS {deg(rms.min()):.1f}-{deg(rms.max()):.1f} deg and a "
        f"{np.nanmedian(lag) * 1e3:.0f} ms median lag."
    )


if __name__ == "__main__":
    main(NAME)
