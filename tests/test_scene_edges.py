"""Scene-level edge cases (no light, 64 lights, a light inside an object, the viewer inside a sphere, fog
bounds, huge intensities and exponents, values out of range) through every path that renders the local
model: the live node groups, the constant graphs, the numpy reference (analytic and on Blender's passes)
and the Whitted tracer at depth 1 (support/render.py `every_path`)."""

import numpy as np
import pytest

from illumination_lab.addon import build
from illumination_lab.core import presets, reference, whitted
from illumination_lab.core.camera import view_vectors
from illumination_lab.core.scene import Camera, Fog, Light, Material, Object, Options, Scene, SceneError
from illumination_lab.nodes.shading_groups import SHADING_GROUPS
from support.render import every_path, one_camera


def spheres(lights, materials=None, options=None, fog=None, res=(48, 24), centers=presets.SPHERE_X) -> Scene:
    mats = materials or [
        Material(ka=0.3, kd=0.6, ks=0.5, n=20.0, Od=c) for c in ((0.9, 0.3, 0.2), (0.3, 0.8, 0.3), (0.3, 0.4, 0.9))
    ]
    return Scene(
        camera=one_camera(res),
        objects=[
            Object(name=f"S{i}", material=f"m{i}", center=(x, 0.0, 0.0), segments=128, rings=64)
            for i, x in enumerate(centers)
        ],
        materials={f"m{i}": m for i, m in enumerate(mats)},
        lights=list(lights),
        ambient=(0.4, 0.4, 0.4),
        fog=fog or Fog(),
        options=options or Options(attenuation=True),
    )


def ambient_of(desc: Scene, index: np.ndarray) -> np.ndarray:
    out = np.zeros((*index.shape, 3))
    for k, ob in enumerate(desc.objects):
        m = desc.materials[ob.material]
        out[index == k] = np.multiply(desc.ambient, np.multiply(m.ka, m.Od))
    return out


def test_no_light_leaves_the_ambient_term(bpy):
    desc = spheres([])
    images = every_path(bpy, desc)
    index = reference.geometry(desc)["index"]
    for name, img in images.items():
        np.testing.assert_allclose(
            img[..., :3][index >= 0], ambient_of(desc, index)[index >= 0], atol=1e-6, err_msg=name
        )


def test_64_lights_sum_in_every_path(bpy):
    rng = np.random.default_rng(64)
    kinds = ("point", "spot", "directional")
    lights = [
        Light(
            name=f"L{i:02d}",
            type=kinds[i % 3],
            location=tuple(rng.uniform(-5, 5, 3) + np.array([0.0, -4.0, 2.0])),
            direction=tuple(rng.uniform(-1, 1, 3) - (0, 0, 0.5)),
            color=tuple(rng.uniform(0, 0.06, 3)),
            c1=float(rng.uniform(0, 1)),
            c3=float(rng.uniform(0, 0.2)),
            spot_angle=0.8,
        )
        for i in range(64)
    ]
    desc = spheres(lights, options=Options(attenuation=True, saturation="none"))
    images = every_path(bpy, desc)
    assert np.abs(images["live"] - images["analytic"])[..., :3].max() > 0  # the lights do show
    assert len(bpy.data.node_groups["IL Lights"].nodes) >= 64


def test_a_light_inside_a_sphere_lights_only_the_others(bpy):
    """The light at the centre sphere's centre: every outer point of it has N.L < 0, so ambient only."""
    desc = spheres([Light(name="L", location=(0.0, 0.0, 0.0), color=(2.0, 2.0, 2.0))])
    images = every_path(bpy, desc, whitted_ok=False)
    index = reference.geometry(desc)["index"]
    centre = index == 1
    for name in ("live", "constant", "analytic"):
        np.testing.assert_allclose(images[name][..., :3][centre], ambient_of(desc, index)[centre], atol=1e-6)
    assert images["live"][..., :3][index == 0].max() > ambient_of(desc, index)[index == 0].max() + 0.1
    # Whitted: the light sits inside an object, so its shadow rays are blocked for the other spheres too.
    traced = whitted.render(desc, depth=1)[0]
    np.testing.assert_allclose(traced[..., :3][index >= 0], ambient_of(desc, index)[index >= 0], atol=1e-6)


def test_the_viewer_inside_a_sphere_sees_its_inner_side_lit_from_inside(bpy):
    """Back faces: the normal faces the viewer (Cycles' rule, the reference's too)."""
    desc = Scene(
        camera=Camera(matrix_world=one_camera().matrix_world, resolution=(48, 24)),
        objects=[Object(name="Dome", material="m", center=(0.0, -10.0, 0.0), radius=4.0, segments=128, rings=64)],
        materials={"m": Material(ka=0.2, kd=0.7, ks=0.3, n=10.0)},
        lights=[Light(name="L", location=(1.0, -9.0, 1.0), color=(1.0, 1.0, 1.0))],
        ambient=(0.5, 0.5, 0.5),
        options=Options(),
    )
    images = every_path(bpy, desc)
    hit = images["analytic"][..., 3] > 0
    assert hit.all()  # the sphere surrounds the camera
    assert images["analytic"][..., 0].max() > 0.3  # lit from inside


