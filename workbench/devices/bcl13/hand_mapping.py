"""Reduced joint-to-joint mapping of 002 §II-B, Table I: Leap hand angles (20) -> BCL-13 (13).

Table I pairs each of the 23 human DOFs (H-1..H-23) with the Leap DOF that tracks it (L-1..L-20,
or none) and the BCL-13 joint it drives (B-1..B-13, or none). :data:`TABLE_I` is that table as
printed (the paper prints "L4", "L5" and "L13" without the hyphen; they are written "L-4", "L-5",
"L-13" here). The whole mapping is driven by the table: one linear map per row that has both a
Leap and a BCL DOF, from the Leap angle range [leap_lo, leap_hi] to the robot joint range
[b_lo, b_hi], clipped to the robot range (the real hand's joints cannot go further).

* 13 rows are mapped: the 12 bending joints (B-1..B-12 from L-1..L-3, L-5..L-7, L-9..L-11,
  L-13..L-15) and the thumb opposition B-13 from L-4 (002 §II-B: "the BCL-13 captured 12 DOFs in
  the bending joints except for the reduced little finger. One thumb opposition DOF in the palm
  can enable the thumb opposability").
* Dropped Leap DOFs (:func:`dropped`): the MCP abductions L-8, L-12 (rows 9, 13) and the whole
  little finger L-16..L-20 (rows 17-21). H-5, H-22, H-23 have no Leap DOF (rows 5, 22, 23).

Angles: the Leap DOFs' convention of :mod:`workbench.devices.bcl13.params.hand_kinematics` (flexion
and
opposition positive, 0 the flat hand) and the BCL-13 joint angles of
:mod:`workbench.devices.bcl13.params.hand` / ``urdf/bcl13`` (0 the straight finger). The default
Leap ranges
are the human ranges of ``LEAP_DOFS`` from the flat hand on (lower bound max(lower, 0)): the
soft joints only flex (``BCL13Params.lower`` = 0), so a straight human joint maps to a straight
robot joint and hyperextension clips to it, instead of a flat hand bending the robot by
upper x 20 deg / 110 deg = 16 deg at the MCPs. :meth:`JointMapping.calibrated` replaces them
with the 1st/99th percentiles a user's calibration recording reaches (each person's range
differs, and the Leap's noise makes the raw min/max unreliable, 002 §III-A).

Missing tracking (NaN in a Leap channel) gives NaN in the B joint it drives: dropouts pass
through to the filter downstream (002 §III-A's Kalman filter), nothing is invented here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from workbench.devices.bcl13.params.hand import (
    FINGER_OF_JOINT,
    JOINT_COUNT,
    BCL13Params,
    joint_labels,
)
from workbench.devices.bcl13.params.hand_kinematics import LEAP_DOFS, HandDof, leap_index

__all__ = [
    "BCL13_DOFS",
    "LEAP_COUNT",
    "TABLE_I",
    "JointMapping",
    "bcl_dofs",
    "dropped",
    "mapped_leap_columns",
    "mapped_rows",
]

LEAP_COUNT = len(LEAP_DOFS)  # 20

#: 002 Table I: (order, human DOF, Leap DOF or None, BCL-13 DOF or None), 23 rows as printed.
TABLE_I: tuple[tuple[int, str, str | None, str | None], ...] = (
    (1, "H-1", "L-1", "B-1"),
    (2, "H-2", "L-2", "B-2"),
    (3, "H-3", "L-3", "B-3"),
    (4, "H-4", "L-4", "B-13"),
    (5, "H-5", None, None),
    (6, "H-6", "L-5", "B-4"),
    (7, "H-7", "L-6", "B-5"),
    (8, "H-8", "L-7", "B-6"),
    (9, "H-9", "L-8", None),
    (10, "H-10", "L-9", "B-7"),
    (11, "H-11", "L-10", "B-8"),
    (12, "H-12", "L-11", "B-9"),
    (13, "H-13", "L-12", None),
    (14, "H-14", "L-13", "B-10"),
    (15, "H-15", "L-14", "B-11"),
    (16, "H-16", "L-15", "B-12"),
    (17, "H-17", "L-16", None),
    (18, "H-18", "L-17", None),
    (19, "H-19", "L-18", None),
    (20, "H-20", "L-19", None),
    (21, "H-21", "L-20", None),
    (22, "H-22", None, None),
    (23, "H-23", None, None),
)


def bcl_dofs(params: BCL13Params | None = None) -> tuple[HandDof, ...]:
    """The 13 BCL-13 DOFs B-1..B-13 as :class:`HandDof` (label, finger, joint, joint limits)."""
    p = BCL13Params() if params is None else params
    return tuple(
        HandDof(label, finger, joint, lo, hi)
        for label, (finger, joint), lo, hi in zip(
            joint_labels(), FINGER_OF_JOINT, p.lower, p.upper, strict=True
        )
    )


#: The BCL-13 DOFs of 002 Fig. 2(c) with the default parameters' joint ranges, in B order.
BCL13_DOFS: tuple[HandDof, ...] = bcl_dofs()


def mapped_rows() -> tuple[tuple[int, str, str, str], ...]:
    """The rows of :data:`TABLE_I` with both a Leap and a BCL DOF, in B order (B-1 .. B-13)."""
    rows = [r for r in TABLE_I if r[2] is not None and r[3] is not None]
    rows.sort(key=lambda r: int(r[3].split("-")[1]))  # type: ignore[union-attr]
    return tuple(rows)  # type: ignore[return-value]


def mapped_leap_columns() -> tuple[int, ...]:
    """0-based Leap columns feeding B-1 .. B-13, in B order (12 bending + 1 opposition)."""
    return tuple(leap_index(r[2]) for r in mapped_rows())


def dropped() -> tuple[str, ...]:
    """Leap DOF labels Table I maps to no BCL-13 joint: L-8, L-12, L-16 .. L-20."""
    return tuple(r[2] for r in TABLE_I if r[2] is not None and r[3] is None)


def _leading_shape_check(a: np.ndarray, n: int, name: str) -> None:
    if a.ndim == 0 or a.shape[-1] != n:
        raise ValueError(
            f"{name} has shape {a.shape}; expected (..., {n}): one column per Leap DOF "
            f"L-1 .. L-{n} [rad] in the order of "
            f"workbench.devices.bcl13.params.hand_kinematics.LEAP_DOFS."
        )


@dataclass(frozen=True)
class JointMapping:
    """Linear, clipped Leap -> BCL-13 joint maps, one per mapped Table I row, in B order.

    B joint i reads Leap column ``leap_columns[i]``; an angle ``leap_lo[i]`` maps to
    ``b_lo[i]``, ``leap_hi[i]`` to ``b_hi[i]``, linearly between and beyond, then clipped to
    [b_lo[i], b_hi[i]] [rad]. Build the default with :meth:`from_table`.
    """

    leap_columns: tuple[int, ...]
    leap_lo: tuple[float, ...]
    leap_hi: tuple[float, ...]
    b_lo: tuple[float, ...]
    b_hi: tuple[float, ...]

    def __post_init__(self) -> None:
        for name in ("leap_columns", "leap_lo", "leap_hi", "b_lo", "b_hi"):
            value = getattr(self, name)
            if len(value) != JOINT_COUNT:
                raise ValueError(
                    f"JointMapping.{name} has {len(value)} entries; expected {JOINT_COUNT} "
                    "(one per BCL-13 joint B-1 .. B-13)."
                )
        for label, col, llo, lhi, blo, bhi in zip(
            joint_labels(),
            self.leap_columns,
            self.leap_lo,
            self.leap_hi,
            self.b_lo,
            self.b_hi,
            strict=True,
        ):
            if not 0 <= col < LEAP_COUNT:
                raise ValueError(
                    f"JointMapping: {label} reads Leap column {col}; expected 0 .. "
                    f"{LEAP_COUNT - 1}."
                )
            if not (math.isfinite(llo) and math.isfinite(lhi) and llo < lhi):
                raise ValueError(
                    f"JointMapping: {label}'s Leap range [{llo}, {lhi}] rad must be finite "
                    "with lower < upper."
                )
            if not (math.isfinite(blo) and math.isfinite(bhi) and blo < bhi):
                raise ValueError(
                    f"JointMapping: {label}'s joint range [{blo}, {bhi}] rad must be finite "
                    "with lower < upper."
                )

    @classmethod
    def from_table(cls, params: BCL13Params | None = None) -> JointMapping:
        """The mapping of :data:`TABLE_I` with the human Leap ranges (``LEAP_DOFS``, from the
        flat hand on: lower bound max(lower, 0), module docstring) and the joint limits of
        ``params`` (default :class:`BCL13Params`)."""
        dofs = bcl_dofs(params)
        cols = mapped_leap_columns()
        return cls(
            leap_columns=cols,
            leap_lo=tuple(max(LEAP_DOFS[c].lower, 0.0) for c in cols),
            leap_hi=tuple(LEAP_DOFS[c].upper for c in cols),
            b_lo=tuple(d.lower for d in dofs),
            b_hi=tuple(d.upper for d in dofs),
        )

    def map(self, leap_angles: Any) -> np.ndarray:
        """[rad] BCL-13 joint angles (..., 13) in B order from Leap angles (..., 20) [rad].

        NaN in a mapped Leap channel gives NaN in its B joint; unmapped channels are ignored.

        Raises:
            ValueError: ``leap_angles`` is not of shape (..., 20).
        """
        a = np.asarray(leap_angles, dtype=float)
        _leading_shape_check(a, LEAP_COUNT, "leap_angles")
        x = a[..., list(self.leap_columns)]
        llo, lhi = np.asarray(self.leap_lo), np.asarray(self.leap_hi)
        blo, bhi = np.asarray(self.b_lo), np.asarray(self.b_hi)
        b = blo + (x - llo) * (bhi - blo) / (lhi - llo)
        return np.clip(b, blo, bhi)  # NaN stays NaN

    def calibrated(
        self,
        recording: Any,
        *,
        percentiles: tuple[float, float] = (1.0, 99.0),
        min_span: float = math.radians(1.0),
    ) -> JointMapping:
        """A copy whose Leap ranges are the ``percentiles`` of each mapped channel in
        ``recording`` (shape (..., 20) [rad], NaN samples ignored); the joint ranges are kept.

        Raises:
            ValueError: wrong shape; a mapped channel is all NaN, or its percentile span is below
                ``min_span`` [rad] (it never moved during the recording).
        """
        a = np.asarray(recording, dtype=float)
        _leading_shape_check(a, LEAP_COUNT, "recording")
        lo_pct, hi_pct = percentiles
        if not 0.0 <= lo_pct < hi_pct <= 100.0:
            raise ValueError(f"percentiles = {percentiles}; expected 0 <= low < high <= 100.")
        samples = a.reshape(-1, LEAP_COUNT)
        lo: list[float] = []
        hi: list[float] = []
        for label, col in zip(joint_labels(), self.leap_columns, strict=True):
            column = samples[:, col]
            column = column[np.isfinite(column)]
            leap = LEAP_DOFS[col].label
            if column.size == 0:
                raise ValueError(
                    f"calibration recording: Leap channel {leap} (drives {label}) has no finite "
                    f"sample in {samples.shape[0]}; record again with that joint tracked."
                )
            c_lo, c_hi = np.percentile(column, [lo_pct, hi_pct])
            if not c_hi - c_lo >= min_span:
                raise ValueError(
                    f"calibration recording: Leap channel {leap} (drives {label}) spans only "
                    f"{c_hi - c_lo:.3g} rad between its {lo_pct:g}th and {hi_pct:g}th "
                    f"percentiles, below min_span = {min_span:.3g} rad: it never moved. Record "
                    "again moving that joint through its range."
                )
            lo.append(float(c_lo))
            hi.append(float(c_hi))
        return JointMapping(
            leap_columns=self.leap_columns,
            leap_lo=tuple(lo),
            leap_hi=tuple(hi),
            b_lo=self.b_lo,
            b_hi=self.b_hi,
        )
