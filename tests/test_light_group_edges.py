"""Light cases at every edge of docs/conventions.md (n at 0 and huge, R.V rounded above 1, N.L <= 0,
d = 0, c = 0, a zero normal, a spot's edge): one light group fed constant inputs on a plane
(support/light_case.py), its rendered value against core.illumination on the same inputs and inside the
derived bound. That reaches corners no scene geometry can."""

import math

import numpy as np
import pytest

from illumination_lab.core import bounds
from illumination_lab.core.scene import Light, Material, Options
from illumination_lab.nodes import light_groups
from illumination_lab.nodes.drivers import SCALE
from illumination_lab.nodes.graph import Graph, new_material
from illumination_lab.renderers.passes import configure_emission_path, render_passes
from support.directions import ORIGIN, UP
from support.light_case import light_case, numpy_value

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
    got = light_case(bpy, kind, P, N, V, Kd, Ks, n, light)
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
    lit = light_case(bpy, "point", ORIGIN, UP, V_NEAR, Kd, Ks, 0.0, TILTED, terms=("specular",))
    np.testing.assert_allclose(lit, 0.5, atol=1e-6)  # k_s (R.V)^0 with I_L = 1
    peak = light_case(bpy, "point", ORIGIN, UP, UP, Kd, Ks, 1e6, ABOVE, terms=("specular",))
    np.testing.assert_allclose(peak, 0.5, atol=1e-6)  # R.V = 1 exactly: 1^n = 1 for any n
    off_peak = light_case(bpy, "point", ORIGIN, UP, V_NEAR, Kd, Ks, 1e6, TILTED, terms=("specular",))
    assert np.abs(off_peak).max() == 0.0  # underflow to exactly 0, never NaN


@pytest.mark.parametrize("specular", ["phong", "blinn-phong"])
def test_r_dot_v_rounded_above_1_is_clamped_to_1_exactly(bpy, specular):
    """An exact check of the clamp (docs/conventions.md): 64 x 64 pixels, each with its own unit N (a
    fan of directions around +Z), V = N and the light at P + 2N, so L = N, R = N and R.V = 1 in exact
    arithmetic; in float32 it rounds a few ulps either side. At n = 1e6, a base 1 ulp above 1 would give
    (1 + 1.2e-7)^1e6 = 1.127: with the clamp no pixel exceeds k_s = 0.5 (0.5 x a power <= 1 is exact),
    and the pixels that reached R.V >= 1 read 0.5 exactly. The same holds for Blinn's N.H, H = N."""
    scene = bpy.data.scenes.get("IL Light Case") or bpy.data.scenes.new("IL Light Case")
    mat = new_material("rv case")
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
    node = g.group(light_groups.light_group("point", ("lambert", specular)), "light")
    inputs = {"P": P, "N": N, "V": N, "Kd": (0.0, 0.0, 0.0), "Ks": (0.5, 0.5, 0.5), "Shininess n": 1.0e6}
    inputs |= {"Position": light, "Color": (SCALE,) * 3, "Power": SCALE, "Attenuation c1": SCALE}
    inputs |= {"Diffuse": 0.0, "Specular": 1.0, "Attenuation": 0.0}
    for name, value in inputs.items():
        g.feed(node.inputs[name], value)
    emission = g.node("ShaderNodeEmission")
    g.feed(emission.inputs["Color"], node.outputs["Color"])
    g.feed(g.node("ShaderNodeOutputMaterial").inputs["Surface"], emission.outputs[0])
    plane = bpy.data.meshes.new("rv case")
    plane.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2, 3)])
    plane.materials.append(mat)
    obj = bpy.data.objects.new("rv case", plane)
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
