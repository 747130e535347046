"""A plan per render path: what it renders, warmed up and timed, and the reference each point's error is
taken against (docs/bench.md, "References"). The Cycles paths' plan is in cycles_plans."""

from __future__ import annotations

import functools
import time
from collections.abc import Callable

from illumination_lab.core import metrics, reference
from illumination_lab.renderers.numeric import render_reference, render_whitted
from illumination_lab.renderers.registry import RENDERERS
from illumination_lab.renderers.result import Result

from .config import WHITTED_DEPTH, SizePlan
from .cycles_plans import CYCLES_PATHS, plan_cycles
from .live import plan_command_line, plan_live
from .models import plan_models
from .references import Converged, converge
from .renderers import plan_renderers
from .scenes import scene, tessellated
from .study import Bench
from .timing import timed


def plan_reference(b: Bench, plan: SizePlan) -> None:
    """The baseline: the vectorised numpy reference of every preset, and with S16's shadow rays."""
    for preset in dict.fromkeys(b.config.presets.values()):
        desc = scene(preset, plan.size)
        render_reference(desc)  # warm-up
        res, t = timed(lambda desc=desc: render_reference(desc), b.config.runs, None)
        b.baseline[(preset, plan.size)] = t.wall
        b.add("reference", "reference", preset, plan.size, res, t, res.rgba, "itself (the baseline)")
        if preset == b.config.presets["shadows"]:

            def shadowed(desc=desc):
                start = time.perf_counter()
                rgba = reference.render(desc, shadows=True)
                return Result(rgba, desc, {"build": 0.0, "render": time.perf_counter() - start})

            shadowed()
            res, t = timed(shadowed, b.config.runs, None, b.base(preset, plan.size))
            b.add("reference", "reference + shadow rays", preset, plan.size, res, t, res.rgba, "itself")


def against_local(
    b: Bench,
    plan: SizePlan,
    path: str,
    curve: str,
    key: str,
    run: Callable,
    *,
    desc=None,
    shadows=False,
    profile=True,
    **knobs,
) -> None:
    """run(desc) warmed up and timed against the numpy local model of the configuration's preset `key`
    (`desc`: that preset's scene unless given; `shadows`: with S16's shadow rays), one pixel in from every
    outline: tessellated outlines sit inside it."""
    preset = b.config.presets[key]
    desc = b.desc(key, plan.size) if desc is None else desc
    run(desc)  # warm-up
    res, t = timed(lambda: run(desc), b.config.runs, b.profiler if profile else None, b.base(preset, plan.size))
    ref, index = b.refs.local(preset, plan.size, shadows)
    mask = metrics.away_from_edges(index, band=1)
    name = "numpy reference + shadow rays" if shadows else "numpy reference (analytic)"
    p = b.add(path, curve, preset, plan.size, res, t, ref, name, mask, **knobs)
    p["rmse_local"], p["max_abs_local"] = p["rmse"], p["max_abs"]  # its reference is the local model


def plan_nodes(b: Bench, plan: SizePlan) -> None:
    """The node path (constant graphs, the `nodes` renderer) against the analytic reference: the shipped
    analytic spheres on each local preset and through the live groups, and the tessellated option's
    sweep over segments."""
    nodes = RENDERERS["nodes"].run
    local, shadows = b.config.presets["local"], b.config.presets["shadows"]
    meshes = functools.partial(nodes, spheres="tessellated")
    for seg in b.config.tessellations:
        desc = tessellated(b.desc("local", plan.size), seg)
        curve = f"nodes ({local}, tessellation)"
        knobs = {"segments": seg, "spheres": "tessellated", "graphs": "constant"}
        against_local(b, plan, "nodes", curve, "local", meshes, desc=desc, **knobs)
    exact = {"spheres": "analytic", "graphs": "constant"}
    against_local(b, plan, "nodes", f"nodes ({local})", "local", nodes, **exact)
    live = f"nodes ({local}, live groups)"
    run_live = functools.partial(nodes, graphs="live")
    against_local(b, plan, "nodes", live, "local", run_live, **{**exact, "graphs": "live"})
    against_local(b, plan, "nodes", f"nodes ({shadows})", "shadows", nodes, **exact)


def plan_local_shadow(b: Bench, plan: SizePlan) -> None:
    """The local model with OSL shadow rays (a child process per render) against the numpy shadow rays."""
    name = "cycles-local-shadow"
    against_local(b, plan, name, name, "shadows", RENDERERS[name].run, shadows=True, profile=False, engine="OSL")


def plan_projected(b: Bench, plan: SizePlan) -> None:
    """Planar projected shadows (S16a) against the numpy shadow rays: it shades only the ground."""
    name = "projected-shadow"
    against_local(b, plan, name, name, "shadows", RENDERERS[name].run, shadows=True)


