"""Play back sampled signals (a recording) as zero-order-hold outputs of time.

Used for hand-tracking recordings (002 §II-D, Fig. 5: the Leap Motion stream at 50 Hz) but
general: any named channels sampled at common, strictly increasing times.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike
from pydrake.systems.framework import BasicVector, Context, LeafSystem, OutputPort

__all__ = ["SampledPlayback"]

#: [s] a step event at t = t_k - eps still sees sample k (floating-point times of periodic events).
_TIME_TOLERANCE = 1e-9


class SampledPlayback(LeafSystem):
    """Outputs, at time t, the last sample at or before t (the first sample before it).

    .. pydrake_system::
        name: SampledPlayback
        output_ports:
        - <one port per channel, in the given order>

    Args:
        times: [s] sample times, strictly increasing, finite (N,).
        channels: name -> samples (N,) or (N, k); NaN allowed (e.g. an untracked hand).
    """

    def __init__(self, times: ArrayLike, channels: Mapping[str, ArrayLike]) -> None:
        super().__init__()
        t = np.asarray(times, dtype=float).ravel()
        if t.size == 0 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0.0):
            raise ValueError("times must be finite, non-empty and strictly increasing [s].")
        if not channels:
            raise ValueError("channels must name at least one signal.")
        self._times = t
        self._data: dict[str, np.ndarray] = {}
        self._ports: dict[str, OutputPort] = {}
        for name, values in channels.items():
            data = np.asarray(values, dtype=float)
            data = data.reshape(t.size, -1) if data.ndim <= 1 else data
            if data.ndim != 2 or data.shape[0] != t.size:
                raise ValueError(
                    f"channel {name!r} has shape {np.shape(values)}; expected ({t.size}, k)."
                )
            self._data[name] = data
            self._ports[name] = self.DeclareVectorOutputPort(
                name, data.shape[1], lambda context, out, n=name: self._calc(context, out, n)
            )

    @property
    def duration(self) -> float:
        """[s] time of the last sample."""
        return float(self._times[-1])

    def sample_index(self, time: float) -> int:
        """Index of the sample held at ``time`` [s] (0 before the first sample)."""
        i = int(np.searchsorted(self._times, time + _TIME_TOLERANCE, side="right")) - 1
        return max(i, 0)

    def _calc(self, context: Context, output: BasicVector, name: str) -> None:
        output.SetFromVector(self._data[name][self.sample_index(context.get_time())])

    def channel_port(self, name: str) -> OutputPort:
        """The output port of channel ``name``."""
        if name not in self._ports:
            raise ValueError(f"no channel {name!r}; channels are {sorted(self._ports)}.")
        return self._ports[name]
