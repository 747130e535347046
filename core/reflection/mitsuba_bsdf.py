"""A reflection model's term as a Mitsuba 3 BSDF written in Python (renderers/mitsuba.py, docs/mitsuba.md):
the model file gives its lobe over Dr.Jit directions, read as core/reflection/directions.py reads numpy's,
and `plugin` turns it into a BSDF whose eval f cos is colour x lobe / pi, so that I_L pi f (N.L) is the
term. Mitsuba is imported only when a plugin is asked for, by a caller that has set its variant.

Sampled cosine-weighted over the hemisphere: valid for any lobe, not importance sampling of its own.
"""

from __future__ import annotations

from collections.abc import Callable

_classes: dict[str, type] = {}  # the BSDF class of each Mitsuba variant
_registered: set[tuple[str, str]] = set()  # (plugin name, variant)


class Directions:
    """L = wo, V = wi in the shading frame (N = +z), with the names and conventions of directions.py:
    R.V and N.H clamped to [0, 1], "lit" N.L > 0 and "seen" N.V > 0 as 1 or 0, H of a zero sum zero."""

    def __init__(self, dr, mi, wi, wo):
        self.dr = dr
        self.NL, self.NV = mi.Frame3f.cos_theta(wo), mi.Frame3f.cos_theta(wi)
        self.lit = dr.select(self.NL > 0.0, 1.0, 0.0)
        self.seen = dr.select(self.NV > 0.0, 1.0, 0.0)
        self.RV = dr.clip(dr.dot(mi.reflect(wo), wi), 0.0, 1.0)  # R of L about N (S6)
        total = wo + wi
        size = dr.norm(total)
        H = dr.select(size > 0.0, total / dr.maximum(size, 1e-30), 0.0)
        self.NH = dr.clip(H.z, 0.0, 1.0)
        self.VH = dr.clip(dr.dot(wi, H), 0.0, 1.0)

    def power(self, x, n: float):
        """x^n with pow(0, 0) = 1, as numpy's."""
        return self.dr.power(x, n) if n != 0.0 else 1.0


def plugin(name: str, lobe: Callable, colour: dict, params: dict) -> dict:
    """The plugin dict of BSDF `name` computing colour x lobe(directions, params) / pi as f cos, both sides
    (the reference shades the side the viewer sees); `colour` a constant Mitsuba rgb texture dict."""
    import mitsuba as mi

    if (name, mi.variant()) not in _registered:
        cls = _classes.get(mi.variant()) or _classes.setdefault(mi.variant(), _bsdf_class(mi))
        mi.register_bsdf(name, lambda props: cls(props, lobe))
        _registered.add((name, mi.variant()))
    own = {key: float(value) for key, value in params.items()}
    return {"type": "twosided", "bsdf": {"type": name, "colour": colour, **own}}


def _bsdf_class(mi):
    import drjit as dr

    class LobeBSDF(mi.BSDF):
        def __init__(self, props, lobe):
            super().__init__(props)
            self.colour, self.lobe = mi.Color3f(props["colour"]), lobe
            self.params = {key: props[key] for key in props if key != "colour"}
            self.m_flags = mi.BSDFFlags.GlossyReflection | mi.BSDFFlags.FrontSide
            self.m_components = [self.m_flags]

        def eval(self, ctx, si, wo, active=True):
            d = Directions(dr, mi, si.wi, wo)
            value = self.colour * self.lobe(d, self.params) * dr.inv_pi
            return dr.select(active & (d.NV > 0.0) & (d.NL > 0.0), value, 0.0)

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
            return bs, dr.select(bs.pdf > 0.0, value / dr.maximum(bs.pdf, 1e-30), 0.0)

        def eval_pdf(self, ctx, si, wo, active=True):
            return self.eval(ctx, si, wo, active), self.pdf(ctx, si, wo, active)

        def to_string(self):
            return f"LobeBSDF[{self.params}]"

    return LobeBSDF
