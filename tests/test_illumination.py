"""The numpy model (core.illumination) against values worked out by hand from docs/lecture.md S3-S11 (no bpy)."""

import math

import numpy as np
import pytest

from illumination_lab.core import illumination, vectors
from illumination_lab.core.scene import Fog, Light, Material, Options

# A point on the unit sphere seen along the camera axis from (0, -10, 0), lit by the slides' light at
# Blender (2, -2, 2): L = (2, -1, 2) / 3, N.L = 1/3, R = 2N(N.L) - L = (-2, -1, -2) / 3, R.V = 1/3, d = 3.
P0 = np.array([[0.0, -1.0, 0.0]])
N0 = np.array([[0.0, -1.0, 0.0]])
V0 = np.array([[0.0, -1.0, 0.0]])
Z0 = np.array([[9.0]])
LIGHT = Light(name="L", location=(2.0, -2.0, 2.0), color=(0.9, 0.9, 0.9))
IA = (0.5, 0.5, 0.5)


def shade(m, terms, lights=(LIGHT,), fog=None, saturation="none", at=(P0, N0, V0, Z0)):
    options = Options(
        **{t: t in terms for t in ("intrinsic", "ambient", "diffuse", "specular", "attenuation")}, saturation=saturation
    )
    P, N, V, Z = at
    return illumination.shade(P, N, V, Z, m, list(lights), IA, fog or Fog(), options)[0]


def test_ambient_is_ia_ka_od():
    m = Material(ka=0.8, Od=(1.0, 0.5, 0.25))
    np.testing.assert_allclose(shade(m, {"ambient"}), [0.4, 0.2, 0.1], atol=1e-12)


def test_intrinsic_is_ki():
    np.testing.assert_allclose(shade(Material(ki=0.3), {"intrinsic"}), [0.3] * 3, atol=1e-12)


def test_diffuse_is_il_kd_od_cos():
    m = Material(kd=0.6, Od=(1.0, 0.5, 0.0))
    np.testing.assert_allclose(shade(m, {"diffuse"}), 0.9 * 0.6 * np.array([1.0, 0.5, 0.0]) / 3.0, atol=1e-12)


@pytest.mark.parametrize("n", [1.0, 2.0, 5.0, 40.0])
def test_specular_is_il_ks_os_cos_n(n):
    m = Material(kd=0.0, ks=0.8, n=n, Os=(1.0, 0.25, 0.5))
    np.testing.assert_allclose(shade(m, {"specular"}), 0.9 * 0.8 * np.array([1.0, 0.25, 0.5]) / 3.0**n, atol=1e-15)


def test_reflection_vector_is_2n_nl_minus_l():
    L = np.array([[2.0, -1.0, 2.0]]) / 3.0
    NL = vectors.dot(N0, L)
    np.testing.assert_allclose(2.0 * N0 * NL - L, [[-2 / 3, -1 / 3, -2 / 3]], atol=1e-15)


@pytest.mark.parametrize(("c", "expected"), [((0.5, 0.25, 0.125), 1 / 2.375), ((0.1, 0.1, 0.0), 1.0), ((0, 0, 0), 1.0)])
def test_attenuation_min_one(c, expected):
    """d = 3: q = c1 + 3 c2 + 9 c3; f_at = min(1/q, 1), and 1 when q = 0 (the limit)."""
    light = Light(name="L", location=(2.0, -2.0, 2.0), color=(0.9, 0.9, 0.9), c1=c[0], c2=c[1], c3=c[2])
    m = Material(kd=0.6)
    np.testing.assert_allclose(shade(m, {"diffuse", "attenuation"}, lights=[light]), [0.18 * expected] * 3, atol=1e-12)


def test_attenuation_switched_off_is_one():
    light = Light(name="L", location=(2.0, -2.0, 2.0), color=(0.9, 0.9, 0.9), c1=4.0)
    np.testing.assert_allclose(shade(Material(kd=0.6), {"diffuse"}, lights=[light]), [0.18] * 3, atol=1e-12)


def test_light_behind_surface_gives_nothing():
    behind = Light(name="B", location=(0.0, 5.0, 0.0))
    m = Material(kd=1.0, ks=1.0, n=1.0)
    np.testing.assert_array_equal(shade(m, {"diffuse", "specular"}, lights=[behind]), [0.0, 0.0, 0.0])


def test_no_highlight_where_nl_is_zero_even_with_n_zero():
    """n = 0 makes (R.V)^0 = 1 on the lit side only: a light in the tangent plane (N.L = 0) adds nothing."""
    grazing = Light(name="G", location=(5.0, -1.0, 0.0))
    lit = shade(Material(ks=1.0, n=0.0), {"specular"})
    np.testing.assert_allclose(lit, [0.9] * 3, atol=1e-12)
    np.testing.assert_array_equal(shade(Material(ks=1.0, n=0.0), {"specular"}, lights=[grazing]), [0.0] * 3)


