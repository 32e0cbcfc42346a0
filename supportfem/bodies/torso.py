"""The parametric pregnant torso: a smooth surface ``r(θ, z)`` triangulated on a (θ, z) grid.

Frame: ``z`` up, metres, the origin on the floor below the body's axis, the front facing
``+y``, the subject's right at ``+x``. The surface runs from the upper thighs
(:data:`~supportfem.bodies.growth.LEVELS` ``bottom``) to just under the bust (``top``); both
ends are closed by flat caps, so the mesh is watertight and outward oriented by construction.

Cross-section at height ``z``, in polar coordinates ``(ρ, θ)`` about the section centre
``(0, y_c(z))`` (``θ = −π/2`` at the back, ``+π/2`` at the front)::

    ρ(θ, z) = S(θ; a(z)·(1 + ε B(z)), b(θ, z), p(θ, z)) · (1 − n(z) N(θ)) + I(θ, z)

* ``S`` is a superellipse ``(|cos θ / a|^p + |sin θ / b|^p)^(−1/p)`` whose depth ``b`` and
  exponent ``p`` blend smoothly from the front values ``(b_f, p_f ≈ 2)`` to the back values
  ``(b_b, p_b ≈ 2.5)`` with the weights ``(1 ± sin θ)/2`` — a rounded front, a *flattened
  back*, the *lateral waist* where the half-breadth ``a(z)`` is smallest;
* ``a, b_f, b_b, y_c, p_f, p_b, n`` interpolate (monotone PCHIP) between the anatomical levels
  of :data:`~supportfem.bodies.growth.LEVELS`, their girths from
  :func:`~supportfem.bodies.growth.nonpregnant_girths` at the pre-pregnancy mass plus the
  maternal fat gain, the chest girth grown by
  :func:`~supportfem.bodies.growth.chest_girth_increase`;
* the **abdominal bulge** adds ``P f(u)`` to the front depth ``b_f`` with
  ``u = (z − z_s)/(z_e − z_s)``, ``f ∝ u²(1 − u)³`` (peak 1 at ``u = 0.4``): zero slope at the
  pubic symphysis ``z_s``, a steep *underside* whose outward normal points down (the
  support target), the fundus at ``u = 0.8`` and a tail to ``z_e``. ``P`` is
  :func:`~supportfem.bodies.growth.abdominal_protrusion`; the fundus height ``z_f`` is solved
  so that the tape length from the symphysis to the fundus over the anterior midline equals
  :func:`~supportfem.bodies.growth.fundal_height` (McDonald's rule);
* the girth at the navel is matched to the non-pregnant girth plus
  :func:`~supportfem.bodies.growth.navel_girth_increase` by a smooth widening
  ``ε B(z)`` (``B`` a Gaussian of width 0.05 H about the navel) of the half-breadth;
* ``I`` is a 3 mm lateral ridge at the *iliac crests*; ``n(z) N(θ)`` the notches between the
  thighs at the front and back below the crotch (the thighs are merged into the lower cap).

Rows are spaced evenly along the longest meridian and vertices evenly in arc length along
each half-section, so the default ``resolution`` of 2.5 mm is the longest edge of the
contact region — four times finer than a 1 cm belt mesh; below the inguinal crease the rows
are twice as coarse.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np

from .._typing import FloatArray, IntArray
from .._validation import check_real, fail
from . import growth
from .growth import LEVELS
from .posture import PostureState, resolve_posture
from .skeleton import Skeleton, posed_vertices
from .triangulated import TriangulatedBody

__all__ = ["PregnantTorso"]


_LEVEL_NAMES = ("bottom", "crotch", "symphysis", "hip", "iliac_crest", "navel", "waist", "underbust", "top")
# per level: depth/breadth, back fraction of the depth, centre offset y_c [m, reference woman],
# front exponent, back exponent, thigh-notch depth (fraction of the radius)
_SHAPE = np.array(
    [
        [0.52, 0.50, -0.004, 2.5, 2.5, 0.30],
        [0.60, 0.52, -0.008, 2.3, 2.3, 0.12],
        [0.66, 0.55, -0.010, 2.1, 2.1, 0.00],
        [0.68, 0.56, -0.010, 2.1, 2.2, 0.00],
        [0.70, 0.52, -0.002, 2.0, 2.4, 0.00],
        [0.72, 0.50, 0.000, 2.0, 2.6, 0.00],
        [0.72, 0.48, 0.003, 2.0, 2.6, 0.00],
        [0.74, 0.50, -0.004, 2.0, 2.5, 0.00],
        [0.75, 0.50, -0.006, 2.0, 2.4, 0.00],
    ]
)
_BUMP_A, _BUMP_B = 2.0, 3.0  # f ∝ u^A (1 − u)^B, peak at u = A / (A + B) = 0.4
_FUNDUS_U = 0.8  # the fundus sits at u = 0.8 of the bulge; the tail runs on to u = 1
_ILIAC_RIDGE = 0.003  # [m] for the reference woman
_SUPPORT_MIN_DOWN = math.sin(math.radians(10.0))
_CAP_RINGS = 4
_MIN_BMI = 16.0


def _superellipse(
    cos_t: FloatArray, sin_t: FloatArray, a: FloatArray, b: FloatArray, p: FloatArray
) -> FloatArray:
    """Radius of ``|x/a|^p + |y/b|^p = 1`` in the direction ``(cos, sin)``."""
    return np.asarray((np.abs(cos_t / a) ** p + np.abs(sin_t / b) ** p) ** (-1.0 / p))


def _bump_angle(theta: FloatArray, centre: float, half_width: float) -> FloatArray:
    d = np.abs(np.mod(theta - centre + np.pi, 2.0 * np.pi) - np.pi)
    return np.where(d < half_width, np.cos(0.5 * np.pi * d / half_width) ** 2, 0.0)


def _bulge_profile(u: FloatArray) -> FloatArray:
    """``f(u) = u²(1 − u)³ / f_max`` on [0, 1], 0 outside; peak 1 at u = 0.4."""
    uc = np.clip(u, 0.0, 1.0)
    peak = _BUMP_A / (_BUMP_A + _BUMP_B)
    fmax = peak**_BUMP_A * (1.0 - peak) ** _BUMP_B
    return np.asarray(uc**_BUMP_A * (1.0 - uc) ** _BUMP_B / fmax)


class _Shape:
    """The parametric surface of one subject (all lengths in metres)."""

    def __init__(self, week: float, height: float, mass: float) -> None:
        from scipy.interpolate import PchipInterpolator

        self.week, self.height = week, height
        # pre-pregnancy mass: current mass minus the mean gain, but not below BMI 16
        self.mass0 = max(growth.pre_pregnancy_mass(mass, week), _MIN_BMI * height * height)
        m_eff = self.mass0 + growth.maternal_fat_gain(week)
        k = growth.girth_scale(height, m_eff)
        self.k = k
        self.z = {name: getattr(LEVELS, name) * height for name in LEVELS.__dataclass_fields__}
        girths = growth.nonpregnant_girths(height, m_eff)
        chest = growth.chest_girth_increase(week)
        girths["underbust"] += chest
        girths["top"] += chest
        zl = np.array([self.z[n] for n in _LEVEL_NAMES])
        a_l, bf_l, bb_l = [], [], []
        for name, row in zip(_LEVEL_NAMES, _SHAPE, strict=True):
            aspect, back, _, pf, pb, notch = row
            unit = self._unit_perimeter(aspect, back, pf, pb, notch)
            breadth = girths[name] / unit
            a_l.append(0.5 * breadth)
            bf_l.append(aspect * (1.0 - back) * breadth)
            bb_l.append(aspect * back * breadth)
        table = np.column_stack([a_l, bf_l, bb_l, _SHAPE[:, 2] * k, _SHAPE[:, 3], _SHAPE[:, 4], _SHAPE[:, 5]])
        self._params = PchipInterpolator(zl, table)  # a, b_f, b_b, y_c, p_f, p_b, notch
        self.z_bottom, self.z_top = float(zl[0]), float(zl[-1])
        self.z_s, self.z_n = self.z["symphysis"], self.z["navel"]
        self.eps, self.band_sigma = 0.0, 0.05 * height
        self.girth0_navel = growth.nonpregnant_girths(height, self.mass0)["navel"]
        self.protrusion = growth.abdominal_protrusion(week)
        self.sfh = growth.fundal_height(week)
        self.z_f = self._solve_fundus()
        self.girth_target = self.girth0_navel + growth.navel_girth_increase(week)
        self.eps = self._solve_band()

    # ---------------------------------------------------------------- construction
    @staticmethod
    def _unit_perimeter(aspect: float, back: float, pf: float, pb: float, notch: float) -> float:
        t = np.linspace(-0.5 * np.pi, 1.5 * np.pi, 4097)
        s, c = np.sin(t), np.cos(t)
        b = 0.5 * (1 + s) * aspect * (1 - back) + 0.5 * (1 - s) * aspect * back
        p = 0.5 * (1 + s) * pf + 0.5 * (1 - s) * pb
        rho = _superellipse(c, s, np.full_like(t, 0.5), b, p)
        rho = rho * (1.0 - notch * (_bump_angle(t, 0.5 * np.pi, 0.6) + _bump_angle(t, -0.5 * np.pi, 0.6)))
        return float(np.sum(np.hypot(np.diff(rho * c), np.diff(rho * s))))

    @property
    def z_e(self) -> float:
        """Upper end of the bulge tail [m]."""
        return float(self.z_s + (self.z_f - self.z_s) / _FUNDUS_U)

    def bulge(self, z: FloatArray) -> FloatArray:
        """Added front depth [m] at heights ``z``."""
        u = (np.asarray(z) - self.z_s) / (self.z_e - self.z_s)
        return self.protrusion * _bulge_profile(u)

    def band(self, z: FloatArray) -> FloatArray:
        return np.asarray(1.0 + self.eps * np.exp(-(((np.asarray(z) - self.z_n) / self.band_sigma) ** 2)))

    def front_y(self, z: FloatArray, *, with_bulge: bool = True) -> FloatArray:
        """y of the anterior midline [m]."""
        z = np.asarray(z, dtype=float)
        prm = self._params(z)
        depth = prm[..., 1] + (self.bulge(z) if with_bulge else 0.0)
        return np.asarray(prm[..., 3] + depth * (1.0 - prm[..., 6]))

    def _front_arc(self, z0: float, z1: float, n: int = 4001) -> float:
        z = np.linspace(z0, z1, n)
        y = self.front_y(z)
        return float(np.sum(np.hypot(np.diff(z), np.diff(y))))

    def _solve_fundus(self) -> float:
        from scipy.optimize import brentq

        lo = self.z_s + 0.3 * self.sfh
        hi = self.z_top - 0.005
        if self._set_fundus(hi) < self.sfh:
            return hi
        return float(brentq(lambda zf: self._set_fundus(zf) - self.sfh, lo, hi, xtol=1e-10))

    def _set_fundus(self, zf: float) -> float:
        self.z_f = zf
        return self._front_arc(self.z_s, zf)

    def _solve_band(self) -> float:
        from scipy.optimize import brentq

        def excess(eps: float) -> float:
            self.eps = eps
            return self.perimeter(self.z_n) - self.girth_target

        lo, hi = -0.3, 0.5
        if excess(lo) > 0.0:
            return lo
        if excess(hi) < 0.0:
            return hi
        return float(brentq(excess, lo, hi, xtol=1e-12))

    # ---------------------------------------------------------------- evaluation
    def radius(self, theta: FloatArray, z: FloatArray) -> FloatArray:
        """Polar radius ρ(θ, z) about the section centre [m] (``theta`` and ``z`` broadcast)."""
        return self._polar(np.asarray(theta, float), np.asarray(z, float))[0]

    def _polar(self, theta: FloatArray, z: FloatArray) -> tuple[FloatArray, FloatArray]:
        prm = self._params(z)
        a = prm[..., 0] * self.band(z)
        bf = prm[..., 1] + self.bulge(z)
        bb, yc, pf, pb, notch = (prm[..., k] for k in range(2, 7))
        s, c = np.sin(theta), np.cos(theta)
        wf, wb = 0.5 * (1.0 + s), 0.5 * (1.0 - s)
        rho = _superellipse(c, s, a, wf * bf + wb * bb, wf * pf + wb * pb)
        rho = rho * (1.0 - notch * (_bump_angle(theta, 0.5 * np.pi, 0.6) + _bump_angle(theta, -0.5 * np.pi, 0.6)))
        ridge = _bump_angle(theta, 0.0, 0.9) + _bump_angle(theta, np.pi, 0.9)
        zi = self.z["iliac_crest"]
        rho = rho + _ILIAC_RIDGE * self.k * ridge * np.exp(-(((z - zi) / (0.012 * self.height)) ** 2))
        return np.asarray(rho), np.asarray(yc)

    def xy(self, theta: FloatArray, z: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Section points ``(x, y)`` [m] at polar angles ``theta`` and heights ``z`` (broadcast)."""
        theta = np.asarray(theta, float)
        rho, yc = self._polar(theta, np.asarray(z, float))
        return rho * np.cos(theta), yc + rho * np.sin(theta)

    def centre_y(self, z: FloatArray) -> FloatArray:
        return np.asarray(self._params(np.asarray(z, float))[..., 3])

    def perimeter(self, z: float, n: int = 4096) -> float:
        t = np.linspace(-0.5 * np.pi, 1.5 * np.pi, n + 1)
        x, y = self.xy(t, np.full_like(t, z))
        return float(np.sum(np.hypot(np.diff(x), np.diff(y))))

    def meridian_length(self, z: FloatArray) -> FloatArray:
        """Cumulative length along z of the longest of 17 meridians (right half) [m]."""
        t = np.linspace(-0.5 * np.pi, 0.5 * np.pi, 17)[:, None]
        x, y = self.xy(t, z[None, :])
        seg = np.hypot(np.hypot(np.diff(x, axis=1), np.diff(y, axis=1)), np.diff(z)[None, :])
        return np.concatenate([[0.0], np.cumsum(seg.max(axis=0))])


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


