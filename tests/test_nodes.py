"""The node groups rendered by Cycles against the numpy reference, and against values worked out by hand."""

import copy
import math

import numpy as np
import pytest

from illumination_lab.addon import build, describe
from illumination_lab.core import bounds, presets, reference
from illumination_lab.core.metrics import away_from_edges
from illumination_lab.core.scene import Camera, Fog, Light, Material, Object, Options, Scene
from illumination_lab.nodes import light_groups, trees
from illumination_lab.nodes.drivers import SCALE
from illumination_lab.nodes.material import ILLUMINATION_NODE, illumination_node
from illumination_lab.nodes.shading_groups import SHADING_GROUPS
from illumination_lab.renderers import passes as passes_module
from support.render import (
    NODE_PATHS,
    assert_within_bound,
    in_order_of,
    light_of,
    max_error,
    node_and_references,
    render_live,
    render_nodes_in_place,
)

TESSELLATION_BOUND = 1.5e-3  # 256 x 128 segment spheres vs exact spheres, one pixel in from every edge


@pytest.mark.parametrize("path", list(NODE_PATHS))
@pytest.mark.parametrize("name", list(presets.PRESETS))
def test_nodes_match_reference_on_blender_passes(bpy, name, path):
    """Both node paths, the live groups and the constant graphs the `nodes` renderer ships, against the
    numpy model of the input description on the points Blender shaded."""
    desc = presets.get(name).scene((256, 256))
    result, on_passes, _, covered = node_and_references(desc, path)
    assert covered.sum() > 3000
    assert np.isfinite(result.rgba).all() and np.isfinite(on_passes).all()
    assert_within_bound(result, desc)


def squares(desc: Scene) -> np.ndarray:
    """Per pixel, the object the analytic reference sees and, on a checkered material, which of its
    squares: a labelling whose edges are the checker's edges too."""
    g = reference.geometry(desc)
    label = 2 * g["index"]
    for k, ob in enumerate(desc.objects):
        c = desc.materials[ob.material].checker
        if c > 0:
            on = g["index"] == k
            label[on] += (np.floor(g["P"][on][:, 0] / c) + np.floor(g["P"][on][:, 1] / c)).astype(int) % 2
    return np.where(g["index"] >= 0, label, -1)


@pytest.mark.parametrize("path", list(NODE_PATHS))
@pytest.mark.parametrize("name", list(presets.PRESETS))
def test_nodes_match_the_analytic_reference_away_from_edges(bpy, name, path):
    """Both node paths against the exact spheres, planes and polygons of the input description, one pixel
    in from every silhouette and checker edge (where a pixel centre may fall either side)."""
    desc = presets.get(name).scene((256, 256))
    result, _, analytic, covered = node_and_references(desc, path)
    inside = away_from_edges(in_order_of(result, desc), reference.geometry(desc)["index"])
    inside &= away_from_edges(squares(desc))
    assert inside.sum() > 0.7 * covered.sum()  # only the bands along edges are left out (a quarter at most)
    assert max_error(result.rgba, analytic, inside) <= TESSELLATION_BOUND


def test_t1_reads_ia_ka_on_every_covered_pixel(bpy):
    result = render_live(presets.get("ambient").scene((256, 256)))
    index = result.passes["index"]
    for k, ob in enumerate(result.scene.objects):
        ka = {"Left": 0.4, "Centre": 0.8, "Right": 0.6}[ob.name]  # T1 with I_a = 1
        values = result.rgba[index == k, :3]
        assert values.size > 3000
        np.testing.assert_allclose(values, ka, atol=1e-6, rtol=0)


# One unit sphere on the view axis, 10 away, odd resolution: the centre pixel's ray is the axis and hits
# the vertex (0, -1, 0) where N = V = (0, -1, 0) and Z = 9. With the light at (2, -2, 2):
# L = (2, -1, 2)/3, N.L = 1/3, R = (-2, -1, -2)/3, R.V = 1/3, d = 3 (docs/lecture.md S4-S7 by hand).
# Cycles' one sample sits 0.0005 px off the pixel centre (measured); a narrow field of view makes that
# 3e-6 scene units, so the centre pixel reads the hand value to float precision.
CENTRE = (32, 32)
NARROW_FOV = 2.0 * np.arctan(0.02)


