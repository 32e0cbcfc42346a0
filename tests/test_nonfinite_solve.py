"""NaN or inf in a solve stops it with a ConvergenceError naming the quantity and the iteration."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

import supportfem as sf
from supportfem.solver.linsolve import get_linear_solver
from supportfem.solver.newton import NewtonOptions, newton

FloatArray = np.ndarray

CURVE = sf.TensileCurve(strain=[0.0, 0.1, 0.2, 0.3, 0.5], force_per_width=[0.0, 30.0, 70.0, 120.0, 260.0])
GOOD = sf.Fabric.isotropic(CURVE, poisson=0.3)


class _NaNLaw:
    """The isotropic law with NaN injected into one of its outputs (W, ∂W/∂c or ∂²W/∂c²)."""

    def __init__(self, which: int) -> None:
        self.base = GOOD.law
        self.which = which

    @property
    def reference_modulus(self) -> float:
        return float(self.base.reference_modulus)

    def energy_derivatives(self, c: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        out = [np.array(a, dtype=float) for a in self.base.energy_derivatives(c)]
        out[self.which].reshape(len(c), -1)[len(c) // 2] = np.nan  # one element in the middle
        return out[0], out[1], out[2]

    def state(self, c: FloatArray):  # type: ignore[no-untyped-def]
        return self.base.state(c)


class _NaNBody(sf.Cylinder):
    """A cylinder whose closest-point query returns a NaN gap for the points above z = 0.02 m."""

    def query(self, points):  # type: ignore[no-untyped-def]
        q = super().query(points)
        gap = np.array(q.gap, dtype=float)
        gap[np.asarray(points, dtype=float).reshape(-1, 3)[:, 2] > 0.02] = np.nan
        return sf.SurfaceQuery(gap=gap, normal=q.normal, closest=q.closest, hessian=q.hessian)


BAND = sf.Band(length=0.8, width=0.06)


@pytest.mark.parametrize(("which", "quantity"), [(0, "membrane energy"), (1, "membrane residual")])
def test_nan_in_the_law_stops_the_solve(which: int, quantity: str) -> None:
    fabric = sf.Fabric(law=_NaNLaw(which))  # type: ignore[arg-type]
    with pytest.raises(sf.NonFiniteError, match=f"Non-finite value in the {quantity}.*start state") as info:
        sf.solve_wearing(BAND, fabric, sf.Cylinder(radius=0.15), element_size=0.02)
    err = info.value
    assert isinstance(err, sf.ConvergenceError) and err.quantity == quantity and err.iteration == 0
    assert str(err).count("Remedy:") == 1


def test_nan_in_the_law_tangent_is_named() -> None:
    fabric = sf.Fabric(law=_NaNLaw(2))  # type: ignore[arg-type]
    with pytest.raises(sf.NonFiniteError, match="membrane tangent") as info:
        sf.solve_wearing(BAND, fabric, sf.Cylinder(radius=0.15), element_size=0.02)
    assert info.value.quantity == "membrane tangent"


def test_nan_in_the_contact_force_is_named() -> None:
    with pytest.raises(sf.NonFiniteError, match=r"contact force \(normal force of node \d+") as info:
        sf.solve_wearing(BAND, GOOD, _NaNBody(radius=0.15), element_size=0.02)
    assert info.value.quantity == "contact force"


class _Root:
    """``r(x) = x − 2`` on one dof (energy ``(x − 2)²/2``), NaN for ``x ≥ limit``."""

    def __init__(self, limit: float) -> None:
        self.limit = limit

    def evaluate(self, x: FloatArray, *, tangent: bool, first: bool):  # type: ignore[no-untyped-def]
        bad = x[0] >= self.limit
        r = np.array([np.nan if bad else x[0] - 2.0])
        e = float("nan") if bad else 0.5 * (x[0] - 2.0) ** 2
        return e, r, sp.csr_matrix(np.ones((1, 1))) if tangent else None, 1.0


def _solve(problem: _Root, x0: float) -> tuple[bool, str, float]:
    out = newton(problem, np.array([x0]), free=np.ones(1, bool), mass=np.ones(1),
                 solve=get_linear_solver("superlu"), options=NewtonOptions(rtol=1e-12, max_iterations=30))
    return out.converged, out.reason, float(out.x[0])


def test_non_finite_trial_states_are_rejected_not_accepted() -> None:
    # the root x = 2 lies in the finite region: the NaN trials beyond it are halved away
    converged, _, x = _solve(_Root(limit=3.0), x0=-3.0)  # the full step from -3 lands on 2 exactly
    assert converged and x == pytest.approx(2.0)
    converged, _, x = _solve(_Root(limit=2.5), x0=1.0)
    assert converged and x == pytest.approx(2.0)


def test_unreachable_root_names_the_non_finite_trials() -> None:
    # the root lies where the problem is NaN: never converged, the reason says why
    converged, reason, x = _solve(_Root(limit=1.5), x0=0.0)
    assert not converged and np.isfinite(x) and x < 1.5
    assert "Non-finite value in the energy" in reason and "trial state" in reason


def test_nan_at_the_start_is_a_non_finite_error() -> None:
    with pytest.raises(sf.NonFiniteError, match=r"energy.*start state") as info:
        _solve(_Root(limit=1.5), x0=2.0)
    assert info.value.quantity == "energy" and info.value.iteration == 0
