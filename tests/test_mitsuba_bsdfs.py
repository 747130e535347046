"""Every reflection model's Mitsuba BSDF (core/reflection/mitsuba_bsdf.py, docs/mitsuba.md): its eval is the
model's numpy within float32 (docs/conventions.md, "Mitsuba BSDFs"), its sampling has the density its pdf
says (Mitsuba's own chi-square test), and its sample weight is eval / pdf, whose mean is the model's
quadrature albedo (core/energy.py) within the estimate's own standard error.

Skipped where Mitsuba is not installed (an optional extra): `make test-mitsuba` installs it and runs these.
"""

import math
from unittest import mock

import numpy as np
import pytest

from illumination_lab.core import energy, reflection
from illumination_lab.core.interval import ROUNDING, TINY, Interval
from illumination_lab.core.reflection import oren_nayar, oren_nayar_cycles, principled
from illumination_lab.core.reflection import principled_tables as tables
from illumination_lab.core.reflection.directions import Directions
from illumination_lab.renderers import mitsuba as mitsuba_path
from illumination_lab.renderers.registry import mitsuba_missing

pytestmark = [
    pytest.mark.skipif(mitsuba_missing() is not None, reason="Mitsuba is not installed: `make test-mitsuba`"),
    pytest.mark.mitsuba,
]

COLOUR = (0.8, 0.5, 0.3)  # a colour with unequal channels: oren-nayar-cycles is not linear in it
# Each model at two or three parameter sets, each with the view angle (degrees) its sampling is tested at
CASES = [
    ("phong", {"n": 0.0}, 30.0),
    ("phong", {"n": 5.0}, 60.0),
    ("phong", {"n": 100.0}, 85.0),
    ("blinn-phong", {"n": 0.0}, 45.0),
    ("blinn-phong", {"n": 20.0}, 10.0),
    ("blinn-phong", {"n": 300.0}, 80.0),
    ("phong-normalized", {"n": 0.0}, 20.0),
    ("phong-normalized", {"n": 20.0}, 75.0),
    ("blinn-phong-normalized", {"n": 8.76}, 40.0),
    ("blinn-phong-normalized", {"n": 80.7}, 85.0),
    ("beckmann", {"roughness": 0.3, "f0": 1.0}, 20.0),
    ("beckmann", {"roughness": 0.6, "f0": 0.04}, 60.0),
    ("beckmann", {"roughness": 1.0, "f0": 1.0}, 85.0),
    ("ggx", {"roughness": 0.25, "f0": 1.0}, 40.0),
    ("ggx", {"roughness": 0.6, "f0": 0.5}, 80.0),
    ("ggx", {"roughness": 1.0, "f0": 1.0}, 0.0),
    ("ward", {"ward_alpha": 0.1}, 30.0),
    ("ward", {"ward_alpha": 0.3}, 70.0),
    ("ward", {"ward_alpha": 0.8}, 85.0),
    ("ward-1992", {"ward_alpha": 0.2}, 45.0),
    ("ward-1992", {"ward_alpha": 0.5}, 80.0),
    ("oren-nayar", {"sigma": 0.3}, 50.0),
    ("oren-nayar", {"sigma": 1.2}, 85.0),
    ("oren-nayar-cycles", {"diffuse_roughness": 0.5}, 30.0),
    ("oren-nayar-cycles", {"diffuse_roughness": 1.0}, 80.0),
    ("toon-diffuse", {"diffuse_toon_size": 0.5, "diffuse_toon_smooth": 0.0}, 30.0),
    ("toon-diffuse", {"diffuse_toon_size": 0.2, "diffuse_toon_smooth": 0.1}, 70.0),
    ("toon-glossy", {"glossy_toon_size": 0.2, "glossy_toon_smooth": 0.0}, 45.0),
    ("toon-glossy", {"glossy_toon_size": 0.5, "glossy_toon_smooth": 0.3}, 75.0),
    ("principled", {"metallic": 0.0, "roughness": 0.4}, 30.0),
    ("principled", {"metallic": 0.5, "roughness": 0.6, "specular_tint": 0.5, "diffuse_roughness": 0.5}, 70.0),
    ("principled-ggx", {"metallic": 1.0, "roughness": 0.3}, 45.0),
    ("principled-ggx", {"metallic": 0.0, "roughness": 0.7, "eta": 2.0}, 85.0),
]
IDS = [f"{name}-{'-'.join(f'{v:g}' for v in params.values())}-{theta:g}" for name, params, theta in CASES]
EVAL_CASES = [("lambert", {}, 0.0), *CASES]
SIGNIFICANCE = 0.01  # of the chi-square tests together (Sidak's correction over their number)
STANDARD_ERRORS = 5.0  # the albedo's allowance: a correct sampler fails it with probability 6e-7 per case
SAMPLES = 2**18


