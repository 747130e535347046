"""The preload of the Dask worker that tests/test_dask.py kills, loaded after samples/dask_worker.py: the
worker logs the cell it starts, as every worker does, and then never finishes it, so the test kills it in
the middle of a cell however fast the machine renders."""

import threading

from illumination_lab.sheets import cells


def dask_setup(worker):
    cells.render = lambda task: threading.Event().wait()
