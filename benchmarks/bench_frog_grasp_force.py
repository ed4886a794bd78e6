"""FROG grasp-force bounds: the 10,000-seed multistart, the global method, a naive baseline.

The baseline is the same problem as one MathematicalProgram whose constraints and cost are Python
callbacks, solved seed by seed; it is timed on chunks of seeds and extrapolated to 10,000.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from workbench.core.bench import Case
from workbench.devices.frog.grasp_force import (
    contact_distances,
    frog_grasp_force_bounds,
    half_angle_sum,
    initial_guesses,
    theta_bounds,
)
from workbench.devices.frog.params.gripper import FrogParams

SEEDS = 10_000
BASELINE = "frog-multistart-python-callbacks"


class CallbackProgram:
    """004 eq. 6 with Python-callback constraints and cost (the naive formulation)."""

    def __init__(self, params: FrogParams, sense: int) -> None:
        from pydrake.all import ChooseBestSolver, MakeSolver, MathematicalProgram
        from pydrake.math import cos, sin

        n = params.finger_count
        c = half_angle_sum(n)
        low, high = theta_bounds(n)
        gain = params.force_gain * params.cable_tension
        prog = MathematicalProgram()
        theta = prog.NewContinuousVariables(n, "theta")
        distance = prog.NewContinuousVariables(n + 1, "l")
        prog.AddBoundingBoxConstraint(low, high, theta)
        prog.AddBoundingBoxConstraint(1e-6, 10.0**n, distance)

        def sine_rule(z: np.ndarray) -> np.ndarray:
            th, l_prev, l_next = z
            return np.array([l_next * sin(2 * c - th) - l_prev * sin(th)])

        for i in range(1, n + 1):
            prog.AddConstraint(
                sine_rule, [0.0], [0.0], np.array([theta[i - 1], distance[i - 1], distance[i]])
            )
        prog.AddLinearEqualityConstraint(distance[0] == 1.0)
        prog.AddLinearEqualityConstraint(distance[n] == 1.0)

        def total(th: np.ndarray) -> Any:
            return sense * gain * sum(cos(t) + cos(2 * c - t) for t in th)

        prog.AddCost(total, theta)
        self.prog, self.theta, self.distance = prog, theta, distance
        self.solver = MakeSolver(ChooseBestSolver(prog))

    def solve(self, theta0: np.ndarray) -> float:
        guess = np.zeros(self.prog.num_vars())
        guess[self.prog.FindDecisionVariableIndices(self.theta)] = theta0
        guess[self.prog.FindDecisionVariableIndices(self.distance)] = np.concatenate(
            (contact_distances(theta0), [1.0])
        )
        result = self.solver.Solve(self.prog, guess, None)
        return result.get_optimal_cost()


def _baseline_setup(chunk: int) -> Any:
    params = FrogParams()
    programs = (CallbackProgram(params, +1), CallbackProgram(params, -1))
    return programs, initial_guesses(params.finger_count, chunk, seed=0)


def _baseline_run(state: Any) -> None:
    programs, guesses = state
    for theta0 in guesses:
        for program in programs:
            program.solve(theta0)


def cases(quick: bool) -> list[Case]:
    """The cases; quick mode times fewer repeats and fewer baseline seeds."""
    chunk = 10 if quick else 40
    global_calls = 100
    return [
        Case(
            name="frog-multistart-10k-2workers",
            description=f"{SEEDS} seeds x (min + max), symbolic program, 2 processes",
            run=lambda _: frog_grasp_force_bounds(method="multistart", seeds=SEEDS, workers=2),
            repeats=1 if quick else 3,
            target=10.0,
            baseline=BASELINE,
            warmup=False,
        ),
        Case(
            name="frog-multistart-10k-1worker",
            description=f"{SEEDS} seeds x (min + max), symbolic program, 1 process",
            run=lambda _: frog_grasp_force_bounds(method="multistart", seeds=SEEDS, workers=1),
            repeats=1,
            baseline=BASELINE,
            warmup=False,
        ),
        Case(
            name="frog-global",
            description="certified closed-form bounds, one call",
            run=lambda _: [frog_grasp_force_bounds(method="global") for _ in range(global_calls)],
            repeats=5 if quick else 20,
            scale=1.0 / global_calls,
            target=0.010,
            baseline=BASELINE,
        ),
        Case(
            name=BASELINE,
            description=(
                f"Python-callback program, seed by seed: chunks of {chunk} seeds "
                f"extrapolated to {SEEDS}"
            ),
            run=_baseline_run,
            setup=lambda: _baseline_setup(chunk),
            repeats=3 if quick else 5,
            scale=SEEDS / chunk,
            warmup=False,
        ),
    ]
