"""n FlexiForce A201-25 fingertip pads as the Arduino UNO samples them (003 §II-A, §III-A eq. 4).

Per pad, at sample k (time t_k = k h, h = ``params.sample_period``), with the pad's normal force
F_k [N] from the input port:

    V_k   = (1 - d_k) V_eq4(min(F_k, F_max)) + sigma n_k       if F_k >= F_dz (loaded)
    V_k   = 0                                                 otherwise (dead zone, open circuit)
    N_k   = clip(floor(V_k 2^bits / V_ref), 0, 2^bits - 1)     UNO analogRead counts
    d_k+1 = d_k + (d_target - d_k)(1 - exp(-h / tau))         creep of the reading

with V_eq4 = a F^2 + b F + c (003 eq. 4), n_k ~ N(0, 1) seeded by (seed, k), and the creep d
toward drift_fraction (loaded, tau = drift_time_constant) or 0 (unloaded, recovery time
constant): the exact sampling of d(t) = delta (1 - exp(-t / tau)) under a constant load (003
§III-B: "the value of the force sensor decreases after a period of continuous triggering"). The
RC filter of 003 Fig. 2 (4.7 us) is not modelled; outputs hold the last sample. Saturation is
recorded per pad (:data:`SATURATION_KINDS`: at the 5 V ADC reference, 18.02 N by eq. 4, and
above the 111.2 N rating); negative or non-finite forces are bad input (ValueError).
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import (
    BasicVector,
    Context,
    DiscreteValues,
    InputPort,
    OutputPort,
)

from workbench.devices.haptic_hand.params.sensors import (
    FlexiForceParams,
    adc_counts_from_voltage,
    force_from_voltage,
    voltage_from_force,
)
from workbench.physics.sampled_sensor import SampledSensor, check_count

__all__ = [
    "SATURATION_KINDS",
    "FlexiForceSensor",
    "adc_counts_from_voltage",
    "force_from_voltage",
    "voltage_from_force",
]

#: Columns of :meth:`FlexiForceSensor.saturation_flags`, one row per pad.
SATURATION_KINDS: tuple[str, ...] = ("adc_full_scale", "over_rated_force")


class FlexiForceSensor(SampledSensor):
    """n FlexiForce A201-25 pads, 003 Fig. 2 circuit, Arduino UNO 10-bit ADC (discrete).

    .. pydrake_system::
        name: FlexiForceSensor
        input_ports:
        - normal_force
        output_ports:
        - voltage
        - adc_counts
        - saturation

    Input: ``normal_force`` (n) [N] the normal contact force on each pad, >= 0.

    Outputs (held between samples): ``voltage`` (n) [V] the quantised reading counts * V_ref /
    2^bits, what the host receives; ``adc_counts`` (n) the raw analogRead counts 0..1023;
    ``saturation`` (n) number of limits active at the last sample (see :data:`SATURATION_KINDS`
    and :meth:`saturation_flags`). Convert a reading to force with :func:`force_from_voltage`.

    Args:
        params: FlexiForceParams shared by all pads.
        num_pads: n >= 1 (3 for the 003 hand, one per fingertip).
        seed: integer >= 0 seeding the noise (sample k uses the generator of (seed, k)).
    """

    def __init__(
        self, params: FlexiForceParams | None = None, num_pads: int = 3, seed: int = 0
    ) -> None:
        n = check_count("num_pads", num_pads)
        # noise_block=1: one generator per sample (the draws of sample k come from (seed, k))
        super().__init__(params, FlexiForceParams, n, seed, noise_block=1)
        self._n = n
        params = self.params
        h = params.sample_period
        self._alpha_load = 1.0 - math.exp(-h / params.drift_time_constant)
        self._alpha_rest = 1.0 - math.exp(-h / params.recovery_time_constant)

        self._force_port = self.DeclareVectorInputPort("normal_force", n)
        self._counts_index = self.DeclareDiscreteState(np.zeros(n))
        self._drift_index = self.DeclareDiscreteState(np.zeros(n))
        self._flags_index = self.DeclareDiscreteState(np.zeros(n * len(SATURATION_KINDS)))
        self.declare_sampling(self._update)
        self._voltage_port = self.DeclareVectorOutputPort(
            "voltage", n, self._calc_voltage, prerequisites_of_calc={self.xd_ticket()}
        )
        self._counts_port = self.DeclareStateOutputPort("adc_counts", self._counts_index)
        self._saturation_port = self.DeclareVectorOutputPort(
            "saturation", n, self._calc_saturation, prerequisites_of_calc={self.xd_ticket()}
        )

    @property
    def num_pads(self) -> int:
        return self._n

    # --- ports
    def get_normal_force_input_port(self) -> InputPort:
        return self._force_port

    def get_voltage_output_port(self) -> OutputPort:
        return self._voltage_port

    def get_adc_counts_output_port(self) -> OutputPort:
        return self._counts_port

    def get_saturation_output_port(self) -> OutputPort:
        return self._saturation_port

    # --- state helpers
    def drift(self, context: Context) -> np.ndarray:
        """(n) the current fractional loss d of each pad's reading (0 = none)."""
        return context.get_discrete_state(self._drift_index).value().copy()

    def saturation_flags(self, context: Context) -> np.ndarray:
        """(n, len(SATURATION_KINDS)) bool: which limit was active at the last sample."""
        flags = context.get_discrete_state(self._flags_index).value()
        return flags.reshape(self._n, len(SATURATION_KINDS)) > 0.5

    # --- internals
    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        p = self._p
        f = np.array(self._force_port.Eval(context), dtype=float)
        if not np.all(np.isfinite(f)) or np.any(f < 0.0):
            raise ValueError(
                f"normal_force = {f!r} N must be finite and >= 0 (a pad is only pushed on)."
            )
        k = self.sample_count(context)
        d = context.get_discrete_state(self._drift_index).value()
        over = f > p.force_max
        f_pad = np.minimum(f, p.force_max)  # the pad saturates at its rating (recorded)
        loaded = f_pad >= p.dead_zone_force
        v_eq4 = np.asarray(voltage_from_force(f_pad, p), dtype=float)  # 0 in the dead zone
        v = np.where(loaded, (1.0 - d) * v_eq4 + p.noise_std * self.noise(k), 0.0)
        full_scale = v >= p.adc_reference
        counts = np.asarray(adc_counts_from_voltage(v, p), dtype=float).reshape(self._n)
        target = np.where(loaded, p.drift_fraction, 0.0)
        alpha = np.where(loaded, self._alpha_load, self._alpha_rest)
        d_next = d + (target - d) * alpha
        flags = np.stack([full_scale, over], axis=1).astype(float).ravel()
        discrete_state.get_mutable_vector(self._counts_index).SetFromVector(counts)
        discrete_state.get_mutable_vector(self._drift_index).SetFromVector(d_next)
        discrete_state.get_mutable_vector(self._flags_index).SetFromVector(flags)

    def _calc_voltage(self, context: Context, output: BasicVector) -> None:
        counts = context.get_discrete_state(self._counts_index).value()
        output.SetFromVector(counts * self._p.lsb)

    def _calc_saturation(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self.saturation_flags(context).sum(axis=1).astype(float))
