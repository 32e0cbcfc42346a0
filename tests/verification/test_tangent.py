"""The consistent tangent equals finite differences of the residual (and the residual of the energy).

Checked on the assembled problem (membrane + contact + friction) for every material state (taut,
wrinkled, slack elements present) and contact state (frictionless, stick, slip), to 1e-6 relative: the
central-difference error at step 1e-7 m is ~1e-8 relative, so 1e-6 leaves room for roundoff only.
"""

from __future__ import annotations

import numpy as np
import pytest
from _fixtures import FABRIC

import supportfem as sf
from supportfem.materials.contact_law import PenaltyContact
from supportfem.solver.contact import NodalContact
from supportfem.solver.kernel import MembraneKernel
from supportfem.solver.placement import place_on_body


def _fd_jacobian(fun, x: np.ndarray, eps: float) -> np.ndarray:  # type: ignore[no-untyped-def]
    cols = []
    for k in range(len(x)):
        e = np.zeros_like(x)
        e[k] = eps
        cols.append((fun(x + e) - fun(x - e)) / (2 * eps))
    return np.array(cols).T


def _state() -> tuple[sf.PatternMesh, np.ndarray]:
    pm = sf.Band(length=0.14, width=0.03).mesh(0.01)
    x = place_on_body(pm, sf.Cylinder(radius=0.024), height=0.0)
    rng = np.random.default_rng(3)
    # a mix of taut, wrinkled and slack elements: scale the band radially and perturb
    x[:, :2] *= 1.0 + 0.25 * np.sin(3 * np.arctan2(x[:, 1], x[:, 0]))[:, None]
    x += rng.normal(scale=5e-4, size=x.shape)
    return pm, x


def test_membrane_states_present_and_tangent_matches_fd() -> None:
    pm, x = _state()
    kernel = MembraneKernel(pm, FABRIC.law)
    ev = kernel.evaluate(x)
    states = FABRIC.law.state(ev.c)
    assert set(np.unique(states)) == {0, 1, 2}
    x0 = x.ravel()
    grad = _fd_jacobian(lambda y: np.array([kernel.energy(y.reshape(-1, 3))]), x0, 1e-7)[0]
    assert np.max(np.abs(grad - ev.residual)) < 1e-6 * np.max(np.abs(ev.residual))
    kfd = _fd_jacobian(lambda y: kernel.evaluate(y.reshape(-1, 3), tangent=False).residual, x0, 1e-7)
    k = ev.tangent.toarray()
    assert np.max(np.abs(k - kfd)) < 1e-6 * np.max(np.abs(k))


def test_membrane_kernel_equals_scikit_fem_forms() -> None:
    from supportfem.solver.forms import assemble_reference

    pm, x = _state()
    level = np.linspace(0.5, 2.0, pm.mesh.nelements)
    kernel = MembraneKernel(pm, FABRIC.law, level)
    ev = kernel.evaluate(x)
    energy, r, k = assemble_reference(pm, FABRIC.law, x, level)
    assert energy == pytest.approx(ev.energy, rel=1e-13)
    assert np.max(np.abs(r - ev.residual)) < 1e-12 * np.max(np.abs(r))
    assert abs(k - ev.tangent).max() < 1e-12 * abs(k).max()


BODIES = [
    sf.Cylinder(radius=0.1),
    sf.EllipticCylinder(a=0.12, b=0.08),
    sf.Cone(radius_bottom=0.12, radius_top=0.08, height=0.3),
]


