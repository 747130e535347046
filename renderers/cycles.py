"""The Cycles comparison path: the same scene with term-matched BSDFs and lights, ray traced, with the
render settings of renderers/cycles_settings.py. Depth fog (S8) and saturation (S11) are applied to the
linear image afterwards, per pixel from the depth pass, exactly as the local model's post step: the
slides define both on the final pixel.

A render is either one render of a fixed sample count (`spp`, or a whole `settings` dict: the tests and
the benchmark compare at fixed samples) or, by default, stopped by noise (`until_noise`): two
independent halves of adaptive samples, in rounds, until the RMSE their difference estimates for their
mean is at most the target `rmse` (docs/cycles.md, "Stopped by noise").
"""

from __future__ import annotations

import contextlib
import re
import time

import bpy
import numpy as np

from ..addon import build
from ..addon.build import BuildSpec, Materials, Spheres
from ..core.scene import Scene
from ..nodes import primitive
from ..nodes.bsdf import Ambient
from . import cycles_settings
from .cycles_settings import (
    PILOT_SAMPLES,
    WHITTED_CYCLES,
    adaptive,
    derived_settings,
    first_threshold,
    fixed,
    next_threshold,
)
from .film import noise_of_mean, post_process
from .passes import configure_emission_path, render_passes
from .registry import conflict, refuse
from .result import Result

SAMPLE_COUNT = "Debug Sample Count"  # Cycles' samples per pixel, over the render's sample setting


def configure(scene: bpy.types.Scene, settings: dict) -> None:
    """The emission path's exact output settings, then `settings` on scene.cycles.

    Cycles' box filter ignores its width (renders at 0.01, 1 and 1.5 px are bit-identical): one sample
    lies at the pixel centre, more spread uniformly over the pixel. The width set is what the samples
    cover, as the record states it: 0.01 for one sample, the pixel (1.0) for more."""
    configure_emission_path(scene)  # passes, EXR output, Standard view, transparent film
    for key, value in settings.items():
        setattr(scene.cycles, key, value)
    scene.cycles.filter_width = 0.01 if settings["samples"] == 1 else 1.0
    scene.view_layers[0].cycles.pass_debug_sample_count = settings.get("use_adaptive_sampling", False)
    scene.render.use_persistent_data = True


def samples_rendered(passes: dict, taken: int | None):
    """Samples per pixel of an adaptive render: Cycles' sample-count pass holds each pixel's count over
    the most any pixel took (`taken`, from its progress messages), not over the sample setting."""
    return None if taken is None else passes.pop(SAMPLE_COUNT)[..., 0] * taken


@contextlib.contextmanager
def progress_samples():
    """The most samples Cycles reported rendering ('Sample k/N') in the render inside: [k], or [None]."""
    seen = [None]

    def stats(text, *_):
        found = re.search(r"Sample (\d+)/", str(text))
        if found and int(found[1]) > (seen[0] or 0):
            seen[0] = int(found[1])

    bpy.app.handlers.render_stats.append(stats)
    try:
        yield seen
    finally:
        bpy.app.handlers.render_stats.remove(stats)


def until_noise(scene: bpy.types.Scene, objects, desc: Scene, depth: int, target: float, defines: dict):
    """Rounds of two independent halves a and b (seeds 2r and 2r + 1) until their mean reaches RMSE `target`
    as their difference estimates it: for independent renders of one expectation, the mean's RMSE is
    rmse(a, b) / 2. Round 0, the pilot, is PILOT_SAMPLES a half, where a matte scene stops (at PILOT_MARGIN of
    the target); then adaptive
    halves (cycles_settings.adaptive), each round's threshold aimed at the target. Rounds merge into each
    half weighted by the inverse of their own estimate squared (fixed weights keep both halves unbiased and
    independent, so the estimate still holds). The image is the merged halves' mean; the record says what it
    reached."""
    base = {**derived_settings(desc, depth, cycles_settings.MAX_SAMPLES), **defines}
    sums, weight, rounds, first, samples = [0.0, 0.0], 0.0, [], None, 0.0
    threshold, seconds = None, 0.0
    for r in range(cycles_settings.ROUNDS):
        start, halves = time.perf_counter(), []
        for h in (0, 1):
            seed = 2 * r + h
            settings = fixed(base, PILOT_SAMPLES, seed) if r == 0 else adaptive(base, threshold, seed)
            configure(scene, settings)
            with progress_samples() as taken:
                passes, render = render_passes(scene, objects, normalize=False)
            seconds += render
            first = first or passes  # depth and object index: the first render's
            if r == 0:
                counted = np.full(passes["rgba"].shape[:2], float(PILOT_SAMPLES))
            else:
                counted = samples_rendered(passes, taken[0])
            samples = None if counted is None or samples is None else samples + counted
            halves.append(passes["rgba"])
        alone = noise_of_mean(*halves, first["Depth"], desc)
        w = 1.0 / max(alone, 1e-9) ** 2
        sums, weight = [x + w * half for x, half in zip(sums, halves, strict=True)], weight + w
        merged = noise_of_mean(sums[0] / weight, sums[1] / weight, first["Depth"], desc)
        covered = first["rgba"][..., 3] > 0
        spp = None if samples is None or not covered.any() else float(samples[covered].mean())
        rounds.append(
            {
                "threshold": threshold,  # None: the pilot, PILOT_SAMPLES a half
                "seeds": [2 * r, 2 * r + 1],
                "rmse_estimate": alone,
                "merged_rmse_estimate": merged,
                "samples_mean": spp,
                "seconds": time.perf_counter() - start,
            }
        )
        if merged <= target * (cycles_settings.PILOT_MARGIN if r == 0 else 1.0):
            break
        threshold = first_threshold(target, alone) if r == 0 else next_threshold(threshold, alone, merged, target)
    rgba = post_process((sums[0] + sums[1]) / (2.0 * weight), first["Depth"], desc)
    record = {
        **settings,
        "adaptive_threshold": rounds[-1]["threshold"],  # the last round's (None: the pilot); each round's below
        "seed": None,  # each round's below
        "sampling": {
            "stopped_by": "noise",
            "target_rmse": target,
            "rmse_estimate": merged,
            "reached": merged <= target,
            "estimate": "rmse(a, b) / 2 of two independent halves a, b (docs/cycles.md, Stopped by noise)",
            "samples_mean": spp,  # per covered pixel, both halves, every round
            "rounds": rounds,
        },
    }
    return rgba.astype(np.float32), first, seconds, record


