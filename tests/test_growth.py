"""Growth rules of the pregnant body (supportfem.bodies.growth)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from supportfem.bodies import growth
from supportfem.errors import InvalidInputError

# Hytten & Leitch (1971) components of weight gain [g] at 10, 20, 30, 40 weeks.
HYTTEN = {
    "placenta": (20, 170, 430, 650),
    "amniotic_fluid": (30, 350, 750, 800),
    "uterus": (140, 320, 600, 970),
}


@pytest.mark.parametrize("week", range(16, 37))
def test_mcdonalds_rule_between_16_and_36_weeks(week: int) -> None:
    assert growth.fundal_height(week) == pytest.approx(week / 100.0, abs=1e-15)


def test_fundal_height_eases_after_36_weeks_with_continuous_slope() -> None:
    h = 1e-6
    left = (growth.fundal_height(36.0) - growth.fundal_height(36.0 - h)) / h
    right = (growth.fundal_height(36.0 + h) - growth.fundal_height(36.0)) / h
    assert left == pytest.approx(0.01, rel=1e-5)  # 1 cm per week
    assert right == pytest.approx(0.01, rel=1e-3)
    slope40 = (growth.fundal_height(40.0) - growth.fundal_height(40.0 - h)) / h
    assert slope40 == pytest.approx(0.005, rel=1e-3)  # 0.5 cm per week at term
    assert growth.fundal_height(40.0) == pytest.approx(0.39, abs=1e-12)


@pytest.mark.parametrize(("week", "grams"), [(20, 331.0), (30, 1559.0), (40, 3619.0)])
def test_hadlock_1991_fetal_weight(week: int, grams: float) -> None:
    # the 50th-centile values of Hadlock's in-utero standard (rounded to the gram)
    assert growth.fetal_weight(week) * 1000.0 == pytest.approx(grams, abs=0.6)


@pytest.mark.parametrize("week", [20, 30, 40])
def test_uterine_components_reproduce_hytten_table(week: int) -> None:
    masses = growth.uterine_component_masses(week)
    col = week // 10 - 1
    for name, values in HYTTEN.items():
        assert masses[name] * 1000.0 == pytest.approx(values[col], abs=1e-9)
    assert masses["fetus"] == pytest.approx(growth.fetal_weight(week))


def test_abdominal_load_at_term_is_about_57_newtons() -> None:
    # term (39 weeks, the median gestation at birth): 5.8 kg of uterus and contents
    w39 = growth.abdominal_load(39.0)
    assert w39 == pytest.approx(5.8 * growth.GRAVITY, rel=0.01)
    total = sum(growth.uterine_component_masses(40.0).values())
    assert growth.abdominal_load(40.0) == pytest.approx(total * growth.GRAVITY, rel=1e-14)
    weeks = np.linspace(12, 42, 61)
    loads = [growth.abdominal_load(w) for w in weeks]
    assert np.all(np.diff(loads) > 0.0)


def test_weight_gain_and_fat_tables() -> None:
    for week, gain in ((20, 4.0), (30, 8.5), (40, 12.5)):
        assert growth.gestational_weight_gain(week) == pytest.approx(gain, abs=1e-12)
    assert growth.maternal_fat_gain(30) == pytest.approx(3.48, abs=1e-12)
    assert growth.pre_pregnancy_mass(65.0, 30.0) == pytest.approx(56.5, abs=1e-12)


def test_navel_girth_rule() -> None:
    assert growth.navel_girth_increase(16.0) == 0.0
    assert growth.navel_girth_increase(25.0) == pytest.approx(0.072, abs=1e-15)
    assert growth.navel_girth_increase(34.0) == pytest.approx(0.144, abs=1e-15)
    assert growth.navel_girth_increase(40.0) == pytest.approx(0.183, abs=1e-12)
    h = 1e-7
    right = (growth.navel_girth_increase(34.0 + h) - growth.navel_girth_increase(34.0)) / h
    assert right == pytest.approx(0.008, rel=1e-4)


def test_protrusion_is_the_volume_balance_of_the_uterus() -> None:
    for week in (20.0, 27.5, 34.0, 40.0):
        masses = growth.uterine_component_masses(week)
        volume = (sum(masses.values()) - 0.070) / 1000.0 - growth.UTERINE_SLACK_VOLUME
        c = 0.5 * growth.FUNDAL_RISE_FRACTION * growth.fundal_height(week)
        a = 0.184 * 0.75
        p = growth.abdominal_protrusion(week, 0.75)
        assert 2.0 / 3.0 * math.pi * a * c * p == pytest.approx(volume, rel=1e-12)
    values = [growth.abdominal_protrusion(w) for w in range(18, 41)]
    assert np.all(np.diff(values) > 0.0)
    assert growth.abdominal_protrusion(16.0) == 0.0  # inside the non-pregnant contour
    # a larger abdomen spreads the same volume: smaller protrusion
    assert growth.abdominal_protrusion(30.0, 0.9) < growth.abdominal_protrusion(30.0, 0.75)


def test_chest_and_tissue_thickness() -> None:
    assert growth.chest_girth_increase(12.0) == 0.0
    assert growth.chest_girth_increase(25.0) == pytest.approx(0.03)
    assert growth.chest_girth_increase(39.0) == pytest.approx(0.06)
    # Hwang 2021 band means [mm]
    for week, mm in ((25.9, 12.5), (29.9, 11.7), (33.9, 10.9), (38.0, 10.6)):
        assert growth.abdominal_tissue_thickness(week) == pytest.approx(mm / 1000.0, abs=1e-15)
    assert growth.abdominal_tissue_thickness(30.0, 31.5) == pytest.approx(
        1.5 * growth.abdominal_tissue_thickness(30.0, 21.0)
    )


def test_girth_scaling_matches_lean_action_levels() -> None:
    assert growth.girth_scale(growth.REFERENCE_HEIGHT, growth.REFERENCE_MASS) == pytest.approx(1.0)
    h = 1.65
    ratio = growth.girth_scale(h, 30.0 * h * h) / growth.girth_scale(h, 25.0 * h * h)
    assert ratio == pytest.approx(88.0 / 80.0, rel=0.01)  # Lean et al. 1995: 80 cm at BMI 25, 88 at 30
    g = growth.nonpregnant_girths(1.63, 58.0)
    assert g["waist"] < g["navel"] < g["iliac_crest"] < g["hip"]


def test_levels_are_ordered() -> None:
    z = [getattr(growth.LEVELS, name) for name in growth.LEVELS.__dataclass_fields__]
    assert np.all(np.diff(z) > 0.0)


@pytest.mark.parametrize("week", [11.0, 43.0, float("nan"), "30"])
def test_bad_week(week: object) -> None:
    with pytest.raises(InvalidInputError, match="gestational_week"):
        growth.fundal_height(week)  # type: ignore[arg-type]


def test_bad_sizes() -> None:
    with pytest.raises(InvalidInputError, match="mass"):
        growth.girth_scale(1.6, -3.0)
    with pytest.raises(InvalidInputError, match="height"):
        growth.body_mass_index(0.0, 60.0)
    with pytest.raises(InvalidInputError, match="nonpregnant_navel_girth"):
        growth.abdominal_protrusion(30.0, 0.0)
