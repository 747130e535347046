"""A reflection model's term as a Mitsuba 3 BSDF written in Python (renderers/mitsuba.py, docs/mitsuba.md):
the model file gives its lobe over Dr.Jit directions, read as core/reflection/directions.py reads numpy's,
with the model's own (d, colour, params) -> pi f cos, and its importance sampling (`Sampling`); `plugin`
turns both into a BSDF whose eval f cos is the lobe / pi, so that I_L pi f (N.L) is the term. Mitsuba is
imported only when a plugin is asked for, by a caller that has set its variant.

The helpers below draw the shapes the lobes share: cos^n about an axis (Phong about the mirror direction,
Blinn's H about N), a half vector reflected into wo, the uniform cone (Toon), and the cosine (Oren-Nayar).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

_classes: dict[str, type] = {}  # the BSDF class of each Mitsuba variant
_registered: set[tuple[str, str]] = set()  # (plugin name, variant)


class Directions:
    """L = wo, V = wi in the shading frame (N = +z), with the names and conventions of directions.py:
    R.V and N.H clamped to [0, 1], "lit" N.L > 0 and "seen" N.V > 0 as 1 or 0, H of a zero sum zero."""

    def __init__(self, dr, mi, wi, wo):
        self.dr, self.wi, self.wo = dr, wi, wo
        self.NL, self.NV = mi.Frame3f.cos_theta(wo), mi.Frame3f.cos_theta(wi)
        self.lit = dr.select(self.NL > 0.0, 1.0, 0.0)
        self.seen = dr.select(self.NV > 0.0, 1.0, 0.0)
        self.RV = dr.clip(dr.dot(mi.reflect(wo), wi), 0.0, 1.0)  # R of L about N (S6)
        self.LV = dr.dot(wo, wi)
        total = wo + wi
        size = dr.norm(total)
        self.H = dr.select(size > 0.0, total / dr.maximum(size, 1e-30), 0.0)
        self.NH = dr.clip(self.H.z, 0.0, 1.0)
        self.VH = dr.clip(dr.dot(wi, self.H), 0.0, 1.0)

    def power(self, x, n: float):
        """x^n with pow(0, 0) = 1, as numpy's."""
        return self.dr.power(x, n) if n != 0.0 else 1.0


@dataclass(frozen=True)
class Sampling:
    """A lobe's importance sampling over Dr.Jit arrays: `sample(wi, u, params)` draws (wo, valid) for the
    viewer wi from u uniform in [0, 1)^2 (valid False: the draw failed, weight 0); `pdf(d, params)` is the
    density of the valid draws in solid angle at Directions d. A single lobe's own reaches every direction
    where it is not 0, with a weight bounded for each view; Principled's two layers mix two (docs/mitsuba.md,
    "Sampling")."""

    sample: Callable
    pdf: Callable


def normal(wi):
    """N = +z, one per direction of wi."""
    import mitsuba as mi

    return mi.Vector3f(0.0, 0.0, 1.0) + 0.0 * wi


def cosine_sample(wi, u, params):
    import mitsuba as mi

    return mi.warp.square_to_cosine_hemisphere(u), True


def cosine_pdf(d, params):
    return d.dr.maximum(d.NL, 0.0) * d.dr.inv_pi


COSINE = Sampling(cosine_sample, cosine_pdf)  # Lambert's shape: N.L / pi


def power_cosine(axis, u, n: float):
    """A direction at angle a to the unit `axis` with density (n + 1) / (2 pi) cos^n a over the hemisphere
    about it: cos a = u_x^(1 / (n + 1)), the azimuth 2 pi u_y."""
    import drjit as dr
    import mitsuba as mi

    c = dr.power(u.x, 1.0 / (n + 1.0))
    s = dr.safe_sqrt(1.0 - c * c)
    sin_phi, cos_phi = dr.sincos(2.0 * math.pi * u.y)
    return mi.Frame3f(axis).to_world(mi.Vector3f(s * cos_phi, s * sin_phi, c))


def power_cosine_pdf(dr, cosine, n: float):
    """power_cosine's density at `cosine` to its axis (0 behind the axis' hemisphere, for n = 0 too)."""
    return dr.select(cosine > 0.0, (n + 1.0) / (2.0 * math.pi) * dr.power(dr.maximum(cosine, 0.0), n), 0.0)


