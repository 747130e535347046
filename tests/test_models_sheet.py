"""The models sheet (sheets/plans.py model_sheet, `samples/sheets.py models`): one column per model of the
ladder at the preset's matched widths, a difference column per consecutive pair with the sheets' figures,
a row of lobe plots, and --probe on every scene of the sheet. The numpy reference renders it: no bpy."""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
import pytest

from illumination_lab.core import exr, metrics, presets, reflection
from illumination_lab.core.scene import Scene
from illumination_lab.sheets import layout, plans

SCRIPT = Path(__file__).resolve().parents[1] / "samples" / "sheets.py"
SIZE = ("--size", "160", "64")


def run(*args):
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True, text=True)


def test_each_column_is_the_ladders_model_at_the_presets_matched_width():
    """model-ladder's own spheres are the ladder at matched width (core/presets.py): column c must give every
    sphere what the preset gives sphere c."""
    desc = presets.get("model-ladder").scene((160, 64))
    plan = plans.model_sheet("model-ladder", (160, 64), [plans.Column("reference"), plans.Column("nodes")])
    assert plan.width == 5 and plan.differences() == ((0, 1), (1, 2), (2, 3), (3, 4))
    own = [desc.materials[ob.material] for ob in desc.objects]
    assert [m.specular for m in own] == list(reflection.ladder())
    for c, want in enumerate(own):
        for r in range(2):
            scene, column, header = plan.cell(r, c)
            assert column.renderer == ("reference", "nodes")[r]
            assert header == reflection.MODELS[want.specular].width.header
            for m in scene.materials.values():
                assert (m.specular, m.ks, m.kd, m.ka) == (want.specular, want.ks, want.kd, want.ka)
                for key, value in want.params.items():
                    assert m.params[key] == pytest.approx(value, rel=1e-9), (c, key)
    assert len({plan.stem(r, c) for r in range(2) for c in range(5)}) == 10  # one file per cell


def test_the_lobe_row_draws_each_model_at_the_middle_spheres_highlight():
    desc = presets.get("model-ladder").scene((160, 64))
    plan = plans.model_sheet("model-ladder", (160, 64), [plans.Column("reference")])
    assert [len(p.lobes) for p in plan.pictures] == [1] * 5 + [2] * 4
    assert [p.lobes[0].model for p in plan.pictures[:5]] == list(reflection.ladder())
    assert [(p.lobes[0].model, p.lobes[1].model) for p in plan.pictures[5:]] == list(
        zip(reflection.ladder(), reflection.ladder()[1:], strict=False)
    )
    for picture in plan.pictures:
        N, L, V = (np.array(v) for v in (picture.N, picture.L, picture.V))
        R = 2 * N * (N @ L) - L
        assert N @ L > 0 and R @ V > 0.999  # the highlight: V nearly along the mirror direction of L
        light = np.array(desc.lights[0].location)
        centre = np.array(desc.objects[2].center)  # L points from a point of the middle sphere to the light
        P = centre + N * desc.objects[2].radius
        np.testing.assert_allclose(L, (light - P) / np.linalg.norm(light - P), atol=1e-9)


def test_the_sheet_as_a_user_runs_it(tmp_path):
    done = run("models", "--renderers", "reference", *SIZE, "--out", tmp_path, "--jobs", "1")
    assert done.returncode == 0, done.stderr
    record = json.loads((tmp_path / "models-model-ladder.json").read_text())
    assert record["headers"] == [reflection.MODELS[m].width.header for m in reflection.ladder()]
    assert record["pairs"] == [[0, 1], [1, 2], [2, 3], [3, 4]]
    renders = {cell["column"]: exr.read(tmp_path / cell["render"]) for cell in record["cells"]}
    assert len(renders) == 5
    for figures in record["comparisons"]:  # the sheets' figures, FLIP among them, of consecutive models
        a, b = (record["headers"].index(x) for x in (figures["a"], figures["b"]))
        assert b == a + 1
        want = metrics.compare(renders[a], renders[b])
        for key in ("max_abs", "rmse", "flip", "over_threshold"):
            assert figures[key] == pytest.approx(want[key], rel=1e-9, abs=1e-12), key
    sheet = oiio.ImageBuf(str(tmp_path / "models-model-ladder.png")).get_pixels(oiio.UINT8)
    assert len(record["pictures"]) == 9
    for picture in record["pictures"]:  # a lobe plot, white ground and ink, where the record says
        x, y, w, h = picture["box"]
        crop = sheet[y : y + h, x : x + w]
        assert (w, h) == (160, 64) and (crop == 255).mean() > 0.5 and (crop < 128).any()
    background = round(layout.BACKGROUND * 255)
    x, y, w, h = record["cells"][0]["box"]
    assert (sheet[y : y + h, x : x + w] == background).any()  # the renders stay renders


def test_probe_prints_every_model_and_the_cells_values(tmp_path):
    done = run("models", "--renderers", "reference", *SIZE, "--out", tmp_path, "--probe", "80", "30", "--no-cache")
    assert done.returncode == 0, done.stderr
    blocks = done.stdout.split("-- models-model-ladder-")[1:]
    assert len(blocks) == 5
    record = json.loads((tmp_path / "models-model-ladder.json").read_text())
    for block, cell in zip(blocks, record["cells"], strict=True):
        pixel = exr.read(tmp_path / cell["render"])[30, 80, :3]
        printed = re.search(r"the reference's pixel \(([^)]*)\)", block).group(1)
        np.testing.assert_allclose([float(v) for v in printed.split(",")], pixel, atol=1e-6)
        assert re.search(r"reference .*: \(", block)
    assert len(list(tmp_path.glob("models-model-ladder-probe-80-30-*.png"))) == 5


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["models", "--preset", "ambient"], "has no light"),
        (["models", "--probe", "160", "0"], "outside the 160 x 64 image"),
        (["models", "--preset", "rgb", "--preset", "fog"], "takes one --preset"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, args, message):
    done = run(*args, *SIZE, "--renderers", "reference", "--out", tmp_path / "out")
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and message in done.stderr, done.stderr
    assert not (tmp_path / "out").exists()


def test_a_scene_of_other_models_translates_each_material_from_its_own():
    """blinn-vs-phong: (R.V)^20, (N.H)^80.7 and (N.H)^20; the GGX column gives the first two one roughness
    (they are matched) and the third a wider one, each from its own width."""
    desc = presets.get("blinn-vs-phong").scene((96, 48))
    ggx = plans.translated(desc, "ggx")
    r = [ggx.materials[ob.material].params["roughness"] for ob in desc.objects]
    assert r[0] == pytest.approx(r[1], rel=1e-9) and r[2] > r[1]
    assert Scene.from_dict(ggx.to_dict()).to_dict() == ggx.to_dict()  # a valid description
