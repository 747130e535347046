"""The node groups: one per light type, the scene's light rig, and the local model every material uses.

    material:  [IL Local Model] (k_a, k_d, k_s, n, O_d, O_s, k_i) -> Emission -> Output
    IL Local Model:  Geometry + Camera Data + scene settings (drivers) -> [IL Lights] -> fog -> clamp
    IL Lights:  one [IL Point/Spot/Directional Light] node per Blender light, its inputs driven by it

Groups are built whole under a temporary name and swapped in only when complete, so a failed build
never leaves a half-made group, and materials that use a rebuilt group keep working.
"""

from __future__ import annotations

from collections.abc import Callable

import bpy

from ..core import params as P
from . import drivers, formulas
from .graph import ONE, ZERO, Graph, add_param_socket, add_socket, arrange

FORMAT = 1  # stored on every group; a file whose groups have another format gets them rebuilt
MODEL = "IL Local Model"
LIGHTS = "IL Lights"
LIGHT_GROUPS = {"point": "IL Point Light", "spot": "IL Spot Light", "directional": "IL Directional Light"}
BLENDER_LIGHT_KINDS = {"POINT": "point", "SPOT": "spot", "SUN": "directional"}

# The shading inputs each light group receives from the model, in order.
SHADING = (
    ("P", "vector", "Shading point, world space"),
    ("N", "vector", "Unit surface normal, world space"),
    ("V", "vector", "Unit vector towards the viewer"),
    ("Kd", "color", "Diffuse colour k_d O_d"),
    ("Ks", "color", "Specular colour k_s O_s"),
    ("n", "float", P.MATERIAL["n"].description),
    ("Diffuse", "float", P.TERM_HELP["diffuse"]),
    ("Specular", "float", P.TERM_HELP["specular"]),
    ("Attenuation", "float", P.TERM_HELP["attenuation"]),
)
# What each light group reads from its Blender light: socket name, kind, description.
SOURCE = {
    "position": ("Position", "vector", "Light position, world space (driven by the light)"),
    "rotation": ("Rotation", "vector", "Light XYZ Euler rotation, world space (driven by the light)"),
    "color": ("Color", "color", "Light colour (driven by the light)"),
    "power": ("Power", "float", "Light power, read as the intensity I_L; 0 while disabled in renders"),
    "spot_size": ("Spot Size", "float", "Spot cone full angle 2 gamma (driven by the light)"),
    **{k: (p.label, "float", p.description) for k, p in P.LIGHT.items()},
}
SOURCES = {
    "point": ("position", "color", "power", "c1", "c2", "c3"),
    "spot": ("position", "rotation", "color", "power", "c1", "c2", "c3", "spot_size", "spot_exponent"),
    "directional": ("rotation", "color", "power"),
}


def build_group(name: str, build: Callable[[bpy.types.NodeTree], None], tree_type: str = "ShaderNodeTree"):
    """Build a group under a temporary name, then swap it in for any group called `name`."""
    tree = bpy.data.node_groups.new(name + ".building", tree_type)
    try:
        build(tree)
    except BaseException:
        bpy.data.node_groups.remove(tree)
        raise
    tree["il_format"] = FORMAT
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


def _io(tree) -> tuple[bpy.types.Node, bpy.types.Node]:
    g = Graph(tree)
    return g.node("NodeGroupInput"), g.node("NodeGroupOutput")


def light_group(kind: str) -> bpy.types.NodeTree:
    """The shared group of one light type: f_at I_L (k_d O_d (N.L) + k_s O_s (R.V)^n)."""
    name = LIGHT_GROUPS[kind]
    if (tree := current(name)) is not None:
        return tree

    def build(tree):
        for label, kind_, desc in SHADING:
            add_socket(tree, label, kind_, description=desc)
        for key in SOURCES[kind]:
            label, kind_, desc = SOURCE[key]
            add_socket(tree, label, kind_, description=desc, subtype="ANGLE" if key == "spot_size" else "")
        add_socket(tree, "Color", "color", output=True, description="This light's contribution")
        g = Graph(tree)
        gin, gout = _io(tree)
        s = gin.outputs
        terms = {t: s[t.capitalize()] for t in ("diffuse", "specular", "attenuation")}
        src = {key: s[SOURCE[key][0]] for key in SOURCES[kind]}
        out = formulas.light(g, kind, s["P"], s["N"], s["V"], s["Kd"], s["Ks"], s["n"], terms, src)
        g.feed(gout.inputs["Color"], out)

    return build_group(name, build)


def scene_lights(scene: bpy.types.Scene) -> list[bpy.types.Object]:
    """The scene's lights the local model uses (point, spot, sun), in a stable order."""
    return sorted(
        (o for o in scene.objects if o.type == "LIGHT" and o.data.type in BLENDER_LIGHT_KINDS), key=lambda o: o.name
    )


def lights_signature(scene: bpy.types.Scene) -> str:
    return ";".join(f"{o.name}:{o.data.type}" for o in scene_lights(scene))


