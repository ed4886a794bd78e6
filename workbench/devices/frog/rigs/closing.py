"""FROG closing rig: the no-contact table f_nc(p) and hard/soft grasps (004 §II-C, Fig. 4b).

* :func:`measure_no_contact_table`: close the gripper without an object for 5 s at 2 pi rad/s
  with the hard tension limit and record the spool-side tension against the cable position,
  giving f_nc(p) (004 §II-C: "we measure f_nc(p) by closing the gripper with no object contact").
* :func:`run_grasp`: a hard or soft grasp of an object (welded centrally, or any
  :class:`~workbench.devices.frog.params.fixture.FrogFixture`); time series of cable position,
  tension, joint angles and per-link contact forces.
* :func:`record_grasp_html`: the same grasp recorded in Meshcat to a self-contained HTML page.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator

from workbench.core import atomic
from workbench.core.arrays import readonly
from workbench.core.viewer import frame_camera
from workbench.devices.frog.diagram import (
    FrogConfig,
    FrogDiagram,
    FrogFixture,
    build_frog_diagram,
)
from workbench.devices.frog.params.flexure import (
    FROG_FLEXURE_NOMINAL,
    FROG_FLEXURE_TARGET_PEAK_TENSION,
    MaxwellParams,
)
from workbench.physics.objects import ObjectSpec

__all__ = [
    "DEFAULT_OBJECT",
    "GraspRun",
    "NoContactTable",
    "calibrate_flexure_scale",
    "measure_no_contact_table",
    "record_grasp_html",
    "run_grasp",
]

#: A 70 mm sphere, the medium holding-force object of 004 §III-A (mass ASSUMPTION: 100 g).
DEFAULT_OBJECT = ObjectSpec(
    name="sphere_70mm",
    shape="sphere",
    size=(0.070,),
    mass=0.1,
    friction=0.3,
    source="004 §III-A (70 mm sphere); friction 0.3 (EPU 40 on Onyx, §III-A)",
)
SMOOTHING_WINDOW = 20  # samples: the 20-sample (0.1 s at 200 Hz) moving average of 004 §II-D
TABLE_POINTS = 101  # samples of the resampled f_nc(p) table
CONTACT_THRESHOLD = 0.05  # [N] a link "touches" when its normal force exceeds this


@dataclass(frozen=True)
class NoContactTable:
    """f_nc(p) measured by a no-contact closing (004 §II-C).

    Attributes:
        position: [m] increasing cable positions of the table (uniform grid, TABLE_POINTS).
        tension: [N] f_nc on that grid: the raw spool-side tension smoothed with a
            SMOOTHING_WINDOW-sample centred moving average, made non-decreasing (running
            maximum) and linearly resampled.
        raw_position, raw_tension: [m], [N] the logged samples (log period of the config).
        duration: [s] length of the closing.
        max_joint_angle: [rad] largest flexure angle reached (did a limit stop the closing?).
    """

    position: np.ndarray
    tension: np.ndarray
    raw_position: np.ndarray
    raw_tension: np.ndarray
    duration: float
    max_joint_angle: float

    @property
    def max_tension(self) -> float:
        """[N] the largest f_nc (004 §II-E: at most ~30 % of the 10 N hard-grasp tension)."""
        return float(self.tension[-1])

    def __call__(self, p: float | np.ndarray) -> float | np.ndarray:
        """f_nc(p) [N], linear interpolation, held constant outside the table."""
        out = np.interp(p, self.position, self.tension)
        return float(out) if np.ndim(out) == 0 else out


@dataclass(frozen=True)
class GraspRun:
    """Time series of one closing (samples at the config's log period).

    Attributes:
        mode: "hard" or "soft".
        time: [s] (k,).
        cable_position: [m] wound cable p (k,).
        tension: [N] per cable section, spool side first (k, sections).
        tension_limit: [N] the controller's f(p) (k,).
        joint_angles: [rad] flexure angles (k, 2n): proximal, distal of finger 0, then 1, ...
        contact_force: [N] normal contact force per link (k, 2n): proximal links of fingers
            0..n-1, then distal links.
        finger_count: n.
        flexure_torque: [N m] torque of each flexure on its joint at the last sample (2n,), in
            the order of ``joint_angles`` (the plant's net actuation: PD + knee term).
    """

    mode: str
    time: np.ndarray
    cable_position: np.ndarray
    tension: np.ndarray
    tension_limit: np.ndarray
    joint_angles: np.ndarray
    contact_force: np.ndarray
    finger_count: int
    flexure_torque: np.ndarray

    @property
    def proximal_force(self) -> np.ndarray:
        """[N] (k, n) normal force on each proximal link."""
        return self.contact_force[:, : self.finger_count]

    @property
    def distal_force(self) -> np.ndarray:
        """[N] (k, n) normal force on each distal link."""
        return self.contact_force[:, self.finger_count :]

    def touching(self, k: int = -1) -> dict[str, np.ndarray]:
        """Which links touch at sample k: {"proximal": (n,) bool, "distal": (n,) bool}."""
        return {
            "proximal": self.proximal_force[k] > CONTACT_THRESHOLD,
            "distal": self.distal_force[k] > CONTACT_THRESHOLD,
        }


def _simulate(
    config: FrogConfig,
    duration: float,
    meshcat: Meshcat | None = None,
    fixture: FrogFixture | None = None,
) -> FrogDiagram:
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration = {duration!r} s must be finite and > 0 s.")
    frog = build_frog_diagram(config, fixture, meshcat)
    simulator = Simulator(frog.diagram)
    simulator.Initialize()
    if frog.visualizer is not None:
        frame_camera(meshcat, frog.plant)
        frog.visualizer.StartRecording()
    simulator.AdvanceTo(duration)
    if frog.visualizer is not None:
        frog.visualizer.StopRecording()
        frog.visualizer.PublishRecording()
    frog.simulator = simulator
    return frog


def _run(frog: FrogDiagram) -> GraspRun:
    assert frog.simulator is not None
    context = frog.simulator.get_context()
    tension = frog.tension_log.FindLog(context)
    state = frog.state_log.FindLog(context).data()
    return GraspRun(
        mode=frog.config.mode,
        time=readonly(tension.sample_times()),
        cable_position=readonly(frog.cable_position_log.FindLog(context).data()[0]),
        tension=readonly(tension.data().T),
        tension_limit=readonly(frog.limit_log.FindLog(context).data()[0]),
        joint_angles=readonly(state[frog.joint_angle_indices()].T),
        contact_force=readonly(frog.contact_log.FindLog(context).data().T),
        finger_count=frog.config.geometry.finger_count,
        flexure_torque=readonly(
            np.array(
                frog.plant.get_net_actuation_output_port().Eval(
                    frog.plant.GetMyContextFromRoot(context)
                )
            )
        ),
    )


def table_from_samples(
    position: np.ndarray, tension: np.ndarray, points: int = TABLE_POINTS
) -> tuple[np.ndarray, np.ndarray]:
    """Smooth (centred moving average), monotone-ise (running max) and resample f_nc(p)."""
    order = np.argsort(position, kind="stable")
    p = np.asarray(position, dtype=float)[order]
    f = np.asarray(tension, dtype=float)[order]
    window = min(SMOOTHING_WINDOW, p.size)
    kernel = np.ones(window) / window
    padded = np.pad(f, (window // 2, window - 1 - window // 2), mode="edge")
    smooth = np.maximum.accumulate(np.convolve(padded, kernel, mode="valid"))
    grid = np.linspace(p[0], p[-1], points)
    return grid, np.interp(grid, p, smooth)


def measure_no_contact_table(
    config: FrogConfig | None = None, duration: float = 5.0
) -> NoContactTable:
    """Close FROG without contact (hard limit, ``duration`` [s]) and tabulate f_nc(p).

    ``config`` defaults to ``FrogConfig()``; its mode is overridden (hard); no object.
    """
    base = FrogConfig() if config is None else config
    config = dataclasses.replace(base, mode="hard")
    run = _run(_simulate(config, duration))
    grid, f_nc = table_from_samples(run.cable_position, run.tension[:, 0])
    return NoContactTable(
        position=readonly(grid),
        tension=readonly(f_nc),
        raw_position=run.cable_position,
        raw_tension=readonly(run.tension[:, 0]),
        duration=duration,
        max_joint_angle=float(run.joint_angles.max()),
    )


def calibrate_flexure_scale(
    target_peak: float = FROG_FLEXURE_TARGET_PEAK_TENSION,
    nominal: MaxwellParams = FROG_FLEXURE_NOMINAL,
    duration: float = 5.0,
) -> float:
    """The flexure stiffness scale at which the no-contact closing peaks at ``target_peak`` [N].

    004 §II-E / Fig. 4b: a free 5 s closing needs at most 30 % of the 10 N hard-grasp tension.
    The peak f_nc is nearly proportional to the scale (quasi-static closing against the
    flexures; the cable stretch bends it slightly), so a proportional guess from the nominal
    flexure is refined by one secant step.
    """
    if not (math.isfinite(target_peak) and 0 < target_peak < 10.0):
        raise ValueError(f"target_peak = {target_peak!r} N must be in (0, 10) N (below f_max).")

    def peak(scale: float) -> float:
        flexure = nominal.scaled(scale)
        config = FrogConfig(proximal_flexure=flexure, distal_flexure=flexure)
        return float(measure_no_contact_table(config, duration).tension.max())

    s0 = 1.0
    f0 = peak(s0)
    s1 = s0 * target_peak / f0
    f1 = peak(s1)
    return s1 + (target_peak - f1) * (s1 - s0) / (f1 - f0)


def _grasp_config(mode: str, config: FrogConfig | None, table: NoContactTable | None) -> FrogConfig:
    base = FrogConfig() if config is None else config
    changes: dict[str, object] = {"mode": mode}
    if mode == "soft":
        table = measure_no_contact_table(base) if table is None else table
        changes["f_nc_position"] = tuple(table.position)
        changes["f_nc_tension"] = tuple(table.tension)
    return dataclasses.replace(base, **changes)


def _fixture(grasp_object: ObjectSpec | FrogFixture | None) -> FrogFixture | None:
    """A fixture as given, an object welded centrally, or None (no object)."""
    if grasp_object is None or isinstance(grasp_object, FrogFixture):
        return grasp_object
    return FrogFixture(grasp_object)


def run_grasp(
    mode: str,
    grasp_object: ObjectSpec | FrogFixture | None = DEFAULT_OBJECT,
    *,
    duration: float = 7.0,
    config: FrogConfig | None = None,
    table: NoContactTable | None = None,
    record_html: Path | str | None = None,
) -> GraspRun:
    """Grasp ``grasp_object`` in ``mode``: an ObjectSpec is welded centrally at the distal-pad
    height; a FrogFixture places and holds its object as it says; None closes on nothing.

    Soft mode uses ``table`` as f_nc(p), measuring it first on the same config if None. With
    ``record_html`` (``*.html``) the same simulation is recorded in Meshcat and written there as
    a self-contained page.
    """
    fixture = _fixture(grasp_object)
    config = _grasp_config(mode, config, table)
    if record_html is None:
        return _run(_simulate(config, duration, fixture=fixture))
    path = Path(record_html)
    if path.suffix.lower() != ".html":
        raise ValueError(f"record_html = {path} must be a file ending in .html.")
    meshcat = Meshcat(port=0)  # any free port: only the static page is kept
    try:
        run = _run(_simulate(config, duration, meshcat, fixture))
        atomic.write_text(path, meshcat.StaticHtml())
    finally:
        del meshcat
    return run


def record_grasp_html(
    mode: str,
    path: Path | str,
    grasp_object: ObjectSpec | FrogFixture | None = DEFAULT_OBJECT,
    *,
    duration: float = 7.0,
    config: FrogConfig | None = None,
    table: NoContactTable | None = None,
    meshcat: Meshcat | None = None,
) -> Path:
    """Record a ``mode`` grasp in Meshcat and write it as a self-contained HTML page to ``path``
    (``*.html``, written atomically). Returns the path."""
    path = Path(path)
    if path.suffix.lower() != ".html":
        raise ValueError(f"path = {path} must be a file ending in .html.")
    if meshcat is None:
        run_grasp(
            mode, grasp_object, duration=duration, config=config, table=table, record_html=path
        )
        return path
    _simulate(_grasp_config(mode, config, table), duration, meshcat, _fixture(grasp_object))
    atomic.write_text(path, meshcat.StaticHtml())
    return path
