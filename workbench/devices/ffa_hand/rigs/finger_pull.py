"""Single-FFA pull test (000 §Characterization, Fig. 3A-F; §Performance, Fig. 8B), virtual.

A 50 mm cylinder lies across the clamped finger of
:func:`~workbench.devices.ffa_hand.finger_diagram.build_ffa_finger_diagram` (its ``add_extras``
hook adds the cylinder on the crosshead of :mod:`.crosshead`); the finger inflates for
``inflate_time`` and the crosshead pulls the cylinder up, out of the curl, at 8 mm/s; the peak
load-cell force up to the release is the maximum resistive grip force (6.05 +- 0.63 N at
120 kPa, :data:`PAPER_MAX_FORCE`). :func:`calibrate_friction` (run ``python -m
workbench.devices.ffa_hand.rigs.finger_pull``) fits ``FFAParams.pull_friction`` to that one
point; 0-90 kPa are predictions. Sweeps: :func:`pull_trial` (JSON; seeds vary the pressure
sensor's noise only).

Placement, order-of-magnitude physics, the calibration, the result table against Fig. 8B (the
shape disagrees with "increases exponentially") and the timing: ``urdf/ffa_hand/README.md``,
"Single-FFA pull test".
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from workbench.core.arrays import readonly
from workbench.core.quantity import part, quantity, relation, vector
from workbench.devices.ffa_hand.finger_diagram import (
    ExtrasHook,
    FFAFingerConfig,
    FFAFingerDiagram,
    build_ffa_finger_diagram,
)
from workbench.devices.ffa_hand.finger_model import DEFAULT_FINGER, check_pressure, segment_angle
from workbench.devices.ffa_hand.params.actuator import FFAParams, segment_count
from workbench.devices.ffa_hand.rigs.crosshead import (
    PULL_SPEED,
    CrossheadPullConfig,
    CrossheadPullResult,
    add_crosshead_cylinder,
    connect_crosshead,
    force_curve,
    pull_until_free,
    read_pull,
)

__all__ = [
    "CYLINDER_DIAMETER",
    "PAPER_MAX_FORCE",
    "PAPER_PRESSURES",
    "PULL_SPEED",
    "ExponentialFit",
    "PullConfig",
    "PullCurve",
    "PullResult",
    "build_pull_diagram",
    "calibrate_friction",
    "cylinder_position",
    "finger_points",
    "fit_exponential",
    "pull_curve",
    "pull_test",
    "pull_trial",
]

_FIXTURE_HEIGHT = 0.3  # [m] clamp height above the world origin (FFAFingerConfig default)
CYLINDER_DIAMETER = 50e-3  # [m] 000 §Characterization: "a cylinder with diameter of 50 mm"
#: [Pa] 000 §Characterization: 0-120 kPa "at incremental steps of 30 kPa".
PAPER_PRESSURES: tuple[float, ...] = (0.0, 30e3, 60e3, 90e3, 120e3)
#: [N] (mean, spread) at 120 kPa, 000 §Performance (Fig. 8B): "6.05 +- 0.63 N".
PAPER_MAX_FORCE: tuple[float, float] = (6.05, 0.63)


@dataclass(frozen=True)
class PullConfig(CrossheadPullConfig):
    """The virtual single-FFA pull rig (SI units): the crosshead test of
    :class:`~workbench.devices.ffa_hand.rigs.crosshead.CrossheadPullConfig` (its fields and
    defaults) on one finger.

    Attributes:
        params: the actuator (:class:`~workbench.devices.ffa_hand.params.actuator.FFAParams`).
        finger: Table 1 type (default the calibrated "III", 6 folds).
        cylinder_diameter: [m] (50 mm, 000).
        cylinder_offset: (x, z) [m] of the cylinder axis from the clamp (base along W +x,
            W +z up); None: :func:`cylinder_position`'s default placement.
    """

    params: FFAParams = part(FFAParams, source="000 Table 1, §Performance")
    finger: str = DEFAULT_FINGER
    cylinder_diameter: float = quantity(
        CYLINDER_DIAMETER, unit="m", low=0.0, high=0.2, low_open=True,
        source="000 §Characterization: 'a cylinder with diameter of 50 mm'",
    )  # fmt: skip
    cylinder_offset: tuple[float, float] | None = vector(
        None, unit="m", length=2, low=-0.5, high=0.5, optional=True,
        source="None: cylinder_position's placement (urdf/ffa_hand/README.md)",
    )  # fmt: skip

    @relation
    def _known_finger(self) -> str | None:
        """``finger`` is a Table 1 type (I .. V or thumb .. little) of whole folds."""
        try:
            segment_count(self.params, self.finger)
        except ValueError as err:
            return f"finger = {self.finger!r}: {err}"
        return None


def finger_points(params: FFAParams, pressure: float, finger: str = DEFAULT_FINGER) -> np.ndarray:
    """[m] (N + 1, 2) joint points and tip (x, z) of the free (no-load) finger at ``pressure``
    [Pa], relative to the clamp, in the rig's plane (base along W +x, curling toward W +z)."""
    n = segment_count(params, finger)
    phi = np.cumsum(np.full(n, float(segment_angle(params, pressure))))
    steps = params.fold_base * np.stack([np.cos(phi), np.sin(phi)], axis=1)
    return np.vstack([np.zeros(2), np.cumsum(steps, axis=0)])


