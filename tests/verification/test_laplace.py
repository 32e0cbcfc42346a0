"""Laplace's law for a frictionless band: p = T/R on a circle, p = T κ on an ellipse.

A frictionless, pre-stretched closed band carries a uniform hoop tension ``T`` (Cauchy, per current
width) and, having free edges, the natural width of a uniaxial strip; membrane equilibrium normal to
the surface then gives the contact pressure ``p = T κ`` exactly, ``κ`` the curvature of the section.
The discrete band is a polygon; its chords are shorter than the arcs by ``Δθ²/24``, which lowers the
worn stretch and so the tension: the error is O(h²) (the fitted rate is checked).
"""

from __future__ import annotations

import numpy as np
from _fixtures import FABRIC, laplace_tension

import supportfem as sf

R = 0.15


def _circle(h: float) -> float:
    band = sf.Band(length=2 * np.pi * R / 1.2, width=0.10)
    res = sf.solve_wearing(band, FABRIC, sf.Cylinder(radius=R), friction=0.0, element_size=h, height=0.0)
    assert res.converged
    exact = laplace_tension(FABRIC, 1.2) / R
    return float(np.max(np.abs(res.pressure / exact - 1.0)))


def test_laplace_circle_within_0p2_percent_at_every_node() -> None:
    err = _circle(0.004)
    assert err < 2e-3


def test_laplace_circle_converges_at_second_order() -> None:
    hs = np.array([0.016, 0.008, 0.004])
    errs = np.array([_circle(h) for h in hs])
    rate = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert 1.7 < rate < 2.3, (errs, rate)


def test_laplace_ellipse_pressure_follows_curvature() -> None:
    a, b = 0.17, 0.13
    body = sf.EllipticCylinder(a=a, b=b)
    band = sf.Band(length=sf.bodies.ellipse_perimeter(a, b) / 1.2, width=0.10)
    res = sf.solve_wearing(band, FABRIC, body, friction=0.0, element_size=0.004)
    assert res.converged
    tension = laplace_tension(FABRIC, 1.2)
    kappa = body.curvature(res.body_points)
    ratio = res.pressure / (kappa * tension)
    assert np.max(np.abs(ratio - 1.0)) < 5e-3
    # p_max / p_min = κ_max / κ_min = (a/b)³
    assert abs(res.pressure.max() / res.pressure.min() / (a / b) ** 3 - 1.0) < 5e-3
