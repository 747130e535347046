"""Term-matched Cycles materials and lights: BSDFs and light node trees whose unshadowed direct
lighting equals the slides' terms, so a comparison shows only what ray tracing adds.

Conventions measured on Cycles (tests/test_cycles.py checks them to 1e-5):
- A Diffuse BSDF of colour rho lit by a point or spot light of power P at distance d gives radiance
  rho P cos(theta) / (4 pi^2 d^2). The light's node tree multiplies P by 4 pi^2 d^2 (Light Falloff's
  Constant output is strength x d^2) and by f_at(d) rebuilt from the ray length, so the result is
  the slides' f_at I_L k_d O_d (N.L) with P = I_L.
- A sun of strength S gives rho S cos(theta) / pi: its tree multiplies by pi.
- Blender's spot cone with blend 0 is Warn's cut-off at gamma = size / 2; the tree adds (-L.D)^p.
- Each term is its reflection model's counterpart BSDF (core/reflection: Lambert's is the Diffuse
  BSDF, exact; Phong's a Beckmann Glossy BSDF, the microfacet lobe its n corresponds to, energy
  normalised, so it differs from (R.V)^n in height and shape: that difference is what it shows),
  of colour k_d O_d or k_s O_s.
- k_r and k_t (S18) add a perfect mirror (Glossy, roughness 0) and a perfect refraction at index
  ior, weighted as the Whitted tracer weights its reflection and refraction rays.
- Ambient (with k_i) is an emission that only some rays see, as the path says (`Ambient`, docs/cycles.md
  "Ambient"): the slides' constant I_a k_a O_d seen by camera rays alone (`cycles-matched`: a local term,
  not a light) or also by S18's mirror and refraction rays (`cycles-whitted`: Trace returns the point's
  local illumination), or occluded: the same times Cycles' ambient occlusion, which equals a uniform
  world of radiance I_a reflected with albedo k_a O_d (cosine-weighted visible fraction), seen by every
  ray but a diffuse one (`cycles`: ambient already stands for inter-reflected light, and gathering it
  again would count it twice).

All values are constants taken from the scene description: these graphs are built per render.
"""

from __future__ import annotations

import math
from enum import StrEnum

import bpy

from ..core import reflection
from ..core.fold import ONE, ZERO, is_constant, unit
from ..core.illumination import AO_DISTANCE
from ..core.reflection import TERMS
from ..core.reflection.base import ReflectionModel
from ..core.scene import Light, Material, Options
from .formulas import attenuation, checker
from .graph import Graph, arrange, new_material

POINT_FACTOR = 4.0 * math.pi**2  # undoes Cycles' 1/(4 pi) radiant intensity and the BSDF's 1/pi
SUN_FACTOR = math.pi  # undoes the BSDF's 1/pi


class Ambient(StrEnum):
    """What the ambient emission (I_a k_a O_d, and k_i with it) is, and which rays see it."""

    LOCAL = "local"  # the slides' local term of the pixel (S3): camera rays only
    TRACED = "traced"  # also what S18's Trace returns: camera rays, and singular (mirror, refraction) rays
    OCCLUDED = "occluded"  # times ambient occlusion, a uniform world reflected: every ray but a diffuse one


