"""The user interface: an "Illumination Lab" tab in the 3D Viewport's sidebar, the same panels in the
Material Properties, and a Render menu entry listing every operator (so F3 finds them).

Material coefficients are drawn straight from the material's "Illumination Model" group node (its
input sockets are the material's parameters), scene and light settings from their RNA properties:
the panels hold no values of their own.
"""

from __future__ import annotations

import bpy

from ..addon import preferences
from ..addon.build import LAB_SCENE
from ..addon.properties import ATTRIBUTE, from_enum
from ..core import parameters, presets, reflection
from ..core.reflection import TERMS
from ..nodes.light_groups import ATTENUATION, BLENDER_LIGHT_KINDS
from ..nodes.material import illumination_node, models_of
from ..operators.build_scene import ILLUMINATION_LAB_OT_build_slide_scene as BuildSlideScene
from ..operators.compare_models import ILLUMINATION_LAB_OT_compare_models as CompareModels
from ..operators.convert_material import ILLUMINATION_LAB_OT_convert_material as ConvertMaterial
from ..operators.fog import ILLUMINATION_LAB_OT_fog_from_view as FogFromView
from ..operators.inspect_pixel import TEXT as PROBE_TEXT
from ..operators.inspect_pixel import ILLUMINATION_LAB_OT_inspect_pixel as InspectPixel
from ..operators.lobe import ILLUMINATION_LAB_OT_add_lobe as AddLobe
from ..operators.match_model import ILLUMINATION_LAB_OT_match_model as MatchModel
from ..operators.match_model import width_models
from ..operators.polls import active_material
from ..operators.reflection_model import ILLUMINATION_LAB_OT_set_reflection_model as SetModel
from ..operators.render_view import ILLUMINATION_LAB_OT_render_view as RenderView
from ..operators.shading import SHADING_ITEMS, current_shading
from ..operators.shading import ILLUMINATION_LAB_OT_set_shading as SetShading
from ..operators.sheet import ILLUMINATION_LAB_OT_build_sheet as BuildSheet
from ..renderers.registry import RENDERERS

CATEGORY = "Illumination Lab"


class ILLUMINATION_LAB_MT_presets(bpy.types.Menu):
    """Build one of the slides' example scenes"""

    bl_idname = "ILLUMINATION_LAB_MT_presets"
    bl_label = "Build Slide Scene"

    def draw(self, context):
        for preset in presets.PRESETS.values():
            self.layout.operator(BuildSlideScene.bl_idname, text=f"{preset.slide} {preset.title}").preset = preset.name


def model_menu(term: str) -> type:
    """The menu of one term's reflection models: each entry switches the active material to it."""

    def draw(self, context):
        for name, model in reflection.of_term(term).items():
            op = self.layout.operator(SetModel.bl_idname, text=model.title)
            op.term, op.model = term, name

    name = f"ILLUMINATION_LAB_MT_{term}_models"
    return type(name, (bpy.types.Menu,), {"bl_idname": name, "bl_label": f"{term.capitalize()} Model", "draw": draw})


MODEL_MENUS = {term: model_menu(term) for term in TERMS}


class ILLUMINATION_LAB_MT_match(bpy.types.Menu):
    """Match the active material's specular lobe with another model (least squares on the lobes)"""

    bl_idname = "ILLUMINATION_LAB_MT_match"
    bl_label = "Match With Model"

    def draw(self, context):
        for name in width_models():
            self.layout.operator(MatchModel.bl_idname, text=reflection.MODELS[name].title).model = name
        self.layout.separator()
        self.layout.operator(ConvertMaterial.bl_idname, text="Principled BSDF, fitted in image space")


class ILLUMINATION_LAB_MT_main(bpy.types.Menu):
    """Every Illumination Lab operator, under Render in the top bar"""

    bl_idname = "ILLUMINATION_LAB_MT_main"
    bl_label = "Illumination Lab"

    def draw(self, context):
        layout = self.layout
        layout.menu(ILLUMINATION_LAB_MT_presets.bl_idname)
        layout.operator_menu_enum(SetShading.bl_idname, "shading")
        for menu in MODEL_MENUS.values():
            layout.menu(menu.bl_idname)
        layout.menu(ILLUMINATION_LAB_MT_match.bl_idname)
        layout.operator(AddLobe.bl_idname)
        layout.operator(FogFromView.bl_idname)
        layout.separator()
        draw_render_buttons(layout)
        layout.operator(InspectPixel.bl_idname)


