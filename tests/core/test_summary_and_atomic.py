"""Paper-vs-workbench verdicts and atomic writes."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from workbench.core import atomic
from workbench.core.summary import Comparison


def _c(measured: float, paper, kind: str = "approx", tolerance: float = 1.0) -> Comparison:
    return Comparison(
        quantity="q",
        measured=measured,
        paper=paper,
        unit="N",
        source="004",
        tolerance=tolerance,
        kind=kind,
    )


@pytest.mark.parametrize(
    ("measured", "paper", "kind", "verdict", "deviation"),
    [
        (70.09, 70.0, "approx", "agrees", 0.09),
        (72.0, 70.0, "approx", "disagrees", 2.0),
        (22.0, (21.0, 25.0), "range", "agrees", 0.0),
        (20.5, (21.0, 25.0), "range", "agrees", -0.5),
        (19.0, (21.0, 25.0), "range", "disagrees", -2.0),
        (260.0, 250.0, "at_least", "agrees", 0.0),
        (240.0, 250.0, "at_least", "disagrees", -10.0),
        (1.0, 1.3, "at_most", "agrees", 0.0),
        (3.0, 1.3, "at_most", "disagrees", 1.7),
        (18.0, 21.0, "reference", "shown", -3.0),
        (math.nan, 21.0, "approx", "disagrees", None),
    ],
)
def test_verdicts(measured, paper, kind, verdict, deviation) -> None:
    comparison = _c(measured, paper, kind)
    assert comparison.verdict == verdict
    record = comparison.to_dict()
    assert record["verdict"] == verdict
    if deviation is None:
        assert record["deviation"] is None and record["measured"] is None
    else:
        assert record["deviation"] == pytest.approx(deviation)


def test_paper_text() -> None:
    assert _c(1, (21, 25), "range").paper_text() == "21-25"
    assert _c(1, 250, "at_least").paper_text() == ">= 250"


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"kind": "roughly"}, "kind = 'roughly'"),
        ({"role": "fitted"}, "role = 'fitted'"),
        ({"tolerance": -1.0}, "tolerance = -1.0"),
        ({"kind": "range", "paper": 3.0}, "paper=(low, high)"),
        ({"kind": "range", "paper": (5.0, 3.0)}, "low > high"),
        ({"paper": (1.0, 2.0)}, "single value"),
        ({"measured": "70"}, "not a number"),
    ],
)
def test_bad_comparisons(kwargs: dict, needle: str) -> None:
    fields = {"quantity": "q", "measured": 1.0, "paper": 1.0, "unit": "N", "source": "s", **kwargs}
    with pytest.raises(ValueError) as info:
        Comparison(**fields)
    assert needle in str(info.value)


def test_atomic_write_replaces_whole_file(tmp_path: Path) -> None:
    target = tmp_path / "a" / "summary.json"
    atomic.write_json(target, {"x": 1})
    assert target.read_text() == '{\n  "x": 1\n}\n'
    assert target.stat().st_mode & 0o777 == 0o666 & ~_current_umask()  # not mkstemp's 0600

    def broken(handle) -> None:
        handle.write(b"partial")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        atomic.atomic_write(target, broken)
    assert target.read_text() == '{\n  "x": 1\n}\n'  # the old file survives intact
    assert [p.name for p in target.parent.iterdir()] == ["summary.json"]  # no temp file left


def _current_umask() -> int:
    import os

    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_atomic_json_rejects_nan(tmp_path: Path) -> None:
    with pytest.raises(ValueError):
        atomic.write_json(tmp_path / "x.json", {"x": float("nan")})
    assert not (tmp_path / "x.json").exists()
