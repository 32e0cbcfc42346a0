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


# ---------------------------------------------------------------------------- guards (issue 13, item 5)
def test_mesh_size_is_checked_before_meshing() -> None:
    from supportfem.design.mesh import MAX_PATTERN_ELEMENTS

    band = sf.Band(length=0.85, width=0.10)
    with pytest.raises(sf.InvalidInputError, match="'element_size'") as info:
        band.mesh(1e-4)
    text = str(info.value)
    assert "17,000,000 triangles" in text  # 2 × 8500 × 1000, the estimate
    assert "272 GB" in text and f"{MAX_PATTERN_ELEMENTS:,}" in text
    assert "Use element_size >= 0.00058 m" in text  # the hint: sqrt(2 L W / limit)
    with pytest.raises(sf.InvalidInputError, match=r"'element_size'.*triangles"):
        sf.BeltPattern().mesh(1e-4)
    with pytest.raises(sf.InvalidInputError, match="more than 1e308 triangles"):
        band.mesh(1e-320)


def test_mesh_size_guard_reaches_solve_wearing() -> None:
    # refused at once, before any placement or assembly
    with pytest.raises(sf.InvalidInputError, match=r"'element_size'.*triangles.*GB"):
        sf.solve_wearing(sf.Band(length=0.85, width=0.10), FABRIC, sf.Cylinder(radius=0.15), element_size=1e-4)
    with pytest.raises(sf.InvalidInputError, match=r"'element_size'.*triangles"):
        sf.solve_wearing(sf.BeltPattern(), FABRIC, sf.Cylinder(radius=0.15), element_size=1e-4)


def test_mesh_size_limit_keeps_the_fine_meshes() -> None:
    from supportfem.design.mesh import MAX_PATTERN_ELEMENTS

    # the finest mesh of the verification report (2 mm) stays well inside the limit
    assert sf.Band(length=0.85, width=0.15).mesh(0.002).mesh.nelements < MAX_PATTERN_ELEMENTS / 5


def test_percent_strains_are_refused_with_a_hint() -> None:
    strain_pct = np.linspace(0.0, 50.0, 11)
    force = 200.0 * (strain_pct / 50.0) ** 1.5
    with pytest.raises(sf.InvalidInputError, match=r"'strain'.*at most 5.*Got 'strains up to 50'.*percentages"):
        sf.TensileCurve(strain_pct, force)
    with pytest.raises(sf.InvalidInputError, match=r"'strain'.*strain of 50 with strain_unit='fraction'.*"
                       r"strain_unit='%'"):
        sf.TensileCurve.from_arrays(force, specimen_width=0.05, strain=strain_pct, branch="loading")
    with pytest.raises(sf.InvalidInputError, match=r"'extension'.*gauge_length.*metres"):
        sf.TensileCurve.from_arrays(force, specimen_width=0.05, extension=strain_pct, extension_unit="m",
                                    gauge_length=0.1, branch="loading")
    ok = sf.TensileCurve.from_arrays(force, specimen_width=0.05, strain=strain_pct, strain_unit="%", branch="loading")
    assert ok.strain[-1] == pytest.approx(0.5)


