"""Postures of the torso: a small skeleton, smooth skinning, named postures and timed sequences.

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

Joint ranges (:data:`JOINT_RANGES`, degrees; sign conventions in :class:`PostureState`)
---------------------------------------------------------------------------------------
* walking (Perry & Burnfield, *Gait Analysis*, 2nd ed. 2010; Saunders, Inman & Eberhart,
  J Bone Joint Surg Am 1953;35:543–558): pelvic rotation ±4°, obliquity ±4°, anterior–
  posterior tilt ±1.5° at twice the stride frequency, hip flexion +30° at initial contact to
  −10° in terminal stance, the thorax counter-rotating by ≈ 3° against the pelvis (so the
  trunk rotates ≈ 7° relative to it). In late pregnancy the thorax–pelvis coordination is
  more in phase at slow speed but the amplitudes are similar (Wu et al., Clin Biomech
  2004;19:480–488);
* turning: active axial trunk rotation 30–45° each way, ≈ 5–10° of it lumbar (Troke et al.,
  Man Ther 2005;10:198–206) — the lumbar joint takes 20 % of the trunk rotation here;
* trunk flexion relative to the pelvis up to 25°: the range of forward trunk flexion falls
  in late pregnancy (Gilleard, Crosbie & Smith, Acta Obstet Gynecol Scand
  2002;81:1011–1020), and beyond it, combined with full lateral bend and rotation, the
  front of the largest bellies of the validity range (40 weeks, 1.50 m, 95 kg) folds;
* sitting: a trunk–thigh angle of 90° is made of ≈ 60–70° hip flexion and ≈ 20–30° backward
  rotation of the pelvis with flattening of the lumbar lordosis (Keegan, J Bone Joint Surg Am
  1953;35:589–603; Endo et al., J Orthop Sci 2012;17:682–686): pelvis −20° (posterior),
  trunk +20° (back to upright), hips +70°. The torso ends at the upper thighs, so the thighs
  rise as a local flexion of the stubs about the inguinal crease.

The admissible box is pelvic tilt [−25°, 15°], obliquity ±8°, rotation ±10°, trunk flexion
[−10°, 25°], lateral bend ±10°, rotation ±45°, hips [−15°, 75°]; every corner of it was checked
free of self-intersection in the belt region on 5 mm meshes of the extreme subjects (the tests
do it on coarser meshes).

Limitations: the stubs flex about the inguinal crease so that nothing folds into the groin;
the price is a stretched back of the thighs — in sitting the volume enclosed below the
symphysis grows by ≈ 30 % (the trunk above keeps its volume). No seat is modelled: the pelvis
stays where it stands.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import asdict, astuple, dataclass, fields
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._typing import FloatArray
from .._validation import check_array, check_choice, check_int, check_positive, check_real, fail
from ..errors import InvalidInputError

if TYPE_CHECKING:
    from .triangulated import TriangulatedBody

__all__ = [
    "JOINT_RANGES",
    "POSTURES",
    "PostureSequence",
    "PostureState",
    "Skeleton",
    "gait_state",
    "posed_vertices",
    "posture_state",
    "resolve_posture",
]


_DEG = math.pi / 180.0

JOINT_RANGES: Mapping[str, tuple[float, float]] = {
    "pelvic_tilt": (-25.0 * _DEG, 15.0 * _DEG),
    "pelvic_obliquity": (-8.0 * _DEG, 8.0 * _DEG),
    "pelvic_rotation": (-10.0 * _DEG, 10.0 * _DEG),
    "trunk_flexion": (-10.0 * _DEG, 25.0 * _DEG),
    "trunk_lateral_bend": (-10.0 * _DEG, 10.0 * _DEG),
    "trunk_rotation": (-45.0 * _DEG, 45.0 * _DEG),
    "hip_flexion_left": (-15.0 * _DEG, 75.0 * _DEG),
    "hip_flexion_right": (-15.0 * _DEG, 75.0 * _DEG),
}
"""Documented joint ranges [rad] (see the module docstring for the sources)."""

POSTURES = ("standing", "walking", "turning", "sitting")
"""Names accepted by :func:`posture_state` and :meth:`PregnantTorso.posed`."""


@dataclass(frozen=True)
class PostureState:
    """Joint angles of the torso skeleton [rad].

    Attributes
    ----------
    pelvic_tilt
        Sagittal tilt of the pelvis, + anterior (the top of the pelvis forward).
    pelvic_obliquity
        Frontal tilt of the pelvis, + right side up (left hip drops).
    pelvic_rotation
        Transverse rotation of the pelvis, + to the left (counter-clockwise seen from above).
    trunk_flexion
        Flexion of the trunk relative to the pelvis, + forward.
    trunk_lateral_bend
        Lateral bend of the trunk relative to the pelvis, + to the right.
    trunk_rotation
        Axial rotation of the trunk relative to the pelvis, + to the left.
    hip_flexion_left, hip_flexion_right
        Flexion of each thigh relative to the pelvis, + forward (thigh up).

    States add, subtract and scale component-wise (``a + b``, ``a - b``, ``2.0 * a``) and
    :meth:`interpolate` linearly; the rotations are small enough that blending the angles is
    the natural interpolation.
    """

    pelvic_tilt: float = 0.0
    pelvic_obliquity: float = 0.0
    pelvic_rotation: float = 0.0
    trunk_flexion: float = 0.0
    trunk_lateral_bend: float = 0.0
    trunk_rotation: float = 0.0
    hip_flexion_left: float = 0.0
    hip_flexion_right: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, check_real(getattr(self, f.name), f.name))

    # ------------------------------------------------------------------ conversions
    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """Names of the angles, in array order."""
        return tuple(f.name for f in fields(cls))

    def as_array(self) -> FloatArray:
        """(8,) the angles [rad] in :meth:`field_names` order."""
        return np.array(astuple(self), dtype=float)

    @classmethod
    def from_array(cls, values: ArrayLike) -> PostureState:
        """State from (8,) angles [rad] in :meth:`field_names` order."""
        a = check_array(values, "values", shape=(len(fields(cls)),))
        return cls(*(float(v) for v in a))

    @classmethod
    def from_degrees(cls, **angles: float) -> PostureState:
        """State from keyword angles in degrees (missing angles are 0)."""
        names = cls.field_names()
        for key in angles:
            if key not in names:
                raise fail("angles", "names among " + ", ".join(names), key)
        return cls(**{k: check_real(v, k) * _DEG for k, v in angles.items()})

    def degrees(self) -> dict[str, float]:
        """The angles in degrees."""
        return {k: v / _DEG for k, v in asdict(self).items()}

    # ------------------------------------------------------------------ arithmetic
    def __add__(self, other: PostureState) -> PostureState:
        if not isinstance(other, PostureState):
            return NotImplemented
        return PostureState.from_array(self.as_array() + other.as_array())

    def __sub__(self, other: PostureState) -> PostureState:
        if not isinstance(other, PostureState):
            return NotImplemented
        return PostureState.from_array(self.as_array() - other.as_array())

    def __mul__(self, factor: float) -> PostureState:
        if isinstance(factor, bool) or not isinstance(factor, (int, float, np.integer, np.floating)):
            return NotImplemented
        return PostureState.from_array(self.as_array() * float(factor))

    __rmul__ = __mul__

    def __neg__(self) -> PostureState:
        return PostureState.from_array(-self.as_array())

    def interpolate(self, other: PostureState, t: float) -> PostureState:
        """``(1 − t) self + t other`` for ``t`` in [0, 1]."""
        if not isinstance(other, PostureState):
            raise fail("other", "a PostureState", other)
        s = check_real(t, "t", low=0.0, high=1.0)
        return PostureState.from_array((1.0 - s) * self.as_array() + s * other.as_array())

    # ------------------------------------------------------------------ ranges
    def out_of_range(self) -> dict[str, float]:
        """Angles [rad] outside :data:`JOINT_RANGES` (empty when the state is admissible)."""
        bad = {}
        for k, v in asdict(self).items():
            lo, hi = JOINT_RANGES[k]
            if not lo - 1e-12 <= v <= hi + 1e-12:
                bad[k] = v
        return bad

    def check_range(self) -> PostureState:
        """Return ``self``, or raise :class:`InvalidInputError` naming the first angle out of range."""
        bad = self.out_of_range()
        if bad:
            k, v = next(iter(bad.items()))
            lo, hi = JOINT_RANGES[k]
            raise InvalidInputError(
                f"The '{k}' angle must be in [{lo / _DEG:g}, {hi / _DEG:g}] degrees (the documented joint "
                f"range). Got {v / _DEG:.4g} degrees instead."
            )
        return self


# ---------------------------------------------------------------------- named postures


def gait_state(phase: float) -> PostureState:
    """Posture at ``phase`` ∈ [0, 1) of the gait cycle (0 = right initial contact).

    Sinusoidal fits of the normal-gait kinematics of the module docstring: pelvic rotation
    ``4° cos 2πφ`` (right side forward at right contact), obliquity ``4° sin 2πφ`` (the
    swing side drops during single support), tilt ``1.5° sin 4πφ``, the trunk rotating
    ``−7° cos 2πφ`` relative to the pelvis (thorax −3° in space) and bending ``+4° sin 2πφ``
    (keeping the thorax upright over the oblique pelvis), hips ``10° ± 20° cos 2πφ``.
    """
    phi = 2.0 * math.pi * check_real(phase, "phase")
    return PostureState.from_degrees(
        pelvic_tilt=1.5 * math.sin(2.0 * phi),
        pelvic_obliquity=4.0 * math.sin(phi),
        pelvic_rotation=4.0 * math.cos(phi),
        trunk_lateral_bend=4.0 * math.sin(phi),
        trunk_rotation=-7.0 * math.cos(phi),
        hip_flexion_right=10.0 + 20.0 * math.cos(phi),
        hip_flexion_left=10.0 - 20.0 * math.cos(phi),
    )


def posture_state(name: str, **options: float) -> PostureState:
    """The named posture.

    ``"standing"`` (all zero); ``"walking"`` (:func:`gait_state`, option ``phase``, default
    0.1: loading response, pelvis rotated and oblique, right hip flexed 26°, left 6°);
    ``"turning"`` (axial trunk rotation ``angle`` degrees to the left relative to the
    pelvis, default 30); ``"sitting"`` (pelvis −20°, trunk +20°, hips +70°: thighs
    horizontal, trunk upright).
    """
    check_choice(name, "name", POSTURES)
    allowed = {"walking": {"phase"}, "turning": {"angle"}}.get(name, set())
    for key in options:
        if key not in allowed:
            raise fail(key, f"no option of the {name!r} posture", options[key])
    if name == "standing":
        return PostureState()
    if name == "walking":
        return gait_state(options.get("phase", 0.1))
    if name == "turning":
        return PostureState.from_degrees(trunk_rotation=check_real(options.get("angle", 30.0), "angle"))
    return PostureState.from_degrees(
        pelvic_tilt=-20.0, trunk_flexion=20.0, hip_flexion_left=70.0, hip_flexion_right=70.0
    )


def resolve_posture(posture: str | PostureState, *, check_range: bool = True) -> PostureState:
    """A :class:`PostureState` from a name of :data:`POSTURES` or a state (range-checked)."""
    if isinstance(posture, str):
        state = posture_state(posture)
    elif isinstance(posture, PostureState):
        state = posture
    else:
        raise fail("posture", "a posture name (" + ", ".join(POSTURES) + ") or a PostureState", posture)
    return state.check_range() if check_range else state


# ---------------------------------------------------------------------- skinning


def _smoothstep(t: FloatArray) -> FloatArray:
    s = np.clip(t, 0.0, 1.0)
    out: FloatArray = s * s * s * (s * (6.0 * s - 15.0) + 10.0)
    return out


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
        w_hip = 1.0 - _smoothstep((z - h0) / (h1 - h0))
        right = _smoothstep((x + self.hip_split) / (2.0 * self.hip_split))
        return {
            "lumbar": _smoothstep((z - l0) / (l1 - l0)),
            "thorax": _smoothstep((z - t0) / (t1 - t0)),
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


# ---------------------------------------------------------------------- sequences


class PostureSequence:
    """Timed keyframes interpolated at a fixed time step, with exponential smoothing.

    Parameters
    ----------
    keyframes
        ``[(t, state_or_name), ...]`` with strictly increasing times ``t`` [s] ≥ 0; states
        are :class:`PostureState` or names of :data:`POSTURES`. The state is interpolated
        linearly between keyframes and held before the first and after the last.
    dt
        Time step [s] (default 0.02).
    duration
        Length [s] (default 8): ``round(duration / dt) + 1`` steps from ``t = 0``.
    smoothing
        ``ρ`` in (0, 1] of ``s̃_k = ρ s_k + (1 − ρ) s̃_{k−1}`` (``s̃_0 = s_0``); 1 = none. The
        default 0.5 is a low-pass of time constant ``τ = dt (1 − ρ)/ρ`` = 0.02 s: it rounds the
        keyframe corners over a few steps and lags a 1.15 s stride by ``atan(ωτ)`` ≈ 6°
        (amplitude −0.6 %).
    """

    def __init__(
        self,
        keyframes: Sequence[tuple[float, PostureState | str]],
        *,
        dt: float = 0.02,
        duration: float = 8.0,
        smoothing: float = 0.5,
    ) -> None:
        if not isinstance(keyframes, (list, tuple)) or len(keyframes) == 0:
            raise fail("keyframes", "a non-empty sequence of (time, posture) pairs", keyframes)
        times, states = [], []
        for i, item in enumerate(keyframes):
            if not isinstance(item, (tuple, list)) or len(item) != 2:
                raise fail(f"keyframes[{i}]", "a (time, posture) pair", item)
            times.append(check_real(item[0], f"keyframes[{i}] time", low=0.0))
            states.append(resolve_posture(item[1], check_range=False).as_array())
        if np.any(np.diff(times) <= 0.0):
            raise fail("keyframes", "strictly increasing times", times)
        self.dt = check_positive(dt, "dt")
        self.duration = check_positive(duration, "duration")
        self.smoothing = check_real(smoothing, "smoothing", low=0.0, high=1.0, low_inclusive=False)
        self.keyframe_times = np.array(times)
        self.keyframe_states = [PostureState.from_array(s) for s in states]
        n_steps = check_int(round(self.duration / self.dt), "duration / dt", low=1, high=10_000_000) + 1
        self.times: FloatArray = np.arange(n_steps, dtype=float) * self.dt
        kf = np.array(states)
        raw = np.column_stack([np.interp(self.times, self.keyframe_times, kf[:, j]) for j in range(kf.shape[1])])
        smooth = np.empty_like(raw)
        smooth[0] = raw[0]
        rho = self.smoothing
        for k in range(1, n_steps):
            smooth[k] = rho * raw[k] + (1.0 - rho) * smooth[k - 1]
        self.raw_angles: FloatArray = raw
        self.angles: FloatArray = smooth

    def __len__(self) -> int:
        return len(self.times)

    def states(self) -> list[PostureState]:
        """The smoothed state at every time step."""
        return [PostureState.from_array(a) for a in self.angles]

    def state_at(self, step: int) -> PostureState:
        """The smoothed state at time step ``step``."""
        k = check_int(step, "step", low=0, high=len(self.times) - 1)
        return PostureState.from_array(self.angles[k])

    def bodies(self, body: TriangulatedBody, *, skeleton: Skeleton | None = None) -> Iterator[TriangulatedBody]:
        """Posed bodies, one per time step (a generator; same vertex ids throughout).

        ``body`` is a :class:`~supportfem.bodies.torso.PregnantTorso` or any body with a
        ``skeleton`` given here (:meth:`Skeleton.from_levels`).
        """
        for k, state in enumerate(self.states()):
            posed = body.with_vertices(posed_vertices(body, state, skeleton=skeleton), check=False)
            posed.name = f"{body.name}, t = {self.times[k]:.3f} s"
            yield posed

    def vertex_trajectories(
        self, body: TriangulatedBody, *, vertices: ArrayLike | None = None, skeleton: Skeleton | None = None
    ) -> FloatArray:
        """(n_steps, k, 3) positions [m] of ``vertices`` (default all: mind the memory,
        ``24 · n_steps · n_vertices`` bytes) through the sequence."""
        ids = None if vertices is None else check_array(vertices, "vertices", ndim=1, dtype=np.int64)
        n_v = len(np.asarray(body.vertices))
        if ids is not None and len(ids) and (ids.min() < 0 or ids.max() >= n_v):
            raise fail("vertices", f"vertex ids in [0, {n_v - 1}]", f"{ids.min()}..{ids.max()}")
        out = np.empty((len(self.times), n_v if ids is None else len(ids), 3))
        for k, state in enumerate(self.states()):
            v = posed_vertices(body, state, skeleton=skeleton)
            out[k] = v if ids is None else v[ids]
        return out

    # ------------------------------------------------------------------ predefined
    @classmethod
    def walking(
        cls, duration: float = 8.0, *, stride_time: float = 1.15, dt: float = 0.02, smoothing: float = 0.5
    ) -> PostureSequence:
        """Level walking: :func:`gait_state` sampled 24 times per stride (``stride_time`` [s],
        1.1–1.2 s in late pregnancy at comfortable speed)."""
        stride = check_positive(stride_time, "stride_time")
        total = check_positive(duration, "duration")
        t = np.arange(0.0, total + stride / 24.0, stride / 24.0)
        return cls([(float(tk), gait_state(tk / stride)) for tk in t], dt=dt, duration=total, smoothing=smoothing)

    @classmethod
    def sit_to_stand(
        cls,
        duration: float = 8.0,
        *,
        rise_start: float = 2.0,
        rise_time: float = 2.0,
        dt: float = 0.02,
        smoothing: float = 0.5,
    ) -> PostureSequence:
        """Seated until ``rise_start`` [s], rising in ``rise_time`` [s], then standing.

        At 40 % of the rise the trunk leans forward (the pelvis rotated forward to neutral,
        trunk +20° on it, hips 60°: the flexion-momentum phase of Schenkman et al., Phys Ther
        1990;70:638–648)."""
        t0 = check_real(rise_start, "rise_start", low=0.0)
        tr = check_positive(rise_time, "rise_time")
        lean = PostureState.from_degrees(trunk_flexion=20.0, hip_flexion_left=60.0, hip_flexion_right=60.0)
        keys: list[tuple[float, PostureState | str]] = [(0.0, "sitting")]
        if t0 > 0.0:
            keys.append((t0, "sitting"))
        keys += [(t0 + 0.4 * tr, lean), (t0 + tr, "standing")]
        return cls(keys, dt=dt, duration=duration, smoothing=smoothing)

    @classmethod
    def turning(
        cls,
        duration: float = 8.0,
        *,
        angle: float = 30.0,
        period: float = 4.0,
        dt: float = 0.02,
        smoothing: float = 0.5,
    ) -> PostureSequence:
        """Turning the trunk to the left and right by ``angle`` degrees, one ``period`` [s] per cycle."""
        a = check_real(angle, "angle", low=0.0, high=45.0)
        per = check_positive(period, "period")
        total = check_positive(duration, "duration")
        t = np.arange(0.0, total + per / 16.0, per / 16.0)
        keys: list[tuple[float, PostureState | str]] = [
            (float(tk), PostureState.from_degrees(trunk_rotation=a * math.sin(2.0 * math.pi * tk / per))) for tk in t
        ]
        return cls(keys, dt=dt, duration=total, smoothing=smoothing)
