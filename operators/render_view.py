"""Render the current camera view with any registered renderer, to float EXR under the output folder, and
show it (operators/view.py does the work)."""

from __future__ import annotations

import time

import bpy

from ..addon import preferences
from ..core.scene import SceneError
from ..renderers.registry import RENDERERS
from .polls import NeedsCameraAndSlides
from .view import RENDER_FOLDER, load_image, render_view, show_image, write_render

_items: list[tuple[str, str, str]] = []  # Blender keeps no reference to dynamic enum items: this does


def renderer_items(self, context):
    """Whatever is registered when the menu opens: renderers added later appear without re-registering."""
    _items[:] = [(name, name, r.summary) for name, r in RENDERERS.items()]
    return _items


class ILLUMINATION_LAB_OT_render_view(NeedsCameraAndSlides, bpy.types.Operator):
    """Render the camera view with one renderer to float EXR in the output folder, and show it"""

    bl_idname = "illumination_lab.render_view"
    bl_label = "Render View"
    bl_options = {"REGISTER", "UNDO"}

    renderer: bpy.props.EnumProperty(name="Renderer", description="The render path", items=renderer_items)

    @classmethod
    def description(cls, context, properties):
        renderer = RENDERERS.get(properties.renderer)
        return f"Render the camera view: {renderer.summary}" if renderer else cls.__doc__

    def execute(self, context):
        wm = context.window_manager
        wm.progress_begin(0, 3)
        start = time.perf_counter()
        try:
            folder = preferences.output_folder(context) / RENDER_FOLDER
            result = render_view(context, self.renderer)
            wm.progress_update(1)
            path = write_render(folder, bpy.path.clean_name(context.scene.name), self.renderer, result)
            wm.progress_update(2)
            image = load_image(path)
            show_image(context, image)
        except (SceneError, ValueError, OSError, RuntimeError) as err:
            self.report({"ERROR"}, f"{self.renderer}: {err}")
            return {"CANCELLED"}
        finally:
            wm.progress_end()
        self.report({"INFO"}, f"{self.renderer}: {time.perf_counter() - start:.2f} s -> {path}")
        return {"FINISHED"}


CLASSES = (ILLUMINATION_LAB_OT_render_view,)


register, unregister = bpy.utils.register_classes_factory(CLASSES)
