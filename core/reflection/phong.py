"""Phong's specular reflection, as the slides write it (S5, S6): k_s O_s (R.V)^n on the lit side.

Not a BRDF of any fixed energy: its peak is k_s whatever n. Cycles has no Phong closure; the
counterpart is the closest microfacet lobe: (R.V)^n is first given the Blinn exponent of the same
highlight width, n' = blinn_exponent(n) (about 4n), then Walter et al.'s (2007) Beckmann match of
(N.H)^n', alpha = sqrt(2 / (n' + 2)). That lobe is energy normalised, so for the same k_s its peak
is higher: that difference is what the comparison shows.
"""

import numpy as np

from .base import EXPONENT, Counterpart, ReflectionModel, Showcase, SphereRow
from .translate import beckmann_roughness, blinn_exponent, phong_width


def numpy(d, colour, params):
    return colour * np.power(d.RV, params["n"]) * d.lit


MITSUBA_PLUGIN = "slides_phong"
_registered: set[str] = set()  # the Mitsuba variants the plugin is registered in


def mitsuba(params, colour):
    """The slides' lobe exactly, as a Mitsuba BSDF written in Python (registered on the first call in each
    variant): eval is f cos = k_s O_s (R.V)^n / pi on the lit side, so that I_L pi f (N.L) is the term."""
    import mitsuba as mi

    if mi.variant() not in _registered:
        mi.register_bsdf(MITSUBA_PLUGIN, _mitsuba_class(mi))
        _registered.add(mi.variant())
    lobe = {"type": MITSUBA_PLUGIN, "colour": colour, "n": float(params["n"])}  # a constant k_s O_s
    return {"type": "twosided", "bsdf": lobe}


def _mitsuba_class(mi):
    import drjit as dr

    class SlidesPhong(mi.BSDF):
        """k_s O_s (R.V)^n / pi as f cos; sampled cosine-weighted over the hemisphere (valid, not the lobe's)."""

        def __init__(self, props):
            super().__init__(props)
            self.colour, self.n = mi.Color3f(props["colour"]), props["n"]
            self.m_flags = mi.BSDFFlags.GlossyReflection | mi.BSDFFlags.FrontSide
            self.m_components = [self.m_flags]

        def eval(self, ctx, si, wo, active=True):
            cos_i, cos_o = mi.Frame3f.cos_theta(si.wi), mi.Frame3f.cos_theta(wo)
            RV = dr.clip(dr.dot(mi.reflect(wo), si.wi), 0.0, 1.0)  # R of L about N (S6), in the local frame
            lobe = dr.power(RV, self.n) if self.n > 0.0 else 1.0  # pow(0, 0) = 1, as the reference has it
            value = self.colour * lobe * dr.inv_pi
            return dr.select(active & (cos_i > 0.0) & (cos_o > 0.0), value, 0.0)

        def pdf(self, ctx, si, wo, active=True):
            cos_o = mi.Frame3f.cos_theta(wo)
            return dr.select(active & (mi.Frame3f.cos_theta(si.wi) > 0.0) & (cos_o > 0.0), cos_o * dr.inv_pi, 0.0)

        def sample(self, ctx, si, sample1, sample2, active=True):
            bs = mi.BSDFSample3f()
            bs.wo = mi.warp.square_to_cosine_hemisphere(sample2)
            bs.pdf = self.pdf(ctx, si, bs.wo, active)
            bs.eta, bs.sampled_type = 1.0, mi.UInt32(+mi.BSDFFlags.GlossyReflection)
            bs.sampled_component = mi.UInt32(0)
            value = self.eval(ctx, si, bs.wo, active)
            return bs, dr.select(bs.pdf > 0.0, value / bs.pdf, 0.0)

        def eval_pdf(self, ctx, si, wo, active=True):
            return self.eval(ctx, si, wo, active), self.pdf(ctx, si, wo, active)

        def to_string(self):
            return f"SlidesPhong[n={self.n}]"

    return SlidesPhong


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
