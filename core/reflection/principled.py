"""Cycles' Principled BSDF (Blender 5.0, kernel/svm/closure.h `CLOSURE_BSDF_PRINCIPLED_ID`) for the inputs
that shape its lobes: base colour, metallic, roughness, IOR, specular IOR level, a grey specular tint and
diffuse roughness; no coat, sheen, subsurface, transmission, anisotropy, thin film or emission. Two
models, one per distribution: `principled` (Multiscatter GGX, Blender's default) and `principled-ggx`.

Principled is a whole BSDF: it fills the specular term, its term colour k_s O_s being the Base Color, and
its lobe holds the diffuse layer too, so a material that shows it alone has k_d = 0 (any diffuse model
adds on top, as the slides' terms add). Ambient I_a k_a O_d, attenuation, fog and saturation apply as to
every model (docs/models.md, "Principled"). Under I = I_L pi f (N.L) the term is pi times the sum of
the closures' evaluations, each closure a weight times a GGX lobe pi D G / (4 N.V) (microfacet.py,
alpha = r^2) times a Fresnel, or the diffuse layer:

    m' = m where m > 1e-5, else 0;  w = 1 - m';  c = min(max(Base Color, 0), 1)
    metal      m' (1 + F_ms (1 - E) / E) F82(V.H) lobe,   F82 = sat(c + (1 - c) s^5 - b (V.H) s^6), s = 1 - V.H,
               b = (c + (1 - c) f^5) 7 / f^6 (1 - t), f = 6/7, t the tint (Kutz et al., "F82-Tint")
    IOR        f0 = F0(IOR) 2 level, eta = ior_from_F0(f0); no dielectric layer where f0 = 0
    dielectric w (1 + F_ms (1 - E) / E) F(V.H) lobe,   F = f0t + (1 - f0t) sat((F_d(V.H, eta) - F0) / (1 - F0)),
               f0t = sat(f0 t), F_d the unpolarised Fresnel, F0 = F0(eta)
    diffuse    w sat(1 - k (f0t + (1 - f0t) S(r, N.V, z))) Base Color x Lambert or Oren-Nayar (Cycles')

with, for Multiscatter GGX (Kulla and Conty 2017, as Cycles), E = E(r, N.V), F_ms = F_ss E_avg / (1 - F_ss
(1 - E_avg)), k = (1 + F_ms (1 - E) / E) / (1 + (1 - E) / E) the darkening that scales the dielectric
closure's weight, F_ss the metal's mix(c, 1, 1/21) - b / 126 or the dielectric's mix(f0t, 1, s_avg),
s_avg = sat((F_fit(eta) - F0) / (1 - F0)), F_fit = (eta - 1) / (4.08567 + 1.00071 eta); for GGX, F_ms = 0
and k = 1 (the layering stays). E, E_avg and S are Cycles' tables, computed here (principled_tables.py)
and read as Cycles reads them, z = sqrt((eta - 1) / (eta + 1)). IOR is at least 1 here (the gate): Cycles'
branch for IOR < 1 (a surface seen from inside) is not covered.
"""

from __future__ import annotations

import numpy as np

from ..fold import ONE, ZERO
from ..parameters import Param
from .base import Counterpart, ReflectionModel, Showcase, SphereRow
from .ggx import SAMPLING as VISIBLE_NORMALS
from .ggx import distribution, distribution_nodes, smith_lambda, smith_lambda_nodes
from .ggx import lobe as ggx_lobe
from .microfacet import ROUGHNESS, cook_torrance, cook_torrance_nodes
from .mitsuba_bsdf import Sampling, cosine_pdf, cosine_sample, plugin
from .oren_nayar_cycles import ROUGHNESS as DIFFUSE_ROUGHNESS
from .oren_nayar_cycles import lobe as diffuse_lobe
from .oren_nayar_cycles import nodes as diffuse_nodes
from .oren_nayar_cycles import numpy as diffuse_numpy
from .principled_tables import (
    dielectric_factor,
    dielectric_factor_nodes,
    energy,
    energy_average,
    energy_average_nodes,
    energy_nodes,
    hats,
    tables,
)
from .translate import beckmann_width