def bsdf_material(
    name: str,
    m: Material,
    ambient,
    options: Options,
    kind: Ambient,
    compensate: Light | None = None,
    traced_bounces: int = 0,
) -> bpy.types.Material:
    """Diffuse + Glossy + ambient and intrinsic emission, each omitted when its term is off or zero.

    `compensate` is for engines without light node trees (EEVEE): each lobe is lit in white, turned into
    a colour (Shader to RGB, EEVEE only) and scaled by its colour times what the light's tree would
    apply (4 pi^2 d^2 f_at (-L.D)^p, or pi for a sun), exact for that one light. (Scaling the BSDF
    colours instead does not work: EEVEE clamps them to 1.) `traced_bounces`: for TRACED ambient, the
    render's bounce limit (S18's depth - 1)."""
    mat = new_material(name)
    tree = mat.node_tree
    g = Graph(tree)
    Od = tuple(m.Od)
    if m.checker > 0:
        geometry = g.node("ShaderNodeNewGeometry", "Geometry")
        Od = checker(g, geometry.outputs["Position"], tuple(m.Od), tuple(m.Od2), m.checker)
    shaders, lit = [], ZERO
    gain = None if compensate is None else _light_gain(g, compensate, options)

    def lobe(node, colour):
        nonlocal lit
        socket = node.inputs.get("Color") or node.inputs["Base Color"]  # the Principled BSDF's is its Base Color
        if gain is None:
            g.feed(socket, colour)
            shaders.append(node.outputs[0])
            return
        g.feed(socket, ONE)
        as_colour = g.node("ShaderNodeShaderToRGB", "lit in white")
        g.feed(as_colour.inputs[0], node.outputs[0])
        lit = g.vadd(lit, g.vmul(as_colour.outputs["Color"], g.scale(colour, gain)), label="lobe x colour x gain")

    colours = {"diffuse": g.scale(Od, m.kd), "specular": tuple(m.ks * c for c in m.Os)}
    for term in TERMS:
        if getattr(options, term) and not is_constant(colours[term], ZERO):
            lobe(counterpart(g, reflection.MODELS[getattr(m, term)], m.params), colours[term])
    if m.kr > 0:  # S18: + Trace(reflect ray) x K_s, a perfect mirror
        mirror = g.node("ShaderNodeBsdfGlossy", "k_r mirror (S18)")
        mirror.distribution = "SHARP" if "SHARP" in _enum(mirror, "distribution") else "BECKMANN"
        g.feed(mirror.inputs["Color"], (m.kr,) * 3)
        g.feed(mirror.inputs["Roughness"], 0.0)
        shaders.append(mirror.outputs[0])
    if m.kt > 0:  # S18: + Trace(refract ray) x K_t, Snell's law at the index ior
        glass = g.node("ShaderNodeBsdfRefraction", "k_t refraction (S18)")
        glass.distribution = "SHARP" if "SHARP" in _enum(glass, "distribution") else "BECKMANN"
        g.feed(glass.inputs["Color"], (m.kt,) * 3)
        g.feed(glass.inputs["Roughness"], 0.0)
        g.feed(glass.inputs["IOR"], m.ior)
        shaders.append(glass.outputs[0])
    glow = lit
    if options.ambient and m.ka > 0:
        ambient_term = g.scale(g.vmul(tuple(ambient), Od), m.ka, label="I_a k_a O_d (S3)")
        if kind == Ambient.OCCLUDED:
            ao = g.node("ShaderNodeAmbientOcclusion", "occlusion", samples=1, only_local=False)  # 1 ray a sample
            g.feed(ao.inputs["Distance"], AO_DISTANCE)
            ambient_term = g.scale(ambient_term, ao.outputs["AO"], label="occluded ambient")
        glow = g.vadd(glow, ambient_term)
    if options.intrinsic and m.ki > 0:
        glow = g.vadd(glow, g.scale(ONE, m.ki), label="k_i (S2)")
    if not is_constant(glow, ZERO):
        emission = g.node("ShaderNodeEmission", "ambient + intrinsic (+ lit lobes)")
        g.feed(emission.inputs["Color"], glow)
        g.feed(emission.inputs["Strength"], _seen(g, kind, traced_bounces))
        shaders.append(emission.outputs[0])
    surface = shaders[0] if shaders else None
    for extra in shaders[1:]:
        add = g.node("ShaderNodeAddShader", "+")
        g.feed(add.inputs[0], surface)
        g.feed(add.inputs[1], extra)
        surface = add.outputs[0]
    output = g.node("ShaderNodeOutputMaterial", "Output")
    if surface is not None:
        g.feed(output.inputs["Surface"], surface)
    else:  # every term off: black, and nothing to sample
        black = g.node("ShaderNodeEmission", "black")
        g.feed(black.inputs["Strength"], 0.0)
        g.feed(output.inputs["Surface"], black.outputs[0])
    mat.cycles.emission_sampling = "NONE"  # ambient emission is a term of the surface, not a light
    arrange(tree)
    return mat


