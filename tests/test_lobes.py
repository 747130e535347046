"""Lobe plots (core/lobes.py): what is plotted is the model's own evaluation in the directions plotted,
built here from the angles by hand, in a tilted frame; the 3D lobe's mesh is closed and each vertex lies
at its value; the figure draws exactly those values."""

import math
import re

import numpy as np
import pytest

from illumination_lab.core import lobes, presets
from illumination_lab.core.lobes import Lobe
from illumination_lab.core.reflection import MODELS
from illumination_lab.core.reflection.directions import Directions
from support.directions import TILT

N = TILT @ np.array([0.0, 0.0, 1.0])
T = TILT @ np.array([1.0, 0.0, 0.0])  # the plane of incidence is T-N: L lies in it
B = TILT @ np.array([0.0, 1.0, 0.0])
THETA_I = math.radians(35.0)
L = math.sin(THETA_I) * T + math.cos(THETA_I) * N
V = TILT @ np.array([-math.sin(0.6) * math.cos(0.3), -math.sin(0.6) * math.sin(0.3), math.cos(0.6)])  # off the plane
LOBES = [
    lobes.Lobe("phong", {"n": 20.0}, 0.7),
    lobes.Lobe("phong-normalized", {"n": 12.0}),  # (N.L): not symmetric in L and V
    lobes.Lobe("ggx", {"roughness": 0.35, "f0": 0.04}, 0.5),
    lobes.Lobe("ward", {"ward_alpha": 0.2}),
]


def own(lobe, N_, L_, V_):
    """The model's numpy on these directions, times the lobe's weight: what the plot must show. (At the
    horizon itself the BRDFs step to 0 with N.V, so there the rounding of a direction decides: the tests
    compare the open hemisphere.)"""
    L_, V_ = np.broadcast_arrays(np.asarray(L_, float), np.asarray(V_, float))
    d = Directions(np.broadcast_to(N_, L_.shape), L_, V_)
    return lobe.weight * MODELS[lobe.model].numpy(d, np.ones(3), lobe.params)[..., 0]


def test_polar_values_are_the_models_own_in_the_plane_of_incidence():
    p = lobes.polar(LOBES, N, L, V, "view", count=181)
    a = np.radians(np.linspace(-90.0, 90.0, 181))
    views = np.sin(a)[:, None] * T + np.cos(a)[:, None] * N  # towards L's side for a > 0
    for lobe in LOBES:
        got, want = p.values[lobe.title][1:-1], own(lobe, N, L, views)[1:-1]
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
        assert p.at_free[lobe.title] == pytest.approx(float(own(lobe, N, L, V)), rel=1e-12)
    assert p.held == pytest.approx(THETA_I, abs=1e-12)
    # the mirror lobe peaks on the far side of N from the light, at -theta_i
    assert np.degrees(p.angles[p.values[LOBES[0].title].argmax()]) == pytest.approx(-35.0, abs=0.5)
    # V sits out of the plane: its angle to it, and its own angle in it
    assert p.free_off_plane == pytest.approx(math.asin(float(V @ B)), abs=1e-12)


