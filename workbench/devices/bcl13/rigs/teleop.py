"""BCL-13 intuitive control runs: a hand-tracking recording through the 002 Fig. 5 diagram.

``run_teleoperation`` plays a recording (real:
:func:`~workbench.devices.bcl13.rigs.leap_recording.load_recording`; synthetic:
:func:`~workbench.devices.bcl13.rigs.leap_synthetic.synthesize`) through
:func:`~workbench.devices.bcl13.diagram.build_bcl13_diagram` and returns every logged signal as
arrays (:class:`TeleopLog`), with the tracking metrics of 002 Fig. 9: commanded (the filtered,
mapped angle sent as the pressure reference) vs achieved joint angle.
``record_pipeline`` is what ``workbench view bcl13 --record`` runs.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator

from workbench.core.arrays import readonly
from workbench.devices.bcl13.diagram import (
    BCL13Config,
    BCL13Handover,
    TrackingStream,
    build_bcl13_diagram,
    saturation_limit,
)
from workbench.devices.bcl13.rigs.leap_recording import load_recording
from workbench.devices.bcl13.rigs.leap_synthetic import SyntheticRecording, synthesize
from workbench.devices.bcl13.systems.supervisor import FIST, TRACKING

__all__ = [
    "DEMO_SCRIPT",
    "TeleopLog",
    "demo_recording",
    "record_pipeline",
    "run_teleoperation",
]

#: The demo gesture sequence (002 §II-D, §III-B): thumbs-up to start, release, open/close all
#: fingers, index-middle bending, the fist, open, a second hand entering (stop).
DEMO_SCRIPT: tuple[tuple[str, float], ...] = (
    ("open", 0.5),
    ("thumbs_up", 1.5),
    ("open", 1.0),
    ("open_close", 4.0),
    ("index_middle", 3.0),
    ("fist", 2.5),
    ("open", 1.5),
    ("second_hand", 2.0),
)


@dataclass(frozen=True)
class TeleopLog:
    """Signals of one run (read-only arrays; joints in B order, B-1..B-13).

    Attributes:
        time: (M,) [s] log times (BCL13Config.log_period).
        mode: (M,) supervisor mode codes (workbench.devices.bcl13.systems.supervisor).
        command: (M, 13) [rad] the Table I mapping of the supervisor's held Leap angles (raw).
        filtered: (M, 13) [rad] the Kalman-filtered command (the pressure loops' reference).
        angle, velocity: (M, 13) [rad], [rad/s] the achieved joint angles and rates.
        pressure_reference, measured_pressure, chamber_pressure: (M, 13) [Pa gauge].
        saturated: (M, 13) the saturation filter limited the reference.
        valve_time: (K,) [s], valve_command: (K, 26) inlet then exhaust flags at the controller
            period.
        object_position: (M, 3) [m] p_WO of the object (None in free air).
        max_pressure: [Pa] the joints' bearable pressure; pressure_limit: [Pa] the saturation
            filter's limit (:func:`workbench.devices.bcl13.diagram.saturation_limit`).
        wall_time: [s] wall-clock time of the simulation.
    """

    time: np.ndarray
    mode: np.ndarray
    command: np.ndarray
    filtered: np.ndarray
    angle: np.ndarray
    velocity: np.ndarray
    pressure_reference: np.ndarray
    measured_pressure: np.ndarray
    chamber_pressure: np.ndarray
    saturated: np.ndarray
    valve_time: np.ndarray
    valve_command: np.ndarray
    object_position: np.ndarray | None
    max_pressure: float
    pressure_limit: float
    wall_time: float

    @property
    def duration(self) -> float:
        """[s] simulated time."""
        return float(self.time[-1])

    def tracking_mask(self, settle: float = 0.5) -> np.ndarray:
        """(M,) samples in TRACKING at least ``settle`` [s] after tracking (re)started."""
        tracking = self.mode == TRACKING
        out = np.zeros_like(tracking)
        start = None
        for i, on in enumerate(tracking):
            if on and start is None:
                start = self.time[i]
            elif not on:
                start = None
            out[i] = on and self.time[i] - start >= settle
        return out

    def tracking_rms(self, settle: float = 0.5) -> np.ndarray:
        """(13,) [rad] RMS of achieved - commanded (filtered) angle over :meth:`tracking_mask`."""
        mask = self.tracking_mask(settle)
        if not np.any(mask):
            raise ValueError("the run has no TRACKING samples to score.")
        err = self.angle[mask] - self.filtered[mask]
        return np.sqrt(np.mean(err**2, axis=0))

    def tracking_lag(self, max_lag: float = 0.3, settle: float = 0.5) -> np.ndarray:
        """(13,) [s] the delay tau minimising the RMS of angle(t) - filtered(t - tau) over the
        tracking samples (the pneumatic loop's lag behind its reference); NaN for a joint that
        did not move (commanded range < 0.05 rad)."""
        if not 0 < max_lag <= settle:
            raise ValueError(f"max_lag = {max_lag!r} s must be in (0, settle = {settle!r} s].")
        mask = self.tracking_mask(settle)
        dt = float(np.median(np.diff(self.time)))
        shifts = range(round(max_lag / dt) + 1)
        idx = np.flatnonzero(mask)
        # the same samples for every shift, each compared with a reference sample inside the
        # tracking stretch (settle >= max_lag: the shifted sample is still tracking)
        idx = idx[idx >= shifts[-1]]
        idx = idx[mask[idx - shifts[-1]]]
        out = np.full(self.angle.shape[1], np.nan)
        for j in range(self.angle.shape[1]):
            ref = self.filtered[:, j]
            if idx.size == 0 or np.ptp(ref[idx]) < 0.05:
                continue
            costs = [np.mean((self.angle[idx, j] - ref[idx - s]) ** 2) for s in shifts]
            out[j] = int(np.argmin(costs)) * dt
        return out

    def valve_switches(self) -> np.ndarray:
        """(13, 2) number of openings (0 -> 1) of each joint's inlet and exhaust valve."""
        cmd = self.valve_command > 0.5
        opened = np.sum(cmd[1:] & ~cmd[:-1], axis=0)
        n = cmd.shape[1] // 2
        return np.stack([opened[:n], opened[n:]], axis=1)

    def fist_pressure(self) -> np.ndarray:
        """(13,) [Pa] mean measured pressure over the last half of the FIST samples (NaN if
        the run has none)."""
        idx = np.flatnonzero(self.mode == FIST)
        if idx.size == 0:
            return np.full(self.angle.shape[1], np.nan)
        tail = idx[idx.size // 2 :]
        return self.measured_pressure[tail].mean(axis=0)


def _log_data(logger, context) -> tuple[np.ndarray, np.ndarray]:
    log = logger.FindLog(context)
    return np.asarray(log.sample_times()), np.asarray(log.data()).T


def run_teleoperation(
    stream: TrackingStream,
    config: BCL13Config | None = None,
    *,
    handover: BCL13Handover | None = None,
    duration: float | None = None,
    meshcat: Meshcat | None = None,
) -> TeleopLog:
    """Simulate ``stream`` through the BCL-13 diagram for ``duration`` [s] (default: to the
    last sample), with the object of ``handover`` (None: free air). With ``meshcat`` the run is
    recorded into it and published."""
    cfg = BCL13Config() if config is None else config
    built = build_bcl13_diagram(stream, cfg, handover, meshcat=meshcat)
    end = built.duration if duration is None else float(duration)
    if not (math.isfinite(end) and end > 0):
        raise ValueError(f"duration = {duration!r} s must be finite and > 0.")
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    visualizer = None
    if meshcat is not None:
        from pydrake.geometry import MeshcatVisualizer

        visualizer = next(s for s in built.diagram.GetSystems() if isinstance(s, MeshcatVisualizer))
        visualizer.StartRecording()
    start = time.perf_counter()
    simulator.AdvanceTo(end)
    wall = time.perf_counter() - start
    if visualizer is not None:
        visualizer.StopRecording()
        visualizer.PublishRecording()
    data = {name: _log_data(logger, context) for name, logger in built.loggers.items()}
    t, mode = data["mode"]
    n = len(cfg.params.stiffness)
    joint = data["joint_state"][1]
    obj = data.get("object_state")
    m = t.size  # every slow logger publishes at the same times

    def take(name: str) -> np.ndarray:
        return readonly(data[name][1][:m])

    return TeleopLog(
        time=readonly(t),
        mode=readonly(np.rint(mode[:, 0]).astype(int)),
        command=take("command"),
        filtered=take("filtered"),
        angle=readonly(joint[:m, :n]),
        velocity=readonly(joint[:m, n:]),
        pressure_reference=take("pressure_reference"),
        measured_pressure=take("measured_pressure"),
        chamber_pressure=take("chamber_pressure"),
        saturated=readonly(data["saturated"][1][:m] > 0.5),
        valve_time=readonly(data["valve_command"][0]),
        valve_command=readonly(data["valve_command"][1]),
        object_position=None if obj is None else readonly(obj[1][:m, 4:7]),
        max_pressure=cfg.params.max_pressure,
        pressure_limit=saturation_limit(cfg),
        wall_time=wall,
    )


def demo_recording(seed: int = 0) -> SyntheticRecording:
    """The :data:`DEMO_SCRIPT` gestures from the synthetic tracker (right hand, palm down,
    above the LMC's centre: its best region)."""
    return synthesize(DEMO_SCRIPT, seed=seed)


def record_pipeline(
    meshcat: Meshcat, *, duration: float | None = None, recording: Path | None = None
) -> None:
    """``workbench view bcl13 --record``: play ``recording`` (a CSV, see
    :mod:`workbench.devices.bcl13.rigs.leap_recording`; None: :func:`demo_recording`) through the
    whole pipeline into ``meshcat`` and publish the animation."""
    stream = demo_recording().recording if recording is None else load_recording(recording)
    log = run_teleoperation(stream, duration=duration, meshcat=meshcat)
    print(
        f"bcl13: played {log.duration:.2f} s of {'the demo' if recording is None else recording}"
        f" in {log.wall_time:.1f} s wall"
    )
