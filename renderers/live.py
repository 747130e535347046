"""The live frame: the next image of a built slide scene after an edit in the panel, for showing only.

What a user waits for after changing a coefficient, a model parameter, a light or the fog is the next
frame of the live groups (nodes/light_groups.py, shading_groups.py), already built and bound to the scene
by drivers. So nothing is rebuilt: the scene keeps Cycles' emission path (passes.configure_emission_path)
with persistent data, so that Cycles keeps its session, BVH and compiled shaders between frames and syncs only
what the edit changed; the frame renders the Combined pass alone, writes no file during the render and is read back from
the Render Result as one uncompressed single-layer EXR (the PyPI bpy gives no other way to its pixels
headless: the Render Result's `pixels` are empty and the compositor's Viewer node does not run in the
background). docs/speed.md, "A live edit", has what each step costs.
"""

from __future__ import annotations

import contextlib
import shutil
import tempfile
import time
from pathlib import Path

import bpy
import numpy as np

from ..addon.properties import tag_model
from ..core import exr, illumination
from .passes import configure_emission_path

RESULT = "Render Result"
SIMPLE_TYPES = {"BOOLEAN", "INT", "FLOAT", "STRING", "ENUM"}


def _copy(prop, value):
    if isinstance(value, set):  # an enum flag
        return set(value)
    return tuple(value) if getattr(prop, "is_array", False) else value


def plain_values(struct) -> dict:
    """The struct's settable plain values (flags, numbers, strings, enums), copied."""
    return {
        p.identifier: _copy(p, getattr(struct, p.identifier))
        for p in struct.bl_rna.properties
        if not p.is_readonly and p.type in SIMPLE_TYPES
    }


@contextlib.contextmanager
def render_settings_kept(scene: bpy.types.Scene):
    """Put back every render, Cycles, colour, output and pass setting and object pass index afterwards."""
    structs = [scene.render, scene.render.image_settings, scene.cycles, scene.view_settings, *scene.view_layers]
    saved = [plain_values(s) for s in structs]
    indices = {o: o.pass_index for o in scene.objects}
    try:
        yield
    finally:
        for struct, values in zip(structs, saved, strict=True):
            now = plain_values(struct)
            for key, value in values.items():  # only what changed: the rest may be read-only in context
                if now[key] != value:
                    setattr(struct, key, value)
        for obj, index in indices.items():
            obj.pass_index = index


def single_layer_exr(scene: bpy.types.Scene) -> None:
    """The Render Result saves as one 32-bit float RGBA layer, uncompressed: the least work to read it."""
    settings = scene.render.image_settings
    if hasattr(settings, "media_type"):  # Blender 5.0 splits the format choice in two
        settings.media_type = "IMAGE"
    settings.file_format, settings.color_mode = "OPEN_EXR", "RGBA"
    settings.color_depth, settings.exr_codec = "32", "NONE"


class LiveFrames:
    """Frames of `scene` as it stands, one per call, each after whatever was edited since the last.

    Entering sets the emission path with persistent data and the Combined pass only; leaving puts every
    setting back (render_settings_kept), which frees Cycles' kept session, and removes the folder the
    frames pass through.
    """

    def __init__(self, scene: bpy.types.Scene, spp: int = 1):
        self.scene, self.spp = scene, spp
        self.folder: Path | None = None
        self.kept = contextlib.ExitStack()
        self.phases: dict[str, float] = {}  # the last frame's: render, save, read (seconds)

    def __enter__(self) -> LiveFrames:
        scene = self.scene
        self.kept.enter_context(render_settings_kept(scene))
        try:
            configure_emission_path(scene, self.spp)
            layer = scene.view_layers[0]
            layer.use_pass_position = layer.use_pass_normal = layer.use_pass_object_index = layer.use_pass_z = False
            single_layer_exr(scene)
            scene.render.use_persistent_data = True
            self.folder = Path(tempfile.mkdtemp(prefix="il-live-"))
        except BaseException:  # __exit__ does not run after a failed __enter__: the settings go back here
            self.kept.close()
            raise
        return self

    def __exit__(self, *exc) -> None:
        self.kept.close()
        shutil.rmtree(self.folder, ignore_errors=True)
        self.folder = None

    def frame(self) -> np.ndarray:
        """The scene's next frame as (H, W, 4) float32, rows top-down, normalised as its saturation says."""
        scene, path = self.scene, self.folder / "frame.exr"
        start = time.perf_counter()
        tag_model(scene)  # what render_passes does: the drivers re-read settings Python set without an update
        bpy.ops.render.render(write_still=False, scene=scene.name)
        rendered = time.perf_counter()
        bpy.data.images[RESULT].save_render(str(path), scene=scene)
        saved = time.perf_counter()
        rgba = exr.read(path)
        if scene.illumination_lab.saturation == "NORMALIZE":
            rgba = illumination.normalize_image(rgba)
        read = time.perf_counter()
        self.phases = {"render": rendered - start, "save": saved - rendered, "read": read - saved}
        return rgba
