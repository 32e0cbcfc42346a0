"""Material-level verification of the membrane laws against exact answers.

* Round trip: the free-edge strip test simulated at the law level (:func:`simulate_strip_test`,
  the width and shear solved from zero transverse stress) reproduces the input data points
  along the wale, the course and the bias (45°), loading and unloading, to 1e-6 relative
  (the laws are exact by construction; the only error is the strip solver's tolerance,
  1e-12). Fitted closed forms reproduce the data to 1e-3 (their own residual).
* Zero transverse stress on the natural width; zero stress in full compression; uniaxial
  (rank-one) stress in wrinkled states.
* Stress and tangent against central finite differences of the energy in every state, to
  1e-6 relative (step 1e-6 on C: truncation ~1e-12, round-off ~1e-10 relative).
* Objectivity: rotating the 3×2 deformation gradient leaves C and W unchanged.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from supportfem.materials import (
    FABRICS,
    SLACK,
    TAUT,
    WRINKLED,
    Fabric,
    GradedFabricLaw,
    IsotropicCurveLaw,
    MembraneLaw,
    OrthotropicCurveLaw,
    TensileCurve,
    fit_closed_form,
    simulate_strip_test,
)

DATA = Path(__file__).parents[1] / "data"
# random states reach beyond the curves' last data points; the linear continuation is smooth and
# part of the law, so the derivative checks hold there too
BEYOND = pytest.mark.filterwarnings("ignore::supportfem.errors.ExtrapolationWarning")
ORIENT = 0.3  # wale at 0.3 rad from u: every test runs off the pattern axes
ROUND_TRIP = 1e-6


def load_curves(branch: str) -> tuple[TensileCurve, TensileCurve, TensileCurve]:
    cyc = 1 if branch == "loading" else None
    wale = TensileCurve.from_csv(DATA / "knit_wale_cycles.csv", force_column="Standard force (N)",
                                 extension_column="Extension (mm)", gauge_length=0.1, specimen_width=0.05,
                                 cycle_column="Cycle", decimal=",", branch=branch, cycle=cyc)
    course = TensileCurve.from_csv(DATA / "knit_course_cycles.csv", strain_column="Strain [%]",
                                   force_column="Force [cN]", force_unit="cN", specimen_width=0.05, branch=branch,
                                   cycle=cyc)
    bias = TensileCurve.from_csv(DATA / "knit_bias.csv", strain_column="strain_pct", force_column="force_N",
                                 specimen_width=0.05, branch=branch)
    return wale, course, bias


def rel_error(sim: np.ndarray, data: np.ndarray) -> float:
    return float(np.max(np.abs(sim[1:] / data[1:] - 1.0)))


@pytest.mark.parametrize("branch", ["loading", "unloading"])
def test_round_trip_wale_course_bias(branch: str) -> None:
    wale, course, bias = load_curves(branch)
    fabric = Fabric.orthotropic(wale, course, shear=bias, poisson=0.45, orientation=ORIENT)
    law = fabric.law
    for curve, angle in ((wale, ORIENT), (course, ORIENT + np.pi / 2), (bias, ORIENT + np.pi / 4)):
        res = simulate_strip_test(law, curve.strain, angle=angle)
        err = rel_error(res.force_per_width, curve.force_per_width)
        assert err < ROUND_TRIP, f"{branch} {curve.name} at {angle:.3f} rad: {err:.2e}"
        assert np.all(res.state[1:] != SLACK)


@pytest.mark.parametrize("branch", ["loading", "unloading"])
@pytest.mark.parametrize("name", ["power_net", "cotton_elastane_rib"])
def test_round_trip_library_fabrics(name: str, branch: str) -> None:
    from supportfem.materials import library_fabric

    fab = library_fabric(name, branch=branch, orientation=ORIENT)
    for axis, angle in (("wale", ORIENT), ("course", ORIENT + np.pi / 2)):
        curve = fab.curves[f"{axis}_{branch}"]
        res = simulate_strip_test(fab.law, curve.strain, angle=angle)
        assert rel_error(res.force_per_width, curve.force_per_width) < ROUND_TRIP
        # the free width is the law's natural width λ^-ν
        assert isinstance(fab.law, OrthotropicCurveLaw)
        np.testing.assert_allclose(res.transverse_stretch,
                                   fab.law.natural_width_stretch(1 + curve.strain, axis=axis), rtol=1e-9)
        np.testing.assert_allclose(res.shear, 0.0, atol=1e-10)


def test_round_trip_of_fitted_closed_forms() -> None:
    """Fits of the unloading wale/course records: the law reproduces the data to 1e-3 (residual reported)."""
    wale, course, _ = load_curves("unloading")
    fw = fit_closed_form(wale, model="polynomial", degree=4)
    fc = fit_closed_form(course, model="polynomial", degree=4)
    assert fw.relative_rms < 1e-3 and fc.relative_rms < 1e-3, (fw.relative_rms, fc.relative_rms)
    law = OrthotropicCurveLaw(fw.curve, fc.curve, shear=100.0, poisson=(0.45, 0.45 * fc.curve.initial_modulus
                                                                         / fw.curve.initial_modulus))
    for curve, fit, angle in ((wale, fw, 0.0), (course, fc, np.pi / 2)):
        res = simulate_strip_test(law, curve.strain, angle=angle)
        assert rel_error(res.force_per_width, curve.force_per_width) < 1e-3
        # and exactly the fitted curve
        np.testing.assert_allclose(res.force_per_width, fit.curve.force(curve.strain), rtol=ROUND_TRIP, atol=1e-9)
    # an exponential fit is coarser: the round trip matches the data within the fit's own residual
    fe = fit_closed_form(wale, model="exponential")
    law_e = OrthotropicCurveLaw(fe.curve, fc.curve, shear=100.0, poisson=(0.45, 0.2))
    res = simulate_strip_test(law_e, wale.strain)
    dev = np.abs(res.force_per_width - wale.force_per_width)
    assert np.all(dev <= np.abs(fe.residuals) * (1 + 1e-6) + 1e-9)
    assert fe.relative_rms < 0.05


# -- states ------------------------------------------------------------------------------------
def voigt(c: np.ndarray) -> np.ndarray:
    return np.stack([c[..., 0, 0], c[..., 1, 1], c[..., 0, 1]], axis=-1)


def stress(dw: np.ndarray) -> np.ndarray:
    s = np.empty((len(dw), 2, 2))
    s[:, 0, 0], s[:, 1, 1] = 2 * dw[:, 0], 2 * dw[:, 1]
    s[:, 0, 1] = s[:, 1, 0] = dw[:, 2]
    return s


def rot(a: float) -> np.ndarray:
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def sharp(law: OrthotropicCurveLaw) -> OrthotropicCurveLaw:
    """The law without residual stiffness or smoothing: the pure relaxed energy."""
    return OrthotropicCurveLaw(law.wale, law.course, shear=law.shear, poisson=law.poisson,
                               orientation=law.orientation, residual_stiffness=0.0, wrinkle_smoothing=0.0)


LAW = FABRICS["warp_knit_tricot"].law
assert isinstance(LAW, OrthotropicCurveLaw)
TURNED = OrthotropicCurveLaw(LAW.wale, LAW.course, shear=LAW.shear, poisson=LAW.poisson, orientation=ORIENT)


@pytest.mark.parametrize("axis", ["wale", "course"])
def test_zero_transverse_stress_at_the_natural_width(axis: str) -> None:
    lam = 1.0 + np.linspace(0.05, 0.75, 15)
    mu = TURNED.natural_width_stretch(lam, axis=axis)
    q = rot(ORIENT if axis == "wale" else ORIENT + np.pi / 2)  # pull direction, its normal
    c = np.einsum("ik,nk,jk->nij", q, np.stack([lam**2, mu**2], axis=1), q)
    s = stress(TURNED.energy_derivatives(voigt(c))[1])
    s_frame = np.einsum("ki,nkl,lj->nij", q, s, q)
    np.testing.assert_allclose(s_frame[:, 1, 1], 0.0, atol=1e-10 * np.abs(s_frame[:, 0, 0]).max())
    np.testing.assert_allclose(s_frame[:, 0, 1], 0.0, atol=1e-10 * np.abs(s_frame[:, 0, 0]).max())
    curve = TURNED.wale if axis == "wale" else TURNED.course
    np.testing.assert_allclose(lam * s_frame[:, 0, 0], curve.force(lam - 1), rtol=1e-10)


def test_zero_stress_in_full_compression() -> None:
    rng = np.random.default_rng(7)
    n = 200
    stretches = rng.uniform(0.6, 1.0, (n, 2))
    angles = rng.uniform(0, np.pi, n)
    c = np.array([rot(a) @ np.diag(s**2) @ rot(a).T for a, s in zip(angles, stretches, strict=True)])
    pure = sharp(TURNED)
    assert np.all(pure.state(voigt(c)) == SLACK)
    w, dw, ddw = pure.energy_derivatives(voigt(c))
    assert np.all(w == 0.0) and np.all(dw == 0.0) and np.all(ddw == 0.0)
    # with the default residual stiffness the compressive stress stays a small fraction of the taut one
    _, dw_def, _ = TURNED.energy_derivatives(voigt(c))
    _, dw_taut, _ = TURNED.taut_energy(voigt(c))
    far = stretches.max(axis=1) < 0.95
    ratio = np.abs(dw_def[far]).max(axis=1) / np.abs(dw_taut[far]).max(axis=1)
    assert ratio.max() < 0.05


@BEYOND
def test_wrinkled_states_carry_uniaxial_tension_along_the_wrinkles() -> None:
    rng = np.random.default_rng(8)
    f = np.eye(2) + 0.25 * rng.standard_normal((400, 2, 2))
    c = voigt(np.einsum("nki,nkj->nij", f, f))
    pure = sharp(TURNED)
    rec = pure.relaxed(c)
    wr = rec.state == WRINKLED
    assert wr.sum() > 50
    s = stress(rec.dw[wr])
    ev = np.linalg.eigvalsh(s)
    assert np.all(ev[:, 1] > 0.0)
    assert np.max(np.abs(ev[:, 0]) / ev[:, 1]) < 1e-9
    w = np.stack([np.cos(rec.psi[wr]), np.sin(rec.psi[wr])], axis=1)  # across the wrinkles
    t = np.stack([-w[:, 1], w[:, 0]], axis=1)  # along them: the tension direction
    np.testing.assert_allclose(np.einsum("nij,nj->ni", s, w), 0.0, atol=1e-9 * ev[:, 1].max())
    np.testing.assert_allclose(np.einsum("ni,nij,nj->n", t, s, t), ev[:, 1], rtol=1e-9)
    # not, in general, along the principal strain: the fabric is anisotropic
    cw = c[wr]
    major = 0.5 * np.arctan2(2 * cw[:, 2], cw[:, 0] - cw[:, 1])
    tension = np.arctan2(t[:, 1], t[:, 0])
    off = np.abs(np.angle(np.exp(2j * (tension - major)))) / 2
    assert off.max() > 0.05


@BEYOND
def test_relaxed_energy_is_the_global_minimum_over_wrinkling_strains() -> None:
    """W_rel(C) = min over β ≥ 0, ψ of W(C + β w⊗w): compare with a brute-force scan of ψ.

    A strongly anisotropic fabric (wale 10× stiffer, soft shear) so that the wrinkle direction
    is far from the principal directions of C.
    """
    from supportfem.materials import _wrinkle as tf

    eps = np.linspace(0.0, 1.0, 21)
    law = OrthotropicCurveLaw(TensileCurve(eps, 800 * eps + 20000 * eps**3), TensileCurve(eps, 80 * eps + 100 * eps**2),
                              shear=10.0, poisson=(0.8, 0.08), orientation=0.5, residual_stiffness=0.0,
                              wrinkle_smoothing=0.0)
    c = _states(150, 2)
    rec = law.relaxed(c)
    wr = np.flatnonzero(rec.state == WRINKLED)[:30]
    assert len(wr) == 30
    psis = np.linspace(0.0, np.pi, 1440, endpoint=False)  # soft shear: g(ψ) has sharp minima
    for i in wr:
        cc = np.repeat(c[i:i + 1], len(psis), axis=0)
        mp = tf._m(psis)[0]
        r10 = tf._eval_line(law.taut, cc, mp, np.zeros(len(cc))).d[:, 0]
        bb = np.where(r10 < 0, tf._solve_beta(law.taut, cc, psis, np.zeros(len(cc)), 1e-10), 0.0)
        scan = float(tf._eval_line(law.taut, cc, mp, bb).val.min())
        # the Newton solution is at most the scan's minimum, and only by the scan's resolution
        assert rec.w[i] <= scan * (1 + 1e-12)
        assert rec.w[i] >= scan * (1 - 1e-3)


# -- finite differences ------------------------------------------------------------------------------
def _fd_errors(law: MembraneLaw, c: np.ndarray, h: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    _, dw, ddw = law.energy_derivatives(c)
    g = np.zeros_like(dw)
    hh = np.zeros_like(ddw)
    for k in range(3):
        cp, cm = c.copy(), c.copy()
        cp[:, k] += h
        cm[:, k] -= h
        wp, dp, _ = law.energy_derivatives(cp)
        wm, dm, _ = law.energy_derivatives(cm)
        g[:, k] = (wp - wm) / (2 * h)
        hh[:, :, k] = (dp - dm) / (2 * h)
    # relative to the analytic value; where that is exactly zero (sharp slack), relative to the modulus
    ref = float(law.reference_modulus)
    eg = np.abs(g - dw).max(axis=1) / np.maximum(np.abs(dw).max(axis=1), 1e-300)
    eh = np.abs(hh - ddw).max(axis=(1, 2)) / np.maximum(np.abs(ddw).max(axis=(1, 2)), 1e-300)
    zero_g, zero_h = np.all(dw == 0.0, axis=1), np.all(ddw == 0.0, axis=(1, 2))
    eg[zero_g] = np.abs(g[zero_g]).max(axis=1, initial=0.0) / ref
    eh[zero_h] = np.abs(hh[zero_h]).max(axis=(1, 2), initial=0.0) / ref
    return eg, eh


def _states(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    f = np.eye(2) + 0.18 * rng.standard_normal((n, 2, 2))
    return voigt(np.einsum("nki,nkj->nij", f, f))


def _interior(law: MembraneLaw, c: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Points whose ±h neighbourhood stays in one state (finite differences across a kink are not a test)."""
    st = np.asarray(law.state(c))
    keep = np.ones(len(c), dtype=bool)
    for k in range(3):
        for s in (-3 * h, 3 * h):
            cc = c.copy()
            cc[:, k] += s
            keep &= np.asarray(law.state(cc)) == st
    return keep


