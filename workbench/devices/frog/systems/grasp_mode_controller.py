"""FROG's feed-forward grasp modes: the tension limit f(p) of 004 §II-C."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from pydrake.systems.framework import BasicVector, Context, InputPort, LeafSystem, OutputPort

__all__ = ["MODES", "GraspModeController"]

MODES = ("hard", "soft")


class GraspModeController(LeafSystem):
    """The tension limit f(p) for a hard or soft grasp, from the measured cable position p.

    .. pydrake_system::
        name: GraspModeController
        input_ports:
        - cable_position
        output_ports:
        - tension_limit

    * hard: f(p) = f_max (10 N, 004 §II-C);
    * soft: f(p) = min(f_max, f_nc(p) + c + eps) (004 §II-C; c = 0.3 N, eps = 0.1 N), f_nc the
      no-contact closing tension, linearly interpolated in the table and held constant outside
      it. The cap at f_max is the motor's design tension (004 §II-A).

    Args:
        mode: "hard" or "soft".
        f_max: [N] hard-grasp tension.
        table_position: [m] increasing cable positions of the f_nc table (soft mode).
        table_tension: [N] f_nc at those positions (soft mode).
        offset: c [N].
        epsilon: eps [N].
    """

    def __init__(
        self,
        mode: str,
        f_max: float = 10.0,
        table_position: Sequence[float] | None = None,
        table_tension: Sequence[float] | None = None,
        offset: float = 0.3,
        epsilon: float = 0.1,
    ) -> None:
        super().__init__()
        if mode not in MODES:
            raise ValueError(f"mode = {mode!r} is unknown; expected one of {', '.join(MODES)}.")
        if not (math.isfinite(f_max) and f_max > 0):
            raise ValueError(f"f_max = {f_max!r} N must be finite and > 0.")
        self._mode = mode
        self._f_max = float(f_max)
        self._offset = float(offset)
        self._epsilon = float(epsilon)
        if mode == "soft":
            if table_position is None or table_tension is None:
                raise ValueError(
                    "soft mode needs the no-contact table f_nc(p): pass table_position [m] and "
                    "table_tension [N] (measure them with workbench.devices.frog.rigs.closing)."
                )
            p = np.asarray(table_position, dtype=float)
            f = np.asarray(table_tension, dtype=float)
            if p.ndim != 1 or p.shape != f.shape or p.size < 2 or np.any(np.diff(p) <= 0):
                raise ValueError(
                    "table_position and table_tension must be 1-D arrays of the same length "
                    f">= 2 with strictly increasing positions (got shapes {p.shape}, {f.shape})."
                )
            if not (np.all(np.isfinite(f)) and np.all(f >= 0)):
                raise ValueError("table_tension must be finite and >= 0 N.")
            self._table = (p, f)
        else:
            self._table = None
        self._position_port = self.DeclareVectorInputPort("cable_position", 1)
        self._limit_port = self.DeclareVectorOutputPort(
            "tension_limit", BasicVector(1), self._calc_limit
        )

    @property
    def mode(self) -> str:
        return self._mode

    def limit(self, p: float) -> float:
        """f(p) [N] at cable position p [m]."""
        if self._table is None:
            return self._f_max
        f_nc = float(np.interp(p, *self._table))
        return min(self._f_max, f_nc + self._offset + self._epsilon)

    def _calc_limit(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, self.limit(float(self._position_port.Eval(context)[0])))

    def get_cable_position_input_port(self) -> InputPort:
        return self._position_port

    def get_tension_limit_output_port(self) -> OutputPort:
        return self._limit_port
