"""Blinn-Phong k_s O_s (N.H)^n on the lit side (Blinn 1977, as the slides write Phong's S5): hand values
from the formula, the node graphs against numpy on Blender's passes, the edge cases, the gain it has for
not being normalised, the blinn-vs-phong preset's matched exponent and the Cycles counterpart."""

import math

import numpy as np
import pytest

from illumination_lab.core import presets, reflection
from illumination_lab.core.energy import albedo
from illumination_lab.core.reflection.translate import blinn_exponent
from illumination_lab.renderers.registry import RENDERERS
from support.directions import in_plane
from support.light_case import EDGES, KS, S, light_case_against_numpy
from support.reflection_model import COLOUR, ERROR, at, row
from support.render import assert_within_bound, render_live

MODEL = reflection.MODELS["blinn-phong"]
PHONG = reflection.MODELS["phong"]
GLOSSY = {"ShaderNodeBsdfGlossy", "ShaderNodeBsdfAnisotropic"}  # Blender 4.0 on names the Glossy BSDF the latter

# (L, V, N.H worked out by hand), N = +z. H bisects L and V: for L at a and V at -b degrees in the plane
# of incidence it lies at (a - b) / 2 degrees from N.
HAND = [
    ("mirror at 30 degrees", in_plane(30.0), in_plane(-30.0), 1.0),
    ("L = N, V at 60 degrees", in_plane(0.0), in_plane(-60.0), math.cos(math.radians(30.0))),
    ("L at 40, V at -20 degrees", in_plane(40.0), in_plane(-20.0), math.cos(math.radians(10.0))),
    # L and V 45 degrees off N in perpendicular planes: L + V = (s, s, 2s), |L + V| = s sqrt(6)
    ("L in x-z, V in y-z, both at 45 degrees", (S, 0.0, S), (0.0, S, S), 2.0 / math.sqrt(6.0)),
    # V below the horizon, the light above: H at (30 - 100) / 2 = -35 degrees; the slides' form has no N.V test
    ("V at -100 degrees, below the horizon", in_plane(30.0), in_plane(-100.0), math.cos(math.radians(35.0))),
]


@pytest.mark.parametrize("n", [20.0, 7.5, 0.0])
@pytest.mark.parametrize(("L", "V", "nh"), [c[1:] for c in HAND], ids=[c[0] for c in HAND])
def test_blinn_phong_is_ks_os_n_dot_h_to_the_n(L, V, nh, n):
    np.testing.assert_allclose(at(MODEL, L, V, n), COLOUR * nh**n, rtol=1e-12, atol=1e-15)


def test_no_highlight_from_behind_and_nothing_where_h_is_zero():
    """N.L <= 0 gives 0 even at n = 0; L = -V (V then below the horizon) makes H zero: N.H = 0, so 0
    for n > 0 and pow(0, 0) = 1 at n = 0, as the nodes compute it."""
    for n in (0.0, 20.0):
        assert not at(MODEL, in_plane(100.0), in_plane(-80.0), n).any()  # N.L < 0
        assert not at(MODEL, (1.0, 0.0, 0.0), in_plane(-60.0), n).any()  # N.L = 0 exactly
    L = in_plane(45.0)
    V = tuple(-x for x in L)
    assert not at(MODEL, L, V, 5.0).any()
    np.testing.assert_array_equal(at(MODEL, L, V, 0.0), COLOUR)


@pytest.mark.parametrize("graphs", ["constant", "live"])
@pytest.mark.parametrize("ns", [(20.0, 5.0, 40.0), (0.0, 7.5, 1.0e3)], ids=["T4's n", "n = 0, 7.5, 1e3"])
def test_nodes_match_numpy_on_blenders_passes(bpy, graphs, ns):
    desc = row("blinn-phong", ns)
    result = RENDERERS["nodes"].run(desc) if graphs == "constant" else render_live(desc)
    assert_within_bound(result)


@pytest.mark.parametrize(("name", "N", "V", "position", "n"), EDGES, ids=[e[0] for e in EDGES])
def test_edge_cases_are_the_same_in_nodes_and_numpy(bpy, name, N, V, position, n):
    got, want = light_case_against_numpy(bpy, "blinn-phong", N, V, position, n)
    if name.startswith(("N.H = 1", "L = V = N")):  # H = N: the highlight's peak, k_s exactly whatever n
        np.testing.assert_array_equal(want, KS)
    if name == "L = -V: H is zero, n = 5":
        assert not want.any() and not got.any()


