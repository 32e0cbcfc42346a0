"""Static friction really holds: the capstan law and stick/slip of a band on a cone.

* Capstan (Euler–Eytelwein): a strap over a half cylinder holds end forces with
  ``T1/T0 ≤ e^{μπ}`` and slides beyond. The strap is first hung frictionless with equal forces
  ``T0``, then friction is switched on and ``T1`` raised (the loading path of a capstan experiment).
  A stiff strap (modulus 1e5 N/m) keeps the elastic stretch of the ends well below the 2 mm drift bound.
* Cone: a pre-stretched closed band on a cone of half-angle β is pushed towards the narrow end with a
  tangential/normal force ratio ``tan β``; once put on (held donning) it stays put when ``tan β < μ``
  (drift since donning < 2 mm) and slides when ``tan β > μ``.

These solves are long (hundreds of Newton iterations through stick–slip), so they run under the
``slow`` marker: ``pytest -m slow``.
"""

from __future__ import annotations

import numpy as np
import pytest
from _fixtures import FABRIC

import supportfem as sf

R, TAIL, WIDTH = 0.1, 0.03, 0.03
STIFF = sf.Fabric.isotropic(sf.TensileCurve([0.0, 0.5, 1.0], [0.0, 5e4, 1e5]), poisson=0.0)
DOWN = (0.0, -1.0, 0.0)


def _strap() -> tuple[sf.PatternMesh, np.ndarray]:
    pm = sf.Band(length=np.pi * R + 2 * TAIL, width=WIDTH, closed=False).mesh(0.005)
    uv = pm.points
    s = uv[:, 0] - TAIL
    th = np.pi - s / R
    x = np.c_[R * np.cos(th), R * np.sin(th), uv[:, 1]]
    left, right = s < 0, s > np.pi * R
    x[left] = np.c_[np.full(left.sum(), -R), s[left], uv[left, 1]]
    x[right] = np.c_[np.full(right.sum(), R), -(s[right] - np.pi * R), uv[right, 1]]
    return pm, x


@pytest.mark.slow
@pytest.mark.parametrize("mu", [0.3, 0.5])
@pytest.mark.parametrize("ratio", [0.95, 1.05])
def test_capstan(mu: float, ratio: float) -> None:
    pm, x = _strap()
    t0 = 2.0
    hung = sf.solve_wearing(pm, STIFF, sf.Cylinder(radius=R), friction=0.0, start=x,
                            ends=(sf.EndLoad(t0, DOWN), sf.EndLoad(t0, DOWN)))
    assert hung.converged
    t1 = ratio * np.exp(mu * np.pi) * t0
    res = sf.solve_wearing(pm, STIFF, sf.Cylinder(radius=R), friction=mu, start=hung,
                           ends=(sf.EndLoad(t0, DOWN), sf.EndLoad(t1, DOWN)), load_steps=4, max_drift=0.01)
    end = pm.node_sets["end"]
    drift = float(np.linalg.norm((res.positions[end] - hung.positions[end]).mean(axis=0)))
    if ratio < 1.0:
        assert res.status == "converged"
        assert drift < 2e-3
    else:
        assert res.status == "sliding"


@pytest.mark.slow
@pytest.mark.parametrize(("tan_beta", "mu"), [(0.3, 0.4), (0.5, 0.4)])
def test_band_on_cone_sticks_or_slides(tan_beta: float, mu: float) -> None:
    height, r_mid = 0.4, 0.15
    body = sf.Cone(radius_bottom=r_mid + tan_beta * height / 2, radius_top=r_mid - tan_beta * height / 2,
                   height=height)
    band = sf.Band(length=2 * np.pi * r_mid / 1.2, width=0.05)
    res = sf.solve_wearing(band, FABRIC, body, friction=mu, element_size=0.005, height=height / 2, max_drift=1.0)
    if tan_beta < mu:
        assert res.status == "converged"
        # axial drift since the band was put on (donned: settled while held at its height, then let
        # go); the frictionless settle itself moves the band, so the drift is measured from there
        drift = float(np.mean(res.positions[:, 2] - res.donned_positions[:, 2]))
        assert abs(drift) < 2e-3
    else:
        assert res.status == "sliding"
