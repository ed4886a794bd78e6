"""Reduced joint-to-joint mapping (002 §II-B, Table I): the table as printed, each mapped row
honoured channel by channel, dropped DOFs, endpoints, clipping, NaN dropouts, calibration from a
synthetic recording, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from workbench.devices.bcl13.hand_mapping import (
    BCL13_DOFS,
    LEAP_COUNT,
    TABLE_I,
    JointMapping,
    dropped,
    mapped_leap_columns,
    mapped_rows,
)
from workbench.devices.bcl13.params.hand import BCL13Params, joint_labels
from workbench.devices.bcl13.params.hand_kinematics import HUMAN_DOFS, LEAP_DOFS, leap_index

P = BCL13Params()
MAP = JointMapping.from_table()
#: The default mapping's Leap ranges: the human ranges from the flat hand on (flexion only).
LEAP_LO = np.maximum([d.lower for d in LEAP_DOFS], 0.0)
LEAP_HI = np.array([d.upper for d in LEAP_DOFS])
#: A Leap pose in the middle of every channel's range.
MID = 0.5 * (LEAP_LO + LEAP_HI)
#: (Leap label, B label) of every mapped row of Table I, as printed.
PAIRS = [
    ("L-1", "B-1"),
    ("L-2", "B-2"),
    ("L-3", "B-3"),
    ("L-4", "B-13"),
    ("L-5", "B-4"),
    ("L-6", "B-5"),
    ("L-7", "B-6"),
    ("L-9", "B-7"),
    ("L-10", "B-8"),
    ("L-11", "B-9"),
    ("L-13", "B-10"),
    ("L-14", "B-11"),
    ("L-15", "B-12"),
]
DROPPED = ["L-8", "L-12", "L-16", "L-17", "L-18", "L-19", "L-20"]


def _b(label: str) -> int:
    return joint_labels().index(label)


def test_table_i_as_printed() -> None:
    assert [r[0] for r in TABLE_I] == list(range(1, 24))
    assert [r[1] for r in TABLE_I] == [d.label for d in HUMAN_DOFS]
    no_leap = [r[0] for r in TABLE_I if r[2] is None]
    no_bcl = [r[0] for r in TABLE_I if r[3] is None]
    assert no_leap == [5, 22, 23]  # H-5, H-22, H-23 reduced (002 §II-B)
    assert no_bcl == [5, 9, 13, 17, 18, 19, 20, 21, 22, 23]
    # the Leap column runs L-1 .. L-20 in row order, one per human DOF the Leap keeps
    assert [r[2] for r in TABLE_I if r[2]] == [d.label for d in LEAP_DOFS]
    # every B joint appears exactly once
    assert sorted(r[3] for r in TABLE_I if r[3]) == sorted(joint_labels())
    assert sorted((r[2], r[3]) for r in mapped_rows()) == sorted(PAIRS)


def test_human_dofs_missing_from_leap_are_h5_h22_h23() -> None:
    leap_rows = {r[1] for r in TABLE_I if r[2] is not None}
    assert {d.label for d in HUMAN_DOFS} - leap_rows == {"H-5", "H-22", "H-23"}
    # and the Leap model indeed has no palm DOF and a 4-DOF thumb
    assert all(d.finger != "palm" for d in LEAP_DOFS)
    assert sum(d.finger == "thumb" for d in LEAP_DOFS) == 4


def test_columns_dropped_and_bcl_dofs() -> None:
    assert mapped_leap_columns() == (0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, 3)
    assert MAP.leap_columns == mapped_leap_columns()
    assert dropped() == tuple(DROPPED)
    assert sorted(set(mapped_leap_columns()) | {leap_index(x) for x in DROPPED}) == list(
        range(LEAP_COUNT)
    )
    assert [d.label for d in BCL13_DOFS] == list(joint_labels())
    assert [(d.lower, d.upper) for d in BCL13_DOFS] == list(zip(P.lower, P.upper, strict=True))
    assert BCL13_DOFS[12].joint == "thumb opposition" and BCL13_DOFS[3].finger == "index"


@pytest.mark.parametrize(("leap", "bcl"), PAIRS)
def test_moving_one_leap_channel_moves_only_its_b_joint(leap: str, bcl: str) -> None:
    col, i = leap_index(leap), _b(bcl)
    base = MAP.map(MID)
    moved = MID.copy()
    delta = 0.2 * (LEAP_HI[col] - LEAP_LO[col])
    moved[col] += delta
    change = MAP.map(moved) - base
    expected = np.zeros(13)
    expected[i] = delta * (P.upper[i] - P.lower[i]) / (LEAP_HI[col] - LEAP_LO[col])
    np.testing.assert_allclose(change, expected, atol=1e-12)
    assert change[i] > 0  # flexion maps to flexion


def test_flat_hand_maps_to_straight_joints_and_hyperextension_clips() -> None:
    np.testing.assert_array_equal(MAP.map(np.zeros(LEAP_COUNT)), np.zeros(13))
    hyper = np.array([d.lower for d in LEAP_DOFS])  # every joint at its human extension limit
    assert np.any(hyper < 0.0)
    np.testing.assert_array_equal(MAP.map(hyper), np.asarray(P.lower))


@pytest.mark.parametrize("leap", DROPPED)
def test_dropped_leap_channels_change_nothing(leap: str) -> None:
    col = leap_index(leap)
    base = MAP.map(MID)
    for value in (LEAP_LO[col], LEAP_HI[col], 10.0, np.nan):
        moved = MID.copy()
        moved[col] = value
        np.testing.assert_array_equal(MAP.map(moved), base)


def test_endpoints_map_to_endpoints_and_beyond_is_clipped() -> None:
    np.testing.assert_allclose(MAP.map(LEAP_LO), P.lower, atol=1e-15)
    np.testing.assert_allclose(MAP.map(LEAP_HI), P.upper, atol=1e-15)
    np.testing.assert_allclose(MAP.map(MID), 0.5 * (np.array(P.lower) + P.upper), atol=1e-15)
    span = LEAP_HI - LEAP_LO
    np.testing.assert_array_equal(MAP.map(LEAP_HI + span), P.upper)
    np.testing.assert_array_equal(MAP.map(LEAP_LO - span), P.lower)
    # half the human MCP flexion (45 of 90 deg) is half the robot's MCP range
    half = np.zeros(LEAP_COUNT)
    half[leap_index("L-5")] = math.radians(45)
    assert MAP.map(half)[_b("B-4")] == pytest.approx(0.5 * P.upper[_b("B-4")])


def test_vectorised_and_nan_dropouts_pass_through() -> None:
    rng = np.random.default_rng(7)
    batch = LEAP_LO + (LEAP_HI - LEAP_LO) * rng.uniform(-0.2, 1.2, size=(4, 5, LEAP_COUNT))
    batch[1, 2, leap_index("L-6")] = np.nan
    out = MAP.map(batch)
    assert out.shape == (4, 5, 13)
    for idx in np.ndindex(4, 5):
        np.testing.assert_array_equal(out[idx], MAP.map(batch[idx]))
    nan = np.argwhere(np.isnan(out))
    assert nan.tolist() == [[1, 2, _b("B-5")]]
    filled = np.nan_to_num(out, nan=0.0)  # every other output inside the robot range
    assert np.all(filled >= np.array(P.lower)) and np.all(filled <= np.array(P.upper))


def _recording(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """3000 samples: channel c sweeps [a_c, b_c] sinusoidally, with 0.5 % wild outliers and
    5 % NaN dropouts; the dropped channels stay constant."""
    n = 3000
    a = LEAP_LO + 0.1 * (LEAP_HI - LEAP_LO)
    b = LEAP_HI - 0.2 * (LEAP_HI - LEAP_LO)
    t = np.linspace(0.0, 6 * np.pi, n)[:, None]
    phase = np.arange(LEAP_COUNT)[None, :]
    rec = a + (b - a) * 0.5 * (1 - np.cos(t + phase))
    spikes = rng.uniform(size=rec.shape) < 0.005
    rec[spikes] += rng.choice([-3.0, 3.0], size=int(spikes.sum()))
    rec[rng.uniform(size=rec.shape) < 0.05] = np.nan
    rec[:, [leap_index(x) for x in DROPPED]] = 0.3
    return rec, a, b


def test_calibration_from_a_synthetic_recording() -> None:
    rec, a, b = _recording(np.random.default_rng(3))
    cal = MAP.calibrated(rec)
    cols = list(mapped_leap_columns())
    span = b[cols] - a[cols]
    # the percentiles cut the outliers: within 1 % of the span of the true sweep limits
    np.testing.assert_allclose(cal.leap_lo, a[cols], atol=0.01 * span.max())
    np.testing.assert_allclose(cal.leap_hi, b[cols], atol=0.01 * span.max())
    assert np.all(np.array(cal.leap_lo) >= a[cols]) and np.all(np.array(cal.leap_hi) <= b[cols])
    assert cal.b_lo == MAP.b_lo and cal.b_hi == MAP.b_hi
    # the user's calibrated range now spans the full robot range
    np.testing.assert_allclose(cal.map(_pose(cal.leap_lo)), P.lower, atol=1e-12)
    np.testing.assert_allclose(cal.map(_pose(cal.leap_hi)), P.upper, atol=1e-12)
    np.testing.assert_array_equal(cal.map(np.full(LEAP_COUNT, -10.0)), P.lower)  # clipped
    # same recording, same mapping; a 3-D recording (sessions x samples x 20) is accepted
    again = MAP.calibrated(rec.reshape(3, 1000, LEAP_COUNT))
    assert again == cal


def _pose(values) -> np.ndarray:
    pose = MID.copy()
    pose[list(mapped_leap_columns())] = values
    return pose


def test_calibration_errors_name_the_channel() -> None:
    rec, _, _ = _recording(np.random.default_rng(4))
    frozen = rec.copy()
    frozen[:, leap_index("L-6")] = 0.4
    with pytest.raises(ValueError, match=r"L-6 \(drives B-5\).*never moved"):
        MAP.calibrated(frozen)
    lost = rec.copy()
    lost[:, leap_index("L-4")] = np.nan
    with pytest.raises(ValueError, match=r"L-4 \(drives B-13\) has no finite sample"):
        MAP.calibrated(lost)
    with pytest.raises(ValueError, match="percentiles"):
        MAP.calibrated(rec, percentiles=(99.0, 1.0))


@pytest.mark.parametrize("bad", [np.zeros(19), np.zeros((3, 21)), 0.0, np.zeros((20, 13))])
def test_wrong_shapes_raise(bad) -> None:
    with pytest.raises(ValueError, match=r"expected \(\.\.\., 20\)"):
        MAP.map(bad)
    with pytest.raises(ValueError, match=r"expected \(\.\.\., 20\)"):
        MAP.calibrated(bad)


def test_bad_mapping_fields_raise() -> None:
    with pytest.raises(ValueError, match="13"):
        JointMapping(
            leap_columns=MAP.leap_columns[:12],
            leap_lo=MAP.leap_lo[:12],
            leap_hi=MAP.leap_hi[:12],
            b_lo=MAP.b_lo[:12],
            b_hi=MAP.b_hi[:12],
        )
    with pytest.raises(ValueError, match=r"B-1's Leap range"):
        JointMapping(
            leap_columns=MAP.leap_columns,
            leap_lo=MAP.leap_hi,
            leap_hi=MAP.leap_lo,
            b_lo=MAP.b_lo,
            b_hi=MAP.b_hi,
        )
