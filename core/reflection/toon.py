"""Blender's Toon BSDF, as the Cycles closure Blender 5.0 ships computes it (kernel/closure/bsdf_toon.h,
adapted from OSL, set up by svm/closure.h from the node's Size and Smooth): two models, one per term,
since the node's `component` picks the closure, the bounce kind and the axis of the lobe.

    theta_max = clamp(size, 1e-5, 1) pi/2,  w = saturate(smooth) pi/2,  s = min(theta_max + w, pi/2)
    i(a) = 1 for a < theta_max;  1 - (a - theta_max) / w for a < theta_max + w;  0 beyond
    eval = i(a) / (2 pi (1 - cos s))  for a < s, else 0: the cone's uniform pdf times the ramp

`toon-diffuse` (component DIFFUSE) takes a = acos(max(N.L, 0)), the light's angle from N: a band of
constant light, no N.L falloff. `toon-glossy` (GLOSSY) takes a = acos(max(R.V, 0)), R the mirror of the
light (S6; Cycles mirrors the viewer, the same cosine), on the side both lit and seen. Cycles' 1 - cos s
is s^2 / 2 for s <= 0.02 (one_minus_cos).

Under I = I_L pi f (N.L) (docs/conventions.md) a BSDF node of colour C computes C eval, so the term is
C pi eval = C i(a) / (2 (1 - cos s)): the closure is normalised over its cone, so a smaller size is a
brighter band (k_d I_L / (2 (1 - cos 45 deg)) = 1.71 k_d I_L at size 0.5). The counterpart, the Toon
BSDF of that component, Size and Smooth, of colour k_d O_d or k_s O_s, is exact.
"""

import math
from collections.abc import Callable

import numpy as np

from ..fold import is_constant
from ..parameters import Param
from .base import Counterpart, Edges, ReflectionModel, Showcase, SphereRow, Width
from .mitsuba_bsdf import Sampling, normal, plugin
from .mitsuba_bsdf import cone as cone_draw
from .oren_nayar_cycles import select

HALF_PI = math.pi / 2.0
SIZE_FLOOR = 1.0e-5  # bsdf_toon_setup_common clamps the size to [1e-5, 1]
TAYLOR_BELOW = 0.02  # one_minus_cos: below this cone angle, s^2 / 2


def size_param(component: str) -> Param:
    return Param(
        f"{component}_toon_size",
        f"{component.title()} Toon Size",
        0.5,  # the node's own default, as Smooth's 0
        0.0,
        1.0,
        f"Size of the {component} Toon band: its full-light angle over 90 degrees (Cycles' Toon BSDF Size)",
        "FACTOR",
    )


def smooth_param(component: str) -> Param:
    return Param(
        f"{component}_toon_smooth",
        f"{component.title()} Toon Smooth",
        0.0,
        0.0,
        1.0,
        f"Smooth of the {component} Toon band: the angle over 90 degrees of its linear fall to 0; 0 is a hard edge",
        "FACTOR",
    )


def cone(size, smooth):
    """(theta, w, s): the band's full-light angle, its ramp's width and the cone the closure samples."""
    theta = np.clip(size, SIZE_FLOOR, 1.0) * HALF_PI
    w = np.clip(smooth, 0.0, 1.0) * HALF_PI
    return theta, w, np.minimum(theta + w, HALF_PI)


def toon(cosine, size, smooth):
    """pi eval for the cosine of the angle a from the lobe's axis (N or R), per bsdf_toon.h."""
    theta, w, reach = cone(size, smooth)
    a = np.arccos(np.clip(cosine, 0.0, 1.0))  # safe_acosf(fmaxf(cos, 0))
    ramp = 1.0 - (a - theta) / np.where(w > 0.0, w, 1.0)  # used only where w > 0: theta <= a < theta + w
    band = np.where(a < theta, 1.0, np.where(a < theta + w, ramp, 0.0))
    one_minus_cos = np.where(reach > TAYLOR_BELOW, 1.0 - np.cos(reach), 0.5 * (reach * reach))
    # Where cos <= 0, a = pi/2 is never below the cone's angle: 0 in any arithmetic; said here, so that the
    # float32 bound (core/bounds.py) knows it too, rather than taking both sides of a < pi/2 there.
    return np.where(a < reach, band, 0.0) * (cosine > 0.0) * (0.5 / one_minus_cos)


