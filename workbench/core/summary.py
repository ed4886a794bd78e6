"""Paper-vs-workbench comparisons: each measured value beside the paper's, with a verdict.

The paper value is a reference target stated by the caller, never computed here. A comparison is
one of:

* ``approx``: the paper gives a value; agrees when ``|measured - paper| <= tolerance``;
* ``range``: the paper gives an interval ``(low, high)``; agrees when the measured value lies in
  it, widened by ``tolerance`` on both sides;
* ``at_least`` / ``at_most``: the paper gives a bound ("> 250 N"); agrees when the measured value
  is beyond ``paper - tolerance`` / within ``paper + tolerance``;
* ``reference``: shown side by side, no claim (verdict "shown").

``role`` says how the value relates to the model: "reproduced" (predicted by the model),
"calibrated" (a parameter was fitted to it, so agreement is not evidence) or "held_out"
(predicted with parameters fitted on other data).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Literal

from workbench.core.quantity import choice, quantity, relation, validate

Kind = Literal["approx", "range", "at_least", "at_most", "reference"]
Role = Literal["reproduced", "calibrated", "held_out"]
Verdict = Literal["agrees", "disagrees", "shown"]

KINDS: tuple[str, ...] = ("approx", "range", "at_least", "at_most", "reference")
ROLES: tuple[str, ...] = ("reproduced", "calibrated", "held_out")


@dataclass(frozen=True)
class Comparison:
    """One measured quantity beside the paper's value.

    Attributes:
        quantity: what is compared, e.g. "minimum total grasp force".
        measured: the workbench's value, in ``unit``.
        paper: the paper's value (a float, or (low, high) for ``kind="range"``), in ``unit``.
        unit: unit of both values ("" for dimensionless).
        source: citation of the paper value, e.g. "004 §II-E".
        tolerance: allowed deviation in ``unit`` (ignored for ``reference``).
        kind: how the verdict is formed (module docstring).
        role: "reproduced", "calibrated" or "held_out".
        note: free text shown in the report (e.g. why the model disagrees).
    """

    quantity: str
    measured: float
    paper: float | tuple[float, float]
    unit: str
    source: str
    tolerance: float = quantity(0.0, unit="(the comparison's unit)", low=0.0, source="the paper")
    kind: Kind = choice("approx", KINDS, source="module docstring")
    role: Role = choice("reproduced", ROLES, source="DESIGN.md, Comparisons")
    note: str = ""

    @relation
    def _paper_fits_kind(self) -> str | None:
        is_pair = isinstance(self.paper, (tuple, list))
        if self.kind == "range":
            if not (is_pair and len(self.paper) == 2):
                return f"{self.quantity}: a 'range' comparison needs paper=(low, high)."
            if float(self.paper[0]) > float(self.paper[1]):
                return f"{self.quantity}: paper range {tuple(self.paper)} has low > high."
        elif is_pair:
            return f"{self.quantity}: paper must be a single value for kind={self.kind!r}."
        return None

    @relation
    def _measured_is_a_number(self) -> str | None:
        if isinstance(self.measured, (int, float)) and not isinstance(self.measured, bool):
            return None
        return f"{self.quantity}: measured = {self.measured!r} is not a number."

    def __post_init__(self) -> None:
        validate(self)
        # stored as plain floats (NaN allowed: a value the model could not produce)
        if self.kind == "range":
            object.__setattr__(self, "paper", (float(self.paper[0]), float(self.paper[1])))
        object.__setattr__(self, "measured", float(self.measured))

    @property
    def verdict(self) -> Verdict:
        """ "agrees", "disagrees" or "shown" (a NaN measurement never agrees)."""
        m, tol = self.measured, self.tolerance
        if self.kind == "reference":
            return "shown"
        if math.isnan(m):
            return "disagrees"
        if self.kind == "approx":
            ok = abs(m - float(self.paper)) <= tol  # type: ignore[arg-type]
        elif self.kind == "range":
            low, high = self.paper  # type: ignore[misc]
            ok = low - tol <= m <= high + tol
        elif self.kind == "at_least":
            ok = m >= float(self.paper) - tol  # type: ignore[arg-type]
        else:
            ok = m <= float(self.paper) + tol  # type: ignore[arg-type]
        return "agrees" if ok else "disagrees"

    @property
    def deviation(self) -> float:
        """measured minus the paper value (nearest range end; 0 inside a range or bound)."""
        m = self.measured
        if self.kind == "range":
            low, high = self.paper  # type: ignore[misc]
            return m - low if m < low else (m - high if m > high else 0.0)
        p = float(self.paper)  # type: ignore[arg-type]
        if self.kind == "at_least":
            return min(0.0, m - p)
        if self.kind == "at_most":
            return max(0.0, m - p)
        return m - p

    def paper_text(self) -> str:
        """The paper value as the report prints it, e.g. "70", "21-25", ">= 250"."""
        if self.kind == "range":
            low, high = self.paper  # type: ignore[misc]
            return f"{low:g}-{high:g}"
        prefix = {"at_least": ">= ", "at_most": "<= "}.get(self.kind, "")
        return f"{prefix}{float(self.paper):g}"  # type: ignore[arg-type]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready record including the verdict and deviation."""
        record = asdict(self)
        record["paper"] = list(self.paper) if self.kind == "range" else self.paper
        record["paper_text"] = self.paper_text()
        record["verdict"] = self.verdict
        record["deviation"] = None if math.isnan(self.measured) else self.deviation
        if math.isnan(self.measured):
            record["measured"] = None
        return record
