"""The energy audit (core/energy.py, renderers/furnace.py): the directional albedo against closed forms,
with the stated error covering the truth; the numpy white furnace reading each pixel's albedo; Cycles'
white furnace equal to it for the exact counterparts, within its stated noise; and S11's saturation
traced to its cause, by hand."""

import math

import numpy as np
import pytest

from illumination_lab.core import energy, presets, reference
from illumination_lab.core.camera import view_vectors
from illumination_lab.core.reflection import MODELS
from illumination_lab.core.scene import Material
from support.stress import STRESS

FAST = (64, 128)  # the furnace tests' quadrature nodes: the stated error says what they cost


@pytest.mark.parametrize("theta", [0.0, 0.7, 1.4, 1.55])
def test_lambert_reflects_exactly_kd(theta):
    colour = np.array([0.8, 0.5, 0.2])
    value, error = energy.albedo_and_error(MODELS["lambert"], {}, theta, colour)
    np.testing.assert_allclose(value, colour, rtol=0, atol=1e-13)  # float64's rounding over 131072 nodes
    assert (error < 1e-13).all()


@pytest.mark.parametrize("n", [0.0, 1.0, 20.0, 1000.0])
def test_closed_forms_at_normal_incidence(n):
    """(n + 2) / (2 pi) normalises cos^n against the cosine: normalised Phong reflects exactly 1 at V = N.
    The slides' (R.V)^n, without the cosine, reflects (1 / pi) 2 pi / (n + 1) = 2 / (n + 1); their (N.H)^n,
    with N.H = cos(theta_L / 2) at V = N, 8 (1 - 2^(-(n + 2) / 2)) / (n + 2)."""
    want = {
        "phong-normalized": 1.0,
        "phong": 2.0 / (n + 1.0),
        "blinn-phong": 8.0 * (1.0 - 2.0 ** (-(n + 2.0) / 2.0)) / (n + 2.0),
    }
    for name, closed in want.items():
        value, error = energy.albedo_and_error(MODELS[name], {"n": n}, 0.0)
        assert value == pytest.approx(closed, abs=1e-13), name
        assert error < 1e-12


def test_the_stated_error_covers_the_truth():
    """Phong's (R.V)^1 at 60 degrees: its clamp at R.V = 0 is a kink inside the hemisphere, the rule's worst
    case (core/energy.py). Against the rule at four times the nodes each way, the error is within the
    stated one, which is itself within the tests' allowance."""
    for name, params, theta in (("phong", {"n": 1.0}, 1.05), ("ggx", {"roughness": 0.3, "f0": 1.0}, 1.3)):
        value, error = energy.albedo_and_error(MODELS[name], params, theta)
        truth = energy.albedo(MODELS[name], params, theta, nodes=(1024, 2048))
        assert abs(value - truth) <= error + 1e-13 and error < 1e-5, (name, value - truth, error)  # + rounding


def test_the_numpy_furnace_reads_each_pixels_albedo():
    desc = energy.furnace_scene(Material(ka=0.0, kd=0.0, ks=0.9, specular="ggx", roughness=0.45, f0=1.0), (48, 48))
    image, error = energy.furnace(desc, size=48, nodes=FAST)
    assert 0.0 < error < 1e-3
    g = reference.geometry(desc)
    mu = np.sum(g["N"] * view_vectors(desc.camera, g["P"])[0], axis=-1)
    rng = np.random.default_rng(2)
    covered = np.argwhere(g["index"] == 0)
    for y, x in covered[rng.choice(len(covered), 6, replace=False)]:
        exact = 0.9 * energy.albedo(MODELS["ggx"], {"roughness": 0.45, "f0": 1.0}, math.acos(mu[y, x]), nodes=FAST)
        assert abs(image[y, x, 0] - exact) <= error + 1e-7
    assert (image[..., 3] > 0).sum() == len(covered)
    lambert, error = energy.furnace(energy.furnace_scene(Material(ka=0.0, kd=0.7, ks=0.0, Od=(1, 0.5, 0.25))))
    covered = lambert[lambert[..., 3] > 0, :3]
    np.testing.assert_allclose(covered, np.broadcast_to([0.7, 0.35, 0.175], covered.shape), atol=1e-7)
    assert error < 1e-12


