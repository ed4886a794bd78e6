"""Small array helpers shared by the result dataclasses."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def readonly(values: ArrayLike) -> np.ndarray:
    """A read-only float copy of ``values``, for frozen result dataclasses."""
    array = np.array(values, dtype=float)
    array.setflags(write=False)
    return array