def _distance_to_finger(point: np.ndarray, pts: np.ndarray) -> float:
    """[m] distance from ``point`` (x, z) to the polyline ``pts`` (the joint line)."""
    a, b = pts[:-1], pts[1:]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", point - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
    return float(np.linalg.norm(point - (a + t[:, None] * ab), axis=1).min())


def cylinder_position(config: PullConfig | None = None) -> tuple[float, float]:
    """(x, z) [m] of the cylinder axis from the clamp at placement (README "Single-FFA pull test",
    "Geometry"): ``config.cylinder_offset`` if given, else x = 0 (the pull line through the
    clamp's front edge, joint 1's axis) and z the lowest height at which the cylinder clears the
    unpressurised finger's folds by ``clearance`` (resting in the palm of the rest pose)."""
    cfg = PullConfig() if config is None else config
    if cfg.cylinder_offset is not None:
        return float(cfg.cylinder_offset[0]), float(cfg.cylinder_offset[1])
    p = cfg.params
    rest = finger_points(p, 0.0, cfg.finger)
    need = cfg.cylinder_diameter / 2 + p.thickness / 2 + cfg.clearance
    lo, hi = 0.0, need + p.fold_base * len(rest)  # z = 0 is on fold 1; hi clears every fold
    if _distance_to_finger(np.array([0.0, hi]), rest) < need:
        raise ValueError("cylinder_position: no clear placement above the clamp edge.")
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if _distance_to_finger(np.array([0.0, mid]), rest) >= need:
            hi = mid
        else:
            lo = mid
    return 0.0, float(hi)


@dataclass(frozen=True)
class PullResult(CrossheadPullResult):
    """One pull test at one pressure: the crosshead measurements
    (:class:`~workbench.devices.ffa_hand.rigs.crosshead.CrossheadPullResult`, along W +z) and
    the finger's pressures.

    Attributes:
        pressure_reference: [Pa] the requested test pressure.
        chamber_pressure: [Pa] chamber pressure at the pull start (what the loop reached).
        chamber_pressure_at_peak: [Pa] chamber pressure at the peak force.
        pressure_limit: [Pa] the controller's saturation limit.
    """

    pressure_reference: float
    chamber_pressure: float
    chamber_pressure_at_peak: float
    pressure_limit: float


def _add_cylinder(cfg: PullConfig, x_c: float, z_c: float) -> ExtrasHook:
    """The finger diagram's ``ExtrasHook`` adding the cylinder on its W +z
    crosshead, axis at (x_c, z_c) [m] from the clamp; handles "instance", "body", "joint",
    "params", "crosshead", "load_cell_log", "cylinder_state_log"."""
    store: dict[str, Any] = {}

    def add(plant: MultibodyPlant) -> Callable[[DiagramBuilder, MultibodyPlant], dict[str, Any]]:
        p_WC = [x_c, 0.0, _FIXTURE_HEIGHT + z_c]  # clamp at (0, 0, _FIXTURE_HEIGHT)
        instance, body, joint, _ = add_crosshead_cylinder(
            plant,
            cfg,
            cfg.cylinder_diameter / 2,
            cfg.params.pull_friction,
            RigidTransform(p_WC),
            [0.0, 0.0, 1.0],
        )
        store.update(instance=instance, body=body, joint=joint, params=cfg.params)

        def connect(builder: DiagramBuilder, plant: MultibodyPlant) -> dict[str, Any]:
            crosshead, load_log, state_log = connect_crosshead(builder, plant, instance, cfg)
            return {
                "crosshead": crosshead,
                "load_cell_log": load_log,
                "cylinder_state_log": state_log,
                **store,
            }

        return connect

    return add