def hand_value_scene(terms: set[str], light: Light, material: Material, fog=None) -> Scene:
    desc = Scene(
        camera=Camera(matrix_world=presets.front_camera((65, 65)).matrix_world, fov_x=NARROW_FOV, resolution=(65, 65)),
        objects=[Object(name="S", material="m")],
        materials={"m": material},
        lights=[light],
        ambient=(0.5, 0.5, 0.5),
        options=Options(
            **{t: t in terms for t in ("intrinsic", "ambient", "diffuse", "specular", "attenuation")}, saturation="none"
        ),
    )
    if fog is not None:
        desc.fog = fog
    return desc


SLIDE_LIGHT = Light(name="L", location=(2.0, -2.0, 2.0), color=(0.9, 0.9, 0.9))
MATERIAL = Material(ka=0.8, kd=0.6, ks=0.9, n=2.0, Od=(1.0, 0.5, 0.25), Os=(0.5, 1.0, 1.0), ki=0.3)
HAND = {
    "intrinsic": [0.3, 0.3, 0.3],  # S2: k_i
    "ambient": [0.5 * 0.8 * c for c in (1.0, 0.5, 0.25)],  # S3: I_a k_a O_d
    "diffuse": [0.9 * 0.6 * c / 3 for c in (1.0, 0.5, 0.25)],  # S4: I_L k_d O_d (N.L), N.L = 1/3
    "specular": [0.9 * 0.9 * c / 9 for c in (0.5, 1.0, 1.0)],  # S5: I_L k_s O_s (R.V)^2, R.V = 1/3
}


@pytest.mark.parametrize("term", list(HAND))
def test_each_term_alone_matches_the_hand_value(bpy, term):
    result = render_live(hand_value_scene({term}, SLIDE_LIGHT, MATERIAL))
    np.testing.assert_allclose(result.rgba[CENTRE][:3], HAND[term], atol=1e-5, rtol=0)


@pytest.mark.parametrize(("c", "f_at"), [((0.5, 0.25, 0.125), 1 / 2.375), ((0.1, 0.1, 0.0), 1.0)])
def test_attenuation_alone_matches_the_hand_value(bpy, c, f_at):
    """S7 at d = 3: f_at = min(1/(c1 + 3 c2 + 9 c3), 1), scaling the diffuse term."""
    light = Light(name="L", location=(2.0, -2.0, 2.0), color=(0.9, 0.9, 0.9), c1=c[0], c2=c[1], c3=c[2])
    result = render_live(hand_value_scene({"diffuse", "attenuation"}, light, MATERIAL))
    np.testing.assert_allclose(result.rgba[CENTRE][:3], np.array(HAND["diffuse"]) * f_at, atol=1e-5, rtol=0)


def test_point_facing_the_light_gets_full_diffuse_and_highlight(bpy):
    """A light on the view axis at (0, -3, 0): N.L = R.V = 1 at the centre pixel, d = 2."""
    light = Light(name="L", location=(0.0, -3.0, 0.0), color=(0.9, 0.9, 0.9))
    result = render_live(hand_value_scene({"diffuse", "specular"}, light, MATERIAL))
    expected = 0.9 * (0.6 * np.array([1.0, 0.5, 0.25]) + 0.9 * np.array([0.5, 1.0, 1.0]))
    np.testing.assert_allclose(result.rgba[CENTRE][:3], expected, atol=1e-5, rtol=0)


def test_fog_alone_matches_the_hand_value(bpy):
    """S8 at Z = 9 with Z_A = 5, Z_B = 13, S_A = 0.2, S_B = 0.6: S = 0.4, I' = 0.6 I + 0.4 I_B."""
    fog = Fog(enabled=True, z_a=5.0, z_b=13.0, s_a=0.2, s_b=0.6, color=(0.1, 0.2, 0.3))
    result = render_live(hand_value_scene({"ambient"}, SLIDE_LIGHT, MATERIAL, fog))
    expected = 0.6 * np.array(HAND["ambient"]) + 0.4 * np.array([0.1, 0.2, 0.3])
    np.testing.assert_allclose(result.rgba[CENTRE][:3], expected, atol=1e-5, rtol=0)


