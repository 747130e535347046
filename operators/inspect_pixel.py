"""Inspect Pixel: the pixel inspector (core/probe.py) on the camera view, from the Image Editor.

Invoked over an image in the Image Editor it takes the pixel under the mouse; from a button or F3 it asks
for X and Y (from the top left, as every image of the add-on counts them). It prints N, L, V, R, H and each
term from each light at that pixel, as the numpy reference computes it, beside the value of every render
of this scene in the output folder (the Render View operator's, renders/<scene>-<renderer>.exr), keeps
the lines in the text block TEXT and writes the lobe plot of the pixel's geometry to probes/.
"""

from __future__ import annotations

import math

import bpy

from ..addon import preferences
from ..core import exr, lobes, probe
from ..core.scene import SceneError
from ..renderers.registry import RENDERERS
from .polls import NeedsCameraAndSlides
from .view import RENDER_FOLDER, description, load_image

TEXT = "IL Pixel Probe"
PROBE_FOLDER = "probes"


def pixel_at(u: float, v: float, width: int, height: int) -> tuple[int, int] | None:
    """The pixel (x from the left, y from the top) at image coordinates (u, v) in [0, 1], v upwards as the
    Image Editor's view has them; None outside the image."""
    if not (0.0 <= u < 1.0 and 0.0 <= v < 1.0):
        return None
    return math.floor(u * width), height - 1 - math.floor(v * height)


def renders_of(folder, stem: str, size: tuple[int, int]) -> dict:
    """Each renderer's last render of this scene in the output folder, at the scene's size."""
    found = {}
    for name in RENDERERS:
        path = folder / RENDER_FOLDER / f"{stem}-{name}.exr"
        if path.is_file():
            rgba = exr.read(path)
            if rgba.shape[1::-1] == tuple(size):
                found[name] = rgba
    return found


class ILLUMINATION_LAB_OT_inspect_pixel(NeedsCameraAndSlides, bpy.types.Operator):
    """Inspect one pixel of the camera view: N, L, V, R, H and each term from each light, beside every render"""

    bl_idname = "illumination_lab.inspect_pixel"
    bl_label = "Inspect Pixel"
    bl_options = {"REGISTER", "UNDO"}

    x: bpy.props.IntProperty(name="X", description="Pixel column, from the left", min=0)
    y: bpy.props.IntProperty(name="Y", description="Pixel row, from the top", min=0)

    def invoke(self, context, event):
        area, region = context.area, context.region
        if area is not None and area.type == "IMAGE_EDITOR" and region is not None and region.type == "WINDOW":
            u, v = region.view2d.region_to_view(event.mouse_region_x, event.mouse_region_y)
            hit = pixel_at(u, v, *description(context.scene).camera.resolution)
            if hit is not None:
                self.x, self.y = hit
                return self.execute(context)
        return context.window_manager.invoke_props_dialog(self)

    def execute(self, context):
        scene = context.scene
        try:
            folder = preferences.output_folder(context)
            desc = description(scene)
            found = probe.probe(desc, self.x, self.y)
            stem = bpy.path.clean_name(scene.name)
            text = probe.lines(found, renders_of(folder, stem, desc.camera.resolution))
            block = bpy.data.texts.get(TEXT) or bpy.data.texts.new(TEXT)
            block.clear()
            block.write("\n".join(text) + "\n")
            print("\n".join(text))
            missing = lobes.can_plot()
            fig = None if missing else probe.figure(desc, found)
            if fig is not None:
                (folder / PROBE_FOLDER).mkdir(parents=True, exist_ok=True)
                path = folder / PROBE_FOLDER / f"{stem}-probe-{self.x}-{self.y}.png"
                lobes.save(fig, path)
                load_image(path)
        except (SceneError, ValueError, OSError) as err:
            self.report({"ERROR"}, f"Inspect Pixel: {err}")
            return {"CANCELLED"}
        value = ", ".join(f"{c:.4f}" for c in found.value)
        what = found.object or "the background"
        if missing:
            self.report({"WARNING"}, f"Inspect Pixel: no lobe plot: {missing}")
        self.report({"INFO"}, f"Pixel ({self.x}, {self.y}): {what}, ({value}); the terms are in the text {TEXT!r}")
        return {"FINISHED"}


CLASSES = (ILLUMINATION_LAB_OT_inspect_pixel,)


register, unregister = bpy.utils.register_classes_factory(CLASSES)
