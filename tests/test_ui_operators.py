"""The interface's operators: each changes the scene as documented on a valid context, is disabled (poll)
or reports an error and changes nothing on an invalid one, and is undone by one undo."""

import json
import math
import re
from types import SimpleNamespace

import numpy as np
import pytest

from illumination_lab.addon import build, preferences
from illumination_lab.addon.describe import describe
from illumination_lab.core import exr, parameters, reference
from illumination_lab.core.scene import Scene
from illumination_lab.operators import render_view, view
from illumination_lab.operators.shading import SHADING_ITEMS, ILLUMINATION_LAB_OT_set_shading
from illumination_lab.renderers import registry
from illumination_lab.renderers.live import plain_values
from illumination_lab.renderers.registry import RENDERERS

SIZE = (64, 32)


@pytest.fixture
def out(tmp_path, monkeypatch):
    """Renders and sheets go to a fresh folder, at one sample per pixel (the pixel centre)."""
    monkeypatch.setattr(preferences, "output_folder", lambda context=None: tmp_path)
    monkeypatch.setitem(preferences.DEFAULTS, "samples", 1)
    return tmp_path


@pytest.fixture
def undoable(bpy):
    """Blender's undo as a user has it. In background mode the undo system starts off until something
    pushes a step ("Undo disabled at startup in background-mode (call `ed.undo_push()` to explicitly
    initialize the undo-system)", ed_undo.cc), so one push stands for the file as opened; after it, only
    the operators push steps, each by its own bl_options."""
    bpy.ops.ed.undo_push(message="opened")
    return bpy


def undo(bpy):
    """One Ctrl+Z, which must leave the build's own step: the lab scene as it is after it."""
    bpy.ops.ed.undo()
    assert build.LAB_SCENE in bpy.data.scenes, "one undo went back past the build: the operator pushed no step"
    return bpy.data.scenes[build.LAB_SCENE]


def pressed(operator, **properties):
    """Run an operator as a button or F3 does: with undo. From Python, bpy.ops pushes no undo step unless
    asked to (its `undo` argument, WM_operator_call_py); asked, the step is pushed only if the operator
    has 'UNDO' in its bl_options."""
    return operator("EXEC_DEFAULT", True, **properties)


def lab(bpy, preset, active=None):
    bpy.ops.illumination_lab.build_slide_scene(preset=preset, width=SIZE[0], height=SIZE[1])
    scene = bpy.data.scenes[build.LAB_SCENE]
    scene.view_layers[0].objects.active = scene.objects[active] if active else None
    return scene


def model_tree(scene, name):
    return scene.objects[name].active_material.node_tree.nodes["Illumination Model"].node_tree.name


def inputs(scene, name):
    node = scene.objects[name].active_material.node_tree.nodes["Illumination Model"]
    return [tuple(s.default_value) if hasattr(s.default_value, "__len__") else s.default_value for s in node.inputs]


# -- Build Slide Scene: the preferences' resolution ------------------------------------------------------


def test_build_takes_the_preferences_resolution_unless_given(bpy, monkeypatch):
    monkeypatch.setitem(preferences.DEFAULTS, "resolution", (200, 100))
    bpy.ops.illumination_lab.build_slide_scene(preset="ambient")
    r = bpy.data.scenes[build.LAB_SCENE].render
    assert (r.resolution_x, r.resolution_y) == (200, 100)
    bpy.ops.illumination_lab.build_slide_scene(preset="ambient", width=30)
    assert (r.resolution_x, r.resolution_y) == (30, 100)


# -- Set Shading Model ---------------------------------------------------------------------------------


