"""n gauge pressure sensors sampled by an ADC: noise, quantisation, range saturation (002 Fig. 4).

Per channel, at sample k (t_k = k h, h = ``params.sample_period``), with the true gauge pressure
p_k [Pa] from the input port:

    y_k = clip(q round((p_k + sigma n_k) / q), range_low, range_high)

with q = ``params.resolution`` (no rounding when q = 0), sigma = ``params.noise_std`` and
n_k ~ N(0, 1) the draws of sample k (:class:`~workbench.physics.sample_noise.SampleNoise`: a
pure function of the seed and k, whatever the context history). A (noisy, quantised) value
beyond an end of the range reads that end: the sensor saturates (its output rails, e.g. the
MPX5500DP at 0 and 500 kPa); this is flagged per channel, never silently clipped. The output
holds the last sample (zero-order hold, no direct feedthrough).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import (
    Context,
    DiscreteValues,
    InputPort,
    OutputPort,
)

from workbench.physics.pneumatics import PressureSensorParams
from workbench.physics.sampled_sensor import SampledSensor, check_count

__all__ = ["PressureSensor"]


class PressureSensor(SampledSensor):
    """n sampled gauge pressure sensors with seeded Gaussian noise, quantisation and range clamp.

    .. pydrake_system::
        name: PressureSensor
        input_ports:
        - chamber_pressure
        output_ports:
        - measured_pressure
        - saturated

    Input: ``chamber_pressure`` (n) [Pa] the true gauge pressure (e.g. from
    :class:`~workbench.physics.pneumatic_chamber.PneumaticChambers`).

    Outputs (held between samples): ``measured_pressure`` (n) [Pa] the reading y_k;
    ``saturated`` (n) 1.0 where the last sample was beyond the measurement range
    (and was clamped to it).

    Args:
        params: PressureSensorParams shared by all channels.
        num_channels: n >= 1.
        seed: integer >= 0 seeding the noise (sample k: :meth:`noise`).
    """

    def __init__(
        self, params: PressureSensorParams | None = None, num_channels: int = 1, seed: int = 0
    ) -> None:
        n = check_count("num_channels", num_channels)
        super().__init__(params, PressureSensorParams, n, seed)
        self._n = n
        params = self.params
        y0 = np.clip(np.zeros(n), params.range_low, params.range_high)
        self._pressure_port = self.DeclareVectorInputPort("chamber_pressure", n)
        self._reading_index = self.DeclareDiscreteState(y0)
        self._saturated_index = self.DeclareDiscreteState(np.zeros(n))
        self.declare_sampling(self._update)
        self._measured_port = self.DeclareStateOutputPort("measured_pressure", self._reading_index)
        self._saturated_port = self.DeclareStateOutputPort("saturated", self._saturated_index)

    @property
    def num_channels(self) -> int:
        return self._n

    # --- ports
    def get_chamber_pressure_input_port(self) -> InputPort:
        return self._pressure_port

    def get_measured_pressure_output_port(self) -> OutputPort:
        return self._measured_port

    def get_saturated_output_port(self) -> OutputPort:
        return self._saturated_port

    # --- helpers
    def reading(self, pressure: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        """(y_k, saturated) for true gauge pressures ``pressure`` (n) [Pa] at sample k."""
        p = self._p
        x = np.asarray(pressure, dtype=float) + p.noise_std * self.noise(k)
        if p.resolution > 0.0:
            x = p.resolution * np.round(x / p.resolution)
        y = np.clip(x, p.range_low, p.range_high)
        saturated = (x < p.range_low) | (x > p.range_high)
        return y, saturated

    # --- internals
    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        p_true = self.finite_input(self._pressure_port, context, "Pa")
        y, sat = self.reading(p_true, self.sample_count(context))
        discrete_state.get_mutable_vector(self._reading_index).SetFromVector(y)
        discrete_state.get_mutable_vector(self._saturated_index).SetFromVector(sat.astype(float))
