"""Documented growth rules of the pregnant body, by gestational week.

Every rule below is a plain function of the gestational week ``w`` (completed weeks since the
last menstrual period) and, where relevant, the woman's stature and mass. Each docstring names
its source; where only low-trust sources exist (clinical rules of thumb, midwifery handbooks,
garment-sizing conventions), the docstring says so. :class:`~supportfem.bodies.torso.PregnantTorso`
is built so that its surface reproduces these rules (``tests/test_torso.py`` checks it on the
mesh, week by week).

=================================  ================================================================
rule                               source (trust)
=================================  ================================================================
:func:`fundal_height`              McDonald's rule, weeks 16–36 (clinical standard); eased beyond
:func:`fetal_weight`               Hadlock, Harrist & Martinez-Poyer 1991 (sonographic standard)
:func:`uterine_component_masses`   Hytten & Leitch 1971 components of weight gain (classic table)
:func:`abdominal_load`             sum of the above × g
:func:`gestational_weight_gain`    Hytten & Leitch 1971 (classic table)
:func:`navel_girth_increase`       midwifery rule ≈ 0.8 cm/week from week 16 (low trust)
:func:`abdominal_protrusion`       volume balance of uterus + contents (derived; low trust)
:func:`chest_girth_increase`       Williams Obstetrics: +6 cm at term (textbook)
:func:`abdominal_tissue_thickness` Hwang 2021, ultrasound skin + fat, 142 women (moderate)
:func:`nonpregnant_girths`         garment sizing / Lean et al. 1995 scaling (low trust)
=================================  ================================================================

Heights are fractions of stature (:data:`LEVELS`) after the segment proportions of Drillis &
Contini (1966) as tabulated by Winter, *Biomechanics and Motor Control of Human Movement* (4th
ed., 2009, Fig. 4.1), with the navel, iliac-crest and crotch heights set to typical adult-female
proportions (≈ 0.600, 0.585 and 0.465 H; cf. the ANSUR II survey, Gordon et al. 2014) —
**low trust**: approximate proportions, not re-derived from the survey data.
"""

from __future__ import annotations

import functools
import math
from types import MappingProxyType
from typing import Any

import numpy as np

from .._validation import check_positive, check_real
from .levels import LEVELS, BodyLevels

__all__ = [
    "GRAVITY",
    "LEVELS",
    "REFERENCE_HEIGHT",
    "REFERENCE_MASS",
    "BodyLevels",
    "abdominal_load",
    "abdominal_protrusion",
    "abdominal_tissue_thickness",
    "body_mass_index",
    "chest_girth_increase",
    "fetal_weight",
    "fundal_height",
    "gestational_weight_gain",
    "girth_scale",
    "maternal_fat_gain",
    "navel_girth_increase",
    "nonpregnant_girths",
    "pre_pregnancy_mass",
    "uterine_component_masses",
]

GRAVITY = 9.80665
"""Standard gravity [m/s²]."""

REFERENCE_HEIGHT = 1.63
"""Stature of the reference woman of :func:`nonpregnant_girths` [m]."""

REFERENCE_MASS = 58.0
"""Non-pregnant mass of the reference woman of :func:`nonpregnant_girths` [kg] (BMI 21.8)."""

_WEEK_LOW = 12.0
_WEEK_HIGH = 42.0


def _week(week: float) -> float:
    return check_real(week, "gestational_week", low=_WEEK_LOW, high=_WEEK_HIGH)




# --------------------------------------------------------------------------- size


def body_mass_index(height: float, mass: float) -> float:
    """Body-mass index ``m / H²`` [kg/m²] for ``height`` [m] and ``mass`` [kg]."""
    h = check_positive(height, "height")
    m = check_positive(mass, "mass")
    return m / (h * h)


def pre_pregnancy_mass(mass: float, gestational_week: float) -> float:
    """Estimated non-pregnant mass [kg]: the current ``mass`` minus :func:`gestational_weight_gain`."""
    m = check_positive(mass, "mass")
    return m - gestational_weight_gain(gestational_week)


