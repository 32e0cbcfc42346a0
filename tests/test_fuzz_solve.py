"""Property-based tests of :func:`solve_wearing`'s arguments (validation and tiny solves).

Every combination gives a result or a library error (an :class:`InvalidInputError` before any
solve, a :class:`ConvergenceError` from one); a result has no NaN, its status is one of the
documented ones, and a result labelled ``"converged"`` passed its residual test.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from _fuzz import anything, assert_finite, outcome, reals
from hypothesis import given, settings
from hypothesis import strategies as st

import supportfem as sf
from supportfem.design.mesh import MAX_PATTERN_ELEMENTS

CURVE = sf.TensileCurve(strain=[0.0, 0.1, 0.2, 0.3, 0.5], force_per_width=[0.0, 30.0, 70.0, 120.0, 260.0])
FABRIC = sf.Fabric.isotropic(CURVE, poisson=0.3)
BODY = sf.Cylinder(radius=0.15)
STATUSES = {"converged", "sliding", "no contact"}

#: each argument: mostly cheap valid values, sometimes anything
ARGS: dict[str, Any] = {
    "friction": st.one_of(st.floats(0.0, 1.0), st.floats(-1.0, 0.0)),
    "element_size": st.one_of(st.sampled_from([0.04, 0.05]), st.sampled_from([0.0, -0.01, 1e-6, 0.2])),
    "height": st.floats(-0.2, 0.2),
    "elastic_field": st.one_of(st.none(), st.builds(sf.ElasticField.uniform, st.floats(0.5, 2.0)), st.just("stiff")),
    "contact": st.one_of(st.none(), st.builds(sf.PenaltyContact, stiffness=st.floats(1e4, 1e8)),
                         st.builds(sf.SoftTissueContact), st.just(3.0)),
    "tangential_stiffness": st.one_of(st.none(), st.floats(1e3, 1e7), st.just(-1.0)),
    "continuation": st.one_of(st.none(), st.sampled_from([(1.0,), (0.1, 1.0), (0.5,), (), (1.0, 0.5)])),
    "donning": st.sampled_from(["held", "free", "sideways"]),
    "vertical": st.sampled_from([(0.0, 0.0, 1.0), (0.0, 0.0, 2.0), (0.0, 0.0, 0.0), (0.0, 1.0), (1.0, 0.0, 0.0)]),
    "load_steps": st.one_of(st.integers(1, 3), st.sampled_from([0, -1, 2.5])),
    "max_drift": st.one_of(st.none(), st.floats(0.01, 1.0), st.just(0.0)),
    "max_bisections": st.one_of(st.integers(0, 2), st.just(-1)),
    "slide_fraction": st.one_of(st.floats(0.0, 1.0), st.just(2.0)),
    "linear_solver": st.sampled_from(["superlu", "pyamg", "magic"]),
    "rtol": st.one_of(st.sampled_from([1e-10, 1e-8, 1e-6]), st.just(0.0), st.just(0.5)),
    "accept_rtol": st.one_of(st.sampled_from([1e-6, 1e-4]), st.just(1e-12)),
    "intermediate_rtol": st.one_of(st.sampled_from([1e-5, 1e-3]), st.just(0.0)),
    "max_iterations": st.one_of(st.integers(1, 40), st.just(0)),
    "coulomb_rtol": st.one_of(st.sampled_from([1e-6, 1e-4]), st.just(0.0)),
    "trust_radius": st.one_of(st.none(), st.floats(1e-3, 0.1), st.just(float("inf")), st.just(0.0)),
}


@st.composite
def solve_kwargs(draw: Any) -> dict[str, Any]:
    keys = draw(st.lists(st.sampled_from(sorted(ARGS)), max_size=4, unique=True))
    out = {k: draw(st.one_of(ARGS[k], ARGS[k], ARGS[k], anything)) for k in keys}
    out.setdefault("element_size", 0.04)
    return out


def _check_result(res: sf.WearingResult, kwargs: dict[str, Any]) -> None:
    assert res.status in STATUSES
    assert_finite(res.positions, res.pressure, res.contact_force, res.gap, res.element_tension,
                  res.element_stretch, res.current_area)
    if res.status == "converged":
        tol = max(kwargs.get("rtol", 1e-10), kwargs.get("accept_rtol", 1e-6), kwargs.get("coulomb_rtol", 1e-6))
        assert res.info.final_residual <= 10.0 * tol, res.info


@settings(max_examples=max(5, settings.default.max_examples // 2), deadline=20000)
@given(kwargs=solve_kwargs())
def test_solve_wearing_arguments(kwargs: dict[str, Any]) -> None:
    # a closed band only: an open strap clamped at one end and pulled at the other is a slow solve
    # (~50 s on the shared test machine), not a tiny one
    band = sf.Band(length=0.8, width=0.05)
    res = outcome(lambda: sf.solve_wearing(band, FABRIC, BODY, **kwargs))
    if res is not None:
        _check_result(res, kwargs)


@settings(max_examples=max(5, settings.default.max_examples // 2))
@given(band=st.one_of(st.just("band"), anything), fabric=st.one_of(st.just("fabric"), anything),
       body=st.one_of(st.just("body"), anything), initial=st.sampled_from([None, "nan", "shape", "junk"]),
       ends=st.sampled_from([None, (), ("clamp",), ("clamp", "load"), ("clamp", 3)]), open_band=st.booleans())
def test_solve_wearing_refuses_bad_objects(band: Any, fabric: Any, body: Any, initial: str | None,
                                           ends: tuple[Any, ...] | None, open_band: bool) -> None:
    """Wrong objects are refused before any solve (the one valid open-band case is skipped: slow)."""
    if open_band and ends == ("clamp", "load") and (band, fabric, body, initial) == ("band", "fabric", "body", None):
        return
    b = sf.Band(length=0.8, width=0.05, closed=not open_band) if band == "band" else band
    f = FABRIC if fabric == "fabric" else fabric
    y = BODY if body == "body" else body
    kwargs: dict[str, Any] = {"element_size": 0.04}
    if initial == "nan":
        kwargs["initial_positions"] = np.full((3, 3), np.nan)
    elif initial == "shape":
        kwargs["initial_positions"] = np.zeros((2, 2))
    elif initial == "junk":
        kwargs["initial_state"] = "junk"
    if ends is not None:
        kwargs["ends"] = tuple({"clamp": sf.Clamp(), "load": sf.EndLoad(force=1.0)}.get(e, e) for e in ends)
    bad = (band != "band" or fabric != "fabric" or body != "body" or initial is not None
           or (ends is not None) != open_band or (open_band and ends != ("clamp", "load")))
    res = outcome(lambda: sf.solve_wearing(b, f, y, **kwargs))
    if bad:
        assert res is None  # refused
    else:
        assert res is not None and res.status in STATUSES


@settings(max_examples=max(5, settings.default.max_examples // 2), deadline=10000)
@given(h=st.one_of(st.floats(1e-12, 5e-4), reals.filter(lambda x: not 5e-4 < x < 5e-3)), length=st.floats(0.3, 3.0),
       width=st.floats(0.02, 0.5))
def test_mesh_size_guard(h: float, length: float, width: float) -> None:
    """A mesh beyond the limit is refused at once, whatever the element size."""
    band = sf.Band(length=length, width=width)
    mesh = outcome(lambda: band.mesh(h))
    if mesh is not None:
        assert mesh.mesh.nelements <= MAX_PATTERN_ELEMENTS
        assert_finite(mesh.points)
