"""Light cases: one light group (Lambert and a specular model) fed constant inputs on a plane, its
rendered value against core.illumination on the same inputs. That reaches corners no scene geometry can
(n at 0 and huge, R.V rounded above 1, N.L <= 0, d = 0, c = 0, a zero normal, a spot's edge); the
Phong family's cases are here for the reflection models' tests."""

import math

import numpy as np

from illumination_lab.core import bounds, illumination
from illumination_lab.core.scene import Light, Material, Options
from illumination_lab.nodes import light_groups
from illumination_lab.nodes.drivers import SCALE
from illumination_lab.nodes.graph import Graph
from illumination_lab.renderers.passes import configure_emission_path, render_passes
from support.directions import ORIGIN, UP, in_plane


def light_case(
    bpy, kind: str, P, N, V, Kd, Ks, n, light: Light, terms=("diffuse", "specular", "attenuation"), specular="phong"
):
    """Render one light group (Lambert and `specular`) with constant inputs on a plane filling a 4 x 4
    image; return its value."""
    from mathutils import Vector

    scene = bpy.data.scenes.get("IL Light Case") or bpy.data.scenes.new("IL Light Case")
    for obj in list(scene.objects):
        bpy.data.objects.remove(obj)
    mat = bpy.data.materials.new("light case")
    if mat.node_tree is None:
        mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    g = Graph(tree)
    node = g.group(light_groups.light_group(kind, ("lambert", specular)), "light")
    euler = Vector(light.direction).to_track_quat("-Z", "Y").to_euler("XYZ")
    sources = {label for label, *_ in light_groups.SOURCE.values()}  # what drivers feed, scaled (nodes/drivers.py)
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
    plane = bpy.data.meshes.new("light case")
    plane.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2, 3)])
    plane.materials.append(mat)
    obj = bpy.data.objects.new("light case", plane)
    scene.collection.objects.link(obj)
    cam = bpy.data.objects.new("light case camera", bpy.data.cameras.new("light case camera"))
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


S = math.sqrt(0.5)
DIAGONAL = tuple(np.ones(3) / math.sqrt(3.0))
# (name, N, V, light position, n): docs/conventions.md's rows for the Phong family, N.L > 0 in each
EDGES = [
    ("N.H = 1 at the pole, n = 1e6", UP, UP, (0.0, 0.0, 2.0), 1.0e6),  # L = V = N: H = N exactly
    # L = V = N off the axes, where float32 may round N.H either side of 1 (the clamp's exact check, on 4096
    # normals, is tests/test_light_group_edges.py::test_r_dot_v_rounded_above_1_is_clamped_to_1_exactly[blinn-phong])
    ("L = V = N off the axes, n = 1e6", DIAGONAL, DIAGONAL, (2.0, 2.0, 2.0), 1.0e6),
    ("n = 0", UP, in_plane(-40.0), (1.0, 0.0, 1.0), 0.0),
    ("L = -V: H is zero, n = 5", UP, (-S, 0.0, -S), (1.0, 0.0, 1.0), 5.0),
    ("L = -V: H is zero, n = 0", UP, (-S, 0.0, -S), (1.0, 0.0, 1.0), 0.0),
    ("N.V < 0, lit", UP, tuple(np.array([-0.9, 0.0, -0.1]) / math.hypot(0.9, 0.1)), (1.0, 0.0, 1.0), 5.0),
    ("grazing light, N.L = 5e-4", UP, in_plane(-60.0), (2.0, 0.0, 1.0e-3), 5.0),
]
KS = (0.7, 0.8, 0.9)


def light_case_against_numpy(bpy, specular: str, N, V, position, n: float) -> tuple[np.ndarray, np.ndarray]:
    """The specular term of one point light's group (Lambert + `specular`) rendered on constant inputs
    against the model's numpy on the same inputs; asserts the render finite and inside the derived bound
    (core/bounds.py light_bound), returns both (rendered, numpy)."""
    light, terms, Kd = Light(name="L", location=position), ("specular",), (0.0, 0.0, 0.0)
    got = light_case(bpy, "point", ORIGIN, N, V, Kd, KS, n, light, terms=terms, specular=specular)
    want = numpy_value(ORIGIN, N, V, Kd, KS, n, light, terms=terms, specular=specular)
    m, options = Material(n=n, specular=specular), Options(diffuse=False, specular=True, attenuation=False)
    bound = bounds.light_bound(light, ORIGIN, N, V, {"diffuse": Kd, "specular": KS}, m, options)
    assert np.isfinite(got).all() and np.isfinite(want).all()
    assert ((got >= bound.lo) & (got <= bound.hi)).all(), (got[0, 0], want, bound)
    return got, want
