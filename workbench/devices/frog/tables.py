"""Tidy tables and summary statistics of FROG results, for the analyses in ``analyses/frog/``.

Each function turns rig or solver results (sweep records, dataclasses) into the pandas frame an
analysis writes, or into the one number it compares; no simulation runs here.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from workbench.devices.frog.grasp_force import GraspForceBounds
from workbench.devices.frog.grasp_type import GRASP_TYPES, ClassifierReport
from workbench.devices.frog.maxwell_id import RECOVERY_TOLERANCES, LinearityFit, MaxwellFit
from workbench.devices.frog.params.flexure import N_BRANCHES, MaxwellParams
from workbench.devices.frog.rigs.closing import GraspRun
from workbench.devices.frog.rigs.torsion_tester import StaircaseRecord, TorsionRecord

__all__ = [
    "classifier_grasps_table",
    "classifier_table2",
    "classifier_table2_overall",
    "confusion_table",
    "convergence_table",
    "decimation",
    "example_both_traces",
    "extremal_grasp_table",
    "final_contact_table",
    "flexure_params_table",
    "fragile_tables",
    "holding_tables",
    "peak_of",
    "peak_table",
    "percent",
    "regrasp_table",
    "scalars",
    "soft_distal_forces",
    "staircase_table",
    "torsion_record_table",
]


# ------------------------------------------------------------------ grasp-force bounds (§II-E)


def extremal_grasp_table(bounds: GraspForceBounds) -> pd.DataFrame:
    """Per finger of the extremal grasps: angle [rad], relative contact distance, force [N]."""
    rows = []
    for extremum, grasp in (("min", bounds.grasp_at_min), ("max", bounds.grasp_at_max)):
        for i in range(grasp.theta.size):
            rows.append(
                {
                    "extremum": extremum,
                    "finger": i,
                    "theta_rad": grasp.theta[i],
                    "contact_distance_rel": grasp.contact_distance[i],
                    "contact_force_N": grasp.contact_force[i],
                }
            )
    return pd.DataFrame(rows)


# ------------------------------------------------------------------------ grasp modes (§II-C)


def final_contact_table(runs: Sequence[GraspRun]) -> pd.DataFrame:
    """Per run and finger at the last sample: distal contact force [N], joint angles [rad],
    spool-side tension [N]."""
    rows = []
    for grasp in runs:
        for i, force in enumerate(grasp.distal_force[-1]):
            rows.append(
                {
                    "mode": grasp.mode,
                    "finger": i,
                    "distal_contact_force_N": force,
                    "proximal_angle_rad": grasp.joint_angles[-1, 2 * i],
                    "distal_angle_rad": grasp.joint_angles[-1, 2 * i + 1],
                    "tension_N": grasp.tension[-1, 0],
                }
            )
    return pd.DataFrame(rows)


# ------------------------------------------------------------------- flexure (§II-B, Fig. 3)


def decimation(n: int, max_rows: int) -> slice:
    """Every k-th of ``n`` samples, k the smallest step leaving at most ``max_rows``."""
    return slice(None, None, max(1, math.ceil(n / max_rows)))


def flexure_params_table(true: MaxwellParams, fit: MaxwellFit) -> pd.DataFrame:
    """True vs identified parameters with their Cramer-Rao relative std, relative error and the
    stated recovery tolerance (NaN where a parameter is not identifiable on its own)."""
    crlb = fit.relative_std
    rows = [
        {
            "parameter": "k_eq",
            "unit": "N m/rad",
            "true": true.k_eq,
            "identified": fit.params.k_eq,
            "crlb_relative_std": crlb["k_eq"],
        }
    ]
    for i in range(N_BRANCHES):
        for key, unit, t_val, f_val in (
            ("k", "N m/rad", true.k_branch[i], fit.params.k_branch[i]),
            ("tau", "s", true.tau_branch[i], fit.params.tau_branch[i]),
        ):
            rows.append(
                {
                    "parameter": f"{key}_{i + 1}",
                    "unit": unit,
                    "true": t_val,
                    "identified": f_val,
                    "crlb_relative_std": crlb[f"{key}_{i + 1}"],
                }
            )
    table = pd.DataFrame(rows)
    table["relative_error"] = table["identified"] / table["true"] - 1
    tol_by_param = {
        "k_eq": RECOVERY_TOLERANCES["k_eq"],
        f"k_{N_BRANCHES}": RECOVERY_TOLERANCES["k_slow"],
        f"tau_{N_BRANCHES}": RECOVERY_TOLERANCES["tau_slow"],
    }
    table["stated_tolerance"] = table["parameter"].map(tol_by_param)
    return table


def torsion_record_table(record: TorsionRecord, model: np.ndarray, every: slice) -> pd.DataFrame:
    """Samples ``every`` of a torsion record beside the identified model's torque [N m]."""
    return pd.DataFrame(
        {
            "time_s": record.time[every],
            "angle_rad": record.angle[every],
            "torque_measured_Nm": record.torque[every],
            "torque_true_Nm": record.torque_true[every],
            "torque_identified_Nm": model[every],
        }
    )