def test_which_models_gain_and_which_lose():
    """At normal incidence: normalised Blinn-Phong gains (1.075 at n = 8.76), and any normalised lobe gains
    with k_d + k_s > 1; the published Oren-Nayar loses (A = 1 - 0.5 s^2 / (s^2 + 0.33)); the slides' Phong
    loses almost all of it (2 / (n + 1))."""
    gain = energy.albedo(MODELS["blinn-phong-normalized"], {"n": 8.76}, 0.0)
    assert gain > 1.07
    both = Material(ka=0.0, kd=0.8, ks=0.7, specular="ggx", roughness=0.4, f0=1.0)  # T6's k_d and k_s
    image, _ = energy.furnace(energy.furnace_scene(both, (32, 32)), size=32, nodes=FAST)
    assert image[16, 16, 0] > 1.4  # 0.8 + 0.7 x 0.95: past 1 under uniform light
    s2 = 0.6**2
    assert energy.albedo(MODELS["oren-nayar"], {"sigma": 0.6}, 0.0) == pytest.approx(1 - 0.5 * s2 / (s2 + 0.33))
    assert energy.albedo(MODELS["phong"], {"n": 20.0}, 0.0) == pytest.approx(2.0 / 21.0)


def test_a_checker_is_refused():
    with pytest.raises(ValueError, match="checker"):
        energy.furnace(energy.furnace_scene(Material(checker=0.5)))


@pytest.mark.parametrize(
    "material",
    [Material(ka=0.0, kd=0.8, ks=0.0), Material(ka=0.0, kd=0.0, ks=1.0, specular="ggx", roughness=0.5, f0=1.0)],
    ids=["lambert", "ggx"],
)
def test_cycles_furnace_of_an_exact_counterpart_is_the_numpy_furnace(bpy, material):
    """Lambert's Diffuse BSDF and GGX's Glossy BSDF are the models themselves (docs/cycles.md): under a world
    of radiance 1 their mean over the fully covered pixels is numpy's to 4 standard deviations of the mean
    (the stated noise over sqrt(pixels)) plus numpy's stated error; per pixel, within 6 of the stated
    noise's deviation plus the view angles a pixel spans (0.015, near the silhouette)."""
    from illumination_lab.renderers import furnace

    desc = energy.furnace_scene(material, (64, 64))
    cycles = furnace.white_furnace(desc, spp=256)
    numpy, error = energy.furnace(desc, size=64, nodes=FAST)
    full = (cycles.rgba[..., 3] == 1.0) & (numpy[..., 3] > 0)
    diff = (cycles.rgba[..., :3] - numpy[..., :3])[full]
    noise = cycles.settings["noise_rms"]
    print(f"\nmean {diff.mean():+.2e}, noise {noise:.2e}, pixels {full.sum()}, numpy's error {error:.1e}")
    assert 0.0 < noise < 0.005 and full.sum() > 2000
    assert abs(diff.mean()) < 4 * noise / math.sqrt(full.sum()) + error
    assert np.sqrt(np.mean(diff**2)) < 1.5 * noise + 1e-4
    assert np.abs(diff).max() < 6 * noise + 0.015


def test_cycles_furnace_of_phongs_counterpart_keeps_what_phong_loses(bpy):
    """The slides' Phong reflects 2 / (n + 1) at normal incidence; its Cycles counterpart, the Beckmann lobe
    of its width, is energy normalised: it reflects nearly all."""
    from illumination_lab.renderers import furnace

    desc = energy.furnace_scene(Material(ka=0.0, kd=0.0, ks=1.0, n=20.0), (32, 32))
    centre = furnace.white_furnace(desc, spp=64).rgba[16, 16, 0]
    assert centre > 0.95 and energy.furnace(desc, size=16, nodes=FAST)[0][16, 16, 0] < 0.1


