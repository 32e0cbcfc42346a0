"""The solver as objects: WearingPhysics, LoadPath, WearingOptions, WearingProblem, SolveInfo.

* every record refuses a bad field with an error naming it; ``solve_wearing`` refuses an unknown
  setting, a setting given both in a record and as a keyword, and two starts;
* ``solve_wearing(**settings)`` and the object form give bit-identical results;
* a solved :class:`WearingProblem` solved again, or moved to the same body and solved again, stays
  where it is (it is an equilibrium: the re-solve takes no Newton iteration);
* the deprecated names warn and still work; :class:`SolveInfo` survives save / load, also from a
  file in the flat ``info_json`` format of earlier versions.
"""

from __future__ import annotations

import json
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest

import supportfem as sf
from supportfem.metrics.support import resolve_support_mask
from supportfem.solver import WearSettings, place_on_body
from supportfem.study import default_designs

FABRIC = sf.Fabric.isotropic(
    sf.TensileCurve(strain=[0.0, 0.1, 0.2, 0.3, 0.5], force_per_width=[0.0, 30.0, 70.0, 120.0, 260.0]), poisson=0.3
)
BAND = sf.Band(length=0.85, width=0.05)
BODY = sf.Cylinder(radius=0.15)
H = 0.04


@pytest.mark.parametrize(
    ("factory", "name"),
    [
        (lambda: sf.WearingPhysics(friction=-0.1), "friction"),
        (lambda: sf.WearingPhysics(height=float("nan")), "height"),
        (lambda: sf.WearingPhysics(elastic_field="stiff"), "elastic_field"),  # type: ignore[arg-type]
        (lambda: sf.WearingPhysics(contact=3.0), "contact"),  # type: ignore[arg-type]
        (lambda: sf.WearingPhysics(tangential_stiffness=0.0), "tangential_stiffness"),
        (lambda: sf.WearingPhysics(ends=(sf.Clamp(), 3)), "ends"),  # type: ignore[arg-type]
        (lambda: sf.WearingPhysics(donning="dropped"), "donning"),  # type: ignore[arg-type]
        (lambda: sf.WearingPhysics(vertical=(0.0, 0.0, 0.0)), "vertical"),
        (lambda: sf.LoadPath(continuation=(0.1, 0.5)), "continuation"),
        (lambda: sf.LoadPath(continuation=0.0), "continuation"),  # type: ignore[arg-type]
        (lambda: sf.LoadPath(load_steps=0), "load_steps"),
        (lambda: sf.LoadPath(max_bisections=-1), "max_bisections"),
        (lambda: sf.WearingOptions(linear_solver="magic"), "linear_solver"),  # type: ignore[arg-type]
        (lambda: sf.WearingOptions(rtol=0.0), "rtol"),
        (lambda: sf.WearingOptions(accept_rtol=1e-12), "accept_rtol"),
        (lambda: sf.WearingOptions(intermediate_rtol=0.0), "intermediate_rtol"),
        (lambda: sf.WearingOptions(intermediate_rtol=None), "intermediate_rtol"),  # type: ignore[arg-type]
        (lambda: sf.WearingOptions(max_iterations=0), "max_iterations"),
        (lambda: sf.WearingOptions(coulomb_rtol=1.0), "coulomb_rtol"),
        (lambda: sf.WearingOptions(trust_radius=0.0), "trust_radius"),
        (lambda: sf.WearingOptions(max_drift=-1.0), "max_drift"),
        (lambda: sf.WearingOptions(slide_fraction=1.5), "slide_fraction"),
        (lambda: sf.WearingOptions(slide_fraction=float("nan")), "slide_fraction"),
        (lambda: sf.WearingOptions(trust_step="dogleg"), "trust_step"),  # type: ignore[arg-type]
        (lambda: sf.WearingOptions(shift_memory="yes"), "shift_memory"),  # type: ignore[arg-type]
    ],
)
def test_records_name_the_bad_field(factory, name: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(sf.InvalidInputError, match=f"'{name}'"):
        factory()


def test_settings_cover_the_records() -> None:
    """The keyword shorthand names exactly the fields of the three records (and the two old start names)."""
    names = {f.name for kind in (sf.WearingPhysics, sf.LoadPath, sf.WearingOptions) for f in fields(kind)}
    assert set(WearSettings.__annotations__) == names | {"initial_state", "initial_positions"}


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"frobnicate": 1.0}, "frobnicate"),
        ({"physics": sf.WearingPhysics(), "friction": 0.2}, "friction"),
        ({"load_path": sf.LoadPath(), "load_steps": 2}, "load_steps"),
        ({"options": sf.WearingOptions(), "rtol": 1e-8}, "rtol"),
        ({"physics": {"friction": 0.2}}, "physics"),
        ({"start": np.zeros((3, 3)), "initial_positions": np.zeros((3, 3))}, "start"),
    ],
)
def test_solve_wearing_refuses_bad_settings(kwargs: dict[str, object], name: str) -> None:
    with pytest.raises(sf.InvalidInputError, match=f"'{name}'"):
        sf.solve_wearing(BAND, FABRIC, BODY, element_size=H, **kwargs)  # type: ignore[arg-type]


