"""The node path's limits (issue 21, part 2): a render that cannot be right refuses in one line (exit 2 on
the command line) and writes nothing; what it can hold renders right (docs/conventions.md, "The node
path's limits").

- Cycles' SVM stack (255 floats per shader): a shader that outgrows it is compiled anyway, its values
  read from wrong slots; Cycles says so in its log, and the render refuses (renderers/passes.py).
- The clip end: every Blender render clipped at 1000 units, the references not at all; it now lies
  beyond every object (addon/build.py far_clip).
- Float32 positions: an exact sphere needs Cycles' sample within its pixel's snap window; far from the
  origin float32 cannot place it there, and the node path refuses before any work (core/proxy.py
  float32_limit).
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from illumination_lab.core import bounds, exr, presets, proxy, reference
from illumination_lab.core.metrics import away_from_edges
from illumination_lab.core.scene import Light, Material, Object, Options, Scene
from illumination_lab.renderers.emission import render_nodes
from illumination_lab.renderers.registry import CannotRender
from support.exact_spheres import check_exact
from support.render import assert_within_bound

RENDER = Path(__file__).resolve().parents[1] / "samples" / "render.py"
KINDS = ("point", "spot", "directional")


def run(tmp_path: Path, desc: Scene, renderer: str = "nodes") -> subprocess.CompletedProcess:
    """samples/render.py on `desc` written to a file, into an empty folder of its own."""
    tmp_path.mkdir(exist_ok=True)
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps(desc.to_dict()))
    out = tmp_path / "out"
    out.mkdir()
    args = [sys.executable, str(RENDER), "--scene", str(scene), "--renderer", renderer, "--out", str(out / "x.exr")]
    return subprocess.run(args, capture_output=True, text=True, timeout=300)


def assert_refused(done: subprocess.CompletedProcess, tmp_path: Path, *words: str) -> str:
    """Exit 2, one line on stderr naming the file and each of `words`, nothing written."""
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1, done.stderr[-2000:]
    assert "scene.json" in lines[0] and all(w in lines[0] for w in words), lines[0]
    assert not any((tmp_path / "out").iterdir())
    return lines[0]


def assert_rendered(done: subprocess.CompletedProcess, tmp_path: Path, desc: Scene) -> np.ndarray:
    assert done.returncode == 0, done.stderr[-2000:]
    return exr.read(tmp_path / "out" / "x.exr")


# -- Cycles' SVM stack ------------------------------------------------------------------------------


def many_lights(n: int, kinds=KINDS, size=(32, 16)) -> Scene:
    """The `rgb` preset lit by n dim lights of `kinds` in turn, unclamped so every light shows."""
    desc = presets.get("rgb").scene(size)
    rng = np.random.default_rng(n)
    desc.lights = [
        Light(
            name=f"L{i:03d}",
            type=kinds[i % len(kinds)],
            location=tuple(float(x) for x in rng.uniform(-5, 5, 3) + np.array([0.0, -4.0, 2.0])),
            direction=tuple(float(x) for x in rng.uniform(-1, 1, 3) - np.array([0.0, 0.0, 0.5])),
            color=tuple(float(x) for x in rng.uniform(0, 0.02, 3)),
            spot_angle=0.8,
        )
        for i in range(n)
    ]
    desc.options.saturation = "none"
    return desc


def refused_or_held(desc: Scene) -> None:
    """The node path refuses where Cycles logs an SVM overflow; where it logs none, its stack holds the
    shaders and the render lies inside its bound (bpy 5.3 holds 512 of these lights; 4.2 and 5.0 hold 80
    point lights, not 128)."""
    try:
        result = render_nodes(desc)
    except CannotRender as refused:
        assert "out of SVM stack space" in str(refused)
        return
    assert_within_bound(result)


def test_192_lights_past_the_svm_stack_are_refused_in_one_line_and_the_reference_renders_them(bpy, tmp_path):
    """The issue's scene: Cycles logged "out of SVM stack space" for each sphere's shader and the image
    was off the reference by up to 1.0, exit 0. The reference has no such limit."""
    desc = many_lights(192)
    done = run(tmp_path / "nodes", desc)
    if done.returncode == 0:  # no overflow logged: the stack holds it (bpy 5.3)
        refused_or_held(desc)
    else:
        line = assert_refused(done, tmp_path / "nodes", "SVM stack", "255 floats")
        assert all(name in line for name in ("left", "centre", "right"))  # the shaders Cycles named
    image = assert_rendered(run(tmp_path / "reference", desc, "reference"), tmp_path / "reference", desc)
    assert np.array_equal(image, reference.render(desc))


@pytest.mark.parametrize("n, kinds", [(128, ("point",)), (160, ("directional",))], ids=["128 point", "160 sun"])
def test_more_lights_than_the_stack_holds_are_refused_whatever_their_kind(bpy, n, kinds):
    refused_or_held(many_lights(n, kinds))


def test_lights_the_stack_holds_render_inside_their_bound(bpy):
    result = render_nodes(many_lights(80, ("point",)), graphs="live")
    assert_within_bound(result)
    assert (result.rgba[..., 3] > 0).sum() == (reference.render(result.scene)[..., 3] > 0).sum()


# -- the clip end: spheres and planes far away ---------------------------------------------------------


def far_scene(distance: float, radius: float, size=(64, 32), ground: bool = False) -> Scene:
    """A sphere `distance` ahead of a camera near the origin, lit from the camera's side; with `ground`, a
    plane of the largest side under it, reaching 70 000 units out."""
    centre = (0.0, distance, 0.0)
    objects = [Object(name="S", material="m", center=centre, radius=radius, segments=64, rings=32)]
    if ground:
        objects.append(Object(name="G", material="g", shape="plane", center=(0.0, distance, -radius), size=1.0e5))
    return Scene(
        camera=presets.look_at((0.0, -10.0, radius / 4), centre, size),
        objects=objects,
        materials={"m": Material(ka=0.3, kd=0.6, ks=0.5, n=20.0), "g": Material(ka=0.3, kd=0.6, ks=0.0)},
        lights=[Light(name="L", location=(radius, distance - 3.0 * radius, radius))],
        ambient=(0.4, 0.4, 0.4),
        options=Options(),
    )


FAR = [(2000.0, 200.0), (2000.0, 30.0), (2.0e4, 1.0e3), (1.0e5, 1.0e4), (9.9e5, 1.0e4)]


@pytest.mark.parametrize("distance, radius", FAR, ids=[f"r {r:g} at {d:g}" for d, r in FAR])
def test_spheres_far_away_render_exactly(bpy, distance, radius):
    """Every one of them was clipped away (coverage 0 against up to 0.1), or cut where it crossed 1000."""
    result = render_nodes(far_scene(distance, radius))
    assert (result.rgba[..., 3] > 0).any()
    check_exact(result)


@pytest.mark.parametrize("graphs", ["constant", "live"])
def test_a_far_sphere_on_a_ground_reaching_far_renders_exactly(bpy, graphs):
    check_exact(render_nodes(far_scene(2000.0, 200.0, ground=True), graphs=graphs))


@pytest.mark.parametrize("radius, gap", [(1.0e4, 20.0), (1.0e4, 1.0), (1.0e3, 5.0)])
def test_a_huge_sphere_close_by_renders_exactly(bpy, radius, gap):
    """The camera `gap` from a sphere of `radius`, its near surface filling the view."""
    centre = (0.0, radius + gap, 0.0)
    desc = Scene(
        camera=presets.look_at((0.0, 0.0, 0.3), (0.0, gap, 0.0), (64, 32)),
        objects=[Object(name="S", material="m", center=centre, radius=radius)],
        materials={"m": Material(ka=0.3, kd=0.6, ks=0.5, n=20.0)},
        lights=[Light(name="L", location=(5.0, gap / 2.0, 5.0))],
        ambient=(0.4, 0.4, 0.4),
        options=Options(),
    )
    result = render_nodes(desc)
    assert (result.rgba[..., 3] > 0).all()
    check_exact(result)


@pytest.mark.parametrize("distance, radius", [(2000.0, 200.0), (1.0e5, 1.0e4)])
def test_tessellated_spheres_far_away_cover_what_the_reference_covers(bpy, distance, radius):
    desc = far_scene(distance, radius)
    result = render_nodes(desc, spheres="tessellated")
    assert_within_bound(result)
    shown = np.where(result.rgba[..., 3] > 0, result.passes["index"], -1)
    expected = reference.geometry(desc)["index"]
    inner = away_from_edges(expected)
    assert inner.any() and np.array_equal(shown[inner], expected[inner])


# -- float32 positions far from the origin --------------------------------------------------------------


def offset_scene(origin: float, size=(64, 32)) -> Scene:
    """A unit sphere 10 units ahead of the camera, the pair `origin` units out along x and y."""
    centre = (origin, origin, 0.0)
    return Scene(
        camera=presets.look_at((origin, origin - 10.0, 0.0), centre, size),
        objects=[Object(name="S", material="m", center=centre, radius=1.0)],
        materials={"m": Material(ka=0.3, kd=0.6, ks=0.5, n=20.0)},
        lights=[Light(name="L", location=(origin + 2.0, origin - 2.0, 2.0))],
        ambient=(0.4, 0.4, 0.4),
        options=Options(),
    )


@pytest.mark.parametrize("origin", [1.0e5, 9.9e5])
def test_an_exact_sphere_float32_cannot_place_is_refused_before_any_work(tmp_path, origin):
    desc = offset_scene(origin)
    assert_refused(run(tmp_path / "nodes", desc), tmp_path / "nodes", "float32", "objects[0]", "px")
    image = assert_rendered(run(tmp_path / "reference", desc, "reference"), tmp_path / "reference", desc)
    assert np.array_equal(image, reference.render(desc))


def test_the_refusal_comes_before_any_blender_data(bpy):
    before = len(bpy.data.objects), len(bpy.data.materials), len(bpy.data.node_groups)
    with pytest.raises(CannotRender, match="float32"):
        render_nodes(offset_scene(1.0e5))
    assert (len(bpy.data.objects), len(bpy.data.materials), len(bpy.data.node_groups)) == before


def test_past_the_limit_the_image_is_wrong(bpy, monkeypatch):
    """What the limit refuses: without it, 9.9e5 from the origin, float32 decides the coverage of every
    pixel the sphere may cover (the exact spheres' bound promises nothing), and the image is wrong."""
    monkeypatch.setattr(proxy, "float32_limit", lambda desc: None)
    desc = offset_scene(9.9e5)
    result = render_nodes(desc)
    covered = reference.render(desc)[..., 3] > 0
    assert bounds.exact_spheres_bound(desc)[2][covered].all()
    assert np.abs(result.rgba - reference.render(desc))[covered].max() > 0.5


@pytest.mark.parametrize("origin", [0.0, 1.0e3, 1.0e4])
def test_inside_the_limit_the_sphere_renders_exactly(bpy, origin):
    desc = offset_scene(origin)
    assert proxy.float32_limit(desc) is None
    check_exact(render_nodes(desc))


def test_tessellated_and_multisampled_spheres_keep_their_own_rays_and_are_not_limited(bpy):
    desc = offset_scene(1.0e5)
    for options in ({"spheres": "tessellated"}, {"spp": 4}):
        assert (render_nodes(desc, **options).rgba[..., 3] > 0).any()
