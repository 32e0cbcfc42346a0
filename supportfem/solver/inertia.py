"""Inertia of a moving belt: an implicit time step written as an incremental potential.

Eq. 2 of the framework, ``M ü + C u̇ + K(u) = F_ext + F_con``, is stepped from ``t_n`` to
``t_{n+1} = t_n + Δt`` by an implicit scheme that expresses ``ü_{n+1}`` and ``u̇_{n+1}`` through the
unknown positions ``x = x_{n+1}``. With ``d = x − x_n`` both schemes give inertial and damping
forces *affine* in ``d``,

    M ü_{n+1} + C u̇_{n+1} = A d − q,

so they are the gradient of the quadratic **incremental potential** ``Π_dyn(d) = ½ dᵀ A d − qᵀ d``
and the step is the minimisation of ``Π(x) + Π_dyn(x − x_n)`` (``Π`` the membrane + contact −
external-work energy of the quasi-static problem): the energy-minimising Newton solver with its
line search applies unchanged, with the constant tangent ``A`` added to ``∂²Π/∂x²``.

* **Newmark, average acceleration** (``β = 1/4, γ = 1/2``, the trapezoidal rule):
  ``ü_{n+1} = 4/Δt² (d − Δt v_n) − a_n``, ``u̇_{n+1} = 2 d/Δt − v_n``, hence
  ``A = 4M/Δt² + 2C/Δt`` and ``q = M (4 v_n/Δt + a_n) + C v_n``. Second order, no numerical
  dissipation: undamped and linear it conserves ``½ vᵀMv + ½ uᵀKu`` exactly. For a nonlinear
  ``Π`` the scheme gives ``ΔKE = −½ (f_n + f_{n+1})·d`` exactly (``f = ∂Π/∂x``), while
  ``ΔΠ = ∫ f·dx`` along the step: the energy error of a step is the trapezoidal rule's,
  ``(1/12) Π'''[d, d, d] + O(|d|⁴)``, so the drift over a fixed time is ``O(Δt²)``. Modes with
  ``ω Δt ≫ 1`` (the contact's normal and stick modes at a motion's ``Δt`` of 0.02 s) are neither
  resolved nor damped by it: their velocities alternate from step to step, and so do the contact
  forces that balance their inertia (docs/motion.md, "Quasi-static or dynamic").
* **Backward Euler**: ``u̇_{n+1} = d/Δt``, ``ü_{n+1} = (u̇_{n+1} − v_n)/Δt``, hence
  ``A = M/Δt² + C/Δt`` and ``q = M v_n/Δt``. First order and dissipative: each step loses
  ``½ |v_{n+1} − v_n|²_M + ½ dᵀ K d + …``, ``O(Δt)`` over a fixed time; unresolved modes are damped
  out within a step.

**Mass** is lumped: ``M = ρ A_i`` on the three dofs of node ``i`` (``ρ`` the areal density
[kg/m²], ``A_i`` the reference nodal area [m²], :attr:`~.kernel.MembraneKernel.node_area`).

**Rayleigh damping** ``C = α M + β_R K_n``. ``K_n`` is the *membrane* tangent (the structural
stiffness ``K`` of eq. 2; the contact is the load ``F_con``) **frozen at the start of the step**,
``∂²Π_m/∂x²(x_n)``: only a constant ``C`` keeps the damping force the gradient of a potential (a
tangent evaluated at ``x`` would not be; the dissipation ``(β_R/Δt) dᵀ K_n d`` is ≥ 0 where
``K_n`` is positive semi-definite, as the relaxed membrane's tangent is for a convex law).

The belt's weight is not a load (as in the quasi-static model): a belt donned at rest stays at
rest, and a dynamic run starts from the donned state of the quasi-static one with ``v = a = 0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.sparse as sp

from .._typing import FloatArray
from .._validation import check_choice, check_real, fail

__all__ = ["Inertia", "InertialStep", "kinetic_energy"]


Scheme = Literal["newmark", "backward_euler"]


@dataclass(frozen=True)
class Inertia:
    """Inertia and damping of a motion (see the module docstring for the equations).

    Attributes
    ----------
    scheme
        ``"newmark"`` (average acceleration, β = 1/4, γ = 1/2: second order, energy-conserving
        for linear problems) or ``"backward_euler"`` (first order, dissipative).
    areal_density
        Mass per reference area ``ρ`` [kg/m²]; ``None`` takes the fabric's
        (:attr:`~supportfem.materials.fabric.Fabric.areal_density`, by default 0.2 kg/m²: a
        power net of ~190 g/m² as in :mod:`supportfem.materials.library`, after Xiong & Tao,
        Polymers 10 (2018) 663; support knits span ~0.1–0.4 kg/m²).
    mass_damping
        ``α`` [1/s] of ``C = α M + β_R K_n`` (≥ 0).
    stiffness_damping
        ``β_R`` [s] of ``C`` (≥ 0); ``K_n`` the membrane tangent frozen at the start of each step.
    """

    scheme: Scheme = "newmark"
    areal_density: float | None = None
    mass_damping: float = 0.0
    stiffness_damping: float = 0.0

    def __post_init__(self) -> None:
        check_choice(self.scheme, "scheme", ("newmark", "backward_euler"))
        if self.areal_density is not None:  # (stored as floats: the journal key is JSON)
            object.__setattr__(self, "areal_density",
                               check_real(self.areal_density, "areal_density", low=0.0, low_inclusive=False))
        object.__setattr__(self, "mass_damping", check_real(self.mass_damping, "mass_damping", low=0.0))
        object.__setattr__(self, "stiffness_damping",
                           check_real(self.stiffness_damping, "stiffness_damping", low=0.0))

    def density(self, fabric_density: float) -> float:
        """``ρ`` [kg/m²]: :attr:`areal_density`, or ``fabric_density`` when it is ``None``."""
        return float(fabric_density) if self.areal_density is None else float(self.areal_density)

    def step(self, *, mass: FloatArray, stiffness: sp.csr_matrix | None, x: FloatArray, v: FloatArray,
             a: FloatArray, dt: float) -> InertialStep:
        """The incremental potential of one step of ``dt`` [s] from the state ``(x, v, a)``.

        ``mass`` (3n,) lumped masses [kg]; ``stiffness`` the (3n, 3n) membrane tangent at ``x``
        [N/m] (needed only with ``stiffness_damping`` > 0); ``x`` (3n,) positions [m], ``v`` (3n,)
        velocities [m/s], ``a`` (3n,) accelerations [m/s²] at the start of the step.
        """
        h = check_real(dt, "dt", low=0.0, low_inclusive=False)
        alpha, beta = float(self.mass_damping), float(self.stiffness_damping)
        k = stiffness if beta > 0.0 else None
        if beta > 0.0 and k is None:
            raise fail("stiffness", "the membrane tangent at the start of the step (stiffness_damping > 0)", None)
        if self.scheme == "newmark":
            cm, ck = 4.0 / h**2 + 2.0 * alpha / h, 2.0 * beta / h
            q = mass * (4.0 * v / h + a + alpha * v)
            if k is not None:
                q = q + beta * (k @ v)
        else:
            cm, ck = 1.0 / h**2 + alpha / h, beta / h
            q = mass * v / h
        return InertialStep(self.scheme, h, mass, k, cm, ck, np.asarray(x, dtype=float).copy(),
                            np.asarray(v, dtype=float).copy(), np.asarray(a, dtype=float).copy(),
                            np.asarray(q, dtype=float))


class InertialStep:
    """The incremental potential ``½ dᵀ A d − qᵀ d`` (``d = x − x_n``, ``A = c_m M + c_k K_n``) of one step.

    Attributes: ``dt`` [s]; ``mass`` (3n,) [kg]; ``stiffness`` ``K_n`` or ``None``; ``cm`` [1/s²]
    and ``ck`` [1/s] the coefficients of ``A``; ``x0``, ``v0``, ``a0`` (3n,) the start state; ``q``
    (3n,) [N].
    """

    def __init__(self, scheme: Scheme, dt: float, mass: FloatArray, stiffness: sp.csr_matrix | None, cm: float,
                 ck: float, x0: FloatArray, v0: FloatArray, a0: FloatArray, q: FloatArray) -> None:
        self.scheme, self.dt, self.mass, self.stiffness = scheme, dt, mass, stiffness
        self.cm, self.ck, self.x0, self.v0, self.a0, self.q = cm, ck, x0, v0, a0, q

    def forces(self, x: FloatArray) -> tuple[float, FloatArray]:
        """Energy ``Π_dyn`` [J] and its gradient (3n,) [N], ``M ü + C u̇``, at flat positions ``x``."""
        d = x - self.x0
        ad = self.cm * self.mass * d
        if self.stiffness is not None:
            ad = ad + self.ck * (self.stiffness @ d)
        return 0.5 * float(d @ ad) - float(self.q @ d), ad - self.q

    def add_tangent(self, k: sp.csr_matrix) -> sp.csr_matrix:
        """``k + A``; in place when ``k`` has the sparsity pattern of ``K_n`` (the kernel's), else a sum."""
        n = k.shape[0]
        kn = self.stiffness
        if kn is not None and not (kn.nnz == k.nnz and np.array_equal(kn.indptr, k.indptr)
                                   and np.array_equal(kn.indices, k.indices)):
            return (k + sp.diags(self.cm * self.mass) + self.ck * kn).tocsr()
        rows = np.repeat(np.arange(n), np.diff(k.indptr))
        pos = np.flatnonzero(k.indices == rows)
        if len(pos) != n:
            out = (k + sp.diags(self.cm * self.mass)).tocsr()
            return out if kn is None else (out + self.ck * kn).tocsr()
        k.data[pos] += self.cm * self.mass[rows[pos]]
        if kn is not None:
            k.data += self.ck * kn.data
        return k

    def kinematics(self, x: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Velocity and acceleration (3n,) at the end of the step at positions ``x``."""
        d = x - self.x0
        h = self.dt
        if self.scheme == "newmark":
            return 2.0 * d / h - self.v0, 4.0 * (d - h * self.v0) / h**2 - self.a0
        v = d / h
        return v, (v - self.v0) / h


def kinetic_energy(mass: FloatArray, v: FloatArray) -> float:
    """``½ vᵀ M v`` [J] of (3n,) velocities ``v`` [m/s] with lumped masses ``mass`` [kg]."""
    out = 0.5 * float(np.sum(mass * v * v))
    return out if math.isfinite(out) else float("nan")