def _principled_weight(params, theta):
    """Over the mixture's share p of GGX's draws, the glossy closures' weights (m' and w, their Fresnel <= 1,
    G / G1(V) <= 1, each multiscatter gain 1 + F_ms (1 - E) / E <= 1 / E, F_ms <= 1) over p, and the
    diffuse layer's (its share <= 1, Oren-Nayar's bound) over 1 - p."""
    m = params["metallic"] * (params["metallic"] > principled.WEIGHT_CUTOFF)
    p, layer = principled.glossy_share(params), principled._ior_inputs(params)[0] > 0.0
    gain = 1.0 / float(tables.energy(params["roughness"], math.cos(theta))) if params["multiscatter"] else 1.0
    glossy = (m + (1.0 - m) * layer) * gain / p if p > 0.0 else 0.0
    diffuse = (1.0 - m) * _oren_nayar_cycles_weight(params, theta) / (1.0 - p) if p < 1.0 else 0.0
    return glossy + diffuse


def _oren_nayar_cycles_weight(params, theta):
    """pi (a + b tan theta_V) for the single scattering over N.L / pi, plus the multiple scattering's at
    rho = 1, E_ms <= 1 / (pi (1 - E_avg)) times (1 - E)^2 <= 1, times pi."""
    a, b = oren_nayar_cycles.coefficients(params["diffuse_roughness"])
    e_avg = a * math.pi + oren_nayar_cycles.E_AVG_SLOPE * b
    return math.pi * (a + b * math.tan(theta)) + 1.0 / (1.0 - e_avg)


# The largest sample weight, f cos / pdf, of each model's sampling (docs/mitsuba.md, "Sampling"), for the
# view at theta radians; its ratio's bound, derived from the lobe and the density in the model file
WEIGHT = {
    "phong": lambda p, t: 2.0 / (p["n"] + 1.0),  # at n = 0 too: uniform over the lit side
    "blinn-phong": lambda p, t: 8.0 / (p["n"] + 1.0),  # 8 V.H / (n + 1)
    "phong-normalized": lambda p, t: (p["n"] + 2.0) / (p["n"] + 1.0),  # (n + 2) / (n + 1) N.L
    "blinn-phong-normalized": lambda p, t: (p["n"] + 8.0) / (p["n"] + 1.0),  # (n + 8) / (n + 1) N.L V.H
    "ggx": lambda p, t: 1.0,  # F G / G1(V), F <= 1, G <= G1(V)
    "beckmann": lambda p, t: 1.0035,  # the same, G1 Walter's fit (within 0.35 %) over the exact G1
    "ward": lambda p, t: 2.0,  # 2 N.L / (N.L + N.V)
    "ward-1992": lambda p, t: 1.0 / math.sqrt(math.cos(t)),  # sqrt(N.L / N.V) (h.n)^3 / (2 h.h), h.n <= |h|
    "oren-nayar": lambda p, t: sum(oren_nayar.coefficients(p["sigma"]) * np.array([1.0, math.tan(t)])),
    "oren-nayar-cycles": _oren_nayar_cycles_weight,
    "toon-diffuse": lambda p, t: 1.0,  # the band, over its cone's uniform density
    "toon-glossy": lambda p, t: 1.0,
    "principled": lambda p, t: _principled_weight(p | {"multiscatter": True}, t),
    "principled-ggx": lambda p, t: _principled_weight(p | {"multiscatter": False}, t),
}


def weight_rounding(name, p) -> float:
    """The weight's float32 error, relative: 16 roundings, and where eval and pdf each compute a Gaussian or
    GGX distribution of width alpha (Mitsuba's form in the pdf, the model's in eval), its 1 - cos^2 theta_m
    cancels to u absolute, u / alpha^2 relative in D, 4 u / alpha^2 over both and D's square."""
    alpha = p["roughness"] ** 2 if "roughness" in p else p.get("ward_alpha")
    return 2.0**-20 + (4.0 * 2.0**-24 / alpha**2 if alpha else 0.0)


@pytest.fixture(scope="module")
def mi():
    return mitsuba_path.load()


def full(name, params):
    model = reflection.MODELS[name]
    return model, {p.key: p.default for p in model.params} | params


def bsdf(mi, name, params, colour=COLOUR):
    model, p = full(name, params)
    return mi.load_dict(model.mitsuba(p, mitsuba_path.rgb(colour)))


