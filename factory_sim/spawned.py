"""A process that multiprocessing spawns for factory-sim leaves Ctrl-C to its parent.

Ctrl-C signals the terminal's whole process group. The parent ends its workers itself
(`study --dask local` closes its cluster, which ends the Dask worker processes), so a worker
that took the signal too would only die printing some 30 lines of traceback. This module is
imported first by a spawned worker: by the `factory-sim` command's module, which the worker runs
again before anything else, and by Dask as each worker of a local cluster starts (its preload).
By then multiprocessing has named the process after the worker it is to be.
"""

import multiprocessing
import signal

if multiprocessing.current_process().name != "MainProcess":
    signal.signal(signal.SIGINT, signal.SIG_IGN)
