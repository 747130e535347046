"""The node groups: one per light type, the scene's light rig, the illumination model per shading,
mesh shading. Each group exists per pair of reflection models (diffuse, specular) a material picks;
its sockets come from those models' parameters (core/reflection).

    material:  [shading group] (k_a ... k_i, the models' parameters) -> Emission -> Output
    IL Per-Pixel Shading:  Geometry + scene settings (drivers) -> [IL Lights] -> fog -> clamp
    IL Phong / Gouraud / Flat Shading (S13-S15):  the same for polygon meshes, reading what IL Mesh
        Shading stored
    IL Mesh Shading (geometry nodes):  the model at each vertex (Gouraud, S14) and each face centre
        (flat, S13), and the S14 vertex normals, stored as attributes the shader interpolates
    IL Lights:  one [IL Point/Spot/Directional Light] node per Blender light, its inputs driven by it

The light groups exist for shader and for geometry node trees alike, written by the same formulas.
Groups are built whole under a temporary name and swapped in only when complete, so a failed build
never leaves a half-made group, and materials that use a rebuilt group keep working.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable

import bpy

from ..core import parameters, reflection
from ..core.fold import ZERO, is_constant
from ..core.reflection import TERMS
from . import drivers, formulas, sphere
from .graph import Graph, add_param_socket, add_socket, arrange

ID_NAME_BYTES = 63  # the longest ID name Blender 4.2 keeps
FORMAT = 5  # stored on every group; a file whose groups have another format gets them rebuilt
SHADER, GEOMETRY = "ShaderNodeTree", "GeometryNodeTree"
LIGHTS = "IL Lights"
LIGHT_GROUPS = {"point": "IL Point Light", "spot": "IL Spot Light", "directional": "IL Directional Light"}
BLENDER_LIGHT_KINDS = {"POINT": "point", "SPOT": "spot", "SUN": "directional"}
MESH_SHADING = "IL Mesh Shading"
SEQUENCED_LIGHTS = 16  # past this many lights, each waits for the previous one (see Graph.after)
# The material's group for each shading (S13-S15); per-pixel shading of a polygon mesh reads S14 normals.
SHADING_GROUPS = {
    "per-pixel": "IL Per-Pixel Shading",
    "per-pixel-sphere": "IL Per-Pixel Shading (exact sphere)",  # on a proxy mesh (nodes/sphere.py)
    "per-pixel-mesh": "IL Phong Shading (S15)",
    "gouraud": "IL Gouraud Shading (S14)",
    "flat": "IL Flat Shading (S13)",
    "shadow": "IL Planar Shadow (S16a)",  # a planar shadow polygon: the ground's colour without the light
}
ATTRIBUTES = {"per-pixel-mesh": "il_normal", "gouraud": "il_gouraud", "flat": "il_flat"}
TERM_COLOURS = {"diffuse": ("Kd", "Diffuse colour k_d O_d"), "specular": ("Ks", "Specular colour k_s O_s")}
SWITCHES = ("diffuse", "specular", "attenuation")  # the terms a light group can switch off
Models = tuple[str, str]  # a material's (diffuse, specular) reflection models
DEFAULT_MODELS: Models = tuple(reflection.DEFAULT[t] for t in TERMS)


def shading_group_key(shading: str, shape: str, exact: bool = False) -> str:
    """Which shading group a material needs: per-pixel shading of a polygon mesh interpolates S14 normals,
    of an `exact` sphere (on its proxy) intersects the sphere."""
    if shading != "per-pixel":
        return shading
    return "per-pixel-mesh" if shape == "mesh" else "per-pixel-sphere" if exact else shading


def shading_of(key: str) -> str:
    """The shading (S13-S15) a shading group key stands for."""
    return "per-pixel" if key.startswith("per-pixel") else key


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
    return fit(name + pair + ("" if tree_type == SHADER else " (GN)") + (" (S16)" if shadowed else "") + suffix)


def fit(name: str) -> str:
    """`name` if Blender 4.2 can hold it (63 bytes; 5.0 holds 255), else its head and a hash of the
    whole: Blender would cut it silently, and two groups cut to the same head would swap places."""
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


def _io(tree) -> tuple[bpy.types.Node, bpy.types.Node]:
    g = Graph(tree)
    return g.node("NodeGroupInput"), g.node("NodeGroupOutput")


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
        gin, gout = _io(tree)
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
        gin, gout = _io(tree)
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


def purge_unused() -> None:
    """Remove this add-on's groups that nothing uses any more (after a rebuild or a rollback)."""
    while unused := [t for t in bpy.data.node_groups if t.get("il_format") is not None and t.users == 0]:
        bpy.data.batch_remove(unused)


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


