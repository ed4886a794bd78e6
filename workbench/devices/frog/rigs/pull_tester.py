"""FROG holding-force and lifting rigs (004 §III-A, Fig. 6; §III-C, Fig. 7).

* :func:`pull_test`: the virtual Instron 5944 of 004 Fig. 6a. FROG is fixed, the object hangs on
  the crosshead (``FrogFixture(mount="pull")`` with a ``PullTester``), is lowered into the open
  gripper until just before contact (:func:`~workbench.devices.frog.diagram.placement_height`),
  grasped in the hard or soft mode and pulled out along W +z at a set speed. The load cell is the
  crosshead effort; the holding force is that effort minus the object weight (a load cell zeroed
  with the object hanging free). The test stops when the force exceeds the limit (250 N) or the
  object has left the gripper.
* :func:`lift_test`: the fragile-object grasp (004 §III-C): the object sits still in a locked
  fixture (``FrogFixture(mount="free")``, a stand-in for the table), is grasped, then released;
  it is "lifted" if it moves less than ``LIFT_DROP_THRESHOLD`` over ``LIFT_HOLD_TIME``.
* :func:`regrasp_test`: the quasi-static check of 004 §III-A (four 120 s measurements, each
  followed by a regrasp held 300 s; 23 min) in a shortened, equivalent form (see its docstring).
* :func:`holding_trial`, :func:`lift_trial`, :func:`regrasp_trial`: module-level sweep trials.

Seeds vary the placement only: a lateral offset uniform in +-``LATERAL_OFFSET`` per axis and a
yaw uniform in +-``YAW_OFFSET`` (ASSUMPTION: fixture repeatability); same seed, same result.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import Simulator

from workbench.core.arrays import readonly
from workbench.devices.frog.diagram import (
    FrogConfig,
    FrogDiagram,
    FrogFixture,
    PullTester,
    build_frog_diagram,
    central_object_position,
    placement_height,
)
from workbench.devices.frog.params.objects import FRAGILE, HOLDING
from workbench.devices.frog.rigs.closing import (
    CONTACT_THRESHOLD,
    NoContactTable,
    measure_no_contact_table,
)
from workbench.devices.frog.systems.grasp_mode_controller import MODES
from workbench.physics.objects import ObjectSpec

__all__ = [
    "FORCE_LIMIT",
    "GRASP_TIME",
    "PULL_SPEED",
    "LiftResult",
    "PullResult",
    "RegraspResult",
    "holding_trial",
    "lift_test",
    "lift_trial",
    "object_by_name",
    "pull_test",
    "regrasp_test",
    "regrasp_trial",
    "seeded_placement",
]

PULL_SPEED = 1e-3  # [m/s] crosshead speed, 004 §III-A
FORCE_LIMIT = 250.0  # [N] the test stops above this load, 004 §III-A / Fig. 6b
GRASP_TIME = 6.0  # [s] 5 s closing period (004 §II-B) + 1 s to settle before the pull
LATERAL_OFFSET = 1e-3  # [m] ASSUMPTION: placement repeatability of the fixture, per axis
YAW_OFFSET = math.radians(5.0)  # [rad] ASSUMPTION: yaw repeatability of the fixture
PLACEMENT_CLEARANCE = 2e-3  # [m] ASSUMPTION: "just before the object contacts" (004 §III-A)
EXIT_TRAVEL = 5e-3  # [m] no finger contact over this extension: the object has left
CHECK_TRAVEL = 0.25e-3  # [m] crosshead travel between termination checks
FINGER_TOP_MARGIN = 5e-3  # [m] object bottom this far above the highest finger point: left
LIFT_HOLD_TIME = 2.0  # [s] ASSUMPTION: hold after the release for the lift verdict
LIFT_DROP_THRESHOLD = 5e-3  # [m] ASSUMPTION: a lifted object moves less than this
SOFT_EPSILON = 0.1  # [N] 004 §III-A: eps = 0.6 N on the worn cable "is equivalent to eps = 0.1 N"
# 004 §III-A regrasp protocol: 4 measurements of 120 s, each followed by a 300 s regrasp hold.
REGRASP_MEASUREMENTS = 4
REGRASP_MEASUREMENT_TIME = 120.0  # [s]
REGRASP_HOLD_TIME = 300.0  # [s]
REGRASP_OPEN_TIME = 5.0  # [s] ASSUMPTION: the gripper opens (unwinds) for one closing period
SETTLE_TIME = 2.0  # [s] simulated after an analytic hold so contacts re-equilibrate


def object_by_name(name: str) -> ObjectSpec:
    """An object of the HOLDING or FRAGILE sets (004 §III-A, §III-C) by name."""
    for obj in HOLDING + FRAGILE:
        if obj.name == name:
            return obj
    names = ", ".join(o.name for o in HOLDING + FRAGILE)
    raise ValueError(f"unknown object {name!r}; expected one of {names}.")


@functools.lru_cache(maxsize=4)
def _table(config: FrogConfig) -> NoContactTable:
    """f_nc(p) of ``config`` (one 5 s no-contact closing per process, 004 §II-C)."""
    return measure_no_contact_table(config)


def _check_mode(mode: str) -> None:
    if mode not in MODES:
        raise ValueError(f"mode = {mode!r} is unknown; expected one of {', '.join(MODES)}.")


def seeded_placement(seed: int) -> tuple[float, float, float]:
    """(dx [m], dy [m], yaw [rad]) placement offsets of trial ``seed`` (uniform, documented
    ranges LATERAL_OFFSET and YAW_OFFSET)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed = {seed!r} must be an integer >= 0.")
    rng = np.random.default_rng(int(seed))
    dx, dy = rng.uniform(-LATERAL_OFFSET, LATERAL_OFFSET, 2)
    yaw = rng.uniform(-YAW_OFFSET, YAW_OFFSET)
    return float(dx), float(dy), float(yaw)


