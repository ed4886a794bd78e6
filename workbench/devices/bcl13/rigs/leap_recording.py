"""Hand-tracking recordings (Leap Motion Controller, 002 §II-D, §III-A) as CSV files.

Format (UTF-8, comma separated; the full rules and an example: ``urdf/bcl13/README.md``,
"Recording format"): optional ``# key: value`` metadata lines, then the header
``time_s,hand_count,confidence_1,confidence_2,L1,...,L20``, then one line per frame (at least
one): ``time_s`` [s] finite and strictly increasing; ``hand_count`` an integer >= 0;
``confidence_1``/``confidence_2`` in [0, 1], present exactly for the hands seen (blank or
``nan`` otherwise); ``L1`` .. ``L20`` [rad] the first hand's Leap DOF angles (002 Fig. 2b,
:data:`~workbench.devices.bcl13.params.hand_kinematics.LEAP_DOFS`), |angle| <= pi, blank when
not tracked and all blank when hand_count = 0. Blank lines are ignored.

:func:`load_recording` rejects a malformed file with :class:`RecordingFormatError`, naming the file,
the 1-based line number and what is wrong. :func:`save_recording` writes atomically with repr
(shortest round-trip) floats, so ``load_recording(save_recording(rec, p)) == rec`` exactly.
Both go line by line in Python (about 20 us a frame: an hour at 50 Hz loads in ~3.5 s).
"""

from __future__ import annotations

import math
import os
import types
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from workbench.core.arrays import readonly
from workbench.core.atomic import write_text
from workbench.core.quantity import relation, validate
from workbench.devices.bcl13.params.hand_kinematics import LEAP_DOFS

__all__ = [
    "ANGLE_BOUND",
    "ANGLE_COLUMNS",
    "COLUMNS",
    "LeapRecording",
    "RecordingFormatError",
    "load_recording",
    "save_recording",
]

#: [rad] sanity bound on a reported angle (no hand joint turns by more than half a turn).
ANGLE_BOUND = math.pi
#: The angle columns, L1..L20 (the Leap DOFs L-1..L-20 of 002 Fig. 2b).
ANGLE_COLUMNS: tuple[str, ...] = tuple(f"L{i + 1}" for i in range(len(LEAP_DOFS)))
#: The header, in order.
#: The Leap Motion Controller tracks at most two hands (the format's two confidence columns).
MAX_HANDS = 2
COLUMNS: tuple[str, ...] = ("time_s", "hand_count", "confidence_1", "confidence_2", *ANGLE_COLUMNS)


class RecordingFormatError(ValueError):
    """A malformed recording file: ``path:line: what is wrong`` (line is 1-based, 0 = file)."""

    def __init__(self, path: str | os.PathLike, line: int, message: str) -> None:
        self.path = str(path)
        self.line = int(line)
        self.message = message
        where = f"{self.path}:{self.line}" if self.line > 0 else self.path
        super().__init__(f"{where}: {message}")


def _frame_problem(
    t: float, count: int, conf: np.ndarray, angles: np.ndarray, t_prev: float | None
) -> str | None:
    """What is wrong with one frame, or None."""
    t = float(t)
    conf = [float(c) for c in conf]
    angles = np.asarray(angles, dtype=float)
    if not math.isfinite(t):
        return f"time_s = {t!r} must be finite"
    if t_prev is not None and not t > t_prev:
        return (
            f"time_s = {t!r} s is not after the previous frame's {t_prev!r} s (strictly increasing)"
        )
    if not 0 <= count <= MAX_HANDS:
        return f"hand_count = {count} must be 0, 1 or 2 (the Leap Motion tracks two hands)"
    for h in range(2):
        c = conf[h]
        name = f"confidence_{h + 1}"
        if count > h:
            if not math.isfinite(c) or not 0.0 <= c <= 1.0:
                return f"{name} = {c!r} must be in [0, 1] (hand_count = {count})"
        elif not math.isnan(c):
            return f"{name} = {c!r} must be blank when hand_count = {count}"
    bad = np.flatnonzero(np.isinf(angles) | (np.abs(angles) > ANGLE_BOUND))
    if bad.size:
        j = int(bad[0])
        return f"{ANGLE_COLUMNS[j]} = {float(angles[j])!r} rad is outside [-pi, pi]"
    if count == 0 and not np.all(np.isnan(angles)):
        j = int(np.flatnonzero(~np.isnan(angles))[0])
        return f"{ANGLE_COLUMNS[j]} = {float(angles[j])!r} must be blank when hand_count = 0"
    return None


