"""The Oren-Nayar that Blender 5.0's Diffuse BSDF computes at roughness r >= 1e-5, transcribed from the
kernel source 5.0 ships (scripts/addons_core/cycles/source/kernel/closure/bsdf_oren_nayar.h and
svm/closure.h): Fujii's improved Oren-Nayar (mimosa-pudica.net/improved-oren-nayar.html) plus the
energy-preserving multiple-scattering term of EON (Portsmouth et al. 2024, as in OpenPBR):

    eval = (N.L) (a + b t' + E_ms (1 - E(N.V)) (1 - E(N.L))),
    a = 1 / (pi + r (pi/2 - 2/3)),  b = r a,  t = L.V - (N.L)(N.V),  t' = t / max(N.L, N.V) if t > 0 else t,
    E(mu) = pi a + b G(mu), the single scattering's directional albedo, G as bsdf_oren_nayar_G,
    E_avg = pi a + b (2 pi - 5.6) / 3,  E_ms = rho^2 / pi  E_avg / (1 - E_avg) / (1 - rho (1 - E_avg)),

with N.L and N.V clamped at 0 and rho the BSDF's colour clamped to [0, 1]. The closure's weight is that
colour too, so the term is k_d O_d pi eval: the multiple scattering carries rho^3 in 5.0 (5.3 computes
E_ms with rho, EON's rho^2 overall; 4.2 has no multiple scattering): docs/cycles.md. Below r = 1e-5
the node sets up Lambert's bsdf_diffuse instead. The one rewrite: (N.L) t / max(N.L, N.V) where Cycles
divides by max(N.L, N.V) + FLT_MIN, equal but where both cosines are below 1e-30.
"""

import math

import numpy as np

from ..fold import ONE, ZERO, is_number
from ..parameters import Param
from .base import Counterpart, ReflectionModel, Showcase
from .mitsuba_bsdf import COSINE, plugin
from .oren_nayar import cosine_nodes, cosines, cosines_dr, incidence_share, incidence_share_nodes

ROUGHNESS = Param(
    "diffuse_roughness",
    "Diffuse Roughness",
    0.5,
    0.0,
    1.0,
    "Roughness of Cycles' Diffuse BSDF: Fujii's Oren-Nayar with energy-preserving multiple scattering;"
    " below 1e-5 it is Lambert",
    "FACTOR",
)
LAMBERT_BELOW = 1.0e-5  # svm/closure.h: a roughness below this sets up Lambert's bsdf_diffuse
TAYLOR_BELOW = 1.0e-6  # bsdf_oren_nayar_G: below this cosine, G's Taylor expansion
HALF_PI = math.pi / 2.0
E_AVG_SLOPE = (2.0 * math.pi - 5.6) / 3.0  # E_avg = pi a + E_AVG_SLOPE b


def G(c):
    """bsdf_oren_nayar_G(cos theta) for c >= 0: pi (E(mu) - pi a) / (pi b), Fujii's albedo integral."""
    cc = np.maximum(c, TAYLOR_BELOW)  # the full form serves only c >= 1e-6, where this changes nothing
    s = np.sqrt(np.maximum(1.0 - cc * cc, 0.0))  # sin_from_cos
    theta = np.arccos(np.minimum(cc, 1.0))  # safe_acosf
    full = s * (theta - 2.0 / 3.0 - s * cc) + 2.0 / 3.0 * (s / cc) * (1.0 - s * s * s)
    return np.where(c < TAYLOR_BELOW, (HALF_PI - 2.0 / 3.0) - c, full)


def coefficients(r):
    """a and b of bsdf_oren_nayar_setup for a roughness r >= 1e-5 (saturated to [0, 1] first)."""
    a = 1.0 / (np.pi + r * (HALF_PI - 2.0 / 3.0))
    return a, r * a


def numpy(d, colour, params):
    r = np.clip(params["diffuse_roughness"], 0.0, 1.0)  # saturatef
    a, b = coefficients(np.maximum(r, LAMBERT_BELOW))  # the Oren-Nayar branch serves only r >= 1e-5
    nl, nv, t = cosines(d)
    single = a * nl + b * (t * np.where(t > 0.0, incidence_share(nl, nv), nl))  # (N.L)(a + b t')
    rho = np.clip(colour, 0.0, 1.0)
    e_avg = a * np.pi + E_AVG_SLOPE * b
    e_ms = rho * rho * ((1.0 / np.pi) * (e_avg / (1.0 - e_avg))) / (1.0 - rho * (1.0 - e_avg))
    multi = e_ms * ((1.0 - (a * np.pi + b * G(nv))) * (1.0 - (a * np.pi + b * G(nl))))
    rough = np.pi * (single + nl * multi)
    return colour * np.where(r < LAMBERT_BELOW, nl, rough)


def G_dr(dr, c):
    """G over Dr.Jit arrays."""
    cc = dr.maximum(c, TAYLOR_BELOW)
    s = dr.sqrt(dr.maximum(1.0 - cc * cc, 0.0))
    theta = dr.acos(dr.minimum(cc, 1.0))
    full = s * (theta - 2.0 / 3.0 - s * cc) + 2.0 / 3.0 * (s / cc) * (1.0 - s * s * s)
    return dr.select(c < TAYLOR_BELOW, (HALF_PI - 2.0 / 3.0) - c, full)


