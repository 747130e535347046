"""IL Planar Shadows (S16a): a geometry nodes group that projects the casters' polygons from one light
onto the ground's plane, for the projected-shadow path; the polygons' material is the ground's, shaded
without the light (the shading group's "shadow" key, nodes/shading_groups.py)."""

from __future__ import annotations

import bpy

from . import formulas
from .graph import Graph, add_socket, group_io
from .light_groups import BLENDER_LIGHT_KINDS
from .trees import GEOMETRY, build_group

PLANAR_SHADOWS = "IL Planar Shadows"


def planar_shadow_group(
    casters: list[bpy.types.Object], light: bpy.types.Object, ground: bpy.types.Object, material: bpy.types.Material
):
    """Every caster's polygons projected from `light` onto the ground's plane, lifted just above it; it
    follows the casters, the light and the ground as they move."""

    def build(tree):
        add_socket(tree, "Geometry", "geometry", description="Ignored: the shadows replace it")
        add_socket(
            tree,
            "Lift",
            "float",
            description="Height of the shadow polygons above the ground",
            default=1e-3,
            lo=0.0,
            hi=1.0,
            subtype="DISTANCE",
        )
        add_socket(tree, "Geometry", "geometry", output=True, description="The shadow polygons")
        g = Graph(tree)
        gin, gout = group_io(tree)
        join = g.node("GeometryNodeJoinGeometry", "casters")
        for obj in casters:
            info = g.node("GeometryNodeObjectInfo", obj.name, transform_space="RELATIVE")
            g.feed(info.inputs["Object"], obj)
            tree.links.new(info.outputs["Geometry"], join.inputs[0])
        ground_info = g.node("GeometryNodeObjectInfo", "ground", transform_space="ORIGINAL")
        g.feed(ground_info.inputs["Object"], ground)
        ground_z = g.node("ShaderNodeSeparateXYZ", "ground z")
        g.feed(ground_z.inputs[0], ground_info.outputs["Location"])
        height = g.math("ADD", ground_z.outputs["Z"], gin.outputs["Lift"], label="h")
        lamp = g.node("GeometryNodeObjectInfo", "light", transform_space="ORIGINAL")
        g.feed(lamp.inputs["Object"], light)
        kind = BLENDER_LIGHT_KINDS[light.data.type]
        direction = None
        if kind == "directional":
            direction = formulas.light_axis(g, lamp.outputs["Rotation"])
        projected = formulas.project_onto_plane(
            g, g.node("GeometryNodeInputPosition", "P").outputs[0], height, lamp.outputs["Location"], direction
        )
        move = g.node("GeometryNodeSetPosition", "project (S16a)")
        g.feed(move.inputs["Geometry"], join.outputs[0])
        g.feed(move.inputs["Position"], projected)
        paint = g.node("GeometryNodeSetMaterial", "shadow material")
        g.feed(paint.inputs["Geometry"], move.outputs["Geometry"])
        g.feed(paint.inputs["Material"], material)
        g.feed(gout.inputs["Geometry"], paint.outputs["Geometry"])

    return build_group(PLANAR_SHADOWS, build, GEOMETRY)
