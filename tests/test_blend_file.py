"""A .blend saved with a slide scene, reopened in a fresh process (tests/scripts/blend_reopen.py), keeps its
bindings (drivers, light rigs, groups, modifiers) and renders the same image bit for bit; moving its
light there relights it as the numpy model of the moved light says (test_ui.py reopens in-process)."""

import copy
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

import blend_reopen
from illumination_lab.addon import build, describe
from illumination_lab.core import presets
from illumination_lab.core.scene import Fog
from illumination_lab.renderers.passes import render_passes
from illumination_lab.renderers.result import Result
from support.render import assert_within_bound, light_of, max_error, render_live

SCRIPT = Path(__file__).resolve().parent / "scripts" / "blend_reopen.py"


def every_binding():
    """F4's flat, Gouraud and Phong meshes (the mesh-shading modifiers and both light rigs) under F3's
    point light and spot, attenuated and fogged (every scene setting driven)."""
    desc = presets.get("shading").scene((96, 48))
    desc.lights.append(copy.deepcopy(presets.SPOT))
    desc.options.attenuation = True
    light_of(desc, "Light").c3 = 0.05
    desc.fog = Fog(enabled=True, z_a=8.0, z_b=14.0, s_a=0.0, s_b=0.6, color=(0.2, 0.3, 0.5))
    return desc


def test_a_saved_file_reopened_in_a_fresh_process_keeps_its_bindings_and_its_image(bpy, tmp_path):
    desc = every_binding()
    render_live(copy.deepcopy(desc))
    scene = build.lab_scene()
    saved, _ = render_passes(scene)
    held = blend_reopen.bindings()
    assert {"IL Lights", "IL Lights (GN)", "IL Mesh Shading"} <= set(held["groups"])
    drivers = [d for block in held["drivers"].values() for d in block]
    # valid, and simple expressions, which Blender evaluates without Python: the file renders the same
    # where auto-run scripts are off (the bpy module itself runs Python drivers even then, measured)
    assert len(drivers) > 100 and all(d[4] and d[5] for d in drivers)
    path = tmp_path / "lab.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path), copy=True)
    out = tmp_path / "reopened.npz"
    done = subprocess.run(
        [sys.executable, str(SCRIPT), str(path), str(out)], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr[-2000:]
    line = next(li for li in done.stdout.splitlines() if li.startswith("BINDINGS "))
    assert json.loads(line.removeprefix("BINDINGS ")) == json.loads(json.dumps(held))
    images = np.load(out)
    assert np.array_equal(images["reopened_rgba"], saved["rgba"])  # bit for bit
    # The light moved in that process: the image follows it.
    light_of(desc, "Light").location = blend_reopen.MOVED_TO
    moved = {k.removeprefix("moved_"): images[k] for k in images.files if k.startswith("moved_")}
    rgba = moved.pop("rgba")
    result = Result(rgba, describe.describe(scene), {}, {}, moved)  # the objects as the file numbers them
    assert_within_bound(result, desc)
    assert max_error(rgba, saved["rgba"], rgba[..., 3] > 0) > 0.05
