"""The node path: the local model as node graphs, rendered by Cycles on its exact emission path
(renderers/passes.py), with or without planar projected shadows (S16a)."""

from __future__ import annotations

import time

import bpy

from ..addon import build, describe
from ..addon.build import BuildSpec, Graphs, Shadows, Spheres
from ..core import proxy
from ..core.scene import Scene
from .passes import configure_emission_path, render_passes
from .registry import projected_limits, refuse
from .result import Result


def render_nodes(desc: Scene, spp: int = 1, graphs: str = Graphs.CONSTANT, spheres: str = Spheres.ANALYTIC) -> Result:
    """The local model's node graphs rendered on the emission path; spp > 1 averages that many samples
    over each pixel. `graphs` "constant" (what the renderer ships) builds one constant graph per
    material for this render (nodes/constant.py), "live" the editable groups driven by the scene
    (nodes/shading_groups.py), read back with describe(): the same image, 1e-6 apart (tested). `spheres`
    "analytic" intersects each sphere exactly in the shader (nodes/sphere.py), "tessellated" renders
    its segments x rings mesh."""
    graphs, spheres = Graphs(graphs), Spheres(spheres)
    if spheres == Spheres.ANALYTIC and spp == 1:  # more samples keep their own rays: nothing to snap
        refuse(proxy.float32_limit(desc))
    start = time.perf_counter()
    live = graphs == Graphs.LIVE
    scene = build.lab_scene() if live else build.scratch_scene()
    coll = build.build_scene(desc, scene, BuildSpec(graphs=graphs, spheres=spheres))
    configure_emission_path(scene, spp)
    built = time.perf_counter() - start
    if not live:  # constant graphs have no group node to describe: number the objects as built
        objects = sorted((o for o in coll.objects if o.type == "MESH"), key=lambda o: o.pass_index)
        passes, seconds = render_passes(scene, objects)
        settings = {"engine": "CYCLES", "samples": spp, "graphs": graphs.value, "spheres": spheres.value}
        return Result(passes.pop("rgba"), desc, {"build": built, "render": seconds}, settings, passes)
    passes, seconds = render_passes(scene)
    c = scene.cycles
    settings = {
        "engine": "CYCLES",
        "graphs": graphs.value,
        "spheres": spheres.value,
        "device": c.device,
        "samples": c.samples,
        "max_bounces": c.max_bounces,
        "pixel_filter": c.pixel_filter_type,
        "filter_width": c.filter_width,
        "denoising": c.use_denoising,
        "blender": bpy.app.version_string,
    }
    return Result(passes.pop("rgba"), describe.describe(scene), {"build": built, "render": seconds}, settings, passes)


def render_projected(desc: Scene) -> Result:
    """The node path plus planar projected shadow polygons on the ground (S16a)."""
    refuse(projected_limits(desc))
    start = time.perf_counter()
    scene = build.lab_scene()
    build.build_scene(desc, scene, BuildSpec(shadows=Shadows.PROJECTED))
    configure_emission_path(scene)
    built = time.perf_counter() - start
    passes, seconds = render_passes(scene)
    passes["shadow"] = passes["index"] == build.SHADOW_PASS_INDEX - 1
    passes["index"][passes["shadow"]] = -1
    settings = {
        "engine": "CYCLES",
        "samples": 1,
        "shadows": "planar projection (S16a)",
        "blender": bpy.app.version_string,
    }
    return Result(passes.pop("rgba"), describe.describe(scene), {"build": built, "render": seconds}, settings, passes)
