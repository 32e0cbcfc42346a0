"""The flat pattern of a maternity belly band: outline, closure, design zones, triangulation.

Coordinates are those of :mod:`supportfem.design.mesh`: ``(u, v)`` [m] in the plane of the
unstretched fabric, ``u`` along the loop, ``v`` up once worn. ``u = 0`` (≡ ``u = L``) is the back
centre and ``u = L/2`` the front centre; the solver wraps ``u`` counter-clockwise seen from above
(back −y → front +y). The pattern is mirror-symmetric about ``u = L/2`` (and so about ``u = 0``).

Along the loop, measured by the distance ``d = |u − L/2|`` from the front centre, the pattern has
three sections separated at ``d_f = f_front·L/2`` and ``d_s = d_f + f_side·L``:

* ``"front_support"`` (``d < d_f``): the wide panel under and over the bump, width ``front_width``;
* ``"side_waist"`` (``d_f ≤ d < d_s``, both sides): narrower, width ``side_width``;
* ``"lumbar"`` (``d ≥ d_s``, across the back seam): width ``back_width``.

The width blends between sections with a C¹ cubic smooth step over a window of length
``T = transition_fraction·L`` centred on each section boundary. The lower edge is horizontal on
the sides and the back and dips toward the front: over the side→front window it descends at the
constant angle ``dip_angle_deg`` (slope ``tan(dip)``, drop ``T·tan(dip)``) and is horizontal again
across the front panel.

``v = 0`` is the **front-centre mid-height**: ``lower(L/2) = −front_width/2``,
``upper(L/2) = +front_width/2``. It is the line the solver puts at the placement height
(:meth:`~supportfem.design.placement.Placement.belt_height`), each node starting at
``z = height + v``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from .._smoothstep import smoothstep
from .._typing import FloatArray, IntArray
from .._validation import check_array, check_choice, check_positive, check_real, fail
from .mesh import PatternMesh, mirrored_columns, mirrored_loop_mesh

__all__ = [
    "ZONE_NAMES",
    "BeltPattern",
    "pattern_length_for",
]

#: how the band closes: a seamless loop or an overlapping hook-and-loop closure
Closure = Literal["loop", "hook_and_loop"]

#: where a hook-and-loop closure sits: on the front panel or the lumbar section
ClosurePosition = Literal["front", "back"]


ZONE_NAMES: tuple[str, ...] = ("lumbar", "side_waist", "front_support", "closure")
"""Zone names; a zone's id is its index here (``"closure"`` only exists for hook-and-loop belts)."""

_LUMBAR, _SIDE, _FRONT, _CLOSURE = 0, 1, 2, 3


def pattern_length_for(girth: float, prestretch: float) -> float:
    """Loop length of the flat pattern that a closure puts at ``prestretch`` on a body.

    ``L = girth / (1 + prestretch)``: the loop, closed around a body of ``girth`` [m] at the belt
    line, is stretched by the engineering hoop strain ``prestretch`` (dimensionless, ≥ 0).
    """
    g = check_positive(girth, "girth")
    e = check_real(prestretch, "prestretch", low=0.0, high=1.0)
    return g / (1.0 + e)


