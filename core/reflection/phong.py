"""Phong's specular reflection, as the slides write it (S5, S6): k_s O_s (R.V)^n on the lit side.

Not a BRDF of any fixed energy: its peak is k_s whatever n. Cycles has no Phong closure; the
counterpart is the closest microfacet lobe: (R.V)^n is first given the Blinn exponent of the same
highlight width, n' = blinn_exponent(n) (about 4n), then Walter et al.'s (2007) Beckmann match of
(N.H)^n', alpha = sqrt(2 / (n' + 2)). That lobe is energy normalised, so for the same k_s its peak
is higher: that difference is what the comparison shows.
"""

import numpy as np

from .base import EXPONENT, Counterpart, ReflectionModel, Showcase, SphereRow
from .mitsuba_bsdf import Sampling, normal, plugin, power_cosine, power_cosine_pdf
from .translate import beckmann_roughness, blinn_exponent, phong_width


def numpy(d, colour, params):
    return colour * np.power(d.RV, params["n"]) * d.lit


def lobe(d, colour, params):
    """numpy's over Dr.Jit directions (mitsuba_bsdf.py)."""
    return colour * (d.power(d.RV, params["n"]) * d.lit)


def axis(wi, n: float):
    """The viewer's mirror direction R_V, R_V.L being R.V; at n = 0, where the lobe is 1 on the whole lit
    side (half of it beyond 90 degrees from R_V), N: cos^0 about N is the lit hemisphere, uniform."""
    import mitsuba as mi

    return mi.reflect(wi) if n > 0.0 else normal(wi)


def draw(wi, u, params):
    """wo with density (n + 1) / (2 pi) (R_V.L)^n about axis(): weight 2 / (n + 1), at n = 0 too."""
    return power_cosine(axis(wi, params["n"]), u, params["n"]), True


def density(d, params):
    return power_cosine_pdf(d.dr, d.dr.dot(d.wo, axis(d.wi, params["n"])), params["n"])


SAMPLING = Sampling(draw, density)


def mitsuba(params, colour):
    """The slides' lobe exactly, as a Mitsuba BSDF written in Python."""
    return plugin("slides_phong", lobe, colour, params, SAMPLING, "specular")


def nodes(g, d, colour, params):
    highlight = g.mul(g.math("POWER", d.RV, params["n"], label="(R·V)^n"), d.lit, label="lit side")
    return g.scale(colour, highlight, label="k_s O_s (R·V)^n")


MODEL = ReflectionModel(
    name="phong",
    term="specular",
    title="Phong (R·V)^n",
    source="S5-S6; Phong 1975",
    params=(EXPONENT,),
    numpy=numpy,
    nodes=nodes,
    mitsuba=mitsuba,
    showcase=Showcase(
        "Phong family",
        ({"n": 5.0}, {"n": 20.0}, {"n": 100.0}),
        {"n": 20.0},
        t6={"n": 20.0},
        translate=(5.0, 20.0, 80.0, 320.0),
    ),
    width=phong_width("Phong", rung=1),
    reciprocal=False,
    bounded=False,
    counterpart=Counterpart.glossy(
        "BECKMANN",
        lambda params: beckmann_roughness(blinn_exponent(params["n"])),
        "Beckmann with alpha = sqrt(2 / (n' + 2)), n' = blinn_exponent(n): the highlight's width, normalised",
    ),
    presets=(
        SphereRow(
            "phong-n",
            "T4",
            "Phong, n varies",
            "T4: Phong, k_a = 0.4, k_d = 0.4, k_s = 0.8, n = 20 / 5 / 40",
            tuple({"ka": 0.4, "kd": 0.4, "ks": 0.8, "n": n} for n in (20.0, 5.0, 40.0)),
            deck_after="diffuse-kd",
        ),
        SphereRow(
            "phong-ks",
            "T5",
            "Phong, k_s varies",
            "T5: Phong, k_a = 0.4, k_d = 0.4, n = 5, k_s = 0.4 / 0.8 / 0.6",
            tuple({"ka": 0.4, "kd": 0.4, "ks": ks, "n": 5.0} for ks in (0.4, 0.8, 0.6)),
            deck_after="phong-n",
        ),
    ),
)