def _orthotropic_cases() -> list[tuple[str, MembraneLaw]]:
    wale, course, bias = load_curves("unloading")
    bias_law = Fabric.orthotropic(wale, course, shear=bias, poisson=0.45, orientation=ORIENT).law
    nonrec = OrthotropicCurveLaw(LAW.wale, LAW.course, shear=60.0, poisson=(0.5, 0.45), orientation=-0.4)
    return [("library", TURNED), ("bias", bias_law), ("non-reciprocal", nonrec), ("sharp", sharp(TURNED))]


@BEYOND
@pytest.mark.parametrize(("label", "law"), _orthotropic_cases())
def test_stress_and_tangent_against_finite_differences(label: str, law: MembraneLaw) -> None:
    c = _states(240, 21)
    keep = _interior(law, c)
    c = c[keep]
    st = np.asarray(law.state(c))
    assert len(c) > 150
    eg, eh = _fd_errors(law, c)
    for state in (TAUT, WRINKLED, SLACK):
        m = st == state
        assert m.sum() >= 10, f"{label}: only {m.sum()} points in state {state}"
        assert eg[m].max() < 1e-6, f"{label} state {state}: stress error {eg[m].max():.2e}"
        assert eh[m].max() < 1e-6, f"{label} state {state}: tangent error {eh[m].max():.2e}"


