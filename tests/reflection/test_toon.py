"""Blender's Toon BSDF (core/reflection/toon.py): hand values of the closure's formula (bsdf_toon.h) at
chosen angles, worked here in degrees and solid angles; its edge cases; the diffuse band's directional
albedo against its closed form; the node graphs within the derived bound of numpy; and Cycles' own Toon
BSDF, rendered at one sample in a scene of several objects with ambient on, within the derived float32
bound of numpy on every covered pixel."""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from illumination_lab.core import bounds, fitting, lobes, presets, reference, reflection
from illumination_lab.core.energy import albedo_and_error
from illumination_lab.core.interval import Interval
from illumination_lab.core.lobes import Lobe
from illumination_lab.core.reflection import toon
from illumination_lab.core.scene import Scene
from illumination_lab.renderers.registry import RENDERERS
from support.directions import direction
from support.reflection_model import factor
from support.render import assert_within_bound, render_live

DIFFUSE, GLOSSY = toon.DIFFUSE, toon.GLOSSY


def cone(degrees: float) -> float:
    """The solid angle of a cone of half-angle `degrees`: 2 pi (1 - cos)."""
    return 2.0 * math.pi * (1.0 - math.cos(math.radians(degrees)))


def diffuse(size, smooth=0.0):
    return {"diffuse_toon_size": size, "diffuse_toon_smooth": smooth}


def glossy(size, smooth=0.0):
    return {"glossy_toon_size": size, "glossy_toon_smooth": smooth}


# (light's angle from N in degrees, size, smooth, pi eval by hand): Size and Smooth are fractions of 90
# degrees; full light inside Size, a linear fall over Smooth, the cone Size + Smooth sampled uniformly, so
# eval = ramp / solid angle and the term pi eval.
HAND = [
    (30.0, 0.5, 0.0, math.pi / cone(45.0)),  # inside the band: 1 / (2 - sqrt 2) = 1.7071
    (44.9, 0.5, 0.0, math.pi / cone(45.0)),
    (45.1, 0.5, 0.0, 0.0),  # past a hard edge
    (54.0, 0.5, 0.2, 0.5 * math.pi / cone(63.0)),  # halfway down the 18-degree ramp from 45 to 63
    (60.3, 0.5, 0.2, 0.15 * math.pi / cone(63.0)),
    (63.5, 0.5, 0.2, 0.0),
    (89.0, 1.0, 0.0, 0.5),  # the whole hemisphere: pi / (2 pi)
    (89.0, 0.8, 0.5, (1.0 - 17.0 / 45.0) * 0.5),  # the ramp runs to 117 degrees, the cone stops at 90
]


