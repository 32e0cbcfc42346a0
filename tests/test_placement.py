"""The start of a wrap: the convex hull of a section, measured from the back.

:func:`~supportfem.solver.placement.section_hull` starts every section where the ray from the
hull's centre in −y crosses the hull, so that the sections of one band are parameterised alike and
the placement interpolates between matching points.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from supportfem.solver.placement import section_hull


class _Polygon:
    """A body stand-in whose every section is the same polygon (only ``cross_section`` is used)."""

    def __init__(self, points: np.ndarray) -> None:
        self.points = points

    def cross_section(self, height: float, n_points: int) -> np.ndarray:
        return self.points


def _heptagon(sign: float) -> np.ndarray:
    """A convex heptagon, mirror-symmetric about x = 0 in exact arithmetic, with a vertex on the
    symmetry line at the back (0, −1); ``sign`` = −1 mirrors it."""
    pts = np.array([[0.0, -1.0], [0.5, -0.8], [1.0, 0.0], [0.001, 1.0], [-0.001, 1.0], [-1.0, 0.0], [-0.5, -0.8]])
    return pts * np.array([sign, 1.0])


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_the_hull_starts_at_the_back_vertex_when_the_centre_is_off_by_round_off(sign: float) -> None:
    pts = _heptagon(sign)
    cx = float(pts[ConvexHull(pts).vertices].mean(axis=0)[0])
    # the centre's x is round-off (|cx| ~ 1.6e-17, below half an ulp of 0.5): for the one sign the
    # parameters of the two edges meeting at the back vertex round to 1.0 and to a negative number,
    # neither inside [0, 1)
    assert 0.0 < abs(cx) < 2.0**-55
    curve = section_hull(_Polygon(pts), 0.0, n_points=64)
    assert np.allclose(curve[0], [0.0, -1.0], atol=1e-12)
    assert np.allclose(curve[-1], curve[0])
    assert curve[1, 0] > 0.0  # counter-clockwise from the back: toward +x
    # equal arclength from the back: the perimeter's half-way point is the top edge's middle
    assert np.allclose(curve[32], [0.0, 1.0], atol=1e-12)
