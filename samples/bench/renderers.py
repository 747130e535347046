"""Time to error, renderer against renderer (issue 25): Cycles (`cycles`) and Mitsuba 3 (`mitsuba`), both
path tracers, each stopped by noise at RMSE `Config.renderer_rmse` (0.01) on the `shadows` and `whitted`
presets, at the time-to-error size: the time and the samples each takes, and Mitsuba's over Cycles', timed
in the same rounds.

Each is unbiased against its own expectation: each stops where its own estimate of its error, rmse(a, b) / 2
of two independent halves (renderers/cycles.py until_noise, the same in renderers/mitsuba.py), reaches the
target, so neither is measured against the other: their images differ by design where the models' Cycles
counterparts are the closest lobes, not their BRDFs (the renderers sheet, docs/mitsuba.md). Where Mitsuba is
not installed (an optional extra) the study is skipped with one line.
"""

from __future__ import annotations

import functools

from illumination_lab.renderers.registry import RENDERERS, mitsuba_missing

from .config import SizePlan
from .study import Bench
from .timing import timed_together

PAIR = ("cycles", "mitsuba")  # the first is the ratios' denominator
KEYS = ("shadows", "whitted")  # the configuration's presets: shadows and bounces; mirror and glass
DEPTH = 4  # the bounces of both: `cycles`' default


def missing() -> str | None:
    """Why the study cannot run here, in one line, or None."""
    if PAIR[1] not in RENDERERS:
        return f"no renderer `{PAIR[1]}` is registered"
    return mitsuba_missing()


def side(res, t) -> dict:
    """One renderer's numbers: its median times, the samples and the estimate its stop reached."""
    s = res.settings["sampling"]
    return {
        "wall_s": t.wall,
        "render_s": t.render,
        "wall_ratio": t.wall / t.baseline,
        "spp": s["samples_mean"],  # a covered pixel's
        "rmse_estimate": s["rmse_estimate"],
        "reached": s["reached"],
        "rounds": len(s["rounds"]),
        "engine": res.settings.get("variant") or res.settings.get("engine"),
    }


def row(preset: str, size: int, target: float, sides: dict) -> dict:
    """A preset's row: each renderer's numbers and the second's over the first's (time, samples, time a
    sample)."""
    a, b = (sides[name] for name in PAIR)
    return {
        "preset": preset,
        "size": f"{size}x{size}",
        "target_rmse": target,
        "depth": DEPTH,
        **sides,
        "time_ratio": b["wall_s"] / a["wall_s"],
        "spp_ratio": b["spp"] / a["spp"],
        "per_sample_ratio": (b["wall_s"] / b["spp"]) / (a["wall_s"] / a["spp"]),
    }


def plan_renderers(b: Bench, plan: SizePlan) -> None:
    """Both renderers on each preset of KEYS at the time-to-error size (the module docstring says how)."""
    if not plan.tte:
        return
    reason, size = missing(), plan.size
    if reason:
        b.skipped.append({"path": "renderers", "size": f"{size}x{size}", "reason": reason})
        print(f"  renderers: not measured ({reason})", flush=True)
        return
    target = b.config.renderer_rmse
    for key in KEYS:
        preset, desc = b.config.presets[key], b.desc(key, size)
        refused = [f"{name}: {why}" for name in PAIR if (why := RENDERERS[name].cannot_render(desc))]
        if refused:
            note = f"{preset}: {'; '.join(refused)}"
            b.skipped.append({"path": "renderers", "size": f"{size}x{size}", "reason": note})
            print(f"  renderers: not measured ({note})", flush=True)
            continue
        runs = [functools.partial(RENDERERS[name].run, desc, rmse=target, depth=DEPTH) for name in PAIR]
        for run in runs:  # warm-up: Dr.Jit compiles a kernel per round's sample count, Cycles loads its own
            run()
        timings = timed_together(runs, b.config.renderer_runs, None, b.base(preset, size))
        sides = {name: side(res, t) for name, (res, t) in zip(PAIR, timings, strict=True)}
        r = row(preset, size, target, sides)
        b.renderers.append(r)
        print(
            f"  renderers {preset:<8} {size:>4}px to RMSE {target:g}: "
            + ", ".join(f"{n} {r[n]['wall_s']:.2f} s {r[n]['spp']:.0f} spp" for n in PAIR)
            + f"; {PAIR[1]} / {PAIR[0]}: time {r['time_ratio']:.2f}, samples {r['spp_ratio']:.2f}",
            flush=True,
        )
