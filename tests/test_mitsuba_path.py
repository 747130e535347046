"""`mitsuba`, Mitsuba 3 path tracing of the `cycles` scene (renderers/mitsuba_path.py, docs/mitsuba.md):
- against `cycles` where Cycles' BSDFs are the slides' models (Lambert's Diffuse BSDF, k_r's perfect
  mirror, k_t's perfect refraction; the Phong highlights off, their Cycles counterpart is a Beckmann
  lobe), two seeds each: the same expectation within their combined noise;
- against S18's numpy tracer where both compute the same image exactly: `mitsuba` at depth 0 (Cycles'
  meaning: direct light, no bounce) with the ambient off is Whitted at depth 1, one ray through each pixel
  centre, the slides' Phong exactly, within the float32 bound of `mitsuba-direct`;
- stopped by noise at the preset's stated RMSE, against its own converged image.
docs/conventions.md, "Mitsuba path", derives every bound. Skipped where Mitsuba is not installed.
"""

import math
from dataclasses import replace

import numpy as np
import pytest
from test_mitsuba import EDGE_PIXELS, bound

from illumination_lab.core import illumination, metrics, presets, reference, reflection, vectors, whitted
from illumination_lab.core.scene import with_setting
from illumination_lab.renderers import cycles_settings, mitsuba_path, numeric
from illumination_lab.renderers.registry import (
    RENDERERS,
    CannotRender,
    mitsuba_limits,
    mitsuba_missing,
    stated_options,
)

SIZE = (96, 48)
DEPTH = 4  # `cycles`' default
SPP = 64  # a pixel, each of the two seeds of each renderer
STATED = 0.012  # the RMSE each renderer's two-seed mean must be within, against its own expectation
Z = 4.0  # standard errors (docs/conventions.md, "Mitsuba path")
# How far Mitsuba's shadow ray may pass from numpy's: its start offset (1 + |p|) 1500 u at |p| <= 32, and
# its float32 displacement over 32 units, 32 EPS (docs/conventions.md, "Mitsuba path")
SHIFT = 33 * 1500 * 2.0**-24 + 32 * 2.0**-15

pytestmark = [
    pytest.mark.mitsuba,
    pytest.mark.skipif(mitsuba_missing() is not None, reason="Mitsuba is not installed: `make test-mitsuba`"),
]


def with_options(desc, **changes):
    return replace(desc, options=replace(desc.options, **changes))


def spot_attenuated(desc):
    """`desc` under a spot aimed at its second object (its cone's edge on the ground), Warn's p = 2, and f_at
    on with c1 + c2 d + c3 d^2 > 1 at every distance the scene holds."""
    light = desc.lights[0]
    aim = tuple(np.subtract(desc.objects[1].center, light.location))
    light = replace(light, type="spot", direction=aim, spot_angle=0.4, spot_exponent=2.0, c1=0.5, c2=0.05, c3=0.03)
    return with_options(replace(desc, lights=[light]), attenuation=True)


def sun_glowing(desc):
    """`desc` under a sun, its spheres glowing with k_i = 0.1 (S2): an emission that only rays leaving a
    diffuse term do not see, as the ambient's."""
    glowing = {k: replace(m, ki=0.0 if k == "ground" else 0.1) for k, m in desc.materials.items()}
    light = replace(desc.lights[0], type="directional", direction=(-0.3, 0.5, -0.8))
    return with_options(replace(desc, lights=[light], materials=glowing), intrinsic=True)


def scenes(specular: bool, emission: bool):
    """The shadows and whitted presets, shadows under an attenuated spot, under a sun with k_i, in fog;
    `emission`: the ambient and k_i as given, else both off. Saturation (S11) none, so that each image is
    a linear estimate (a clamped mean is not the mean clamped)."""
    shadows, whitted = (with_options(presets.PRESETS[n].scene(SIZE), specular=specular) for n in ("shadows", "whitted"))
    found = {"shadows": shadows, "whitted": whitted, "spot-attenuated": spot_attenuated(shadows)}
    found["sun-glowing"] = sun_glowing(shadows)
    found["fog"] = replace(shadows, fog=presets.PRESETS["fog"].scene(SIZE).fog)
    off = {} if emission else {"ambient": False, "intrinsic": False}
    return {name: with_options(desc, saturation="none", **off) for name, desc in found.items()}


