"""Files in and out: comparison tables and run records, VTU meshes, body scans, tensile records.

The readers and writers live next to the objects they build (a scan is read by
:mod:`supportfem.bodies.scans`, a tester's CSV by :mod:`supportfem.materials.csv_import`, a solved
state is saved by :meth:`~supportfem.solver.WearingResult.save`); this package holds the study's
tables (:mod:`~supportfem.io.tables`) and gathers the file functions in one place.
"""

from ..bodies.scans import read_body, write_body
from ..materials.curves import curve_from_csv
from .tables import COLUMNS, SUMMARY_METRICS, ComparisonTable, read_records, records_to_rows, write_vtu

__all__ = [
    "COLUMNS",
    "SUMMARY_METRICS",
    "ComparisonTable",
    "curve_from_csv",
    "read_body",
    "read_records",
    "records_to_rows",
    "write_body",
    "write_vtu",
]
