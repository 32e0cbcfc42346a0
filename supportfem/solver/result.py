"""The solved state of a worn belt (:class:`WearingResult`) and how it was solved (:class:`SolveInfo`)."""

from __future__ import annotations

import warnings
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Literal, cast

import numpy as np

from .._typing import BoolArray, FloatArray, IntArray

__all__ = ["STATUSES", "FinalStep", "SolveInfo", "WearingResult", "WearingStatus"]

#: the outcome of a solve: an equilibrium in contact, one that never touches the body, or none
#: (the belt slides along the body)
WearingStatus = Literal["converged", "no contact", "sliding"]
STATUSES: tuple[WearingStatus, ...] = ("converged", "no contact", "sliding")

#: how the last load step of a solve ended: at ``rtol``, at the fallback ``accept_rtol``, or the
#: status when the solve did not end converged
FinalStep = Literal["converged", "converged to accept_rtol", "no contact", "sliding"]


@dataclass(frozen=True)
class SolveInfo:
    """How a :class:`WearingResult` was solved; every field ``None`` where a solve does not set it.

    Attributes
    ----------
    friction
        Coulomb coefficient μ used (dimensionless).
    element_size
        Element size ``h`` [m] of the pattern mesh.
    height
        Height [m] of the pattern's ``v = 0`` line on the body.
    penalty_stiffness
        ``100 Y / h²`` [Pa/m]: the rigid default's penalty, the donning hold's and the stick fallback's.
    tangential_stiffness
        Stick stiffness ``k_t`` [Pa/m] of the friction law.
    contact_law
        Class name of the normal contact law.
    linear_solver
        Name of the sparse linear solver.
    drift_limit
        Mean tangential drift [m] beyond which the belt counts as sliding.
    donning
        ``"held"`` or ``"free"``: how the band was put on.
    settle_residual
        ``max |r|`` [N] of the settled (donned) state, friction's reference (NaN unless held).
    final_residual
        ``max |r|`` of the returned state relative to the force scale, with Coulomb's law itself
        (≤ ``rtol`` + round-off, or ``accept_rtol``; with friction also ≤ ``coulomb_rtol`` of the limits).
    final_step
        How the last load step ended (:data:`FinalStep`).
    time, frame, bisections
        A motion frame: its time [s], index (0 = donned) and how often its body motion was halved.
    slip_increment
        A motion frame: (n,) slip [m] of each node relative to the body in this frame.
    slipping_fraction
        A motion frame: fraction of the contact nodes that slipped more than the slip tolerance.
    kinetic_energy
        A dynamic motion frame: ``½ vᵀ M v`` [J] of the belt.
    extra
        Anything else a caller attached (e.g. the region convention of
        :func:`~supportfem.metrics.support.resolve_support_mask`: ``node_regions``, ``body_regions``,
        ``closest_body_vertex``).

    ``info["key"]`` still reads a field, with a :class:`DeprecationWarning` (use the attribute);
    keys of ``extra`` read without one.
    """

    friction: float | None = None
    element_size: float | None = None
    height: float | None = None
    penalty_stiffness: float | None = None
    tangential_stiffness: float | None = None
    contact_law: str | None = None
    linear_solver: str | None = None
    drift_limit: float | None = None
    donning: Literal["held", "free"] | None = None
    settle_residual: float | None = None
    final_residual: float | None = None
    final_step: FinalStep | None = None
    time: float | None = None
    frame: int | None = None
    bisections: int | None = None
    slip_increment: list[float] | None = None
    slipping_fraction: float | None = None
    kinetic_energy: float | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> SolveInfo:
        """The record of a flat mapping (a saved ``info_json``, an old ``info`` dict): known keys
        become fields, the others go to ``extra``."""
        names = {f.name for f in fields(cls)} - {"extra"}
        known = {k: v for k, v in data.items() if k in names}
        extra = dict(data.get("extra", {})) if isinstance(data.get("extra"), Mapping) else {}
        extra.update({k: v for k, v in data.items() if k not in names and k != "extra"})
        return cls(**known, extra=extra)

    def to_dict(self) -> dict[str, Any]:
        """The flat mapping :meth:`from_mapping` reads: the fields that are set, then ``extra``."""
        out = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "extra"}
        return {**{k: v for k, v in out.items() if v is not None}, **self.extra}

    def _lookup(self, key: str) -> Any:
        if key in self.extra:
            return self.extra[key]
        if key != "extra" and key in {f.name for f in fields(self)}:
            value = getattr(self, key)
            if value is not None:
                warnings.warn(f"result.info[{key!r}] is deprecated: use result.info.{key}", DeprecationWarning,
                              stacklevel=3)
                return value
        raise KeyError(key)

    def __getitem__(self, key: str) -> Any:
        return self._lookup(key)

    def get(self, key: str, default: Any = None) -> Any:
        """``info[key]`` or ``default`` (deprecated for the fields, as ``info[key]``)."""
        try:
            return self._lookup(key)
        except KeyError:
            return default

    def __contains__(self, key: object) -> bool:
        return isinstance(key, str) and key in self.to_dict()

    def __iter__(self) -> Iterator[str]:
        return iter(self.to_dict())

    def keys(self) -> list[str]:
        """The keys of :meth:`to_dict`."""
        return list(self.to_dict())


