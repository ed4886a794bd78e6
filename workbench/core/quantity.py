"""Declared, validated parameter fields for the frozen parameter dataclasses.

Every device parameter is declared with :func:`quantity` (a float with a unit, a valid interval
and a source) or :func:`count` (an integer with a valid interval). :func:`validate` checks all of
them and raises a :class:`ValueError` that names the class, field, value, unit and valid range, so a
user can act on it. This module imports nothing of the workbench (bottom layer).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

_META_KEY = "workbench_domain"


@dataclasses.dataclass(frozen=True)
class Domain:
    """The valid interval of one parameter field, with its unit and source."""

    unit: str
    low: float
    high: float
    low_open: bool
    high_open: bool
    source: str
    integer: bool = False

    def contains(self, value: float) -> bool:
        if not math.isfinite(value):
            return False
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return above and below

    def describe(self) -> str:
        """The interval in the usual notation, e.g. ``(0, 0.5] m``."""
        left = "(" if self.low_open else "["
        right = ")" if self.high_open else "]"
        unit = f" {self.unit}" if self.unit else ""
        return f"{left}{_fmt(self.low)}, {_fmt(self.high)}{right}{unit}"


def _fmt(x: float) -> str:
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return f"{x:g}"


def quantity(
    default: float,
    *,
    unit: str,
    low: float = -math.inf,
    high: float = math.inf,
    low_open: bool = False,
    high_open: bool = False,
    source: str,
) -> Any:
    """A float field with a unit, a valid interval and the source of its default value."""
    domain = Domain(unit, low, high, low_open, high_open, source)
    return dataclasses.field(default=default, metadata={_META_KEY: domain})


def count(default: int, *, low: int, high: int, source: str) -> Any:
    """An integer field valid on the closed interval [low, high]."""
    domain = Domain("", low, high, False, False, source, integer=True)
    return dataclasses.field(default=default, metadata={_META_KEY: domain})


def domain_of(cls_or_obj: Any, name: str) -> Domain:
    """The declared domain of field ``name`` of a parameter dataclass."""
    for f in dataclasses.fields(cls_or_obj):
        if f.name == name:
            return f.metadata[_META_KEY]
    raise KeyError(name)


def validate(obj: Any) -> None:
    """Check every declared field of a parameter dataclass instance against its domain.

    Raises:
        ValueError: naming the class, field, value, unit and valid range.
    """
    cls_name = type(obj).__name__
    for f in dataclasses.fields(obj):
        domain: Domain | None = f.metadata.get(_META_KEY)
        if domain is None:
            continue
        value = getattr(obj, f.name)
        if domain.integer:
            ok = isinstance(value, int) and not isinstance(value, bool)
            kind = "an integer"
        else:
            ok = isinstance(value, (int, float)) and not isinstance(value, bool)
            kind = "a real number"
        if not ok:
            raise ValueError(
                f"{cls_name}.{f.name} = {value!r} must be {kind} in {domain.describe()} "
                f"(source: {domain.source})."
            )
        if not domain.contains(float(value)):
            unit = f" {domain.unit}" if domain.unit else ""
            raise ValueError(
                f"{cls_name}.{f.name} = {value!r}{unit} is outside its valid range "
                f"{domain.describe()} (source: {domain.source}). Pass a value inside the range, "
                f"e.g. dataclasses.replace(params, {f.name}=...)."
            )
