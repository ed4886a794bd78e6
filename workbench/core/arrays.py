"""Small array helpers shared by the result dataclasses."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def readonly(values: ArrayLike, dtype: type = float) -> np.ndarray:
    """A read-only copy of ``values`` (float by default), for frozen result dataclasses."""
    array = np.array(values, dtype=dtype)
    array.setflags(write=False)
    return array
