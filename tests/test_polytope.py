"""The feasible-set sampler of the optimizer against exact marginals of thin and skewed polytopes.

The eq. 9 step limits make the feasible set of the elastic levels a thin tube along the diagonal
of the box; a thin slab ``|z_a − z_b| ≤ δ`` is the same shape with a marginal known in closed
form (density ∝ ``min(1, z + δ) − max(0, z − δ)``), and the corner simplex ``Σ z ≤ 1`` is a
skewed set whose centre is not its mean (marginal ``Beta(1, d)``, CDF ``1 − (1 − z)^d``).

Tolerance: the samples come from 64 hit-and-run chains thinned every ``2 d`` steps, so they are
weakly correlated; the Kolmogorov distance of 4000 of them (taken as ≥ 2000 independent draws)
to the exact CDF exceeds 0.05 with probability below 1e-4 when the law is right. A sampler that
has not mixed (the chains still near their start) is off by far more (0.26–0.34 on the slab for
hit-and-run with isotropic directions from the Chebyshev centre and 200 steps of burn-in).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from supportfem.errors import JournalMismatchError
from supportfem.journal import settings_key
from supportfem.optimize import maximize
from supportfem.optimize._polytope import SAMPLER, Polytope

KS_TOL = 0.05
DELTA = 0.05


def _ks(x: np.ndarray, cdf: Callable[[np.ndarray], np.ndarray]) -> float:
    """Kolmogorov distance of the sample ``x`` (n,) to the law with CDF ``cdf``."""
    x = np.sort(x)
    n = len(x)
    F = cdf(x)
    return float(max(np.max(np.arange(1, n + 1) / n - F), np.max(F - np.arange(n) / n)))


def _slabs(d: int) -> Polytope:
    rows = []
    for a in range(0, d, 2):
        r = np.zeros(d)
        r[a], r[a + 1] = 1.0, -1.0
        rows += [r, -r]
    return Polytope(np.array(rows), np.full(len(rows), DELTA))


def _slab_cdf(z: np.ndarray) -> np.ndarray:
    """Exact CDF of one coordinate of the slab ``{(s, t) ∈ [0, 1]² : |s − t| ≤ δ}`` (piecewise quadratic)."""
    z = np.asarray(z, dtype=float)
    d = DELTA

    def antiderivative(u: np.ndarray) -> np.ndarray:  # ∫_0^u (min(1, s + δ) − max(0, s − δ)) ds
        lo = np.minimum(u, d)
        mid = np.clip(u, d, 1.0 - d)
        hi = np.maximum(u, 1.0 - d)
        return ((lo**2 / 2 + d * lo) + 2 * d * (mid - d)
                + ((hi - (1 - d)) * (1 + d) - (hi**2 - (1 - d) ** 2) / 2))

    return np.asarray(antiderivative(z) / antiderivative(np.array(1.0)), dtype=float)


def test_slab_cdf_is_a_cdf() -> None:
    g = np.linspace(0.0, 1.0, 100_001)
    dens = np.minimum(1.0, g + DELTA) - np.maximum(0.0, g - DELTA)
    numeric = np.concatenate([[0.0], np.cumsum((dens[1:] + dens[:-1]) / 2 * np.diff(g))])
    np.testing.assert_allclose(_slab_cdf(g), numeric / numeric[-1], atol=1e-9)


@pytest.mark.parametrize("seed", [0, 1])
def test_thin_slabs_sampled_with_their_exact_marginal(seed: int) -> None:
    poly = _slabs(6)
    np.testing.assert_allclose(poly.centre, 0.5, atol=1e-12)  # the analytic centre of a symmetric set
    z = poly.uniform(4000, np.random.default_rng(seed))
    assert np.all(poly.violation(z) <= 0.0)
    for k in range(6):
        assert _ks(z[:, k], _slab_cdf) < KS_TOL, k


def test_fresh_chains_give_one_point_from_the_exact_law() -> None:
    """The random search draws each point from fresh chains (one generator per round)."""
    poly = _slabs(2)
    z = np.array([poly.uniform(1, np.random.default_rng([3, r]))[0] for r in range(1500)])
    # 1500 independent draws: the 1e-4 critical Kolmogorov distance is 2.2 / √1500 = 0.057
    assert _ks(z[:, 0], _slab_cdf) < 0.057
    assert _ks(z[:, 1], _slab_cdf) < 0.057


@pytest.mark.parametrize("d", [3, 5])
def test_corner_simplex_sampled_with_the_beta_marginal(d: int) -> None:
    poly = Polytope(np.ones((1, d)), np.array([1.0]))
    z = poly.uniform(4000, np.random.default_rng(d))
    assert np.all(poly.violation(z) <= 0.0)
    for k in range(d):
        assert _ks(z[:, k], lambda t: 1.0 - (1.0 - t) ** d) < KS_TOL, k
    # the mean of the simplex is 1/(d+1); its analytic centre lies between it and the Chebyshev centre
    np.testing.assert_allclose(z.mean(axis=0), 1.0 / (d + 1), atol=0.02)


def test_analytic_centre_minimises_the_barrier() -> None:
    rng = np.random.default_rng(4)
    G = rng.standard_normal((5, 4))
    h = G @ np.full(4, 0.4) + 0.2
    poly = Polytope(G, h)
    s = poly.b - poly.A @ poly.centre
    assert np.all(s > 0.0)
    np.testing.assert_allclose(poly.A.T @ (1.0 / s), 0.0, atol=1e-8)  # ∇φ = Aᵀ(1/s) = 0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_latin_hypercube_is_nearly_stratified_on_the_box(seed: int) -> None:
    """16 points in 4-D drawn from 4000 samples: a cell of the Latin hypercube holds 0.06 samples on
    average, so the design is stratified up to the sample's resolution. 16 independent uniform
    points fill 16 (1 − (15/16)^16) = 10.3 ± 1.1 of the 16 strata of a coordinate."""
    poly = Polytope(np.zeros((0, 4)), np.zeros(0))
    z = poly.latin_hypercube(16, np.random.default_rng(seed))
    assert z.shape == (16, 4) and np.all(poly.violation(z) <= 0.0)
    filled = [len(set(np.floor(z[:, k] * 16).astype(int))) for k in range(4)]
    assert min(filled) >= 12 and np.mean(filled) >= 13.5, filled


def test_a_journal_of_another_sampler_is_not_resumed(tmp_path: Path) -> None:
    """The sampler's name is part of the key: a journal written by another sampler (here: the header of
    one without the name, as before it was keyed) is refused, not continued with other points."""
    box = np.array([[0.0, 1.0]] * 2)
    path = tmp_path / "j.jsonl"
    maximize(lambda x: -float(np.sum(x**2)), box, n_initial=3, n_rounds=0, seed=1, journal=path)
    lines = path.read_text().splitlines()
    header = json.loads(lines[0])
    assert header["settings"]["search"]["sampler"] == SAMPLER
    del header["settings"]["search"]["sampler"]
    header["key"] = settings_key({"kind": header["kind"], "settings": header["settings"]})
    path.write_text("\n".join([json.dumps(header, sort_keys=True), *lines[1:]]) + "\n")
    with pytest.raises(JournalMismatchError, match="sampler"):
        maximize(lambda x: -float(np.sum(x**2)), box, n_initial=3, n_rounds=0, seed=1, journal=path)
