"""A cable routed through guide points on plant bodies, in sections coupled by Bowden tubes."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame, JacobianWrtVariable
from pydrake.systems.framework import (
    BasicVector,
    Context,
    InputPort,
    LeafSystem,
    OutputPort,
    ValueProducer,
)

__all__ = ["CableTendon", "GuidePoint"]


@dataclass(frozen=True)
class GuidePoint:
    """A point P the cable passes through, fixed on a plant frame F.

    Attributes:
        frame: the plant frame F (usually a body frame).
        p_FP: [m] position of P in F, shape (3,).
    """

    frame: Frame
    p_FP: tuple[float, float, float]  # noqa: N815 (monogram notation)


@dataclass
class _Path:
    """The cable geometry at one (q, v): per-section lengths and length gradients."""

    lengths: np.ndarray  # [m] (sections,)
    gradients: np.ndarray  # [m/(unit of v)] (sections, nv), dL_s/dq in v coordinates


class CableTendon(LeafSystem):
    """A cable through guide points on plant bodies, sections coupled by capstan friction.

    .. pydrake_system::
        name: CableTendon
        input_ports:
        - spool_position
        - spool_velocity (optional)
        - plant_state
        output_ports:
        - generalized_force
        - tension
        - cable_position

    Section 0 is the spool side. Consecutive sections are joined by a Bowden tube whose (fixed)
    inner length carries no generalized force; capstan friction reduces the tension by
    ``capstan_ratios[j] = e^(mu theta)`` from section j to j + 1 (004 §II-E:
    F_t2 = F_t1 / e^(mu theta)), the direction of a closing (winding) cable.

    Each section is the polyline through its guide points P_0 .. P_m; segment k runs from
    P_k (frame A) to P_k+1 (frame B) with length l_k and unit vector u_k = (p_B - p_A) / l_k. A
    traverse of a finger (a guide with a segment on each side) is pulled towards both neighbours.

    * stretch s = sum_s L_s(q) + p - rest_length [m], p = spool_position (wound length);
    * stretch rate s_dot = sum_s dL_s/dq v + p_dot [m/s] (p_dot = spool_velocity, 0 if unwired);
    * T_0 = max(0, k_c s + c_c s_dot) if s > 0 else 0 (a slack cable carries no tension, a taut
      one never pushes); T_{j+1} = T_j / capstan_ratios[j]  [N];
    * generalized_force tau = -sum_s T_s dL_s/dq = -sum_segments T_s (J_B - J_A)^T u  [N m or N]
      (virtual work; J the translational Jacobians of the guide points in W, w.r.t. v).

    The force is explicit (evaluated from the plant state at the start of each step); keep
    omega dt well below 2 with omega^2 = k_c * g^T M^-1 g (g = sum of gradients): see
    :meth:`stability_number`.

    Args:
        plant: the finalized MultibodyPlant the guides are fixed on (kept by reference).
        sections: guide points of each section, spool side first (each >= 2 points).
        capstan_ratios: [-] tension ratio T_j / T_{j+1} across each Bowden tube (>= 1),
            len(sections) - 1 values.
        stiffness: k_c [N/m] effective series stiffness of cable, Bowden tube and guides.
        damping: c_c [N s/m] cable damping, acting only while taut.
        rest_length: [m] sum of the section lengths at which the cable just becomes taut with
            p = 0.
    """

    def __init__(
        self,
        plant: MultibodyPlant,
        sections: Sequence[Sequence[GuidePoint]],
        capstan_ratios: Sequence[float],
        stiffness: float,
        damping: float,
        rest_length: float,
    ) -> None:
        super().__init__()
        if not plant.is_finalized():
            raise ValueError("CableTendon needs a finalized plant (call plant.Finalize()).")
        if len(sections) < 1 or any(len(s) < 2 for s in sections):
            raise ValueError(
                f"CableTendon needs >= 1 section of >= 2 guide points; got section sizes "
                f"{[len(s) for s in sections]}."
            )
        ratios = np.asarray(capstan_ratios, dtype=float)
        if ratios.shape != (len(sections) - 1,) or not np.all(ratios >= 1.0):
            raise ValueError(
                f"capstan_ratios = {list(ratios)} must hold len(sections) - 1 = "
                f"{len(sections) - 1} values >= 1 (e^(mu theta), 004 §II-E)."
            )
        if not (math.isfinite(damping) and damping >= 0):
            raise ValueError(f"damping = {damping!r} N s/m must be finite and >= 0.")
        if not (math.isfinite(stiffness) and stiffness > 0):
            raise ValueError(f"stiffness = {stiffness!r} N/m must be > 0.")
        if not math.isfinite(rest_length):
            raise ValueError(f"rest_length = {rest_length!r} m must be finite.")
        self._plant = plant
        self._plant_context = plant.CreateDefaultContext()
        self._sections = [list(s) for s in sections]
        self._ratios = ratios
        self._section_scale = np.concatenate(([1.0], 1.0 / np.cumprod(ratios)))
        self._k = float(stiffness)
        self._c = float(damping)
        self._rest_length = float(rest_length)
        self._nq = plant.num_positions()
        self._nv = plant.num_velocities()
        # Unique (frame, point) pairs, grouped per frame for one Jacobian call per frame.
        self._frames: list[Frame] = []
        self._points_per_frame: list[list[np.ndarray]] = []
        self._index: list[list[int]] = []  # per section: row of each guide in the stacked list
        rows: dict[tuple[int, tuple[float, ...]], tuple[int, int]] = {}
        for section in self._sections:
            idx = []
            for guide in section:
                key = (int(guide.frame.index()), tuple(float(x) for x in guide.p_FP))
                if key not in rows:
                    frame_pos = next(
                        (j for j, f in enumerate(self._frames) if f.index() == guide.frame.index()),
                        None,
                    )
                    if frame_pos is None:
                        self._frames.append(guide.frame)
                        self._points_per_frame.append([])
                        frame_pos = len(self._frames) - 1
                    self._points_per_frame[frame_pos].append(np.array(key[1]))
                    rows[key] = (frame_pos, len(self._points_per_frame[frame_pos]) - 1)
                idx.append(rows[key])
            self._index.append(idx)
        offsets = np.cumsum([0] + [len(p) for p in self._points_per_frame])
        self._rows = [[int(offsets[f] + k) for f, k in idx] for idx in self._index]
        self._points = [np.array(p).T for p in self._points_per_frame]  # 3 x m per frame

        self._spool_position_port = self.DeclareVectorInputPort("spool_position", 1)
        self._spool_velocity_port = self.DeclareVectorInputPort("spool_velocity", 1)
        self._plant_state_port = self.DeclareVectorInputPort("plant_state", self._nq + self._nv)
        self._path_cache = self.DeclareCacheEntry(
            description="cable path lengths and gradients",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(
                    _Path(np.zeros(len(self._sections)), np.zeros((len(self._sections), self._nv)))
                ),
                calc=self._calc_path,
            ),
            prerequisites_of_calc={self._plant_state_port.ticket()},
        )
        n_sections = len(self._sections)
        self._generalized_force_port = self.DeclareVectorOutputPort(
            "generalized_force",
            BasicVector(self._nv),
            self._calc_generalized_force,
            prerequisites_of_calc={self.all_input_ports_ticket()},
        )
        self._tension_port = self.DeclareVectorOutputPort(
            "tension",
            BasicVector(n_sections),
            self._calc_tension_output,
            prerequisites_of_calc={self.all_input_ports_ticket()},
        )
        self._cable_position_port = self.DeclareVectorOutputPort(
            "cable_position",
            BasicVector(1),
            self._calc_cable_position,
            prerequisites_of_calc={self._spool_position_port.ticket()},
        )

    # --- properties --------------------------------------------------------------------------

    @property
    def num_sections(self) -> int:
        return len(self._sections)

    @property
    def stiffness(self) -> float:
        """k_c [N/m]."""
        return self._k

    @property
    def rest_length(self) -> float:
        """[m] total section length at which the cable becomes taut with p = 0."""
        return self._rest_length

    # --- geometry ----------------------------------------------------------------------------

    def _path(self, plant_context: Context) -> _Path:
        plant = self._plant
        world = plant.world_frame()
        positions = []
        jacobians = []
        for frame, points in zip(self._frames, self._points, strict=True):
            positions.append(plant.CalcPointsPositions(plant_context, frame, points, world).T)
            J = plant.CalcJacobianTranslationalVelocity(
                plant_context, JacobianWrtVariable.kV, frame, points, world, world
            )
            jacobians.append(J.reshape(points.shape[1], 3, self._nv))
        p_all = np.concatenate(positions)
        J_all = np.concatenate(jacobians)
        lengths = np.zeros(len(self._sections))
        gradients = np.zeros((len(self._sections), self._nv))
        for s, rows in enumerate(self._rows):
            p = p_all[rows]
            J = J_all[rows]
            d = np.diff(p, axis=0)
            seg = np.linalg.norm(d, axis=1)
            u = d / np.maximum(seg, 1e-12)[:, None]
            lengths[s] = seg.sum()
            dJ = J[1:] - J[:-1]  # (segments, 3, nv)
            gradients[s] = np.einsum("ki,kij->j", u, dJ)
        return _Path(lengths, gradients)

    def _calc_path(self, context: Context, value: AbstractValue) -> None:
        x = self._plant_state_port.Eval(context)
        self._plant.SetPositionsAndVelocities(self._plant_context, x)
        value.set_value(self._path(self._plant_context))

    def path_lengths(self, q: np.ndarray) -> np.ndarray:
        """[m] length of each section at plant positions ``q``."""
        self._plant.SetPositions(self._plant_context, np.asarray(q, dtype=float))
        return self._path(self._plant_context).lengths

    def path_gradients(self, q: np.ndarray) -> np.ndarray:
        """dL_s/dq in velocity coordinates, shape (sections, nv), at plant positions ``q``."""
        self._plant.SetPositions(self._plant_context, np.asarray(q, dtype=float))
        return self._path(self._plant_context).gradients

    def stability_number(self, q: np.ndarray, time_step: float) -> float:
        """omega * dt of the explicit cable mode at ``q``: omega^2 = k_c g^T M^-1 g with
        g = sum_s (T_s / T_0) dL_s/dq. Symplectic Euler is stable for omega dt < 2."""
        self._plant.SetPositions(self._plant_context, np.asarray(q, dtype=float))
        g = self._section_scale @ self._path(self._plant_context).gradients
        M = self._plant.CalcMassMatrix(self._plant_context)
        omega2 = self._k * float(g @ np.linalg.solve(M, g))
        return math.sqrt(omega2) * time_step

    # --- tension -----------------------------------------------------------------------------

    def _tensions(self, context: Context) -> tuple[np.ndarray, _Path]:
        path: _Path = self._path_cache.Eval(context)
        x = self._plant_state_port.Eval(context)
        v = x[self._nq :]
        p = float(self._spool_position_port.Eval(context)[0])
        p_dot = (
            float(self._spool_velocity_port.Eval(context)[0])
            if self._spool_velocity_port.HasValue(context)
            else 0.0
        )
        stretch = float(path.lengths.sum()) + p - self._rest_length
        if stretch <= 0.0:
            return np.zeros(self.num_sections), path
        rate = float(path.gradients.sum(axis=0) @ v) + p_dot
        t0 = max(0.0, self._k * stretch + self._c * rate)
        return t0 * self._section_scale, path

    def _calc_tension_output(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self._tensions(context)[0])

    def _calc_generalized_force(self, context: Context, output: BasicVector) -> None:
        tension, path = self._tensions(context)
        output.SetFromVector(-(tension @ path.gradients))

    def _calc_cable_position(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self._spool_position_port.Eval(context))

    # --- ports -------------------------------------------------------------------------------

    def get_spool_position_input_port(self) -> InputPort:
        return self._spool_position_port

    def get_spool_velocity_input_port(self) -> InputPort:
        return self._spool_velocity_port

    def get_plant_state_input_port(self) -> InputPort:
        return self._plant_state_port

    def get_generalized_force_output_port(self) -> OutputPort:
        return self._generalized_force_port

    def get_tension_output_port(self) -> OutputPort:
        return self._tension_port

    def get_cable_position_output_port(self) -> OutputPort:
        return self._cable_position_port