def staircase_table(stair: StaircaseRecord, linear: LinearityFit) -> pd.DataFrame:
    """End-of-hold torque per angle with the linear fit and the relative departure from it."""
    line = linear.slope * stair.angles + linear.intercept
    return pd.DataFrame(
        {
            "angle_rad": stair.angles,
            "torque_measured_Nm": stair.torque,
            "torque_true_Nm": stair.torque_true,
            "linear_fit_Nm": line,
            "relative_departure": np.abs(stair.torque - line) / np.maximum(np.abs(line), 1e-12),
        }
    )


# ------------------------------------------------------------ grasp-type proprioception (§II-D)


def percent(correct: int, total: int) -> float:
    """100 correct / total [%], NaN for no trials."""
    return 100.0 * correct / total if total else float("nan")


def classifier_grasps_table(results: Sequence[Mapping[str, Any]]) -> pd.DataFrame:
    """One row per simulated grasp (its JSON result without the trace; finger types joined)."""
    grasps = pd.DataFrame(
        [{k: v for k, v in r.items() if k not in ("trace", "finger_types")} for r in results]
    )
    grasps["finger_types"] = [",".join(r["finger_types"]) for r in results]
    return grasps


def classifier_table2(
    report: ClassifierReport,
    results: Sequence[Mapping[str, Any]],
    paper: Mapping[str, Mapping[str, tuple[int, int]]],
) -> pd.DataFrame:
    """004 Table II beside the workbench, per test object and grasp type: the paper's (correct,
    trials), the usable grasps classified, those placed for the type and how many came out so."""
    intended = pd.DataFrame(results)
    rows = []
    for name, per_type in paper.items():
        for t in GRASP_TYPES:
            got = report.per_object_type.get((name, t), (0, 0))
            tried = intended[
                (intended["set"] == "test")
                & (intended["object"] == name)
                & (intended["intended"] == t)
            ]
            if t not in per_type and got[1] == 0 and tried.empty:
                continue
            cell = per_type.get(t)
            rows.append(
                {
                    "object": name,
                    "grasp_type": t,
                    "paper_correct": None if cell is None else cell[0],
                    "paper_trials": None if cell is None else cell[1],
                    "workbench_correct": got[0],
                    "workbench_trials": got[1],
                    "workbench_intended_trials": len(tried),
                    "workbench_realised": int((tried["observed"] == t).sum()),
                }
            )
    return pd.DataFrame(rows)


def classifier_table2_overall(
    report: ClassifierReport, paper: Mapping[str, Mapping[str, tuple[int, int]]]
) -> pd.DataFrame:
    """Per-object totals of Table II: the paper's and the workbench's (correct, trials)."""
    return pd.DataFrame(
        [
            {
                "object": name,
                "paper_correct": sum(v[0] for v in per_type.values()),
                "paper_trials": sum(v[1] for v in per_type.values()),
                "workbench_correct": report.per_object.get(name, (0, 0))[0],
                "workbench_trials": report.per_object.get(name, (0, 0))[1],
            }
            for name, per_type in paper.items()
        ]
    )


def confusion_table(report: ClassifierReport) -> pd.DataFrame:
    """The confusion matrix as a frame: rows true (observed) type, columns predicted."""
    return pd.DataFrame(
        report.confusion,
        index=[f"true_{t}" for t in GRASP_TYPES],
        columns=[f"pred_{t}" for t in GRASP_TYPES],
    ).reset_index(names="true")


def example_both_traces(results: Sequence[Mapping[str, Any]]) -> tuple[str | None, list[dict]]:
    """The training object whose 'both' grasps illustrate 004 Fig. 4b-c (the baseball if it
    gave one, else the first) and the traces of its 'both' grasps."""
    both_train = [r for r in results if r["set"] == "train" and r["observed"] == "both"]
    example = "baseball" if any(r["object"] == "baseball" for r in both_train) else None
    if example is None and both_train:
        example = both_train[0]["object"]
    return example, [r["trace"] for r in both_train if r["object"] == example]


# ------------------------------------------------------------------ holding force (§III-A, C)


def scalars(result: Mapping[str, Any]) -> dict:
    """A holding trial's JSON result without the curve (one table row)."""
    return {k: v for k, v in result.items() if not k.startswith("curve_")}