def _same(a: sf.WearingResult, b: sf.WearingResult) -> None:
    for name in ("positions", "pressure", "contact_force", "gap", "slip", "element_tension", "friction_anchors"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert (a.status, a.iterations, a.residual_history) == (b.status, b.iterations, b.residual_history)
    assert a.info == b.info


def test_keywords_and_objects_give_the_same_result() -> None:
    by_keywords = sf.solve_wearing(BAND, FABRIC, BODY, element_size=H, friction=0.3, height=0.01, load_steps=3,
                                   rtol=1e-9, accept_rtol=1e-7)
    records = {"physics": sf.WearingPhysics(friction=0.3, height=0.01), "load_path": sf.LoadPath(load_steps=3),
               "options": sf.WearingOptions(rtol=1e-9, accept_rtol=1e-7)}
    by_objects = sf.solve_wearing(BAND, FABRIC, BODY, element_size=H, **records)  # type: ignore[arg-type]
    problem = sf.WearingProblem(BAND, FABRIC, BODY, element_size=H, **records)  # type: ignore[arg-type]
    assert by_keywords.converged
    _same(by_keywords, by_objects)
    _same(by_keywords, problem.solve())
    assert by_keywords.info.friction == 0.3 and by_keywords.info.donning == "held"
    assert by_keywords.info.final_step in ("converged", "converged to accept_rtol")


@pytest.mark.parametrize("friction", [0.0, 0.3])
def test_a_solved_problem_solved_again_stays_where_it_is(friction: float) -> None:
    problem = sf.WearingProblem(BAND, FABRIC, BODY, element_size=H, physics=sf.WearingPhysics(friction=friction))
    first = problem.solve()
    assert first.converged and problem.positions is not None
    again = problem.solve()  # from its own state: one step, no continuation, no hold
    assert again.converged and again.load_steps == 1 and again.info.donning == "free"
    assert again.iterations == 0  # the state is an equilibrium: nothing to iterate
    np.testing.assert_array_equal(again.positions, first.positions)
    moved = problem.move_to(BODY).solve()
    assert moved.iterations == 0
    np.testing.assert_array_equal(moved.positions, first.positions)
    np.testing.assert_array_equal(problem.positions, first.positions)


def test_a_problem_moved_to_a_wider_body_presses_harder() -> None:
    """Moved to a cylinder 1 mm wider, the band (frictionless, same pattern) is stretched more and
    solved from where it was: the pressure goes up, by Laplace's law T / R with the larger T."""
    problem = sf.WearingProblem(BAND, FABRIC, BODY, element_size=H, physics=sf.WearingPhysics(friction=0.0))
    before = problem.solve()
    after = problem.move_to(sf.Cylinder(radius=0.151)).solve()
    assert before.converged and after.converged
    mid = before.in_contact & after.in_contact
    assert np.mean(after.pressure[mid]) > np.mean(before.pressure[mid])
    radius = np.hypot(after.positions[:, 0], after.positions[:, 1])
    assert np.min(radius[after.in_contact]) > 0.150


def test_deprecated_names_warn_and_still_work() -> None:
    pm = BAND.mesh(H)
    x0 = place_on_body(pm, BODY, height=0.0)
    with pytest.warns(DeprecationWarning, match="start="):
        old = sf.solve_wearing(pm, FABRIC, BODY, friction=0.0, initial_positions=x0)
    new = sf.solve_wearing(pm, FABRIC, BODY, friction=0.0, start=x0)
    _same(old, new)
    with pytest.warns(DeprecationWarning, match="start="):
        cont = sf.solve_wearing(pm, FABRIC, BODY, friction=0.0, initial_state=new)
    assert cont.iterations == 0
    with pytest.warns(DeprecationWarning, match="info.friction"):
        assert new.info["friction"] == new.info.friction == 0.0


def test_design_wear_kwargs_is_a_shim_of_physics() -> None:
    torso = sf.PregnantTorso(30, 1.63, 65, resolution=0.02)
    design = default_designs(torso)["uniform"]
    physics = design.physics(torso)
    with pytest.warns(DeprecationWarning, match="physics"):
        kw = design.wear_kwargs(torso)
    assert kw == {"height": physics.height, "elastic_field": kw["elastic_field"], "contact": physics.contact}
    assert physics.height == design.belt_height(torso) and physics.contact == torso.tissue


def test_solve_info_round_trips_and_reads_old_files(tmp_path: Path) -> None:
    res = sf.solve_wearing(BAND, FABRIC, BODY, element_size=H, friction=0.2)
    loaded = sf.WearingResult.load(res.save(tmp_path / "new.npz"))
    assert loaded.info == res.info and isinstance(loaded.info, sf.SolveInfo)
    # a file of an earlier version: info_json a flat dict, with a key this version does not know
    flat = {"friction": 0.2, "element_size": H, "height": 0.0, "penalty_stiffness": 1.0, "tangential_stiffness": 2.0,
            "contact_law": "PenaltyContact", "linear_solver": "superlu", "drift_limit": 0.025, "donning": "held",
            "settle_residual": float("nan"), "final_residual": 1e-11, "final_step": "converged", "note": "old"}
    with np.load(tmp_path / "new.npz") as data:
        arrays = {k: data[k] for k in data.files}
    arrays["info_json"] = np.array(json.dumps(flat))
    np.savez_compressed(tmp_path / "old.npz", **arrays)
    old = sf.WearingResult.load(tmp_path / "old.npz")
    assert old.info.final_residual == 1e-11 and old.info.contact_law == "PenaltyContact"
    assert old.info.extra == {"note": "old"} and old.info["note"] == "old"  # an extra key: no warning
    del arrays["info_json"]
    np.savez_compressed(tmp_path / "bare.npz", **arrays)
    assert sf.WearingResult.load(tmp_path / "bare.npz").info == sf.SolveInfo()


def test_a_plain_info_mapping_becomes_a_solve_info() -> None:
    res = sf.solve_wearing(BAND, FABRIC, BODY, element_size=H, friction=0.0)
    mask = np.ones(len(res.pressure), dtype=bool)
    other = sf.WearingResult(**{**{f.name: getattr(res, f.name) for f in fields(res)},
                                "info": {"friction": 0.0, "node_regions": {"all": mask}}})
    assert other.info.friction == 0.0 and set(other.info.extra) == {"node_regions"}
    assert resolve_support_mask(other, "all").all()


def test_the_trust_step_settings_reach_every_newton_solve_of_the_load_path(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    import importlib

    seen: set[tuple[str, bool]] = set()
    for name in ("supportfem.solver.steps", "supportfem.solver.load_path"):
        module = importlib.import_module(name)
        original = module.newton

        def spy(*args, _original=original, **kwargs):  # type: ignore[no-untyped-def]
            seen.add((kwargs["options"].trust_step, kwargs["options"].shift_memory))
            return _original(*args, **kwargs)

        monkeypatch.setattr(module, "newton", spy)
    old = sf.solve_wearing(BAND, FABRIC, BODY, element_size=H, friction=0.3)
    assert seen == {("shift", False)}
    seen.clear()
    new = sf.solve_wearing(BAND, FABRIC, BODY, element_size=H, friction=0.3, trust_step="secant", shift_memory=True)
    assert seen == {("secant", True)}
    # on the cylinder the let-go belt has one equilibrium: both globalisations end there
    assert new.converged and old.converged
    np.testing.assert_allclose(new.positions, old.positions, rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(new.pressure, old.pressure, rtol=1e-6, atol=1e-6 * float(np.max(old.pressure)))
