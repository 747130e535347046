"""Switch a slide material between flat (S13), Gouraud (S14) and Phong (S15) shading.

The shading is which group the material's "Illumination Model" node uses; the shading groups of one
pair of reflection models have the same inputs, so swapping the node's tree keeps the values as they are.
"""

import bpy

from ..addon.properties import ATTRIBUTE, from_enum, to_enum
from ..core import parameters
from ..nodes import shading_groups, sphere, trees
from ..nodes.material import illumination_node, models_of
from .polls import NeedsSlideMaterial, active_material

SHADING_LABELS = {"per-pixel": "Phong", "gouraud": "Gouraud", "flat": "Flat"}  # the slides' names (S13-S15)
SHADING_ITEMS = [(to_enum(s), SHADING_LABELS[s], parameters.SHADING_HELP[s]) for s in parameters.SHADINGS]


def current_shading(node: bpy.types.Node) -> str | None:
    """The shading (per-pixel, gouraud, flat) of a material's group node; None if its group is not a shading group."""
    shading = node.node_tree.get("il_shading") if node.node_tree is not None else None
    return shading_groups.shading_of(shading) if shading is not None else None


def users(scene: bpy.types.Scene, mat: bpy.types.Material) -> list[bpy.types.Object]:
    return [o for o in scene.objects if any(slot.material == mat for slot in o.material_slots)]


def shading_error(shading: str, mat: bpy.types.Material, objects: list[bpy.types.Object]) -> str | None:
    """Why `mat` cannot take `shading` on `objects`, or None when it can."""
    if not objects:
        return f"material {mat.name!r} is on no object of this scene"
    meshes = [o for o in objects if getattr(o, ATTRIBUTE).shape == "MESH"]
    if shading != "per-pixel" and len(meshes) < len(objects):
        others = ", ".join(o.name for o in objects if o not in meshes)
        return (
            f"{shading.capitalize()} shading shades polygons: material {mat.name!r} is also on {others}, "
            "which is not a polygon mesh (the F4 preset 'shading' builds some)"
        )
    if meshes and len(meshes) < len(objects):
        return f"material {mat.name!r} is on both polygon meshes and other shapes; give each its own material"
    missing = [o.name for o in meshes if o.modifiers.get(shading_groups.MESH_SHADING) is None]
    if missing:
        return f"{', '.join(missing)}: no {shading_groups.MESH_SHADING!r} modifier to evaluate polygon shading"
    return None


class ILLUMINATION_LAB_OT_set_shading(NeedsSlideMaterial, bpy.types.Operator):
    """Shade the slide material flat (S13), Gouraud (S14) or Phong (S15); flat and Gouraud need polygon meshes"""

    bl_idname = "illumination_lab.set_shading"
    bl_label = "Set Shading"
    bl_options = {"REGISTER", "UNDO"}

    shading: bpy.props.EnumProperty(name="Shading", description="The shading (S13-S15)", items=SHADING_ITEMS)

    @classmethod
    def description(cls, context, properties):
        return parameters.SHADING_HELP[from_enum(properties.shading)]

    def execute(self, context):
        mat = active_material(context)
        shading = from_enum(self.shading)
        objects = users(context.scene, mat)
        error = shading_error(shading, mat, objects)
        if error is not None:
            self.report({"ERROR"}, error)
            return {"CANCELLED"}
        shape = "mesh" if getattr(objects[0], ATTRIBUTE).shape == "MESH" else "sphere"
        key = shading_groups.shading_group_key(shading, shape, exact=bool(objects[0].data.get(sphere.PROXY)))
        node = illumination_node(mat)
        models = models_of(node)
        name = trees.named(shading_groups.SHADING_GROUPS[key], trees.SHADER, scene=context.scene, models=models)
        trees.use_group(node, trees.current(name) or shading_groups.shading_group(context.scene, key, models))
        trees.purge_unused()  # the shading group no material uses any more
        self.report({"INFO"}, f"{mat.name}: {parameters.SHADING_HELP[shading]}")
        return {"FINISHED"}


CLASSES = (ILLUMINATION_LAB_OT_set_shading,)


register, unregister = bpy.utils.register_classes_factory(CLASSES)
