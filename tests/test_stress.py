"""Numerical stability: every edge case of docs/conventions.md through every render path.

Two kinds of checks. Light-level cases (n at 0 and huge, R.V rounded above 1, N.L <= 0, d = 0,
c = 0, a zero normal, a spot's edge) feed one light group constant inputs on a probe plane and compare
the rendered value with core.illumination on the same inputs: that reaches corners no scene geometry can.
Scene-level cases (no light, 64 lights, a light inside an object, the viewer inside a sphere, fog
bounds, huge intensities and exponents) render through the live node groups, the constant graphs,
the numpy reference (analytic and on Blender's passes) and the Whitted tracer at depth 1.
`make stress` runs the same with many more random scenes (STRESS=1).
"""

import copy
import functools
import json
import math
import os
import random
import signal
import subprocess
import sys
import time
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from illumination_lab.addon import build
from illumination_lab.core import bounds, exr, illumination, presets, reference, whitted
from illumination_lab.core.camera import view_vectors
from illumination_lab.core.scene import Camera, Fog, Light, Material, Object, Options, Scene, SceneError
from illumination_lab.nodes import groups
from illumination_lab.nodes.drivers import SCALE
from illumination_lab.nodes.graph import Graph, new_material
from illumination_lab.renderers.passes import configure_emission_path, render_passes
from illumination_lab.renderers.registry import RENDERERS
from support import assert_within_bound, check_primitives, colour, fogs, lights, materials, options, render_live

STRESS = bool(os.environ.get("STRESS"))


# -- light-level probes ----------------------------------------------------------------------------


