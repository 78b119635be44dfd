"""What-if studies: sweeps of many runs, a resumable result store, and reports.

`load_study` reads a study file, `run_study` runs what a `ResultStore` does not hold yet on local
worker processes or a Dask cluster, and `factory-sim report` summarises the store. `sweep` runs
a sweep of any callable from Python on the same store.
"""

from .execute import StudyError, StudyProgress, run_study
from .spec import Run, Study, load_study
from .store import ResultStore, StoreError
from .sweeps import RunsFailed, sweep

__all__ = ["ResultStore", "Run", "RunsFailed", "StoreError", "Study", "StudyError",
           "StudyProgress", "load_study", "run_study", "sweep"]
