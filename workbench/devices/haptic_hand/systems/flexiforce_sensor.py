"""n FlexiForce A201-25 fingertip pads as the Arduino UNO samples them (003 §II-A, §III-A eq. 4).

Per pad, at sample k (time t_k = k h, h = ``params.sample_period``), with the pad's normal force
F_k [N] from the input port:

    V_k   = (1 - d_k) V_eq4(min(F_k, F_max)) + sigma n_k       if F_k >= F_dz (loaded)
    V_k   = 0                                                 otherwise (dead zone, open circuit)
    N_k   = clip(floor(V_k 2^bits / V_ref), 0, 2^bits - 1)     UNO analogRead counts
    d_k+1 = d_k + (d_target - d_k)(1 - exp(-h / tau))         creep of the reading

with V_eq4 = a F^2 + b F + c (003 eq. 4), n_k ~ N(0, 1) drawn from the generator seeded with
(seed, k) (same seed, same samples, whatever the context history), d_target = drift_fraction and
tau = drift_time_constant while loaded, d_target = 0 and tau = recovery_time_constant unloaded.
Under a constant load from d_0 = 0 the update is the exact sampling of the first-order creep
d(t) = delta (1 - exp(-t / tau)), so the reading at t_k is (1 - delta (1 - exp(-t_k / tau))) V
(003 §III-B: "the value of the force sensor decreases after a period of continuous triggering").

The RC filter of 003 Fig. 2 (R C = 4.7 us) is far faster than h and is not modelled dynamically.
The outputs hold the last sample (zero-order hold, no direct feedthrough). Saturation is recorded
per pad (:data:`SATURATION_KINDS`): the analog value at or above the ADC reference (5 V, reached
at 18.02 N by eq. 4) and a force above the A201-25 rating (111.2 N, the force is then evaluated at
the rating: the pad saturates). Negative or non-finite forces are bad input (ValueError).
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import (
    BasicVector,
    Context,
    DiscreteValues,
    InputPort,
    LeafSystem,
    OutputPort,
)

from workbench.devices.haptic_hand.params.sensors import (
    FlexiForceParams,
    adc_counts_from_voltage,
    force_from_voltage,
    voltage_from_force,
)

__all__ = [
    "SATURATION_KINDS",
    "FlexiForceSensor",
    "adc_counts_from_voltage",
    "force_from_voltage",
    "voltage_from_force",
]

#: Columns of :meth:`FlexiForceSensor.saturation_flags`, one row per pad.
SATURATION_KINDS: tuple[str, ...] = ("adc_full_scale", "over_rated_force")


class FlexiForceSensor(LeafSystem):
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
        super().__init__()
        params = FlexiForceParams() if params is None else params
        if not isinstance(params, FlexiForceParams):
            raise ValueError(f"params = {params!r} must be a FlexiForceParams.")
        if not isinstance(num_pads, int) or isinstance(num_pads, bool) or num_pads < 1:
            raise ValueError(f"num_pads = {num_pads!r} must be an integer >= 1.")
        if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
            raise ValueError(f"seed = {seed!r} must be an integer >= 0 (numpy SeedSequence).")
        self._p = params
        self._n = n = num_pads
        self._seed = seed
        h = params.sample_period
        self._alpha_load = 1.0 - math.exp(-h / params.drift_time_constant)
        self._alpha_rest = 1.0 - math.exp(-h / params.recovery_time_constant)

        self._force_port = self.DeclareVectorInputPort("normal_force", n)
        self._counts_index = self.DeclareDiscreteState(np.zeros(n))
        self._drift_index = self.DeclareDiscreteState(np.zeros(n))
        self._flags_index = self.DeclareDiscreteState(np.zeros(n * len(SATURATION_KINDS)))
        self._sample_index = self.DeclareDiscreteState(np.zeros(1))
        self.DeclarePeriodicDiscreteUpdateEvent(period_sec=h, offset_sec=0.0, update=self._update)
        self._voltage_port = self.DeclareVectorOutputPort(
            "voltage", n, self._calc_voltage, prerequisites_of_calc={self.xd_ticket()}
        )
        self._counts_port = self.DeclareStateOutputPort("adc_counts", self._counts_index)
        self._saturation_port = self.DeclareVectorOutputPort(
            "saturation", n, self._calc_saturation, prerequisites_of_calc={self.xd_ticket()}
        )

    # --- properties
    @property
    def params(self) -> FlexiForceParams:
        return self._p

    @property
    def num_pads(self) -> int:
        return self._n

    @property
    def seed(self) -> int:
        return self._seed

    @property
    def sample_period(self) -> float:
        """[s] the UNO sample period h."""
        return self._p.sample_period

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

    def sample_count(self, context: Context) -> int:
        """Number of samples taken so far (the k of the next sample)."""
        return int(context.get_discrete_state(self._sample_index).value()[0])

    def saturation_flags(self, context: Context) -> np.ndarray:
        """(n, len(SATURATION_KINDS)) bool: which limit was active at the last sample."""
        flags = context.get_discrete_state(self._flags_index).value()
        return flags.reshape(self._n, len(SATURATION_KINDS)) > 0.5

    def noise(self, k: int) -> np.ndarray:
        """(n) the standard-normal draws of sample k (the generator of (seed, k))."""
        return np.random.default_rng((self._seed, int(k))).standard_normal(self._n)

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
        discrete_state.get_mutable_vector(self._sample_index).SetFromVector([k + 1.0])

    def _calc_voltage(self, context: Context, output: BasicVector) -> None:
        counts = context.get_discrete_state(self._counts_index).value()
        output.SetFromVector(counts * self._p.lsb)

    def _calc_saturation(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self.saturation_flags(context).sum(axis=1).astype(float))
