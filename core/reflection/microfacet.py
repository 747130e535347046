"""Cook-Torrance microfacet reflection as Cycles' Glossy BSDF computes it (read in
intern/cycles/kernel/closure/bsdf_microfacet.h, `bsdf_microfacet_eval`; rendered alike on Blender 4.2,
5.0 and 5.3): the parts beckmann.py and ggx.py share; each of them gives its distribution D and its
Smith Lambda, in numpy and as nodes.

    f = D G F / (4 (N.L)(N.V))                        Walter et al. 2007, eq. 20
    G = 1 / (1 + Lambda(L) + Lambda(V))               height-correlated Smith, Heitz 2014, eq. 99
    F = F0 + (1 - F0) (1 - V.H)^5                     Schlick 1994; F0 = 1 is F = 1 ("Fresnel none")
    alpha = r^2                                       Cycles' roughness input r, squared as Cycles does

Under the convention I = I_L pi f (N.L) the term is k_s O_s pi D G F / (4 N.V): N.L cancels, as it
does in Cycles' eval (D / cos_NI x 0.25 x G, cos_NI being N.V). The edge cases, decided once for
numpy and nodes (docs/conventions.md):
- N.L <= 0 or N.V <= 0: 0, as Cycles (it returns 0 for a light below the shading normal and for a
  viewer below it).
- alpha^2 <= ALPHA2_MIN (r <= 0.0038): 0. Below that threshold Cycles' closure has no evaluation
  (bsdf_microfacet_eval_flag): it is a mirror's delta lobe, only sampled, and a mirror ray never hits
  a point light of radius 0, so it reflects nothing of the slides' lights.
- N.L and N.V enter Lambda and 1/(4 N.V) as at least COS_MIN: their limit there is finite (G / N.V
  tends to 2 / alpha for GGX as N.V -> 0), and float32's 1 / cos^2 stays finite.
- N.H and V.H are clamped to [0, 1] (core/reflection/directions.py), so (1 - V.H)^5 never sees a
  negative base.
"""

from __future__ import annotations

import math

import numpy as np

from ..fold import ZERO, is_constant
from ..parameters import Param
from .mitsuba_bsdf import Sampling, half_vector_pdf, reflected

ROUGHNESS = Param(
    "roughness",
    "Roughness r",
    0.4,
    0.0,
    1.0,
    "Microfacet roughness r, Cycles' Roughness input: alpha = r^2 (Beckmann, GGX)",
    "FACTOR",
)
F0 = Param(
    "f0",
    "Fresnel F0",
    1.0,
    0.0,
    1.0,
    "Schlick's reflectance at normal incidence F0; 1 is no Fresnel (F = 1, Cycles' Glossy BSDF)",
    "FACTOR",
)
ALPHA2_MIN = 2.0e-10  # Cycles' BSDF_ROUGHNESS_SQ_THRESH on alpha_x alpha_y: below it, a delta lobe
COS_MIN = 1.0e-6  # the least N.L and N.V entering Lambda and 1 / (4 N.V)


def alpha2(r):
    """alpha^2 = (r^2)^2, in Cycles' order (alpha = sqr(r), then alpha_x alpha_y)."""
    return (r * r) * (r * r)


def smith_argument(a2, cos):
    """alpha^2 tan^2(theta) of a direction at cos(theta) to N, as Cycles' bsdf_lambda: a2 max(1/cos^2 - 1, 0)."""
    c = np.maximum(cos, COS_MIN)
    return a2 * np.maximum(1.0 / (c * c) - 1.0, 0.0)


def schlick(f0, VH):
    s = np.maximum(1.0 - VH, 0.0)
    return f0 + (1.0 - f0) * ((s * s) * (s * s) * s)


def cook_torrance(d, colour, params, D, Lambda):
    """k_s O_s pi D G F / (4 N.V) on the lit and seen side; D(a2, N.H) and Lambda(alpha^2 tan^2) are numpy."""
    exact_a2 = alpha2(params["roughness"])
    a2 = np.maximum(exact_a2, ALPHA2_MIN)
    G = 1.0 / (1.0 + Lambda(smith_argument(a2, d.NL)) + Lambda(smith_argument(a2, d.NV)))
    lobe = np.pi * D(a2, d.NH) * G * schlick(params["f0"], d.VH) / (4.0 * np.maximum(d.NV, COS_MIN))
    return colour * (lobe * (d.lit * d.seen * (exact_a2 > ALPHA2_MIN)))


# -- the same over Dr.Jit directions (mitsuba_bsdf.py), and its sampling ---------------------------------


