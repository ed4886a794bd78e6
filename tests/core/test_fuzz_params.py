"""Fuzz every params/config dataclass with declared fields (issue 16): any mix of defaults, valid
values at the domain's edges and garbage (strings, None, bools, NaN, infinities, huge numbers,
wrong containers) either constructs or raises ValueError; garbage in a declared field is never
accepted. Seeded and bounded (hypothesis, derandomized)."""

from __future__ import annotations

import dataclasses
import importlib
import math
import pkgutil

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import workbench
from workbench.core.quantity import _META_KEY, Domain

GARBAGE = ["abc", "", None, True, math.nan, math.inf, -math.inf, 1e300, -1e300, [], {}, (1, "x")]


def _declared_classes() -> list[type]:
    found = {}
    for info in pkgutil.walk_packages(workbench.__path__, "workbench."):
        if info.name.endswith("__main__"):
            continue
        module = importlib.import_module(info.name)
        for obj in vars(module).values():
            if (
                isinstance(obj, type)
                and dataclasses.is_dataclass(obj)
                and obj.__module__ == module.__name__
                and any(_META_KEY in f.metadata for f in dataclasses.fields(obj))
            ):
                found[f"{obj.__module__}.{obj.__qualname__}"] = obj
    return [found[k] for k in sorted(found)]


CLASSES = _declared_classes()


def _good_values(domain: Domain) -> list:
    """Values a declared field of ``domain`` must accept on their own."""
    if domain.kind == "flag":
        return [True, False]
    if domain.kind == "choice":
        return list(domain.options)
    if domain.kind in ("part", "vector"):
        return []
    lows = [] if math.isinf(domain.low) or domain.low_open else [domain.low]
    highs = [] if math.isinf(domain.high) or domain.high_open else [domain.high]
    values = [int(v) if domain.integer else float(v) for v in lows + highs]
    return [v for v in values if not domain.integer or float(v).is_integer()]


def _is_garbage(value: object, domain: Domain) -> bool:
    """True if ``value`` can never be valid for ``domain``."""
    if value is None:
        return not domain.optional
    if domain.kind == "flag":
        return not isinstance(value, bool)
    if domain.kind == "choice":
        return value not in domain.options
    if domain.kind == "part":
        return domain.part_type is not None and not isinstance(value, domain.part_type)
    if domain.kind == "vector":
        return isinstance(value, (str, bytes, dict, bool, float, int)) or (
            isinstance(value, tuple) and any(isinstance(v, str) for v in value)
        )
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return True
    return not domain.contains(float(value))


@st.composite
def _overrides(draw, cls: type) -> dict:
    fields = [f for f in dataclasses.fields(cls) if _META_KEY in f.metadata and f.init]
    chosen = {}
    for f in draw(st.lists(st.sampled_from(fields), min_size=1, max_size=3, unique=True)):
        domain = f.metadata[_META_KEY]
        chosen[f.name] = draw(st.sampled_from([*_good_values(domain), *GARBAGE]))
    return chosen


def _defaults(cls: type) -> dict:
    """Required fields of ``cls`` (no default) filled from a valid instance, if it has one."""
    required = {
        f.name
        for f in dataclasses.fields(cls)
        if f.init and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
    }
    return {name: REQUIRED_EXAMPLES[cls.__name__][name] for name in required} if required else {}


def _required_examples() -> dict[str, dict]:
    from workbench.devices.bcl13.params.hand_kinematics import LEAP_DOFS
    from workbench.devices.ffa_hand.params.objects import FFA_OBJECTS
    from workbench.physics.objects import ObjectSpec

    ffa = FFA_OBJECTS[0]
    dof = LEAP_DOFS[0]
    return {
        "ObjectSpec": {"name": "ball", "shape": "sphere", "size": (0.05,), "mass": 0.1},
        "FFAObject": {f.name: getattr(ffa, f.name) for f in dataclasses.fields(ffa)},
        "HandDof": {f.name: getattr(dof, f.name) for f in dataclasses.fields(dof)},
        "GraspLiftConfig": {"obj": ObjectSpec("ball", "sphere", (0.05,), 0.1)},
        "SphereSpec": {"name": "big-heavy", "diameter": 0.09, "mass": 0.5},
    }


REQUIRED_EXAMPLES = _required_examples()
FUZZABLE = [
    c
    for c in CLASSES
    if not any(
        f.init and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        for f in dataclasses.fields(c)
    )
    or c.__name__ in REQUIRED_EXAMPLES
]


def test_every_declared_class_is_fuzzed() -> None:
    assert len(CLASSES) >= 40
    skipped = sorted(c.__name__ for c in CLASSES if c not in FUZZABLE)
    # record-like classes whose every field is required by construction (splits, trials)
    assert set(skipped) <= {
        "Split",
        "GridTrial",
        "JointMapping",
        "LeapRecording",
        "CycleOutcome",
        "TrialSpec",
        "Comparison",
        "Case",
        "PairWindows",
        "TripletWindows",
    }


@pytest.mark.parametrize("cls", FUZZABLE, ids=lambda c: c.__name__)
def test_fuzzed_fields_construct_or_raise_value_error(cls: type) -> None:
    @settings(
        max_examples=25,
        derandomize=True,
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow],
    )
    @given(_overrides(cls))
    def check(overrides: dict) -> None:
        kwargs = {**_defaults(cls), **overrides}
        try:
            cls(**kwargs)
        except ValueError:
            return
        domains = {
            f.name: f.metadata[_META_KEY]
            for f in dataclasses.fields(cls)
            if _META_KEY in f.metadata
        }
        bad = {k: v for k, v in overrides.items() if _is_garbage(v, domains[k])}
        assert not bad, f"{cls.__name__} accepted {bad}"

    check()