def girth_scale(height: float, mass: float) -> float:
    """Factor multiplying every girth of the reference woman for a body of ``height``, ``mass``.

    Geometric scaling: when all lengths along the body scale with stature and the density is
    fixed, the cross-section area scales with ``m / H`` and the girths with ``sqrt(m / H)``
    relative to the reference (:data:`REFERENCE_HEIGHT`, :data:`REFERENCE_MASS`). Check against
    Lean, Han & Morrison (BMJ 1995;311:158–161), whose action levels put a women's waist of
    80 cm at BMI 25 and 88 cm at BMI 30: the rule gives 88/80 ≈ sqrt(30/25) = 1.095 (1.100
    observed).
    """
    h = check_positive(height, "height")
    m = check_positive(mass, "mass")
    return math.sqrt((m / h) / (REFERENCE_MASS / REFERENCE_HEIGHT))


_REFERENCE_GIRTHS = MappingProxyType(
    {
        "bottom": 0.88,  # both upper thighs together (each ≈ 54 cm)
        "crotch": 0.93,
        "symphysis": 0.95,
        "hip": 0.96,
        "iliac_crest": 0.81,
        "navel": 0.76,
        "waist": 0.71,
        "underbust": 0.74,
        "top": 0.76,
    }
)


def nonpregnant_girths(height: float, mass: float) -> dict[str, float]:
    """Horizontal girths [m] of a non-pregnant woman at the levels of :data:`LEVELS`.

    The reference values (1.63 m, 58 kg: under-bust 74 cm, natural waist 71 cm, navel 76 cm,
    iliac crest 81 cm, hip 96 cm, both thighs 88 cm) follow women's garment sizing
    conventions around EU size 38 (EN 13402-3) — **low trust**: sizing tables describe
    populations, not this model's levels exactly. They are scaled by :func:`girth_scale`.

    Parameters
    ----------
    height
        Stature [m].
    mass
        Non-pregnant mass [kg] (use :func:`pre_pregnancy_mass` for a pregnant woman).
    """
    k = girth_scale(height, mass)
    return {name: k * g for name, g in _REFERENCE_GIRTHS.items()}


# --------------------------------------------------------------------------- fundus


def fundal_height(gestational_week: float) -> float:
    """Symphysis–fundal height [m], measured with a tape over the abdominal curve.

    McDonald's rule: the height in centimetres equals the gestational week between 16 and 36
    weeks (McDonald 1906; the basis of routine SFH screening, e.g. NICE antenatal care
    guideline NG201). Beyond 36 weeks the presenting part descends into the pelvis and the
    growth slows; the rule is continued with a C¹ easing to 0.5 cm/week at 40 weeks
    (39 cm at 40 weeks) — **low trust**: a compromise between the ≈ 1 cm/week median slope of
    the INTERGROWTH-21st SFH standard (Papageorghiou et al., BMJ 2016;355:i5662) and the
    plateau clinicians describe after engagement.
    """
    w = _week(gestational_week)
    if w <= 36.0:
        cm = w
    else:
        d = w - 36.0
        cm = 36.0 + d - d * d / 16.0
    return cm / 100.0


# --------------------------------------------------------------------------- masses


def fetal_weight(gestational_week: float) -> float:
    """Median estimated fetal weight [kg].

    Hadlock, Harrist & Martinez-Poyer, "In utero analysis of fetal growth: a sonographic
    weight standard", Radiology 1991;181:129–133: ``ln(EFW / g) = 0.578 + 0.332 w −
    0.00354 w²`` (1.56 kg at 30 weeks, 3.62 kg at 40 weeks).
    """
    w = _week(gestational_week)
    return math.exp(0.578 + 0.332 * w - 0.00354 * w * w) / 1000.0


# Hytten & Leitch, The Physiology of Human Pregnancy (2nd ed., 1971), components of weight
# gain [g] at 0 (non-pregnant), 10, 20, 30 and 40 weeks; as reproduced in IOM (2009) "Weight
# Gain During Pregnancy: Reexamining the Guidelines", ch. 4.
_HYTTEN_WEEKS = np.array([0.0, 10.0, 20.0, 30.0, 40.0])
_HYTTEN = MappingProxyType(
    {
        "fetus": np.array([0.0, 5.0, 300.0, 1500.0, 3400.0]),
        "placenta": np.array([0.0, 20.0, 170.0, 430.0, 650.0]),
        "amniotic_fluid": np.array([0.0, 30.0, 350.0, 750.0, 800.0]),
        "uterus": np.array([70.0, 140.0, 320.0, 600.0, 970.0]),
        "total_gain": np.array([0.0, 650.0, 4000.0, 8500.0, 12500.0]),
        "maternal_fat": np.array([0.0, 310.0, 2050.0, 3480.0, 3345.0]),
    }
)


