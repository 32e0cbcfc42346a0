"""supportfem: maternity support belts as compression-free membranes in contact with a pregnant body.

The package is a set of small typed modules, one folder per layer:

* :mod:`supportfem.materials` — tensile curves, compression-free membrane laws, contact and
  soft-tissue laws, graded elastic fields, the fabric library;
* :mod:`supportfem.query` — the closest-point query engine of triangle meshes (internal);
* :mod:`supportfem.bodies` — analytic and triangulated bodies, the parametric pregnant torso,
  postures, scans, sampled populations;
* :mod:`supportfem.design` — the belt pattern and its mesh, design zones, placement, belt designs,
  the four reference schemes, manufacturing limits;
* :mod:`supportfem.solver` — the membrane–contact Newton solver (:func:`solve_wearing`);
* :mod:`supportfem.metrics` — pressure, support and comfort metrics;
* :mod:`supportfem.study`, :mod:`supportfem.io` — comparisons over bodies and postures, tables and files.

The layers and what flows between them are drawn in ``docs/architecture.md``.

Importing the package has no side effects: nothing is printed, no global state is changed.
"""

from ._version import __version__
from .bodies import (
    Body,
    Cone,
    Cylinder,
    EllipticCylinder,
    PostureSequence,
    PostureState,
    PregnantTorso,
    SurfaceQuery,
    TriangulatedBody,
    posture_state,
    read_body,
    sample_population,
    write_body,
)
from .design import (
    Band,
    BeltDesign,
    BeltPattern,
    ManufacturingLimits,
    PatternMesh,
    Placement,
    manufacturing_complexity,
    reference_schemes,
)
from .errors import (
    ConvergenceError,
    ExtrapolationWarning,
    InvalidInputError,
    JournalMismatchError,
    MeshReadError,
    MissingDependencyError,
    NonFiniteError,
    PerformanceWarning,
    SupportFemError,
    SupportFemWarning,
    UnknownNameError,
)
from .journal import Journal
from .materials import (
    FABRICS,
    ElasticField,
    Fabric,
    IsotropicCurveLaw,
    MembraneLaw,
    NormalContactLaw,
    OrthotropicCurveLaw,
    PenaltyContact,
    SoftTissueContact,
    TensileCurve,
    fit_closed_form,
    library_fabric,
    simulate_strip_test,
)
from .metrics import ComfortParameters, frame_metrics, zone_metrics
from .motion import MotionResult, solve_motion
from .solver import (
    Clamp,
    EndLoad,
    Inertia,
    LoadPath,
    SolveInfo,
    WearingOptions,
    WearingPhysics,
    WearingProblem,
    WearingResult,
    solve_wearing,
)

__all__ = [
    "FABRICS",
    "Band",
    "BeltDesign",
    "BeltPattern",
    "Body",
    "Clamp",
    "ComfortParameters",
    "Cone",
    "ConvergenceError",
    "Cylinder",
    "ElasticField",
    "EllipticCylinder",
    "EndLoad",
    "ExtrapolationWarning",
    "Fabric",
    "Inertia",
    "InvalidInputError",
    "IsotropicCurveLaw",
    "Journal",
    "JournalMismatchError",
    "LoadPath",
    "ManufacturingLimits",
    "MembraneLaw",
    "MeshReadError",
    "MissingDependencyError",
    "MotionResult",
    "NonFiniteError",
    "NormalContactLaw",
    "OrthotropicCurveLaw",
    "PatternMesh",
    "PenaltyContact",
    "PerformanceWarning",
    "Placement",
    "PostureSequence",
    "PostureState",
    "PregnantTorso",
    "SoftTissueContact",
    "SolveInfo",
    "SupportFemError",
    "SupportFemWarning",
    "SurfaceQuery",
    "TensileCurve",
    "TriangulatedBody",
    "UnknownNameError",
    "WearingOptions",
    "WearingPhysics",
    "WearingProblem",
    "WearingResult",
    "__version__",
    "fit_closed_form",
    "frame_metrics",
    "library_fabric",
    "manufacturing_complexity",
    "posture_state",
    "read_body",
    "reference_schemes",
    "sample_population",
    "simulate_strip_test",
    "solve_motion",
    "solve_wearing",
    "write_body",
    "zone_metrics",
]