METALLIC = Param("metallic", "Metallic", 0.0, 0.0, 1.0, "The Principled BSDF's Metallic: 1 is a conductor", "FACTOR")
IOR = Param("eta", "IOR", 1.5, 1.0, 10.0, "The Principled BSDF's IOR: the dielectric layer's index of refraction")
LEVEL = Param(
    "specular_ior_level",
    "Specular IOR Level",
    0.5,
    0.0,
    1.0,
    "The Principled BSDF's Specular IOR Level: F0 times 2 level (0.5 keeps the IOR's F0, 0 no dielectric layer)",
    "FACTOR",
)
TINT = Param(
    "specular_tint",
    "Specular Tint",
    1.0,
    0.0,
    1.0,
    "The Principled BSDF's Specular Tint, grey: scales the dielectric's F0, and a metal's reflectance near 82°",
    "FACTOR",
)
WEIGHT_CUTOFF = 1.0e-5  # Cycles' CLOSURE_WEIGHT_CUTOFF: a metallic at or below it sets up no metal closure
F = 6.0 / 7.0  # cos(82 degrees), nearly: where F82-Tint pins the tint
F5 = F**4 * F
B_SCALE = 7.0 / (F5 * F)
FIT = (4.08567, 1.00071)  # Kulla and Conty's fit of the dielectric Fresnel's average (Cycles' fresnel_dielectric_Fss)


def _ior_inputs(params):
    """f0, eta and F0(eta) after the IOR level; f0 > 0 says whether the dielectric layer exists."""
    ior = np.maximum(params["eta"], 1.0e-5)
    q = (ior - 1.0) / (ior + 1.0)
    f0 = q * q * (2.0 * np.maximum(params["specular_ior_level"], 0.0))
    root = np.sqrt(np.clip(f0, 0.0, 0.99))
    eta = (1.0 + root) / (1.0 - root)
    q = (eta - 1.0) / (eta + 1.0)
    return f0, eta, q * q


def _fresnel_dielectric(c, eta):
    # eta = 1 at grazing (an IOR level of 0) is 0 / 0: no interface reflects nothing, as the nodes give
    t = np.sqrt(np.maximum(eta * eta - (1.0 - c * c), 0.0)) / eta
    rs = (c - eta * t) / np.maximum(c + eta * t, 1e-30)
    rp = (t - eta * c) / np.maximum(eta * c + t, 1e-30)
    return 0.5 * (rs * rs + rp * rp)


def _gain(F_ss, E, E_avg):
    """1 + F_ms (1 - E) / E: the multiscatter closure's energy scale times its darkening."""
    F_ms = F_ss * E_avg / (1.0 - F_ss * (1.0 - E_avg))
    return 1.0 + F_ms * ((1.0 - E) / E)


