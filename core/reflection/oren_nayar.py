"""Oren and Nayar's rough diffuse reflection as published: the qualitative model of Oren & Nayar 1994
("Generalization of Lambert's Reflectance Model", SIGGRAPH 94, eq. 30),

    f = rho / pi (A + B max(0, cos(phi_i - phi_o)) sin(alpha) tan(beta)),
    A = 1 - 0.5 s^2 / (s^2 + 0.33),  B = 0.45 s^2 / (s^2 + 0.09),  s = sigma,
    alpha = max(theta_i, theta_o),  beta = min(theta_i, theta_o),

sigma the standard deviation of the facets' slope angle, in radians. Written with dot products only:
the projections of L and V on the tangent plane give t = L.V - (N.L)(N.V) = cos(phi_i - phi_o)
sin(theta_i) sin(theta_o), and sin(alpha) tan(beta) = sin(theta_i) sin(theta_o) / cos(beta) with
cos(beta) = max(N.L, N.V), so the term pi f (N.L) is

    k_d O_d (A (N.L) + B max(0, t) (N.L) / max(N.L, N.V)).

Edge cases (docs/conventions.md): N.L <= 0 gives 0; N.V <= 0 (a smoothed normal turned from the
viewer) enters as N.V = 0, t keeping L.V, as Cycles clamps it: continuous across the horizon; L or V
along N leaves phi undefined, where t = 0 gives the limit 0 of the tan(beta) term; sigma = 0 is Lambert
exactly (A = 1, B = 0).
"""

import math

import numpy as np

from ..parameters import Param
from .base import Counterpart, ReflectionModel, Showcase, SphereRow
from .mitsuba_bsdf import COSINE, plugin

SIGMA = Param(
    "sigma",
    "Roughness σ",
    0.3,
    0.0,
    math.pi / 2,
    "Oren-Nayar's σ: the standard deviation of the facets' slope angle, in radians; 0 is Lambert",
    "ANGLE",
)


def coefficients(sigma):
    """A and B of the qualitative model (floats, arrays or intervals)."""
    s2 = sigma * sigma
    return 1.0 - 0.5 * s2 / (s2 + 0.33), 0.45 * s2 / (s2 + 0.09)


def cosines(d):
    """N.L and N.V clamped at 0, and t = L.V - (N.L)(N.V) = cos(phi_i - phi_o) sin(theta_i) sin(theta_o)."""
    nl, nv = np.maximum(d.NL, 0.0), np.maximum(d.NV, 0.0)
    return nl, nv, d.LV - nl * nv


def incidence_share(nl, nv):
    """(N.L) / max(N.L, N.V) = cos(theta_i) / cos(beta), in [0, 1]; 0 where both are 0 (no light)."""
    top = np.maximum(nl, nv)
    return np.clip(nl / np.where(top > 0.0, top, 1.0), 0.0, 1.0)


def numpy(d, colour, params):
    A, B = coefficients(params["sigma"])
    nl, nv, t = cosines(d)
    return colour * (A * nl + B * np.maximum(t, 0.0) * incidence_share(nl, nv))


def cosines_dr(d):
    """cosines() and incidence_share() over Dr.Jit directions (mitsuba_bsdf.py)."""
    dr = d.dr
    nl, nv = dr.maximum(d.NL, 0.0), dr.maximum(d.NV, 0.0)
    top = dr.maximum(nl, nv)
    return nl, nv, d.LV - nl * nv, dr.clip(nl / dr.select(top > 0.0, top, 1.0), 0.0, 1.0)


def lobe(d, colour, params):
    """numpy's over Dr.Jit directions."""
    A, B = coefficients(params["sigma"])
    nl, _, t, share = cosines_dr(d)
    return colour * (A * nl + B * d.dr.maximum(t, 0.0) * share)