def test_several_lights_sum():
    second = Light(name="L2", location=(0.0, -3.0, 0.0), color=(0.2, 0.4, 0.6))  # facing: N.L = R.V = 1
    m = Material(kd=0.5, ks=0.25, n=7.0)
    one = shade(m, {"diffuse", "specular"})
    both = shade(m, {"diffuse", "specular"}, lights=[LIGHT, second])
    np.testing.assert_allclose(both - one, np.array([0.2, 0.4, 0.6]) * (0.5 + 0.25), atol=1e-12)


def test_directional_light_uses_its_direction_and_no_attenuation():
    sun = Light(name="S", type="directional", direction=(0.0, 1.0, 0.0), color=(0.7, 0.7, 0.7), c1=9.0)
    np.testing.assert_allclose(
        shade(Material(kd=0.5), {"diffuse", "attenuation"}, lights=[sun]), [0.35] * 3, atol=1e-12
    )


def test_spot_warn_model_inside_and_outside_the_cone():
    # The spot at (0, -3, 0) points at the origin: -L.D = 1 at P0, so the factor is 1 inside the cone.
    spot = Light(
        name="S", type="spot", location=(0.0, -3.0, 0.0), direction=(0.0, 1.0, 0.0), spot_angle=0.3, spot_exponent=4.0
    )
    np.testing.assert_allclose(shade(Material(kd=0.5), {"diffuse"}, lights=[spot]), [0.5] * 3, atol=1e-12)
    # Tilted by 0.2 rad: -L.D = cos 0.2, still inside the 0.3 rad cone; factor cos(0.2)^4.
    tilt = (math.sin(0.2), math.cos(0.2), 0.0)
    tilted = Light(**{**spot.__dict__, "direction": tilt})
    np.testing.assert_allclose(
        shade(Material(kd=0.5), {"diffuse"}, lights=[tilted]), [0.5 * math.cos(0.2) ** 4] * 3, atol=1e-12
    )
    outside = Light(**{**spot.__dict__, "direction": tilt, "spot_angle": 0.1})
    np.testing.assert_array_equal(shade(Material(kd=0.5), {"diffuse"}, lights=[outside]), [0.0] * 3)


@pytest.mark.parametrize(("z", "S"), [(2.0, 0.2), (5.0, 0.2), (9.0, 0.4), (13.0, 0.6), (40.0, 0.6)])
def test_fog_blends_by_s_of_depth(z, S):
    """S8 with Z_A = 5, Z_B = 13, S_A = 0.2, S_B = 0.6: I' = (1 - S) I + S I_B."""
    fog = Fog(enabled=True, z_a=5.0, z_b=13.0, s_a=0.2, s_b=0.6, color=(0.1, 0.2, 0.3))
    m = Material(ka=0.8)
    out = shade(m, {"ambient"}, fog=fog, at=(P0, N0, V0, np.array([[z]])))
    np.testing.assert_allclose(out, (1 - S) * 0.4 + S * np.array([0.1, 0.2, 0.3]), atol=1e-12)


def test_fog_with_equal_bounds_is_a_step():
    fog = Fog(enabled=True, z_a=9.0, z_b=9.0, s_a=0.0, s_b=1.0, color=(1.0, 0.0, 0.0))
    Z = np.array([[8.999], [9.0], [9.001]])
    S = illumination.fog_amount(Z, fog)[:, 0]
    np.testing.assert_array_equal(S, [0.0, 0.0, 1.0])


def test_clamp_truncates_each_channel():
    bright = Light(name="B", location=(0.0, -3.0, 0.0), color=(5.0, 0.5, 0.1))
    out = shade(Material(kd=1.0, Od=(1, 1, 1)), {"diffuse"}, lights=[bright], saturation="clamp")
    np.testing.assert_allclose(out, [1.0, 0.5, 0.1], atol=1e-12)


def test_normalize_divides_by_the_image_maximum():
    rgba = np.array([[[2.0, 1.0, 0.5, 1.0], [4.0, 0.0, 0.0, 1.0], [9.0, 9.0, 9.0, 0.0]]], np.float32)
    out = illumination.normalize_image(rgba)
    np.testing.assert_allclose(out[0, :2, :3], [[0.5, 0.25, 0.125], [1.0, 0.0, 0.0]])
    assert out[..., :3][out[..., 3] > 0].max() == 1.0


def test_zero_vectors_normalise_to_zero():
    np.testing.assert_array_equal(vectors.normalize(np.zeros((2, 3))), np.zeros((2, 3)))
    zero_normal = shade(
        Material(ka=0.5, kd=1.0, ks=1.0, n=1.0), {"ambient", "diffuse", "specular"}, at=(P0, np.zeros((1, 3)), V0, Z0)
    )
    np.testing.assert_allclose(zero_normal, [0.25] * 3, atol=1e-12)  # the ambient term only