def probe(
    bpy, kind: str, P, N, V, Kd, Ks, n, light: Light, terms=("diffuse", "specular", "attenuation"), specular="phong"
):
    """Render one light group (Lambert and `specular`) with constant inputs on a plane filling a 4 x 4
    image; return its value."""
    from mathutils import Vector

    scene = bpy.data.scenes.get("IL Probe") or bpy.data.scenes.new("IL Probe")
    for obj in list(scene.objects):
        bpy.data.objects.remove(obj)
    mat = bpy.data.materials.new("probe")
    if mat.node_tree is None:
        mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    g = Graph(tree)
    node = g.group(groups.light_group(kind, ("lambert", specular)), "light")
    euler = Vector(light.direction).to_track_quat("-Z", "Y").to_euler("XYZ")
    sources = {label for label, *_ in groups.SOURCE.values()}  # what drivers feed, scaled (nodes/drivers.py)
    values = {
        "P": P,
        "N": N,
        "V": V,
        "Kd": Kd,
        "Ks": Ks,
        "Shininess n": n,
        "Position": light.location,
        "Rotation": tuple(euler),
        "Color": light.color,
        "Power": 1.0,
        "Spot Size": 2.0 * light.spot_angle,
        **{
            p: getattr(light, k)
            for k, p in (
                ("c1", "Attenuation c1"),
                ("c2", "Attenuation c2"),
                ("c3", "Attenuation c3"),
                ("spot_exponent", "Spot Exponent p"),
            )
        },
        **{t.capitalize(): float(t in terms) for t in ("diffuse", "specular", "attenuation")},
    }
    for socket in node.inputs:
        if socket.name in values and socket.name in sources:
            value = values[socket.name]
            values[socket.name] = tuple(SCALE * x for x in value) if isinstance(value, tuple) else SCALE * value
        if socket.name in values:
            g.feed(
                socket,
                tuple(float(x) for x in values[socket.name])
                if isinstance(values[socket.name], tuple)
                else float(values[socket.name]),
            )
    emission = g.node("ShaderNodeEmission")
    g.feed(emission.inputs["Color"], node.outputs["Color"])
    g.feed(emission.inputs["Strength"], 1.0)
    g.feed(g.node("ShaderNodeOutputMaterial").inputs["Surface"], emission.outputs[0])
    plane = bpy.data.meshes.new("probe")
    plane.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2, 3)])
    plane.materials.append(mat)
    obj = bpy.data.objects.new("probe", plane)
    scene.collection.objects.link(obj)
    cam = bpy.data.objects.new("probe camera", bpy.data.cameras.new("probe camera"))
    cam.data.type, cam.data.ortho_scale = "ORTHO", 1.0
    cam.location = (0.0, 0.0, 5.0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    scene.render.resolution_x = scene.render.resolution_y = 4
    configure_emission_path(scene)
    passes, _ = render_passes(scene, [obj], normalize=False)
    return passes["rgba"][..., :3].astype(float)


def numpy_value(P, N, V, Kd, Ks, n, light: Light, terms=("diffuse", "specular", "attenuation"), specular="phong"):
    options = Options(**{t: t in terms for t in ("diffuse", "specular", "attenuation")})
    arr = [np.array([x], float) for x in (P, N, V)]
    colours = {"diffuse": np.array(Kd), "specular": np.array(Ks)}
    return illumination.light_contribution(light, *arr, Material(n=n, specular=specular), colours, options)[0]


UP = (0.0, 0.0, 1.0)
ORIGIN = (0.0, 0.0, 0.0)
TILTED = Light(name="L", location=(1.0, 0.0, 1.0), color=(1.0, 1.0, 1.0))  # 45 degrees off the normal
ABOVE = Light(name="L", location=(0.0, 0.0, 2.0), color=(1.0, 1.0, 1.0))
V_MIRROR = (-math.sqrt(0.5), 0.0, math.sqrt(0.5))  # R of TILTED about UP: R.V = 1, but not in float32
V_NEAR = tuple(np.array([-0.7, 0.05, 0.7]) / np.linalg.norm([-0.7, 0.05, 0.7]))  # R.V just under 1
# (name, kind, P, N, V, n, light, what the conventions table says)
CASES = [
    ("n = 0: (R.V)^0 = 1 over the lit side", "point", ORIGIN, UP, V_NEAR, 0.0, TILTED, None),
    ("n < 1", "point", ORIGIN, UP, V_NEAR, 0.5, TILTED, None),
    ("n = 1e3 underflows", "point", ORIGIN, UP, (0.0, 0.0, 1.0), 1e3, TILTED, "no highlight"),
    ("n = 1e4 underflows", "point", ORIGIN, UP, (0.0, 0.0, 1.0), 1e4, TILTED, "no highlight"),
    ("n = 1e6 underflows", "point", ORIGIN, UP, (0.0, 0.0, 1.0), 1e6, TILTED, "no highlight"),
    ("n = 1e6 at R.V = 1 exactly", "point", ORIGIN, UP, UP, 1e6, ABOVE, None),
    ("n = 40 at R.V = 1 in float64 only", "point", ORIGIN, UP, V_MIRROR, 40.0, TILTED, None),
    (
        "R.V rounded above 1",
        "point",
        ORIGIN,
        tuple(np.array([1, 1, 1]) / math.sqrt(3)),
        tuple(np.array([1, 1, 1]) / math.sqrt(3)),
        1e6,
        Light(name="L", location=(2.0, 2.0, 2.0)),
        None,
    ),
    ("N.L < 0: light behind", "point", ORIGIN, UP, UP, 10.0, Light(name="L", location=(0, 0, -2)), "zero"),
    ("N.L = 0: light in the tangent plane", "point", ORIGIN, UP, UP, 0.0, Light(name="L", location=(2, 0, 0)), "zero"),
    ("d = 0: light at the point", "point", ORIGIN, UP, UP, 0.0, Light(name="L", location=ORIGIN), "zero"),
    ("c1 = c2 = c3 = 0", "point", ORIGIN, UP, V_NEAR, 5.0, Light(name="L", location=(1, 0, 1), c1=0.0), None),
    ("zero normal", "point", ORIGIN, (0.0, 0.0, 0.0), UP, 0.0, TILTED, "zero"),
    ("huge intensity", "point", ORIGIN, UP, V_NEAR, 5.0, Light(name="L", location=(1, 0, 1), color=(1e4,) * 3), None),
    (
        "spot inside its cone",
        "spot",
        ORIGIN,
        UP,
        UP,
        5.0,
        Light(name="L", type="spot", location=(0, 0, 2), direction=(0.1, 0, -1), spot_angle=0.4, spot_exponent=3),
        None,
    ),
    (
        "spot outside its cone",
        "spot",
        ORIGIN,
        UP,
        UP,
        5.0,
        Light(name="L", type="spot", location=(0, 0, 2), direction=(1, 0, -1), spot_angle=0.4),
        "zero",
    ),
    (
        "spot exponent 0",
        "spot",
        ORIGIN,
        UP,
        UP,
        5.0,
        Light(name="L", type="spot", location=(0, 0, 2), direction=(0.1, 0, -1), spot_angle=0.4, spot_exponent=0),
        None,
    ),
    (
        "directional from behind",
        "directional",
        ORIGIN,
        UP,
        UP,
        5.0,
        Light(name="L", type="directional", direction=(0, 0, 1)),
        "zero",
    ),
]


@pytest.mark.parametrize(("name", "kind", "P", "N", "V", "n", "light", "expect"), CASES, ids=[c[0] for c in CASES])
def test_light_group_edge_cases_match_numpy(bpy, name, kind, P, N, V, n, light, expect):
    Kd, Ks = (0.6, 0.5, 0.4), (0.7, 0.8, 0.9)
    got = probe(bpy, kind, P, N, V, Kd, Ks, n, light)
    want = numpy_value(P, N, V, Kd, Ks, n, light)
    assert np.isfinite(got).all() and np.isfinite(want).all()
    options = Options(diffuse=True, specular=True, attenuation=True)
    bound = bounds.light_bound(light, P, N, V, {"diffuse": Kd, "specular": Ks}, Material(n=n), options)
    assert ((got >= bound.lo) & (got <= bound.hi)).all(), (got[0, 0], bound)
    if expect == "zero":
        assert np.abs(want).max() == 0.0 and np.abs(got).max() == 0.0
    if expect == "no highlight":  # only the diffuse part is left
        diffuse = numpy_value(P, N, V, Kd, Ks, n, light, terms=("diffuse", "attenuation"))
        np.testing.assert_allclose(want, diffuse, atol=1e-12)


def test_pow_conventions_are_the_nodes(bpy):
    """n = 0 lights the whole lit side with the highlight colour; a huge n keeps only R.V = 1 exactly."""
    Kd, Ks = (0.0, 0.0, 0.0), (0.5, 0.5, 0.5)
    lit = probe(bpy, "point", ORIGIN, UP, V_NEAR, Kd, Ks, 0.0, TILTED, terms=("specular",))
    np.testing.assert_allclose(lit, 0.5, atol=1e-6)  # k_s (R.V)^0 with I_L = 1
    peak = probe(bpy, "point", ORIGIN, UP, UP, Kd, Ks, 1e6, ABOVE, terms=("specular",))
    np.testing.assert_allclose(peak, 0.5, atol=1e-6)  # R.V = 1 exactly: 1^n = 1 for any n
    off_peak = probe(bpy, "point", ORIGIN, UP, V_NEAR, Kd, Ks, 1e6, TILTED, terms=("specular",))
    assert np.abs(off_peak).max() == 0.0  # underflow to exactly 0, never NaN


@pytest.mark.parametrize("specular", ["phong", "blinn-phong"])
def test_r_dot_v_rounded_above_1_is_clamped_to_1_exactly(bpy, specular):
    """An exact probe of the clamp (docs/conventions.md): 64 x 64 pixels, each with its own unit N (a
    fan of directions around +Z), V = N and the light at P + 2N, so L = N, R = N and R.V = 1 in exact
    arithmetic; in float32 it rounds a few ulps either side. At n = 1e6, a base 1 ulp above 1 would give
    (1 + 1.2e-7)^1e6 = 1.127: with the clamp no pixel exceeds k_s = 0.5 (0.5 x a power <= 1 is exact),
    and the pixels that reached R.V >= 1 read 0.5 exactly. The same holds for Blinn's N.H, H = N."""
    scene = bpy.data.scenes.get("IL Probe") or bpy.data.scenes.new("IL Probe")
    mat = new_material("rv probe")
    g = Graph(mat.node_tree)
    xyz = g.node("ShaderNodeSeparateXYZ")
    g.feed(xyz.inputs[0], g.node("ShaderNodeNewGeometry").outputs["Position"])
    fan = g.node("ShaderNodeCombineXYZ")
    g.feed(fan.inputs[0], g.math("MULTIPLY", xyz.outputs[0], 0.37))
    g.feed(fan.inputs[1], g.math("MULTIPLY", xyz.outputs[1], 0.29))
    g.feed(fan.inputs[2], 1.0)
    N = g.vec("NORMALIZE", fan.outputs[0])
    P = g.node("ShaderNodeNewGeometry").outputs["Position"]
    light = g.vec("SCALE", g.vec("ADD", P, g.vec("SCALE", N, scale=2.0)), scale=SCALE)  # the socket is scaled
    node = g.group(groups.light_group("point", ("lambert", specular)), "light")
    inputs = {"P": P, "N": N, "V": N, "Kd": (0.0, 0.0, 0.0), "Ks": (0.5, 0.5, 0.5), "Shininess n": 1.0e6}
    inputs |= {"Position": light, "Color": (SCALE,) * 3, "Power": SCALE, "Attenuation c1": SCALE}
    inputs |= {"Diffuse": 0.0, "Specular": 1.0, "Attenuation": 0.0}
    for name, value in inputs.items():
        g.feed(node.inputs[name], value)
    emission = g.node("ShaderNodeEmission")
    g.feed(emission.inputs["Color"], node.outputs["Color"])
    g.feed(g.node("ShaderNodeOutputMaterial").inputs["Surface"], emission.outputs[0])
    plane = bpy.data.meshes.new("rv probe")
    plane.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2, 3)])
    plane.materials.append(mat)
    obj = bpy.data.objects.new("rv probe", plane)
    scene.collection.objects.link(obj)
    cam = bpy.data.objects.new("rv camera", bpy.data.cameras.new("rv camera"))
    cam.data.type, cam.data.ortho_scale, cam.location = "ORTHO", 2.0, (0.0, 0.0, 5.0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    scene.render.resolution_x = scene.render.resolution_y = 64
    configure_emission_path(scene)
    value = render_passes(scene, [obj], normalize=False)[0]["rgba"][..., :3]
    assert value.max() <= 0.5
    assert (value == 0.5).sum() > 1000  # R.V reached 1 (exactly, or above and clamped) on many pixels


# -- scene-level cases: every render path ----------------------------------------------------------


def one_camera(res=(48, 24)) -> Camera:
    return presets.front_camera(res)


def paths(bpy, desc: Scene, *, whitted_ok: bool = True) -> dict[str, np.ndarray]:
    """The image of `desc` from every path that renders the local model, plus node-vs-passes checks."""
    live = render_live(desc)
    constant = RENDERERS["nodes"].run(desc)
    p = live.passes
    on_passes = reference.shade_passes(live.scene, p["Position"].astype(float), p["Normal"].astype(float), p["index"])
    out = {"live": live.rgba, "constant": constant.rgba, "passes": on_passes, "analytic": reference.render(desc)}
    if whitted_ok:  # Whitted at depth 1 is the local model with shadow rays (S17)
        out["whitted"] = whitted.render(desc, depth=1)[0]
        shadowed = reference.render(desc, shadows=True)
        scale = max(1.0, float(np.abs(shadowed).max()))
        assert np.abs(out["whitted"] - shadowed).max() <= 1e-6 * scale
    for name, img in out.items():
        assert np.isfinite(img).all(), name
    assert_within_bound(live)  # and so within the bound's width of each other
    assert_within_bound(constant)
    return out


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
    images = paths(bpy, desc)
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
    images = paths(bpy, desc)
    assert np.abs(images["live"] - images["analytic"])[..., :3].max() > 0  # the lights do show
    assert len(bpy.data.node_groups["IL Lights"].nodes) >= 64


def test_a_light_inside_a_sphere_lights_only_the_others(bpy):
    """The light at the centre sphere's centre: every outer point of it has N.L < 0, so ambient only."""
    desc = spheres([Light(name="L", location=(0.0, 0.0, 0.0), color=(2.0, 2.0, 2.0))])
    images = paths(bpy, desc, whitted_ok=False)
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
    images = paths(bpy, desc)
    hit = images["analytic"][..., 3] > 0
    assert hit.all()  # the sphere surrounds the camera
    assert images["analytic"][..., 0].max() > 0.3  # lit from inside


@pytest.mark.parametrize(("z_a", "z_b"), [(12.0, 12.0), (14.0, 9.0)], ids=["Z_A = Z_B", "Z_A > Z_B"])
def test_fog_with_collapsed_or_reversed_bounds_is_a_step_at_z_a(bpy, z_a, z_b):
    fog = Fog(enabled=True, z_a=z_a, z_b=z_b, s_a=0.1, s_b=0.9, color=(0.2, 0.4, 0.6))
    desc = spheres([presets.slide_light(0.8)], fog=fog, centers=(-2.5, 0.0, 2.5))
    desc.objects[0].center, desc.objects[2].center = (-2.5, -2.0, 0.0), (2.5, 4.0, 0.0)  # depths 7-9 and 13-15
    images = paths(bpy, desc)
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
    images = paths(bpy, desc)
    red_share = images["analytic"][..., 0] / np.maximum(images["analytic"][..., :3].sum(-1), 1e-9)
    assert red_share[images["analytic"][..., 3] > 0].min() > 0.45  # at least half the fog colour everywhere


@pytest.mark.parametrize("saturation", ["clamp", "normalize", "none"])
def test_huge_intensities_stay_finite(bpy, saturation):
    desc = spheres([presets.slide_light(1.0e4)], options=Options(saturation=saturation))
    images = paths(bpy, desc)
    covered = images["analytic"][..., 3] > 0
    peak = images["analytic"][..., :3][covered].max()
    assert (peak == 1.0) if saturation != "none" else (peak > 1.0e3)


@pytest.mark.parametrize("n", [1.0e3, 1.0e4, 1.0e6])
def test_huge_exponents_shrink_the_highlight_to_nothing_not_nan(bpy, n):
    desc = spheres([presets.slide_light(0.8)], materials=[Material(ka=0.3, kd=0.5, ks=0.9, n=n)] * 3)
    images = paths(bpy, desc)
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
        or bpy.data.node_groups[groups.SHADING_GROUPS["per-pixel-sphere"]].interface.items_tree["Ambient k_a"].max_value
        == 1.0
    )


