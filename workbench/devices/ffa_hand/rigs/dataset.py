"""The grasp-and-lift dataset of the fabric hand (000 §Data Collection Experiments): its trials,
metadata and the per-object success table.

000: "For each object, the experiment was repeated 15 times whereby supplied pneumatic pressure
was varied to 50, 80, and 120 kPa for each of the five trials ... a total of 300 sets of time
series". Here objects 1-20 x :data:`PRESSURES_KPA` x trials 0-4, one
:func:`~workbench.devices.ffa_hand.rigs.grasp_lift.grasp_lift_trial` each, through the resumable
sweep runner (per-trial seed from the run seed and the trial key only), written byte for byte
deterministically (:mod:`workbench.devices.ffa_hand.grip_dataset_writer`); ``--quick``:
:data:`QUICK_OBJECTS` x 3 pressures x 1 trial. The metadata records the object table, pressures,
seeds, sensor layout, the rig's timeline and labelling rule and the code provenance (no host or
clock): ``urdf/ffa_hand/README.md``, "Grasp-and-lift dataset".
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from pydrake.multibody.tree import BodyIndex

from workbench.core.provenance import code_fingerprint, git_state, package_versions
from workbench.core.sweep import TrialSpec
from workbench.devices.ffa_hand.diagram import pad_frames
from workbench.devices.ffa_hand.grip_dataset_writer import write_dataset
from workbench.devices.ffa_hand.grip_labels import G0
from workbench.devices.ffa_hand.params.hand import DIGITS
from workbench.devices.ffa_hand.params.objects import FFA_OBJECTS, object_table
from workbench.devices.ffa_hand.params.taxels import TaxelArrayParams
from workbench.devices.ffa_hand.rigs import grasp_lift as rig_module
from workbench.devices.ffa_hand.rigs.grasp_lift import GraspLiftConfig
from workbench.devices.ffa_hand.systems.object_imu import IMU_BANDWIDTH, IMU_NOISE_STD, ObjectIMU

__all__ = [
    "PRESSURES_KPA",
    "QUICK_OBJECTS",
    "TRIALS",
    "dataset_metadata",
    "dataset_specs",
    "pressures_lowest",
    "success_table",
    "write_grip_dataset",
]

#: [kPa] 000's supplied pressures.
PRESSURES_KPA: tuple[int, ...] = (50, 80, 120)
#: trials per object and pressure (000: five).
TRIALS = 5
#: --quick: the two references, the deformable bag and the can (000's "need higher pressure").
QUICK_OBJECTS: tuple[int, ...] = (5, 6, 19, 20)


def trial_key(number: int, pressure_kpa: int, trial: int) -> str:
    """The sweep key of one trial, e.g. ``obj05_p050_t3``."""
    return f"obj{number:02d}_p{pressure_kpa:03d}_t{trial}"


def dataset_specs(
    objects: Sequence[int] | None = None,
    pressures_kpa: Sequence[int] = PRESSURES_KPA,
    trials: int = TRIALS,
) -> list[TrialSpec]:
    """The sweep's trials: every object x pressure x trial (objects default 1..20)."""
    numbers = [o.number for o in FFA_OBJECTS] if objects is None else list(objects)
    known = {o.number for o in FFA_OBJECTS}
    bad = [n for n in numbers if n not in known]
    if bad or not numbers or len(set(numbers)) != len(numbers):
        raise ValueError(f"objects = {objects!r} must be distinct object numbers among 1..20.")
    pressures = list(pressures_kpa)
    if (
        not pressures
        or len(set(pressures)) != len(pressures)
        or any(isinstance(p, bool) or not isinstance(p, int) or not 0 < p <= 120 for p in pressures)
    ):
        raise ValueError(
            f"pressures_kpa = {pressures_kpa!r} must be distinct integers in (0, 120] kPa."
        )
    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise ValueError(f"trials = {trials!r} must be an integer >= 1.")
    return [
        TrialSpec(trial_key(n, int(p), i), {"object": int(n), "pressure_kpa": int(p), "trial": i})
        for n in numbers
        for p in pressures
        for i in range(trials)
    ]