@dataclass(frozen=True)
class BeltPattern:
    """The flat pattern of a belly band (see the module docstring for the geometry).

    Parameters
    ----------
    length
        Cut length of the band [m]. For ``closure="loop"`` it is the loop length ``L``; for
        ``"hook_and_loop"`` it includes the ``overlap`` and the loop length is ``length − overlap``.
    front_width, side_width, back_width
        Widths (along ``v``) of the front support panel, the side-waist sections and the
        lumbar section [m].
    dip_angle_deg
        Angle [degrees] at which the lower edge descends toward the front centre over the
        side→front transition, in [0, 45].
    front_fraction
        Fraction of the loop length taken by the front panel (centred at ``u = L/2``).
    side_fraction
        Fraction of the loop length taken by *each* side-waist section; the lumbar section takes
        ``1 − front_fraction − 2·side_fraction`` (> 0).
    transition_fraction
        Length of each width/dip transition window as a fraction of the loop length; at most the
        shortest section.
    closure
        ``"loop"`` (a seamless closed band) or ``"hook_and_loop"`` (an open belt fastened with an
        overlap). The overlapped closure is modelled as a closed loop of length
        ``length − overlap`` carrying a ``"closure"`` zone of u-length ``overlap`` where two fabric
        layers plus the hook tape work in parallel: its membrane stiffness is
        ``closure_stiffness`` times that of the designed fabric (the solver multiplies the elastic
        field there, see :meth:`supportfem.design.BeltDesign.element_scale`).
    overlap
        Overlap of the hook-and-loop closure [m] (0 for a loop).
    closure_position
        ``"front"`` (centred at the front centre, the usual belly-band fastening) or ``"back"``
        (across the back seam); both keep the mirror symmetry.
    closure_stiffness
        Stiffness multiplier of the closure zone (default 2: two equal layers in parallel).
    """

    length: float = 0.85
    front_width: float = 0.15
    side_width: float = 0.10
    back_width: float = 0.12
    dip_angle_deg: float = 20.0
    front_fraction: float = 0.30
    side_fraction: float = 0.20
    transition_fraction: float = 0.12
    closure: Closure = "loop"
    overlap: float = 0.0
    closure_position: ClosurePosition = "front"
    closure_stiffness: float = 2.0

    def __post_init__(self) -> None:
        put = object.__setattr__
        put(self, "length", check_positive(self.length, "length"))
        for name in ("front_width", "side_width", "back_width", "closure_stiffness"):
            put(self, name, check_positive(getattr(self, name), name))
        put(self, "dip_angle_deg", check_real(self.dip_angle_deg, "dip_angle_deg", low=0.0, high=45.0))
        ff = check_real(self.front_fraction, "front_fraction", low=0.0, high=1.0, low_inclusive=False,
                        high_inclusive=False)
        sf = check_real(self.side_fraction, "side_fraction", low=0.0, high=0.5, low_inclusive=False,
                        high_inclusive=False)
        put(self, "front_fraction", ff)
        put(self, "side_fraction", sf)
        if ff + 2.0 * sf >= 1.0:
            raise fail("side_fraction", f"less than (1 - front_fraction)/2 = {(1 - ff) / 2:g} (room for the lumbar "
                       "section)", self.side_fraction)
        tf = check_real(self.transition_fraction, "transition_fraction", low=0.0)
        shortest = min(ff, sf, 1.0 - ff - 2.0 * sf)
        if tf > shortest:
            raise fail("transition_fraction", f"at most the shortest section fraction {shortest:g}",
                       self.transition_fraction)
        put(self, "transition_fraction", tf)
        check_choice(self.closure, "closure", ("loop", "hook_and_loop"))
        check_choice(self.closure_position, "closure_position", ("front", "back"))
        ov = check_real(self.overlap, "overlap", low=0.0)
        put(self, "overlap", ov)
        if self.closure == "loop" and ov != 0.0:
            raise fail("overlap", "0 for closure='loop' (use closure='hook_and_loop')", self.overlap)
        if self.closure == "hook_and_loop":
            if ov <= 0.0 or ov >= self.length:
                raise fail("overlap", f"in (0, length = {self.length:g}) m for a hook-and-loop closure",
                           self.overlap)
            host = ff if self.closure_position == "front" else 1.0 - ff - 2.0 * sf
            room = host * (self.length - ov)
            if ov > room:
                section = "front panel" if self.closure_position == "front" else "lumbar section"
                raise fail("overlap", f"at most the {section} length {room:g} m (the closure stays in it)",
                           self.overlap)

    # ------------------------------------------------------------------ construction
    @classmethod
    def for_body(cls, girth: float, *, prestretch: float, **kwargs: Any) -> BeltPattern:
        """The pattern whose loop is at ``prestretch`` on a body of ``girth`` [m] at the belt line.

        The loop length is :func:`pattern_length_for` ``(girth, prestretch)``; a hook-and-loop
        belt is cut ``overlap`` longer. ``kwargs`` are the other :class:`BeltPattern` fields.
        """
        if "length" in kwargs:
            raise fail("length", "left out (for_body computes it from girth and prestretch)", kwargs["length"])
        loop = pattern_length_for(girth, prestretch)
        overlap = check_real(kwargs.get("overlap", 0.0), "overlap", low=0.0)
        return cls(length=loop + overlap, **kwargs)

    def with_(self, **changes: Any) -> BeltPattern:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    # ------------------------------------------------------------------ derived sizes
    @property
    def loop_length(self) -> float:
        """Length ``L`` of the closed loop the solver wraps [m] (``length − overlap``)."""
        return self.length - self.overlap

    @property
    def has_closure_zone(self) -> bool:
        """Whether the pattern carries a ``"closure"`` zone."""
        return self.closure == "hook_and_loop"

    @property
    def zone_names(self) -> tuple[str, ...]:
        """Names of the zones, indexed by zone id."""
        return ZONE_NAMES if self.has_closure_zone else ZONE_NAMES[:3]

    @property
    def transition_length(self) -> float:
        """Length ``T`` of each transition window [m]."""
        return self.transition_fraction * self.loop_length

    @property
    def front_half_length(self) -> float:
        """``d_f``: distance from the front centre to the front/side boundary [m]."""
        return 0.5 * self.front_fraction * self.loop_length

    @property
    def side_end(self) -> float:
        """``d_s``: distance from the front centre to the side/lumbar boundary [m]."""
        return self.front_half_length + self.side_fraction * self.loop_length

    @property
    def dip_drop(self) -> float:
        """How far the lower edge drops from the sides to the front panel [m] (``T·tan(dip)``)."""
        return self.transition_length * math.tan(math.radians(self.dip_angle_deg))

    @property
    def zone_boundaries(self) -> FloatArray:
        """(4,) u of the section boundaries, increasing: lumbar|side, side|front, front|side, side|lumbar [m]."""
        c = 0.5 * self.loop_length
        df, ds = self.front_half_length, self.side_end
        return np.array([c - ds, c - df, c + df, c + ds])

    @property
    def closure_interval(self) -> tuple[float, float] | None:
        """``(d_min, d_max)`` distance range from the front centre covered by the closure, or None."""
        if not self.has_closure_zone:
            return None
        half = 0.5 * self.overlap
        c = 0.5 * self.loop_length
        return (0.0, half) if self.closure_position == "front" else (c - half, c)

    # ------------------------------------------------------------------ profile
    def _distance(self, u: ArrayLike) -> FloatArray:
        """Distance from the front centre along the loop, in [0, L/2]."""
        L = self.loop_length
        uu = np.mod(check_array(u, "u"), L)
        return np.asarray(np.abs(uu - 0.5 * L), dtype=float)

    def _width_d(self, d: FloatArray) -> FloatArray:
        T = self.transition_length
        df, ds = self.front_half_length, self.side_end
        if T == 0.0:
            s1 = (d >= df).astype(float)
            s2 = (d >= ds).astype(float)
        else:
            s1 = smoothstep((d - (df - 0.5 * T)) / T, degree=3)
            s2 = smoothstep((d - (ds - 0.5 * T)) / T, degree=3)
        width: FloatArray = (
            self.front_width + (self.side_width - self.front_width) * s1 + (self.back_width - self.side_width) * s2
        )
        return width

    def _lower_d(self, d: FloatArray) -> FloatArray:
        T = self.transition_length
        slope = math.tan(math.radians(self.dip_angle_deg))
        ramp = np.clip(d - (self.front_half_length - 0.5 * T), 0.0, T)
        return -0.5 * self.front_width + slope * ramp

    def width_at(self, u: ArrayLike) -> FloatArray:
        """Width ``upper(u) − lower(u)`` [m] at ``u`` [m] (any shape, periodic in the loop length)."""
        return self._width_d(self._distance(u))

    def lower_edge(self, u: ArrayLike) -> FloatArray:
        """``v`` of the lower edge at ``u`` [m] (same shape as ``u``)."""
        return self._lower_d(self._distance(u))

    def upper_edge(self, u: ArrayLike) -> FloatArray:
        """``v`` of the upper edge at ``u`` [m] (same shape as ``u``)."""
        d = self._distance(u)
        return self._lower_d(d) + self._width_d(d)

    def zone_ids(self, u: ArrayLike) -> IntArray:
        """Zone id (index into :attr:`zone_names`) at ``u`` [m]; boundaries belong to the outer zone."""
        d = self._distance(u)
        z = np.where(d < self.front_half_length, _FRONT, np.where(d < self.side_end, _SIDE, _LUMBAR))
        ci = self.closure_interval
        if ci is not None:
            inside = (d < ci[1]) if self.closure_position == "front" else (d > ci[0])
            z = np.where(inside, _CLOSURE, z)
        return np.asarray(z, dtype=np.int64)

    def zone_at(self, u: float) -> str:
        """Name of the zone at the single position ``u`` [m]."""
        return self.zone_names[int(self.zone_ids(check_real(u, "u")))]

    # ------------------------------------------------------------------ integrals
    def breakpoints(self) -> FloatArray:
        """Sorted u [m] in [0, L] where the profile changes formula (zone, window and closure ends)."""
        return self._u_from_d(self._d_breaks(required_only=False))

    def _d_breaks(self, *, required_only: bool) -> FloatArray:
        c = 0.5 * self.loop_length
        T = self.transition_length
        df, ds = self.front_half_length, self.side_end
        pts = [0.0, c, df, ds]
        ci = self.closure_interval
        if ci is not None:
            pts += [ci[0], ci[1]]
        if not required_only:
            pts += [df - 0.5 * T, df + 0.5 * T, ds - 0.5 * T, ds + 0.5 * T]
        return np.unique(np.clip(pts, 0.0, c))

    def _u_from_d(self, d: FloatArray) -> FloatArray:
        return mirrored_columns(d, self.loop_length)

    def integrate(
        self,
        func: Callable[[FloatArray], FloatArray],
        *,
        extra_breaks: Sequence[float] = (),
        pieces: int = 64,
        order: int = 6,
    ) -> float:
        """``∫ func(u, v) dA`` over the pattern by tensor Gauss quadrature.

        ``func`` maps (n, 2) points ``(u, v)`` [m] to (n,) values. The u axis is split at
        :meth:`breakpoints`, at ``extra_breaks`` (e.g. the discontinuities of a piecewise field)
        and into at least ``pieces`` intervals; each interval gets ``order`` Gauss points in u and
        across the width. Exact for the area (the profile is polynomial between breakpoints).
        """
        L = self.loop_length
        cuts = np.concatenate([self.breakpoints(), np.mod(np.asarray(extra_breaks, dtype=float), L),
                               np.linspace(0.0, L, pieces + 1)])
        cuts = np.unique(cuts)
        x, w = np.polynomial.legendre.leggauss(order)
        xs, ws = 0.5 * (x + 1.0), 0.5 * w
        a, b = cuts[:-1], cuts[1:]
        uq = (a[:, None] + (b - a)[:, None] * xs[None, :]).ravel()
        wu = ((b - a)[:, None] * ws[None, :]).ravel()
        lo, wid = self.lower_edge(uq), self.width_at(uq)
        vq = lo[:, None] + wid[:, None] * xs[None, :]
        pts = np.stack([np.repeat(uq, order), vq.ravel()], axis=1)
        vals = np.asarray(func(pts), dtype=float).reshape(len(uq), order)
        return float(np.sum(wu * wid * (vals @ ws)))

    def area(self) -> float:
        """Exact pattern (loop) area [m²].

        The cubic smooth step is antisymmetric about its window centre, so the area equals that
        of the sharp-boundary profile: ``2[W_f L/2 + (W_s − W_f)(L/2 − d_f) + (W_b − W_s)(L/2 − d_s)]``.
        """
        c = 0.5 * self.loop_length
        return 2.0 * (self.front_width * c + (self.side_width - self.front_width) * (c - self.front_half_length)
                      + (self.back_width - self.side_width) * (c - self.side_end))

    def zone_areas(self) -> dict[str, float]:
        """Area of every zone [m²] (Gauss quadrature, exact for this piecewise-polynomial profile)."""
        def indicator(zid: int) -> Callable[[FloatArray], FloatArray]:
            return lambda p: (self.zone_ids(p[:, 0]) == zid).astype(float)

        return {name: self.integrate(indicator(zid), pieces=4, order=4) for zid, name in enumerate(self.zone_names)}

    # ------------------------------------------------------------------ mesh
    def mesh(self, element_size: float) -> PatternMesh:
        """Mapped structured triangulation of the loop, seam merged.

        Columns: the section, window and closure boundaries plus a uniform subdivision of every
        interval between them with spacing ≤ ``element_size``; rows: ``ceil(max width / h)``
        equal divisions of ``[lower(u), upper(u)]`` in every column. Each quad is split along its
        shorter diagonal (ties: mirrored about the front centre), so the mesh is mirror-symmetric
        about ``u = L/2``. ``element_zones`` come from the element centroids' ``u``;
        ``node_sets`` are the ``"lower"`` (row 0) and ``"upper"`` (last row) edges.

        Parameters
        ----------
        element_size
            Target edge length ``h`` [m]; must not exceed the narrowest width nor a sixth of the
            loop length.
        """
        h = check_positive(element_size, "element_size")
        narrowest = min(self.front_width, self.side_width, self.back_width)
        if h > narrowest:
            raise fail("element_size", f"at most the narrowest pattern width {narrowest:g} m", element_size)
        L = self.loop_length
        if h > L / 6.0:
            raise fail("element_size", f"at most a sixth of the loop length ({L / 6:g} m)", element_size)
        return mirrored_loop_mesh(
            length=L, element_size=h, widest=max(self.front_width, self.side_width, self.back_width),
            required_breaks=self._d_breaks(required_only=True), all_breaks=self._d_breaks(required_only=False),
            lower_edge=self.lower_edge, width_at=self.width_at, zone_ids=self.zone_ids, zone_names=self.zone_names)
