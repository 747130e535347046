"""Where a sheet's cells render: `local` (this process, or spawn worker processes on this machine) or `dask`
(the workers of a Dask cluster, on any number of machines; docs/dask.md). The sheet's figures are computed
on this machine, in spawn processes without Blender (`map_in_processes`: FLIP holds the GIL).

Both have one method, render(tasks, needs_blender), that cells.run calls: it takes the cells still to render
by content key and yields (key, Outcome) as each finishes, in any order. cells.run writes each into the
sheet's cache under its key (Cache.put, atomic), here, on the machine that builds the sheet: a worker
writes no file, so the machines need not share a filesystem, and a worker that dies leaves nothing behind.

Dask is an optional extra (requirements-dask.txt, `make dask`): it is imported only when a Dask executor is
made. A Dask worker loads bpy and the add-on once, when it starts (samples/dask_worker.py calls
setup_worker), or when the client connects and ships it the add-on (shipping_plugin: a plain `dask worker`
with bpy installed), and renders one cell at a time. A worker that dies while it renders a cell: the scheduler
gives the cell to another worker (up to its `allowed-failures`, 3 by default, then the cell fails with
KilledWorker), and the outcome says how many times that happened (Outcome.retries).
"""

from __future__ import annotations

import contextlib
import ctypes
import io
import json
import logging
import os
import pickle
import signal
import sys
import zipfile
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import get_context
from typing import Any

from ..core import interrupt
from ..renderers.registry import RENDERERS
from . import cells

EXECUTORS = ("local", "dask")
INSTALL = "pip install -r requirements-dask.txt (or: make dask)"
CONNECT_TIMEOUT = 3.0  # seconds to reach the scheduler: a wrong address fails fast (loopback connects in ms)
WORKERS_TIMEOUT = 60.0  # seconds to wait for a first worker on a scheduler that has none
log = logging.getLogger("illumination_lab.worker")


class ExecutorError(Exception):
    """An executor that cannot start: one line for the user (the CLI exits 2)."""