def _penetrating_nodes(body: sf.Body, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``n`` random surface points, their normals, and nodes 10–40 µm inside the body (in contact)."""
    th = rng.uniform(0, 2 * np.pi, n)
    z = rng.uniform(0.05, 0.25, n)
    surf = body.query(np.c_[0.1 * np.cos(th), 0.1 * np.sin(th), z]).closest
    nrm = body.query(surf).normal
    return surf, nrm, surf - nrm * rng.uniform(1e-5, 4e-5, n)[:, None]


@pytest.mark.parametrize("body", BODIES)
@pytest.mark.parametrize("friction", [0.0, 0.4])
def test_contact_tangent_matches_fd(body: sf.Body, friction: float) -> None:
    rng = np.random.default_rng(7)
    n = 24
    surf, nrm, x = _penetrating_nodes(body, rng, n)
    x[:4] = surf[:4] + nrm[:4] * 1e-4  # separated
    x[4:6] = surf[4:6] - nrm[4:6] * 1e-7  # inside the smooth onset zone
    law = PenaltyContact(1e7, onset=1e-6)
    contact = NodalContact(body, law, np.full(n, 1e-4), friction=friction, tangential_stiffness=1e7)
    anchors = x.copy()
    anchors[6:15] += rng.normal(scale=1e-7, size=(9, 3))  # small trial force: stick
    anchors[15:] += rng.normal(scale=1e-4, size=(n - 15, 3))  # large trial force: slip
    contact.anchor = anchors
    ev = contact.evaluate(x)
    if friction > 0:
        assert ev.stick.any() and (~ev.stick & (ev.normal_force > 0)).any()
    x0 = x.ravel()
    kfd = _fd_jacobian(lambda y: contact.evaluate(y.reshape(-1, 3), tangent=False).residual, x0, 1e-10)
    k = ev.tangent.toarray()
    assert np.max(np.abs(k - kfd)) < 1e-6 * np.max(np.abs(k))


@pytest.mark.parametrize("body", BODIES)
def test_frozen_limit_friction_tangent_and_potential(body: sf.Body) -> None:
    """Friction with frozen Coulomb limits (the inner problem of each frictional load step).

    Its tangent matches finite differences of the residual to 1e-6, and the friction force is the
    gradient of the potential ``L²/(k_t A) Φ(r)`` up to the curvature term ``m (d·n) ŝᵀ∂n/∂x``
    (the anchor offset ``d`` has a normal part on a curved body), which the test bounds node by node.
    """
    rng = np.random.default_rng(11)
    n = 24
    _, _, x = _penetrating_nodes(body, rng, n)
    law = PenaltyContact(1e7, onset=1e-6)
    contact = NodalContact(body, law, np.full(n, 1e-4), friction=0.4, tangential_stiffness=1e7)
    anchors = x.copy()
    anchors[:10] += rng.normal(scale=1e-7, size=(10, 3))  # stick
    anchors[10:] += rng.normal(scale=1e-4, size=(n - 10, 3))  # slip
    contact.anchor = anchors
    contact.frozen_limit = 0.4 * contact.evaluate(x, tangent=False).normal_force
    ev = contact.evaluate(x)
    assert ev.stick.any() and (~ev.stick).any()
    x0 = x.ravel()
    kfd = _fd_jacobian(lambda y: contact.evaluate(y.reshape(-1, 3), tangent=False).residual, x0, 1e-10)
    k = ev.tangent.toarray()
    assert np.max(np.abs(k - kfd)) < 1e-6 * np.max(np.abs(k))
    # energy gradient (central differences) against the residual
    eps = 1e-10
    grad = np.empty_like(x0)
    for i in range(len(x0)):
        e = np.zeros_like(x0)
        e[i] = eps
        grad[i] = (contact.evaluate((x0 + e).reshape(-1, 3), tangent=False).energy
                   - contact.evaluate((x0 - e).reshape(-1, 3), tangent=False).energy) / (2 * eps)
    # the friction force −m ŝ differs from the potential's gradient by m (d·n) ŝᵀ∂n/∂x: bounded by
    # |f_t| |d·n| κ with κ ≤ 1/0.05 m⁻¹ the largest surface curvature of these bodies, plus the
    # roundoff of central differences of the energy, ≈ ε |x| / eps ≈ 2e-7 of the largest force
    err = np.linalg.norm((grad - ev.residual).reshape(-1, 3), axis=1)
    dn = np.abs(np.einsum("ij,ij->i", x - anchors, ev.query.normal))
    bound = np.linalg.norm(ev.friction_force, axis=1) * dn / 0.05 + 2e-7 * np.max(np.abs(ev.residual))
    assert np.all(err <= bound)