def evaluate(d, colour, params, multiscatter: bool):
    base = np.maximum(colour, 0.0)
    c = np.minimum(base, 1.0)
    r = np.clip(params["roughness"], 0.0, 1.0)
    m = np.clip(params["metallic"], 0.0, 1.0)
    m = m * (m > WEIGHT_CUTOFF)
    w = 1.0 - m
    tint = np.maximum(params["specular_tint"], 0.0)
    lobe = cook_torrance(d, 1.0, {"roughness": r, "f0": 1.0}, distribution, smith_lambda)
    a = r * r
    rough = np.sqrt(np.sqrt(a * a))  # the tables' coordinate, as Cycles takes it from alpha
    mu = d.NV
    s = np.clip(1.0 - d.VH, 0.0, 1.0)
    s5 = (s * s) * (s * s) * s
    b = (c + (1.0 - c) * F5) * (B_SCALE * (1.0 - np.minimum(tint, 1.0)))
    F82 = np.clip(c + (1.0 - c) * s5 - b * (d.VH * (s5 * s)), 0.0, 1.0)
    f0, eta, F0 = _ior_inputs(params)
    f0t = np.clip(f0 * tint, 0.0, 1.0)
    F_d = f0t + (1.0 - f0t) * np.clip((_fresnel_dielectric(d.VH, eta) - F0) / (1.0 - F0), 0.0, 1.0)
    metal_gain = dielectric_gain = darkening = 1.0
    if multiscatter:
        E, E_avg = energy(rough, mu), energy_average(rough)
        metal_gain = _gain(c + (1.0 - c) / 21.0 - b / 126.0, E, E_avg)
        s_avg = np.clip(((eta - 1.0) / (FIT[0] + FIT[1] * eta) - F0) / (1.0 - F0), 0.0, 1.0)
        dielectric_gain = _gain(f0t + (1.0 - f0t) * s_avg, E, E_avg)
        darkening = dielectric_gain * E  # (1 + F_ms (1 - E) / E) / (1 + (1 - E) / E)
    z = np.sqrt((eta - 1.0) / (eta + 1.0))
    albedo = darkening * (f0t + (1.0 - f0t) * dielectric_factor(rough, mu, z))
    layered = np.where(f0 > 0.0, np.clip(1.0 - albedo, 0.0, 1.0), 1.0)
    dielectric = np.where(f0 > 0.0, dielectric_gain * F_d, 0.0)
    dr = params["diffuse_roughness"]
    diffuse = diffuse_numpy(d, base, {"diffuse_roughness": dr})
    return m * metal_gain * F82 * lobe + w * (dielectric * lobe + layered * diffuse)


def numpy(d, colour, params):
    return evaluate(d, colour, params, multiscatter=True)


def numpy_ggx(d, colour, params):
    return evaluate(d, colour, params, multiscatter=False)


# -- the same over Dr.Jit directions (mitsuba_bsdf.py), and its sampling ---------------------------------


def _along_mu(dr, row, mu):
    """A table row in mu read as Cycles reads it: the same hats as principled_tables.hats, one per node."""
    t = dr.clip(mu, 0.0, 1.0) * float(len(row) - 1)
    return sum(float(v) * dr.maximum(1.0 - dr.abs(t - float(i)), 0.0) for i, v in enumerate(row))


def _row(name: str, rough: float, z: float | None = None) -> np.ndarray:
    """Table `name` read at this material's r (and z) along its innermost axes: its row along mu."""
    values = tables()[name]
    row = values @ hats(rough, values.shape[-1])
    return row if z is None else hats(z, row.shape[0]) @ row


def _fresnel_dielectric_dr(dr, c, eta: float):
    t = dr.sqrt(dr.maximum(eta * eta - (1.0 - c * c), 0.0)) / eta
    rs = (c - eta * t) / (c + eta * t)
    rp = (t - eta * c) / (eta * c + t)
    return 0.5 * (rs * rs + rp * rp)


