"""The grip-state study of ``analyses/ffa_hand/grip_state_networks.py`` (000 Fig. 9; issue 9).

:func:`train_networks` trains every network kind (:data:`NETWORKS`) per seed on the protocol's
windows (:mod:`.grip_protocol`, :mod:`.grip_pairs`), scores it per Fig. 9 cell
(:mod:`.grip_scoring`) and saves it with provenance; :func:`closed_loop` runs each object in
the four :data:`LOOP_CONDITIONS` with a trained LSTM as slip feedback
(:func:`~workbench.devices.ffa_hand.rigs.grasp_lift.run_grasp_lift` with a predictor). The
networks need the ``learning`` extra (torch), imported when a function needs it.
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from workbench.devices.ffa_hand import grip_pairs as gw
from workbench.devices.ffa_hand import grip_scoring as gs
from workbench.devices.ffa_hand.grip_dataset import GripDataset
from workbench.devices.ffa_hand.grip_protocol import Split
from workbench.devices.ffa_hand.params.objects import ffa_object, trial_spec
from workbench.devices.ffa_hand.rigs.grasp_lift import (
    GraspLiftConfig,
    GraspLiftResult,
    run_grasp_lift,
)

__all__ = [
    "BATCH_SIZE",
    "LOOP_CONDITIONS",
    "NETWORKS",
    "NetworkStudy",
    "accuracy",
    "closed_loop",
    "examples",
    "loop_config",
    "loop_example",
    "loop_objects",
    "loop_summary",
    "predictor_time",
    "reload_identical",
    "saved_by_feedback",
    "single_thread",
    "train_networks",
]

NETWORKS = ("lstm", "siamese", "triplet")
BATCH_SIZE = 256  # windows per batch
#: The closed-loop conditions: (name, starting supply [kPa], LSTM feedback, the arm's on_slip)
LOOP_CONDITIONS: tuple[tuple[str, int, bool, str], ...] = (
    ("open loop 50 kPa", 50, False, "continue"),
    ("feedback, lift continues", 50, True, "continue"),
    ("feedback, set down and lift again", 50, True, "set_down"),
    ("open loop 120 kPa", 120, False, "continue"),
)


@contextlib.contextmanager
def single_thread() -> Iterator[None]:
    """torch on one intra-op thread (the numbers do not depend on the machine), restored after."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(threads)


def examples(ds: GripDataset, split: Split, kind: str, part: str, stride: int):
    """(inputs, targets, provenance) of one network ``kind`` and protocol ``part``."""
    if kind == "lstm":
        x, y, index = gw.lstm_windows(ds, split.lstm_rows(part), stride=stride)
        return x, y, index
    queries, refs = split.pairing_rows(part)
    if kind == "siamese":
        pairs = gw.siamese_pairs(ds, queries, refs, stride=stride)
        return (pairs.query_windows(ds), pairs.reference_windows(ds)), pairs.target, pairs
    trip = gw.triplets(ds, queries, refs, stride=stride)
    inputs = (trip.query_windows(ds), trip.reference_windows(ds, 0), trip.reference_windows(ds, 1))
    return inputs, trip.target.astype(np.float32), trip


def accuracy(kind: str, probabilities: np.ndarray, index: Any) -> gs.AccuracyTable:
    """The Fig. 9 accuracy of ``kind``'s test outputs (``index``: their provenance)."""
    if kind == "lstm":
        return gs.lstm_accuracy(probabilities, index)
    if kind == "siamese":
        return gs.siamese_accuracy(probabilities[:, 1], index)
    return gs.triplet_accuracy(probabilities, index)


@dataclass
class NetworkStudy:
    """The trained networks and their scores.

    Attributes:
        cells: one row per (network, seed, Fig. 9 cell): object, pressure_kpa, reference, n,
            correct, accuracy. overall: per (network, seed) the overall and pooled accuracy [%].
        timing: per (network, seed) training examples, epochs run and wall time [s].
        models: (kind, seed) -> (model, saved path, its test inputs).
        always_stable: [%] the LSTM's measure of predicting "stable" for every test window.
    """

    cells: pd.DataFrame
    overall: pd.DataFrame
    timing: pd.DataFrame
    models: dict[tuple[str, int], tuple[Any, Path, Any]]
    always_stable: float


def train_networks(
    ds: GripDataset,
    split: Split,
    seeds: Sequence[int],
    stride: int,
    epochs: int,
    models_dir: Path,
    provenance: Mapping[str, Any],
) -> NetworkStudy:
    """Train, test and save (``models_dir/<kind>_seed<k>.pt``, with ``provenance`` and the
    training settings) every network kind per seed, windows at ``stride`` [samples]."""
    from workbench.devices.ffa_hand.grip_networks import build_network
    from workbench.devices.ffa_hand.grip_training import predict, save_model, train

    cells, overall, timing, models = [], [], [], {}
    always_stable = math.nan
    for kind in NETWORKS:
        x_tr, y_tr, _ = examples(ds, split, kind, "train", stride)
        x_va, y_va, _ = examples(ds, split, kind, "val", stride)
        x_te, _, index = examples(ds, split, kind, "test", stride)
        for seed in seeds:
            result = train(
                build_network(kind),
                x_tr,
                y_tr,
                epochs=epochs,
                batch_size=BATCH_SIZE,
                seed=seed,
                validation=(x_va, y_va),
            )
            table = accuracy(kind, predict(result.model, x_te), index)
            cells += [{"network": kind, "seed": seed, **row} for row in table.rows()]
            overall.append(
                {
                    "network": kind,
                    "seed": seed,
                    "overall": 100 * table.overall,
                    "pooled": 100 * table.pooled,
                }
            )
            timing.append(
                {
                    "network": kind,
                    "seed": seed,
                    "n_train": result.n_train,
                    "n_val": result.n_val,
                    "epochs_run": len(result.history),
                    "train_wall_time_s": result.wall_time,
                }
            )
            path = models_dir / f"{kind}_seed{seed}.pt"
            path.parent.mkdir(exist_ok=True)
            settings = {"network": kind, "seed": seed, "epochs": epochs, "stride": stride}
            save_model(
                result.model,
                path,
                {
                    **settings,
                    "batch_size": BATCH_SIZE,
                    **provenance,
                    **result.provenance(),
                },
            )
            models[(kind, seed)] = (result.model, path, x_te)
        if kind == "lstm":  # the majority-class baseline: always "stable"
            base = gs.state_accuracy(np.zeros(len(index), dtype=np.int64), index)
            always_stable = 100 * base.overall
    return NetworkStudy(
        pd.DataFrame(cells), pd.DataFrame(overall), pd.DataFrame(timing), models, always_stable
    )


