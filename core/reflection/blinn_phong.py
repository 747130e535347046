"""Blinn-Phong specular reflection, as the slides write Phong's (S5) with N.H for R.V: k_s O_s (N.H)^n on
the lit side, H = (L + V) / |L + V| (Blinn 1977). No N.L factor: like Phong's, not a BRDF of any fixed
energy, its peak is k_s whatever n.

For the same n its highlight is wider than Phong's: in the plane of incidence the angle of N to H is half
the angle of R to V, so n' = translate.blinn_exponent(n) = 4n + ln 2 + O(1/n) gives the highlight Phong's
half-width (the `blinn-vs-phong` preset shows both). Cycles' counterpart is the Beckmann lobe Walter et
al. (2007) match to the microfacet distribution (N.H)^n: alpha = sqrt(2 / (n + 2)), energy normalised.
"""

import numpy as np

from .base import EXPONENT, Counterpart, ReflectionModel, Showcase, SphereRow
from .mitsuba_bsdf import Sampling, half_vector_pdf, plugin, power_cosine, power_cosine_pdf, reflected
from .translate import beckmann_roughness, blinn_exponent, blinn_width


def numpy(d, colour, params):
    return colour * np.power(d.NH, params["n"]) * d.lit


def lobe(d, colour, params):
    """numpy's over Dr.Jit directions (mitsuba_bsdf.py)."""
    return colour * (d.power(d.NH, params["n"]) * d.lit)


def draw(wi, u, params):
    """H about N with density (n + 1) / (2 pi) (N.H)^n, wo its reflection of the viewer."""
    import mitsuba as mi

    return reflected(wi, power_cosine(mi.Vector3f(0.0, 0.0, 1.0), u, params["n"]))


def density(d, params):
    return half_vector_pdf(d.dr, power_cosine_pdf(d.dr, d.H.z, params["n"]), d.VH)


# (N.H)^n itself: weight 8 V.H / (n + 1); every lit direction has its H above the surface, so it reaches all
SAMPLING = Sampling(draw, density)


def mitsuba(params, colour):
    """This lobe exactly, as a Mitsuba BSDF written in Python."""
    return plugin("slides_blinn_phong", lobe, colour, params, SAMPLING, "specular")


def nodes(g, d, colour, params):
    highlight = g.mul(g.math("POWER", d.NH, params["n"], label="(N·H)^n"), d.lit, label="lit side")
    return g.scale(colour, highlight, label="k_s O_s (N·H)^n")


T4 = {"ka": 0.4, "kd": 0.4, "ks": 0.8}  # the slides' T4 coefficients, so the row sits beside phong-n
MATCHED = blinn_exponent(20.0)  # 80.699...: Blinn's exponent for Phong's n = 20 highlight width

MODEL = ReflectionModel(
    name="blinn-phong",
    term="specular",
    title="Blinn-Phong (N·H)^n",
    source="S5 with N·H; Blinn 1977",
    params=(EXPONENT,),
    numpy=numpy,
    nodes=nodes,
    mitsuba=mitsuba,
    showcase=Showcase("Blinn family", ({"n": 20.0}, {"n": 80.7}), {"n": 80.7}, translate=(20.0, 80.7, 320.0)),
    width=blinn_width("Blinn-Phong", rung=2),
    reciprocal=False,
    bounded=False,
    counterpart=Counterpart.glossy(
        "BECKMANN",
        lambda params: beckmann_roughness(params["n"]),
        "Beckmann with alpha = sqrt(2 / (n + 2)), Walter et al.'s match of the microfacet distribution "
        "(N·H)^n: the same width in N·H, but a BRDF with Smith shadowing and energy normalised, so at "
        "H = N its factor pi f (N·L) is G (n + 2) / (8 N·V) against (N·H)^n's 1",
    ),
    presets=(
        SphereRow(
            "blinn-vs-phong",
            "Blinn 1977",
            "Blinn vs Phong",
            f"Blinn 1977: (R·V)^20 | (N·H)^{MATCHED:.1f}, Phong's half-width | (N·H)^20, wider; T4's k_a, k_d, k_s",
            # the matched pair side by side on the left: the light meets both at about 27 degrees
            (
                {**T4, "specular": "phong", "n": 20.0},
                {**T4, "specular": "blinn-phong", "n": MATCHED},
                {**T4, "specular": "blinn-phong", "n": 20.0},
            ),
            deck_after="phong-ks",
        ),
    ),
)
