"""FROG closing: 5 s of simulated hard grasp (target real-time factor >= 1 on 2 cores).

The diagram is built once in the untimed setup; each repeat simulates a fresh context.
"""

from __future__ import annotations

from typing import Any

from workbench.core.bench import Case

DURATION = 5.0  # [s] simulated: one 5 s closing at 2 pi rad/s (004 §II-B)


def _setup(with_object: bool) -> Any:
    from workbench.devices.frog.diagram import FrogConfig, FrogFixture, build_frog_diagram
    from workbench.devices.frog.rigs.closing import DEFAULT_OBJECT

    fixture = FrogFixture(DEFAULT_OBJECT) if with_object else None
    return build_frog_diagram(FrogConfig(), fixture)


def _run(frog: Any) -> None:
    from pydrake.systems.analysis import Simulator

    simulator = Simulator(frog.diagram)
    simulator.Initialize()
    simulator.AdvanceTo(DURATION)


def cases(quick: bool) -> list[Case]:
    """5 s hard grasp of a 70 mm sphere and 5 s no-contact closing (real time = 5 s)."""
    repeats = 1 if quick else 3
    return [
        Case(
            name="frog-hard-grasp-5s",
            description="5 s hard grasp of a 70 mm sphere, 1 ms SAP steps (target: real time)",
            run=_run,
            setup=lambda: _setup(True),
            repeats=repeats,
            target=DURATION,
            warmup=False,
        ),
        Case(
            name="frog-no-contact-closing-5s",
            description="5 s no-contact closing (the f_nc(p) measurement), 1 ms SAP steps",
            run=_run,
            setup=lambda: _setup(False),
            repeats=repeats,
            target=DURATION,
            warmup=False,
        ),
    ]
