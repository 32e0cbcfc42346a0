"""Posture sequences: timed keyframes interpolated and smoothed, phase labels, the five-phase "day".

:class:`PostureSequence` interpolates timed keyframes at a fixed time step (walking, turning,
sit-to-stand) and poses a body at every step; :class:`PhasedSequence` is a
:class:`PostureSequence` whose time steps
carry the name of the phase they belong to; :func:`day_sequence` builds the five phases
standing → walking initiation → mid-walking → turning → sitting, each ``duration / 5`` long.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .._smoothstep import smoothstep
from .._typing import FloatArray
from .._validation import check_array, check_int, check_positive, check_real, fail
from .posture import PostureState, gait_state, posture_state, resolve_posture
from .skeleton import Skeleton, posed_vertices

if TYPE_CHECKING:
    from .triangulated import TriangulatedBody

__all__ = ["DAY_PHASES", "PhasedSequence", "PostureSequence", "day_sequence"]

#: the phases of :func:`day_sequence`, in order
DAY_PHASES = ("standing", "walking initiation", "mid-walking", "turning", "sitting")


def _ease(t: float) -> float:
    """Quintic smoothstep on [0, 1] (zero first and second derivatives at both ends)."""
    return float(smoothstep(np.asarray(t, dtype=float)))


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


class PhasedSequence(PostureSequence):
    """A posture sequence whose steps belong to named phases.

    Parameters
    ----------
    keyframes, dt, duration, smoothing
        As in :class:`PostureSequence`.
    phases
        ``[(name, start_time), ...]`` with increasing start times [s], the first at 0: a step at
        time ``t`` belongs to the last phase started at or before ``t``.
    """

    def __init__(
        self,
        keyframes: Sequence[tuple[float, PostureState | str]],
        *,
        phases: Sequence[tuple[str, float]],
        dt: float = 0.02,
        duration: float = 8.0,
        smoothing: float = 0.5,
    ) -> None:
        super().__init__(keyframes, dt=dt, duration=duration, smoothing=smoothing)
        if not isinstance(phases, (list, tuple)) or not phases:
            raise fail("phases", "a non-empty sequence of (name, start time) pairs", phases)
        names, starts = [], []
        for i, item in enumerate(phases):
            if not isinstance(item, (list, tuple)) or len(item) != 2 or not isinstance(item[0], str):
                raise fail(f"phases[{i}]", "a (name, start time) pair", item)
            names.append(item[0])
            starts.append(check_real(item[1], f"phases[{i}] start time", low=0.0))
        if starts[0] != 0.0 or np.any(np.diff(starts) <= 0.0):
            raise fail("phases", "strictly increasing start times beginning at 0", starts)
        self.phase_names: tuple[str, ...] = tuple(names)
        self.phase_starts = np.array(starts)

    def phase_labels(self) -> tuple[str, ...]:
        """(n_steps,) the phase name of every time step."""
        idx = np.searchsorted(self.phase_starts, self.times + 1e-9 * self.dt, side="right") - 1
        return tuple(self.phase_names[int(i)] for i in idx)


def day_sequence(
    duration: float = 8.0,
    *,
    stride_time: float = 1.15,
    turn_angle: float = 30.0,
    dt: float = 0.02,
    smoothing: float = 0.5,
) -> PhasedSequence:
    """The five phases of :data:`DAY_PHASES`, each ``duration / 5`` [s] long.

    * standing: the neutral posture;
    * walking initiation: the gait of :func:`~supportfem.bodies.posture.gait_state` (stride
      ``stride_time`` [s]) with its amplitude eased in from 0 to 1 over the phase;
    * mid-walking: the full gait;
    * turning: the gait eased out over the first fifth of the phase while the trunk turns to the
      left by ``turn_angle`` degrees and back (a half sine over the phase);
    * sitting: from standing to the seated posture over the first 60 % of the phase, then seated.
    """
    total = check_positive(duration, "duration")
    stride = check_positive(stride_time, "stride_time")
    angle = check_real(turn_angle, "turn_angle", low=0.0, high=45.0)
    length = total / 5.0
    seated = posture_state("sitting")
    step = min(stride / 24.0, length / 20.0)

    def state(t: float) -> PostureState:
        phase = min(int(t / length), 4)
        local = (t - phase * length) / length
        gait = gait_state((t - length) / stride)
        if phase == 0:
            return PostureState()
        if phase == 1:
            return gait * _ease(local)
        if phase == 2:
            return gait
        if phase == 3:
            turn = PostureState.from_degrees(trunk_rotation=angle * math.sin(math.pi * local))
            return gait * (1.0 - _ease(5.0 * local)) + turn
        return seated * _ease(local / 0.6)

    times = np.arange(0.0, total + 0.5 * step, step)
    keys: list[tuple[float, PostureState | str]] = [(float(t), state(float(t))) for t in times]
    phases = [(name, k * length) for k, name in enumerate(DAY_PHASES)]
    return PhasedSequence(keys, phases=phases, dt=dt, duration=total, smoothing=smoothing)