def _first_bad_frame(t, counts, conf, angles) -> tuple[int, str] | None:
    """(index, problem) of the first frame :func:`_frame_problem` rejects, or None."""
    bad = _bad_frames(t, counts, conf, angles)
    if not bad.size:
        return None
    k = int(bad[0])
    previous = float(t[k - 1]) if k else None
    return k, str(_frame_problem(float(t[k]), int(counts[k]), conf[k], angles[k], previous))


def _bad_frames(t, counts, conf, angles) -> np.ndarray:
    """Indices of the frames :func:`_frame_problem` rejects (vectorised)."""
    with np.errstate(invalid="ignore"):
        bad = ~np.isfinite(t) | (counts < 0)
        bad[1:] |= ~(t[1:] > t[:-1])
        for h in range(2):
            c = conf[:, h]
            present = counts > h
            bad |= np.where(present, ~(np.isfinite(c) & (c >= 0.0) & (c <= 1.0)), ~np.isnan(c))
        bad |= np.any(np.isinf(angles) | (np.abs(angles) > ANGLE_BOUND), axis=1)
        bad |= (counts == 0) & ~np.all(np.isnan(angles), axis=1)
    return np.flatnonzero(bad)


@dataclass(frozen=True)
class LeapRecording:
    """A hand-tracking recording: N frames (read-only arrays).

    Attributes:
        time: (N,) [s] strictly increasing frame times.
        hand_count: (N,) int, hands seen per frame (>= 0).
        confidence: (N, 2) per-hand confidence in [0, 1], NaN where that hand is absent.
        angles: (N, 20) [rad] the first hand's Leap angles L-1..L-20, NaN where not tracked.
        metadata: ``key -> value`` strings (the ``# key: value`` lines).
    """

    time: np.ndarray
    hand_count: np.ndarray
    confidence: np.ndarray
    angles: np.ndarray
    metadata: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        validate(self)
        _freeze(self)

    @relation
    def _hand_count_integers(self) -> str | None:
        counts = np.asarray(self.hand_count)
        if counts.size and not np.all(np.isfinite(counts.astype(float))):
            return "hand_count must be finite integers >= 0."
        if counts.size and np.any(counts.astype(float) != np.round(counts.astype(float))):
            return "hand_count must be integers >= 0."
        if counts.size and np.any((counts.astype(float) < 0) | (counts.astype(float) > MAX_HANDS)):
            return f"hand_count must be 0, 1 or 2 (the Leap Motion tracks {MAX_HANDS} hands)."
        return None

    @relation
    def _array_shapes(self) -> str | None:
        t = np.asarray(self.time, dtype=float)
        n = t.shape[0] if t.ndim == 1 else -1
        if n < 1:
            return f"time must be a 1-D array of >= 1 frame; got shape {t.shape}."
        for name, shape in (
            ("hand_count", (n,)),
            ("confidence", (n, 2)),
            ("angles", (n, len(LEAP_DOFS))),
        ):
            got = np.shape(getattr(self, name))
            if got != shape:
                return f"{name} has shape {got}; expected {shape} for {n} frames."
        return None

    @relation
    def _frames(self) -> str | None:
        first = _first_bad_frame(
            np.asarray(self.time, dtype=float),
            np.asarray(self.hand_count).astype(np.int64),
            np.asarray(self.confidence, dtype=float),
            np.asarray(self.angles, dtype=float),
        )
        return None if first is None else f"frame {first[0]}: {first[1]}."

    @relation
    def _metadata_lines(self) -> str | None:
        for key, value in _metadata(self.metadata).items():
            if not key.strip() or ":" in key or "\n" in key or key != key.strip():
                return f"metadata key {key!r} must be non-empty, trimmed, without ':'."
            if "\n" in value or "\r" in value or value != value.strip():
                return f"metadata value {value!r} (key {key!r}) must be one trimmed line."
        return None

    @property
    def num_frames(self) -> int:
        return int(self.time.shape[0])

    @property
    def tracked(self) -> np.ndarray:
        """(N,) bool: the first hand is seen with all 20 angles."""
        return (self.hand_count >= 1) & np.all(np.isfinite(self.angles), axis=1)

    def angle(self, label: str) -> np.ndarray:
        """(N,) [rad] one Leap DOF by label ("L-5" or "L5")."""
        from workbench.devices.bcl13.params.hand_kinematics import leap_index

        return self.angles[:, leap_index(label)]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, LeapRecording):
            return NotImplemented
        return (
            np.array_equal(self.time, other.time)
            and np.array_equal(self.hand_count, other.hand_count)
            and np.array_equal(self.confidence, other.confidence, equal_nan=True)
            and np.array_equal(self.angles, other.angles, equal_nan=True)
            and dict(self.metadata) == dict(other.metadata)
        )

    __hash__ = None  # type: ignore[assignment]  # arrays: equality by value, not hashable