def agreement(m1, m2, c1, c2):
    """(z of the squared difference beyond the noise, z of the mean difference, each mean's RMSE) of the
    two-seed means m and c, over the pixels any render covers (docs/conventions.md, "Mitsuba path")."""
    covered = np.any([x[..., 3] > 0 for x in (m1, m2, c1, c2)], axis=0)
    m, c = (m1 + m2) / 2.0, (c1 + c2) / 2.0
    noise_m, noise_c = (((a - b) ** 2 / 4.0).mean(-1)[covered] for a, b in ((m1, m2), (c1, c2)))
    q = ((m - c) ** 2).mean(-1)[covered] - noise_m - noise_c
    d = (m - c).mean(-1)[covered]
    z = lambda x: float(x.mean() / (x.std() / math.sqrt(x.size)))  # noqa: E731
    return z(q), z(d), float(np.sqrt(noise_m.mean())), float(np.sqrt(noise_c.mean()))


def within_noise(desc, stated: float = STATED):
    """`mitsuba` and `cycles` at SPP, seeds 1 and 2 each: each mean's RMSE within `stated`, and the squared
    difference beyond both noises and the mean difference within Z standard errors."""
    from illumination_lab.renderers import cycles

    m1, m2 = (mitsuba_path.path_traced(desc, spp=SPP, depth=DEPTH, seed=s).rgba for s in (1, 2))
    fixed = cycles_settings.derived_settings(desc, DEPTH, SPP)
    c1, c2 = (cycles.render_cycles(desc, depth=DEPTH, settings={**fixed, "seed": s}).rgba for s in (1, 2))
    squared, mean, e_m, e_c = agreement(m1, m2, c1, c2)
    assert e_m <= stated and e_c <= stated, (e_m, e_c)
    assert squared <= Z and abs(mean) <= Z, (squared, mean, e_m, e_c)


@pytest.mark.parametrize("name", ["shadows", "whitted", "spot-attenuated", "sun-glowing", "fog"])
def test_mitsuba_is_cycles_within_their_noise(bpy, name):
    """Matte spheres over the checkered ground (occluded ambient, the diffuse-ray rule), the mirror and the
    glass, an attenuated spot, a sun and k_i, fog (S8) from the depth pass: the same expectation as `cycles`."""
    within_noise(scenes(specular=False, emission=True)[name])


def test_a_surface_of_two_smooth_lobes_is_cycles_within_their_noise(bpy):
    """The shadows preset's spheres Lambert + GGX (r = 0.4, F0 = 1: Cycles' Glossy GGX exactly): a bounce
    picks one of two lobes, weighted by the mixture's density over both."""
    desc = with_setting(scenes(specular=True, emission=True)["shadows"], "*", "specular", "ggx")
    within_noise(with_setting(with_setting(desc, "*", "roughness", 0.4), "*", "f0", 1.0))


def exact_in_cycles(desc, blender):
    """`desc` with each term whose Cycles counterpart is not exact on `blender` made one that is: a specular
    term Cycles' Glossy GGX (r = 0.4, F0 = 1), a diffuse term Lambert; saturation none, as `scenes`."""
    for name, m in desc.materials.items():
        for term, model, params in (("specular", "ggx", {"roughness": 0.4, "f0": 1.0}), ("diffuse", "lambert", {})):
            if not reflection.MODELS[getattr(m, term)].counterpart.is_exact(m.params, blender):
                desc = with_setting(desc, name, term, model)
                for key, value in params.items():
                    desc = with_setting(desc, name, key, value)
    return with_options(desc, saturation="none")


# The deck's brightest presets (saturation's lights far past 1, unclamped here) are the noisiest at SPP
DECK_STATED = 0.06
DECK = [name for name in presets.SLIDES if mitsuba_limits(presets.PRESETS[name].scene(SIZE)) is None]


@pytest.mark.parametrize("name", DECK)
def test_every_deck_preset_made_exact_in_cycles_is_cycles_within_their_noise(bpy, name):
    """Each deck preset Mitsuba expresses, its approximated terms swapped for ones both compute exactly
    (`exact_in_cycles`), everything else as the preset has it (ambient, k_i, lights, fog, mirror, glass)."""
    within_noise(exact_in_cycles(presets.PRESETS[name].scene(SIZE), bpy.app.version), DECK_STATED)


# Principled's ambient off: Cycles hides the ambient from the rays its diffuse closure sends, picked among
# Principled's closures by Cycles' own sample weights, which Mitsuba's one BSDF does not mimic (docs/mitsuba.md)
BLENDER_MATERIALS = {"toon": True, "toon-glossy": True, "principled": False, "principled-ggx": False}
BLENDER_MATERIALS["phong-vs-principled"] = False


@pytest.mark.parametrize("name", BLENDER_MATERIALS)
def test_blenders_own_materials_are_cycles_within_their_noise(bpy, name):
    """The Toon and Principled presets, their BSDFs Cycles' own closures exactly: the same expectation, the
    Principled's diffuse layer's bounces included."""
    desc = exact_in_cycles(presets.PRESETS[name].scene(SIZE), bpy.app.version)
    within_noise(with_options(desc, ambient=desc.options.ambient and BLENDER_MATERIALS[name]), DECK_STATED)


