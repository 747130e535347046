"""The Dask executor (sheets/executors.py, docs/dask.md) on a real cluster on loopback: `dask scheduler` and
`dask worker` processes, the workers preloading samples/dask_worker.py (bpy and the add-on, once each).

Skipped where Dask is not installed (the default .venv); `make test-dask` installs the extra and runs them.
Small sweeps (64 x 32, 6 cells): the machine has 2 cores.
"""

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

distributed = pytest.importorskip(
    "distributed", reason="Dask is not installed (an optional extra): `make test-dask` installs it and runs these"
)

from illumination_lab.core import exr, presets  # noqa: E402
from illumination_lab.renderers.registry import mitsuba_missing  # noqa: E402
from illumination_lab.sheets import cells, executors  # noqa: E402

pytestmark = pytest.mark.dask
ROOT = Path(__file__).resolve().parents[1]
SHEETS = ROOT / "samples" / "sheets.py"
BENCH = ROOT / "samples" / "bench_render.py"
SWEEP = ["sweep", "--sweep", "n=1,5,20", "--size", "64", "32"]  # nodes and reference columns: 6 cells
PYTHONPATH = os.pathsep.join([str(ROOT / "samples"), str(ROOT / "tests" / "scripts")])  # dask_worker, dask_stuck


class Cluster:
    """A scheduler and workers as subprocesses, each logging to a file in `folder`."""

    def __init__(self, folder: Path):
        self.folder, self.processes = folder, {}
        # One cell per worker at a time (Dask's default hands a 1-thread worker 2), so that the cell the
        # killed worker was rendering is the only one it held.
        env = {"DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION": "1.0"}
        args = ["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard"]
        self.start("scheduler", [*args, "--scheduler-file", str(folder / "scheduler.json")], env)
        deadline = time.monotonic() + 60
        while not (folder / "scheduler.json").is_file():
            assert time.monotonic() < deadline and self.processes["scheduler"].poll() is None, self.log("scheduler")
            time.sleep(0.05)
        time.sleep(0.1)  # the file is written whole, but give the writer its close
        self.address = json.loads((folder / "scheduler.json").read_text())["address"]

    def start(self, name: str, args: list[str], env: dict | None = None, cwd: Path | None = None) -> None:
        log = (self.folder / f"{name}.log").open("w")
        environ = {**os.environ, "PYTHONPATH": PYTHONPATH, **(env or {})}
        command = [sys.executable, "-m", "dask", *args]
        self.processes[name] = subprocess.Popen(
            command, stdout=log, stderr=subprocess.STDOUT, env=environ, cwd=cwd or self.folder
        )

    def worker(self, name: str, *preloads: str, plain: bool = False, nthreads: int = 1) -> None:
        """A worker with Blender warm (samples/dask_worker.py), and `preloads` after it; `plain`: without
        samples/dask_worker.py, and nothing of the add-on on its path. No nanny: a worker killed stays
        dead, so its cell must go to another one."""
        preloads = preloads if plain else ("dask_worker", *preloads)
        extra = [arg for p in preloads for arg in ("--preload", p)]
        local = self.folder / f"{name}-space"  # its working directory too: anything it writes lands here
        local.mkdir()
        args = ["worker", self.address, "--nthreads", str(nthreads), "--no-nanny", "--name", name]
        env = {"PYTHONPATH": str(ROOT / "tests" / "scripts")} if plain else None  # the tests' preloads only
        self.start(name, [*args, "--local-directory", str(local), *extra], env, cwd=local)

    def wait_for_workers(self, n: int) -> None:
        with distributed.Client(self.address, timeout=30) as client:
            client.wait_for_workers(n, timeout=120)

    def log(self, name: str) -> str:
        return (self.folder / f"{name}.log").read_text()

    def close(self) -> None:
        """The workers, then the scheduler: each gets SIGTERM, and SIGKILL after 15 s."""
        for name, p in [*((n, p) for n, p in self.processes.items() if n != "scheduler"), ("", None)]:
            p = p or self.processes["scheduler"]
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(timeout=15)
                except subprocess.TimeoutExpired:
                    print(f"{name or 'scheduler'} did not stop on SIGTERM in 15 s: killed")
                    p.kill()
                    p.wait()


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A scheduler and one steady worker; a test may add more."""
    c = Cluster(tmp_path_factory.mktemp("cluster"))
    try:
        c.worker("steady")
        c.wait_for_workers(1)
        yield c
    finally:
        c.close()


def run(script: Path, *args, timeout=300) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(script), *map(str, args)], capture_output=True, text=True, timeout=timeout
    )


def test_a_sweep_on_two_workers_one_killed_mid_cell_equals_the_local_sheet(cluster, tmp_path):
    # The same sweep on this machine, one process: what the cluster must give.
    local = run(SHEETS, *SWEEP, "--jobs", "1", "--out", tmp_path / "local")
    assert local.returncode == 0, local.stderr
    cluster.worker("doomed", "dask_stuck")  # starts its first cell and never finishes it
    cluster.wait_for_workers(2)
    argv = [*SWEEP, "--out", tmp_path / "dask", "--executor", "dask", "--scheduler", cluster.address]
    sheet = subprocess.Popen([sys.executable, str(SHEETS), *map(str, argv)], stdout=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while "rendering cell" not in cluster.log("doomed"):
        assert time.monotonic() < deadline and sheet.poll() is None, "the doomed worker never started a cell"
        time.sleep(0.05)
    cluster.processes["doomed"].kill()  # SIGKILL, in the middle of its cell
    out, _ = sheet.communicate(timeout=300)
    assert sheet.returncode == 0, out

    # Worker logs: one line per cell, with its key and its row and column.
    stuck = [line for line in cluster.log("doomed").splitlines() if "rendering cell" in line]
    assert len(stuck) == 1 and stuck[0].endswith(")")
    short, label = stuck[0].split("rendering cell ")[1].split(" ", 1)
    record = json.loads((tmp_path / "dask" / "sweep-rgb-n.json").read_text())
    steady = cluster.log("steady")
    for c in record["cells"]:
        row = record["rows"][c["row"]]["id"]
        assert f"rendering cell {c['key'][:16]} ({row} / {c['renderer']})" in steady

    # The retry: in the sheet's JSON and on the progress line; the cell rendered by the other worker.
    (retried,) = record["executor"]["retried"]
    assert retried["key"].startswith(short) and retried["retries"] == 1
    (cell,) = [c for c in record["cells"] if c["key"] == retried["key"]]
    assert cell["retries"] == 1 and cell["worker"].startswith("tcp://") and cell["worker"] in steady
    assert sum(c["retries"] for c in record["cells"]) == 1
    (line,) = [line for line in out.splitlines() if "retried" in line and line.startswith("[")]
    assert f"{label[1:-1]}: " in line and "(retried: its worker died once; rendered by tcp://" in line
    assert "1 retried" in out

    # Pixel for pixel the local sheet: its EXR, and every cell's render.
    mine = json.loads((tmp_path / "local" / "sweep-rgb-n.json").read_text())
    assert mine["command"] == record["command"].replace("/dask", "/local")  # --executor, --scheduler left out
    np.testing.assert_array_equal(
        exr.read(tmp_path / "dask" / "sweep-rgb-n.exr"), exr.read(tmp_path / "local" / "sweep-rgb-n.exr")
    )
    assert [c["key"] for c in record["cells"]] == [c["key"] for c in mine["cells"]]
    for a, b in zip(record["cells"], mine["cells"], strict=True):
        rgba = exr.read(tmp_path / "dask" / a["render"])
        np.testing.assert_array_equal(rgba, exr.read(tmp_path / "local" / b["render"]))
        # ...and each came back into this machine's cache under its own key.
        np.testing.assert_array_equal(exr.read(tmp_path / "dask" / "cache" / f"{a['key']}.exr"), rgba)
    assert record["comparisons"] == mine["comparisons"]

    # No partial file anywhere, and the workers wrote no render (no shared filesystem needed).
    assert [p for p in tmp_path.rglob("*") if exr.TEMPORARY.match(p.name)] == []
    assert [p for p in cluster.folder.rglob("*") if p.suffix in (".exr", ".json") and p.name != "scheduler.json"] == []

    # A rerun on this machine reads every cell from the cache the cluster filled, and gives the same sheet.
    again = run(SHEETS, *SWEEP, "--jobs", "1", "--out", tmp_path / "dask")
    assert again.returncode == 0 and "6 cells: 6 from the cache" in again.stdout, again.stdout
    np.testing.assert_array_equal(
        exr.read(tmp_path / "dask" / "sweep-rgb-n.exr"), exr.read(tmp_path / "local" / "sweep-rgb-n.exr")
    )


@pytest.mark.mitsuba
@pytest.mark.skipif(mitsuba_missing() is not None, reason="Mitsuba is not installed: `make test-mitsuba`")
def test_the_renderers_sheet_with_mitsuba_on_the_cluster_equals_the_local_sheet(cluster, tmp_path):
    """Cycles and Mitsuba stopped by noise on a worker (its seeds fixed by the round) give this machine's
    sheet pixel for pixel: the Mitsuba renderers go where the registry goes."""
    argv = ["renderers", "--preset", "diffuse-kd", "--size", "64", "32", "--no-cache"]
    local = run(SHEETS, *argv, "--jobs", "1", "--out", tmp_path / "local")
    assert local.returncode == 0, local.stderr
    remote = run(SHEETS, *argv, "--out", tmp_path / "dask", "--executor", "dask", "--scheduler", cluster.address)
    assert remote.returncode == 0, remote.stderr
    assert "rendering cell" in cluster.log("steady") and "/ mitsuba)" in cluster.log("steady")
    name = "renderers-cycles-mitsuba.exr"
    np.testing.assert_array_equal(exr.read(tmp_path / "dask" / name), exr.read(tmp_path / "local" / name))


def test_the_benchmark_renders_its_converged_references_on_the_cluster_to_the_same_figures(cluster, tmp_path):
    args = ["--quick", "--paths", "cycles-matched,whitted", "--sizes", "32", "24", "--runs", "1", "--max-spp", "2"]
    args += ["--memory-renders", "0"]
    local = run(BENCH, *args, "--out", tmp_path / "local")
    assert local.returncode == 0, local.stdout[-2000:] + local.stderr[-2000:]
    remote = run(BENCH, *args, "--out", tmp_path / "dask", "--executor", "dask", "--scheduler", cluster.address)
    assert remote.returncode == 0, remote.stdout[-2000:] + remote.stderr[-2000:]
    a, b = (json.loads((tmp_path / side / "bench.json").read_text()) for side in ("local", "dask"))
    # 32 px: cycles-matched, 2 seeds; Whitted, 2 seeds; 24 px: Whitted, 2 seeds.
    assert "== converged references: 6 renders on" in remote.stdout
    assert b["executor"]["name"] == "dask" and b["executor"]["retried"] == [] and "executor" not in a
    # Every point is measured against those references: identical references, identical errors.
    assert [p["curve"] for p in a["points"]] == [p["curve"] for p in b["points"]]
    for p, q in zip(a["points"], b["points"], strict=True):
        assert (p["rmse_raw"], p["rmse"], p["ref_noise"]) == (q["rmse_raw"], q["rmse"], q["ref_noise"]), p["curve"]
    assert [c["noise_rmse"] for c in a["converged"]] == [c["noise_rmse"] for c in b["converged"]]
    assert "bench reference cycles-matched (derived) shadows 32x32, 4 spp, seed 1" in cluster.log("steady")


def test_a_plain_worker_gets_the_addon_from_the_client_and_renders_the_local_sheet(tmp_path):
    """`dask worker` without --preload dask_worker, on a machine with bpy but not this checkout (issue 21):
    the client ships the add-on (a worker plugin), so every cell renders, as the local sheet does."""
    local = run(SHEETS, *SWEEP, "--jobs", "1", "--out", tmp_path / "local")
    assert local.returncode == 0, local.stderr
    (tmp_path / "plain").mkdir()
    c = Cluster(tmp_path / "plain")
    try:
        c.worker("plain", plain=True)
        c.wait_for_workers(1)
        out = run(SHEETS, *SWEEP, "--out", tmp_path / "dask", "--executor", "dask", "--scheduler", c.address)
        plain = c.log("plain")
        unpacked = list((c.folder / "plain-space").rglob("blender_manifest.toml"))  # Dask removes it at exit
    finally:
        c.close()
    assert out.returncode == 0 and "6 cells: 0 from the cache, 0 failed" in out.stdout, out.stdout + out.stderr
    assert "ready: Blender" in plain and plain.count("rendering cell") == 6
    np.testing.assert_array_equal(
        exr.read(tmp_path / "dask" / "sweep-rgb-n.exr"), exr.read(tmp_path / "local" / "sweep-rgb-n.exr")
    )
    # It unpacked the add-on into its scratch folder, and wrote no render there.
    assert len(unpacked) == 1 and unpacked[0].parent.name == "illumination_lab", unpacked
    assert not [p for p in c.folder.rglob("*") if p.suffix == ".exr"]


@pytest.mark.parametrize(
    ("preloads", "nthreads", "why"),
    [
        (
            (),
            2,
            "ExecutorError: a worker renders one cell at a time (bpy is one scene per process): start it "
            "with --nthreads 1, not 2; --nworkers N gives N of them",
        ),
        (("dask_without_bpy",), 1, "ModuleNotFoundError: import of bpy halted; None in sys.modules"),
    ],
    ids=["two threads", "no bpy"],
)
def test_a_worker_that_cannot_render_is_refused_at_once_in_one_line(tmp_path, preloads, nthreads, why):
    """A plain worker with 2 threads (bpy is one scene per process), or without bpy: the sheet stops before
    any work, one line, exit 2, nothing written (before: each cell failed on the worker, exit 1)."""
    (tmp_path / "unfit").mkdir()
    c = Cluster(tmp_path / "unfit")
    try:
        c.worker("unfit", *preloads, plain=True, nthreads=nthreads)
        c.wait_for_workers(1)
        out = run(SHEETS, *SWEEP, "--out", tmp_path / "out", "--executor", "dask", "--scheduler", c.address)
    finally:
        c.close()
    assert out.returncode == 2, out.stdout + out.stderr
    (line,) = out.stderr.strip().splitlines()
    assert line == f"sheets.py: error: a worker of the Dask scheduler at {c.address} cannot render cells: {why}"
    assert not (tmp_path / "out").exists() and not out.stdout


def test_a_worker_running_other_code_refuses_the_cell(cluster):
    """A cell's key names the add-on's code and Blender versions: a worker that runs others would put
    wrong pixels under it, so it refuses, in one line."""
    task = cells.make_task(presets.get("rgb").scene((16, 8)), "reference", label="rgb / reference")
    executor = executors.Dask(cluster.address)
    try:
        stale = {"code": "0" * 64, "blender": None}
        ((key, outcome, retries),) = executor.map(executors.render_on_worker, {task.key: (task, stale)}, "test")
    finally:
        executor.close()
    assert key == task.key and retries == 0 and outcome.rgba is None
    assert outcome.error.startswith(f"worker {outcome.worker} runs ") and "install the same everywhere" in outcome.error


def test_a_scheduler_lost_mid_sheet_is_one_line_exit_1(tmp_path):
    (tmp_path / "lost").mkdir()
    c = Cluster(tmp_path / "lost")
    try:
        c.worker("stuck", "dask_stuck")
        c.wait_for_workers(1)
        argv = [*SWEEP, "--out", tmp_path / "out", "--executor", "dask", "--scheduler", c.address]
        sheet = subprocess.Popen(
            [sys.executable, str(SHEETS), *map(str, argv)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        deadline = time.monotonic() + 60
        while "rendering cell" not in c.log("stuck"):
            assert time.monotonic() < deadline and sheet.poll() is None, "the worker never started a cell"
            time.sleep(0.05)
        c.processes["scheduler"].kill()
        out, err = sheet.communicate(timeout=60)
    finally:
        c.processes["stuck"].kill()  # its cell never ends, so it would not stop on SIGTERM
        c.close()
    assert sheet.returncode == 1, out + err
    last = err.strip().splitlines()[-1]
    assert (
        last.startswith(f"sheets.py: error: lost the Dask scheduler at {c.address} (") and "(unless --no-cache)" in last
    )
    assert not (tmp_path / "out" / "sweep-rgb-n.json").exists() and "Traceback" not in err


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("script", [SHEETS, BENCH], ids=["sheets", "bench"])
def test_a_scheduler_that_cannot_be_reached_is_one_line_exit_2_fast(tmp_path, script):
    args = [*SWEEP] if script == SHEETS else ["--quick"]
    address = f"tcp://127.0.0.1:{free_port()}"  # nothing listens there
    start = time.monotonic()
    out = run(script, *args, "--out", tmp_path / "out", "--executor", "dask", "--scheduler", address, timeout=60)
    seconds = time.monotonic() - start
    assert out.returncode == 2, out.stderr
    (line,) = out.stderr.strip().splitlines()
    assert f"error: cannot reach the Dask scheduler at {address}: OSError: Timed out" in line
    assert seconds < 15, seconds  # a 3 s connect timeout, and Python's start-up on a busy machine
    assert list(tmp_path.iterdir()) == [] and not out.stdout
