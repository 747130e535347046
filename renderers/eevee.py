"""S16b's two-pass Z-buffer as EEVEE renders it: its shadow maps on the term-matched scene.

EEVEE rasterises and looks shadows up in depth maps rendered from the light, so it shows that
method's traits (resolution, bias, filtering) where the Cycles and OSL paths trace exact shadow
rays. EEVEE has no light node trees: the materials carry the light's term-matching factor instead
(nodes/bsdf.py, `compensate`), which is exact for one light; a scene with more lights is refused.
EEVEE has no object-index pass either: pixels are labelled with the reference's own ray cast.
"""

from __future__ import annotations

import time

import bpy

from ..addon import build
from ..addon.build import BuildSpec, Materials
from ..core import reference
from ..core.scene import Scene
from .film import post_process
from .passes import configure_emission_path, render_passes
from .registry import eevee_limits, refuse
from .result import Result


def engine_id() -> str:
    """EEVEE's engine name: BLENDER_EEVEE since Blender 4.2's EEVEE Next became the only one in 5.0."""
    engines = {item.identifier for item in bpy.types.RenderSettings.bl_rna.properties["engine"].enum_items}
    return "BLENDER_EEVEE_NEXT" if "BLENDER_EEVEE_NEXT" in engines else "BLENDER_EEVEE"


def render_eevee(desc: Scene, spp: int = 16):
    """Render `desc` in EEVEE with shadow maps (S16b) on the term-matched scene; one light."""
    refuse(eevee_limits(desc))
    start = time.perf_counter()
    scene = build.scratch_scene()
    coll = build.build_scene(desc, scene, BuildSpec(materials=Materials.BSDF, light_trees=False))
    configure_emission_path(scene)  # passes, EXR output, Standard view, transparent film
    scene.render.engine = engine_id()
    eevee = scene.eevee
    eevee.taa_render_samples = spp
    eevee.use_shadows = True
    eevee.light_threshold = 1.0e-6  # EEVEE culls a light where it falls below this: never, here
    for switch in ("use_fast_gi", "use_raytracing", "use_gtao"):  # direct light only, as the local model
        if hasattr(eevee, switch):
            setattr(eevee, switch, False)
    scene.render.filter_size = 0.0
    for obj in coll.objects:
        if obj.type == "LIGHT":
            obj.data.use_shadow = True
    built = time.perf_counter() - start
    passes, seconds = render_passes(scene, [], normalize=False)
    passes["index"] = reference.geometry(desc)["index"]
    rgba = post_process(passes.pop("rgba"), passes["Depth"], desc)
    record = {
        "engine": scene.render.engine,
        "samples": spp,
        "shadows": "shadow maps (S16b)",
        "blender": bpy.app.version_string,
    }
    return Result(rgba, desc, {"build": built, "render": seconds}, record, passes)