@pytest.mark.parametrize(("z_a", "z_b"), [(12.0, 12.0), (14.0, 9.0)], ids=["Z_A = Z_B", "Z_A > Z_B"])
def test_fog_with_collapsed_or_reversed_bounds_is_a_step_at_z_a(bpy, z_a, z_b):
    fog = Fog(enabled=True, z_a=z_a, z_b=z_b, s_a=0.1, s_b=0.9, color=(0.2, 0.4, 0.6))
    desc = spheres([presets.slide_light(0.8)], fog=fog, centers=(-2.5, 0.0, 2.5))
    desc.objects[0].center, desc.objects[2].center = (-2.5, -2.0, 0.0), (2.5, 4.0, 0.0)  # depths 7-9 and 13-15
    images = every_path(bpy, desc)
    clear = reference.render(Scene(**{**desc.__dict__, "fog": Fog()}))
    g = reference.geometry(desc)
    Z = view_vectors(desc.camera, g["P"])[1][..., 0]
    for region, S in ((z_a - 1e-3 > Z, 0.1), (z_a + 1e-3 < Z, 0.9)):
        mask = region & (g["index"] >= 0) & (clear[..., :3].max(-1) < 1)
        expected = (1 - S) * clear[..., :3][mask] + S * np.array(fog.color)
        np.testing.assert_allclose(images["analytic"][..., :3][mask], expected, atol=1e-6)


def test_the_camera_inside_fog_blends_the_nearest_points_by_s_a(bpy):
    fog = Fog(enabled=True, z_a=0.0, z_b=30.0, s_a=0.5, s_b=1.0, color=(1.0, 0.0, 0.0))
    desc = spheres([presets.slide_light(0.8)], fog=fog)
    images = every_path(bpy, desc)
    red_share = images["analytic"][..., 0] / np.maximum(images["analytic"][..., :3].sum(-1), 1e-9)
    assert red_share[images["analytic"][..., 3] > 0].min() > 0.45  # at least half the fog colour everywhere


@pytest.mark.parametrize("saturation", ["clamp", "normalize", "none"])
def test_huge_intensities_stay_finite(bpy, saturation):
    desc = spheres([presets.slide_light(1.0e4)], options=Options(saturation=saturation))
    images = every_path(bpy, desc)
    covered = images["analytic"][..., 3] > 0
    peak = images["analytic"][..., :3][covered].max()
    assert (peak == 1.0) if saturation != "none" else (peak > 1.0e3)


@pytest.mark.parametrize("n", [1.0e3, 1.0e4, 1.0e6])
def test_huge_exponents_shrink_the_highlight_to_nothing_not_nan(bpy, n):
    desc = spheres([presets.slide_light(0.8)], materials=[Material(ka=0.3, kd=0.5, ks=0.9, n=n)] * 3)
    images = every_path(bpy, desc)
    no_specular = reference.render(Scene(**{**desc.__dict__, "options": Options(attenuation=True, specular=False)}))
    covered = images["analytic"][..., 3] > 0
    extra = (images["analytic"] - no_specular)[..., :3][covered].max(-1)
    assert (extra > 1e-3).sum() <= {1.0e3: 12, 1.0e4: 3, 1.0e6: 1}[n]  # a point of light, not a disc


def test_out_of_range_values_are_refused_at_the_door_and_clamped_by_the_sockets(bpy):
    """Coefficients and fog amounts outside [0, 1], negative intensities: every entry point rejects them
    (core.scene is the one gate); the group node's sockets clamp what a user types to the same range."""
    for path, value in (
        (("materials", "left", "ka"), 1.5),
        (("materials", "left", "Od"), [1.2, 0, 0]),
        (("fog", "s_a"), -0.1),
        (("lights", 0, "color"), [-1, 1, 1]),
    ):
        d = presets.get("rgb").scene((32, 16)).to_dict()
        target = d
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = value
        with pytest.raises(SceneError, match="out of range"):
            Scene.from_dict(d)
    build.build_scene(presets.get("rgb").scene((32, 16)), build.lab_scene())
    node = bpy.data.materials["left"].node_tree.nodes["Illumination Model"]
    node.inputs["Ambient k_a"].default_value = 1.5
    assert (
        node.inputs["Ambient k_a"].default_value == pytest.approx(1.0)
        or bpy.data.node_groups[SHADING_GROUPS["per-pixel-sphere"]].interface.items_tree["Ambient k_a"].max_value == 1.0
    )
