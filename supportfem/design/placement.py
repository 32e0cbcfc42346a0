"""Where the belt sits on the body: the front landmark, the clearance above it, the dip towards the back."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validation import check_real, fail
from .pattern import BeltPattern

__all__ = ["Placement"]


def _landmark_z(landmarks: Any, name: str) -> float:
    """Height [m] of landmark ``name`` from a float, a mapping name → point, or a body with ``landmarks``."""
    if isinstance(landmarks, (int, float, np.integer, np.floating)) and not isinstance(landmarks, bool):
        return check_real(landmarks, "landmarks")
    source = getattr(landmarks, "landmarks", landmarks)
    if callable(source):
        source = source()
    if not isinstance(source, Mapping):
        raise fail("landmarks", "a height [m], a mapping name -> (3,) point or an object with .landmarks",
                   type(landmarks).__name__)
    if name not in source:
        raise fail("landmarks", f"a landmark named {name!r}", sorted(source))
    point = np.asarray(getattr(source[name], "position", source[name]), dtype=float).ravel()
    if point.shape not in ((3,), (1,)) or not np.all(np.isfinite(point)):
        raise fail("landmarks", f"a finite (3,) point for {name!r}", point)
    return float(point[-1])


@dataclass(frozen=True)
class Placement:
    """Where the belt sits on the body, set by a landmark at the front.

    The lower edge at the front centre is ``clearance`` [m] above the ``landmark`` (by default the
    pubic symphysis), so the front-centre mid-height — the pattern's ``v = 0`` line — sits at
    ``z_mid = z_landmark + clearance + front_width/2``. The solver starts each pattern node at
    ``z = z_mid + v``.

    Parameters
    ----------
    clearance
        Height of the front lower edge above the landmark [m] (default 0.02: the band sits just
        above the symphysis, under the bump).
    landmark
        Landmark name looked up in the body's landmarks.
    """

    clearance: float = 0.02
    landmark: str = "pubic_symphysis"

    def __post_init__(self) -> None:
        object.__setattr__(self, "clearance", check_real(self.clearance, "clearance"))
        if not isinstance(self.landmark, str) or not self.landmark:
            raise fail("landmark", "a non-empty landmark name", self.landmark)

    def belt_height(self, landmarks: Any, pattern: BeltPattern) -> float:
        """Height ``z_mid`` [m] of the pattern's ``v = 0`` line.

        Parameters
        ----------
        landmarks
            The landmark height itself [m], a mapping ``name -> (3,) point`` [m] (z last), or an
            object (a body) with a ``landmarks`` mapping.
        pattern
            The worn pattern (its front lower edge ``lower(L/2)`` sets the offset).
        """
        if not isinstance(pattern, BeltPattern):
            raise fail("pattern", "a BeltPattern", type(pattern).__name__)
        z = _landmark_z(landmarks, self.landmark)
        front_lower = float(pattern.lower_edge(0.5 * pattern.loop_length))
        return z + self.clearance - front_lower
