"""Render the node path: Cycles evaluating the emission-only slide materials, read back as float arrays.

Every setting here follows from what the emission path needs and nothing more: one camera ray per
pixel through the pixel centre (box filter of the smallest width), no bounces, no light sampling,
no denoising, transparent film, raw linear output. That makes a render exact: the pixel value is the
shader's value at the point the ray hit.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from contextlib import ExitStack
from pathlib import Path

import bpy
import numpy as np

from ..addon.describe import described_objects
from ..addon.properties import tag_model
from ..core import exr, illumination, interrupt
from ..nodes import sphere
from .registry import CannotRender

# What Cycles logs (on stdout in 5.x, stderr before: render_logged moves it to stdout) when a shader needs more
# than its SVM stack's 255 floats: it compiles the shader anyway, its values read from the wrong slots, and
# renders a plausible wrong image.
SVM_OVERFLOW = "out of SVM stack space"
PASSES = ("Combined", "Depth", "Position", "Normal", "IndexOB", "Debug Sample Count")  # the last: adaptive Cycles


def configure_emission_path(scene: bpy.types.Scene, spp: int = 1) -> None:
    """Cycles settings for an exact, minimal render of emission-only materials.

    With spp > 1 (multisampling, S20) the samples spread uniformly over each pixel, a box filter one
    pixel wide, so the pixel is the mean of the shader over its square (as core.whitted's samples).
    """
    scene.render.engine = "CYCLES"
    c = scene.cycles
    c.device = "CPU"
    c.samples = spp
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.pixel_filter_type = "BOX"
    c.filter_width = 0.01 if spp == 1 else 1.0  # 0.01, Cycles' minimum: one sample at the pixel centre
    for bounces in (
        "max_bounces",
        "diffuse_bounces",
        "glossy_bounces",
        "transmission_bounces",
        "volume_bounces",
    ):
        setattr(c, bounces, 0)
    # An exact sphere's proxy lets the ray through where it misses the sphere: a ray crosses each (convex)
    # proxy at most twice before the surface it shows, and Cycles needs one bounce more than that (with
    # exactly 2 per proxy, a ray through one proxy onto the ground had its passes written at the proxy).
    proxies = [o for o in scene.objects if o.type == "MESH" and o.data.get(sphere.PROXY)]
    c.transparent_max_bounces = 2 * len(proxies) + 1 if proxies else 0
    c.caustics_reflective = c.caustics_refractive = False
    scene.render.film_transparent = True
    view = scene.view_settings
    view.view_transform, view.look, view.exposure, view.gamma = "Standard", "None", 0.0, 1.0
    layer = scene.view_layers[0]
    layer.use_pass_position = layer.use_pass_normal = layer.use_pass_object_index = layer.use_pass_z = True
    if proxies:
        for name, kind in sphere.AOVS:
            if name not in layer.aovs:
                aov = layer.aovs.add()
                aov.name, aov.type = name, kind
    exr_output(scene)


def exr_output(scene: bpy.types.Scene) -> None:
    """Renders go to 32-bit multilayer EXR (raw linear values, every pass)."""
    settings = scene.render.image_settings
    if hasattr(settings, "media_type"):  # Blender 5.0 splits the format choice in two
        settings.media_type = "MULTI_LAYER_IMAGE"
    settings.file_format = "OPEN_EXR_MULTILAYER"
    settings.color_depth = "32"
    settings.exr_codec = "ZIP"


def render_passes(scene: bpy.types.Scene, objects=None, normalize: bool = True) -> tuple[dict, float]:
    """Render `scene` once; return its passes {name: (H, W, C) float32} and the render time in seconds.

    'index' holds, per pixel, the position of the object in `objects` (default: the order of
    `describe(scene).objects`), -1 for none; 'rgba' is the Combined pass, normalised when the scene's
    saturation says so and `normalize` is set. Where an exact sphere shows (nodes/sphere.py), Position,
    Normal and Depth are the shader's own point, normal and depth from its AOVs, not its proxy's.
    """
    objects = described_objects(scene) if objects is None else objects
    for k, obj in enumerate(objects, start=1):
        obj.pass_index = k
    tag_model(scene)
    with tempfile.TemporaryDirectory(prefix="il-render-") as tmp:
        path = Path(tmp) / "passes.exr"
        scene.render.filepath = str(path)
        start = time.perf_counter()
        interrupt.check()  # a signal during the build, or the render (Blender keeps what it had): raised here
        with interrupt.rendering(Path(tmp), Path(bpy.app.tempdir)):  # no Python runs inside: a signal ends it
            log = render_logged(scene)
        interrupt.check()
        seconds = time.perf_counter() - start
        if SVM_OVERFLOW in log:
            too_big = sorted({line.split('"')[1] for line in log.splitlines() if SVM_OVERFLOW in line and '"' in line})
            raise CannotRender(
                f"Cycles ran out of SVM stack space (255 floats) compiling the shader(s) {too_big}: "
                "their image would be wrong; use fewer lights or simpler materials"
            )
        layers = exr.read_passes(path)
    passes = {name: layers[name] for name in PASSES if name in layers}
    if "IndexOB" in passes:  # EEVEE has no object-index pass
        passes["index"] = passes.pop("IndexOB")[..., 0].round().astype(int) - 1
    exact = [k for k, obj in enumerate(objects) if obj.type == "MESH" and obj.data.get(sphere.PROXY)]
    if exact and "index" in passes:
        on = np.isin(passes["index"], exact)[..., None]
        for name, aov in (("Position", sphere.POSITION), ("Normal", sphere.NORMAL), ("Depth", sphere.DEPTH)):
            passes[name] = np.where(on, layers[aov][..., : passes[name].shape[-1]], passes[name])
    rgba = passes.pop("Combined")
    if normalize and scene.illumination_lab.saturation == "NORMALIZE":
        rgba = illumination.normalize_image(rgba)
    passes["rgba"] = rgba
    return passes, seconds


def render_logged(scene: bpy.types.Scene) -> str:
    """Render `scene` (write_still), returning what Blender wrote to stdout and stderr meanwhile, which is
    passed on (an interrupted render's too): Cycles reports a shader it could not compile only there. Its
    SVM overflow lines go to stdout, where 5.x writes them (before, stderr): the refusal is stderr's one line."""
    text = {}
    for stream in (sys.stdout, sys.stderr):
        stream.flush()
    with ExitStack() as stack:
        logs = {fd: stack.enter_context(tempfile.TemporaryFile()) for fd in (1, 2)}  # unnamed: nothing left behind
        saved = {fd: os.dup(fd) for fd in logs}
        try:
            for fd, log in logs.items():
                os.dup2(log.fileno(), fd)
            bpy.ops.render.render(write_still=True, scene=scene.name)
        finally:
            for stream in (sys.stdout, sys.stderr):
                stream.flush()
            for fd, log in logs.items():
                os.dup2(saved[fd], fd)
                os.close(saved[fd])
                log.seek(0)
                text[fd] = log.read().decode(errors="replace").splitlines(keepends=True)
            overflow = [line for line in text[2] if SVM_OVERFLOW in line]
            _write(1, text[1] + overflow)
            _write(2, [line for line in text[2] if SVM_OVERFLOW not in line])
    return "".join(text[1] + text[2])


def _write(fd: int, lines: list[str]) -> None:
    data = "".join(lines).encode()
    while data:
        data = data[os.write(fd, data) :]