@functools.cache
def _hytten_spline(name: str) -> Any:
    from scipy.interpolate import PchipInterpolator

    return PchipInterpolator(_HYTTEN_WEEKS, _HYTTEN[name], extrapolate=False)


def _hytten(name: str, week: float) -> float:
    """Monotone (PCHIP) interpolation of a Hytten & Leitch column [kg]; linear beyond 40 weeks."""
    table = _HYTTEN[name]
    spline = _hytten_spline(name)
    if week <= 40.0:
        return float(spline(week)) / 1000.0
    slope = float(spline.derivative()(40.0))
    return (float(table[-1]) + slope * (week - 40.0)) / 1000.0


def uterine_component_masses(gestational_week: float) -> dict[str, float]:
    """Masses [kg] of the fetus, placenta, amniotic fluid and uterine wall.

    The fetus follows :func:`fetal_weight` (Hadlock 1991); the placenta, amniotic fluid and
    uterus follow Hytten & Leitch (1971) — at 40 weeks 0.65, 0.80 and 0.97 kg — interpolated
    monotonically (PCHIP) between their 10-week columns; the non-pregnant uterus weighs
    70 g (Williams Obstetrics, 25th ed., ch. 4).
    """
    w = _week(gestational_week)
    return {
        "fetus": fetal_weight(w),
        "placenta": _hytten("placenta", w),
        "amniotic_fluid": _hytten("amniotic_fluid", w),
        "uterus": _hytten("uterus", w),
    }


def abdominal_load(gestational_week: float) -> float:
    """Weight ``W_b`` [N] of the uterus and its contents, the load a support belt works against.

    ``W_b = g · (fetus + placenta + amniotic fluid + uterus)`` from
    :func:`uterine_component_masses`. At 39 weeks (the median gestation at birth) this is
    5.79 kg ≈ 56.8 N, matching the 5.8 kg (57 N) of Hytten & Leitch's term table; at 40 weeks
    the Hadlock fetus (3.62 kg against Hytten's 3.40 kg) gives 6.04 kg ≈ 59.2 N.
    """
    return GRAVITY * sum(uterine_component_masses(gestational_week).values())


def gestational_weight_gain(gestational_week: float) -> float:
    """Mean total gestational weight gain [kg] (Hytten & Leitch 1971: 4.0 kg at 20, 8.5 kg at 30,
    12.5 kg at 40 weeks; PCHIP between)."""
    return _hytten("total_gain", _week(gestational_week))


def maternal_fat_gain(gestational_week: float) -> float:
    """Mean maternal fat stored [kg] (Hytten & Leitch 1971: 2.05 kg at 20, 3.48 kg at 30, 3.35 kg
    at 40 weeks; PCHIP between)."""
    return _hytten("maternal_fat", _week(gestational_week))


# --------------------------------------------------------------------------- shape


def navel_girth_increase(gestational_week: float) -> float:
    """Increase of the abdominal girth at the navel over the non-pregnant girth [m].

    Midwifery rule of thumb: the girth measured at the navel grows by ≈ 0.8 cm per week from
    the 16th week and more slowly after 34 weeks (standard Chinese obstetric nursing texts;
    reproduced e.g. by helpleft.com, "What is abdominal girth?") — **low trust**: no
    peer-reviewed girth standard by week was found. Here: 0 at 16 weeks, +0.8 cm/week to 34
    weeks (14.4 cm), then easing C¹ to 0.5 cm/week at 40 weeks (18.3 cm). With a 75 cm
    non-pregnant navel girth this gives 88 cm at 30 and 93 cm at 40 weeks, inside the
    96–100 cm term values the same texts quote for larger women.
    """
    w = _week(gestational_week)
    if w <= 16.0:
        return 0.0
    if w <= 34.0:
        cm = 0.8 * (w - 16.0)
    else:
        d = w - 34.0
        cm = 14.4 + 0.8 * d - 0.025 * d * d
    return cm / 100.0


#: Volume of uterine growth absorbed inside the non-pregnant abdominal contour [m³].
UTERINE_SLACK_VOLUME = 0.8e-3