def draw_render_menu(self, context):
    self.layout.separator()
    self.layout.menu(ILLUMINATION_LAB_MT_main.bl_idname)


def draw_render_buttons(layout) -> None:
    for name in RENDERERS:
        layout.operator(RenderView.bl_idname, text=f"Render: {name}", icon="RENDER_STILL").renderer = name
    layout.operator(BuildSheet.bl_idname, icon="IMAGE_DATA")
    layout.operator(CompareModels.bl_idname, icon="MATERIAL")


# -- the sections, each drawn the same in both editors ------------------------------------------------


def draw_build(layout, context) -> None:
    layout.menu(ILLUMINATION_LAB_MT_presets.bl_idname, icon="SCENE_DATA")
    if context.scene.name != LAB_SCENE:
        layout.label(text=f"Builds into the scene {LAB_SCENE!r}", icon="INFO")


def draw_material(layout, context) -> None:
    mat = active_material(context)
    node = illumination_node(mat)
    if node is None:
        layout.label(text="The active object has no slide material", icon="INFO")
        if ConvertMaterial.poll(context):  # a Principled BSDF: its slides' twin
            layout.operator(ConvertMaterial.bl_idname, icon="MATERIAL")
        return
    layout.label(text=mat.name, icon="MATERIAL")
    shading = current_shading(node)
    row = layout.row(align=True)
    for key, label, _ in SHADING_ITEMS:
        row.operator(SetShading.bl_idname, text=label, depress=from_enum(key) == shading).shading = key
    draw_sockets(layout.column(align=True), node, parameters.COEFFICIENTS.values())
    for term, name in zip(TERMS, models_of(node), strict=True):  # a model per term, only its parameters shown
        model = reflection.MODELS[name]
        column = layout.column(align=True)
        column.menu(MODEL_MENUS[term].bl_idname, text=f"{term.capitalize()}: {model.title}")
        draw_sockets(column, node, model.params)
    row = layout.row(align=True)
    row.menu(ILLUMINATION_LAB_MT_match.bl_idname, icon="SHADING_RENDERED")
    row.operator(AddLobe.bl_idname, icon="SPHERE")
    column = layout.column(align=True)
    column.label(text="Ray tracing only (S17-S18)")
    draw_sockets(column, node, parameters.RAY.values())


def draw_sockets(layout, node, params) -> None:
    """The group node's own input sockets (ranges and tooltips from the parameter tables, via the group)."""
    for p in params:
        layout.prop(node.inputs[p.label], "default_value", text=p.label)


def draw_model(layout, context) -> None:
    settings = getattr(context.scene, ATTRIBUTE)
    layout.prop(settings, "ambient")
    column = layout.column(heading="Terms", align=True)
    for term in parameters.TERMS:
        column.prop(settings, f"use_{term}")
    layout.prop(settings, "saturation", expand=True)


def draw_lights(layout, context) -> None:
    lights = sorted((o for o in context.scene.objects if o.type == "LIGHT"), key=lambda o: o.name)
    if not lights:
        layout.label(text="The scene has no lights", icon="INFO")
    for obj in lights:
        light = obj.data
        box = layout.box()
        box.label(text=obj.name, icon="LIGHT")
        box.prop(light, "type", expand=True)
        if light.type not in BLENDER_LIGHT_KINDS:
            box.label(text="The model has point, spot and sun lights only: this one adds nothing", icon="ERROR")
            continue
        box.prop(light, "color")
        box.prop(light, "energy", text="Intensity I_L")
        settings = getattr(light, ATTRIBUTE)
        if light.type != "SUN":  # a light at infinity has no distance, so no attenuation (S12)
            column = box.column(align=True)
            for key in ATTENUATION:
                column.prop(settings, key)
        if light.type == "SPOT":
            box.prop(light, "spot_size", text="Cone Size (2 gamma)")
            box.prop(settings, "spot_exponent")


def draw_fog_header(layout, context) -> None:
    layout.prop(getattr(context.scene, ATTRIBUTE), "use_fog", text="")


