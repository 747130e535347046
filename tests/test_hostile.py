"""Issue 21's classes tried again with new cases: an exact counterpart's derived bound claims only what one
sample can hold (several lights are noise), and output names the file system or OpenImageIO cannot take,
a folder named by a trailing slash, a read-only file and a dangling link are one line and exit 2 before
any work, the folder as it was."""

import copy
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from illumination_lab.core import bounds, presets, reference
from illumination_lab.core.scene import Light, with_setting
from illumination_lab.renderers.registry import RENDERERS
from support.cycles import assert_exact_in_cycles

SAMPLES = Path(__file__).resolve().parents[1] / "samples"
RENDER = ("--preset", "rgb", "--renderer", "reference", "--size", "32", "16")
SHEET = ("terms", "--preset", "rgb", "--renderers", "reference", "--size", "32", "16", "--jobs", "1")


def refused(script: str, *args, cwd: Path, words: tuple[str, ...]) -> None:
    """samples/SCRIPT `args` in `cwd` exits 2 with one line that says each of `words`, leaving `cwd` as it was."""
    before = {p: p.read_bytes() if p.is_file() else None for p in cwd.rglob("*")}
    done = subprocess.run(
        [sys.executable, str(SAMPLES / script), *args], cwd=cwd, capture_output=True, text=True, timeout=120
    )
    lines = (done.stdout + done.stderr).strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1, done.stdout + done.stderr
    assert all(w in lines[0] for w in words), lines[0]
    assert {p: p.read_bytes() if p.is_file() else None for p in cwd.rglob("*")} == before


@pytest.fixture
def folder(tmp_path):
    (tmp_path / "out").mkdir()
    old = tmp_path / "out" / "old.exr"
    old.write_bytes(b"previous")
    old.chmod(0o444)
    (tmp_path / "gone").symlink_to(tmp_path / "nothing")
    return tmp_path


LONG = "a" * 250  # within NAME_MAX (255) itself, not with its temporary's `.`, `.partial-PID` around it
NOT_UTF8 = os.fsdecode(b"\xff\xfe")  # bytes no UTF-8 decodes: OpenImageIO raised a TypeError (exit 1)


@pytest.mark.parametrize(
    ("out", "words"),
    [
        ("out/x.exr/", ("ends in a slash", "folder")),  # Path() dropped the slash: wrote out/x.exr
        ("out/old.exr", ("read-only",)),  # replaced by rename, whatever its mode
        (f"out/{LONG}.exr", ("bytes", "at most")),  # rendered, then OSError: File name too long
        (f"out/{NOT_UTF8}.exr", ("not valid UTF-8",)),
    ],
    ids=["trailing-slash", "read-only", "name-too-long", "not-utf8"],
)
def test_render_refuses_an_output_it_cannot_write_as_named(folder, out, words):
    refused("render.py", *RENDER, "--out", out, cwd=folder, words=words)


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (("--out", "out", "--name", "b" * 250), ("bytes", "at most")),  # rendered every cell, then failed
        (("--out", "out", "--name", NOT_UTF8), ("not valid UTF-8",)),  # a 39-line traceback, exit 1
        (("--out", "gone"), ("symbolic link to nothing",)),  # "[Errno 17] File exists"
    ],
    ids=["name-too-long", "name-not-utf8", "out-dangling-link"],
)
def test_sheets_refuse_an_output_they_cannot_write_as_named(folder, args, words):
    refused("sheets.py", *SHEET, "--no-cache", *args, cwd=folder, words=words)


def test_several_lights_at_one_sample_are_noise_so_the_exact_bound_refuses_them(bpy):
    """`cycles-matched` at one sample picks one light per sample and divides by its odds: with two point
    lights its pixels scatter about the local model (measured up to 0.6 at 96 x 48), while each light alone
    lies inside bounds.cycles_bound. The bound is derived for one light, and refuses two."""
    desc = with_setting(presets.get("rgb").scene((64, 32)), "*", "ks", 0.0)
    desc.options.saturation = "none"
    desc.lights = [*desc.lights, Light("Second", location=(-4.0, -3.0, 5.0), color=(0.5, 0.5, 0.5))]
    for light in desc.lights:
        alone = copy.deepcopy(desc)
        alone.lights = [light]
        result = RENDERERS["cycles-matched"].run(copy.deepcopy(alone), spp=1)
        assert assert_exact_in_cycles(alone, result.passes, result.rgba)["pixels"] > 300
    both = RENDERERS["cycles-matched"].run(copy.deepcopy(desc), spp=1)
    P, N, index = (both.passes[k] for k in ("Position", "Normal", "index"))
    ref = reference.shade_passes(desc, P.astype(float), N.astype(float), index)
    covered = both.rgba[..., 3] > 0
    assert np.abs(both.rgba - ref)[..., :3][covered].max() > 0.05  # noise: no float32 bound holds it
    with pytest.raises(ValueError, match="one in the scene"):
        bounds.cycles_bound(desc, P.astype(float), N.astype(float), index)


def test_a_session_leaves_nothing_in_its_tmpdir(tmp_path):
    """The suite run with TMPDIR a fresh folder (a CI runner's) leaves it empty: conftest.py's Blender user
    folder is removed when the session ends (it stayed, one `il-blender-user-*` a session, and one more in
    every session that was handed a folder already)."""
    tmpdir = tmp_path / "tmp"
    tmpdir.mkdir()
    env = {k: v for k, v in os.environ.items() if k != "BLENDER_USER_RESOURCES"} | {"TMPDIR": str(tmpdir)}
    this = Path(__file__)
    pytest_args = ["-q", "-p", "no:cacheprovider", f"--basetemp={tmp_path / 'base'}", "-k", "trailing-slash"]
    done = subprocess.run(
        [sys.executable, "-m", "pytest", *pytest_args, str(this)],
        cwd=this.parents[1],
        env=env,
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert sorted(p.name for p in tmpdir.iterdir()) == []
