"""Benchmark harness: time named cases several times, record median and spread, compare.

Benchmark modules are ``benchmarks/bench_*.py``; each defines ``cases(quick: bool) -> list[Case]``.
Speed is measured here and never asserted in tests.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from workbench.core.paths import load_module, resource_dir
from workbench.core.quantity import count, flag, quantity, validate


@dataclass(frozen=True)
class Case:
    """One timed case.

    Attributes:
        name: unique, kebab-case.
        description: what is timed.
        run: the work; called once per repeat (after ``setup``, which is not timed).
        repeats: timed repeats (the first call after one untimed warm-up).
        target: [s] target for the (scaled) median, or None.
        scale: the reported time is the measured time times ``scale``: > 1 extrapolates (a few
            hundred solves timed to stand for 10,000), < 1 averages (1 / calls per repeat).
        baseline: name of the case this one is compared with (ratio = baseline / this).
        setup: untimed preparation, returns the argument passed to ``run`` (or None).
        warmup: run once untimed before timing.
    """

    __validate_label__ = "name"

    name: str
    description: str
    run: Callable[[Any], Any]
    repeats: int = count(5, low=1, high=10_000, source="timings per case (median of them)")
    target: float | None = quantity(
        None, unit="s", low=0.0, low_open=True, optional=True, source="the issue's target"
    )
    scale: float = quantity(1.0, unit="-", low=0.0, low_open=True, source="work per run")
    baseline: str | None = None
    setup: Callable[[], Any] | None = None
    warmup: bool = flag(True, source="time after one untimed call (imports, caches)")

    def __post_init__(self) -> None:
        validate(self)


@dataclass(frozen=True)
class Timing:
    """The timings of one case [s] (scaled by ``Case.scale``)."""

    case: str
    description: str
    repeats: int
    median: float
    q25: float
    q75: float
    minimum: float
    maximum: float
    scale: float
    target: float | None
    meets_target: bool | None
    baseline: str | None
    speedup_vs_baseline: float | None = None

    @property
    def spread(self) -> float:
        """[s] interquartile range."""
        return self.q75 - self.q25


def time_case(case: Case) -> Timing:
    """Run ``case`` ``repeats`` times (plus one untimed warm-up) and summarise."""
    argument = case.setup() if case.setup is not None else None
    if case.warmup:
        case.run(argument)
    samples = []
    for _ in range(case.repeats):
        start = time.perf_counter()
        case.run(argument)
        samples.append((time.perf_counter() - start) * case.scale)
    samples.sort()
    quartiles = statistics.quantiles(samples, n=4) if len(samples) >= 2 else samples * 3
    median = statistics.median(samples)
    return Timing(
        case=case.name,
        description=case.description,
        repeats=case.repeats,
        median=median,
        q25=quartiles[0],
        q75=quartiles[-1],
        minimum=samples[0],
        maximum=samples[-1],
        scale=case.scale,
        target=case.target,
        meets_target=None if case.target is None else median <= case.target,
        baseline=case.baseline,
    )


def with_ratios(timings: Sequence[Timing]) -> list[Timing]:
    """Fill ``speedup_vs_baseline`` = baseline median / case median where both ran."""
    by_name = {t.case: t for t in timings}
    out = []
    for t in timings:
        base = by_name.get(t.baseline) if t.baseline else None
        ratio = base.median / t.median if base is not None and t.median > 0 else None
        out.append(Timing(**{**asdict(t), "speedup_vs_baseline": ratio}))
    return out


def load_cases(quick: bool, root: Path | None = None) -> list[Case]:
    """All cases of ``benchmarks/bench_*.py`` (names must be unique)."""
    root = resource_dir("benchmarks") if root is None else Path(root)
    cases: list[Case] = []
    for path in sorted(root.glob("bench_*.py")):
        module = load_module(path, "workbench_benchmarks")
        if not hasattr(module, "cases"):
            raise ImportError(f"benchmark module {path} does not define cases(quick).")
        cases.extend(module.cases(quick))
    names = [c.name for c in cases]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ImportError(f"duplicate benchmark case names: {', '.join(duplicates)}")
    return cases


def format_table(timings: Sequence[Timing]) -> str:
    """A plain-text table of the timings."""

    def seconds(x: float | None) -> str:
        if x is None:
            return "-"
        return f"{x * 1e3:.3g} ms" if x < 1 else f"{x:.3g} s"

    header = ("case", "median", "IQR", "min..max", "target", "meets", "x baseline")
    rows = [header]
    for t in timings:
        rows.append(
            (
                t.case
                + (" (extrapolated)" if t.scale > 1 else " (per call)" if t.scale < 1 else ""),
                seconds(t.median),
                seconds(t.spread),
                f"{seconds(t.minimum)}..{seconds(t.maximum)}",
                seconds(t.target),
                {None: "-", True: "yes", False: "NO"}[t.meets_target],
                "-" if t.speedup_vs_baseline is None else f"{t.speedup_vs_baseline:.0f}x",
            )
        )
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)) for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)