def reflected(wi, H):
    """(wo, valid): wi reflected about the half vector H, valid where wi.H > 0 (else wo + wi is along -H,
    the half vector of another draw)."""
    import drjit as dr

    VH = dr.dot(wi, H)
    return 2.0 * VH * H - wi, VH > 0.0


def half_vector_pdf(dr, pdf_H, VH):
    """The density of wo reflected about a half vector drawn with density pdf_H: pdf_H / (4 V.H)."""
    return dr.select(VH > 0.0, pdf_H / (4.0 * dr.maximum(VH, 1e-30)), 0.0)


def cone(axis, u, one_minus_cos: float):
    """A direction uniform in the cone of solid angle 2 pi one_minus_cos about the unit `axis`."""
    import drjit as dr
    import mitsuba as mi

    t = u.x * one_minus_cos  # 1 - cos a
    c, s = 1.0 - t, dr.safe_sqrt(t * (2.0 - t))
    sin_phi, cos_phi = dr.sincos(2.0 * math.pi * u.y)
    return mi.Frame3f(axis).to_world(mi.Vector3f(s * cos_phi, s * sin_phi, c))


def plugin(name: str, lobe: Callable, colour: dict, params: dict, sampling: Sampling, term: str) -> dict:
    """The plugin dict of BSDF `name` computing lobe(directions, colour, params) / pi as f cos, drawn by
    `sampling`, both sides (the reference shades the side the viewer sees); `colour` a constant Mitsuba rgb
    texture dict; its flags diffuse or glossy reflection by the model's `term`."""
    import mitsuba as mi

    if (name, mi.variant()) not in _registered:
        cls = _classes.get(mi.variant()) or _classes.setdefault(mi.variant(), _bsdf_class(mi))
        mi.register_bsdf(name, lambda props: cls(props, lobe, sampling, term))
        _registered.add((name, mi.variant()))
    own = {key: float(value) for key, value in params.items()}
    return {"type": "twosided", "bsdf": {"type": name, "colour": colour, **own}}


def _bsdf_class(mi):
    import drjit as dr

    class LobeBSDF(mi.BSDF):
        def __init__(self, props, lobe, sampling, term):
            super().__init__(props)
            self.colour, self.lobe, self.sampling = mi.Color3f(props["colour"]), lobe, sampling
            self.params = {key: props[key] for key in props if key != "colour"}
            kind = mi.BSDFFlags.DiffuseReflection if term == "diffuse" else mi.BSDFFlags.GlossyReflection
            self.kind = mi.UInt32(+kind)
            self.m_flags = kind | mi.BSDFFlags.FrontSide
            self.m_components = [self.m_flags]

        def eval(self, ctx, si, wo, active=True):
            d = Directions(dr, mi, si.wi, wo)
            value = self.lobe(d, self.colour, self.params) * dr.inv_pi
            return dr.select(active & (d.NV > 0.0) & (d.NL > 0.0), value, 0.0)

        def pdf(self, ctx, si, wo, active=True):
            d = Directions(dr, mi, si.wi, wo)
            return dr.select(active & (d.NV > 0.0) & (d.NL > 0.0), self.sampling.pdf(d, self.params), 0.0)

        def sample(self, ctx, si, sample1, sample2, active=True):
            wo, valid = self.sampling.sample(si.wi, sample2, self.params)
            bs = mi.BSDFSample3f()
            bs.wo = wo
            bs.pdf = dr.select(valid, self.pdf(ctx, si, wo, active), 0.0)
            bs.eta, bs.sampled_type, bs.sampled_component = 1.0, self.kind, mi.UInt32(0)
            value = self.eval(ctx, si, wo, active)
            return bs, dr.select(bs.pdf > 0.0, value / dr.maximum(bs.pdf, 1e-30), 0.0)

        def eval_pdf(self, ctx, si, wo, active=True):
            return self.eval(ctx, si, wo, active), self.pdf(ctx, si, wo, active)

        def to_string(self):
            return f"LobeBSDF[{self.params}]"

    return LobeBSDF
