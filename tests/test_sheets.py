"""samples/sheets.py as a user runs it: the grid, its files and figures, failures, --jobs and the cache.

Small renders (64 x 32) keep it quick. Tests that need a fake renderer call sheets.main in this process
(--jobs 1), where a monkeypatched registry is seen; the rest run the script as a user does.
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
import pytest

import sheets
from illumination_lab.core import exr, metrics, presets, reference
from illumination_lab.core.scene import Scene
from illumination_lab.renderers import cycles_settings
from illumination_lab.renderers.registry import RENDERERS, Renderer, stated_options
from illumination_lab.renderers.result import Result
from illumination_lab.sheets import cells, layout, plans

SCRIPT = Path(__file__).resolve().parents[1] / "samples" / "sheets.py"
SMALL = ["--size", "64", "32"]
BACKGROUND_8BIT = round(layout.BACKGROUND * 255)


def run(*args, cwd=None):
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True, text=True, cwd=cwd)


def png(path: Path) -> np.ndarray:
    return oiio.ImageBuf(str(path)).get_pixels(oiio.UINT8)


def crop(image: np.ndarray, box) -> np.ndarray:
    x, y, w, h = box
    return image[y : y + h, x : x + w]


def halved(desc):
    rgba = reference.render(desc)
    rgba[..., :3] *= 0.5
    return Result(rgba, desc, {"build": 0.0, "render": 0.0}, {"engine": "reference x 0.5"})


def broken(desc):
    raise RuntimeError("boom: the test renderer always fails")


@pytest.fixture
def fake_renderers(monkeypatch):
    monkeypatch.setitem(RENDERERS, "halved", Renderer("halved", "the reference at half intensity", halved, False))
    monkeypatch.setitem(RENDERERS, "broken", Renderer("broken", "a renderer that raises", broken, False))


def test_two_presets_by_three_renderers(bpy, fake_renderers, tmp_path, capsys):
    argv = ["slides", "--preset", "ambient", "--preset", "phong-n", "--renderers", "nodes,reference,halved"]
    assert sheets.main([*argv, *SMALL, "--out", str(tmp_path), "--jobs", "1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    progress = [line for line in lines if line.startswith("[")]
    assert [line.split("]")[0] for line in progress] == [f"[{i}/6" for i in range(1, 7)]
    assert all(" s, ETA " in line for line in progress) and "ambient / nodes" in progress[0]

    text = (tmp_path / "slides.json").read_text()
    record = json.loads(text)
    assert json.dumps(record, indent=1, allow_nan=False) + "\n" == text  # strict JSON that round-trips
    assert record["cache"] == {
        "folder": str(tmp_path / "cache"),
        "hits": 0,
        "renders": 6,
        "failed": 0,
        "figure_hits": 0,
    }
    assert record["command"].startswith("python samples/sheets.py slides --preset ambient")

    # Pixel size: 2 rows x (3 renders + 2 differences); each row is its label lines, the image, the
    # figures and a gap; then the colour bar and the footer.
    image, grid = png(tmp_path / "slides.png"), exr.read(tmp_path / "slides.exr")
    width, height = record["image_size"]
    assert image.shape == (height, width, 3) and grid.shape == (height, width, 4)
    boxes = [c["box"] for c in record["cells"] + record["comparisons"]]
    assert len(boxes) == 10 and all(b[2:] == [64, 32] for b in boxes)
    assert len({b[0] for b in boxes}) == 5 and len({b[1] for b in boxes}) == 2
    row_h = 3 * layout.LINE + 4 + 32 + 3 * layout.LINE + layout.PAD
    assert sorted({b[1] for b in boxes})[1] - sorted({b[1] for b in boxes})[0] == row_h
    footer_lines = (height - (2 * layout.PAD + 2 * layout.LINE + 2 * row_h + 3 * layout.LINE + 14)) / layout.LINE
    assert footer_lines == int(footer_lines) and 4 <= footer_lines <= 12

    # Labels: ink on every label line of every cell.
    for cell in record["cells"] + record["comparisons"]:
        x, y, w, _ = cell["label_box"]
        for k in range(3):
            line = image[y + k * layout.LINE : y + (k + 1) * layout.LINE, x : x + w]
            assert (np.abs(line.astype(int) - BACKGROUND_8BIT) > 60).any(axis=-1).sum() > 20, (cell, k)

    # The EXR holds the renders exactly, and the differences of exactly those renders.
    renders = {}
    for cell in record["cells"]:
        rgba = exr.read(tmp_path / cell["render"])
        np.testing.assert_array_equal(crop(grid, cell["box"]), rgba)
        renders[cell["row"], cell["renderer"]] = rgba
    for r, name in enumerate(("ambient", "phong-n")):
        expected = reference.render(presets.get(name).scene((64, 32)))
        np.testing.assert_array_equal(renders[r, "reference"], expected)
        np.testing.assert_array_equal(renders[r, "halved"][..., :3], expected[..., :3] * 0.5)
    for comp in record["comparisons"]:
        a, b = renders[comp["row"], "nodes"], renders[comp["row"], comp["b"]]
        d, _ = layout.difference(a, b)
        np.testing.assert_array_equal(crop(grid, comp["box"])[..., :3], d.astype(np.float32))
        expected = metrics.compare(a, b)
        assert {k: comp[k] for k in expected} == {
            **expected,
            "psnr": None if math.isinf(expected["psnr"]) else expected["psnr"],
        }
    assert record["comparisons"][0]["max_abs"] == 0.0  # T1: the node path is exact
    assert 0.4 < record["comparisons"][1]["max_abs"] < 0.5  # T1 halved: the brightest sphere, 0.8 -> 0.4

    rows = (tmp_path / "slides.csv").read_text().splitlines()
    assert rows[0] == f"# rebuild: {record['command']}" and len(rows) == 2 + 10
    # Each render's JSON record is a scene description that recomputes the render.
    scene = Scene.from_dict(json.loads((tmp_path / "renders" / "phong-n-reference.json").read_text()))
    np.testing.assert_array_equal(reference.render(scene), renders[1, "reference"])


def test_a_sheet_says_what_each_cycles_cell_reached_and_where_its_time_went(tmp_path):
    """A cell stopped by noise prints and records the RMSE it reached; the sheet prints its time split:
    Blender's start-up, each column's cells, the cells' wall time, the assembly (issue 15)."""
    args = ["slides", "--preset", "phong-n", "--renderers", "nodes,reference,cycles:rmse=0.05", *SMALL]
    out = run(*args, "--jobs", 1, "--no-cache", "--out", tmp_path)
    assert out.returncode == 0, out.stderr
    (cycles_line,) = [line for line in out.stdout.splitlines() if "/ cycles rmse=0.05:" in line]
    record = json.loads((tmp_path / "slides.json").read_text())
    sampling = record["cells"][2]["settings"]["sampling"]
    assert sampling["reached"] and sampling["target_rmse"] == 0.05 and sampling["rmse_estimate"] <= 0.05
    assert f"RMSE {sampling['rmse_estimate']:.2g} <= 0.05 at {sampling['samples_mean']:.0f} spp" in cycles_line
    pilot = 2 * cycles_settings.PILOT_SAMPLES  # round 0, the pilot; an adaptive round adds two halves of 16 or more
    only_pilot = [r["threshold"] for r in sampling["rounds"]] == [None]
    assert sampling["samples_mean"] == pilot if only_pilot else sampling["samples_mean"] >= pilot + 32
    render = json.loads((tmp_path / "renders" / "phong-n-cycles-rmse0.05.json").read_text())
    assert render["render"]["sampling"] == sampling  # the render's own record has it too
    t = record["seconds"]
    assert t["startup_processes"] == 1 and t["startup"] > 0.1  # this process imported bpy, once
    assert list(t["columns"]) == ["nodes", "reference", "cycles rmse=0.05"]
    for cell, label in zip(record["cells"], t["columns"], strict=True):  # a cell's wall holds its build and render
        assert t["columns"][label] >= cell["seconds"]["build"] + cell["seconds"]["render"] > 0, label
    assert t["startup"] + sum(t["columns"].values()) <= t["cells"] <= t["wall"]  # one process, in turn
    assert t["assembly"] > 0 and t["cells"] + t["assembly"] == pytest.approx(t["wall"], abs=1e-6)
    (split,) = [line for line in out.stdout.splitlines() if line.startswith("time: ")]
    assert "Blender start-up" in split and "cycles rmse=0.05 " in split and "sheet assembly" in split