def _scene_values(g: Graph, tree, scene) -> dict:
    """Value nodes, each driven by a scene setting (colours as three values combined)."""
    out = {}

    def value(label: str, data_path: str, expression: str = ""):
        node = g.node("ShaderNodeValue", label)
        source = f"illumination_lab.{data_path}"
        drivers.drive_property(tree, node, node.outputs[0], "SCENE", scene, source, expression=expression)
        return drivers.unscaled(g, node.outputs[0], "float")

    def color(key: str, data_path: str):
        combine = g.node("ShaderNodeCombineXYZ", key)
        for i in range(3):
            g.feed(combine.inputs[i], value(f"{key}[{i}]", f"{data_path}[{i}]"))
        out[key] = combine.outputs[0]

    for term in parameters.TERMS:
        out[term] = value(term, f"use_{term}")
    out["fog"] = value("fog", "use_fog")
    out["clamp"] = value("clamp", "saturation", expression="v0 == 0")  # SATURATION_ITEMS: CLAMP is 0
    for key in parameters.FOG:
        out[key] = value(key, key)
    color("ambient_light", parameters.AMBIENT.key)
    color("fog_color", parameters.FOG_COLOR.key)
    return out


def _intensity(
    g: Graph,
    tree_type: str,
    env: dict,
    m: dict,
    P,
    N,
    V,
    models: Models,
    shadowed: bool = False,
    lights: bool = True,
    scene=None,
):
    """I of S2-S10 at the points P with normals N and view vectors V, for material sockets m (the
    coefficients and the models' parameters by key), the lights summed by the scene's light rig for
    `models`; without `lights`, k_i + ambient only (a planar shadow, S16a)."""

    def rig(colours):
        node = g.group(bpy.data.node_groups[named(LIGHTS, tree_type, shadowed, scene, models)], "Σ lights (S10)")
        for name, value in (("P", P), ("N", N), ("V", V)):
            g.feed(node.inputs[name], value)
        for term, (label, _) in TERM_COLOURS.items():
            g.feed(node.inputs[label], colours[term])
        for key, p in model_params(models).items():
            g.feed(node.inputs[p.label], m[key])
        for term in SWITCHES:
            g.feed(node.inputs[term.capitalize()], env[term])
        return node.outputs["Color"]

    return formulas.local_intensity(g, env, m, P, rig if lights else None)


def material_params(models: Models) -> dict[str, parameters.Param]:
    """What a material of these models holds: the slides' coefficients, then the models' parameters."""
    return {**parameters.MATERIAL, **model_params(models)}


def shading_group(
    scene: bpy.types.Scene, shading: str = "per-pixel", models: Models = DEFAULT_MODELS, shadowed: bool = False
) -> bpy.types.NodeTree:
    """The material's group for one shading key (shading_group_key) and pair of reflection models: I' of
    S2-S11 at the shading point, to an Emission. `shadowed` multiplies each light by its ray-traced
    visibility (S16; per-pixel shading only)."""
    if current(named(LIGHTS, SHADER, shadowed, scene, models)) is None:
        lights_group(scene, models, SHADER, shadowed)
    params = material_params(models)

    def build(tree):
        for p in params.values():
            add_param_socket(tree, p)
        add_socket(tree, "Color", "color", output=True, description="I' of the local model, to an Emission shader")
        if shading == "per-pixel-sphere":
            for name, kind, description in EXACT_OUTPUTS:
                add_socket(tree, name, kind, output=True, description=description)
        g = Graph(tree)
        gin, gout = _io(tree)
        m = {key: gin.outputs[p.label] for key, p in params.items()}
        env = _scene_values(g, tree, scene)
        depth = None
        if shading == "per-pixel-sphere":
            hit = _exact_sphere(g, tree, scene)
            I = _intensity(g, SHADER, env, m, hit.P, hit.N, hit.V, models, scene=scene)
            depth = hit.Z
            for name, value in (("Hit", hit.hit), ("Position", hit.P), ("Normal", hit.N), ("Depth", hit.Z)):
                g.feed(gout.inputs[name], value)
        elif shading in ("per-pixel", "per-pixel-mesh", "shadow"):
            geometry = g.node("ShaderNodeNewGeometry", "Geometry")
            # Cycles hands over unit N and V (zero only on degenerate geometry, which the model then
            # treats as N.L = 0). Normalising them again would only add float32 rounding: it doubled
            # the worst error of n = 40 highlights against the float64 reference.
            N = geometry.outputs["Normal"]
            if shading == "per-pixel-mesh":  # S15: the S14 vertex normals, interpolated, renormalised
                N = g.vec("NORMALIZE", _attribute(g, ATTRIBUTES[shading], "Vector"), label="N (S15)")
            I = _intensity(
                g,
                SHADER,
                env,
                m,
                geometry.outputs["Position"],
                N,
                geometry.outputs["Incoming"],
                models,
                shadowed,
                lights=shading != "shadow",
                scene=scene,
            )
        else:  # S13 / S14: what IL Mesh Shading evaluated per face or vertex, interpolated by the renderer
            I = _attribute(g, ATTRIBUTES[shading], "Color")
        if depth is None:
            depth = g.node("ShaderNodeCameraData", "Camera Data").outputs["View Z Depth"]
        fogged = formulas.fog(g, I, depth, env["z_a"], env["z_b"], env["s_a"], env["s_b"], env["fog_color"], env["fog"])
        g.feed(gout.inputs["Color"], formulas.clamp01(g, fogged, env["clamp"]))

    name = named(SHADING_GROUPS[shading], SHADER, shadowed, scene, models)
    return build_group(name, build, scene=scene.name, shading=shading, models=list(models), shadowed=shadowed)


