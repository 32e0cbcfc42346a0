"""Donning: the band is held at its height while it settles, then friction takes over.

* :func:`pattern_columns` numbers the pattern columns whose mean height is held;
* on a cylinder (no vertical force) held and free donning give the same equilibrium;
* on a cone the hold is no line load: Laplace's law holds across the band's whole width;
* a frictionless band on a cone has no static equilibrium once let go: it is reported as
  sliding, not as converged;
* the soft-tissue law's shear stiffness ``E / (3 t)`` is the default stick stiffness.
"""

from __future__ import annotations

import numpy as np
import pytest

import supportfem as sf
from supportfem.solver.hold import pattern_columns

FABRIC = sf.Fabric.isotropic(
    sf.TensileCurve(strain=[0.0, 0.1, 0.2, 0.3, 0.5], force_per_width=[0.0, 30.0, 70.0, 120.0, 260.0]), poisson=0.3
)


def test_pattern_columns_number_the_distinct_u() -> None:
    pm = sf.Band(length=0.5, width=0.06).mesh(0.01)
    col = pattern_columns(pm.points, pm.triangles)
    u = np.round(pm.points[:, 0], 9)
    assert col.shape == (len(u),) and col.min() == 0
    assert col.max() + 1 == len(np.unique(u))
    # one column per distinct u, numbered along u
    for c in range(col.max() + 1):
        assert len(np.unique(u[col == c])) == 1
    assert np.all(np.diff([u[col == c][0] for c in range(col.max() + 1)]) > 0)


def test_column_hold_is_a_uniform_traction_with_a_consistent_tangent() -> None:
    """The hold's force is −∇ of its energy, its matrix the exact (constant) Hessian, and within a
    column the force per unit area is the same at every node (a uniform traction, no line load)."""
    from supportfem.solver.hold import ColumnHold

    pm = sf.Band(length=0.3, width=0.05).mesh(0.01)
    rng = np.random.default_rng(0)
    area = rng.uniform(0.5, 1.5, len(pm.points)) * 1e-4
    d = np.array([0.0, 0.6, 0.8])
    x0 = rng.normal(size=(len(pm.points), 3)) * 0.01
    hold = ColumnHold(pattern_columns(pm.points, pm.triangles), area, d, x0, 1e5)
    x = x0 + rng.normal(size=x0.shape) * 1e-3
    _, f = hold.forces(x)
    step = 1e-7
    for i in rng.choice(x.size, 12, replace=False):
        xp, xm = x.ravel().copy(), x.ravel().copy()
        xp[i] += step
        xm[i] -= step
        fd = (hold.forces(xp.reshape(x.shape))[0] - hold.forces(xm.reshape(x.shape))[0]) / (2 * step)
        assert -f.ravel()[i] == pytest.approx(fd, rel=1e-6, abs=1e-9 * np.abs(f).max())
    dx = rng.normal(size=x.size) * 1e-4  # the hold is linear: f(x + dx) − f(x) = −H dx exactly
    assert np.allclose(hold.forces(x + dx.reshape(x.shape))[1].ravel() - f.ravel(), -(hold.matrix @ dx),
                       rtol=1e-9, atol=1e-12 * np.abs(hold.matrix @ dx).max())
    per_area = (f @ d) / area
    col = hold.columns
    for c in range(col.max() + 1):
        assert np.ptp(per_area[col == c]) <= 1e-12 * np.abs(per_area).max()
    assert np.allclose(np.cross(f, d), 0.0, atol=1e-15)  # along the hold direction only


def test_held_donning_on_a_cylinder_is_the_frictionless_state() -> None:
    """A cylinder pushes the band neither up nor down: once settled, letting go changes nothing,
    so held donning with friction ends in the frictionless (Laplace) state. Free donning with
    friction instead locks in the stresses of the first wrap (the band cannot contract across its
    width freely): a different, history-dependent equilibrium, measured 0.7 % off."""
    band = sf.Band(length=2 * np.pi * 0.15 / 1.2, width=0.06)
    body = sf.Cylinder(radius=0.15)
    held = sf.solve_wearing(band, FABRIC, body, friction=0.3, element_size=0.01)
    smooth = sf.solve_wearing(band, FABRIC, body, friction=0.0, element_size=0.01, donning="free")
    locked = sf.solve_wearing(band, FABRIC, body, friction=0.3, element_size=0.01, donning="free")
    assert held.converged and smooth.converged and locked.converged
    assert held.info.donning == "held" and smooth.info.donning == "free"
    # the returned state is the solved equilibrium (evaluated before the friction anchors are
    # committed); its residual, with Coulomb's law itself rather than the frozen limits of the last
    # solve, is what the Coulomb fixed point leaves: ≤ coulomb_rtol (1e-6) of the largest limit,
    # which is below the force scale — and rtol plus round-off without friction
    assert all(res.info.final_step == "converged" for res in (held, smooth, locked))
    assert smooth.info.final_residual < 1e-8
    assert held.info.final_residual < 1e-6 and locked.info.final_residual < 1e-6
    # the settled state is solved to the final tolerance and, on a cylinder, letting go changes
    # nothing: measured 2.5e-11 relative with the column hold (2.4e-5 was recorded here with the
    # old midline hold); the bound leaves room for round-off amplified by the friction solve
    assert np.max(np.abs(held.pressure - smooth.pressure)) < 1e-8 * np.max(smooth.pressure)
    assert np.max(np.abs(locked.pressure - smooth.pressure)) > 1e-3 * np.max(smooth.pressure)