def test_a_failing_renderer_marks_its_cell_and_exits_1(fake_renderers, tmp_path, capsys):
    argv = ["slides", "--preset", "ambient", "--renderers", "reference,broken", *SMALL, "--out", str(tmp_path)]
    assert sheets.main(argv) == 1
    assert "FAILED (RuntimeError: boom" in capsys.readouterr().out
    record = json.loads((tmp_path / "slides.json").read_text())
    ok, failed = record["cells"]
    assert ok["error"] is None and failed["error"] == "RuntimeError: boom: the test renderer always fails"
    assert failed["render"] is None and failed["box"] is None
    assert record["comparisons"][0]["error"] == "no comparison: broken failed"
    assert record["cache"]["failed"] == 1
    # The message is drawn where the image would be, in the failure colour.
    image = png(tmp_path / "slides.png").astype(int)
    x, y, w, h = failed["label_box"]
    below = image[y + h : y + h + 32, x : x + w]
    red = (below[..., 0] > 200) & (below[..., 1] < 140)
    assert red.sum() > 50
    assert (tmp_path / "slides.exr").is_file() and (tmp_path / "slides.csv").is_file()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("slides", "--preset", "glossy"), "unknown preset 'glossy'"),
        (("slides", "--renderers", "nodes,povray"), "unknown renderer 'povray'"),
        (("slides", "--renderers", "nodes,reference:spp=4"), "reference takes no option 'spp'"),
        (("slides", "--renderers", "nodes,cycles:spp=4:rmse=0.02"), "exclude each other: give one"),
        (("sweep", "--sweep", "shininess=1,2"), "unknown material parameter 'shininess'"),
        (("sweep", "--sweep", "ks=0.5,2"), "ks = 2.0 is out of range"),
        (("sweep",), "--sweep KEY=V1,V2,... is needed by the sweep sheet"),
        (("slides", "--scheduler", "tcp://127.0.0.1:8786"), "--scheduler ADDRESS goes with --executor dask"),
        (("slides", "--executor", "dask"), "--scheduler ADDRESS goes with --executor dask"),
        (("slides", "--executor", "ray"), "argument --executor: invalid choice: 'ray'"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, args, message):
    out = run(*args, *SMALL, "--out", tmp_path / "out", cwd=tmp_path)
    assert out.returncode == 2
    assert message in out.stderr and len(out.stderr.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ("slides", "--preset", "rgb", "--preset", "multi-light", "--renderers", "reference,eevee"),
            "--renderers eevee cannot render row multi-light: the EEVEE shadow-map path is term-matched for "
            "exactly one light; this scene has 2",
        ),
        (
            ("terms", "--preset", "multi-light", "--renderers", "nodes,projected-shadow"),
            "--renderers projected-shadow cannot render row terms-multi-light-1: S16a projects the shadows from "
            "exactly one light; this scene has 2",
        ),
        (
            ("sweep", "--sweep", "n=1,5", "--preset", "rgb", "--renderers", "reference,projected-shadow"),
            "--renderers projected-shadow cannot render row rgb-n-1: S16a projects the shadows onto exactly one "
            "ground (an object of shape 'plane'); this scene has 0",
        ),
        (
            ("sweep", "--sweep", "ks=0.2,0.4", "--preset", "multi-light", "--renderers", "eevee:spp=2,reference"),
            "--renderers eevee spp=2 cannot render row multi-light-ks-0.2: the EEVEE",
        ),
    ],
    ids=["slides", "terms", "sweep", "sweep, first column"],
)
def test_a_renderer_that_cannot_render_a_row_is_one_line_exit_2_before_any_work(tmp_path, args, message):
    """Every sheet kind checks each cell before rendering any: one line, exit 2, no folder made, and no bpy
    imported (it prints a line of its own)."""
    out = run(*args, *SMALL, "--out", tmp_path / "out", cwd=tmp_path)
    assert out.returncode == 2, out.stderr
    (line,) = out.stderr.strip().splitlines()
    assert line.startswith("sheets.py: error: ") and message in line and not out.stdout
    assert list(tmp_path.iterdir()) == []


