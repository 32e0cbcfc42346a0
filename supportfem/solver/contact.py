"""Node-to-surface frictional contact of the belt nodes with a body.

Each belt node ``i`` with lumped reference area ``A_i`` interacts with the body through

* the **normal law** ``φ(g)`` per reference area (:mod:`supportfem.materials.contact_law`):
  energy ``A_i φ(g_i)``, normal force on the belt ``A_i p(g_i) n_i``;
* **regularised Coulomb friction** with an elastic stick spring of stiffness ``k_t`` [Pa/m]
  per reference area and a return mapping against an *anchor* point ``ξ_i`` kept from the
  last converged state: trial force ``f* = −k_t A_i P(x_i − ξ_i)`` (``P`` the tangent
  projector); stick (``f = f*``) while ``|f*| ≤ (1 − δ) μ A_i p``, above that the force
  saturates C¹-smoothly to the Coulomb limit ``μ A_i p`` along ``f*``. Static friction
  therefore *holds* a tangential load below ``μ p`` with a bounded elastic creep
  ``|f|/(k_t A)`` (µm for the defaults); it does not creep under a constant load, because the
  anchors only move by the slip of slipping nodes.

With ``frozen_limit`` set (the limits ``L_i`` given instead of ``μ A_i p(x_i)``) the friction
force is the gradient of the potential ``L²/(k_t A) Φ(r)``, ``Φ' = φ`` (up to the curvature term
``m (d·n) ŝᵀ∂n/∂x``), and its tangent is symmetric: the inner problem of the Coulomb fixed point
in :func:`supportfem.solve_wearing`.

The reported pressure is the nodal normal contact force divided by the *current* lumped
area of the node (never the raw penalty value).
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from .._typing import BoolArray, FloatArray
from .._validation import check_choice
from ..bodies.analytic import Body, SurfaceQuery
from ..materials.contact_law import NormalContactLaw

__all__ = ["ContactEvaluation", "ContactTangent", "NodalContact", "stick_trial"]

#: how :meth:`NodalContact.evaluate` differentiates the normal force (see :class:`NodalContact`)
ContactTangent = Literal["smoothed", "exact"]


def _saturation(r: NDArray[np.float64], delta: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Friction mobilisation ``φ(r)`` and ``φ'(r)`` for the trial ratio ``r = |f*| / (μ A p)``.

    ``φ = r`` (true stick) for ``r ≤ 1 − δ``; above, ``φ = 1 − δ exp(−(r − 1 + δ)/δ)`` rises C¹-smoothly
    to the Coulomb limit 1. ``δ = 0`` is the sharp return mapping.
    """
    if delta <= 0.0:
        return np.minimum(r, 1.0), (r < 1.0).astype(float)
    knee = 1.0 - delta
    ex = np.exp(-np.maximum(r - knee, 0.0) / delta)
    phi = np.where(r <= knee, r, 1.0 - delta * ex)
    dphi = np.where(r <= knee, 1.0, ex)
    return phi, dphi


def _saturation_integral(r: NDArray[np.float64], delta: float) -> NDArray[np.float64]:
    """``Φ(r) = ∫₀^r φ`` of :func:`_saturation` (the friction potential per ``L²/(k_t A)``)."""
    if delta <= 0.0:
        return np.where(r <= 1.0, 0.5 * r * r, r - 0.5)
    knee = 1.0 - delta
    x = np.maximum(r - knee, 0.0)
    tail = 0.5 * knee * knee + x - delta * delta * (1.0 - np.exp(-x / delta))
    return np.where(r <= knee, 0.5 * r * r, tail)


@dataclass
class ContactEvaluation:
    """Contact state at one iterate (n nodes)."""

    energy: float  # normal-law energy [J]
    residual: FloatArray  # (3n,) contribution to ∂Π/∂x − f_friction
    #: (n, 3, 3) node blocks of the tangent (the contact tangent is block diagonal), or None
    tangent_blocks: FloatArray | None
    normal_force: FloatArray  # (n,) A p [N]
    friction_force: FloatArray  # (n, 3) [N]
    stick: BoolArray  # (n,)
    query: SurfaceQuery

    @property
    def tangent(self) -> sp.csr_matrix | None:
        """The (3n, 3n) tangent assembled from :attr:`tangent_blocks` (None without a tangent)."""
        if self.tangent_blocks is None:
            return None
        n = len(self.tangent_blocks)
        rows = (3 * np.arange(n)[:, None, None] + np.arange(3)[None, :, None]) * np.ones((1, 1, 3), dtype=np.int64)
        return sp.csr_matrix((self.tangent_blocks.ravel(), (rows.ravel(), rows.transpose(0, 2, 1).ravel())),
                             shape=(3 * n, 3 * n))


