"""Plotly figures of solved states: the worn belt on the body (``Mesh3d``) and the flat pattern (heat maps).

Every function returns a ``plotly.graph_objects.Figure``; lengths are shown in cm, pressures in
kPa, tensions in N/m. Arrays go to plotly as float32 / int32 numpy arrays, which plotly writes
as compact base64 typed arrays in the HTML.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._typing import FloatArray
from .._validation import fail
from ..solver.result import WearingResult
from ..trajectories import TensionTrajectory, unwrapped_triangles, zone_boundary_segments
from ._deps import plotly

__all__ = ["body_figure", "pattern_figure", "rasterise_pattern", "series_figure"]

_LIFT = 0.002  # the belt is drawn 2 mm outside the skin (it sinks into the soft tissue)
_BODY_MARGIN = 0.12  # body drawn within 12 cm of the belt in height


def _f32(a: Any) -> NDArray[np.float32]:
    return np.ascontiguousarray(np.asarray(a, dtype=np.float32))


def _i32(a: Any) -> NDArray[np.int32]:
    return np.ascontiguousarray(np.asarray(a, dtype=np.int32))


def _clip_body(vertices: FloatArray, triangles: Any, zlo: float, zhi: float) -> tuple[FloatArray, Any]:
    """The body's triangles with a corner in ``[zlo, zhi]``, re-indexed to the vertices they use."""
    tri = np.asarray(triangles)
    z = vertices[tri, 2]
    keep = tri[(z.max(axis=1) > zlo) & (z.min(axis=1) < zhi)]
    used, inv = np.unique(keep, return_inverse=True)
    return vertices[used], inv.reshape(-1, 3)


def belt_display_positions(result: WearingResult) -> FloatArray:
    """(n, 3) belt node positions [m] lifted onto the skin + 2 mm where the belt sinks into the tissue."""
    lift = np.maximum(-np.asarray(result.gap), 0.0) + _LIFT
    return np.asarray(result.positions + np.asarray(result.normals) * lift[:, None], dtype=float)


def _outward(x: FloatArray, tri: Any, normals: FloatArray) -> Any:
    """``tri`` with each triangle ordered so that its normal points along the body's outward normal (smooth shading)."""
    p = x[tri]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    flip = np.einsum("ij,ij->i", n, normals[tri].mean(axis=1)) < 0.0
    out = tri.copy()
    out[flip] = out[flip][:, [0, 2, 1]]
    return out


def body_traces(
    result: WearingResult, body: Any, *, cmin: float, cmax: float, scene: str = "scene",
    trajectories: Sequence[TensionTrajectory] = (), show_scale: bool = True, tension_max: float | None = None,
) -> list[Any]:
    """The traces of one 3-D view: the body (grey), the belt coloured by pressure, the trajectories."""
    go = plotly().graph_objects
    x = 100.0 * belt_display_positions(result)
    traces: list[Any] = []
    if body is not None:
        bv = 100.0 * np.asarray(body.vertices, dtype=float)
        m = 100.0 * _BODY_MARGIN
        v, t = _clip_body(bv, body.triangles, float(x[:, 2].min()) - m, float(x[:, 2].max()) + m)
        traces.append(go.Mesh3d(
            x=_f32(v[:, 0]), y=_f32(v[:, 1]), z=_f32(v[:, 2]), i=_i32(t[:, 0]), j=_i32(t[:, 1]), k=_i32(t[:, 2]),
            color="rgb(215,208,200)", flatshading=False, hoverinfo="skip", name="body", showscale=False,
            lighting={"ambient": 0.7, "diffuse": 0.5, "specular": 0.05, "roughness": 0.9}, scene=scene))
    tri = _outward(x, np.asarray(result.triangles), np.asarray(result.normals))
    p = result.pressure_kpa
    traces.append(go.Mesh3d(
        x=_f32(x[:, 0]), y=_f32(x[:, 1]), z=_f32(x[:, 2]), i=_i32(tri[:, 0]), j=_i32(tri[:, 1]), k=_i32(tri[:, 2]),
        intensity=_f32(p), intensitymode="vertex", colorscale="Viridis", cmin=cmin, cmax=cmax,
        showscale=show_scale, colorbar={"title": {"text": "pressure [kPa]"}, "len": 0.6, "x": 1.0},
        hovertemplate="pressure %{intensity:.2f} kPa<br>x %{x:.1f} cm, y %{y:.1f} cm, z %{z:.1f} cm<extra>belt</extra>",
        lighting={"ambient": 0.75, "diffuse": 0.35, "specular": 0.05}, name="belt", scene=scene))
    tmax = tension_max if tension_max is not None else max((float(tr.tension.max()) for tr in trajectories),
                                                           default=1.0)
    for tr in trajectories:
        xyz = 100.0 * (tr.xyz + _trajectory_lift(result, tr))
        traces.append(go.Scatter3d(
            x=_f32(xyz[:, 0]), y=_f32(xyz[:, 1]), z=_f32(xyz[:, 2]), mode="lines", scene=scene,
            line={"color": _f32(tr.tension), "colorscale": "Reds", "cmin": 0.0, "cmax": tmax, "width": 3},
            customdata=_f32(tr.tension), name="tension trajectory", showlegend=False,
            hovertemplate="major tension %{customdata:.0f} N/m<extra>trajectory</extra>"))
    return traces