# -- random scenes: nodes against numpy --------------------------------------------------------------


@settings(
    max_examples=300 if STRESS else 24,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(
    mats=st.lists(materials, min_size=1, max_size=3),
    lit=st.lists(lights, max_size=3),
    ambient=colour,
    fog=fogs,
    opts=options,
    xs=st.lists(st.floats(-3.0, 3.0), min_size=1, max_size=3),
)
def test_random_scenes_render_alike_in_nodes_and_numpy(bpy, mats, lit, ambient, fog, opts, xs):
    """Hypothesis draws materials, lights of every type, fog and switches; the live node groups and the
    constant graphs match the numpy model on Blender's passes within float32's bound."""
    lit = [Light(**{**li.__dict__, "name": f"L{i}"}) for i, li in enumerate(lit)]  # hypothesis may repeat one
    desc = Scene(
        camera=one_camera((32, 16)),
        objects=[
            Object(
                name=f"S{i}",
                material=f"m{i % len(mats)}",
                center=(x, 0.5 * i, 0.3 * i),
                radius=0.9,
                segments=64,
                rings=32,
            )
            for i, x in enumerate(xs)
        ],
        materials={f"m{i}": m for i, m in enumerate(mats)},
        lights=lit,
        ambient=ambient,
        fog=fog,
        options=opts,
    )
    paths(bpy, Scene.from_dict(desc.to_dict()), whitted_ok=False)  # through the gate, as every entry point


# -- random scenes: Cycles' sphere primitives against the exact spheres -------------------------------------


@st.composite
def sphere_scenes(draw):
    """Spheres of any size before a camera of either kind, overlapping each other, the ground and the
    camera itself, some of glass, with a clip start anywhere from nothing to past the nearest ones."""
    camera = presets.front_camera((48, 32))
    camera.type = draw(st.sampled_from(["PERSP", "ORTHO"]))
    camera.fov_x, camera.ortho_scale = draw(st.floats(0.3, 1.5)), draw(st.floats(2.0, 12.0))
    camera.clip_start = draw(st.floats(1e-3, 9.0))
    mats, objects = {}, []
    for i in range(draw(st.integers(1, 4))):
        mats[f"m{i}"] = Material(**{**draw(materials).__dict__, "kt": draw(st.sampled_from([0.0, 0.0, 0.8]))})
        centre = (draw(st.floats(-3.0, 3.0)), draw(st.floats(-10.5, 3.0)), draw(st.floats(-1.0, 1.0)))
        objects.append(Object(name=f"S{i}", material=f"m{i}", center=centre, radius=draw(st.floats(0.05, 2.5))))
    if draw(st.booleans()):
        mats["ground"] = Material(kd=0.8)
        objects.append(Object(name="Ground", material="ground", shape="plane", center=(0.0, 0.0, -1.0), size=30.0))
    return Scene(camera=camera, objects=objects, materials=mats, lights=[presets.slide_light()], ambient=(0.3,) * 3)


@settings(
    max_examples=200 if STRESS else 16,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(desc=sphere_scenes())
def test_random_scenes_show_every_opaque_sphere_exactly_in_cycles(bpy, desc):
    """Wherever the rule makes a sphere Cycles' primitive, each pixel on it is the exact sphere's point;
    wherever it keeps the mesh (glass, around the camera, cut by the clip start), coverage still agrees
    with the analytic image one pixel in from every edge: a primitive made where a ray starts inside it
    would vanish there."""
    desc = Scene.from_dict(desc.to_dict())
    check_primitives(RENDERERS["cycles-matched"].run(desc, spp=1), outlines=False)


# -- malformed scene descriptions -------------------------------------------------------------------------

json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-(10**400), 10**400) | st.floats(allow_nan=True) | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=12,
)
# Where a value is a number or a name, its edges half the time: zero and subnormal lengths, integers past
# float64 and past 400 digits, and names Blender cannot keep.
EDGES = {
    "number": st.sampled_from([0, -0.0, 5e-324, 1e-300, -1e-300, 1e-5, 2**64, 10**400, -(10**400)]),
    "text": st.sampled_from(["", "\x00", "\ud800", "\n", "\u00e9" * 40, "Left", "Light", "left"]),
}