def mitsuba(params, colour):
    """This BRDF exactly, as a Mitsuba BSDF written in Python; drawn cosine-weighted, its weight is
    A + B max(0, t) / max(N.L, N.V), at most A + B / N.V."""
    return plugin("oren_nayar_qualitative", lobe, colour, params, COSINE, "diffuse")


def coefficient_nodes(g, sigma):
    s2 = g.mul(sigma, sigma, label="σ²")
    A = g.math("SUBTRACT", 1.0, g.math("DIVIDE", g.mul(0.5, s2), g.add(s2, 0.33)), label="A")
    B = g.math("DIVIDE", g.mul(0.45, s2), g.add(s2, 0.09), label="B")
    return A, B


def cosine_nodes(g, d):
    nl = g.math("MAXIMUM", d.NL, 0.0, label="max(N·L, 0)")
    nv = g.math("MAXIMUM", d.NV, 0.0, label="max(N·V, 0)")
    return nl, nv, g.math("SUBTRACT", d.LV, g.mul(nl, nv), label="t = L·V − (N·L)(N·V)")


def incidence_share_nodes(g, nl, nv):
    """The node Divide gives 0 for 0 / 0, as the numpy form does."""
    return g.math("DIVIDE", nl, g.math("MAXIMUM", nl, nv), clamp=True, label="N·L / max(N·L, N·V)")


def nodes(g, d, colour, params):
    A, B = coefficient_nodes(g, params["sigma"])
    nl, nv, t = cosine_nodes(g, d)
    backscatter = g.mul(g.mul(B, g.math("MAXIMUM", t, 0.0)), incidence_share_nodes(g, nl, nv))
    return g.scale(colour, g.add(g.mul(A, nl), backscatter, label="A N·L + B max(0, t) N·L / cos β"), label="k_d O_d")


def cycles_roughness(params) -> dict:
    """Cycles' roughness r whose Fujii single scattering A' (1 + r t / cos beta) has this model's
    backscatter shape A (1 + (B / A) t / cos beta): r = B / A (below 0.9 for every sigma)."""
    A, B = coefficients(params["sigma"])
    return {"Roughness": B / A}


# The light just above the eye: every limb is lit, and seen, at grazing angles, where Lambert's N.L
# darkens to 0 and the rough spheres' backscatter keeps them bright: the flat full moon. (A light
# grazing from the side, 90 degrees from the view, has t < 0 on all it lights: A x Lambert, no flattening.)
GRAZING_LIGHT = (0.0, 1.0, 10.0)  # the slides' frame: x right, y up, z towards the viewer (the eye at z = 10)

MODEL = ReflectionModel(
    name="oren-nayar",
    term="diffuse",
    title="Oren-Nayar (σ)",
    source="Oren & Nayar 1994, eq. 30",
    params=(SIGMA,),
    numpy=numpy,
    nodes=nodes,
    mitsuba=mitsuba,
    showcase=Showcase("Diffuse", ({"sigma": 0.3}, {"sigma": 1.2}), {"sigma": 0.6}),
    counterpart=Counterpart(
        "ShaderNodeBsdfDiffuse",
        ("diffuse",),
        cycles_roughness,
        note="Cycles' Diffuse BSDF at r = B / A: the same backscatter shape, energy normalised, plus"
        " multiple scattering and Fujii's darkening where t < 0",
        twin=lambda params: ("oren-nayar-cycles", {"diffuse_roughness": cycles_roughness(params)["Roughness"]}),
    ),
    presets=(
        SphereRow(
            "oren-nayar",
            "Oren & Nayar 1994",
            "Oren-Nayar, σ varies",
            "Oren-Nayar 1994: σ = 0 (Lambert) / 0.3 / 0.6, the light above the eye grazing the limbs: rough is flat",
            tuple({"ka": 0.1, "kd": 0.8, "ks": 0.0, "diffuse": "oren-nayar", "sigma": s} for s in (0.0, 0.3, 0.6)),
            terms=("ambient", "diffuse"),
            light_at=GRAZING_LIGHT,
            deck_after="blinn-vs-phong",
        ),
    ),
)
