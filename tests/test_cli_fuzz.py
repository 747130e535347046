"""Scene files through samples/render.py: fuzzed and damaged files render (exit 0, the file's reference
image beside its JSON) or exit 2 with one line naming the file, writing nothing, as reading the file
in-process says. `make stress` fuzzes many more (STRESS=1)."""

import json
import math
import random
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from illumination_lab.core import exr, reference
from illumination_lab.core.scene import Scene
from support.mutations import BASES, json_paths, mutate, value_at
from support.stress import STRESS

RENDER = Path(__file__).resolve().parents[1] / "samples" / "render.py"
HUGE = "__an integer of 5000 digits__"  # json.dumps cannot write one (Python's 4300-digit limit): put in after
FILE_VALUES = [
    None, True, False, 0, -1, 3, 8192, 8193, 2**64, 10**400, HUGE, 0.0, -0.0, 5e-324, 1e-300, 0.5, 1.5, 1e6 + 1,
    1e308, math.inf, -math.inf, math.nan, "", "x", "\x00", "\ud800", "\u00e9" * 40, "phong", "mesh", "plane",
    "ORTHO", "Left", [], {}, [0, 0, 0], [0, 0, 0, 0], [1, 1, 1, 1, 1], [[0] * 4] * 4, {"a": 1}, [[[[]]]],
]  # fmt: skip


def fuzzed_file(rng: random.Random) -> bytes:
    """A render's JSON record with one to three changes: a number scaled by 0.5 to 1 (mostly accepted: those
    render), a value of any JSON type put anywhere, a key or element dropped or added;
    one in five is then damaged as text (cut short, a byte changed or dropped)."""
    d = BASES[rng.choice(list(BASES))]
    d = {**d, "renderer": "reference", "image": "x.exr"}  # as render.py writes it
    for _ in range(rng.randint(1, 3)):
        path = rng.choice(list(json_paths(d)))
        old = value_at(d, path)
        if isinstance(old, int | float) and not isinstance(old, bool) and rng.random() < 0.7:
            d = mutate(d, path, "replace", type(old)(old * rng.uniform(0.5, 1.0) if old else rng.uniform(-1, 1)))
        else:
            d = mutate(d, path, rng.choice(["replace", "replace", "drop", "add"]), rng.choice(FILE_VALUES))
    text = json.dumps(d, indent=1).replace(json.dumps(HUGE), "9" * 5000).encode()
    damage, i = rng.random(), rng.randrange(len(text))
    if damage < 0.1:
        text = text[:i]
    elif damage < 0.15:
        text = text[:i] + bytes([rng.randrange(256)]) + text[i + 1 :]
    elif damage < 0.2:
        text = text[:i] + text[i + 1 :]
    return text


def expected_scene(content: bytes) -> Scene | None:
    """What the file holds, read independently of render.py: a scene, or None for anything the gate refuses."""
    try:
        return Scene.from_dict(json.loads(content.decode("utf-8")))
    except (ValueError, RecursionError):  # not UTF-8, not JSON (or past 4300 digits), or the gate's SceneError
        return None


def fuzz_one(folder: Path, content: bytes) -> str | None:
    """Render one fuzzed file through the CLI; None when it behaved, else what went wrong."""
    folder.mkdir()
    scene = folder / "fuzzed.json"
    scene.write_bytes(content)
    out = folder / "x.exr"
    run = subprocess.run(
        [sys.executable, str(RENDER), "--scene", str(scene), "--renderer", "reference", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    names = sorted(p.name for p in folder.iterdir())
    desc = expected_scene(content)
    if run.returncode == 2:
        lines = run.stderr.strip().splitlines()
        if len(lines) != 1 or str(scene) not in lines[0] or names != ["fuzzed.json"] or desc is not None:
            return f"exit 2: {run.stderr[-300:]!r}, files {names}, the gate accepts it: {desc is not None}"
        return None
    if run.returncode != 0 or names != ["fuzzed.json", "x.exr", "x.json"] or desc is None:
        return f"exit {run.returncode}: {run.stderr[-300:]!r}, files {names}"
    image = exr.read(out)
    if not np.isfinite(image).all() or not np.array_equal(image, reference.render(desc)):
        return "the image is not the scene's reference render"
    return None


def test_fuzzed_scene_files_through_the_cli_render_or_exit_2_with_one_line(tmp_path):
    """Hundreds of fuzzed files under `make stress` (a few dozen a run), two render.py processes at a time:
    each exits 0 with its EXR and JSON, the image the file's reference render, or exits 2 with one line
    naming the file and writes nothing, and which of the two agrees with reading the file in-process."""
    rng = random.Random(12)
    files = [fuzzed_file(rng) for _ in range(500 if STRESS else 40)]
    with ThreadPoolExecutor(2) as pool:
        outcomes = list(pool.map(fuzz_one, [tmp_path / f"f{k:03d}" for k in range(len(files))], files))
    failures = {f"f{k:03d}": why for k, why in enumerate(outcomes) if why}
    assert not failures, failures
    rendered = sum(expected_scene(f) is not None for f in files)
    assert 0.2 * len(files) < rendered < 0.8 * len(files)  # both outcomes are exercised


@pytest.mark.parametrize(
    "content",
    [
        b"",
        b'{"camera": {"matrix_world": [[1, 0',  # truncated
        b'{"camera": 5}',  # wrong type
        b'{"objects": [], "camera": {"matrix_world": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}, "shine": 1}',
        b'{"camera": {"matrix_world": [[1e999,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}}',  # huge number
        b'{"camera": {"fov_x": ' + b"9" * 5000 + b"}}",  # an integer past Python's 4300 digits
        "\u00e9t\u00e9".encode("latin-1"),  # not UTF-8
        b"[" * 100000,  # nested past the parser's recursion limit
    ],
    ids=["empty", "truncated", "wrong type", "extra key", "huge number", "5000 digits", "not utf-8", "deep nesting"],
)
def test_render_refuses_bad_scene_files_with_one_line_and_writes_nothing(tmp_path, content):
    bad = tmp_path / "bad.json"
    bad.write_bytes(content)
    out = subprocess.run(
        [sys.executable, str(RENDER), "--scene", str(bad), "--renderer", "reference", "--out", str(tmp_path / "x.exr")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode == 2, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "bad.json" in out.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.json"]
