"""Pressure maps of a solved state (matplotlib, imported lazily: ``pip install supportfem[plot]``).

The figures are built on :class:`matplotlib.figure.Figure` with the Agg canvas directly, so no
pyplot state and no global backend is touched (the functions work headless and in threads).

* :func:`pressure_map_pattern` — the flat pattern ``(u, v)`` [cm] in two panels: the contact
  pressure [kPa] and the elastic level α, both with the zone outlines and names;
* :func:`pressure_map_body` — the body as a shaded surface with the worn belt on it coloured by
  pressure [kPa], a front and a back view side by side, axes in cm (z = height);
* :func:`save_pressure_maps` — both, written atomically as PNG files.

Every figure has its own colour scale from 0 to its peak pressure unless ``vmax_kpa`` gives a
shared top; the title line states the peak.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ._validation import check_positive, fail
from .errors import MissingDependencyError
from .journal import atomic_write
from .metrics.pressure import MMHG
from .solver.result import WearingResult
from .trajectories import unwrapped_triangles, zone_boundary_segments

__all__ = ["peak_title", "pressure_map_body", "pressure_map_pattern", "save_pressure_maps"]

_BODY_GREY = np.array([0.80, 0.78, 0.76])


def _matplotlib() -> Any:
    try:
        import matplotlib
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise MissingDependencyError(
            "Plotting needs matplotlib, which is not installed. Install it with: pip install supportfem[plot]"
        ) from exc
    return matplotlib, Figure


def _check(result: Any) -> WearingResult:
    if not isinstance(result, WearingResult):
        raise fail("result", "a WearingResult", type(result).__name__)
    return result


def _limits(result: WearingResult, vmax_kpa: float | None) -> float:
    if vmax_kpa is not None:
        return check_positive(vmax_kpa, "vmax_kpa")
    top = float(np.max(result.pressure_kpa)) if result.pressure.size else 0.0
    return top if top > 0.0 else 1.0


def peak_title(result: WearingResult, title: str = "") -> str:
    """``title`` followed by a line with the peak and mean contact pressure [kPa, mmHg] and the status."""
    res = _check(result)
    p = res.pressure_kpa
    peak = float(p.max()) if p.size else 0.0
    inside = p[res.in_contact]
    mean = float(inside.mean()) if inside.size else 0.0
    line = (f"peak {peak:.2f} kPa ({peak * 1e3 / MMHG:.1f} mmHg), mean in contact {mean:.2f} kPa"
            + ("" if res.converged else f" — status: {res.status}"))
    return f"{title}\n{line}" if title else line


def _zone_labels(ax: Any, tri_uv: Any, res: WearingResult, loop: float) -> None:
    zones = np.asarray(res.element_zones)
    centre = tri_uv.mean(axis=1)
    for zid in np.unique(zones):
        pts = centre[zones == zid]
        name = res.zone_names[zid] if zid < len(res.zone_names) else str(zid)
        # a zone may be split by the seam or be two symmetric pieces: label each run of u
        u = np.sort(pts[:, 0])
        gaps = np.flatnonzero(np.diff(u) > 0.05 * loop) if loop > 0 else np.array([], dtype=int)
        for run in np.split(u, gaps + 1):
            if run.size:
                sel = pts[(pts[:, 0] >= run[0]) & (pts[:, 0] <= run[-1])]
                ax.text(float(np.median(run)), float(sel[:, 1].max()) + 0.6, name.replace("_", " "),
                        ha="center", va="bottom", fontsize=7, color="0.15")


def _draw_trajectories(ax: Any, trajectories: Any, loop_cm: float) -> None:
    from matplotlib.collections import LineCollection

    tmax = max((float(np.max(t.tension)) for t in trajectories), default=1.0) or 1.0
    for t in trajectories:
        uv = 100.0 * np.asarray(t.uv)
        if loop_cm > 0:
            uv[:, 0] = uv[:, 0] % loop_cm if uv[:, 0].min() < 0 or uv[:, 0].max() > loop_cm else uv[:, 0]
        seg = np.stack([uv[:-1], uv[1:]], axis=1)
        keep = np.abs(seg[:, 1, 0] - seg[:, 0, 0]) < 0.5 * loop_cm if loop_cm > 0 else np.ones(len(seg), bool)
        widths = 0.4 + 2.6 * np.asarray(t.tension)[1:][keep] / tmax
        ax.add_collection(LineCollection(seg[keep], colors="white", linewidths=widths, alpha=0.9))
    ax.set_title(f"contact pressure; white lines: major-tension trajectories (width ∝ tension, max {tmax:.0f} N/m)",
                 fontsize=10, loc="left")


def pressure_map_pattern(
    result: WearingResult, *, title: str = "", vmax_kpa: float | None = None, level: bool = True,
    trajectories: Any = (),
) -> Any:
    """Figure of the flat pattern ``(u, v)``: contact pressure [kPa] and (optionally) elastic level α.

    Parameters
    ----------
    result
        The solved state (``pattern_coords`` (n, 2) [m], ``pressure`` (n,) [Pa], ``element_zones``
        (m,), ``element_level`` (m,) — 1 where it is ``None``).
    title
        First title line (e.g. body, fabric, pre-stretch, scheme and posture); a second line with
        the peak pressure is added.
    vmax_kpa
        Upper end of the pressure colour scale [kPa] (default: this result's peak pressure), to
        share a scale between figures.
    level
        Add a second panel with the elastic level α of each element.
    trajectories
        :class:`~supportfem.trajectories.TensionTrajectory` lines (e.g. from
        :func:`~supportfem.trajectories.tension_trajectories`) drawn on the pressure panel, white,
        their width growing with the major tension.

    Returns
    -------
    matplotlib.figure.Figure
        The pressure panel (top) and the level panel (bottom) share the ``u`` axis; zone
        boundaries are drawn as black lines, the pattern outline in grey.
    """
    res = _check(result)
    _, Figure = _matplotlib()
    tri_uv, loop = unwrapped_triangles(res.pattern_coords, res.triangles)
    tri_uv = 100.0 * tri_uv
    loop_cm = 100.0 * loop
    fig = Figure(figsize=(11, 6.4 if level else 3.6), layout="constrained")
    axes = fig.subplots(2 if level else 1, 1, sharex=True, squeeze=False)[:, 0]
    xs = tri_uv[:, :, 0].ravel()
    ys = tri_uv[:, :, 1].ravel()
    local = np.arange(xs.size).reshape(-1, 3)
    tri = np.asarray(res.triangles)
    art = axes[0].tripcolor(xs, ys, local, res.pressure_kpa[tri].ravel(), shading="gouraud", cmap="viridis",
                            vmin=0.0, vmax=_limits(res, vmax_kpa))
    axes[0].set_title("contact pressure", fontsize=10, loc="left")
    if level:
        alpha = np.ones(len(tri)) if res.element_level is None else np.asarray(res.element_level)
        lo, hi = float(alpha.min()), float(alpha.max())
        pad = 0.05 if hi - lo < 1e-9 else 0.0
        lev = axes[1].tripcolor(xs, ys, local, facecolors=alpha, cmap="cividis", vmin=lo - pad, vmax=hi + pad)
        fig.colorbar(lev, ax=axes[1], label="elastic level α (1 = base fabric)", shrink=0.95, pad=0.01)
        axes[1].set_title(f"elastic level α: {lo:.2f} … {hi:.2f}", fontsize=10, loc="left")
    # the pressure colour bar is the figure's last axes (fig.axes[-1])
    fig.colorbar(art, ax=axes[0], label="pressure [kPa]", shrink=0.95, pad=0.01)
    outline, inner = zone_boundary_segments(res.pattern_coords, res.triangles, res.element_zones)
    for ax in axes:
        for seg in 100.0 * outline:
            ax.plot(seg[:, 0], seg[:, 1], color="0.45", lw=0.6)
        for seg in 100.0 * inner:
            ax.plot(seg[:, 0], seg[:, 1], color="k", lw=1.3)
        _zone_labels(ax, tri_uv, res, loop_cm)
        if ax is axes[0] and len(trajectories):
            _draw_trajectories(ax, trajectories, loop_cm)
        ax.set_aspect("equal")
        ax.set_ylabel("v across the belt [cm]")
        top = float(ys.max()) + 3.0
        ax.set_ylim(float(ys.min()) - 1.0, top)
        if loop_cm > 0:
            u0 = float(xs.min())
            ax.set_xlim(u0, u0 + loop_cm)
            for u, name in ((u0, "back centre"), (u0 + 0.5 * loop_cm, "front centre")):
                ax.axvline(u, color="0.6", lw=0.6, ls=":")
                ax.text(u, top, name, ha="left", va="top", fontsize=7, color="0.4")
    axes[-1].set_xlabel("u along the loop [cm] (0 = back centre, then the left side, the front, the right side)")
    fig.suptitle(peak_title(res, title or "belt on the flat pattern"), fontsize=10)
    return fig


def _oriented_normals(vertices: Any, triangles: Any) -> tuple[Any, Any]:
    """Centroids (k, 3) and unit normals (k, 3) of the triangles, turned to point away from the body's axis."""
    p = vertices[triangles]
    c = p.mean(axis=1)
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    axis = vertices.mean(axis=0)
    radial = c - axis
    radial[:, 2] = 0.0
    if float(np.sum(np.einsum("ij,ij->i", n, radial))) < 0.0:
        n = -n
    return c, n


def _body_view(
    ax: Any, res: WearingResult, body: Any, norm: Any, cmap: Any, elevation: float, azimuth: float,
    z_margin: float,
) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    el, az = np.radians(elevation), np.radians(azimuth)
    view = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    light = view + np.array([0.0, 0.0, 0.6]) - 0.4 * np.cross(view, [0.0, 0.0, 1.0])
    light /= np.linalg.norm(light)
    # the belt drawn on top of the skin: where it sinks into the soft tissue, lifted to the surface + 2 mm
    lift = np.maximum(-np.asarray(res.gap), 0.0) + 0.002
    x = 100.0 * (np.asarray(res.positions) + np.asarray(res.normals) * lift[:, None])
    tri = np.asarray(res.triangles)
    polys, colours = [], []
    if body is not None:
        bv = 100.0 * np.asarray(body.vertices, dtype=float)
        bt = np.asarray(body.triangles)
        c, n = _oriented_normals(bv, bt)
        zlo, zhi = x[:, 2].min() - z_margin, x[:, 2].max() + z_margin
        keep = (c[:, 2] > zlo) & (c[:, 2] < zhi) & (n @ view > 0.0)
        shade = 0.45 + 0.55 * np.clip(n[keep] @ light, 0.0, 1.0)
        polys.append(bv[bt[keep]])
        colours.append(np.column_stack([_BODY_GREY[None, :] * shade[:, None], np.ones(shade.size)]))
    bn = np.asarray(res.normals)[tri].mean(axis=1)  # the body's outward normal under each belt triangle
    facing = bn @ view > -0.05
    face = res.pressure_kpa[tri[facing]].mean(axis=1)
    bn /= np.maximum(np.linalg.norm(bn, axis=1, keepdims=True), 1e-300)
    shade = 0.75 + 0.25 * np.clip(bn[facing] @ light, 0.0, 1.0)
    rgba = np.asarray(cmap(norm(face)))
    rgba[:, :3] *= shade[:, None]
    polys.append(x[tri[facing]])
    colours.append(rgba)
    # the belt is drawn over the skin (mplot3d sorts within a collection, not between them; with the
    # faces turned away culled, the skin seldom hides the belt at these views)
    for k, (pp, cc) in enumerate(zip(polys, colours, strict=True)):
        coll = Poly3DCollection(pp, facecolors=cc, edgecolors="none")
        coll.set_zorder(1 + k)
        ax.add_collection3d(coll)
    pts = np.concatenate([p.reshape(-1, 3) for p in polys])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(tuple(float(v) for v in np.maximum(hi - lo, 1e-6)), zoom=0.92)
    ax.set_xlabel("x, lateral [cm]", fontsize=8, labelpad=2)
    ax.set_ylabel("y, front + [cm]", fontsize=8, labelpad=2)
    ax.set_zlabel("z, height [cm]", fontsize=8, labelpad=2)
    ax.tick_params(labelsize=7, pad=0)
    ax.view_init(elev=elevation, azim=azimuth)


def pressure_map_body(
    result: WearingResult, *, body: Any = None, body_points: Any = None, title: str = "",
    vmax_kpa: float | None = None, elevation: float = 12.0, azimuth: float = 40.0, z_margin: float = 0.12,
) -> Any:
    """3-D figure of the worn belt coloured by contact pressure [kPa] on the shaded body: front and back.

    Parameters
    ----------
    result
        The solved state (``positions`` (n, 3) [m], ``triangles``, ``pressure`` [Pa]).
    body
        The body the belt was worn on (anything with ``vertices`` (k, 3) [m] and ``triangles``
        (t, 3), e.g. ``torso.posed("standing")``), drawn as a grey shaded surface within
        ``z_margin`` of the belt; ``None`` draws the belt alone.
    body_points
        Deprecated stand-in for ``body`` (a point cloud cannot be shaded); ignored when ``body``
        is given, else the belt is drawn alone.
    title
        First title line; a second line with the peak pressure is added.
    vmax_kpa
        As in :func:`pressure_map_pattern`.
    elevation, azimuth
        View angles [degrees] of the front view (default: front-left, slightly from above); the
        back view looks from the opposite side (``azimuth + 180``).
    z_margin
        How much body [m] to draw above and below the belt.
    """
    res = _check(result)
    matplotlib, Figure = _matplotlib()
    zm = check_positive(z_margin, "z_margin")
    if body is not None and not (hasattr(body, "vertices") and hasattr(body, "triangles")):
        raise fail("body", "a triangulated body with vertices and triangles", type(body).__name__)
    fig = Figure(figsize=(11, 5.6), layout="constrained")
    norm = matplotlib.colors.Normalize(0.0, _limits(res, vmax_kpa))
    cmap = matplotlib.colormaps["viridis"]
    axes = []
    for i, (name, az) in enumerate((("front", azimuth), ("back", azimuth + 180.0))):
        ax = fig.add_subplot(1, 2, i + 1, projection="3d", computed_zorder=False)
        _body_view(ax, res, body, norm, cmap, elevation, az, 100.0 * zm)
        ax.set_title(f"{name} view", fontsize=9)
        axes.append(ax)
    mappable = matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(mappable, ax=axes, label="pressure [kPa]", shrink=0.75, pad=0.02)
    fig.suptitle(peak_title(res, title or "belt on the body"), fontsize=10)
    return fig


def save_pressure_maps(
    result: WearingResult, stem: str | Path, *, body: Any = None, body_points: Any = None, title: str = "",
    vmax_kpa: float | None = None, dpi: int = 110, trajectories: Any = (),
) -> list[Path]:
    """Write ``<stem>_pattern.png`` and ``<stem>_body.png`` (atomically); returns the two paths.

    ``trajectories`` are drawn on the pattern map (see :func:`pressure_map_pattern`).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    base = Path(stem)
    out = []
    for suffix, fig in (
        ("_pattern.png", pressure_map_pattern(result, title=title, vmax_kpa=vmax_kpa, trajectories=trajectories)),
        ("_body.png", pressure_map_body(result, body=body, body_points=body_points, title=title, vmax_kpa=vmax_kpa)),
    ):
        FigureCanvasAgg(fig)
        path = base.with_name(base.name + suffix)
        with atomic_write(path, "wb") as fh:
            fig.savefig(fh, dpi=dpi, format="png")
        out.append(path)
    return out