@dataclass
class WearingResult:
    """Everything a solve produced, in SI units; ``n`` belt nodes, ``m`` belt triangles.

    Attributes
    ----------
    status
        ``"converged"``, ``"no contact"`` (equilibrium without touching the body) or
        ``"sliding"`` (no static equilibrium found): either the contact zone drifted beyond the
        drift limit (the belt slides on / off the body), or the last load step failed after every
        bisection with at least ``slide_fraction`` of the contact at the Coulomb limit — a belt at
        the friction limit, for which an equilibrium may still exist that smaller load steps reach
        (``LoadPath(max_bisections=...)``). Not an equilibrium either way.
    iterations
        Newton iterations over all load steps.
    pattern_coords
        (n, 2) ``(u, v)`` of each node on the flat pattern [m].
    positions
        (n, 3) worn positions [m].
    triangles
        (m, 3) node indices of the belt triangles.
    pressure
        (n,) contact pressure on the body [Pa]: nodal normal contact force / current lumped area.
    contact_force
        (n, 3) force the body exerts on the belt at each node [N] (normal + friction).
    normals
        (n, 3) outward body normal at each node's closest point.
    gap
        (n,) signed gap [m] (negative: the belt sinks into the body / tissue).
    in_contact
        (n,) whether the node carries normal contact force.
    current_area, reference_area
        (n,) lumped nodal areas of the worn and flat belt [m²].
    slip
        (n,) tangential slip accumulated over the solve [m].
    body_points
        (n, 3) closest body-surface point of each node [m].
    element_state
        (m,) 0 taut, 1 wrinkled, 2 slack.
    element_stretch
        (m, 2) principal stretches (major, minor) of each triangle.
    element_tension
        (m, 2) principal Cauchy tensions per current width (major, minor) [N/m].
    element_zones
        (m,) zone id of each triangle; ``zone_names[id]`` names it.
    element_level
        (m,) elastic level α of each triangle (dimensionless, 1 = the base fabric; the level the
        membrane energy was scaled by), or ``None`` for results saved before it was recorded.
    external_force
        (n, 3) applied nodal forces (end loads) [N], or ``None``.
    friction_anchors
        (n, 3) stick anchor points of the friction law [m] (to continue a solve), or ``None``.
    donned_positions
        (n, 3) positions [m] when friction took over: the settled state of a held donning, else
        the start of the solve; ``positions − donned_positions`` is the belt's displacement since
        donning. ``None`` for result files saved without it.
    residual_history
        Residual norms [N], one per Newton iteration.
    load_steps
        Load steps solved.
    info
        How it was solved (:class:`SolveInfo`; a plain mapping given here is converted).
    node_regions
        ``{region: (n,) bool}``: which belt nodes lie on each named region of the body (a node is
        in a region when the body vertex nearest its closest body point ``body_points`` is;
        :meth:`~supportfem.bodies.triangulated.TriangulatedBody.regions_at`). Empty for a body
        without regions. Named masks of the metrics (``support_mask="support_target"``) are
        looked up here.
    """

    status: WearingStatus
    iterations: int
    pattern_coords: FloatArray
    positions: FloatArray
    triangles: IntArray
    pressure: FloatArray
    contact_force: FloatArray
    normals: FloatArray
    gap: FloatArray
    in_contact: BoolArray
    current_area: FloatArray
    reference_area: FloatArray
    slip: FloatArray
    body_points: FloatArray
    element_state: IntArray
    element_stretch: FloatArray
    element_tension: FloatArray
    element_zones: IntArray
    external_force: FloatArray | None = None
    friction_anchors: FloatArray | None = None
    donned_positions: FloatArray | None = None
    element_level: FloatArray | None = None
    zone_names: tuple[str, ...] = ("band",)
    residual_history: list[float] = field(default_factory=list)
    load_steps: int = 0
    info: SolveInfo = field(default_factory=SolveInfo)
    node_regions: dict[str, BoolArray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        info: object = self.info
        if isinstance(info, Mapping):  # a plain mapping (older callers): known keys become fields
            self.info = SolveInfo.from_mapping(info)
        elif not isinstance(info, SolveInfo):
            from .._validation import fail

            raise fail("info", "a SolveInfo", type(info).__name__)

    @property
    def converged(self) -> bool:
        """True only for status ``"converged"``."""
        return self.status == "converged"

    @property
    def normal_force(self) -> FloatArray:
        """(n,) magnitude of the normal contact force at each node [N]."""
        return np.asarray(np.maximum(np.einsum("ij,ij->i", self.contact_force, self.normals), 0.0))

    @property
    def indentation(self) -> FloatArray:
        """(n,) how far each node sinks into the body surface ``max(−g, 0)`` [m]."""
        return np.asarray(np.maximum(-self.gap, 0.0))

    @property
    def pressure_kpa(self) -> FloatArray:
        """(n,) contact pressure [kPa]."""
        return self.pressure * 1e-3

    @property
    def pressure_mmhg(self) -> FloatArray:
        """(n,) contact pressure [mmHg] (1 mmHg = 133.322 Pa)."""
        return self.pressure / 133.322387415

    # -- persistence ---------------------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        """Write the result to a compressed ``.npz`` file atomically; returns the path written.

        The file is written to a temporary file beside it and renamed over ``path``, so an
        interrupted save leaves the previous file (or none), never a partial one.
        """
        from ..journal import atomic_write

        p = Path(path)
        if p.suffix != ".npz":
            p = p.with_suffix(".npz")
        arrays: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "info":
                import json

                arrays["info_json"] = np.array(json.dumps(value.to_dict(), default=float))
            elif f.name == "zone_names":
                arrays[f.name] = np.array(list(value), dtype=str)
            elif f.name == "node_regions":
                arrays["node_region_names"] = np.array(list(value), dtype=str)
                for k, mask in enumerate(value.values()):
                    arrays[f"node_region_{k}"] = np.asarray(mask, dtype=bool)
            elif value is None:
                continue
            else:
                arrays[f.name] = np.asarray(value)
        with atomic_write(p, "wb") as fh:
            np.savez_compressed(fh, **arrays)
        return p

    @classmethod
    def load(cls, path: str | Path) -> WearingResult:
        """Read a result written by :meth:`save`."""
        import json

        from ..errors import InvalidInputError

        p = Path(path)
        try:
            data = np.load(p, allow_pickle=False)
        except (OSError, ValueError) as exc:
            raise InvalidInputError(
                f"The 'path' parameter must name a saved WearingResult. Got {str(p)!r}: {exc}"
            ) from exc
        kwargs: dict[str, Any] = {}
        for f in fields(cls):
            if f.name == "info":
                stored = json.loads(str(data["info_json"])) if "info_json" in data else {}
                kwargs["info"] = SolveInfo.from_mapping(stored if isinstance(stored, dict) else {})
            elif f.name == "zone_names":
                kwargs[f.name] = tuple(str(s) for s in data[f.name])
            elif f.name == "node_regions":
                names = [str(s) for s in data["node_region_names"]] if "node_region_names" in data else []
                kwargs[f.name] = {name: np.array(data[f"node_region_{k}"], dtype=bool) for k, name in enumerate(names)}
            elif f.name in ("status",):
                kwargs[f.name] = cast(WearingStatus, str(data[f.name]))
            elif f.name in ("iterations", "load_steps"):
                kwargs[f.name] = int(data[f.name])
            elif f.name == "residual_history":
                kwargs[f.name] = [float(v) for v in data[f.name]]
            elif f.name not in data:
                continue
            else:
                kwargs[f.name] = np.array(data[f.name])
        return cls(**kwargs)

    def to_meshio(self) -> Any:
        """The worn belt as a ``meshio.Mesh`` with point data (pressure [kPa], gap [mm], ...)."""
        import meshio

        return meshio.Mesh(
            self.positions,
            [("triangle", self.triangles)],
            point_data={
                "pressure_kPa": self.pressure * 1e-3,
                "gap_mm": self.gap * 1e3,
                "slip_mm": self.slip * 1e3,
                "contact_force_N": self.contact_force,
                "pattern_uv": self.pattern_coords,
            },
            cell_data={
                "state": [self.element_state],
                "tension_major_N_per_m": [self.element_tension[:, 0]],
                "zone": [self.element_zones],
                "elastic_level": [np.ones(len(self.triangles)) if self.element_level is None
                                  else self.element_level],
            },
        )