def one_minus_cos(reach: float) -> float:
    """Cycles' one_minus_cos of the cone's angle, as `toon` takes it."""
    return 1.0 - math.cos(reach) if reach > TAYLOR_BELOW else 0.5 * reach * reach


def toon_dr(dr, cosine, size, smooth):
    """toon() over Dr.Jit arrays (mitsuba_bsdf.py)."""
    theta, w, reach = (float(x) for x in cone(size, smooth))
    a = dr.acos(dr.clip(cosine, 0.0, 1.0))
    ramp = 1.0 - (a - theta) / (w if w > 0.0 else 1.0)
    band = dr.select(a < theta, 1.0, dr.select(a < theta + w, ramp, 0.0))
    inside = (a < reach) & (cosine > 0.0)
    return dr.select(inside, band, 0.0) * (0.5 / one_minus_cos(reach))


def toon_sampling(key: str, axis: Callable) -> Sampling:
    """The closure's own sampling (bsdf_toon.h): uniform in its cone about axis(wi) (N or the viewer's mirror
    direction), of solid angle 2 pi (1 - cos s) taken exactly as 2 pi 2 sin^2(s / 2): the weight is the band,
    at most 1, and the draws cover all the band lights, nothing more."""

    def spread(params):
        _, _, reach = cone(params[f"{key}_toon_size"], params[f"{key}_toon_smooth"])
        return float(reach), 2.0 * math.sin(0.5 * float(reach)) ** 2

    def draw(wi, u, params):
        return cone_draw(axis(wi), u, spread(params)[1]), True

    def density(d, params):
        import mitsuba as mi

        reach, size = spread(params)
        inside = d.dr.acos(d.dr.clip(d.dr.dot(d.wo, axis(d.wi)), -1.0, 1.0)) < reach
        return d.dr.select(inside, 1.0 / (2.0 * math.pi * size), 0.0) * mi.Float(1.0)

    return Sampling(draw, density)


def toon_nodes(g, cosine, size, smooth):
    theta = g.mul(g.math("MINIMUM", g.math("MAXIMUM", size, SIZE_FLOOR), 1.0), HALF_PI, label="θ max")
    w = g.mul(g.math("MAXIMUM", smooth, 0.0, clamp=True), HALF_PI, label="smooth angle")
    a = g.math("ARCCOSINE", g.math("MAXIMUM", cosine, 0.0, clamp=True), label="angle")
    reach = g.math("MINIMUM", g.add(theta, w), HALF_PI, label="cone angle")
    band = 0.0  # a hard edge (w = 0) has no ramp
    if not is_constant(w, 0.0):
        ramp = g.math("SUBTRACT", 1.0, g.math("DIVIDE", g.math("SUBTRACT", a, theta), w), label="ramp")
        band = g.mul(g.math("LESS_THAN", a, g.add(theta, w)), ramp)
    band = select(g, g.math("LESS_THAN", a, theta), 1.0, band)
    cone = g.math("SUBTRACT", 1.0, g.math("COSINE", reach))
    taylor = g.mul(0.5, g.mul(reach, reach))
    one_minus_cos = select(g, g.math("GREATER_THAN", reach, TAYLOR_BELOW), cone, taylor)
    gain = g.math("DIVIDE", 0.5, one_minus_cos, label="1 / (2 (1 − cos s))")
    inside = g.mul(g.math("LESS_THAN", a, reach), g.math("GREATER_THAN", cosine, 0.0), label="in the cone")
    return g.mul(g.mul(inside, band), gain, label="π eval")


def diffuse_numpy(d, colour, params):
    return colour * toon(d.NL, params["diffuse_toon_size"], params["diffuse_toon_smooth"])


