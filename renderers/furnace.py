"""The white furnace in Cycles: a scene's objects with their term-matched BSDFs (nodes/bsdf.py: each
reflection model's Cycles counterpart, of colour k_d O_d and k_s O_s) under a world of radiance 1 from
every direction, and nothing else (no lights, no ambient, no fog, no saturation). Each pixel then reads
the counterpart's directional albedo at the pixel's view angle, to Monte Carlo noise: the counterpart of
core/energy.py's numpy furnace, which reads the model's own.

The world is importance-sampled and the BSDF sampled too (multiple importance sampling: one bounce, which
on a convex object can only reach the world). Cycles' box filter spreads the samples over each pixel at
any width, so a pixel holds the albedo averaged over its view angles and a silhouette pixel is partly
covered: compare with the numpy furnace (the pixel centre's angle) on fully covered pixels. Two
renders of `spp` samples with seeds 0 and 1: their mean is the image, and half their difference per pixel
has the mean's standard deviation (for independent noise of deviation s per render, (a - b) / 2 has
deviation s / sqrt 2, the mean's): its RMS over the covered pixels is the noise stated.
"""

from __future__ import annotations

import copy
import time

import bpy
import numpy as np

from ..addon import build
from ..addon.build import BuildSpec, Materials
from ..core.scene import Scene
from .cycles import configure
from .cycles_settings import derived_settings
from .passes import render_passes
from .result import Result

RADIANCE = 1.0  # the world's, in every direction


def furnace_description(desc: Scene) -> Scene:
    """`desc` with only what the furnace keeps: the objects and their materials' reflecting terms."""
    out = copy.deepcopy(desc)
    out.lights, out.ambient = [], (0.0, 0.0, 0.0)
    out.options.ambient = out.options.intrinsic = out.options.attenuation = False
    out.options.saturation = "none"
    out.fog.enabled = False
    return out


def white_world(scene: bpy.types.Scene) -> None:
    """The scene's world as radiance RADIANCE everywhere, importance-sampled as a light."""
    world = scene.world
    world.color = (RADIANCE,) * 3
    world.cycles.sampling_method = "AUTOMATIC"
    if world.node_tree is not None:
        for node in world.node_tree.nodes:
            if node.type == "BACKGROUND":
                node.inputs["Color"].default_value = (RADIANCE, RADIANCE, RADIANCE, 1.0)
                node.inputs["Strength"].default_value = 1.0


def white_furnace(desc: Scene, spp: int = 256) -> Result:
    """The Cycles white furnace of `desc` (see the module docstring); settings["noise_rms"] states its noise."""
    start = time.perf_counter()
    furnace = furnace_description(desc)
    scene = build.scratch_scene()
    coll = build.build_scene(furnace, scene, BuildSpec(materials=Materials.BSDF))
    objects = sorted((o for o in coll.objects if o.type == "MESH"), key=lambda o: o.pass_index)
    white_world(scene)
    settings = derived_settings(furnace, 1, spp)
    built = time.perf_counter() - start
    images, seconds = [], 0.0
    for seed in (0, 1):
        configure(scene, {**settings, "seed": seed})
        passes, took = render_passes(scene, objects, normalize=False)
        images.append(passes.pop("rgba"))
        seconds += took
    a, b = images
    rgba = (0.5 * (a + b)).astype(np.float32)
    covered = rgba[..., 3] > 0
    noise = 0.5 * (a[..., :3] - b[..., :3])
    record = {
        "engine": "CYCLES",
        "world_radiance": RADIANCE,
        "seeds": [0, 1],
        "noise_rms": float(np.sqrt(np.mean(noise[covered] ** 2))) if covered.any() else 0.0,
        "blender": bpy.app.version_string,
        **settings,
        "samples": 2 * spp,
    }
    return Result(rgba, furnace, {"build": built, "render": seconds}, record, {**passes, "noise": noise})