def _metadata(metadata: Mapping[str, str]) -> dict[str, str]:
    return {str(k): str(v) for k, v in dict(metadata).items()}


def _freeze(rec: LeapRecording) -> None:
    """Store read-only arrays (int64 hand counts) and a read-only metadata view (not a check:
    :func:`~workbench.core.quantity.validate` has accepted the values)."""
    object.__setattr__(rec, "time", readonly(rec.time, float))
    object.__setattr__(rec, "hand_count", readonly(np.asarray(rec.hand_count), np.int64))
    object.__setattr__(rec, "confidence", readonly(rec.confidence, float))
    object.__setattr__(rec, "angles", readonly(rec.angles, float))
    object.__setattr__(rec, "metadata", types.MappingProxyType(_metadata(rec.metadata)))


def _cell(x: float) -> str:
    return "" if math.isnan(x) else repr(float(x))


def save_recording(rec: LeapRecording, path: str | os.PathLike) -> Path:
    """Write ``rec`` to ``path`` (atomic; exact round trip through :func:`load_recording`)."""
    if not isinstance(rec, LeapRecording):
        raise ValueError(f"rec = {type(rec).__name__} must be a LeapRecording.")
    lines = [f"# {key}: {value}" for key, value in rec.metadata.items()]
    lines.append(",".join(COLUMNS))
    for k in range(rec.num_frames):
        cells = [repr(float(rec.time[k])), str(int(rec.hand_count[k]))]
        cells += [_cell(c) for c in rec.confidence[k]]
        cells += [_cell(a) for a in rec.angles[k]]
        lines.append(",".join(cells))
    return write_text(path, "\n".join(lines) + "\n")


def _number(path, line_no: int, column: str, text: str) -> float:
    cell = text.strip()
    if cell == "" or cell.lower() == "nan":
        return math.nan
    try:
        return float(cell)
    except ValueError:
        raise RecordingFormatError(
            path, line_no, f"column {column}: {text!r} is not a number"
        ) from None


def _metadata_entry(path: Path, line_no: int, raw: str, metadata: dict[str, str]) -> None:
    """Add the ``# key: value`` line ``raw`` to ``metadata`` (or raise)."""
    key, sep, value = raw.strip()[1:].partition(":")
    key, value = key.strip(), value.strip()
    if not sep or not key:
        raise RecordingFormatError(path, line_no, f"metadata line {raw!r} must read '# key: value'")
    if key in metadata:
        raise RecordingFormatError(path, line_no, f"duplicate metadata key {key!r}")
    metadata[key] = value


