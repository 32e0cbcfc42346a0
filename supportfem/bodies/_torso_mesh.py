"""The triangle mesh of the parametric torso: rows at the anatomical levels, columns around, capped ends."""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np

from .._typing import FloatArray, IntArray
from . import growth
from ._torso_shape import _CAP_RINGS, _SUPPORT_MIN_DOWN, _bulge_profile, _Shape


def _row_heights(shape: _Shape, resolution: float) -> tuple[FloatArray, dict[str, int]]:
    """Row heights (strictly increasing) and the row index of each landmark level."""
    z_crease = shape.z["hip_crease"]
    marks = {
        "pubic_symphysis": shape.z_s,
        "navel": shape.z_n,
        "fundus": shape.z_f,
        "iliac_crest": shape.z["iliac_crest"],
        "lateral_waist": shape.z["waist"],
    }
    breaks = [shape.z_bottom, z_crease, shape.z_top]
    for zm in marks.values():
        if all(abs(zm - zb) > 0.25 * resolution for zb in breaks):
            breaks.append(zm)
    breaks = sorted(breaks)
    zd = np.linspace(shape.z_bottom, shape.z_top, 2001)
    length = shape.meridian_length(zd)
    rows: list[float] = [breaks[0]]
    for z0, z1 in itertools.pairwise(breaks):
        h = resolution if z0 >= z_crease - 1e-12 else 2.0 * resolution
        l0, l1 = np.interp([z0, z1], zd, length)
        n = max(1, math.ceil((l1 - l0) / (0.98 * h)))
        targets = np.linspace(l0, l1, n + 1)[1:]
        zs = np.interp(targets, length, zd)
        zs[-1] = z1
        rows.extend(float(v) for v in zs)
    z_rows = np.array(rows)
    index = {name: int(np.argmin(np.abs(z_rows - zm))) for name, zm in marks.items()}
    return z_rows, index


def _row_angles(shape: _Shape, z_rows: FloatArray, n_cols: int) -> FloatArray:
    """(n_rows, n_cols) polar angles at equal arc length along each half-section."""
    half = n_cols // 2
    dense = np.linspace(-0.5 * np.pi, 0.5 * np.pi, 16 * half + 1)
    x, y = shape.xy(dense[None, :], z_rows[:, None])
    arc = np.concatenate([np.zeros((len(z_rows), 1)), np.cumsum(np.hypot(np.diff(x), np.diff(y)), axis=1)], axis=1)
    theta = np.empty((len(z_rows), n_cols))
    frac = np.arange(half + 1) / half
    for i in range(len(z_rows)):
        right = np.interp(frac * arc[i, -1], arc[i], dense)
        right[0], right[-1] = -0.5 * np.pi, 0.5 * np.pi
        theta[i, : half + 1] = right
        theta[i, half + 1 :] = np.pi - right[1:half][::-1]
    return theta


def _grid_triangles(vertices: FloatArray, n_rows: int, n_cols: int) -> IntArray:
    i, j = np.meshgrid(np.arange(n_rows - 1), np.arange(n_cols), indexing="ij")
    a = (i * n_cols + j).ravel()
    b = (i * n_cols + (j + 1) % n_cols).ravel()
    c = ((i + 1) * n_cols + (j + 1) % n_cols).ravel()
    d = ((i + 1) * n_cols + j).ravel()
    ac = np.linalg.norm(vertices[a] - vertices[c], axis=1)
    bd = np.linalg.norm(vertices[b] - vertices[d], axis=1)
    short = (ac <= bd)[:, None]
    t1 = np.where(short, np.stack([a, b, c], 1), np.stack([a, b, d], 1))
    t2 = np.where(short, np.stack([a, c, d], 1), np.stack([b, c, d], 1))
    return np.concatenate([t1, t2]).astype(np.int64)


def _cap(
    ring_ids: IntArray, ring_xyz: FloatArray, centre: FloatArray, first_id: int, top: bool
) -> tuple[FloatArray, IntArray]:
    """Concentric rings + a centre fan closing a section loop (normal +z if ``top``)."""
    n = len(ring_ids)
    verts, ids = [], [ring_ids]
    nid = first_id
    for k in range(1, _CAP_RINGS):
        s = 1.0 - k / _CAP_RINGS
        verts.append(centre + s * (ring_xyz - centre))
        ids.append(np.arange(nid, nid + n))
        nid += n
    verts.append(centre[None, :])
    c_id = nid
    jj = np.arange(n)
    tris = []
    for k in range(_CAP_RINGS - 1):
        o, i = ids[k], ids[k + 1]
        tris.append(np.stack([o[jj], o[(jj + 1) % n], i[jj]], 1))
        tris.append(np.stack([o[(jj + 1) % n], i[(jj + 1) % n], i[jj]], 1))
    inner = ids[-1]
    tris.append(np.stack([inner[jj], inner[(jj + 1) % n], np.full(n, c_id)], 1))
    t = np.concatenate(tris)
    if not top:
        t = t[:, ::-1]
    return np.concatenate(verts), t.astype(np.int64)