def evaluate_dr(d, colour, params, multiscatter: bool):
    """evaluate() over Dr.Jit directions: the material's parameters are floats, so the tables' axes in r and
    z are read here in float64 (principled_tables' own contraction), N.V's per direction."""
    dr = d.dr
    base = dr.maximum(colour, 0.0)
    c = dr.minimum(base, 1.0)
    r = min(max(params["roughness"], 0.0), 1.0)
    m = min(max(params["metallic"], 0.0), 1.0)
    m = m * (m > WEIGHT_CUTOFF)
    w = 1.0 - m
    tint = max(params["specular_tint"], 0.0)
    lobe = ggx_lobe(d, 1.0, {"roughness": r, "f0": 1.0})
    rough = float(np.sqrt(np.sqrt((r * r) ** 2)))
    mu = d.NV
    s = dr.clip(1.0 - d.VH, 0.0, 1.0)
    s5 = (s * s) * (s * s) * s
    b = (c + (1.0 - c) * F5) * (B_SCALE * (1.0 - min(tint, 1.0)))
    F82 = dr.clip(c + (1.0 - c) * s5 - b * (d.VH * (s5 * s)), 0.0, 1.0)
    f0, eta, F0 = (float(x) for x in _ior_inputs(params))
    f0t = min(max(f0 * tint, 0.0), 1.0)
    F_d = f0t + (1.0 - f0t) * dr.clip((_fresnel_dielectric_dr(dr, d.VH, eta) - F0) / (1.0 - F0), 0.0, 1.0)
    metal_gain = dielectric_gain = darkening = 1.0
    if multiscatter:
        E = _along_mu(dr, _row("E", rough), mu)
        E_avg = float(energy_average(rough))
        metal_gain = _gain(c + (1.0 - c) / 21.0 - b / 126.0, E, E_avg)
        s_avg = min(max(((eta - 1.0) / (FIT[0] + FIT[1] * eta) - F0) / (1.0 - F0), 0.0), 1.0)
        dielectric_gain = _gain(f0t + (1.0 - f0t) * s_avg, E, E_avg)
        darkening = dielectric_gain * E
    z = float(np.sqrt((eta - 1.0) / (eta + 1.0)))
    albedo = darkening * (f0t + (1.0 - f0t) * _along_mu(dr, _row("S", rough, z), mu))
    layered = dr.clip(1.0 - albedo, 0.0, 1.0) if f0 > 0.0 else 1.0
    dielectric = dielectric_gain * F_d if f0 > 0.0 else 0.0
    diffuse = diffuse_lobe(d, base, {"diffuse_roughness": params["diffuse_roughness"]})
    return m * metal_gain * F82 * lobe + w * (dielectric * lobe + layered * diffuse)


def glossy_share(params) -> float:
    """The share of draws from GGX's visible normals, the rest cosine-weighted for the diffuse layer: the
    metal's m', and half the rest where a dielectric layer lies over the diffuse one."""
    m = min(max(params["metallic"], 0.0), 1.0)
    m = m * (m > WEIGHT_CUTOFF)
    return m + (1.0 - m) * (0.5 if _ior_inputs(params)[0] > 0.0 else 0.0)


def draw(wi, u, params):
    """u.x picks the lobe (then rescaled to [0, 1) for it): the mixture of glossy_share."""
    import drjit as dr
    import mitsuba as mi

    p = glossy_share(params)
    if p >= 1.0 or p <= 0.0:
        return (VISIBLE_NORMALS.sample if p >= 1.0 else cosine_sample)(wi, u, params)
    glossy = u.x < p
    wo, valid = VISIBLE_NORMALS.sample(wi, mi.Point2f(u.x / p, u.y), params)
    diffuse, _ = cosine_sample(wi, mi.Point2f((u.x - p) / (1.0 - p), u.y), params)
    return dr.select(glossy, wo, diffuse), dr.select(glossy, valid, True)


def density(d, params):
    p = glossy_share(params)
    glossy = VISIBLE_NORMALS.pdf(d, params) if p > 0.0 else 0.0
    return p * glossy + (1.0 - p) * cosine_pdf(d, params)


# A mixture: the diffuse layer lies where the glossy lobe's draws, for a small roughness, nearly never go
SAMPLING = Sampling(draw, density)


def mitsuba_of(name: str, multiscatter: bool):
    def lobe(d, colour, params):
        return evaluate_dr(d, colour, params, multiscatter)

    def mitsuba(params, colour):
        """This BSDF exactly, its tables read as numpy's, as a Mitsuba BSDF written in Python."""
        return plugin(name, lobe, colour, params, SAMPLING, "specular")

    return mitsuba


# -- the same as nodes (nodes/graph.py's builder; constants fold) -----------------------------------------


