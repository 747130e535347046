"""Sheets and their processes at once (issue 21): two sheets saving one stem, the worker processes of a
killed or interrupted sheet. Each child starts with SIGINT at its default, so the tests pass however
pytest was launched (a background job starts with SIGINT ignored, which children would inherit)."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import OpenImageIO as oiio
import pytest

from illumination_lab.core import exr
from support import signals

ROOT = Path(__file__).resolve().parents[1]
SHEETS = ROOT / "samples" / "sheets.py"

# python -c SAVER STEM VALUE PAUSE GO: layout.save of a one-colour sheet whose every file says VALUE, once
# the file GO exists, with every rename followed by a pause of PAUSE s (to widen the window between them).
SAVER = f"""
import os, sys, time
from pathlib import Path
import numpy as np
sys.path.insert(0, {str(ROOT / "samples")!r})
import lab
lab.load()
from illumination_lab.sheets import layout
stem, value, pause, go = Path(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), Path(sys.argv[4])
rename = os.replace
def slow(a, b):
    rename(a, b)
    time.sleep(pause)
os.replace = slow
pixels = np.full((4, 4, 4), value, np.float32)
composed = layout.Composed(pixels[..., :3], pixels, {{}}, {{}}, [])
while not go.exists():
    time.sleep(0.01)
layout.save(composed, stem, {{"command": str(value)}}, [{{"value": value}}])
"""


def test_two_sheets_saving_one_stem_at_once_leave_the_four_files_of_one(tmp_path):
    """The first sheet renames its files slowly; the second saves all four between two of those renames.
    The four files must come from one of them (the second, which waited), not two."""
    stem, go_first, go_second = tmp_path / "sheet", tmp_path / "go-first", tmp_path / "go-second"
    first, second = (
        subprocess.Popen([sys.executable, "-c", SAVER, stem, value, pause, go], preexec_fn=signals.at_default)
        for value, pause, go in (("0.25", "0.5", go_first), ("0.75", "0", go_second))
    )
    go_first.touch()
    deadline = time.monotonic() + 60
    while not any(stem.with_name(f"sheet.{ext}").exists() for ext in ("png", "exr", "json", "csv")):
        assert time.monotonic() < deadline and first.poll() is None, "the first sheet never renamed a file"
        time.sleep(0.005)
    go_second.touch()
    assert second.wait(timeout=60) == 0 and first.wait(timeout=60) == 0
    png = oiio.ImageBuf(str(stem.with_name("sheet.png"))).get_pixels(oiio.FLOAT)
    found = {
        "png": round(float(png.mean()) * 255),
        "exr": round(float(exr.read(stem.with_name("sheet.exr")).mean()) * 255),
        "json": round(float(json.loads(stem.with_name("sheet.json").read_text())["command"]) * 255),
        "csv": round(float(stem.with_name("sheet.csv").read_text().splitlines()[-1]) * 255),
    }
    assert found == dict.fromkeys(found, round(0.75 * 255)), found  # the second's, all four
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["go-first", "go-second", *(f"sheet.{e}" for e in found)]
    )


def children(pid: int) -> list[int]:
    """The processes whose parent is `pid` (from /proc: Linux)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:  # gone meanwhile
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                found.append(int(entry.name))
    return found


def running(pid: int) -> bool:
    """Whether `pid` runs: neither gone nor a zombie waiting to be reaped."""
    try:
        return (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(sys.platform != "linux", reason="the workers' parent-death signal is Linux's (prctl)")
@pytest.mark.parametrize("how", ["SIGKILL", "SIGTERM", "Ctrl-C"])
def test_a_sheet_killed_or_interrupted_mid_render_takes_its_workers_with_it(tmp_path, how):
    """--jobs 2, stopped after three cells (or more, done before the signal arrives): the worker processes
    are gone within 2 s (before, SIGKILL and SIGTERM left them running on, forever once idle). Ctrl-C, sent
    to the sheet's process group as a terminal sends it, and SIGTERM are one line and exit 128 + the signal,
    and the sheet is not written."""
    presets = [arg for name in ("whitted", "shadows", "rgb", "ambient", "phong-n") for arg in ("--preset", name)]
    argv = ["slides", *presets, "--renderers", "whitted,reference", "--size", "512", "256", "--jobs", "2"]
    argv += ["--no-cache", "--out", tmp_path / "out"]
    with (tmp_path / "stderr").open("w") as stderr:  # a file: a worker that outlives the sheet keeps a pipe open
        sheet = subprocess.Popen(
            [sys.executable, SHEETS, *map(str, argv)],
            stdout=subprocess.PIPE,
            stderr=stderr,
            text=True,
            start_new_session=True,  # its own process group, as a terminal's foreground job has
            preexec_fn=signals.at_default,
        )
    workers = []
    try:
        done = 0
        for line in sheet.stdout:
            done += line.startswith("[")
            if done == 3:
                break
        assert done == 3, (tmp_path / "stderr").read_text()
        workers = children(sheet.pid)
        assert len(workers) >= 2 and all(map(running, workers)), workers  # 2 workers and Python's semaphore tracker
        if how == "Ctrl-C":
            os.killpg(sheet.pid, signal.SIGINT)
        else:
            sheet.send_signal(getattr(signal, how))
        code = sheet.wait(timeout=30)
        # A cell may finish between the third line and the signal: the sheet counts what it printed
        done += sum(line.startswith("[") for line in sheet.stdout.read().splitlines())
        deadline = time.monotonic() + 2
        while any(map(running, workers)) and time.monotonic() < deadline:
            time.sleep(0.02)
        assert not any(map(running, workers)), [pid for pid in workers if running(pid)]
    finally:
        sheet.stdout.close()
        for pid in filter(running, workers):  # the defect back: do not leave it running
            os.kill(pid, signal.SIGKILL)
    if how == "SIGKILL":
        assert code == -signal.SIGKILL
    else:  # SIGINT and SIGTERM are the sheet's to answer (core/interrupt.py): one line, 128 + the signal
        sig = signal.SIGINT if how == "Ctrl-C" else signal.SIGTERM
        lines = (tmp_path / "stderr").read_text().splitlines()
        assert code == 128 + sig
        assert 3 <= done < 10, done
        assert lines == [f"sheets.py: interrupted by {sig.name} after {done} of 10 cells: the sheet is not written"]
        assert not (tmp_path / "out" / "slides.json").exists()


def test_a_worker_killed_while_it_sends_its_result_leaves_no_pool_waiting():
    """The pool is stopped (its workers killed) while one sends a 400 MB result: tests/scripts/
    result_cut_short.py raises as the transfer's first bytes arrive. Its reader then waited for the rest for
    ever, the sheet's own writer of that pipe keeping it open: a sheet sent SIGTERM hung in the pool's
    shutdown (twice in about 40 runs of the test above, under load). Now it shuts down in well under a second."""
    done = subprocess.run(
        [sys.executable, str(ROOT / "tests" / "scripts" / "result_cut_short.py")],
        capture_output=True,
        text=True,
        timeout=60,
        preexec_fn=signals.at_default,
    )
    assert done.returncode == 0 and done.stdout == "shut down\n", done.stderr[-2000:]
