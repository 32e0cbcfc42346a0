"""The analytic shape of the parametric pregnant torso: superelliptic sections, the bulge, the fundus and the band."""

from __future__ import annotations

import math

import numpy as np

from .._typing import FloatArray
from . import growth
from .growth import LEVELS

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