def _clamp(g, x, label=""):
    return g.math("MAXIMUM", x, 0.0, clamp=True, label=label)


def _vclamp(g, v, label=""):
    return g.vec("MINIMUM", g.vec("MAXIMUM", v, ZERO), ONE, label=label)


def _mix(g, a, x):
    """a + (1 - a) x for a colour a and a number x: mix(a, 1, x)."""
    return g.vadd(a, g.scale(g.vec("SUBTRACT", ONE, a), x))


def _mix_number(g, a, x):
    return g.add(a, g.mul(g.math("SUBTRACT", 1.0, a), x))


def _missing_nodes(g, E):
    return g.math("DIVIDE", g.math("SUBTRACT", 1.0, E), E, label="(1 − E) / E")


def _metal_gain_nodes(g, F_ss, E, E_avg):
    below = g.vec("SUBTRACT", ONE, g.scale(F_ss, g.math("SUBTRACT", 1.0, E_avg)))
    F_ms = g.vec("DIVIDE", g.scale(F_ss, E_avg), below, label="F_ms (metal)")
    return g.vadd(ONE, g.scale(F_ms, _missing_nodes(g, E)), label="metal gain")


def _dielectric_gain_nodes(g, F_ss, E, E_avg):
    below = g.math("SUBTRACT", 1.0, g.mul(F_ss, g.math("SUBTRACT", 1.0, E_avg)))
    F_ms = g.math("DIVIDE", g.mul(F_ss, E_avg), below, label="F_ms (dielectric)")
    return g.add(1.0, g.mul(F_ms, _missing_nodes(g, E)), label="dielectric gain")


def _ior_nodes(g, params):
    ior = g.math("MAXIMUM", params["eta"], 1.0e-5)
    q = g.math("DIVIDE", g.math("SUBTRACT", ior, 1.0), g.add(ior, 1.0))
    f0 = g.mul(g.mul(q, q), g.mul(2.0, g.math("MAXIMUM", params["specular_ior_level"], 0.0)), label="f0")
    root = g.math("SQRT", g.math("MINIMUM", g.math("MAXIMUM", f0, 0.0), 0.99))
    eta = g.math("DIVIDE", g.add(1.0, root), g.math("SUBTRACT", 1.0, root), label="η")
    q = g.math("DIVIDE", g.math("SUBTRACT", eta, 1.0), g.add(eta, 1.0))
    return f0, eta, g.mul(q, q, label="F0(η)")


def _fresnel_dielectric_nodes(g, c, eta):
    root = g.math("SQRT", g.math("MAXIMUM", g.math("SUBTRACT", g.add(g.mul(eta, eta), g.mul(c, c)), 1.0), 0.0))
    t = g.math("DIVIDE", root, eta, label="cos θt")
    ec, et = g.mul(eta, c), g.mul(eta, t)
    rs = g.math("DIVIDE", g.math("SUBTRACT", c, et), g.add(c, et))
    rp = g.math("DIVIDE", g.math("SUBTRACT", t, ec), g.add(ec, t))
    return g.mul(0.5, g.add(g.mul(rs, rs), g.mul(rp, rp)), label="F dielectric")


