"""The Oren-Nayar of Blender 5.0's Diffuse BSDF (core/reflection/oren_nayar_cycles.py): hand values from
the papers' formulas (Fujii's improved Oren-Nayar, EON's multiple scattering with the exact E_FON), worked
out here in their own angles; Lambert below r = 1e-5; directional albedo within 1 % of 1 for white (energy
preserving); Cycles' own Diffuse BSDF equal to it within the bound derived for the term-matched path;
EEVEE's finding. The shared properties run in tests/reflection/test_every_model.py."""

import math

import numpy as np
import pytest

from illumination_lab.core import bounds, metrics, presets, reference
from illumination_lab.core.energy import albedo_and_error
from illumination_lab.core.reflection import lambert, oren_nayar_cycles
from illumination_lab.core.scene import Scene
from illumination_lab.renderers import eevee
from illumination_lab.renderers.registry import RENDERERS
from support.directions import CONFIGURATIONS, DEG, random_directions
from support.directions import directions_at as directions

MODEL = oren_nayar_cycles.MODEL
CONSTANT1 = 0.5 - 2.0 / (3.0 * math.pi)  # EON's constant1_FON
CONSTANT2 = 2.0 / 3.0 - 28.0 / (15.0 * math.pi)  # EON's constant2_FON


def e_fon(mu, r):
    """EON's exact directional albedo of Fujii's Oren-Nayar, E_FON(mu) = A_F + B_F / pi G(theta)."""
    AF = 1.0 / (1.0 + CONSTANT1 * r)
    s, theta = math.sqrt(1.0 - mu * mu), math.acos(mu)
    G = s * (theta - s * mu) + 2.0 / 3.0 * ((s / mu) * (1.0 - s**3) - s) if mu > 0 else math.pi / 2 - 2.0 / 3.0
    return AF + r * AF / math.pi * G


def paper(theta_i, theta_o, dphi, r, rho):
    """pi f cos(theta_i) by the papers, in their angles: Fujii's single scattering rho / pi A_F (1 + r s/t),
    s = cos(dphi) sin(theta_i) sin(theta_o), t = max(cos) where s > 0, else 1; EON's multiple scattering
    rho_ms / pi (1 - E_FON(mu_o)) (1 - E_FON(mu_i)) / (1 - avg E_FON), avg E_FON = A_F (1 + constant2 r),
    rho_ms = rho^2 avg / (1 - rho (1 - avg)). Blender 5.0 multiplies EON's multiple scattering by the
    closure's weight rho once more (5.3 does not)."""
    if theta_i >= math.pi / 2:
        return np.zeros(3)
    mu_i, mu_o = math.cos(theta_i), math.cos(theta_o)
    AF = 1.0 / (1.0 + CONSTANT1 * r)
    s = math.cos(dphi) * math.sin(theta_i) * math.sin(theta_o)
    s_over_t = s / max(mu_i, mu_o) if s > 0 else s
    f_ss = rho / math.pi * AF * (1.0 + r * s_over_t)
    avg = AF * (1.0 + CONSTANT2 * r)
    rho_ms = rho * rho * avg / (1.0 - rho * (1.0 - avg))
    f_ms = rho_ms / math.pi * (1.0 - e_fon(mu_o, r)) * (1.0 - e_fon(mu_i, r)) / (1.0 - avg)
    return math.pi * mu_i * (f_ss + rho * f_ms)


@pytest.mark.parametrize("rho", [(1.0, 1.0, 1.0), (0.72, 0.4, 0.16)], ids=["white", "orange"])
@pytest.mark.parametrize("r", [1e-5, 0.25, 0.5, 1.0])
@pytest.mark.parametrize("config", CONFIGURATIONS, ids=lambda c: "-".join(map(str, c)))
def test_the_papers_formulas_in_their_angles(config, r, rho):
    ti, pi_, to, po = (x * DEG for x in config)
    rho = np.array(rho)
    got = MODEL.numpy(directions(ti, pi_, to, po), rho, {"diffuse_roughness": r})
    np.testing.assert_allclose(got, paper(ti, to, pi_ - po, r, rho), rtol=1e-9, atol=1e-12)


def test_one_value_worked_by_hand():
    """r = 1, white, L = V = N: s = 0 and G(0 rad) = 0, so E_FON = A_F = 1 / (1 + 0.2877934) = 0.7765221,
    avg = 0.7765221 x 1.0724882 = 0.8328108, rho_ms = 1, and pi f = A_F + (1 - A_F)^2 / (1 - avg)
    = 0.7765221 + 0.0499424 / 0.1671892 = 1.0752398."""
    got = MODEL.numpy(directions(0.0, 0.0, 0.0, 0.0), np.ones(3), {"diffuse_roughness": 1.0})
    np.testing.assert_allclose(got, 1.0752398, atol=2e-7)


def test_below_1e_5_it_is_lambert_exactly_and_from_there_oren_nayar():
    d, _ = random_directions()
    colour = np.array([0.9, 0.5, 0.2])
    for r in (0.0, 9.99e-6):
        np.testing.assert_array_equal(MODEL.numpy(d, colour, {"diffuse_roughness": r}), lambert.numpy(d, colour, {}))
    rough = MODEL.numpy(d, colour, {"diffuse_roughness": 1e-5})
    assert 0.0 < np.abs(rough - lambert.numpy(d, colour, {})).max() < 1e-4  # continuous, not identical