def _mode_config(mode: str, base: FrogConfig | None) -> FrogConfig:
    """``base`` in ``mode``; soft: eps = SOFT_EPSILON and f_nc measured on ``base``."""
    base = FrogConfig() if base is None else base
    changes: dict[str, object] = {"mode": mode}
    if mode == "soft":
        table = _table(dataclasses.replace(base, mode="hard", epsilon=SOFT_EPSILON))
        changes.update(
            f_nc_position=tuple(table.position),
            f_nc_tension=tuple(table.tension),
            epsilon=SOFT_EPSILON,
        )
    return dataclasses.replace(base, **changes)


def _pull_fixture(
    obj: ObjectSpec,
    position: tuple[float, float, float],
    rpy: tuple[float, float, float],
    speed: float,
    start: float,
) -> FrogFixture:
    """``obj`` on the crosshead at ``position``, pulled at ``speed`` [m/s] from ``start`` [s]."""
    pull = PullTester(speed=speed, start=start)
    return FrogFixture(obj, position=position, rpy=rpy, mount="pull", pull=pull)


def _touching(force: np.ndarray, n: int) -> dict[str, tuple[bool, ...]]:
    return {
        "proximal": tuple(bool(f > CONTACT_THRESHOLD) for f in force[:n]),
        "distal": tuple(bool(f > CONTACT_THRESHOLD) for f in force[n:]),
    }


# ------------------------------------------------------------------------------------ pull