def render_cycles(
    desc: Scene,
    spp: int | None = None,
    depth: int = 4,
    shadows: bool = True,
    ambient: Ambient = Ambient.OCCLUDED,
    settings: dict | None = None,
    rmse: float | None = None,
    defines: dict | None = None,
    spheres: str = Spheres.ANALYTIC,
):
    """Render `desc` with term-matched materials; returns a renderers.Result. With `settings` (a whole
    settings dict) or `spp`, one render of exactly that; else stopped by noise at RMSE `rmse` (default
    cycles_settings.TARGET_RMSE). `ambient`: what the ambient emission is and which rays see it
    (nodes/bsdf.py `Ambient`). `defines`: settings on top of the derived ones that make the path what
    it is (WHITTED_CYCLES). `spheres`: analytic (Cycles' own sphere primitive wherever no ray can start
    inside the sphere, nodes/primitive.py) or tessellated (every sphere its segments x rings mesh)."""
    refuse(conflict([k for k, v in (("spp", spp), ("rmse", rmse)) if v is not None]))
    start = time.perf_counter()
    scene = build.scratch_scene()
    spec = BuildSpec(materials=Materials.BSDF, ambient=ambient, traced_bounces=depth, spheres=Spheres(spheres))
    coll = build.build_scene(desc, scene, spec)
    objects = [o for o in coll.objects if o.type == "MESH"]
    objects.sort(key=lambda o: o.pass_index)  # the builder numbered them in description order
    for obj in coll.objects:
        obj.visible_shadow = shadows
    built = time.perf_counter() - start
    if settings is None and spp is None:
        target = rmse or cycles_settings.TARGET_RMSE
        rgba, passes, seconds, chosen = until_noise(scene, objects, desc, depth, target, defines or {})
    else:
        chosen = settings or {**derived_settings(desc, depth, spp), **(defines or {})}
        configure(scene, chosen)
        passes, seconds = render_passes(scene, objects, normalize=False)
        rgba = post_process(passes.pop("rgba"), passes["Depth"], desc)
    passes.pop("rgba", None)
    record = {
        "engine": "CYCLES",
        "shadows": shadows,
        "ambient": ambient.value,
        "pixel_filter": scene.cycles.pixel_filter_type,
        "filter_width": scene.cycles.filter_width,  # 0.01: one sample at the pixel centre; 1.0: over the pixel
        "spheres": spec.spheres.value,
        "sphere_primitives": [o.name for o in objects if primitive.MODIFIER in o.modifiers],  # as built
        "blender": bpy.app.version_string,
        **chosen,
    }
    return Result(rgba, desc, {"build": built, "render": seconds}, record, passes)


def path_traced(
    desc: Scene, spp: int | None = None, depth: int = 4, rmse: float | None = None, spheres: str = Spheres.ANALYTIC
) -> Result:
    """Path traced: term-matched lights and BSDFs, shadows, `depth` bounces, occluded ambient."""
    return render_cycles(desc, spp=spp, depth=depth, shadows=True, ambient=Ambient.OCCLUDED, rmse=rmse, spheres=spheres)


def matched(desc: Scene, spp: int | None = None, rmse: float | None = None, spheres: str = Spheres.ANALYTIC) -> Result:
    """The local model's own terms in Cycles: direct light only, no shadows, the constant ambient a term
    of the object's own pixels (camera rays only)."""
    return render_cycles(desc, spp=spp, depth=0, shadows=False, ambient=Ambient.LOCAL, rmse=rmse, spheres=spheres)


def whitted(
    desc: Scene, depth: int = 1, spp: int | None = None, rmse: float | None = None, spheres: str = Spheres.ANALYTIC
) -> Result:
    """S18's counterpart in Cycles: the term-matched lights and BSDFs, shadows, constant ambient (seen by
    camera rays and by the mirror and refraction rays of the levels S18 traces), k_r a perfect mirror and
    k_t a perfect refraction at ior; only mirror and refraction rays bounce, at most depth - 1 times,
    since Whitted's depth counts the primary level (docs/whitted.md)."""
    result = render_cycles(
        desc,
        spp=spp,
        depth=depth - 1,
        shadows=True,
        ambient=Ambient.TRACED,
        rmse=rmse,
        defines=WHITTED_CYCLES,
        spheres=spheres,
    )
    result.settings["whitted_depth"] = depth
    return result