def _trajectory_lift(result: WearingResult, tr: TensionTrajectory) -> FloatArray:
    """Offsets (k, 3) [m] that put a trajectory 1 mm outside the lifted belt (along the nearest node's normal)."""
    from scipy.spatial import cKDTree

    _, idx = cKDTree(np.asarray(result.positions)).query(tr.xyz)
    nrm = np.asarray(result.normals)[idx]
    lift = np.maximum(-np.asarray(result.gap)[idx], 0.0) + _LIFT + 0.001
    return np.asarray(nrm * lift[:, None], dtype=float)


def _scene_layout() -> dict[str, Any]:
    return {
        "xaxis": {"title": {"text": "x, lateral [cm]"}}, "yaxis": {"title": {"text": "y, front + [cm]"}},
        "zaxis": {"title": {"text": "z, height [cm]"}}, "aspectmode": "data",
        "camera": {"eye": {"x": 1.15, "y": 1.9, "z": 0.45}},
    }


def body_figure(
    groups: Mapping[str, Mapping[str, WearingResult]], bodies: Mapping[str, Any] | None = None, *,
    title: str = "", cmax: float | None = None,
    trajectories: Mapping[str, Mapping[str, Sequence[TensionTrajectory]]] | None = None, columns: int = 2,
) -> Any:
    """Interactive 3-D views of results on their bodies, side by side on one pressure scale.

    Parameters
    ----------
    groups
        ``{group: {label: WearingResult}}``: each group (e.g. a posture) holds results worn on one
        body (e.g. the schemes); every label gets its own 3-D view, and with more than one group a
        menu switches between the groups (the views stay; only 4–8 WebGL contexts are used however
        many groups there are).
    bodies
        ``{group: body}`` (``vertices`` (k, 3) [m], ``triangles`` (t, 3)); a missing group draws
        the belts alone.
    title
        Figure title.
    cmax
        Top of the shared pressure scale [kPa] (default: the largest peak).
    trajectories
        Optional ``{group: {label: [TensionTrajectory, ...]}}`` drawn on the belts, red by tension.
    columns
        Views per row.
    """
    if not groups or not all(groups.values()):
        raise fail("groups", "a mapping of groups to non-empty mappings of labelled WearingResults", groups)
    sp = plotly().subplots
    labels = list(dict.fromkeys(k for g in groups.values() for k in g))
    rows = (len(labels) + columns - 1) // columns
    cols = min(columns, len(labels))
    everything = [r for g in groups.values() for r in g.values()]
    top = cmax if cmax is not None else max(float(r.pressure_kpa.max()) for r in everything) or 1.0
    fig = sp.make_subplots(rows=rows, cols=cols, specs=[[{"type": "scene"}] * cols for _ in range(rows)],
                           subplot_titles=labels, horizontal_spacing=0.02, vertical_spacing=0.05)
    lines = trajectories or {}
    tmax = max((float(t.tension.max()) for g in lines.values() for ls in g.values() for t in ls), default=1.0)
    owner: list[str] = []
    names = list(groups)
    for gname in names:
        for n, label in enumerate(labels):
            res = groups[gname].get(label)
            if res is None:
                continue
            scene = "scene" if n == 0 else f"scene{n + 1}"
            for tr in body_traces(res, (bodies or {}).get(gname), cmin=0.0, cmax=top, scene=scene,
                                  show_scale=n == 0, trajectories=lines.get(gname, {}).get(label, ()),
                                  tension_max=tmax):
                tr.visible = gname == names[0]
                fig.add_trace(tr)
                owner.append(gname)
    for n in range(len(labels)):
        fig.update_layout({"scene" if n == 0 else f"scene{n + 1}": _scene_layout()})
    peaks = {g: {k: float(r.pressure_kpa.max()) for k, r in groups[g].items()} for g in names}

    def annotations(g: str) -> list[dict[str, Any]]:
        out = []
        for a, label in zip(fig.layout.annotations, labels, strict=False):
            text = f"{label}: peak {peaks[g][label]:.2f} kPa" if label in peaks[g] else f"{label}: –"
            out.append({**a.to_plotly_json(), "text": text})
        return out

    fig.update_layout(annotations=annotations(names[0]))
    if len(names) > 1:
        buttons = [{"label": g, "method": "update",
                    "args": [{"visible": [o == g for o in owner]}, {"annotations": annotations(g)}]}
                   for g in names]
        fig.update_layout(updatemenus=[{"buttons": buttons, "direction": "right", "type": "buttons",
                                        "x": 0.0, "xanchor": "left", "y": 1.0, "yanchor": "bottom",
                                        "pad": {"b": 30}, "showactive": True, "active": 0}])
    fig.update_layout(title={"text": title, "y": 0.995, "yanchor": "top"}, height=440 * rows + 90,
                      margin={"l": 0, "r": 0, "t": 110 if len(names) > 1 else 60, "b": 0}, showlegend=False)
    return fig