def json_form(desc: Scene) -> dict:
    """The description as a file holds it: vectors and matrix rows as lists (to_dict keeps tuples)."""
    return json.loads(json.dumps(desc.to_dict()))


BASES = {name: json_form(presets.get(name).scene((16, 8))) for name in ("shadows", "shading", "multi-light")}


def json_paths(d, prefix=()):
    """Every path into nested mappings and lists, containers included."""
    items = d.items() if isinstance(d, dict) else enumerate(d) if isinstance(d, list) else ()
    for k, v in items:
        yield (*prefix, k)
        yield from json_paths(v, (*prefix, k))


def mutate(base: dict, path: tuple, how: str, value=None) -> dict:
    """A copy of `base` with the value at `path` replaced or dropped (a key of a mapping, an element of a
    list), or with `value` added beside it (a new key, an element appended)."""
    d = copy.deepcopy(base)
    target = d
    for key in path[:-1]:
        target = target[key]
    if how == "replace":
        target[path[-1]] = value
    elif how == "drop":
        del target[path[-1]]
    elif isinstance(target, dict):
        target[f"extra_{path[-1]}"] = value
    else:
        target.append(value)
    return d


def value_at(d, path: tuple):
    return functools.reduce(lambda target, key: target[key], path, d)


def mutations(name: str):
    def change(path):
        old = value_at(BASES[name], path)
        kind = "text" if isinstance(old, str) else "number" if isinstance(old, int | float) else None
        values = st.one_of(EDGES[kind], json_values) if kind and not isinstance(old, bool) else json_values
        return st.tuples(st.just(name), st.just(path), st.sampled_from(["replace", "drop", "add"]), values)

    return st.sampled_from(list(json_paths(BASES[name]))).flatmap(change)


