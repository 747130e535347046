"""Cook-Torrance with the GGX (Trowbridge-Reitz) distribution, as Cycles' Glossy BSDF (distribution GGX)
computes it.

    D(m) = alpha^2 / (pi cos^4(theta_m) (alpha^2 + tan^2(theta_m))^2)     Walter et al. 2007, eq. 33
         = alpha^2 / (pi (1 - cos^2 + alpha^2 cos^2)^2)                  (Cycles' form)
    Lambda = (sqrt(1 + alpha^2 tan^2(theta)) - 1) / 2                    Heitz 2014, eq. 72

with the shared parts (G, F, alpha = r^2, the edge cases) in microfacet.py. At F0 = 1 this is exactly
Cycles' Glossy BSDF, GGX (not Multiscatter GGX, which adds energy), roughness r: the counterpart is exact.

The preset `ggx-vs-beckmann` shows what Walter et al. 2007 introduced GGX for: its tails. At the same
alpha both distributions peak at 1 / (pi alpha^2), but Beckmann's falls as exp(-tan^2 / alpha^2) and
GGX's as tan^-4, a glow around the highlight that Beckmann (and Phong) lack.
"""

import numpy as np

from .base import Counterpart, ReflectionModel, Showcase, SphereRow
from .microfacet import F0, ROUGHNESS, cook_torrance, cook_torrance_lobe, cook_torrance_nodes, visible_normals
from .mitsuba_bsdf import plugin
from .translate import ggx_alpha, ggx_width, roughness


def distribution(a2, NH):
    c2 = NH * NH
    t = 1.0 - c2 + a2 * c2  # at least a2 c2 + (1 - c2) > 0: no clamp needed
    return a2 / (np.pi * (t * t))


def smith_lambda(x):
    return 0.5 * (np.sqrt(1.0 + x) - 1.0)


def distribution_nodes(g, a2, NH):
    c2 = g.mul(NH, NH, label="cos² θm")
    t = g.add(g.math("SUBTRACT", 1.0, c2), g.mul(a2, c2))
    return g.math("DIVIDE", a2, g.mul(np.pi, g.mul(t, t)), label="D GGX")


def smith_lambda_nodes(g, x):
    return g.mul(0.5, g.math("SUBTRACT", g.math("SQRT", g.add(1.0, x)), 1.0), label="Λ GGX")


def numpy(d, colour, params):
    return cook_torrance(d, colour, params, distribution, smith_lambda)


def lambda_dr(dr, x):
    return 0.5 * (dr.sqrt(1.0 + x) - 1.0)


def lobe(d, colour, params):
    """numpy's over Dr.Jit directions (mitsuba_bsdf.py); `distribution` reads the same there."""
    return cook_torrance_lobe(d, colour, params, lambda dr, a2, NH: distribution(a2, NH), lambda_dr)


SAMPLING = visible_normals("GGX")


def mitsuba(params, colour):
    """This BRDF exactly (the height-correlated G: not Mitsuba's roughconductor), written in Python."""
    return plugin("ggx_height_correlated", lobe, colour, params, SAMPLING, "specular")


def nodes(g, d, colour, params):
    return cook_torrance_nodes(g, d, colour, params, distribution_nodes, smith_lambda_nodes)


# GGX at the same alpha, and at the alpha of Beckmann's half-maximum width (translate.ggx_alpha).
TAIL_R = 0.6  # sharper lobes turn the spheres' tessellated normals into more than 1.5e-3 (tests/test_nodes.py)
SAME_CORE_R = roughness(ggx_alpha(TAIL_R**2))

MODEL = ReflectionModel(
    name="ggx",
    term="specular",
    title="Cook-Torrance, GGX",
    source="Walter et al. 2007, eqs. 20, 33; Heitz 2014, eqs. 72, 99",
    params=(ROUGHNESS, F0),
    numpy=numpy,
    nodes=nodes,
    mitsuba=mitsuba,
    showcase=Showcase(
        "Microfacet, Ward",
        ({"roughness": 0.3}, {"roughness": 0.7}, {"roughness": 1.0}),
        {"roughness": 0.7, "f0": 1.0},
        t6={"roughness": 0.4, "f0": 1.0},
        translate=(0.25, 0.45, 0.7),
    ),
    width=ggx_width("GGX", rung=5),
    counterpart=Counterpart.glossy(
        "GGX",
        lambda params: params["roughness"],
        "Cycles' Glossy BSDF, GGX, roughness r: exact at F0 = 1; below, it lacks Schlick's factor",
        exact=lambda params: params["f0"] == 1.0,  # the Glossy BSDF has no Fresnel: exact at F = 1 only
    ),
    presets=(
        SphereRow(
            "ggx-vs-beckmann",
            "Walter et al. 2007",
            "GGX against Beckmann: the tails",
            f"Walter et al. 2007: Beckmann r = {TAIL_R}, GGX r = {TAIL_R} (same alpha), GGX r = {SAME_CORE_R:.3f}"
            " (same half-maximum width); specular and a dim ambient only, so the tails show",
            tuple(
                {"ka": 0.2, "kd": 0.0, "ks": 1.0, "specular": model, "roughness": r}
                for model, r in (("beckmann", TAIL_R), ("ggx", TAIL_R), ("ggx", SAME_CORE_R))
            ),
            terms=("ambient", "specular"),
            deck_after="antialias",
        ),
    ),
)
