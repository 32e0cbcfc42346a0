"""Postures of the torso: the joint angles of a posture, the named postures, the documented joint ranges.

A :class:`PostureState` holds the joint angles; :mod:`~supportfem.bodies.skeleton` poses a body
with them and :mod:`~supportfem.bodies.sequences` interpolates them over time.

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
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, astuple, dataclass, fields

import numpy as np
from numpy.typing import ArrayLike

from .._typing import FloatArray
from .._validation import check_array, check_choice, check_real, fail
from ..errors import InvalidInputError

__all__ = [
    "JOINT_RANGES",
    "POSTURES",
    "PostureState",
    "gait_state",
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