@dataclass(frozen=True)
class PullResult:
    """One holding-force test (004 §III-A). Samples from the pull start, log period 5 ms.

    Attributes:
        object_name, mode, speed [m/s], seed: what was tested.
        position: [m] p_WO of the object centroid at the grasp; yaw [rad] its yaw.
        time: [s] since the pull start (k,).
        extension: [m] crosshead position (object displacement along W +z) (k,).
        force: [N] holding force, crosshead effort minus the object weight (k,).
        peak_force: [N] max of ``force``; extension_at_peak [m] where it occurs.
        limit_reached: the force exceeded ``force_limit`` and stopped the test.
        left_gripper: the object left the fingers (no contact over EXIT_TRAVEL, or above them).
        touching_before_pull: links touching at the pull start {"proximal", "distal"}: (n,)
            bools each.
        contact_before_pull: [N] (2n,) normal force per link at the pull start (proximal links
            of fingers 0..n-1, then distal).
        grasp_tension: [N] spool-side cable tension at the pull start.
        force_limit: [N] the load limit used.
        wall_time_rtf: simulated / wall time, set by the caller if measured (else NaN).
    """

    object_name: str
    mode: str
    speed: float
    seed: int
    position: tuple[float, float, float]
    yaw: float
    time: np.ndarray
    extension: np.ndarray
    force: np.ndarray
    peak_force: float
    extension_at_peak: float
    limit_reached: bool
    left_gripper: bool
    touching_before_pull: dict[str, tuple[bool, ...]]
    contact_before_pull: np.ndarray
    grasp_tension: float
    force_limit: float

    @property
    def grasp_type(self) -> str:
        """ "distal", "proximal", "both", "mixed" or "none" at the pull start (004 §II-D)."""
        p, d = (
            np.array(self.touching_before_pull["proximal"]),
            np.array(self.touching_before_pull["distal"]),
        )
        if not (p | d).any():
            return "none"
        if d.all() and not p.any():
            return "distal"
        if p.all() and not d.any():
            return "proximal"
        if p.all() and d.all():
            return "both"
        return "mixed"

    def curve(self, step: float = 0.5e-3) -> tuple[np.ndarray, np.ndarray]:
        """(extension [m], force [N]) resampled on a uniform extension grid of ``step`` [m]
        (running maximum of the extension, so the grid is monotone)."""
        x = np.maximum.accumulate(self.extension)
        grid = np.arange(0.0, max(x[-1], 0.0) + 0.5 * step, step)
        keep = np.concatenate([[True], np.diff(x) > 0])
        return grid, np.interp(grid, x[keep], self.force[keep])


