"""The bodies a belt is worn on: analytic verification bodies, triangulated meshes, scans, the pregnant torso.

* :mod:`~supportfem.bodies.analytic` — the :class:`Body` protocol, :class:`SurfaceQuery`, the
  analytic bodies (:class:`Cylinder`, :class:`EllipticCylinder`, :class:`Cone`) and rigid motions;
* :mod:`~supportfem.bodies.triangulated` — :class:`TriangulatedBody`, a closed triangle mesh with a
  smooth closest-point query (the engine is :mod:`supportfem.query`);
* :mod:`~supportfem.bodies.scans` — reading, writing, aligning and cutting regions of scanned bodies;
* :mod:`~supportfem.bodies.torso`, :mod:`~supportfem.bodies.growth` — the parametric pregnant torso and
  its growth over gestation;
* :mod:`~supportfem.bodies.posture`, :mod:`~supportfem.bodies.skeleton`,
  :mod:`~supportfem.bodies.sequences` — the joint angles of postures, the skeleton that poses a body,
  posture sequences (walking, a day);
* :mod:`~supportfem.bodies.population` — sampled subjects of a cohort.
"""

from . import growth
from .analytic import Body, Cone, Cylinder, EllipticCylinder, RigidlyMovedBody, SurfaceQuery, ellipse_perimeter
from .population import SubjectParameters, sample_population
from .posture import PostureState, gait_state, posture_state
from .scans import align_scan, define_region, principal_axes, read_body, write_body
from .sequences import PostureSequence
from .skeleton import Skeleton
from .torso import PregnantTorso
from .triangulated import TriangulatedBody, merge_vertices

__all__ = [
    "Body",
    "Cone",
    "Cylinder",
    "EllipticCylinder",
    "PostureSequence",
    "PostureState",
    "PregnantTorso",
    "RigidlyMovedBody",
    "Skeleton",
    "SubjectParameters",
    "SurfaceQuery",
    "TriangulatedBody",
    "align_scan",
    "define_region",
    "ellipse_perimeter",
    "gait_state",
    "growth",
    "merge_vertices",
    "posture_state",
    "principal_axes",
    "read_body",
    "sample_population",
    "write_body",
]