def diffuse_lobe(d, colour, params):
    return colour * toon_dr(d.dr, d.NL, params["diffuse_toon_size"], params["diffuse_toon_smooth"])


def glossy_lobe(d, colour, params):
    value = toon_dr(d.dr, d.RV, params["glossy_toon_size"], params["glossy_toon_smooth"])
    return colour * (value * (d.lit * d.seen))


def mirror(wi):
    import mitsuba as mi

    return mi.reflect(wi)


DIFFUSE_SAMPLING, GLOSSY_SAMPLING = toon_sampling("diffuse", normal), toon_sampling("glossy", mirror)


def diffuse_mitsuba(params, colour):
    """This closure exactly, as a Mitsuba BSDF written in Python."""
    return plugin("toon_diffuse", diffuse_lobe, colour, params, DIFFUSE_SAMPLING, "diffuse")


def glossy_mitsuba(params, colour):
    """This closure exactly, as a Mitsuba BSDF written in Python."""
    return plugin("toon_glossy", glossy_lobe, colour, params, GLOSSY_SAMPLING, "specular")


def diffuse_nodes(g, d, colour, params):
    value = toon_nodes(g, d.NL, params["diffuse_toon_size"], params["diffuse_toon_smooth"])
    return g.scale(colour, value, label="k_d O_d π eval (toon)")


def glossy_numpy(d, colour, params):
    value = toon(d.RV, params["glossy_toon_size"], params["glossy_toon_smooth"])
    return colour * (value * (d.lit * d.seen))


def glossy_nodes(g, d, colour, params):
    value = toon_nodes(g, d.RV, params["glossy_toon_size"], params["glossy_toon_smooth"])
    both = g.mul(d.lit, d.seen, label="lit and seen")
    return g.scale(colour, g.mul(value, both), label="k_s O_s π eval (toon)")


def edges(component: str, axis: str) -> Edges:
    """The band's circles about its axis: the step (or the ramp's start) at theta, the ramp's end and the
    cone's cap, where the albedo quadrature must not straddle them (core/energy.py `rings`)."""
    key = component.lower()

    def angles(params):
        theta, w, reach = cone(params[f"{key}_toon_size"], params[f"{key}_toon_smooth"])
        return float(theta), float(theta + w), float(reach)

    return Edges(axis, angles)


def blinn_of_size(size: float) -> float:
    """The Blinn exponent n' of (N.H)^n' as wide as the glossy toon's hard highlight at `size`: the step from
    full light to none at theta = size pi/2 from R is where it crosses half its height, and (N.H)^n' halves
    at half that angle in the plane of incidence (translate.blinn_exponent's R-V = 2 N-H), so
    cos(theta / 2)^n' = 1/2, n' = -ln 2 / ln cos(theta / 2); 2 at size 1, 2.2e10 at Cycles' floor 1e-5.
    To Phong's (R.V)^n, a function of R.V as the toon is, it gives cos(theta)^n = 1/2 in every plane. A
    smooth w moves the half height to theta + w / 2, which a map of the size alone does not see."""
    half = 0.5 * float(np.clip(size, SIZE_FLOOR, 1.0)) * HALF_PI
    return -math.log(2.0) / math.log1p(-2.0 * math.sin(0.5 * half) ** 2)  # ln cos, exact for a tiny angle


def size_of_blinn(blinn: float) -> float:
    """The inverse of blinn_of_size: size = (4 / pi) acos(2^(-1/n')); 1, the widest toon, for n' <= 2."""
    return 1.0 if blinn <= 2.0 else 2.0 * math.acos(2.0 ** (-1.0 / blinn)) / HALF_PI


def counterpart(component: str, scatters: str) -> Counterpart:
    key = component.lower()
    return Counterpart(
        "ShaderNodeBsdfToon",
        (scatters,),
        lambda params: {"Size": params[f"{key}_toon_size"], "Smooth": params[f"{key}_toon_smooth"]},
        {"component": component},
        exact=True,
        note=f"Cycles' Toon BSDF, {key}, at this Size and Smooth: the model is its closure",
    )