def pull_test(
    obj: ObjectSpec,
    mode: str,
    *,
    speed: float = PULL_SPEED,
    seed: int = 0,
    force_limit: float = FORCE_LIMIT,
    grasp_time: float = GRASP_TIME,
    max_extension: float | None = None,
    placement: tuple[float, float, float] | None = None,
    config: FrogConfig | None = None,
) -> PullResult:
    """Grasp ``obj`` in ``mode`` and pull it out of FROG at ``speed`` [m/s] (004 §III-A).

    Args:
        obj: the object (sphere, cylinder, box or prism within FROG's grasp range).
        mode: "hard" or "soft" (soft: eps = SOFT_EPSILON, f_nc measured once per process).
        speed: [m/s] crosshead speed in (0, 0.5]; 1 mm/s in the paper.
        seed: placement seed (:func:`seeded_placement`); ignored if ``placement`` is given.
        force_limit: [N] the test stops when the holding force exceeds it.
        grasp_time: [s] closing time before the pull starts.
        max_extension: [m] stop after this extension; None: when the object bottom is
            FINGER_TOP_MARGIN above the highest point a finger can reach.
        placement: (dx [m], dy [m], yaw [rad]) instead of the seeded one.
        config: the gripper (its mode is overridden; the fixture is this rig's).
    """
    _check_mode(mode)
    if not (math.isfinite(speed) and 0 < speed <= 0.5):
        raise ValueError(f"speed = {speed!r} m/s must be in (0, 0.5] m/s (1 mm/s in 004 §III-A).")
    if not (math.isfinite(force_limit) and force_limit > 0):
        raise ValueError(f"force_limit = {force_limit!r} N must be > 0.")
    if not (math.isfinite(grasp_time) and grasp_time > 0):
        raise ValueError(f"grasp_time = {grasp_time!r} s must be > 0.")
    dx, dy, yaw = seeded_placement(seed) if placement is None else placement
    FrogFixture(obj, mount="pull")  # validates the object before the placement search
    rpy = (0.0, 0.0, yaw)
    z0 = placement_height(obj, clearance=PLACEMENT_CLEARANCE, lateral=(dx, dy), rpy=rpy)
    cfg = _mode_config(mode, config)
    fixture = _pull_fixture(obj, (dx, dy, z0), rpy, speed, grasp_time)
    g = cfg.geometry
    if max_extension is None:
        finger_top = g.flexure_height + g.finger_length
        max_extension = finger_top + FINGER_TOP_MARGIN - (z0 - obj.height / 2)
    if not (math.isfinite(max_extension) and max_extension > 0):
        raise ValueError(f"max_extension = {max_extension!r} m must be > 0.")
    frog = build_frog_diagram(cfg, fixture)
    simulator = Simulator(frog.diagram)
    simulator.Initialize()
    simulator.AdvanceTo(grasp_time)
    context = simulator.get_context()
    n = g.finger_count
    weight = obj.mass * 9.81
    contact0 = np.array(frog.port("frog.finger_contact_force").Eval(context))
    tension0 = float(frog.port("frog.tension").Eval(context)[0])
    x_index = int(frog.object_position_indices()[0])
    plant = frog.plant
    dt_check = CHECK_TRAVEL / speed
    limit_reached = left = False
    contact_seen = bool(contact0.sum() > CONTACT_THRESHOLD)
    last_contact_x = 0.0
    t = grasp_time
    while True:
        t += dt_check
        simulator.AdvanceTo(t)
        x = float(plant.GetPositions(plant.GetMyContextFromRoot(context))[x_index])
        force = float(frog.port("pull_tester.force").Eval(context)[0]) - weight
        touching = float(frog.port("frog.finger_contact_force").Eval(context).sum())
        if touching > CONTACT_THRESHOLD:
            contact_seen, last_contact_x = True, x
        if force > force_limit:
            limit_reached = True
            break
        if x >= max_extension or (x - last_contact_x >= EXIT_TRAVEL):
            left = x >= max_extension or contact_seen
            break
    frog.simulator = simulator
    log = frog.pull_force_log.FindLog(context)
    times = log.sample_times()
    keep = times >= grasp_time - 1e-9
    state = frog.state_log.FindLog(context)
    extension = np.interp(times[keep], state.sample_times(), state.data()[x_index])
    holding = log.data()[0, keep] - weight
    k = int(np.argmax(holding))
    return PullResult(
        object_name=obj.name,
        mode=mode,
        speed=float(speed),
        seed=int(seed),
        position=(dx, dy, z0),
        yaw=yaw,
        time=readonly(times[keep] - grasp_time),
        extension=readonly(extension),
        force=readonly(holding),
        peak_force=float(holding[k]),
        extension_at_peak=float(extension[k]),
        limit_reached=limit_reached,
        left_gripper=left,
        touching_before_pull=_touching(contact0, n),
        contact_before_pull=readonly(contact0),
        grasp_tension=tension0,
        force_limit=float(force_limit),
    )


def holding_trial(params: dict, seed: int) -> dict:
    """Sweep trial: ``params`` = {"object": name, "mode", "speed" [m/s]} (optional
    "placement_seed": int, else ``seed``). Returns JSON values, the curve every 0.5 mm."""
    placement_seed = int(params.get("placement_seed", seed))
    result = pull_test(
        object_by_name(params["object"]),
        params["mode"],
        speed=float(params["speed"]),
        seed=placement_seed,
    )
    grid, curve = result.curve()
    n = len(result.touching_before_pull["distal"])
    return {
        "peak_force_N": result.peak_force,
        "extension_at_peak_m": result.extension_at_peak,
        "limit_reached": result.limit_reached,
        "left_gripper": result.left_gripper,
        "grasp_type": result.grasp_type,
        "touching_proximal": list(result.touching_before_pull["proximal"]),
        "touching_distal": list(result.touching_before_pull["distal"]),
        "proximal_force_N": [float(f) for f in result.contact_before_pull[:n]],
        "distal_force_N": [float(f) for f in result.contact_before_pull[n:]],
        "grasp_tension_N": result.grasp_tension,
        "placement_seed": placement_seed,
        "position_m": list(result.position),
        "yaw_rad": result.yaw,
        "final_extension_m": float(result.extension[-1]),
        "curve_extension_m": [float(v) for v in grid],
        "curve_force_N": [float(v) for v in curve],
    }


