"""Random scenes (Hypothesis, derandomised): the node path against the numpy model on Blender's passes,
and Cycles' sphere primitives against the exact spheres. `make stress` draws many more (STRESS=1)."""

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from illumination_lab.core import presets
from illumination_lab.core.scene import Light, Material, Object, Scene
from illumination_lab.renderers.registry import RENDERERS
from support.exact_spheres import check_primitives
from support.render import every_path, one_camera
from support.strategies import colour, fogs, lights, materials, options
from support.stress import STRESS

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
    every_path(bpy, Scene.from_dict(desc.to_dict()), whitted_ok=False)  # through the gate, as every entry point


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
