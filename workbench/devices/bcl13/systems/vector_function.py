"""A stateless vector map y = f(u) as a LeafSystem (e.g. a joint-to-joint mapping table)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from pydrake.systems.framework import BasicVector, Context, LeafSystem

__all__ = ["VectorFunction"]


class VectorFunction(LeafSystem):
    """Direct-feedthrough y = f(u); f takes an (m,) array and returns an (n,) array.

    .. pydrake_system::
        name: VectorFunction
        input_ports:
        - <input_name>
        output_ports:
        - <output_name>

    Args:
        function: the map; its output is checked to have ``output_size`` entries.
        input_size, output_size: vector sizes m, n >= 1.
        input_name, output_name: port names (snake_case nouns).
    """

    def __init__(
        self,
        function: Callable[[np.ndarray], np.ndarray],
        input_size: int,
        output_size: int,
        input_name: str = "u",
        output_name: str = "y",
    ) -> None:
        super().__init__()
        if input_size < 1 or output_size < 1:
            raise ValueError(f"sizes must be >= 1, got {input_size}, {output_size}.")
        self._function = function
        self._n = int(output_size)
        self._input = self.DeclareVectorInputPort(input_name, int(input_size))
        self.DeclareVectorOutputPort(output_name, self._n, self._calc)

    def _calc(self, context: Context, output: BasicVector) -> None:
        y = np.asarray(self._function(np.asarray(self._input.Eval(context))), dtype=float)
        if y.shape != (self._n,):
            raise ValueError(f"the function returned shape {y.shape}; expected ({self._n},).")
        output.SetFromVector(y)