def convergence_table(records: Sequence[Any]) -> pd.DataFrame:
    """Holding trials at several pull speeds, sorted by speed, with the peak's relative change
    against the slowest speed (``peak_change_vs_slowest``)."""
    rows = sorted(
        ({"speed_m_s": r.spec["speed"], **scalars(r.result)} for r in records),
        key=lambda row: row["speed_m_s"],
    )
    table = pd.DataFrame(rows)
    ref = table["peak_force_N"].iloc[0]
    table["peak_change_vs_slowest"] = table["peak_force_N"] / ref - 1
    return table


def holding_tables(records: Sequence[Any]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(one row per pull trial, the holding-force curves every 0.5 mm) of holding trials."""
    rows, curves = [], []
    for r in records:
        rows.append({"object": r.spec["object"], "mode": r.spec["mode"], **scalars(r.result)})
        for x, f in zip(r.result["curve_extension_m"], r.result["curve_force_N"], strict=True):
            curves.append(
                {
                    "object": r.spec["object"],
                    "mode": r.spec["mode"],
                    "trial": r.spec["placement_seed"],
                    "extension_m": x,
                    "force_N": f,
                }
            )
    return pd.DataFrame(rows), pd.DataFrame(curves)


def peak_table(trials: pd.DataFrame, paper_hard: Mapping[str, float]) -> pd.DataFrame:
    """Mean, std and count of the peak holding force per object and mode, whether any trial hit
    the force limit, and the paper's hard-mode value [N] (``paper_hard``; NaN where none)."""
    peaks = (
        trials.groupby(["object", "mode"])["peak_force_N"]
        .agg(["mean", "std", "count"])
        .reset_index()
    )
    limits = trials.groupby(["object", "mode"])["limit_reached"].any().reset_index()
    peaks = peaks.merge(limits, on=["object", "mode"])
    peaks["paper_N"] = [
        paper_hard.get(o) if m == "hard" else np.nan
        for o, m in zip(peaks["object"], peaks["mode"], strict=True)
    ]
    return peaks


def peak_of(peaks: pd.DataFrame, name: str, mode: str = "hard") -> float:
    """[N] mean peak holding force of ``name`` in ``mode`` (NaN if not tested)."""
    sel = peaks[(peaks["object"] == name) & (peaks["mode"] == mode)]
    return float(sel["mean"].iloc[0]) if len(sel) else float("nan")


def soft_distal_forces(trials: pd.DataFrame) -> tuple[list[float], list[float], list[str]]:
    """Soft-mode normal forces [N] at the pull start of (the fingers touching with the distal
    link only, every finger touching with its distal link) and the objects of the first."""
    soft = trials[trials["mode"] == "soft"]
    distal_only, any_distal, objects_used = [], [], set()
    for name, forces, touch_d, touch_p in zip(
        soft["object"],
        soft["distal_force_N"],
        soft["touching_distal"],
        soft["touching_proximal"],
        strict=True,
    ):
        for f, d, p in zip(forces, touch_d, touch_p, strict=True):
            if d:
                any_distal.append(f)
            if d and not p:
                distal_only.append(f)
                objects_used.add(name)
    return distal_only, any_distal, sorted(objects_used)


def regrasp_table(result: Mapping[str, Any]) -> pd.DataFrame:
    """The regrasp trial's measurements: protocol time [s], mean and peak force [N], slow
    Maxwell branch state [rad]."""
    return pd.DataFrame(
        {
            "protocol_time_s": result["protocol_time_s"],
            "holding_force_N": result["holding_force_N"],
            "peak_force_N": result["peak_force_N"],
            "slow_branch_state_rad": result["slow_branch_state_rad"],
        }
    )


def fragile_tables(records: Sequence[Any]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(one row per lift trial, per object and mode: mean and max peak contact force [N],
    crush force [N], lifted fraction, max drop [m] and whether it was crushed)."""
    rows = [
        {"object": r.spec["object"], "mode": r.spec["mode"], "trial": r.spec["trial"], **r.result}
        for r in records
    ]
    table = pd.DataFrame(rows)
    summary = (
        table.groupby(["object", "mode"])
        .agg(
            peak_mean_N=("peak_contact_force_N", "mean"),
            peak_max_N=("peak_contact_force_N", "max"),
            crush_force_N=("crush_force_N", "first"),
            lifted_fraction=("lifted", "mean"),
            max_drop_m=("drop_m", "max"),
        )
        .reset_index()
    )
    summary["crushed"] = summary["peak_max_N"] > summary["crush_force_N"]
    return table, summary