def evaluate_nodes(g, d, colour, params, multiscatter: bool):
    base = g.vec("MAXIMUM", colour, ZERO, label="base colour ≥ 0")
    c = g.vec("MINIMUM", base, ONE, label="c")
    r = _clamp(g, params["roughness"], label="r")
    m = _clamp(g, params["metallic"], label="metallic")
    m = g.mul(m, g.math("GREATER_THAN", m, WEIGHT_CUTOFF), label="m'")
    w = g.math("SUBTRACT", 1.0, m, label="w = 1 − m'")
    tint = g.math("MAXIMUM", params["specular_tint"], 0.0, label="tint")
    lobe = cook_torrance_nodes(g, d, ONE, {"roughness": r, "f0": 1.0}, distribution_nodes, smith_lambda_nodes)
    a = g.mul(r, r)
    rough = g.math("SQRT", g.math("SQRT", g.mul(a, a)), label="table r")
    mu = d.NV
    s = _clamp(g, g.math("SUBTRACT", 1.0, d.VH))
    s5 = g.mul(g.mul(g.mul(s, s), g.mul(s, s)), s, label="s⁵")
    b = g.scale(_mix(g, c, F5), g.mul(B_SCALE, g.math("SUBTRACT", 1.0, g.math("MINIMUM", tint, 1.0))), label="b")
    F82 = _vclamp(g, g.vec("SUBTRACT", _mix(g, c, s5), g.scale(b, g.mul(d.VH, g.mul(s5, s)))), label="F82")
    f0, eta, F0 = _ior_nodes(g, params)
    f0t = _clamp(g, g.mul(f0, tint), label="f0 t")
    fresnel = _fresnel_dielectric_nodes(g, d.VH, eta)
    ratio = g.math("DIVIDE", g.math("SUBTRACT", fresnel, F0), g.math("SUBTRACT", 1.0, F0))
    F_d = _mix_number(g, f0t, _clamp(g, ratio))
    metal_gain, dielectric_gain, darkening = ONE, 1.0, 1.0
    if multiscatter:
        E, E_avg = energy_nodes(g, rough, mu), energy_average_nodes(g, rough)
        F_ss = g.vec("SUBTRACT", _mix(g, c, 1.0 / 21.0), g.scale(b, 1.0 / 126.0))
        metal_gain = _metal_gain_nodes(g, F_ss, E, E_avg)
        fit = g.math("DIVIDE", g.math("SUBTRACT", eta, 1.0), g.add(FIT[0], g.mul(FIT[1], eta)))
        s_avg = _clamp(g, g.math("DIVIDE", g.math("SUBTRACT", fit, F0), g.math("SUBTRACT", 1.0, F0)))
        dielectric_gain = _dielectric_gain_nodes(g, _mix_number(g, f0t, s_avg), E, E_avg)
        darkening = g.mul(dielectric_gain, E, label="darkening")
    z = g.math("SQRT", g.math("DIVIDE", g.math("SUBTRACT", eta, 1.0), g.add(eta, 1.0)), label="z")
    albedo = g.mul(darkening, _mix_number(g, f0t, dielectric_factor_nodes(g, rough, mu, z)), label="albedo")
    layer = g.math("GREATER_THAN", f0, 0.0, label="dielectric layer")
    kept = _clamp(g, g.math("SUBTRACT", 1.0, albedo))
    layered = g.add(g.mul(layer, kept), g.math("SUBTRACT", 1.0, layer), label="diffuse share")
    dielectric = g.mul(g.mul(dielectric_gain, F_d), layer, label="dielectric")
    diffuse = diffuse_nodes(g, d, base, {"diffuse_roughness": params["diffuse_roughness"]})
    metal = g.scale(g.vmul(g.vmul(metal_gain, F82), lobe), m, label="metal")
    under = g.vadd(g.scale(lobe, dielectric), g.scale(diffuse, layered), label="dielectric + diffuse")
    return g.vadd(metal, g.scale(under, w), label="Principled")


def nodes(g, d, colour, params):
    return evaluate_nodes(g, d, colour, params, multiscatter=True)


def nodes_ggx(g, d, colour, params):
    return evaluate_nodes(g, d, colour, params, multiscatter=False)


def counterpart(distribution: str) -> Counterpart:
    return Counterpart(
        "ShaderNodeBsdfPrincipled",
        ("diffuse", "glossy"),  # its diffuse layer's rays are diffuse, its specular's glossy
        lambda params: {
            "Metallic": params["metallic"],
            "Roughness": params["roughness"],
            "IOR": params["eta"],
            "Specular IOR Level": params["specular_ior_level"],
            "Specular Tint": (params["specular_tint"],) * 3,
            "Diffuse Roughness": params["diffuse_roughness"],
        },
        {"distribution": distribution},
        exact=True,
        blender=((5, 0),),
        note="Cycles' own Principled BSDF of Blender 5.0, its Base Color k_s O_s (its diffuse layer is 5.0's"
        " Oren-Nayar, docs/cycles.md)",
    )


