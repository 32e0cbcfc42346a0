"""Fabric mechanics: tensile curves, membrane laws, contact laws, graded fields, a fabric library."""

from .contact_law import NormalContactLaw, PenaltyContact
from .curves import TensileCurve, curve_from_arrays, curve_from_csv, log_poisson_ratio
from .elastic_field import ElasticField
from .fabric import Fabric
from .fitting import ClosedFormCurve, FitBoundWarning, FitResult, fit_closed_form
from .graded import GradedFabricLaw
from .library import FABRIC_NAMES, FABRICS, library_fabric
from .membrane import SLACK, TAUT, WRINKLED, IsotropicCurveLaw, MembraneLaw
from .orthotropic import OrthotropicCurveLaw
from .strip_test import StripTest, simulate_strip_test
from .tissue import SoftTissueContact

__all__ = [
    "FABRICS",
    "FABRIC_NAMES",
    "SLACK",
    "TAUT",
    "WRINKLED",
    "ClosedFormCurve",
    "ElasticField",
    "Fabric",
    "FitBoundWarning",
    "FitResult",
    "GradedFabricLaw",
    "IsotropicCurveLaw",
    "MembraneLaw",
    "NormalContactLaw",
    "OrthotropicCurveLaw",
    "PenaltyContact",
    "SoftTissueContact",
    "StripTest",
    "TensileCurve",
    "curve_from_arrays",
    "curve_from_csv",
    "fit_closed_form",
    "library_fabric",
    "log_poisson_ratio",
    "simulate_strip_test",
]
