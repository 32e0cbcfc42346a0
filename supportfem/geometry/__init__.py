"""Deprecated: the 0.1 ``supportfem.geometry`` package, split into :mod:`supportfem.bodies`, :mod:`supportfem.design`
and :mod:`supportfem.query`.

Every name it exported still resolves here, with a :class:`DeprecationWarning` naming its new home
(``supportfem.geometry.PregnantTorso`` is :class:`supportfem.bodies.PregnantTorso`, ``BeltPattern`` is
:class:`supportfem.design.BeltPattern`, ...). Its submodules (``supportfem.geometry.torso``, ...) are
gone: import from the new packages (the table in ``docs/architecture.md``). Nothing is imported
until a name is asked for, so this module is no part of the layer order.
"""

from __future__ import annotations

import importlib
import warnings
from typing import Any

#: old name -> the module that now holds it
_NEW_HOME: dict[str, str] = {
    **{name: "supportfem.bodies" for name in (
        "Body", "Cone", "Cylinder", "EllipticCylinder", "PostureSequence", "PostureState", "PregnantTorso",
        "RigidlyMovedBody", "Skeleton", "SubjectParameters", "SurfaceQuery", "TriangulatedBody", "align_scan",
        "define_region", "ellipse_perimeter", "gait_state", "growth", "merge_vertices", "posture_state",
        "principal_axes", "read_body", "sample_population", "write_body")},
    **{name: "supportfem.design" for name in ("Band", "BeltPattern", "PatternMesh", "Placement", "pattern_length_for")},
}

__all__ = sorted(_NEW_HOME)


def __getattr__(name: str) -> Any:
    """The object ``name`` from its new module, with a :class:`DeprecationWarning` saying where it lives now."""
    home = _NEW_HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'supportfem.geometry' has no attribute {name!r}")
    warnings.warn(
        f"supportfem.geometry.{name} moved to {home}.{name}; supportfem.geometry will be removed in a later "
        "release.", DeprecationWarning, stacklevel=2)
    return getattr(importlib.import_module(home), name)


def __dir__() -> list[str]:
    return list(__all__)
