"""Add Lobe at Point: the lobes of a surface point's material as mesh objects at that point (addon/lobe_mesh.py).

The point is where the active slide object's surface is nearest the 3D cursor, or what a pixel of the
camera's view shows (core/probe.py). The lobes are drawn for the light that gives the point most, over
the viewer's directions with that light held (or over the light's, the viewer held), one object per
model: the material's own two terms by default, or the models named, each at the material's matched width.
"""

import bpy

from ..addon.describe import described_objects
from ..addon.lobe_mesh import add_lobes
from ..core import probe
from ..core.scene import SceneError
from .polls import NeedsCameraAndSlides
from .view import description

SOURCES = [
    ("CURSOR", "3D Cursor", "The active object's surface point nearest the 3D cursor"),
    ("PIXEL", "Pixel", "What the camera's view shows at pixel X, Y (from the top left)"),
]
OVER = [
    ("VIEW", "Viewer Swept", "Hold the light, sweep the viewer: the light the surface reflects from it"),
    ("LIGHT", "Light Swept", "Hold the viewer, sweep the light: what the viewer sees as the light moves"),
]


def point_probe(context, source: str, x: int, y: int) -> tuple:
    """(the scene's description, the probe at the chosen point): ValueError names what is missing."""
    desc = description(context.scene)
    if source == "PIXEL":
        found = probe.probe(desc, x, y)
        if found.object is None:
            raise ValueError(f"pixel ({x}, {y}) shows no slide object")
        return desc, found
    obj = context.active_object
    if obj is None or obj not in described_objects(context.scene):
        raise ValueError("make a slide object active: the lobe goes on its surface, nearest the 3D cursor")
    return desc, probe.at_point(desc, obj.name, tuple(context.scene.cursor.location))


class ILLUMINATION_LAB_OT_add_lobe(NeedsCameraAndSlides, bpy.types.Operator):
    """Add the reflection lobes of a surface point as mesh objects there, one per model, in its tangent frame"""

    bl_idname = "illumination_lab.add_lobe"
    bl_label = "Add Lobe at Point"
    bl_options = {"REGISTER", "UNDO"}

    source: bpy.props.EnumProperty(name="Point", items=SOURCES, default="CURSOR")
    x: bpy.props.IntProperty(name="X", description="Pixel column, from the left", min=0)
    y: bpy.props.IntProperty(name="Y", description="Pixel row, from the top", min=0)
    models: bpy.props.StringProperty(
        name="Models",
        description="Reflection models to draw, comma-separated (empty: the material's own two terms)",
    )
    over: bpy.props.EnumProperty(name="Sweep", items=OVER, default="VIEW")
    size: bpy.props.FloatProperty(
        name="Size", description="Length of the largest lobe, in scene units", default=0.6, min=1e-3, soft_max=5.0
    )

    def execute(self, context):
        try:
            desc, found = point_probe(context, self.source, self.x, self.y)
            names = tuple(n.strip() for n in self.models.split(",") if n.strip())
            drawn, light = probe.lobes_of(desc, found, names)
            if light is None:
                raise ValueError("the scene has no light to draw a lobe for")
            objects = add_lobes(context.scene, drawn, found.P, found.N, light.L, found.V, self.over.lower(), self.size)
        except (SceneError, ValueError) as err:
            self.report({"ERROR"}, f"Add Lobe: {err}")
            return {"CANCELLED"}
        self.report({"INFO"}, f"Lobes on {found.object} for light {light.name}: {', '.join(o.name for o in objects)}")
        return {"FINISHED"}


CLASSES = (ILLUMINATION_LAB_OT_add_lobe,)


register, unregister = bpy.utils.register_classes_factory(CLASSES)