# A plane at z = 0 seen straight down by an orthographic camera 1e-3 wide: the centre pixel shades
# P = (0, 0, 0) (Cycles' 0.0005 px sample offset is 8e-9 scene units here) with N = V = (0, 0, 1).
# Each case sets one driven value in (0, 1e-4], which a driver writes as 0 unless scaled (nodes/drivers.py).
DOWN = ((1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 10.0), (0.0, 0.0, 0.0, 1.0))  # at z = 10, along -Z
ROOT2 = math.sqrt(2.0)
SMALL = {  # light location, I_L, (c1, c2, c3); the hand value of I = f_at I_L k_d (N.L) with k_d = O_d = 1
    # a colour channel of 3e-5 (I_L = power x colour, power 0.5): N.L = 2 / (2 sqrt 2), f_at = 1
    "colour 3e-5": ((2.0, 0.0, 2.0), (0.5, 1.5e-5, 0.25), (1.0, 0.0, 0.0), np.array([0.5, 1.5e-5, 0.25]) / ROOT2),
    # a power of 3e-5
    "power 3e-5": ((2.0, 0.0, 2.0), (3e-5, 3e-5, 3e-5), (1.0, 0.0, 0.0), np.full(3, 3e-5 / ROOT2)),
    # c3 = 5e-5 at d^2 = 8: f_at = 1 / (1 + 8 c3) (S7)
    "c3 5e-5": ((2.0, 0.0, 2.0), (1.0, 1.0, 1.0), (1.0, 0.0, 5e-5), np.full(3, 1.0 / ROOT2 / (1.0 + 8 * 5e-5))),
    # a light 7e-5 above the plane, 2 away: N.L = 7e-5 / sqrt(4 + 7e-5^2) (S4)
    "coordinate 7e-5": ((2.0, 0.0, 7e-5), (1.0, 1.0, 1.0), (1.0, 0.0, 0.0), np.full(3, 7e-5 / math.hypot(2.0, 7e-5))),
}


@pytest.mark.parametrize("case", list(SMALL))
def test_a_driven_value_under_1e_4_reaches_the_render_exactly(bpy, case):
    """Through the live groups' drivers, to float32 precision (4 ulps; measured within 1)."""
    location, color, (c1, c2, c3), hand = SMALL[case]
    desc = Scene(
        camera=Camera(matrix_world=DOWN, type="ORTHO", ortho_scale=1e-3, resolution=(65, 65)),
        objects=[Object(name="Plane", material="m", shape="plane", size=2.0)],
        materials={"m": Material(ka=0.0, kd=1.0, ks=0.0)},
        lights=[Light(name="L", location=location, color=color, c1=c1, c2=c2, c3=c3)],
        options=Options(ambient=False, specular=False, attenuation=True, saturation="none"),
    )
    result = render_live(desc)
    np.testing.assert_allclose(result.rgba[CENTRE][:3], hand, rtol=4 * 2.0**-23, atol=0)


def test_moving_the_light_object_relights_the_spheres(bpy):
    desc = presets.get("diffuse-kd").scene((128, 64))
    before = render_live(desc)
    light = bpy.data.objects["Light"]
    light.location = (-2.0, -2.0, 2.0)  # mirrored: from the upper right to the upper left
    after = render_nodes_in_place(bpy)
    covered = before.rgba[..., 3] > 0
    assert after.scene.lights[0].location == pytest.approx((-2.0, -2.0, 2.0))
    # The image follows the light: it matches the reference for the new position, not the old one.
    assert_within_bound(after)
    assert max_error(after.rgba, before.rgba, covered) > 0.1
    # The centre sphere is now lit from the left: its brightest pixel lies left of its middle, not right.
    k = [o.name for o in after.scene.objects].index("Centre")
    for result, side in ((before, 1), (after, -1)):
        index = result.passes["index"]
        cols = np.nonzero(index == k)[1]
        brightest = np.unravel_index(np.where(index == k, result.rgba[..., 0], -1).argmax(), index.shape)[1]
        assert side * (brightest - cols.mean()) > 3


def test_point_spot_and_directional_lights_sum_like_the_reference(bpy):
    desc = presets.get("rgb").scene((160, 80))
    desc.lights += [
        Light(
            name="Spot",
            type="spot",
            location=(-2.0, -3.0, 1.0),
            direction=(0.3, 1.0, -0.4),
            color=(0.2, 0.5, 0.9),
            spot_angle=0.6,
            spot_exponent=6.0,
            c1=0.2,
            c2=0.1,
            c3=0.05,
        ),
        Light(name="Sun", type="directional", direction=(-0.5, 0.6, -0.7), color=(0.3, 0.25, 0.2)),
    ]
    desc.options.attenuation = True
    result, _, _, covered = node_and_references(desc)
    assert [li.type for li in result.scene.lights] == ["point", "spot", "directional"]
    assert_within_bound(result, desc)
    # Every light shows: without each one the reference differs somewhere by more than 0.01.
    p = result.passes
    for k in range(3):
        fewer = Scene(**{**result.scene.__dict__, "lights": [li for i, li in enumerate(result.scene.lights) if i != k]})
        without = reference.shade_passes(fewer, p["Position"].astype(float), p["Normal"].astype(float), p["index"])
        assert max_error(result.rgba, without, covered) > 0.01