def interaction(mi, wi):
    """A surface interaction per row of the (k, 3) directions `wi`, in the shading frame."""
    import drjit as dr

    si = dr.zeros(mi.SurfaceInteraction3f, len(wi))
    si.wi = mi.Vector3f(*np.asarray(wi, np.float32).T)
    return si


def view(theta_degrees):
    return energy.view(math.radians(theta_degrees))


def unit32(v):
    """Unit vectors in float32 (as Mitsuba holds them) and their float64 values."""
    v = np.asarray(v, float)
    return (v / np.linalg.norm(v, axis=-1, keepdims=True)).astype(np.float32).astype(float)


def exact_tables():
    """The Principled tables read as they are: both sides read the same numbers (on intervals they are
    otherwise widened by how far Cycles' own may lie, principled_tables.DEVIATION)."""
    return mock.patch.dict(tables.DEVIATION, dict.fromkeys(tables.DEVIATION, 0.0))


def grid_pairs(mi, name, params):
    """(wi, wo) float32 pairs, both above the surface: views from 0 to 89.9 degrees (grazing included) in 4
    azimuths, each against 96 lights on a grid of (cos theta, phi) down to 89.9 degrees and 64 drawn from
    the BSDF itself, so that a sharp lobe's peak is in the grid too."""
    thetas = np.radians([0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 85.0, 89.0, 89.9])
    views = [
        (math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)) for t in thetas for p in (0, 1, 2.5, 4)
    ]
    wi = unit32(views)
    c, phi = np.meshgrid(
        np.cos(np.radians(np.linspace(0.0, 89.9, 8))), np.linspace(0.0, 2.0 * np.pi, 12, endpoint=False)
    )
    s = np.sqrt(1.0 - c * c)
    lights = unit32(np.stack([s * np.cos(phi), s * np.sin(phi), c], axis=-1).reshape(-1, 3))
    rng = np.random.default_rng(1)
    b = bsdf(mi, name, params)
    drawn = []
    for v in wi:
        u = rng.random((3, 64), dtype=np.float32)
        bs, weight = b.sample(
            mi.BSDFContext(), interaction(mi, np.tile(v, (64, 1))), mi.Float(u[0]), mi.Point2f(u[1], u[2])
        )
        wo = np.asarray(bs.wo, float).T
        drawn.append(wo[(wo[:, 2] > 0.0) & (np.asarray(weight, float)[0] > 0.0)])
    pairs = [(np.tile(v, (len(lights), 1)), lights) for v in wi] + [
        (np.tile(v, (len(w), 1)), w) for v, w in zip(wi, drawn, strict=True)
    ]
    WI, WO = (np.concatenate(x) for x in zip(*pairs, strict=True))
    keep = (WI[:, 2] > 0.0) & (WO[:, 2] > 0.0)
    return WI[keep], unit32(WO[keep])


def evaluate(mi, name, params, wi, wo):
    b = bsdf(mi, name, params)
    return np.asarray(
        b.eval(mi.BSDFContext(), interaction(mi, wi), mi.Vector3f(*np.asarray(wo, np.float32).T)), float
    ).T


@pytest.mark.parametrize(("name", "params", "theta"), EVAL_CASES, ids=["lambert", *IDS])
def test_eval_is_the_models_numpy_within_float32(mi, name, params, theta):
    """pi x eval lies in the interval of the model's own numpy evaluated in float32 arithmetic at the same
    float32 directions (core/interval.py), widened by pi's two roundings (docs/conventions.md)."""
    model, p = full(name, params)
    wi, wo = grid_pairs(mi, name, params)
    assert len(wi) > 2500, len(wi)
    value = math.pi * evaluate(mi, name, params, wi, wo)
    N = np.broadcast_to([0.0, 0.0, 1.0], wi.shape)
    d = Directions(Interval.of(N), Interval.of(wo), Interval.of(wi))
    with exact_tables():
        exact = model.numpy(d, np.asarray(COLOUR), p)
    slack = 2.0 * ROUNDING * np.abs(value) + TINY
    lo, hi = exact.lo - slack, exact.hi + slack
    reference = model.numpy(Directions(N, wo, wi), np.asarray(COLOUR), p)
    worst = np.max(np.abs(value - reference) / np.maximum(np.maximum(hi - reference, reference - lo), TINY))
    assert np.all((value >= lo) & (value <= hi)), (
        worst,
        wi[np.argmax(np.any(value > hi, -1) | np.any(value < lo, -1))],
    )
    assert np.ptp(reference) > 0.0  # the grid shows the lobe, not a constant


