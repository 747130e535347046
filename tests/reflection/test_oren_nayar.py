"""Oren-Nayar as published (core/reflection/oren_nayar.py): the paper's formula in its own angles, worked
out here, at configurations covering every branch; sigma = 0 is Lambert exactly, in numpy and in the
rendered node graphs; the energy it loses, reported; and its Cycles counterpart, exact at sigma = 0 and
brighter above. The shared properties run in tests/reflection/test_every_model.py."""

import math

import numpy as np
import pytest

from illumination_lab.core import bounds, presets, reference
from illumination_lab.core.energy import albedo_and_error
from illumination_lab.core.reflection import lambert, oren_nayar
from illumination_lab.core.scene import Scene
from illumination_lab.renderers.registry import RENDERERS
from support.directions import CONFIGURATIONS, DEG, random_directions
from support.directions import directions_at as directions
from support.render import render_live

MODEL = oren_nayar.MODEL


def paper(theta_i, theta_o, dphi, sigma):
    """pi f cos(theta_i) / rho by Oren & Nayar 1994, eq. 30, in its angles: the hand value."""
    if theta_i >= math.pi / 2:
        return 0.0
    s2 = sigma * sigma
    A = 1.0 - 0.5 * s2 / (s2 + 0.33)
    B = 0.45 * s2 / (s2 + 0.09)
    alpha, beta = max(theta_i, theta_o), min(theta_i, theta_o)
    return math.cos(theta_i) * (A + B * max(0.0, math.cos(dphi)) * math.sin(alpha) * math.tan(beta))


@pytest.mark.parametrize("sigma", [0.0, 0.3, 0.6, 1.2])
@pytest.mark.parametrize("config", CONFIGURATIONS, ids=lambda c: "-".join(map(str, c)))
def test_the_paper_formula_in_its_angles(config, sigma):
    ti, pi_, to, po = (x * DEG for x in config)
    colour = np.array([0.9, 0.5, 0.2])
    got = MODEL.numpy(directions(ti, pi_, to, po), colour, {"sigma": sigma})
    np.testing.assert_allclose(got, colour * paper(ti, to, pi_ - po, sigma), rtol=1e-9, atol=1e-12)


def test_one_value_worked_by_hand():
    """sigma = 0.6, theta_i = theta_o = 60 degrees, same azimuth: A = 1 - 0.18 / 0.69 = 0.739130,
    B = 0.162 / 0.45 = 0.36, sin 60 tan 60 = 1.5, so pi f cos(theta_i) = 0.5 (0.739130 + 0.54) = 0.639565."""
    got = MODEL.numpy(directions(60 * DEG, 0.0, 60 * DEG, 0.0), np.ones(3), {"sigma": 0.6})
    np.testing.assert_allclose(got, 0.639565, atol=1e-6)


def test_sigma_zero_is_lambert_exactly():
    d, _ = random_directions()
    colour = np.array([0.9, 0.5, 0.2])
    np.testing.assert_array_equal(MODEL.numpy(d, colour, {"sigma": 0.0}), lambert.numpy(d, colour, {}))


def test_a_view_below_the_horizon_continues_the_horizon():
    """N.V <= 0 (a smoothed normal turned from the viewer) enters as N.V = 0, as Cycles clamps it: the
    value is continuous across the horizon, not a step."""
    ti, dphi = 50 * DEG, 20 * DEG
    above, below = (
        MODEL.numpy(directions(ti, dphi, 90 * DEG + e, 0.0), np.ones(3), {"sigma": 0.6}) for e in (-1e-7, 1e-7)
    )
    np.testing.assert_allclose(above, below, atol=1e-6)
    assert above[0] > paper(ti, 0.0, 0.0, 0.6) + 0.1  # the backscatter term, tan(50°) strong