def _vertex_normals(v: FloatArray, t: IntArray) -> FloatArray:
    fn = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    vn = np.zeros_like(v)
    for k in range(3):
        np.add.at(vn, t[:, k], fn)
    return np.asarray(vn / np.linalg.norm(vn, axis=1)[:, None])


def _build(shape: _Shape, resolution: float) -> dict[str, Any]:
    """Vertices, triangles, landmarks, regions, thickness and bulge weights of the torso mesh."""
    z_rows, mark_rows = _row_heights(shape, resolution)
    n_rows = len(z_rows)
    sample = z_rows[:: max(1, n_rows // 48)]
    max_perimeter = max(shape.perimeter(float(z), 1024) for z in sample)
    n_cols = 8 * max(2, math.ceil(max_perimeter / (8.0 * resolution)))
    theta = _row_angles(shape, z_rows, n_cols)
    x, y = shape.xy(theta, z_rows[:, None])
    zz = np.broadcast_to(z_rows[:, None], x.shape)
    side = np.stack([x, y, zz], axis=-1).reshape(-1, 3)
    tris = [_grid_triangles(side, n_rows, n_cols)]
    verts = [side]
    n_side = len(side)
    cols = np.arange(n_cols)
    for top in (False, True):
        row = n_rows - 1 if top else 0
        ring_ids = row * n_cols + cols
        centre = np.array([0.0, float(shape.centre_y(z_rows[row])), z_rows[row]])
        first = sum(len(v) for v in verts)
        cap_v, cap_t = _cap(ring_ids, side[ring_ids], centre, first, top)
        verts.append(cap_v)
        tris.append(cap_t)
    vertices = np.concatenate(verts)
    triangles = np.concatenate(tris)
    normals = _vertex_normals(vertices, triangles)

    th = np.empty(len(vertices))
    th[:n_side] = theta.ravel()
    cap = vertices[n_side:]
    th[n_side:] = np.arctan2(cap[:, 1] - shape.centre_y(cap[:, 2]), cap[:, 0])
    zv = vertices[:, 2]
    is_side = np.arange(len(vertices)) < n_side

    front = n_cols // 2
    landmarks: dict[str, int] = {}
    for name in ("pubic_symphysis", "navel", "fundus"):
        landmarks[name] = mark_rows[name] * n_cols + front
    for name, level in (("iliac_crest", "iliac_crest"), ("lateral_waist", "lateral_waist")):
        ids = mark_rows[level] * n_cols + cols
        landmarks[f"{name}_right"] = int(ids[np.argmax(side[ids, 0])])
        landmarks[f"{name}_left"] = int(ids[np.argmin(side[ids, 0])])

    z_f = float(side[landmarks["fundus"], 2])
    z_n = float(side[landmarks["navel"], 2])
    off_front = np.abs(np.angle(np.exp(1j * (th - 0.5 * np.pi))))
    off_back = np.abs(np.angle(np.exp(1j * (th + 0.5 * np.pi))))
    off_side = np.minimum(np.abs(np.angle(np.exp(1j * th))), np.abs(np.angle(np.exp(1j * (th - np.pi)))))
    z = shape.z
    abdomen = is_side & (zv >= shape.z_s - 1e-9) & (zv <= z_f + 1e-9) & (off_front <= math.radians(60.0))
    support = abdomen & (zv <= z_n + 1e-9) & (normals[:, 2] <= -_SUPPORT_MIN_DOWN)
    lumbar = is_side & (zv >= z["lumbosacral"]) & (zv <= z["thoracolumbar"]) & (off_back <= math.radians(45.0))
    waist_top = z["waist"] + (z["waist"] - z["iliac_crest"])
    lateral = is_side & (zv >= z["iliac_crest"] - 1e-9) & (zv <= waist_top) & (off_side <= math.radians(25.0))
    belt = is_side & (zv >= shape.z_s - 1e-9) & (zv <= z["underbust"] + 1e-9)
    regions = {
        "abdomen": np.flatnonzero(abdomen),
        "support_target": np.flatnonzero(support),
        "lumbar": np.flatnonzero(lumbar),
        "lateral_waist": np.flatnonzero(lateral),
        "belt_region": np.flatnonzero(belt),
    }
    bmi0 = shape.mass0 / shape.height**2
    t_front = growth.abdominal_tissue_thickness(shape.week, bmi0)
    s = np.sin(th)
    thickness = t_front * (0.6 + 0.4 * np.maximum(s, 0.0) ** 2 + 0.2 * np.maximum(-s, 0.0) ** 2)
    u = (zv - shape.z_s) / (shape.z_e - shape.z_s)
    bulge_weights = np.where(is_side, _bulge_profile(u) * np.maximum(s, 0.0) ** 2, 0.0)
    return {
        "vertices": vertices,
        "triangles": triangles,
        "landmark_ids": landmarks,
        "regions": regions,
        "thickness": thickness,
        "bulge_weights": bulge_weights,
        "grid": (n_rows, n_cols),
    }