def reload_identical(model: Any, path: Path, inputs: Any, n: int = 256) -> tuple[bool, int]:
    """(the saved ``path`` reloads and predicts like ``model`` on the first ``n`` of
    ``inputs``, how many it checked)."""
    from workbench.devices.ffa_hand.grip_training import load_model, predict

    probe = inputs[:n]
    reloaded = load_model(path).model
    return bool(np.array_equal(predict(model, probe), predict(reloaded, probe))), len(probe)


def predictor_time(predictor: Any, window: np.ndarray, calls: int = 200) -> float:
    """[s] wall time of one ``predictor`` call on ``window`` (mean of ``calls``)."""
    start = time.perf_counter()
    for _ in range(calls):
        predictor(window)
    return (time.perf_counter() - start) / calls


def loop_objects(ds: GripDataset, quick_objects: Sequence[int] | None = None) -> list[int]:
    """The closed loop's objects: ``quick_objects``, or every object the dataset dropped at
    50 kPa and the first three it lifted there."""
    if quick_objects is not None:
        return list(quick_objects)
    at50 = ds.pressure_kpa == 50
    failed = sorted(set(ds.object[at50 & ~ds.success].tolist()))
    ok = [o for o in sorted(set(ds.object[at50].tolist())) if o not in failed]
    return failed + ok[:3]


def loop_config(number: int, pressure_kpa: int, seed: int) -> GraspLiftConfig:
    """A trial of object ``number`` at ``pressure_kpa`` with its pose and digits."""
    obj = ffa_object(number)
    return GraspLiftConfig(
        obj=trial_spec(obj, seed),
        pose=obj.pose,
        active_digits=tuple(obj.fingers),
        supply_pressure=float(pressure_kpa) * 1e3,
        seed=seed,
    )


def closed_loop(
    predictor: Any, objects: Sequence[int], run_seed: int
) -> tuple[pd.DataFrame, dict[tuple[int, str], GraspLiftResult]]:
    """Each object in every :data:`LOOP_CONDITIONS` (one trial each, seed 10 000 + 100 run seed
    + object: not a dataset trial's). Returns (one row per trial, (object, condition) ->
    its recording)."""
    rows, traces = [], {}
    for number in objects:
        seed = 10_000 + 100 * run_seed + number  # not a dataset trial's seed
        for condition, p_kpa, feedback, on_slip in LOOP_CONDITIONS:
            cfg = loop_config(number, p_kpa, seed)
            r = run_grasp_lift(
                cfg,
                predictor=predictor if feedback else None,
                supervisor={"arm_time": cfg.lift_start} if feedback else None,
                on_slip=on_slip,
            )
            sp = r.supply_set_point
            steps = [] if sp is None else np.flatnonzero(np.diff(sp) > 0) + 1
            rows.append(
                {
                    "condition": condition,
                    "object": number,
                    "seed": seed,
                    "success": bool(r.success),
                    "lift_height_m": float(r.lift_height),
                    "mean_set_point_kpa": float(p_kpa if sp is None else np.mean(sp) / 1e3),
                    "final_set_point_kpa": float(p_kpa if sp is None else sp[-1] / 1e3),
                    "first_step_s": float(r.time[steps[0]]) if len(steps) else math.nan,
                    "slipping_predictions": (
                        -1 if r.grip_state is None else int(np.sum(r.grip_state == 2))
                    ),
                    "trial_end_s": float(r.time[-1]),
                    "truncated": bool(r.truncated),
                }
            )
            traces[(number, condition)] = r
    return pd.DataFrame(rows), traces


def loop_summary(loop: pd.DataFrame) -> pd.DataFrame:
    """Drops, trials and mean set point [kPa] per condition."""
    return (
        loop.groupby("condition", sort=False)
        .agg(
            drops=("success", lambda s: int((~s).sum())),
            trials=("success", "size"),
            mean_set_point_kpa=("mean_set_point_kpa", "mean"),
        )
        .reset_index()
    )


def loop_example(loop: pd.DataFrame, objects: Sequence[int]) -> int:
    """The object to plot: the first that set-down feedback lifted and 50 kPa open loop
    dropped, else the first object."""
    ok = loop.set_index(["object", "condition"]).success
    for o in objects:
        if ok[(o, "feedback, set down and lift again")] and not ok[(o, "open loop 50 kPa")]:
            return o
    return objects[0]


def saved_by_feedback(loop: pd.DataFrame) -> dict[str, list[int]]:
    """Per feedback condition, the objects it lifted that 50 kPa open loop dropped."""
    open50 = set(loop[(loop.condition == "open loop 50 kPa") & loop.success].object)
    return {
        c: sorted(set(loop[(loop.condition == c) & loop.success].object) - open50)
        for c, _, feedback, _ in LOOP_CONDITIONS
        if feedback
    }
