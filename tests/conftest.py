"""Test-suite configuration: the hypothesis profiles of the property-based tests.

``supportfem-ci`` (the default) keeps the fuzz tests (``tests/test_fuzz_*.py``) bounded for the
default suite: few examples per test, derandomized (the same examples on every run, so a CI
failure reproduces), a deadline per example, and no example database written into the tree.
``supportfem-fuzz`` runs many random examples for a long local fuzzing session (2000 per unit,
or ``SUPPORTFEM_HYPOTHESIS_EXAMPLES``):

    SUPPORTFEM_HYPOTHESIS_PROFILE=supportfem-fuzz python -m pytest tests/test_fuzz_*.py
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "supportfem-ci",
    max_examples=25,
    deadline=3000,  # [ms] per example: a hang or a runaway allocation fails the test
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
    print_blob=True,
)
settings.register_profile(
    "supportfem-fuzz",
    max_examples=int(os.environ.get("SUPPORTFEM_HYPOTHESIS_EXAMPLES", "2000")),
    deadline=10000,
    suppress_health_check=[HealthCheck.too_slow],
    print_blob=True,
)
settings.load_profile(os.environ.get("SUPPORTFEM_HYPOTHESIS_PROFILE", "supportfem-ci"))
