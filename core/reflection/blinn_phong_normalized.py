"""The energy-normalised Blinn-Phong BRDF of Real-Time Rendering (Akenine-Möller, Haines and Hoffman):
f = k_s O_s (n + 8) / (8 pi) (N.H)^n, so a unit light reflects pi f (N.L) = k_s O_s (n + 8) / 8 (N.H)^n
(N.L).

A BRDF, defined where both L and V are above the surface (N.L > 0 and N.V > 0, zero elsewhere), and
reciprocal (H is symmetric in L and V). (n + 8) / (8 pi) is an approximation: the exact normalisation at
normal incidence is (n + 2)(n + 4) / (8 pi (n + 2^(-n/2))) (Giesen 2009), so its directional albedo at
normal incidence is (n + 8)(n + 2^(-n/2)) / ((n + 2)(n + 4)): 1 at n = 0 (Lambert's f = 1 / pi), up to
1.075 at n = 8.8, above pbrt's 1.01 for 0.37 < n < 190, and 1 + 2 / n as n grows; off normal incidence it
is less (tests/reflection/test_blinn_phong_normalized.py integrates it). Kept as Real-Time Rendering
writes it.

Cycles' counterpart is the Beckmann lobe Walter et al. (2007) match to (N.H)^n, alpha = sqrt(2 / (n + 2)).
"""

import numpy as np

from .base import EXPONENT, Counterpart, ReflectionModel, Showcase
from .blinn_phong import SAMPLING
from .mitsuba_bsdf import plugin
from .translate import beckmann_roughness, blinn_width


def numpy(d, colour, params):
    n = params["n"]
    return colour * ((n + 8.0) * 0.125 * np.power(d.NH, n) * np.maximum(d.NL, 0.0) * d.seen)


def lobe(d, colour, params):
    """numpy's over Dr.Jit directions (mitsuba_bsdf.py)."""
    n = params["n"]
    return colour * ((n + 8.0) * 0.125 * d.power(d.NH, n) * d.dr.maximum(d.NL, 0.0) * d.seen)


def mitsuba(params, colour):
    """This lobe exactly, as a Mitsuba BSDF written in Python, drawn as Blinn-Phong's (N.H)^n: weight
    (n + 8) / (n + 1) N.L V.H."""
    return plugin("blinn_phong_normalized", lobe, colour, params, SAMPLING, "specular")


def nodes(g, d, colour, params):
    n = params["n"]
    peak = g.mul(g.math("ADD", n, 8.0), 0.125, label="(n + 8) / 8")
    lobe = g.mul(g.mul(peak, g.math("POWER", d.NH, n, label="(N·H)^n")), g.math("MAXIMUM", d.NL, 0.0), label="× N·L")
    return g.scale(colour, g.mul(lobe, d.seen, label="seen side"), label="k_s O_s (n + 8) / 8 (N·H)^n (N·L)")


MODEL = ReflectionModel(
    name="blinn-phong-normalized",
    term="specular",
    title="Blinn-Phong, normalised (n + 8) / 8π",
    source="Akenine-Möller et al., Real-Time Rendering",
    params=(EXPONENT,),
    numpy=numpy,
    nodes=nodes,
    mitsuba=mitsuba,
    showcase=Showcase("Blinn family", ({"n": 2.0}, {"n": 8.76}, {"n": 80.7}), {"n": 8.76}),
    width=blinn_width("Blinn-Phong normalised", rung=3),
    bounded=False,
    counterpart=Counterpart.glossy(
        "BECKMANN",
        lambda params: beckmann_roughness(params["n"]),
        "Beckmann with alpha = sqrt(2 / (n + 2)), Walter et al.'s match of (N·H)^n: the same width in "
        "N·H and both energy normalised; the microfacet BRDF adds Smith shadowing and 1 / (4 N·L N·V), so "
        "at H = N its factor is G (n + 2) / (8 N·V) against (n + 8) / 8 (N·L)",
    ),
)
