"""The same slide material renders in EEVEE: its emission-only output matches Cycles' to half-float precision."""

import numpy as np

from illumination_lab.addon import build
from illumination_lab.core import exr, presets
from support.render import render_live

# EEVEE writes half floats (a step of 4.9e-4 just below 1) and samples the pixel differently: the
# bound leaves room for both at highlight edges; the mean shows the bulk agrees far better.
MAX_BOUND, MEAN_BOUND = 1e-2, 1e-3


def test_eevee_renders_the_node_model_like_cycles(bpy, tmp_path):
    cycles = render_live(presets.get("rgb").scene((96, 48)))
    scene = build.lab_scene()
    scene.render.engine = "BLENDER_EEVEE" if "BLENDER_EEVEE" in _engines(bpy) else "BLENDER_EEVEE_NEXT"
    scene.eevee.taa_render_samples = 1
    scene.render.filter_size = 0.0
    scene.render.filepath = str(tmp_path / "eevee.exr")
    bpy.ops.render.render(write_still=True, scene=scene.name)
    eevee = exr.read_passes(tmp_path / "eevee.exr")["Combined"]
    both = (eevee[..., 3] > 0.99) & (cycles.rgba[..., 3] > 0)
    assert both.sum() > 0.9 * (cycles.rgba[..., 3] > 0).sum()
    diff = np.abs(eevee[..., :3] - cycles.rgba[..., :3])[both]
    assert diff.max() < MAX_BOUND and diff.mean() < MEAN_BOUND


def _engines(bpy):
    return {item.identifier for item in bpy.types.RenderSettings.bl_rna.properties["engine"].enum_items}