def draw_fog(layout, context) -> None:
    settings = getattr(context.scene, ATTRIBUTE)
    column = layout.column(align=True)
    column.active = settings.use_fog
    for key in ("z_a", "z_b", "s_a", "s_b", "fog_color"):
        column.prop(settings, key)
    layout.operator(FogFromView.bl_idname, icon="CAMERA_DATA")


def draw_render(layout, context) -> None:
    draw_render_buttons(layout.column(align=True))
    try:
        layout.label(text=str(preferences.output_folder(context)), icon="FILE_FOLDER")
    except ValueError as err:
        layout.label(text=str(err), icon="ERROR")


SECTIONS = (  # (key, label, draw, draw_header, closed by default)
    ("material", "Material", draw_material, None, False),
    ("model", "Model Terms", draw_model, None, False),
    ("lights", "Lights", draw_lights, None, False),
    ("fog", "Depth Fog", draw_fog, draw_fog_header, True),
    ("render", "Render and Compare", draw_render, None, False),
)


def _method(draw):
    """A Panel method (self, context) drawing `draw(layout, context)` into the panel's layout."""

    def method(self, context):
        draw(self.layout, context)

    return method


def panels(prefix: str, space: dict, poll=None) -> tuple[type, ...]:
    """The root panel (build a slide scene) and one sub-panel per section, for one editor."""
    common = {**space, **({"poll": classmethod(poll)} if poll else {})}
    root_id = f"{prefix}_PT_illumination_lab"
    root = type(
        root_id,
        (bpy.types.Panel,),
        {"bl_idname": root_id, "bl_label": "Illumination Lab", **common, "draw": _method(draw_build)},
    )
    subs = []
    for key, label, draw, draw_header, closed in SECTIONS:
        attributes = {
            "bl_idname": f"{root_id}_{key}",
            "bl_label": label,
            "bl_parent_id": root_id,
            "bl_options": {"DEFAULT_CLOSED"} if closed else set(),
            **common,
            "draw": _method(draw),
        }
        if draw_header is not None:
            attributes["draw_header"] = _method(draw_header)
        subs.append(type(attributes["bl_idname"], (bpy.types.Panel,), attributes))
    return (root, *subs)


def draw_image_menu(self, context):
    self.layout.separator()
    self.layout.operator(InspectPixel.bl_idname, icon="EYEDROPPER")


class IMAGE_PT_illumination_lab(bpy.types.Panel):
    """The pixel inspector in the Image Editor's sidebar: its button, and the last pixel it inspected"""

    bl_idname = "IMAGE_PT_illumination_lab"
    bl_label = "Illumination Lab: Pixel"
    bl_space_type = "IMAGE_EDITOR"
    bl_region_type = "UI"
    bl_category = CATEGORY

    def draw(self, context):
        self.layout.operator(InspectPixel.bl_idname, icon="EYEDROPPER")
        text = bpy.data.texts.get(PROBE_TEXT)
        for line in (text.as_string().splitlines() if text else [])[:16]:
            self.layout.label(text=line.strip())


def has_slide_material(cls, context) -> bool:
    return illumination_node(active_material(context)) is not None


VIEW3D_PANELS = panels("VIEW3D", {"bl_space_type": "VIEW_3D", "bl_region_type": "UI", "bl_category": CATEGORY})
MATERIAL_PANELS = panels(
    "MATERIAL",
    {"bl_space_type": "PROPERTIES", "bl_region_type": "WINDOW", "bl_context": "material"},
    poll=has_slide_material,
)
CLASSES = (
    ILLUMINATION_LAB_MT_presets,
    *MODEL_MENUS.values(),
    ILLUMINATION_LAB_MT_match,
    ILLUMINATION_LAB_MT_main,
    IMAGE_PT_illumination_lab,
    *VIEW3D_PANELS,
    *MATERIAL_PANELS,
)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.TOPBAR_MT_render.append(draw_render_menu)
    bpy.types.IMAGE_MT_image.append(draw_image_menu)


def unregister():
    bpy.types.IMAGE_MT_image.remove(draw_image_menu)
    bpy.types.TOPBAR_MT_render.remove(draw_render_menu)
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
