"""Slide materials: the IL Local Model group node, holding the coefficients, feeding an Emission shader."""

from __future__ import annotations

import bpy

from ..core.reflection import TERMS
from ..core.scene import Material
from . import drivers, sphere
from .graph import Graph, arrange, new_material
from .shading_groups import MESH_SHADING, material_params, shading_of

ILLUMINATION_NODE = "Illumination Model"  # the group node whose inputs are the material's parameters


def make_material(name: str, m: Material, model: bpy.types.NodeTree) -> bpy.types.Material:
    """A material whose surface is Emission(I') of the local model, so Cycles and EEVEE show the same."""
    mat = new_material(name)
    mat.cycles.emission_sampling = "NONE"  # the emission is the shading result, not a light source
    tree = mat.node_tree
    g = Graph(tree)
    group = g.group(model, "Illumination Model")
    group.name = ILLUMINATION_NODE
    write_material(mat, m)
    if "Hit" in group.outputs:  # an exact sphere: transparent where its ray misses, P, N, Z to the AOVs
        out = group.outputs
        sphere.output(g, out["Color"], sphere.Hit(out["Hit"], out["Position"], out["Normal"], None, out["Depth"]))
        arrange(tree)
        return mat
    emission = g.node("ShaderNodeEmission", "Emission")
    g.feed(emission.inputs["Color"], group.outputs["Color"])
    g.feed(emission.inputs["Strength"], 1.0)
    output = g.node("ShaderNodeOutputMaterial", "Output")
    g.feed(output.inputs["Surface"], emission.outputs["Emission"])
    arrange(tree)
    return mat


def illumination_node(mat: bpy.types.Material | None) -> bpy.types.Node | None:
    """The material's model group node, or None for a material that is not a slide material."""
    if mat is None or mat.node_tree is None:
        return None
    node = mat.node_tree.nodes.get(ILLUMINATION_NODE)
    return node if node is not None and node.type == "GROUP" else None


def models_of(node: bpy.types.Node) -> tuple[str, str]:
    """The (diffuse, specular) reflection models of a material's group node, as its group records them."""
    return tuple(node.node_tree["il_models"])


def write_material(mat: bpy.types.Material, m: Material) -> None:
    node = illumination_node(mat)
    for key, p in material_params(models_of(node)).items():
        value = getattr(m, key)
        node.inputs[p.label].default_value = (*value, 1.0) if p.size > 1 else value


def read_material(mat: bpy.types.Material) -> Material:
    node = illumination_node(mat)
    values = {}
    models = models_of(node)
    for key, p in material_params(models).items():
        v = node.inputs[p.label].default_value
        values[key] = tuple(float(x) for x in v[:3]) if p.size > 1 else float(v)
    shading = shading_of(node.node_tree["il_shading"])
    return Material(shading=shading, **dict(zip(TERMS, models, strict=True)), **values)


def drive_from(mat: bpy.types.Material, source: bpy.types.Material) -> None:
    """Make `mat`'s coefficients follow `source`'s group node (a planar shadow takes its ground's)."""
    for p in material_params(models_of(illumination_node(source))).values():
        target = f'nodes["{ILLUMINATION_NODE}"].inputs["{p.label}"].default_value'
        for index in range(p.size) if p.size > 1 else (None,):
            path = f"node_tree.{target}" if index is None else f"node_tree.{target}[{index}]"
            # Not scaled: these are the model group's own inputs (so coefficients in (0, 1e-4] read 0).
            drivers.drive(mat.node_tree, target, index, [("MATERIAL", source, path)], scaled=False)


def bind_mesh_shading(obj: bpy.types.Object, tree: bpy.types.NodeTree, mat: bpy.types.Material, camera) -> None:
    """Give a polygon mesh the IL Mesh Shading modifier, its coefficients driven by `mat`'s group node."""
    mod = obj.modifiers.new(MESH_SHADING, "NODES")
    mod.node_group = tree
    inputs = {
        i.name: i.identifier for i in tree.interface.items_tree if i.item_type == "SOCKET" and i.in_out == "INPUT"
    }
    if hasattr(mod, "properties"):  # bpy 5.3 holds modifier inputs in RNA; 4.2-5.0 in ID properties
        getattr(mod.properties.inputs, inputs["Camera"]).value = camera
        input_path = 'modifiers["{}"].properties.inputs.{}.value'.format
    else:
        mod[inputs["Camera"]] = camera
        input_path = 'modifiers["{}"]["{}"]'.format
    for p in material_params(models_of(illumination_node(mat))).values():
        path = input_path(MESH_SHADING, inputs[p.label])
        source = f'node_tree.nodes["{ILLUMINATION_NODE}"].inputs["{p.label}"].default_value'
        for index in range(p.size) if p.size > 1 else (None,):
            drivers.drive(obj, path, index, [("MATERIAL", mat, source if index is None else f"{source}[{index}]")])