def test_directional_albedo_of_white_is_one():
    """pbrt's energy test, E(V) <= 1.01, over angles and roughnesses; for white E is 1 to the integration
    error (core/energy.py: below 2e-5), the multiple scattering restoring exactly what Fujii's single
    scattering loses (1 - E_FON, up to 0.22 at r = 1). A colour loses more than EON's rho^2 would: 5.0's
    extra rho (measured E = 0.731 for rho = 0.8, r = 1, V = N)."""
    for r in (1e-5, 0.1, 0.5, 1.0):
        for theta in (0, 30, 60, 80, 89):
            fine, error = albedo_and_error(MODEL, {"diffuse_roughness": r}, theta * DEG)
            assert error < 2e-5
            assert fine == pytest.approx(1.0, abs=2e-5), (r, theta, fine)
    # At V = N and r = 1 single scattering reflects E_FON(1) = A_F of rho; EON's multiple scattering adds
    # rho_ms (1 - A_F) (its integral over L is pi (1 - avg) times f_ms's), 5.0 that times rho once more.
    rho, single, avg = 0.8, e_fon(1.0, 1.0), (1.0 + CONSTANT2) / (1.0 + CONSTANT1)
    rho_ms = rho * rho * avg / (1.0 - rho * (1.0 - avg))
    coloured = albedo_and_error(MODEL, {"diffuse_roughness": 1.0}, 0.0, colour=np.full(3, rho))[0][0]
    assert coloured == pytest.approx(rho * single + rho * rho_ms * (1.0 - single), abs=1e-4)
    assert coloured < rho * single + rho_ms * (1.0 - single) - 0.01  # what EON itself reflects


def scene(res=(128, 64), roughness=(0.0, 0.5, 1.0), Od=(0.9, 0.5, 0.2)) -> Scene:
    """The oren-nayar preset with Cycles' model, roughness 0 (the Lambert branch), 0.5 and 1, coloured."""
    desc = presets.get("oren-nayar").scene(res)
    desc.options.saturation = "none"
    for m, r in zip(desc.materials.values(), roughness, strict=True):
        m.diffuse, m.params, m.Od = "oren-nayar-cycles", {"diffuse_roughness": r, "n": m.params["n"]}, Od
    return Scene.from_dict(desc.to_dict())  # through the gate


def test_cycles_diffuse_bsdf_is_this_model_within_the_derived_bound(bpy):
    """One point light, direct light only: Cycles' Diffuse BSDF at each roughness, rendered, lies within
    bounds.cycles_bound of the model on the render's own passes, every pixel (docs/conventions.md,
    Exact counterparts); measured: 3e-7 at most, 0.045 of the bound. On 4.2 (no multiple scattering)
    and 5.3 (one rho less in it) the closure is another formula: docs/cycles.md."""
    desc = scene()
    result = RENDERERS["cycles-matched"].run(desc, spp=1)
    p = result.passes
    P, N = p["Position"].astype(float), p["Normal"].astype(float)
    bound = bounds.cycles_bound(desc, P, N, p["index"])
    covered = result.rgba[..., 3] > 0
    rgb = result.rgba[..., :3].astype(float)
    ref = reference.shade_passes(desc, P, N, p["index"])[..., :3]
    lambert_difference = np.abs(ref - reference.shade_passes(scene(roughness=(0.0,) * 3), P, N, p["index"])[..., :3])
    assert lambert_difference[covered].max() > 0.1  # the roughness shows, far above the bound
    if bpy.app.version[:2] != (5, 0):
        assert not bounds.contains(bound, rgb, covered)
        return
    outside = ((rgb < bound.lo) | (rgb > bound.hi)) & covered[..., None]
    worst = np.abs(rgb - ref)[covered].max()
    assert not outside.any(), f"{outside.sum()} values outside the derived bound; largest error {worst:.3g}"
    assert bounds.share(bound, ref, rgb, covered) < 0.5


def test_eevee_ignores_the_diffuse_roughness(bpy):
    """EEVEE's Diffuse BSDF is Lambert at every roughness: at roughness 0.5 and 1, under the slides' light,
    its render is the Lambert reference to a median of 2.3e-4 (5.0; at most 5e-3, half floats and the
    terminator), the model a median 0.010 and up to 0.17 away. 4.2's EEVEE Next darkens spots (and loses
    the oren-nayar preset's light beside the eye on some spheres: docs/cycles.md): only medians there."""
    desc, flat = scene(Od=(1.0, 1.0, 1.0)), scene(roughness=(0.0,) * 3, Od=(1.0, 1.0, 1.0))
    for d in (desc, flat):
        d.lights[0].location = presets.slide_point(2, 2, 2)
    result = RENDERERS["eevee"].run(desc, spp=4)
    geo = reference.geometry(desc)
    inside = (result.rgba[..., 3] > 0.99) & np.isin(geo["index"], [1, 2])
    inside &= metrics.away_from_edges(geo["index"], geo["index"], band=2)
    as_lambert = np.abs(result.rgba[..., :3] - reference.render(flat)[..., :3])[inside]
    as_rough = np.abs(result.rgba[..., :3] - reference.render(desc)[..., :3])[inside]
    assert np.median(as_lambert) < 1e-3 < 5e-3 < np.median(as_rough)
    if eevee.engine_id() != "BLENDER_EEVEE_NEXT":
        assert as_lambert.max() < 1e-2 < 0.1 < as_rough.max()