def unit_terms(desc, k):
    """k_d (N.L) + k_s (R.V)^n of object k under its preset's light at unit intensity, by hand."""
    g = reference.geometry(desc)
    mask = g["index"] == k
    P, N = g["P"][mask], g["N"][mask]
    m = desc.materials[desc.objects[k].material]
    L = np.array(desc.lights[0].location) - P
    L /= np.linalg.norm(L, axis=-1, keepdims=True)
    V = np.array(desc.camera.matrix_world)[:3, 3] - P
    V /= np.linalg.norm(V, axis=-1, keepdims=True)
    NL = np.sum(N * L, axis=-1)
    RV = np.clip(np.sum((2 * N * NL[:, None] - L) * V, axis=-1), 0, 1)
    return mask, np.where(NL > 0, m.kd * NL + m.ks * RV ** m.params["n"], 0.0)


def test_s11_saturation_is_traced_to_its_cause():
    """T4 (phong-n): k_d + k_s = 1.2, so the highlights pass 1 under the slides' light: every pixel over 1
    is the model's own (its terms past 1 under a unit light, by hand). With I_L = 2.5 (the saturation
    preset), most are the light's. multi-light (k_d + k_s = 1): never the model's."""
    desc = presets.get("phong-n").scene((192, 96))
    cause, records = energy.saturation_causes(desc)
    assert sum(r["over"] for r in records) > 20
    for k, record in enumerate(records):
        mask, u = unit_terms(desc, k)
        over = cause[mask] >= 0
        assert record["over"] == record["model"] == over.sum() and record["kd_plus_ks"] == pytest.approx(1.2)
        assert (u[over] > 1.0).all()
        unclamped = presets.get("phong-n").scene((192, 96))
        unclamped.options.saturation = "none"
        assert over.sum() == (reference.render(unclamped)[mask, :3].max(axis=-1) > 1.0).sum()
    _, records = energy.saturation_causes(presets.get("saturation").scene((128, 64)))
    assert all(r["light"] > r["model"] > 0 for r in records)
    _, records = energy.saturation_causes(presets.get("multi-light").scene((128, 64)))
    assert sum(r["model"] for r in records) == 0 and sum(r["over"] for r in records) > 0


WIDTHS = {"n": (1.0, 5.0, 20.0, 100.0, 1000.0), "roughness": (0.2, 0.4, 0.7, 1.0), "ward_alpha": (0.1, 0.3, 0.6)}
WIDTHS |= {"sigma": (0.3, 0.6, 1.2), "diffuse_roughness": (0.25, 0.5, 1.0)}
GAIN = {"blinn-phong-normalized": 1.076, "phong": 2.0, "blinn-phong": 8.0}  # documented gains; the rest: 1.01


@pytest.mark.skipif(not STRESS, reason="make stress: every model's albedo over its range")
def test_every_models_albedo_over_its_range_with_its_error():
    """pbrt's energy test (E <= 1.01) for every model over its widths and 0 to 89 degrees, beside the gains the
    models' files document (normalised Blinn-Phong's 1.075; the slides' lobes are not BRDFs), each value's
    stated error under 1e-4 (a hard-edged lobe's too: the rule splits its rings at the edges it declares)."""
    for name, model in MODELS.items():
        keys = [p.key for p in model.params if p.key in WIDTHS]
        for value in WIDTHS[keys[0]] if keys else (None,):
            params = {p.key: p.default for p in model.params} | ({keys[0]: value} if keys else {})
            if "f0" in params:
                params["f0"] = 1.0
            a, error = energy.albedo_curve(model, params, np.radians([0.0, 30.0, 60.0, 80.0, 89.0]))
            assert error.max() < 1e-4, (name, params, error)
            assert a.max() <= GAIN.get(name, 1.01), (name, params, a)