def test_a_light_added_in_the_scene_joins_the_sum(bpy):
    render_live(presets.get("diffuse-kd").scene((96, 48)))
    scene = build.lab_scene()
    data = bpy.data.lights.new("Fill", "POINT")
    data.energy, data.color = 0.5, (1.0, 0.2, 0.2)
    fill = bpy.data.objects.new("Fill", data)
    fill.location = (-3.0, -4.0, 0.0)
    scene.collection.objects.link(fill)
    scene.view_layers[0].update()  # the depsgraph handler rebuilds the light rig
    assert "Fill" in bpy.data.node_groups["IL Lights"].nodes
    after = render_nodes_in_place(bpy)
    assert sorted(li.name for li in after.scene.lights) == ["Fill", "Light"]
    assert_within_bound(after)
    bpy.data.objects.remove(fill)
    scene.view_layers[0].update()
    assert "Fill" not in bpy.data.node_groups["IL Lights"].nodes


@pytest.mark.parametrize("spheres", list(build.Spheres))
def test_group_sockets_are_described_with_ranges_and_subtypes(bpy, spheres):
    from illumination_lab.core import parameters
    from illumination_lab.core.reflection import phong

    build.build_scene(presets.get("rgb").scene((32, 16)), build.lab_scene(), build.BuildSpec(spheres=spheres))
    shading_name = SHADING_GROUPS["per-pixel-sphere" if spheres == build.Spheres.ANALYTIC else "per-pixel"]
    for name in (shading_name, "IL Lights", "IL Point Light"):
        items = [i for i in bpy.data.node_groups[name].interface.items_tree if i.item_type == "SOCKET"]
        assert items and all(i.description for i in items), name
    shading = bpy.data.node_groups[shading_name].interface.items_tree
    model = {i.name: i for i in shading if i.in_out == "INPUT"}
    for p in (*parameters.MATERIAL.values(), *phong.MODEL.params):
        sock = model[p.label]
        if p.size == 1:
            assert (sock.min_value, sock.max_value) == pytest.approx((p.min, p.max))
            assert sock.subtype == ("NONE" if p.subtype == "NONE" else p.subtype)
        else:
            assert sock.socket_type == "NodeSocketColor"


def test_spot_and_sun_parameters_follow_the_light_objects(bpy):
    """Blender's spot size is the cone (gamma = size / 2); rotation, power, colour and the add-on's
    exponent reach the shader live: edit them, re-render, and the reference of the new scene agrees."""
    desc = presets.get("multi-light").scene((160, 80))
    desc.lights.append(Light(name="Sun", type="directional", direction=(0.0, 1.0, 0.0), color=(0.2, 0.2, 0.2)))
    before = render_live(desc)
    spot, sun = bpy.data.objects["Spot"], bpy.data.objects["Sun"]
    spot.data.spot_size = 1.0
    spot.data.illumination_lab.spot_exponent = 1.5
    spot.rotation_euler.z += 0.2
    spot.data.energy, spot.data.color = 1.4, (0.3, 0.6, 1.0)
    sun.rotation_euler.x += 0.5
    after = render_nodes_in_place(bpy)
    lights = {li.name: li for li in after.scene.lights}
    assert lights["Spot"].spot_angle == pytest.approx(0.5) and lights["Spot"].spot_exponent == 1.5
    assert lights["Spot"].color == pytest.approx((0.42, 0.84, 1.4))
    covered = after.rgba[..., 3] > 0
    assert_within_bound(after)
    assert max_error(after.rgba, before.rgba, covered) > 0.05


