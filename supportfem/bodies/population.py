"""Seeded populations of pregnant subjects (gestational week, stature, mass).

The feasibility study behind supportfem fitted belts on 36 women at 24–34 weeks of gestation,
1.55–1.72 m and 54–76 kg; :func:`sample_population` draws such a cohort reproducibly so that
a design can be evaluated over the spread of bodies it will meet rather than on one torso.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .._validation import check_choice, check_int, check_real, fail

if TYPE_CHECKING:
    from .torso import PregnantTorso

__all__ = ["SubjectParameters", "sample_population"]

_WEEKS = (20.0, 40.0)
_HEIGHTS = (1.50, 1.80)
_MASSES = (45.0, 95.0)


@dataclass(frozen=True)
class SubjectParameters:
    """One subject of a population.

    Attributes
    ----------
    gestational_week
        Weeks of pregnancy, in [20, 40].
    height
        Stature [m], in [1.50, 1.80].
    mass
        Current body mass [kg], in [45, 95].
    index
        Position of the subject in its population.
    """

    gestational_week: float
    height: float
    mass: float
    index: int = 0

    def __post_init__(self) -> None:
        week = check_real(self.gestational_week, "gestational_week", low=_WEEKS[0], high=_WEEKS[1])
        object.__setattr__(self, "gestational_week", week)
        object.__setattr__(self, "height", check_real(self.height, "height", low=_HEIGHTS[0], high=_HEIGHTS[1]))
        object.__setattr__(self, "mass", check_real(self.mass, "mass", low=_MASSES[0], high=_MASSES[1]))
        object.__setattr__(self, "index", check_int(self.index, "index", low=0))

    @property
    def bmi(self) -> float:
        """Current body-mass index [kg/m²]."""
        return self.mass / self.height**2

    def torso(self, **kwargs: Any) -> PregnantTorso:
        """The subject's :class:`~supportfem.bodies.torso.PregnantTorso` (``kwargs``: ``resolution``, ...)."""
        from .torso import PregnantTorso

        kwargs.setdefault("name", f"subject {self.index}")
        return PregnantTorso(self.gestational_week, self.height, self.mass, **kwargs)


def _interval(value: Any, name: str, bounds: tuple[float, float]) -> tuple[float, float]:
    try:
        lo_raw, hi_raw = value
    except (TypeError, ValueError) as exc:
        raise fail(name, "a (low, high) pair", value) from exc
    lo = check_real(lo_raw, f"{name}[0]", low=bounds[0], high=bounds[1])
    hi = check_real(hi_raw, f"{name}[1]", low=bounds[0], high=bounds[1])
    if hi < lo:
        raise fail(name, "a (low, high) pair with low <= high", value)
    return lo, hi


def sample_population(
    n: int,
    *,
    weeks: tuple[float, float] = (24.0, 34.0),
    heights: tuple[float, float] = (1.55, 1.72),
    masses: tuple[float, float] = (54.0, 76.0),
    seed: int = 0,
    method: str = "latin-hypercube",
) -> list[SubjectParameters]:
    """``n`` subjects with week, stature [m] and mass [kg] drawn over the given ranges.

    Parameters
    ----------
    n
        Number of subjects (≥ 1); the published study had 36.
    weeks, heights, masses
        ``(low, high)`` ranges, inside the torso's validity ([20, 40] weeks, [1.50, 1.80] m,
        [45, 95] kg). Defaults: the published cohort.
    seed
        Seed of the generator: the same seed gives the same population.
    method
        ``"latin-hypercube"`` (default: each range split in ``n`` strata, one subject per
        stratum of every variable, independently paired — even coverage with few subjects)
        or ``"uniform"`` (independent uniform draws).

    Combinations whose body-mass index falls outside [15, 45] (rejected by the torso) are
    redrawn.
    """
    count = check_int(n, "n", low=1, high=100_000)
    wk = _interval(weeks, "weeks", _WEEKS)
    ht = _interval(heights, "heights", _HEIGHTS)
    ms = _interval(masses, "masses", _MASSES)
    rng = np.random.default_rng(check_int(seed, "seed", low=0))
    how = check_choice(method, "method", ("latin-hypercube", "uniform"))
    subjects: list[SubjectParameters] = []
    for _ in range(100):
        need = count - len(subjects)
        if need <= 0:
            break
        if how == "latin-hypercube":
            u = (rng.permuted(np.tile(np.arange(need), (3, 1)), axis=1).T + rng.random((need, 3))) / need
        else:
            u = rng.random((need, 3))
        for row in u:
            w = wk[0] + row[0] * (wk[1] - wk[0])
            h = ht[0] + row[1] * (ht[1] - ht[0])
            m = ms[0] + row[2] * (ms[1] - ms[0])
            if 15.0 <= m / (h * h) <= 45.0:
                subjects.append(SubjectParameters(w, h, m, len(subjects)))
    if len(subjects) < count:
        raise fail("masses", "a range giving body-mass indices in [15, 45] with the given heights", masses)
    return subjects[:count]