def _check_header(path: Path, line_no: int, line: str) -> None:
    """Raise unless ``line`` is exactly the header :data:`COLUMNS`."""
    names = tuple(c.strip() for c in line.split(","))
    if names == COLUMNS:
        return
    missing = [c for c in COLUMNS if c not in names]
    extra = [c for c in names if c not in COLUMNS]
    detail = "; ".join(
        part
        for part in (
            f"missing {', '.join(missing)}" if missing else "",
            f"unexpected {', '.join(repr(e) for e in extra)}" if extra else "",
            "columns out of order" if not missing and not extra else "",
        )
        if part
    )
    raise RecordingFormatError(
        path, line_no, f"header is wrong ({detail}); expected {','.join(COLUMNS)}"
    )


def _frame(path: Path, line_no: int, raw: str) -> tuple[float, int, tuple[float, float], list]:
    """(time [s], hand count, confidences, 20 angles [rad]) of one data line (or raise); the
    frame rules between the fields are checked for the whole file at once."""
    cells = raw.split(",")
    if len(cells) != len(COLUMNS):
        kind = "missing" if len(cells) < len(COLUMNS) else "extra"
        raise RecordingFormatError(
            path,
            line_no,
            f"{len(cells)} fields ({kind} columns); expected {len(COLUMNS)}: " + ",".join(COLUMNS),
        )
    t = _number(path, line_no, "time_s", cells[0])
    if math.isnan(t):
        raise RecordingFormatError(path, line_no, "time_s is blank; every frame needs a time")
    count_text = cells[1].strip()
    try:
        count = int(count_text)
    except ValueError:
        raise RecordingFormatError(
            path, line_no, f"hand_count = {count_text!r} must be an integer >= 0"
        ) from None
    if not 0 <= count <= MAX_HANDS:
        raise RecordingFormatError(
            path,
            line_no,
            f"hand_count = {count} must be 0, 1 or 2 (the Leap Motion tracks two hands)",
        )
    conf = np.array([_number(path, line_no, f"confidence_{h + 1}", cells[2 + h]) for h in (0, 1)])
    row = np.array(
        [_number(path, line_no, c, v) for c, v in zip(ANGLE_COLUMNS, cells[4:], strict=True)]
    )
    return t, count, (float(conf[0]), float(conf[1])), row.tolist()


def load_recording(path: str | os.PathLike) -> LeapRecording:
    """Read a recording (format: module docstring), validating every line.

    Raises:
        RecordingFormatError: naming the file, the 1-based line and the problem.
        FileNotFoundError: no such file.
    """
    path = Path(path)
    if path.is_dir():
        raise RecordingFormatError(path, 0, "is a folder; pass the recording's .csv file")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise RecordingFormatError(path, 0, f"not UTF-8 text ({exc.reason})") from None
    metadata: dict[str, str] = {}
    header_seen = False
    frames: list[tuple[float, int, tuple[float, float], list]] = []
    line_numbers: list[int] = []  # the file line of each frame
    for line_no, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if not header_seen:
            if line.startswith("#"):
                _metadata_entry(path, line_no, raw, metadata)
            else:
                _check_header(path, line_no, line)
                header_seen = True
            continue
        if line.startswith("#"):
            raise RecordingFormatError(
                path, line_no, "metadata lines ('# key: value') must come before the header"
            )
        frames.append(_frame(path, line_no, raw))
        line_numbers.append(line_no)
    if not header_seen:
        raise RecordingFormatError(
            path, 0, "empty file: no header line " + ",".join(COLUMNS[:4]) + ",L1..L20"
        )
    if not frames:
        raise RecordingFormatError(
            path, 0, "no data lines after the header (a recording needs >= 1 frame)"
        )
    times = np.array([f[0] for f in frames])
    counts = np.array([f[1] for f in frames], dtype=np.int64)
    confs = np.array([f[2] for f in frames])
    angles = np.array([f[3] for f in frames])
    # the frame rules, checked once for the whole file (vectorised), reported at the line
    first = _first_bad_frame(times, counts, confs, angles)
    if first is not None:
        raise RecordingFormatError(path, line_numbers[first[0]], first[1])
    return LeapRecording(times, counts, confs, angles, metadata)