EXACT_OUTPUTS = (
    (
        "Hit",
        "float",
        "1 where the pixel's ray meets the exact sphere: the material shows it, else lets the ray through",
    ),
    ("Position", "vector", "The exact point, world space (to an AOV, read as the Position pass)"),
    ("Normal", "vector", "The exact unit normal facing the viewer (to an AOV, read as the Normal pass)"),
    ("Depth", "float", "The exact point's view depth (to an AOV, read as the Depth pass)"),
)


def _exact_sphere(g: Graph, tree, scene) -> sphere.Hit:
    """The exact sphere of the object being shaded: its world location, its radius as built times its
    largest scale (as addon/describe.py reads it), the scene's camera; all live."""
    centre = g.node("ShaderNodeObjectInfo", "Self").outputs["Location"]
    built = g.node("ShaderNodeAttribute", "radius", attribute_type="OBJECT", attribute_name="illumination_lab.radius")
    scale = g.node("ShaderNodeAttribute", "scale", attribute_type="OBJECT", attribute_name="scale")
    x, y, z = sphere.components(g, scale.outputs["Vector"])
    radius = g.mul(built.outputs["Fac"], g.math("MAXIMUM", g.math("MAXIMUM", x, y), z), label="r")
    view = sphere.driven_view(g, tree, scene)
    return exact_sphere(g, view, centre, sphere.to_camera(g, centre), radius)


EXACT_SPHERE = "IL Exact Sphere"
# The exact sphere group's inputs: socket name, kind, description, and the View field it carries.
EXACT_INPUTS = (
    ("Centre", "vector", "The sphere's centre, world space", None),
    ("Centre (camera)", "vector", "The sphere's centre in Cycles' camera space (x right, y up, z view depth)", None),
    ("Radius", "float", "The sphere's radius", None),
    ("Pixel Pitch", "float", "One pixel: in the plane z = 1 (perspective) or in scene units (orthographic)", "pitch"),
    ("Half Width", "float", "Half the image width, pixels", "half_width"),
    ("Half Height", "float", "Half the image height, pixels", "half_height"),
    ("Orthographic", "float", "1 for an orthographic camera, else 0", "ortho"),
    ("Near", "float", "The view depth a visible point lies beyond: the clip start (0 orthographic)", "near"),
)
EXACT_HIT = (
    ("Hit", "float", "1 where the pixel centre's ray meets the sphere beyond the clip start, else 0"),
    ("Position", "vector", "The exact point, world space"),
    ("Normal", "vector", "The exact unit normal, facing the viewer"),
    ("Incoming", "vector", "Unit vector towards the viewer: minus the pixel centre's ray"),
    ("Depth", "float", "The exact point's view depth (S8)"),
)


def exact_sphere_group() -> bpy.types.NodeTree:
    """IL Exact Sphere: the pixel centre's camera ray intersected with a sphere (nodes/sphere.py), shared
    by every exact sphere's material, so each adds one node rather than the intersection's sixty."""
    if (tree := current(EXACT_SPHERE)) is not None:
        return tree

    def build(tree):
        for label, kind, description, _ in EXACT_INPUTS:
            add_socket(tree, label, kind, description=description)
        for label, kind, description in EXACT_HIT:
            add_socket(tree, label, kind, output=True, description=description)
        g = Graph(tree)
        gin, gout = _io(tree)
        s = gin.outputs
        view = sphere.View(**{field: s[label] for label, _, _, field in EXACT_INPUTS if field})
        hit = sphere.exact_hit(g, view, s["Centre"], s["Centre (camera)"], s["Radius"])
        for (label, *_), value in zip(EXACT_HIT, (hit.hit, hit.P, hit.N, hit.V, hit.Z), strict=True):
            g.feed(gout.inputs[label], value)

    return build_group(EXACT_SPHERE, build)