def lights_group(scene: bpy.types.Scene) -> bpy.types.NodeTree:
    """IL Lights: the sum over the scene's lights, each a light-group node driven by its light object."""

    def build(tree):
        for label, kind_, desc in SHADING:
            add_socket(tree, label, kind_, description=desc)
        add_socket(tree, "Color", "color", output=True, description="Sum over lights (S10)")
        g = Graph(tree)
        gin, gout = _io(tree)
        total = ZERO
        for obj in scene_lights(scene):
            kind = BLENDER_LIGHT_KINDS[obj.data.type]
            node = g.group(light_group(kind), f"{obj.name} ({kind})")
            node.name = obj.name
            for label, *_ in SHADING:
                g.feed(node.inputs[label], gin.outputs[label])
            _bind_light(tree, node, obj, kind)
            total = g.vadd(total, next(o for o in node.outputs if o.name == "Color"), label="Σ lights")
        g.feed(gout.inputs["Color"], total)

    tree = build_group(LIGHTS, build)
    tree["il_signature"] = lights_signature(scene)
    for name in LIGHT_GROUPS.values():  # light types the scene no longer has
        unused = bpy.data.node_groups.get(name)
        if unused is not None and unused.users == 0:
            bpy.data.node_groups.remove(unused)
    return tree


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


def model_group(scene: bpy.types.Scene) -> bpy.types.NodeTree:
    """IL Local Model: the whole of S2-S11 at the shading point, for the given scene's settings and lights."""
    lights = lights_group(scene)

    def build(tree):
        for p in P.MATERIAL.values():
            add_param_socket(tree, p)
        add_socket(tree, "Color", "color", output=True, description="I' of the local model, to an Emission shader")
        g = Graph(tree)
        gin, gout = _io(tree)
        m = {key: gin.outputs[p.label] for key, p in P.MATERIAL.items()}
        env = _scene_values(g, tree, scene)

        geometry = g.node("ShaderNodeNewGeometry", "Geometry")
        # The renderer hands over unit N and V (zero only on degenerate geometry, which the model then
        # treats as N.L = 0). Normalising again would only add float32 rounding: it doubled the worst
        # error of n = 40 highlights against the float64 reference.
        N, V = geometry.outputs["Normal"], geometry.outputs["Incoming"]
        Kd = g.scale(m["Od"], m["kd"], label="k_d O_d")
        Ks = g.scale(m["Os"], m["ks"], label="k_s O_s")
        rig = g.group(lights, "Σ lights (S10)")
        for name, value in (
            ("P", geometry.outputs["Position"]),
            ("N", N),
            ("V", V),
            ("Kd", Kd),
            ("Ks", Ks),
            ("n", m["n"]),
            ("Diffuse", env["diffuse"]),
            ("Specular", env["specular"]),
            ("Attenuation", env["attenuation"]),
        ):
            g.feed(rig.inputs[name], value)

        intrinsic = g.scale(ONE, g.mul(m["ki"], env["intrinsic"]), label="k_i (S2)")
        ambient = g.scale(
            g.vmul(env["ambient_light"], m["Od"]), g.mul(m["ka"], env["ambient"]), label="I_a k_a O_d (S3)"
        )
        total = g.vadd(g.vadd(intrinsic, ambient, label="k_i + ambient"), rig.outputs["Color"], label="I (S10)")
        depth = g.node("ShaderNodeCameraData", "Camera Data").outputs["View Z Depth"]
        fogged = formulas.fog(
            g, total, depth, env["z_a"], env["z_b"], env["s_a"], env["s_b"], env["fog_color"], env["fog"]
        )
        g.feed(gout.inputs["Color"], formulas.clamp01(g, fogged, env["clamp"]))

    tree = build_group(MODEL, build)
    tree["il_scene"] = scene.name
    return tree


def _scene_values(g: Graph, tree, scene) -> dict:
    """Value and RGB nodes inside the model group, each driven by a scene setting."""
    out = {}

    def value(key: str, data_path: str, expression: str = ""):
        node = g.node("ShaderNodeValue", key)
        drivers.drive_property(
            tree, node, node.outputs[0], "SCENE", scene, f"illumination_lab.{data_path}", expression=expression
        )
        out[key] = node.outputs[0]

    def color(key: str, data_path: str):
        node = g.node("ShaderNodeRGB", key)
        for i in range(3):
            drivers.drive_property(
                tree, node, node.outputs[0], "SCENE", scene, f"illumination_lab.{data_path}", index=i
            )
        out[key] = node.outputs[0]

    for term in P.TERMS:
        value(term, f"use_{term}")
    value("fog", "use_fog")
    value("clamp", "saturation", expression="v == 0")  # SATURATION_ITEMS: CLAMP is 0
    for key in ("z_a", "z_b", "s_a", "s_b"):
        value(key, key)
    color("ambient_light", "ambient")
    color("fog_color", "fog_color")
    return out