def test_percent_strains_in_a_csv_given_as_fractions(tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "pct.csv"
    path.write_text("strain,force\n" + "".join(f"{e:g},{0.02 * e**1.5:g}\n" for e in range(0, 55, 5)))
    with pytest.raises(sf.InvalidInputError, match=r"file line 12.*strain_unit='%'"):
        sf.TensileCurve.from_csv(path, force_column="force", strain_column="strain", strain_unit="fraction",
                                 specimen_width=0.05, branch="loading")


def test_unknown_fabric_name_lists_close_names() -> None:
    with pytest.raises(sf.UnknownNameError, match=r"'Power Net'.*Did you mean 'power_net'") as info:
        sf.FABRICS["Power Net"]
    err = info.value
    assert isinstance(err, KeyError) and isinstance(err, sf.SupportFemError)
    assert err.close[0] == "power_net" and err.name == "Power Net"
    assert str(err).startswith("No library fabric")  # the message itself, not KeyError's repr
    assert sf.FABRICS[err.close[0]].name == "power_net"  # the suggested name works
    with pytest.raises(sf.UnknownNameError, match=r"'spacer'.*'spacer_fabric'"):
        sf.FABRICS["spacer"]
    assert sf.FABRICS.get("Power Net") is None  # Mapping semantics unchanged
    with pytest.raises(sf.InvalidInputError, match=r"'name'.*Did you mean 'power_net'"):
        sf.library_fabric("Power-Net")


def _ellipsoid_file(tmp_path, name: str, **kwargs):  # type: ignore[no-untyped-def]
    import meshio

    body = sf.TriangulatedBody.ellipsoid(0.15, 0.12, 0.30, 3)
    path = tmp_path / name
    meshio.write_points_cells(path, body.vertices, [("triangle", body.triangles.astype(np.int32))], **kwargs)
    return path


@pytest.mark.parametrize("binary", [True, False])
@pytest.mark.parametrize("fraction", [0.2, 0.6, 0.97])
def test_truncated_ply_is_reported_as_truncated(tmp_path, binary: bool, fraction: float) -> None:  # type: ignore[no-untyped-def]
    path = _ellipsoid_file(tmp_path, "body.ply", binary=binary)
    data = path.read_bytes()
    cut = tmp_path / "cut.ply"
    cut.write_bytes(data[: int(fraction * len(data))])
    with pytest.raises(sf.MeshReadError, match=r"truncated.*header declares 92 vertices, 180 faces") as info:
        sf.read_body(cut)
    assert "IndexError" not in str(info.value) and "cut.ply" in str(info.value)
    assert sf.read_body(path).n_triangles == 180  # the whole file reads


def test_truncated_header_and_other_formats(tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = _ellipsoid_file(tmp_path, "body.ply", binary=False)
    head = path.read_bytes()[:60]
    (tmp_path / "head.ply").write_bytes(head)
    with pytest.raises(sf.MeshReadError, match="end_header"):
        sf.read_body(tmp_path / "head.ply")
    body = sf.TriangulatedBody.ellipsoid(0.15, 0.12, 0.30, 3)
    for name, kwargs, pattern in (("b.stl", {"binary": True}, "binary STL.*truncated.*180 facets"),
                                  ("a.stl", {}, "endsolid.*truncated"),
                                  ("b.obj", {}, "truncated: its last"),
                                  ("b.vtu", {}, "VTKFile.*truncated")):
        full = tmp_path / name
        sf.write_body(body, full, **kwargs)
        data = full.read_bytes()
        (tmp_path / f"cut_{name}").write_bytes(data[: len(data) // 2 + 7])
        with pytest.raises(sf.MeshReadError, match=pattern):
            sf.read_body(tmp_path / f"cut_{name}")
        assert sf.read_body(full).n_triangles == 180


def test_open_tetrahedron_is_reported_as_open(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import meshio

    v = np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0], [0.0, 0.3, 0.0], [0.0, 0.0, 0.3]])
    t = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2]], dtype=np.int32)  # the face (1, 2, 3) is missing
    meshio.write_points_cells(tmp_path / "tet.ply", v, [("triangle", t)])
    for check in (True, False):
        with pytest.raises(sf.MeshReadError, match=r"open surface \(3 boundary edges") as info:
            sf.read_body(tmp_path / "tet.ply", check=check)
        assert "m >= 4" not in str(info.value)
    closed = np.vstack([t, [[1, 2, 3]]])
    meshio.write_points_cells(tmp_path / "closed.ply", v, [("triangle", closed)])
    assert sf.read_body(tmp_path / "closed.ply").n_triangles == 4


