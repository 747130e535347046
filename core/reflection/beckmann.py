"""Cook-Torrance with the Beckmann distribution, as Cycles' Glossy BSDF (distribution Beckmann) computes it.

    D(m) = exp(-tan^2(theta_m) / alpha^2) / (pi alpha^2 cos^4(theta_m))     Walter et al. 2007, eq. 25
    Lambda(a) = (1 - 1.259 a + 0.396 a^2) / (3.535 a + 2.181 a^2) for a < 1.6, else 0,
        a = 1 / (alpha tan(theta)): Walter et al.'s rational fit of Smith's G1 (eq. 27) as 1/G1 - 1,
        the form and cut Cycles uses (bsdf_lambda_from_sqr_alpha_tan_n: 0 where alpha^2 tan^2 < 0.39)

with the shared parts (G, F, alpha = r^2, the edge cases) in microfacet.py. At F0 = 1 this is exactly
Cycles' Glossy BSDF, Beckmann, roughness r: the counterpart is exact.
"""

import math

import numpy as np

from .base import Counterpart, ReflectionModel, Showcase
from .microfacet import F0, ROUGHNESS, cook_torrance, cook_torrance_lobe, cook_torrance_nodes, visible_normals
from .mitsuba_bsdf import plugin
from .translate import beckmann_width

CUT = 0.39  # alpha^2 tan^2 below which Cycles takes Lambda = 0 (a > 1/sqrt(0.39) = 1.601)
C2_MIN = 1.0e-12  # the least cos^2(theta_m) in D: exp(-1/(C2_MIN alpha^2)) is 0 there anyway, in float32 too


def distribution(a2, NH):
    c2 = np.maximum(NH * NH, C2_MIN)
    return np.exp(-(1.0 - c2) / (c2 * a2)) / (np.pi * a2 * (c2 * c2))


def smith_lambda(x):
    a = 1.0 / np.sqrt(np.maximum(x, CUT))
    return np.where(x < CUT, 0.0, ((0.396 * a - 1.259) * a + 1.0) / ((2.181 * a + 3.535) * a))


def distribution_nodes(g, a2, NH):
    c2 = g.math("MAXIMUM", g.mul(NH, NH), C2_MIN, label="cos² θm")
    tail = g.math("EXPONENT", g.math("DIVIDE", g.math("SUBTRACT", c2, 1.0), g.mul(c2, a2)), label="exp(−tan² θm / α²)")
    return g.math("DIVIDE", tail, g.mul(g.mul(np.pi, a2), g.mul(c2, c2)), label="D Beckmann")


def smith_lambda_nodes(g, x):
    a = g.math("DIVIDE", 1.0, g.math("SQRT", g.math("MAXIMUM", x, CUT)), label="a = 1 / (α tan θ)")
    numerator = g.add(g.mul(g.add(g.mul(0.396, a), -1.259), a), 1.0)
    denominator = g.mul(g.add(g.mul(2.181, a), 3.535), a)
    rational = g.math("DIVIDE", numerator, denominator, label="Λ Beckmann (Walter's fit)")
    return g.mul(rational, g.math("SUBTRACT", 1.0, g.math("LESS_THAN", x, CUT)), label="0 where a > 1.6")


def numpy(d, colour, params):
    return cook_torrance(d, colour, params, distribution, smith_lambda)


def distribution_dr(dr, a2, NH):
    c2 = dr.maximum(NH * NH, C2_MIN)
    return dr.exp(-(1.0 - c2) / (c2 * a2)) / (np.pi * a2 * (c2 * c2))


def lambda_dr(dr, x):
    a = 1.0 / dr.sqrt(dr.maximum(x, CUT))
    return dr.select(x < CUT, 0.0, ((0.396 * a - 1.259) * a + 1.0) / ((2.181 * a + 3.535) * a))


def lobe(d, colour, params):
    """numpy's over Dr.Jit directions (mitsuba_bsdf.py)."""
    return cook_torrance_lobe(d, colour, params, distribution_dr, lambda_dr)


def exact_g1(dr, alpha, cos):
    """Smith's G1 of the Beckmann distribution itself (Walter et al. 2007, eq. 27 before its fit):
    2 / (1 + erf(a) + exp(-a^2) / (a sqrt(pi))), a = 1 / (alpha tan theta): the visible normals' own."""
    a = cos / (alpha * dr.safe_sqrt(1.0 - cos * cos))
    return 2.0 / (1.0 + dr.erf(a) + dr.exp(-a * a) / (a * math.sqrt(math.pi)))


SAMPLING = visible_normals("Beckmann", exact_g1)


def mitsuba(params, colour):
    """This BRDF exactly (the height-correlated G: not Mitsuba's roughconductor), written in Python."""
    return plugin("beckmann_height_correlated", lobe, colour, params, SAMPLING, "specular")


def nodes(g, d, colour, params):
    return cook_torrance_nodes(g, d, colour, params, distribution_nodes, smith_lambda_nodes)


MODEL = ReflectionModel(
    name="beckmann",
    term="specular",
    title="Cook-Torrance, Beckmann",
    source="Cook & Torrance 1982; Walter et al. 2007, eqs. 20, 25, 27; Heitz 2014, eq. 99",
    params=(ROUGHNESS, F0),
    numpy=numpy,
    nodes=nodes,
    mitsuba=mitsuba,
    showcase=Showcase(
        "Microfacet, Ward",
        ({"roughness": 0.3}, {"roughness": 0.7}),
        {"roughness": 0.4, "f0": 1.0},
        translate=(0.25, 0.4, 0.6),
    ),
    width=beckmann_width("Beckmann", rung=4),
    counterpart=Counterpart.glossy(
        "BECKMANN",
        lambda params: params["roughness"],
        "Cycles' Glossy BSDF, Beckmann, roughness r: exact at F0 = 1; below, it lacks Schlick's factor",
        exact=lambda params: params["f0"] == 1.0,  # the Glossy BSDF has no Fresnel: exact at F = 1 only
    ),
)
