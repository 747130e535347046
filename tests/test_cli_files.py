"""The command line's files: an output that cannot be written is one line and exit 2, before any work where
that can be known (a folder in the way, a folder that takes no file, a scene file that is no file or too
big, a size past the address-space limit), else when the write fails (a file-size limit: the previous files
kept); an interrupted render (SIGINT, SIGTERM, SIGHUP) exits 128 + the signal, in one line, with the
previous files byte for byte and no temporary left, on the node path and in Cycles.

Each child that is to be interrupted is started with SIGINT at its default: a background job of a
non-interactive shell starts with it ignored, and the child would inherit that (core/interrupt.py leaves
a signal ignored at start ignored).
"""

import json
import os
import re
import resource
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from illumination_lab.core import presets, scene
from support import signals
from support.users import someone_else

SAMPLES = Path(__file__).resolve().parents[1] / "samples"
BLOCKING = Path(__file__).resolve().parent / "scripts" / "blocking_write.py"
REFERENCE = ("--preset", "shadows", "--renderer", "reference", "--size", "32", "16")
SHEET = ("slides", "--preset", "shadows", "--renderers", "reference", "--size", "32", "16", "--jobs", "1")


def run(script: str, *args, prefix=(), limits=(), **kwargs) -> subprocess.CompletedProcess:
    """samples/SCRIPT with `args`, under `limits` ((resource, bytes), ...), after `prefix` (setpriv ...)."""

    def start():
        for which, value in limits:
            resource.setrlimit(which, (value, value))

    command = [*prefix, sys.executable, str(SAMPLES / script), *map(str, args)]
    return subprocess.run(command, capture_output=True, text=True, timeout=120, preexec_fn=start, **kwargs)


def refused(done: subprocess.CompletedProcess, *words: str) -> str:
    """The one line of a refusal (exit 2) that says all of `words`."""
    assert done.returncode == 2, done.stderr
    (line,) = done.stderr.strip().splitlines()
    assert all(w in line for w in words), line
    return line


def snapshot(folder: Path) -> dict[str, bytes | None]:
    return {str(p.relative_to(folder)): p.read_bytes() if p.is_file() else None for p in sorted(folder.rglob("*"))}


@pytest.fixture
def shared(tmp_path):
    """A folder another user can reach (tmp_path's parents are root's alone)."""
    with tempfile.TemporaryDirectory(prefix="il-cli-") as folder:
        os.chmod(folder, 0o755)
        yield Path(folder)


# -- before any work -----------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("make", "out", "words"),
    [
        (lambda d: (d / "file").write_text(""), "file/x.exr", ["does not exist"]),
        (lambda d: (d / "x.exr").mkdir(), "x.exr", ["x.exr is a folder"]),
        (lambda d: (d / "x.json").mkdir(), "x.exr", ["x.json is a folder"]),
        (lambda d: (d / "x-probe-3-4.png").mkdir(), "x.exr", ["x-probe-3-4.png is a folder"]),
    ],
    ids=["parent is a file", "out is a folder", "json is a folder", "probe plot is a folder"],
)
def test_render_refuses_an_output_in_the_way_before_any_work(tmp_path, make, out, words):
    make(tmp_path)
    before = snapshot(tmp_path)
    done = run("render.py", *REFERENCE, "--probe", 3, 4, "--out", tmp_path / out)
    refused(done, "--out", *words)
    assert snapshot(tmp_path) == before and not done.stdout


def test_render_and_sheets_refuse_a_folder_that_takes_no_file(shared):
    folder = shared / "read-only"
    folder.mkdir()
    folder.chmod(0o555)
    prefix = someone_else()
    refused(run("render.py", *REFERENCE, "--out", folder / "x.exr", prefix=prefix), "cannot write in", "denied")
    refused(run("sheets.py", *SHEET, "--out", folder, prefix=prefix), "cannot write in", "denied")
    refused(run("sheets.py", *SHEET, "--out", folder / "new" / "sub", prefix=prefix), "cannot write in", "denied")
    assert list(folder.iterdir()) == []


