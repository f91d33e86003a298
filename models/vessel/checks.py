"""Argument checks shared by the vessel modules: errors name the culprit."""

from __future__ import annotations

import numpy as np


def positive(**values) -> None:
    """Raise ValueError naming the first argument that is not a finite number > 0."""
    for name, value in values.items():
        if not (np.isscalar(value) and np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a finite number > 0, got {value!r}")


def finite(name: str, value) -> np.ndarray:
    """Return ``value`` as a float array; raise ValueError naming it if it holds NaN/inf."""
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or infinite values: {value!r}")
    return arr
