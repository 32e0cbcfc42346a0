"""Objectivity, the patch test and the uniaxial round trip of the finite-element membrane.

* Objectivity: rotating and translating the whole problem (body and belt) is a symmetry of the
  equations, so the pressures must agree to the solver's accuracy: measured 4.7e-10 relative once
  the frictionless band's material-sliding null mode is accounted for (see the test).
* Patch test: a homogeneous deformation ``x = F X`` of an irregular P1 mesh is an exact solution of
  the discrete equations: the residual vanishes at every interior node (to roundoff).
* Uniaxial round trip: a free strip pulled by end forces ``F = N(εᵢ) w`` stretches to exactly
  ``εᵢ`` (the law reproduces the curve) with zero transverse stress.
"""

from __future__ import annotations

import numpy as np
from _fixtures import CURVE, FABRIC
from scipy.spatial.transform import Rotation
from skfem import MeshTri

import supportfem as sf
from supportfem.design.mesh import PatternMesh, edge_node_sets
from supportfem.solver.kernel import MembraneKernel
from supportfem.solver.placement import place_on_body


def test_objectivity_rotation_and_translation() -> None:
    a, b = 0.17, 0.13
    body = sf.EllipticCylinder(a=a, b=b)
    band = sf.Band(length=sf.bodies.ellipse_perimeter(a, b) / 1.2, width=0.08)
    pm = band.mesh(0.008)
    x0 = place_on_body(pm, body, height=0.0)
    ref = sf.solve_wearing(pm, FABRIC, body, friction=0.0, start=x0, rtol=1e-14)
    rot = Rotation.from_euler("zyx", [0.7, -0.4, 1.1]).as_matrix()
    # a body-sized translation: the gap cannot be resolved better than ε |x|, so a far translation
    # would raise the roundoff floor of the contact forces (and of this comparison) in proportion
    shift = np.array([0.05, -0.1, 0.2])
    moved = sf.bodies.RigidlyMovedBody(body, rot, shift)
    # the direction the band is held in while donning is part of the problem: it turns with it
    res = sf.solve_wearing(pm, FABRIC, moved, friction=0.0, start=x0 @ rot.T + shift, rtol=1e-14,
                           vertical=rot @ np.array([0.0, 0.0, 1.0]))
    assert ref.converged and res.converged
    # A frictionless closed band on a cylinder has a zero-energy mode in the continuum: its material
    # slides round the section with the same spatial configuration (the tension is uniform). The
    # discrete stiffness of that mode is tiny, so round-off leaves the two solves a tangential drift
    # of the material of ~1e-8 m, and each node's pressure moves with it along p = T κ(s) (measured:
    # raw nodal difference 5.5e-8 relative, drift 1.25e-8 m). Objectivity is a statement about the
    # problem's solution, which is defined only up to that mode: the pressures are compared at
    # the same place on the body, to first order in the drift, p_ref + (dp/ds) Δs.
    back = (res.positions - shift) @ rot
    nxt, prv = _neighbours_along_the_loop(ref.pattern_coords)
    xr = ref.positions
    tangent = xr[nxt] - xr[prv]
    chord = np.linalg.norm(tangent, axis=1)
    tangent /= chord[:, None]
    drift = np.einsum("ij,ij->i", back - xr, tangent)
    at_same_place = ref.pressure + (ref.pressure[nxt] - ref.pressure[prv]) / chord * drift
    p_max = np.max(ref.pressure)
    # measured 4.7e-10 relative; the issue asks 1e-9
    assert np.max(np.abs(res.pressure - at_same_place)) < 1e-9 * p_max
    # the raw nodal comparison is bounded by the null mode (5.5e-8 measured)
    assert np.max(np.abs(res.pressure - ref.pressure)) < 1e-6 * p_max
    # positions: equal up to the sliding drift (and the free translation along the axis, which the
    # held donning fixes: measured 1.5e-14 m)
    assert np.max(np.abs(back - xr - drift[:, None] * tangent)) < 1e-9
    assert np.max(np.abs(drift)) < 1e-6


def _neighbours_along_the_loop(uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Next and previous node along ``u`` in the same row of a structured closed band mesh."""
    cols = np.unique(np.round(uv[:, 0], 9))
    h = float(np.median(np.diff(cols)))
    j = np.rint(uv[:, 0] / h).astype(int) % len(cols)
    rows = np.unique(np.round(uv[:, 1], 9))
    k = np.searchsorted(rows, np.round(uv[:, 1], 9))
    grid = -np.ones((len(cols), len(rows)), dtype=int)
    grid[j, k] = np.arange(len(uv))
    assert np.all(grid >= 0)
    return grid[(j + 1) % len(cols), k], grid[(j - 1) % len(cols), k]


def _irregular_strip() -> PatternMesh:
    m = MeshTri.init_tensor(np.linspace(0, 0.1, 11), np.linspace(-0.02, 0.02, 5))
    p = m.p.copy()
    rng = np.random.default_rng(0)
    interior = (p[0] > 1e-9) & (p[0] < 0.1 - 1e-9) & (np.abs(p[1]) < 0.02 - 1e-9)
    p[:, interior] += rng.uniform(-0.003, 0.003, size=(2, int(interior.sum())))
    m = MeshTri(p, m.t)
    node_map = np.arange(m.nvertices, dtype=np.int64)
    return PatternMesh(mesh=m, node_map=node_map, closed=False, length=0.1,
                       node_sets=edge_node_sets(m, node_map, 0.1, False))


def test_patch_test_homogeneous_deformation_is_exact() -> None:
    pm = _irregular_strip()
    kernel = MembraneKernel(pm, FABRIC.law)
    rot = Rotation.from_euler("xyz", [0.3, 0.2, -0.5]).as_matrix()
    f = rot @ np.array([[1.25, 0.05], [0.0, 0.97], [0.0, 0.0]])  # taut, sheared, rotated
    x = pm.points @ f.T
    ev = kernel.evaluate(x)
    r = ev.residual.reshape(-1, 3)
    boundary = np.unique(np.concatenate(list(pm.node_sets.values())))
    interior = np.setdiff1d(np.arange(pm.n_nodes), boundary)
    assert np.max(np.abs(r[interior])) < 1e-12 * np.max(np.abs(r))


def test_uniaxial_round_trip_reproduces_the_curve() -> None:
    width, length = 0.04, 0.12
    pm = sf.Band(length=length, width=width, closed=False).mesh(0.01)
    far = np.c_[pm.points[:, 0] + 1.0, np.zeros(pm.n_nodes), pm.points[:, 1]]
    body = sf.Cylinder(radius=0.01)  # far away: no contact
    for eps, force in zip(CURVE.strain[1:], CURVE.force_per_width[1:], strict=True):
        res = sf.solve_wearing(
            pm, FABRIC, body, friction=0.0, start=far, rtol=1e-12, load_steps=2,
            ends=(sf.EndLoad(force * width, (-1.0, 0.0, 0.0)), sf.EndLoad(force * width, (1.0, 0.0, 0.0))),
        )
        assert res.status == "no contact"
        strain = res.element_stretch[:, 0] - 1.0
        assert np.max(np.abs(strain / eps - 1.0)) < 1e-6
        # zero transverse stress (relative to the tension)
        assert np.max(np.abs(res.element_tension[:, 1])) < 1e-6 * np.max(res.element_tension[:, 0])
