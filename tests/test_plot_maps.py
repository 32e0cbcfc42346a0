"""Readable pressure maps: a shaded body in front and back views, pattern maps with zones and the elastic level."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import supportfem as sf

pytest.importorskip("matplotlib")
from supportfem.plot import pressure_map_body, pressure_map_pattern, save_pressure_maps
from supportfem.trajectories import unwrapped_triangles

R = 0.15


class _Stepped:
    """Level 1.5 on the half loop u > 0.4 m, 1 elsewhere."""

    def evaluate(self, uv: np.ndarray) -> np.ndarray:
        return np.where(np.asarray(uv)[:, 0] > 0.4, 1.5, 1.0)


class _Surface:
    def __init__(self, vertices: np.ndarray, triangles: np.ndarray) -> None:
        self.vertices, self.triangles = vertices, triangles


def _cylinder_surface(radius: float, z0: float, z1: float, n: int = 48, k: int = 12) -> _Surface:
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    z = np.linspace(z0, z1, k)
    v = np.array([[radius * np.cos(a), radius * np.sin(a), h] for h in z for a in t])
    tri = []
    for j in range(k - 1):
        for i in range(n):
            a, b, c, d = j * n + i, j * n + (i + 1) % n, (j + 1) * n + i, (j + 1) * n + (i + 1) % n
            tri += [[a, b, d], [a, d, c]]
    return _Surface(v, np.array(tri))


@pytest.fixture(scope="module")
def worn() -> sf.WearingResult:
    res = sf.solve_wearing(sf.Band(length=2 * np.pi * R / 1.1, width=0.08), sf.FABRICS["power_net"],
                           sf.Cylinder(radius=R), element_size=0.02, elastic_field=_Stepped())
    assert res.converged
    return res


def test_element_level_recorded_saved_and_in_the_vtu(worn: sf.WearingResult, tmp_path: Path) -> None:
    assert worn.element_level is not None
    # the level at each triangle's centroid on the flat pattern (the seam unwrapped)
    centroid_u = unwrapped_triangles(worn.pattern_coords, worn.triangles)[0][:, :, 0].mean(axis=1)
    np.testing.assert_array_equal(worn.element_level, np.where(centroid_u > 0.4, 1.5, 1.0))
    back = sf.WearingResult.load(worn.save(tmp_path / "w.npz"))
    assert back.element_level is not None
    np.testing.assert_array_equal(back.element_level, worn.element_level)
    mesh = worn.to_meshio()
    np.testing.assert_array_equal(mesh.cell_data["elastic_level"][0], worn.element_level)
    # a uniform band: level 1 everywhere
    plain = sf.solve_wearing(sf.Band(length=0.85, width=0.06), sf.FABRICS["power_net"], sf.Cylinder(radius=R),
                             element_size=0.03)
    assert plain.element_level is not None and np.all(plain.element_level == 1.0)


def test_body_map_is_a_shaded_surface_with_front_and_back(worn: sf.WearingResult) -> None:
    body = _cylinder_surface(R, -0.2, 0.2)
    fig = pressure_map_body(worn, body=body, title="band on a cylinder")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()
    axes3d = [ax for ax in fig.axes if ax.name == "3d"]
    assert [ax.get_title() for ax in axes3d] == ["front view", "back view"]
    for ax in axes3d:
        assert "height" in ax.get_zlabel() and "[cm]" in ax.get_xlabel()
        # triangles (polygon collections), no scatter of points
        kinds = {type(c).__name__ for c in ax.collections}
        assert kinds == {"Poly3DCollection"}
        # the skin (facing the viewer) and the belt's facing half
        skin, belt = (len(c.get_paths()) for c in ax.collections)
        assert skin > 100 and len(worn.triangles) // 3 < belt < len(worn.triangles)
    peak = float(worn.pressure_kpa.max())
    title = fig.get_suptitle()
    assert "band on a cylinder" in title and f"peak {peak:.2f} kPa" in title
    # the colour bar runs to this figure's peak unless a shared top is given
    bar = next(ax for ax in fig.axes if ax.name != "3d")
    assert bar.get_ylim()[1] == pytest.approx(peak)
    fig2 = pressure_map_body(worn, vmax_kpa=10.0)
    assert next(ax for ax in fig2.axes if ax.name != "3d").get_ylim()[1] == pytest.approx(10.0)


def test_pattern_map_shows_zones_and_level(worn: sf.WearingResult) -> None:
    zones = (unwrapped_triangles(worn.pattern_coords, worn.triangles)[0][:, :, 0].mean(axis=1) > 0.4).astype(np.int64)
    worn2 = sf.WearingResult(**{**worn.__dict__, "element_zones": zones, "zone_names": ("soft", "firm")})
    fig = pressure_map_pattern(worn2, title="stepped")
    ax_p, ax_l = fig.axes[0], fig.axes[1]
    assert "pressure" in ax_p.get_title(loc="left") and "elastic level" in ax_l.get_title(loc="left")
    assert "1.00" in ax_l.get_title(loc="left") and "1.50" in ax_l.get_title(loc="left")
    texts = {t.get_text() for t in ax_p.texts}
    assert {"soft", "firm", "front centre", "back centre"} <= texts
    # zone boundaries as thick black lines on both panels
    for ax in (ax_p, ax_l):
        assert any(line.get_linewidth() > 1.0 for line in ax.lines)


def test_save_writes_pngs(worn: sf.WearingResult, tmp_path: Path) -> None:
    paths = save_pressure_maps(worn, tmp_path / "w", title="t", dpi=40)
    assert [p.name for p in paths] == ["w_pattern.png", "w_body.png"]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*.tmp"))


def test_pattern_map_draws_trajectories(worn: sf.WearingResult) -> None:
    from matplotlib.collections import LineCollection

    from supportfem.trajectories import tension_trajectories

    lines = tension_trajectories(worn, sf.FABRICS["power_net"], n_lines=2)
    fig = pressure_map_pattern(worn, trajectories=lines)
    ax = fig.axes[0]
    drawn = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert len(drawn) == 2
    tmax = max(float(t.tension.max()) for t in lines)
    assert "trajectories" in ax.get_title(loc="left") and f"max {tmax:.0f} N/m" in ax.get_title(loc="left")
