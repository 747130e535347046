"""Drivers that keep node sockets live: a socket follows a light's transform or an RNA property.

Every driver is a plain variable or a simple expression, which Blender evaluates without Python,
so a file renders the same with auto-run scripts disabled. A driver whose target was deleted
evaluates to 0; the light groups are built so that 0 power means "this light adds nothing".
"""

from __future__ import annotations

import bpy

AXES = ("X", "Y", "Z")


def socket_path(node: bpy.types.Node, socket: bpy.types.NodeSocket) -> str:
    index = list(node.inputs).index(socket) if not socket.is_output else list(node.outputs).index(socket)
    side = "outputs" if socket.is_output else "inputs"
    return f'nodes["{bpy.utils.escape_identifier(node.name)}"].{side}[{index}].default_value'


def _driver(tree, node, socket, index: int | None):
    path = socket_path(node, socket)
    fcurve = tree.driver_add(path) if index is None else tree.driver_add(path, index)
    return fcurve.driver


def _variable(driver, name: str, id_type: str, id_block, data_path: str) -> None:
    var = driver.variables.new()
    var.name = name
    var.type = "SINGLE_PROP"
    var.targets[0].id_type = id_type
    var.targets[0].id = id_block
    var.targets[0].data_path = data_path


def drive_property(
    tree, node, socket, id_type: str, id_block, data_path: str, index: int | None = None, expression: str = ""
) -> None:
    """socket[index] = id_block.<data_path>[index], or `expression` of it (variable name `v`)."""
    driver = _driver(tree, node, socket, index)
    driver.type = "SCRIPTED" if expression else "SUM"
    _variable(driver, "v", id_type, id_block, data_path if index is None else f"{data_path}[{index}]")
    if expression:
        driver.expression = expression


def drive_transform(tree, node, socket, obj: bpy.types.Object, kind: str) -> None:
    """socket[0..2] = the object's world location (kind LOC) or XYZ Euler rotation (kind ROT)."""
    for i, axis in enumerate(AXES):
        driver = _driver(tree, node, socket, i)
        driver.type = "SUM"
        var = driver.variables.new()
        var.name = "v"
        var.type = "TRANSFORMS"
        target = var.targets[0]
        target.id = obj
        target.transform_type = f"{kind}_{axis}"
        target.transform_space = "WORLD_SPACE"
        target.rotation_mode = "XYZ"


def drive_power(tree, node, socket, obj: bpy.types.Object) -> None:
    """socket = the light's power, or 0 while the light is disabled in renders."""
    driver = _driver(tree, node, socket, None)
    driver.type = "SCRIPTED"
    _variable(driver, "e", "LIGHT", obj.data, "energy")
    _variable(driver, "h", "OBJECT", obj, "hide_render")
    driver.expression = "e * (1 - h)"
