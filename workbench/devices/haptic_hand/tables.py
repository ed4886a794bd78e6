"""Tidy tables of haptic-hand results, for the analyses in ``analyses/haptic_hand/``.

Each function turns rig results into the pandas frame an analysis writes; no simulation runs here.
"""

from __future__ import annotations

from collections.abc import Sequence

import pandas as pd

from workbench.devices.haptic_hand.rigs.calibration import WeightCalibration
from workbench.devices.haptic_hand.rigs.force_tracking import ForceTracking

__all__ = ["calibration_points_table", "force_tracking_table"]


def calibration_points_table(cal: WeightCalibration) -> pd.DataFrame:
    """The 003 Fig. 4 points: force_N, voltage_V and whether the eq. 4 fit used it."""
    return pd.DataFrame({"force_N": cal.force, "voltage_V": cal.voltage, "fitted": cal.used})


def force_tracking_table(results: Sequence[ForceTracking], duration: float) -> pd.DataFrame:
    """One row per run: reference [N], network or not, rise time [s], steady-state, RMS and
    sensor RMS errors [N], real-time factor of a ``duration`` [s] run."""
    return pd.DataFrame(
        [
            {
                "reference_N": result.reference,
                "network": result.with_network,
                "rise_time_s": result.rise_time,
                "steady_state_error_N": result.steady_state_error,
                "rms_error_N": result.rms_error,
                "sensor_rms_error_N": result.measured_rms_error,
                "real_time_factor": duration / result.wall_time,
            }
            for result in results
        ]
    )