class Local:
    """The cells in this process (jobs 1, one cell, or where bpy workers cannot start: cells.serial_reason),
    else in `jobs` spawn worker processes, one bpy each (imported and set up once per worker), which die
    with the sheet: killed on Ctrl-C or any exception here, and on Linux however the sheet dies."""

    name = "local"

    def __init__(self, jobs: int):
        self.jobs = jobs

    def render(self, tasks: dict[str, cells.Task], needs_blender: bool) -> Iterator[tuple[str, cells.Outcome]]:
        if self.jobs <= 1 or len(tasks) <= 1 or cells.serial_reason():
            if needs_blender:
                interrupt.blender_calls()  # Blender may call any frame from here on: a signal is recorded only
                cells.prepare_blender()
            for key, task in tasks.items():
                yield key, cells.render(task)
            return
        workers = min(self.jobs, len(tasks))
        with processes(workers, needs_blender, max(1, (os.cpu_count() or 1) // workers)) as pool:
            with _sigint_blocked():  # the workers spawn at submit and inherit the mask: Ctrl-C is the sheet's
                futures = {pool.submit(cells.render, task): key for key, task in tasks.items()}
            for future in finished(futures):
                try:
                    outcome = future.result()
                except BrokenProcessPool as err:  # a worker died (a crash in Blender): its cells fail, not the sheet
                    outcome = cells.Outcome(None, error=f"worker process died: {cells.one_line(err)}")
                yield futures[future], outcome


@contextlib.contextmanager
def processes(workers: int, needs_blender: bool = False, threads: int = 1) -> Iterator[ProcessPoolExecutor]:
    """A pool of `workers` spawn processes, Blender loaded in each where `needs_blender`, that die with the
    sheet: killed on Ctrl-C, SystemExit (core.exr's SIGTERM), the caller gone or any exception here."""
    pool = ProcessPoolExecutor(workers, get_context("spawn"), _init_worker, (os.getpid(), needs_blender, threads))
    try:
        yield pool
    except BaseException:
        killed = list(pool._processes.values())
        for process in killed:  # Python 3.14 has pool.kill_workers()
            process.kill()
        for process in killed:
            process.join()
        # A worker killed while it sent a result leaves the pool's reader waiting for the rest, for ever, while
        # any writer is open (1 sheet in about 20 sent SIGTERM hung in shutdown): ours is the last, closed here
        pool._result_queue._writer.close()
        raise
    finally:
        pool.shutdown(cancel_futures=True)


def map_in_processes(fn: Callable, jobs: list[tuple], workers: int, meanwhile: Callable[[], None]) -> list:
    """[fn(*args) for args in jobs], in `workers` spawn processes without Blender where that can help (fn
    holds the GIL: FLIP), with meanwhile() run here as they compute; else all here. The same values either
    way: fn is a function of its arguments alone."""
    workers = min(workers, len(jobs))
    if workers <= 1 or cells.serial_reason():
        meanwhile()
        return [fn(*args) for args in jobs]
    with processes(workers) as pool:
        with _sigint_blocked():
            futures = [pool.submit(fn, *args) for args in jobs]
        meanwhile()
        for _ in finished(futures):  # a signal is raised between the waits
            pass
        return [future.result() for future in futures]


POLL = 0.1  # s: how often the wait for the workers looks for a signal recorded meanwhile


def finished(futures) -> Iterator:
    """Each future as it finishes. The wait is in steps of POLL, and a signal recorded meanwhile is raised
    between them (interrupt.check), never inside one: raised inside the pool's shared locks it could leave
    one held, and then the pool's shutdown waited for ever (1 in 3 sheets sent SIGTERM did)."""
    pending = set(futures)
    with interrupt.deferred():
        while pending:
            done, pending = wait(pending, timeout=POLL, return_when=FIRST_COMPLETED)
            interrupt.check()
            yield from done


@contextlib.contextmanager
def _sigint_blocked():
    """SIGINT held off in this thread (delivered at the end), and blocked in the processes it starts: a
    terminal's Ctrl-C goes to the whole process group, and the sheet, not each worker, answers it."""
    saved = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, saved)


PR_SET_PDEATHSIG = 1  # linux/prctl.h


def _init_worker(parent: int, needs_blender: bool, threads: int) -> None:
    """In a worker, first: it dies with the sheet (Linux: SIGKILL when its parent dies, however it dies; a
    parent that died before this line is seen by its pid), then Blender loaded."""
    if sys.platform == "linux":
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    if os.getppid() != parent:
        os._exit(1)
    if needs_blender:
        cells.prepare_blender(threads)


class Dask:
    """The cells on the workers of the Dask scheduler at `address`, each submitted under its content key."""

    name = "dask"

    def __init__(self, address: str, connect_timeout: float = CONNECT_TIMEOUT):
        try:
            import distributed
        except ImportError:
            raise ExecutorError(f"--executor dask needs Dask, an optional extra: {INSTALL}") from None
        self.address = address
        try:  # a malformed address, an unknown scheme or host fail here, before a Client exists
            resolved = distributed.comm.resolve_address(address)
            self.client = distributed.Client(resolved, timeout=connect_timeout, set_as_default=False)
        except (OSError, ValueError) as err:  # refused or timed out (OSError), malformed (ValueError)
            raise ExecutorError(f"cannot reach the Dask scheduler at {address}: {cells.one_line(err)}") from None
        try:
            self.client.wait_for_workers(1, timeout=WORKERS_TIMEOUT)
        except TimeoutError:
            self.client.close()
            raise ExecutorError(
                f"no worker joined the Dask scheduler at {address} in {WORKERS_TIMEOUT:.0f} s (docs/dask.md)"
            ) from None
        try:  # idempotent: a worker that has the add-on (from --preload dask_worker, or an earlier sheet) keeps it
            self.client.register_plugin(shipping_plugin(addon_archive(), cells.PACKAGE), name=cells.PACKAGE)
        except Exception as err:  # a worker without bpy, or with more than one thread: refuse before any work
            self.close()
            raise ExecutorError(
                f"a worker of the Dask scheduler at {address} cannot render cells: {cells.one_line(err)}"
            ) from None
        self.workers = len(self.client.scheduler_info()["workers"])

    def close(self) -> None:
        if self.client.status != "running":  # the scheduler is gone (lost): closing it would log tracebacks
            logging.getLogger("distributed.client").setLevel(logging.CRITICAL)
        self.client.close()

    def map(self, fn: Callable, jobs: dict[str, tuple], prefix: str) -> Iterator[tuple[str, Any, int]]:
        """fn(*args) for each key's args on the cluster, submitted as the Dask key PREFIX-KEY: (key, its value
        or the exception it raised, how many times a worker died while running it) as each finishes."""
        import distributed

        def deaths_while_running(key: str, dask_scheduler=None) -> int:
            """On the scheduler (a local function, so it travels by value: the scheduler needs no add-on):
            how many workers died while running `key` (its TaskState.suspicious)."""
            ts = dask_scheduler.tasks.get(key)
            return 0 if ts is None else ts.suspicious

        def call(payload: bytes):
            """On a worker: fn(*args), unpickled there. The scheduler unpickles what it is given, so it gets
            this local function (by value) and bytes, and needs neither the add-on nor bpy."""
            import pickle

            fn, args = pickle.loads(payload)
            return fn(*args)

        keys = list(jobs)
        payloads = [pickle.dumps((fn, jobs[key])) for key in keys]
        # One batch: a group of more tasks than twice the cluster's threads is queued on the scheduler, which
        # then hands a worker a cell only when it has a free thread, rather than spreading all out at once.
        submitted = self.client.map(call, payloads, key=[f"{prefix}-{key}" for key in keys])
        futures = dict(zip(submitted, keys, strict=True))
        for future in distributed.as_completed(futures, loop=self.client.loop):
            key = futures.pop(future)
            try:
                value = future.result()
            except Exception as err:  # KilledWorker: a cell that killed every worker it ran on
                if self.client.status != "running":
                    raise self.lost(err) from None
                value = err
            try:
                retries = self.client.run_on_scheduler(deaths_while_running, future.key)
            except OSError as err:
                raise self.lost(err) from None
            future.release()
            yield key, value, retries

    def lost(self, err: BaseException) -> ExecutorError:
        return ExecutorError(
            f"lost the Dask scheduler at {self.address} ({cells.one_line(err)}); the cells that came back are in "
            "the cache (unless --no-cache), so the same command renders only the rest"
        )

    def render(self, tasks: dict[str, cells.Task], needs_blender: bool) -> Iterator[tuple[str, cells.Outcome]]:
        versions = {"code": cells.code_version(), "blender": cells.blender_version()}
        jobs = {key: (task, versions) for key, task in tasks.items()}
        for key, value, retries in self.map(render_on_worker, jobs, "cell"):
            outcome = value if isinstance(value, cells.Outcome) else cells.Outcome(None, error=cells.one_line(value))
            outcome.retries = retries
            yield key, outcome

    def describe(self) -> dict:
        """For the sheet's JSON."""
        return {"name": self.name, "scheduler": self.address, "workers": self.workers}


def addon_archive() -> bytes:
    """The add-on as a zip: its top-level files and every file of its subpackages (sources, the OSL shader),
    exactly the bytes here, so a worker's cells.code_version is this one's."""
    root = cells.ROOT
    packages = [path.parent for path in sorted(root.glob("*/__init__.py"))]
    files = [root / "__init__.py", root / "blender_manifest.toml"]
    files += [
        f for package in packages for f in sorted(package.rglob("*")) if f.is_file() and "__pycache__" not in f.parts
    ]
    archive = io.BytesIO()
    with zipfile.ZipFile(archive, "w", zipfile.ZIP_DEFLATED) as z:
        for path in files:
            z.write(path, path.relative_to(root).as_posix())
    return archive.getvalue()


def shipping_plugin(archive: bytes, package: str):
    """A Dask worker plugin that gives a plain `dask worker` (bpy installed, no --preload) the add-on from the
    client: on each worker, now and when it joins later, the archive unpacked into the worker's scratch folder
    and imported as `package`, then setup_worker. A worker that has it already is left as it is. Defined here,
    a local class, so it travels by value (cloudpickle): the worker cannot import this module yet."""
    import distributed

    class ShipAddon(distributed.WorkerPlugin):
        def setup(self, worker):
            import importlib
            import importlib.util
            import io
            import sys
            import zipfile
            from pathlib import Path

            if package in sys.modules:
                return
            folder = Path(worker.local_directory) / package
            zipfile.ZipFile(io.BytesIO(archive)).extractall(folder)
            init = folder / "__init__.py"
            spec = importlib.util.spec_from_file_location(package, init, submodule_search_locations=[str(folder)])
            module = importlib.util.module_from_spec(spec)
            sys.modules[package] = module
            try:
                spec.loader.exec_module(module)
                importlib.import_module(f"{package}.sheets.executors").setup_worker(worker)
            except BaseException:  # so that another sheet tries afresh, and refuses again
                for name in [name for name in sys.modules if name.partition(".")[0] == package]:
                    del sys.modules[name]
                raise

    return ShipAddon()


def make(name: str, jobs: int, scheduler: str | None) -> Local | Dask:
    """The executor the command line names, or ExecutorError."""
    return Dask(scheduler) if name == "dask" else Local(jobs)


def setup_worker(worker, render_threads: int = 0) -> None:
    """In a Dask worker, once, before it takes a cell: Blender and the add-on loaded (samples/dask_worker.py).
    `render_threads` caps Cycles' threads per render (0: every core, Blender's default)."""
    if worker.state.nthreads != 1:
        raise ExecutorError(
            f"a worker renders one cell at a time (bpy is one scene per process): start it with --nthreads 1, "
            f"not {worker.state.nthreads}; --nworkers N gives N of them"
        )
    if not log.handlers:  # Dask configures its own loggers only; this one says which cell the worker renders
        handler = logging.StreamHandler()
        handler.setFormatter(logging.Formatter("%(asctime)s - %(name)s - %(levelname)s - %(message)s"))
        log.addHandler(handler)
        log.setLevel(logging.INFO)
        log.propagate = False
    cells.prepare_blender(render_threads)
    log.info("worker %s ready: Blender %s, code %s", worker.address, cells.blender_version(), cells.code_version()[:12])


def log_work(what: str) -> str:
    """On a Dask worker: one line in its log saying what it starts rendering; the worker's address."""
    import distributed

    address = distributed.get_worker().address
    log.info("worker %s rendering %s", address, what)
    return address


def render_on_worker(task: cells.Task, versions: dict) -> cells.Outcome:
    """On a Dask worker: one cell, after checking that this worker runs what the client keyed it with."""
    address = log_work(f"cell {task.key[:16]} ({task.label or task.renderer})")
    mine = {"code": cells.code_version(), "blender": cells.blender_version()}
    if not RENDERERS[task.renderer].needs_blender:
        mine["blender"] = versions["blender"]  # a numpy cell's pixels do not depend on the Blender version
    if mine != versions:
        theirs = json.dumps({k: (v or "none")[:12] for k, v in mine.items()})
        ours = json.dumps({k: (v or "none")[:12] for k, v in versions.items()})
        error = f"worker {address} runs {theirs}, the sheet keys its cells with {ours}: install the same everywhere"
        return cells.Outcome(None, error=error, worker=address)
    outcome = cells.render(task)
    outcome.worker = address
    return outcome
