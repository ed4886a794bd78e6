"""A 3-axis accelerometer (IMU) fixed to a free body, sampled at 100 Hz (000 §Data Collection).

000 attaches a Pololu IMU to each object and records "the acceleration of IMU in three axis" at
100 Hz. At sample k (t_k = k h) the reading, in the body frame O (ASSUMPTION: mounted at the
body's origin, axes aligned), is the specific force

    a_k = R_WO(t_k)^T ( (v_WO(t_k) - v_WO(t_{k-1})) / h - g_W ) + sigma n_k       [m/s^2]

(+9.81 m/s^2 along the upward axis at rest), n_k from
:class:`~workbench.physics.sample_noise.SampleNoise`, then a first-order digital low-pass at
``bandwidth`` (ASSUMPTION 10 Hz, as LSM6-class parts offer; ``None`` disables it):
y_k = y_{k-1} + alpha (a_k - y_{k-1}), alpha = 1 - exp(-2 pi f_c h). The first samples, the
one-sample lag of the log and why the filter: ``urdf/ffa_hand/README.md``, "Object IMU".
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import Context, DiscreteValues, InputPort, LeafSystem, OutputPort

from workbench.physics.sample_noise import SampleNoise

__all__ = ["IMU_BANDWIDTH", "IMU_NOISE_STD", "ObjectIMU"]

#: [m/s^2] ASSUMPTION: 1-sigma noise per axis; an LSM6-class accelerometer (Pololu MinIMU-9)
#: has ~90 ug/sqrt(Hz), i.e. ~6e-3 m/s^2 over a 50 Hz band; rounded up to 0.01 m/s^2.
IMU_NOISE_STD = 0.01
#: [Hz] ASSUMPTION: the accelerometer's digital low-pass (README "Object IMU").
IMU_BANDWIDTH = 10.0


class ObjectIMU(LeafSystem):
    """Sampled specific force of one body (README "Object IMU").

    .. pydrake_system::
        name: ObjectIMU
        input_ports:
        - body_poses
        - body_spatial_velocities
        output_ports:
        - acceleration

    Inputs: the plant's ``body_poses`` (list of RigidTransform X_WB) and
    ``body_spatial_velocities`` (list of SpatialVelocity V_WB), indexed by BodyIndex.
    Output: ``acceleration`` (3) [m/s^2] in the IMU frame, held from the last sample.

    Args:
        body: BodyIndex of the body carrying the IMU.
        gravity: (3) [m/s^2] g_W, the plant's gravity vector.
        period: [s] sample period h > 0 (000: 100 Hz).
        noise_std: [m/s^2] sigma >= 0. seed: integer >= 0.
        bandwidth: [Hz] cutoff f_c of the first-order low-pass (< the Nyquist rate), or None.
    """

    def __init__(
        self,
        body: BodyIndex,
        gravity: np.ndarray,
        period: float = 0.01,
        noise_std: float = IMU_NOISE_STD,
        seed: int = 0,
        bandwidth: float | None = IMU_BANDWIDTH,
    ) -> None:
        super().__init__()
        if not isinstance(body, BodyIndex):
            raise ValueError(f"body = {body!r} must be a BodyIndex.")
        g = np.asarray(gravity, dtype=float).reshape(-1)
        if g.shape != (3,) or not np.all(np.isfinite(g)):
            raise ValueError(f"gravity = {gravity!r} must be 3 finite values [m/s^2].")
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period = {period!r} s must be finite and > 0.")
        if not (math.isfinite(noise_std) and noise_std >= 0):
            raise ValueError(f"noise_std = {noise_std!r} m/s^2 must be finite and >= 0.")
        if bandwidth is not None and not (
            math.isfinite(bandwidth) and 0 < bandwidth < 0.5 / period
        ):
            raise ValueError(
                f"bandwidth = {bandwidth!r} Hz must be in (0, {0.5 / period:g}) Hz (below the "
                "Nyquist rate) or None."
            )
        self._alpha = (
            1.0 if bandwidth is None else 1.0 - math.exp(-2 * math.pi * bandwidth * period)
        )
        self._body = int(body)
        self._g = g
        self._h = float(period)
        self._sigma = float(noise_std)
        self._noise = SampleNoise(seed, 3)
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()])
        )
        self._velocities = self.DeclareAbstractInputPort(
            "body_spatial_velocities", AbstractValue.Make([SpatialVelocity()])
        )
        # state: [previous v_WO (3), reading (3), sample count k]
        self._state = self.DeclareDiscreteState(np.concatenate([np.zeros(3), -g, [0.0]]))
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=self._h, offset_sec=0.0, update=self._update
        )
        self._out = self.DeclareVectorOutputPort(
            "acceleration", 3, self._calc, prerequisites_of_calc={self.xd_ticket()}
        )

    @property
    def period(self) -> float:
        """[s] sample period h."""
        return self._h

    def get_body_poses_input_port(self) -> InputPort:
        return self._poses

    def get_body_spatial_velocities_input_port(self) -> InputPort:
        return self._velocities

    def get_acceleration_output_port(self) -> OutputPort:
        return self._out

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        x = context.get_discrete_state(self._state).get_value()
        k = int(x[6])
        X_WO = self._poses.Eval(context)[self._body]
        v = np.asarray(self._velocities.Eval(context)[self._body].translational())
        a_W = (v - x[:3]) / self._h if k > 0 else np.zeros(3)
        raw = X_WO.rotation().inverse().multiply(a_W - self._g) + self._sigma * self._noise(k)
        alpha = self._alpha if k > 0 else 1.0
        reading = x[3:6] + alpha * (raw - x[3:6])
        discrete_state.get_mutable_vector(self._state).SetFromVector(
            np.concatenate([v, reading, [k + 1.0]])
        )

    def _calc(self, context: Context, output) -> None:
        output.SetFromVector(context.get_discrete_state(self._state).get_value()[3:6])
