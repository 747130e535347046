"""Beckmann Cook-Torrance (core/reflection/beckmann.py): the papers' formulas at hand-picked directions,
its own edge cases, and Cycles' Metallic BSDF as Schlick times its lobe; the shared properties
(reciprocity, energy, nodes against numpy, the exact Glossy counterpart) run in tests/reflection/test_every_model.py."""

import math

import numpy as np
import pytest

from illumination_lab.core.reflection import beckmann
from illumination_lab.renderers.passes import render_passes
from illumination_lab.renderers.registry import RENDERERS
from support.cycles import assert_exact_in_cycles, metallic_instead_of_glossy
from support.directions import direction
from support.reflection_model import RIM_LIGHT, factor, three_spheres

MODEL = beckmann.MODEL


def walter_beckmann(theta_l, theta_v, phi, r, f0):
    """pi f cos(theta_l) with f = D G F / (4 cos(theta_l) cos(theta_v)) (Walter et al. 2007, eq. 20), from
    the angles alone: D by eq. 25; Smith's G1 by Walter's rational fit (eq. 27: (3.535 a + 2.181 a^2) /
    (1 + 2.276 a + 2.577 a^2) for a = 1 / (alpha tan theta) < 1.6, else 1), as Lambda = 1 / G1 - 1 in the
    height-correlated G = 1 / (1 + Lambda_l + Lambda_v) (Heitz 2014, eq. 99); Schlick's F; alpha = r^2."""
    alpha = r * r
    cos_lv = math.cos(theta_l) * math.cos(theta_v) + math.sin(theta_l) * math.sin(theta_v) * math.cos(phi)
    half = math.sqrt(2.0 + 2.0 * cos_lv)  # |L + V|
    cos_h = (math.cos(theta_l) + math.cos(theta_v)) / half
    tan2_h = 1.0 / cos_h**2 - 1.0
    D = math.exp(-tan2_h / alpha**2) / (math.pi * alpha**2 * cos_h**4)

    def smith_lambda(theta):
        if theta == 0.0:
            return 0.0
        a = 1.0 / (alpha * math.tan(theta))
        g1 = (3.535 * a + 2.181 * a * a) / (1.0 + 2.276 * a + 2.577 * a * a) if a < 1.6 else 1.0
        return 1.0 / g1 - 1.0

    G = 1.0 / (1.0 + smith_lambda(theta_l) + smith_lambda(theta_v))
    F = f0 + (1.0 - f0) * (1.0 - half / 2.0) ** 5
    f = D * G * F / (4.0 * math.cos(theta_l) * math.cos(theta_v))
    return math.pi * f * math.cos(theta_l)


# (theta_l, theta_v, azimuth between them, r, F0): a < 1.6 (masking on) and a > 1.6 (none) on each side
CONFIGURATIONS = [
    (0.5, 0.5, math.pi, 0.4, 1.0),  # a = 11.4 for both: G = 1
    (0.3, 1.45, 2.0, 0.4, 1.0),  # V grazing: a = 0.76, masked; L: a = 20
    (1.4, 1.35, math.pi, 0.6, 1.0),  # a = 0.48 and 0.62: both masked
    (1.2, 0.4, 2.5, 0.5, 0.04),  # L: a = 1.56, just inside the fit
    (0.0, 1.5, 0.0, 0.8, 0.5),  # L = N: Lambda_l = 0; V: a = 0.11
]


@pytest.mark.parametrize(("theta_l", "theta_v", "phi", "r", "f0"), CONFIGURATIONS)
def test_hand_values_of_walter_2007_with_heitz_smith(theta_l, theta_v, phi, r, f0):
    got = factor(MODEL, direction(theta_l, phi), direction(theta_v), {"roughness": r, "f0": f0})
    assert got == pytest.approx(walter_beckmann(theta_l, theta_v, phi, r, f0), rel=1e-12)


def test_masking_is_continuous_enough_at_the_fits_cut():
    """Walter's fit is cut to G1 = 1 at a = 1.6 (Cycles at alpha^2 tan^2 = 0.39, a = 1.601); the fit itself
    reads Lambda = -5.7e-5 there, so the term jumps by less than 1e-4 of itself across the cut."""
    alpha = 0.5**2
    theta = math.atan(1.0 / (alpha * math.sqrt(1.0 / 0.39)))  # alpha^2 tan^2 = 0.39 for V
    params = {"roughness": 0.5, "f0": 1.0}
    below, above = (factor(MODEL, direction(0.2, math.pi), direction(theta + e), params) for e in (-1e-9, 1e-9))
    assert 0.0 < above / below - 1.0 < 1e-4


@pytest.mark.parametrize(
    ("theta_l", "theta_v", "r", "why"),
    [
        (1.7, 0.3, 0.5, "N.L < 0"),
        (None, 0.3, 0.5, "N.L = 0"),
        (0.3, 1.7, 0.5, "N.V < 0"),
        (0.3, 0.3, 0.0, "r = 0: a delta lobe"),
        (0.3, 0.3, 0.003, "alpha^2 below Cycles' 2e-10"),
    ],
)
def test_edge_cases_reflect_nothing(theta_l, theta_v, r, why):
    L = np.array([-1.0, 0.0, 0.0]) if theta_l is None else direction(theta_l, math.pi)  # None: exactly N.L = 0
    assert factor(MODEL, L, direction(theta_v), {"roughness": r, "f0": 1.0}) == 0.0, why


def test_grazing_view_and_the_horizon_stay_finite():
    """N.V -> 0: finite; L = V on the horizon (N.L = N.V = N.H = 0): 0, with no NaN from the unlit side's
    arithmetic (cos^2(theta_m) enters D as at least C2_MIN)."""
    params = {"roughness": 0.5, "f0": 1.0}
    views = [factor(MODEL, direction(0.3, math.pi), direction(0.5 * math.pi - e), params) for e in (1e-3, 1e-8, 1e-12)]
    assert all(np.isfinite(views))
    horizon = np.array([1.0, 0.0, 0.0])
    assert factor(MODEL, horizon, horizon, params) == 0.0


def test_cycles_metallic_f82_with_a_white_tint_is_schlick_times_the_beckmann_lobe(bpy):
    if not hasattr(bpy.types, "ShaderNodeBsdfMetallic"):
        pytest.skip("no Metallic BSDF before Blender 4.3")
    f0s = (0.04, 0.5, 0.9)
    params = [{"roughness": r, "f0": f0} for r, f0 in zip((0.3, 0.45, 0.7), f0s, strict=True)]
    desc = three_spheres("beckmann", params, ks=1.0, size=(256, 128))
    desc.lights = [RIM_LIGHT]  # one light: Cycles samples each light of several at random
    RENDERERS["cycles-matched"].run(desc, spp=1)
    scene = bpy.data.scenes["IL Render"]
    metallic_instead_of_glossy(bpy, scene, f0s)
    objects = sorted((o for o in scene.objects if o.type == "MESH"), key=lambda o: o.pass_index)
    passes, _ = render_passes(scene, objects, normalize=False)
    assert assert_exact_in_cycles(desc, passes, passes["rgba"])["share"] < 0.5
