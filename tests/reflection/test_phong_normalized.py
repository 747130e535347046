"""The energy-normalised Phong BRDF f = (n + 2) / (2 pi) (R.V)^n (Lafortune and Willems 1994; Lewis 1994),
entering as pi f (N.L): hand values from the formula, the directional albedo, the node graphs against
numpy on Blender's passes at its own exponents, the edge cases and the Cycles counterpart; the shared
properties run in tests/reflection/test_every_model.py."""

import itertools
import math

import numpy as np
import pytest

from illumination_lab.core import reflection
from illumination_lab.core.energy import albedo
from illumination_lab.core.reflection.directions import Directions
from illumination_lab.core.reflection.translate import blinn_exponent
from illumination_lab.renderers.registry import RENDERERS
from support.directions import in_plane
from support.light_case import EDGES, S, light_case_against_numpy
from support.reflection_model import COLOUR, ERROR, at, row
from support.render import assert_within_bound, render_live

MODEL = reflection.MODELS["phong-normalized"]


def cos(degrees):
    return math.cos(math.radians(degrees))


# (L, V, R.V, N.L worked out by hand), N = +z. R mirrors L about N: for L at a degrees in the plane of
# incidence R lies at -a, so V at -b has R.V = cos(a - b).
HAND = [
    ("mirror at 30 degrees", in_plane(30.0), in_plane(-30.0), 1.0, cos(30.0)),
    ("L = N, V at 60 degrees", in_plane(0.0), in_plane(-60.0), 0.5, 1.0),
    ("L at 40, V at -20 degrees", in_plane(40.0), in_plane(-20.0), cos(20.0), cos(40.0)),
    # L = (s, 0, s), R = (-s, 0, s), V = (0, s, s): R.V = 1/2
    ("L in x-z, V in y-z, both at 45 degrees", (S, 0.0, S), (0.0, S, S), 0.5, S),
    ("grazing light at 89 degrees, V at its mirror", in_plane(89.0), in_plane(-89.0), 1.0, cos(89.0)),
]


@pytest.mark.parametrize("n", [20.0, 7.5, 0.0])
@pytest.mark.parametrize(("L", "V", "rv", "nl"), [c[1:] for c in HAND], ids=[c[0] for c in HAND])
def test_value_is_ks_os_n_plus_2_over_2_r_dot_v_to_the_n_n_dot_l(L, V, rv, nl, n):
    np.testing.assert_allclose(at(MODEL, L, V, n), COLOUR * (n + 2.0) / 2.0 * rv**n * nl, rtol=1e-12, atol=1e-15)


def test_nothing_outside_both_hemispheres():
    """A BRDF is defined where L and V are both above the surface: 0 for N.L <= 0 or N.V <= 0, n = 0 too."""
    for n in (0.0, 20.0):
        assert not at(MODEL, in_plane(100.0), in_plane(-80.0), n).any()  # N.L < 0
        assert not at(MODEL, (1.0, 0.0, 0.0), in_plane(-60.0), n).any()  # N.L = 0
        assert not at(MODEL, in_plane(30.0), in_plane(-100.0), n).any()  # N.V < 0, R.V = cos 70 degrees > 0
        assert not at(MODEL, in_plane(30.0), (-1.0, 0.0, 0.0), n).any()  # N.V = 0


def brdf(L, V, n):
    """f(L, V) = value / (pi N.L), per channel, where N.L > 0."""
    N = np.broadcast_to([0.0, 0.0, 1.0], L.shape)
    nl = L[..., 2:3]
    return MODEL.numpy(Directions(N, L, V), COLOUR, {"n": n}) / (math.pi * np.where(nl > 0.0, nl, 1.0))


def directions(rng, count):
    v = rng.normal(size=(count, 3))
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


THETAS = (0.0, 30.0, 60.0, 80.0, 89.0)


@pytest.mark.parametrize("n", [0.0, 1.0, 5.0, 11.0, 20.0, 100.0, 1000.0])
def test_directional_albedo_is_1_facing_the_surface_and_below_elsewhere(n):
    """At normal incidence R.V = cos(theta_L) and (n + 2) / (2 pi) integrates cos^n cos over the hemisphere
    to exactly 1; elsewhere the horizon cuts the lobe. pbrt's energy test a <= 1.01 holds with room to
    spare (quadrature error ERROR, core/energy.py)."""
    a = [albedo(MODEL, {"n": n}, math.radians(t)) for t in THETAS]
    print(f"\nn = {n:g}: albedo at theta_V = {THETAS}: " + " ".join(f"{x:.6f}" for x in a))
    assert a[0] == pytest.approx(1.0, abs=ERROR)
    assert max(a) <= 1.0 + ERROR
    assert all(x >= y - ERROR for x, y in itertools.pairwise(a))  # falls towards grazing


@pytest.mark.parametrize("graphs", ["constant", "live"])
@pytest.mark.parametrize("ns", [(20.0, 5.0, 40.0), (0.0, 7.5, 1.0e3)], ids=["T4's n", "n = 0, 7.5, 1e3"])
def test_nodes_match_numpy_on_blenders_passes(bpy, graphs, ns):
    desc = row("phong-normalized", ns)
    result = RENDERERS["nodes"].run(desc) if graphs == "constant" else render_live(desc)
    assert_within_bound(result)


@pytest.mark.parametrize(("name", "N", "V", "position", "n"), EDGES, ids=[e[0] for e in EDGES])
def test_edge_cases_are_the_same_in_nodes_and_numpy(bpy, name, N, V, position, n):
    got, want = light_case_against_numpy(bpy, "phong-normalized", N, V, position, n)
    if name.startswith(("L = -V", "N.V < 0")):  # V below the surface: outside the BRDF's domain
        assert not want.any() and not got.any()


def test_counterpart_is_beckmann_at_the_blinn_exponent_of_phongs_width():
    """n' = blinn_exponent(n) (tests/reflection/test_blinn_phong.py checks it gives Phong's half-width), then
    alpha = sqrt(2 / (n' + 2)) as for Blinn's (N.H)^n'; Cycles squares roughness into alpha."""
    c = MODEL.counterpart
    assert (c.node, c.scatters, c.settings, c.exact) == (
        "ShaderNodeBsdfGlossy",
        ("glossy",),
        {"distribution": "BECKMANN"},
        False,
    )
    for n in (0.0, 1.0, 20.0, 1.0e3):
        assert c.inputs({"n": n})["Roughness"] ** 4 == pytest.approx(2.0 / (blinn_exponent(n) + 2.0), rel=1e-12)
    # the slides' Phong takes the same lobe: both are (R.V)^n, normalised or not
    assert c.inputs({"n": 20.0}) == reflection.MODELS["phong"].counterpart.inputs({"n": 20.0})
