"""Cycles' Principled BSDF (core/reflection/principled.py): its tables against independent quadratures and
Cycles' lookup written out by hand; at metallic 1, base colour 1 and GGX, Cook-Torrance with F = 1 exactly;
the node graphs within the derived bound of numpy; Cycles' own Principled BSDF within the derived bound
of the model, every covered pixel, metallic 0 / 0.5 / 1 at roughness 0.1 / 0.4 / 0.8, both
distributions, ambient on, and on phong-vs-principled's twins; the energy audit's white metal and its
furnace in numpy and Cycles; the Width in the fit and the models sheet."""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from illumination_lab.core import bounds, energy, presets, reference
from illumination_lab.core.energy import albedo_and_error
from illumination_lab.core.reflection import MODELS, ggx
from illumination_lab.core.reflection import principled_tables as tables
from illumination_lab.core.scene import Scene
from illumination_lab.renderers.registry import RENDERERS
from support.directions import random_directions
from support.render import assert_within_bound

PARAMS = {
    "metallic": 1.0,
    "roughness": 0.4,
    "eta": 1.5,
    "specular_ior_level": 0.5,
    "specular_tint": 1.0,
    "diffuse_roughness": 0.0,
}


def test_the_energy_table_is_the_albedo_of_the_ggx_model():
    """E(r, mu) on Cycles' grid against core/energy.py's quadrature of the ggx model at F0 = 1 (another
    rule, in the light's angles): within QUADRATURE_ERROR where that rule resolves the lobe (r >= 0.25)."""
    E = tables.tables()["E"]
    for i in (8, 15, 31):
        for j in (3, 10, 20, 31):
            r, mu = tables.grid(32)[i], tables.grid(32)[j]
            exact, error = albedo_and_error(MODELS["ggx"], {"roughness": r, "f0": 1.0}, math.acos(mu))
            assert error < 1e-6
            assert abs(E[j, i] - exact) < tables.QUADRATURE_ERROR, (r, mu, E[j, i], exact)


def test_the_quadrature_at_twice_the_nodes_changes_no_entry_by_its_error():
    """The sharpest lobes (r = 1/15, 1/31), grazing and normal views, and the roughest: each entry moves by
    less than QUADRATURE_ERROR from QUADRATURE to twice the nodes each way."""
    etas = tables.ior_from_f0(tables.grid(16, 1e-4, 0.99) ** 4)
    S = tables.tables()["S"]
    for i, j in ((1, 0), (1, 15), (4, 3), (15, 1), (15, 15)):
        r, mu = tables.grid(16)[i], tables.grid(16)[j]
        finer = tables.factor(r, mu, etas, 2 * tables.QUADRATURE)
        assert np.abs(S[:, j, i] - np.clip(finer, 0, 1)).max() < tables.QUADRATURE_ERROR
    E = tables.tables()["E"]
    for i, j in ((1, 0), (1, 31), (31, 0), (16, 5)):
        r, mu = tables.grid(32)[i], tables.grid(32)[j]
        assert abs(E[j, i] - tables.albedo(r, mu, 2 * tables.QUADRATURE)) < tables.QUADRATURE_ERROR


def test_a_mirror_reflects_everything_and_its_factor_is_the_fresnel_at_the_view():
    """At r = 1e-4 (Cycles' delta lobe) E = 1, E_avg = 1 and S(mu) = (F(mu) - F0) / (1 - F0) exactly."""
    t = tables.tables()
    np.testing.assert_array_equal(t["E"][:, 0], 1.0)
    assert t["E_avg"][0] == pytest.approx(1.0, abs=1e-12)
    eta = tables.ior_from_f0(tables.grid(16, 1e-4, 0.99)[5] ** 4)
    mu = tables.grid(16)
    f0 = ((eta - 1) / (eta + 1)) ** 2
    np.testing.assert_allclose(t["S"][5, :, 0], np.clip((tables.fresnel_dielectric(mu, eta) - f0) / (1 - f0), 0, 1))


def cycles_lerp(values, x):
    """kernel/util/lookup_table.h's lookup_table_read, written out: index, next index, fraction."""
    x = min(max(x, 0.0), 1.0) * (len(values) - 1)
    i = min(int(x), len(values) - 1)
    t = x - i
    return values[i] if t == 0 else (1 - t) * values[i] + t * values[min(i + 1, len(values) - 1)]