def _finger_top(plant: MultibodyPlant, plant_context, rig: FFAFingerDiagram) -> float:
    """[m] the highest world z of the finger's segment boxes (their 8 corners)."""
    p = rig.extras["params"]
    t, w, l_seg = p.thickness, p.width, p.fold_base
    corners = np.array(
        [[sx * t / 2, sy * w / 2, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (0.0, l_seg)]
    ).T
    top = -math.inf
    for name in rig.joint_names:
        link = name.replace("joint_", "segment_")
        X_WS = plant.GetFrameByName(link, rig.model_instance).CalcPoseInWorld(plant_context)
        top = max(top, float((X_WS.multiply(corners))[2].max()))
    return top


def build_pull_diagram(
    pressure: float, config: PullConfig | None = None, meshcat: Meshcat | None = None
) -> FFAFingerDiagram:
    """The finger (``finger_diagram.build_ffa_finger_diagram``, reference
    ``pressure`` [Pa] from t = 0) with the cylinder on its crosshead (``extras``); Meshcat
    optional."""
    cfg = PullConfig() if config is None else config
    p = float(check_pressure(cfg.params, pressure))
    x_c, z_c = cylinder_position(cfg)
    duration = cfg.inflate_time + cfg.max_extension / cfg.speed + 1.0
    finger_cfg = FFAFingerConfig(
        params=dataclasses.replace(cfg.params, friction=cfg.params.pull_friction),
        finger=cfg.finger,
        time_step=cfg.time_step,
        schedule=((0.0, p),),
        duration=duration,
        gravity=False,
        fixture_height=_FIXTURE_HEIGHT,
        seed=cfg.seed,
        log_period=cfg.log_period,
    )
    return build_ffa_finger_diagram(
        finger_cfg, meshcat=meshcat, add_extras=_add_cylinder(cfg, x_c, z_c)
    )


def pull_test(pressure: float, config: PullConfig | None = None) -> PullResult:
    """Inflate the finger to ``pressure`` [Pa gauge, 0..max_pressure] around the cylinder and
    pull the cylinder along W +z at ``config.speed`` until it is released (README "Single-FFA
    pull test")."""
    cfg = PullConfig() if config is None else config
    if isinstance(pressure, bool) or not isinstance(pressure, (int, float, np.floating)):
        raise ValueError(f"pressure = {pressure!r} must be a number [Pa gauge].")
    p_ref = float(check_pressure(cfg.params, pressure))
    rig = build_pull_diagram(p_ref, cfg)
    plant = rig.plant
    simulator = Simulator(rig.diagram)
    simulator.Initialize()
    context = simulator.get_context()
    plant_context = plant.GetMyContextFromRoot(context)
    z0 = _FIXTURE_HEIGHT + cylinder_position(cfg)[1]  # cylinder axis height at x = 0
    record = pull_until_free(
        simulator,
        plant,
        rig.extras["body"],
        rig.extras["joint"],
        rig.extras["instance"],
        cfg,
        z0,
        cfg.cylinder_diameter / 2,
        lambda: _finger_top(plant, plant_context, rig),
    )
    fields, t_peak = read_pull(
        rig.extras["load_cell_log"], rig.extras["cylinder_state_log"], context, cfg, record
    )
    chamber = rig.loggers["chamber_pressure"].FindLog(context)
    t_ch, p_ch = chamber.sample_times(), chamber.data()[0]
    return PullResult(
        **fields,
        pressure_reference=p_ref,
        chamber_pressure=float(np.interp(cfg.inflate_time, t_ch, p_ch)),
        chamber_pressure_at_peak=float(np.interp(t_peak, t_ch, p_ch)),
        pressure_limit=float(rig.pressure_limit),
    )


@dataclass(frozen=True)
class ExponentialFit:
    """F(p) = a (exp(b p) - 1) fitted by least squares (README "Single-FFA pull test").

    Attributes:
        a: [N]; b: [1/Pa]; rms: [N] root-mean-square residual over the fitted points.
    """

    a: float
    b: float
    rms: float

    def __call__(self, pressure: Any) -> np.ndarray:
        return self.a * np.expm1(self.b * np.asarray(pressure, dtype=float))


def fit_exponential(pressures: Sequence[float], forces: Sequence[float]) -> ExponentialFit:
    """Least-squares F = a (e^{b p} - 1) through (pressures [Pa], forces [N]): for each b on a
    grid (then refined by golden section) a is linear; b > 0 means a convex, exponential-like
    rise, b -> 0 a straight line. Needs >= 2 points with p > 0."""
    p = np.asarray(pressures, dtype=float)
    f = np.asarray(forces, dtype=float)
    if p.shape != f.shape or p.ndim != 1 or np.count_nonzero(p > 0) < 2:
        raise ValueError(
            f"fit_exponential: need equal-length 1-D pressures and forces with >= 2 positive "
            f"pressures, got {p.shape} and {f.shape}."
        )

    def solve(b: float) -> tuple[float, float]:
        g = np.expm1(b * p) if abs(b) > 1e-15 else b * p
        gg = float(g @ g)
        a = float(g @ f) / gg if gg > 0 else 0.0
        return a, float(np.sum((a * g - f) ** 2))

    scale = 1.0 / max(float(p.max()), 1e-12)
    grid = np.linspace(1e-3, 30.0, 300) * scale
    sse = [solve(b)[1] for b in grid]
    i = int(np.argmin(sse))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    golden = (math.sqrt(5) - 1) / 2
    for _ in range(80):
        m1, m2 = hi - golden * (hi - lo), lo + golden * (hi - lo)
        if solve(m1)[1] < solve(m2)[1]:
            hi = m2
        else:
            lo = m1
    b = 0.5 * (lo + hi)
    a, err = solve(b)
    return ExponentialFit(a=a, b=float(b), rms=math.sqrt(err / len(p)))


@dataclass(frozen=True)
class PullCurve:
    """Pull tests over pressures (000 Fig. 8B).

    Attributes:
        pressures: [Pa] references (m,); chamber_pressure: [Pa] reached (m,).
        peak_force: [N] (m,); released: (m,) bools; fit: the exponential fit of peak vs chamber
            pressure (None with fewer than 2 positive pressures).
        results: the individual :class:`PullResult` s.
    """

    pressures: np.ndarray
    chamber_pressure: np.ndarray
    peak_force: np.ndarray
    released: tuple[bool, ...]
    fit: ExponentialFit | None
    results: tuple[PullResult, ...]


def pull_curve(
    pressures: Sequence[float] = PAPER_PRESSURES, config: PullConfig | None = None
) -> PullCurve:
    """:func:`pull_test` at each pressure [Pa] (000's 0-120 kPa in 30 kPa steps by default)."""
    ps = [float(v) for v in pressures]
    if not ps:
        raise ValueError("pull_curve: pressures must be a non-empty sequence [Pa].")
    results = tuple(pull_test(p, config) for p in ps)
    chamber = np.array([r.chamber_pressure for r in results])
    peaks = np.array([r.peak_force for r in results])
    fit = fit_exponential(chamber, peaks) if np.count_nonzero(chamber > 1e3) >= 2 else None
    return PullCurve(
        pressures=readonly(ps),
        chamber_pressure=readonly(chamber),
        peak_force=readonly(peaks),
        released=tuple(r.released for r in results),
        fit=fit,
        results=results,
    )


#: Keys of :func:`pull_trial`'s ``params`` that set :class:`PullConfig` fields.
_TRIAL_CONFIG_KEYS = ("speed", "time_step", "cylinder_diameter", "inflate_time")


def pull_trial(params: dict, seed: int) -> dict:
    """Sweep trial: ``params`` = {"pressure": Pa, optional "friction" (pull_friction), "finger",
    and any of ``speed``, ``time_step``, ``cylinder_diameter``, ``inflate_time``}; ``seed`` is
    the pressure sensor's noise seed. JSON values, the force curve every 0.5 mm."""
    if not isinstance(params, dict) or "pressure" not in params:
        raise ValueError(f"pull_trial: params = {params!r} must be a dict with 'pressure' [Pa].")
    unknown = set(params) - {"pressure", "friction", "finger", *_TRIAL_CONFIG_KEYS}
    if unknown:
        raise ValueError(
            f"pull_trial: unknown params {sorted(unknown)}; allowed: pressure, friction, finger, "
            f"{', '.join(_TRIAL_CONFIG_KEYS)}."
        )
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"pull_trial: seed = {seed!r} must be an integer >= 0.")
    ffa = FFAParams()
    if "friction" in params:
        ffa = dataclasses.replace(ffa, pull_friction=float(params["friction"]))
    changes = {k: float(params[k]) for k in _TRIAL_CONFIG_KEYS if k in params}
    if "finger" in params:
        changes["finger"] = str(params["finger"])
    cfg = PullConfig(params=ffa, seed=int(seed), **changes)
    r = pull_test(float(params["pressure"]), cfg)
    grid, curve = force_curve(r.extension, r.force)
    return {
        "pressure_reference_Pa": r.pressure_reference,
        "chamber_pressure_Pa": r.chamber_pressure,
        "chamber_pressure_at_peak_Pa": r.chamber_pressure_at_peak,
        "peak_force_N": r.peak_force,
        "extension_at_peak_m": r.extension_at_peak,
        "released": r.released,
        "release_extension_m": None if math.isnan(r.release_extension) else r.release_extension,
        "contact_before_pull_N": r.contact_before_pull,
        "limit_reached": r.limit_reached,
        "pull_friction": cfg.params.pull_friction,
        "seed": int(seed),
        "curve_extension_m": [float(v) for v in grid],
        "curve_force_N": [float(v) for v in curve],
    }


