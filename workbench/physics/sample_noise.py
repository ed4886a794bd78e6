"""Seeded standard-normal draws per sample index, for sampled sensors.

Sample k's draws are row k mod ``block`` of the block drawn by the generator seeded with
(seed, k // block): a pure function of the seed and k, whatever the context history (a
simulator restarted, a context cloned). One generator per block: creating one per sample
costs more than the rest of a sensor's update.
"""

from __future__ import annotations

import numpy as np

__all__ = ["DEFAULT_BLOCK", "SampleNoise"]

#: Samples per block of draws.
DEFAULT_BLOCK = 1024


class SampleNoise:
    """``noise(k)`` -> (width,) standard-normal draws of sample k (read-only).

    Args:
        seed: integer >= 0. width: draws per sample >= 1. block: samples per block >= 1.
    """

    def __init__(self, seed: int, width: int, block: int = DEFAULT_BLOCK) -> None:
        if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
            raise ValueError(f"seed = {seed!r} must be an integer >= 0.")
        if width < 1 or block < 1:
            raise ValueError(f"width = {width!r} and block = {block!r} must be >= 1.")
        self._seed, self._width, self._block = int(seed), int(width), int(block)
        self._cached: tuple[int, np.ndarray] | None = None

    def __call__(self, k: int) -> np.ndarray:
        block, row = divmod(int(k), self._block)
        if self._cached is None or self._cached[0] != block:
            draws = np.random.default_rng((self._seed, block)).standard_normal(
                (self._block, self._width)
            )
            draws.setflags(write=False)
            self._cached = (block, draws)
        return self._cached[1][row]