def test_editing_a_gouraud_material_re_evaluates_its_vertices(bpy):
    """The mesh-shading modifier reads the material's group node through drivers: one source of truth."""
    render_live(presets.get("shading").scene((96, 48)))
    scene = build.lab_scene()
    obj = scene.objects["Centre"]
    node = obj.active_material.node_tree.nodes["Illumination Model"]
    node.inputs["Ambient k_a"].default_value = 0.9
    node.inputs["Object Colour O_d"].default_value = (1.0, 0.0, 0.0, 1.0)
    after = render_nodes_in_place(bpy)
    assert after.scene.materials[obj.active_material.name].ka == pytest.approx(0.9)
    assert_within_bound(after)
    centre = after.passes["index"] == [o.name for o in after.scene.objects].index("Centre")
    assert after.rgba[..., 1][centre].max() < 0.75  # green came only from O_d's green channel and the highlight


# -- every edit reaches the render: the driven values in the evaluated depsgraph ---------------------


@pytest.fixture
def untagged(bpy, monkeypatch):
    """Renders without renderers/passes.py render_passes' own tag wherever the properties can have their update
    callbacks (Blender 5.0 and later, or inside Blender: addon/properties.py UPDATE), so an edit must reach
    the drivers by itself: 4 of these tests fail with the callbacks removed. The bpy 4.2 module has none:
    there that render-time tag is the mechanism, so it stays, and the tests check it instead (the same 4
    fail without it)."""
    if bpy.app.binary_path or bpy.app.version >= (5, 0):
        monkeypatch.setattr(passes_module, "tag_model", lambda scene: None)
    return bpy


def evaluated(bpy, scene):
    """The scene's depsgraph, evaluated as before the next redraw."""
    with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
        return bpy.context.evaluated_depsgraph_get()


SOURCE_LABELS = {label for label, *_ in light_groups.SOURCE.values()}


def true_size(value, scale: float = SCALE):
    """A socket's value over `scale` (drivers carry values times drivers.SCALE); colours without alpha."""
    return float(value) / scale if isinstance(value, float) else tuple(x / scale for x in value[:3])


def driven(bpy, scene) -> dict:
    """What the evaluated depsgraph holds, at true size: every light-rig input the drivers feed, keyed
    (light, socket), every scene setting of the model group ("scene", setting), and every coefficient on
    each slide material's group node (material, socket)."""
    dg = evaluated(bpy, scene)
    out = {}
    for node in bpy.data.node_groups[light_groups.LIGHTS].evaluated_get(dg).nodes:
        for socket in node.inputs if node.type == "GROUP" else ():
            if socket.name in SOURCE_LABELS:
                out[(node.name, socket.name)] = true_size(socket.default_value)
    shading = illumination_node(describe.described_objects(scene)[0].active_material).node_tree
    for node in shading.evaluated_get(dg).nodes:
        if node.type == "VALUE":
            out[("scene", node.label)] = true_size(node.outputs[0].default_value)
    for obj in describe.described_objects(scene):
        for socket in obj.active_material.evaluated_get(dg).node_tree.nodes[ILLUMINATION_NODE].inputs:
            out[(obj.active_material.name, socket.name)] = true_size(socket.default_value, 1.0)
    return out


def render_in_place(scene, desc: Scene):
    """Render the lab scene as it is now, without rebuilding it (its objects read back by name, to be
    matched with `desc`'s)."""
    return render_nodes_in_place()


def light_setting(name: str, key: str, value: float):
    def edit(bpy, desc):
        setattr(bpy.data.objects[name].data.illumination_lab, key, value)
        setattr(light_of(desc, name), key, value)

    return edit


def spot_colour(bpy, desc):
    spot = bpy.data.objects["Spot"].data
    spot.color = (0.3, 0.6, 1.0)
    light_of(desc, "Spot").color = tuple(spot.energy * c for c in (0.3, 0.6, 1.0))  # I_L = power x colour


def spot_power(bpy, desc):
    bpy.data.objects["Spot"].data.energy = 1.4
    light_of(desc, "Spot").color = tuple(1.4 * c for c in bpy.data.objects["Spot"].data.color)


def spot_size(bpy, desc):
    bpy.data.objects["Spot"].data.spot_size = 1.0
    light_of(desc, "Spot").spot_angle = 0.5  # gamma is half Blender's spot size


def move_light(bpy, desc):
    bpy.data.objects["Light"].location = (-2.0, -2.0, 2.0)
    light_of(desc, "Light").location = (-2.0, -2.0, 2.0)


SPOT_AIM = build.aim(presets.SPOT.direction)
TURN = 0.2