@pytest.mark.parametrize("h", [0.01, 0.005])
def test_held_donning_on_a_cone_obeys_laplace_across_the_width(h: float) -> None:
    """The hold is no line load: after held donning and letting go on a cone (half-angle β,
    tan β = 0.1 < μ = 0.3: friction holds), the state is axisymmetric and Laplace's law
    ``p = N_θ cos β / r`` holds at every node, the band's midline included.

    Bounds: more than 1 cm from the edges the nodal hoop tension (the mean of the adjacent
    elements' larger principal tension, piecewise constant) is accurate to O(h²) of its
    across-width gradient: measured ≤ 6.5e-4 of the peak pressure at h = 10, 5 and 2.5 mm (bound
    2e-3); the rows next to an edge carry that mean's O(h) error there (2.5e-2 at 10 mm). Holding
    the middle node of every column instead (0.3.0-dev) put a line load on the midline: 1.4e-1 at
    h = 10 mm, 4.8e-2 at 5 mm, and peak pressures growing with refinement (568 → 791 → 839 Pa, here
    416 → 412 → 412 Pa)."""
    tan_beta, r_mid = 0.1, 0.15
    body = sf.Cone(radius_bottom=r_mid + 0.2 * tan_beta, radius_top=r_mid - 0.2 * tan_beta, height=0.4)
    band = sf.Band(length=2 * np.pi * r_mid / 1.15, width=0.05)
    res = sf.solve_wearing(band, FABRIC, body, friction=0.3, element_size=h, height=0.2)
    assert res.converged and res.info.donning == "held"
    tri, n = res.triangles, len(res.positions)
    hoop = res.element_tension.max(axis=1)
    nodal = np.bincount(tri.ravel(), np.repeat(hoop, 3), n) / np.bincount(tri.ravel(), minlength=n)
    laplace = nodal / np.sqrt(1.0 + tan_beta**2) / np.linalg.norm(res.positions[:, :2], axis=1)
    v = res.pattern_coords[:, 1]
    inner = res.in_contact & (np.abs(v) < 0.015)  # more than 1 cm from the edges, the midline included
    assert np.count_nonzero(inner) > 0.3 * n
    peak = float(np.max(res.pressure))
    assert np.max(np.abs(res.pressure - laplace)[inner]) < 2e-3 * peak
    assert peak == pytest.approx(412.0, rel=0.02)  # the converged peak [Pa] (416.0 at 10 mm, 411.6 at 5 and 2.5 mm)


def test_frictionless_band_on_a_cone_is_reported_sliding() -> None:
    body = sf.Cone(radius_bottom=0.17, radius_top=0.13, height=0.4)  # tan β = 0.1
    band = sf.Band(length=2 * np.pi * 0.15 / 1.15, width=0.05)
    res = sf.solve_wearing(band, FABRIC, body, friction=0.0, element_size=0.01, height=0.2)
    assert res.status == "sliding" and not res.converged


def test_tissue_shear_stiffness_is_the_default_stick_stiffness() -> None:
    tissue = sf.SoftTissueContact()
    assert tissue.shear_stiffness() == pytest.approx(tissue.modulus / (3 * tissue.default_thickness))
    band = sf.Band(length=2 * np.pi * 0.15 / 1.2, width=0.06)
    res = sf.solve_wearing(band, FABRIC, sf.Cylinder(radius=0.15), friction=0.3, element_size=0.015,
                           contact=tissue)
    assert res.converged
    assert res.info.tangential_stiffness == pytest.approx(tissue.shear_stiffness())


def test_bad_donning_arguments() -> None:
    band = sf.Band(length=0.8, width=0.05)
    with pytest.raises(sf.InvalidInputError, match="donning"):
        sf.solve_wearing(band, FABRIC, sf.Cylinder(radius=0.15), donning="hands")
    with pytest.raises(sf.InvalidInputError, match="vertical"):
        sf.solve_wearing(band, FABRIC, sf.Cylinder(radius=0.15), vertical=(0.0, 0.0, 0.0))
    with pytest.raises(sf.InvalidInputError, match="coulomb_rtol"):
        sf.solve_wearing(band, FABRIC, sf.Cylinder(radius=0.15), coulomb_rtol=-1.0)
