"""The five-phase day sequence and the ``supportfem motion`` command's input checks."""

from __future__ import annotations

import numpy as np
import pytest

import supportfem as sf
from supportfem.cli import main
from supportfem.geometry.sequences import DAY_PHASES, PhasedSequence, day_sequence


def test_day_sequence_has_five_equal_phases_in_order() -> None:
    seq = day_sequence(8.0)
    labels = seq.phase_labels()
    assert len(labels) == len(seq) == 401
    assert tuple(dict.fromkeys(labels)) == DAY_PHASES
    counts = [labels.count(p) for p in DAY_PHASES]
    assert counts[:4] == [80, 80, 80, 80] and counts[4] == 81
    states = seq.states()
    assert all(abs(v) < 1e-12 for v in states[40].degrees().values())  # standing
    walk = [s.degrees()["hip_flexion_right"] for s in states[160:240]]
    assert max(walk) - min(walk) > 30.0  # the full gait swings the hip by ±20°
    init = [s.degrees()["hip_flexion_right"] for s in states[80:100]]
    assert max(init) - min(init) < max(walk) - min(walk)  # eased in
    turn = [s.degrees()["trunk_rotation"] for s in states[240:320]]
    assert max(turn) == pytest.approx(30.0, abs=3.0)
    assert states[-1].degrees()["hip_flexion_left"] == pytest.approx(70.0, abs=1e-6)  # seated


def test_phased_sequence_checks_its_phases() -> None:
    with pytest.raises(sf.InvalidInputError, match="'phases'"):
        PhasedSequence([(0.0, "standing")], phases=[("a", 0.5)], duration=1.0)
    with pytest.raises(sf.InvalidInputError, match="'phases'"):
        PhasedSequence([(0.0, "standing")], phases=[], duration=1.0)
    seq = PhasedSequence([(0.0, "standing")], phases=[("a", 0.0), ("b", 0.5)], duration=1.0, dt=0.25)
    assert seq.phase_labels() == ("a", "a", "b", "b", "b")
    assert np.allclose(seq.times, [0.0, 0.25, 0.5, 0.75, 1.0])


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--sequence", "run"], "--sequence must be one of"),
        (["--scheme", "nope"], "--scheme must name schemes"),
        (["--duration", "-1"], "--duration must be a positive"),
        (["--dt", "0"], "--dt must be a positive"),
    ],
)
def test_motion_command_refuses_bad_options(argv: list[str], message: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["motion", "--quick", *argv]) == 2
    assert message in capsys.readouterr().err
