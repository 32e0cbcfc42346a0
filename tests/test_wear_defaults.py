"""What a new user gets by default: the soft-tissue contact on a body that knows its tissue, the
body's regions on the result, and an opt-in progress bar.

* the body says what it is made of (``tissue``): the torso, its posed bodies and a scan given a
  thickness are soft, the analytic verification bodies and a bare triangulated body are rigid;
  ``solve_wearing`` without ``contact`` then solves exactly what it solves with that law given
  (bit-identical arrays), and the design's ``wear_kwargs`` take the same law;
* the item-3 program of issue 13 (a plain power_net band on the standing torso, nothing but
  ``element_size`` and ``height``) converges at the quick torso resolution; its support metrics
  come from the result alone (``support_mask="support_target"``), also after ``save``/``load``;
* ``progress=True`` draws a tqdm bar on stderr, a callable gets one call per load step, the
  default prints nothing; ``supportfem wear`` shows the bar on a terminal unless ``--no-progress``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import supportfem as sf
import supportfem.solver.wearing as wearing
from supportfem.cli import main
from supportfem.errors import InvalidInputError
from supportfem.materials.contact_law import PenaltyContact
from supportfem.metrics import frame_metrics, support_target_mask
from supportfem.solver import default_contact
from supportfem.study import default_designs

FABRIC = sf.FABRICS["power_net"]


# -- the body says what it is made of ---------------------------------------------------------------
def _cylinder_mesh(**kw: Any) -> sf.TriangulatedBody:
    return sf.TriangulatedBody.cylinder(0.15, 0.3, 48, 6, bottom=-0.15, **kw)


def test_which_bodies_are_soft(tmp_path: Path) -> None:
    torso = sf.PregnantTorso(30, 1.63, 65, resolution=0.02)
    assert isinstance(torso.tissue, sf.SoftTissueContact)
    assert torso.posed("sitting").tissue == torso.tissue  # a posture keeps the layer
    for rigid in (sf.Cylinder(radius=0.15), sf.EllipticCylinder(a=0.16, b=0.12),
                  sf.Cone(radius_bottom=0.17, radius_top=0.13, height=0.3), _cylinder_mesh()):
        assert rigid.tissue is None
    bare = _cylinder_mesh()
    thick = _cylinder_mesh(tissue_thickness=np.full(bare.n_vertices, 0.01))
    assert thick.tissue == sf.SoftTissueContact()
    firm = sf.SoftTissueContact(modulus=30e3)
    custom = _cylinder_mesh(tissue_thickness=np.full(bare.n_vertices, 0.01), tissue=firm)
    with pytest.deprecated_call():  # translated is deprecated (with_vertices does it); it still keeps the layer
        moved = custom.translated((0.0, 0.0, 0.1))
    assert custom.tissue is firm and moved.tissue is firm
    with pytest.raises(InvalidInputError, match=r"'tissue'.*tissue_thickness"):
        _cylinder_mesh(tissue=firm)
    with pytest.raises(InvalidInputError, match="'tissue'"):
        _cylinder_mesh(tissue_thickness=np.full(bare.n_vertices, 0.01), tissue="soft")  # type: ignore[arg-type]
    # a scan: rigid as read from an STL, soft when given a thickness (or a file that carries one)
    stl = tmp_path / "scan.stl"
    torso.to_file(stl)
    assert sf.read_body(stl).tissue is None
    scan = sf.read_body(stl, tissue_thickness=0.012, tissue=firm)
    assert scan.tissue is firm and scan.tissue_thickness is not None
    np.testing.assert_array_equal(scan.tissue_thickness, 0.012)
    vtu = tmp_path / "scan.vtu"
    torso.to_file(vtu)
    assert sf.read_body(vtu).tissue == sf.SoftTissueContact()
    with pytest.raises(InvalidInputError, match="'tissue_thickness'"):
        sf.read_body(stl, tissue_thickness=-0.01)


def test_default_contact_is_the_body_tissue_or_the_rigid_penalty() -> None:
    h, y = 0.01, float(FABRIC.law.reference_modulus)
    law = default_contact(sf.Cylinder(radius=0.15), element_size=h, reference_modulus=y)
    assert law == PenaltyContact(100.0 * y / h**2, onset=1e-4 * h)
    bare = _cylinder_mesh()
    soft = _cylinder_mesh(tissue_thickness=np.full(bare.n_vertices, 0.01))
    assert default_contact(soft, element_size=h, reference_modulus=y) == sf.SoftTissueContact()
    assert default_contact(bare, element_size=h, reference_modulus=y) == law


def _same_solve(a: sf.WearingResult, b: sf.WearingResult) -> None:
    assert a.iterations == b.iterations
    for name in ("positions", "pressure", "contact_force", "gap"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_solve_without_contact_uses_the_body_tissue() -> None:
    """Default and explicit law give bit-identical solves, soft and rigid alike."""
    band = sf.Band(length=2 * np.pi * 0.15 / 1.15, width=0.06)
    bare = _cylinder_mesh()
    soft = _cylinder_mesh(tissue_thickness=np.full(bare.n_vertices, 0.01))
    kw: dict[str, Any] = {"element_size": 0.02, "friction": 0.0}
    by_default = sf.solve_wearing(band, FABRIC, soft, **kw)
    assert by_default.converged and by_default.info.contact_law == "SoftTissueContact"
    _same_solve(by_default, sf.solve_wearing(band, FABRIC, soft, contact=sf.SoftTissueContact(), **kw))
    assert by_default.indentation.max() > 1e-4  # sinks into the 10 mm layer (a penalty: micrometres)
    rigid = sf.solve_wearing(band, FABRIC, sf.Cylinder(radius=0.15), **kw)
    assert rigid.info.contact_law == "PenaltyContact"
    h, y = kw["element_size"], float(FABRIC.law.reference_modulus)
    _same_solve(rigid, sf.solve_wearing(band, FABRIC, sf.Cylinder(radius=0.15),
                                        contact=PenaltyContact(100.0 * y / h**2, onset=1e-4 * h), **kw))
    assert rigid.indentation.max() < 1e-5


def test_design_physics_take_the_body_tissue() -> None:
    torso = sf.PregnantTorso(30, 1.63, 65, resolution=0.02)
    design = default_designs(torso)["uniform"]
    assert design.physics(torso).contact == torso.tissue
    bare = _cylinder_mesh(landmarks={"pubic_symphysis": (0.0, 0.15, -0.1)})
    firm = sf.SoftTissueContact(modulus=30e3)
    custom = _cylinder_mesh(landmarks={"pubic_symphysis": (0.0, 0.15, -0.1)},
                            tissue_thickness=np.full(bare.n_vertices, 0.01), tissue=firm)
    assert design.physics(custom).contact is firm
    assert design.physics(bare).contact == sf.SoftTissueContact()  # worn on a person
    assert design.physics(custom, tissue=sf.SoftTissueContact()).contact == sf.SoftTissueContact()


# -- the item-3 program, at the quick torso resolution --------------------------------------------------
@pytest.fixture(scope="module")
def item3() -> tuple[sf.PregnantTorso, Any, sf.WearingResult]:
    """``solve_wearing(band, FABRICS["power_net"], torso.posed("standing"), element_size=0.015,
    height=z)``: a 14 cm band cut for 15 % pre-stretch at the height the study puts the belt
    (its lower edge 2 cm above the symphysis, ``Placement``); the torso at 5 mm instead of 2.5 mm."""
    torso = sf.PregnantTorso(30, 1.63, 65, resolution=0.005)
    body = torso.posed("standing")
    width = 0.14
    z = torso.symphysis_height + sf.Placement().clearance + 0.5 * width
    band = sf.Band(length=torso.girth_at(z) / 1.15, width=width)
    return torso, body, sf.solve_wearing(band, FABRIC, body, element_size=0.015, height=z)


def test_item3_program_converges_by_default(item3: tuple[sf.PregnantTorso, Any, sf.WearingResult]) -> None:
    torso, body, res = item3
    assert res.converged
    assert res.info.contact_law == "SoftTissueContact"
    assert res.info.final_residual <= 1e-6  # accept_rtol: the residual the result claims
    assert 0.5e3 < float(res.pressure.max()) < 10e3  # [Pa]: a belt's range
    # support metrics from the result alone, equal to the mask computed from the body
    mask = support_target_mask(body, res.body_points)
    assert mask is not None and mask.any() and not mask.all()
    np.testing.assert_array_equal(res.node_regions["support_target"], mask)
    from_result = frame_metrics(res, support_mask="support_target", body_load=torso.abdominal_load)
    from_body = frame_metrics(res, support_mask=mask, body_load=torso.abdominal_load)
    assert from_result == from_body
    assert from_result["support_force_N"] > 0.0  # the band presses the underside of the bulge: lift
    assert set(res.node_regions) == set(torso.regions)


def test_regions_survive_save_and_load(item3: tuple[sf.PregnantTorso, Any, sf.WearingResult],
                                       tmp_path: Path) -> None:
    torso, _, res = item3
    back = sf.WearingResult.load(res.save(tmp_path / "state.npz"))
    assert list(back.node_regions) == list(res.node_regions)
    for name, mask in res.node_regions.items():
        assert back.node_regions[name].dtype == np.bool_
        np.testing.assert_array_equal(back.node_regions[name], mask)
    w = torso.abdominal_load
    assert frame_metrics(back, support_mask="support_target", body_load=w) == frame_metrics(
        res, support_mask="support_target", body_load=w)
    with pytest.raises(InvalidInputError, match=r"'support_mask'.*'abdomen'.*'support_target'.*'navel'"):
        frame_metrics(res, support_mask="navel", body_load=w)


def test_a_result_without_regions_says_so() -> None:
    band = sf.Band(length=2 * np.pi * 0.15 / 1.1, width=0.05)
    res = sf.solve_wearing(band, FABRIC, sf.Cylinder(radius=0.15), element_size=0.025, friction=0.0)
    assert res.node_regions == {}
    with pytest.raises(InvalidInputError, match=r"one of the regions \[\] \(this result carries no body regions"):
        frame_metrics(res, support_mask="support_target", body_load=60.0)
    assert support_target_mask(sf.Cylinder(radius=0.15), res.body_points) is None  # every node


# -- progress ---------------------------------------------------------------------------------------------
def _small_solve(**kw: Any) -> sf.WearingResult:
    band = sf.Band(length=2 * np.pi * 0.15 / 1.1, width=0.05)
    return sf.solve_wearing(band, FABRIC, sf.Cylinder(radius=0.15), element_size=0.025, friction=0.3,
                            load_steps=3, **kw)


def test_progress_bar_callback_and_silence(capsys: pytest.CaptureFixture[str]) -> None:
    silent = _small_solve()
    assert capsys.readouterr() == ("", "")  # the library prints nothing unless asked
    events: list[tuple[str, dict[str, Any]]] = []
    called = _small_solve(progress=lambda event, info: events.append((event, info)))
    assert capsys.readouterr() == ("", "")
    assert [e for e, _ in events] == ["load step"] * called.load_steps
    assert [info["step"] for _, info in events] == list(range(1, called.load_steps + 1))
    assert [info["hold_released"] for _, info in events][-3:] == [1 / 3, 2 / 3, 1.0]
    assert sum(info["iterations"] for _, info in events) <= called.iterations
    barred = _small_solve(progress=True)
    out, err = capsys.readouterr()
    assert out == ""
    assert "solve_wearing" in err and f"{barred.load_steps}/{barred.load_steps}" in err and "Newton" in err
    _same_solve(silent, barred)
    _same_solve(silent, called)
    with pytest.raises(InvalidInputError, match="'progress'"):
        _small_solve(progress="yes")


def _recording_solve(seen: list[Any]) -> Any:
    from test_study import fake_solve

    def solve(*args: Any, progress: Any = None, **kw: Any) -> sf.WearingResult:
        seen.append(progress)
        return fake_solve(*args, **kw)
    return solve


def test_wear_command_shows_progress_on_a_terminal(monkeypatch: pytest.MonkeyPatch,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    seen: list[Any] = []
    monkeypatch.setattr(wearing, "solve_wearing", _recording_solve(seen))
    argv = ["wear", "--resolution", "0.02", "--element-size", "0.03"]
    assert main(argv) == 0  # captured stderr is no terminal
    monkeypatch.setattr("sys.stderr.isatty", lambda: True)
    assert main(argv) == 0
    assert main([*argv, "--no-progress"]) == 0
    assert seen == [False, True, False]
    assert "--no-progress" in (main(["wear", "--help"]), capsys.readouterr().out)[1]