@pytest.mark.parametrize(
    ("make", "args", "words"),
    [
        (lambda d: None, ("--name", "sub/x"), ["--name sub/x", "no folder"]),
        (lambda d: None, ("--name", "/tmp/elsewhere"), ["--name /tmp/elsewhere", "no folder"]),
        (lambda d: None, ("--name", ".."), ["--name ..", "no folder"]),
        (lambda d: (d / "file").write_text(""), ("--out", "file/sheet"), ["file is not a folder"]),
        (lambda d: (d / "out" / "slides.json").mkdir(parents=True), (), ["slides.json is a folder"]),
        (lambda d: (d / "out" / "renders").mkdir(parents=True) or (d / "out/renders/shadows-reference.exr").mkdir(),
         (), ["shadows-reference.exr is a folder"]),
        (lambda d: (d / "out").mkdir() or (d / "out" / "renders").write_text(""), (), ["renders is not a folder"]),
        (lambda d: (d / "out").mkdir() or (d / "out" / "cache").write_text(""), (), ["cache is not a folder"]),
    ],
    ids=["name in a subfolder", "absolute name", "name ..", "parent is a file", "json is a folder",
         "a render is a folder", "renders is a file", "cache is a file"],
)  # fmt: skip
def test_sheets_refuse_an_output_in_the_way_before_any_work(tmp_path, make, args, words):
    make(tmp_path)
    before = snapshot(tmp_path)
    args = args if "--out" in args else (*args, "--out", "out")
    done = run("sheets.py", *SHEET, *args, cwd=tmp_path)
    refused(done, *words)
    assert snapshot(tmp_path) == before and not done.stdout  # not a cell rendered


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda d: Path("/dev/zero"), ["/dev/zero", "not a regular file"]),
        (lambda d: os.mkfifo(d / "fifo") or d / "fifo", ["fifo", "not a regular file"]),
        (lambda d: (d / "folder").mkdir() or d / "folder", ["folder", "not a regular file"]),
        (lambda d: os.truncate(d / "big.json", scene.MAX_FILE_BYTES + 1) or d / "big.json", ["larger than"]),
    ],
    ids=["/dev/zero", "a FIFO", "a folder", "one byte too big"],
)
def test_render_reads_a_scene_file_within_bounds(tmp_path, make, words):
    """A device, a FIFO (which would wait for a writer) or an oversized file: refused at once, not read."""
    (tmp_path / "big.json").write_text("")
    path = make(tmp_path)
    start = time.monotonic()
    done = run("render.py", "--scene", path, "--renderer", "reference", "--out", tmp_path / "x.exr")
    refused(done, "--scene", *words)
    assert time.monotonic() - start < 30 and not (tmp_path / "x.exr").exists()


@pytest.mark.parametrize("renderer", ["reference", "nodes"])
def test_a_size_past_the_address_space_limit_is_refused_before_any_work(tmp_path, renderer):
    """The gate's largest size under an 8 GiB address-space limit: 8192 x 8192 x 400 bytes is 25 GiB."""
    limits = [(resource.RLIMIT_AS, 8 * 2**30)]
    args = ("--preset", "shadows", "--renderer", renderer, "--size", 8192, 8192, "--out", tmp_path / "x.exr")
    refused(run("render.py", *args, limits=limits), "--size", "8192 x 8192", "address-space limit")
    args = ("slides", "--preset", "shadows", "--renderers", renderer, "--size", 8192, 8192, "--out", tmp_path / "s")
    refused(run("sheets.py", *args, "--jobs", 1, limits=limits), "--size", "8192 x 8192", "address-space limit")
    big = tmp_path / "big.json"  # the size a scene file states
    big.write_text(json.dumps(presets.get("shadows").scene((8192, 8192)).to_dict()))
    args = ("--scene", big, "--renderer", renderer, "--out", tmp_path / "x.exr")
    refused(run("render.py", *args, limits=limits), "8192 x 8192", "address-space limit")
    assert [p.name for p in tmp_path.iterdir()] == ["big.json"]


# -- when the write fails ------------------------------------------------------------------------------------


def test_a_write_past_the_file_size_limit_keeps_the_previous_files(tmp_path):
    """RLIMIT_FSIZE is a real limit (EFBIG, as a full disk's ENOSPC): one line, exit 2, the old pair byte for
    byte, no temporary; the same for a sheet's files."""
    out = tmp_path / "x.exr"
    assert run("render.py", *REFERENCE, "--out", out).returncode == 0
    before = snapshot(tmp_path)
    args = ("--preset", "shadows", "--renderer", "reference", "--size", 256, 128, "--out", out)
    refused(run("render.py", *args, limits=[(resource.RLIMIT_FSIZE, 20000)]), "--out", "not written", "kept")
    assert snapshot(tmp_path) == before
    sheet = (*SHEET[:-4], "256", "128", "--jobs", "1", "--no-cache", "--out", tmp_path / "s")
    done = run("sheets.py", *sheet, limits=[(resource.RLIMIT_FSIZE, 20000)])
    refused(done, "--out", "the sheet is not written")
    assert not [p for p in (tmp_path / "s").rglob("*") if ".partial-" in p.name]