def test_the_lookup_is_cycles_linear_interpolation():
    t = tables.tables()
    for r, mu, z in ((0.37, 0.61, 0.45), (0.0, 1.0, 0.0), (1.2, -0.1, 0.99), (0.5, 1 / 3, 2 / 15)):
        E = cycles_lerp([cycles_lerp(row, r) for row in t["E"]], mu)
        assert tables.energy(r, np.array(mu)) == pytest.approx(E, abs=1e-14)
        assert tables.energy_average(r) == pytest.approx(cycles_lerp(t["E_avg"], r), abs=1e-14)
        planes = [cycles_lerp([cycles_lerp(row, r) for row in plane], mu) for plane in t["S"]]
        assert tables.dielectric_factor(r, np.array(mu), z) == pytest.approx(cycles_lerp(planes, z), abs=1e-14)


def test_a_white_metal_with_ggx_is_cook_torrance_without_fresnel():
    """Metallic 1, base colour 1: F82 is 1 at every angle, no dielectric or diffuse layer, so
    principled-ggx is the ggx model at F0 = 1. For white (F_ss = 1, so F_ms = 1) Kulla and Conty's
    compensation is 1 + (1 - E) / E = 1 / E: the lobe's albedo made 1."""
    d, _ = random_directions()
    white = np.ones(3)
    single = ggx.numpy(d, white, {"roughness": 0.4, "f0": 1.0})
    np.testing.assert_array_equal(MODELS["principled-ggx"].numpy(d, white, PARAMS), single)
    multi = MODELS["principled"].numpy(d, white, PARAMS)
    np.testing.assert_allclose(multi, single / tables.energy(0.4, d.NV), rtol=1e-12)


def test_no_dielectric_layer_is_finite_at_grazing_and_reflects_no_specular():
    """An IOR level of 0 removes the dielectric layer (f0 = 0, eta = 1). At V.H = 0 (L = -V in the tangent
    plane) the Fresnel of eta = 1 is 0 / 0: the model must stay finite, warn of nothing, and equal its
    diffuse layer alone (metallic 0), the same with either distribution."""
    from illumination_lab.core.reflection.directions import Directions
    from illumination_lab.core.reflection.principled import diffuse_numpy

    N = np.array([[0.0, 0.0, 1.0]] * 3)
    L = np.array([[1.0, 0.0, 0.0], [0.6, 0.0, 0.8], [1.0, 0.0, 0.0]])
    V = np.array([[-1.0, 0.0, 0.0], [-0.6, 0.0, 0.8], [0.0, 1.0, 0.0]])
    params = {**PARAMS, "metallic": 0.0, "specular_ior_level": 0.0}
    colour = np.array([0.8, 0.5, 0.2])
    with np.errstate(all="raise"):
        for name in ("principled", "principled-ggx"):
            got = MODELS[name].numpy(Directions(N, L, V), colour, params)
            diffuse = diffuse_numpy(Directions(N, L, V), colour, {"diffuse_roughness": 0.0})
            assert np.isfinite(got).all(), (name, got)
            np.testing.assert_array_equal(got, diffuse)


def scene(model: str, roughness: float, size=(128, 64)) -> Scene:
    """The principled preset (metallic 0, 0.5, 1, ambient on) at one roughness on every sphere."""
    desc = presets.get(model).scene(size)
    desc.options.saturation = "none"
    for m in desc.materials.values():
        m.params["roughness"] = roughness
    return Scene.from_dict(desc.to_dict())


@pytest.mark.parametrize("graphs", ["constant", "live"])
def test_the_node_graphs_render_numpy_within_the_derived_bound(bpy, graphs):
    result = RENDERERS["nodes"].run(presets.get("principled").scene((96, 48)), graphs=graphs)
    assert assert_within_bound(result) < 0.5


def skip_unless_exact_here(bpy):
    """Cycles' Principled is the model on the Blender versions its counterpart names alone (its closure is
    5.0's; 4.2's has no Diffuse Roughness)."""
    c = MODELS["principled"].counterpart
    if not c.is_exact(PARAMS, bpy.app.version):
        pytest.skip(f"Cycles' Principled BSDF is the model on Blender {c.blender} only, not {bpy.app.version_string}")


