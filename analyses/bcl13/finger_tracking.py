"""BCL-13: commanded vs achieved joint angles per finger, pressures and valves (002 Fig. 9, 5, 4).

Thin script: a synthetic gesture recording (``workbench.devices.bcl13.rigs.teleop.DEMO_SCRIPT``:
thumbs-up start, open/close, index-middle, fist, second hand = stop) through the whole pipeline
of ``workbench.devices.bcl13.diagram`` (supervisor, Table I mapping, Kalman filter, 13 pressure
loops, plant); figures and tables in ``workbench.devices.bcl13.figures`` and ``.tables``.
"""

from __future__ import annotations

import numpy as np

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.bcl13 import figures, tables
from workbench.devices.bcl13.rigs.teleop import DEMO_SCRIPT, demo_recording, run_teleoperation
from workbench.devices.bcl13.systems.supervisor import STOPPED

NAME = "bcl13-finger-tracking"
TITLE = "BCL-13: per-finger tracking of the commanded joint angles, pressures and valves"
REPRODUCES = "002 Fig. 9 (finger motion tracking), Fig. 4/5 (pressure loops), §II-D (supervisor)"
DESCRIPTION = "Demo gestures through supervisor, mapping, Kalman filter and 13 pressure loops."
ORDER = 81


def run(run: Run) -> None:
    syn = demo_recording(seed=run.seed)
    log = run_teleoperation(syn.recording)  # the whole demo, quick too (fist and stop included)
    run.record_params("demo", {"script": DEMO_SCRIPT, "duration_s": log.duration})
    deg = np.degrees
    run.figure(figures.finger_tracking_figure(log), "fig9_finger_tracking",
               "Commanded (Kalman-filtered Table I mapping) vs achieved joint angles of the four "
               "fingers (002 Fig. 9); the robot follows only in TRACKING (and FIST).")  # fmt: skip
    run.figure(figures.pressure_and_valves_figure(log), "pressure_and_valves",
               "Supervisor mode, measured vs reference pressures (index B-4..B-6, opposition "
               "B-13) and the 26 solenoid valves (002 Fig. 4).")  # fmt: skip
    rms = log.tracking_rms()
    lag = log.tracking_lag()
    run.table(tables.joint_tracking_table(log), "joint_tracking",
              "Per joint: tracking RMS and lag in TRACKING, valve openings, peak chamber "
              "pressure, pressure held in FIST.")  # fmt: skip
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
    raise SystemExit(main(NAME))