def test_csv_column_index_beyond_the_file(tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "two.csv"
    path.write_text("strain,force\n0,0\n10,1\n20,3\n30,6\n")
    with pytest.raises(sf.InvalidInputError, match=r"'force_column'.*index 7.*2 column\(s\)") as info:
        sf.TensileCurve.from_csv(path, force_column=7, strain_column=0, specimen_width=0.05, branch="loading")
    assert "NaN" not in str(info.value)
    with pytest.raises(sf.InvalidInputError, match=r"'strain_column'.*index 2"):
        sf.TensileCurve.from_csv(path, force_column="force", strain_column=2, specimen_width=0.05, branch="loading")
    curve = sf.TensileCurve.from_csv(path, force_column=1, strain_column=0, specimen_width=0.05, branch="loading")
    assert curve.force_per_width[-1] == pytest.approx(6.0 / 0.05)


# ---------------------------------------------------------------------------- found by the fuzz tests
SOFT = sf.TensileCurve(strain=[0.0, 0.2, 0.4, 0.6], force_per_width=[0.0, 20.0, 50.0, 100.0])


@pytest.mark.parametrize(
    ("factory", "name"),
    [
        (lambda: sf.Fabric.orthotropic(CURVE, SOFT, wrinkle_smoothing=1.5e-230), "wrinkle_smoothing"),
        (lambda: sf.TensileCurve([0.0, 2.6e-216, 0.5], [0.0, 1.0, 1.0]), "strain"),
        (lambda: sf.TensileCurve([0.0, 0.1, 0.2], [0.0, 1e307, 1.7e308]), "force_per_width"),
        (lambda: sf.TriangulatedBody.cylinder(1.0, 1e300, 5, 2, False), "vertices"),
        (lambda: sf.EllipticCylinder(a=0.1, b=1e-300), "b"),
        (lambda: sf.Cone(radius_bottom=0.1, radius_top=1e10, height=1e-300), "radius_top"),
        (lambda: sf.ElasticField.zones([0.1, 0.2], [1.0, 1.0, 1.3e154], length=0.85), "levels"),
        (lambda: sf.ManufacturingLimits().check_levels(np.array([]), "levels"), "levels"),
        (lambda: sf.ManufacturingLimits().check_levels(np.array([1.0, np.nan]), "levels"), "levels"),
        (lambda: sf.solve_wearing(sf.Band(length=0.8, width=0.05), FABRIC, sf.Cylinder(radius=0.15),
                                  element_size=0.04, continuation=0.0), "continuation"),
        (lambda: sf.solve_wearing(sf.Band(length=0.8, width=0.05), FABRIC, sf.Cylinder(radius=0.15),
                                  element_size=0.04, elastic_field="stiff"), "elastic_field"),
        (lambda: sf.solve_wearing(sf.Band(length=0.8, width=0.05), FABRIC, sf.Cylinder(radius=0.15),
                                  element_size=0.04, contact=3.0), "contact"),
        (lambda: sf.solve_wearing(sf.Band(length=0.8, width=0.05), FABRIC, sf.Cylinder(radius=0.15),
                                  element_size=0.04, intermediate_rtol=None), "intermediate_rtol"),
    ],
)
def test_fuzz_found_inputs_are_refused(factory, name: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(sf.InvalidInputError, match=f"'{name}'"):
        factory()


def test_fuzz_found_queries_are_finite(tmp_path) -> None:  # type: ignore[no-untyped-def]
    axis = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.3]])
    for body in (sf.EllipticCylinder(a=0.1, b=0.1), sf.Cone(radius_bottom=1.0, radius_top=1.0, height=1.0)):
        q = body.query(axis)
        assert np.all(np.isfinite(q.gap)) and np.all(np.isfinite(q.hessian))
        np.testing.assert_allclose(np.linalg.norm(q.normal, axis=1), 1.0)
    # a damaged binary PLY whose vertex became ~1e300
    body = sf.TriangulatedBody.ellipsoid(0.15, 0.12, 0.30, 2)
    import meshio

    meshio.write_points_cells(tmp_path / "b.ply", body.vertices, [("triangle", body.triangles.astype(np.int32))],
                              binary=True)
    data = bytearray((tmp_path / "b.ply").read_bytes())
    start = data.index(b"end_header\n") + len(b"end_header\n")
    data[start: start + 8] = np.array([1e300]).tobytes()
    (tmp_path / "bad.ply").write_bytes(bytes(data))
    with pytest.raises(sf.MeshReadError, match="corrupt"):
        sf.read_body(tmp_path / "bad.ply", check=False)