def exact_sphere(g: Graph, view: sphere.View, centre, centre_camera, radius) -> sphere.Hit:
    """The exact sphere group's node in `g`'s tree, fed constants or sockets; its outputs as a Hit."""
    values = {"Centre": centre, "Centre (camera)": centre_camera, "Radius": radius}
    values |= {label: getattr(view, field) for label, _, _, field in EXACT_INPUTS if field}
    node = g.group(exact_sphere_group(), "exact sphere", **values)
    return sphere.Hit(*(node.outputs[label] for label, *_ in EXACT_HIT))


def _attribute(g: Graph, name: str, output: str):
    node = g.node("ShaderNodeAttribute", name, attribute_type="GEOMETRY", attribute_name=name)
    return node.outputs[output]


PLANAR_SHADOWS = "IL Planar Shadows"


def planar_shadow_group(
    casters: list[bpy.types.Object], light: bpy.types.Object, ground: bpy.types.Object, material: bpy.types.Material
):
    """IL Planar Shadows (S16a): every caster's polygons projected from `light` onto the ground's plane,
    lifted just above it; it follows the casters, the light and the ground as they move."""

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
        gin, gout = _io(tree)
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


def mesh_shading_group(scene: bpy.types.Scene, models: Models = DEFAULT_MODELS) -> bpy.types.NodeTree:
    """IL Mesh Shading: the model at every vertex (S14) and face centre (S13), stored for the shader.

    Vertex normals are S14's: the normalised sum of the adjacent faces' normals (face values averaged
    onto the vertices). Positions and normals are taken to world space with the object's transform;
    V points from each vertex or face centre to the camera given as input.
    """
    lights_group(scene, models, GEOMETRY)
    params = material_params(models)

    def build(tree):
        add_socket(tree, "Geometry", "geometry", description="The polygon mesh to shade")
        for p in params.values():
            add_param_socket(tree, p)
        add_socket(tree, "Camera", "object", description="The camera V points to")
        add_socket(tree, "Geometry", "geometry", output=True, description="The mesh with il_* attributes")
        g = Graph(tree)
        gin, gout = _io(tree)
        # The modifier's inputs are driven from the material's group node: scaled (nodes/drivers.py).
        m = {
            key: drivers.unscaled(g, gin.outputs[p.label], "color" if p.size > 1 else "float")
            for key, p in params.items()
        }
        env = _scene_values(g, tree, scene)
        own = g.node("GeometryNodeObjectInfo", "Self", transform_space="ORIGINAL")
        g.feed(own.inputs["Object"], g.node("GeometryNodeSelfObject", "Self").outputs[0])
        camera = g.node("GeometryNodeObjectInfo", "Camera", transform_space="ORIGINAL")
        g.feed(camera.inputs["Object"], gin.outputs["Camera"])
        to_world = own.outputs["Transform"]
        point = g.node("FunctionNodeTransformPoint", "P (world)")
        g.feed(point.inputs["Vector"], g.node("GeometryNodeInputPosition", "Position").outputs[0])
        g.feed(point.inputs["Transform"], to_world)
        P = point.outputs[0]
        turn = g.node("FunctionNodeTransformDirection", "face normal (world)")
        g.feed(turn.inputs["Direction"], g.node("GeometryNodeInputNormal", "Normal").outputs["Normal"])
        g.feed(turn.inputs["Transform"], to_world)
        face_normal = g.vec("NORMALIZE", turn.outputs[0], label="N (face)")
        on_faces = g.node("GeometryNodeFieldOnDomain", "face normals", domain="FACE", data_type="FLOAT_VECTOR")
        g.feed(on_faces.inputs[0], face_normal)
        vertex_normal = g.vec("NORMALIZE", on_faces.outputs[0], label="N (S14: mean of face normals)")
        V = g.vec("NORMALIZE", g.vec("SUBTRACT", camera.outputs["Location"], P), label="V")
        geometry = gin.outputs["Geometry"]
        for name, domain, data_type, value in (
            ("il_normal", "POINT", "FLOAT_VECTOR", vertex_normal),
            (
                "il_gouraud",
                "POINT",
                "FLOAT_COLOR",
                _intensity(g, GEOMETRY, env, m, P, vertex_normal, V, models, scene=scene),
            ),
            ("il_flat", "FACE", "FLOAT_COLOR", _intensity(g, GEOMETRY, env, m, P, face_normal, V, models, scene=scene)),
        ):
            store = g.node("GeometryNodeStoreNamedAttribute", name, domain=domain, data_type=data_type)
            g.feed(store.inputs["Geometry"], geometry)
            g.feed(store.inputs["Name"], name)
            g.feed(next(s for s in store.inputs if s.name == "Value" and s.enabled), value)
            geometry = store.outputs["Geometry"]
        g.feed(gout.inputs["Geometry"], geometry)

    name = named(MESH_SHADING, SHADER, scene=scene, models=models)
    return build_group(name, build, GEOMETRY, scene=scene.name, models=list(models))
