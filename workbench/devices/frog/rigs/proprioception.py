"""FROG grasp-type proprioception rig: hard grasps of placed objects (004 §II-D, §III-B).

A grasp type is produced by where the (fixture-welded) object sits relative to the fingers
(:func:`object_centre_height`: "distal", "both" or "proximal"; the rule and its clearances are in
urdf/frog/README.md, "Grasp-type placement rule"). The hard grasp spools at 2 pi rad/s with
f_max = 10 N (004 §II-C) and the feature is the maximum of the 20-sample moving-average stiffness
k(p) = df/dp (004 §II-D, ``workbench.devices.frog.grasp_type``).

* :func:`trial_pose`: the seeded pose variation (uniform): height +-3 mm, lateral +-2 mm in x and
  y, yaw +-10 deg.
* :func:`observed_grasp_type`: the type from the link contacts at the end of the grasp ("mixed"
  if the fingers disagree, "unstable" if the tension never reaches the hard limit; 004 §II-D and
  §III-B exclude both, and so does the dataset here).
* :func:`grasp_type_trial`, :func:`classifier_specs`: the sweep trial and its specs.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus

from workbench.core.sweep import TrialSpec
from workbench.devices.frog.diagram import (
    FrogConfig,
    FrogDiagram,
    FrogFixture,
    build_frog_diagram,
)
from workbench.devices.frog.grasp_type import GRASP_TYPES, instantaneous_stiffness, max_stiffness
from workbench.devices.frog.model import FrogGeometry
from workbench.devices.frog.params.objects import TEST, TRAINING, GraspTrial
from workbench.devices.frog.rigs.closing import GraspRun
from workbench.physics.objects import ObjectSpec

__all__ = [
    "DATASETS",
    "EXCLUDED_TYPES",
    "HEIGHT_VARIATION",
    "LATERAL_VARIATION",
    "MAX_DURATION",
    "RESULT_KEYS",
    "SENSITIVITY_KEYS",
    "YAW_VARIATION",
    "ClosingTrace",
    "classifier_specs",
    "clean_grasps",
    "find_object",
    "grasp_type_trial",
    "no_contact_trace",
    "object_centre_height",
    "observed_grasp_type",
    "placed_fixture",
    "run_hard_grasp",
    "trial_pose",
]

DATASETS = ("train", "test")
#: Observed types that 004 §II-D / §III-B leave out of training and test.
EXCLUDED_TYPES = ("mixed", "unstable")
HEIGHT_VARIATION = 3e-3  # [m] +- uniform, ASSUMPTION: hand placement / table-top repeatability
LATERAL_VARIATION = 2e-3  # [m] +- uniform in x and y, ASSUMPTION
YAW_VARIATION = math.radians(10.0)  # [rad] +- uniform, ASSUMPTION ("random orientations", §III-B)
#: [m] clearances of the placement rule (module docstring), ASSUMPTION
DISTAL_CLEARANCE = 5e-3
BOTH_DROP = 5e-3
PROXIMAL_CLEARANCE = 8e-3
#: [s] hard-grasp cap. The free 5 s closing (004 §II-B) only reaches ~62 mm in this model, so
#: the 40 mm objects need up to ~8 s; grasps stop earlier once the limit is held (SETTLE_TIME).
MAX_DURATION = 10.0
SETTLE_TIME = 0.4  # [s] simulated after the tension first reaches the limit (contacts settle)
SATURATION = 0.98  # tension / f_max counted as "at the limit" (max_stiffness's 2 % margin)
TRACE_DECIMATION = 4  # every 4th 200 Hz sample (50 Hz) in the returned trace
SENSITIVITY_KEYS = ("cable_stiffness", "time_step")  # optional FrogConfig overrides of a trial
TRIALS_PER_TYPE = {"train": 3, "test": 5}  # 004 §III-B: 5 per type; Table I: ~35 points
RESULT_KEYS = (
    "set",
    "object",
    "intended",
    "trial",
    "observed",
    "max_stiffness",
    "finger_types",
    "peak_tension",
    "duration",
    "object_position",
    "object_rpy",
    "trace",
)


def find_object(name: str, dataset: str | None = None) -> GraspTrial:
    """The Table I or II entry (``dataset`` "train", "test", or None for either) named ``name``."""
    if dataset is not None and dataset not in DATASETS:
        raise ValueError(f"dataset = {dataset!r} is unknown; expected one of {DATASETS}.")
    pool = {"train": TRAINING, "test": TEST, None: TRAINING + TEST}[dataset]
    for entry in pool:
        if entry.obj.name == name:
            return entry
    names = ", ".join(e.obj.name for e in pool)
    raise ValueError(f"object {name!r} is not in the {dataset or 'FROG'} set; known: {names}.")


def object_centre_height(
    obj: ObjectSpec, grasp_type: str, geometry: FrogGeometry | None = None
) -> float:
    """[m] z_WO of the object's centroid that produces ``grasp_type`` (module docstring rule)."""
    if grasp_type not in GRASP_TYPES:
        raise ValueError(f"grasp type {grasp_type!r} is unknown; expected one of {GRASP_TYPES}.")
    g = FrogGeometry() if geometry is None else geometry
    z_f, h_d, half = g.flexure_height, g.distal_joint_height, obj.height / 2
    sphere = obj.shape == "sphere"
    if grasp_type == "distal":
        return z_f + (g.l3 if sphere else h_d + DISTAL_CLEARANCE + half)
    if grasp_type == "both":
        if sphere:
            return z_f + _tangent_centre_height(obj.size[0] / 2, h_d - BOTH_DROP, g)
        return z_f + h_d - BOTH_DROP + half
    return z_f + h_d - PROXIMAL_CLEARANCE - half