WITHOUT_DASK = (  # python -c WITHOUT_DASK SCRIPT ARGS: the script as if `distributed` were not installed
    "import runpy, sys; sys.modules['distributed'] = None; sys.argv = sys.argv[1:]; "
    "runpy.run_path(sys.argv[0], run_name='__main__')"
)


@pytest.mark.parametrize(
    ("script", "args"),
    [("sheets.py", ("sweep", "--sweep", "n=1,5", *SMALL)), ("demo.py", SMALL), ("bench_render.py", ("--quick",))],
)
def test_the_dask_executor_without_dask_says_how_to_install_it_exit_2(tmp_path, script, args):
    """Dask is an optional extra: where it is not installed (the default .venv; hidden here, should this
    environment have it), --executor dask is one line naming the install command, exit 2, nothing written."""
    path = SCRIPT.parent / script
    argv = [*args, "--executor", "dask", "--scheduler", "tcp://127.0.0.1:8786", "--out", tmp_path / "out"]
    out = subprocess.run([sys.executable, "-c", WITHOUT_DASK, path, *map(str, argv)], capture_output=True, text=True)
    assert out.returncode == 2, out.stderr
    (line,) = out.stderr.strip().splitlines()
    assert line.endswith(
        "error: --executor dask needs Dask, an optional extra: pip install -r requirements-dask.txt (or: make dask)"
    )
    assert list(tmp_path.iterdir()) == []


