"""Property-based: the vectorised numpy model equals a plain scalar transcription of docs/lecture.md S4-S10,
and has the properties the README claims (monotone in each coefficient, the clamp in [0, 1], the
normalised maximum exactly 1).

The transcription below is written from the slides' formulas with the `math` module, one channel and
one light at a time, independently of core/illumination.py. Hypothesis draws materials, lights, points and
normals; the run is derandomised so a failure reproduces. STRESS=1 draws 5000 examples a test, else 300.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from illumination_lab.core import illumination, vectors
from illumination_lab.core.scene import Fog, Light, Material, Options
from support.strategies import colour, material_strategy, unit
from support.stress import STRESS

coord = st.floats(-5.0, 5.0)
vec = st.tuples(coord, coord, coord)


def scalar_shade(P, N, V, depth, m, lights, ambient, fog, terms):
    """S9-S10 with S7 and S8, per channel, as written in docs/lecture.md (no clamp)."""

    def norm(v):
        length = math.sqrt(sum(x * x for x in v))
        return [x / length for x in v] if length > 0 else [0.0, 0.0, 0.0]

    def dot(a, b):
        return sum(x * y for x, y in zip(a, b, strict=True))

    N, V = norm(N), norm(V)
    out = []
    for c in range(3):
        total = ambient[c] * m.ka * m.Od[c] if terms["ambient"] else 0.0
        for li in lights:
            to_light = [li.location[k] - P[k] for k in range(3)]
            d = math.sqrt(dot(to_light, to_light))
            L = norm(to_light)
            NL = dot(N, L)
            if NL <= 0:
                continue  # theta outside [0, 90]: no diffuse, no highlight (S4)
            R = [2 * N[k] * NL - L[k] for k in range(3)]  # S6
            RV = min(max(dot(R, V), 0.0), 1.0)
            q = li.c1 + li.c2 * d + li.c3 * d * d
            f_at = min(1.0 / q, 1.0) if (terms["attenuation"] and q > 0) else 1.0  # S7
            diffuse = m.kd * m.Od[c] * NL if terms["diffuse"] else 0.0
            specular = m.ks * m.Os[c] * RV**m.n if terms["specular"] else 0.0
            total += f_at * li.color[c] * (diffuse + specular)
        if fog.enabled:  # S8
            if depth < fog.z_a:
                S = fog.s_a
            elif depth > fog.z_b:
                S = fog.s_b
            else:
                S = fog.s_a + (depth - fog.z_a) / (fog.z_b - fog.z_a) * (fog.s_b - fog.s_a)
            total = (1 - S) * total + S * fog.color[c]
        out.append(total)
    return out


materials = st.builds(
    Material, ka=unit, kd=unit, ks=unit, n=st.floats(0.0, 200.0), Od=colour, Os=colour, ki=st.just(0.0)
)
lights = st.lists(
    st.builds(
        Light,
        name=st.just("L"),
        location=vec,
        color=st.tuples(*[st.floats(0.0, 10.0)] * 3),
        c1=st.floats(0.0, 3.0),
        c2=st.floats(0.0, 3.0),
        c3=st.floats(0.0, 3.0),
    ),
    max_size=4,
)
fogs = st.builds(
    lambda on, za, span, sa, sb, col: Fog(enabled=on, z_a=za, z_b=za + span, s_a=sa, s_b=sb, color=col),
    st.booleans(),
    st.floats(0.0, 20.0),
    st.floats(0.01, 20.0),
    unit,
    unit,
    colour,
)
terms = st.fixed_dictionaries({t: st.booleans() for t in ("ambient", "diffuse", "specular", "attenuation")})


@settings(max_examples=5000 if STRESS else 500, derandomize=True, deadline=None)
@given(P=vec, N=vec, V=vec, Z=st.floats(0.0, 40.0), m=materials, lights=lights, ambient=colour, fog=fogs, t=terms)
def test_numpy_model_equals_the_scalar_transcription(P, N, V, Z, m, lights, ambient, fog, t):
    options = Options(intrinsic=False, saturation="none", **t)
    got = illumination.shade(
        np.array([P]), np.array([N]), np.array([V]), np.array([[Z]]), m, lights, ambient, fog, options
    )
    want = scalar_shade(P, N, V, Z, m, lights, ambient, fog, t)
    assert np.isfinite(got).all()
    np.testing.assert_allclose(got[0], want, rtol=1e-9, atol=1e-12)


# -- the README's model properties ------------------------------------------------------------------
# Over point, directional and spot lights, checkered materials, the intrinsic term and every switch:
# the model is monotone in each coefficient, the clamp keeps every channel in [0, 1], normalising maps
# the image maximum to exactly 1. Float64 rounding may break monotonicity by an ulp or so (fog blends
# I + S (I_B - I)): ROUNDING allows for it.

EXAMPLES = 5000 if STRESS else 300
ROUNDING = 1e-12
POINTS = 10

any_lights = st.lists(
    st.builds(
        Light,
        name=st.just("L"),
        type=st.sampled_from(["point", "directional", "spot"]),
        location=vec,
        direction=vec.filter(lambda v: math.hypot(*v) > 1e-6),
        color=st.tuples(*[st.floats(0.0, 10.0)] * 3),
        c1=st.floats(0.0, 3.0),
        c2=st.floats(0.0, 3.0),
        c3=st.floats(0.0, 3.0),
        spot_angle=st.floats(0.0, math.pi / 2),
        spot_exponent=st.floats(0.0, 50.0),
    ),
    max_size=4,
)
checkered = material_strategy(200.0, (0.0, 0.5, 2.0))
all_terms = st.builds(
    Options,
    **{t: st.booleans() for t in ("intrinsic", "ambient", "diffuse", "specular", "attenuation")},
    saturation=st.sampled_from(["clamp", "none"]),
)
points = st.lists(st.tuples(vec, vec, vec, st.floats(0.0, 40.0)), min_size=POINTS, max_size=POINTS)


def shade(pts, m, lights, ambient, fog, options):
    P, N, V, Z = (np.array([p[k] for p in pts], float) for k in range(4))
    return illumination.shade(P, N, V, Z[:, None], m, lights, ambient, fog, options)


def raised(what: str, by: float, m: Material, lights: list[Light], ambient):
    """The same situation with one coefficient (or intensity) raised by `by` (I_L and I_a scaled by 1 + by)."""
    if what in ("ka", "kd", "ks", "ki"):
        return Material(**{**m.__dict__, what: min(1.0, getattr(m, what) + by)}), lights, ambient
    if what == "I_L":
        return m, [Light(**{**li.__dict__, "color": tuple((1 + by) * c for c in li.color)}) for li in lights], ambient
    return m, lights, tuple((1 + by) * c for c in ambient)


@pytest.mark.parametrize("what", ["ka", "kd", "ks", "ki", "I_L", "I_a"])
@settings(max_examples=EXAMPLES, derandomize=True, deadline=None)
@given(pts=points, m=checkered, lights=any_lights, ambient=colour, fog=fogs, options=all_terms, by=st.floats(1e-3, 1.0))
def test_the_model_never_falls_as_a_coefficient_or_an_intensity_rises(what, pts, m, lights, ambient, fog, options, by):
    before = shade(pts, m, lights, ambient, fog, options)
    after = shade(pts, *raised(what, by, m, lights, ambient), fog, options)
    assert np.isfinite(before).all() and (before >= 0).all()
    assert (after >= before - ROUNDING * np.maximum(1.0, before)).all()


@settings(max_examples=EXAMPLES, derandomize=True, deadline=None)
@given(pts=points, m=checkered, lights=any_lights, ambient=colour, options=all_terms, more=st.floats(1e-3, 100.0))
def test_the_highlight_shrinks_as_n_grows_wherever_r_v_is_under_1(pts, m, lights, ambient, options, more):
    """(R.V)^n falls with n for R.V in [0, 1): I never rises with n, and falls wherever a light's
    highlight is seen at 0 < R.V < 1 (measured in I before fog and the clamp, which can hide it)."""
    P, N, V = (np.array([p[k] for p in pts], float) for k in range(3))
    sharper = Material(**{**m.__dict__, "n": m.n + more})
    before = illumination.intensity(P, N, V, m, lights, ambient, options)
    after = illumination.intensity(P, N, V, sharper, lights, ambient, options)
    assert (after <= before + ROUNDING * np.maximum(1.0, before)).all()
    if not options.specular:
        return
    Nn, Vn = vectors.normalize(N), vectors.normalize(V)
    for li in lights:
        L, _ = illumination.light_vector(li, P)
        NL = vectors.dot(Nn, L)[:, 0]
        RV = vectors.dot(2.0 * Nn * vectors.dot(Nn, L) - L, Vn)[:, 0]
        colours = {"diffuse": np.zeros(3), "specular": np.multiply(m.ks, m.Os)}
        reach = illumination.light_contribution(li, P, Nn, Vn, m, colours, options)
        # channels where this light's highlight drops by more than the rounding of the rest of I
        drop = reach * (1.0 - np.power(np.clip(RV, 0.0, 1.0), more))[:, None]
        lit = ((NL > 0) & (RV > 0) & (RV < 1 - 1e-9))[:, None]
        seen = lit & (drop > 1e-9 * np.maximum(1.0, before))
        assert (after[seen] < before[seen]).all()


@settings(max_examples=EXAMPLES, derandomize=True, deadline=None)
@given(
    pts=points,
    m=checkered,
    lights=any_lights,
    ambient=st.tuples(*[st.floats(0.0, 1e4)] * 3),
    fog=st.builds(
        lambda on, za, span, sa, sb, c: Fog(enabled=on, z_a=za, z_b=za + span, s_a=sa, s_b=sb, color=c),
        st.booleans(),
        st.floats(0.0, 20.0),
        st.floats(0.0, 20.0),
        unit,
        unit,
        st.tuples(*[st.floats(0.0, 1e4)] * 3),
    ),
    options=all_terms,
)
def test_the_clamp_keeps_every_channel_in_0_1(pts, m, lights, ambient, fog, options):
    """Intensities and fog colours far past 1: the device maximum applies to the final value (S11)."""
    clamped = shade(pts, m, lights, ambient, fog, Options(**{**options.__dict__, "saturation": "clamp"}))
    assert ((clamped >= 0.0) & (clamped <= 1.0)).all()


@settings(max_examples=EXAMPLES, derandomize=True, deadline=None)
@given(
    pts=points,
    m=checkered,
    lights=any_lights,
    ambient=st.tuples(*[st.floats(0.0, 1e4)] * 3),
    fog=fogs,
    options=all_terms,
    covered=st.lists(st.booleans(), min_size=POINTS, max_size=POINTS),
)
def test_normalising_maps_the_image_maximum_to_exactly_1(pts, m, lights, ambient, fog, options, covered):
    """S11's second remedy on an image of these points; where nothing was hit, alpha and colour are 0
    (a transparent film)."""
    none = Options(**{**options.__dict__, "saturation": "none"})
    rgba = np.zeros((1, POINTS, 4), np.float32)
    rgba[0, :, :3] = shade(pts, m, lights, ambient, fog, none) * np.array(covered)[:, None]
    rgba[0, :, 3] = covered
    out = illumination.normalize_image(rgba)
    seen = out[0, np.array(covered), :3]
    peak = float(rgba[0, np.array(covered), :3].max()) if any(covered) else 0.0
    if peak > 0.0:
        assert seen.max() == 1.0 and (seen >= 0.0).all()
    else:  # nothing to normalise: the image comes back as it was
        np.testing.assert_array_equal(out, rgba)