@pytest.fixture
def small_disk(tmp_path):
    """A tmpfs of 256 KiB, to fill: a real full disk, where this runs as root and mount works."""
    disk = tmp_path / "disk"
    disk.mkdir()
    command = ["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(disk)]
    if os.geteuid() != 0 or subprocess.run(command, capture_output=True).returncode != 0:
        pytest.skip("no disk to fill without root and mount (the file-size limit's test takes the same path)")
    try:
        yield disk
    finally:
        subprocess.run(["umount", str(disk)], check=True)


def test_a_full_disk_keeps_the_previous_files(small_disk):
    """ENOSPC itself: the disk filled to 8 kB short of full, a render that needs more fails in one line."""
    out = small_disk / "x.exr"
    assert run("render.py", *REFERENCE, "--out", out).returncode == 0
    free = os.statvfs(small_disk)
    (small_disk / "filler").write_bytes(b"0" * (free.f_bavail * free.f_frsize - 8000))
    before = snapshot(small_disk)
    args = ("--preset", "shadows", "--renderer", "reference", "--size", 256, 128, "--out", out)
    refused(run("render.py", *args), "--out", "not written", "kept")
    assert snapshot(small_disk) == before


# -- interrupted -----------------------------------------------------------------------------------------------


def rendered_then_interrupted(tmp_path, args, sig, wait):
    """Render to tmp_path/out/shot.exr, then again with `args` (TMPDIR a fresh folder), sent `sig` `wait` s
    after its Blender render began (the render's temporary folder there), and checked: exit 128 + the
    signal, one line, the previous files and no temporary left. Returns the seconds from signal to exit."""
    folder, scratch = tmp_path / "out", tmp_path / "tmp"
    folder.mkdir()
    scratch.mkdir()
    out = folder / "shot.exr"
    shot = ("--preset", "shadows", "--renderer", "nodes", "--size", 32, 16, "--out", out)
    assert run("render.py", *shot).returncode == 0
    before = snapshot(folder)
    child = subprocess.Popen(
        [sys.executable, str(SAMPLES / "render.py"), *map(str, args), "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "TMPDIR": str(scratch)},
        preexec_fn=signals.at_default,
    )
    deadline = time.monotonic() + 120
    while not list(scratch.glob("il-render-*")):
        assert child.poll() is None, child.communicate()
        assert time.monotonic() < deadline, "the child never began its render"
        time.sleep(0.02)
    time.sleep(wait)
    child.send_signal(sig)
    sent = time.monotonic()
    _, stderr = child.communicate(timeout=300)
    elapsed = time.monotonic() - sent
    assert child.returncode == 128 + sig, stderr
    (line,) = stderr.strip().splitlines()
    assert line == f"render.py: interrupted by {sig.name}: nothing published, the previous output kept"
    assert snapshot(folder) == before
    assert list(scratch.iterdir()) == []  # nor Blender's own
    return elapsed


# The Cycles render; signalled 0.1 s after its temporary folder appears (just before Blender's
# render begins), well inside the render on any machine (1024 samples of 8192 pixels, seconds here).
CYCLES = ("--preset", "shadows", "--renderer", "cycles", "--spp", 1024, "--size", 128, 64)
NODES = ("--preset", "shadows", "--renderer", "nodes", "--size", 1024, 512)


@pytest.mark.parametrize(
    ("args", "sig", "wait"),
    [
        (CYCLES, signal.SIGINT, 0.1),
        (CYCLES, signal.SIGTERM, 0.1),
        (NODES, signal.SIGINT, 0.0),
        (NODES, signal.SIGTERM, 0.0),
        (NODES, signal.SIGHUP, 0.0),
    ],
    ids=["cycles-SIGINT", "cycles-SIGTERM", "nodes-SIGINT", "nodes-SIGTERM", "nodes-SIGHUP"],
)
def test_an_interrupted_render_never_replaces_the_previous_output(tmp_path, args, sig, wait):
    rendered_then_interrupted(tmp_path, args, sig, wait)


# Renders far longer than the test: Cycles' 4096 samples of 256 x 128 take over 4 minutes here (4096 spp of
# 128 x 64 took 67 s); EEVEE's 4096 as long. No Python runs inside a render, so a signal that waited for its
# end would take that long; core/interrupt.py's watch ends it GRACE (0.5 s) after the signal, plus the
# process's exit. 30 s is a twentieth of the render's own time at most, on a machine ten times faster.
LONG = {
    "cycles": ("--preset", "shadows", "--renderer", "cycles", "--spp", 4096, "--size", 256, 128),
    "eevee": ("--preset", "shadows", "--renderer", "eevee", "--spp", 4096, "--size", 256, 128),
}


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("renderer", list(LONG))
def test_a_signal_inside_a_long_render_ends_it_without_waiting_for_its_end(tmp_path, renderer, sig):
    assert rendered_then_interrupted(tmp_path, LONG[renderer], sig, 1.0) < 30.0


def test_an_interrupted_sheet_is_not_written(tmp_path):
    """SIGINT once the first cell is done, while the second (the node path) builds or renders."""
    args = ("slides", "--preset", "shadows", "--renderers", "reference,nodes", "--size", 256, 128, "--jobs", 1)
    child = subprocess.Popen(
        [sys.executable, str(SAMPLES / "sheets.py"), *map(str, args), "--no-cache", "--out", str(tmp_path / "s")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=signals.at_default,
    )
    assert child.stdout.readline().startswith("[1/2] shadows / reference")
    child.send_signal(signal.SIGINT)
    _, stderr = child.communicate(timeout=300)
    assert child.returncode == 130, stderr
    # after the cells' loop saw it, how far they got; past it (the last cell done first), no count
    (line,) = stderr.strip().splitlines()
    assert re.fullmatch(r"sheets.py: interrupted by SIGINT( after 1 of 2 cells)?: the sheet is not written", line)
    assert [p.name for p in (tmp_path / "s").rglob("*") if p.is_file()] == []


def test_a_sigint_ignored_at_start_stays_ignored(tmp_path):
    """The convention (core/interrupt.py): whoever started the process with SIGINT ignored chose that. A child
    stopped inside its write (tests/scripts/blocking_write.py) lives on through SIGINT; SIGTERM still ends it."""
    marker, out = tmp_path / "marker", tmp_path / "x.exr"
    blocking = [sys.executable, str(BLOCKING), str(marker), "exr-written"]
    child = subprocess.Popen(
        [*blocking, str(SAMPLES / "render.py"), *REFERENCE, "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN),
    )
    deadline = time.monotonic() + 60
    while not marker.exists():
        assert child.poll() is None and time.monotonic() < deadline, child.communicate()
        time.sleep(0.02)
    child.send_signal(signal.SIGINT)
    with pytest.raises(subprocess.TimeoutExpired):
        child.wait(timeout=1.0)
    child.send_signal(signal.SIGTERM)
    _, stderr = child.communicate(timeout=30)
    assert child.returncode == 143 and "interrupted by SIGTERM" in stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["marker"]


def test_ctrl_c_in_a_terminal_ends_the_osl_child_and_the_render_alike(tmp_path):
    """A terminal's Ctrl-C goes to the whole process group: the OSL path's child render dies of it too, and
    its failure is the interruption's doing, not an error of its own: one line, exit 130, nothing left."""
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    args = ("--preset", "shadows", "--renderer", "cycles-local-shadow", "--size", 1024, 512)
    child = subprocess.Popen(
        [sys.executable, str(SAMPLES / "render.py"), *map(str, args), "--out", str(tmp_path / "x.exr")],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "TMPDIR": str(scratch)},
        start_new_session=True,  # a process group of its own, as a terminal's foreground job
        preexec_fn=signals.at_default,
    )
    deadline = time.monotonic() + 120
    while not list(scratch.glob("il-osl-*/scene.json")):
        assert child.poll() is None and time.monotonic() < deadline, child.communicate()
        time.sleep(0.02)
    time.sleep(0.5)  # the child is starting Blender, or compiling its OSL
    os.killpg(child.pid, signal.SIGINT)
    _, stderr = child.communicate(timeout=300)
    assert child.returncode == 130, stderr
    (line,) = stderr.strip().splitlines()
    assert line == "render.py: interrupted by SIGINT: nothing published, the previous output kept"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tmp"] and list(scratch.iterdir()) == []
