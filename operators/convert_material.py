"""Convert Material: the active material's twin in the other model, fitted in image space (core/convert.py),
added as a new material beside it: a slides' material's Principled BSDF, a Principled BSDF's slides' Phong.
The report gives the closed form's and the fit's residuals; the material itself is left as it was."""

from __future__ import annotations

import bpy

from ..addon import convert_blend
from ..core.scene import SceneError
from .polls import active_material


class ILLUMINATION_LAB_OT_convert_material(bpy.types.Operator):
    """Add the active material's twin, fitted in image space: a slide material's Principled BSDF, or a
    Principled BSDF's slides' Phong"""

    bl_idname = "illumination_lab.convert_material"
    bl_label = "Convert Material"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        mat = active_material(context)
        if mat is None or convert_blend.convertible(mat) is None:
            cls.poll_message_set("The active material has no Illumination Model node and no Principled BSDF")
            return False
        return True

    def execute(self, context):
        mat = active_material(context)
        try:
            c = convert_blend.convert_material(mat)
        except (SceneError, ValueError) as err:
            self.report({"ERROR"}, f"Convert: {err}")
            return {"CANCELLED"}
        twin = convert_blend.write_twin(mat, c.fitted)
        self.report(
            {"INFO"},
            f"{mat.name} -> {twin.name}: RMSE {c.fitted.rmse:.4f}, max {c.fitted.max_abs:.4f}, FLIP {c.fitted.flip:.4f}"
            f" (closed form {c.closed.rmse:.4f}, {c.closed.max_abs:.4f}, {c.closed.flip:.4f})",
        )
        return {"FINISHED"}


CLASSES = (ILLUMINATION_LAB_OT_convert_material,)


register, unregister = bpy.utils.register_classes_factory(CLASSES)