def turn_spot(bpy, desc):
    """A turn about world Z (the last of the XYZ Euler rotations) turns the spot's axis with it."""
    bpy.data.objects["Spot"].rotation_euler.z += TURN
    c, s = np.cos(TURN), np.sin(TURN)
    light_of(desc, "Spot").direction = tuple(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ presets.SPOT.direction)


def ambient_coefficient(bpy, desc):
    bpy.data.materials["left"].node_tree.nodes[ILLUMINATION_NODE].inputs["Ambient k_a"].default_value = 0.9
    desc.materials["left"].ka = 0.9


def scene_setting(key: str, value, apply):
    def edit(bpy, desc):
        setattr(bpy.data.scenes[build.LAB_SCENE].illumination_lab, key, value)
        apply(desc)

    return edit


EDITS = {  # each: the edit, made in Blender and to the description; what the depsgraph must hold after it
    "c1": (light_setting("Light", "c1", 0.6), {("Light", "Attenuation c1"): 0.6}),
    "c2": (light_setting("Light", "c2", 0.15), {("Light", "Attenuation c2"): 0.15}),
    "c3": (light_setting("Light", "c3", 0.2), {("Light", "Attenuation c3"): 0.2}),
    "spot exponent": (light_setting("Spot", "spot_exponent", 1.5), {("Spot", "Spot Exponent p"): 1.5}),
    "colour": (spot_colour, {("Spot", "Color"): (0.3, 0.6, 1.0)}),
    "power": (spot_power, {("Spot", "Power"): 1.4}),
    "spot size": (spot_size, {("Spot", "Spot Size"): 1.0}),
    "location": (move_light, {("Light", "Position"): (-2.0, -2.0, 2.0)}),
    "rotation": (turn_spot, {("Spot", "Rotation"): (SPOT_AIM[0], SPOT_AIM[1], TURN)}),
    "material k_a": (ambient_coefficient, {("left", "Ambient k_a"): 0.9}),
    "ambient": (
        scene_setting("ambient", (1.5, 0.3, 0.1), lambda d: setattr(d, "ambient", (1.5, 0.3, 0.1))),
        {("scene", f"ambient_light[{i}]"): v for i, v in enumerate((1.5, 0.3, 0.1))},
    ),
    "saturation": (
        scene_setting("saturation", "NONE", lambda d: setattr(d.options, "saturation", "none")),
        {("scene", "clamp"): 0.0},
    ),
    "fog": (scene_setting("use_fog", True, lambda d: setattr(d.fog, "enabled", True)), {("scene", "fog"): 1.0}),
    "fog Z_A": (
        scene_setting("z_a", 12.0, lambda d: setattr(d.fog, "z_a", 12.0)),
        {("scene", "z_a"): 12.0},
    ),
    "terms": (
        scene_setting("use_specular", False, lambda d: setattr(d.options, "specular", False)),
        {("scene", "specular"): 0.0},
    ),
}


def edit_scene() -> Scene:
    """F3's point light and spot, attenuated (c3 > 0, so every constant shows), fog on for its bounds
    to show, and a bright ambient light for the clamp to show."""
    desc = presets.get("multi-light").scene((96, 48))
    desc.options.attenuation = True
    light_of(desc, "Light").c3, light_of(desc, "Spot").c3 = 0.06, 0.03
    desc.fog = Fog(enabled=True, z_a=8.0, z_b=14.0, s_a=0.0, s_b=0.9, color=(0.2, 0.3, 0.5))
    desc.ambient = (2.0, 2.0, 2.0)
    return desc


@pytest.mark.parametrize("what", list(EDITS))
def test_every_light_and_scene_setting_edit_reaches_the_render(untagged, what):
    """An edit from Python reaches the evaluated depsgraph (the drivers' values at true size), and a
    render in place matches the numpy model of the same edit made to the description."""
    bpy = untagged
    desc = edit_scene()
    if what == "fog":
        desc.fog.enabled = False
    render_live(copy.deepcopy(desc))
    scene = build.lab_scene()
    before = render_in_place(scene, desc).rgba
    edit, expected = EDITS[what]
    edit(bpy, desc)
    after = render_in_place(scene, desc)
    covered = after.rgba[..., 3] > 0
    assert max_error(after.rgba, before, covered) > 1e-3  # the edit changed the picture
    assert_within_bound(after, desc)
    held = driven(bpy, scene)
    for key, value in expected.items():
        assert np.allclose(held[key], value, rtol=1e-6, atol=1e-7), (key, held[key], value)


