"""The five-phase day sequence and the ``supportfem motion`` command's input checks."""

from __future__ import annotations

import numpy as np
import pytest

import supportfem as sf
from supportfem.bodies.sequences import DAY_PHASES, PhasedSequence, day_sequence
from supportfem.cli import main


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


def test_motion_command_writes_table_series_and_figure(tmp_path, monkeypatch, capsys) -> None:  # type: ignore[no-untyped-def]
    """The command end to end with a small stand-in for the torso run (a belt on a turning cylinder)."""
    import supportfem.cli.options as cli_options
    import supportfem.motion as motion

    body = sf.TriangulatedBody.cylinder(0.12, 0.3, 36, 12, bottom=-0.15)
    curve = sf.TensileCurve(strain=[0.0, 0.1, 0.2, 0.3, 0.5], force_per_width=[0.0, 30.0, 70.0, 120.0, 260.0])
    fabric = sf.Fabric.isotropic(curve, poisson=0.3)
    rz = lambda a: np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1.0]])  # noqa: E731
    calls = []

    def fake(design, torso, seq, **kw):  # type: ignore[no-untyped-def]
        calls.append((design, len(seq), kw))
        n = 3
        bodies = [body.with_vertices(body.vertices @ rz(0.01 * k).T, check=False) for k in range(n)]
        return sf.solve_motion(sf.Band(length=0.66, width=0.06), fabric, bodies, times=seq.times[:n], friction=0.5,
                               element_size=0.02, height=-0.03, phases=seq.phase_labels()[:n],
                               journal=kw["journal"], fresh=kw["fresh"])

    monkeypatch.setattr(cli_options, "_torso_and_designs",
                        lambda args, res: ("torso", {"uniform": "u", "gradient": "g"}))
    monkeypatch.setattr(motion, "design_motion", fake)
    out = tmp_path / "m"
    code = main(["motion", "--quick", "--scheme", "uniform,gradient", "--sequence", "day", "--duration", "0.5",
                 "--out", str(out), "--no-progress"])
    assert code == 0
    assert [c[0] for c in calls] == ["u", "g"] and calls[0][1] == 26
    for name in ("uniform", "gradient"):
        for f in ("metrics.csv", "belt.xdmf", "body.xdmf", "journal.jsonl"):
            assert (out / name / f).exists()
    assert (out / "motion.png").stat().st_size > 0
    text = capsys.readouterr().out
    assert "volatility" in text and "standing" in text
