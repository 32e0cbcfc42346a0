"""Studies: wearing competing designs on bodies in postures, in parallel, journalled.

* :mod:`~supportfem.study.compare` — :func:`compare_schemes`, :func:`compare_population`,
  :func:`default_designs`;
* :mod:`~supportfem.study.executors` — one solve as a picklable :class:`StudyTask`
  (:func:`run_task`), the executors that run them (:class:`SerialExecutor`, :func:`process_pool`,
  :func:`dask_executor`);
* :mod:`~supportfem.study.settings` — the settings that key a study's journal.
"""

from ..metrics.support import support_target_mask
from .compare import DEFAULT_POSTURES, compare_population, compare_schemes, default_designs
from .executors import (
    SerialExecutor,
    StudyTask,
    close_executor,
    dask_executor,
    process_pool,
    run_task,
    state_file_stem,
)

__all__ = [
    "DEFAULT_POSTURES",
    "SerialExecutor",
    "StudyTask",
    "close_executor",
    "compare_population",
    "compare_schemes",
    "dask_executor",
    "default_designs",
    "process_pool",
    "run_task",
    "state_file_stem",
    "support_target_mask",
]
