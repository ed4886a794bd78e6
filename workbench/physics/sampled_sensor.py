"""The common part of sensors sampled at a fixed period with seeded per-sample noise.

A :class:`SampledSensor` subclass declares its own ports and states, then calls
:meth:`SampledSensor.declare_sampling` with its update: that declares the sample counter k
and the periodic update at ``params.sample_period`` (offset 0). Inside the update,
:meth:`sample_count` is k, :meth:`noise` gives the standard-normal draws of sample k (a pure
function of the seed and k: :class:`~workbench.physics.sample_noise.SampleNoise`), and the
base advances k after the subclass's update. Used by the pressure sensor (002 Fig. 4), the
FlexiForce pads (003 §III-A) and the fabric hand's taxels (000).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from pydrake.systems.framework import Context, DiscreteValues, InputPort, LeafSystem

from workbench.physics.sample_noise import DEFAULT_BLOCK, SampleNoise

__all__ = ["SampledSensor", "check_count", "check_seed"]


def check_seed(seed: object) -> int:
    """``seed`` as an int >= 0, or ValueError (a bool is not a seed)."""
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise ValueError(f"seed = {seed!r} must be an integer >= 0 (numpy SeedSequence).")
    return seed


def check_count(name: str, value: object) -> int:
    """``value`` as an int >= 1 (channels, pads), or ValueError naming ``name``."""
    if not isinstance(value, int) or isinstance(value, bool) or value < 1:
        raise ValueError(f"{name} = {value!r} must be an integer >= 1.")
    return value


class SampledSensor(LeafSystem):
    """Base of the sampled sensors (module docstring); not a system on its own.

    Args:
        params: the sensor's parameters (an instance of ``params_type``; None: its default);
            they must have ``sample_period`` [s].
        params_type: the parameter dataclass expected.
        noise_width: draws per sample (the number of channels that get noise).
        seed: integer >= 0 seeding the noise.
        noise_block: samples per generator block (1: one generator per sample).
    """

    def __init__(
        self,
        params: Any,
        params_type: type,
        noise_width: int,
        seed: int,
        noise_block: int = DEFAULT_BLOCK,
    ) -> None:
        super().__init__()
        params = params_type() if params is None else params
        if not isinstance(params, params_type):
            raise ValueError(f"params = {params!r} must be a {params_type.__name__}.")
        self._p = params
        self._seed = check_seed(seed)
        self._noise = SampleNoise(self._seed, noise_width, block=noise_block)
        self._sample_index: int | None = None

    def declare_sampling(self, update: Callable[[Context, DiscreteValues], None]) -> None:
        """Declare the sample counter and the periodic ``update`` at ``params.sample_period``;
        the counter advances after ``update`` has run."""

        def sample(context: Context, discrete_state: DiscreteValues) -> None:
            k = self.sample_count(context)
            update(context, discrete_state)
            discrete_state.get_mutable_vector(self._sample_index).SetFromVector([k + 1.0])

        self._sample_index = self.DeclareDiscreteState(np.zeros(1))
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=self._p.sample_period, offset_sec=0.0, update=sample
        )

    @property
    def params(self) -> Any:
        return self._p

    @property
    def seed(self) -> int:
        return self._seed

    @property
    def sample_period(self) -> float:
        """[s] the sample period h."""
        return self._p.sample_period

    def sample_count(self, context: Context) -> int:
        """Number of samples taken so far (the k of the next sample)."""
        return int(context.get_discrete_state(self._sample_index).value()[0])

    def noise(self, k: int) -> np.ndarray:
        """The standard-normal draws of sample k (a pure function of the seed and k)."""
        return self._noise(k)

    @staticmethod
    def finite_input(port: InputPort, context: Context, unit: str) -> np.ndarray:
        """The value of vector input ``port``, or ValueError if any entry is not finite."""
        value = np.array(port.Eval(context), dtype=float)
        if not np.all(np.isfinite(value)):
            raise ValueError(f"{port.get_name()} = {value!r} {unit} must be finite.")
        return value
