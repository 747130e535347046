"""GGX Cook-Torrance (core/reflection/ggx.py): the papers' formulas at hand-picked directions, its own edge
cases, Cycles' Metallic BSDF as Schlick times its lobe, and its preset's tails; the shared properties
(reciprocity, energy, nodes against numpy, the exact Glossy counterpart) run in tests/reflection/test_every_model.py."""

import math

import numpy as np
import pytest

from illumination_lab.core import presets, reference
from illumination_lab.core.energy import albedo_and_error
from illumination_lab.core.reflection import ggx, lambert
from illumination_lab.renderers.passes import render_passes
from illumination_lab.renderers.registry import RENDERERS
from support.cycles import assert_exact_in_cycles, metallic_instead_of_glossy
from support.directions import direction
from support.reflection_model import RIM_LIGHT, factor, three_spheres

MODEL = ggx.MODEL


def walter_ggx(theta_l, theta_v, phi, r, f0):
    """pi f cos(theta_l) with f = D G F / (4 cos(theta_l) cos(theta_v)) (Walter et al. 2007, eq. 20), from
    the angles alone: D by eq. 33, the height-correlated G = 1 / (1 + Lambda_l + Lambda_v) (Heitz 2014,
    eq. 99) with GGX's Lambda (eq. 72), Schlick's F at the half angle, alpha = r^2. phi is the azimuth
    between L and V."""
    alpha = r * r
    cos_lv = math.cos(theta_l) * math.cos(theta_v) + math.sin(theta_l) * math.sin(theta_v) * math.cos(phi)
    half = math.sqrt(2.0 + 2.0 * cos_lv)  # |L + V|
    cos_h = (math.cos(theta_l) + math.cos(theta_v)) / half
    tan2_h = 1.0 / cos_h**2 - 1.0
    D = alpha**2 / (math.pi * cos_h**4 * (alpha**2 + tan2_h) ** 2)

    def smith_lambda(theta):
        return (-1.0 + math.sqrt(1.0 + alpha**2 * math.tan(theta) ** 2)) / 2.0

    G = 1.0 / (1.0 + smith_lambda(theta_l) + smith_lambda(theta_v))
    F = f0 + (1.0 - f0) * (1.0 - half / 2.0) ** 5  # cos(theta_d) = L.H = |L + V| / 2
    f = D * G * F / (4.0 * math.cos(theta_l) * math.cos(theta_v))
    return math.pi * f * math.cos(theta_l)


# (theta_l, theta_v, azimuth between them, r, F0): the mirror configuration, off it, grazing, Fresnel
CONFIGURATIONS = [
    (0.5, 0.5, math.pi, 0.4, 1.0),
    (0.3, 0.7, 2.0, 0.4, 1.0),
    (0.0, 0.0, 0.0, 0.6, 1.0),
    (1.2, 0.4, 2.5, 0.3, 0.04),
    (1.45, 1.4, math.pi, 0.8, 0.5),
    (0.9, 1.5, 1.0, 1.0, 0.0),
]


@pytest.mark.parametrize(("theta_l", "theta_v", "phi", "r", "f0"), CONFIGURATIONS)
def test_hand_values_of_walter_2007_with_heitz_smith(theta_l, theta_v, phi, r, f0):
    got = factor(MODEL, direction(theta_l, phi), direction(theta_v), {"roughness": r, "f0": f0})
    assert got == pytest.approx(walter_ggx(theta_l, theta_v, phi, r, f0), rel=1e-12)


def test_the_peak_at_normal_incidence_is_one_over_four_alpha_squared():
    """L = V = N: D = 1 / (pi alpha^2), G = 1, F = 1, so pi f (N.L) = 1 / (4 alpha^2): 4 at r = 0.5."""
    assert factor(MODEL, direction(0.0), direction(0.0), {"roughness": 0.5, "f0": 1.0}) == pytest.approx(4.0)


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
    got = factor(MODEL, L, direction(theta_v), {"roughness": r, "f0": 1.0})
    assert got == 0.0, why