def test_set_shading_swaps_the_group_and_keeps_the_coefficients(bpy, out):
    scene = lab(bpy, "shading", active="Left")  # F4: Left flat, Centre Gouraud, Right Phong
    assert model_tree(scene, "Left") == "IL Flat Shading (S13)"
    values = inputs(scene, "Left")
    assert bpy.ops.illumination_lab.set_shading(shading="PER_PIXEL") == {"FINISHED"}
    assert model_tree(scene, "Left") == model_tree(scene, "Right") == "IL Phong Shading (S15)"
    assert inputs(scene, "Left") == values
    assert "IL Flat Shading (S13)" not in bpy.data.node_groups  # no material uses it any more
    result = view.render_view(bpy.context, "nodes")
    assert result.scene.materials["left"].shading == "per-pixel"
    p = result.passes
    expected = reference.shade_passes(result.scene, p["Position"].astype(float), p["Normal"].astype(float), p["index"])
    covered = result.rgba[..., 3] > 0
    assert covered.sum() > 300 and np.abs(result.rgba[..., :3] - expected[..., :3])[covered].max() < 1e-5
    assert bpy.ops.illumination_lab.set_shading(shading="FLAT") == {"FINISHED"}
    assert model_tree(scene, "Left") == "IL Flat Shading (S13)" and inputs(scene, "Left") == values


def test_gouraud_on_an_exact_sphere_is_refused_and_changes_nothing(bpy):
    scene = lab(bpy, "phong-n", active="Left")
    groups = sorted(g.name for g in bpy.data.node_groups)
    with pytest.raises(RuntimeError, match="Gouraud shading shades polygons: material 'left' is also on Left"):
        bpy.ops.illumination_lab.set_shading(shading="GOURAUD")
    assert model_tree(scene, "Left") == "IL Per-Pixel Shading (exact sphere)"
    assert sorted(g.name for g in bpy.data.node_groups) == groups


def test_set_shading_is_disabled_without_a_slide_material(bpy):
    assert not bpy.ops.illumination_lab.set_shading.poll()  # an empty file
    scene = lab(bpy, "phong-n", active="Light")
    assert not bpy.ops.illumination_lab.set_shading.poll()
    scene.view_layers[0].objects.active = scene.objects["Left"]
    assert bpy.ops.illumination_lab.set_shading.poll()


def test_set_shading_has_a_tooltip_per_model(bpy):
    assert [help_text for *_, help_text in SHADING_ITEMS] == [
        parameters.SHADING_HELP[s] for s in ("per-pixel", "gouraud", "flat")
    ]
    for key, _, help_text in SHADING_ITEMS:
        assert ILLUMINATION_LAB_OT_set_shading.description(None, SimpleNamespace(shading=key)) == help_text


def test_undo_restores_the_shading(undoable):
    bpy = undoable
    pressed(bpy.ops.illumination_lab.build_slide_scene, preset="shading", width=SIZE[0], height=SIZE[1])
    bpy.data.scenes[build.LAB_SCENE].view_layers[0].objects.active = bpy.data.objects["Centre"]
    pressed(bpy.ops.illumination_lab.set_shading, shading="FLAT")
    assert model_tree(bpy.data.scenes[build.LAB_SCENE], "Centre") == "IL Flat Shading (S13)"
    assert model_tree(undo(bpy), "Centre") == "IL Gouraud Shading (S14)"
    bpy.ops.ed.undo()  # and the build's step before it
    assert build.LAB_SCENE not in bpy.data.scenes and not bpy.data.objects


# -- Fog Range from Camera -----------------------------------------------------------------------------


def test_fog_range_is_the_nearest_and_farthest_depth_of_the_objects(bpy):
    """F2: unit spheres at depth y + 10 = 8, 14 and 22 from the camera at y = -10: Z in [7, 23]."""
    scene = lab(bpy, "fog")
    assert bpy.ops.illumination_lab.fog_from_view() == {"FINISHED"}
    s = scene.illumination_lab
    assert (s.z_a, s.z_b) == pytest.approx((7.0, 23.0), abs=1e-5)
    scene.camera.location.y -= 2.5  # Z is along the view axis: 2.5 further back
    bpy.ops.illumination_lab.fog_from_view()
    assert (s.z_a, s.z_b) == pytest.approx((9.5, 25.5), abs=1e-5)


