"""Rigid body surfaces the belt is worn on, and the closest-point query contract.

Every body answers :meth:`Body.query`: for points ``x`` (n, 3) [m] it returns a
:class:`SurfaceQuery` with the signed gap ``g`` (> 0 outside the body) [m], the outward
unit normal ``n`` at the closest surface point and, where the body can give it, the
Hessian of the signed distance ``H = ∇n`` (n, 3, 3) [1/m], which makes the contact
tangent exact. :meth:`Body.cross_section` gives the closed section polygon at a height,
used to place the flat pattern on the body before the first solve.

Analytic bodies (axis ``z`` through the origin): :class:`Cylinder`, :class:`EllipticCylinder`,
:class:`Cone`. The triangulated body lives in :mod:`supportfem.bodies.triangulated`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._typing import FloatArray
from .._validation import check_array, check_int, check_positive, check_real, fail

#: Range [m] of the dimensions of the analytic bodies: beyond it their closest-point formulas
#: overflow or underflow (a 1e-300 m or 1e300 m ellipse gave NaN normals), and no body is that size.
BODY_SIZE_RANGE = (1e-6, 1e6)


def _size(value: object, name: str) -> float:
    """A body dimension [m] within :data:`BODY_SIZE_RANGE`."""
    return check_real(value, name, low=BODY_SIZE_RANGE[0], high=BODY_SIZE_RANGE[1])

__all__ = [
    "Body",
    "Cone",
    "Cylinder",
    "EllipticCylinder",
    "RigidlyMovedBody",
    "SurfaceQuery",
    "ellipse_perimeter",
]


@dataclass(frozen=True)
class SurfaceQuery:
    """Closest-point answer for ``n`` query points.

    Attributes
    ----------
    gap
        (n,) signed distance to the surface [m], positive outside the body.
    normal
        (n, 3) outward unit normal of the surface at the closest point.
    closest
        (n, 3) closest point on the surface [m].
    hessian
        (n, 3, 3) Hessian of the signed distance ``∇n`` [1/m], or ``None`` when the body
        cannot give it (the contact tangent then neglects the curvature term).
    face
        (n,) index of the closest triangle for triangulated bodies, else ``None``.
    barycentric
        (n, 3) barycentric coordinates of the closest point in ``face``, else ``None``.
    normal_jacobian
        (n, 3, 3) ``∂n/∂x`` [1/m] of the normal carried by the closest point where it is not the
        (symmetric) ``hessian`` — a smoothed surface whose normal field is interpolated — else ``None``.
    foot_jacobian
        (n, 3, 3) ``∂(b1, b2, g)/∂x`` of a smoothed triangulated surface (rows: the gradients of two
        barycentric coordinates of the foot [1/m] and of the gap, which differs from ``normal`` by
        ~1e-3 there; NaN rows at focal points), else ``None`` (then ``∇g = normal``).
    """

    gap: FloatArray
    normal: FloatArray
    closest: FloatArray
    hessian: FloatArray | None = None
    face: NDArray[np.int64] | None = None
    barycentric: FloatArray | None = None
    normal_jacobian: FloatArray | None = None
    foot_jacobian: FloatArray | None = None


@runtime_checkable
class Body(Protocol):
    """What the contact solver needs from a body surface.

    A body may also say what it is made of with a ``tissue`` attribute: the normal contact law of
    its soft layer (:attr:`~supportfem.bodies.triangulated.TriangulatedBody.tissue`), or ``None`` for
    a rigid body (the analytic bodies here; a body without the attribute counts as rigid).
    :func:`supportfem.solve_wearing` presses the belt into that tissue unless told otherwise.
    """

    def query(self, points: ArrayLike) -> SurfaceQuery:
        """Closest-point query for ``points`` (n, 3) [m]."""
        ...

    def cross_section(self, height: float, n_points: int = 256) -> FloatArray:
        """Closed section polygon of the body at ``z = height``.

        Returns (n_points, 2) ``(x, y)`` [m], counter-clockwise seen from +z, starting at
        the back (the direction -y) so that the front (+y) is reached half-way.
        """
        ...


def _points(points: ArrayLike) -> FloatArray:
    x = check_array(points, "points", ndim=2)
    if x.shape[1] != 3:
        raise fail("points", "an array of shape (n, 3)", f"shape {x.shape}")
    return x


def _hoop_hessian(x: FloatArray, factor: FloatArray) -> FloatArray:
    """``factor * e_θ ⊗ e_θ`` for points ``x`` about the z axis."""
    r = np.hypot(x[:, 0], x[:, 1])
    r = np.where(r > 0.0, r, 1.0)
    et = np.stack([-x[:, 1] / r, x[:, 0] / r, np.zeros(len(x))], axis=1)
    hessian: FloatArray = factor[:, None, None] * et[:, :, None] * et[:, None, :]
    return hessian


def _angles_from_back(n_points: int) -> FloatArray:
    return -0.5 * np.pi + 2.0 * np.pi * np.arange(n_points) / n_points


@dataclass(frozen=True)
class Cylinder:
    """Circular cylinder of ``radius`` [m] about the z axis (infinite along z)."""

    tissue: ClassVar[None] = None  # rigid: the penalty law is the default contact
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _size(self.radius, "radius"))

    def query(self, points: ArrayLike) -> SurfaceQuery:
        x = _points(points)
        r = np.hypot(x[:, 0], x[:, 1])
        safe = np.where(r > 0.0, r, 1.0)
        er = np.stack([x[:, 0] / safe, x[:, 1] / safe, np.zeros(len(x))], axis=1)
        er[r == 0.0] = (1.0, 0.0, 0.0)
        closest = er * self.radius
        closest[:, 2] = x[:, 2]
        return SurfaceQuery(
            gap=r - self.radius,
            normal=er,
            closest=closest,
            hessian=_hoop_hessian(x, 1.0 / safe),
        )

    def cross_section(self, height: float, n_points: int = 256) -> FloatArray:
        check_real(height, "height")
        n = check_int(n_points, "n_points", low=8)
        t = _angles_from_back(n)
        section: FloatArray = self.radius * np.stack([np.cos(t), np.sin(t)], axis=1)
        return section


@dataclass(frozen=True)
class Cone:
    """Truncated cone about the z axis: ``radius_bottom`` at z = 0, ``radius_top`` at z = ``height``.

    The contact surface is the infinite conical surface through those two circles (the caps
    are not part of it); the half-angle is ``β = atan((radius_bottom - radius_top) / height)``.
    """

    tissue: ClassVar[None] = None  # rigid: the penalty law is the default contact
    radius_bottom: float
    radius_top: float
    height: float

    def __post_init__(self) -> None:
        rb = _size(self.radius_bottom, "radius_bottom")
        rt = _size(self.radius_top, "radius_top")
        h = _size(self.height, "height")
        object.__setattr__(self, "radius_bottom", rb)
        object.__setattr__(self, "radius_top", rt)
        object.__setattr__(self, "height", h)

    @property
    def half_angle(self) -> float:
        """Half-angle β [rad]; positive when the cone narrows upward."""
        return math.atan2(self.radius_bottom - self.radius_top, self.height)

    def radius_at(self, z: float | FloatArray) -> float | FloatArray:
        """Radius of the surface at height ``z`` [m]."""
        rise = self.radius_top - self.radius_bottom
        radius: float | FloatArray = self.radius_bottom + rise * np.asarray(z) / self.height
        return radius

    def query(self, points: ArrayLike) -> SurfaceQuery:
        x = _points(points)
        beta = self.half_angle
        cb, sb = math.cos(beta), math.sin(beta)
        r = np.hypot(x[:, 0], x[:, 1])
        safe = np.where(r > 0.0, r, 1.0)
        # signed distance to the generator line r = R_b - z tan(β) in the meridian plane
        gap = (r - self.radius_bottom) * cb + x[:, 2] * sb
        er = np.stack([x[:, 0] / safe, x[:, 1] / safe, np.zeros(len(x))], axis=1)
        er[r == 0.0] = (1.0, 0.0, 0.0)  # on the axis: any radial direction (as for the cylinder)
        normal = cb * er
        normal[:, 2] = sb
        closest = x - gap[:, None] * normal
        return SurfaceQuery(gap=gap, normal=normal, closest=closest, hessian=_hoop_hessian(x, cb / safe))

    def cross_section(self, height: float, n_points: int = 256) -> FloatArray:
        z = check_real(height, "height")
        n = check_int(n_points, "n_points", low=8)
        rad = float(self.radius_at(z))
        if rad <= 0.0:
            raise fail("height", "a height where the cone has a positive radius", height)
        t = _angles_from_back(n)
        section: FloatArray = rad * np.stack([np.cos(t), np.sin(t)], axis=1)
        return section


def ellipse_perimeter(a: float, b: float) -> float:
    """Exact perimeter of the ellipse with semi-axes ``a``, ``b`` [m] (complete elliptic integral)."""
    from scipy.special import ellipe

    a = check_positive(a, "a")
    b = check_positive(b, "b")
    big, small = max(a, b), min(a, b)
    return float(4.0 * big * ellipe(1.0 - (small / big) ** 2))


@dataclass(frozen=True)
class EllipticCylinder:
    """Elliptic cylinder ``(x/a)² + (y/b)² = 1`` about the z axis (infinite along z)."""

    tissue: ClassVar[None] = None  # rigid: the penalty law is the default contact
    a: float
    b: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "a", _size(self.a, "a"))
        object.__setattr__(self, "b", _size(self.b, "b"))

    def _closest_parameter(self, x: FloatArray, y: FloatArray) -> FloatArray:
        """Parameter t of the closest ellipse point (a cos t, b sin t), by safeguarded Newton."""
        a, b = self.a, self.b
        t = np.arctan2(a * y, b * x)
        for _ in range(50):
            ct, st = np.cos(t), np.sin(t)
            # f(t) = (a² - b²) sin t cos t - x a sin t + y b cos t  (tangent ⟂ (p - c))
            f = (a * a - b * b) * st * ct - x * a * st + y * b * ct
            df = (a * a - b * b) * (ct * ct - st * st) - x * a * ct - y * b * st
            df = np.where(np.abs(df) > 1e-300, df, 1e-300)
            step = np.clip(f / df, -0.5, 0.5)
            t = t - step
            if np.max(np.abs(step)) < 1e-15:
                break
        return t

    def query(self, points: ArrayLike) -> SurfaceQuery:
        x = _points(points)
        a, b = self.a, self.b
        t = self._closest_parameter(x[:, 0], x[:, 1])
        ct, st = np.cos(t), np.sin(t)
        cx, cy = a * ct, b * st
        # outward normal of the ellipse at t
        nx, ny = b * ct, a * st
        nn = np.hypot(nx, ny)
        nx, ny = nx / nn, ny / nn
        gap = (x[:, 0] - cx) * nx + (x[:, 1] - cy) * ny
        kappa = a * b / nn**3
        normal = np.stack([nx, ny, np.zeros(len(x))], axis=1)
        tangent = np.stack([-ny, nx, np.zeros(len(x))], axis=1)
        # ∇n = κ/(1 + κ gap) t tᵀ; at the centre of curvature itself (1 + κ gap = 0, e.g. the axis
        # of a circular section) the distance is not differentiable: 0 there instead of inf/NaN
        denom = 1.0 + kappa * gap
        factor = np.divide(kappa, denom, out=np.zeros_like(denom), where=denom != 0.0)
        hess = factor[:, None, None] * tangent[:, :, None] * tangent[:, None, :]
        closest = np.stack([cx, cy, x[:, 2]], axis=1)
        return SurfaceQuery(gap=gap, normal=normal, closest=closest, hessian=hess)

    def curvature(self, points: ArrayLike) -> FloatArray:
        """Curvature κ [1/m] of the section at the closest point of each of ``points`` (n, 3)."""
        x = _points(points)
        t = self._closest_parameter(x[:, 0], x[:, 1])
        nn = np.hypot(self.b * np.cos(t), self.a * np.sin(t))
        return np.asarray(self.a * self.b / nn**3)

    def cross_section(self, height: float, n_points: int = 256) -> FloatArray:
        check_real(height, "height")
        n = check_int(n_points, "n_points", low=8)
        t = _angles_from_back(n)
        return np.stack([self.a * np.cos(t), self.b * np.sin(t)], axis=1)


class RigidlyMovedBody:
    """``body`` moved rigidly: ``x ↦ R x + t`` with a rotation ``rotation`` (3, 3) and ``translation`` (3,) [m].

    Queries map the points back, ask ``body`` and rotate the answer; gaps are unchanged. Used for
    objectivity checks and to place a body in a scene.
    """

    def __init__(self, body: Body, rotation: ArrayLike, translation: ArrayLike = (0.0, 0.0, 0.0)) -> None:
        rot = check_array(rotation, "rotation", shape=(3, 3))
        if not np.allclose(rot @ rot.T, np.eye(3), atol=1e-12) or np.linalg.det(rot) <= 0.0:
            raise fail("rotation", "a proper rotation matrix (R Rᵀ = I, det R = 1)", rot.tolist())
        self.body = body
        self.rotation = rot
        self.translation = check_array(translation, "translation", shape=(3,))

    def query(self, points: ArrayLike) -> SurfaceQuery:
        x = _points(points)
        local = (x - self.translation) @ self.rotation
        q = self.body.query(local)
        rot = self.rotation
        hess = None if q.hessian is None else np.einsum("ij,njk,lk->nil", rot, q.hessian, rot)
        return SurfaceQuery(
            gap=q.gap,
            normal=q.normal @ rot.T,
            closest=q.closest @ rot.T + self.translation,
            hessian=hess,
            face=q.face,
            barycentric=q.barycentric,
        )

    def cross_section(self, height: float, n_points: int = 256) -> FloatArray:
        if not np.allclose(self.rotation[:, 2], (0.0, 0.0, 1.0)):
            raise fail("height", "a section of a body whose axis stays vertical", "a tilted body")
        sec = self.body.cross_section(height - float(self.translation[2]), n_points)
        return np.asarray(sec @ self.rotation[:2, :2].T + self.translation[:2])
