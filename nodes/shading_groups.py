"""The illumination model per shading: the material's group, and the geometry nodes group that shades
polygon meshes per vertex and per face.

    material:  [shading group] (k_a ... k_i, the models' parameters) -> Emission -> Output
    IL Per-Pixel Shading:  Geometry + scene settings (drivers) -> [IL Lights] -> fog -> clamp
    IL Phong / Gouraud / Flat Shading (S13-S15):  the same for polygon meshes, reading what IL Mesh
        Shading stored
    IL Mesh Shading (geometry nodes):  the model at each vertex (Gouraud, S14) and each face centre
        (flat, S13), and the S14 vertex normals, stored as attributes the shader interpolates

The lights come from the scene's light rig (nodes/light_groups.py), one per pair of models and tree type.
"""

from __future__ import annotations

import bpy

from ..core import parameters
from . import drivers, formulas
from .graph import Graph, add_param_socket, add_socket, group_io
from .light_groups import LIGHTS, SWITCHES, TERM_COLOURS, lights_group, model_params
from .sphere_group import shaded_sphere
from .trees import DEFAULT_MODELS, GEOMETRY, SHADER, Models, build_group, current, named

MESH_SHADING = "IL Mesh Shading"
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


def shading_group_key(shading: str, shape: str, exact: bool = False) -> str:
    """Which shading group a material needs: per-pixel shading of a polygon mesh interpolates S14 normals,
    of an `exact` sphere (on its proxy) intersects the sphere."""
    if shading != "per-pixel":
        return shading
    return "per-pixel-mesh" if shape == "mesh" else "per-pixel-sphere" if exact else shading


def shading_of(key: str) -> str:
    """The shading (S13-S15) a shading group key stands for."""
    return "per-pixel" if key.startswith("per-pixel") else key


def material_params(models: Models) -> dict[str, parameters.Param]:
    """What a material of these models holds: the slides' coefficients, then the models' parameters."""
    return {**parameters.MATERIAL, **model_params(models)}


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


def _attribute(g: Graph, name: str, output: str):
    node = g.node("ShaderNodeAttribute", name, attribute_type="GEOMETRY", attribute_name=name)
    return node.outputs[output]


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
        gin, gout = group_io(tree)
        m = {key: gin.outputs[p.label] for key, p in params.items()}
        env = _scene_values(g, tree, scene)
        depth = None
        if shading == "per-pixel-sphere":
            hit = shaded_sphere(g, tree, scene)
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
        gin, gout = group_io(tree)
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