def test_fog_range_reports_objects_behind_the_camera_and_changes_nothing(bpy):
    scene = lab(bpy, "fog")
    before = (scene.illumination_lab.z_a, scene.illumination_lab.z_b)
    scene.camera.rotation_euler.z += math.pi  # looking away from every sphere
    with pytest.raises(RuntimeError, match="every slide object is behind the camera 'IL Camera'"):
        bpy.ops.illumination_lab.fog_from_view()
    assert (scene.illumination_lab.z_a, scene.illumination_lab.z_b) == before


def test_fog_range_is_disabled_without_camera_or_slide_objects(bpy):
    assert not bpy.ops.illumination_lab.fog_from_view.poll()
    scene = lab(bpy, "fog")
    assert bpy.ops.illumination_lab.fog_from_view.poll()
    scene.camera = None
    assert not bpy.ops.illumination_lab.fog_from_view.poll()


def test_undo_restores_the_fog_range(undoable):
    bpy = undoable
    pressed(bpy.ops.illumination_lab.build_slide_scene, preset="fog", width=SIZE[0], height=SIZE[1])
    pressed(bpy.ops.illumination_lab.fog_from_view)
    s = bpy.data.scenes[build.LAB_SCENE].illumination_lab
    assert (s.z_a, s.z_b) == pytest.approx((7.0, 23.0), abs=1e-5)
    s = undo(bpy).illumination_lab
    assert (s.z_a, s.z_b) == pytest.approx((8.0, 24.0))  # the preset's


# -- Render View ---------------------------------------------------------------------------------------


def test_render_view_writes_exr_and_a_record_and_loads_the_image(bpy, out):
    scene = lab(bpy, "phong-n")
    assert bpy.ops.illumination_lab.render_view(renderer="reference") == {"FINISHED"}
    path = out / "renders" / "Illumination_Lab-reference.exr"
    record = json.loads(path.with_suffix(".json").read_text())
    desc = Scene.from_dict(record)  # the record is a valid --scene input
    assert record["renderer"] == "reference" and desc.camera.resolution == SIZE
    np.testing.assert_array_equal(exr.read(path), reference.render(describe(scene)))
    image = bpy.data.images[path.name]
    assert tuple(image.size) == SIZE and image.filepath == str(path)


def test_render_view_renders_the_node_path_in_place_and_puts_the_settings_back(bpy, out):
    scene = lab(bpy, "phong-n")
    before = [plain_values(s) for s in (scene.render, scene.cycles, scene.view_settings)]
    names = sorted(o.name for o in bpy.data.objects)
    bpy.ops.illumination_lab.render_view(renderer="nodes")
    assert [plain_values(s) for s in (scene.render, scene.cycles, scene.view_settings)] == before
    assert sorted(o.name for o in bpy.data.objects) == names  # nothing rebuilt
    rgba = exr.read(out / "renders" / "Illumination_Lab-nodes.exr")
    analytic = reference.render(describe(scene))
    inner = (rgba[..., 3] > 0) & (analytic[..., 3] > 0)
    assert inner.sum() > 300 and np.abs(rgba[..., :3] - analytic[..., :3])[inner].max() < 0.02  # silhouettes


def test_render_view_shows_the_result_in_an_open_image_editor(bpy, out):
    lab(bpy, "ambient")
    area = bpy.context.window.screen.areas[0]
    area.type = "IMAGE_EDITOR"
    bpy.ops.illumination_lab.render_view(renderer="reference")
    assert area.spaces.active.image == bpy.data.images["Illumination_Lab-reference.exr"]


def test_render_view_lists_every_registered_renderer(bpy, monkeypatch):
    items = render_view.renderer_items(None, None)
    assert [i[0] for i in items] == list(RENDERERS) and len(items) >= 2
    assert all(i[2] == RENDERERS[i[0]].summary for i in items)