def assert_cycles_within_bound(desc: Scene, principled: set[int]) -> tuple[float, float]:
    """Cycles' term-matched render at one sample against the model on its own passes: every covered pixel of
    the objects `principled` (their Principled BSDF the exact counterpart) within bounds.cycles_bound, the
    error under 1e-3 of the value (or of 1 below it), under half the bound. Returns (largest error, share)."""
    result = RENDERERS["cycles-matched"].run(desc, spp=1)
    p = result.passes
    P, N = p["Position"].astype(float), p["Normal"].astype(float)
    bound = bounds.cycles_bound(desc, P, N, p["index"])
    covered = (result.rgba[..., 3] > 0) & np.isin(p["index"], sorted(principled))
    assert set(np.unique(p["index"][covered])) == principled
    rgb = result.rgba[..., :3].astype(float)
    ref = reference.shade_passes(desc, P, N, p["index"])[..., :3]
    outside = ((rgb < bound.lo) | (rgb > bound.hi)) & covered[..., None]
    error = np.abs(rgb - ref)[covered]
    assert not outside.any(), f"{outside.sum()} values outside; largest error {error.max():.3g}"
    assert (error / np.maximum(np.abs(ref[covered]), 1.0)).max() < 1e-3
    share = bounds.share(bound, ref, rgb, covered)
    assert share < 0.5
    return float(error.max()), share


@pytest.mark.parametrize("model", ["principled", "principled-ggx"])
def test_cycles_principled_bsdf_is_this_model_within_the_derived_bound(bpy, model):
    """One sample, direct light only, ambient on: Cycles' Principled BSDF, every covered pixel, within
    bounds.cycles_bound of the model, its tables' entries widened by what Cycles' own may differ
    (principled_tables.DEVIATION; docs/conventions.md). Measured: at most 3.6e-4 below a value of 1, 2.6e-4
    of the value above (peaks up to 13 at r = 0.1), 0.072 of the bound (metallic 0, r = 0.8: the layering's S)."""
    skip_unless_exact_here(bpy)
    for roughness in (0.1, 0.4, 0.8):
        error, share = assert_cycles_within_bound(scene(model, roughness), {0, 1, 2})
        print(f"\n{model} r = {roughness}: largest error {error:.3g}, share of the bound {share:.3g}")


def phong_vs_principled(size=(192, 48)) -> Scene:
    desc = presets.get("phong-vs-principled").scene(size)
    desc.options.saturation = "none"
    return desc


def test_phong_vs_principled_nodes_and_cycles_are_numpy_within_the_derived_bound(bpy):
    """The preset phong-vs-principled (T4's spheres and their fitted twins, fitted on build, ambient on): the
    node graphs within their bound of numpy on every covered pixel, and Cycles' own Principled BSDF at one
    sample within bounds.cycles_bound on every covered pixel of the three twins (the Phong spheres'
    counterpart is a closest lobe, not exact)."""
    desc = phong_vs_principled()
    twins = {k for k, ob in enumerate(desc.objects) if desc.materials[ob.material].specular == "principled"}
    assert twins == {1, 3, 5} and desc.options.ambient and all(m.ka > 0 for m in desc.materials.values())
    share = assert_within_bound(RENDERERS["nodes"].run(desc))
    assert share < 0.5
    skip_unless_exact_here(bpy)
    error, cycles_share = assert_cycles_within_bound(desc, twins)
    print(f"\nnodes: share {share:.3g}; Cycles: largest error {error:.3g}, share {cycles_share:.3g}")


def test_cycles_principled_bsdf_agrees_at_the_other_inputs(bpy):
    """IOR, Specular IOR Level, Specular Tint (a metal's F82 tint and the dielectric's F0 scale) and
    Diffuse Roughness (Cycles' Oren-Nayar under the layer), one sphere each, both distributions: every
    covered pixel within the same bound. Measured: largest error 1.7e-5, 0.044 of the bound."""
    skip_unless_exact_here(bpy)
    others = (
        {"eta": 1.33, "specular_ior_level": 0.2, "specular_tint": 0.5, "metallic": 0.0, "roughness": 0.3},
        {"eta": 1.5, "specular_ior_level": 0.5, "specular_tint": 0.3, "metallic": 0.7, "roughness": 0.5},
        {"eta": 2.5, "specular_ior_level": 0.8, "specular_tint": 1.0, "metallic": 0.0, "diffuse_roughness": 0.7},
    )
    for model in ("principled", "principled-ggx"):
        desc = presets.get(model).scene((128, 64))
        desc.options.saturation = "none"
        for m, values in zip(desc.materials.values(), others, strict=True):
            m.params.update(values)
        desc = Scene.from_dict(desc.to_dict())
        result = RENDERERS["cycles-matched"].run(desc, spp=1)
        p = result.passes
        P, N = p["Position"].astype(float), p["Normal"].astype(float)
        bound = bounds.cycles_bound(desc, P, N, p["index"])
        covered = result.rgba[..., 3] > 0
        rgb = result.rgba[..., :3].astype(float)
        outside = ((rgb < bound.lo) | (rgb > bound.hi)) & covered[..., None]
        assert not outside.any(), f"{model}: {outside.sum()} values outside"
        ref = reference.shade_passes(desc, P, N, p["index"])[..., :3]
        assert bounds.share(bound, ref, rgb, covered) < 0.5