def test_gain_unnormalised_against_the_closed_form():
    """Neither (N.H)^n nor (R.V)^n is normalised: the albedo they reflect (1 / pi of the integral of the
    value over the light's hemisphere) depends on n. At normal incidence N.H = cos(theta_L / 2) and
    R.V = cos(theta_L), so a = 8 (1 - 2^(-(n + 2) / 2)) / (n + 2) for Blinn and 2 / (n + 1) for Phong:
    at the same n Blinn's highlight reflects 4 (1 - 2^(-(n+2)/2)) (n + 1) / (n + 2) times Phong's, about 4."""
    print("\nalbedo of the unnormalised lobes, k_s O_s = 1 (rows n, columns theta_V = 0, 30, 60, 80, 89 degrees)")
    for n in (0.0, 1.0, 5.0, 20.0, 100.0, 1000.0):
        blinn = [albedo(MODEL, {"n": n}, math.radians(t)) for t in (0.0, 30.0, 60.0, 80.0, 89.0)]
        phong = [albedo(PHONG, {"n": n}, math.radians(t)) for t in (0.0, 30.0, 60.0, 80.0, 89.0)]
        print(
            f"n = {n:6g}  blinn-phong " + " ".join(f"{a:.4f}" for a in blinn),
            " phong " + " ".join(f"{a:.4f}" for a in phong),
        )
        assert blinn[0] == pytest.approx(8.0 * (1.0 - 2.0 ** (-(n + 2.0) / 2.0)) / (n + 2.0), abs=ERROR)
        assert phong[0] == pytest.approx(2.0 / (n + 1.0), abs=ERROR)
        assert max(blinn) <= blinn[0] + ERROR and max(phong) <= phong[0] + ERROR  # largest facing the surface


@pytest.mark.parametrize("n", [1.0, 5.0, 20.0, 1.0e3])
def test_matched_exponent_gives_phongs_half_width(n):
    """In the plane of incidence (R.V)^n falls to half at delta = arccos(2^(-1/n)) from the mirror
    direction; (N.H)^n' with n' = blinn_exponent(n) falls to half there too, for any angle of incidence
    (measured on the two models), and n' tends to 4n + ln 2."""
    delta = math.degrees(math.acos(2.0 ** (-1.0 / n)))
    matched = blinn_exponent(n)
    for incidence in (0.0, 30.0, 60.0):
        L, V = in_plane(incidence), in_plane(-incidence + delta)
        np.testing.assert_allclose(at(PHONG, L, V, n), COLOUR / 2.0, rtol=1e-9)
        np.testing.assert_allclose(at(MODEL, L, V, matched), COLOUR / 2.0, rtol=1e-9)
    assert matched - 4.0 * n == pytest.approx(math.log(2.0), abs=0.2 / n)


def test_blinn_vs_phong_preset_is_phong_then_blinn_at_the_matched_and_at_the_same_n():
    materials = list(presets.get("blinn-vs-phong").scene((8, 4)).materials.values())
    assert [(m.specular, m.n) for m in materials] == [
        ("phong", 20.0),
        ("blinn-phong", blinn_exponent(20.0)),
        ("blinn-phong", 20.0),
    ]
    assert all((m.ka, m.kd, m.ks) == (0.4, 0.4, 0.8) for m in materials)  # T4's, beside phong-n


def test_counterpart_is_beckmanns_lobe_for_n_dot_h_to_the_n():
    """Walter et al. 2007: alpha_b = sqrt(2 / (n + 2)) matches the distribution (N.H)^n; Cycles squares
    its roughness input into alpha."""
    c = MODEL.counterpart
    assert (c.node, c.scatters, c.settings, c.exact) == (
        "ShaderNodeBsdfGlossy",
        ("glossy",),
        {"distribution": "BECKMANN"},
        False,
    )
    for n in (0.0, 1.0, 20.0, 1.0e6):
        assert c.inputs({"n": n})["Roughness"] ** 4 == pytest.approx(2.0 / (n + 2.0), rel=1e-12)


def test_the_preset_renders_its_counterparts_in_cycles(bpy):
    """Phong at n = 20 and Blinn at the matched n' map to the same Beckmann lobe (the highlight's width);
    Blinn at n = 20 to a wider one."""
    RENDERERS["cycles-matched"].run(presets.get("blinn-vs-phong").scene((32, 16)), spp=1)
    objects = {o.name: o for o in bpy.data.scenes["IL Render"].objects if o.type == "MESH"}
    glossy = {
        name: next(n for n in o.active_material.node_tree.nodes if n.bl_idname in GLOSSY) for name, o in objects.items()
    }
    roughness = {name: node.inputs["Roughness"].default_value for name, node in glossy.items()}
    assert all(node.distribution == "BECKMANN" for node in glossy.values())
    matched = (2.0 / (blinn_exponent(20.0) + 2.0)) ** 0.25
    assert roughness["Left"] == roughness["Centre"] == pytest.approx(matched, rel=1e-6)
    assert roughness["Right"] == pytest.approx((2.0 / 22.0) ** 0.25, rel=1e-6)