def test_render_view_reports_a_value_out_of_range_and_writes_nothing(bpy, out):
    scene = lab(bpy, "phong-n")
    scene.objects["Left"].active_material.node_tree.nodes["Illumination Model"].inputs["Ambient k_a"].default_value = 5
    with pytest.raises(
        RuntimeError, match=r"reference: materials\['left'\].ka = 5.0 is out of range; allowed \[0, 1\]"
    ):
        bpy.ops.illumination_lab.render_view(renderer="reference")
    assert not list(out.iterdir()) and not bpy.data.images


def blocks(bpy) -> dict:
    """Every datablock by collection: what a render that changes nothing leaves as it was."""
    return {
        kind: sorted(b.name for b in getattr(bpy.data, kind)) for kind in ("scenes", "objects", "materials", "images")
    }


@pytest.mark.parametrize(
    ("preset", "renderer", "message"),
    [
        ("multi-light", "eevee", "the EEVEE shadow-map path is term-matched for exactly one light; this scene has 2"),
        ("multi-light", "projected-shadow", "S16a projects the shadows from exactly one light; this scene has 2"),
        (
            "phong-n",
            "projected-shadow",
            "S16a projects the shadows onto exactly one ground (an object of shape 'plane'); this scene has 0",
        ),
    ],
)
def test_render_view_reports_why_a_renderer_cannot_render_the_scene_and_changes_nothing(
    bpy, out, preset, renderer, message
):
    """The command line's line, as an error report, before any work: the lab scene the projected-shadow
    path would rebuild in place is untouched, and nothing is written."""
    lab(bpy, preset)
    before = blocks(bpy)
    with pytest.raises(RuntimeError, match=re.escape(f"{renderer}: cannot render this scene: {message}")):
        bpy.ops.illumination_lab.render_view(renderer=renderer)
    assert blocks(bpy) == before and not list(out.iterdir())


def test_render_view_refuses_an_output_folder_inside_the_add_on(bpy, monkeypatch):
    lab(bpy, "ambient")
    settings = type("Prefs", (), {"output_folder": str(preferences.ADDON_FOLDER / "renders"), "samples": 1})
    monkeypatch.setattr(preferences, "get", lambda context=None: settings)
    with pytest.raises(RuntimeError, match="inside the add-on's folder"):
        bpy.ops.illumination_lab.render_view(renderer="reference")
    assert not (preferences.ADDON_FOLDER / "renders").exists()


def test_render_view_is_disabled_without_camera_or_slide_objects(bpy):
    assert not bpy.ops.illumination_lab.render_view.poll()
    scene = lab(bpy, "ambient")
    assert bpy.ops.illumination_lab.render_view.poll()
    camera = scene.camera
    scene.camera = None
    assert not bpy.ops.illumination_lab.render_view.poll()
    scene.camera = camera
    for obj in [o for o in scene.objects if o.type == "MESH"]:
        bpy.data.objects.remove(obj)
    assert not bpy.ops.illumination_lab.render_view.poll()


def test_undo_after_render_view_removes_the_image(undoable, out):
    bpy = undoable
    pressed(bpy.ops.illumination_lab.build_slide_scene, preset="ambient", width=SIZE[0], height=SIZE[1])
    pressed(bpy.ops.illumination_lab.render_view, renderer="reference")
    assert len(bpy.data.images) == 1
    assert undo(bpy).camera is not None and len(bpy.data.images) == 0


# -- Build Comparison Sheet ----------------------------------------------------------------------------


# The renderers a sheet may leave out, and why (each a fragment of its one-line reason). Every other
# renderer must render: OSL's shadow rays in their own process (addon/osl_render.py) and EEVEE headless
# on EGL included, on every build this suite runs on.
# Mitsuba 3 is an optional extra (make mitsuba): where it is not installed, its renderer says so in its cell.
OPTIONAL = {name: "not installed" for name in ("mitsuba", "mitsuba-direct")} if registry.mitsuba_missing() else {}
SHEET_FAILURES = {
    "phong-n": {"projected-shadow": "exactly one ground", **OPTIONAL},  # S16a projects onto a plane; none here
    "shadows": {**OPTIONAL},  # a ground and one light: every renderer takes it
    "multi-light": {  # two lights, no ground
        "projected-shadow": "exactly one light",
        "eevee": "term-matched for exactly one light",  # the light's tree rides in the BSDF colours
        **OPTIONAL,
    },
}


