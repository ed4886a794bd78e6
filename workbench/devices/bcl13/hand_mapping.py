"""Reduced joint-to-joint mapping of 002 §II-B, Table I: Leap hand angles (20) -> BCL-13 (13).

Table I pairs each of the 23 human DOFs (H-1..H-23) with the Leap DOF that tracks it (L-1..L-20,
or none) and the BCL-13 joint it drives (B-1..B-13, or none). :data:`TABLE_I` is that table as
printed ("L4", "L5", "L13" written "L-4", "L-5", "L-13"). Each row with both a Leap and a BCL DOF
is one linear map from the Leap range [leap_lo, leap_hi] to the joint range [b_lo, b_hi], clipped
to the joint range: 13 rows are mapped (the 12 bending joints and the thumb opposition B-13 from
L-4); the MCP abductions L-8, L-12 and the little finger L-16..L-20 are dropped (:func:`dropped`).

Angles: Leap DOFs as :mod:`workbench.devices.bcl13.params.hand_kinematics` (flexion positive, 0
the flat hand), joints as :mod:`workbench.devices.bcl13.params.hand` (0 the straight finger).
The default Leap ranges start at the flat hand (lower bound max(lower, 0)); a calibration
recording replaces them (:meth:`JointMapping.calibrated`). NaN in a Leap channel gives NaN in
the joint it drives. Why these choices: ``urdf/bcl13/README.md``, "Table I mapping".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from workbench.core.quantity import REQUIRED, relation, validate, vector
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

    leap_columns: tuple[int, ...] = vector(
        REQUIRED,
        unit="",
        length=JOINT_COUNT,
        low=0,
        high=LEAP_COUNT - 1,
        integer=True,
        source="002 Table I (mapped_leap_columns)",
    )
    leap_lo: tuple[float, ...] = vector(
        REQUIRED,
        unit="rad",
        length=JOINT_COUNT,
        source="LEAP_DOFS from the flat hand on, or a calibration recording's percentiles",
    )
    leap_hi: tuple[float, ...] = vector(
        REQUIRED,
        unit="rad",
        length=JOINT_COUNT,
        source="LEAP_DOFS, or a calibration recording's percentiles",
    )
    b_lo: tuple[float, ...] = vector(
        REQUIRED,
        unit="rad",
        length=JOINT_COUNT,
        source="BCL13Params.lower",
    )
    b_hi: tuple[float, ...] = vector(
        REQUIRED,
        unit="rad",
        length=JOINT_COUNT,
        source="BCL13Params.upper",
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _ranges_increase(self) -> str | None:
        for label, llo, lhi, blo, bhi in zip(
            joint_labels(), self.leap_lo, self.leap_hi, self.b_lo, self.b_hi, strict=True
        ):
            if not llo < lhi:
                return f"{label}'s Leap range [{llo}, {lhi}] rad must have lower < upper."
            if not blo < bhi:
                return f"{label}'s joint range [{blo}, {bhi}] rad must have lower < upper."
        return None

    @classmethod
    def from_table(cls, params: BCL13Params | None = None) -> JointMapping:
        """The mapping of :data:`TABLE_I` with the human Leap ranges (``LEAP_DOFS``, from the
        flat hand on: lower bound max(lower, 0)) and the joint limits of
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
