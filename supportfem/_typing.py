"""The array aliases of the package's annotations (shapes and units are stated in each docstring)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["BoolArray", "FloatArray", "IntArray"]

FloatArray = NDArray[np.float64]
"""An array of float64 values."""
IntArray = NDArray[np.int64]
"""An array of int64 values (indices, counts)."""
BoolArray = NDArray[np.bool_]
"""An array of booleans (masks)."""
