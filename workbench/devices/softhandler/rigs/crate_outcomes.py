"""Bookkeeping of a crate-emptying run of 001 §V from per-cycle outcomes.

A cycle is one perceive -> choose -> reach -> grasp -> lift -> transfer -> release attempt. Its
outcome is classified with the failure modes of 001 §VI:

* ``miss``: nothing lifted out of the pick crate ("the end-effector is placed where there are no
  objects", a vision error, 001 §VI);
* ``double``: more than one object lifted ("the gripper closes around more than one object",
  001 §VI), whatever was delivered;
* ``slip``: one object lifted but dropped before the place crate (001 §VI);
* ``success``: exactly one object lifted and delivered into the place crate.

The success rate is successful cycles / cycles and cycles per item is cycles / items moved, as
001 §V.3 reports them. If every success moves one item and every failed cycle none, then
items = successes and cycles per item = 1 / success rate exactly. The paper's numbers obey this
to their printed precision: 1/0.83 = 1.20, 1/0.78 = 1.28, 1/0.69 = 1.45, 1/0.87 = 1.15,
1/1.00 = 1.0 against the printed 1.2, 1.3, 1.4, 1.1, 1.0 (checked in
:func:`reference_is_consistent`). With whole cycles they fit 10 apples in 12 cycles (Exp. 1),
7 in 9 (Exp. 2), 30 in 43 (Exp. 3, 0.698), 7 in 8 (Exp. 4, 0.875) and 6 in 6 (Exp. 5).
A double grasp that delivers two apples breaks the identity (items > successes).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from workbench.core.quantity import part, quantity, relation, validate, vector
from workbench.devices.softhandler.rigs.crate_perception import Cluster

SUCCESS = "success"
MISS = "miss"
SLIP = "slip"
DOUBLE = "double"
OUTCOME_CLASSES: tuple[str, ...] = (SUCCESS, MISS, SLIP, DOUBLE)


@dataclass(frozen=True)
class PaperCrateResult:
    """One crate-emptying experiment as 001 §V.3 and §VI report it.

    Attributes:
        experiment: experiment number, 001 §V.2.
        items: objects in the pick crate.
        success_rate: grasping success rate (fraction), 001 §V.3.
        cycles_per_item: cycles per moved item, 001 §V.3.
        duration: [s] approximate time to empty the crate, 001 §V.3.
        success_rate_without_misses: success rate ignoring vision (miss) errors, 001 §VI.
    """

    experiment: int
    items: int
    success_rate: float
    cycles_per_item: float
    duration: float
    success_rate_without_misses: float


#: 001 §V.3 / §VI, Experiment 1: 10 apples, free to move; 83 %, 1.2 cycles per apple, ~120 s.
PAPER_EXPERIMENT_1 = PaperCrateResult(1, 10, 0.83, 1.2, 120.0, 1.00)
#: 001 §V.3 / §VI, Experiment 2: 7 apples in a fruit support; 78 %, 1.3, ~150 s.
PAPER_EXPERIMENT_2 = PaperCrateResult(2, 7, 0.78, 1.3, 150.0, 1.00)
#: 001 §V.3 / §VI, Experiment 3: 30 toy fruits, cluttered; ~69 %, 1.4, ~150 s.
PAPER_EXPERIMENT_3 = PaperCrateResult(3, 30, 0.69, 1.4, 150.0, 0.81)
#: 001 §V.3 / §VI, Experiment 4: 7 rubber gear covers, free to move; 87 %, 1.1, ~80 s.
PAPER_EXPERIMENT_4 = PaperCrateResult(4, 7, 0.87, 1.1, 80.0, 1.00)
#: 001 §V.3 / §VI, Experiment 5: 6 gear covers stacked in 3 columns; 100 %, 1.0, ~110 s.
PAPER_EXPERIMENT_5 = PaperCrateResult(5, 6, 1.00, 1.0, 110.0, 1.00)
PAPER_EXPERIMENTS: tuple[PaperCrateResult, ...] = (
    PAPER_EXPERIMENT_1,
    PAPER_EXPERIMENT_2,
    PAPER_EXPERIMENT_3,
    PAPER_EXPERIMENT_4,
    PAPER_EXPERIMENT_5,
)
#: 001 §VI: "the employed vision system presents an average failing rate equal to 15%".
PAPER_VISION_FAILURE_RATE = 0.15
#: 001 §VI: "the average picking time of the SoftHandler, which amounts to ~10s" [s].
PAPER_PICKING_TIME = 10.0


def paper_standard_errors(result: PaperCrateResult, cycles: int) -> tuple[float, float]:
    """(standard error of the success rate, of the cycles per item) of the paper's estimate
    over ``cycles`` cycles: binomial sqrt(p (1 - p) / n), and the delta method on 1 / p,
    se / p^2."""
    p = result.success_rate
    se = math.sqrt(p * (1 - p) / cycles)
    return se, se / p**2


def reference_is_consistent(result: PaperCrateResult, digits: int = 1) -> bool:
    """Whether 1 / success rate rounds to the printed cycles per item (001 §V.3)."""
    return round(1.0 / result.success_rate, digits) == round(result.cycles_per_item, digits)


@dataclass(frozen=True)
class CycleOutcome:
    """What one pick-and-place cycle did.

    Attributes:
        target: the cluster the vision system sent (001 §V.1).
        lifted_ids: ids of the objects lifted out of the pick crate.
        delivered_ids: ids released into the place crate (a subset of ``lifted_ids``).
        dropped_ids: ids dropped on the way (a subset of ``lifted_ids``); every lifted object is
            either delivered or dropped.
        duration: [s] cycle time (>= 0).
    """

    target: Cluster = part(Cluster, source="the vision system's chosen cluster, 001 §V.1")
    lifted_ids: tuple[int, ...] = vector(
        (), unit="", min_length=0, integer=True, source="the simulated apple centres, 001 §VI"
    )
    delivered_ids: tuple[int, ...] = vector(
        (), unit="", min_length=0, integer=True, source="the simulated apple centres, 001 §VI"
    )
    dropped_ids: tuple[int, ...] = vector(
        (), unit="", min_length=0, integer=True, source="the simulated apple centres, 001 §VI"
    )
    duration: float = quantity(0.0, unit="s", low=0.0, source="the cycle's plan")

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _ids_unique(self) -> str | None:
        for name in ("lifted_ids", "delivered_ids", "dropped_ids"):
            ids = tuple(getattr(self, name))
            if len(set(ids)) != len(ids):
                return f"{name} = {ids!r} repeats an object id."
        return None

    @relation
    def _delivered_or_dropped(self) -> str | None:
        lifted, delivered, dropped = (
            set(self.lifted_ids),
            set(self.delivered_ids),
            set(self.dropped_ids),
        )
        if delivered & dropped:
            return (
                f"objects {sorted(delivered & dropped)} are both delivered and dropped "
                "(delivered_ids, dropped_ids); each lifted object is either delivered or dropped."
            )
        if delivered | dropped != lifted:
            return (
                f"delivered {sorted(delivered)} + dropped {sorted(dropped)} must equal lifted "
                f"{sorted(lifted)} (an object leaves the pick crate only by being lifted, and a "
                "lifted object is either delivered or dropped)."
            )
        return None

    @property
    def classification(self) -> str:
        """One of ``miss``, ``double``, ``slip``, ``success`` (001 §VI; module docstring)."""
        if not self.lifted_ids:
            return MISS
        if len(self.lifted_ids) > 1:
            return DOUBLE
        if self.dropped_ids:
            return SLIP
        return SUCCESS


@dataclass(frozen=True)
class CrateRunSummary:
    """Totals of a crate-emptying run, in the metrics of 001 §V.3.

    Attributes:
        cycles: number of cycles.
        items_moved: objects delivered into the place crate.
        successes, misses, slips, doubles: cycles per class (001 §VI); they sum to ``cycles``.
        successful_cycles: cycles counted as successful (``successes``, plus fully delivered
            double grasps if ``double_is_success``).
        success_rate: successful_cycles / cycles (001 §V.3); nan without cycles.
        cycles_per_item: cycles / items moved (001 §V.3); inf if nothing was moved.
        total_time: [s] sum of the cycle durations.
        items_dropped: objects dropped on the way.
    """

    cycles: int
    items_moved: int
    successes: int
    misses: int
    slips: int
    doubles: int
    successful_cycles: int
    success_rate: float
    cycles_per_item: float
    total_time: float
    items_dropped: int


def summarize(
    outcomes: Sequence[CycleOutcome], *, double_is_success: bool = False
) -> CrateRunSummary:
    """Summarise per-cycle outcomes (001 §V.3 metrics).

    Args:
        outcomes: the run's cycles, in order.
        double_is_success: count a double grasp that delivers everything it lifted as a
            successful cycle (001 §VI: a double grasp "could be considered a failure or not
            depending on the task"); it is still counted in ``doubles``.
    """
    counts = dict.fromkeys(OUTCOME_CLASSES, 0)
    successful = 0
    for o in outcomes:
        cls = o.classification
        counts[cls] += 1
        if cls == SUCCESS or (
            double_is_success and cls == DOUBLE and not o.dropped_ids and o.delivered_ids
        ):
            successful += 1
    cycles = len(outcomes)
    moved = sum(len(o.delivered_ids) for o in outcomes)
    return CrateRunSummary(
        cycles=cycles,
        items_moved=moved,
        successes=counts[SUCCESS],
        misses=counts[MISS],
        slips=counts[SLIP],
        doubles=counts[DOUBLE],
        successful_cycles=successful,
        success_rate=successful / cycles if cycles else math.nan,
        cycles_per_item=cycles / moved if moved else math.inf,
        total_time=float(sum(o.duration for o in outcomes)),
        items_dropped=sum(len(o.dropped_ids) for o in outcomes),
    )
