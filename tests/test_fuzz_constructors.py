"""Property-based tests of the public constructors: a valid object or a library error.

Every input — NaN, inf, negative, huge, wrong type, wrong shape — must give either a valid object
(whose derived quantities are finite) or a :class:`supportfem.SupportFemError` subclass; never a
raw numpy/scipy exception, a ``SystemExit``, a hang (the profile's deadline) or a silent NaN.
The number of examples comes from the hypothesis profile of ``tests/conftest.py``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from _fuzz import anything, assert_finite, examples, outcome, reals, sizes
from hypothesis import given
from hypothesis import strategies as st

import supportfem as sf
from supportfem.design.pattern import pattern_length_for

CURVE = sf.TensileCurve(strain=[0.0, 0.1, 0.2, 0.3, 0.5], force_per_width=[0.0, 30.0, 70.0, 120.0, 260.0])
SOFT = sf.TensileCurve(strain=[0.0, 0.2, 0.4, 0.6], force_per_width=[0.0, 20.0, 50.0, 100.0])


@st.composite
def curve_points(draw: Any) -> tuple[list[float], list[float]]:
    """Mostly plausible (0, 0)-starting increasing curves, with the occasional bad point."""
    n = draw(st.integers(0, 7))
    step = st.one_of(st.floats(1e-6, 0.5), st.floats(1e-6, 0.5), st.floats(1e-6, 0.5), reals)
    first = draw(st.sampled_from([0.0, 0.0, 0.0, 0.0, 1e-3, -0.1, float("nan")]))
    strain = list(np.cumsum([first, *draw(st.lists(step, min_size=n, max_size=n))]))
    rise = st.one_of(st.floats(0.0, 300.0), st.floats(0.0, 300.0), st.floats(0.0, 300.0), reals)
    force = list(np.cumsum([draw(st.sampled_from([0.0, 0.0, 0.0, 1.0])),
                            *draw(st.lists(rise, min_size=n, max_size=n))]))
    if draw(st.booleans()) and draw(st.booleans()):
        force = force[:-1]  # length mismatch
    return strain, force


def _check_curve(curve: sf.TensileCurve) -> None:
    eps = np.linspace(0.0, curve.max_strain, 9)
    assert_finite(curve.force(eps), curve.stiffness(eps), curve.energy(eps), curve.initial_modulus)
    assert curve.force(np.array([0.0]))[0] == 0.0
    assert np.all(np.diff(curve.force(eps)) >= -1e-9 * float(curve.force(eps).max()))


@examples(2.0)
@given(points=curve_points(), branch=st.sampled_from(["loading", "unloading", "sideways"]),
       extrapolation=st.sampled_from(["linear", "raise", 3]), residual=st.one_of(st.just(0.0), reals),
       relaxation=st.one_of(st.just(0.0), st.floats(-1.0, 1.5), reals), transverse=st.booleans())
def test_tensile_curve(points: tuple[list[float], list[float]], branch: str, extrapolation: Any, residual: float,
                       relaxation: float, transverse: bool) -> None:
    strain, force = points
    kwargs: dict[str, Any] = {"branch": branch, "extrapolation": extrapolation, "residual_strain": residual,
                              "relaxation": relaxation}
    if transverse:
        kwargs["transverse_strain"] = [-0.3 * e for e in strain]
    curve = outcome(lambda: sf.TensileCurve(strain, force, **kwargs))
    if curve is not None:
        _check_curve(curve)
        if curve.transverse_strain is not None and len(curve.strain) >= 2:
            nu = outcome(curve.poisson_ratio)
            assert nu is None or np.isfinite(nu)


@examples(1.0)
@given(points=curve_points(), width=sizes, unit=st.sampled_from(["%", "fraction", "permil"]),
       force_unit=st.sampled_from(["N", "cN", "kN", "stone"]), cycle=st.one_of(st.none(), st.integers(-1, 3)),
       branch=st.sampled_from(["loading", "unloading"]))
def test_curve_from_arrays(points: tuple[list[float], list[float]], width: float, unit: str, force_unit: str,
                           cycle: int | None, branch: str) -> None:
    strain, force = points
    if len(strain) == len(force):
        # a loading then an unloading branch (a cycle), as a tester records it
        strain, force = strain + strain[-2::-1], force + [0.7 * f for f in force[-2::-1]]
    curve = outcome(lambda: sf.TensileCurve.from_arrays(force, specimen_width=width, strain=strain, strain_unit=unit,
                                                        force_unit=force_unit, cycle=cycle, branch=branch))
    if curve is not None:
        _check_curve(curve)


@st.composite
def cauchy_green(draw: Any) -> np.ndarray:
    """(n, 3) plausible (C11, C22, C12): stretches 0.5–2, shear angle up to ~60°."""
    n = draw(st.integers(1, 6))
    l1 = np.array(draw(st.lists(st.floats(0.5, 2.0), min_size=n, max_size=n)))
    l2 = np.array(draw(st.lists(st.floats(0.5, 2.0), min_size=n, max_size=n)))
    cos = np.array(draw(st.lists(st.floats(-0.85, 0.85), min_size=n, max_size=n)))
    return np.stack([l1 * l1, l2 * l2, l1 * l2 * cos], axis=1)


def _check_law(law: Any, c: np.ndarray) -> None:
    w, dw, ddw = law.energy_derivatives(c)
    assert_finite(w, dw, ddw, law.reference_modulus)
    assert law.reference_modulus > 0.0
    assert np.asarray(law.state(c)).shape == (len(c),)


@examples(1.5)
@given(poisson=st.one_of(st.floats(-1.2, 1.2), reals), residual=st.one_of(st.just(1e-3), reals),
       density=st.one_of(st.just(0.2), reals), thickness=st.one_of(st.just(1e-3), reals),
       friction=st.one_of(st.just(0.4), reals), name=anything, c=cauchy_green())
def test_fabric_isotropic(poisson: float, residual: float, density: float, thickness: float, friction: float,
                          name: Any, c: np.ndarray) -> None:
    fab = outcome(lambda: sf.Fabric.isotropic(CURVE, poisson=poisson, residual_stiffness=residual, name=name,
                                              areal_density=density, thickness=thickness, skin_friction=friction))
    if fab is not None:
        _check_law(fab.law, c)


@examples(1.5)
@given(shear=st.one_of(st.none(), st.just(SOFT), st.floats(-10.0, 500.0), reals),
       poisson=st.one_of(st.none(), st.floats(-1.2, 1.2), st.tuples(st.floats(-1.2, 1.2), st.floats(-1.2, 1.2)),
                         reals, st.tuples(reals, reals)),
       orientation=st.one_of(st.just(0.0), st.floats(-7.0, 7.0), reals),
       smoothing=st.one_of(st.just(1e-3), reals), swap=st.booleans(), c=cauchy_green())
def test_fabric_orthotropic(shear: Any, poisson: Any, orientation: float, smoothing: float, swap: bool,
                            c: np.ndarray) -> None:
    wale, course = (SOFT, CURVE) if swap else (CURVE, SOFT)
    fab = outcome(lambda: sf.Fabric.orthotropic(wale, course, shear=shear, poisson=poisson, orientation=orientation,
                                                wrinkle_smoothing=smoothing))
    if fab is not None:
        _check_law(fab.law, c)


points3 = st.lists(st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), st.floats(-1.0, 2.0)), min_size=1,
                   max_size=5)


def _check_query(body: Any, pts: list[tuple[float, float, float]]) -> None:
    q = body.query(np.array(pts, dtype=float))
    assert_finite(q.gap, q.normal, q.closest)
    assert np.allclose(np.linalg.norm(q.normal, axis=1), 1.0)
    if q.hessian is not None:
        assert_finite(q.hessian)


@examples(2.0)
@given(kind=st.sampled_from(["cylinder", "elliptic", "cone"]), a=sizes, b=sizes, c=sizes, pts=points3,
       on_axis=st.booleans())
def test_analytic_bodies(kind: str, a: float, b: float, c: float, pts: list[tuple[float, float, float]],
                         on_axis: bool) -> None:
    def build() -> Any:
        if kind == "cylinder":
            return sf.Cylinder(radius=a)
        if kind == "elliptic":
            return sf.EllipticCylinder(a=a, b=b)
        return sf.Cone(radius_bottom=a, radius_top=b, height=c)

    body = outcome(build)
    if body is None:
        return
    if on_axis:
        pts = [*pts, (0.0, 0.0, 0.3)]
    _check_query(body, pts)
    section = outcome(lambda: body.cross_section(0.1, 16))
    if section is not None:
        assert_finite(section)
    # bad query points are refused
    assert outcome(lambda: body.query(np.array([[np.nan, 0.0, 0.0]]))) is None


@st.composite
def meshes(draw: Any) -> tuple[Any, Any]:
    """A small closed ellipsoid mesh, damaged (or not) in one of several ways."""
    base = sf.TriangulatedBody.ellipsoid(0.15, 0.12, 0.3, 1)
    v, t = np.array(base.vertices), np.array(base.triangles)
    how = draw(st.sampled_from(["none", "drop", "flip", "nan", "index", "duplicate", "collapse", "shape",
                                "float_index", "empty", "random"]))
    if how == "drop":
        t = t[draw(st.integers(1, len(t) - 1)):]
    elif how == "flip":
        k = draw(st.integers(0, len(t) - 1))
        t[k] = t[k, ::-1]
    elif how == "nan":
        v[draw(st.integers(0, len(v) - 1)), draw(st.integers(0, 2))] = draw(st.sampled_from([np.nan, np.inf]))
    elif how == "index":
        t[draw(st.integers(0, len(t) - 1)), 0] = draw(st.sampled_from([-1, len(v), 10**12]))
    elif how == "duplicate":
        t = np.vstack([t, t[:draw(st.integers(1, 3))]])
    elif how == "collapse":
        k = draw(st.integers(0, len(t) - 1))
        v[t[k, 1]] = v[t[k, 0]]
    elif how == "shape":
        return v[:, :2], t
    elif how == "float_index":
        return v, t.astype(float) + draw(st.sampled_from([0.0, 0.5]))
    elif how == "empty":
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=int)
    elif how == "random":
        n = draw(st.integers(0, 8))
        v = np.array(draw(st.lists(st.tuples(reals, reals, reals), min_size=n, max_size=n)), dtype=float).reshape(-1, 3)
        m = draw(st.integers(0, 6))
        t = np.array(draw(st.lists(st.tuples(st.integers(-1, 8), st.integers(-1, 8), st.integers(-1, 8)),
                                   min_size=m, max_size=m)), dtype=int).reshape(-1, 3)
    return v, t


@examples(2.0)
@given(mesh=meshes(), check=st.booleans(), thickness=st.sampled_from([None, 0.01, -0.01, np.nan]),
       crease=st.one_of(st.just(60.0), reals), phong=st.one_of(st.just(0.5), reals), pts=points3)
def test_triangulated_body(mesh: tuple[Any, Any], check: bool, thickness: Any, crease: float, phong: float,
                           pts: list[tuple[float, float, float]]) -> None:
    v, t = mesh
    tt = None if thickness is None else np.full(len(v), thickness)
    body = outcome(lambda: sf.TriangulatedBody(v, t, check=check, tissue_thickness=tt, crease_angle=crease,
                                               phong_factor=phong))
    if body is None or not check:
        return
    assert body.volume() > 0.0 and np.isfinite(body.area())
    _check_query(body, pts)


@examples(1.0)
@given(kind=st.sampled_from(["ellipsoid", "cylinder"]), a=sizes, b=sizes, c=sizes,
       n=st.one_of(st.integers(-1, 3), st.sampled_from([2.5, None, True])), capped=st.booleans())
def test_triangulated_factories(kind: str, a: float, b: float, c: float, n: Any, capped: bool) -> None:
    def build() -> sf.TriangulatedBody:
        if kind == "ellipsoid":
            return sf.TriangulatedBody.ellipsoid(a, b, c, n)
        return sf.TriangulatedBody.cylinder(a, b, n if not isinstance(n, int) else n + 3, 2, capped)

    body = outcome(build)
    if body is not None:
        assert_finite(body.vertices, body.face_areas)


@examples(0.6)
@given(week=st.one_of(st.floats(15.0, 45.0), reals), height=st.one_of(st.floats(1.4, 1.9), reals),
       mass=st.one_of(st.floats(40.0, 100.0), reals),
       resolution=st.one_of(st.floats(0.03, 0.05), st.sampled_from([0.0, -0.01, 1e-5, 0.06, np.nan, np.inf])))
def test_pregnant_torso(week: float, height: float, mass: float, resolution: float) -> None:
    torso = outcome(lambda: sf.PregnantTorso(week, height, mass, resolution=resolution))
    if torso is not None:
        assert_finite(torso.vertices)
        assert torso.tissue_thickness is not None
        assert_finite(torso.tissue_thickness)
        assert torso.volume() > 0.0


POSTURE_FIELDS = sf.PostureState.field_names()


@examples(1.5)
@given(values=st.lists(st.one_of(st.floats(-2.0, 2.0), reals, st.integers(-3, 3), st.none()),
                       min_size=len(POSTURE_FIELDS), max_size=len(POSTURE_FIELDS)),
       name=st.sampled_from(["standing", "walking", "turning", "sitting", "lying"]),
       option=st.one_of(st.none(), st.tuples(st.sampled_from(["phase", "angle", "speed"]), reals)))
def test_posture_state(values: list[Any], name: str, option: tuple[str, float] | None) -> None:
    state = outcome(lambda: sf.PostureState(**dict(zip(POSTURE_FIELDS, values, strict=True))))
    if state is not None:
        checked = outcome(state.check_range)
        for s in (state, 2.0 * state, state - state):
            assert_finite([getattr(s, f) for f in POSTURE_FIELDS])
        if checked is not None:
            assert_finite([getattr(checked, f) for f in POSTURE_FIELDS])
    opts = {} if option is None else {option[0]: option[1]}
    named = outcome(lambda: sf.posture_state(name, **opts))
    if named is not None:
        assert_finite([getattr(named, f) for f in POSTURE_FIELDS])


BELT_FIELDS = {
    "length": st.floats(0.3, 1.5), "front_width": st.floats(0.03, 0.25), "side_width": st.floats(0.03, 0.2),
    "back_width": st.floats(0.03, 0.2), "dip_angle_deg": st.floats(-5.0, 50.0), "front_fraction": st.floats(0.0, 1.0),
    "side_fraction": st.floats(0.0, 0.5), "transition_fraction": st.floats(0.0, 0.3),
    "closure": st.sampled_from(["loop", "hook_and_loop", "zip"]), "overlap": st.floats(0.0, 0.3),
    "closure_position": st.sampled_from(["front", "back"]), "closure_stiffness": st.floats(0.0, 4.0),
}


@st.composite
def belt_kwargs(draw: Any) -> dict[str, Any]:
    keys = draw(st.lists(st.sampled_from(sorted(BELT_FIELDS)), max_size=5, unique=True))
    return {k: draw(st.one_of(BELT_FIELDS[k], BELT_FIELDS[k], reals, anything)) for k in keys}


@examples(1.5)
@given(kwargs=belt_kwargs(), h=st.one_of(st.floats(0.01, 0.1), sizes))
def test_belt_pattern(kwargs: dict[str, Any], h: float) -> None:
    pattern = outcome(lambda: sf.BeltPattern(**kwargs))
    if pattern is None:
        return
    assert pattern.area() > 0.0
    assert_finite(pattern.area(), list(pattern.zone_areas().values()), pattern.breakpoints())
    mesh = outcome(lambda: pattern.mesh(h))
    if mesh is not None:
        assert_finite(mesh.points)
        areas = mesh.mesh.p[:, mesh.mesh.t]
        assert mesh.mesh.nelements > 0 and np.all(np.isfinite(areas))


@examples(1.0)
@given(girth=sizes, prestretch=st.one_of(st.floats(-0.5, 1.5), reals), kwargs=belt_kwargs())
def test_belt_pattern_for_body(girth: float, prestretch: float, kwargs: dict[str, Any]) -> None:
    kwargs.pop("length", None)
    pattern = outcome(lambda: sf.BeltPattern.for_body(girth, prestretch=prestretch, **kwargs))
    if pattern is not None:
        assert pattern.loop_length == pattern_length_for(girth, prestretch)


@examples(1.5)
@given(family=st.sampled_from(["uniform", "zones", "bspline", "radial"]),
       alpha=st.lists(st.one_of(st.floats(0.1, 3.0), st.floats(0.1, 3.0), reals), max_size=6),
       two_d=st.booleans(), length=st.one_of(st.just(0.85), sizes), width=st.one_of(st.just(0.15), sizes),
       degree=st.one_of(st.integers(-1, 6), st.just(2.5)), periodic=st.one_of(st.booleans(), st.just(1)),
       radius=st.one_of(st.none(), sizes, st.tuples(sizes, sizes)),
       uv=st.lists(st.tuples(st.floats(-1.0, 2.0), st.floats(-0.2, 0.2)), min_size=1, max_size=5))
def test_elastic_field(family: str, alpha: list[float], two_d: bool, length: float, width: float, degree: Any,
                       periodic: Any, radius: Any, uv: list[tuple[float, float]]) -> None:
    a: Any = np.array(alpha, dtype=float)
    if two_d and len(a) >= 4:
        a = a[: 2 * (len(a) // 2)].reshape(-1, 2)

    def build() -> sf.ElasticField:
        if family == "uniform":
            return sf.ElasticField.uniform(alpha[0] if alpha else 1.0)
        if family == "zones":
            breaks = np.cumsum(np.full(max(len(alpha) - 1, 0), 0.1))
            return sf.ElasticField.zones(breaks, a, length=length, periodic=periodic)
        if family == "bspline":
            return sf.ElasticField.bspline(a, length=length, width=width, degree=degree, periodic=periodic)
        return sf.ElasticField.radial(a, length=length, width=width, radius=radius, periodic=periodic)

    field = outcome(build)
    if field is None:
        return
    levels = outcome(lambda: field.evaluate(np.array(uv, dtype=float)))  # (refused outside the band)
    if levels is not None:
        assert_finite(levels)
    assert_finite(field.roughness(), field.max_jump())
    assert outcome(lambda: field.evaluate(np.array([[np.nan, 0.0]]))) is None
    other = outcome(lambda: field.with_coefficients(np.full(field.n_coefficients, np.nan)))
    assert other is None


@examples(1.5)
@given(lo=st.one_of(st.floats(-0.5, 3.0), reals), hi=st.one_of(st.floats(-0.5, 3.0), reals),
       delta=st.one_of(st.floats(-0.1, 1.0), reals),
       levels=st.lists(st.one_of(st.floats(0.0, 3.0), reals), max_size=5))
def test_manufacturing_limits(lo: float, hi: float, delta: float, levels: list[float]) -> None:
    limits = outcome(lambda: sf.ManufacturingLimits(alpha_min=lo, alpha_max=hi, delta=delta))
    if limits is None:
        return
    assert 0.0 < limits.alpha_min < limits.alpha_max and limits.delta > 0.0
    verdict = outcome(lambda: (limits.check_levels(np.array(levels, dtype=float), "levels"), "accepted")[1])
    ok = len(levels) > 0 and all(np.isfinite(levels)) and all(
        limits.alpha_min - 1e-12 <= x <= limits.alpha_max + 1e-12 for x in levels)
    assert (verdict == "accepted") == ok  # accepted exactly when every level is a finite number within bounds
