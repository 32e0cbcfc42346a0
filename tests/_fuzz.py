"""Shared helpers of the property-based tests (tests/test_fuzz_*.py)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np
from hypothesis import settings
from hypothesis import strategies as st

import supportfem as sf

T = TypeVar("T")

#: examples of the loaded profile per "unit" of a test (a test asks for a fraction of them)
BASE = settings.default.max_examples


def examples(fraction: float) -> settings:
    """Settings with ``fraction`` of the profile's ``max_examples`` (at least 5)."""
    return settings(max_examples=max(5, round(BASE * fraction)))


def outcome(fn: Callable[[], T]) -> T | None:
    """``fn()`` or ``None`` if it raised a library error; anything else propagates (and fails).

    A ``SystemExit``/``KeyboardInterrupt`` is not an ``Exception`` and propagates too.
    """
    try:
        return fn()
    except sf.SupportFemError as exc:
        assert str(exc), f"{type(exc).__name__} without a message"
        return None


def assert_finite(*arrays: Any) -> None:
    """Every array (or float) is finite: no silent NaN in a result."""
    for a in arrays:
        arr = np.asarray(a, dtype=float)
        assert np.all(np.isfinite(arr)), f"non-finite value in a result: {arr.ravel()[~np.isfinite(arr.ravel())][:3]}"


#: any real, including the awkward ones
reals = st.floats(allow_nan=True, allow_infinity=True, width=64)
#: plausible-to-absurd sizes [m]
sizes = st.one_of(st.floats(min_value=-1.0, max_value=3.0), st.sampled_from([0.0, -0.0, 1e-300, 1e300]), reals)
#: "anything" for an argument: numbers, None, strings, booleans, lists
anything = st.one_of(reals, st.integers(-10, 10), st.none(), st.text(max_size=5), st.booleans(),
                     st.lists(reals, max_size=3))
