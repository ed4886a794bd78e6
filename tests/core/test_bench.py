"""Benchmark harness: medians, spread, extrapolation, ratios to the baseline."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from workbench.core.bench import Case, format_table, load_cases, time_case, with_ratios


def _sleep(seconds: float):
    return lambda _: time.sleep(seconds)


def test_time_case_scales_and_ratios() -> None:
    fast = Case("fast", "sleep 2 ms", _sleep(0.002), repeats=5, target=1.0, baseline="slow")
    slow = Case("slow", "sleep 5 ms, x10", _sleep(0.005), repeats=3, scale=10.0, warmup=False)
    timings = with_ratios([time_case(fast), time_case(slow)])
    fast_t, slow_t = timings
    assert 0.002 <= fast_t.minimum <= fast_t.median <= fast_t.maximum
    assert fast_t.q25 <= fast_t.median <= fast_t.q75 and fast_t.spread >= 0
    assert fast_t.meets_target is True and slow_t.meets_target is None
    assert slow_t.median >= 0.05  # 5 ms measured, reported x10
    assert fast_t.speedup_vs_baseline == pytest.approx(slow_t.median / fast_t.median)
    assert slow_t.speedup_vs_baseline is None
    table = format_table(timings)
    assert "slow (extrapolated)" in table and "yes" in table and "x baseline" in table


def test_setup_is_not_timed() -> None:
    case = Case(
        "s", "setup sleeps", lambda state: state, repeats=2, setup=lambda: time.sleep(0.05) or 1
    )
    assert time_case(case).maximum < 0.05


def test_duplicate_case_names_are_rejected(tmp_path: Path) -> None:
    body = (
        "from workbench.core.bench import Case\n"
        "def cases(quick):\n    return [Case('x', 'd', lambda _: None)]\n"
    )
    (tmp_path / "bench_a.py").write_text(body)
    (tmp_path / "bench_b.py").write_text(body)
    with pytest.raises(ImportError, match="duplicate benchmark case names: x"):
        load_cases(True, root=tmp_path)


def test_real_cases_load_with_targets() -> None:
    cases = {c.name: c for c in load_cases(quick=True)}
    assert cases["frog-multistart-10k-2workers"].target == 10.0
    assert cases["frog-global"].target == 0.010
    assert cases["bcl13-pipeline-20s"].target == 20.0
    assert cases["frog-multistart-10k-2workers"].baseline == "frog-multistart-python-callbacks"


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"repeats": 0}, "repeats = 0"),
        ({"scale": 0.0}, "scale = 0.0"),
        ({"target": -1.0}, "target"),
    ],
)
def test_bad_cases(kwargs: dict, needle: str) -> None:
    with pytest.raises(ValueError, match=needle):
        Case("c", "d", lambda _: None, **kwargs)
