"""Virtual torsion tester of 004 §II-B, Fig. 3a: a servo twists a flexure, a sensor reads torque.

The rig is a small Drake Diagram: a ``TrajectorySource`` (the servo angle, zero-order held at the
sensor's sample instants) -> :class:`~workbench.devices.frog.systems.maxwell_joint.MaxwellJoints`
-> a ``VectorLogSink`` sampling the flexure torque at the same instants. The model's time step is
the sensor's sample period; its exponential update is exact for a held angle, so the record is
the exact sampled response of the continuous model to the zero-order-held servo angle.

Modelled hardware (all ASSUMPTION, 004 names the parts only):

* servo (Dynamixel MX-28, position controlled): the recorded angle is the servo's angle. Its
  position loop is fast against the <= 0.25 Hz test signals, so by default the angle follows the
  command exactly; ``servo_time_constant`` > 0 adds a first-order lag (exact discretisation).
* torque sensor (ATI Gamma SI-32-2.5): reads the reaction torque (the torque the servo applies,
  minus the flexure's restoring torque; positive for a positive twist, as in Fig. 3b-c) plus
  white Gaussian noise of standard deviation ``torque_noise`` drawn from ``seed``. The default
  3.4e-3 N m lumps sensor noise and flexure-to-flexure scatter so that a perfect model scores
  MSE ~ 1.16e-5 N^2 m^2, the order of the paper's 1.2e-5 (004 §II-B); it is calibrated, not
  predicted. The ATI's own resolution (~5e-4 N m) is below it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import scipy.signal
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from workbench.core.quantity import part, quantity, relation, validate
from workbench.devices.frog.params.flexure import FROG_PROXIMAL_FLEXURE, MaxwellParams
from workbench.devices.frog.systems.maxwell_joint import MaxwellJoints

# ASSUMPTION: lumped torque noise [N m], see the module docstring (004 §II-B MSE 1.2e-5 N^2 m^2).
DEFAULT_TORQUE_NOISE = 3.4e-3
# ASSUMPTION: 50 Hz sampling: 200 samples per period at the chirp's top 0.25 Hz, and a 4000 s
# chirp stays at 2e5 samples. (The ATI DAQ can sample much faster.)
DEFAULT_SAMPLE_RATE = 50.0


@dataclass(frozen=True)
class ChirpSignal:
    """Exponential chirp q(t) = offset + A sin(phi(t)), 004 §II-B (0.25-0.0005 Hz, 0.35 rad, pi/4).

    phi(t) = 2 pi f0 T / ln(f1/f0) ((f1/f0)^(t/T) - 1): the instantaneous frequency falls from
    ``f_start`` to ``f_end`` geometrically over ``duration``. The default 4000 s gives the slowest
    decade (5e-3 to 5e-4 Hz) about three cycles: the last period alone is 2000 s.

    Attributes:
        f_start: [Hz] starting (highest) frequency.
        f_end: [Hz] final (lowest) frequency, < f_start.
        amplitude: [rad] sine amplitude, > 0.
        offset: [rad] mean angle; the flexure is pre-relaxed here before the chirp.
        duration: [s] length of the sweep.
    """

    f_start: float = quantity(0.25, unit="Hz", low=0.0, low_open=True, source="004 §II-B")
    f_end: float = quantity(0.0005, unit="Hz", low=0.0, low_open=True, source="004 §II-B")
    amplitude: float = quantity(0.35, unit="rad", low=0.0, low_open=True, source="004 §II-B")
    offset: float = quantity(math.pi / 4, unit="rad", source="004 §II-B")
    duration: float = quantity(
        4000.0,
        unit="s",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: ~3 cycles in the slowest decade (class docstring)",
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _sweeps_downwards(self) -> str | None:
        if not self.f_end < self.f_start:
            return (
                f"f_end = {self.f_end!r} Hz must be below f_start = {self.f_start!r} Hz (the "
                "sweep runs downwards, 004 §II-B)."
            )
        return None

    @classmethod
    def quick(cls) -> ChirpSignal:
        """The same band in 3000 s (CI): ~2 cycles in the slowest decade."""
        return cls(duration=3000.0)

    def angle(self, t: np.ndarray) -> np.ndarray:
        """[rad] chirp angle at times ``t`` [s]."""
        t = np.asarray(t, dtype=float)
        ratio = self.f_end / self.f_start
        phase = (2 * math.pi * self.f_start * self.duration / math.log(ratio)) * (
            ratio ** (t / self.duration) - 1.0
        )
        return self.offset + self.amplitude * np.sin(phase)


@dataclass(frozen=True)
class StepSignal:
    """Step from a relaxed flexure at 0 to ``angle`` at t = 0, held ``duration`` (004 Fig. 3c)."""

    angle: float = quantity(math.pi / 4, unit="rad", source="004 §II-B")
    duration: float = quantity(
        500.0, unit="s", low=0.0, low_open=True, source="004 §II-B ('over 500 seconds')"
    )

    def __post_init__(self) -> None:
        validate(self)


@dataclass(frozen=True)
class StaircaseSignal:
    """Steady-state staircase for 004 Fig. 3b: angles 0, d, 2d, ... <= max_angle, each held.

    The torque at the end of a hold is the mean over its last ``average`` seconds. A hold of
    300 s (3 tau_slow) leaves k_slow * d * e^-3 ~ 5e-5 N m of the last increment unrelaxed.

    Attributes:
        max_angle: [rad] last angle of the staircase.
        increment: [rad] angle step, > 0, <= max_angle.
        hold: [s] time at each angle, > average.
        average: [s] averaging window at the end of each hold, > 0.
    """

    max_angle: float = quantity(
        1.6,
        unit="rad",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: beyond the 1.25 rad knee of 004 Fig. 3b",
    )
    increment: float = quantity(
        0.05, unit="rad", low=0.0, low_open=True, source="ASSUMPTION: 33 steps to 1.6 rad"
    )
    hold: float = quantity(
        300.0, unit="s", low=0.0, low_open=True, source="ASSUMPTION: 3 tau_slow (class docstring)"
    )
    average: float = quantity(
        40.0, unit="s", low=0.0, low_open=True, source="ASSUMPTION: end-of-hold window"
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _increment_fits(self) -> str | None:
        if self.increment > self.max_angle:
            return (
                f"increment = {self.increment!r} rad must be <= max_angle = {self.max_angle!r} rad."
            )
        return None

    @relation
    def _average_within_hold(self) -> str | None:
        if self.average >= self.hold:
            return f"average = {self.average!r} s must be shorter than hold = {self.hold!r} s."
        return None

    @property
    def angles(self) -> np.ndarray:
        """[rad] the held angles."""
        count = math.floor(self.max_angle / self.increment + 1e-9)
        return self.increment * np.arange(count + 1)


@dataclass(frozen=True)
class TorsionRecord:
    """One sampled test: arrays of equal length, sampled at ``sample_rate``.

    Attributes:
        time: [s] sample instants k / sample_rate.
        angle: [rad] servo angle.
        torque: [N m] measured reaction torque (noise included).
        torque_true: [N m] noise-free reaction torque of the model.
        sample_rate: [Hz].
        torque_noise: [N m] noise standard deviation used.
        seed: seed of the noise draw.
    """

    time: np.ndarray
    angle: np.ndarray
    torque: np.ndarray
    torque_true: np.ndarray
    sample_rate: float
    torque_noise: float
    seed: int


@dataclass(frozen=True)
class StaircaseRecord:
    """Steady-state torque [N m] at each held angle [rad], and the full record."""

    angles: np.ndarray
    torque: np.ndarray
    torque_true: np.ndarray
    record: TorsionRecord


@dataclass(frozen=True)
class TorsionTester:
    """The virtual torsion tester (004 Fig. 3a) around one flexure.

    Attributes:
        params: the flexure under test (the "true" flexure).
        sample_rate: [Hz] sensor sample rate; also the model's time step 1 / sample_rate.
        torque_noise: [N m] standard deviation of the sensor noise, >= 0.
        servo_time_constant: [s] first-order servo lag, >= 0 (0: the angle follows exactly).
    """

    params: MaxwellParams = part(
        MaxwellParams,
        default=FROG_PROXIMAL_FLEXURE,
        source="FROG's calibrated flexure, 004 §II-B",
    )
    sample_rate: float = quantity(
        DEFAULT_SAMPLE_RATE,
        unit="Hz",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: see DEFAULT_SAMPLE_RATE",
    )
    torque_noise: float = quantity(
        DEFAULT_TORQUE_NOISE,
        unit="N m",
        low=0.0,
        source="ASSUMPTION: lumped noise, calibrated on 004 §II-B's MSE (module docstring)",
    )
    servo_time_constant: float = quantity(
        0.0,
        unit="s",
        low=0.0,
        source="ASSUMPTION: the MX-28 position loop is fast against <= 0.25 Hz signals",
    )

    def __post_init__(self) -> None:
        validate(self)

    def _at_rate(self, sample_rate: float | None) -> float:
        """[Hz] ``sample_rate`` (validated like the field) or the tester's own."""
        if sample_rate is None:
            return self.sample_rate
        return dataclasses.replace(self, sample_rate=sample_rate).sample_rate

    # --- simulation through the LeafSystem
    def simulate(
        self,
        angle: np.ndarray,
        params: MaxwellParams | None = None,
        relaxed_at: float | None = None,
        sample_rate: float | None = None,
    ) -> np.ndarray:
        """Noise-free reaction torque [N m] at each sample of ``angle`` [rad] (zero-order held).

        Args:
            angle: servo angle at the instants k / sample_rate, at least 2 samples.
            params: flexure to simulate (default: the tester's flexure).
            relaxed_at: [rad] angle at which the flexure starts relaxed (default: angle[0]).
            sample_rate: [Hz] override of the tester's sample rate.
        """
        params = self.params if params is None else params
        rate = self._at_rate(sample_rate)
        angle = np.asarray(angle, dtype=float)
        if angle.ndim != 1 or angle.size < 2 or not np.all(np.isfinite(angle)):
            raise ValueError(
                f"angle must be a 1-D array of >= 2 finite values [rad]; got {angle!r}."
            )
        h = 1.0 / rate
        n = angle.size
        # Breaks half a period before each sample, so the sampler never lands on a break.
        breaks = (np.arange(n + 1) - 0.5) * h
        values = np.append(angle, angle[-1])[None, :]
        builder = DiagramBuilder()
        source = builder.AddSystem(
            TrajectorySource(PiecewisePolynomial.ZeroOrderHold(breaks, values))
        )
        joint = builder.AddSystem(MaxwellJoints(params, h))
        builder.Connect(source.get_output_port(), joint.get_joint_position_input_port())
        logger = LogVectorOutput(joint.get_torque_output_port(), builder, publish_period=h)
        diagram = builder.Build()
        simulator = Simulator(diagram)
        context = simulator.get_mutable_context()
        start = angle[0] if relaxed_at is None else float(relaxed_at)
        joint.set_relaxed(joint.GetMyMutableContextFromRoot(context), [start])
        simulator.AdvanceTo((n - 1) * h)
        log = logger.FindLog(context)
        data = log.data()[0]
        if data.size != n or abs(log.sample_times()[-1] - (n - 1) * h) > 1e-6 * h:
            raise RuntimeError(f"logger returned {data.size} samples, expected {n}.")
        return -data  # reaction torque: what the servo applies = minus the flexure's torque

    def _servo(self, command: np.ndarray, h: float, start: float) -> np.ndarray:
        if self.servo_time_constant == 0.0:
            return command
        b = math.exp(-h / self.servo_time_constant)  # exact first-order lag, command held
        zi = scipy.signal.lfiltic([0.0, 1.0 - b], [1.0, -b], y=[start], x=[start])
        return scipy.signal.lfilter([0.0, 1.0 - b], [1.0, -b], command, zi=zi)[0]

    def _record(
        self, command: np.ndarray, start: float, seed: int, sample_rate: float | None = None
    ) -> TorsionRecord:
        if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
            raise ValueError(f"seed = {seed!r} must be an integer >= 0.")
        rate = self.sample_rate if sample_rate is None else sample_rate
        h = 1.0 / rate
        angle = self._servo(command, h, start)
        true = self.simulate(angle, relaxed_at=start, sample_rate=rate)
        rng = np.random.default_rng(seed)
        noisy = true + rng.normal(0.0, self.torque_noise, size=true.size)
        time = h * np.arange(angle.size)
        return TorsionRecord(time, angle, noisy, true, rate, self.torque_noise, int(seed))

    def _times(self, duration: float, rate: float) -> np.ndarray:
        return np.arange(round(duration * rate) + 1) / rate

    # --- the tests of 004 §II-B
    def run_chirp(self, signal: ChirpSignal | None = None, seed: int = 0) -> TorsionRecord:
        """Chirp test: flexure pre-relaxed at the offset, then the sweep (004 §II-B)."""
        signal = ChirpSignal() if signal is None else signal
        command = signal.angle(self._times(signal.duration, self.sample_rate))
        return self._record(command, signal.offset, seed)

    def run_step(self, signal: StepSignal | None = None, seed: int = 0) -> TorsionRecord:
        """Step test: relaxed at 0, the servo jumps to ``signal.angle`` at t = 0 (Fig. 3c)."""
        signal = StepSignal() if signal is None else signal
        t = self._times(signal.duration, self.sample_rate)
        return self._record(np.full(t.size, float(signal.angle)), 0.0, seed)

    def run_staircase(
        self, signal: StaircaseSignal | None = None, seed: int = 0, sample_rate: float = 5.0
    ) -> StaircaseRecord:
        """Steady-state staircase (Fig. 3b), sampled at ``sample_rate`` [Hz] (exact for holds).

        The default 5 Hz keeps a 33 x 300 s staircase at 5e4 samples; the averaged end-of-hold
        torque then has noise torque_noise / sqrt(average * sample_rate) ~ 2.4e-4 N m.
        """
        signal = StaircaseSignal() if signal is None else signal
        rate = self._at_rate(sample_rate)
        per_hold = round(signal.hold * rate)
        window = round(signal.average * rate)
        if window < 1:
            raise ValueError(
                f"StaircaseSignal.average = {signal.average!r} s holds no sample at {rate:g} Hz."
            )
        angles = signal.angles
        command = np.repeat(angles, per_hold)
        record = self._record(command, 0.0, seed, sample_rate=rate)
        ends = np.arange(1, angles.size + 1) * per_hold
        torque = np.array([record.torque[e - window : e].mean() for e in ends])
        torque_true = np.array([record.torque_true[e - window : e].mean() for e in ends])
        return StaircaseRecord(angles, torque, torque_true, record)