def rasterise_pattern(
    result: WearingResult, values: Any, *, per: str = "node", pixel: float = 0.005,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Sample a field of the pattern on a regular ``(u, v)`` grid (NaN outside the pattern).

    Parameters
    ----------
    result
        The solved state (its pattern and triangles).
    values
        (n,) nodal values (``per="node"``, interpolated linearly) or (m,) element values
        (``per="element"``, constant per triangle).
    pixel
        Grid spacing [m].

    Returns
    -------
    u, v, grid
        Grid coordinates (nu,), (nv,) [m] and values (nv, nu).
    """
    corners, loop = unwrapped_triangles(result.pattern_coords, result.triangles)
    vals = np.asarray(values, dtype=float)
    tri = np.asarray(result.triangles)
    u0, u1 = float(corners[:, :, 0].min()), float(corners[:, :, 0].max())
    if loop > 0:
        u1 = u0 + loop
    v0, v1 = float(corners[:, :, 1].min()), float(corners[:, :, 1].max())
    u = np.arange(u0 + 0.5 * pixel, u1, pixel)
    v = np.arange(v0 + 0.5 * pixel, v1, pixel)
    grid = np.full((len(v), len(u)), np.nan)
    for e in range(len(tri)):
        c = corners[e]
        i0, i1 = np.searchsorted(u, [c[:, 0].min(), c[:, 0].max()])
        j0, j1 = np.searchsorted(v, [c[:, 1].min(), c[:, 1].max()])
        if i1 <= i0 or j1 <= j0:
            continue
        uu, vv = np.meshgrid(u[i0:i1], v[j0:j1])
        d = np.array([[c[1, 0] - c[0, 0], c[2, 0] - c[0, 0]], [c[1, 1] - c[0, 1], c[2, 1] - c[0, 1]]])
        lam = np.linalg.solve(d, np.stack([uu.ravel() - c[0, 0], vv.ravel() - c[0, 1]]))
        b = np.vstack([1.0 - lam[0] - lam[1], lam])
        inside = np.all(b >= -1e-9, axis=0)
        val = vals[e] * np.ones(b.shape[1]) if per == "element" else vals[tri[e]] @ b
        block = grid[j0:j1, i0:i1].reshape(-1)
        block[inside] = val[inside]
        grid[j0:j1, i0:i1] = block.reshape(j1 - j0, i1 - i0)
    return u, v, grid


def _segments_xy(segments: FloatArray) -> tuple[list[float | None], list[float | None]]:
    xs: list[float | None] = []
    ys: list[float | None] = []
    for seg in 100.0 * segments:
        xs += [float(seg[0, 0]), float(seg[1, 0]), None]
        ys += [float(seg[0, 1]), float(seg[1, 1]), None]
    return xs, ys


def pattern_figure(
    results: Mapping[str, WearingResult], *, title: str = "", cmax: float | None = None,
    trajectories: Mapping[str, Sequence[TensionTrajectory]] | None = None, pixel: float = 0.005,
) -> Any:
    """The flat patterns of several results: pressure (one shared scale) and elastic level α, one row each.

    Zone boundaries are black lines, the trajectories (if given) white lines with dots coloured by
    the major tension (white → red, 0 to the largest tension; hover gives it in N/m).
    """
    if not results:
        raise fail("results", "at least one labelled WearingResult", results)
    go, sp = plotly().graph_objects, plotly().subplots
    labels = list(results)
    top = cmax if cmax is not None else max(float(r.pressure_kpa.max()) for r in results.values()) or 1.0
    levels = [np.ones(len(r.triangles)) if r.element_level is None else np.asarray(r.element_level)
              for r in results.values()]
    alo, ahi = min(float(a.min()) for a in levels), max(float(a.max()) for a in levels)
    if ahi - alo < 1e-9:
        alo, ahi = alo - 0.05, ahi + 0.05
    tmax = max((float(t.tension.max()) for ls in (trajectories or {}).values() for t in ls), default=1.0)
    titles = []
    for k in labels:
        titles += [f"{k}: contact pressure (peak {float(results[k].pressure_kpa.max()):.2f} kPa)",
                   f"{k}: elastic level α"]
    fig = sp.make_subplots(rows=len(labels), cols=2, subplot_titles=titles, horizontal_spacing=0.12,
                           vertical_spacing=0.5 / max(len(labels), 1) if len(labels) > 1 else 0.1)
    for n, (label, alpha) in enumerate(zip(labels, levels, strict=True)):
        res = results[label]
        u, v, pg = rasterise_pattern(res, res.pressure_kpa, pixel=pixel)
        _, _, ag = rasterise_pattern(res, alpha, per="element", pixel=pixel)
        uc, vc = _f32(100.0 * u), _f32(100.0 * v)
        fig.add_trace(go.Heatmap(x=uc, y=vc, z=_f32(pg), coloraxis="coloraxis",
                                 hovertemplate="u %{x:.1f} cm, v %{y:.1f} cm<br>%{z:.2f} kPa<extra></extra>"),
                      row=n + 1, col=1)
        fig.add_trace(go.Heatmap(x=uc, y=vc, z=_f32(ag), coloraxis="coloraxis2",
                                 hovertemplate="u %{x:.1f} cm, v %{y:.1f} cm<br>α = %{z:.2f}<extra></extra>"),
                      row=n + 1, col=2)
        outline, inner = zone_boundary_segments(res.pattern_coords, res.triangles, res.element_zones)
        for col in (1, 2):
            for segs, colour, width in ((outline, "gray", 1), (inner, "black", 2)):
                xs, ys = _segments_xy(segs)
                fig.add_trace(go.Scatter(x=xs, y=ys, mode="lines", line={"color": colour, "width": width},
                                         hoverinfo="skip", showlegend=False), row=n + 1, col=col)
        for tr in (trajectories or {}).get(label, ()):
            uv = 100.0 * tr.uv
            fig.add_trace(go.Scatter(x=_f32(uv[:, 0]), y=_f32(uv[:, 1]), mode="lines+markers",
                                     customdata=_f32(tr.tension), line={"color": "white", "width": 1.5},
                                     marker={"size": 4, "color": _f32(tr.tension), "colorscale": "Reds",
                                             "cmin": 0.0, "cmax": tmax},
                                     showlegend=False,
                                     hovertemplate="major tension %{customdata:.0f} N/m<extra>trajectory</extra>"),
                          row=n + 1, col=1)
        for col in (1, 2):
            fig.update_yaxes(title_text="v [cm]", scaleanchor=f"x{2 * n + col if 2 * n + col > 1 else ''}",
                             row=n + 1, col=col)
        fig.update_xaxes(title_text="u along the loop [cm] (0 = back centre)", row=n + 1, col=1)
    fig.update_layout(
        title={"text": title}, height=260 * len(labels) + 80, margin={"t": 80, "l": 50, "r": 10, "b": 40},
        coloraxis={"colorscale": "Viridis", "cmin": 0.0, "cmax": top,
                   "colorbar": {"title": {"text": "kPa"}, "x": 0.445, "len": 0.9, "thickness": 14}},
        coloraxis2={"colorscale": "Cividis", "cmin": alo, "cmax": ahi,
                    "colorbar": {"title": {"text": "α"}, "x": 1.0, "len": 0.9, "thickness": 14}},
        plot_bgcolor="white")
    return fig


def series_figure(x: Any, series: Mapping[str, Any], *, title: str, xlabel: str, ylabel: Mapping[str, str]) -> Any:
    """Line plots of several series over one axis (one row per series), e.g. a motion's support over time."""
    go, sp = plotly().graph_objects, plotly().subplots
    names = list(series)
    fig = sp.make_subplots(rows=len(names), cols=1, shared_xaxes=True, vertical_spacing=0.08)
    for n, name in enumerate(names):
        fig.add_trace(go.Scatter(x=np.asarray(x, dtype=float), y=np.asarray(series[name], dtype=float),
                                 mode="lines+markers", name=name), row=n + 1, col=1)
        fig.update_yaxes(title_text=ylabel.get(name, name), row=n + 1, col=1)
    fig.update_xaxes(title_text=xlabel, row=len(names), col=1)
    fig.update_layout(title={"text": title}, height=220 * len(names) + 90, margin={"t": 60, "b": 40})
    return fig
