"""samples/demo.py (`make demo`) as a user runs it: the README picture's cells by default, its figures
computed in worker processes equal to the serial computation; samples/deck_floor.py's bad input.

numpy renderers (reference, whitted) keep it quick: what is under test is the sheet around the cells.
"""

import json
import subprocess
import sys
from pathlib import Path

from illumination_lab.core import exr, metrics
from illumination_lab.sheets import layout

SAMPLES = Path(__file__).resolve().parents[1] / "samples"
NUMPY = ["--renderers", "reference,whitted"]


def run(script: str, *args):
    return subprocess.run([sys.executable, str(SAMPLES / script), *map(str, args)], capture_output=True, text=True)


def test_the_demo_renders_the_readme_pictures_cells_unless_its_size_is_given(tmp_path):
    out = run("demo.py", "--preset", "rgb", *NUMPY, "--jobs", "1", "--no-cache", "--out", tmp_path / "picture")
    assert out.returncode == 0, out.stderr
    record = json.loads((tmp_path / "picture" / "slides.json").read_text())
    assert record["resolution"] == [256, 128]  # README.md: docs/slides.png is the sheet at 256 x 128 a cell
    assert "--size 256 128" in record["command"]  # the footer's rebuild command renders the same cells
    assert exr.read(tmp_path / "picture" / "renders" / "rgb-reference.exr").shape == (128, 256, 4)
    out = run("demo.py", "--preset", "rgb", *NUMPY, "--size", "64", "32", "--jobs", "1", "--out", tmp_path / "small")
    assert out.returncode == 0, out.stderr
    record = json.loads((tmp_path / "small" / "slides.json").read_text())
    assert record["resolution"] == [64, 32] and record["command"].count("--size") == 1


def test_figures_computed_in_worker_processes_are_those_of_the_serial_computation(tmp_path):
    """--jobs 2: each pair's figures (FLIP among them) computed in a worker process, each equal, to the
    last bit, to metrics.compare of the two exported renders here."""
    presets = [arg for name in ("rgb", "shadows", "whitted", "fog") for arg in ("--preset", name)]
    out = run("demo.py", *presets, *NUMPY, "--size", "64", "32", "--jobs", "2", "--no-cache", "--out", tmp_path)
    assert out.returncode == 0, out.stderr
    record = json.loads((tmp_path / "slides.json").read_text())
    renders = {(cell["row"], cell["column"]): exr.read(tmp_path / cell["render"]) for cell in record["cells"]}
    assert len(record["comparisons"]) == 4
    for comparison in record["comparisons"]:
        r = comparison["row"]
        serial = layout.json_safe(metrics.compare(renders[r, 0], renders[r, 1]))  # equal images: PSNR null
        assert {key: comparison[key] for key in serial} == serial
    assert sum(comparison["flip"] > 0.0 for comparison in record["comparisons"]) >= 2  # not all rows alike


def test_the_deck_floor_without_a_demo_is_one_line_exit_2(tmp_path):
    out = run("deck_floor.py", "--demo", tmp_path)
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.count("\n") == 1 and "no demo's slides.json there" in out.stderr