def move_centre(bpy, desc):
    bpy.data.objects["Centre"].location.z += 0.5
    ob = next(o for o in desc.objects if o.name == "Centre")
    ob.center = (ob.center[0], ob.center[1], ob.center[2] + 0.5)


def move_camera(bpy, desc):
    bpy.data.scenes[build.LAB_SCENE].camera.location.x += 0.7
    m = np.array(desc.camera.matrix_world)
    m[0, 3] += 0.7
    desc.camera.matrix_world = tuple(tuple(row) for row in m)


def gouraud_coefficient(bpy, desc):
    bpy.data.materials["centre"].node_tree.nodes[ILLUMINATION_NODE].inputs["Diffuse k_d"].default_value = 0.2
    desc.materials["centre"].kd = 0.2


def light_colour(bpy, desc):
    bpy.data.objects["Light"].data.color = (1.0, 0.5, 0.2)
    light_of(desc, "Light").color = tuple(bpy.data.objects["Light"].data.energy * c for c in (1.0, 0.5, 0.2))


MESH_EDITS = {
    "sphere moved": move_centre,
    "camera moved": move_camera,
    "material k_d": gouraud_coefficient,
    "light colour": light_colour,
}


def mesh_attributes(bpy, scene, name: str) -> dict[str, np.ndarray]:
    """What the depsgraph hands the renderer for a polygon mesh: IL Mesh Shading's model per vertex
    (il_gouraud, S14) and per face (il_flat, S13)."""
    data = bpy.data.objects[name].evaluated_get(evaluated(bpy, scene)).data
    out = {}
    for attr, size in (("il_gouraud", len(data.vertices)), ("il_flat", len(data.polygons))):
        values = np.zeros(4 * size, np.float32)
        data.attributes[attr].data.foreach_get("color", values)
        out[attr] = values.reshape(-1, 4)[:, :3].astype(float)
    return out


@pytest.mark.parametrize("what", list(MESH_EDITS))
def test_moving_a_polygon_sphere_or_the_camera_re_evaluates_its_vertices(untagged, what):
    """F4's meshes hold the model per vertex and face, evaluated by geometry nodes from the object's and
    the camera's transforms, the material's group node and the lights: after each edit the evaluated
    mesh holds the numpy model of the same edit made to the description, and so does a render in place."""
    bpy = untagged
    desc = presets.get("shading").scene((96, 48))  # Left flat, Centre Gouraud, Right Phong (S13-S15)
    render_live(copy.deepcopy(desc))
    scene = build.lab_scene()
    before = render_in_place(scene, desc).rgba
    MESH_EDITS[what](bpy, desc)
    after = render_in_place(scene, desc)
    covered = after.rgba[..., 3] > 0
    assert max_error(after.rgba, before, covered) > 1e-3
    assert_within_bound(after, desc)
    held = mesh_attributes(bpy, scene, "Centre")
    want = bounds.mesh_values(desc, next(o for o in desc.objects if o.name == "Centre"))
    for attr in ("il_gouraud", "il_flat"):
        assert np.all((held[attr] >= want[attr].lo) & (held[attr] <= want[attr].hi)), attr


def test_group_names_past_blender_4_2s_63_bytes_stay_distinct_and_whole(bpy):
    """Blender 4.2 cuts ID names at 63 bytes: "IL Per-Pixel Shading (exact sphere) [oren-nayar-cycles + phong]"
    is exactly 63, so its temporary build name came back as itself and the swap removed the new group.
    Long names get a hash of the whole instead, identical on every Blender version."""
    models = ("oren-nayar-cycles", "phong")
    names = {
        shadowed: trees.named(SHADING_GROUPS["per-pixel-sphere"], trees.SHADER, shadowed, models=models)
        for shadowed in (False, True)
    }
    assert names[False] == "IL Per-Pixel Shading (exact sphere) [oren-nayar-cycles + phong]"
    assert len(names[True].encode()) <= trees.ID_NAME_BYTES and names[True] != names[False]
    for name in names.values():
        tree = trees.build_group(name, lambda tree: None)
        assert tree.name == name and bpy.data.node_groups[name] == tree
    assert trees.build_group(names[True], lambda tree: None).name == names[True]  # a rebuild swaps in place
    assert len([g for g in bpy.data.node_groups if g.name in names.values()]) == 2
