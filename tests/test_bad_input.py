"""Every public constructor and function validates its arguments with a clear InvalidInputError."""

from __future__ import annotations

import numpy as np
import pytest

import supportfem as sf

CURVE = sf.TensileCurve(strain=[0.0, 0.1, 0.2, 0.3, 0.5], force_per_width=[0.0, 30.0, 70.0, 120.0, 260.0])
FABRIC = sf.Fabric.isotropic(CURVE, poisson=0.3)


@pytest.mark.parametrize(
    ("strain", "force", "name"),
    [
        ([0.0, 0.2, 0.1, 0.3], [0, 1, 2, 3], "strain"),  # non-monotone
        ([0.0, 0.1, 0.2], [0, -1, 2], "force_per_width"),  # negative
        ([0.0, 0.1, np.nan], [0, 1, 2], "strain"),  # non-finite
        ([0.0, 0.1, 0.2], [0, 1, np.inf], "force_per_width"),
        ([0.0, 0.1], [0, 1], "strain"),  # too short
        ([0.0, 0.1, 0.2], [0, 2, 1], "force_per_width"),  # decreasing on a loading branch
        ([0.0, 0.1, 0.2], [0, 1], "force_per_width"),  # length mismatch
    ],
)
def test_bad_tensile_curves(strain: list[float], force: list[float], name: str) -> None:
    with pytest.raises(sf.InvalidInputError, match=f"'{name}'") as info:
        sf.TensileCurve(strain=strain, force_per_width=force)
    assert isinstance(info.value, ValueError)
    assert "Got" in str(info.value)


@pytest.mark.parametrize("poisson", [-1.0, 1.0, 1.5, float("nan")])
def test_bad_poisson(poisson: float) -> None:
    with pytest.raises(sf.InvalidInputError, match="'poisson'"):
        sf.Fabric.isotropic(CURVE, poisson=poisson)


@pytest.mark.parametrize(
    ("factory", "name"),
    [
        (lambda: sf.Cylinder(radius=0.0), "radius"),
        (lambda: sf.Cylinder(radius=-1.0), "radius"),
        (lambda: sf.EllipticCylinder(a=0.1, b=-0.1), "b"),
        (lambda: sf.Cone(radius_bottom=0.1, radius_top=0.1, height=0.0), "height"),
        (lambda: sf.Band(length=0.0, width=0.1), "length"),
        (lambda: sf.Band(length=1.0, width=-0.1), "width"),
        (lambda: sf.Band(length=1.0, width=float("inf")), "width"),
        (lambda: sf.PenaltyContact(stiffness=-1.0), "stiffness"),
        (lambda: sf.EndLoad(force=-1.0), "force"),
    ],
)
def test_bad_sizes(factory, name: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(sf.InvalidInputError, match=f"'{name}'"):
        factory()


def test_element_size_larger_than_width() -> None:
    with pytest.raises(sf.InvalidInputError, match="'element_size'"):
        sf.solve_wearing(sf.Band(length=0.9, width=0.05), FABRIC, sf.Cylinder(radius=0.15), element_size=0.06)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"friction": -0.1}, "friction"),
        ({"element_size": 0.0}, "element_size"),
        ({"height": float("nan")}, "height"),
        ({"initial_positions": np.full((3, 3), np.nan)}, "initial_positions"),
        ({"continuation": (0.1, 0.5)}, "continuation"),
        ({"linear_solver": "magic"}, "linear_solver"),
        ({"accept_rtol": 1e-12}, "accept_rtol"),
        ({"trust_radius": 0.0}, "trust_radius"),
        ({"trust_radius": float("nan")}, "trust_radius"),
    ],
)
def test_bad_solver_arguments(kwargs: dict[str, object], name: str) -> None:
    with pytest.raises(sf.InvalidInputError, match=f"'{name}'"):
        sf.solve_wearing(sf.Band(length=0.9, width=0.05), FABRIC, sf.Cylinder(radius=0.15), **kwargs)  # type: ignore[arg-type]


def test_non_finite_body_query() -> None:
    with pytest.raises(sf.InvalidInputError, match="'points'"):
        sf.Cylinder(radius=0.1).query(np.array([[0.0, np.nan, 0.0]]))


def test_wrong_types() -> None:
    with pytest.raises(sf.InvalidInputError, match="'fabric'"):
        sf.solve_wearing(sf.Band(length=0.9, width=0.05), "power net", sf.Cylinder(radius=0.15))  # type: ignore[arg-type]
    with pytest.raises(sf.InvalidInputError, match="'body'"):
        sf.solve_wearing(sf.Band(length=0.9, width=0.05), FABRIC, object())  # type: ignore[arg-type]
