"""The anatomical levels of the torso, as fractions of stature.

:data:`LEVELS` are the heights the parametric torso (:mod:`supportfem.bodies.torso`) and its
skeleton are built on; :mod:`supportfem.bodies.growth` re-exports them with the growth rules.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["LEVELS", "BodyLevels"]


@dataclass(frozen=True)
class BodyLevels:
    """Heights of the anatomical levels of the torso as fractions of stature ``H``.

    Attributes (all dimensionless, multiply by ``H`` [m])
    ----------------------------------------------------
    bottom
        Lower cut of the model through the upper thighs (≈ 5 cm below the crotch).
    crotch
        Crotch height (ANSUR II women ≈ 0.46–0.47 H).
    hip_crease
        Inguinal crease at the front of the thigh, the line about which the thighs flex.
    symphysis
        Upper border of the pubic symphysis (≈ femoral-head level, ≈ 0.50 H).
    hip
        Greatest hip / buttock girth, trochanteric level (Drillis & Contini: hip 0.530 H;
        the trochanters sit a little lower in women).
    lumbosacral
        L5/S1 joint, ≈ 4 cm below the iliac crests (Tuffier's line passes L4/L5).
    iliac_crest
        Iliac crest, iliocristale height (ANSUR II women ≈ 0.59 H).
    navel
        Omphalion (navel) height, ≈ 0.60 H; it is taken to stay at this height in pregnancy
        (the bulge carries it forward) — consistent with the clinical rule that the fundus
        reaches the navel at 20 weeks.
    waist
        Natural waist, the narrowest girth above the navel.
    thoracolumbar
        T12/L1 joint (≈ transpyloric plane, half-way between navel and xiphoid).
    underbust
        Inframammary fold (chest height 0.720 H at the nipples, Drillis & Contini).
    top
        Upper cut of the model, just below the bust.
    """

    bottom: float = 0.445
    crotch: float = 0.465
    hip_crease: float = 0.480
    symphysis: float = 0.500
    hip: float = 0.515
    lumbosacral: float = 0.560
    iliac_crest: float = 0.585
    navel: float = 0.600
    waist: float = 0.625
    thoracolumbar: float = 0.655
    underbust: float = 0.700
    top: float = 0.720


LEVELS = BodyLevels()
"""Default anatomical levels (fractions of stature)."""