SOURCE = "Blender Toon BSDF (Cycles 5.0 bsdf_toon.h, from OSL)"
# The lecture's Phong sphere (T4's left: k_a = k_d = 0.4, k_s = 0.8, n = 20) beside toon spheres of the
# same coefficients: a hard band and highlight, then the same softened.
TOON = {"ka": 0.4, "kd": 0.4, "ks": 0.8, "diffuse": "toon-diffuse", "specular": "toon-glossy"}
HARD = {"diffuse_toon_size": 0.5, "glossy_toon_size": 0.2}
SOFT = {**HARD, "diffuse_toon_smooth": 0.15, "glossy_toon_smooth": 0.05}

DIFFUSE = ReflectionModel(
    name="toon-diffuse",
    term="diffuse",
    reciprocal=False,  # the ramp reads the light's angle to N alone: f = g(N.L) / (N.L)
    title="Toon (diffuse)",
    source=SOURCE,
    params=(size_param("diffuse"), smooth_param("diffuse")),
    numpy=diffuse_numpy,
    nodes=diffuse_nodes,
    mitsuba=diffuse_mitsuba,
    counterpart=counterpart("DIFFUSE", "diffuse"),
    edges=edges("DIFFUSE", "normal"),
    # hard, it keeps all (normalised over its cone, which lies in the hemisphere); a ramp loses, alike at every view
    showcase=Showcase("Toon", ({}, {"diffuse_toon_smooth": 0.3}), {}),
    presets=(
        SphereRow(
            "toon",
            "T4; Blender Toon BSDF",
            "Toon against Phong",
            "T4's Phong sphere (k_a 0.4, k_d 0.4, k_s 0.8, n 20) beside Toon diffuse size 0.5 and glossy size 0.2,"
            " hard (smooth 0) and soft (0.15, 0.05)",
            ({"ka": 0.4, "kd": 0.4, "ks": 0.8, "n": 20.0}, {**TOON, **HARD}, {**TOON, **SOFT}),
            names=("Phong", "Hard", "Soft"),
        ),
    ),
)

GLOSSY = ReflectionModel(
    name="toon-glossy",
    term="specular",
    reciprocal=False,  # f = g(R.L) / (N.L): R.L is symmetric in L and V, N.L is not
    title="Toon (glossy)",
    source=SOURCE,
    params=(size_param("glossy"), smooth_param("glossy")),
    numpy=glossy_numpy,
    nodes=glossy_nodes,
    mitsuba=glossy_mitsuba,
    counterpart=counterpart("GLOSSY", "glossy"),
    edges=edges("GLOSSY", "mirror"),
    # 1 until the cone about R meets the horizon, at theta_V = 90 degrees - s, then its share above it
    showcase=Showcase(
        "Toon",
        ({"glossy_toon_size": 0.2}, {"glossy_toon_size": 0.5}, {"glossy_toon_size": 0.5, "glossy_toon_smooth": 0.3}),
        {"glossy_toon_size": 0.5},
        translate=(0.1, 0.2, 0.5),
    ),
    width=Width("glossy_toon_size", blinn_of_size, size_of_blinn, (0.005, 1.0), "Toon"),
    presets=(
        SphereRow(
            "toon-glossy",
            "T4; Blender Toon BSDF",
            "Toon highlights",
            "T4's Lambert diffuse (k_a 0.4, k_d 0.4) with a Toon glossy highlight of k_s 0.2, size 0.1 / 0.2 / 0.35,"
            " smooth 0 / 0.05 / 0.15",
            tuple(
                {
                    "ka": 0.4,
                    "kd": 0.4,
                    "ks": 0.2,
                    "specular": "toon-glossy",
                    "glossy_toon_size": size,
                    "glossy_toon_smooth": smooth,
                }
                for size, smooth in ((0.1, 0.0), (0.2, 0.05), (0.35, 0.15))
            ),
        ),
    ),
)

MODELS = (DIFFUSE, GLOSSY)  # this file's two models, one per term
