"""The light groups and the scene's light rig that sums them (S10).

    IL Point / Spot / Directional Light:  f_at I_L (diffuse + specular by the pair of models) of one
        light type, at the shading point the shading group hands over
    IL Lights:  one light-group node per Blender light, its inputs driven by it, summed

Both exist for shader and for geometry node trees alike (per-pixel shading, IL Mesh Shading), written
by the same formulas; their sockets come from the models' parameters (core/reflection).
"""

from __future__ import annotations

import bpy

from ..core import parameters, reflection
from ..core.fold import ZERO, is_constant
from ..core.reflection import TERMS
from . import drivers, formulas
from .graph import Graph, add_socket, group_io
from .trees import DEFAULT_MODELS, SHADER, Models, build_group, current, named

LIGHTS = "IL Lights"
LIGHT_GROUPS = {"point": "IL Point Light", "spot": "IL Spot Light", "directional": "IL Directional Light"}
BLENDER_LIGHT_KINDS = {"POINT": "point", "SPOT": "spot", "SUN": "directional"}
SEQUENCED_LIGHTS = 16  # past this many lights, each waits for the previous one (see Graph.after)
TERM_COLOURS = {"diffuse": ("Kd", "Diffuse colour k_d O_d"), "specular": ("Ks", "Specular colour k_s O_s")}
SWITCHES = ("diffuse", "specular", "attenuation")  # the terms a light group can switch off


def model_params(models: Models) -> dict[str, parameters.Param]:
    return reflection.params_of(*models)


def shading_inputs(models: Models) -> list[tuple[str, str, str]]:
    """The inputs each light group (and the rig) receives from the shading group, in order: the shading
    point, each term's colour, the reflection models' parameters, the term switches."""
    return [
        ("P", "vector", "Shading point, world space"),
        ("N", "vector", "Unit surface normal, world space"),
        ("V", "vector", "Unit vector towards the viewer"),
        *((label, "color", desc) for label, desc in TERM_COLOURS.values()),
        *((p.label, "float", p.description) for p in model_params(models).values()),
        *((t.capitalize(), "float", parameters.TERM_HELP[t]) for t in SWITCHES),
    ]


# What each light group reads from its Blender light: socket name, kind, description.
SOURCE = {
    "position": ("Position", "vector", "Light position, world space (driven by the light)"),
    "rotation": ("Rotation", "vector", "Light XYZ Euler rotation, world space (driven by the light)"),
    "color": ("Color", "color", "Light colour (driven by the light)"),
    "power": ("Power", "float", "Light power, read as the intensity I_L; 0 while disabled in renders"),
    "spot_size": ("Spot Size", "float", "Spot cone full angle 2 gamma (driven by the light)"),
    **{k: (p.label, "float", p.description) for k, p in parameters.LIGHT.items()},
}
ATTENUATION = ("c1", "c2", "c3")
SOURCES = {
    "point": ("position", "color", "power", *ATTENUATION),
    "spot": ("position", "rotation", "color", "power", *ATTENUATION, "spot_size", "spot_exponent"),
    "directional": ("rotation", "color", "power"),
}


def _add_inputs(tree, inputs) -> None:
    for label, kind, desc in inputs:
        add_socket(tree, label, kind, description=desc)


def light_group(kind: str, models: Models = DEFAULT_MODELS, tree_type: str = SHADER, shadowed: bool = False):
    """The shared group of one light type: f_at I_L (diffuse + specular by `models`), times the light's
    ray-traced visibility when `shadowed`."""
    name = named(LIGHT_GROUPS[kind], tree_type, shadowed, models=models)
    if (tree := current(name)) is not None:
        return tree

    def build(tree):
        _add_inputs(tree, shading_inputs(models))
        for key in SOURCES[kind]:
            label, kind_, desc = SOURCE[key]
            add_socket(tree, label, kind_, description=desc, subtype="ANGLE" if key == "spot_size" else "")
        add_socket(tree, "Color", "color", output=True, description="This light's contribution")
        g = Graph(tree)
        gin, gout = group_io(tree)
        s = gin.outputs
        terms = {t: s[t.capitalize()] for t in SWITCHES}
        colours = {t: s[label] for t, (label, _) in TERM_COLOURS.items()}
        params = {key: s[p.label] for key, p in model_params(models).items()}
        src = {key: drivers.unscaled(g, s[SOURCE[key][0]], SOURCE[key][1]) for key in SOURCES[kind]}
        visible = 1.0
        if shadowed:
            from . import osl  # only where OSL runs (renderers/local_shadow.py)

            axis = formulas.light_axis(g, src["rotation"]) if "rotation" in src else None
            visible = osl.visibility(g, kind, position=src.get("position"), direction=axis)
        chosen = {t: reflection.MODELS[name] for t, name in zip(TERMS, models, strict=True)}
        out = formulas.light(g, kind, s["P"], s["N"], s["V"], chosen, colours, params, terms, src, visible)
        g.feed(gout.inputs["Color"], out)

    return build_group(name, build, tree_type)


