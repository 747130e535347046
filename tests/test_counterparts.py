"""Every reflection model's Cycles counterpart (core/reflection, nodes/bsdf.py) in `cycles-matched` at one
sample, in scenes of several objects with ambient on: each pixel is the local model of the BRDF the node
computes, within the derived float32 bound (docs/conventions.md, "Counterparts among neighbours"). A
neighbour's ambient is a local term of its own pixels, not a light (docs/cycles.md, "Ambient")."""

import numpy as np
import pytest

from illumination_lab.core import metrics, presets, reference, reflection
from illumination_lab.core.reflection import TERMS
from illumination_lab.core.scene import with_setting
from illumination_lab.renderers.registry import RENDERERS
from support.cycles import assert_exact_in_cycles, away_from_silhouettes, supersampled_reference

SIZE = (128, 64)

# Every registered model: each of its presets at the preset's own k_a, and the three-sphere `rgb` scene
# (k_a = 0.4) with the model on every sphere, so a model without a preset is covered too.
CASES = [
    (model.name, preset)
    for model in reflection.MODELS.values()
    for preset in (*(row.name for row in model.presets), "rgb")
]


def scene_of(model: str, preset: str, size=SIZE):
    desc = presets.get(preset).scene(size)
    if preset == "rgb":
        desc = with_setting(desc, "*", reflection.MODELS[model].term, model)
    return desc


def twin_description(desc):
    """`desc` with each lit term's model replaced by its counterpart's twin (Counterpart.twin): the model
    whose own BRDF the node computes, checked to build the same node and to be exact, skipped on a Blender
    whose kernel the twin is not exact on (Counterpart.blender)."""
    import bpy

    def exact(name: str, c, params: dict) -> None:
        assert c.is_exact(params), f"{name} is not exact at {params}"
        if not c.is_exact(params, bpy.app.version):
            pytest.skip(f"{name} is exact on Blender {c.blender} only, not on {bpy.app.version_string}")

    for name, m in desc.materials.items():
        for term in TERMS:
            model = reflection.MODELS[getattr(m, term)]
            c = model.counterpart
            if c.twin is None:
                exact(model.name, c, m.params)
                continue
            twin_name, params = c.twin({p.key: m.params[p.key] for p in model.params})
            t = reflection.MODELS[twin_name].counterpart
            assert (t.node, t.settings, t.inputs(params)) == (c.node, c.settings, c.inputs(m.params))
            exact(f"{model.name}'s twin {twin_name}", t, params)
            desc = with_setting(desc, name, term, twin_name)
            for key, value in params.items():
                desc = with_setting(desc, name, key, value)
    return desc


@pytest.mark.parametrize(("model", "preset"), CASES, ids=[f"{m}-{p}" for m, p in CASES])
def test_every_counterpart_among_lit_neighbours_is_its_twins_local_model(bpy, model, preset):
    """One sample at the pixel centre, direct light only, ambient on at the scene's own k_a: a glossy or
    diffuse ray that reaches a neighbour sees no ambient there, so every pixel is the local model."""
    desc = scene_of(model, preset)
    desc.options.ambient = True
    desc.options.saturation = "none"  # the highlights' own values, above 1 too
    assert len(desc.objects) > 1 and any(np.max(desc.ambient) * m.ka > 0 for m in desc.materials.values())
    twin = twin_description(desc)
    result = RENDERERS["cycles-matched"].run(desc, spp=1)
    measured = assert_exact_in_cycles(twin, result.passes, result.rgba)
    assert measured["pixels"] > 1000, measured


def test_a_glossy_sphere_reflects_no_neighbours_ambient(bpy):
    """Issue 21's case: `rgb`, GGX at r = 0.3 on every sphere (F0 = 1, exact), 256 x 128, one sample.
    Neighbours' ambient seen as light put up to 0.19 into the highlights (RMSE 0.040)."""
    desc = with_setting(presets.get("rgb").scene((256, 128)), "*", "specular", "ggx")
    desc = with_setting(desc, "*", "roughness", 0.3)
    result = RENDERERS["cycles-matched"].run(desc, spp=1)
    measured = assert_exact_in_cycles(desc, result.passes, result.rgba)
    assert measured["pixels"] > 8000 and measured["max_abs"] < 1e-3, measured


def test_the_matched_glossy_path_converges_to_the_local_model(bpy):
    """Issue 21's case: `ggx-vs-beckmann` against the pixel-averaged local model. Ambient seen as light
    was a bias (RMSE 0.012, mean +0.005 at 256 samples) that no sample count removed; noise alone falls
    at least as 1/sqrt(spp), so 16x the samples must at least halve the error (measured about 1/10)."""
    desc = presets.get("ggx-vs-beckmann").scene((96, 48))
    desc.options.saturation = "none"  # clamping a pixel's mean is not the mean of clamped samples
    ref = supersampled_reference(desc)
    rmse = {}
    for spp in (16, 256):
        result = RENDERERS["cycles-matched"].run(desc, spp=spp)
        rmse[spp] = metrics.errors(result.rgba, ref, away_from_silhouettes(result, desc))["rmse"]
    assert rmse[256] < 0.5 * rmse[16], rmse


@pytest.mark.parametrize(("spp", "width"), [(1, 0.01), (16, 1.0)])
def test_the_record_says_what_the_pixel_filter_was(bpy, spp, width):
    """Cycles' box filter ignores its width: one sample lies at the pixel centre, more spread over the
    pixel. The record says so: 0.01 at one sample, a box of the pixel at more (outline alpha 12/16 at 16)."""
    desc = presets.get("rgb").scene((64, 32))
    result = RENDERERS["cycles-matched"].run(desc, spp=spp)
    assert (result.settings["pixel_filter"], result.settings["filter_width"]) == ("BOX", pytest.approx(width))
    alpha = result.rgba[..., 3]
    partial = (alpha > 0) & (alpha < 1)
    assert partial.any() == (spp > 1)  # samples over the pixel cover an outline pixel in part
    if spp == 1:
        np.testing.assert_array_equal(alpha, reference.render(desc)[..., 3])  # the centre's coverage


@pytest.mark.parametrize("depth", [1, 2, 3])
def test_whitteds_mirror_and_glass_see_the_ambient_of_each_level_they_trace(bpy, depth):
    """`cycles-whitted` with the F5 preset's ambient on (highlights off: a Beckmann lobe in Cycles): S18's
    Trace returns the hit's local illumination, ambient included, down to its depth and no further. The
    mirror's and the glass's pixels agree with the tracer within tests/test_whitted.py's bounds (Monte
    Carlo noise and the glass's tessellation). Ambient seen by every non-diffuse ray was 0.017 off on the
    mirror at depth 1 and 0.037 on the glass at depth 2 (one level too deep); by camera rays only, 0.017
    and 0.043 from depth 2 on (none reflected)."""
    from illumination_lab.core import whitted
    from illumination_lab.renderers.cycles import whitted as cycles_whitted

    desc = presets.get("whitted").scene((96, 64))
    assert desc.options.ambient and max(desc.ambient) > 0
    for m in desc.materials.values():
        m.ks = 0.0
    cycles = cycles_whitted(desc, depth=depth, spp=64)
    ours = whitted.render(desc, depth=depth, spp=64, sampling="stratified")[0]
    index = reference.geometry(desc)["index"]
    names = [o.name for o in desc.objects]
    for name, bound in (("Mirror", 0.005), ("Glass", 0.012)):
        inside = metrics.interior(index == names.index(name), 2)
        diff = np.abs(cycles.rgba - ours)[..., :3][inside].mean()
        assert diff < bound, (name, diff)
