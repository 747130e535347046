"""Closed-form maps between the reflection models' parameters: the width of one model's highlight in
another's terms (no bpy). Each says what it matches and where it comes from; core/fitting.py fits the
same maps by least squares on the lobes and measures what each leaves (docs/models.md).

The common currency is the Blinn exponent n' of (N.H)^n': each model file declares its width (base.Width)
with one of the builders below, and the registry's `blinn_of` takes any model's width there, `from_blinn`
takes it on to any model, so `closed_form` maps every specular model to every other
(core/reflection/__init__.py).
"""

from __future__ import annotations

import math

from .base import Width


def beckmann_roughness(n: float) -> float:
    """Cycles' Roughness input of the Beckmann lobe that stands for a Blinn lobe (N.H)^n: alpha =
    sqrt(2 / (n + 2)) (Walter et al. 2007, the Phong distribution's match), and Cycles squares its
    roughness into alpha, so r = alpha^(1/2)."""
    return (2.0 / (n + 2.0)) ** 0.25


def blinn_exponent(n: float) -> float:
    """The exponent n' of (N.H)^n' whose highlight is as wide as (R.V)^n's, in closed form.

    In the plane of incidence the angle between R and V is exactly twice the angle between N and H, at
    any angle of incidence (H bisects L and V, R mirrors L). (R.V)^n falls to half at cos(delta) =
    2^(-1/n); (N.H)^n' must fall to half at the half angle, cos(delta / 2)^n' = 1/2, so
    n' = -2 ln 2 / ln((1 + 2^(-1/n)) / 2) = 4n + ln 2 + O(1/n): the familiar n' = 4n of the peak's
    curvature, cos(2 theta)^n ~ exp(-2 n theta^2) = cos(theta)^(4n) to second order. Across the plane of
    incidence the relation is theta_H = delta / (2 cos theta_i) instead, so away from normal incidence
    the two highlights keep different shapes. n = 0 gives the limit n -> 0, n' = 2.
    """
    a = math.log(2.0) / n if n > 0.0 else math.inf  # 2^(-1/n) = exp(-a)
    return -2.0 * math.log(2.0) / math.log1p(0.5 * math.expm1(-a))  # log1p/expm1: exact up to n = 1e6


def beckmann_alpha(n: float) -> float:
    """Beckmann's alpha of the microfacet distribution (N.H)^n normalised (Walter et al. 2007): the same
    peak 1 / (pi alpha^2) = (n + 2) / (2 pi), and the same width as n grows."""
    return math.sqrt(2.0 / (n + 2.0))


GGX_PER_BECKMANN = math.sqrt(math.log(2.0) / (math.sqrt(2.0) - 1.0))


def ggx_alpha(beckmann: float) -> float:
    """GGX's alpha whose half maximum in tan(theta_m) is Beckmann's of alpha `beckmann`: exp(-t^2 / a^2) is
    1/2 at t^2 = a^2 ln 2, and a'^4 / (a'^2 + t^2)^2 at t^2 = a'^2 (sqrt 2 - 1), so a' = a sqrt(ln 2 /
    (sqrt 2 - 1)). Same core, GGX's longer tail."""
    return beckmann * GGX_PER_BECKMANN


def roughness(alpha: float) -> float:
    """Cycles' Roughness input for a microfacet alpha: Cycles squares it."""
    return math.sqrt(alpha)


def phong_exponent(blinn: float) -> float:
    """The inverse of blinn_exponent: the n of (R.V)^n whose highlight is as wide as (N.H)^blinn's in the
    plane of incidence. cos(delta / 2) = 2^(-1/n') gives cos(delta) = 2^(1 - 2/n') - 1, and
    cos(delta)^n = 1/2; n' <= 2 (blinn_exponent(0)) gives 0."""
    if blinn <= 2.0:
        return 0.0
    return -math.log(2.0) / math.log1p(2.0 * math.expm1(-2.0 * math.log(2.0) / blinn))


def blinn_of_beckmann(alpha: float) -> float:
    """The inverse of beckmann_alpha: the exponent of the distribution (N.H)^n that Beckmann's alpha
    matches, n = 2 / alpha^2 - 2 (Walter et al. 2007, section 5.2)."""
    return 2.0 / (alpha * alpha) - 2.0


def beckmann_of_ggx(alpha: float) -> float:
    """The inverse of ggx_alpha: Beckmann's alpha of GGX's half-maximum width."""
    return alpha / GGX_PER_BECKMANN


# The widths the model files declare (base.Width): the exponent of the Phong family, in R.V or in N.H,
# and the microfacet lobes' roughness r or Ward's alpha. Ward's alpha is Beckmann's: the same Gaussian of
# slopes exp(-tan^2 / alpha^2) (core/reflection/ward.py).
EXPONENT_SEARCH = (0.05, 1.0e5)


def phong_width(header: str, rung: int | None = None) -> Width:
    """The width of (R.V)^n: its n, through blinn_exponent."""
    return Width("n", blinn_exponent, phong_exponent, EXPONENT_SEARCH, header, rung)


def blinn_width(header: str, rung: int | None = None) -> Width:
    """The width of (N.H)^n: its n is n'."""
    return Width("n", float, float, EXPONENT_SEARCH, header, rung)


def beckmann_width(header: str, rung: int | None = None) -> Width:
    """The width of Beckmann's lobe at Cycles' roughness r (alpha = r^2), through Walter et al.'s match."""
    return Width(
        "roughness",
        lambda r: blinn_of_beckmann(r * r),
        lambda n: roughness(beckmann_alpha(n)),
        (0.01, 1.0),
        header,
        rung,
        mirror=True,
    )


def ggx_width(header: str, rung: int | None = None) -> Width:
    """The width of GGX's lobe at roughness r: Beckmann's of the same half-maximum width (ggx_alpha)."""
    return Width(
        "roughness",
        lambda r: blinn_of_beckmann(beckmann_of_ggx(r * r)),
        lambda n: roughness(ggx_alpha(beckmann_alpha(n))),
        (0.01, 1.0),
        header,
        rung,
        mirror=True,
    )


def ward_width(header: str, rung: int | None = None) -> Width:
    """The width of Ward's lobe at its own alpha, Beckmann's alpha (no squaring: not Cycles' roughness)."""
    return Width("ward_alpha", blinn_of_beckmann, beckmann_alpha, (0.005, 1.0), header, rung, mirror=True)
