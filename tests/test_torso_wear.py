"""The belt worn on the 30-week pregnant torso (the main job's solves, on the ``--quick`` setting).

* mirror symmetry: the torso and the belt are mirror-symmetric about ``x = 0``, and so is the worn
  pressure field of every scheme — measured ≤ 2.1e-9 relative, 3.4e-10 m in the positions on the
  ``--quick`` setting, ≤ 4.9e-10 at the default setting (slow) (the issue asks 1e-6;
  2.9e-5 in 0.2.0, when the Phong foot of the smoothed torso was two fixed-point updates — its
  normal jumped across the front midline for points inside the tissue and the donning settle
  stalled at 2e-6 of the force scale — and the settle was solved only to ``intermediate_rtol``);
* consistency: the support force from pressures × areas equals the lift of the summed nodal
  normal forces over Ω_s; raising the pre-stretch raises the support force and the peak pressure;
  zero pre-stretch gives zero pressure (on a body of constant girth);
* (slow) the belt converges in each of the four postures and on a scan read back from a file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.spatial import cKDTree

import supportfem as sf
from supportfem.metrics import support_target_mask
from supportfem.metrics.support import support_force, support_force_from_nodal_forces
from supportfem.study import default_designs

QUICK_H = 0.025


@pytest.fixture(scope="module")
def torso() -> sf.PregnantTorso:
    return sf.PregnantTorso(gestational_week=30, height=1.63, mass=65, resolution=0.01)


def _wear(torso: Any, prestretch: float, body: Any = None) -> tuple[sf.WearingResult, Any]:
    design = default_designs(torso, prestretch=prestretch)["uniform"]
    worn = torso if body is None else body
    res = sf.solve_wearing(design.pattern, design.fabric, worn, element_size=QUICK_H, physics=design.physics(torso))
    return res, design


@pytest.fixture(scope="module")
def worn(torso: sf.PregnantTorso) -> dict[float, tuple[sf.WearingResult, Any]]:
    return {e: _wear(torso, e) for e in (0.08, 0.15)}


def _assert_mirror_symmetric(res: sf.WearingResult, design: Any) -> None:
    assert res.converged
    uv = res.pattern_coords
    length = design.pattern.loop_length
    mirror = np.c_[np.mod(length - uv[:, 0], length), uv[:, 1]]
    mirror[np.isclose(mirror[:, 0], length)] = 0.0
    dist, partner = cKDTree(uv).query(mirror)
    assert dist.max() < 1e-9
    p = res.pressure
    assert np.max(np.abs(p - p[partner])) < 1e-6 * p.max()
    x = res.positions
    assert np.max(np.abs(x * [-1, 1, 1] - x[partner])) < 1e-6 * np.ptp(x[:, 2])


def test_worn_pressure_is_mirror_symmetric(torso: sf.PregnantTorso,
                                           worn: dict[float, tuple[sf.WearingResult, Any]]) -> None:
    res, design = worn[0.15]
    assert np.max(np.abs(torso.vertices * [-1, 1, 1] - torso.vertices[cKDTree(torso.vertices).query(
        torso.vertices * [-1, 1, 1])[1]])) < 1e-12  # the torso itself is mirror-symmetric
    _assert_mirror_symmetric(res, design)


@pytest.mark.parametrize("scheme", ["front_enhanced", "three_zone", "gradient"])
def test_every_scheme_is_worn_mirror_symmetric(torso: sf.PregnantTorso, scheme: str) -> None:
    """The zoned and graded schemes are mirror-symmetric designs (``test_design``): so is their
    pressure (measured ≤ 1.9e-9 relative on ``--quick``)."""
    design = default_designs(torso, prestretch=0.15)[scheme]
    res = sf.solve_wearing(design.pattern, design.fabric, torso, element_size=QUICK_H, physics=design.physics(torso))
    _assert_mirror_symmetric(res, design)


@pytest.mark.slow
def test_every_scheme_is_worn_mirror_symmetric_at_the_default_setting() -> None:
    """The issue's check at the comparison's default setting (1.5 cm elements on a 5 mm torso),
    where the release of the belt slides it along the body with most of the contact zone at the
    Coulomb limit: without the trust radius the uniform and front-enhanced solves ended 4.5 and
    4.6 mm off mirror symmetry, at a second (stable) equilibrium, and three-zone 4.8 mm off with a
    radius of h/2; with h/4 all four are symmetric to ≤ 4.9e-10 of the peak pressure."""
    body = sf.PregnantTorso(gestational_week=30, height=1.63, mass=65, resolution=0.005)
    for scheme, design in default_designs(body, prestretch=0.15).items():
        res = sf.solve_wearing(design.pattern, design.fabric, body, element_size=0.015, physics=design.physics(body))
        assert res.info.final_step == "converged", scheme
        _assert_mirror_symmetric(res, design)


def test_support_force_consistency_and_prestretch_monotone(torso: sf.PregnantTorso,
                                                           worn: dict[float, tuple[sf.WearingResult, Any]]) -> None:
    forces, peaks = [], []
    for e in (0.08, 0.15):
        res, _ = worn[e]
        assert res.converged
        mask = support_target_mask(torso, res.body_points)
        assert mask is not None and mask.any()
        f_area = support_force(res.pressure, res.current_area, res.normals, mask=mask)
        f_nodal = support_force_from_nodal_forces(res.contact_force, res.normals, mask=mask)
        assert f_area == pytest.approx(f_nodal, rel=1e-9)
        forces.append(f_area)
        peaks.append(float(res.pressure.max()))
    assert forces[0] < forces[1] and peaks[0] < peaks[1]


def test_zero_prestretch_gives_zero_pressure() -> None:
    """A band cut to the body's girth touches it without pressing. (On the torso the girth changes
    across the belt's width, so "zero pre-stretch at the belt line" still stretches the wider part;
    the exact statement needs a body of constant girth.)"""
    band = sf.Band(length=2 * np.pi * 0.15, width=0.06)
    res = sf.solve_wearing(band, sf.FABRICS["power_net"], sf.Cylinder(radius=0.15), element_size=0.01,
                           contact=sf.SoftTissueContact())
    assert res.status == "no contact"
    assert np.all(res.pressure == 0.0)


@pytest.mark.slow
@pytest.mark.parametrize("posture", ["standing", "walking", "turning", "sitting"])
def test_belt_converges_in_every_posture(torso: sf.PregnantTorso, posture: str) -> None:
    body = torso if posture == "standing" else torso.posed(posture)
    res, _ = _wear(torso, 0.15, body)
    assert res.converged
    assert 0.5e3 < float(res.pressure.max()) < 10e3  # [Pa]: a belt's range, not a numerical artefact


@pytest.mark.slow
def test_belt_converges_on_a_scan_read_from_a_file(torso: sf.PregnantTorso, tmp_path: Path) -> None:
    path = tmp_path / "scan.stl"
    torso.to_file(path)
    scan = sf.TriangulatedBody.from_file(path, units="m")
    res, _ = _wear(torso, 0.15, scan)
    assert res.converged
    assert 0.5e3 < float(res.pressure.max()) < 10e3