def chi2_test(mi, name, params, theta):
    from mitsuba.chi2 import BSDFAdapter, ChiSquareTest, SphericalDomain

    model, p = full(name, params)
    plugin = model.mitsuba(p, mitsuba_path.rgb(COLOUR))
    sample, pdf = BSDFAdapter(plugin["type"], plugin, wi=mi.Vector3f(*map(float, view(theta))))
    # the cells' expected counts by the trapezoid rule on ires^2 points: a toon's cone is a step, which
    # 16^2 points put up to 1/30 off along its edge; 64^2 hold it within the test's noise
    ires = 64 if name.startswith("toon") else 16
    return ChiSquareTest(domain=SphericalDomain(), sample_func=sample, pdf_func=pdf, sample_dim=3, ires=ires)


@pytest.mark.parametrize(("name", "params", "theta"), CASES, ids=IDS)
def test_sampling_has_the_density_pdf_says(mi, name, params, theta):
    """Mitsuba's own chi-square test (src/python/python/chi2.py, as Mitsuba's BSDF tests run it)."""
    test = chi2_test(mi, name, params, theta)
    assert test.run(SIGNIFICANCE, test_count=len(CASES), quiet=True), test.messages


def draw(mi, b, theta, count=SAMPLES, seed=7):
    """(weight, bs.pdf, pdf(wo), eval(wo)) of `count` draws for the view at theta degrees."""
    rng = np.random.default_rng(seed)
    u = rng.random((3, count), dtype=np.float32)
    si = interaction(mi, np.tile(view(theta), (count, 1)))
    ctx = mi.BSDFContext()
    bs, weight = b.sample(ctx, si, mi.Float(u[0]), mi.Point2f(u[1], u[2]))
    value = b.eval(ctx, si, bs.wo)
    pdf = b.pdf(ctx, si, bs.wo)
    return (np.asarray(x, float) for x in (weight, bs.pdf, pdf, value))


@pytest.mark.parametrize(("name", "params", "theta"), CASES, ids=IDS)
def test_sample_weight_is_eval_over_pdf_and_its_mean_the_albedo(mi, name, params, theta):
    """bs.pdf is pdf(bs.wo) and the weight eval / pdf, to the division's rounding (u), at most its bound
    (WEIGHT, with 16 roundings); the weights' mean
    is the quadrature albedo within STANDARD_ERRORS of the estimate, the quadrature's stated error and
    float32's sum (docs/conventions.md, "Mitsuba BSDFs")."""
    model, p = full(name, params)
    b = bsdf(mi, name, params, (1.0, 1.0, 1.0))
    weight, bs_pdf, pdf, value = draw(mi, b, theta)
    weight = weight[0]
    assert np.array_equal(bs_pdf, pdf)
    on = pdf > 0.0
    assert np.all(weight[~on] == 0.0)
    assert np.allclose(weight[on] * pdf[on], value[0][on], rtol=2.0**-23, atol=0.0)
    assert weight.max() <= WEIGHT[name](p, math.radians(theta)) * (1.0 + weight_rounding(name, p)), weight.max()
    albedo, error = energy.albedo_and_error(model, p, math.radians(theta))
    mean, spread = weight.mean(), weight.std() / math.sqrt(SAMPLES)
    allowed = STANDARD_ERRORS * spread + error + 2.0**-20 * abs(mean)
    assert abs(mean - albedo) <= allowed, (mean, albedo, spread, error)


@pytest.mark.parametrize("name", sorted({name for name, _, _ in EVAL_CASES}))
def test_flags_say_the_bounce_kind_of_the_term(mi, name):
    """A diffuse term's BSDF is DiffuseReflection, a specular one's GlossyReflection (a path tracer reads
    which kind of bounce a ray left), in its flags and in each sample's sampled_type."""
    import drjit as dr

    model, _ = full(name, {})
    b = bsdf(mi, name, {})
    kind = mi.BSDFFlags.DiffuseReflection if model.term == "diffuse" else mi.BSDFFlags.GlossyReflection
    other = mi.BSDFFlags.GlossyReflection if model.term == "diffuse" else mi.BSDFFlags.DiffuseReflection
    assert mi.has_flag(b.flags(), kind) and not mi.has_flag(b.flags(), other)
    bs, _ = b.sample(mi.BSDFContext(), interaction(mi, [view(30.0)]), mi.Float(0.5), mi.Point2f(0.3, 0.6))
    assert dr.all(bs.sampled_type == mi.UInt32(+kind))
