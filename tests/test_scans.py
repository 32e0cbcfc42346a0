"""Reading / writing body scans, malformed files, alignment and regions."""

from __future__ import annotations

import struct
from collections.abc import Callable
from pathlib import Path

import meshio
import numpy as np
import pytest
from scipy.spatial import cKDTree

from supportfem.bodies.scans import align_scan, define_region, principal_axes, read_body, write_body
from supportfem.bodies.triangulated import TriangulatedBody
from supportfem.errors import InvalidInputError, MeshReadError


@pytest.fixture(scope="module")
def torso() -> TriangulatedBody:
    return TriangulatedBody.ellipsoid(0.16, 0.12, 0.30, 8, name="torso")


def _triangle_set(body: TriangulatedBody, order: np.ndarray | None = None) -> set[tuple[int, int, int]]:
    """Triangles as cyclically normalised tuples (orientation kept), optionally renumbered."""
    t = body.triangles if order is None else order[body.triangles]
    out = set()
    for a, b, c in t.tolist():
        k = min(range(3), key=lambda i: (a, b, c)[i])
        tri = (a, b, c)[k:] + (a, b, c)[:k]
        out.add((tri[0], tri[1], tri[2]))
    return out


@pytest.mark.parametrize(
    ("ext", "kwargs", "tol"),
    [("stl", {}, 1e-9), ("obj", {}, 0.0), ("ply", {}, 0.0), ("vtu", {}, 0.0), ("stl", {"binary": True}, 3e-8)],
)
def test_round_trip_gives_the_same_surface(
    torso: TriangulatedBody, tmp_path: Path, ext: str, kwargs: dict[str, bool], tol: float
) -> None:
    path = tmp_path / f"body.{ext}"
    write_body(torso, path, **kwargs)
    back = read_body(path)
    assert back.n_vertices == torso.n_vertices  # STL's per-facet copies were merged
    assert back.is_oriented()
    # match vertices (STL does not keep the order), then compare the oriented triangle sets;
    # binary STL stores float32: |x| ≤ 0.3 m → spacing ≤ 3e-8 m
    dist, idx = cKDTree(torso.vertices).query(back.vertices)
    assert dist.max() <= tol
    assert len(np.unique(idx)) == torso.n_vertices
    assert _triangle_set(back, idx) == _triangle_set(torso)
    if ext in ("obj", "ply", "vtu"):  # indexed formats keep the vertex order exactly
        np.testing.assert_array_equal(back.vertices, torso.vertices)
        np.testing.assert_array_equal(back.triangles, torso.triangles)
    assert back.name == "body"


def test_from_file_to_file_units_and_thickness(torso: TriangulatedBody, tmp_path: Path) -> None:
    thick = TriangulatedBody(torso.vertices, torso.triangles, tissue_thickness=np.full(torso.n_vertices, 0.012))
    thick.to_file(tmp_path / "t.vtu")
    back = TriangulatedBody.from_file(tmp_path / "t.vtu")
    assert back.tissue_thickness is not None
    np.testing.assert_allclose(back.tissue_thickness, 0.012)
    mm = TriangulatedBody(torso.vertices * 1000.0, torso.triangles)
    write_body(mm, tmp_path / "mm.obj")
    with pytest.raises(InvalidInputError, match="did you mean units='mm'"):
        read_body(tmp_path / "mm.obj")
    scaled = read_body(tmp_path / "mm.obj", units="mm")
    np.testing.assert_allclose(scaled.vertices, torso.vertices, rtol=1e-12, atol=1e-15)
    with pytest.raises(InvalidInputError, match="units"):
        read_body(tmp_path / "mm.obj", units="inch")
    tiny = TriangulatedBody.ellipsoid(0.01, 0.01, 0.01, 3)
    write_body(tiny, tmp_path / "tiny.ply")
    with pytest.raises(InvalidInputError, match=r"largest extent 0\.019\d* m instead\.$"):
        read_body(tmp_path / "tiny.ply")
    assert read_body(tmp_path / "tiny.ply", check=False).n_triangles == tiny.n_triangles