@pytest.mark.parametrize("preset", list(SHEET_FAILURES))
def test_sheet_has_every_renderer_and_its_difference_from_the_node_path(bpy, out, preset):
    lab(bpy, preset)
    assert bpy.ops.illumination_lab.build_sheet() == {"FINISHED"}
    stem = out / "sheets" / "Illumination_Lab-sheet"
    record = json.loads(stem.with_suffix(".json").read_text())
    names = list(RENDERERS)
    assert record["renderers"] == names
    assert sorted(record["failed"]) == sorted(SHEET_FAILURES[preset])
    for name, why in SHEET_FAILURES[preset].items():
        assert why in record["failed"][name]
    compared = [f["b"] for f in record["comparisons"]]
    assert compared == [n for n in names[1:] if n not in record["failed"]]
    figures = {f["b"]: f for f in record["comparisons"]}
    if preset == "phong-n":  # no checker edges, nothing to shadow: the same local model but for tessellation
        assert figures["reference"]["max_abs_inner"] < 2e-3  # away from outlines
        assert figures["whitted"]["max_abs_inner"] < 2e-3  # depth 1, no mirrors
    for name in names:
        assert (out / "renders" / f"Illumination_Lab-{name}.exr").is_file() == (name not in record["failed"])
    assert {p.suffix for p in stem.parent.iterdir()} == {".png", ".exr", ".json", ".csv"}
    assert bpy.data.images[stem.name + ".png"].size[0] > 100 * len(names)


def test_sheet_names_why_a_renderer_cannot_render_the_scene_and_renders_the_others(bpy, out, monkeypatch):
    """Every renderer has its column: one that cannot render this scene is not run, and its cell (and the
    record, and the warning) says why in the command line's words."""
    for name in [n for n in RENDERERS if n not in ("reference", "whitted", "eevee", "projected-shadow")]:
        monkeypatch.delitem(RENDERERS, name)  # the two numpy renderers keep it quick
    lab(bpy, "multi-light")
    assert bpy.ops.illumination_lab.build_sheet() == {"FINISHED"}
    record = json.loads((out / "sheets" / "Illumination_Lab-sheet.json").read_text())
    assert record["failed"] == {
        "eevee": "cannot render this scene: the EEVEE shadow-map path is term-matched for exactly one light; "
        "this scene has 2",
        "projected-shadow": "cannot render this scene: S16a projects the shadows from exactly one light; "
        "this scene has 2",
    }
    assert sorted(p.name for p in (out / "renders").iterdir()) == [
        f"Illumination_Lab-{n}.{ext}" for n in ("reference", "whitted") for ext in ("exr", "json")
    ]
    assert [f["b"] for f in record["comparisons"]] == ["whitted"]


def test_sheet_is_disabled_without_camera_and_reports_an_invalid_scene(bpy, out):
    assert not bpy.ops.illumination_lab.build_sheet.poll()
    scene = lab(bpy, "ambient")
    scene.objects["Left"].active_material.node_tree.nodes["Illumination Model"].inputs["Shininess n"].default_value = -1
    with pytest.raises(RuntimeError, match=r"Sheet: materials\['left'\].n = -1.0 is out of range"):
        bpy.ops.illumination_lab.build_sheet()
    assert not list(out.iterdir())


def test_undo_after_the_sheet_removes_its_image(undoable, out):
    bpy = undoable
    pressed(bpy.ops.illumination_lab.build_slide_scene, preset="ambient", width=SIZE[0], height=SIZE[1])
    pressed(bpy.ops.illumination_lab.build_sheet)
    assert "Illumination_Lab-sheet.png" in bpy.data.images  # beside Cycles' Render Result
    undo(bpy)
    assert "Illumination_Lab-sheet.png" not in bpy.data.images
