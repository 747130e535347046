"""The add-on's node groups as Blender data: their names, their building and their use.

Each group exists per pair of reflection models (diffuse, specular) a material picks, per tree type
(shader, geometry) and, where a scene's settings drive it, per scene; `named` spells that out within
the bytes an ID name holds. Groups are built whole under a temporary name and swapped in only when
complete, so a failed build never leaves a half-made group, and materials that use a rebuilt group
keep working.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable

import bpy

from ..core import reflection
from ..core.reflection import TERMS
from .graph import arrange

ID_NAME_BYTES = 63  # the longest ID name Blender 4.2 keeps
FORMAT = 5  # stored on every group; a file whose groups have another format gets them rebuilt
SHADER, GEOMETRY = "ShaderNodeTree", "GeometryNodeTree"
Models = tuple[str, str]  # a material's (diffuse, specular) reflection models
DEFAULT_MODELS: Models = tuple(reflection.DEFAULT[t] for t in TERMS)


def named(
    name: str,
    tree_type: str,
    shadowed: bool = False,
    scene: bpy.types.Scene | None = None,
    models: Models | None = None,
) -> str:
    """Shader and geometry node versions of a group share its name, the latter marked "(GN)"; the
    versions with shadow rays (S16, OSL) are marked "(S16)"; a pair of reflection models other than
    Lambert and Phong is named in brackets. Groups driven by a scene's settings are per scene: a scene
    other than the lab's marks its own (its "il_group_suffix")."""
    pair = "" if models is None or tuple(models) == DEFAULT_MODELS else " [{} + {}]".format(*models)
    suffix = scene.get("il_group_suffix", "") if scene is not None else ""
    full = name + pair + ("" if tree_type == SHADER else " (GN)") + (" (S16)" if shadowed else "") + suffix
    return id_name(full)


def id_name(name: str) -> str:
    """`name` if Blender 4.2 can hold it as an ID name (63 bytes; 5.0 holds 255), else its head and a
    hash of the whole: Blender would cut it silently, and two groups cut to the same head would swap
    places."""
    if len(name.encode()) <= ID_NAME_BYTES:
        return name
    head = name.encode()[: ID_NAME_BYTES - 8].decode(errors="ignore").rstrip()
    return f"{head} #{hashlib.sha1(name.encode()).hexdigest()[:5]}"


def build_group(name: str, build: Callable[[bpy.types.NodeTree], None], tree_type: str = SHADER, **marks):
    """Build a group under a temporary name, then swap it in for any group called `name`. `marks`
    are stored on the group (what it is for, read back by the material reader and the rig sync)."""
    tree = bpy.data.node_groups.new("IL building", tree_type)  # short: `name` may use every byte
    try:
        build(tree)
    except BaseException:
        bpy.data.node_groups.remove(tree)
        raise
    tree["il_format"] = FORMAT
    for key, value in marks.items():
        tree[f"il_{key}"] = value
    arrange(tree)
    old = bpy.data.node_groups.get(name)
    if old is not None:
        old.user_remap(tree)
        bpy.data.node_groups.remove(old)
    tree.name = name
    return tree


def current(name: str):
    """The group called `name` if it exists in this add-on's current format, else None."""
    tree = bpy.data.node_groups.get(name)
    return tree if tree is not None and tree.get("il_format") == FORMAT else None


def use_group(node: bpy.types.Node, tree: bpy.types.NodeTree) -> None:
    """Give a group node another group, its links kept by socket name. Blender keeps them by identifier,
    and an interface numbers its sockets in the order they were made, the models' parameters before the
    outputs: a pair with one parameter more would hand the sphere's Hit link to Color."""
    links = node.id_data.links
    outgoing = [(s.name, l.to_socket) for s in node.outputs for l in s.links]
    incoming = [(l.from_socket, s.name) for s in node.inputs for l in s.links]
    node.node_tree = tree
    for s in (*node.outputs, *node.inputs):
        for link in s.links:
            links.remove(link)
    for name, to in outgoing:
        links.new(node.outputs[name], to)
    for source, name in incoming:  # a parameter the new models lack goes with its link
        if name in node.inputs:
            links.new(source, node.inputs[name])


def purge_unused() -> None:
    """Remove this add-on's groups that nothing uses any more (after a rebuild or a rollback)."""
    while unused := [t for t in bpy.data.node_groups if t.get("il_format") is not None and t.users == 0]:
        bpy.data.batch_remove(unused)
