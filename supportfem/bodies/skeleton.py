"""Posing a body: a small skeleton, smooth skinning, the volume-preserving bulge of the abdomen.

Skeleton
--------
Four joints move the surface (:class:`Skeleton`): the **pelvis** (the root, a rigid rotation
of the whole torso about the hip-joint centre), the **lumbar** joint (L5/S1) and the
**thoracic** joint (T12/L1), which share the trunk's rotation relative to the pelvis, and the
**hips**, which flex the thigh stubs about the inguinal crease. Rotations are rotation vectors
(axis–angle, components about the body axes ``x`` right, ``y`` front, ``z`` up).

Skinning
--------
Every joint acts on a vertex through a smooth weight of its *rest* height (quintic smoothstep
``S(t) = t³(6t² − 15t + 10)``, C²): the lumbar weight rises from 0 at the symphysis to 1 at
T12/L1, the thoracic weight from 0 at the navel to 1 at the top, the thigh weight falls from
1 at the lower cap to 0 at the symphysis (and splits left/right across ``x = 0``). A vertex is
rotated by the *fraction* ``w ω`` of each joint's rotation about that joint's rest pivot,
distal joints first::

    x' = P( L_{w_l}( T_{w_t}( H_{w_h}(x) ) ) )

This is a rotation blend, not a linear blend of matrices, so a twist (rotation about a
vertical axis with weights that depend on ``z`` only) moves each horizontal slice rigidly and
conserves the volume exactly, and a bend with a smooth weight has the Jacobian
``det = 1 + w'(z) θ (e × (x − c))·e_z``, kept positive in the documented ranges (no
fold-over). Flexion still shortens the front of the trunk (the abdomen shortens vertically);
for bodies with ``bulge_weights`` (the :class:`~supportfem.bodies.torso.PregnantTorso`) the
lost volume is given back by moving the anterior abdominal wall along its normal — the
abdomen *bulges forward*, as the incompressible abdominal contents do.

Limitations: the stubs flex about the inguinal crease so that nothing folds into the groin;
the price is a stretched back of the thighs — in sitting the volume enclosed below the
symphysis grows by ≈ 30 % (the trunk above keeps its volume). No seat is modelled: the pelvis
stays where it stands.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._smoothstep import smoothstep
from .._typing import FloatArray
from .._validation import check_array, check_positive, check_real, fail
from .posture import PostureState

if TYPE_CHECKING:
    from .triangulated import TriangulatedBody

__all__ = ["Skeleton", "posed_vertices"]


# ---------------------------------------------------------------------- skinning


def _rotate(points: FloatArray, pivot: ArrayLike, omega: ArrayLike, weights: FloatArray | None = None) -> FloatArray:
    """Rotate each point about ``pivot`` by the fraction ``weights`` (n,) of the rotation
    vector ``omega`` (3,) (Rodrigues; all points share the axis, ``weights=None`` means 1)."""
    om = np.asarray(omega, dtype=float)
    out: FloatArray = np.array(points, dtype=float)
    norm = float(np.linalg.norm(om))
    if norm == 0.0:
        return out
    k = om / norm
    idx: slice | NDArray[np.intp]
    if weights is None:
        idx = slice(None)
        angle = np.full(len(out), norm)
    else:
        idx = np.flatnonzero(weights != 0.0)
        angle = weights[idx] * norm
    r = out[idx] - np.asarray(pivot, dtype=float)
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    kxr = np.column_stack(
        [k[1] * r[:, 2] - k[2] * r[:, 1], k[2] * r[:, 0] - k[0] * r[:, 2], k[0] * r[:, 1] - k[1] * r[:, 0]]
    )
    out[idx] = pivot + r * c + kxr * s + np.outer(r @ k, k) * (1.0 - c)
    return out


@dataclass(frozen=True)
class Skeleton:
    """Joint pivots and skinning zones of a torso (rest pose, metres).

    Attributes
    ----------
    pelvis
        (3,) root pivot: mid-point of the hip-joint centres.
    lumbar, thorax
        (3,) pivots of the L5/S1 and T12/L1 joints (in the vertebral bodies, ≈ 7 cm in front
        of the skin of the back).
    hip
        (3,) a point of the thigh-flexion axis (parallel to x, along the inguinal crease at the
        front of the thighs, so the flexing stubs stretch at the back instead of folding into
        the groin).
    lumbar_zone, thorax_zone
        ``(z0, z1)`` rest heights over which the joint's weight rises from 0 to 1.
    hip_zone
        ``(z0, z1)`` rest heights over which the thigh weight falls from 1 to 0.
    hip_split
        Half-width [m] of the smooth left/right split of the thigh weights across ``x = 0``.
    lumbar_share
        Fractions of the trunk's (flexion, lateral bend, rotation) taken by the lumbar joint;
        the thoracic joint takes the rest.
    """

    pelvis: tuple[float, float, float]
    lumbar: tuple[float, float, float]
    thorax: tuple[float, float, float]
    hip: tuple[float, float, float]
    lumbar_zone: tuple[float, float]
    thorax_zone: tuple[float, float]
    hip_zone: tuple[float, float]
    hip_split: float
    lumbar_share: tuple[float, float, float] = (0.6, 0.6, 0.2)

    def __post_init__(self) -> None:
        for name in ("pelvis", "lumbar", "thorax", "hip"):
            object.__setattr__(self, name, tuple(float(v) for v in check_array(getattr(self, name), name, shape=(3,))))
        for name in ("lumbar_zone", "thorax_zone", "hip_zone"):
            z0, z1 = (float(v) for v in check_array(getattr(self, name), name, shape=(2,)))
            if not z1 > z0:
                raise fail(name, "a height interval (z0, z1) with z1 > z0", getattr(self, name))
            object.__setattr__(self, name, (z0, z1))
        object.__setattr__(self, "hip_split", check_positive(self.hip_split, "hip_split"))
        share = check_array(self.lumbar_share, "lumbar_share", shape=(3,))
        if np.any(share < 0.0) or np.any(share > 1.0):
            raise fail("lumbar_share", "three fractions in [0, 1]", self.lumbar_share)
        object.__setattr__(self, "lumbar_share", tuple(float(v) for v in share))

    @classmethod
    def from_levels(
        cls,
        levels: Mapping[str, float],
        *,
        back_y: float | tuple[float, float],
        front_y: float,
        centre_y: float = 0.0,
        spine_depth: float = 0.07,
        hip_split: float = 0.04,
    ) -> Skeleton:
        """A skeleton from anatomical heights — for a body scan as for the parametric torso.

        Parameters
        ----------
        levels
            Heights [m] named as in :class:`~supportfem.bodies.growth.BodyLevels`: ``bottom``,
            ``hip_crease``, ``symphysis``, ``lumbosacral``, ``navel``, ``thoracolumbar``, ``top``.
        back_y
            y [m] of the skin of the back at the lumbosacral and thoracolumbar heights (one
            value for both, or a pair).
        front_y
            y [m] of the front of the thighs at the inguinal crease (the thigh-flexion axis).
        centre_y
            y [m] of the hip-joint centres (the pelvis pivot).
        spine_depth
            Depth [m] of the joint centres in front of the skin of the back.
        hip_split
            Half-width [m] of the left/right split of the thigh weights.
        """
        need = ("bottom", "hip_crease", "symphysis", "lumbosacral", "navel", "thoracolumbar", "top")
        z: dict[str, float] = {}
        for key in need:
            if key not in levels:
                raise fail("levels", "heights for " + ", ".join(need), sorted(levels))
            z[key] = check_real(levels[key], f"levels[{key!r}]")
        if not all(z[a] < z[b] for a, b in itertools.pairwise(need)):
            raise fail("levels", "heights increasing in the order " + " < ".join(need), z)
        backs = (back_y, back_y) if isinstance(back_y, (int, float)) else back_y
        b_ls, b_tl = (check_real(v, "back_y") for v in backs)
        depth = check_positive(spine_depth, "spine_depth")
        return cls(
            pelvis=(0.0, check_real(centre_y, "centre_y"), z["symphysis"]),
            lumbar=(0.0, b_ls + depth, z["lumbosacral"]),
            thorax=(0.0, b_tl + depth, z["thoracolumbar"]),
            hip=(0.0, check_real(front_y, "front_y"), z["hip_crease"]),
            lumbar_zone=(z["symphysis"], z["thoracolumbar"]),
            thorax_zone=(z["navel"], z["top"]),
            hip_zone=(z["bottom"], z["symphysis"]),
            hip_split=hip_split,
        )

    def weights(self, points: ArrayLike) -> dict[str, FloatArray]:
        """Skinning weights (n,) of rest ``points`` (n, 3): ``lumbar``, ``thorax``, ``hip_left``, ``hip_right``."""
        p = check_array(points, "points", shape=(None, 3))
        z, x = p[:, 2], p[:, 0]
        (l0, l1), (t0, t1), (h0, h1) = self.lumbar_zone, self.thorax_zone, self.hip_zone
        w_hip = 1.0 - smoothstep((z - h0) / (h1 - h0))
        right = smoothstep((x + self.hip_split) / (2.0 * self.hip_split))
        return {
            "lumbar": smoothstep((z - l0) / (l1 - l0)),
            "thorax": smoothstep((z - t0) / (t1 - t0)),
            "hip_left": w_hip * (1.0 - right),
            "hip_right": w_hip * right,
        }

    @staticmethod
    def root_rotation(state: PostureState) -> FloatArray:
        """Rotation vector (3,) [rad] of the pelvis (the root) in ``state``."""
        return np.array([-state.pelvic_tilt, -state.pelvic_obliquity, state.pelvic_rotation])

    def transform(self, points: ArrayLike, state: PostureState, *, include: str = "all") -> FloatArray:
        """Posed positions (n, 3) of rest ``points`` (n, 3) [m] in ``state`` (no volume correction).

        ``include="trunk"`` leaves out the hips and the (rigid) pelvis — used to measure the
        volume change of the trunk alone.
        """
        p = check_array(points, "points", shape=(None, 3))
        w = self.weights(p)
        q = p.copy()
        if include == "all":
            ang = w["hip_left"] * state.hip_flexion_left + w["hip_right"] * state.hip_flexion_right
            q = _rotate(q, self.hip, (1.0, 0.0, 0.0), ang)
        trunk = np.array([-state.trunk_flexion, state.trunk_lateral_bend, state.trunk_rotation])
        share = np.asarray(self.lumbar_share)
        q = _rotate(q, self.thorax, (1.0 - share) * trunk, w["thorax"])
        q = _rotate(q, self.lumbar, share * trunk, w["lumbar"])
        if include == "all":
            q = _rotate(q, self.pelvis, self.root_rotation(state))
        return q


def _volume(v: FloatArray, t: NDArray[np.int64]) -> float:
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def _restoring_shift(
    base: FloatArray, shift: FloatArray, tri: NDArray[np.int64], target: float, rate: float
) -> float:
    """``α`` with ``volume(base + α shift) = target``.

    The polyhedral volume is a cubic in ``α``; it is sampled at four points around the
    first-order estimate, fitted exactly and its root refined by Newton.
    """
    deficit = target - _volume(base, tri)
    if abs(deficit) <= 1e-13 * abs(target):
        return 0.0
    moving = np.flatnonzero(np.any(shift[tri].reshape(len(tri), -1) != 0.0, axis=1))
    fixed = _volume(base, np.delete(tri, moving, axis=0)) if len(moving) < len(tri) else 0.0
    sub = tri[moving]
    first = deficit / rate
    h = max(abs(first), 1e-9)
    samples = h * np.array([-1.0, 0.0, 1.0, 2.0])
    values = [fixed + _volume(base + a * shift, sub) - target for a in samples]
    coef = np.polyfit(samples, values, 3)
    alpha = float(first)
    deriv = np.polyder(coef)
    for _ in range(20):
        step = float(np.polyval(coef, alpha) / np.polyval(deriv, alpha))
        alpha -= step
        if abs(step) <= 1e-14 * h:
            break
    return float(alpha)


def _normals_and_areas(v: FloatArray, t: NDArray[np.int64]) -> tuple[FloatArray, FloatArray]:
    fn = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    fa = np.linalg.norm(fn, axis=1) / 6.0
    ids = t.ravel()
    n = len(v)
    vn = np.column_stack([np.bincount(ids, np.repeat(fn[:, c], 3), minlength=n) for c in range(3)])
    area: FloatArray = np.bincount(ids, np.repeat(fa, 3), minlength=n).astype(float)
    unit: FloatArray = vn / np.maximum(np.linalg.norm(vn, axis=1), 1e-300)[:, None]
    return unit, area


def posed_vertices(
    body: TriangulatedBody,
    state: PostureState,
    *,
    skeleton: Skeleton | None = None,
    bulge_weights: ArrayLike | None = None,
) -> FloatArray:
    """Vertices (n, 3) [m] of ``body`` in ``state`` (same order as ``body.vertices``).

    ``skeleton`` and ``bulge_weights`` default to the body's own (a
    :class:`~supportfem.bodies.torso.PregnantTorso` has both). With ``bulge_weights``
    (n,) the enclosed volume lost by the trunk's bending is restored by moving those vertices
    along their normals by ``α · weight`` (α solved by secant steps on the exact mesh volume,
    to 1e-12 relative).
    """
    if not isinstance(state, PostureState):
        raise fail("state", "a PostureState", state)
    skel = skeleton if skeleton is not None else getattr(body, "skeleton", None)
    if not isinstance(skel, Skeleton):
        raise fail("skeleton", "a Skeleton (the body has none of its own)", skel)
    rest = np.asarray(body.vertices, dtype=float)
    weights_in = bulge_weights if bulge_weights is not None else getattr(body, "bulge_weights", None)
    posed = skel.transform(rest, state)
    if weights_in is None:
        return posed
    bw = check_array(weights_in, "bulge_weights", shape=(len(rest),))
    tri = np.asarray(body.triangles)
    trunk = skel.transform(rest, state, include="trunk")
    target = _volume(rest, tri)
    normals, areas = _normals_and_areas(trunk, tri)
    rate = float(np.sum(bw * areas))
    if rate <= 0.0:
        return posed
    shift = bw[:, None] * normals
    alpha = _restoring_shift(trunk, shift, tri, target, rate)
    # the bulge region does not overlap the thighs, and the pelvis is rigid: add the shift
    # in the trunk frame and carry it with the pelvis rotation
    rot = _rotate(shift, np.zeros(3), skel.root_rotation(state))
    return np.asarray(posed + alpha * rot)