def cook_torrance_lobe(d, colour, params, D, Lambda):
    """cook_torrance over Dr.Jit directions: D(dr, a2, N.H) and Lambda(dr, x) are Dr.Jit's."""
    dr = d.dr
    exact_a2 = alpha2(params["roughness"])
    if exact_a2 <= ALPHA2_MIN:  # a delta lobe: 0 under the slides' lights
        return colour * 0.0
    a2 = max(exact_a2, ALPHA2_MIN)

    def argument(cos):
        c = dr.maximum(cos, COS_MIN)
        return a2 * dr.maximum(1.0 / (c * c) - 1.0, 0.0)

    G = 1.0 / (1.0 + Lambda(dr, argument(d.NL)) + Lambda(dr, argument(d.NV)))
    s = dr.maximum(1.0 - d.VH, 0.0)
    f0 = params["f0"]
    F = f0 + (1.0 - f0) * ((s * s) * (s * s) * s)
    lobe = math.pi * D(dr, a2, d.NH) * G * F / (4.0 * dr.maximum(d.NV, COS_MIN))
    return colour * (lobe * (d.lit * d.seen))


def visible_normals(kind: str, smith_g1=None):
    """The Sampling of Heitz & d'Eon's (2014) visible normals of Mitsuba's distribution `kind` ("GGX",
    "Beckmann") at alpha = r^2: m drawn with density G1(V) max(V.m, 0) D(m) / (N.V), wo its reflection,
    so that the weight is F G / G1(V) <= 1. `smith_g1(dr, alpha, N.V)`: the exact G1 that normalises the
    draws, where Mitsuba's pdf takes an approximation (Beckmann's rational fit, up to 0.35 % off)."""

    def distribution(params):
        import mitsuba as mi

        alpha = max(math.sqrt(alpha2(params["roughness"])), math.sqrt(ALPHA2_MIN))
        return mi.MicrofacetDistribution(getattr(mi.MicrofacetType, kind), alpha, True)

    def draw(wi, u, params):
        m, _ = distribution(params).sample(wi, u)
        return reflected(wi, m)

    def density(d, params):
        dr, D = d.dr, distribution(params)
        if smith_g1 is None:
            visible = D.pdf(d.wi, d.H)
        else:
            g1 = smith_g1(dr, D.alpha(), d.NV)
            visible = D.eval(d.H) * dr.maximum(dr.dot(d.wi, d.H), 0.0) * g1 / dr.maximum(d.NV, COS_MIN)
        return half_vector_pdf(dr, visible, d.VH)

    return Sampling(draw, density)


# -- the same as nodes (nodes/graph.py's builder; constants fold) -------------------------------------


def smith_argument_nodes(g, a2, cos, name: str):
    c = g.math("MAXIMUM", cos, COS_MIN, label=f"{name} ≥ {COS_MIN:g}")
    inverse = g.math("DIVIDE", 1.0, g.mul(c, c), label=f"1/{name}²")
    return g.mul(a2, g.math("MAXIMUM", g.math("SUBTRACT", inverse, 1.0), 0.0), label=f"α² tan² ({name})")


def schlick_nodes(g, f0, VH):
    s = g.math("MAXIMUM", g.math("SUBTRACT", 1.0, VH), 0.0, label="1 − V·H")
    s2 = g.mul(s, s)
    s5 = g.mul(g.mul(s2, s2), s, label="(1 − V·H)⁵")
    return g.add(f0, g.mul(g.math("SUBTRACT", 1.0, f0), s5), label="F (Schlick)")


def cook_torrance_nodes(g, d, colour, params, D, Lambda):
    """The same as nodes: D(g, a2, N.H) and Lambda(g, x) build their own. Roughness at or below the delta
    threshold, as a constant, emits no nodes."""
    alpha = g.mul(params["roughness"], params["roughness"], label="α = r²")
    exact_a2 = g.mul(alpha, alpha, label="α²")
    rough = g.math("GREATER_THAN", exact_a2, ALPHA2_MIN, label="not a delta lobe")
    if is_constant(rough, 0.0):
        return ZERO
    a2 = g.math("MAXIMUM", exact_a2, ALPHA2_MIN)
    light, view = (Lambda(g, smith_argument_nodes(g, a2, c, name)) for c, name in ((d.NL, "N·L"), (d.NV, "N·V")))
    lambdas = g.add(light, view)
    G = g.math("DIVIDE", 1.0, g.add(1.0, lambdas), label="G = 1 / (1 + Λ(L) + Λ(V))")
    nv4 = g.mul(4.0, g.math("MAXIMUM", d.NV, COS_MIN), label="4 N·V")
    lobe = g.math("DIVIDE", g.mul(g.mul(g.mul(math.pi, D(g, a2, d.NH)), G), schlick_nodes(g, params["f0"], d.VH)), nv4)
    on = g.mul(g.mul(d.lit, d.seen, label="lit and seen"), rough)
    return g.scale(colour, g.mul(lobe, on), label="k_s O_s π D G F / (4 N·V)")