# ------------------------------------------------------------------------------------ lift


@dataclass(frozen=True)
class LiftResult:
    """A grasp in a locked fixture, then a release (004 §III-C).

    Attributes:
        object_name, mode, seed: what was tested.
        time: [s] (k,); total_contact_force: [N] (k,) sum of the link normal forces.
        peak_contact_force: [N] max of ``total_contact_force`` (the crush criterion).
        crush_force: [N] the object's threshold (None if it cannot be damaged).
        crushed: peak_contact_force > crush_force.
        final_link_force: [N] (2n,) link normal forces at the release.
        drop: [m] how far the object's centroid fell during the hold after the release.
        lifted: drop < LIFT_DROP_THRESHOLD and the object is still touched at the end.
    """

    object_name: str
    mode: str
    seed: int
    time: np.ndarray
    total_contact_force: np.ndarray
    peak_contact_force: float
    crush_force: float | None
    crushed: bool
    final_link_force: np.ndarray
    drop: float
    lifted: bool


def lift_test(
    obj: ObjectSpec,
    mode: str,
    *,
    seed: int = 0,
    grasp_time: float = GRASP_TIME,
    hold_time: float = LIFT_HOLD_TIME,
    config: FrogConfig | None = None,
) -> LiftResult:
    """Grasp ``obj`` (locked at the distal-pad height, seeded offset) in ``mode``, release it
    and hold ``hold_time`` [s]; the peak total contact force is compared with its crush force."""
    _check_mode(mode)
    if not (math.isfinite(hold_time) and hold_time > 0):
        raise ValueError(f"hold_time = {hold_time!r} s must be > 0.")
    if not (math.isfinite(grasp_time) and grasp_time > 0):
        raise ValueError(f"grasp_time = {grasp_time!r} s must be > 0.")
    dx, dy, yaw = seeded_placement(seed)
    x0, y0, z0 = central_object_position()
    fixture = FrogFixture(obj, position=(x0 + dx, y0 + dy, z0), rpy=(0.0, 0.0, yaw), mount="free")
    frog = build_frog_diagram(_mode_config(mode, config), fixture)
    simulator = Simulator(frog.diagram)
    context = simulator.get_context()
    frog.set_object_locked(context, True)
    simulator.Initialize()
    simulator.AdvanceTo(grasp_time)
    link_force = np.array(frog.port("frog.finger_contact_force").Eval(context))
    plant = frog.plant
    z_index = int(frog.object_position_indices()[-1])
    z_release = float(plant.GetPositions(plant.GetMyContextFromRoot(context))[z_index])
    frog.set_object_locked(context, False)
    simulator.AdvanceTo(grasp_time + hold_time)
    z_end = float(plant.GetPositions(plant.GetMyContextFromRoot(context))[z_index])
    touched = float(frog.port("frog.finger_contact_force").Eval(context).sum()) > CONTACT_THRESHOLD
    log = frog.contact_log.FindLog(context)
    total = log.data().sum(axis=0)
    peak = float(total.max())
    drop = z_release - z_end
    return LiftResult(
        object_name=obj.name,
        mode=mode,
        seed=int(seed),
        time=readonly(log.sample_times()),
        total_contact_force=readonly(total),
        peak_contact_force=peak,
        crush_force=obj.crush_force,
        crushed=obj.crush_force is not None and peak > obj.crush_force,
        final_link_force=readonly(link_force),
        drop=float(drop),
        lifted=bool(drop < LIFT_DROP_THRESHOLD and touched),
    )


def lift_trial(params: dict, seed: int) -> dict:
    """Sweep trial: ``params`` = {"object": name, "mode"}; JSON values."""
    result = lift_test(object_by_name(params["object"]), params["mode"], seed=seed)
    n = result.final_link_force.size // 2
    return {
        "peak_contact_force_N": result.peak_contact_force,
        "crush_force_N": result.crush_force,
        "crushed": result.crushed,
        "drop_m": result.drop,
        "lifted": result.lifted,
        "distal_force_N": [float(f) for f in result.final_link_force[n:]],
        "proximal_force_N": [float(f) for f in result.final_link_force[:n]],
    }


