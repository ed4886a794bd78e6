"""Tidy tables of BCL-13 results, for the analyses in ``analyses/bcl13/``.

Each function turns rig results (a :class:`~workbench.devices.bcl13.rigs.teleop.TeleopLog`, a
:class:`~workbench.devices.bcl13.rigs.filtering.FilterStudy`, grasp results, success rates) into
the pandas frame an analysis writes; no simulation runs here.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from workbench.devices.bcl13.params.hand import FINGER_OF_JOINT, joint_labels
from workbench.devices.bcl13.rigs.filtering import FilterStudy
from workbench.devices.bcl13.rigs.grasp import GraspResult
from workbench.devices.bcl13.rigs.teleop import TeleopLog
from workbench.physics.objects import ObjectSpec

__all__ = [
    "grasp_summary_lines",
    "grasps_table",
    "joint_tracking_table",
    "sigma2_sweep_table",
    "tracking_success_table",
]


def joint_tracking_table(log: TeleopLog) -> pd.DataFrame:
    """Per joint (B order): tracking RMS [deg] and lag [s] in TRACKING, valve openings, peak
    chamber pressure and the pressure held in FIST [kPa]."""
    switches = log.valve_switches()
    return pd.DataFrame(
        {
            "joint": joint_labels(),
            "finger": FINGER_OF_JOINT,
            "tracking_rms_deg": np.degrees(log.tracking_rms()),
            "lag_s": log.tracking_lag(),
            "inlet_openings": switches[:, 0],
            "exhaust_openings": switches[:, 1],
            "max_pressure_kPa": log.chamber_pressure.max(axis=0) / 1e3,
            "fist_pressure_kPa": log.fist_pressure() / 1e3,
        }
    )


def sigma2_sweep_table(study: FilterStudy) -> pd.DataFrame:
    """The study's sigma^2 sweep: sigma2, noise_rad, lag_s, rms_rad (one row per value)."""
    return pd.DataFrame(study.sweep, columns=["sigma2", "noise_rad", "lag_s", "rms_rad"])


def tracking_success_table(
    panels: Sequence[tuple[str, str, str, str]],
    rates: Sequence[np.ndarray],
    positions: np.ndarray,
) -> pd.DataFrame:
    """One row per panel ((panel, pose, hand, palm)) and test point ``positions`` (P, 3) [m]:
    the success fraction ``rates[k][i]`` of panel k at point i."""
    rows = []
    for (panel, pose, hand, palm), rate in zip(panels, rates, strict=True):
        for (x, y, _z), r in zip(positions, rate, strict=True):
            rows.append({"panel": panel, "pose": pose, "hand": hand, "palm": palm,
                         "x_m": x, "y_m": y, "success": r})  # fmt: skip
    return pd.DataFrame(rows)


def grasps_table(
    results: Sequence[tuple[str, ObjectSpec, str, int, GraspResult]],
) -> pd.DataFrame:
    """One row per (label, object, gesture, seed, result): held, slip [m], the hand's net force
    on the object just before release in the palm frame [N], its weight [N]."""
    rows = []
    for label, obj, gesture, seed, result in results:
        f = result.hand_force_palm
        rows.append(
            {
                "object": label,
                "gesture": gesture,
                "mass_kg": obj.mass,
                "seed": seed,
                "held": result.held,
                "slip_m": result.slip,
                "hand_force_x_N": f[0],
                "hand_force_y_N": f[1],
                "hand_force_z_N": f[2],
                "weight_N": result.weight,
            }
        )
    return pd.DataFrame(rows)


def grasp_summary_lines(table: pd.DataFrame) -> list[str]:
    """Per (object, gesture) of :func:`grasps_table`: held share, median slip, median push
    along the fingers, as sentences."""
    summary = table.groupby(["object", "gesture"], sort=False).agg(
        held=("held", "mean"), slip_m=("slip_m", "median"), force_z_N=("hand_force_z_N", "median")
    )
    return [
        f"{o} ({g}): held {100 * r.held:.0f} %, median slip {1e3 * r.slip_m:.0f} mm, net push "
        f"along the fingers {r.force_z_N:+.1f} N"
        for (o, g), r in summary.iterrows()
    ]
