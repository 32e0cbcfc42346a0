"""Posture sequences with phase labels: the five-phase "day" of the motion comparison.

:class:`PhasedSequence` is a :class:`~supportfem.bodies.posture.PostureSequence` whose time steps
carry the name of the phase they belong to; :func:`day_sequence` builds the five phases
standing → walking initiation → mid-walking → turning → sitting, each ``duration / 5`` long.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .._validation import check_positive, check_real, fail
from .posture import PostureSequence, PostureState, gait_state, posture_state

__all__ = ["DAY_PHASES", "PhasedSequence", "day_sequence"]

#: the phases of :func:`day_sequence`, in order
DAY_PHASES = ("standing", "walking initiation", "mid-walking", "turning", "sitting")


def _ease(t: float) -> float:
    """Quintic smoothstep on [0, 1] (zero first and second derivatives at both ends)."""
    s = min(max(t, 0.0), 1.0)
    return s * s * s * (s * (6.0 * s - 15.0) + 10.0)


class PhasedSequence(PostureSequence):
    """A posture sequence whose steps belong to named phases.

    Parameters
    ----------
    keyframes, dt, duration, smoothing
        As in :class:`~supportfem.bodies.posture.PostureSequence`.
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
