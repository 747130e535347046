"""Renders killed inside their write (tests/scripts/blocking_write.py stops samples/render.py there): the
previous EXR and JSON stay byte for byte, a new EXR never pairs with an old JSON, and only the
temporaries of processes gone are removed."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from illumination_lab.core import exr
from support import signals

RENDER = Path(__file__).resolve().parents[1] / "samples" / "render.py"
BLOCKING = Path(__file__).resolve().parent / "scripts" / "blocking_write.py"


def render_shot(out: Path, size: tuple[int, int]) -> None:
    args = ["--preset", "shadows", "--renderer", "reference", "--size", *map(str, size), "--out", str(out)]
    done = subprocess.run([sys.executable, str(RENDER), *args], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr


def stopped_in_write(out: Path, step: str, marker: Path) -> subprocess.Popen:
    """A render.py child of the shot at 32 x 16, stopped at `step` of its commit (tests/scripts/blocking_write.py)."""
    args = ["--preset", "shadows", "--renderer", "reference", "--size", "32", "16", "--out", str(out)]
    child = subprocess.Popen(
        [sys.executable, str(BLOCKING), str(marker), step, str(RENDER), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        preexec_fn=signals.at_default,
    )
    deadline = time.monotonic() + 60
    while not marker.exists():
        assert child.poll() is None, child.communicate()
        assert time.monotonic() < deadline, "the child never reached the write"
        time.sleep(0.02)
    return child


def kill(child: subprocess.Popen, sig: int) -> None:
    child.send_signal(sig)
    child.communicate(timeout=30)
    assert child.returncode != 0


KILLS = [signal.SIGTERM, signal.SIGINT, signal.SIGKILL]


@pytest.mark.parametrize("sig", KILLS, ids=[s.name for s in KILLS])
def test_a_render_killed_inside_its_write_leaves_the_previous_output_intact(tmp_path, sig):
    """Killed once the new EXR's temporary exists: the EXR and JSON already there stay byte for byte.
    SIGTERM and Ctrl-C remove the temporary on the way out; SIGKILL cannot, so the next write into the
    folder removes it (its process is gone), and that run writes a consistent pair."""
    folder = tmp_path / "out"
    folder.mkdir()
    out = folder / "shot.exr"
    render_shot(out, (64, 32))
    before = (out.read_bytes(), out.with_suffix(".json").read_bytes())
    child = stopped_in_write(out, "exr-written", tmp_path / "marker")
    assert f".shot.partial-{child.pid}.exr" in {p.name for p in folder.iterdir()}  # inside the write
    kill(child, sig)
    assert (out.read_bytes(), out.with_suffix(".json").read_bytes()) == before
    stale = [f".shot.partial-{child.pid}.exr"] if sig == signal.SIGKILL else []
    assert sorted(p.name for p in folder.iterdir()) == [*stale, "shot.exr", "shot.json"]
    render_shot(out, (32, 16))
    assert sorted(p.name for p in folder.iterdir()) == ["shot.exr", "shot.json"]
    assert exr.read(out).shape == (16, 32, 4)
    assert json.loads(out.with_suffix(".json").read_text())["camera"]["resolution"] == [32, 16]


@pytest.mark.parametrize("sig", KILLS, ids=[s.name for s in KILLS])
def test_a_render_killed_between_its_renames_never_pairs_a_new_exr_with_the_old_json(tmp_path, sig):
    """Killed once the new EXR is in place and before its JSON: the old JSON went first, so the new EXR
    stands alone, which every reader takes for an unfinished write (absent); the next run completes it."""
    folder = tmp_path / "out"
    folder.mkdir()
    out = folder / "shot.exr"
    render_shot(out, (64, 32))
    child = stopped_in_write(out, "exr-renamed", tmp_path / "marker")
    kill(child, sig)
    assert not out.with_suffix(".json").exists() and exr.read(out).shape == (16, 32, 4)
    stale = [f".shot.partial-{child.pid}.json"] if sig == signal.SIGKILL else []
    assert sorted(p.name for p in folder.iterdir()) == [*stale, "shot.exr"]
    render_shot(out, (48, 24))
    assert sorted(p.name for p in folder.iterdir()) == ["shot.exr", "shot.json"]
    assert exr.read(out).shape == (24, 48, 4)
    assert json.loads(out.with_suffix(".json").read_text())["camera"]["resolution"] == [48, 24]


def test_only_the_temporaries_of_processes_gone_are_removed(tmp_path):
    """A live process's temporary (another render writing into the folder now) is left alone."""
    alive = os.getppid()
    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    gone = int(gone.stdout)
    for name in (f".a.partial-{alive}.exr", f".b.partial-{gone}.json", ".c.partial-x.exr", "d.partial-1.exr"):
        (tmp_path / name).write_text("")
    exr.write(tmp_path / "e.exr", np.zeros((2, 2, 4), np.float32))
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        f".a.partial-{alive}.exr",
        ".c.partial-x.exr",
        "d.partial-1.exr",
        "e.exr",
    ]


def test_an_exr_write_that_fails_half_way_leaves_no_file(tmp_path, monkeypatch):
    """The final name only ever holds a complete file: a write killed mid-way removes its temporary."""
    import OpenImageIO as oiio

    target = tmp_path / "image.exr"
    exr.write(target, np.ones((4, 4, 4), np.float32))
    original = target.read_bytes()

    def interrupted(self, *args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(oiio.ImageOutput, "write_image", interrupted)
    with pytest.raises(KeyboardInterrupt):
        exr.write(target, np.zeros((4, 4, 4), np.float32))
    assert target.read_bytes() == original
    assert [p.name for p in tmp_path.iterdir()] == ["image.exr"]