class PregnantTorso(TriangulatedBody):
    """Parametric pregnant torso, from the upper thighs to just under the bust.

    A watertight, outward-oriented :class:`~supportfem.bodies.triangulated.TriangulatedBody`
    whose shape follows the growth rules of :mod:`supportfem.bodies.growth` (see the module
    docstring for the surface). Frame: z up [m], origin on the floor under the body axis,
    front towards +y, the subject's right towards +x.

    Parameters
    ----------
    gestational_week
        Completed weeks of pregnancy, in [20, 40].
    height
        Stature [m], in [1.50, 1.80].
    mass
        Current (pregnant) body mass [kg], in [45, 95], with a body-mass index in [15, 45].
        The shape uses the pre-pregnancy mass, estimated as ``mass`` minus the mean
        gestational gain (:func:`~supportfem.bodies.growth.gestational_weight_gain`) and not
        less than BMI 16, plus the maternal fat gain.
    resolution
        Longest edge length in the contact region [m], in [0.001, 0.05] (default 2.5 mm:
        4× finer than a 1 cm belt mesh; 162k triangles for the default subject, 127k–209k
        over the validity ranges; 3 mm gives ≤ 150k everywhere). Use 0.01–0.025 for fast tests.
    name
        Label (default ``"pregnant torso, week W"``).
    check
        Validate the mesh (watertight, oriented, no degenerate triangle).

    Attributes
    ----------
    landmarks
        ``navel``, ``pubic_symphysis``, ``fundus`` (anterior midline), ``iliac_crest_left`` /
        ``_right`` (lateral points of the iliac crests), ``lateral_waist_left`` / ``_right``
        (lateral points of the natural waist) — each a mesh vertex (:attr:`landmark_vertices`).
    regions
        Vertex ids: ``abdomen`` (front ±60° about the midline, symphysis to fundus),
        ``support_target`` Ω_s (the abdomen vertices between the symphysis and the navel whose
        outward normal points down by at least 10°, ``n_z ≤ −sin 10°``: the underside of the
        bulge the belt is meant to lift), ``lumbar`` (back ±45°, L5/S1 to T12/L1),
        ``lateral_waist`` (sides ±25°, iliac crest to the same distance above the natural waist)
        and ``belt_region`` (the side wall from the symphysis to the under-bust line).
    tissue_thickness
        (n_vertices,) skin + subcutaneous fat [m]: the anterior value of
        :func:`~supportfem.bodies.growth.abdominal_tissue_thickness` (≈ 11–12 mm) at the
        front, 0.6× at the flanks (Hwang 2021: lateral sites often < 6–7 mm) and 0.8× at the back
        (low trust), blended as ``0.6 + 0.4 sin₊²θ + 0.2 sin₋²θ``.
    tissue
        :class:`~supportfem.materials.tissue.SoftTissueContact` (documented parameters): the torso is
        soft, and :func:`~supportfem.solve_wearing` presses the belt into this layer by default
        (also on its :meth:`posed` bodies, which keep the thickness and the law).
    bulge_weights
        (n_vertices,) weight of the anterior abdominal wall in the volume-preserving posture
        correction (:mod:`supportfem.bodies.skeleton`).
    """

    def __init__(
        self,
        gestational_week: float = 30.0,
        height: float = 1.63,
        mass: float = 65.0,
        *,
        resolution: float = 0.0025,
        name: str | None = None,
        check: bool = True,
    ) -> None:
        w = check_real(gestational_week, "gestational_week", low=20.0, high=40.0)
        h = check_real(height, "height", low=1.50, high=1.80)
        m = check_real(mass, "mass", low=45.0, high=95.0)
        bmi = m / (h * h)
        if not 15.0 <= bmi <= 45.0:
            raise fail("mass", f"a mass giving a body-mass index in [15, 45] at height {h:g} m", mass)
        res = check_real(resolution, "resolution", low=0.001, high=0.05)
        shape = _Shape(w, h, m)
        parts = _build(shape, res)
        self.gestational_week, self.height, self.mass, self.resolution = w, h, m, res
        self._shape = shape
        self.landmark_vertices: dict[str, int] = dict(parts["landmark_ids"])
        self.bulge_weights: FloatArray = parts["bulge_weights"]
        self.bulge_weights.setflags(write=False)
        self.grid_shape: tuple[int, int] = parts["grid"]
        verts = parts["vertices"]
        super().__init__(
            verts,
            parts["triangles"],
            landmarks={k: verts[i] for k, i in self.landmark_vertices.items()},
            regions=parts["regions"],
            tissue_thickness=parts["thickness"],
            name=name if name is not None else f"pregnant torso, week {w:g}",
            check=check,
        )

    # ---------------------------------------------------------------- growth quantities
    @property
    def levels(self) -> dict[str, float]:
        """Heights [m] of the anatomical levels (:class:`~supportfem.bodies.growth.BodyLevels`)."""
        return dict(self._shape.z)

    @property
    def navel_height(self) -> float:
        """Height of the navel [m]."""
        return float(self.landmarks["navel"][2])

    @property
    def symphysis_height(self) -> float:
        """Height of the upper border of the pubic symphysis [m]."""
        return float(self.landmarks["pubic_symphysis"][2])

    @property
    def fundus_height(self) -> float:
        """Height (z) of the uterine fundus on the anterior midline [m]."""
        return float(self._shape.z_f)

    @property
    def fundal_height(self) -> float:
        """Symphysis–fundal height [m]: tape length over the anterior midline of the model.

        Equal to :func:`~supportfem.bodies.growth.fundal_height` (McDonald's rule) except
        where the fundus would rise above the top cut: it is then held 5 mm below it and the
        tape is short (by < 1 cm for a 1.50 m woman at 40 weeks).
        """
        return self._shape._front_arc(self._shape.z_s, self._shape.z_f)

    @property
    def protrusion(self) -> float:
        """Forward displacement of the anterior midline at the peak of the bulge [m]."""
        return float(self._shape.protrusion)

    @property
    def pre_pregnancy_mass(self) -> float:
        """Estimated non-pregnant mass [kg]."""
        return float(self._shape.mass0)

    @property
    def abdominal_load(self) -> float:
        """Weight of uterus + contents ``W_b`` [N] at this week (:func:`~supportfem.bodies.growth.abdominal_load`)."""
        return growth.abdominal_load(self.gestational_week)

    def girth_at(self, z: float) -> float:
        """Girth of the (rest) surface at height ``z`` [m], from the parametric section."""
        zz = check_real(z, "z", low=self._shape.z_bottom, high=self._shape.z_top)
        return self._shape.perimeter(zz)

    def baseline_front(self, z: float) -> float:
        """y [m] of the anterior midline at height ``z`` without the uterine bulge."""
        zz = check_real(z, "z", low=self._shape.z_bottom, high=self._shape.z_top)
        return float(self._shape.front_y(np.asarray(zz), with_bulge=False))

    def front_profile(self, z: float) -> float:
        """y [m] of the anterior midline at height ``z`` (with the bulge)."""
        zz = check_real(z, "z", low=self._shape.z_bottom, high=self._shape.z_top)
        return float(self._shape.front_y(np.asarray(zz)))

    # ---------------------------------------------------------------- postures
    @property
    def skeleton(self) -> Skeleton:
        """The skinning skeleton of this torso (:class:`~supportfem.bodies.skeleton.Skeleton`), from its levels."""
        if "skeleton" not in self._cache:
            z = self.levels
            shape = self._shape

            def back(zz: float) -> float:
                return float(shape.xy(np.array([-0.5 * np.pi]), np.array([zz]))[1][0])

            self._cache["skeleton"] = Skeleton.from_levels(
                z,
                back_y=(back(z["lumbosacral"]), back(z["thoracolumbar"])),
                front_y=float(shape.front_y(np.asarray(z["hip_crease"]), with_bulge=False)),
                centre_y=float(shape.centre_y(np.asarray(z["symphysis"]))),
                spine_depth=0.07 * shape.k,
                hip_split=0.04 * shape.k,
            )
        skel: Skeleton = self._cache["skeleton"]
        return skel

    def posed(self, posture: str | PostureState = "standing", *, check_range: bool = True) -> TriangulatedBody:
        """The torso deformed into ``posture`` (same vertex ids, landmarks carried along).

        ``posture`` is ``"standing"``, ``"walking"``, ``"turning"``, ``"sitting"`` or a
        :class:`~supportfem.bodies.posture.PostureState`; ``check_range`` rejects states
        outside the documented joint ranges (:data:`~supportfem.bodies.posture.JOINT_RANGES`).
        """
        state = resolve_posture(posture, check_range=check_range)
        v = posed_vertices(self, state)
        body = self.with_vertices(v, check=False)
        body.name = f"{self.name}, {posture if isinstance(posture, str) else 'posed'}"
        return body

    def __repr__(self) -> str:
        return (
            f"PregnantTorso(week={self.gestational_week:g}, height={self.height:g} m, mass={self.mass:g} kg; "
            f"{self.n_vertices} vertices, {self.n_triangles} triangles)"
        )
