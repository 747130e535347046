"""The energy-normalised Blinn-Phong BRDF f = (n + 8) / (8 pi) (N.H)^n (Akenine-Möller et al., Real-Time
Rendering), entering as pi f (N.L): hand values from the formula, the directional albedo (which the
approximate normalisation lets exceed 1), the node graphs against numpy on Blender's passes at its own
exponents, the edge cases and the Cycles counterpart; the shared properties run in
tests/reflection/test_every_model.py."""

import itertools
import math

import numpy as np
import pytest

from illumination_lab.core import reflection
from illumination_lab.core.energy import albedo
from illumination_lab.core.reflection.directions import Directions
from illumination_lab.renderers.registry import RENDERERS
from support.directions import in_plane
from support.light_case import EDGES, KS, S, light_case_against_numpy
from support.reflection_model import COLOUR, ERROR, at, row
from support.render import assert_within_bound, render_live

MODEL = reflection.MODELS["blinn-phong-normalized"]


def cos(degrees):
    return math.cos(math.radians(degrees))


# (L, V, N.H, N.L worked out by hand), N = +z. H bisects L and V: for L at a and V at -b degrees in the
# plane of incidence it lies at (a - b) / 2 degrees from N.
HAND = [
    ("mirror at 30 degrees", in_plane(30.0), in_plane(-30.0), 1.0, cos(30.0)),
    ("L = N, V at 60 degrees", in_plane(0.0), in_plane(-60.0), cos(30.0), 1.0),
    ("L at 40, V at -20 degrees", in_plane(40.0), in_plane(-20.0), cos(10.0), cos(40.0)),
    # L + V = (s, s, 2s), |L + V| = s sqrt(6)
    ("L in x-z, V in y-z, both at 45 degrees", (S, 0.0, S), (0.0, S, S), 2.0 / math.sqrt(6.0), S),
    ("grazing light at 89 degrees, V at -20", in_plane(89.0), in_plane(-20.0), cos(34.5), cos(89.0)),
]


@pytest.mark.parametrize("n", [20.0, 7.5, 0.0])
@pytest.mark.parametrize(("L", "V", "nh", "nl"), [c[1:] for c in HAND], ids=[c[0] for c in HAND])
def test_value_is_ks_os_n_plus_8_over_8_n_dot_h_to_the_n_n_dot_l(L, V, nh, nl, n):
    np.testing.assert_allclose(at(MODEL, L, V, n), COLOUR * (n + 8.0) / 8.0 * nh**n * nl, rtol=1e-12, atol=1e-15)


def test_nothing_outside_both_hemispheres():
    """A BRDF is defined where L and V are both above the surface: 0 for N.L <= 0 or N.V <= 0, n = 0 too."""
    for n in (0.0, 20.0):
        assert not at(MODEL, in_plane(100.0), in_plane(-80.0), n).any()  # N.L < 0
        assert not at(MODEL, (1.0, 0.0, 0.0), in_plane(-60.0), n).any()  # N.L = 0
        assert not at(MODEL, in_plane(30.0), in_plane(-100.0), n).any()  # N.V < 0, N.H = cos 35 degrees
        assert not at(MODEL, in_plane(30.0), (-1.0, 0.0, 0.0), n).any()  # N.V = 0


def brdf(L, V, n):
    """f(L, V) = value / (pi N.L), per channel, where N.L > 0."""
    N = np.broadcast_to([0.0, 0.0, 1.0], L.shape)
    nl = L[..., 2:3]
    return MODEL.numpy(Directions(N, L, V), COLOUR, {"n": n}) / (math.pi * np.where(nl > 0.0, nl, 1.0))


def normal_incidence(n):
    """The closed form: at V = N, N.H = cos(theta_L / 2) and N.L = 2 cos^2(theta_L / 2) - 1, so with
    u = cos(theta_L / 2) the albedo is (n + 8) / 8 * 8 * integral of u^n (2u^2 - 1) u du over [1/sqrt 2, 1]
    = (n + 8)(n + 2^(-n/2)) / ((n + 2)(n + 4)) (Giesen 2009's exact normalisation is its reciprocal)."""
    return (n + 8.0) * (n + 2.0 ** (-n / 2.0)) / ((n + 2.0) * (n + 4.0))