def test_over_light_holds_the_viewer_and_sweeps_the_light():
    p = lobes.polar(LOBES, N, L, V, "light", count=91)
    projected = V - (V @ N) * N
    T_v = projected / np.linalg.norm(projected)
    a = np.radians(np.linspace(-90.0, 90.0, 91))
    lights = np.sin(a)[:, None] * T_v + np.cos(a)[:, None] * N
    for lobe in LOBES:
        got, want = p.values[lobe.title][1:-1], own(lobe, N, lights, V)[1:-1]
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def test_the_hemisphere_and_the_mesh_are_the_models_own_values():
    frame, _, _, dirs, values = lobes.hemisphere(LOBES, N, L, V, rings=12, segments=24)
    t, f = np.meshgrid(np.linspace(0, math.pi / 2, 13), np.arange(24) * (2 * math.pi / 24), indexing="ij")
    by_hand = (np.sin(t) * np.cos(f))[..., None] * T + (np.sin(t) * np.sin(f))[..., None] * B
    by_hand += np.cos(t)[..., None] * N
    np.testing.assert_allclose(dirs, by_hand, atol=1e-12)
    for lobe in LOBES:
        got, want = values[lobe.title][:-1], own(lobe, N, L, by_hand)[:-1]  # less the horizon's ring
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    lobe, scale = LOBES[2], 0.25
    verts, faces, normals = lobes.mesh(lobe, N, L, V, scale=scale, rings=12, segments=24)
    world = verts @ frame  # tangent-frame coordinates back to the world
    radius = np.linalg.norm(world, axis=-1)
    lit = (radius > 1e-9) & (np.arange(len(verts)) < 1 + 11 * 24)  # less the horizon's ring and the origin
    np.testing.assert_allclose(radius[lit] / scale, own(lobe, N, L, world[lit] / radius[lit, None]), rtol=1e-9)
    np.testing.assert_allclose(world[lit] / radius[lit, None], normals[lit] @ frame, atol=1e-9)
    edges = {}
    for face in faces:
        for a, b in zip(face, face[1:] + face[:1], strict=True):
            edges[min(a, b), max(a, b)] = edges.get((min(a, b), max(a, b)), 0) + 1
    assert set(edges.values()) == {2}  # closed: every edge between exactly two faces
    assert max(max(f) for f in faces) == len(verts) - 1


def test_the_figure_draws_those_values():
    fig = lobes.figure(LOBES, N, L, V, panels=("values", "shape"))
    p = lobes.polar(LOBES, N, L, V)
    for ax, shape in zip(fig.axes[:2], (False, True), strict=True):
        drawn = {line.get_label(): line.get_data() for line in ax.lines}
        for lobe in LOBES:
            angles, radii = drawn[lobe.title]
            want = p.values[lobe.title] / (p.values[lobe.title].max() if shape else 1.0)
            np.testing.assert_allclose(angles, p.angles)
            np.testing.assert_allclose(radii, want, rtol=1e-12)
    image = lobes.picture(LOBES[:2], N, L, V, (320, 160))
    assert image.shape == (160, 320, 3) and image.min() >= 0.0 and image.max() <= 1.0
    assert (image < 0.9).any()  # something is drawn


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: lobes.polar(LOBES, N, np.zeros(3), V), "length > 0"),
        (lambda: lobes.polar(LOBES, N, L, V, "sideways"), "not one of"),
        (lambda: lobes.figure([], N, L, V), "at least one model"),
        (lambda: lobes.figure(LOBES, N, L, V, panels=("pie",)), "unknown panel"),
    ],
)
def test_bad_input_is_one_clear_error(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_light_along_the_normal_takes_the_viewers_plane():
    frame = lobes.tangent_frame(N, N, V)
    projected = V - (V @ N) * N
    np.testing.assert_allclose(frame[0], projected / np.linalg.norm(projected), atol=1e-12)
    frame = lobes.tangent_frame(N, N, N)  # both along N: any tangent, still a right-handed frame
    np.testing.assert_allclose(frame @ frame.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(frame) == pytest.approx(1.0)


def test_the_ladder_states_the_half_maximum_widths_its_spheres_have():
    """Each model-ladder sphere's lobe at normal incidence, sampled every 0.001 degrees from the peak: the
    half-maximum lies between the last sample at or above half and the first below, so their midpoint is
    within 0.0005 degrees of it; the summary states it to 0.1 degrees (rounding: 0.05 at most)."""
    p = presets.get("model-ladder")
    stated = [float(x) for x in re.findall(r"(\d+\.\d)°", p.summary)]
    a = np.radians(np.arange(0.0, 90.0, 0.001))
    V = np.stack([np.sin(a), np.zeros_like(a), np.cos(a)], axis=-1)
    measured = []
    for m in (p.scene((8, 4)).materials[ob.material] for ob in p.scene((8, 4)).objects):
        values = Lobe(m.specular, m.params).value(np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, 1.0]), V)
        k = int(np.argmax(values < 0.5 * values[0]))
        measured.append(math.degrees(0.5 * (a[k - 1] + a[k])))
    print("half-maximum widths", [f"{w:.3f}" for w in measured], "stated", stated)
    assert stated == pytest.approx(measured, abs=0.05 + 0.0005)
    assert max(measured) - min(measured) > 0.5  # the microfacet lobes are not at Phong's 15.0 degrees
