"""The live frame (renderers/live.py): the frame after each kind of edit the panel makes equals a fresh
render of the edited scene, so the fast path (no rebuild, Cycles' session kept, no multilayer EXR) is
right, not just fast; and leaving it frees what it held."""

import numpy as np
import pytest

from bench.live import EDITS
from illumination_lab.addon import build
from illumination_lab.addon.build import BuildSpec, Graphs
from illumination_lab.core import presets
from support import render_nodes_in_place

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