def scene_lights(scene: bpy.types.Scene) -> list[bpy.types.Object]:
    """The scene's lights the local model uses (point, spot, sun), in a stable order."""
    return sorted(
        (o for o in scene.objects if o.type == "LIGHT" and o.data.type in BLENDER_LIGHT_KINDS), key=lambda o: o.name
    )


def lights_signature(scene: bpy.types.Scene) -> str:
    return ";".join(f"{o.name}:{o.data.type}" for o in scene_lights(scene))


def lights_group(
    scene: bpy.types.Scene, models: Models = DEFAULT_MODELS, tree_type: str = SHADER, shadowed: bool = False
) -> bpy.types.NodeTree:
    """IL Lights: the sum over the scene's lights, each a light-group node driven by its light object."""
    inputs = shading_inputs(models)

    def build(tree):
        _add_inputs(tree, inputs)
        add_socket(tree, "Color", "color", output=True, description="Sum over lights (S10)")
        g = Graph(tree)
        gin, gout = group_io(tree)
        total = ZERO
        lights = scene_lights(scene)
        for obj in lights:
            kind = BLENDER_LIGHT_KINDS[obj.data.type]
            node = g.group(light_group(kind, models, tree_type, shadowed), f"{obj.name} ({kind})")
            node.name = obj.name
            for label, *_ in inputs:
                g.feed(node.inputs[label], gin.outputs[label])
            if len(lights) > SEQUENCED_LIGHTS and not is_constant(total, ZERO):
                g.feed(node.inputs["P"], g.after(gin.outputs["P"], total))
            _bind_light(tree, node, obj, kind)
            total = g.vadd(node.outputs["Color"], total, label="Σ lights")
        g.feed(gout.inputs["Color"], total)

    rig = {"scene": scene.name, "models": list(models), "tree_type": tree_type, "shadowed": shadowed}
    tree = build_group(named(LIGHTS, tree_type, shadowed, scene, models), build, tree_type, rig=rig)
    tree["il_signature"] = lights_signature(scene)
    for name in LIGHT_GROUPS.values():  # light types the scene no longer has
        unused = bpy.data.node_groups.get(named(name, tree_type, shadowed, models=models))
        if unused is not None and unused.users == 0:
            bpy.data.node_groups.remove(unused)
    return tree


def rigs(scene: bpy.types.Scene) -> list[bpy.types.NodeTree]:
    """The scene's light rigs, whatever their models and tree types."""
    return [t for t in bpy.data.node_groups if t.get("il_rig") is not None and t["il_rig"]["scene"] == scene.name]


def rebuild_rig(scene: bpy.types.Scene, rig: bpy.types.NodeTree) -> bpy.types.NodeTree:
    r = rig["il_rig"]
    return lights_group(scene, tuple(r["models"]), r["tree_type"], bool(r["shadowed"]))


def sync_lights(scene: bpy.types.Scene) -> None:
    """Rebuild every light rig whose lights no longer match the scene's (every pair of models, both tree types)."""
    signature = lights_signature(scene)
    for rig in rigs(scene):
        if rig.get("il_signature") != signature:
            rebuild_rig(scene, rig)


def _bind_light(tree, node, obj: bpy.types.Object, kind: str) -> None:
    sockets = {s.name: s for s in node.inputs}
    for key in SOURCES[kind]:
        socket = sockets[SOURCE[key][0]]
        if key == "position":
            drivers.drive_transform(tree, node, socket, obj, "LOC")
        elif key == "rotation":
            drivers.drive_transform(tree, node, socket, obj, "ROT")
        elif key == "power":
            drivers.drive_power(tree, node, socket, obj)
        elif key == "color":
            for i in range(3):
                drivers.drive_property(tree, node, socket, "LIGHT", obj.data, "color", index=i)
        elif key == "spot_size":
            drivers.drive_property(tree, node, socket, "LIGHT", obj.data, "spot_size")
        else:
            drivers.drive_property(tree, node, socket, "LIGHT", obj.data, f"illumination_lab.{key}")