class NodalContact:
    """Contact of ``n`` nodes with reference areas ``area`` (n,) [m²] against ``body``.

    Parameters
    ----------
    body
        The body surface.
    law
        Normal pressure–gap law.
    area
        (n,) lumped reference areas of the nodes [m²].
    friction
        Coulomb coefficient μ ≥ 0.
    tangential_stiffness
        Stick stiffness ``k_t`` [Pa/m] per reference area.
    active
        (n,) mask of the nodes that may touch the body.
    smoothing
        Width ``δ`` of the C¹ transition from stick to slip (see :func:`_saturation`): true stick up
        to ``(1 − δ) μ p``, the Coulomb limit approached within a few ``δ μ p / k_t`` of slip.
    predictor_depth
        At the first iteration of a load step, nodes touching the surface get the normal stiffness
        of this indentation [m] in the tangent (the residual is unchanged).
    tangent
        ``"smoothed"`` (default): the normal force's derivative is taken along the normal, with
        ``∂p/∂g`` only and the symmetric ``hessian`` for ``∂n/∂x`` — exact on the analytic bodies,
        within a few per cent on a smoothed triangulated body (its gap gradient differs from the
        interpolated normal by ~1e-3, and a tissue-thickness field adds ``∂p/∂t ∇t``). ``"exact"``:
        the derivative of the residual as computed on every body (the query's ``foot_jacobian``
        and ``normal_jacobian`` and the body's ``tissue_thickness_gradient``); unsymmetric.
    """

    def __init__(
        self,
        body: Body,
        law: NormalContactLaw,
        area: FloatArray,
        *,
        friction: float,
        tangential_stiffness: float,
        active: BoolArray | None = None,
        smoothing: float = 0.05,
        predictor_depth: float = 0.0,
        tangent: ContactTangent = "smoothed",
    ) -> None:
        self.body = body
        self.law = law
        self.area = np.asarray(area, dtype=float)
        self.friction = float(friction)
        self.kt = float(tangential_stiffness)
        self.smoothing = float(smoothing)
        self.predictor_depth = float(predictor_depth)
        self.tangent_mode = check_choice(tangent, "tangent", ("smoothed", "exact"))
        self.active = np.ones(len(self.area), dtype=bool) if active is None else np.asarray(active, dtype=bool)
        self.anchor: FloatArray | None = None
        #: (n,) frozen Coulomb limits ``μ A p̄`` [N], or None for the true limit ``μ A p(x)``
        self.frozen_limit: FloatArray | None = None
        self.slip_total = np.zeros(len(self.area))
        # bodies whose query takes ``hint=`` (triangulated bodies) get the faces of the previous
        # query as a warm start: the answer stays exact, the search is local
        try:
            self._hinted = "hint" in inspect.signature(body.query).parameters
        except (TypeError, ValueError):  # pragma: no cover - builtins without a signature
            self._hinted = False
        self.last_faces: NDArray[np.int64] | None = None

    def _query(self, x: FloatArray) -> SurfaceQuery:
        if self._hinted and self.last_faces is not None and len(self.last_faces) == len(x):
            q = self.body.query(x, hint=self.last_faces)  # type: ignore[call-arg]
        else:
            q = self.body.query(x)
        if self._hinted and q.face is not None:
            self.last_faces = np.asarray(q.face, dtype=np.int64)
        return q

    def thickness(self, query: SurfaceQuery) -> FloatArray | None:
        getter = getattr(self.body, "tissue_thickness_at", None)
        if getter is None:
            return None
        t = getter(query)
        return None if t is None else np.asarray(t, dtype=float)

    def _normal_force_gradient(self, q: SurfaceQuery, thick: FloatArray | None, dp: FloatArray, a: FloatArray
                               ) -> FloatArray:
        """(n, 3) ``∂(A p)/∂x`` [N/m]: ``A (∂p/∂g ∇g + ∂p/∂t ∇t)``, with the gap gradient of a smoothed
        surface (``foot_jacobian``; else ``∇g = n``) and, on a body with a tissue-thickness field, the
        thickness carried by the foot (``∂p/∂t`` by central differences of the law in ``t``)."""
        grad = q.normal
        if q.foot_jacobian is not None:
            fg = q.foot_jacobian[:, 2, :]
            regular: BoolArray = np.asarray(np.isfinite(fg).all(axis=1))
            grad = np.where(regular[:, None], fg, q.normal)
        out = (a * dp)[:, None] * grad
        getter = getattr(self.body, "tissue_thickness_gradient", None)
        if thick is not None and getter is not None:
            dt = getter(q)
            if dt is not None:
                h = 1e-6 * np.maximum(np.abs(thick), 1e-6)
                t_hi, t_lo = thick + h, np.maximum(thick - h, 0.0)
                _, p_hi, _ = self.law.evaluate(q.gap, t_hi)
                _, p_lo, _ = self.law.evaluate(q.gap, t_lo)
                dpdt = (p_hi - p_lo) / (t_hi - t_lo)
                out = out + (a * dpdt)[:, None] * dt
        return np.asarray(out)

    def reset_anchors(self, x: FloatArray) -> None:
        """Stick every node where it is (start of a solve)."""
        self.anchor = np.array(x, dtype=float)

    def evaluate(self, x: FloatArray, *, tangent: bool = True, stick_predictor: bool = False) -> ContactEvaluation:
        """Contact energy, residual contribution and tangent at nodal positions ``x`` (n, 3)."""
        n = len(x)
        q = self._query(x)
        g, nrm = q.gap, q.normal
        thick = self.thickness(q)
        phi, p, dp = self.law.evaluate(g, thick)
        a = self.area * self.active
        fn = a * p  # (n,) normal force magnitude [N]
        res = -(fn[:, None] * nrm)
        energy = float(np.sum(a * phi))
        hess = q.hessian
        exact = self.tangent_mode == "exact"
        # ∂n/∂x: the Hessian of an exact signed distance; with the exact tangent on a smoothed surface,
        # the (unsymmetric) derivative of its interpolated normal
        jn = q.normal_jacobian if exact and q.normal_jacobian is not None else hess
        blocks = np.zeros((n, 3, 3))
        dfn: FloatArray | None = None  # ∂(A p)/∂x (n, 3) [N/m], for the exact tangent
        if tangent and exact:
            dfn = self._normal_force_gradient(q, thick, dp, a)
            dfn_t = dfn
            if stick_predictor and self.predictor_depth > 0.0:
                _, _, dp_pred = self.law.evaluate(np.minimum(g, -self.predictor_depth), thick)
                stiffer = (g <= 0.0) & (dp_pred < dp)
                if np.any(stiffer):
                    dfn_t = dfn.copy()
                    dfn_t[stiffer] = (a * dp_pred)[stiffer][:, None] * nrm[stiffer]
            # the residual −A p n: its derivative −n ⊗ ∂(A p)/∂x − A p ∂n/∂x
            blocks -= nrm[:, :, None] * dfn_t[:, None, :]
            if jn is not None:
                blocks -= fn[:, None, None] * jn
        elif tangent:
            dpt = dp
            if stick_predictor and self.predictor_depth > 0.0:
                # first iteration of a step: nodes on the surface get the stiffness of a slight
                # indentation, so a band laid on the body without pressure is not free to lift off
                _, _, dp_pred = self.law.evaluate(np.minimum(g, -self.predictor_depth), thick)
                dpt = np.where(g <= 0.0, np.minimum(dp, dp_pred), dp)
            blocks -= (a * dpt)[:, None, None] * nrm[:, :, None] * nrm[:, None, :]
            if hess is not None:
                blocks -= fn[:, None, None] * hess
        ft = np.zeros((n, 3))
        stick = np.zeros(n, dtype=bool)
        if self.friction > 0.0:
            if self.anchor is None:
                self.reset_anchors(x)
            assert self.anchor is not None
            d = x - self.anchor
            dn = np.einsum("ij,ij->i", d, nrm)
            s = d - dn[:, None] * nrm
            ka = self.kt * a
            smag = np.linalg.norm(s, axis=1)
            frozen = self.frozen_limit
            limit = self.friction * fn if frozen is None else frozen  # L = μ A p
            touching = (fn > 0.0) & (limit > 0.0)
            ratio = np.where(touching, ka * smag / np.where(touching, limit, 1.0), 0.0)
            phi, dphi = _saturation(ratio, self.smoothing)
            stick = touching & (ratio <= 1.0 - self.smoothing)
            mag = np.where(touching, limit * phi, 0.0)  # |f_t|
            safe = np.where(smag > 0.0, smag, 1.0)
            shat = s / safe[:, None]
            ft = -mag[:, None] * shat
            ft[stick] = -(ka[stick])[:, None] * s[stick]
            res -= ft
            if frozen is not None:
                # with the limit frozen, friction has a potential: L²/(k_t A) · Φ(r), Φ' = φ
                energy += float(np.sum(np.where(touching, limit**2 / np.where(ka > 0, ka, 1.0), 0.0)
                                       * _saturation_integral(ratio, self.smoothing)))
            if tangent:
                eye = np.eye(3)
                proj = eye[None] - nrm[:, :, None] * nrm[:, None, :]
                # s = d − (d·n) n:  ∂s/∂x = I − n ⊗ (n + (∂n/∂x)ᵀ d) − (d·n) ∂n/∂x
                ds = proj.copy()
                if exact and jn is not None:
                    jd = np.einsum("ikj,ik->ij", jn, d)
                    ds -= dn[:, None, None] * jn + nrm[:, :, None] * jd[:, None, :]
                elif hess is not None:
                    hd = np.einsum("ijk,ik->ij", hess, d)
                    ds -= dn[:, None, None] * hess + nrm[:, :, None] * hd[:, None, :]
                use_stick = stick | (touching & stick_predictor) | (touching & (smag == 0.0))
                blocks[use_stick] += (ka[:, None, None] * ds)[use_stick]
                sl = touching & ~use_stick
                if np.any(sl):
                    # f = −m ŝ, m = L φ(r), r = k_t A |s| / L:
                    # ∂m/∂x = (φ − r φ') ∂L/∂x + φ' k_t A ŝᵀ ∂s/∂x;  −∂f/∂x = ŝ ⊗ ∂m/∂x + m (I − ŝŝ)/|s| ∂s/∂x
                    sh = shat[sl]
                    if frozen is None and dfn is not None:  # the exact tangent
                        dlim = self.friction * dfn[sl]
                    elif frozen is None:
                        dlim = (self.friction * a * dp)[sl][:, None] * nrm[sl]
                    else:  # a frozen limit does not move with x
                        dlim = np.zeros((int(np.count_nonzero(sl)), 3))
                    dsl = ds[sl]
                    dm = (phi - ratio * dphi)[sl][:, None] * dlim + (dphi * ka)[sl][:, None] * np.einsum(
                        "ij,ijk->ik", sh, dsl
                    )
                    pj = eye[None] - sh[:, :, None] * sh[:, None, :]
                    term = sh[:, :, None] * dm[:, None, :]
                    term += (mag[sl] / smag[sl])[:, None, None] * np.einsum("ijk,ikl->ijl", pj, dsl)
                    blocks[sl] += term
        return ContactEvaluation(energy, res.ravel(), blocks if tangent else None, fn, ft, stick, q)

    def commit(self, x: FloatArray, evaluation: ContactEvaluation) -> None:
        """Update anchors after a converged step (return mapping of the slipped nodes)."""
        if self.friction <= 0.0:
            return
        if self.anchor is None:
            self.reset_anchors(x)
            return
        a = self.area * self.active
        old = self.anchor.copy()
        new = x + evaluation.friction_force / np.where(self.kt * a > 0.0, self.kt * a, 1.0)[:, None]
        nocontact = evaluation.normal_force <= 0.0
        new[nocontact] = x[nocontact]
        keep = evaluation.stick
        new[keep] = old[keep]
        moved = np.linalg.norm(new - old, axis=1)
        self.slip_total += np.where(nocontact, 0.0, moved)
        self.anchor = new


def stick_trial(contact: NodalContact, x: FloatArray, anchor: FloatArray, ev: ContactEvaluation, friction: float
                ) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """Tangential stick offset ``s`` (n, 3) [m] of ``x`` from ``anchor``, the trial ratio (n,)
    ``k_t A |s| / (μ A p)`` and the touching mask (normal force and Coulomb limit > 0)."""
    nrm = ev.query.normal
    d = x - anchor
    s = d - np.einsum("ij,ij->i", d, nrm)[:, None] * nrm
    limit = friction * ev.normal_force
    touching = (ev.normal_force > 0.0) & (limit > 0.0)
    ka = contact.kt * contact.area * contact.active
    ratio = np.where(touching, ka * np.linalg.norm(s, axis=1) / np.where(touching, limit, 1.0), 0.0)
    return s, ratio, touching
