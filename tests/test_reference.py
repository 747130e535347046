"""The analytic reference renderer: camera convention, ray-sphere hits and T1, against closed forms (no bpy)."""

import math

import numpy as np
import pytest

from illumination_lab.core import camera, presets, reference
from illumination_lab.core.scene import Material, Object, Options, Scene


def one_sphere(resolution=(65, 65), cam_type="PERSP") -> Scene:
    cam = presets.front_camera(resolution)
    cam.type = cam_type
    return Scene(
        camera=cam,
        objects=[Object(name="S", material="m", center=(0.0, 0.0, 0.0))],
        materials={"m": Material(ka=1.0)},
        ambient=(1.0, 1.0, 1.0),
        options=Options(diffuse=False, specular=False),
    )


def test_pixel_centres_and_row_zero_at_top():
    cam = presets.front_camera((65, 33))
    _, dirs = camera.primary_rays(cam)
    np.testing.assert_allclose(dirs[16, 32], [0.0, 1.0, 0.0], atol=1e-15)  # the centre pixel: the view axis
    assert dirs[0, 32, 2] > 0 > dirs[-1, 32, 2]  # row 0 looks up (+Z), the last row down
    assert dirs[16, 0, 0] < 0 < dirs[16, -1, 0]  # column 0 looks left
    # The right edge of pixel W-1 is the frame's edge: its centre is half a pixel in, at tan(fov/2) (1 - 1/W).
    t = math.tan(cam.fov_x / 2)
    np.testing.assert_allclose(dirs[16, -1, 0] / dirs[16, -1, 1], t * (1 - 1 / 65), rtol=1e-12)


def test_perspective_sphere_covers_its_angular_disc():
    """A unit sphere 10 away subtends asin(1/10): covered pixels are those whose ray is within it."""
    desc = one_sphere((101, 101))
    _, dirs = camera.primary_rays(desc.camera)
    expected = np.arccos(dirs[..., 1]) < math.asin(0.1)
    rgba = reference.render(desc)
    np.testing.assert_array_equal(rgba[..., 3] > 0, expected)


def test_ortho_sphere_covers_its_disc():
    desc = one_sphere((80, 80), "ORTHO")
    rgba = reference.render(desc)
    x = (np.arange(80) + 0.5) / 80 * 8.0 - 4.0  # ortho_scale 8 across the width
    expected = (x[None, :] ** 2 + x[::-1, None] ** 2) < 1.0
    np.testing.assert_array_equal(rgba[..., 3] > 0, expected)


def test_hit_points_lie_on_the_sphere_with_outward_normals():
    g = reference.geometry(one_sphere())
    hit = g["index"] >= 0
    np.testing.assert_allclose(np.linalg.norm(g["P"][hit], axis=-1), 1.0, atol=1e-12)
    np.testing.assert_allclose(g["N"][hit], g["P"][hit], atol=1e-12)
    np.testing.assert_allclose(g["P"][32, 32], [0.0, -1.0, 0.0], atol=1e-12)


def test_t1_reads_ia_ka_exactly():
    desc = presets.get("ambient").scene((128, 64))
    rgba = reference.render(desc)
    index = reference.geometry(desc)["index"]
    for k, ob in enumerate(desc.objects):
        # The float32 image holds float32(k_a) exactly (numpy 2 would compare with the float64 k_a).
        np.testing.assert_array_equal(rgba[index == k, :3], np.float32(desc.materials[ob.material].ka))


@pytest.mark.parametrize("name", list(presets.PRESETS))
def test_every_preset_is_finite_and_in_range(name):
    rgba = reference.render(presets.get(name).scene((96, 48)))
    assert np.isfinite(rgba).all()
    assert rgba.min() >= 0.0 and rgba[..., :3].max() <= 1.0
    assert (rgba[..., 3] > 0).sum() > 0.1 * rgba[..., 3].size


def test_shadow_rays_block_exactly_the_analytic_shadow():
    """A unit sphere at the origin, a light straight above at z = 5: ground points at z = -2 are shadowed
    iff their line to the light passes within 1 of the centre (closed form), and a directional light
    from +Z shadows exactly the disc of radius 1 below the sphere."""
    from illumination_lab.core.scene import Light

    desc = one_sphere()
    xs = np.linspace(-3.0, 3.0, 241)
    P = np.stack([xs, np.zeros_like(xs), np.full_like(xs, -2.0)], -1)
    N = np.tile([0.0, 0.0, 1.0], (len(xs), 1))
    point = Light(name="P", location=(0.0, 0.0, 5.0))
    seen = reference.visibility(desc, P, N, point)[:, 0]
    # Distance from the centre to the line through (x, 0, -2) and (0, 0, 5).
    dist = np.abs(xs * 5.0) / np.hypot(xs, 7.0)
    np.testing.assert_array_equal(seen == 0, dist < 1.0)
    sun = Light(name="S", type="directional", direction=(0.0, 0.0, -1.0))
    np.testing.assert_array_equal(reference.visibility(desc, P, N, sun)[:, 0] == 0, np.abs(xs) <= 1.0)  # tangent: hit


def test_the_lit_side_of_a_sphere_never_shadows_itself():
    from illumination_lab.core.scene import Light

    desc = one_sphere((129, 129))
    g = reference.geometry(desc)
    hit = g["index"] >= 0
    light = Light(name="L", location=(2.0, -2.0, 2.0))
    seen = reference.visibility(desc, g["P"][hit], g["N"][hit], light)[:, 0]
    lit = np.sum(g["N"][hit] * (np.array(light.location) - g["P"][hit]), -1) > 0
    assert lit.sum() > 400 and seen[lit].min() == 1.0
