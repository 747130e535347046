"""Analytic mode: spheres intersected exactly in the shader on coarse proxies (nodes/sphere.py), against
the analytic reference (core/reference.render) with the derived bound of core/bounds.exact_spheres_bound,
and its coverage against the analytic coverage, pixel for pixel."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from illumination_lab.addon import build
from illumination_lab.core import presets, proxy, reference
from illumination_lab.core.metrics import away_from_edges
from illumination_lab.core.polymesh import uv_sphere
from illumination_lab.core.scene import Camera, Light, Material, Object, Options, Scene
from illumination_lab.renderers.emission import render_nodes
from support.exact_spheres import check_exact, check_primitives
from support.render import assert_within_bound, max_error

SIZE = (160, 160)
SPHERE_PRESETS = [n for n, p in presets.PRESETS.items() if any(o.shape == "sphere" for o in p.scene((8, 8)).objects)]
TESSELLATION_BOUND = 1.5e-3  # 256 x 128 segment spheres vs exact spheres, one pixel in from every edge


@pytest.mark.parametrize("graphs", ["constant", "live"])
@pytest.mark.parametrize("name", SPHERE_PRESETS)
def test_analytic_spheres_match_the_analytic_reference(bpy, name, graphs):
    result = render_nodes(presets.get(name).scene(SIZE), graphs=graphs)
    assert result.settings["spheres"] == "analytic"
    check_exact(result)


def scene(objects, camera=None, lights=None, materials=None) -> Scene:
    mats = materials or {
        f"m{i}": Material(ka=0.3, kd=0.6, ks=0.6, n=30.0, Od=c)
        for i, c in enumerate(((0.9, 0.3, 0.2), (0.3, 0.8, 0.3), (0.3, 0.4, 0.9)))
    }
    return Scene(
        camera=camera or presets.front_camera(SIZE),
        objects=objects,
        materials=mats,
        lights=lights or [presets.slide_light(0.9)],
        ambient=(0.4, 0.4, 0.4),
        options=Options(),
    )


def camera_at(location, fov_x: float = 1.2, clip_start: float = 0.1) -> Camera:
    """A camera at `location` looking along +Y (as presets.front_camera)."""
    x, y, z = location
    matrix = ((1.0, 0.0, 0.0, x), (0.0, 0.0, -1.0, y), (0.0, 1.0, 0.0, z), (0.0, 0.0, 0.0, 1.0))
    return Camera(matrix_world=matrix, fov_x=fov_x, resolution=SIZE, clip_start=clip_start)


def far_roots(desc: Scene) -> np.ndarray:
    """Pixels where the reference shows a sphere's far side (its inside): the normal was turned to face
    the viewer, so it points towards the centre."""
    g = reference.geometry(desc)
    inside = np.zeros(g["index"].shape, bool)
    for k, ob in enumerate(desc.objects):
        mask = g["index"] == k
        inside[mask] = np.sum((g["P"][mask] - ob.center) * g["N"][mask], axis=-1) < 0.0
    return inside


def test_a_sphere_partly_behind_another(bpy):
    desc = scene(
        [
            Object(name="Front", material="m0", center=(0.0, 0.0, 0.0)),
            Object(name="Back", material="m1", center=(1.2, 4.0, 0.6), radius=1.5),
        ]
    )
    result = render_nodes(desc)
    check_exact(result)
    # The back sphere's outline passes behind the front one: both show, and the front one hides part of it.
    g = reference.geometry(desc)
    alone = reference.geometry(scene([desc.objects[1]]))
    assert ((alone["index"] == 0) & (g["index"] == 0)).sum() > 100  # front pixels the back sphere lies behind
    assert (g["index"] == 1).sum() > 500


def test_a_sphere_cut_by_the_clip_start_shows_its_inside(bpy):
    desc = scene(
        [
            Object(name="Cut", material="m0", center=(0.2, -9.0, 0.1), radius=0.6),
            Object(name="Behind", material="m1", center=(0.0, 0.0, 0.0)),
        ],
        camera=camera_at((0.0, -10.0, 0.0), clip_start=0.8),
    )
    assert 0.8 > 1.0 - 0.6  # the sphere's nearest point lies before the clip start, its centre beyond
    result = render_nodes(desc)
    check_exact(result)
    assert far_roots(desc).sum() > 500  # seen through the cut: the inside of its far half


def test_a_camera_inside_the_proxy_but_outside_the_sphere(bpy):
    """The camera 1.008 r from the centre: outside the sphere, inside its proxy (vertices at 1.015 r),
    so each ray's first proxy face is one it leaves by, beyond the sphere's near side."""
    centre = (0.0, -10.0, -1.008)
    desc = scene(
        [
            Object(name="Under", material="m0", center=centre),
            Object(name="Ahead", material="m1", center=(0.0, 0.0, 0.0)),
        ],
        camera=camera_at((0.0, -10.0, 0.0), clip_start=0.01),
    )
    assert 1.0 < np.linalg.norm(np.subtract((0.0, -10.0, 0.0), centre)) < proxy.SCALE  # inside the proxy's pole vertex
    result = render_nodes(desc)
    check_exact(result)
    g = reference.geometry(desc)
    assert (g["index"] == 0).sum() > 5000 and (g["index"] == 1).sum() > 300 and not far_roots(desc).any()


def test_a_camera_inside_the_sphere_sees_its_inside(bpy):
    desc = scene(
        [Object(name="Dome", material="m0", center=(0.5, -9.0, 0.3), radius=4.0)],
        lights=[Light(name="L", location=(1.0, -9.0, 1.0), color=(1.0, 1.0, 1.0))],
    )
    result = render_nodes(desc, graphs="live")
    check_exact(result)
    assert (result.rgba[..., 3] > 0).all() and far_roots(desc).all()


def test_moving_scaling_and_reframing_in_the_lab_scene_follow_the_objects(bpy):
    """The live groups read each sphere from its object and the camera through drivers: move and scale a
    sphere, change the resolution and the lens, render the lab scene as it is, and it is still exact."""
    from illumination_lab.addon import describe
    from illumination_lab.renderers.passes import render_passes
    from illumination_lab.renderers.result import Result

    render_nodes(presets.get("rgb").scene(SIZE), graphs="live")
    scene = build.lab_scene()
    scene.objects["Centre"].location = (0.3, 1.0, 0.6)
    scene.objects["Right"].scale = (1.2, 1.2, 1.2)
    scene.render.resolution_x, scene.render.resolution_percentage = 201, 60  # 120 pixels wide
    scene.camera.data.lens *= 1.1
    passes, seconds = render_passes(scene)
    after = Result(passes.pop("rgba"), describe.describe(scene), {"render": seconds}, {}, passes)
    assert after.rgba.shape == (96, 120, 4) and after.scene.objects[2].radius == pytest.approx(1.2)
    check_exact(after)


def test_an_orthographic_camera(bpy):
    desc = presets.get("rgb").scene(SIZE)
    desc.camera = Camera(matrix_world=desc.camera.matrix_world, type="ORTHO", ortho_scale=8.0, resolution=SIZE)
    for graphs in ("constant", "live"):
        check_exact(render_nodes(desc, graphs=graphs))


def test_the_proxy_encloses_the_sphere_with_64_times_fewer_polygons(bpy):
    mesh = proxy.proxy_mesh(2.0)
    planes = np.sum(mesh.face_normals * mesh.face_centres, axis=-1)  # each face's distance from the centre
    assert planes.min() == pytest.approx(2.0 * proxy.GAP) and planes.min() > 2.0
    tessellated = uv_sphere(presets.SEGMENTS, presets.RINGS)
    assert len(tessellated.sizes) / len(mesh.sizes) == 64
    build.build_scene(presets.get("rgb").scene((32, 16)), build.scratch_scene(), build.BuildSpec(graphs="constant"))
    polygons = {o.name: len(o.data.polygons) for o in build.scratch_scene().objects if o.type == "MESH"}
    assert polygons == {"Left": 512, "Centre": 512, "Right": 512}


def test_spheres_that_a_proxy_cannot_order_keep_their_mesh(bpy):
    """Touching spheres (a ray could meet one's surface between the other's proxy and sphere) and a sphere
    sunk into the ground stay tessellated; a sphere resting on the ground, seen from above, is exact."""
    desc = scene(
        [
            Object(name="A", material="m0", center=(-1.0, 0.0, 0.0)),
            Object(name="B", material="m1", center=(1.0, 0.0, 0.0)),
            Object(name="C", material="m2", center=(3.5, 0.0, -0.5)),
            Object(name="Ground", material="ground", shape="plane", center=(0.0, 0.0, -1.0), size=12.0),
        ],
        materials={
            **scene([]).materials,
            "ground": Material(ka=0.3, kd=0.8, ks=0.0, Od=(0.8, 0.8, 0.8), checker=1.0, Od2=(0.3, 0.3, 0.3)),
        },
        camera=presets.look_at((0.0, -11.0, 4.5), (0.0, 0.0, -0.6), SIZE),
    )
    assert proxy.exact_objects(desc) == [False, False, False, False]
    desc.objects[2].center = (3.5, 0.0, 0.0)  # resting on the ground
    assert proxy.exact_objects(desc) == [False, False, True, False]
    result = render_nodes(desc)
    polygons = {o.name: len(o.data.polygons) for o in build.scratch_scene().objects if o.type == "MESH"}
    assert polygons == {"A": 32768, "B": 32768, "C": 512, "Ground": 1}
    check_exact(result)


@pytest.mark.parametrize("name", ["rgb", "fog", "spot-only"])
def test_the_tessellated_option_keeps_the_mesh_and_its_results(bpy, name):
    """spheres=tessellated renders the 256 x 128 mesh as before: within the derived bound on its passes, and
    within the tessellation's error of the analytic spheres away from their outlines."""
    result = render_nodes(presets.get(name).scene((256, 256)), spheres="tessellated")
    assert result.settings["spheres"] == "tessellated"
    polygons = {len(o.data.polygons) for o in build.scratch_scene().objects if o.type == "MESH"}
    assert polygons == {presets.SEGMENTS * presets.RINGS}
    assert_within_bound(result)
    analytic = reference.render(result.scene)
    inside = away_from_edges(result.passes["index"], reference.geometry(result.scene)["index"])
    error = max_error(result.rgba, analytic, inside)
    assert 1e-5 < error <= TESSELLATION_BOUND  # tessellation error, which analytic mode removes


