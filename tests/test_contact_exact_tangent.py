"""The exact contact tangent on a smoothed triangulated body with a tissue-thickness field.

On such a body the gap is measured along the interpolated (Phong) normal, so its gradient is not
the normal, and the tissue law depends on the thickness carried by the foot: the residual
``−A p(g, t) n`` has derivatives the default ``"smoothed"`` tangent leaves out. The query's
``foot_jacobian`` and ``normal_jacobian`` and the body's ``tissue_thickness_gradient`` are checked
against central differences, then ``NodalContact(tangent="exact")`` against finite differences
of its own residual, with and without friction.
"""

from __future__ import annotations

import numpy as np
import pytest

import supportfem as sf
from supportfem.errors import InvalidInputError
from supportfem.solver.contact import NodalContact


@pytest.fixture(scope="module")
def body() -> sf.TriangulatedBody:
    tri = sf.TriangulatedBody.ellipsoid(0.16, 0.12, 0.30, 8)
    z = tri.vertices[:, 2]
    thickness = 0.025 + 0.01 * np.sin(12.0 * z) + 0.005 * tri.vertices[:, 0] / 0.16  # 10–40 mm, varying
    return sf.TriangulatedBody(tri.vertices, tri.triangles, tissue_thickness=thickness,
                               tissue=sf.SoftTissueContact())


def _inside(body: sf.TriangulatedBody, n: int, seed: int) -> np.ndarray:
    """``n`` points 0.5–3 mm inside the surface (in contact), scattered over the body."""
    rng = np.random.default_rng(seed)
    v = body.vertices[rng.choice(len(body.vertices), n, replace=False)]
    q = body.query(v + 1e-3 * rng.standard_normal((n, 3)))
    return np.asarray(q.closest - rng.uniform(5e-4, 3e-3, n)[:, None] * q.normal)


def _central(fun, x: np.ndarray, eps: float) -> np.ndarray:  # type: ignore[no-untyped-def]
    """(n, ..., 3) derivative of a per-point function of points ``x`` (n, 3) by central differences."""
    cols = []
    for k in range(3):
        e = np.zeros_like(x)
        e[:, k] = eps
        cols.append((fun(x + e) - fun(x - e)) / (2 * eps))
    return np.stack(cols, axis=-1)


def test_query_derivatives_match_central_differences(body: sf.TriangulatedBody) -> None:
    x = _inside(body, 60, 1)
    q = body.query(x)
    assert q.foot_jacobian is not None and q.normal_jacobian is not None
    eps = 1e-7
    dg = _central(lambda y: body.query(y).gap, x, eps)
    grad = q.foot_jacobian[:, 2, :]
    assert np.max(np.linalg.norm(grad - dg, axis=1)) < 1e-6
    # the gap gradient is not the normal on a smoothed surface: the exact tangent needs it
    assert np.max(np.linalg.norm(grad - q.normal, axis=1)) > 1e-4
    dn = _central(lambda y: body.query(y).normal, x, eps)
    assert np.max(np.abs(q.normal_jacobian - dn)) < 1e-5 * np.max(np.abs(dn))
    dt = _central(lambda y: body.tissue_thickness_at(body.query(y)), x, eps)
    tg = body.tissue_thickness_gradient(q)
    assert tg is not None
    assert np.max(np.abs(tg - dt)) < 1e-6 * np.max(np.abs(dt))


@pytest.mark.parametrize("friction, frozen", [(0.0, False), (0.35, False), (0.35, True)])
def test_exact_tangent_matches_fd_of_the_residual(body: sf.TriangulatedBody, friction: float,
                                                  frozen: bool) -> None:
    rng = np.random.default_rng(5)
    n = 24
    x = _inside(body, n, 2)
    anchors = x.copy()
    anchors[: n // 2] += rng.normal(scale=1e-7, size=(n // 2, 3))  # small trial force: stick
    anchors[n // 2:] += rng.normal(scale=2e-3, size=(n - n // 2, 3))  # large trial force: slip
    tangents = {}
    for mode in ("exact", "smoothed"):
        contact = NodalContact(body, sf.SoftTissueContact(), np.full(n, 1e-4), friction=friction,
                               tangential_stiffness=2e6, tangent=mode)
        contact.anchor = anchors
        if frozen:
            contact.frozen_limit = friction * contact.evaluate(x, tangent=False).normal_force
        ev = contact.evaluate(x)
        if friction > 0:
            assert ev.stick.any() and (~ev.stick & (ev.normal_force > 0)).any()
        x0 = x.ravel()
        cols = []
        for k in range(len(x0)):
            e = np.zeros_like(x0)
            e[k] = 1e-8
            cols.append((contact.evaluate((x0 + e).reshape(-1, 3), tangent=False).residual
                         - contact.evaluate((x0 - e).reshape(-1, 3), tangent=False).residual) / 2e-8)
        kfd = np.array(cols).T
        k = ev.tangent.toarray()
        tangents[mode] = np.max(np.abs(k - kfd)) / np.max(np.abs(k))
    assert tangents["exact"] < 1e-6
    assert tangents["smoothed"] > 1e-4  # what the default leaves out (a few per cent on this body)


def test_exact_equals_smoothed_on_an_analytic_body() -> None:
    rng = np.random.default_rng(3)
    body = sf.Cylinder(radius=0.1)
    th = rng.uniform(0, 2 * np.pi, 12)
    x = np.c_[0.0999 * np.cos(th), 0.0999 * np.sin(th), rng.uniform(0, 0.2, 12)]
    anchors = x + rng.normal(scale=1e-4, size=x.shape)
    out = []
    for mode in ("exact", "smoothed"):
        contact = NodalContact(body, sf.SoftTissueContact(), np.full(12, 1e-4), friction=0.3,
                               tangential_stiffness=2e6, tangent=mode)
        contact.anchor = anchors
        out.append(contact)
    k_exact = out[0].evaluate(x).tangent.toarray()
    k_smooth = out[1].evaluate(x).tangent.toarray()
    assert np.max(np.abs(k_exact - k_smooth)) <= 1e-12 * np.max(np.abs(k_smooth))


def test_unknown_tangent_mode_is_refused() -> None:
    with pytest.raises(InvalidInputError, match="tangent"):
        NodalContact(sf.Cylinder(radius=0.1), sf.SoftTissueContact(), np.ones(3), friction=0.0,
                     tangential_stiffness=1.0, tangent="newton")  # type: ignore[arg-type]