#: Vertical rise of the fundus as a fraction of the symphysis–fundal (tape) height.
FUNDAL_RISE_FRACTION = 0.9

#: Half-breadth of an elliptic section of aspect 0.72 as a fraction of its girth.
_HALF_BREADTH_PER_GIRTH = 0.184


def abdominal_protrusion(gestational_week: float, nonpregnant_navel_girth: float = 0.75) -> float:
    """Forward displacement [m] of the anterior abdominal midline at the peak of the bulge.

    A volume balance (derived here; **low trust**, no direct measurement by week was found):
    the bulge is a half-ellipsoid of vertical semi-axis ``c = ½ · 0.9 · SFH`` (the fundus
    rises ≈ 90 % of the tape height, :func:`fundal_height`), spanning the breadth of the
    abdomen (lateral semi-axis ``a = 0.184 G₀``, the half-breadth of an elliptic section of
    aspect 0.72 and girth ``G₀`` [m]; the default 0.75 m is the reference abdomen, which the
    torso uses: like the fundal height and the girth gain, the protrusion then depends on
    the week only, the uterus being about the same size in women of different build) and of
    depth ``P``, whose
    volume ``(2/3) π a c P`` equals the volume of uterus + contents above the non-pregnant
    uterus (:func:`uterine_component_masses` at 1000 kg/m³) minus 0.8 L absorbed within the
    non-pregnant contour — the value that makes the bump appear at ≈ 17 weeks, when the
    uterus rises out of the pelvis. For ``G₀ = 75 cm``: 1.2 cm at 20, 6.3 cm at 30, 10.2 cm
    at 40 weeks (sagittal depth at the navel ≈ 20 → 30 cm), and a girth gain ≈ 1.6 P, in
    line with :func:`navel_girth_increase`.
    """
    w = _week(gestational_week)
    g0 = check_positive(nonpregnant_navel_girth, "nonpregnant_navel_girth")
    masses = uterine_component_masses(w)
    volume = (sum(masses.values()) - float(_HYTTEN["uterus"][0]) / 1000.0) / 1000.0
    volume = max(volume - UTERINE_SLACK_VOLUME, 0.0)
    c = 0.5 * FUNDAL_RISE_FRACTION * fundal_height(w)
    a = _HALF_BREADTH_PER_GIRTH * g0
    return volume / (2.0 / 3.0 * math.pi * a * c)


def chest_girth_increase(gestational_week: float) -> float:
    """Increase of the lower-chest (under-bust) girth [m].

    Williams Obstetrics (25th ed., ch. 4, after Weinberger et al. 1980): the subcostal angle
    widens and the chest circumference increases by about 6 cm by term. Taken linear from
    12 to 38 weeks (the timing is **low trust**).
    """
    w = _week(gestational_week)
    return 0.06 * min(max((w - 12.0) / 26.0, 0.0), 1.0)


_HWANG_WEEKS = np.array([25.9, 29.9, 33.9, 38.0])
_HWANG_MM = np.array([12.5, 11.7, 10.9, 10.6])
_HWANG_BMI = 21.0


def abdominal_tissue_thickness(gestational_week: float, pre_pregnancy_bmi: float = _HWANG_BMI) -> float:
    """Skin + subcutaneous fat thickness of the anterior abdominal wall [m].

    Hwang, "Abdominal skin subcutaneous fat thickness over the gestational period in Korean
    pregnant women", Korean J Women Health Nurs 2021;27(4): ultrasound at 12 abdominal sites
    in 142 women, mean 11.4 ± 4.7 mm, thinning as the wall stretches (12.5, 11.7, 10.9 and
    10.6 mm in the 24–28, 28–32, 32–36 and 36–40 week bands); lateral sites thinner, often
    < 6 mm. Interpolated linearly between the band centres (held constant outside), and
    scaled in proportion to the pre-pregnancy BMI relative to the cohort's ≈ 21 kg/m²
    (**low trust**: the proportional BMI scaling is an assumption).
    """
    w = _week(gestational_week)
    bmi = check_positive(pre_pregnancy_bmi, "pre_pregnancy_bmi")
    mm = float(np.interp(w, _HWANG_WEEKS, _HWANG_MM))
    return mm / 1000.0 * bmi / _HWANG_BMI