def counterpart(g: Graph, model: ReflectionModel, params: dict) -> bpy.types.Node:
    """The BSDF node standing for `model` (its colour fed by the caller)."""
    c = model.counterpart
    exact = c.is_exact(params, bpy.app.version)
    node = g.node(c.node, f"{model.title} ({'exact' if exact else 'closest lobe'})", **c.settings)
    for name, value in c.inputs(params).items():
        if name not in node.inputs and not exact:  # this Blender's node lacks it (4.2's Principled: Diffuse Roughness)
            continue
        g.feed(node.inputs[name], value)
    return node


def _seen(g: Graph, kind: Ambient, traced_bounces: int):
    """1 for the rays that see the ambient emission, else 0 (`Ambient`)."""
    path = g.node("ShaderNodeLightPath", "Light Path")
    if kind == Ambient.OCCLUDED:  # ambient stands for light already inter-reflected: not gathered again
        return g.math("SUBTRACT", 1.0, path.outputs["Is Diffuse Ray"], label="not a diffuse ray")
    camera = path.outputs["Is Camera Ray"]
    if kind == Ambient.LOCAL:
        return camera
    # Cycles adds the emission where a ray beyond its last bounce lands (Ray Depth traced_bounces + 1),
    # a level that S18, which stops at its depth, never shades.
    within = g.math("LESS_THAN", path.outputs["Ray Depth"], traced_bounces + 0.5, label="a level S18 traces")
    singular = g.mul(path.outputs["Is Singular Ray"], within, label="mirror or refraction ray")
    return g.math("ADD", camera, singular, label="camera or S18's ray")  # the flags never overlap


def _light_gain(g: Graph, light: Light, options: Options):
    """The factor a light's node tree would apply, computed at the shading point instead."""
    if light.type == "directional":
        return SUN_FACTOR
    position = g.node("ShaderNodeNewGeometry", "Geometry").outputs["Position"]
    d = g.vec("DISTANCE", position, tuple(light.location), label="d")
    gain = g.mul(POINT_FACTOR, g.mul(d, d), label="4 pi² d²")
    if options.attenuation:
        gain = g.mul(gain, attenuation(g, d, light.c1, light.c2, light.c3))
    if light.type == "spot" and light.spot_exponent != 0.0:
        towards = g.vec("NORMALIZE", g.vec("SUBTRACT", position, tuple(light.location)), label="-L")
        cos_angle = g.vec("DOT_PRODUCT", towards, unit(light.direction), label="-L·D")
        gain = g.mul(gain, g.math("POWER", g.math("MAXIMUM", cos_angle, 0.0), light.spot_exponent))
    return gain


def light_tree(data: bpy.types.Light, light: Light, options: Options) -> None:
    """The light's node tree: strength = I_L x (4 pi^2 d^2 f_at(d) (-L.D)^p for point and spot, pi for sun)."""
    data.use_nodes = True
    tree = data.node_tree
    tree.nodes.clear()
    g = Graph(tree)
    if light.type == "directional":
        strength = SUN_FACTOR
    else:
        falloff = g.node("ShaderNodeLightFalloff", "undo 1/d²")
        g.feed(falloff.inputs["Strength"], POINT_FACTOR)
        g.feed(falloff.inputs["Smooth"], 0.0)
        strength = falloff.outputs["Constant"]
        if options.attenuation:
            d = g.node("ShaderNodeLightPath", "Light Path").outputs["Ray Length"]
            strength = g.mul(strength, attenuation(g, d, light.c1, light.c2, light.c3))
        if light.type == "spot" and light.spot_exponent != 0.0:
            incoming = g.node("ShaderNodeNewGeometry", "Geometry").outputs["Incoming"]
            axis = unit(light.direction)  # in a light's shader, Incoming points from the light to the point
            cos_angle = g.vec("DOT_PRODUCT", incoming, axis, label="-L·D")
            warn = g.math("POWER", g.math("MAXIMUM", cos_angle, 0.0), light.spot_exponent, label="(-L·D)^p")
            strength = g.mul(strength, warn)
    emission = g.node("ShaderNodeEmission", "Emission")
    g.feed(emission.inputs["Color"], (1.0, 1.0, 1.0))
    g.feed(emission.inputs["Strength"], strength)
    output = g.node("ShaderNodeOutputLight", "Light Output")
    g.feed(output.inputs["Surface"], emission.outputs[0])
    arrange(tree)


def _enum(node, prop: str) -> set[str]:
    return {item.identifier for item in node.bl_rna.properties[prop].enum_items}
