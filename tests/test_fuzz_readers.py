"""Property-based tests of the file readers: random bytes and cut or damaged valid files.

:meth:`TensileCurve.from_csv` and :func:`read_body` must return a valid object or raise a
library error (:class:`MeshReadError`, :class:`InvalidInputError`) — never a raw parser error, a
``SystemExit`` from meshio, a hang or a curve/body with NaN in it.
"""

from __future__ import annotations

import itertools
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from _fuzz import assert_finite, examples, outcome
from hypothesis import given
from hypothesis import strategies as st

import supportfem as sf

DATA = Path(__file__).parent / "data"

#: the sample exports and the arguments that read them
CSV_FILES: dict[str, dict[str, Any]] = {
    "knit_bias.csv": {"force_column": "force_N", "strain_column": "strain_pct", "specimen_width": 0.05,
                      "branch": "loading"},
    "knit_course_cycles.csv": {"force_column": "Force [cN]", "strain_column": "Strain [%]", "force_unit": "cN",
                               "specimen_width": 0.05},
    "knit_wale_cycles.csv": {"force_column": "Standard force (N)", "extension_column": "Extension (mm)",
                             "gauge_length": 0.1, "cycle_column": "Cycle", "specimen_width": 0.05, "decimal": ","},
}

_counter = itertools.count()


@pytest.fixture(scope="module")
def workdir() -> Iterator[Path]:
    with tempfile.TemporaryDirectory(prefix="supportfem-fuzz-") as d:
        yield Path(d)


def _write(workdir: Path, suffix: str, data: bytes) -> Path:
    path = workdir / f"f{next(_counter)}{suffix}"
    path.write_bytes(data)
    return path


def _check_curve(curve: sf.TensileCurve | None) -> None:
    if curve is not None:
        eps = np.linspace(0.0, curve.max_strain, 7)
        assert_finite(curve.strain, curve.force_per_width, curve.force(eps), curve.stiffness(eps))


def test_sample_csvs_read() -> None:
    for name, kwargs in CSV_FILES.items():
        _check_curve(sf.TensileCurve.from_csv(DATA / name, **kwargs))


@examples(1.0)
@given(name=st.sampled_from(sorted(CSV_FILES)), cut=st.floats(0.0, 1.0), junk=st.binary(max_size=40),
       mode=st.sampled_from(["truncate", "insert", "overwrite"]))
def test_damaged_csv(workdir: Path, name: str, cut: float, junk: bytes, mode: str) -> None:
    data = (DATA / name).read_bytes()
    at = int(cut * len(data))
    if mode == "truncate":
        damaged = data[:at]
    elif mode == "insert":
        damaged = data[:at] + junk + data[at:]
    else:
        damaged = data[:at] + junk + data[at + len(junk):]
    path = _write(workdir, ".csv", damaged)
    _check_curve(outcome(lambda: sf.TensileCurve.from_csv(path, **CSV_FILES[name])))


@examples(1.0)
@given(data=st.one_of(st.binary(max_size=300),
                      st.text(alphabet="0123456789.,;-+eE \t\n\"'%abcNnaIif", max_size=300).map(str.encode)),
       force=st.one_of(st.integers(-1, 4), st.sampled_from(["force", "F", ""])),
       strain=st.one_of(st.integers(-1, 4), st.sampled_from(["strain", "e"])),
       decimal=st.sampled_from([".", ",", ";"]), unit=st.sampled_from(["%", "fraction"]))
def test_random_csv(workdir: Path, data: bytes, force: Any, strain: Any, decimal: str, unit: str) -> None:
    path = _write(workdir, ".csv", data)
    _check_curve(outcome(lambda: sf.TensileCurve.from_csv(path, force_column=force, strain_column=strain,
                                                          specimen_width=0.05, decimal=decimal, strain_unit=unit,
                                                          branch="loading")))


_BODY = sf.TriangulatedBody.ellipsoid(0.15, 0.12, 0.30, 2)


def _valid_files(workdir: Path) -> dict[str, bytes]:
    import meshio

    out: dict[str, bytes] = {}
    tri32 = _BODY.triangles.astype(np.int32)
    for name, kwargs in (("ascii.ply", {"binary": False}), ("binary.ply", {"binary": True}), ("ascii.stl", {}),
                         ("binary.stl", {"binary": True}), ("body.obj", {}), ("body.vtu", {}), ("body.off", {})):
        path = workdir / f"valid_{name}"
        cells = [("triangle", tri32 if name.endswith((".ply", ".off")) else _BODY.triangles)]
        meshio.write_points_cells(path, _BODY.vertices, cells, **kwargs)
        out[name] = path.read_bytes()
    return out


_VALID: dict[str, bytes] = {}


def valid_file(workdir: Path, name: str) -> bytes:
    """The bytes of a valid surface file (written once per session; every one reads back)."""
    if not _VALID:
        _VALID.update(_valid_files(workdir))
        for key, data in _VALID.items():
            assert sf.read_body(_write(workdir, Path(key).suffix, data)).n_triangles == _BODY.n_triangles
    return _VALID[name]


def _check_body(body: sf.TriangulatedBody | None) -> None:
    if body is not None:
        assert_finite(body.vertices, body.face_areas, body.volume())
        assert body.volume() > 0.0 and body.is_watertight() and body.is_oriented()


@examples(2.0)
@given(name=st.sampled_from(["ascii.ply", "binary.ply", "ascii.stl", "binary.stl", "body.obj", "body.vtu",
                             "body.off"]),
       cut=st.floats(0.0, 1.0), junk=st.binary(min_size=1, max_size=16),
       mode=st.sampled_from(["truncate", "truncate", "overwrite", "insert"]), check=st.booleans())
def test_damaged_mesh_file(workdir: Path, name: str, cut: float, junk: bytes, mode: str, check: bool) -> None:
    data = valid_file(workdir, name)
    at = int(cut * len(data))
    if mode == "truncate":
        damaged = data[:at]
    elif mode == "insert":
        damaged = data[:at] + junk + data[at:]
    else:
        damaged = data[:at] + junk + data[at + len(junk):]
    path = _write(workdir, Path(name).suffix, damaged)
    body = outcome(lambda: sf.read_body(path, check=check))
    if check:
        _check_body(body)
    elif body is not None:
        assert_finite(body.vertices)


@examples(1.5)
@given(data=st.one_of(st.binary(max_size=400),
                      st.sampled_from([b"ply\nformat ascii 1.0\nelement vertex 99999999999\nproperty float x\n"
                                       b"end_header\n0\n",
                                       b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n"
                                       b"property double x\nend_header\n",
                                       b"solid x\nendsolid x\n", b"\x00" * 84, b"\xff" * 84 + b"\x00" * 50])
                      .flatmap(lambda head: st.binary(max_size=100).map(lambda tail: head + tail))),
       suffix=st.sampled_from([".ply", ".stl", ".obj", ".vtu", ".vtk", ".off", ".msh", ".xyz"]),
       units=st.sampled_from(["m", "mm", "in"]))
def test_random_mesh_bytes(workdir: Path, data: bytes, suffix: str, units: str) -> None:
    path = _write(workdir, suffix, data)
    _check_body(outcome(lambda: sf.read_body(path, units=units)))
