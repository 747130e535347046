"""samples/render.py as a user runs it: files written, JSON complete, and bad input refused with exit 2."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from illumination_lab.core import exr, presets, reference
from illumination_lab.core.metrics import interior
from illumination_lab.core.scene import Scene

SCRIPT = Path(__file__).resolve().parents[1] / "samples" / "render.py"


def run(*args, cwd=None):
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True, text=True, cwd=cwd)


def test_list_prints_every_preset():
    out = run("--list")
    assert out.returncode == 0
    assert [line.split()[0] for line in out.stdout.splitlines()] == list(presets.PRESETS)


def test_reference_render_is_recomputable_from_its_json(tmp_path):
    out = run("--preset", "phong-n", "--renderer", "reference", "--size", 96, 48, "--out", tmp_path / "a.exr")
    assert out.returncode == 0, out.stderr
    record = json.loads((tmp_path / "a.json").read_text())
    image = exr.read(tmp_path / "a.exr")
    assert image.shape == (48, 96, 4)
    np.testing.assert_array_equal(image, reference.render(Scene.from_dict(record)))


def test_nodes_render_writes_exr_and_complete_json(tmp_path):
    out = run("--preset", "rgb", "--size", 128, 64, "--out", tmp_path / "rgb.exr")
    assert out.returncode == 0, out.stderr
    record = json.loads((tmp_path / "rgb.json").read_text())
    assert record["camera"]["type"] == "PERSP" and record["camera"]["resolution"] == [128, 64]
    assert len(record["camera"]["matrix_world"]) == 4 and record["camera"]["fov_x"] == pytest.approx(2 * np.arctan(0.4))
    assert {o["shape"] for o in record["objects"]} == {"sphere"} and len(record["objects"]) == 3
    assert {"ka", "kd", "ks", "n", "Od", "Os", "ki"} <= set(record["materials"]["left"])
    (light,) = record["lights"]
    assert (
        light["type"] == "point"
        and light["location"] == pytest.approx([2, -2, 2])
        and light["color"] == pytest.approx([0.8] * 3)
    )
    assert record["ambient"] == pytest.approx([0.5] * 3) and record["fog"]["enabled"] is False
    assert record["options"]["saturation"] == "clamp" and record["render_seconds"] > 0
    assert record["render"]["samples"] == 1 and record["render"]["engine"] == "CYCLES"
    # Anyone can recompute the image from the JSON alone: the analytic reference agrees.
    image = exr.read(tmp_path / "rgb.exr")
    expected = reference.render(Scene.from_dict(record))
    inside = interior(image[..., 3] > 0) & interior(expected[..., 3] > 0)
    assert np.abs(image[..., :3] - expected[..., :3])[inside].max() < 1e-3


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--preset", "glossy"), "unknown preset 'glossy'"),
        (("--preset", "rgb", "--size", 0, 10), "width and height must be in [1, 8192]"),
        (("--preset", "rgb", "--size", 10, 99999), "width and height must be in [1, 8192]"),
        (("--preset", "rgb", "--renderer", "povray"), "invalid choice: 'povray'"),
        (("--preset", "rgb", "--out", "x.png"), "ending in .exr"),
        (("--preset", "rgb", "--out", "missing/x.exr"), "does not exist"),
        (("--scene", "bad.json"), "bad.json"),
        ((), "give exactly one of --preset NAME or --scene FILE.json"),
        (("--preset", "rgb", "--renderer", "cycles", "--spp", 4, "--rmse", 0.01), "exclude each other: give one"),
        (("--preset", "rgb", "--renderer", "cycles", "--rmse", "nan"), "--rmse: nan is out of range"),
        (("--preset", "rgb", "--renderer", "cycles", "--rmse", "0.01x"), "--rmse: '0.01x' is not a number"),
        (("--preset", "rgb", "--renderer", "nodes", "--rmse", 0.01), "--rmse does not apply to renderer 'nodes'"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, args, message):
    (tmp_path / "bad.json").write_text('{"camera": {"matrix_world": [[1, 0]]')
    before = sorted(p.name for p in tmp_path.iterdir())
    if "--out" not in args:
        args = (*args, "--out", "x.exr")
    out = run(*args, cwd=tmp_path)
    assert out.returncode == 2
    assert message in out.stderr and len(out.stderr.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_saturation_is_selectable_per_render(tmp_path):
    for mode in ("clamp", "normalize"):
        out = run(
            "--preset",
            "saturation",
            "--renderer",
            "reference",
            "--size",
            64,
            32,
            "--saturation",
            mode,
            "--out",
            tmp_path / f"{mode}.exr",
        )
        assert out.returncode == 0, out.stderr
    clamp, normal = exr.read(tmp_path / "clamp.exr"), exr.read(tmp_path / "normalize.exr")
    covered = clamp[..., 3] > 0
    assert clamp[..., :3][covered].max() == 1.0 and (clamp[..., :3][covered] == 1.0).mean() > 0.05
    assert normal[..., :3][covered].max() == pytest.approx(1.0) and (normal[..., :3][covered] == 1.0).sum() < 4
    assert json.loads((tmp_path / "normalize.json").read_text())["options"]["saturation"] == "normalize"


def two_grounds(tmp_path: Path) -> Path:
    """The shadows preset with a second ground plane, as a scene file."""
    d = json.loads(json.dumps(presets.get("shadows").scene((32, 16)).to_dict()))
    d["objects"].append({**d["objects"][-1], "name": "Ground 2", "center": [0.0, 0.0, -3.0]})
    path = tmp_path / "two-grounds.json"
    path.write_text(json.dumps(d))
    return path


@pytest.mark.parametrize(
    ("renderer", "scene", "message"),
    [
        ("eevee", "multi-light", "the EEVEE shadow-map path is term-matched for exactly one light; this scene has 2"),
        ("eevee", "ambient", "exactly one light; this scene has 0"),
        ("projected-shadow", "multi-light", "S16a projects the shadows from exactly one light; this scene has 2"),
        ("projected-shadow", "phong-n", "onto exactly one ground (an object of shape 'plane'); this scene has 0"),
        ("projected-shadow", "two grounds", "onto exactly one ground (an object of shape 'plane'); this scene has 2"),
    ],
)
def test_a_renderer_that_cannot_render_the_scene_says_why_in_one_line_before_any_work(
    tmp_path, renderer, scene, message
):
    """Exit 2, one line naming the renderer, the scene and why, nothing written; and before bpy is imported
    (bpy prints a line of its own on import, which would make two)."""
    source = ("--scene", two_grounds(tmp_path)) if scene == "two grounds" else ("--preset", scene)
    before = sorted(p.name for p in tmp_path.iterdir())
    out = run(*source, "--renderer", renderer, "--size", 32, 16, "--out", tmp_path / "x.exr")
    assert out.returncode == 2, out.stderr
    (line,) = out.stderr.strip().splitlines()
    assert line.startswith(f"render.py: error: --renderer {renderer} cannot render ") and line.endswith(message)
    assert sorted(p.name for p in tmp_path.iterdir()) == before and not out.stdout