# --------------------------------------------------------------------------------- regrasp


@dataclass(frozen=True)
class RegraspResult:
    """The shortened 004 §III-A quasi-static check (see :func:`regrasp_test`).

    Attributes:
        protocol_time: [s] (m,) start of each measurement on the paper's 23 min clock.
        holding_force: [N] (m,) mean holding force of each measurement's pull (004: "for each
            measurement, we calculate the average holding force"), over the pull until the
            object leaves.
        peak_force: [N] (m,) peak holding force of each measurement.
        slow_branch_state: [rad] (m,) mean dashpot position of the slowest proximal Maxwell
            branch at each pull start (the flexure memory carried between grasps).
        slope: [N/s] least-squares slope of ``holding_force`` against ``protocol_time``.
        relative_change: slope * 23 min / mean holding force [-].
        speed: [m/s] pull speed of the measurements.
    """

    protocol_time: np.ndarray
    holding_force: np.ndarray
    peak_force: np.ndarray
    slow_branch_state: np.ndarray
    slope: float
    relative_change: float
    speed: float


def _relax(x: np.ndarray, q: np.ndarray, decay: np.ndarray) -> np.ndarray:
    """Maxwell dashpots after a static hold: x_i <- q + (x_i - q) exp(-T / tau_i) (004 §II-B),
    exact for the linear branches when q does not move. ``decay`` = exp(-T / tau) (n, m)."""
    return q[:, None] + (x - q[:, None]) * decay


def regrasp_test(
    obj: ObjectSpec | None = None,
    *,
    mode: str = "soft",
    speed: float = 10e-3,
    measurements: int = REGRASP_MEASUREMENTS,
    seed: int = 0,
) -> RegraspResult:
    """004 §III-A quasi-static check on the 40 mm cylinder (default), shortened equivalently.

    Protocol (23 min): measurement k (120 s pull), then regrasp and hold 300 s, x4. In a hold the
    joints are still (the fingers rest on the object, the soft-mode tension is constant at fixed
    p), so the only states that change are the Maxwell dashpots, whose linear ODE
    tau_i dx_i/dt = q - x_i has the exact solution :func:`_relax`. Each measurement is therefore
    simulated as: the 5 s closing from the open pose with the dashpots carried over, the 300 s
    hold applied analytically (not before the first measurement) followed by SETTLE_TIME of
    simulation so the contacts re-equilibrate, then the pull at ``speed``; the rest of the 120 s
    measurement (fingers closed, still) and the opening (REGRASP_OPEN_TIME at the open pose q = 0)
    are again analytic holds. Only the moving phases are simulated, ~20 s instead of 1380 s.
    """
    _check_mode(mode)
    obj = object_by_name("cylinder_40mm") if obj is None else obj
    if not (isinstance(measurements, int) and measurements >= 2):
        raise ValueError(f"measurements = {measurements!r} must be an integer >= 2.")
    if not (math.isfinite(speed) and 0 < speed <= 0.5):
        raise ValueError(f"speed = {speed!r} m/s must be in (0, 0.5] m/s.")
    dx, dy, yaw = seeded_placement(seed)
    rpy = (0.0, 0.0, yaw)
    z0 = placement_height(obj, clearance=PLACEMENT_CLEARANCE, lateral=(dx, dy), rpy=rpy)
    x_state: np.ndarray | None = None
    times, means, peaks, slow = [], [], [], []
    clock = 0.0
    for k in range(measurements):
        hold = 0.0 if k == 0 else REGRASP_HOLD_TIME
        pull_start = GRASP_TIME + (SETTLE_TIME if hold > 0 else 0.0)
        fixture = _pull_fixture(obj, (dx, dy, z0), rpy, speed, pull_start)
        frog = build_frog_diagram(_mode_config(mode, None), fixture)
        maxwell = frog.flexures
        assert maxwell is not None
        tau = np.array([p.tau_branch for p in maxwell.params])
        simulator = Simulator(frog.diagram)
        context = simulator.get_context()
        mw_context = maxwell.GetMyMutableContextFromRoot(context)
        if x_state is not None:
            mw_context.SetDiscreteState(x_state.ravel())
        simulator.Initialize()
        simulator.AdvanceTo(GRASP_TIME)
        plant = frog.plant
        q_index = frog.joint_angle_indices()
        if hold > 0:
            q = plant.GetPositions(plant.GetMyContextFromRoot(context))[q_index]
            x = maxwell.branch_positions(mw_context)
            mw_context.SetDiscreteState(_relax(x, q, np.exp(-hold / tau)).ravel())
        clock += hold
        times.append(clock)
        slow.append(float(maxwell.branch_positions(mw_context)[0::2, -1].mean()))
        result = _finish_pull(frog, simulator, obj, speed, pull_start)
        means.append(float(result[0]))
        peaks.append(float(result[1]))
        pulled = result[2]
        # rest of the measurement (fingers closed and still), then the opening at q = 0
        q = plant.GetPositions(plant.GetMyContextFromRoot(context))[q_index]
        x = maxwell.branch_positions(mw_context)
        rest = max(REGRASP_MEASUREMENT_TIME - pulled, 0.0)
        x = _relax(x, q, np.exp(-rest / tau))
        x = _relax(x, np.zeros_like(q), np.exp(-REGRASP_OPEN_TIME / tau))
        x_state = x
        clock += REGRASP_MEASUREMENT_TIME
    t = np.array(times)
    f = np.array(means)
    slope = float(np.polyfit(t, f, 1)[0])
    total = (
        REGRASP_MEASUREMENTS * REGRASP_MEASUREMENT_TIME
        + (REGRASP_MEASUREMENTS - 1) * REGRASP_HOLD_TIME
    )
    return RegraspResult(
        protocol_time=readonly(t),
        holding_force=readonly(f),
        peak_force=readonly(peaks),
        slow_branch_state=readonly(slow),
        slope=slope,
        relative_change=float(slope * total / f.mean()),
        speed=float(speed),
    )


