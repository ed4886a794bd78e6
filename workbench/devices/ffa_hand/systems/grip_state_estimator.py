"""A grip-state estimator on the live taxel stream (issue 9 closed loop; 000 §Conclusion: "the
networks could be further improved and integrated with pneumatic control system as real time
feedback system").

Every ``period`` (100 Hz, the taxels' rate, 000 §Data Collection) the system appends the current
taxel reading to a window of the last ``window`` samples (50, the networks' window, 000
§Development of Grip State Estimation Networks) and, once the window is full, calls the
``predictor`` on it: a callable (window, 20) [V] -> (3) class probabilities (stable, shifting,
slipping) that sum to 1. The system is torch-free: :mod:`workbench.learning` wraps a trained
network as such a callable. Outputs, held between samples: ``grip_state`` (1): the most likely
class, or -1 (:data:`UNKNOWN`) while the window fills; ``probabilities`` (3).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from pydrake.systems.framework import Context, DiscreteValues, InputPort, LeafSystem, OutputPort

__all__ = ["UNKNOWN", "GripStateEstimator"]

UNKNOWN = -1  #: the grip_state output before the first full window


class GripStateEstimator(LeafSystem):
    """Windowed grip-state prediction (module docstring).

    .. pydrake_system::
        name: GripStateEstimator
        input_ports:
        - taxel_voltage
        output_ports:
        - grip_state
        - probabilities

    Args:
        predictor: (window, num_taxels) [V] -> (3) probabilities.
        window: samples per prediction (>= 1; 000: 50).
        period: [s] sample period (> 0; 000: 0.01).
        num_taxels: width of the taxel input (000: 20).
    """

    def __init__(
        self,
        predictor: Callable[[np.ndarray], np.ndarray],
        window: int = 50,
        period: float = 0.01,
        num_taxels: int = 20,
    ) -> None:
        super().__init__()
        if not callable(predictor):
            raise ValueError(f"predictor = {predictor!r} must be callable (window -> probs).")
        for name, value in (("window", window), ("num_taxels", num_taxels)):
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} = {value!r} must be an integer >= 1.")
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period = {period!r} s must be finite and > 0.")
        self._predict = predictor
        self._w, self._n, self._h = window, num_taxels, float(period)
        self._taxels = self.DeclareVectorInputPort("taxel_voltage", num_taxels)
        # state: [window buffer (w n, oldest first), samples seen, state, p0, p1, p2]
        x0 = np.concatenate([np.zeros(window * num_taxels), [0.0, UNKNOWN, 0.0, 0.0, 0.0]])
        self._state = self.DeclareDiscreteState(x0)
        self.DeclarePeriodicDiscreteUpdateEvent(self._h, 0.0, self._update)
        k = window * num_taxels
        self._state_out = self.DeclareVectorOutputPort(
            "grip_state",
            1,
            lambda c, o: o.SetFromVector(c.get_discrete_state(self._state).value()[k + 1 : k + 2]),
            prerequisites_of_calc={self.xd_ticket()},
        )
        self._prob_out = self.DeclareVectorOutputPort(
            "probabilities",
            3,
            lambda c, o: o.SetFromVector(c.get_discrete_state(self._state).value()[k + 2 :]),
            prerequisites_of_calc={self.xd_ticket()},
        )

    @property
    def window(self) -> int:
        return self._w

    def get_taxel_voltage_input_port(self) -> InputPort:
        return self._taxels

    def get_grip_state_output_port(self) -> OutputPort:
        return self._state_out

    def get_probabilities_output_port(self) -> OutputPort:
        return self._prob_out

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        w, n = self._w, self._n
        x = context.get_discrete_state(self._state).value().copy()
        v = np.asarray(self._taxels.Eval(context), dtype=float)
        if not np.all(np.isfinite(v)):
            raise ValueError(f"taxel_voltage = {v!r} V must be finite.")
        buf = x[: w * n].reshape(w, n)
        buf = np.vstack([buf[1:], v[None, :]])
        seen = x[w * n] + 1.0
        state, probs = float(UNKNOWN), np.zeros(3)
        if seen >= w:
            probs = np.asarray(self._predict(buf.copy()), dtype=float).reshape(-1)
            if probs.shape != (3,) or not np.all(np.isfinite(probs)) or np.any(probs < 0):
                raise ValueError(
                    f"predictor returned {probs!r}: expected 3 finite probabilities >= 0."
                )
            state = float(np.argmax(probs))
        discrete_state.get_mutable_vector(self._state).SetFromVector(
            np.concatenate([buf.reshape(-1), [seen, state], probs])
        )