def test_jobs_2_and_jobs_1_give_identical_sheets(tmp_path):
    common = ["slides", "--preset", "phong-n", "--preset", "rgb", "--renderers", "nodes,reference", *SMALL]
    for jobs in (1, 2):
        out = run(*common, "--no-cache", "--jobs", jobs, "--out", tmp_path / f"j{jobs}")
        assert out.returncode == 0, out.stderr
    one, two = (json.loads((tmp_path / f"j{j}" / "slides.json").read_text()) for j in (1, 2))
    assert (one["jobs"], two["jobs"]) == (1, 2) and one["command"] == two["command"].replace("/j2", "/j1")
    np.testing.assert_array_equal(exr.read(tmp_path / "j1/slides.exr"), exr.read(tmp_path / "j2/slides.exr"))
    assert one["comparisons"] == two["comparisons"]
    for a, b in zip(one["cells"], two["cells"], strict=True):
        assert {**a, "seconds": None, "key": None} == {**b, "seconds": None, "key": None}  # keys: see the cache test
    # The PNGs differ only in the render times printed in the labels, and in the footer's --out.
    a, b = png(tmp_path / "j1/slides.png"), png(tmp_path / "j2/slides.png")
    same = np.ones(a.shape[:2], bool)
    for cell in one["cells"]:
        x, y, w, h = cell["label_box"]
        same[y : y + h, x : x + w] = False
    same[-(layout.PAD + 4 * layout.LINE) :] = False
    np.testing.assert_array_equal(a[same], b[same])


def test_rerun_renders_nothing_and_a_changed_value_only_its_row(bpy, tmp_path, capsys):
    def sweep(values):
        argv = ["sweep", "--preset", "phong-ks", "--sweep", f"n={values}", *SMALL, "--out", str(tmp_path)]
        assert sheets.main([*argv, "--jobs", "1"]) == 0
        return json.loads((tmp_path / "sweep-phong-ks-n.json").read_text())

    first = sweep("5,20")
    assert first["cache"]["hits"] == 0 and first["cache"]["renders"] == 4
    again = sweep("5,20")
    assert again["cache"]["hits"] == 4 and again["cache"]["renders"] == 0 and again["cache"]["figure_hits"] == 2
    assert again["comparisons"] == first["comparisons"]
    assert capsys.readouterr().out.count(": cached") == 4
    changed = sweep("5,40")
    assert changed["cache"]["hits"] == 2 and changed["cache"]["renders"] == 2 and changed["cache"]["figure_hits"] == 1
    assert [c["cached"] for c in changed["cells"]] == [True, True, False, False]
    assert changed["comparisons"][0] == first["comparisons"][0] and [r["title"] for r in changed["rows"]] == [
        "n = 5",
        "n = 40",
    ]


