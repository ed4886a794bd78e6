"""Errors raised by the optimisation modules."""

from __future__ import annotations


class SolverFailure(RuntimeError):
    """A MathematicalProgram did not solve; carries the solver's SolutionResult.

    Attributes:
        solution_result: ``result.get_solution_result()`` of the failed solve (or its text).
    """

    def __init__(self, message: str, *, solution_result: object) -> None:
        super().__init__(f"{message} (solution result: {solution_result}).")
        self.solution_result = solution_result