def lobe(d, colour, params):
    """numpy's over Dr.Jit directions (mitsuba_bsdf.py)."""
    dr = d.dr
    r = min(max(params["diffuse_roughness"], 0.0), 1.0)
    nl, nv, t, share = cosines_dr(d)
    if r < LAMBERT_BELOW:
        return colour * nl
    a, b = coefficients(r)
    single = a * nl + b * (t * dr.select(t > 0.0, share, nl))
    rho = dr.clip(colour, 0.0, 1.0)
    e_avg = a * np.pi + E_AVG_SLOPE * b
    e_ms = rho * rho * ((1.0 / np.pi) * (e_avg / (1.0 - e_avg))) / (1.0 - rho * (1.0 - e_avg))
    multi = e_ms * ((1.0 - (a * np.pi + b * G_dr(dr, nv))) * (1.0 - (a * np.pi + b * G_dr(dr, nl))))
    return colour * (np.pi * (single + nl * multi))


def mitsuba(params, colour):
    """This BRDF exactly, as a Mitsuba BSDF written in Python, drawn cosine-weighted as Cycles draws it."""
    return plugin("oren_nayar_cycles", lobe, colour, params, COSINE, "diffuse")


def select(g, flag, yes, no, label=""):
    """flag ? yes : no for a flag of 0 or 1, exact: yes 1 + no 0 (the node Divide keeps both finite)."""
    return g.add(g.mul(flag, yes), g.mul(g.math("SUBTRACT", 1.0, flag), no), label=label)


def g_nodes(g, c, label):
    cc = g.math("MAXIMUM", c, TAYLOR_BELOW)
    s = g.math("SQRT", g.math("SUBTRACT", 1.0, g.mul(cc, cc)), label=f"sin θ{label}")  # the node's sqrt: 0 below 0
    theta = g.math("ARCCOSINE", cc, label=f"θ{label}")  # the node clamps to [-1, 1]
    first = g.mul(s, g.math("SUBTRACT", g.math("SUBTRACT", theta, 2.0 / 3.0), g.mul(s, cc)))
    second = g.mul(g.mul(2.0 / 3.0, g.math("DIVIDE", s, cc)), g.math("SUBTRACT", 1.0, g.mul(g.mul(s, s), s)))
    taylor = g.math("SUBTRACT", HALF_PI - 2.0 / 3.0, c)
    return select(g, g.math("LESS_THAN", c, TAYLOR_BELOW), taylor, g.add(first, second), label=f"G(θ{label})")


def nodes(g, d, colour, params):
    r = params["diffuse_roughness"]
    r = g.math("MAXIMUM", r, 0.0, clamp=True, label="r in [0, 1]")
    nl, nv, t = cosine_nodes(g, d)
    if is_number(r) and r < LAMBERT_BELOW:  # a constant roughness that Cycles treats as Lambert
        return g.scale(colour, nl, label="k_d O_d (N·L)")
    rough = g.math("MAXIMUM", r, LAMBERT_BELOW)
    a = g.math("DIVIDE", 1.0, g.add(math.pi, g.mul(rough, HALF_PI - 2.0 / 3.0)), label="a")
    b = g.mul(rough, a, label="b")
    share = select(g, g.math("GREATER_THAN", t, 0.0), incidence_share_nodes(g, nl, nv), nl)
    single = g.add(g.mul(a, nl), g.mul(b, g.mul(t, share)), label="(N·L)(a + b t′)")
    rho = g.vec("MINIMUM", g.vec("MAXIMUM", colour, ZERO), ONE, label="ρ")
    api = g.mul(a, math.pi, label="π a")
    e_avg = g.add(api, g.mul(E_AVG_SLOPE, b), label="E_avg")
    gain = g.mul(1.0 / math.pi, g.math("DIVIDE", e_avg, g.math("SUBTRACT", 1.0, e_avg)))
    below = g.vec("SUBTRACT", ONE, g.scale(rho, g.math("SUBTRACT", 1.0, e_avg)), label="1 − ρ (1 − E_avg)")
    e_ms = g.vec("DIVIDE", g.scale(g.vmul(rho, rho), gain), below, label="E_ms")
    ev, el = (g.add(api, g.mul(b, g_nodes(g, c, x))) for c, x in ((nv, "o"), (nl, "i")))
    missing = g.mul(g.math("SUBTRACT", 1.0, ev), g.math("SUBTRACT", 1.0, el), label="(1 − E(N·V))(1 − E(N·L))")
    eon = g.scale(g.vadd(g.scale(ONE, single), g.scale(g.scale(e_ms, missing), nl)), math.pi, label="π eval")
    if not is_number(r):  # a live roughness: Lambert below 1e-5, as the node sets up bsdf_diffuse there
        lambert = g.math("LESS_THAN", r, LAMBERT_BELOW, label="r < 1e-5")
        eon = g.vadd(g.scale(ONE, g.mul(lambert, nl)), g.scale(eon, g.math("SUBTRACT", 1.0, lambert)))
    return g.vmul(colour, eon, label="k_d O_d π eval")


MODEL = ReflectionModel(
    name="oren-nayar-cycles",
    term="diffuse",
    title="Oren-Nayar (Cycles)",
    source="Blender 5.0 bsdf_oren_nayar.h: Fujii 2013 + EON multiple scattering (Portsmouth et al. 2024)",
    params=(ROUGHNESS,),
    numpy=numpy,
    nodes=nodes,
    mitsuba=mitsuba,
    showcase=Showcase("Diffuse", ({"diffuse_roughness": 1.0},), {"diffuse_roughness": 1.0}),
    counterpart=Counterpart(
        "ShaderNodeBsdfDiffuse",
        ("diffuse",),
        lambda params: {"Roughness": params["diffuse_roughness"]},
        exact=True,
        blender=((5, 0),),
        note="the Diffuse BSDF of Blender 5.0 at this roughness (4.2 lacks its multiple scattering, 5.3 has"
        " one rho less in it)",
    ),
)
