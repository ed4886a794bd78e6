"""FROG holding-force rig: one pull trial (004 §III-A) and one fragile-object lift (§III-C).

The reported time is the wall time of one trial; its simulated duration is printed in the
description, so the real-time factor is simulated / reported time.
"""

from __future__ import annotations

from typing import Any

from workbench.core.bench import Case

SPEED = 10e-3  # [m/s] the analysis' pull speed (quasi-static, see frog-holding-force)


def _pull(_: Any) -> None:
    from workbench.devices.frog.rigs.pull_tester import object_by_name, pull_test

    pull_test(object_by_name("cylinder_70mm"), "hard", speed=SPEED, seed=0)


def _pull_slow(_: Any) -> None:
    from workbench.devices.frog.rigs.pull_tester import object_by_name, pull_test

    pull_test(object_by_name("cylinder_70mm"), "hard", speed=1e-3, seed=0)


def _lift(_: Any) -> None:
    from workbench.devices.frog.rigs.pull_tester import lift_test, object_by_name

    lift_test(object_by_name("paper_flower"), "hard", seed=0)


def cases(quick: bool) -> list[Case]:
    """Pull trial at 10 mm/s (6 s grasp + ~7.6 s pull), at 1 mm/s (full only), one lift."""
    repeats = 1 if quick else 3
    out = [
        Case(
            name="frog-pull-70mm-cylinder-10mm-s",
            description="hard pull of the 70 mm cylinder at 10 mm/s: ~13.6 s simulated",
            run=_pull,
            repeats=repeats,
            target=13.6,
            warmup=False,
        ),
        Case(
            name="frog-lift-paper-flower",
            description="hard grasp + release of the paper flower: 8 s simulated",
            run=_lift,
            repeats=repeats,
            target=8.0,
            warmup=False,
        ),
    ]
    if not quick:
        out.append(
            Case(
                name="frog-pull-70mm-cylinder-1mm-s",
                description="the paper's 1 mm/s pull of the 70 mm cylinder: ~82 s simulated",
                run=_pull_slow,
                repeats=1,
                target=82.0,
                warmup=False,
            )
        )
    return out