def one_line_error(err: SceneError) -> str:
    text = str(err)
    assert text and len(text) < 400 and "\n" not in text, text
    return text


@settings(max_examples=2000 if STRESS else 400, derandomize=True, deadline=None)
@given(change=st.sampled_from(list(BASES)).flatmap(mutations))
def test_malformed_scene_descriptions_raise_only_scene_errors(change):
    """Whatever is wrong with a description, the gate answers with a one-line SceneError naming what, never
    another exception, and what it accepts renders in the reference without NaN and without a floating-point
    warning: a division by zero means garbage got through even where the image comes out finite (a zero
    camera axis rendered black)."""
    name, path, how, value = change
    try:
        desc = Scene.from_dict(mutate(BASES[name], path, how, value))
    except SceneError as err:
        one_line_error(err)
        return
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        assert np.isfinite(reference.render(desc)).all()


SHEARED = [[1.0, 0.5, 0.0, 0.0], [0.0, 0.0, -1.0, -10.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
SINGULAR = [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, -10.0], [0.0, 1.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
# What the gate let through before, each found by a search of millions of targeted mutations (every JSON
# type at every path of three presets, pairs and triples of them): (id, path, how, value, the message).
FALSIFIERS = [
    (
        "segments = 10**400: the stress failure, a message of 460 characters",
        ("objects", 0, "segments"),
        "replace",
        10**400,
        "objects[0].segments = an integer of about 401 digits is out of range; allowed [3, 4096]",
    ),
    ("rings = -10**400", ("objects", 1, "rings"), "replace", -(10**400), "objects[1].rings = -an integer of about 401"),
    (
        "an integer past repr's 4300 digits: ValueError",
        ("camera", "fov_x"),
        "replace",
        10**5000,
        "camera.fov_x = an integer of about 5001 digits is out of range",
    ),
    ("the same inside a vector", ("lights", 0, "color"), "replace", [1, 10**5000, 1], "lights[0].color[1] = an int"),
    ("the same inside a list", ("ambient",), "replace", [[10**5000]], "ambient: expected 3 numbers, got [[an integer"),
    (
        "a subnormal checker square: the reference divided by it to inf, then NaN",
        ("materials", "left", "checker"),
        "replace",
        5e-324,
        "materials['left'].checker = 4.94066e-324: 0 (no checker) or a square's side in [0.0001, 1000]",
    ),
    (
        "a zero camera axis: rendered black",
        ("camera", "matrix_world", 0, 0),
        "replace",
        0,
        "camera.matrix_world: column 0 (the camera's x axis) has length 0",
    ),
    ("a subnormal camera axis", ("camera", "matrix_world", 0, 0), "replace", 1e-300, "has length 1e-300; at least"),
    ("a sheared camera", ("camera", "matrix_world"), "replace", SHEARED, "x and y axes (columns 0, 1) are not perpen"),
    (
        "a singular camera",
        ("camera", "matrix_world"),
        "replace",
        SINGULAR,
        "y and z axes (columns 1, 2) are not perpen",
    ),
    (
        "a projective last row",
        ("camera", "matrix_world", 3),
        "replace",
        [0, 0, 0, 0],
        "camera.matrix_world[3] = [0.0, 0.0, 0.0, 0.0]: the last row of a placement is [0, 0, 0, 1]",
    ),
    ("an empty object name", ("objects", 0, "name"), "replace", "", "objects[0].name: expected a printable name"),
    ("a NUL in a light name", ("lights", 0, "name"), "replace", "L\x00", "lights[0].name: expected a printable name"),
    ("a lone surrogate", ("objects", 2, "name"), "replace", "\ud800", "objects[2].name: expected a printable name"),
    ("80 bytes: Blender 4.2 cuts to 63", ("objects", 0, "name"), "replace", "\u00e9" * 40, "(at most 63 bytes)"),
    ("a light named as an object", ("lights", 0, "name"), "replace", "Left", "lights[0].name = 'Left' is taken by obj"),
    ("a light repeated", ("lights", 0), "add", BASES["shadows"]["lights"][0], "lights[1].name = 'Light' is taken by"),
    ("an empty material name", ("materials",), "replace", {"": {}}, "materials: key '': expected a printable name"),
    ("a material key not text", ("materials",), "replace", {1: {}}, "materials: key 1: expected a printable name"),
    (
        "60 unknown keys of 200 characters",
        ("options",),
        "replace",
        {f"{k:03d}" * 67: 0 for k in range(60)},
        "options: unknown key(s) ['000000",
    ),
]


@pytest.mark.parametrize(
    ("path", "how", "value", "message"), [f[1:] for f in FALSIFIERS], ids=[f[0] for f in FALSIFIERS]
)
def test_each_falsified_gate_now_answers_one_line(path, how, value, message):
    with pytest.raises(SceneError) as err:
        Scene.from_dict(mutate(BASES["shadows"], path, how, value))
    assert message in one_line_error(err.value)


def test_drop_and_add_change_lists_too():
    """The hypothesis mutations reach inside vectors, matrix rows and the lists of objects and lights."""
    base = BASES["shadows"]
    assert mutate(base, ("objects", 1), "drop")["objects"] == [base["objects"][i] for i in (0, 2, 3)]
    assert mutate(base, ("camera", "matrix_world", 3, 0), "add", 7)["camera"]["matrix_world"][3] == [0, 0, 0, 1, 7]
    assert len(mutate(base, ("lights", 0), "add", {})["lights"]) == 2
    assert ("camera", "matrix_world", 2, 3) in set(json_paths(base))
    with pytest.raises(SceneError, match=r"camera.matrix_world\[1\]: expected 4 numbers"):
        Scene.from_dict(mutate(base, ("camera", "matrix_world", 1, 0), "drop"))


# -- scene files through samples/render.py ---------------------------------------------------------------

RENDER = Path(__file__).resolve().parents[1] / "samples" / "render.py"
HUGE = "__an integer of 5000 digits__"  # json.dumps cannot write one (Python's 4300-digit limit): put in after
FILE_VALUES = [
    None, True, False, 0, -1, 3, 8192, 8193, 2**64, 10**400, HUGE, 0.0, -0.0, 5e-324, 1e-300, 0.5, 1.5, 1e6 + 1,
    1e308, math.inf, -math.inf, math.nan, "", "x", "\x00", "\ud800", "\u00e9" * 40, "phong", "mesh", "plane",
    "ORTHO", "Left", [], {}, [0, 0, 0], [0, 0, 0, 0], [1, 1, 1, 1, 1], [[0] * 4] * 4, {"a": 1}, [[[[]]]],
]  # fmt: skip


def fuzzed_file(rng: random.Random) -> bytes:
    """A render's JSON record with one to three changes: a number scaled by 0.5 to 1 (mostly accepted: those
    render), a value of any JSON type put anywhere, a key or element dropped or added;
    one in five is then damaged as text (cut short, a byte changed or dropped)."""
    d = BASES[rng.choice(list(BASES))]
    d = {**d, "renderer": "reference", "image": "x.exr"}  # as render.py writes it
    for _ in range(rng.randint(1, 3)):
        path = rng.choice(list(json_paths(d)))
        old = value_at(d, path)
        if isinstance(old, int | float) and not isinstance(old, bool) and rng.random() < 0.7:
            d = mutate(d, path, "replace", type(old)(old * rng.uniform(0.5, 1.0) if old else rng.uniform(-1, 1)))
        else:
            d = mutate(d, path, rng.choice(["replace", "replace", "drop", "add"]), rng.choice(FILE_VALUES))
    text = json.dumps(d, indent=1).replace(json.dumps(HUGE), "9" * 5000).encode()
    damage, i = rng.random(), rng.randrange(len(text))
    if damage < 0.1:
        text = text[:i]
    elif damage < 0.15:
        text = text[:i] + bytes([rng.randrange(256)]) + text[i + 1 :]
    elif damage < 0.2:
        text = text[:i] + text[i + 1 :]
    return text


def expected_scene(content: bytes) -> Scene | None:
    """What the file holds, read independently of render.py: a scene, or None for anything the gate refuses."""
    try:
        return Scene.from_dict(json.loads(content.decode("utf-8")))
    except (ValueError, RecursionError):  # not UTF-8, not JSON (or past 4300 digits), or the gate's SceneError
        return None


def fuzz_one(folder: Path, content: bytes) -> str | None:
    """Render one fuzzed file through the CLI; None when it behaved, else what went wrong."""
    folder.mkdir()
    scene = folder / "fuzzed.json"
    scene.write_bytes(content)
    out = folder / "x.exr"
    run = subprocess.run(
        [sys.executable, str(RENDER), "--scene", str(scene), "--renderer", "reference", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    names = sorted(p.name for p in folder.iterdir())
    desc = expected_scene(content)
    if run.returncode == 2:
        lines = run.stderr.strip().splitlines()
        if len(lines) != 1 or str(scene) not in lines[0] or names != ["fuzzed.json"] or desc is not None:
            return f"exit 2: {run.stderr[-300:]!r}, files {names}, the gate accepts it: {desc is not None}"
        return None
    if run.returncode != 0 or names != ["fuzzed.json", "x.exr", "x.json"] or desc is None:
        return f"exit {run.returncode}: {run.stderr[-300:]!r}, files {names}"
    image = exr.read(out)
    if not np.isfinite(image).all() or not np.array_equal(image, reference.render(desc)):
        return "the image is not the scene's reference render"
    return None


def test_fuzzed_scene_files_through_the_cli_render_or_exit_2_with_one_line(tmp_path):
    """Hundreds of fuzzed files under `make stress` (a few dozen a run), two render.py processes at a time:
    each exits 0 with its EXR and JSON, the image the file's reference render, or exits 2 with one line
    naming the file and writes nothing, and which of the two agrees with reading the file in-process."""
    rng = random.Random(12)
    files = [fuzzed_file(rng) for _ in range(500 if STRESS else 40)]
    with ThreadPoolExecutor(2) as pool:
        outcomes = list(pool.map(fuzz_one, [tmp_path / f"f{k:03d}" for k in range(len(files))], files))
    failures = {f"f{k:03d}": why for k, why in enumerate(outcomes) if why}
    assert not failures, failures
    rendered = sum(expected_scene(f) is not None for f in files)
    assert 0.2 * len(files) < rendered < 0.8 * len(files)  # both outcomes are exercised


@pytest.mark.parametrize(
    "content",
    [
        b"",
        b'{"camera": {"matrix_world": [[1, 0',  # truncated
        b'{"camera": 5}',  # wrong type
        b'{"objects": [], "camera": {"matrix_world": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}, "shine": 1}',
        b'{"camera": {"matrix_world": [[1e999,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}}',  # huge number
        b'{"camera": {"fov_x": ' + b"9" * 5000 + b"}}",  # an integer past Python's 4300 digits
        "\u00e9t\u00e9".encode("latin-1"),  # not UTF-8
        b"[" * 100000,  # nested past the parser's recursion limit
    ],
    ids=["empty", "truncated", "wrong type", "extra key", "huge number", "5000 digits", "not utf-8", "deep nesting"],
)
def test_render_refuses_bad_scene_files_with_one_line_and_writes_nothing(tmp_path, content):
    bad = tmp_path / "bad.json"
    bad.write_bytes(content)
    out = subprocess.run(
        [sys.executable, str(RENDER), "--scene", str(bad), "--renderer", "reference", "--out", str(tmp_path / "x.exr")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode == 2, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "bad.json" in out.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.json"]


# -- interrupted writes, killed inside the write ------------------------------------------------------------

BLOCKING = Path(__file__).resolve().parent / "scripts" / "blocking_write.py"


def render_shot(out: Path, size: tuple[int, int]) -> None:
    args = ["--preset", "shadows", "--renderer", "reference", "--size", *map(str, size), "--out", str(out)]
    done = subprocess.run([sys.executable, str(RENDER), *args], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr


def sigint_default() -> None:
    """In a child, before it runs: SIGINT at its default, whatever the launch (a background job of a
    non-interactive shell starts with SIGINT ignored, and a child inherits that)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def stopped_in_write(out: Path, step: str, marker: Path) -> subprocess.Popen:
    """A render.py child of the shot at 32 x 16, stopped at `step` of its commit (tests/scripts/blocking_write.py)."""
    args = ["--preset", "shadows", "--renderer", "reference", "--size", "32", "16", "--out", str(out)]
    child = subprocess.Popen(
        [sys.executable, str(BLOCKING), str(marker), step, str(RENDER), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        preexec_fn=sigint_default,
    )
    deadline = time.monotonic() + 60
    while not marker.exists():
        assert child.poll() is None, child.communicate()
        assert time.monotonic() < deadline, "the child never reached the write"
        time.sleep(0.02)
    return child


def kill(child: subprocess.Popen, sig: int) -> None:
    child.send_signal(sig)
    child.communicate(timeout=30)
    assert child.returncode != 0


KILLS = [signal.SIGTERM, signal.SIGINT, signal.SIGKILL]


@pytest.mark.parametrize("sig", KILLS, ids=[s.name for s in KILLS])
def test_a_render_killed_inside_its_write_leaves_the_previous_output_intact(tmp_path, sig):
    """Killed once the new EXR's temporary exists: the EXR and JSON already there stay byte for byte.
    SIGTERM and Ctrl-C remove the temporary on the way out; SIGKILL cannot, so the next write into the
    folder removes it (its process is gone), and that run writes a consistent pair."""
    folder = tmp_path / "out"
    folder.mkdir()
    out = folder / "shot.exr"
    render_shot(out, (64, 32))
    before = (out.read_bytes(), out.with_suffix(".json").read_bytes())
    child = stopped_in_write(out, "exr-written", tmp_path / "marker")
    assert f".shot.partial-{child.pid}.exr" in {p.name for p in folder.iterdir()}  # inside the write
    kill(child, sig)
    assert (out.read_bytes(), out.with_suffix(".json").read_bytes()) == before
    stale = [f".shot.partial-{child.pid}.exr"] if sig == signal.SIGKILL else []
    assert sorted(p.name for p in folder.iterdir()) == [*stale, "shot.exr", "shot.json"]
    render_shot(out, (32, 16))
    assert sorted(p.name for p in folder.iterdir()) == ["shot.exr", "shot.json"]
    assert exr.read(out).shape == (16, 32, 4)
    assert json.loads(out.with_suffix(".json").read_text())["camera"]["resolution"] == [32, 16]


@pytest.mark.parametrize("sig", KILLS, ids=[s.name for s in KILLS])
def test_a_render_killed_between_its_renames_never_pairs_a_new_exr_with_the_old_json(tmp_path, sig):
    """Killed once the new EXR is in place and before its JSON: the old JSON went first, so the new EXR
    stands alone, which every reader takes for an unfinished write (absent); the next run completes it."""
    folder = tmp_path / "out"
    folder.mkdir()
    out = folder / "shot.exr"
    render_shot(out, (64, 32))
    child = stopped_in_write(out, "exr-renamed", tmp_path / "marker")
    kill(child, sig)
    assert not out.with_suffix(".json").exists() and exr.read(out).shape == (16, 32, 4)
    stale = [f".shot.partial-{child.pid}.json"] if sig == signal.SIGKILL else []
    assert sorted(p.name for p in folder.iterdir()) == [*stale, "shot.exr"]
    render_shot(out, (48, 24))
    assert sorted(p.name for p in folder.iterdir()) == ["shot.exr", "shot.json"]
    assert exr.read(out).shape == (24, 48, 4)
    assert json.loads(out.with_suffix(".json").read_text())["camera"]["resolution"] == [48, 24]


def test_only_the_temporaries_of_processes_gone_are_removed(tmp_path):
    """A live process's temporary (another render writing into the folder now) is left alone."""
    alive = os.getppid()
    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    gone = int(gone.stdout)
    for name in (f".a.partial-{alive}.exr", f".b.partial-{gone}.json", ".c.partial-x.exr", "d.partial-1.exr"):
        (tmp_path / name).write_text("")
    exr.write(tmp_path / "e.exr", np.zeros((2, 2, 4), np.float32))
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        f".a.partial-{alive}.exr",
        ".c.partial-x.exr",
        "d.partial-1.exr",
        "e.exr",
    ]


def test_an_exr_write_that_fails_half_way_leaves_no_file(tmp_path, monkeypatch):
    """The final name only ever holds a complete file: a write killed mid-way removes its temporary."""
    import OpenImageIO as oiio

    target = tmp_path / "image.exr"
    exr.write(target, np.ones((4, 4, 4), np.float32))
    original = target.read_bytes()

    def interrupted(self, *args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(oiio.ImageOutput, "write_image", interrupted)
    with pytest.raises(KeyboardInterrupt):
        exr.write(target, np.zeros((4, 4, 4), np.float32))
    assert target.read_bytes() == original
    assert [p.name for p in tmp_path.iterdir()] == ["image.exr"]
