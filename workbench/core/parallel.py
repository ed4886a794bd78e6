"""The multiprocessing context of the workbench's local process pools."""

from __future__ import annotations

from multiprocessing import get_all_start_methods, get_context
from multiprocessing.context import BaseContext


def pool_context() -> BaseContext:
    """fork where the platform has it, else spawn.

    fork does not re-import the caller's ``__main__``, so a user's plain script (without an
    ``if __name__ == "__main__"`` guard) can start a parallel sweep or multistart.
    """
    return get_context("fork" if "fork" in get_all_start_methods() else "spawn")
