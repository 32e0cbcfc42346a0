"""The sequence comfort of eq. 15 as the belt objective (BeltObjective(sequence=...)).

A stand-in motion solve (fast) gives the search a known answer; one small real motion (slow) checks
the objective against MotionResult.sequence_comfort of supportfem.motion.design_motion."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

import supportfem as sf
from supportfem.errors import InvalidInputError
from supportfem.optimize import BeltDesignSpace, BeltObjective, Infeasible, maximize

SEQ = sf.PostureSequence.walking(0.5, dt=0.25)  # 3 frames
SPACE = BeltDesignSpace(levels=None, front_width=None, dip_angle_deg=None, clearance=None)  # the pre-stretch only
PEAK_PER_STRAIN = 16.5  # kPa per unit pre-stretch in the stand-in: p_lim = 3.3 kPa at e = 0.2


@dataclass(frozen=True)
class FakeMotion:
    times: np.ndarray
    metrics: dict[str, np.ndarray]
    sequence_comfort: float
    status: str

    @property
    def volatility(self) -> float:
        f = self.metrics["support_force_N"]
        return float(np.std(f) / np.mean(f))


CALLS: list[dict[str, Any]] = []


def fake_motion(design: Any, torso: Any, sequence: Any, **kw: Any) -> FakeMotion:
    """Comfort rising with the pre-stretch, the peak too; a belt at e < 0.09 slides, e > 0.29 fails."""
    CALLS.append({"design": design, "torso": torso, "sequence": sequence, **kw})
    e = float(design.prestretch)
    t = np.asarray(sequence.times, dtype=float)
    wave = 1.0 + 0.1 * np.sin(2 * np.pi * t)
    status = "sliding" if e < 0.09 else ("failed" if e > 0.29 else "completed")
    return FakeMotion(t, {"peak_pressure_kPa": PEAK_PER_STRAIN * e * wave / wave.max(),
                          "p99_pressure_kPa": 0.9 * PEAK_PER_STRAIN * e * wave / wave.max(),
                          "support_force_N": 40.0 * e * wave}, 2.0 * e - 1.0, status)


def _objective(**kw: Any) -> BeltObjective:
    return BeltObjective(SPACE, sequence=SEQ, motion_solve=fake_motion, resolution=0.05, **kw)


def test_sequence_comfort_is_the_score_and_the_peak_a_constraint() -> None:
    CALLS.clear()
    obj = _objective(element_size=0.03)
    value, info = obj(np.array([0.15]))
    assert value == pytest.approx(2.0 * 0.15 - 1.0)
    assert info["max_peak_kPa"] == pytest.approx(PEAK_PER_STRAIN * 0.15)
    assert info["subject0/motion/frames"] == 3 and info["subject0/motion/status"] == "completed"
    call = CALLS[-1]
    assert call["sequence"] is SEQ and call["element_size"] == 0.03 and call["params"] is obj.params
    assert call["design"].prestretch == pytest.approx(0.15) and isinstance(call["torso"], sf.PregnantTorso)
    with pytest.raises(Infeasible, match="p_lim") as over:
        obj(np.array([0.25]))
    assert over.value.value == pytest.approx(2.0 * 0.25 - 1.0)
    with pytest.raises(Infeasible, match="slides") as slid:
        obj(np.array([0.085]))
    assert slid.value.value is None
    with pytest.raises(RuntimeError, match="motion failed"):
        obj(np.array([0.295]))
    assert obj.outcome_constraints == {"max_peak_kPa": pytest.approx(3.3)}


def test_worst_case_over_bodies_and_the_journal_key() -> None:
    two = ((30.0, 1.63, 65.0), (36.0, 1.70, 80.0))
    mean = _objective(subjects=two)
    worst = _objective(subjects=two, aggregate="worst")
    assert mean(np.array([0.15]))[0] == pytest.approx(worst(np.array([0.15]))[0])  # the stand-in ignores the body
    key = mean.journal_key
    assert key["sequence"] == _objective(subjects=two).journal_key["sequence"]
    other = BeltObjective(SPACE, sequence=sf.PostureSequence.walking(0.75, dt=0.25), motion_solve=fake_motion)
    assert other.journal_key["sequence"] != key["sequence"]
    assert "sequence" not in BeltObjective(SPACE).journal_key


def test_search_finds_the_most_comfortable_design_within_p_lim() -> None:
    res = maximize(_objective(), SPACE.bounds(), n_initial=5, n_rounds=6, seed=0)
    statuses = {e.status for e in res.history}
    assert "ok" in statuses and "infeasible" in statuses
    # the best comfort within p_lim is at e = p_lim / 16.5 kPa = 0.2: C = -0.6
    assert res.x[0] <= 0.2 + 1e-9 and res.fun > 2.0 * 0.19 - 1.0
    assert all(math.isnan(e.value) for e in res.history if e.status == "failed")


def test_sequence_must_be_a_posture_sequence() -> None:
    with pytest.raises(InvalidInputError, match="'sequence'"):
        BeltObjective(SPACE, sequence=[0.0, 1.0])
    with pytest.raises(InvalidInputError, match="'motion_solve'"):
        BeltObjective(SPACE, sequence=SEQ, motion_solve=3)  # type: ignore[arg-type]


@pytest.mark.slow
def test_real_motion_objective_equals_the_motion_result() -> None:
    from supportfem.motion import design_motion

    obj = BeltObjective(SPACE, sequence=SEQ)
    value, info = obj(np.array([0.15]))
    torso = sf.PregnantTorso(30.0, 1.63, 65.0, resolution=obj.resolution)
    res = design_motion(SPACE.design(np.array([0.15]), torso), torso, SEQ, element_size=obj.element_size)
    assert res.status == "completed" and value == pytest.approx(res.sequence_comfort, rel=1e-9)
    assert info["max_peak_kPa"] == pytest.approx(float(np.max(res.metrics["peak_pressure_kPa"])), rel=1e-9)