THETAS = (0.0, 30.0, 60.0, 80.0, 89.0)


@pytest.mark.parametrize("n", [0.0, 1.0, 5.0, 8.8, 20.0, 100.0, 190.0, 1000.0])
def test_directional_albedo_is_the_closed_form_facing_the_surface_and_below_it_elsewhere(n):
    a = [albedo(MODEL, {"n": n}, math.radians(t)) for t in THETAS]
    print(f"\nn = {n:g}: albedo at theta_V = {THETAS}: " + " ".join(f"{x:.6f}" for x in a))
    assert a[0] == pytest.approx(normal_incidence(n), abs=ERROR)
    assert all(x >= y - ERROR for x, y in itertools.pairwise(a))  # largest facing the surface


def test_the_approximate_normalisation_exceeds_pbrts_1_01_between_n_0_37_and_190():
    """(n + 8) / (8 pi) is Real-Time Rendering's approximation: the albedo it gives facing the surface
    peaks at 1.075 near n = 8.8 and is above 1.01 for 0.37 < n < 190 (the closed form on a grid of 1e-3),
    so pbrt's energy test fails for this model as published; at n = 0 it is Lambert's, exactly 1."""
    grid = np.arange(0.0, 2000.0, 1e-3)
    closed = normal_incidence(grid)
    over = grid[closed > 1.01]
    assert closed.max() == pytest.approx(1.0752, abs=1e-4) and grid[closed.argmax()] == pytest.approx(8.76, abs=0.01)
    assert over.min() == pytest.approx(0.374, abs=2e-3) and over.max() == pytest.approx(189.74, abs=2e-2)
    assert albedo(MODEL, {"n": 8.76}, 0.0) == pytest.approx(1.0752, abs=1e-4)  # the model itself, integrated
    assert albedo(MODEL, {"n": 0.0}, 0.0) == pytest.approx(1.0, abs=ERROR)


@pytest.mark.parametrize("graphs", ["constant", "live"])
@pytest.mark.parametrize("ns", [(20.0, 5.0, 40.0), (0.0, 7.5, 1.0e3)], ids=["T4's n", "n = 0, 7.5, 1e3"])
def test_nodes_match_numpy_on_blenders_passes(bpy, graphs, ns):
    desc = row("blinn-phong-normalized", ns)
    result = RENDERERS["nodes"].run(desc) if graphs == "constant" else render_live(desc)
    assert_within_bound(result)


@pytest.mark.parametrize(("name", "N", "V", "position", "n"), EDGES, ids=[e[0] for e in EDGES])
def test_edge_cases_are_the_same_in_nodes_and_numpy(bpy, name, N, V, position, n):
    got, want = light_case_against_numpy(bpy, "blinn-phong-normalized", N, V, position, n)
    if name.startswith(("L = -V", "N.V < 0")):  # V below the surface: outside the BRDF's domain
        assert not want.any() and not got.any()
    if name == "N.H = 1 at the pole, n = 1e6":  # L = V = N: (n + 8) / 8 k_s, the power exactly 1
        np.testing.assert_allclose(want, np.array(KS) * (1.0e6 + 8.0) / 8.0, rtol=1e-15)


def test_counterpart_is_beckmanns_lobe_for_n_dot_h_to_the_n():
    """Walter et al. 2007: alpha_b = sqrt(2 / (n + 2)) matches (N.H)^n; Cycles squares roughness into alpha."""
    c = MODEL.counterpart
    assert (c.node, c.scatters, c.settings, c.exact) == (
        "ShaderNodeBsdfGlossy",
        ("glossy",),
        {"distribution": "BECKMANN"},
        False,
    )
    for n in (0.0, 1.0, 20.0, 1.0e6):
        assert c.inputs({"n": n})["Roughness"] ** 4 == pytest.approx(2.0 / (n + 2.0), rel=1e-12)
