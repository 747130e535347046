"""The reflection models' study (issue 14): each registered model on its term of every material of the
configuration's local preset (`rgb`: three spheres, one point light), rendered by the numpy reference and
by the node path (constant graphs), timed in the same rounds as the baseline, the numpy reference of the
preset itself (Lambert and Phong), so that each cost is a ratio to the baseline. A model whose Cycles
counterpart is exact there (Counterpart.is_exact: lambert, oren-nayar-cycles, beckmann and ggx at F0 = 1,
the toons) is also rendered by `cycles-matched` at one sample, lit by that term alone (then every lobe is exact);
the sample sits at the pixel centre and so lands on the local model: its time and its error, beside the
node path's.

Errors are against the numpy image of the same scene, one pixel in from every outline (both Blender paths
render tessellated spheres), and against the local model on the render's own points and normals (Blender's
passes), where tessellation drops out, away from grazing angles (`error`)."""

from __future__ import annotations

import functools

import numpy as np

from illumination_lab.core import metrics, reference, reflection
from illumination_lab.core.camera import frame
from illumination_lab.core.scene import Scene, with_setting
from illumination_lab.renderers.numeric import render_reference
from illumination_lab.renderers.registry import RENDERERS

from .config import SizePlan
from .study import Bench
from .timing import timed_together


def scene_with(b: Bench, size: int, name: str):
    """The local preset with model `name` on its term on every material (its parameters' defaults)."""
    model = reflection.MODELS[name]
    return with_setting(b.desc("local", size), "*", model.term, name)


def alone(desc, term: str):
    """`desc` lit by `term` alone: the other reflection term, ambient and k_i off. (With ambient on, a
    glossy lobe in cycles-matched picks up the neighbouring spheres' ambient emission along its one BSDF
    sample, light the local model has not: measured up to k_s I_a k_a = 0.14 on `rgb`.)"""
    d = desc.to_dict()
    for other in ("ambient", "intrinsic", *(t for t in reflection.TERMS if t != term)):
        d["options"][other] = False
    return Scene.from_dict(d)


def exact(desc, name: str) -> bool:
    """Whether model `name`'s counterpart is exact on every material of `desc`, on this Blender."""
    import bpy

    c = reflection.MODELS[name].counterpart
    return all(c.is_exact(m.params, bpy.app.version) for m in desc.materials.values())


def graph_size() -> int:
    """Nodes in the constant graphs of the scene the node path built last."""
    import bpy

    objects = bpy.data.scenes["IL Render"].objects
    return sum(len(o.active_material.node_tree.nodes) for o in objects if o.type == "MESH" and o.active_material)


GRAZING = 0.05  # N.V below which Cycles' bump map correction may lift a glossy closure's normal (below)


def error(result, ref, mask) -> dict:
    """Against the numpy image `ref` on `mask`, and against the local model on the render's own points and
    normals where N.V >= GRAZING: there Cycles leaves a glossy normal as the Normal pass has it (its
    ensure_valid_specular_reflection acts below N.V ~ 0.035 on 256-segment spheres;
    tests/support/cycles.py)."""
    m = metrics.errors(result.rgba, ref, mask)
    p = result.passes
    P, N = p["Position"].astype(float), p["Normal"].astype(float)
    own = reference.shade_passes(result.scene, P, N, p["index"])
    V = frame(result.scene.camera)[0] - P
    facing = np.sum(N * V, axis=-1) >= GRAZING * np.linalg.norm(V, axis=-1)
    o = metrics.errors(result.rgba, own, (p["index"] >= 0) & facing)
    return {"rmse": m["rmse"], "max_abs": m["max_abs"], "own_rmse": o["rmse"], "own_max_abs": o["max_abs"]}


def inside(desc):
    """Pixels one in from every outline of the numpy image's objects."""
    return metrics.away_from_edges(reference.geometry(desc)["index"], band=1)


def cost(timing, baseline: float) -> dict:
    return {
        "build_s": timing.build,
        "render_s": timing.render,
        "wall_s": timing.wall,
        "render_ratio": timing.render / baseline,
        "wall_ratio": timing.wall / baseline,
    }


def plan_models(b: Bench, plan: SizePlan) -> None:
    """A row per reflection model at the plan's size (the module docstring says what is measured)."""
    base = b.base(b.config.presets["local"], plan.size)
    nodes, matched = RENDERERS["nodes"].run, RENDERERS["cycles-matched"].run
    for name, model in reflection.MODELS.items():
        desc = scene_with(b, plan.size, name)
        fns = [functools.partial(render_reference, desc), functools.partial(nodes, desc)]
        lone = alone(desc, model.term) if exact(desc, name) else None
        if lone is not None:  # the model's term alone, so that its counterpart is the only lobe: exact
            fns.append(functools.partial(matched, lone, spp=1))
        fns[0]()  # warm-ups; the node path's graph counted before cycles-matched builds its own scene
        fns[1]()
        graph = graph_size()
        for fn in fns[2:]:
            fn()
        (ref, t_ref), (node, t_node), *counterpart = timed_together(fns, b.config.runs, None, base)
        row = {
            "model": name,
            "term": model.term,
            "title": model.title,
            "preset": b.config.presets["local"],
            "size": f"{plan.size}x{plan.size}",
            "runs": b.config.runs,
            "baseline_s": t_ref.baseline,
            "numpy_s": t_ref.wall,
            "numpy_ratio": t_ref.wall / t_ref.baseline,
            "nodes": {**cost(t_node, t_node.baseline), **error(node, ref.rgba, inside(desc)), "graph_nodes": graph},
            "exact": lone is not None,
            "cycles_matched": None,
        }
        if lone is not None:
            res, t = counterpart[0]
            errors = error(res, reference.render(lone), inside(lone))
            row["cycles_matched"] = {"spp": 1, "terms": model.term, **cost(t, t.baseline), **errors}
        b.models.append(row)
        m = row["cycles_matched"]
        print(
            f"  {name:<24} numpy {row['numpy_ratio']:5.2f}x  nodes {row['nodes']['render_ratio']:5.2f}x render, "
            f"{row['nodes']['wall_ratio']:5.2f}x wall, {graph} nodes, max error {row['nodes']['max_abs']:.1e}"
            f" ({row['nodes']['own_max_abs']:.1e} on its points)"
            + ("" if m is None else f"; cycles-matched {m['wall_ratio']:5.2f}x wall, {m['own_max_abs']:.1e} own"),
            flush=True,
        )
