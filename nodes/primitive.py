"""Exact spheres in Cycles' ray-traced paths: a sphere object's geometry replaced, by a geometry-nodes
modifier, with one point of the sphere's radius, which Cycles intersects as a true sphere on every ray it
traces (camera, shadow, bounce) and shades with the true normal.

Cycles meets a point only from outside (it culls the far side: a primitive around the camera vanishes,
tests/test_exact_spheres.py), so a build makes one only for a sphere no ray can start inside
(core/proxy.py `primitive_objects`); the others keep their mesh.
"""

from __future__ import annotations

import bpy

MODIFIER = "IL Sphere Primitive"


def sphere_primitive(obj: bpy.types.Object, radius: float, material: bpy.types.Material) -> bpy.types.NodeTree:
    """Give `obj` (at the sphere's centre, unscaled) a modifier that makes it a point of `radius` with
    `material`; returns the modifier's new node group, for the caller to own."""
    tree = bpy.data.node_groups.new(f"{MODIFIER} {obj.name}", "GeometryNodeTree")
    tree.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    tree.nodes.new("NodeGroupInput")  # the object's own (empty) mesh: unused
    point = tree.nodes.new("GeometryNodePoints")
    point.inputs["Count"].default_value = 1
    point.inputs["Radius"].default_value = radius  # at the origin: the object's location
    dressed = tree.nodes.new("GeometryNodeSetMaterial")
    dressed.inputs["Material"].default_value = material
    out = tree.nodes.new("NodeGroupOutput")
    tree.links.new(point.outputs["Points"], dressed.inputs["Geometry"])
    tree.links.new(dressed.outputs["Geometry"], out.inputs[0])
    obj.modifiers.new(MODIFIER, "NODES").node_group = tree
    return tree
