"""A library of representative elastic knits for maternity support belts: ``FABRICS``.

**Representative values, not measurements.** Each entry is a plausible member of its fabric
class, assembled from the ranges reported in the literature below; the tensile forces were
then set so that the belt lands in the working range of support garments. Use them to explore
designs; replace them with your own strip tests (:meth:`TensileCurve.from_csv`) before trusting
a pressure to better than a factor of ~1.5.

Curves. Force per width along the wale and the course, loading and unloading branches of a
conditioned (cycled) specimen, re-gauged to the conditioned length (see
:mod:`~supportfem.materials.tensile_record`), tabulated every 5 % strain from the J-shaped form
``N_load(ε) = E ε (1 + a ε + b ε²)``; the unloading branch is ``N_load (1 − H (1 − ε/ε_max))``
(hysteresis ``H``: unloading ~25–35 % below loading at low strain, meeting it at the
reversal, as in ISO 20932-1 cyclic tests of elastane knits). The belt's law uses the
unloading branches (a donned garment reaches its strain by retracting).

Sanity anchor (Laplace, ``p = T / R``): ~10.6 N per 5 cm width, i.e. ``T = 212 N/m``, gives
10 mmHg (1.33 kPa) on a 100 cm girth (``R = 0.159 m``). Every fabric here gives 1–5 kPa along
the wale at 15–30 % pre-stretch on a 100 cm girth, loading and unloading
(``tests/test_library.py`` checks it).

=========================  =====  ======  =====  =====  =====  ==========  =========
name                       E_w    E_c/E_w  ν_wc   G      μ      g/m²        mm
=========================  =====  ======  =====  =====  =====  ==========  =========
power_net                  1700   0.70    0.45   120    0.35   190         0.55
warp_knit_tricot           1450   0.60    0.50   90     0.30   210         0.45
single_jersey_elastane     1350   0.45    0.55   70     0.45   200         0.65
cotton_elastane_rib        1420   0.30    0.35   60     0.50   270         1.10
spacer_fabric              1950   0.85    0.30   250    0.40   360         3.00
=========================  =====  ======  =====  =====  =====  ==========  =========

(``E_w`` initial wale modulus of the loading branch [N/m] — the unloading branch starts at
``(1 − H) E_w``; ``E_c/E_w`` the course-to-wale ratio; ``ν_wc`` the log-strain Poisson ratio of
the wale test, ``ν_cw`` following from reciprocity; ``G`` shear modulus [N/m]; ``μ`` friction
against dry skin; areal density and thickness.)

Sources of the ranges: construction, areal density, thickness and elastane content of
compression/support knits — Xiong & Tao, "Compression garments for medical therapy and
sports", Polymers 10 (2018) 663; Laplace-law design of knitted compression products —
Maklewska, Nawrocki, Ledwoń & Kowalski, Fibres Text. East. Eur. 14(5) (2006) 111–113, and
Kowalski et al., Autex Res. J. (2020, doi:10.2478/aut-2020-0048); cyclic strip testing,
pretension and permanent deformation — ISO 20932-1:2018 (formerly EN 14704-1); weft knits
being more extensible across (course) than along the wale — e.g. Materials 15 (2022) 6512;
spacer fabrics — Bruer, Powell & Smith, JTATM 4(4) (2005); friction of textiles on skin
0.25–0.9 depending on region and moisture — Temel, Johnson & Lloyd, Tribol. Lett. 70 (2022),
and Vilhena & Ramalho, Lubricants 4 (2016) 6.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from .._validation import check_choice, check_real, fail
from ..errors import InvalidInputError, UnknownNameError
from ._curve_points import Branch
from .curves import TensileCurve
from .fabric import Fabric

__all__ = ["FABRICS", "FABRIC_NAMES", "library_fabric"]

_NOTE = "Representative values from the literature (not a measurement); see supportfem.materials.library."


@dataclass(frozen=True)
class _Spec:
    label: str
    e_wale: float
    a: float
    b: float
    ratio: float  # E_course / E_wale
    a_c: float
    b_c: float
    hysteresis: float
    nu_wc: float
    shear: float
    friction: float
    density: float
    thickness: float
    max_strain: float
    source: str


_SPECS: dict[str, _Spec] = {
    "power_net": _Spec(
        "Power net (warp-knit nylon/elastane ~80/20)", 1700.0, 0.6, 0.8, 0.70, 0.6, 1.2, 0.30, 0.45, 120.0,
        0.35, 0.190, 0.55e-3, 0.8,
        "Warp-knit power net as used in shapewear and support panels; ranges from Xiong & Tao 2018 and "
        "Maklewska et al. 2006; friction from Temel et al. 2022. " + _NOTE,
    ),
    "warp_knit_tricot": _Spec(
        "Warp-knit nylon/elastane tricot", 1450.0, 0.5, 1.2, 0.60, 0.5, 1.8, 0.32, 0.50, 90.0,
        0.30, 0.210, 0.45e-3, 0.8,
        "Smooth-faced tricot of medical compression garments; ranges from Xiong & Tao 2018 and Kowalski et al. "
        "2020; friction from Vilhena & Ramalho 2016. " + _NOTE,
    ),
    "single_jersey_elastane": _Spec(
        "Circular-knit single jersey with elastane (cotton or nylon ~92/8)", 1350.0, 0.3, 1.5, 0.45, 0.3, 2.2,
        0.32, 0.55, 70.0, 0.45, 0.200, 0.65e-3, 0.8,
        "Plated single jersey of belly bands; weft knit, more extensible across the course (Materials 15, 2022, "
        "6512); ranges from Xiong & Tao 2018; friction from Temel et al. 2022. " + _NOTE,
    ),
    "cotton_elastane_rib": _Spec(
        "Cotton/elastane 1x1 rib", 1420.0, 0.2, 1.0, 0.30, 0.2, 1.5, 0.33, 0.35, 60.0,
        0.50, 0.270, 1.10e-3, 0.8,
        "1x1 rib for waistbands and cuffs: very extensible across the course; ranges from Xiong & Tao 2018; "
        "friction from Temel et al. 2022. " + _NOTE,
    ),
    "spacer_fabric": _Spec(
        "Warp-knit spacer fabric (polyester/elastane, 3 mm)", 1950.0, 0.3, 1.0, 0.85, 0.3, 1.5, 0.25, 0.30, 250.0,
        0.40, 0.360, 3.0e-3, 0.6,
        "Breathable 3D spacer of orthopaedic supports (Bruer, Powell & Smith 2005); stiffer and less "
        "extensible; friction from Temel et al. 2022. " + _NOTE,
    ),
}

FABRIC_NAMES: tuple[str, ...] = tuple(_SPECS)


def _curves(spec: _Spec, name: str) -> dict[str, TensileCurve]:
    n = round(spec.max_strain / 0.05) + 1
    eps = np.linspace(0.0, spec.max_strain, n)
    out: dict[str, TensileCurve] = {}
    for axis, e0, a, b in (("wale", spec.e_wale, spec.a, spec.b),
                           ("course", spec.e_wale * spec.ratio, spec.a_c, spec.b_c)):
        load = e0 * eps * (1.0 + a * eps + b * eps * eps)
        unload = load * (1.0 - spec.hysteresis * (1.0 - eps / spec.max_strain))
        out[f"{axis}_loading"] = TensileCurve(eps, load, branch="loading", name=f"{name} {axis} loading")
        out[f"{axis}_unloading"] = TensileCurve(eps, unload, branch="unloading", name=f"{name} {axis} unloading")
    return out


def library_fabric(
    name: str,
    *,
    branch: Branch = "unloading",
    relaxation: float = 0.0,
    orientation: float = 0.0,
) -> Fabric:
    """A library fabric built on the chosen branch, optionally relaxed for long wear.

    Parameters
    ----------
    name
        One of :data:`FABRIC_NAMES`.
    branch
        ``"unloading"`` (default, worn pressure) or ``"loading"``.
    relaxation
        Force loss for long wear in [0, 1) (10–25 % reported over hours of wear).
    orientation
        Angle [rad] of the wale from the band's length direction (0: wale around the body).
    """
    if isinstance(name, str) and name not in FABRIC_NAMES and (close := close_fabric_names(name)):
        raise InvalidInputError(f"{fail('name', 'one of ' + ', '.join(map(repr, FABRIC_NAMES)), name)} "
                                f"Did you mean {' or '.join(map(repr, close))}?")
    key = check_choice(name, "name", FABRIC_NAMES)
    br = check_choice(branch, "branch", ("loading", "unloading"))
    r = check_real(relaxation, "relaxation", low=0.0, high=1.0, high_inclusive=False)
    spec = _SPECS[key]
    curves = _curves(spec, key)
    wale, course = curves[f"wale_{br}"], curves[f"course_{br}"]
    if r > 0.0:
        wale, course = wale.with_relaxation(r), course.with_relaxation(r)
    fab = Fabric.orthotropic(
        wale, course, shear=spec.shear, poisson=spec.nu_wc, areal_density=spec.density,
        thickness=spec.thickness, orientation=orientation, skin_friction=spec.friction,
        name=key, source=f"{spec.label}. {spec.source}",
    )
    fab.curves.update(curves)
    return fab


def _normalised(name: str) -> str:
    return "_".join(name.strip().lower().replace("-", " ").replace("_", " ").split())


def close_fabric_names(name: str) -> list[str]:
    """Library names close to ``name`` (best first): its spelling with ``_`` for spaces and
    hyphens in lower case if that is a name, then :func:`difflib.get_close_matches`."""
    norm = _normalised(name)
    out = [norm] if norm in FABRIC_NAMES else []
    for cand in difflib.get_close_matches(norm, FABRIC_NAMES, n=3, cutoff=0.5):
        if cand not in out:
            out.append(cand)
    return out


def unknown_fabric(name: object) -> UnknownNameError:
    """The error for a fabric name that is not in the library (a :class:`KeyError`)."""
    close = close_fabric_names(name) if isinstance(name, str) else []
    hint = f" Did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
    return UnknownNameError(
        f"No library fabric named {name!r}.{hint} The library has: {', '.join(FABRIC_NAMES)}.",
        name=str(name), close=close,
    )


class _Fabrics(dict[str, Fabric]):
    """The dict behind :data:`FABRICS`: a missing name raises :class:`UnknownNameError`."""

    def __missing__(self, key: str) -> Fabric:
        raise unknown_fabric(key)


def _build() -> Mapping[str, Fabric]:
    return MappingProxyType(_Fabrics({k: library_fabric(k) for k in FABRIC_NAMES}))


FABRICS: Mapping[str, Fabric] = _build()
"""Read-only mapping name → :class:`Fabric` (unloading branches, wale around the body).

An unknown name raises :class:`~supportfem.errors.UnknownNameError` (a ``KeyError``) listing
the close names: ``FABRICS["Power Net"]`` suggests ``'power_net'``."""

