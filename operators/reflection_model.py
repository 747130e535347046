"""Switch a slide material's diffuse or specular reflection model (core/reflection).

The material's "Illumination Model" node takes the shading group of the new pair of models (the same
shading); the parameters both models share keep their values, the new model's others take their
defaults. A polygon mesh's Mesh Shading modifier moves to the new pair's group, its drivers rebound.
"""

import bpy

from ..addon.properties import ATTRIBUTE
from ..core import reflection
from ..core.reflection import TERMS
from ..nodes import shading_groups, trees
from ..nodes.material import bind_mesh_shading, illumination_node, read_material, write_material
from .polls import NeedsSlideMaterial, active_material
from .shading import users


def model_error(term: str, model: str) -> str | None:
    if term not in TERMS:
        return f"{term!r} is not a term with a reflection model; one of {list(TERMS)}"
    if model not in reflection.of_term(term):
        return f"{model!r} is not a {term} model; known: {', '.join(reflection.of_term(term))}"
    return None


def rebind_mesh_shading(obj: bpy.types.Object, mat: bpy.types.Material, tree: bpy.types.NodeTree, camera) -> None:
    """Give a polygon mesh the Mesh Shading group of its material's new models, with fresh drivers."""
    if obj.animation_data is not None:
        for fcurve in [f for f in obj.animation_data.drivers if f.data_path.startswith("modifiers[")]:
            obj.animation_data.drivers.remove(fcurve)
    obj.modifiers.remove(obj.modifiers[shading_groups.MESH_SHADING])
    bind_mesh_shading(obj, tree, mat, camera)


class ILLUMINATION_LAB_OT_set_reflection_model(NeedsSlideMaterial, bpy.types.Operator):
    """Use another reflection model for the slide material's diffuse or specular term"""

    bl_idname = "illumination_lab.set_reflection_model"
    bl_label = "Set Reflection Model"
    bl_options = {"REGISTER", "UNDO"}

    term: bpy.props.StringProperty(name="Term", description="diffuse or specular", default="specular")
    model: bpy.props.StringProperty(name="Model", description="The reflection model's name (core/reflection)")

    @classmethod
    def description(cls, context, properties):
        model = reflection.MODELS.get(properties.model)
        return f"{model.title} ({model.source})" if model else cls.__doc__

    def execute(self, context):
        error = model_error(self.term, self.model)
        if error is not None:
            self.report({"ERROR"}, error)
            return {"CANCELLED"}
        mat = active_material(context)
        node = illumination_node(mat)
        new = read_material(mat).with_models(**{self.term: self.model})
        models = tuple(getattr(new, t) for t in TERMS)
        key = node.node_tree["il_shading"]
        name = trees.named(shading_groups.SHADING_GROUPS[key], trees.SHADER, scene=context.scene, models=models)
        trees.use_group(node, trees.current(name) or shading_groups.shading_group(context.scene, key, models))
        write_material(mat, new)
        meshes = [o for o in users(context.scene, mat) if getattr(o, ATTRIBUTE).shape == "MESH"]
        if meshes:
            tree = shading_groups.mesh_shading_group(context.scene, models)
            for obj in meshes:
                rebind_mesh_shading(obj, mat, tree, context.scene.camera)
        trees.purge_unused()  # the groups of the old pair no material uses any more
        self.report({"INFO"}, f"{mat.name}: {self.term} {reflection.MODELS[self.model].title}")
        return {"FINISHED"}


CLASSES = (ILLUMINATION_LAB_OT_set_reflection_model,)


register, unregister = bpy.utils.register_classes_factory(CLASSES)