def pictures():
    """samples/models.py, the doc pictures' script (docs/models.md), by its path."""
    path = Path(__file__).resolve().parents[2] / "samples" / "models.py"
    spec = importlib.util.spec_from_file_location("models_pictures", path)
    models = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(models)
    return models


def test_the_energy_audits_white_metal_keeps_1_up_to_the_tables_error():
    """Both models are in the energy audit (samples/models.py energy: a Principled panel, a furnace sphere
    each). Its white metal with Multiscatter GGX reflects 1 by construction: the lobe's albedo E times
    Kulla and Conty's 1 / E. What is left is the table's: Cycles' lookup Ê of E, so a = E / Ê, and
    Ê - E is (i) the entries' error, at most QUADRATURE_ERROR each, which a sum of hats of weights 1
    keeps, plus (ii) linear interpolation's own: the lookup of exact entries against E, computed here from
    core/energy.py's quadrature of the ggx model at the grid's nodes (another rule, its error stated). So
    at each of the audit's view angles a is E / (the lookup of exact entries) within (QUADRATURE_ERROR +
    the quadratures' errors) / Ê; on Cycles' grid (normal view at r = 1) the lookup reads an entry, and
    a is 1 within that."""
    audit = pictures()
    assert audit.families()["Principled"] == ["principled", "principled-ggx"]
    spheres = dict(audit.furnace_spheres())
    assert spheres["principled"]["metallic"] == 1.0 == spheres["principled-ggx"]["metallic"]
    ggx_model, mus, rs = MODELS["ggx"], tables.grid(32), tables.grid(32)
    shown = [v for v in audit.SHOWN["principled"].albedo if v["metallic"] == 1.0]
    assert len(shown) == 2
    worst = furthest = 0.0
    for values in shown:
        params = {p.key: p.default for p in MODELS["principled"].params} | values
        a, a_error = energy.albedo_curve(MODELS["principled"], params, audit.THETAS)
        r = values["roughness"]
        for theta, got, got_error in zip(audit.THETAS, a, a_error, strict=True):
            mu = math.cos(theta)
            exact, error = albedo_and_error(ggx_model, {"roughness": r, "f0": 1.0}, theta)
            i, j = (min(int(x * 31), 30) for x in (r, mu))
            corners = {}
            for di in (0, 1):
                for dj in (0, 1):
                    corners[di, dj] = albedo_and_error(
                        ggx_model, {"roughness": rs[i + di], "f0": 1.0}, math.acos(mus[j + dj])
                    )
            u, v = r * 31 - i, mu * 31 - j
            lerp = sum(c[0] * (u if di else 1 - u) * (v if dj else 1 - v) for (di, dj), c in corners.items())
            looked_up = float(tables.energy(r, np.array(mu)))
            allowance = (tables.QUADRATURE_ERROR + error + max(c[1] for c in corners.values())) / looked_up
            predicted = exact / lerp  # 1 but for linear interpolation's error (ii)
            assert abs(got - predicted) <= allowance + got_error, (r, math.degrees(theta), got, predicted)
            worst = max(worst, abs(got - predicted) / (allowance + got_error))
            furthest = max(furthest, abs(got - 1.0))
    normal = energy.albedo(MODELS["principled"], {**params, "roughness": 1.0}, 0.0)
    assert abs(normal - 1.0) <= (tables.QUADRATURE_ERROR + 1e-12) / tables.tables()["E"][31, 31]
    print(
        f"\nfurthest from 1 {furthest:.3g}, share of the allowance {worst:.3g}; normal view, r = 1: {normal - 1:+.2e}"
    )


