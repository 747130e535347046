"""Materials specialised to one render: the local model with every value a constant.

The live groups (nodes/light_groups.py, nodes/shading_groups.py) keep every term, switch and light
as sockets so a student can edit them; a render of a fixed scene does not need that. Here the same
formulas (nodes/formulas.py) get constants, which fold: a term switched off or with a zero
coefficient, fog or attenuation disabled, saturation off, and a light that cannot reach the
material's objects produce no nodes at all.
"""

from __future__ import annotations

import math

import bpy

from ..core import parameters, reflection
from ..core.fold import ZERO, unit
from ..core.scene import Light, Object, Scene
from . import formulas, sphere
from .graph import Graph, arrange, new_material
from .sphere_group import exact_sphere


def reaches(light: Light, objects: list[Object]) -> bool:
    """Whether `light` can add anything to these objects: it has intensity, and for a spot, some object's
    bounding sphere reaches into its cone."""
    if max(light.color) <= 0.0:
        return False
    if light.type != "spot":
        return True
    axis = unit(light.direction)
    for ob in objects:
        radius = ob.radius if ob.shape != "plane" else ob.size / math.sqrt(2.0)
        to = [c - p for c, p in zip(ob.center, light.location, strict=True)]
        dist = math.sqrt(sum(x * x for x in to))
        if dist <= radius:
            return True
        angle = math.acos(max(-1.0, min(1.0, sum(a * b for a, b in zip(axis, to, strict=True)) / dist)))
        if angle - math.asin(radius / dist) < light.spot_angle:
            return True
    return False


INLINE_LIGHTS = 16  # past this, a material keeps the compact live groups: Blender adds nodes in O(n) each


def worthwhile(desc: Scene, key: str) -> bool:
    """Whether to specialise material `key`: inlining every light costs build time per node."""
    users = [ob for ob in desc.objects if ob.material == key]
    return sum(reaches(li, users) for li in desc.lights) <= INLINE_LIGHTS


def constant_material(name: str, desc: Scene, key: str, exact: Object | None = None) -> bpy.types.Material:
    """The material `key` of `desc` as one constant graph: Geometry -> local model -> Emission; with
    `exact`, this copy shows that sphere object exactly on its proxy (nodes/sphere.py)."""
    m = desc.materials[key]
    users = [ob for ob in desc.objects if ob.material == key] if exact is None else [exact]
    o = desc.options
    mat = new_material(name)
    mat.cycles.emission_sampling = "NONE"
    tree = mat.node_tree
    g = Graph(tree)
    if exact is None:
        geometry = g.node("ShaderNodeNewGeometry", "Geometry")
        P, N, V = geometry.outputs["Position"], geometry.outputs["Normal"], geometry.outputs["Incoming"]
    else:
        centre = tuple(float(x) for x in exact.center)
        view = sphere.constant_view(desc.camera)
        hit = exact_sphere(g, view, centre, sphere.camera_point(desc.camera, centre), float(exact.radius))
        P, N, V = hit.P, hit.N, hit.V
    env = {t: float(getattr(o, t)) for t in parameters.TERMS}
    env["ambient_light"] = tuple(desc.ambient)
    values = {**{k: getattr(m, k) for k in parameters.MATERIAL}, **m.params}
    coefficients = {k: tuple(v) if isinstance(v, tuple | list) else float(v) for k, v in values.items()}
    models = {t: reflection.MODELS[getattr(m, t)] for t in reflection.TERMS}
    lights = [li for li in desc.lights if reaches(li, users)]

    def light_sum(colours):
        total = ZERO
        for li in lights:
            src = {
                "position": tuple(li.location),
                "direction": unit(li.direction),
                "color": tuple(li.color),
                "power": 1.0,
                "spot_size": 2.0 * li.spot_angle,
                **{k: getattr(li, k) for k in parameters.LIGHT},
            }
            contribution = formulas.light(g, li.type, P, N, V, models, colours, coefficients, env, src)
            total = g.vadd(total, contribution, label="Σ lights")
        return total

    I = formulas.local_intensity(g, env, coefficients, P, light_sum)
    f = desc.fog
    if f.enabled:
        depth = g.node("ShaderNodeCameraData", "Camera Data").outputs["View Z Depth"] if exact is None else hit.Z
        I = formulas.fog(g, I, depth, f.z_a, f.z_b, f.s_a, f.s_b, tuple(f.color), 1.0)
    if o.saturation == "clamp":
        I = formulas.clamp01(g, I, 1.0)
    if exact is None:
        emission = g.node("ShaderNodeEmission", "Emission")
        g.feed(emission.inputs["Color"], I)
        g.feed(emission.inputs["Strength"], 1.0)
        g.feed(g.node("ShaderNodeOutputMaterial", "Output").inputs["Surface"], emission.outputs[0])
    else:
        sphere.output(g, I, hit)
    arrange(tree)
    return mat
