"""Joint-angle references to chamber-pressure references for soft pneumatic joints.

Static joint relation (the soft joint as a torsion spring driven by its chamber, 002 §II-C with
the virtual-work relation of :mod:`workbench.physics.pneumatic_chamber`): at rest with no load
the chamber torque balances the joint's elasticity,

    kappa p = k (theta - theta_rest)   =>   p_ref = k (theta_ref - theta_rest) / kappa,

kappa [m^3] the torque per gauge pressure, k [N m/rad] the joint stiffness. Open loop in the
angle, as in 002 (position feedback is the paper's future work, §V): load and contact make the
achieved angle differ from the reference. Gauge pressure cannot go below 0 here (the exhaust
vents to atmosphere), so references below rest give 0 Pa. The upper limit is not applied here:
the saturation filter of the pressure controller does it and records it (DESIGN.md, Errors).

A mode input selects what the joints get (002 §II-D): tracking modes follow the angle
references, "full pressure" modes (the fist command) ask for ``full_pressure`` in every joint,
every other mode (waiting, stopped) asks for 0 Pa: all chambers exhaust.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
from numpy.typing import ArrayLike
from pydrake.systems.framework import BasicVector, Context, LeafSystem

__all__ = ["JointPressureReference"]


class JointPressureReference(LeafSystem):
    """Pressure references [Pa gauge] from joint-angle references [rad] and a supervisor mode.

    .. pydrake_system::
        name: JointPressureReference
        input_ports:
        - joint_angle_reference
        - mode
        output_ports:
        - pressure_reference

    ``joint_angle_reference`` (n) [rad]; a NaN channel (no estimate yet) asks for 0 Pa.
    ``mode`` (1): the supervisor's mode code.

    Args:
        stiffness: k [N m/rad] per joint, > 0.
        torque_per_pressure: kappa [m^3] per joint, > 0.
        rest_angle: theta_rest [rad] per joint.
        full_pressure: [Pa gauge] commanded to every joint in a full-pressure mode, > 0.
        tracking_modes: mode codes that follow the angle references.
        full_pressure_modes: mode codes that command ``full_pressure``.
        tracking_limit: [Pa gauge] the most a tracking reference asks (None: no cap), e.g. the
            pressure at which the unloaded joint reaches its range's end (a filtered reference
            overshooting the range needs no more).
    """

    def __init__(
        self,
        stiffness: ArrayLike,
        torque_per_pressure: ArrayLike,
        rest_angle: ArrayLike,
        full_pressure: float,
        tracking_modes: Iterable[int],
        full_pressure_modes: Iterable[int],
        tracking_limit: float | None = None,
    ) -> None:
        super().__init__()
        k = np.asarray(stiffness, dtype=float).ravel()
        kappa = np.asarray(torque_per_pressure, dtype=float).ravel()
        rest = np.asarray(rest_angle, dtype=float).ravel()
        n = k.size
        if kappa.shape != (n,) or rest.shape != (n,):
            raise ValueError(
                f"stiffness, torque_per_pressure and rest_angle must have one value per joint; "
                f"got {k.size}, {kappa.size}, {rest.size}."
            )
        for name, values in (("stiffness", k), ("torque_per_pressure", kappa)):
            if not np.all(np.isfinite(values) & (values > 0.0)):
                raise ValueError(f"{name} = {values!r} must be finite and > 0.")
        if not np.all(np.isfinite(rest)):
            raise ValueError(f"rest_angle = {rest!r} rad must be finite.")
        if not (np.isfinite(full_pressure) and full_pressure > 0.0):
            raise ValueError(f"full_pressure = {full_pressure!r} Pa must be finite and > 0.")
        self._tracking = frozenset(int(m) for m in tracking_modes)
        self._full = frozenset(int(m) for m in full_pressure_modes)
        if self._tracking & self._full:
            raise ValueError(f"modes {sorted(self._tracking & self._full)} are in both sets.")
        if tracking_limit is not None and not (
            math.isfinite(tracking_limit) and tracking_limit > 0.0
        ):
            raise ValueError(f"tracking_limit = {tracking_limit!r} Pa must be finite and > 0.")
        self._cap = math.inf if tracking_limit is None else float(tracking_limit)
        self._gain = k / kappa  # [Pa/rad]
        self._rest = rest
        self._full_pressure = float(full_pressure)
        self._angle_port = self.DeclareVectorInputPort("joint_angle_reference", n)
        self._mode_port = self.DeclareVectorInputPort("mode", 1)
        self.DeclareVectorOutputPort("pressure_reference", n, self._calc)

    def pressure_for_angle(self, angle: ArrayLike) -> np.ndarray:
        """[Pa gauge] the static-relation pressure for joint angles [rad], in [0, tracking_limit]
        (NaN -> 0)."""
        theta = np.asarray(angle, dtype=float)
        p = np.clip(self._gain * (theta - self._rest), 0.0, self._cap)
        return np.where(np.isfinite(p), p, 0.0)

    def _calc(self, context: Context, output: BasicVector) -> None:
        mode = round(float(self._mode_port.Eval(context)[0]))
        if mode in self._tracking:
            output.SetFromVector(self.pressure_for_angle(self._angle_port.Eval(context)))
        elif mode in self._full:
            output.SetFromVector(np.full(self._rest.size, self._full_pressure))
        else:
            output.SetFromVector(np.zeros(self._rest.size))
