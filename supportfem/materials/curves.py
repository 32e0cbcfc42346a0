"""Uniaxial tensile curves of fabrics: force per unit width against engineering strain.

A strip tensile test (EN ISO 20932-1) gives the force ``F`` [N] on a specimen of initial width
``b`` [m] at engineering strain ``ε = ΔL / L0``. supportfem keeps ``N(ε) = F / b`` [N/m], the
nominal membrane force per unit *reference* width, and interpolates it with a monotone cubic
(PCHIP, no overshoot between data points). Beyond the last data point the curve continues
linearly with its end slope and warns (:class:`~supportfem.errors.ExtrapolationWarning`), or
raises when ``extrapolation="raise"``. For ``ε < 0`` the curve is not defined (fabric buckles);
the membrane laws never ask for it.

Measured data come in through :meth:`TensileCurve.from_csv` / :meth:`TensileCurve.from_arrays`
(see :mod:`supportfem.materials.tensile_record` for cycles, branches, residual strain and
relaxation).
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import PchipInterpolator

from .._typing import FloatArray
from .._validation import check_array, check_choice, check_real, fail
from ..errors import ExtrapolationWarning, InvalidInputError
from ._curve_points import MAX_FORCE_PER_WIDTH, MAX_STRAIN, MIN_STRAIN_STEP, Branch, Extrapolation, validate_points
from ._pieces import _Pieces
from .csv_import import read_columns
from .tensile_record import BranchPoints, branch_points

__all__ = ["MAX_FORCE_PER_WIDTH", "MAX_STRAIN", "MIN_STRAIN_STEP", "TensileCurve", "curve_from_arrays",
           "curve_from_csv", "log_poisson_ratio"]


class TensileCurve:
    """A measured (or representative) uniaxial curve ``N(ε)`` [N/m].

    Parameters
    ----------
    strain
        (k,) engineering strains ``ε`` [-], strictly increasing, starting at 0, k ≥ 3.
    force_per_width
        (k,) force per unit reference width ``N`` [N/m], starting at 0, non-decreasing.
    branch
        ``"loading"`` or ``"unloading"`` (metadata: both must be non-decreasing in ``ε``).
    extrapolation
        ``"linear"`` (default, warns) or ``"raise"`` beyond the last strain.
    name
        Free label.
    residual_strain
        Metadata: the zero-force strain [-] removed when the curve was re-gauged from a test
        record (see :mod:`~supportfem.materials.tensile_record`); 0 for a curve given directly.
    relaxation
        Metadata: the relaxation factor already applied to the forces (``N × (1 − r)``).
    cycle
        Metadata: the test cycle (1-based) the branch was taken from, if known.
    transverse_strain
        Optional (k,) engineering width strains [-] measured with the curve (negative =
        contraction); :meth:`poisson_ratio` fits the log-strain Poisson ratio to them.
    """

    def __init__(
        self,
        strain: ArrayLike,
        force_per_width: ArrayLike,
        *,
        branch: Branch = "loading",
        extrapolation: Extrapolation = "linear",
        name: str = "",
        residual_strain: float = 0.0,
        relaxation: float = 0.0,
        cycle: int | None = None,
        transverse_strain: ArrayLike | None = None,
    ) -> None:
        eps = check_array(strain, "strain", ndim=1)
        force = check_array(force_per_width, "force_per_width", ndim=1)
        validate_points(eps, force, branch)
        self.branch = cast(Branch, check_choice(branch, "branch", ("loading", "unloading")))
        self.extrapolation = cast(Extrapolation, check_choice(extrapolation, "extrapolation", ("linear", "raise")))
        self.name = str(name)
        self.residual_strain = check_real(residual_strain, "residual_strain", low=-0.9)
        self.relaxation = check_real(relaxation, "relaxation", low=0.0, high=1.0, high_inclusive=False)
        self.cycle = cycle
        self.transverse_strain: FloatArray | None = None
        if transverse_strain is not None:
            tr = check_array(transverse_strain, "transverse_strain", shape=(len(eps),))
            if np.any(tr <= -1.0):
                raise fail("transverse_strain", "strains > -1", f"{float(tr.min()):g}")
            self.transverse_strain = tr
        self.strain: FloatArray = eps
        self.force_per_width: FloatArray = force
        self._setup()

    # -- construction helpers ---------------------------------------------------------
    def _setup(self) -> None:
        """Build the interpolant (subclasses with a closed form override ``_raw``)."""
        eps, force = self.strain, self.force_per_width
        self._pchip = PchipInterpolator(eps, force, extrapolate=False)
        self._dpchip = self._pchip.derivative()
        self._ipchip = self._pchip.antiderivative()
        self._eps_end = float(eps[-1])
        self._n_end = float(force[-1])
        self._slope_end = float(self._dpchip(self._eps_end))
        self._u_end = float(self._ipchip(self._eps_end))

    @classmethod
    def from_arrays(
        cls,
        force: ArrayLike,
        *,
        specimen_width: float,
        strain: ArrayLike | None = None,
        extension: ArrayLike | None = None,
        gauge_length: float | None = None,
        force_unit: str = "N",
        extension_unit: str = "mm",
        strain_unit: str = "fraction",
        cycle_index: ArrayLike | None = None,
        cycle: int | None = None,
        branch: Branch = "unloading",
        relaxation: float = 0.0,
        extrapolation: Extrapolation = "linear",
        name: str = "",
        zero_force_tolerance: float | None = None,
        reversal_tolerance: float = 0.01,
        transverse_strain: ArrayLike | None = None,
    ) -> TensileCurve:
        """A curve from the raw record of a strip test: forces in ``force_unit``, one or more cycles.

        Strains default to fractions here (``strain_unit="fraction"``). Cycle, branch,
        residual-strain (re-gauging) and relaxation handling, and every option, are described
        in :mod:`supportfem.materials.tensile_record`.
        """
        return cls._from_points(branch_points(
            force, specimen_width=specimen_width, strain=strain, extension=extension, gauge_length=gauge_length,
            force_unit=force_unit, extension_unit=extension_unit, strain_unit=strain_unit, cycle_index=cycle_index,
            cycle=cycle, branch=branch, relaxation=relaxation, extrapolation=extrapolation, name=name,
            zero_force_tolerance=zero_force_tolerance, reversal_tolerance=reversal_tolerance,
            transverse_strain=transverse_strain,
        ))

    @classmethod
    def from_csv(
        cls,
        path: str | Path,
        *,
        force_column: str | int,
        specimen_width: float,
        strain_column: str | int | None = None,
        extension_column: str | int | None = None,
        gauge_length: float | None = None,
        cycle_column: str | int | None = None,
        transverse_strain_column: str | int | None = None,
        force_unit: str = "N",
        extension_unit: str = "mm",
        strain_unit: str = "%",
        cycle: int | None = None,
        branch: Branch = "unloading",
        relaxation: float = 0.0,
        extrapolation: Extrapolation = "linear",
        name: str | None = None,
        delimiter: str | None = None,
        decimal: str = ".",
        zero_force_tolerance: float | None = None,
        reversal_tolerance: float = 0.01,
    ) -> TensileCurve:
        """A curve from a tensile tester's CSV export (columns by header name or 0-based index).

        Strains default to percent (``strain_unit="%"``), as testers export them; give either
        ``strain_column`` or ``extension_column`` with ``gauge_length`` [m]; ``specimen_width``
        is in metres. The default is the unloading branch of the last cycle. See
        :mod:`supportfem.materials.csv_import` and :mod:`supportfem.materials.tensile_record`.
        """
        data, rows = read_columns(
            path, force_column=force_column, strain_column=strain_column, extension_column=extension_column,
            cycle_column=cycle_column, transverse_strain_column=transverse_strain_column, delimiter=delimiter,
            decimal=decimal,
        )
        return cls._from_points(branch_points(
            data["force"], specimen_width=specimen_width, strain=data.get("strain"), extension=data.get("extension"),
            gauge_length=gauge_length, force_unit=force_unit, extension_unit=extension_unit, strain_unit=strain_unit,
            cycle_index=data.get("cycle"), cycle=cycle, branch=branch, relaxation=relaxation,
            extrapolation=extrapolation, name=Path(path).stem if name is None else name,
            zero_force_tolerance=zero_force_tolerance, reversal_tolerance=reversal_tolerance,
            transverse_strain=data.get("transverse"), _rows=rows,
        ))

    @classmethod
    def _from_points(cls, points: BranchPoints) -> TensileCurve:
        return cls(
            points.strain, points.force_per_width, branch=points.branch, extrapolation=points.extrapolation,
            name=points.name, residual_strain=points.residual_strain, relaxation=points.relaxation,
            cycle=points.cycle, transverse_strain=points.transverse_strain,
        )

    # -- evaluation -----------------------------------------------------------------
    def check_range(self, eps: ArrayLike, *, stacklevel: int = 3) -> None:
        """Warn (or raise, if ``extrapolation="raise"``) when any ``eps`` lies beyond the data."""
        e = np.asarray(eps, dtype=float)
        if e.size == 0 or not np.any(e > self._eps_end * (1.0 + 1e-9) + 1e-12):
            return  # round-off at the last data point is not an extrapolation
        label = f" {self.name!r}" if self.name else ""
        if self.extrapolation == "raise":
            raise InvalidInputError(
                f"The tensile curve{label} was evaluated at strain {float(np.max(e)):g}, beyond its last data "
                f"point {self._eps_end:g} (extrapolation='raise'). Measure to larger strain or use "
                "extrapolation='linear'."
            )
        warnings.warn(
            f"tensile curve{label} extrapolated linearly beyond strain {self._eps_end:g} "
            f"(up to {float(np.max(e)):g})",
            ExtrapolationWarning,
            stacklevel=stacklevel,
        )

    def _pieces(self) -> _Pieces:
        """The piecewise-polynomial tables of ``U``, ``N`` and ``dN/dε`` (built once, cached).

        Built lazily from the interpolants, so curves unpickled from older versions get them too.
        """
        pieces: _Pieces | None = self.__dict__.get("_pp_pieces")
        if pieces is None:
            pieces = _Pieces(self._pchip.x, (self._ipchip.c, self._pchip.c, self._dpchip.c))
            self._pp_pieces = pieces
        return pieces

    def _raw(self, e: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(U, N, dN/dε)`` at ``e`` without any range check (linear beyond the data)."""
        e = np.asarray(e, dtype=float)
        inside = np.minimum(np.maximum(e, 0.0), self._eps_end)
        res = self._pieces().evaluate(inside.reshape(-1) if inside.ndim != 1 else inside)
        u, n, dn = res if e.ndim == 1 else (v.reshape(e.shape) for v in res)
        if e.size == 0:
            return u, n, dn
        if np.fmax.reduce(e, axis=None) > self._eps_end:
            d = e - self._eps_end
            beyond = d > 0.0
            u = np.where(beyond, self._u_end + self._n_end * d + 0.5 * self._slope_end * d * d, u)
            n = np.where(beyond, self._n_end + self._slope_end * d, n)
            dn = np.where(beyond, self._slope_end, dn)
        if np.fmin.reduce(e, axis=None) <= 0.0:
            neg = e <= 0.0
            u, n = np.where(neg, 0.0, u), np.where(neg, 0.0, n)
        return u, n, dn

    def evaluate(self, eps: ArrayLike, *, check: bool = True) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Energy ``U`` [J/m²], force ``N`` [N/m] and stiffness ``dN/dε`` [N/m] at once.

        ``check=False`` skips the range policy (used by the laws inside their own iterations;
        they check the final state once).
        """
        e = np.asarray(eps, dtype=float)
        if check:
            self.check_range(e, stacklevel=3)
        return self._raw(e)

    def force(self, eps: ArrayLike) -> FloatArray:
        """``N(ε)`` [N/m]; 0 for ε ≤ 0."""
        e = np.asarray(eps, dtype=float)
        self.check_range(e)
        return self._raw(e)[1]

    def stiffness(self, eps: ArrayLike) -> FloatArray:
        """``dN/dε`` [N/m]; the initial slope for ε ≤ 0."""
        e = np.asarray(eps, dtype=float)
        self.check_range(e)
        return self._raw(e)[2]

    def energy(self, eps: ArrayLike) -> FloatArray:
        """``U(ε) = ∫₀^ε N dε`` [J/m²] per reference area of a uniaxially stretched strip."""
        e = np.asarray(eps, dtype=float)
        self.check_range(e)
        return self._raw(e)[0]

    @property
    def initial_modulus(self) -> float:
        """``dN/dε`` at ε = 0 [N/m]; the linear-elastic membrane modulus."""
        return float(self._raw(np.zeros(1))[2][0])

    @property
    def max_strain(self) -> float:
        """Last measured strain."""
        return self._eps_end

    def poisson_ratio(self) -> float | None:
        """Log-strain Poisson ratio ``ν = −ln(1+ε_t) / ln(1+ε)`` fitted to :attr:`transverse_strain`.

        Least squares through the origin over the data points with ε > 0; ``None`` when the
        curve carries no transverse data.
        """
        if self.transverse_strain is None:
            return None
        return log_poisson_ratio(self.strain, self.transverse_strain)

    def _metadata(self) -> dict[str, Any]:
        return {
            "branch": self.branch,
            "extrapolation": self.extrapolation,
            "name": self.name,
            "residual_strain": self.residual_strain,
            "relaxation": self.relaxation,
            "cycle": self.cycle,
            "transverse_strain": self.transverse_strain,
        }

    def scaled(self, factor: float) -> TensileCurve:
        """The curve with every force multiplied by ``factor`` > 0 (e.g. a relaxation factor)."""
        if not (isinstance(factor, (int, float)) and np.isfinite(factor) and factor > 0):
            raise fail("factor", "a positive finite number", factor)
        return TensileCurve(self.strain, self.force_per_width * factor, **self._metadata())

    def with_relaxation(self, relaxation: float) -> TensileCurve:
        """The curve for long wear: forces × ``(1 − relaxation)``, ``relaxation`` in [0, 1)."""
        r = check_real(relaxation, "relaxation", low=0.0, high=1.0, high_inclusive=False)
        meta = self._metadata()
        meta["relaxation"] = 1.0 - (1.0 - self.relaxation) * (1.0 - r)
        return TensileCurve(self.strain, self.force_per_width * (1.0 - r), **meta)

    def __repr__(self) -> str:
        return (
            f"TensileCurve(n_points={len(self.strain)}, max_strain={self._eps_end:g}, "
            f"max_force={self._n_end:g} N/m, branch={self.branch!r})"
        )

    def __eq__(self, other: Any) -> bool:
        if not isinstance(other, TensileCurve):
            return NotImplemented
        return bool(
            np.array_equal(self.strain, other.strain)
            and np.array_equal(self.force_per_width, other.force_per_width)
            and self.branch == other.branch
        )

    __hash__ = None  # type: ignore[assignment]


def log_poisson_ratio(axial_strain: ArrayLike, transverse_strain: ArrayLike) -> float:
    """Log-strain Poisson ratio ``ν`` with ``ln λ_t = −ν ln λ_a``, least squares through 0.

    Parameters
    ----------
    axial_strain
        (k,) engineering strains along the pull [-].
    transverse_strain
        (k,) engineering width strains [-] (negative = the strip narrows).

    Returns
    -------
    float
        ``ν``; knits typically give 0.3–0.9 (large apparent contraction).
    """
    a = check_array(axial_strain, "axial_strain", ndim=1)
    t = check_array(transverse_strain, "transverse_strain", shape=(len(a),))
    keep = a > 0.0
    if not np.any(keep):
        raise fail("axial_strain", "at least one positive strain", "none")
    if np.any(t[keep] <= -1.0):
        raise fail("transverse_strain", "strains > -1", f"{float(t.min()):g}")
    la = np.log1p(a[keep])
    lt = np.log1p(t[keep])
    return float(-np.dot(la, lt) / np.dot(la, la))


#: A curve from the raw record of a strip test: :meth:`TensileCurve.from_arrays` (same parameters).
curve_from_arrays = TensileCurve.from_arrays

#: A curve from a tensile tester's CSV export: :meth:`TensileCurve.from_csv` (same parameters).
curve_from_csv = TensileCurve.from_csv
