"""Inertia of a moving belt (solver/inertia.py, solve_motion(inertia=...)): exact answers of the schemes.

The scalar tests check the incremental potentials against closed forms: on a linear oscillator
Newmark (average acceleration) *is* the trapezoidal rule and backward Euler the implicit Euler rule
of the first-order system ``ż = Λ z``, with Rayleigh damping in ``Λ``; on a nonlinear (Duffing)
oscillator the energy error falls as ``Δt²`` and ``Δt``.

The belt tests use the radial *breathing* of a frictionless band on a triangulated cylinder whose
radius jumps by a factor 1 + 4e-5 (4.8 µm radially; the static penetration is ~8.4 µm, so the
penetration swings over ~3.6–13 µm, inside the linear branch of the penalty beyond its 2 µm onset).
Every node is then an oscillator of the penalty ``k`` [Pa/m] on its own mass ``ρ A_i`` with the
penalty's force ``k g A_i``: ``ω² = k / ρ`` exactly, plus the membrane's radial
stiffness ``(E_h − T)/R² ≈ 2.4e4`` Pa/m, a relative share ``4e-4`` of ``ω²``, which bounds every
deviation from the single-oscillator answers below.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

import supportfem as sf
from supportfem.solver.inertia import Inertia
from supportfem.solver.motion import MotionState

CURVE = sf.TensileCurve(strain=[0.0, 0.1, 0.2, 0.3, 0.5], force_per_width=[0.0, 30.0, 70.0, 120.0, 260.0])
FABRIC = sf.Fabric.isotropic(CURVE, poisson=0.3)
RADIUS = 0.12
H = 0.02
KW = dict(friction=0.0, element_size=H, height=-0.03)
#: the breathing frequency ω = sqrt(k/ρ) of the penalty k = 100 Y / h² on the fabric's mass [rad/s]
OMEGA = float(np.sqrt(100.0 * FABRIC.law.reference_modulus / H**2 / FABRIC.areal_density))
DT = 2.0 * np.pi / OMEGA / 20.0  # 20 steps per period: ω Δt = 0.314


def _cylinder(scale: float = 1.0) -> sf.TriangulatedBody:
    body = sf.TriangulatedBody.cylinder(RADIUS, 0.3, 36, 12, bottom=-0.15)
    return body.with_vertices(body.vertices * np.array([scale, scale, 1.0]), check=False)


def _band() -> sf.Band:
    return sf.Band(length=2 * np.pi * RADIUS / 1.15, width=0.06)


# ---------------------------------------------------------------------------------- scalar schemes
def _scalar_run(inertia: Inertia, k: float, x0: float, dt: float, steps: int, cubic: float = 0.0,
                a0: float | None = None) -> np.ndarray:
    """(steps + 1, 2) states (x, v) of ``ẍ + c ẋ + k x + cubic x³ = 0`` (unit mass) stepped by ``inertia``
    from rest at ``x0`` with the acceleration ``a0`` (``None``: the consistent ``−k x0 − cubic x0³``)."""
    m = np.array([1.0])
    kmat = sp.csr_matrix(np.array([[k]]))
    beta = inertia.stiffness_damping
    x, v = np.array([x0]), np.array([0.0])
    a = -(k * x + cubic * x**3) if a0 is None else np.array([a0])
    out = [(x0, 0.0)]
    for _ in range(steps):
        step = inertia.step(mass=m, stiffness=kmat if beta > 0 else None, x=x, v=v, a=a, dt=dt)
        y = x.copy()
        for _ in range(60):  # Newton on k y + cubic y³ + (A d − q)
            _, f_dyn = step.forces(y)
            r = k * y + cubic * y**3 + f_dyn
            y = y - r / (k + 3.0 * cubic * y**2 + step.cm + step.ck * k)
            if abs(r[0]) <= 1e-14 * max(1.0, abs(k * y[0])):
                break
        v, a = step.kinematics(y)
        x = y
        out.append((float(x[0]), float(v[0])))
    return np.array(out)


@pytest.mark.parametrize("scheme", ["newmark", "backward_euler"])
def test_linear_oscillator_with_rayleigh_damping_is_the_trapezoidal_or_implicit_euler_rule(scheme: str) -> None:
    """``ẍ + (α + β ω²) ẋ + ω² x = 0`` as ``ż = Λ z``: Newmark (β = 1/4, γ = 1/2) gives exactly
    ``z⁺ = (I − ΔtΛ/2)⁻¹(I + ΔtΛ/2) z`` and backward Euler ``z⁺ = (I − ΔtΛ)⁻¹ z`` (K is constant, so
    the frozen tangent is exact)."""
    w, alpha, beta, dt = 3.0, 0.4, 0.05, 0.1
    inertia = Inertia(scheme=scheme, mass_damping=alpha, stiffness_damping=beta)  # type: ignore[arg-type]
    got = _scalar_run(inertia, w * w, 1.0, dt, 60)
    lam = np.array([[0.0, 1.0], [-w * w, -(alpha + beta * w * w)]])
    eye = np.eye(2)
    amp = np.linalg.solve(eye - 0.5 * dt * lam, eye + 0.5 * dt * lam) if scheme == "newmark" \
        else np.linalg.inv(eye - dt * lam)
    z = np.array([1.0, 0.0])
    want = [z]
    for _ in range(60):
        z = amp @ z
        want.append(z)
    np.testing.assert_allclose(got, np.array(want), rtol=0.0, atol=1e-12)


def test_undamped_linear_newmark_conserves_energy_and_backward_euler_loses_its_factor() -> None:
    """Undamped and linear: Newmark keeps ``½v² + ½ω²x²`` to round-off (a few ε per step: ≤ 200 · 8ε
    relative over 200 steps, measured 7e-14); backward Euler multiplies it
    by exactly ``1/(1 + ω²Δt²)`` per step (its amplification is normal in the energy norm)."""
    w, dt = 2.0, 0.3
    nm = _scalar_run(Inertia(), w * w, 1.0, dt, 200)
    energy = 0.5 * nm[:, 1] ** 2 + 0.5 * w * w * nm[:, 0] ** 2
    assert np.max(np.abs(energy - energy[0])) <= 200 * 8 * np.finfo(float).eps * energy[0]
    be = _scalar_run(Inertia(scheme="backward_euler"), w * w, 1.0, dt, 20)
    energy = 0.5 * be[:, 1] ** 2 + 0.5 * w * w * be[:, 0] ** 2
    np.testing.assert_allclose(energy[1:] / energy[:-1], 1.0 / (1.0 + (w * dt) ** 2), rtol=1e-12)


def test_energy_error_on_a_nonlinear_oscillator_is_of_the_order_of_the_scheme() -> None:
    """Duffing ``ẍ + x + x³ = 0`` from rest at x = 1: the largest energy drift over a fixed time falls
    4× (Newmark, second order: the trapezoidal rule's ``Π'''d³/12`` per step) and 2× (backward
    Euler, first order) when Δt is halved; the next terms are ``O(Δt²)`` relative, ≤ 3 % here."""
    def drift(scheme: str, dt: float, t_end: float) -> float:
        z = _scalar_run(Inertia(scheme=scheme), 1.0, 1.0, dt, round(t_end / dt), cubic=1.0)  # type: ignore[arg-type]
        e = 0.5 * z[:, 1] ** 2 + 0.5 * z[:, 0] ** 2 + 0.25 * z[:, 0] ** 4
        return float(np.max(np.abs(e - e[0])))

    assert drift("newmark", 0.02, 5.0) / drift("newmark", 0.01, 5.0) == pytest.approx(4.0, abs=0.05)
    assert drift("backward_euler", 0.02, 1.0) / drift("backward_euler", 0.01, 1.0) == pytest.approx(2.0, abs=0.1)


# ---------------------------------------------------------------------------------- the belt
@pytest.fixture(scope="module")
def breathing() -> dict[str, object]:
    """The quasi-static answer on the enlarged cylinder: potential energy [J], positions, normals."""
    state, donned = MotionState.don(_band(), FABRIC, _cylinder(), **KW)
    frame = state.advance(_cylinder(1.0 + 4e-5), 1.0)
    assert frame.status == "converged"
    return {"energy": state.mechanical_energy()[1], "positions": frame.positions, "normals": frame.normals,
            "donned": donned}


def _breathe(inertia: Inertia, steps: int) -> tuple[MotionState, list[sf.WearingResult], np.ndarray]:
    state, _ = MotionState.don(_band(), FABRIC, _cylinder(), inertia=inertia, **KW)
    big = _cylinder(1.0 + 4e-5)
    frames, energy = [], []
    for n in range(1, steps + 1):
        frames.append(state.advance(big, n * DT))
        assert frames[-1].status == "converged"
        energy.append(sum(state.mechanical_energy()))
    return state, frames, np.array(energy)


def test_undamped_frictionless_newmark_conserves_the_belts_energy(breathing: dict[str, object]) -> None:
    """Kinetic + membrane + contact − external work stays constant over two periods of the breathing:
    the contact energy is quadratic in the gap on a facet and the membrane, the only non-quadratic
    part, holds 4e-4 of the stiffness, so the trapezoidal error ``Π'''d³/12`` is ~1e-8 of the
    oscillation energy; what remains is the Newton residual's work (residual floor ~1e-9 of the
    force scale): measured 4e-7 of the oscillation energy, asserted ≤ 1e-5."""
    _, frames, energy = _breathe(Inertia(), 40)
    oscillation = energy[0] - float(breathing["energy"])  # type: ignore[arg-type]
    assert oscillation > 0.0
    kinetic = np.array([f.info.kinetic_energy for f in frames])
    assert np.max(kinetic) > 0.5 * oscillation  # it does oscillate
    assert np.max(np.abs(energy - energy[0])) <= 1e-5 * oscillation


def test_backward_euler_damps_the_breathing_by_its_exact_factor(breathing: dict[str, object]) -> None:
    """Backward Euler multiplies the oscillation energy ``E − E_static`` by ``1/(1 + ω²Δt²)`` per step
    (0.910 at ω Δt = 0.314), with ω² = k/ρ up to the membrane's 4e-4 share: per step
    ``≤ 4e-4 · ω²Δt²/(1 + ω²Δt²) = 4e-5`` relative; asserted to 5e-4 over ten steps."""
    _, _, energy = _breathe(Inertia(scheme="backward_euler"), 11)
    oscillation = energy - float(breathing["energy"])  # type: ignore[arg-type]
    np.testing.assert_allclose(oscillation[1:] / oscillation[:-1], 1.0 / (1.0 + (OMEGA * DT) ** 2), rtol=5e-4)


@pytest.mark.parametrize("scheme", ["newmark", "backward_euler"])
def test_critical_damping_recovers_the_quasi_static_frame(breathing: dict[str, object], scheme: str) -> None:
    """Mass damping α = 2ω (critical for the breathing mode): the normal distance of the belt from the
    quasi-static frame follows the damped single oscillator of the same scheme (to 1e-3 of the jump:
    the membrane's 4e-4 share of ω²) and is below 1e-3 of the jump after 40 steps (two periods). The
    oscillator starts as the belt does, at rest with a = 0: the body jumps after t_0."""
    inertia = Inertia(scheme=scheme, mass_damping=2.0 * OMEGA)  # type: ignore[arg-type]
    _, frames, _ = _breathe(inertia, 40)
    x_qs, n_qs = np.asarray(breathing["positions"]), np.asarray(breathing["normals"])
    donned = breathing["donned"]
    assert isinstance(donned, sf.WearingResult)
    touching = donned.in_contact

    def distance(x: np.ndarray) -> float:
        return float(np.mean(np.einsum("ij,ij->i", x - x_qs, n_qs)[touching]))

    jump = distance(donned.positions)
    got = np.array([distance(f.positions) for f in frames]) / jump
    want = _scalar_run(inertia, OMEGA**2, 1.0, DT, 40, a0=0.0)[1:, 0]
    np.testing.assert_allclose(got, want, rtol=0.0, atol=1e-3)
    assert abs(got[-1]) <= 1e-3


def test_a_bisected_frame_is_two_time_steps_of_half_the_length(monkeypatch: pytest.MonkeyPatch) -> None:
    """A frame whose first attempt fails is solved as two steps of Δt/2 with the body halfway: the same
    state, velocity included, as two frames of Δt/2 on the interpolated body (to the solves' tolerance:
    the failed attempt leaves other search hints, so the iterates differ in round-off)."""
    big, small = _cylinder(1.0 + 4e-5), _cylinder()
    mid = small.with_vertices(0.5 * (small.vertices + big.vertices), check=False)
    two, _ = MotionState.don(_band(), FABRIC, small, inertia=Inertia(), **KW)
    two.advance(mid, 0.5 * DT)
    two.advance(big, DT)
    original = MotionState._attempt
    failed: list[bool] = []

    def attempt(self: MotionState, target: sf.TriangulatedBody):  # type: ignore[no-untyped-def]
        if not failed:
            failed.append(True)
            return "failed", self.positions.ravel().copy(), 1, [1.0]
        return original(self, target)

    one, _ = MotionState.don(_band(), FABRIC, small, inertia=Inertia(), **KW)
    monkeypatch.setattr(MotionState, "_attempt", attempt)
    frame = one.advance(big, DT)
    assert frame.info.bisections == 1 and failed
    # to the solves' tolerance (measured 2e-14 m against a motion of 5e-7 m); v = 2d/Δt' − v_n on steps of Δt/2
    tol = 1e-12
    np.testing.assert_allclose(one.positions, two.positions, rtol=0.0, atol=tol)
    np.testing.assert_allclose(one.velocity, two.velocity, rtol=0.0, atol=2 * 2 * tol / (0.5 * DT))
    assert float(np.max(np.abs(two.velocity))) > 1e3 * 2 * 2 * tol / (0.5 * DT)


@pytest.mark.slow
def test_a_body_at_rest_keeps_the_worn_belt_at_rest() -> None:
    """400 Newmark steps of 0.02 s on a cylinder that does not move, μ = 0.5: the donned equilibrium
    has no unbalanced force (the belt's weight is no load), so the belt stays: drift ≤ 1e-9 m."""
    body = _cylinder()
    res = sf.solve_motion(_band(), FABRIC, [body] * 401, times=0.02 * np.arange(401), friction=0.5,
                          element_size=H, height=-0.03, inertia=True)
    assert res.status == "completed"
    x0 = res.frames[0].positions
    assert max(float(np.max(np.abs(f.positions - x0))) for f in res.frames) <= 1e-9
    assert max(f.info.kinetic_energy for f in res.frames[1:]) <= 1e-20


def test_a_dynamic_run_resumes_with_its_velocity_and_never_mixes_with_a_quasi_static_one(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The velocity and acceleration are in the per-frame state: an interrupted Newmark run resumes
    where the uninterrupted one goes; the journal of a quasi-static run refuses a dynamic one."""
    bodies = [_cylinder()] + [_cylinder(1.0 + 4e-5)] * 4
    kw = dict(times=DT * np.arange(5), inertia=Inertia(), **KW)
    whole = sf.solve_motion(_band(), FABRIC, bodies, **kw)  # type: ignore[arg-type]
    path = tmp_path / "run.jsonl"
    original = MotionState.advance
    calls: list[float] = []

    def failing(self: MotionState, b: sf.TriangulatedBody, t: float) -> sf.WearingResult:
        calls.append(t)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return original(self, b, t)

    monkeypatch.setattr(MotionState, "advance", failing)
    with pytest.raises(KeyboardInterrupt):
        sf.solve_motion(_band(), FABRIC, bodies, journal=path, **kw)  # type: ignore[arg-type]
    monkeypatch.setattr(MotionState, "advance", original)
    resumed = sf.solve_motion(_band(), FABRIC, bodies, journal=path, **kw)  # type: ignore[arg-type]
    assert len(resumed.frames) == 5
    # frames 3 and 4 depend on the velocity of frame 2 (the belt is mid-swing)
    np.testing.assert_allclose(resumed.frames[-1].positions, whole.frames[-1].positions, rtol=0.0, atol=1e-13)
    assert resumed.frames[-1].info.kinetic_energy == pytest.approx(whole.frames[-1].info.kinetic_energy,
                                                                      rel=1e-9)
    with pytest.raises(sf.JournalMismatchError, match="inertia"):
        sf.solve_motion(_band(), FABRIC, bodies, journal=path, **{**kw, "inertia": False})  # type: ignore[arg-type]
    with pytest.raises(sf.JournalMismatchError, match="inertia"):
        sf.solve_motion(_band(), FABRIC, bodies, journal=path,  # type: ignore[arg-type]
                        **{**kw, "inertia": Inertia(scheme="backward_euler")})


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"scheme": "rk4"}, "scheme"),
    ({"scheme": 1}, "scheme"),
    ({"areal_density": 0.0}, "areal_density"),
    ({"areal_density": -0.2}, "areal_density"),
    ({"areal_density": float("nan")}, "areal_density"),
    ({"areal_density": "0.2"}, "areal_density"),
    ({"mass_damping": -1.0}, "mass_damping"),
    ({"mass_damping": float("inf")}, "mass_damping"),
    ({"stiffness_damping": -1e-3}, "stiffness_damping"),
    ({"stiffness_damping": True}, "stiffness_damping"),
])
def test_bad_inertia_fields_are_refused_naming_the_argument(kwargs: dict[str, object], name: str) -> None:
    with pytest.raises(sf.InvalidInputError, match=f"'{name}'"):
        Inertia(**kwargs)  # type: ignore[arg-type]


def test_bad_inertia_arguments_are_refused_before_any_solve(monkeypatch: pytest.MonkeyPatch) -> None:
    def no_solve(*args: object, **kwargs: object) -> None:
        raise AssertionError("a solve was started")

    monkeypatch.setattr(MotionState, "don", no_solve)
    for bad in ("newmark", 1, None, {"scheme": "newmark"}):
        with pytest.raises(sf.InvalidInputError, match=r"'inertia'.*True, False or an Inertia"):
            sf.solve_motion(_band(), FABRIC, [_cylinder()], times=[0.0], inertia=bad, **KW)  # type: ignore[arg-type]
    with pytest.raises(sf.InvalidInputError, match="'dt'"):
        Inertia().step(mass=np.ones(3), stiffness=None, x=np.zeros(3), v=np.zeros(3), a=np.zeros(3), dt=0.0)


def test_the_motion_command_takes_an_inertia_scheme(capsys: pytest.CaptureFixture[str]) -> None:
    from supportfem.cli import _parser

    assert _parser().parse_args(["motion", "--inertia", "backward_euler"]).inertia == "backward_euler"
    assert _parser().parse_args(["motion"]).inertia is None
    with pytest.raises(SystemExit):
        _parser().parse_args(["motion", "--inertia", "rk4"])
    assert "--inertia" in capsys.readouterr().err
