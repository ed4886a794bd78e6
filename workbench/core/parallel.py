"""The workbench's local process pools: the multiprocessing context, and workers that die with
the process that started them (a killed sweep leaves no worker computing for nobody)."""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_all_start_methods, get_context
from multiprocessing.context import BaseContext

__all__ = ["die_with_parent", "pool_context", "process_pool"]

_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>
#: [s] how often a worker without prctl checks that its parent is alive.
PARENT_POLL_PERIOD = 0.2


def pool_context() -> BaseContext:
    """fork where the platform has it, else spawn.

    fork does not re-import the caller's ``__main__``, so a user's plain script (without an
    ``if __name__ == "__main__"`` guard) can start a parallel sweep or multistart.
    """
    return get_context("fork" if "fork" in get_all_start_methods() else "spawn")


def die_with_parent(parent_pid: int) -> None:
    """Pool initializer: end this worker as soon as process ``parent_pid`` is gone.

    On Linux the kernel sends SIGKILL when the parent dies (``prctl(PR_SET_PDEATHSIG)``); a
    parent that died before the call is caught by the ``getppid`` check after it. Elsewhere a
    daemon thread polls the parent every ``PARENT_POLL_PERIOD`` s.
    """
    armed = False
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL("libc.so.6", use_errno=True)
            armed = libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
        except OSError:
            armed = False
    if os.getppid() != parent_pid:
        os._exit(1)
    if not armed:

        def watch() -> None:
            while os.getppid() == parent_pid:
                time.sleep(PARENT_POLL_PERIOD)
            os._exit(1)

        threading.Thread(target=watch, name="die-with-parent", daemon=True).start()


def process_pool(max_workers: int) -> ProcessPoolExecutor:
    """A local pool of ``max_workers`` processes that die with this process (SIGKILL included)."""
    return ProcessPoolExecutor(
        max_workers=max_workers,
        mp_context=pool_context(),
        initializer=die_with_parent,
        initargs=(os.getpid(),),
    )