def _jsonable(value: Any) -> Any:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        value = dataclasses.asdict(value)
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def dataset_metadata(records: Sequence[Any], run_seed: int) -> dict[str, Any]:
    """The metadata.json content (README "Grasp-and-lift dataset") for the sweep's ``records``:
    the rig and
    sensor settings of the trials
    (:func:`workbench.devices.ffa_hand.rigs.grasp_lift.grasp_lift_trial`
    builds every trial from the defaults recorded here)."""
    rig = GraspLiftConfig(obj=FFA_OBJECTS[0].spec)
    hand = rig.hand
    taxels = TaxelArrayParams()
    imu = ObjectIMU(BodyIndex(0), [0.0, 0.0, -G0])
    table = object_table()
    objects = [{k: _jsonable(v) for k, v in row.items()} for row in table.to_dict(orient="records")]
    layouts = {tuple(r.result.get("taxel_segment", rig.taxel_segments)) for r in records}
    if len(layouts) != 1:
        raise ValueError(
            f"the records use several taxel layouts {sorted(layouts)}: one per dataset."
        )
    (segments,) = layouts
    pads = pad_frames(hand, segments, taxels)
    alpha = 1.0 - np.exp(-2 * np.pi * IMU_BANDWIDTH * imu.period)
    return {
        "source": "000 §Data Collection Experiments; workbench.devices.ffa_hand.rigs.grasp_lift",
        "run_seed": int(run_seed),
        "objects": objects,
        "pressures_kpa": sorted({int(r.spec["pressure_kpa"]) for r in records}),
        "trials": [
            {
                "key": r.key,
                "object": int(r.spec["object"]),
                "pressure_kpa": int(r.spec["pressure_kpa"]),
                "trial": int(r.spec["trial"]),
                "seed": int(r.seed),
                "object_size_m": r.result.get("object_size"),
                "seat_rad_per_segment": r.result.get("seat"),
                "object_shift_m": r.result.get("object_shift"),
            }
            for r in sorted(records, key=lambda r: r.key)
        ],
        "sensor_layout": {
            "taxel_order": "finger-major: thumb, index, middle, ring, little; 4 taxels each, "
            "proximal first",
            "digits": [d for d, _ in DIGITS],
            "taxel": _jsonable(taxels),
            "pad_segments": list(segments),
            "pad_frames": [
                {"link": link, "p_BS": [float(x) for x in X.translation()]} for link, X in pads
            ],
            "sample_rate_hz": 1.0 / taxels.sample_period,
            "imu": {
                "frame": "object frame O (centroid, axes of the ObjectSpec)",
                "quantity": "specific force (acceleration minus gravity) [m/s^2]",
                "sample_rate_hz": 1.0 / imu.period,
                "noise_std_before_low_pass": IMU_NOISE_STD,
                "noise_std_output": IMU_NOISE_STD * float(np.sqrt(alpha / (2.0 - alpha))),
                "low_pass_hz": IMU_BANDWIDTH,
            },
            "time": "simulation time [s]; the recording starts at the rig's settle_time (the "
            "valves open) and each 100 Hz log holds the value of the previous sample",
        },
        "rig": {
            "settle_time": rig.settle_time,
            "hold_time": rig.hold_time,
            "lift_time": rig.lift_time,
            "hold_lifted_time": rig.hold_lifted_time,
            "lift_height": rig.lift_height,
            "success_fraction": rig.success_fraction,
            "time_step": rig.time_step,
            "pose_digits": {str(k): list(v) for k, v in rig_module.POSE_DIGITS.items()},
            "label_rule": {
                "function": "workbench.devices.ffa_hand.grip_labels.label_grip_states",
                "threshold": rig_module.LABEL_THRESHOLD,
                "g_floor": rig_module.LABEL_G_FLOOR,
                "window": rig_module.LABEL_WINDOW,
                "min_exceedances": rig_module.LABEL_MIN_EXCEEDANCES,
                "settle_time": rig_module.LABEL_SETTLE_TIME,
            },
            "hand": _jsonable(hand),
        },
        "provenance": {
            "git": git_state(),
            "code_fingerprint": code_fingerprint(),
            "packages": package_versions(),
        },
    }


def write_grip_dataset(records: Sequence[Any], out_dir: Path, run_seed: int) -> Path:
    """Write the sweep's records as the Parquet dataset in ``out_dir``; returns it."""
    trials = [r.result for r in records]
    return write_dataset(trials, Path(out_dir), dataset_metadata(records, run_seed))


def success_table(records: Sequence[Any]) -> pd.DataFrame:
    """One row per object and pressure: trials, successes, success rate, mean lift [m], label
    fractions (stable, shifting, slipping) over all samples."""
    rows = []
    for r in records:
        res = r.result
        labels = np.asarray(res["label"], dtype=int)
        rows.append(
            {
                "object": int(res["object"]),
                "pressure_kpa": int(res["pressure_kpa"]),
                "success": bool(res["success"]),
                "lift_height_m": float(res["lift_height"]),
                "max_tilt_rad": float(res["max_tilt"]),
                "stable": float(np.mean(labels == 0)),
                "shifting": float(np.mean(labels == 1)),
                "slipping": float(np.mean(labels == 2)),
            }
        )
    frame = pd.DataFrame(rows)
    names = {o.number: o.spec.name for o in FFA_OBJECTS}
    out = (
        frame.groupby(["object", "pressure_kpa"])
        .agg(
            trials=("success", "size"),
            successes=("success", "sum"),
            success_rate=("success", "mean"),
            lift_height_m=("lift_height_m", "mean"),
            max_tilt_rad=("max_tilt_rad", "max"),
            stable=("stable", "mean"),
            shifting=("shifting", "mean"),
            slipping=("slipping", "mean"),
        )
        .reset_index()
    )
    out.insert(1, "name", out["object"].map(names))
    return out


def pressures_lowest(table: pd.DataFrame, number: int, exclude: Iterable[int] = ()) -> int:
    """At how many of :data:`PRESSURES_KPA` object ``number`` has the lowest success rate of
    ``table`` (:func:`success_table`; ``exclude``: objects left out), and strictly below the
    best (ties with the lowest count; all equal does not)."""
    lowest = 0
    for p in PRESSURES_KPA:
        rows = table[(table.pressure_kpa == p) & ~table.object.isin(list(exclude))]
        mine = float(rows[rows.object == number].success_rate.iloc[0])
        others = rows[rows.object != number].success_rate
        lowest += int(mine <= others.min() + 1e-12 and mine < others.max() - 1e-12)
    return lowest