def test_directional_albedo_the_published_model_loses():
    """The qualitative model is not energy normalised. At V = N its backscatter term is 0 (t = 0), so
    E = A exactly, which the integration reproduces to 1e-12. Elsewhere E stays below pbrt's 1.01 but is
    not below 1 everywhere: at sigma = 0.3 it gains 0.4 % at 89 degrees; it loses 26 % at normal incidence
    at sigma = 0.6 (docs/cycles.md tabulates 1 - E). Integration error (core/energy.py's estimate,
    the change from half the nodes): below 2e-5."""
    albedo = {}
    for sigma in (0.3, 0.6, 1.2):
        A, _ = oren_nayar.coefficients(sigma)
        assert albedo_and_error(MODEL, {"sigma": sigma}, 0.0)[0] == pytest.approx(A, abs=1e-12)
        for theta in (0, 30, 60, 80, 89):
            fine, error = albedo_and_error(MODEL, {"sigma": sigma}, theta * DEG)
            assert error < 2e-5
            albedo[sigma, theta] = fine
    assert max(albedo.values()) <= 1.01
    assert 1.0 - albedo[0.6, 0] == pytest.approx(0.18 / 0.69, abs=1e-12)  # 1 - A = 0.5 s^2 / (s^2 + 0.33)
    assert albedo[0.3, 89] > 1.0 > albedo[1.2, 89]


def scene(res=(128, 64), sigmas=(0.0, 0.3, 0.6)) -> Scene:
    desc = presets.get("oren-nayar").scene(res)
    desc.options.saturation = "none"
    for m, sigma in zip(desc.materials.values(), sigmas, strict=True):
        m.params["sigma"] = sigma
    return Scene.from_dict(desc.to_dict())  # through the gate


def test_the_preset_shows_the_flattening():
    """Lit from beside the eye, the σ = 0.6 sphere's dim tenth is far brighter relative to its peak than
    Lambert's: its limb stays lit (measured 0.36 for Lambert, 0.73 at σ = 0.6)."""
    desc = scene((256, 128))
    img, index = reference.render(desc), reference.geometry(desc)["index"]
    flatness = [np.percentile(img[index == k, 0], 10) / img[index == k, 0].max() for k in range(3)]
    assert flatness[0] < 0.4 < 0.5 < flatness[1] < 0.6 < 0.7 < flatness[2]


def test_sigma_zero_renders_as_lambert_exactly(bpy):
    """The same pixels, bit for bit, in the constant graphs and the live groups (A = 1, B = 0 exactly)."""
    desc = scene(sigmas=(0.0, 0.0, 0.0))
    lam = Scene.from_dict(desc.to_dict())
    for m in lam.materials.values():
        m.diffuse, m.params = "lambert", {"n": m.params["n"]}
    for render in (RENDERERS["nodes"].run, render_live):
        np.testing.assert_array_equal(render(desc).rgba, render(lam).rgba)


def test_the_cycles_counterpart_keeps_the_backscatter_shape_and_adds_energy(bpy):
    """r = B / A makes Fujii's A'(1 + r t / cos beta) proportional to the paper's A + B t / cos beta.
    At sigma = 0 (r = 0) Cycles' Diffuse BSDF is Lambert, the model exactly (bounds.cycles_bound);
    above, Cycles is energy normalised and adds multiple scattering: brighter on average (measured
    +0.037 at sigma = 0.3, +0.110 at 0.6 on this preset at 256 x 128: docs/cycles.md)."""
    for sigma in (0.3, 0.6):
        A, B = oren_nayar.coefficients(sigma)
        assert MODEL.counterpart.inputs({"sigma": sigma})["Roughness"] == pytest.approx(B / A)
    desc = scene()
    result = RENDERERS["cycles-matched"].run(desc, spp=1)
    p = result.passes
    P, N = p["Position"].astype(float), p["Normal"].astype(float)
    bound = bounds.cycles_bound(desc, P, N, p["index"])
    ref = reference.shade_passes(desc, P, N, p["index"])[..., :3]
    rgb = result.rgba[..., :3].astype(float)
    means = []
    for k in range(3):
        mask = (result.rgba[..., 3] > 0) & (p["index"] == k)
        if k == 0:
            assert bounds.contains(bound, rgb, mask)
        means.append(float((rgb - ref)[mask].mean()))
    assert abs(means[0]) < 1e-6 and 0.01 < means[1] < means[2]  # 4.2's, without multiple scattering: 0.020