def test_just_above_the_delta_threshold_the_lobe_is_finite_and_tall():
    r = 0.0039  # alpha^2 = 2.3e-10
    peak = factor(MODEL, direction(0.0), direction(0.0), {"roughness": r, "f0": 1.0})
    assert peak == pytest.approx(1.0 / (4.0 * r**4), rel=1e-9)


def test_grazing_view_and_the_horizon_stay_finite():
    """N.V -> 0 with L fixed: G / N.V tends to a finite limit (N.V below COS_MIN is taken as COS_MIN);
    L = V on the horizon (N.L = N.V = N.H = 0): 0, with no NaN from the unlit side's arithmetic."""
    params = {"roughness": 0.5, "f0": 1.0}
    values = [factor(MODEL, direction(0.3, math.pi), direction(0.5 * math.pi - e), params) for e in (1e-3, 1e-8, 1e-12)]
    assert all(np.isfinite(values)) and max(values) < 1.0
    horizon = np.array([1.0, 0.0, 0.0])
    assert factor(MODEL, horizon, horizon, params) == 0.0


def test_the_albedo_integrator_gives_lambert_one():
    for theta_v in (0.0, 1.0, 1.5):
        value, error = albedo_and_error(lambert.MODEL, {}, theta_v)
        assert abs(value - 1.0) < 1e-6 and error < 1e-5


def ggx_scene(size=(96, 48)):
    params = [{"roughness": 0.3, "f0": 1.0}, {"roughness": 0.5, "f0": 0.04}, {"roughness": 0.9, "f0": 0.5}]
    return three_spheres("ggx", params, Os=[(1.0, 1.0, 1.0), (0.9, 0.6, 0.3), (0.2, 0.5, 1.0)], size=size)


def test_cycles_metallic_f82_with_a_white_tint_is_schlick_times_the_same_lobe(bpy):
    """F0 < 1: Cycles' Metallic BSDF, F82 with edge tint 1, has b = 0 (bsdf_microfacet_setup_fresnel_f82_tint),
    so its Fresnel is mix(F0, 1, (1 - V.H)^5), Schlick's, on the same single-scatter GGX lobe."""
    if not hasattr(bpy.types, "ShaderNodeBsdfMetallic"):
        pytest.skip("no Metallic BSDF before Blender 4.3")
    f0s = (0.04, 0.5, 0.9)
    params = [{"roughness": r, "f0": f0} for r, f0 in zip((0.3, 0.45, 0.7), f0s, strict=True)]
    desc = three_spheres("ggx", params, ks=1.0, size=(256, 128))
    desc.lights = [RIM_LIGHT]  # one light: Cycles samples each light of several at random
    RENDERERS["cycles-matched"].run(desc, spp=1)  # builds the term-matched scene; its Glossy lacks F
    scene = bpy.data.scenes["IL Render"]
    metallic_instead_of_glossy(bpy, scene, f0s)
    objects = sorted((o for o in scene.objects if o.type == "MESH"), key=lambda o: o.pass_index)
    passes, _ = render_passes(scene, objects, normalize=False)
    measured = assert_exact_in_cycles(desc, passes, passes["rgba"])
    assert measured["share"] < 0.5, measured


def test_ggx_vs_beckmann_shows_the_tails():
    """The preset's spheres, specular only: at the same alpha GGX lights more of the sphere than Beckmann
    does (its tan^-4 tail), and the third sphere's alpha gives GGX Beckmann's half-maximum width."""
    alpha, wide = ggx.TAIL_R**2, ggx.SAME_CORE_R**2
    t2 = alpha**2 * math.log(2.0)  # Beckmann: exp(-t^2 / alpha^2) = 1/2

    def ggx_over_peak(a, tan2):  # D(t) / D(0) without the cos^4, which both share
        return a**4 / (a**2 + tan2) ** 2

    assert ggx_over_peak(wide, t2) == pytest.approx(0.5, rel=1e-12)
    desc = presets.get("ggx-vs-beckmann").scene((256, 128))
    desc.options.ambient = False
    rgba = reference.render(desc)
    index = reference.geometry(desc)["index"]
    lit = [float(np.mean(rgba[index == k, 0] > 0.02)) for k in range(3)]  # the share of each sphere that glows
    assert lit[1] > 1.3 * lit[0] and lit[2] > lit[1], lit
