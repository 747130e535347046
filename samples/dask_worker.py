"""The preload of a Dask worker that renders sheet cells and benchmark references (docs/dask.md): this
checkout's add-on and Blender loaded once, when the worker starts, before it takes any work.

    PYTHONPATH=CHECKOUT/samples dask worker tcp://SCHEDULER:8786 --nthreads 1 --preload dask_worker \\
        [--render-threads N]

Optional: a plain `dask worker` gets the add-on from the client (executors.shipping_plugin), and loads
Blender then; this preload loads it before the worker joins, and is what the benchmark's references need.
By module name on PYTHONPATH: Dask copies a preload given as a file path elsewhere, and this module finds
the add-on beside itself. --render-threads caps Cycles' threads per render (default: every core), for
several workers on one machine.
"""

import click

import lab

lab.load()  # the add-on as `illumination_lab`: the cells the client sends name its modules
from illumination_lab.sheets import executors  # noqa: E402


@click.command()
@click.option("--render-threads", type=int, default=0, help="Cycles threads per render (default 0: every core)")
def dask_setup(worker, render_threads):
    try:
        executors.setup_worker(worker, render_threads)
    except Exception as err:  # Dask would log it and start the worker anyway, without Blender: stop it instead
        raise SystemExit(f"dask_worker: this worker cannot render cells: {executors.cells.one_line(err)}") from None