def plan_mitsuba_direct(b: Bench, plan: SizePlan) -> None:
    """Mitsuba 3's local terms (an optional extra, docs/mitsuba.md) against the numpy local model, where it
    is installed; else one line says why there is no row."""
    name = "mitsuba-direct"
    reason = RENDERERS[name].cannot_render(b.desc("local", plan.size))
    if reason:
        print(f"  {name}: no rows ({reason})")
        return
    against_local(b, plan, name, name, "local", RENDERERS[name].run, profile=False, engine="Mitsuba 3")


def plan_mitsuba(b: Bench, plan: SizePlan) -> None:
    """Mitsuba 3's path tracing (an optional extra, docs/mitsuba.md) of the shadows preset against its own
    converged image (`cycles`'s samples a half, seeds 1 and 2), at the Whitted tracer's sample counts, where
    it is installed; else one line says why there is no row."""
    name, preset = "mitsuba", b.config.presets["shadows"]
    desc = b.desc("shadows", plan.size)
    reason = RENDERERS[name].cannot_render(desc)
    if reason:
        print(f"  {name}: no rows ({reason})")
        return
    run = RENDERERS[name].run
    conv = converge(lambda seed: run(desc, spp=plan.converged["cycles"], seed=seed), plan.converged["cycles"])
    ref_name = f"mitsuba, 2 x {conv.spp} spp (seeds 1, 2)"
    for spp in plan.whitted_spp:
        res, t = timed(functools.partial(run, desc, spp=spp), b.config.runs, None, b.base(preset, plan.size))
        b.add(name, name, preset, plan.size, res, t, conv.rgba, ref_name, None, conv.noise, spp=spp, engine="Mitsuba 3")


def plan_whitted(b: Bench, plan: SizePlan) -> None:
    """S18's numpy tracer against its own converged multisampled image (stratified, seeds 1 and 2)."""
    conv = b.whitted(plan)
    preset = b.config.presets["whitted"]
    desc = b.desc("whitted", plan.size)
    render_whitted(desc, depth=WHITTED_DEPTH, spp=1)  # warm-up
    name = f"Whitted, 2 x {conv.spp} spp stratified (seeds 1, 2)"
    for spp in plan.whitted_spp:
        run = functools.partial(render_whitted, desc, depth=WHITTED_DEPTH, spp=spp)
        res, t = timed(run, b.config.runs, None, b.base(preset, plan.size))
        extra = {"spp": spp, "depth": WHITTED_DEPTH}
        b.add("whitted", "whitted (numpy)", preset, plan.size, res, t, conv.rgba, name, None, conv.noise, **extra)


def plan_eevee(b: Bench, plan: SizePlan) -> None:
    """EEVEE's shadow maps against its own render at plan.eevee_converged samples, and the shadow rays."""
    desc = b.desc("shadows", plan.size)
    preset = b.config.presets["shadows"]
    run = RENDERERS["eevee"].run
    start = time.perf_counter()
    try:  # the converged render is the warm-up too: EEVEE compiles its shaders on the first
        conv = run(desc, spp=plan.eevee_converged)
    except RuntimeError as err:  # no GPU context here: say so in every output instead of a number
        b.skipped.append({"path": "eevee", "size": f"{plan.size}x{plan.size}", "reason": str(err)})
        print(f"  eevee did not start: {err}", flush=True)
        return
    c = Converged(conv.rgba, None, plan.eevee_converged, 1, time.perf_counter() - start)
    b.refs.add("eevee", "as rendered", plan.size, c)
    for spp in plan.eevee_spp:
        res, t = timed(functools.partial(run, desc, spp=spp), b.config.runs, b.profiler, b.base(preset, plan.size))
        p = b.add("eevee", "eevee", preset, plan.size, res, t, c.rgba, f"eevee, {c.spp} spp", spp=spp, engine="EEVEE")
        p["local_reference"] = "local model + shadow rays"
        b.local_error(p, res.rgba, preset, plan.size, True, band=2)


PLANS: dict[str, Callable[[Bench, SizePlan], None]] = {
    "reference": plan_reference,
    "nodes": plan_nodes,
    "whitted": plan_whitted,
    **{name: functools.partial(plan_cycles, name=name) for name in CYCLES_PATHS},
    "cycles-local-shadow": plan_local_shadow,
    "projected-shadow": plan_projected,
    "eevee": plan_eevee,
    "mitsuba": plan_mitsuba,
    "mitsuba-direct": plan_mitsuba_direct,
    "models": plan_models,
    "live": plan_live,
    "command-line": plan_command_line,
    "renderers": plan_renderers,
}
