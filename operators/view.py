"""The current view, for every operator that renders it: the scene as a validated description, its render
with any registered renderer, the render written as float EXR with its record, and shown.

The node path renders the scene itself: its slide materials are the file's live node groups, bound to
this scene's lights and settings, so rebuilding it elsewhere from its description would rebind them.
Its render settings are the emission path's for the render only, and put back afterwards. Every other
renderer gets the scene's description, read back and validated, exactly as the command line gives it.
"""

from __future__ import annotations

from pathlib import Path

import bpy

from ..addon import describe, preferences
from ..core import exr
from ..core.scene import Scene
from ..renderers.live import render_settings_kept
from ..renderers.passes import configure_emission_path, render_passes
from ..renderers.registry import RENDERERS
from ..renderers.result import Result

LIVE = "nodes"  # the renderer whose result is the scene's own shading: rendered in place
RENDER_FOLDER = "renders"


def render_live(scene: bpy.types.Scene, desc: Scene, spp: int = 1) -> Result:
    """The node path on `scene` as it is: Cycles' emission path (addon.render), settings restored after."""
    with render_settings_kept(scene):
        configure_emission_path(scene, spp)
        passes, seconds = render_passes(scene)
    settings = {"engine": "CYCLES", "path": "emission, in place", "samples": spp, "blender": bpy.app.version_string}
    return Result(passes.pop("rgba"), desc, {"build": 0.0, "render": seconds}, settings, passes)


def description(scene: bpy.types.Scene) -> Scene:
    """The scene as a validated description; SceneError names a value out of range, ValueError a missing camera."""
    return Scene.from_dict(describe.describe(scene).to_dict())


def render_view(context, name: str) -> Result:
    """Render the context's scene with the renderer `name`, at the preferences' samples where it takes them;
    a renderer that cannot render the scene raises ValueError saying why, before any work."""
    scene = context.scene
    desc = description(scene)
    renderer = RENDERERS[name]
    reason = renderer.cannot_render(desc)
    if reason:
        raise ValueError(f"cannot render this scene: {reason}")
    options = {"spp": preferences.samples(context)} if "spp" in renderer.options else {}
    return render_live(scene, desc, **options) if name == LIVE else renderer.run(desc, **options)


def write_render(folder: Path, stem: str, name: str, result: Result) -> Path:
    """The render as float EXR with its JSON record beside it (a valid `samples/render.py --scene` input)."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{stem}-{name}.exr"
    exr.write_render(path, result.rgba, result.scene.to_dict(), name, result.seconds, result.settings)
    return path


def load_image(path: Path) -> bpy.types.Image:
    """The file as an image datablock, re-read if it was loaded before (the render replaced it)."""
    image = bpy.data.images.load(str(path), check_existing=True)
    image.reload()
    return image


def show_image(context, image: bpy.types.Image) -> bpy.types.Area | None:
    """Show `image` in an Image Editor of the window, opening the render view if none is open."""
    window = context.window
    if window is None or window.screen is None:
        return None
    area = next((a for a in window.screen.areas if a.type == "IMAGE_EDITOR"), None)
    if area is None and not bpy.app.background:  # Blender's render view: the user's display preference
        with context.temp_override(window=window):
            bpy.ops.render.view_show("INVOKE_DEFAULT")
        screens = [w.screen for w in context.window_manager.windows]
        area = next((a for s in screens for a in s.areas if a.type == "IMAGE_EDITOR"), None)
    if area is not None:
        area.spaces.active.image = image
    return area