def _finish_pull(
    frog: FrogDiagram, simulator: Simulator, obj: ObjectSpec, speed: float, pull_start: float
) -> tuple[float, float, float]:
    """Pull until the object leaves; (mean holding force [N] while touched, peak [N], pull
    duration [s])."""
    context = simulator.get_context()
    simulator.AdvanceTo(pull_start)
    plant = frog.plant
    x_index = int(frog.object_position_indices()[0])
    weight = obj.mass * 9.81
    last_contact_x = 0.0
    t = pull_start
    while True:
        t += CHECK_TRAVEL / speed
        simulator.AdvanceTo(t)
        x = float(plant.GetPositions(plant.GetMyContextFromRoot(context))[x_index])
        if float(frog.port("frog.finger_contact_force").Eval(context).sum()) > CONTACT_THRESHOLD:
            last_contact_x = x
        if x - last_contact_x >= EXIT_TRAVEL or x > 0.2:
            break
    log = frog.pull_force_log.FindLog(context)
    times = log.sample_times()
    state = frog.state_log.FindLog(context)
    ext = np.interp(times, state.sample_times(), state.data()[x_index])
    keep = (times >= pull_start) & (ext <= last_contact_x)
    force = log.data()[0, keep] - weight
    mean = float(force.mean()) if force.size else 0.0
    return mean, float(force.max()) if force.size else 0.0, t - pull_start


def regrasp_trial(params: dict, seed: int) -> dict:
    """Sweep trial: ``params`` = {"speed" [m/s], optional "measurements"}; the 40 mm cylinder,
    soft mode."""
    measurements = int(params.get("measurements", REGRASP_MEASUREMENTS))
    result = regrasp_test(speed=float(params["speed"]), measurements=measurements, seed=seed)
    return {
        "protocol_time_s": [float(v) for v in result.protocol_time],
        "holding_force_N": [float(v) for v in result.holding_force],
        "peak_force_N": [float(v) for v in result.peak_force],
        "slow_branch_state_rad": [float(v) for v in result.slow_branch_state],
        "slope_N_per_s": result.slope,
        "relative_change": result.relative_change,
    }