def test_a_damaged_cache_renders_again_with_one_line_per_entry(tmp_path):
    """Entries left empty, cut short, garbage or half missing (a crash, a full disk) are rendered or
    computed again, each with one line; the sheet is the undamaged run's, and the cache whole again after."""
    argv = ["slides", "--preset", "phong-n", "--preset", "rgb", "--preset", "shadows", *SMALL, "--jobs", "1"]
    argv += ["--renderers", "reference,whitted", "--out", tmp_path / "out"]
    assert run(*argv).returncode == 0
    undamaged = exr.read(tmp_path / "out" / "slides.exr")
    cache = tmp_path / "out" / "cache"
    keys = [cell["key"] for cell in json.loads((tmp_path / "out" / "slides.json").read_text())["cells"]]
    assert len(set(keys)) == 6
    figures = sorted(cache.glob("figures-*.json"))
    (cache / f"{keys[0]}.exr").write_bytes(b"")  # empty
    exr_bytes = (cache / f"{keys[1]}.exr").read_bytes()
    (cache / f"{keys[1]}.exr").write_bytes(exr_bytes[: len(exr_bytes) // 2])  # cut short
    (cache / f"{keys[2]}.json").write_text('{"renderer": "whit')  # garbage
    (cache / f"{keys[3]}.exr").unlink()  # a JSON without its EXR
    (cache / f"{keys[4]}.json").write_bytes(b"")  # empty
    figures[0].write_text("[1, 2")  # garbage
    again = run(*argv)
    assert again.returncode == 0 and not again.stderr, again.stderr
    lines = [line for line in again.stdout.splitlines() if line.startswith("cache: ")]
    assert len(lines) == 6 and all(line.endswith("again") for line in lines), lines
    for key in keys[:5]:
        assert sum(f"render {key[:16]} is damaged" in line for line in lines) == 1
    assert sum(f"{figures[0].name} is damaged" in line for line in lines) == 1
    record = json.loads((tmp_path / "out" / "slides.json").read_text())
    assert (record["cache"]["hits"], record["cache"]["renders"], record["cache"]["figure_hits"]) == (1, 5, 2)
    np.testing.assert_array_equal(exr.read(tmp_path / "out" / "slides.exr"), undamaged)
    whole = run(*argv)
    assert whole.returncode == 0 and "cache: " not in whole.stdout
    assert json.loads((tmp_path / "out" / "slides.json").read_text())["cache"]["hits"] == 6


def test_a_cache_entry_that_is_not_the_render_its_key_names_renders_again_with_one_line(tmp_path):
    """Whole, readable entries that are not their key's render (issue 21): EXRs of another size, another
    channel count or another entry's pixels; JSON that is no record, another entry's record, or a record
    whose fields are not what a record holds; figures of another pair, or not numbers. Each is rendered
    or computed again with one line; the sheet is the clean run's."""
    argv = ["slides", *(arg for p in ("phong-n", "rgb", "shadows", "ambient") for arg in ("--preset", p))]
    argv += [*SMALL, "--jobs", "1", "--renderers", "reference,whitted", "--out", tmp_path / "out"]
    assert run(*argv).returncode == 0
    clean = exr.read(tmp_path / "out" / "slides.exr")
    cache = tmp_path / "out" / "cache"
    record = json.loads((tmp_path / "out" / "slides.json").read_text())
    keys, comparisons = [cell["key"] for cell in record["cells"]], record["comparisons"]
    assert len(set(keys)) == 8
    image, record = (lambda k: cache / f"{k}.exr"), (lambda k: cache / f"{k}.json")
    pixels = exr.read(image(keys[0]))
    exr.write_exr(image(keys[0]), pixels[:1, :1])  # 1 x 1
    exr.write_exr(image(keys[1]), pixels[..., :3], ("R", "G", "B"))  # 3 channels
    exr.write_exr(image(keys[2]), pixels[:16, :32])  # another size
    image(keys[3]).write_bytes(image(keys[4]).read_bytes())  # another entry's render, of the same size
    record(keys[4]).write_text("[1, 2]")  # valid JSON, not a record
    record(keys[5]).write_text(record(keys[6]).read_text())  # another entry's record
    fields = json.loads(record(keys[6]).read_text())
    record(keys[6]).write_text(json.dumps({**fields, "seconds": "fast", "settings": [1]}))  # not a record's fields
    fields = json.loads(record(keys[7]).read_text())  # a consistent entry of the wrong size: record and EXR
    dot = exr.read(image(keys[7]))[:1, :1]
    record(keys[7]).write_text(json.dumps({**fields, "shape": [1, 1, 4], "pixels": cells.pixel_digest(dot)}))
    exr.write_exr(image(keys[7]), dot)
    figures = sorted(cache.glob("figures-*.json"))  # and the figures of a difference: another pair's, no numbers
    figures[1].write_text(figures[0].read_text())
    own = figures[2].stem.removeprefix("figures-")
    figures[2].write_text(json.dumps({"identity": own, "figures": {"max_abs": "big"}}))
    again = run(*argv)
    assert again.returncode == 0 and not again.stderr, again.stderr
    lines = [line for line in again.stdout.splitlines() if line.startswith("cache: ")]
    for key in keys:
        assert sum(line.startswith(f"cache: render {key[:16]} is damaged (") for line in lines) == 1, (key, lines)
    for path in figures[1:3]:
        assert sum(line.startswith(f"cache: {path.name} is damaged (") for line in lines) == 1, (path, lines)
    assert len(lines) == 10 and all(line.endswith(" again") for line in lines), lines
    assert "8 cells: 0 from the cache" in again.stdout
    record = json.loads((tmp_path / "out" / "slides.json").read_text())
    assert record["comparisons"] == comparisons and record["cache"]["figure_hits"] == 2
    np.testing.assert_array_equal(exr.read(tmp_path / "out" / "slides.exr"), clean)
    whole = run(*argv)
    assert whole.returncode == 0 and "cache: " not in whole.stdout and "8 from the cache" in whole.stdout


def test_a_preset_with_a_stated_cycles_target_renders_at_it_where_nothing_else_is_asked():
    columns = [plans.Column("nodes"), plans.Column("cycles"), plans.Column("cycles", (("spp", 16),))]
    columns.append(plans.Column("cycles-whitted", (("rmse", 0.01),)))
    plan = plans.slide_deck(["whitted", "rgb"], (64, 32), columns)
    stated = presets.get("whitted").cycles_rmse
    assert stated == 0.04 and presets.get("rgb").cycles_rmse is None
    assert [plan.cell(0, c)[1].options for c in range(4)] == [
        (),
        (("rmse", stated),),
        (("spp", 16),),
        (("rmse", 0.01),),
    ]
    assert [plan.cell(1, c)[1] for c in range(4)] == columns
    assert plan.stem(0, 1) == "whitted-cycles-rmse0.04" and plan.stem(1, 1) == "rgb-cycles"
    # samples/render.py asks the same rule of the registry
    assert stated_options("cycles", {}, "whitted") == {"rmse": stated}
    assert stated_options("cycles", {"spp": 4}, "whitted") == {"spp": 4}
    assert stated_options("nodes", {}, "whitted") == {} and stated_options("cycles", {}, None) == {}


def test_term_breakdown_adds_one_term_per_row():
    plan = plans.term_breakdown("fog", (64, 32), [plans.Column("nodes")])
    terms = [(r.scene.options.diffuse, r.scene.options.specular, r.scene.options.attenuation) for r in plan.rows]
    assert terms == [(False, False, False), (True, False, False), (True, True, False), *[(True, True, True)] * 2]
    assert [r.scene.fog.enabled for r in plan.rows] == [False] * 4 + [True]
    assert all(r.scene.options.ambient for r in plan.rows)
    # The fog preset's light has c = 1, 0, 0 (f_at = 1): from the attenuation step on it takes F1's.
    assert [r.scene.lights[0].c3 for r in plan.rows] == [0.0] * 3 + [presets.ATTENUATION_LIGHT.c3] * 2
    assert plan.notes and "F1" in plan.notes[0]


def test_sweep_sets_every_material_and_parses_colours():
    key, values = plans.parse_sweep("Od=1:0:0,0.5")
    assert key == "Od" and values == [(1.0, 0.0, 0.0), (0.5, 0.5, 0.5)]
    plan = plans.sweep("rgb", "n", [1.0, 200.0], (64, 32), [plans.Column("reference")])
    assert [{m.n for m in r.scene.materials.values()} for r in plan.rows] == [{1.0}, {200.0}]
    with pytest.raises(ValueError, match="takes 3 number"):
        plans.parse_sweep("Os=1:0")