def grazing(desc):
    """The pixels whose shadow ray passes within SHIFT of an occluder: where numpy's verdict for some light
    changes as the ray's start moves SHIFT sqrt 2 across the ray, each of four ways."""
    g = reference.geometry(desc)
    hit, offset = g["index"] >= 0, whitted.acne_offset(desc)
    P, N, own = g["P"][hit], g["N"][hit], g["index"][hit]
    found = np.zeros(hit.shape, bool)
    for light in desc.lights:
        L, _ = illumination.light_vector(light, P)
        other = np.where(np.abs(L[:, 2:]) < 0.9, (0.0, 0.0, 1.0), (1.0, 0.0, 0.0))
        across = vectors.normalize(np.cross(L, other))
        seen = reference.visibility(desc, P, N, light, offset, own)
        for step in (across, -across, np.cross(L, across), -np.cross(L, across)):
            moved = reference.visibility(desc, P + SHIFT * math.sqrt(2.0) * step, N, light, offset, own)
            found[hit] |= (moved != seen)[:, 0]
    return found


@pytest.mark.parametrize("name", ["shadows", "whitted", "spot-attenuated", "sun-glowing", "fog"])
def test_mitsuba_at_depth_0_is_whitted_at_depth_1_exactly(name):
    """Shadows, the slides' Phong, f_at, Warn's spot, a sun and fog through one ray per pixel centre: no noise
    at all (delta lights; no ambient and no k_i, which a glossy ray could see), so the float32 bound of
    `mitsuba-direct` holds but where a shadow ray grazes an occluder (`grazing`), and a silhouette may part
    EDGE_PIXELS pixels."""
    desc = scenes(specular=True, emission=False)[name]
    m = mitsuba_path.path_traced(desc, spp=1, depth=0).rgba
    w = numeric.render_whitted(desc, depth=1, spp=1).rgba
    edges = grazing(desc)
    assert edges.mean() < 0.01  # a shadow's edge, not the image
    beyond = (np.abs(m - w)[..., :3].max(-1) > bound(desc, reference.render(desc))) & ~edges
    assert beyond.sum() <= EDGE_PIXELS and (m[..., 3] != w[..., 3]).sum() <= EDGE_PIXELS, beyond.sum()


def test_stopped_by_noise_at_the_stated_rmse_reaches_it_against_a_converged_image():
    """The whitted preset (its Phong highlights exact) at its stated RMSE T (Preset.cycles_rmse): the record
    says it reached T; against a converged image (2 x 512 samples, its own noise r removed in quadrature) the
    truth t is within 1.25 T, and the estimate within T / 4 of it (docs/conventions.md, "Cells stopped by
    noise", parts 1 and 2; "Mitsuba path")."""
    desc = presets.PRESETS["whitted"].scene(SIZE)
    options = stated_options("mitsuba", {}, "whitted")
    assert options == {"rmse": 0.04}
    cell = RENDERERS["mitsuba"].run(desc, **options)
    sampling = cell.settings["sampling"]
    assert sampling["reached"] and sampling["rmse_estimate"] <= 0.04 and sampling["target_rmse"] == 0.04
    assert cell.settings["spp"] == 2 * sum(r["spp"] for r in sampling["rounds"])
    a, b = (mitsuba_path.path_traced(desc, spp=512, seed=s).rgba for s in (101, 102))
    noise = metrics.errors(a, b)["rmse"] / 2.0
    true = math.sqrt(max(metrics.errors(cell.rgba, (a + b) / 2.0)["rmse"] ** 2 - noise**2, 0.0))
    assert true <= 1.25 * 0.04 and abs(true - sampling["rmse_estimate"]) <= 0.25 * 0.04, (true, sampling)


def test_a_fixed_sample_count_and_a_target_exclude_each_other():
    with pytest.raises(ValueError, match="exclude each other"):
        RENDERERS["mitsuba"].run(presets.PRESETS["shadows"].scene((16, 8)), spp=4, rmse=0.01)


def test_without_llvm_it_refuses_in_one_line_before_any_work(monkeypatch):
    """The path tracer is a wavefront over Dr.Jit arrays: the scalar variant, one ray a call, cannot run it."""
    monkeypatch.setattr(mitsuba_path, "libllvm", lambda: None)
    with pytest.raises(CannotRender, match="needs Mitsuba's vectorised variant"):
        RENDERERS["mitsuba"].run(presets.PRESETS["shadows"].scene((16, 8)))