def test_analytic_mode_applies_to_node_materials_without_shadows_and_cycles_bsdfs_only(bpy):
    assert build.BuildSpec().spheres == build.Spheres.ANALYTIC
    assert build.BuildSpec(materials=build.Materials.BSDF).spheres == build.Spheres.ANALYTIC  # Cycles' primitive
    assert build.BuildSpec(materials=build.Materials.BSDF, light_trees=False).spheres == build.Spheres.TESSELLATED
    assert build.BuildSpec(shadows=build.Shadows.PROJECTED).spheres == build.Spheres.TESSELLATED
    for spec in ({"shadows": build.Shadows.RAYS}, {"materials": build.Materials.BSDF, "light_trees": False}):
        with pytest.raises(ValueError, match="analytic spheres apply to node materials without shadows"):
            build.BuildSpec(**spec, spheres=build.Spheres.ANALYTIC)


def test_the_command_line_takes_the_spheres_option(tmp_path):
    script = Path(__file__).resolve().parents[1] / "samples" / "render.py"
    for spheres in ("analytic", "tessellated"):
        out = tmp_path / f"{spheres}.exr"
        args = ["--preset", "rgb", "--size", "48", "24", "--spheres", spheres, "--out", str(out)]
        done = subprocess.run([sys.executable, str(script), *args], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        assert json.loads(out.with_suffix(".json").read_text())["render"]["spheres"] == spheres
    bad = [sys.executable, str(script), "--preset", "rgb", "--spheres", "flat", "--out", str(tmp_path / "x.exr")]
    done = subprocess.run(bad, capture_output=True, text=True)
    assert done.returncode == 2 and done.stderr.strip().splitlines() == [
        "render.py: error: --spheres: 'flat' is not one of ['analytic', 'tessellated']"
    ]


# Cycles' sphere primitive (nodes/primitive.py): the ray-traced paths' exact spheres.


@pytest.mark.parametrize("name", ["phong-n", "shadows", "whitted"])
def test_cycles_shows_each_opaque_sphere_as_its_exact_sphere(bpy, name):
    from illumination_lab.renderers.cycles import render_cycles

    desc = presets.get(name).scene(SIZE)
    result = render_cycles(desc, spp=1)
    opaque = [ob.name for ob in desc.objects if ob.shape == "sphere" and desc.materials[ob.material].kt == 0]
    assert result.settings["spheres"] == "analytic" and result.settings["sphere_primitives"] == opaque
    assert check_primitives(result) > 1000
    # Glass keeps its mesh (Cycles meets a primitive only from outside), and so does every sphere when asked.
    kept = {o.name for o in build.scratch_scene().objects if o.type == "MESH" and len(o.data.polygons) == 32768}
    assert kept == {ob.name for ob in desc.objects if ob.shape == "sphere" and ob.name not in opaque}
    tessellated = render_cycles(desc, spp=1, spheres="tessellated")
    assert tessellated.settings["sphere_primitives"] == []
    with pytest.raises(AssertionError, match=opaque[0]):  # its facets lie off the sphere, its normals off radial
        check_primitives(_as(tessellated, opaque))


def _as(result, names):
    """`result` as though its spheres `names` were primitives (the check must refuse a tessellated render)."""
    from dataclasses import replace

    return replace(result, settings={**result.settings, "sphere_primitives": names})


def test_spheres_a_ray_could_enter_keep_their_mesh_in_cycles():
    """Glass, a sphere around the camera, one cut by the clip start and one behind the camera keep their
    mesh; an opaque sphere wholly beyond the clip start, resting on the ground, is a primitive."""
    glass = Material(ka=0.0, kd=0.0, ks=0.0, kt=0.9, Od=(1.0, 1.0, 1.0))
    desc = scene(
        [
            Object(name="Glass", material="glass", center=(-2.0, 0.0, 0.0)),
            Object(name="Around", material="m0", center=(0.0, -10.0, 0.0), radius=0.5),
            Object(name="Cut", material="m1", center=(0.0, -8.8, 0.0), radius=0.3),
            Object(name="Behind", material="m1", center=(0.0, -13.0, 0.0), radius=0.5),
            Object(name="Clear", material="m2", center=(2.0, 0.0, 0.0)),
            Object(name="Ground", material="m2", shape="plane", center=(0.0, 0.0, -1.0), size=12.0),
        ],
        materials={**scene([]).materials, "glass": glass},
        camera=camera_at((0.0, -10.0, 0.0), clip_start=1.0),
    )
    assert 10.0 - 8.8 - 0.3 < 1.0 < 10.0 - 8.8  # Cut: its near side before the clip start, its centre beyond
    assert proxy.primitive_objects(desc) == [False, False, False, False, True, False]


def test_cycles_meets_a_primitive_only_from_outside(bpy, monkeypatch):
    """Why the rule above keeps a mesh around the camera: made a primitive anyway, the sphere vanishes."""
    from illumination_lab.renderers.cycles import render_cycles

    desc = scene([Object(name="Dome", material="m0", center=(0.5, -9.0, 0.3), radius=4.0)])
    assert proxy.primitive_objects(desc) == [False]
    assert (render_cycles(desc, spp=1).rgba[..., 3] > 0).all()  # its mesh, seen from inside
    monkeypatch.setattr(proxy, "primitive_objects", lambda d: [True])
    assert not (render_cycles(desc, spp=1).rgba[..., 3] > 0).any()


def test_glass_keeps_its_mesh_because_a_primitive_refracts_wrongly(bpy, monkeypatch):
    """Why the rule keeps glass a mesh: made a primitive, the refracted ray inside finds no far side. The
    size of an effect, not a tolerance: the glass's pixels change by more than a quarter of their own mean
    brightness (measured: 0.21 of 0.38) and the rest of the image, at the same seeds, by under a tenth of
    that (measured: 3.5e-4)."""
    from illumination_lab.renderers.cycles import whitted

    desc = presets.get("whitted").scene((96, 48))
    glass = [k for k, ob in enumerate(desc.objects) if desc.materials[ob.material].kt > 0]
    kept = whitted(desc, depth=3, spp=16)
    assert [desc.objects[k].name for k in glass] == ["Glass"] and "Glass" not in kept.settings["sphere_primitives"]
    monkeypatch.setattr(proxy, "primitive_objects", lambda d: [ob.shape == "sphere" for ob in d.objects])
    forced = whitted(desc, depth=3, spp=16)
    on = np.isin(kept.passes["index"], glass)
    change = np.abs(kept.rgba - forced.rgba)[..., :3]
    assert change[on].mean() > 0.25 * kept.rgba[on][:, :3].mean() > 10 * change[~on].mean()