@pytest.mark.parametrize(("degrees", "size", "smooth", "want"), HAND)
def test_hand_values_of_the_diffuse_band(degrees, size, smooth, want):
    got = factor(DIFFUSE, direction(math.radians(degrees), 1.0), direction(0.3, 2.0), diffuse(size, smooth))
    assert got == pytest.approx(want, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize(("degrees", "size", "smooth", "want"), HAND[:6])
def test_hand_values_of_the_glossy_highlight_about_the_mirror_direction(degrees, size, smooth, want):
    """The same angles, now between V and the mirror direction R of L: L at 10 degrees from N, so R at 10
    degrees on the other side, and V swung from R towards L by `degrees` in the plane of incidence."""
    L, V = direction(math.radians(10.0), math.pi), direction(math.radians(10.0 - degrees))
    got = factor(GLOSSY, L, V, glossy(size, smooth))
    assert got == pytest.approx(want, rel=1e-12, abs=1e-15)


def test_a_small_cone_takes_cycles_taylor_form():
    """Below a cone angle of 0.02 rad Cycles' one_minus_cos is s^2 / 2: size 0.01 is s = 0.0157 rad, pi eval
    = 1 / s^2 = 4052.8 at the pole, s^2 / 12 = 2.1e-5 below 1 / (2 (1 - cos s)); size 0 is Cycles' floor 1e-5."""
    s = 0.01 * math.pi / 2.0
    got = factor(DIFFUSE, direction(0.0), direction(0.3), diffuse(0.01))
    assert got == pytest.approx(1.0 / s**2, rel=1e-12)
    assert got / (0.5 / (1.0 - math.cos(s))) - 1.0 == pytest.approx(-(s**2) / 12.0, rel=1e-3)
    floor = 1.0e-5 * math.pi / 2.0
    assert factor(DIFFUSE, direction(0.0), direction(0.3), diffuse(0.0)) == pytest.approx(1.0 / floor**2, rel=1e-9)
    assert factor(DIFFUSE, direction(2.0 * floor), direction(0.3), diffuse(0.0)) == 0.0


@pytest.mark.parametrize(
    ("model", "L", "V", "params", "why"),
    [
        (DIFFUSE, (1.0, 0.0, 0.0), direction(0.3), diffuse(1.0, 1.0), "N.L = 0, the widest band"),
        (DIFFUSE, direction(1.7), direction(0.3), diffuse(1.0, 1.0), "N.L < 0"),
        (GLOSSY, direction(0.3, math.pi), direction(1.7), glossy(1.0, 1.0), "N.V < 0"),
        (GLOSSY, direction(1.7, math.pi), direction(0.3), glossy(1.0, 1.0), "N.L < 0"),
        (GLOSSY, direction(0.4, math.pi), direction(1.2, math.pi), glossy(1.0, 1.0), "R.V < 0: the cone ends at 90"),
    ],
)
def test_nothing_outside_the_hemisphere_or_the_cone(model, L, V, params, why):
    assert factor(model, np.asarray(L, float), V, params) == 0.0, why


def test_the_diffuse_band_is_seen_alike_from_every_side():
    """No N.V in the diffuse closure: the same value at every view, the light held."""
    L = direction(0.5, 0.7)
    values = factor(DIFFUSE, L, direction(np.linspace(0.0, 1.5, 7), np.linspace(0.0, 6.0, 7)), diffuse(0.4, 0.3))
    np.testing.assert_array_equal(values, values[0])


@pytest.mark.parametrize(("size", "smooth"), [(0.5, 0.0), (0.3, 0.4), (0.7, 0.3), (0.2, 0.1)])
def test_the_diffuse_albedo_is_the_cones_closed_form(size, smooth):
    """The closure is the cone's uniform pdf times the ramp, so its albedo is int ramp dw / solid angle:
    1 at smooth 0; with theta = size pi/2, w = smooth pi/2 and theta + w <= pi/2, integrating the ramp's
    sin a by parts, E = (1 - (sin(theta + w) - sin theta) / w) / (1 - cos(theta + w)) (below 1)."""
    theta, w = size * math.pi / 2.0, smooth * math.pi / 2.0
    want = 1.0 if w == 0 else (1.0 - (math.sin(theta + w) - math.sin(theta)) / w) / (1.0 - math.cos(theta + w))
    value, error = albedo_and_error(DIFFUSE, diffuse(size, smooth), 0.4)
    assert error < 1e-12 and value == pytest.approx(want, abs=error + 1e-12), (value, error, want)


def cap_above_horizon(r: float, d: float) -> float:
    """The solid angle of a cone of half-angle r about an axis d from N, within the hemisphere N.L > 0: the
    intersection of two spherical caps of radii r and pi/2 at distance d (Tovchigrechko and Vakser 2001,
    eq. 3, at cos(pi/2) = 0), 2 (pi - acos(cos d / sin r) - cos r acos(-cot d cot r)); the whole cone
    2 pi (1 - cos r) where it clears the horizon, d + r <= pi/2."""
    if d + r <= math.pi / 2.0:
        return cone(math.degrees(r))
    lune = math.acos(-1.0 / (math.tan(d) * math.tan(r)))
    return 2.0 * (math.pi - math.acos(math.cos(d) / math.sin(r)) - math.cos(r) * lune)


@pytest.mark.parametrize("size", [0.05, 0.2, 0.5, 1.0])
def test_the_glossy_albedo_is_the_cones_share_above_the_horizon(size):
    """At smooth 0 the highlight is the cone's uniform pdf about R's mirror of V, cut by the horizon: its
    albedo is the share of the cone above it, cap_above_horizon(s, theta_V) / (2 pi (1 - cos s)); 1 until
    the cone meets the horizon at theta_V = 90 degrees - s. The quadrature splits its rings at the cone's
    edge (the model's base.Edges), so its stated error is float64's, not the 1.3e-3 of a rule that cuts
    the edge (core/energy.py)."""
    s = size * math.pi / 2.0
    for degrees in (0.0, 30.0, 60.0, 80.0, 89.0):
        want = cap_above_horizon(s, math.radians(degrees)) / cone(math.degrees(s))
        value, error = albedo_and_error(GLOSSY, glossy(size), math.radians(degrees))
        assert error < 1e-9 and value == pytest.approx(want, abs=error + 1e-12), (degrees, value, error, want)


@pytest.mark.parametrize("size", [0.01, 0.1, 0.2, 0.5, 0.9])
def test_the_glossy_toons_width_is_its_edge(size):
    """The hard highlight's half height is its edge theta = size pi/2 from R (a step from full to none), so
    the width maps to the Blinn exponent whose (N.H)^n' halves at theta / 2 (toon.blinn_of_size): at normal
    incidence, measured by lobes.half_maximum, the toon, the slides' Phong and Blinn-Phong at the closed
    form's exponents and the toon mapped back from Phong all halve at theta. The map inverts itself."""
    theta = size * math.pi / 2.0
    source = Lobe("toon-glossy", glossy(size))
    phong = reflection.closed_form("toon-glossy", size, "phong")
    blinn = reflection.closed_form("toon-glossy", size, "blinn-phong")
    assert math.cos(theta) ** phong == pytest.approx(0.5, rel=1e-12)  # (R.V)^n halves at the edge
    for lobe in (source, Lobe("phong", {"n": phong}), Lobe("blinn-phong", {"n": blinn})):
        assert lobes.half_maximum(lobe) == pytest.approx(theta, abs=1e-9), lobe.model
    assert reflection.closed_form("phong", phong, "toon-glossy") == pytest.approx(size, rel=1e-9)
    assert toon.size_of_blinn(toon.blinn_of_size(size)) == pytest.approx(size, rel=1e-12)


def test_the_fit_takes_the_glossy_toon_either_way():
    """toon-glossy declares a width (base.Width), so Match With Model and the fit offer it: from a toon
    highlight to Phong and back from T4's Phong n 20, the fit leaves less than the closed form, and the
    closed form's size is the one of the same edge (the Width's own map; off the ladder: no rung). The
    translation picture (samples/models.py translate) starts from its sizes too."""
    assert "toon-glossy" in reflection.widths() and "toon-glossy" not in reflection.ladder()
    assert pictures().sources()["toon-glossy"] == (0.1, 0.2, 0.5)  # in the translation picture's table
    samples = fitting.Samples()
    for source, target in ((Lobe("toon-glossy", glossy(0.2)), "phong"), (Lobe("phong", {"n": 20.0}), "toon-glossy")):
        closed, fitted = fitting.closed(source, target, samples), fitting.fit(source, target, samples)
        assert 0.0 < fitted.residual < closed.residual < 0.6, (source.model, closed, fitted)
    assert fitting.closed(Lobe("phong", {"n": 2.0}), "toon-glossy").width == pytest.approx(0.5)  # cos^2 45 = 1/2


def pictures():
    """samples/models.py, the doc pictures' script (docs/models.md), by its path: `models` may name another
    module on the suite's path."""
    path = Path(__file__).resolve().parents[2] / "samples" / "models.py"
    spec = importlib.util.spec_from_file_location("models_pictures", path)
    models = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(models)
    return models


def test_the_toons_are_in_the_energy_audit_and_its_furnace_reads_their_albedo():
    """Both toons declare a Showcase: the audit (samples/models.py energy) draws their albedo in a Toon
    panel and a white furnace sphere of each. The numpy furnace of those spheres reads each pixel's albedo
    at its view angle: 1 everywhere for the hard diffuse band, and for the glossy cone of size 0.5 (45
    degrees) 1 out to 45 degrees of view, then the cone's share above the horizon (cap_above_horizon)."""
    from illumination_lab.core import energy
    from illumination_lab.core.camera import view_vectors
    from illumination_lab.core.scene import Material

    audit = pictures()
    assert audit.families()["Toon"] == ["toon-glossy", "toon-diffuse"]
    spheres = dict(audit.furnace_spheres())
    for name in ("toon-diffuse", "toon-glossy"):
        desc = energy.furnace_scene(Material(ka=0.0, **spheres[name]), (48, 48))
        image, error = energy.furnace(desc, size=48, nodes=(64, 128))
        g = reference.geometry(desc)
        theta = np.arccos(np.clip(np.sum(g["N"] * view_vectors(desc.camera, g["P"])[0], axis=-1), 0.0, 1.0))
        covered = image[..., 3] > 0
        if name == "toon-diffuse":
            want = np.ones(covered.sum())
        else:
            s = desc.materials["m"].params["glossy_toon_size"] * math.pi / 2.0
            want = np.array([cap_above_horizon(s, t) for t in theta[covered]]) / cone(math.degrees(s))
            assert want.min() < 0.6  # the rim: the horizon cuts the cone
        assert covered.sum() > 1500 and 0.0 <= error < 1e-3
        assert np.abs(image[covered][:, :3] - want[:, None]).max() <= error + 1e-9, name


# (cosine, how far float32 may move it, size, smooth, the band's value): a hard edge at 45 degrees; the horizon of
# the widest band, where float32's acos(1e-8) is pi/2, no longer inside the cone capped at pi/2 (Cycles'
# angle < sample_angle), and float64's is just inside it.
FLIPS = [(math.cos(math.pi / 4.0), 1e-7, 0.5, 0.0, math.pi / cone(45.0)), (1e-8, 1e-9, 1.0, 1.0, 0.5)]


@pytest.mark.parametrize(("cosine", "reach", "size", "smooth", "gain"), FLIPS, ids=["hard-edge", "horizon"])
def test_where_float32_may_flip_a_comparison_the_bound_takes_both_sides(cosine, reach, size, smooth, gain):
    """The float32 bound (core/bounds.py) runs this same numpy on intervals: a cosine within float32's reach
    of an edge may fall on either side, and the bound is the hull [0, gain], each end widened by its
    rounding; float32 and float64 evaluations at either end, which reach both values, lie in it. A cosine
    whose interval clears the edge keeps a narrow bound."""
    got = toon.toon(Interval.around(np.array([cosine]), absolute=reach), size, smooth)
    assert got.lo[0] == pytest.approx(0.0, abs=1e-6) and got.hi[0] == pytest.approx(gain, rel=1e-5)
    ends = [np.array([c]) for c in (cosine - reach, cosine + reach)]
    values = [toon.toon(x.astype(dtype), dtype(size), dtype(smooth))[0] for x in ends for dtype in (np.float32, float)]
    assert all(got.lo[0] <= v <= got.hi[0] for v in values) and min(values) == 0.0 < max(values)
    clear = toon.toon(Interval.around(np.array([cosine + 1e-4]), absolute=reach), size, smooth)
    assert clear.hi[0] - clear.lo[0] < 1e-5 * gain


def toon_scene(res=(128, 64)) -> Scene:
    """The `toon` preset with its Phong sphere a third toon (a band whose ramp passes 90 degrees: the
    cone's cap), coloured, both toon models on every sphere, ambient on, no saturation."""
    desc = presets.get("toon").scene(res)
    desc.options.saturation = "none"
    wide = desc.materials["phong"].with_models(diffuse="toon-diffuse", specular="toon-glossy")
    wide.params = {**diffuse(0.8, 0.5), **glossy(0.35, 0.3)}
    desc.materials["phong"] = wide
    for m, od in zip(desc.materials.values(), ((0.9, 0.5, 0.2), (0.2, 0.6, 1.0), (1.0, 1.0, 1.0)), strict=True):
        m.Od, m.Os = od, (1.0, 0.9, 0.7)
    return Scene.from_dict(desc.to_dict())  # through the gate


@pytest.mark.parametrize("preset", ["toon", "toon-glossy", "scene"])
def test_the_node_graphs_render_numpy_within_the_derived_bound(bpy, preset):
    desc = toon_scene() if preset == "scene" else presets.get(preset).scene((128, 64))
    desc.options.saturation = "none"
    for result in (RENDERERS["nodes"].run(desc), render_live(desc)):
        assert assert_within_bound(result) < 0.5
    m = desc.materials[desc.objects[-1].material]
    group = bpy.data.node_groups[f"IL Point Light [{m.diffuse} + {m.specular}]"]
    names = {s.name for s in group.interface.items_tree if s.in_out == "INPUT"}
    assert {p.label for key in (m.diffuse, m.specular) for p in reflection.MODELS[key].params} <= names


def test_cycles_toon_bsdf_is_this_model_on_every_covered_pixel(bpy):
    """One sample at each pixel centre, direct light from the one point light, ambient on (k_a 0.4, seen by
    camera rays only): every covered pixel lies within bounds.cycles_bound of the model on the render's
    own passes. No pixel is left out: the Toon closure takes the shading normal as it is (no bump map
    correction). A ramp edge where float32 may decide a comparison either way is bounded by the hull of
    both sides, a band the bound derives (docs/conventions.md, "The Toon counterparts")."""
    desc = toon_scene()
    assert len(desc.objects) == 3 and desc.options.ambient and all(m.ka > 0 for m in desc.materials.values())
    result = RENDERERS["cycles-matched"].run(desc, spp=1)
    p = result.passes
    P, N, index = p["Position"].astype(float), p["Normal"].astype(float), p["index"]
    bound = bounds.cycles_bound(desc, P, N, index)
    ref = reference.shade_passes(desc, P, N, index)[..., :3]
    covered = result.rgba[..., 3] > 0
    rgb = result.rgba[..., :3].astype(float)
    outside = ((rgb < bound.lo) | (rgb > bound.hi)) & covered[..., None]
    worst = np.abs(rgb - ref)[covered].max()
    assert not outside.any(), f"{outside.sum()} values outside the derived bound; largest error {worst:.3g}"
    band = ((bound.hi - bound.lo) > 1e-3 * np.maximum(np.abs(ref), 1.0)).any(axis=-1) & covered
    assert covered.sum() > 2000 and band.sum() <= 0.01 * covered.sum(), (covered.sum(), band.sum())
    assert ref[covered].max() > 5.0 and worst < 1e-4  # the glossy band's 1 / (2 (1 - cos s)) ~ 10 at its peak
    assert bounds.share(bound, ref, rgb, covered[..., None] & (ref > 1e-6)) < 0.5


@pytest.mark.parametrize("name", ["toon-diffuse", "toon-glossy"])
def test_cycles_furnace_of_the_audits_toon_is_the_numpy_furnace(bpy, name):
    """The audit's furnace sphere of each toon under a world of radiance 1, rendered by Cycles' own Toon BSDF
    (the exact counterpart): the mean over the fully covered pixels is numpy's to 4 standard deviations of
    the mean plus numpy's stated error, and each pixel within 6 of the stated noise plus the view angles a
    pixel spans (0.015 near the silhouette), as tests/test_energy.py asks of Lambert and GGX."""
    from illumination_lab.core import energy
    from illumination_lab.core.scene import Material
    from illumination_lab.renderers import furnace

    desc = energy.furnace_scene(Material(ka=0.0, **dict(pictures().furnace_spheres())[name]), (64, 64))
    cycles = furnace.white_furnace(desc, spp=256)
    numpy, error = energy.furnace(desc, size=64, nodes=(64, 128))
    full = (cycles.rgba[..., 3] == 1.0) & (numpy[..., 3] > 0)
    diff = (cycles.rgba[..., :3] - numpy[..., :3])[full]
    noise = cycles.settings["noise_rms"]
    print(f"\n{name}: mean {diff.mean():+.2e}, noise {noise:.2e}, pixels {full.sum()}, numpy's error {error:.1e}")
    assert 0.0 < noise < 0.01 and full.sum() > 2000
    assert abs(diff.mean()) < 4 * noise / math.sqrt(full.sum()) + error
    assert np.sqrt(np.mean(diff**2)) < 1.5 * noise + 1e-4
    assert np.abs(diff).max() < 6 * noise + 0.015
