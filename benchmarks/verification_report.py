"""Measure the exact-answer benchmarks of the verification suite and write the documentation page.

    python benchmarks/verification_report.py            # prints, and writes docs/verification_results.md
    python benchmarks/verification_report.py --print    # prints only

Every row is solved here, now, with the same set-up as the test in ``tests/verification`` that
asserts its tolerance; the page ``docs/verification.md`` includes the generated table (nothing is
copied by hand). The tolerance column is the bound the test asserts.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "verification"))

from _fixtures import CURVE, FABRIC, laplace_tension  # noqa: E402

import supportfem as sf  # noqa: E402

OUT = ROOT / "docs" / "verification_results.md"
R = 0.15


@dataclass(frozen=True)
class Row:
    """One benchmark: what is compared with which exact answer, the bound and the measured value."""

    benchmark: str
    exact: str
    measure: str
    tolerance: str
    measured: float
    passed: bool
    test: str
    seconds: float


def _circle(h: float) -> float:
    band = sf.Band(length=2 * np.pi * R / 1.2, width=0.10)
    res = sf.solve_wearing(band, FABRIC, sf.Cylinder(radius=R), friction=0.0, element_size=h, height=0.0)
    return float(np.max(np.abs(res.pressure / (laplace_tension(FABRIC, 1.2) / R) - 1.0)))


def laplace_circle() -> list[tuple[str, str, str, str, float, bool, str]]:
    hs = [0.016, 0.008, 0.004]
    errs = [_circle(h) for h in hs]
    rate = float(np.polyfit(np.log(hs), np.log(errs), 1)[0])
    rows = [(f"Laplace, band on a circle, h = {h * 1e3:.0f} mm", "p = T/R", "max over nodes |p/(T/R) − 1|",
             "< 2e-3" if h == 0.004 else "(enters the rate)", e, e < 2e-3 if h == 0.004 else True,
             "test_laplace.py::test_laplace_circle_within_0p2_percent_at_every_node" if h == 0.004
             else "test_laplace.py::test_laplace_circle_converges_at_second_order")
            for h, e in zip(hs, errs, strict=True)]
    rows.append(("Laplace, band on a circle: order of convergence", "O(h²) (chords shorter than arcs by Δθ²/24)",
                 "fitted exponent of the error over h = 16, 8, 4 mm", "1.7 < rate < 2.3", rate, 1.7 < rate < 2.3,
                 "test_laplace.py::test_laplace_circle_converges_at_second_order"))
    return rows


def laplace_ellipse() -> list[tuple[str, str, str, str, float, bool, str]]:
    a, b = 0.17, 0.13
    body = sf.EllipticCylinder(a=a, b=b)
    res = sf.solve_wearing(sf.Band(length=sf.bodies.ellipse_perimeter(a, b) / 1.2, width=0.10), FABRIC, body,
                           friction=0.0, element_size=0.004)
    ratio = res.pressure / (body.curvature(res.body_points) * laplace_tension(FABRIC, 1.2))
    err = float(np.max(np.abs(ratio - 1.0)))
    cubed = float(abs(res.pressure.max() / res.pressure.min() / (a / b) ** 3 - 1.0))
    test = "test_laplace.py::test_laplace_ellipse_pressure_follows_curvature"
    return [("Laplace, band on an ellipse (a = 17, b = 13 cm), h = 4 mm", "p = T κ", "max |p/(T κ) − 1|",
             "< 5e-3", err, err < 5e-3, test),
            ("Laplace, ellipse: pressure ratio", "p_max/p_min = (a/b)³", "|ratio/(a/b)³ − 1|", "< 5e-3", cubed,
             cubed < 5e-3, test)]


def orthotropic_laplace() -> list[tuple[str, str, str, str, float, bool, str]]:
    fabric = sf.FABRICS["power_net"]
    res = sf.solve_wearing(sf.Band(length=2 * np.pi * R / 1.2, width=0.06), fabric, sf.Cylinder(radius=R),
                           friction=0.0, element_size=0.005)
    exact = float(fabric.law.uniaxial_tension(1.2, axis="wale")) / R  # type: ignore[attr-defined]
    err = float(np.max(np.abs(res.pressure / exact - 1.0)))
    return [("Laplace, orthotropic power net (wale around), h = 5 mm", "p = T_wale/R", "max |p/(T_wale/R) − 1|",
             "< 2e-3", err, err < 2e-3, "test_fabric_fe.py::test_orthotropic_laplace_wale_around_the_body")]


def graded_band() -> list[tuple[str, str, str, str, float, bool, str]]:
    fabric = sf.FABRICS["power_net"]
    length = 2 * np.pi * R / 1.2
    field = sf.ElasticField.zones([length / 2], [2.0, 1.0], length=length, periodic=False)
    res = sf.solve_wearing(sf.Band(length=length, width=0.06), fabric, sf.Cylinder(radius=R), friction=0.0,
                           element_size=0.005, elastic_field=field)
    stiff = res.pattern_coords[res.triangles, 0].mean(axis=1) < length / 2
    nominal = res.element_tension[:, 0] * res.element_stretch[:, 1]
    err = float(abs(np.median(nominal[stiff]) / np.median(nominal[~stiff]) - 1.0))
    return [("Graded band, level 2 on one half and 1 on the other", "force per reference width N = T λ₂ continuous",
             "|N_stiff / N_soft − 1| (medians)", "< 5e-3", err, err < 5e-3,
             "test_fabric_fe.py::test_level_two_half_stretches_less_and_force_is_continuous")]


def triangulated_cylinder() -> list[tuple[str, str, str, str, float, bool, str]]:
    n_around = int(np.ceil(2 * np.pi * R / 0.0025))
    body = sf.TriangulatedBody.cylinder(R, 0.3, n_around, 60, bottom=-0.15)
    res = sf.solve_wearing(sf.Band(length=2 * np.pi * R / 1.2, width=0.08), FABRIC, body, friction=0.0,
                           element_size=0.01)
    err = float(np.max(np.abs(res.pressure / (laplace_tension(FABRIC, 1.2) / R) - 1.0)))
    return [("Laplace on a triangulated cylinder (2.5 mm facets, 1 cm belt)", "p = T/R", "max |p/(T/R) − 1|",
             "< 1e-2", err, err < 1e-2, "test_body_fe.py::test_laplace_on_triangulated_cylinder_within_1_percent")]


def soft_tissue() -> list[tuple[str, str, str, str, float, bool, str]]:
    from scipy.optimize import brentq

    tissue = sf.SoftTissueContact()
    band = sf.Band(length=2 * np.pi * R / 1.2, width=0.08)
    res = sf.solve_wearing(band, FABRIC, sf.Cylinder(radius=R), friction=0.0, element_size=0.01, contact=tissue)

    def mismatch(delta: float) -> float:
        lam = 2 * np.pi * (R - delta) / band.length
        lam2 = float(FABRIC.law.natural_width_stretch(lam))  # type: ignore[attr-defined]
        p_current = laplace_tension(FABRIC, lam) / (R - delta)
        return float(tissue.indentation(p_current * lam * lam2)) - delta

    exact = brentq(mismatch, 0.0, 0.01, xtol=1e-12)
    err = float(np.max(np.abs(res.indentation / exact - 1.0)))
    return [(f"Soft tissue: indentation of a band on a cylinder (δ = {exact * 1e3:.2f} mm)",
             "δ from the tissue law at p = T/(R − δ)", "max |δ/δ_exact − 1|", "< 1e-2", err, err < 1e-2,
             "test_body_fe.py::test_soft_tissue_indentation_matches_the_law")]


def strip_round_trip() -> list[tuple[str, str, str, str, float, bool, str]]:
    width = 0.04
    pm = sf.Band(length=0.12, width=width, closed=False).mesh(0.01)
    far = np.c_[pm.points[:, 0] + 1.0, np.zeros(pm.n_nodes), pm.points[:, 1]]
    worst = 0.0
    for eps, force in zip(CURVE.strain[1:], CURVE.force_per_width[1:], strict=True):
        res = sf.solve_wearing(pm, FABRIC, sf.Cylinder(radius=0.01), friction=0.0, start=far, rtol=1e-12,
                               load_steps=2,
                               ends=(sf.EndLoad(force * width, (-1, 0, 0)), sf.EndLoad(force * width, (1, 0, 0))))
        worst = max(worst, float(np.max(np.abs((res.element_stretch[:, 0] - 1) / eps - 1))))
    return [("Uniaxial round trip: a free FE strip pulled by N(εᵢ) w", "stretch εᵢ of the tensile curve",
             "max over the curve's points |ε/εᵢ − 1|", "< 1e-6", worst, worst < 1e-6,
             "test_objectivity_patch.py::test_uniaxial_round_trip_reproduces_the_curve")]


BENCHMARKS: tuple[Callable[[], list[tuple[str, str, str, str, float, bool, str]]], ...] = (
    laplace_circle, laplace_ellipse, orthotropic_laplace, graded_band, triangulated_cylinder, soft_tissue,
    strip_round_trip,
)


def measure() -> list[Row]:
    """Run every benchmark; returns the rows in order."""
    rows: list[Row] = []
    for bench in BENCHMARKS:
        t0 = time.perf_counter()
        found = bench()
        seconds = (time.perf_counter() - t0) / len(found)
        rows.extend(Row(*values, seconds=seconds) for values in found)  # type: ignore[misc]
    return rows


def _cell(text: str) -> str:
    """Markdown table cell text: pipes escaped, ``<`` as an entity."""
    return text.replace("|", "\\|").replace("<", "&lt;")


def markdown(rows: list[Row]) -> str:
    """The generated Markdown table and how it was made."""
    lines = [
        "<!-- generated by benchmarks/verification_report.py: do not edit by hand -->",
        "",
        "| benchmark | exact answer | measured quantity | test bound | measured | within | test |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        value = f"{row.measured:.2f}" if "rate" in row.measure or "exponent" in row.measure else f"{row.measured:.2e}"
        lines.append(f"| {_cell(row.benchmark)} | {_cell(row.exact)} | {_cell(row.measure)} | {_cell(row.tolerance)} "
                     f"| {value} "
                     f"| {'yes' if row.passed else '**no**'} | `{row.test}` |")
    total = sum(r.seconds for r in rows)
    lines += ["", f"Generated with supportfem {sf.__version__}, Python {platform.python_version()}, numpy "
              f"{np.__version__}; {len(rows)} rows measured in {total:.0f} s (on a shared machine)."]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> list[Row]:
    """Measure, print, and (unless ``--print``) write ``docs/verification_results.md``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--print", action="store_true", help="print only, do not write the page")
    parser.add_argument("--out", type=Path, default=OUT, help="the Markdown file written (default: %(default)s)")
    args = parser.parse_args(argv)
    rows = measure()
    for row in rows:
        print(f"{row.benchmark}: {row.measure} = {row.measured:.3e} (bound {row.tolerance}; "
              f"{'ok' if row.passed else 'OUT OF BOUND'}; {row.seconds:.1f} s)")
    if not args.print:
        args.out.write_text(markdown(rows), encoding="utf-8")
        print(f"wrote {args.out}")
    return rows


if __name__ == "__main__":
    main()