@pytest.mark.parametrize("name", ["principled", "principled-ggx"])
def test_cycles_furnace_of_the_audits_principled_is_the_numpy_furnace(bpy, name):
    """The audit's furnace sphere of each (a white metal, r = 0.7) under a world of radiance 1, rendered by
    Cycles' own Principled BSDF: as tests/reflection/test_toon.py asks of the toons, the mean over the fully
    covered pixels within 4 standard deviations of the mean plus numpy's stated error, plus for Multiscatter
    GGX what Cycles' E may lie from this module's, DEVIATION["E"] through 1 / E: DEVIATION / E_min."""
    from illumination_lab.core.scene import Material
    from illumination_lab.renderers import furnace

    desc = energy.furnace_scene(Material(ka=0.0, **dict(pictures().furnace_spheres())[name]), (64, 64))
    cycles = furnace.white_furnace(desc, spp=256)
    numpy, error = energy.furnace(desc, size=64, nodes=(64, 128))
    full = (cycles.rgba[..., 3] == 1.0) & (numpy[..., 3] > 0)
    diff = (cycles.rgba[..., :3] - numpy[..., :3])[full]
    noise = cycles.settings["noise_rms"]
    tables_error = tables.DEVIATION["E"] / tables.tables()["E"][:, 22].min() if name == "principled" else 0.0
    print(f"\n{name}: mean {diff.mean():+.2e}, noise {noise:.2e}, pixels {full.sum()}, numpy's error {error:.1e}")
    assert 0.0 < noise < 0.02 and full.sum() > 2000
    assert abs(diff.mean()) < 4 * noise / math.sqrt(full.sum()) + error + tables_error
    assert np.sqrt(np.mean(diff**2)) < 1.5 * noise + 1e-4 + tables_error
    assert np.abs(diff).max() < 6 * noise + 0.015 + tables_error


def test_the_width_is_the_converters_closed_form_and_the_fit_finds_the_same_lobe():
    """Both models declare Walter's alpha = sqrt(2 / (n' + 2)), r = sqrt(alpha) (the converter's closed form,
    core/convert.py reads it), off the ladder. A white metal under GGX is the ggx lobe at the same roughness:
    the fit (over the declared search) finds it, residual 0 but for the golden section's 1e-7 in log r,
    where the closed forms, Walter's here and ggx's half-maximum match, part by 14 %."""
    from illumination_lab.core import convert, fitting, reflection
    from illumination_lab.core.lobes import Lobe

    for name in ("principled", "principled-ggx"):
        assert name in reflection.widths() and name not in reflection.ladder()
        assert reflection.from_blinn(name, 80.7) == pytest.approx((2.0 / 82.7) ** 0.25, rel=1e-15)
    assert convert.closed_principled(80.7, 0.5, (0.4,) * 3)[0] == reflection.from_blinn("principled", 80.7)
    source = Lobe("principled-ggx", {**PARAMS, "roughness": 0.4})
    fitted, closed = fitting.fit(source, "ggx"), fitting.closed(source, "ggx")
    assert fitted.width == pytest.approx(0.4, rel=1e-6) and fitted.residual < 1e-6 < closed.residual
    assert closed.width == pytest.approx(0.455, abs=1e-3)


def test_the_models_sheet_of_a_principled_preset_translates_its_roughness():
    """Through the Width the models sheet takes the `principled` preset: each column the ladder's model at
    the closed form's width from the spheres' roughness, Beckmann's the same roughness (Walter's map is
    Beckmann's, both ways), Phong's n the half-maximum match of n' = 2 / r^4 - 2."""
    from illumination_lab.core import reflection
    from illumination_lab.core.reflection import translate
    from illumination_lab.sheets import plans

    desc = presets.get("principled").scene((96, 48))
    for model in ("beckmann", "phong"):
        column = plans.translated(desc, model)
        for key, m in column.materials.items():
            r = desc.materials[key].params["roughness"]
            want = r if model == "beckmann" else translate.phong_exponent(2.0 / r**4 - 2.0)
            assert m.specular == model and m.params[MODELS[model].width.param] == pytest.approx(want, rel=1e-12)
    plan = plans.model_sheet("principled", (96, 48), [plans.Column("reference")])
    assert plan.headers == tuple(MODELS[m].width.header for m in reflection.ladder())