ROUGH = 0.6  # sharper lobes turn the spheres' tessellated normals into more than 1.5e-3 (tests/test_nodes.py)
PARAMS = (METALLIC, ROUGHNESS, IOR, LEVEL, TINT, DIFFUSE_ROUGHNESS)
# The energy audit (samples/models.py): a white metal at two roughnesses and a white dielectric, and a white
# metal of roughness 0.7 in the furnace, beside ggx's sphere of the same lobe (Multiscatter GGX keeps 1)
SHOWCASE = Showcase(
    "Principled",
    ({"metallic": 1.0, "roughness": 0.4}, {"metallic": 1.0, "roughness": 1.0}, {"metallic": 0.0, "roughness": 0.4}),
    {"metallic": 1.0, "roughness": 0.7},
)


def preset(name: str, model: str, title: str) -> SphereRow:
    """Metallic 0, 0.5 and 1, left to right, at roughness ROUGH: the Principled BSDF alone (k_d = 0), its
    Base Color an orange k_s O_s, ambient on."""
    return SphereRow(
        name,
        "Cycles 5.0",
        title,
        f"{title}: metallic 0, 0.5, 1 at roughness {ROUGH}; base colour orange, IOR 1.5; k_d = 0",
        tuple(
            {
                "ka": 0.2,
                "kd": 0.0,
                "ks": 1.0,
                "Od": (0.8, 0.45, 0.2),
                "Os": (0.8, 0.45, 0.2),
                "specular": model,
                "metallic": metallic,
                "roughness": ROUGH,
                "diffuse_roughness": 0.0,
            }
            for metallic in (0.0, 0.5, 1.0)
        ),
    )


def model(name, title, lobe, numpy_fn, nodes_fn, distribution, header, shows, multiscatter) -> ReflectionModel:
    """One of this file's two models: the same parameters, showcase and layering, one distribution each."""
    return ReflectionModel(
        name=name,
        term="specular",
        reciprocal=False,  # the diffuse layer is scaled by 1 - the specular layer's albedo towards V alone
        title=title,
        source=f"Blender 5.0 svm/closure.h, bsdf_microfacet.h: {lobe}, F82-Tint, layering",
        params=PARAMS,
        numpy=numpy_fn,
        nodes=nodes_fn,
        mitsuba=mitsuba_of(f"cycles_{name.replace('-', '_')}", multiscatter),  # not Mitsuba's own `principled`
        counterpart=counterpart(distribution),
        # The converter's closed form (core/convert.py reads it here): Walter et al. 2007's alpha = sqrt(2 /
        # (n' + 2)), Blender's r = sqrt(alpha), Beckmann's map, not ggx.py's half-maximum match; off the ladder
        width=beckmann_width(header),
        showcase=SHOWCASE,
        presets=(preset(name, name, shows),),
    )


MODEL = model(
    "principled",
    "Principled BSDF (Cycles)",
    "GGX with Kulla-Conty multiscatter",
    numpy,
    nodes,
    "MULTI_GGX",
    "Principled",
    "Principled BSDF, Multiscatter GGX",
    multiscatter=True,
)
MODEL_GGX = model(
    "principled-ggx",
    "Principled BSDF, GGX (Cycles)",
    "single-scatter GGX",
    numpy_ggx,
    nodes_ggx,
    "GGX",
    "Principled GGX",
    "Principled BSDF, GGX",
    multiscatter=False,
)

MODELS = (MODEL, MODEL_GGX)  # this file's two models, one per distribution