def calibrate_friction(
    target: float = PAPER_MAX_FORCE[0],
    pressure: float = PAPER_PRESSURES[-1],
    config: PullConfig | None = None,
    *,
    bracket: tuple[float, float] = (0.6, 1.5),
    tolerance: float = 0.02,
    max_iterations: int = 12,
) -> tuple[float, list[tuple[float, float]]]:
    """The ``pull_friction`` whose :func:`pull_test` peak at ``pressure`` [Pa] equals ``target``
    [N] (README "Single-FFA pull test", "Calibration"): secant steps on log F(mu) (F grows
    monotonically with
    mu), safeguarded by bisection inside the bracket once the target is bracketed.

    Returns:
        (mu, history): the coefficient and every (mu, peak force [N]) evaluated.

    Raises:
        ValueError: bad target/bracket, or no mu in [0, 3] reaches the target.
    """
    cfg = PullConfig() if config is None else config
    if not (math.isfinite(target) and target > 0):
        raise ValueError(f"calibrate_friction: target = {target!r} N must be > 0.")
    lo, hi = (float(v) for v in bracket)
    if not 0.0 < lo < hi <= 3.0:
        raise ValueError(
            f"calibrate_friction: bracket = {bracket!r} must satisfy 0 < lo < hi <= 3."
        )

    def force(mu: float) -> float:
        params = dataclasses.replace(cfg.params, pull_friction=mu)
        peak = pull_test(pressure, dataclasses.replace(cfg, params=params)).peak_force
        history.append((mu, peak))
        return peak

    history: list[tuple[float, float]] = []
    f_lo, f_hi = force(lo), force(hi)
    low_mu, high_mu = (lo, f_lo), (hi, f_hi)  # best brackets seen
    a, fa, b, fb = lo, f_lo, hi, f_hi
    for _ in range(max_iterations):
        if abs(fb - target) <= tolerance:
            return b, history
        la, lb = math.log(max(fa, 1e-6)), math.log(max(fb, 1e-6))
        mu = b + (math.log(target) - lb) * (b - a) / (lb - la) if lb != la else 0.5 * (a + b)
        if low_mu[1] < target < high_mu[1] and not low_mu[0] < mu < high_mu[0]:
            mu = 0.5 * (low_mu[0] + high_mu[0])  # bracketed: stay inside
        mu = min(max(mu, 1e-3), 3.0)
        fm = force(mu)
        if fm < target and mu > low_mu[0]:
            low_mu = (mu, fm)
        if fm > target and mu < high_mu[0]:
            high_mu = (mu, fm)
        a, fa, b, fb = b, fb, mu, fm
        if mu >= 3.0 and fm < target:
            raise ValueError(
                f"calibrate_friction: even mu = 3 gives {fm:.3g} N < target {target:g} N."
            )
    if abs(fb - target) <= tolerance:
        return b, history
    raise ValueError(
        f"calibrate_friction: no convergence in {max_iterations} steps: history {history!r}."
    )


if __name__ == "__main__":  # python -m ...rigs.finger_pull: the calibration and the curve
    import json
    import time

    start = time.perf_counter()
    mu, hist = calibrate_friction()
    print(json.dumps({"pull_friction": mu, "history": hist}, indent=1))
    params = dataclasses.replace(FFAParams(), pull_friction=mu)
    curve = pull_curve(PAPER_PRESSURES, PullConfig(params=params))
    for p, pc, f, rel in zip(
        curve.pressures, curve.chamber_pressure, curve.peak_force, curve.released, strict=True
    ):
        print(f"{p / 1e3:5.0f} kPa (chamber {pc / 1e3:6.1f} kPa): {f:6.3f} N released={rel}")
    if curve.fit is not None:
        fit = curve.fit
        print(f"fit a = {fit.a:.4g} N, b = {fit.b * 1e3:.4g} /kPa, rms {fit.rms:.3g} N")
    print(f"wall {time.perf_counter() - start:.1f} s")
