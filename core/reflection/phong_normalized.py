"""The energy-normalised Phong BRDF (Lafortune and Willems 1994; Lewis 1994): f = k_s O_s (n + 2) / (2 pi)
(R.V)^n, so a unit light reflects pi f (N.L) = k_s O_s (n + 2) / 2 (R.V)^n (N.L).

A BRDF, defined where both L and V are above the surface (N.L > 0 and N.V > 0, zero elsewhere), and
reciprocal: R.V = 2 (N.L)(N.V) - L.V is symmetric in L and V. Its directional albedo is exactly 1 at
normal incidence (R.V is then cos theta_L, and (n + 2) / (2 pi) integrates cos^n cos over the
hemisphere to 1) and less elsewhere, the lobe cut by the horizon. At n = 0 it is Lambert's f = 1 / pi.

Cycles' counterpart is the Beckmann lobe of the Blinn exponent n' = translate.blinn_exponent(n) (4n + ln 2:
Phong's half-width in the plane of incidence), alpha = sqrt(2 / (n' + 2)) as for Blinn-Phong.
"""

import numpy as np

from .base import EXPONENT, Counterpart, ReflectionModel, Showcase
from .mitsuba_bsdf import plugin
from .phong import SAMPLING
from .translate import beckmann_roughness, blinn_exponent, phong_width


def numpy(d, colour, params):
    n = params["n"]
    return colour * ((n + 2.0) * 0.5 * np.power(d.RV, n) * np.maximum(d.NL, 0.0) * d.seen)


def lobe(d, colour, params):
    """numpy's over Dr.Jit directions (mitsuba_bsdf.py)."""
    n = params["n"]
    return colour * ((n + 2.0) * 0.5 * d.power(d.RV, n) * d.dr.maximum(d.NL, 0.0) * d.seen)


def mitsuba(params, colour):
    """This lobe exactly, as a Mitsuba BSDF written in Python, drawn as Phong's (R.V)^n: weight
    (n + 2) / (n + 1) N.L."""
    return plugin("phong_normalized", lobe, colour, params, SAMPLING, "specular")


def nodes(g, d, colour, params):
    n = params["n"]
    peak = g.mul(g.math("ADD", n, 2.0), 0.5, label="(n + 2) / 2")
    lobe = g.mul(g.mul(peak, g.math("POWER", d.RV, n, label="(R·V)^n")), g.math("MAXIMUM", d.NL, 0.0), label="× N·L")
    return g.scale(colour, g.mul(lobe, d.seen, label="seen side"), label="k_s O_s (n + 2) / 2 (R·V)^n (N·L)")


MODEL = ReflectionModel(
    name="phong-normalized",
    term="specular",
    title="Phong, normalised (n + 2) / 2π",
    source="Lafortune and Willems 1994; Lewis 1994",
    params=(EXPONENT,),
    numpy=numpy,
    nodes=nodes,
    mitsuba=mitsuba,
    showcase=Showcase("Phong family", ({"n": 5.0}, {"n": 20.0}, {"n": 100.0}), {"n": 20.0}),
    width=phong_width("Phong normalised"),
    counterpart=Counterpart.glossy(
        "BECKMANN",
        lambda params: beckmann_roughness(blinn_exponent(params["n"])),
        "Beckmann with alpha = sqrt(2 / (n' + 2)), n' = 4n + ln 2 (translate.blinn_exponent): the Blinn "
        "exponent of Phong's half-width in the plane of incidence, then Walter et al.'s match of (N·H)^n'; "
        "both energy normalised, but the microfacet lobe is round in H, Phong's in R·V, and it has Smith "
        "shadowing and the 1 / (4 N·L N·V) of a microfacet BRDF",
    ),
)