def test_smoothing_band_tangent_against_finite_differences() -> None:
    """Just inside the wrinkled side, in the C² smoothing band of width δ = 1e-3."""
    lam = 1.0 + np.linspace(0.1, 0.6, 11)
    nat = TURNED.natural_width_stretch(lam)
    q = rot(ORIENT)
    band = []
    for frac in (0.9995, 0.999, 0.998):  # just narrower than the natural width: in the band
        mu = nat * frac
        band.append(voigt(np.einsum("ik,nk,jk->nij", q, np.stack([lam**2, mu**2], axis=1), q)))
    c = np.concatenate(band)
    assert np.all(TURNED.state(c) == WRINKLED)
    eg, eh = _fd_errors(TURNED, c)
    assert eg.max() < 1e-6 and eh.max() < 1e-6


@BEYOND
def test_other_laws_against_finite_differences() -> None:
    """The isotropic law and the two-fabric mixture (every law of the package)."""
    eps = np.linspace(0.0, 0.8, 17)
    curve = TensileCurve(eps, 900 * eps + 700 * eps**3)
    for iso in (IsotropicCurveLaw(curve, poisson=0.4), IsotropicCurveLaw(curve, poisson=0.4, wrinkle_smoothing=0.0)):
        c = _states(200, 5)
        c = c[_interior(iso, c)]
        eg, eh = _fd_errors(iso, c)
        st = np.asarray(iso.state(c))
        for state in (TAUT, WRINKLED, SLACK):
            assert eg[st == state].max() < 1e-6 and eh[st == state].max() < 1e-6
    mix = GradedFabricLaw(iso, TURNED)
    c = c[_interior(TURNED, c)][:60]

    class Fixed:
        reference_modulus = mix.reference_modulus

        def energy_derivatives(self, cc: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            return mix.energy_derivatives(cc, np.full(len(cc), 0.3))

        def state(self, cc: np.ndarray) -> np.ndarray:
            return mix.state(cc)

    eg, eh = _fd_errors(Fixed(), c)
    assert eg.max() < 1e-6 and eh.max() < 1e-6


# -- objectivity -------------------------------------------------------------------------------------
def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    return q


@BEYOND
@pytest.mark.parametrize(("label", "law"), _orthotropic_cases()[:2])
def test_objectivity_under_rotations_of_the_deformation(label: str, law: MembraneLaw) -> None:
    rng = np.random.default_rng(13)
    f = np.zeros((100, 3, 2))
    f[:, :2, :] = np.eye(2)
    f += 0.12 * rng.standard_normal((100, 3, 2))
    rf = np.einsum("nij,njk->nik", np.array([_random_rotation(rng) for _ in range(100)]), f)
    c1 = voigt(np.einsum("nki,nkj->nij", f, f))
    c2 = voigt(np.einsum("nki,nkj->nij", rf, rf))
    np.testing.assert_allclose(c2, c1, rtol=1e-13, atol=1e-14)
    w1, d1, _ = law.energy_derivatives(c1)
    w2, d2, _ = law.energy_derivatives(c2)
    np.testing.assert_allclose(w2, w1, rtol=1e-9, atol=1e-12 * float(np.abs(w1).max()))
    np.testing.assert_allclose(d2, d1, rtol=1e-7, atol=1e-9 * float(np.abs(d1).max()))
