"""Add-on preferences: the output folder (under Blender's user folder, never the add-on's), the default
resolution of built scenes and the samples of the renderers that take a sample count."""

import dataclasses
import os
from pathlib import Path

import pytest

from illumination_lab.addon import build, preferences
from illumination_lab.operators import view
from illumination_lab.renderers.registry import RENDERERS
from support.layout import context, draw


@pytest.fixture
def prefs(bpy):
    """The add-on enabled in the preferences (as Blender does on enabling it), so it has preferences."""
    addons = bpy.context.preferences.addons
    entry = addons.new()
    entry.module = preferences.PACKAGE
    yield entry.preferences
    addons.remove(entry)


def test_the_preferences_belong_to_the_top_level_package(bpy):
    assert preferences.PACKAGE == "illumination_lab"
    assert preferences.IlluminationLabPreferences.bl_idname == "illumination_lab"
    assert preferences.IlluminationLabPreferences.is_registered


def test_without_preferences_the_defaults_apply(bpy):
    assert preferences.get() is None  # registered, not enabled as an add-on: the test suite, the samples
    assert preferences.resolution() == (512, 256) and preferences.samples() == 64


def test_default_output_folder_is_in_blenders_user_folder_not_the_add_on(bpy):
    folder = preferences.output_folder()
    user = Path(os.environ["BLENDER_USER_RESOURCES"]).resolve()
    assert folder.is_dir() and folder.name == "illumination_lab" and user in folder.resolve().parents
    assert preferences.ADDON_FOLDER not in folder.resolve().parents and folder != preferences.ADDON_FOLDER


def test_chosen_output_folder_is_used(bpy, prefs, tmp_path):
    prefs.output_folder = str(tmp_path / "mine")
    assert preferences.output_folder() == (tmp_path / "mine").resolve()
    prefs.output_folder = "~/il-renders"
    assert preferences.output_folder() == Path.home().resolve() / "il-renders"


def test_an_output_folder_inside_the_add_on_is_refused(bpy, prefs):
    for inside in (preferences.ADDON_FOLDER, preferences.ADDON_FOLDER / "out"):
        prefs.output_folder = str(inside)
        with pytest.raises(ValueError, match="inside the add-on's folder"):
            preferences.output_folder()


def test_resolution_and_samples_have_ranges(bpy, prefs):
    rna = preferences.IlluminationLabPreferences.bl_rna.properties
    assert (rna["resolution"].hard_min, rna["resolution"].hard_max) == (1, 8192)
    assert (rna["samples"].hard_min, rna["samples"].hard_max) == (1, 4096)
    prefs.samples = 10**6
    assert prefs.samples == 4096  # clamped, as every RNA property with a range


def test_built_scenes_take_the_preferences_resolution(bpy, prefs):
    prefs.resolution = (320, 180)
    bpy.ops.illumination_lab.build_slide_scene(preset="ambient")
    r = bpy.data.scenes[build.LAB_SCENE].render
    assert (r.resolution_x, r.resolution_y, r.resolution_percentage) == (320, 180, 100)


def test_renderers_that_take_samples_get_the_preferences_samples(bpy, prefs, monkeypatch):
    prefs.samples = 3
    bpy.ops.illumination_lab.build_slide_scene(
        preset="shadows", width=16, height=8
    )  # one light, a ground: any renderer
    seen = {}

    def recording(name):
        def run(*args, **options):
            seen[name] = options

        return run

    for name, renderer in RENDERERS.items():
        monkeypatch.setitem(
            RENDERERS, name, dataclasses.replace(renderer, run=recording(name), cannot_render=lambda desc: None)
        )
    monkeypatch.setattr(view, "render_live", recording("nodes"))
    for name in RENDERERS:
        view.render_view(context(bpy.data.scenes[build.LAB_SCENE]), name)
    assert seen == {n: ({"spp": 3} if "spp" in r.options else {}) for n, r in RENDERERS.items()}
    assert seen["nodes"] == {"spp": 3} and seen["reference"] == {}


def test_preferences_draw_their_three_settings_and_the_folder_in_use(bpy, prefs):
    layout = draw(type(prefs), context(bpy.context.scene), data=prefs)
    assert [name for _, name in layout.props()] == ["output_folder", "resolution", "samples"]
    assert layout.labels() == [f"Renders and sheets go to {preferences.output_folder()}"]
    prefs.output_folder = str(preferences.ADDON_FOLDER)
    assert "inside the add-on's folder" in draw(type(prefs), context(bpy.context.scene), data=prefs).labels()[0]