def _tangent_centre_height(radius: float, s: float, g: FrogGeometry) -> float:
    """[m] height above the proximal flexure of the centre of a sphere of ``radius`` [m], on the
    palm axis, that touches the inner face of a straight proximal link at ``s`` [m] along it.

    The inner face leans out by phi: r(s) = r0 + s sin(phi), z(s) = s cos(phi), r0 = palm
    radius - thickness / 2; tangency puts the centre at r0 + s sin(phi) = R cos(phi) on the
    axis, z = s cos(phi) + R sin(phi). phi < 0 (leaning in) for spheres narrower than 2 r0.
    """
    r0 = g.palm_radius - g.finger_thickness / 2
    # r0 + s sin(phi) = R cos(phi)  <=>  hypot(s, R) cos(phi + atan2(s, R)) = r0
    phi = math.acos(min(1.0, r0 / math.hypot(s, radius))) - math.atan2(s, radius)
    return s * math.cos(phi) + radius * math.sin(phi)


def trial_pose(seed: int) -> tuple[float, float, float, float]:
    """Seeded pose offset (dx, dy, dz [m], yaw [rad]), uniform in the documented ranges."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be an int >= 0, got {seed!r}.")
    rng = np.random.default_rng(int(seed))
    dx, dy = rng.uniform(-LATERAL_VARIATION, LATERAL_VARIATION, 2)
    dz = rng.uniform(-HEIGHT_VARIATION, HEIGHT_VARIATION)
    yaw = rng.uniform(-YAW_VARIATION, YAW_VARIATION)
    return float(dx), float(dy), float(dz), float(yaw)


def placed_fixture(
    obj: ObjectSpec,
    grasp_type: str,
    pose: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
    geometry: FrogGeometry | None = None,
) -> FrogFixture:
    """``obj`` welded where it produces ``grasp_type`` (:func:`object_centre_height` of
    ``geometry``), offset by ``pose`` = (dx, dy, dz [m], yaw [rad])."""
    dx, dy, dz, yaw = pose
    z = object_centre_height(obj, grasp_type, geometry) + dz
    return FrogFixture(obj, position=(dx, dy, z), rpy=(0.0, 0.0, yaw))


def _grasp_run(frog: FrogDiagram, simulator: Simulator) -> GraspRun:
    context = simulator.get_context()
    tension = frog.tension_log.FindLog(context)
    state = frog.state_log.FindLog(context).data()
    plant_context = frog.plant.GetMyContextFromRoot(context)
    return GraspRun(
        mode=frog.config.mode,
        time=tension.sample_times().copy(),
        cable_position=frog.cable_position_log.FindLog(context).data()[0].copy(),
        tension=tension.data().T.copy(),
        tension_limit=frog.limit_log.FindLog(context).data()[0].copy(),
        joint_angles=state[frog.joint_angle_indices()].T.copy(),
        contact_force=frog.contact_log.FindLog(context).data().T.copy(),
        finger_count=frog.config.geometry.finger_count,
        flexure_torque=np.array(frog.plant.get_net_actuation_output_port().Eval(plant_context)),
    )


def run_hard_grasp(
    config: FrogConfig, fixture: FrogFixture | None = None, max_duration: float = MAX_DURATION
) -> GraspRun:
    """Hard grasp of ``fixture``'s object (None: no object) until the tension has been at the
    limit for SETTLE_TIME, or ``max_duration``.

    The spool-side tension [N] is watched every step; the closing stops SETTLE_TIME [s] after it
    first reaches SATURATION * f_max (004 §II-C: the hard mode pulls with f_max = 10 N).
    """
    if config.mode != "hard":
        raise ValueError(f"run_hard_grasp needs config.mode = 'hard', got {config.mode!r}.")
    if not (math.isfinite(max_duration) and max_duration > 0):
        raise ValueError(f"max_duration = {max_duration!r} s must be finite and > 0 s.")
    frog = build_frog_diagram(config, fixture)
    simulator = Simulator(frog.diagram)
    tension_port = frog.port("frog.tension")
    reached: list[float] = []

    def monitor(root) -> EventStatus:
        if not reached and tension_port.Eval(root)[0] >= SATURATION * config.f_max:
            reached.append(root.get_time())
        if reached and root.get_time() >= reached[0] + SETTLE_TIME:
            return EventStatus.ReachedTermination(frog.diagram, "tension held at the limit")
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    simulator.Initialize()
    simulator.AdvanceTo(max_duration)
    return _grasp_run(frog, simulator)


def _finger_type(proximal: bool, distal: bool) -> str:
    if proximal and distal:
        return "both"
    return "proximal" if proximal else ("distal" if distal else "none")


def observed_grasp_type(run: GraspRun, f_max: float = 10.0) -> tuple[str, list[str]]:
    """(grasp type, per-finger types) from the contacts at the last sample (module docstring).

    A finger touches a link when its normal force exceeds CONTACT_THRESHOLD [N]. Returns
    "unstable" if the tension never reached SATURATION * ``f_max`` [N].
    """
    touch = run.touching(-1)
    fingers = [
        _finger_type(bool(p), bool(d))
        for p, d in zip(touch["proximal"], touch["distal"], strict=True)
    ]
    if float(np.max(run.tension[:, 0])) < SATURATION * f_max:
        return "unstable", fingers
    if len(set(fingers)) == 1 and fingers[0] in GRASP_TYPES:
        return fingers[0], fingers
    return "mixed", fingers


def _trace(run: GraspRun) -> dict[str, list[float]]:
    p, f = run.cable_position, run.tension[:, 0]
    k = np.concatenate(([np.nan], instantaneous_stiffness(p, f)))
    s = slice(None, None, TRACE_DECIMATION)
    rounded = lambda a, d: [None if not np.isfinite(x) else round(float(x), d) for x in a[s]]  # noqa: E731
    return {
        "time": rounded(run.time, 4),
        "cable_position": rounded(p, 7),
        "tension": rounded(f, 4),
        "stiffness": rounded(k, 2),
    }


def _check_params(params: dict) -> tuple[str, GraspTrial, str, int]:
    missing = [k for k in ("set", "object", "intended", "trial") if k not in params]
    if missing:
        raise ValueError(f"grasp_type_trial params miss {missing}; got {sorted(params)}.")
    dataset, name, intended, trial = (params[k] for k in ("set", "object", "intended", "trial"))
    if dataset not in DATASETS:
        raise ValueError(f"params['set'] = {dataset!r} is unknown; expected one of {DATASETS}.")
    entry = find_object(name, dataset)
    if intended not in GRASP_TYPES:
        raise ValueError(
            f"params['intended'] = {intended!r} is unknown; expected one of {GRASP_TYPES}."
        )
    if intended not in entry.grasp_types:
        raise ValueError(
            f"{name!r} is tried with grasp types {entry.grasp_types} (004 Table "
            f"{'I' if dataset == 'train' else 'II'}), not {intended!r}."
        )
    if isinstance(trial, bool) or not isinstance(trial, int) or trial < 0:
        raise ValueError(f"params['trial'] = {trial!r} must be an integer >= 0.")
    return dataset, entry, intended, trial


def grasp_type_trial(params: dict, seed: int) -> dict:
    """Sweep trial: one seeded hard grasp of a Table I/II object placed for a grasp type.

    Args:
        params: {"set": "train" | "test", "object": name, "intended": grasp type,
            "trial": index >= 0 (names the repeat; the pose comes from ``seed``)}; optional
            sensitivity overrides "cable_stiffness" [N/m] and "time_step" [s] (FrogConfig).
        seed: trial seed (the sweep runner derives it from the run seed and the trial key).

    Returns:
        JSON values (RESULT_KEYS): the params, "observed" grasp type, "max_stiffness" [N/m]
        (None if the motor never moved below the limit), "finger_types", "peak_tension" [N],
        "duration" [s] simulated, the placed pose ("object_position" [m], "object_rpy" [rad])
        and a 50 Hz "trace" of time [s], cable position [m], tension [N], stiffness [N/m].
    """
    dataset, entry, intended, trial = _check_params(params)
    overrides = {k: float(params[k]) for k in SENSITIVITY_KEYS if params.get(k) is not None}
    config = FrogConfig(**overrides)  # validates the sensitivity overrides
    fixture = placed_fixture(entry.obj, intended, trial_pose(seed), config.geometry)
    run = run_hard_grasp(config, fixture)
    observed, fingers = observed_grasp_type(run, config.f_max)
    try:
        k_max: float | None = max_stiffness(run.cable_position, run.tension[:, 0], config.f_max)
    except ValueError:
        k_max = None
    return {
        "set": dataset,
        "object": entry.obj.name,
        "intended": intended,
        "trial": trial,
        "observed": observed,
        "max_stiffness": k_max,
        "finger_types": fingers,
        "peak_tension": float(np.max(run.tension[:, 0])),
        "duration": float(run.time[-1]),
        "object_position": [float(x) for x in fixture.position],
        "object_rpy": [float(x) for x in fixture.rpy],
        "trace": _trace(run),
    }


def classifier_specs(
    dataset: str,
    trials: int | None = None,
    objects: tuple[str, ...] | None = None,
) -> list[TrialSpec]:
    """Sweep specs: every object of ``dataset`` x its grasp types x ``trials`` repeats.

    ``trials`` defaults to TRIALS_PER_TYPE (train 3: 15 combinations x 3 = 45 grasps, ~35 clean
    like 004 Table I's 35 points; test 5: 30 x 5 = 150 like 004 §III-B). ``objects`` restricts
    the set to the named objects.
    """
    if dataset not in DATASETS:
        raise ValueError(f"dataset = {dataset!r} is unknown; expected one of {DATASETS}.")
    trials = TRIALS_PER_TYPE[dataset] if trials is None else trials
    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise ValueError(f"trials = {trials!r} must be an integer >= 1.")
    pool = TRAINING if dataset == "train" else TEST
    if objects is not None:
        entries = [find_object(name, dataset) for name in objects]
    else:
        entries = list(pool)
    return [
        TrialSpec(
            f"{dataset}/{e.obj.name}/{t}/{k}",
            {"set": dataset, "object": e.obj.name, "intended": t, "trial": k},
        )
        for e in entries
        for t in e.grasp_types
        for k in range(trials)
    ]


@dataclass(frozen=True)
class ClosingTrace:
    """Tension and filtered stiffness against cable position of one closing (Fig. 4b-c)."""

    cable_position: np.ndarray  # [m]
    tension: np.ndarray  # [N] spool side
    stiffness: np.ndarray  # [N/m] filtered k(p) per interval (len - 1)


def no_contact_trace(duration: float = 5.0, config: FrogConfig | None = None) -> ClosingTrace:
    """The free hard closing of 004 Fig. 4b-c (green): no object, ``duration`` [s]."""
    base = FrogConfig() if config is None else config
    run = run_hard_grasp(dataclasses.replace(base, mode="hard"), max_duration=duration)
    p, f = run.cable_position, run.tension[:, 0]
    return ClosingTrace(p, f, instantaneous_stiffness(p, f))


def clean_grasps(results: list[dict], dataset: str) -> tuple[list[str], list[str], list[float]]:
    """(objects, observed types, max stiffnesses [N/m]) of the usable trials of ``dataset``.

    Usable: a clean observed type (not EXCLUDED_TYPES) and a stiffness, 004 §II-D / §III-B.
    """
    if dataset not in DATASETS:
        raise ValueError(f"dataset = {dataset!r} is unknown; expected one of {DATASETS}.")
    rows = [
        r
        for r in results
        if r["set"] == dataset and r["observed"] in GRASP_TYPES and r["max_stiffness"] is not None
    ]
    return (
        [r["object"] for r in rows],
        [r["observed"] for r in rows],
        [float(r["max_stiffness"]) for r in rows],
    )
