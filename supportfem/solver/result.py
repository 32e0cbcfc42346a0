"""The solved state of a worn belt."""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from .._typing import BoolArray, FloatArray, IntArray

__all__ = ["STATUSES", "WearingResult"]


STATUSES = ("converged", "no contact", "sliding")


@dataclass
class WearingResult:
    """Everything a solve produced, in SI units; ``n`` belt nodes, ``m`` belt triangles.

    Attributes
    ----------
    status
        ``"converged"``, ``"no contact"`` (equilibrium without touching the body) or
        ``"sliding"`` (no static equilibrium: the belt slides on / off the body).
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
    node_regions
        ``{region: (n,) bool}``: which belt nodes lie on each named region of the body (a node is
        in a region when the body vertex nearest its closest body point ``body_points`` is;
        :meth:`~supportfem.bodies.triangulated.TriangulatedBody.regions_at`). Empty for a body
        without regions. Named masks of the metrics (``support_mask="support_target"``) are
        looked up here.
    """

    status: str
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
    info: dict[str, Any] = field(default_factory=dict)
    node_regions: dict[str, BoolArray] = field(default_factory=dict)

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

                arrays["info_json"] = np.array(json.dumps(value, default=float))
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
                kwargs["info"] = json.loads(str(data["info_json"])) if "info_json" in data else {}
            elif f.name == "zone_names":
                kwargs[f.name] = tuple(str(s) for s in data[f.name])
            elif f.name == "node_regions":
                names = [str(s) for s in data["node_region_names"]] if "node_region_names" in data else []
                kwargs[f.name] = {name: np.array(data[f"node_region_{k}"], dtype=bool) for k, name in enumerate(names)}
            elif f.name in ("status",):
                kwargs[f.name] = str(data[f.name])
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
