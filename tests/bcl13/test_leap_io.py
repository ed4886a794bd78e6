"""Leap recording CSV format (bcl13 rigs/leap_recording): round trip and malformed files."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from workbench.devices.bcl13.rigs.leap_recording import (
    COLUMNS,
    LeapRecording,
    RecordingFormatError,
    load_recording,
    save_recording,
)

META = {"rate": "50.0", "source": "test", "handedness": "left"}


def _recording(seed: int, n: int, metadata=None) -> LeapRecording:
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(1e-3, 0.05, n)) - 0.01
    counts = rng.integers(0, 3, n)
    conf = np.full((n, 2), np.nan)
    conf[counts >= 1, 0] = rng.uniform(0, 1, int(np.sum(counts >= 1)))
    conf[counts >= 2, 1] = rng.uniform(0, 1, int(np.sum(counts >= 2)))
    angles = rng.uniform(-1.5, 1.5, (n, 20))
    angles[counts == 0] = np.nan
    angles[rng.random((n, 20)) < 0.05] = np.nan  # partly tracked
    return LeapRecording(t, counts, conf, angles, META if metadata is None else metadata)


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "rec.csv"
    path.write_text(text)
    return path


def _lines(rec: LeapRecording, tmp_path: Path) -> list[str]:
    path = save_recording(rec, tmp_path / "rec.csv")
    return path.read_text().splitlines()


def test_round_trip_exact(tmp_path: Path) -> None:
    rec = _recording(0, 50)
    path = save_recording(rec, tmp_path / "sub" / "rec.csv")
    back = load_recording(path)
    assert back == rec
    assert np.array_equal(back.angles, rec.angles, equal_nan=True)  # bit-exact repr floats
    assert dict(back.metadata) == META
    assert not back.angles.flags.writeable and back.hand_count.dtype == np.int64
    # awkward floats survive
    angles = np.full((1, 20), 0.1 + 0.2)
    angles[0, 3] = -math.pi
    rec2 = LeapRecording([1e-300], [1], [[1 / 3, np.nan]], angles, {})
    assert load_recording(save_recording(rec2, tmp_path / "b.csv")) == rec2


def test_format_text(tmp_path: Path) -> None:
    rec = LeapRecording([0.0, 0.02], [1, 0], [[0.5, np.nan], [np.nan, np.nan]],
                        np.vstack([np.zeros(20), np.full(20, np.nan)]), {"rate": "50"})  # fmt: skip
    lines = _lines(rec, tmp_path)
    assert lines[0] == "# rate: 50"
    assert lines[1] == ",".join(COLUMNS)
    assert lines[2] == "0.0,1,0.5,," + ",".join(["0.0"] * 20)
    assert lines[3] == "0.02,0,,," + "," * 19
    assert rec.tracked.tolist() == [True, False]
    assert rec.angle("L-1")[0] == 0.0


def test_nan_text_and_blank_lines_accepted(tmp_path: Path) -> None:
    row = "0.0,1,0.9,NaN," + ",".join(["0.1"] * 20)
    path = _write(tmp_path, "\n" + ",".join(COLUMNS) + "\n" + row + "\n\n")
    rec = load_recording(path)
    assert rec.num_frames == 1 and np.isnan(rec.confidence[0, 1])


GOOD_ROW = "0.0,1,0.9,," + ",".join(["0.1"] * 20)
HEADER = ",".join(COLUMNS)


@pytest.mark.parametrize(
    ("text", "line", "needle"),
    [
        ("", 0, "empty file"),
        ("# rate: 50\n", 0, "empty file"),
        (HEADER + "\n", 0, "no data lines"),
        ("time_s,hand_count\n" + GOOD_ROW, 1, "missing confidence_1"),
        (HEADER + ",L21\n" + GOOD_ROW, 1, "unexpected 'L21'"),
        (HEADER.replace("L1,L2", "L2,L1") + "\n" + GOOD_ROW, 1, "out of order"),
        ("# rate 50\n" + HEADER + "\n" + GOOD_ROW, 1, "# key: value"),
        ("# a: 1\n# a: 2\n" + HEADER + "\n" + GOOD_ROW, 2, "duplicate metadata key"),
        (HEADER + "\n" + GOOD_ROW + "\n# late: x\n", 3, "before the header"),
        (HEADER + "\n" + GOOD_ROW + ",0.1\n", 2, "25 fields (extra"),
        (HEADER + "\n" + GOOD_ROW.rsplit(",", 1)[0] + "\n", 2, "23 fields (missing"),
        (HEADER + "\n" + GOOD_ROW.replace("0.9", "zero", 1), 2, "confidence_1: 'zero' is not"),
        (HEADER + "\n" + GOOD_ROW + "\n" + GOOD_ROW, 3, "strictly increasing"),
        (HEADER + "\n" + GOOD_ROW.replace("0.0,1,", "0.0,-1,", 1), 2, "hand_count = -1"),
        (HEADER + "\n" + GOOD_ROW.replace("0.0,1,", "0.0,1.5,", 1), 2, "hand_count = '1.5'"),
        (HEADER + "\n" + GOOD_ROW.replace("0.9", "1.2", 1), 2, "confidence_1 = 1.2"),
        (HEADER + "\n" + GOOD_ROW.replace("0.0,1,0.9,", "0.0,0,0.9,", 1), 2, "must be blank"),
        (HEADER + "\n" + GOOD_ROW.replace("0.0,1,0.9,", "0.0,2,0.9,", 1), 2, "confidence_2"),
        (HEADER + "\n" + GOOD_ROW[:-3] + "3.5", 2, "L20 = 3.5 rad is outside"),
        (HEADER + "\n" + GOOD_ROW.replace("0.0,", "nan,", 1), 2, "time_s is blank"),
        (HEADER + "\n" + GOOD_ROW.replace("0.0,", "inf,", 1), 2, "must be finite"),
    ],
)
def test_malformed_files(tmp_path: Path, text: str, line: int, needle: str) -> None:
    path = _write(tmp_path, text)
    with pytest.raises(RecordingFormatError, match=None) as info:
        load_recording(path)
    err = info.value
    assert isinstance(err, ValueError)
    assert err.line == line and err.path == str(path)
    assert needle in str(err), str(err)
    assert str(err).startswith(f"{path}:{line}: " if line else f"{path}: ")


def _corrupt(cells: list[str], kind: str) -> list[str] | None:
    """One always-invalid change of a data row; None if not applicable."""
    out = list(cells)
    count = int(cells[1])
    if kind == "time_text":
        out[0] = "t0"
    elif kind == "count_negative":
        out[1] = "-2"
    elif kind == "count_float":
        out[1] = f"{count}.5"
    elif kind == "confidence":
        out[2] = "1.25" if count >= 1 else "0.5"
    elif kind == "angle_big":
        out[4 + 7] = "-3.5"
    elif kind == "angle_text":
        out[4 + 19] = "1,2"  # a stray comma: an extra field
    elif kind == "drop_field":
        out = out[:-1]
    elif kind == "extra_field":
        out = [*out, "0.0"]
    else:
        raise AssertionError(kind)
    return out


KINDS = [
    "time_text",
    "count_negative",
    "count_float",
    "confidence",
    "angle_big",
    "angle_text",
    "drop_field",
    "extra_field",
    "time_back",
]


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    seed=st.integers(0, 10_000),
    n=st.integers(1, 12),
    n_meta=st.integers(0, 3),
    data=st.data(),
)
def test_corrupted_cell_names_its_line(tmp_path: Path, seed, n, n_meta, data) -> None:
    meta = {f"key{i}": f"value {i}" for i in range(n_meta)}
    rec = _recording(seed, n, meta)
    lines = _lines(rec, tmp_path)
    assert load_recording(tmp_path / "rec.csv") == rec
    row = data.draw(st.integers(0, n - 1), label="row")
    kind = data.draw(st.sampled_from(KINDS if row > 0 else KINDS[:-1]), label="kind")
    index = n_meta + 1 + row  # 0-based index into lines: metadata, header, rows
    cells = lines[index].split(",")
    if kind == "time_back":
        cells[0] = lines[index - 1].split(",")[0]  # same time as the previous frame
        bad = cells
    else:
        bad = _corrupt(cells, kind)
    lines[index] = ",".join(bad)
    path = _write(tmp_path, "\n".join(lines) + "\n")
    with pytest.raises(RecordingFormatError) as info:
        load_recording(path)
    assert info.value.line == index + 1, str(info.value)
    assert f":{index + 1}: " in str(info.value)


def test_dataclass_validation() -> None:
    t, c, conf, a = [0.0, 1.0], [1, 1], [[0.5, np.nan]] * 2, np.zeros((2, 20))
    LeapRecording(t, c, conf, a)
    with pytest.raises(ValueError, match="frame 1: time_s"):
        LeapRecording([0.0, 0.0], c, conf, a)
    with pytest.raises(ValueError, match="angles has shape"):
        LeapRecording(t, c, conf, np.zeros((2, 19)))
    with pytest.raises(ValueError, match=">= 1 frame"):
        LeapRecording([], [], np.zeros((0, 2)), np.zeros((0, 20)))
    with pytest.raises(ValueError, match="integers"):
        LeapRecording(t, [1.5, 1], conf, a)
    with pytest.raises(ValueError, match="metadata key"):
        LeapRecording(t, c, conf, a, {"a:b": "x"})
    rec = LeapRecording(t, c, conf, a)
    with pytest.raises(ValueError):
        rec.angles[0, 0] = 1.0  # read-only
