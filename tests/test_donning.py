"""Donning: the band is held at its height while it settles, then friction takes over.

* :func:`midline_nodes` picks one node per pattern column, at the middle of its width;
* on a cylinder (no vertical force) held and free donning give the same equilibrium;
* a frictionless band on a cone has no static equilibrium once let go: it is reported as
  sliding, not as converged;
* the soft-tissue law's shear stiffness ``E / (3 t)`` is the default stick stiffness.
"""

from __future__ import annotations

import numpy as np
import pytest

import supportfem as sf
from supportfem.solver.wearing import midline_nodes

FABRIC = sf.Fabric.isotropic(
    sf.TensileCurve(strain=[0.0, 0.1, 0.2, 0.3, 0.5], force_per_width=[0.0, 30.0, 70.0, 120.0, 260.0]), poisson=0.3
)


def test_midline_nodes_one_per_column_in_the_middle() -> None:
    pm = sf.Band(length=0.5, width=0.06).mesh(0.01)
    nodes = midline_nodes(pm.points, pm.triangles)
    u = np.round(pm.points[:, 0], 9)
    assert len(nodes) == len(np.unique(u))
    assert len(np.unique(u[nodes])) == len(nodes)
    assert np.allclose(pm.points[nodes, 1], 0.0, atol=1e-12)  # the band is centred on v = 0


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
    assert held.info["donning"] == "held" and smooth.info["donning"] == "free"
    # the returned state is the solved equilibrium (evaluated before the friction anchors are
    # committed); its residual, with Coulomb's law itself rather than the frozen limits of the last
    # solve, is what the Coulomb fixed point leaves: ≤ coulomb_rtol (1e-6) of the largest limit,
    # which is below the force scale — and rtol plus round-off without friction
    assert all(res.info["final_step"] == "converged" for res in (held, smooth, locked))
    assert smooth.info["final_residual"] < 1e-8
    assert held.info["final_residual"] < 1e-6 and locked.info["final_residual"] < 1e-6
    # the settled state is solved to intermediate_rtol (1e-5 of the force scale) and friction then
    # holds that small imbalance: agreement to ~1e-5 (measured 2.4e-5 relative), not to roundoff
    assert np.max(np.abs(held.pressure - smooth.pressure)) < 1e-4 * np.max(smooth.pressure)
    assert np.max(np.abs(locked.pressure - smooth.pressure)) > 1e-3 * np.max(smooth.pressure)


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
    assert res.info["tangential_stiffness"] == pytest.approx(tissue.shear_stiffness())


def test_bad_donning_arguments() -> None:
    band = sf.Band(length=0.8, width=0.05)
    with pytest.raises(sf.InvalidInputError, match="donning"):
        sf.solve_wearing(band, FABRIC, sf.Cylinder(radius=0.15), donning="hands")
    with pytest.raises(sf.InvalidInputError, match="vertical"):
        sf.solve_wearing(band, FABRIC, sf.Cylinder(radius=0.15), vertical=(0.0, 0.0, 0.0))
    with pytest.raises(sf.InvalidInputError, match="coulomb_rtol"):
        sf.solve_wearing(band, FABRIC, sf.Cylinder(radius=0.15), coulomb_rtol=-1.0)
