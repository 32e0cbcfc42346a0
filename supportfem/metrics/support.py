"""Support (lift) force and the belt–skin kinematics: coordination error and slip.

Sign conventions
----------------
``n_i`` is the *outward* unit body normal at node ``i``. The belt presses the body inward,
so the pressure ``p_i`` acts on the body along ``−n_i`` and the force the belt exerts on the
body at node ``i`` is ``p_i a_i (−n_i)``. :class:`~supportfem.solver.result.WearingResult`
stores ``contact_force`` as the force the *body exerts on the belt*, ``f_i``; the belt pushes
the body with ``−f_i``, whose normal part is ``−(f_i·n_i) n_i`` and ``f_i·n_i = p_i a_i``.

The effective support force along the lift direction ``d`` (unit, default ``+z``) over the
support target region ``Ω_s`` is

    ``F_sup = ∫_{Ω_s} p (−n)·d dA ≈ Σ_{i ∈ Ω_s} p_i a_i (−n_i·d)``  [N].

On the underside of the abdomen the outward normal points down (``n·d < 0``) and the belt
lifts (``F_sup > 0``); on a vertical wall (``n·d = 0``) it only squeezes.

Body regions
------------
``Ω_s`` is a node mask (n,). It can also be named: :func:`resolve_support_mask` looks the
name up in ``result.node_regions`` — the body's regions under each belt node, which
:func:`~supportfem.solver.wearing.solve_wearing` records for a body with regions (a
:class:`~supportfem.bodies.torso.PregnantTorso`: ``support_target``, ``abdomen``, ...) — and
then in ``result.info`` under the convention

* ``info["node_regions"][name]``: node indices (or an (n,) boolean list) of the belt, or
* ``info["body_regions"][name]``: vertex ids of the body mesh, together with
  ``info["closest_body_vertex"]``: (n,) id of the body vertex nearest each node's closest
  point; a node is in ``Ω_s`` when its nearest body vertex is in the region.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from .._typing import BoolArray, FloatArray
from .._validation import check_array, check_choice, check_positive, check_real, fail
from ..bodies.analytic import Body
from ..solver.result import WearingResult
from ._surface import as_mask, as_nodal, as_vectors
from ._surface import lift_direction as _unit_direction

__all__ = [
    "coordination_error",
    "indentation_displacement",
    "mask_from_body_region",
    "mean_slip",
    "resolve_support_mask",
    "result_support_force",
    "skin_positions",
    "support_efficiency",
    "support_force",
    "support_force_consistency",
    "support_force_from_nodal_forces",
    "support_target_mask",
]

#: which part of the nodal contact forces is lifted: the normal part or the total (with friction)
ForceComponent = Literal["normal", "total"]


UP = (0.0, 0.0, 1.0)


# -- support force -----------------------------------------------------------------------
def support_force(
    pressure: ArrayLike,
    areas: ArrayLike,
    normals: ArrayLike,
    *,
    mask: ArrayLike | None = None,
    lift_direction: ArrayLike = UP,
) -> float:
    """Effective support force ``F_sup = Σ_{i ∈ Ω_s} p_i a_i (−n_i·d)`` [N].

    The lift the belt gives the body along ``d``, as opposed to squeezing it (module
    docstring for the signs).

    Parameters
    ----------
    pressure
        (n,) contact pressure on the body [Pa].
    areas
        (n,) current nodal areas [m²].
    normals
        (n, 3) outward unit body normals.
    mask
        (n,) boolean support-region mask ``Ω_s``; ``None`` takes every node.
    lift_direction
        (3,) lift direction ``d``; normalised here; default ``+z``.
    """
    p = as_nodal(pressure, "pressure", None)
    n = p.shape[0]
    a = as_nodal(areas, "areas", n, nonnegative=True)
    nrm = as_vectors(normals, "normals", n)
    m = as_mask(mask, "mask", n)
    d = _unit_direction(lift_direction)
    return float(np.dot(p[m] * a[m], -(nrm[m] @ d)))


def support_force_from_nodal_forces(
    contact_force: ArrayLike,
    normals: ArrayLike,
    *,
    mask: ArrayLike | None = None,
    lift_direction: ArrayLike = UP,
    component: ForceComponent = "normal",
) -> float:
    """Lift along ``d`` of the nodal forces the belt exerts on the body, summed over ``Ω_s`` [N].

    ``component="normal"``: ``Σ_{i ∈ Ω_s} −((f_i·n_i) n_i)·d`` — the vertical component of the
    summed nodal *normal* contact forces; equals :func:`support_force` whenever
    ``p_i a_i = f_i·n_i`` (the solver's definition of the pressure), which
    :func:`support_force_consistency` checks. ``component="total"``: ``Σ −f_i·d``, the lift
    including friction.

    Parameters
    ----------
    contact_force
        (n, 3) force the body exerts on the belt [N] (``WearingResult.contact_force``).
    normals
        (n, 3) outward unit body normals.
    mask, lift_direction
        As in :func:`support_force`.
    component
        ``"normal"`` or ``"total"``.
    """
    which = check_choice(component, "component", ("normal", "total"))
    f = as_vectors(contact_force, "contact_force", None)
    n = f.shape[0]
    nrm = as_vectors(normals, "normals", n)
    m = as_mask(mask, "mask", n)
    d = _unit_direction(lift_direction)
    f, nrm = f[m], nrm[m]
    if which == "total":
        return float(-np.sum(f @ d))
    fn = np.einsum("ij,ij->i", f, nrm)
    return float(-np.dot(fn, nrm @ d))


def support_efficiency(support_force: float, body_load: float) -> float:
    """Support efficiency ``Γ = F_sup / W_b`` (dimensionless).

    ``support_force`` [N] from :func:`support_force`; ``body_load`` ``W_b`` > 0 [N], the
    weight to be carried (e.g. the abdominal load, see ``ComfortParameters.abdominal_load``).
    """
    f = check_real(support_force, "support_force")
    return f / check_positive(body_load, "body_load")


def mask_from_body_region(closest_body_vertex: ArrayLike, region_vertices: ArrayLike) -> BoolArray:
    """(n,) mask of the belt nodes whose nearest body vertex is in ``region_vertices``.

    ``closest_body_vertex`` (n,) int body-vertex id per belt node; ``region_vertices`` (k,) int ids.
    """
    cv = np.asarray(closest_body_vertex)
    rv = np.asarray(region_vertices)
    for name, arr in (("closest_body_vertex", cv), ("region_vertices", rv)):
        if arr.ndim != 1 or (arr.size and arr.dtype.kind not in "iu"):
            raise fail(name, "a 1-D array of integer vertex ids", f"shape {arr.shape}, dtype {arr.dtype}")
    return np.asarray(np.isin(cv, rv), dtype=bool)


def support_target_mask(body: Body, points: ArrayLike, *, region: str = "support_target") -> BoolArray | None:
    """(n,) mask of the points whose nearest body vertex is in the body's ``region``.

    Parameters
    ----------
    body
        A body with ``vertices`` (n_vertices, 3) [m] and ``regions`` ``{name: vertex ids}`` (a
        :class:`~supportfem.bodies.torso.PregnantTorso` or its posed bodies: ``support_target``
        is Ω_s, the underside of the bulge).
    points
        (n, 3) points on the body [m], e.g. ``result.body_points``.
    region
        Name of the region (default ``"support_target"``).

    Returns
    -------
    (n,) bool, or ``None`` for a body without that region (then every node counts).
    """
    regions = getattr(body, "regions", None) or {}
    verts = getattr(body, "vertices", None)
    if not isinstance(region, str) or region not in regions or verts is None:
        return None
    pts = check_array(points, "points", shape=(None, 3))
    nearest_vertices = getattr(body, "nearest_vertices", None)
    if callable(nearest_vertices):
        nearest = np.asarray(nearest_vertices(pts))
    else:
        from scipy.spatial import cKDTree

        _, nearest = cKDTree(np.asarray(verts, dtype=float)).query(pts)
    return np.asarray(np.isin(nearest, np.asarray(regions[region])), dtype=bool)


def resolve_support_mask(result: WearingResult, support_mask: ArrayLike | str | None) -> BoolArray:
    """The support region ``Ω_s`` of ``result`` as an (n,) boolean mask.

    ``support_mask`` is an (n,) boolean array, ``None`` (every node) or the name of a region:
    one of ``result.node_regions`` (the body's regions the solve recorded), else one stored in
    ``result.info`` (module docstring for the convention).
    """
    n = len(result.pressure)
    if not isinstance(support_mask, str):
        return as_mask(support_mask, "support_mask", n)
    carried = getattr(result, "node_regions", None) or {}
    if support_mask in carried:
        return as_mask(carried[support_mask], f"node_regions[{support_mask!r}]", n)
    info: Mapping[str, Any] = result.info.extra
    node_regions = info.get("node_regions", {})
    if support_mask in node_regions:
        raw = np.asarray(node_regions[support_mask])
        if raw.dtype == np.bool_:
            return as_mask(raw, f"info['node_regions'][{support_mask!r}]", n)
        mask = np.zeros(n, dtype=bool)
        if raw.size and (raw.dtype.kind not in "iu" or raw.min() < 0 or raw.max() >= n):
            raise fail(f"info['node_regions'][{support_mask!r}]", f"node indices in [0, {n})", raw)
        mask[raw.astype(np.int64)] = True
        return mask
    body_regions = info.get("body_regions", {})
    if support_mask in body_regions and "closest_body_vertex" in info:
        cv = np.asarray(info["closest_body_vertex"])
        if cv.shape != (n,):
            raise fail("info['closest_body_vertex']", f"an array of shape ({n},)", f"shape {cv.shape}")
        return mask_from_body_region(cv, np.asarray(body_regions[support_mask]))
    known = sorted(set(carried) | set(node_regions) | (set(body_regions) if "closest_body_vertex" in info else set()))
    hint = "" if known else (" (this result carries no body regions: solve on a body with regions, e.g. a "
                             "PregnantTorso or its posed bodies, or pass an (n,) boolean mask)")
    raise fail("support_mask", "a boolean mask or one of the regions " + repr(known) + hint, support_mask)


def result_support_force(
    result: WearingResult, *, support_mask: ArrayLike | str | None, lift_direction: ArrayLike = UP
) -> float:
    """:func:`support_force` of a solved state over ``Ω_s`` [N] (pressure × current area)."""
    m = resolve_support_mask(result, support_mask)
    return support_force(result.pressure, result.current_area, result.normals, mask=m, lift_direction=lift_direction)


def support_force_consistency(
    result: WearingResult, *, support_mask: ArrayLike | str | None, lift_direction: ArrayLike = UP
) -> float:
    """``|F_sup(area form) − F_sup(nodal normal forces)|`` [N]; ~1e-12 for a consistent result.

    A solver whose pressure is ``p_i = (f_i·n_i) / a_i`` makes both forms agree to rounding.
    """
    m = resolve_support_mask(result, support_mask)
    d = lift_direction
    area_form = support_force(result.pressure, result.current_area, result.normals, mask=m, lift_direction=d)
    force_form = support_force_from_nodal_forces(result.contact_force, result.normals, mask=m, lift_direction=d)
    return abs(area_form - force_form)


# -- belt–skin kinematics ------------------------------------------------------------------
def skin_positions(body_points: ArrayLike, normals: ArrayLike, gap: ArrayLike) -> FloatArray:
    """(n, 3) positions of the indented skin under each node ``y_i − max(−g_i, 0) n_i`` [m].

    ``body_points`` (n, 3) closest points on the undeformed body surface [m], ``normals``
    (n, 3) outward normals, ``gap`` (n,) signed gap [m]. A node that sinks by ``δ = −g`` into
    the (penalty-modelled) tissue pushes the skin surface in by ``δ`` along ``−n``. Differencing
    this between two states gives the body-surface displacement *including* tissue indentation.
    """
    y = as_vectors(body_points, "body_points", None)
    n = y.shape[0]
    nrm = as_vectors(normals, "normals", n)
    g = as_nodal(gap, "gap", n)
    return np.asarray(y - np.maximum(-g, 0.0)[:, None] * nrm, dtype=np.float64)


def indentation_displacement(normals: ArrayLike, gap: ArrayLike) -> FloatArray:
    """(n, 3) skin displacement due to tissue indentation alone ``−max(−g_i, 0) n_i`` [m].

    The body-surface displacement of the contact points of a static state on a body that does
    not move: only the tissue is pushed in under the belt.
    """
    g = as_nodal(gap, "gap", None)
    nrm = as_vectors(normals, "normals", g.shape[0])
    return np.asarray(-np.maximum(-g, 0.0)[:, None] * nrm, dtype=np.float64)


def coordination_error(
    displacement_belt: ArrayLike, displacement_body: ArrayLike, *, mask: ArrayLike | None = None
) -> float:
    """Deformation coordination error ``Δ = mean_{i ∈ mask} |u_i^belt − u_i^body|`` [m].

    How far the belt's material points have moved relative to the skin under them: ``0`` when
    the belt follows the body surface (no rubbing, no relative shear). Arithmetic mean over the
    nodes of ``mask`` (the contact nodes); ``0.0`` for an empty mask.

    Parameters
    ----------
    displacement_belt
        (n, 3) belt displacement since donning [m].
    displacement_body
        (n, 3) displacement of the body-surface point under each node over the same interval,
        including tissue indentation [m] (see :func:`skin_positions`).
    mask
        (n,) boolean mask (contact nodes); ``None`` takes every node.
    """
    ub = as_vectors(displacement_belt, "displacement_belt", None)
    n = ub.shape[0]
    us = as_vectors(displacement_body, "displacement_body", n)
    m = as_mask(mask, "mask", n)
    if not m.any():
        return 0.0
    return float(np.mean(np.linalg.norm(ub[m] - us[m], axis=1)))


def mean_slip(slip: ArrayLike, *, mask: ArrayLike | None = None) -> float:
    """Belt–skin slip ``D = mean_{i ∈ mask} |s_i|`` [m]; ``0.0`` for an empty mask.

    ``slip`` (n,) accumulated tangential slip [m] (``WearingResult.slip``); arithmetic mean
    over the contact nodes.
    """
    s = as_nodal(slip, "slip", None)
    m = as_mask(mask, "mask", s.shape[0])
    return float(np.mean(np.abs(s[m]))) if m.any() else 0.0