# ---------------------------------------------------------------------- malformed corpus


def _write_text(text: str) -> Callable[[Path], None]:
    return lambda p: p.write_text(text)


def _good_binary_stl(p: Path) -> bytes:
    body = TriangulatedBody.ellipsoid(0.16, 0.12, 0.3, 3)
    write_body(body, p, binary=True)
    return p.read_bytes()


def _truncated_stl(p: Path) -> None:
    data = _good_binary_stl(p)
    p.write_bytes(data[: len(data) // 2 + 7])


def _wrong_header_stl(p: Path) -> None:
    data = _good_binary_stl(p)
    p.write_bytes(data[:80] + struct.pack("<I", 99999) + data[84:])


TETRA = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
MALFORMED: dict[str, tuple[str, Callable[[Path], None]]] = {
    "truncated binary stl": ("a.stl", _truncated_stl),
    "wrong stl header": ("b.stl", _wrong_header_stl),
    "ply garbage header": ("c.ply", _write_text("ply\nformat nonsense 9\nend_header\n")),
    "not a ply": ("d.ply", _write_text("hello world\n")),
    "obj quads only": ("e.obj", _write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")),
    "obj lines only": ("f.obj", _write_text("v 0 0 0\nv 1 0 0\nl 1 2\n")),
    "obj nan": ("g.obj", _write_text(TETRA.replace("v 0 0 1", "v 0 0 nan") + "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")),
    "empty obj": ("h.obj", _write_text("")),
    "empty stl": ("i.stl", _write_text("")),
    "garbage vtu": ("j.vtu", _write_text("<xml>nope")),
    "unknown extension": ("k.xyz123", _write_text("1 2 3\n")),
    "bad index": ("l.obj", _write_text(TETRA + "f 1 3 2\nf 1 2 9\n")),
    "nonexistent": ("missing.obj", lambda p: None),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_files_raise_clean_errors(case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    name, make = MALFORMED[case]
    path = tmp_path / name
    make(path)
    try:
        with pytest.raises((MeshReadError, InvalidInputError)) as info:
            read_body(path)
    except SystemExit:  # pragma: no cover - the point of the test
        pytest.fail(f"read_body let SystemExit escape for {case}")
    assert isinstance(info.value, OSError) or isinstance(info.value, ValueError)
    if isinstance(info.value, MeshReadError):
        assert name in str(info.value)
    out = capsys.readouterr()
    assert out.out == "" and out.err == ""  # meshio's chatter is captured, never printed


def test_surface_problems_are_reported(torso: TriangulatedBody, tmp_path: Path) -> None:
    v, t = torso.vertices, torso.triangles
    meshio.write_points_cells(tmp_path / "open.obj", v, [("triangle", t[:-3])])
    with pytest.raises(MeshReadError, match="open surface"):
        read_body(tmp_path / "open.obj")
    meshio.write_points_cells(tmp_path / "nm.obj", v, [("triangle", np.vstack([t, t[:1]]))])
    with pytest.raises(MeshReadError, match="non-manifold"):
        read_body(tmp_path / "nm.obj")
    deg = np.vstack([v, v[t[0, 0]] * 0.5 + v[t[0, 1]] * 0.5])
    split = t.copy()
    m = len(v)
    a, b, c = t[0]
    split = np.vstack([split[1:], [[a, m, c], [m, b, c], [a, b, m]]])  # a zero-area sliver
    meshio.write_points_cells(tmp_path / "deg.obj", deg, [("triangle", split)])
    with pytest.raises(MeshReadError, match=r"degenerate|non-manifold"):
        read_body(tmp_path / "deg.obj")
    messy = t.copy()
    messy[::3] = messy[::3, ::-1]
    meshio.write_points_cells(tmp_path / "messy.obj", v, [("triangle", messy)])
    with pytest.raises(MeshReadError, match="orient=True"):
        read_body(tmp_path / "messy.obj", orient=False)
    fixed = read_body(tmp_path / "messy.obj")
    assert fixed.is_oriented()
    assert fixed.volume() == pytest.approx(torso.volume(), rel=1e-12)
    meshio.write_points_cells(tmp_path / "inward.obj", v, [("triangle", t[:, ::-1])])
    with pytest.raises(MeshReadError, match="inward"):
        read_body(tmp_path / "inward.obj", orient=False)
    np.testing.assert_array_equal(read_body(tmp_path / "inward.obj").triangles, t)


# ---------------------------------------------------------------------- alignment


def _pregnant(n: int = 14) -> TriangulatedBody:
    """An upright ellipsoidal torso with a belly bump at mid-height towards +y."""
    e = TriangulatedBody.ellipsoid(0.17, 0.12, 0.5, n)
    v = e.vertices.copy()
    v[:, 1] += 0.07 * np.exp(-((v[:, 2] / 0.12) ** 2)) * np.exp(-((v[:, 0] / 0.08) ** 2)) * (v[:, 1] > 0)
    tip = v[np.argmax(v[:, 1])]
    return TriangulatedBody(v, e.triangles, landmarks={"belly": tip})


def test_principal_axes_of_an_ellipsoid() -> None:
    body = TriangulatedBody.ellipsoid(0.2, 0.1, 0.4, 8, center=(1.0, 2.0, 3.0))
    centroid, axes, extents = principal_axes(body)
    np.testing.assert_allclose(centroid, [1.0, 2.0, 3.0], atol=1e-12)
    np.testing.assert_allclose(np.abs(axes), np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0]]), atol=1e-9)
    np.testing.assert_allclose(extents, [0.8, 0.4, 0.2], rtol=1e-9)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_align_scan_recovers_the_body_frame(seed: int) -> None:
    body = _pregnant()
    rng = np.random.default_rng(seed)
    rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    if np.linalg.det(rot) < 0:
        rot[:, 0] *= -1
    scan = body.with_vertices(body.vertices @ rot.T + rng.normal(size=3))
    al = align_scan(scan)
    v = al.vertices
    assert al.is_oriented()
    assert al.volume() == pytest.approx(body.volume(), rel=1e-10)
    assert v[:, 2].min() == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(np.ptp(v, axis=0)[2], 1.0, rtol=1e-9)  # the 1 m axis is vertical
    belly = al.landmarks["belly"]
    assert belly[1] == pytest.approx(v[:, 1].max(), abs=1e-12)  # the bump is the front (+y)
    assert abs(belly[0]) < 1e-3 and belly[2] == pytest.approx(0.5, abs=0.02)
    # given axes are respected: up along the scan's image of z, front its image of −x
    side = align_scan(scan, up=rot @ [0, 0, 1], front=rot @ [-1, 0, 0])
    tip = side.landmarks["belly"]
    assert tip[0] > 0.15  # the belly (+y of the body) is now on +x
    with pytest.raises(InvalidInputError, match="front"):
        align_scan(scan, up=[0, 0, 1], front=[0, 0, 2])


def test_define_region(torso: TriangulatedBody) -> None:
    v = torso.vertices
    band = define_region(torso, z_min=-0.05, z_max=0.05)
    np.testing.assert_array_equal(band, np.flatnonzero(np.abs(v[:, 2]) <= 0.05))
    front = define_region(torso, z_min=-0.05, z_max=0.05, direction=(0, 1, 0), max_angle=45)
    ang = np.degrees(np.arctan2(v[front, 0], v[front, 1]))
    assert len(front) > 0 and np.all(np.abs(ang) <= 45 + 1e-9)
    assert set(front) < set(band)
    with pytest.raises(InvalidInputError, match="max_angle"):
        define_region(torso, z_min=0, z_max=1, max_angle=30)
    with pytest.raises(InvalidInputError, match="z_max"):
        define_region(torso, z_min=1, z_max=0)
    with pytest.raises(InvalidInputError, match="direction"):
        define_region(torso, z_min=0, z_max=1, direction=(0, 0, 1))
