"""Lambert's diffuse reflection (S4): k_d O_d (N.L), no light from behind the surface.

As a BRDF, f = k_d O_d / pi, so that I_L pi f (N.L) is the slides' term exactly; Cycles' Diffuse BSDF
at roughness 0 is that BRDF.
"""

import numpy as np

from .base import Counterpart, ReflectionModel, Showcase, SphereRow


def numpy(d, colour, params):
    return colour * np.maximum(d.NL, 0.0)


def mitsuba(params, colour):
    """Mitsuba's own `diffuse`: f = colour / pi, both sides (the reference shades the side the viewer sees)."""
    return {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": colour}}


def nodes(g, d, colour, params):
    return g.scale(colour, g.math("MAXIMUM", d.NL, 0.0, label="max(N·L, 0)"), label="k_d O_d (N·L)")


MODEL = ReflectionModel(
    name="lambert",
    term="diffuse",
    title="Lambert",
    source="S4",
    params=(),
    numpy=numpy,
    nodes=nodes,
    mitsuba=mitsuba,
    showcase=Showcase("Diffuse", furnace={}),
    counterpart=Counterpart(
        "ShaderNodeBsdfDiffuse",
        ("diffuse",),
        lambda params: {"Roughness": 0.0},
        exact=True,
        note="the Diffuse BSDF at roughness 0 is Lambert's BRDF k_d O_d / pi",
    ),
    presets=(
        SphereRow(
            "diffuse-ka",
            "T2",
            "Diffuse, k_a varies",
            "T2: Lambert, I_a = 0.5, I_L = 0.8, k_d = 0.4, k_a = 0.4 / 0.8 / 0.6",
            tuple({"ka": ka, "kd": 0.4, "ks": 0.0} for ka in (0.4, 0.8, 0.6)),
            terms=("ambient", "diffuse"),
            deck_after="ambient",
        ),
        SphereRow(
            "diffuse-kd",
            "T3",
            "Diffuse, k_d varies",
            "T3: Lambert, I_a = 0.5, I_L = 0.8, k_a = 0.4, k_d = 0.4 / 0.8 / 0.6",
            tuple({"ka": 0.4, "kd": kd, "ks": 0.0} for kd in (0.4, 0.8, 0.6)),
            terms=("ambient", "diffuse"),
            deck_after="diffuse-ka",
        ),
    ),
)
