"""The live frame (renderers/live.py): the frame after each kind of edit the panel makes equals a fresh
render of the edited scene, so the fast path (no rebuild, Cycles' session kept, no multilayer EXR) is
right, not just fast; and leaving it frees what it held."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bench.live import EDITS
from illumination_lab.addon import build
from illumination_lab.addon.build import BuildSpec, Graphs
from illumination_lab.core import presets
from support.render import render_nodes_in_place

SIZE = (64, 64)


@pytest.fixture
def lab_scene(bpy):
    scene = build.lab_scene()
    build.build_scene(presets.get("rgb").scene(SIZE), scene, BuildSpec(graphs=Graphs.LIVE))
    return scene


@pytest.mark.parametrize("kind", list(EDITS))
def test_the_frame_after_an_edit_is_a_fresh_render_of_the_edited_scene(lab_scene, kind):
    # The same Cycles kernel on the same shader at the same pixel centres, both read back losslessly as
    # float32: a fresh session (the one-shot path's multilayer EXR, persistent data off) gives the same
    # bits (docs/conventions.md, "The live frame"; measured: 0.0 apart on every kind of edit).
    from illumination_lab.renderers.live import LiveFrames, plain_values
    from illumination_lab.renderers.passes import configure_emission_path

    settings = [plain_values(s) for s in (lab_scene.render, lab_scene.render.image_settings, lab_scene.cycles)]
    with LiveFrames(lab_scene) as frames:
        before = frames.frame()
        for k in range(2):  # two edits of the kind, the second on a session kept through the first
            EDITS[kind](lab_scene, k)
            frame = frames.frame()
            assert not np.array_equal(frame, before), f"{kind}: the edit changed nothing"
            before = frame
        folder = frames.folder
    assert not folder.exists()
    assert [plain_values(s) for s in (lab_scene.render, lab_scene.render.image_settings, lab_scene.cycles)] == settings
    configure_emission_path(lab_scene)  # the one-shot path, in a fresh Cycles session
    fresh = render_nodes_in_place().rgba
    assert frame.shape == fresh.shape == (*SIZE[::-1], 4)
    np.testing.assert_array_equal(frame, fresh)


def test_the_benchmark_times_every_kind_of_edit_and_the_command_line(tmp_path):
    # The quick harness's two studies on a tiny image (docs/bench.md, "Live edits"): a row per kind of edit
    # whose steps add up to no more than its latency, and render.py's end to end beyond its render alone.
    script = Path(__file__).resolve().parents[1] / "samples" / "bench_render.py"
    cmd = [sys.executable, str(script), "--quick", "--sizes", "32", "--runs", "1", "--memory-renders", "0"]
    done = subprocess.run(
        [*cmd, "--paths", "live,command-line", "--out", str(tmp_path)], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    report = json.loads((tmp_path / "bench.json").read_text())
    assert [r["edit"] for r in report["live"]] == list(EDITS)
    for r in report["live"]:
        assert r["size"] == "32x32" and r["latency_s"] > 0.0 and math.isfinite(r["ratio"]) and r["ratio"] > 0.0
        steps = sum(v for k, v in r["phases"].items() if not k.startswith("cycles "))
        assert 0.0 < steps <= r["latency_s"] + 1e-9 and r["phases"]["cycles sampling"] > 0.0, r
        assert 0.0 < r["shown_s"] < r["latency_s"], r  # the readback is not part of a shown frame
    (row,) = report["command_line"]
    assert row["size"] == "32x16" and row["end_to_end_s"] > row["bpy_start_s"] > 0.0
    assert row["end_to_end_s"] > row["build_s"] + row["render_s"] > 0.0 and row["sweep_s"] > 0.0
    text = (tmp_path / "bench.md").read_text()
    assert "## Live edits: edit to frame" in text and "## The command line's fixed costs" in text


def test_frames_that_cannot_start_leave_the_scene_as_it_was(lab_scene, tmp_path, monkeypatch):
    # No folder for the frames (a temporary directory that is not there): one error, every setting back.
    import tempfile

    from illumination_lab.renderers.live import LiveFrames, plain_values

    structs = (lab_scene.render, lab_scene.render.image_settings, lab_scene.cycles, lab_scene.view_layers[0])
    settings = [plain_values(s) for s in structs]
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "missing"))
    frames = LiveFrames(lab_scene)  # held: its garbage collection would put the settings back by itself
    with pytest.raises(FileNotFoundError), frames:
        pass
    assert [plain_values(s) for s in structs] == settings and frames.folder is None
