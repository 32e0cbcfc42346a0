"""Force-transfer trajectories: exact cases (hoops on a cylinder, an oblique stretch of a flat sheet)."""

from __future__ import annotations

import numpy as np
import pytest

import supportfem as sf
from supportfem.trajectories import (
    major_tension_directions,
    tension_trajectories,
    unwrapped_triangles,
    zone_boundary_segments,
)

FABRIC = sf.FABRICS["power_net"]
R = 0.15


@pytest.fixture(scope="module")
def hoop() -> sf.WearingResult:
    """A uniform closed band, 10 % shorter than the girth, worn on a cylinder: a pure hoop state."""
    res = sf.solve_wearing(sf.Band(length=2 * np.pi * R / 1.1, width=0.08), FABRIC, sf.Cylinder(radius=R),
                           element_size=0.02)
    assert res.converged
    return res


def test_hoop_band_trajectories_are_the_hoops(hoop: sf.WearingResult) -> None:
    h = 0.02
    lines = tension_trajectories(hoop, FABRIC, n_lines=3)
    assert len(lines) == 3
    loop = float(unwrapped_triangles(hoop.pattern_coords, hoop.triangles)[1])
    t_major = hoop.element_tension[:, 0]
    # the state is uniform: the tension along every line is the element tension
    assert np.ptp(t_major) < 1e-9 * t_major.mean()
    for line in lines:
        assert line.closed
        # round the whole loop in u at constant v: a hoop
        assert float(line.uv[-1, 0] - line.uv[0, 0]) == pytest.approx(loop, abs=1.01 * h / 2)
        assert np.ptp(line.uv[:, 1]) < 1e-12
        # on the body: a horizontal circle on the cylinder, within the chord sag of the P1 facets
        # (R (1 − cos(θ/2)), θ the angle a worn element spans) plus the contact's own penetration
        assert np.ptp(line.xyz[:, 2]) < 1e-12
        theta = 1.1 * h / R
        sag = R * (1.0 - np.cos(theta / 2)) + float(np.max(np.abs(hoop.gap)))
        radius = np.linalg.norm(line.xyz[:, :2], axis=1)
        assert np.all(np.abs(radius - R) <= sag + 1e-12)
        np.testing.assert_allclose(line.tension, t_major.mean(), rtol=1e-9)


def test_hoop_directions_are_along_u(hoop: sf.WearingResult) -> None:
    a, fa = major_tension_directions(hoop, FABRIC)
    assert np.max(np.abs(a[:, 1])) < 1e-9
    assert np.max(np.abs(fa[:, 2])) < 1e-9


def _sheet(f0: np.ndarray) -> sf.WearingResult:
    """A flat open strip deformed by the constant gradient ``f0`` (3×2), as a WearingResult."""
    pm = sf.Band(length=0.3, width=0.1, closed=False).mesh(0.02)
    uv = pm.points
    n, m = len(uv), len(pm.triangles)
    x = uv @ f0.T
    z = np.zeros(n)
    kernel = sf.solver.kernel.MembraneKernel(pm, FABRIC.law)
    lam, tension, state = kernel.principal_response(x)
    return sf.WearingResult(
        status="converged", iterations=0, pattern_coords=uv, positions=x, triangles=pm.triangles, pressure=z,
        contact_force=np.zeros((n, 3)), normals=np.tile([0.0, 0.0, 1.0], (n, 1)), gap=z, in_contact=z > 0,
        current_area=z, reference_area=z, slip=z, body_points=x, element_state=state, element_stretch=lam,
        element_tension=tension, element_zones=np.zeros(m, dtype=np.int64))


def test_oblique_stretch_of_an_orthotropic_sheet() -> None:
    """Direction = the major eigenvector of the 3-D Cauchy tension F S Fᵀ / J, computed independently."""
    c, s = np.cos(0.5), np.sin(0.5)
    rot = np.array([[c, -s], [s, c]])
    f2 = rot @ np.diag([1.25, 1.05]) @ rot.T
    f0 = np.vstack([f2, [0.0, 0.0]])
    res = _sheet(f0)
    a, fa = major_tension_directions(res, FABRIC)
    # the reference answer: S from the law at C = F0ᵀF0, σ = F S Fᵀ / J, its major eigenvector
    cm = f0.T @ f0
    _, dw, _ = FABRIC.law.energy_derivatives(np.array([[cm[0, 0], cm[1, 1], cm[0, 1]]]))
    sm = np.array([[2 * dw[0, 0], dw[0, 2]], [dw[0, 2], 2 * dw[0, 1]]])
    sigma = f0 @ sm @ f0.T / np.sqrt(np.linalg.det(cm))
    val, vec = np.linalg.eigh(sigma)
    n_ref = vec[:, -1]
    assert val[-1] == pytest.approx(res.element_tension[0, 0], rel=1e-10)
    np.testing.assert_allclose(np.abs(fa @ n_ref), 1.0, atol=1e-10)
    # orthotropic: the tension direction is not the stretch direction (here by a visible angle)
    stretch_dir = f0 @ rot[:, 0]
    assert abs(float(n_ref @ stretch_dir) / np.linalg.norm(stretch_dir)) < 0.9999
    # a uniform field: the lines are straight on the pattern, along a
    lines = tension_trajectories(res, FABRIC, seeds=[[0.15, 0.05]])
    d = lines[0].uv - lines[0].uv[0]
    assert len(d) > 5
    cross = d[:, 0] * a[0, 1] - d[:, 1] * a[0, 0]
    assert np.max(np.abs(cross)) < 1e-12
    np.testing.assert_allclose(lines[0].tension, res.element_tension[0, 0], rtol=1e-10)


def test_zone_boundaries_and_bad_input(hoop: sf.WearingResult) -> None:
    zones = (hoop.pattern_coords[hoop.triangles, 0].mean(axis=1) > 0.3).astype(int)
    outline, inner = zone_boundary_segments(hoop.pattern_coords, hoop.triangles, zones)
    assert len(outline) > 0 and len(inner) > 0
    # the zone boundary edges lie on the column u nearest to 0.3 (and the seam)
    us = np.unique(np.round(inner[:, :, 0], 9))
    assert us.size <= 3
    with pytest.raises(sf.InvalidInputError, match="'fabric'"):
        tension_trajectories(hoop, object())
    with pytest.raises(sf.InvalidInputError, match="'seeds'"):
        tension_trajectories(hoop, FABRIC, seeds=[[0.1, 5.0]])
    with pytest.raises(sf.InvalidInputError, match="'result'"):
        tension_trajectories("x", FABRIC)  # type: ignore[arg-type]
