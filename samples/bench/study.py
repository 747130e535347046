"""One run's state: the points measured so far, and how a point is recorded (its medians, its ratio to
the numpy reference timed with it, its error against its reference)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from illumination_lab.core import metrics
from illumination_lab.renderers.numeric import render_reference
from illumination_lab.renderers.result import Result

from .config import KNOBS, Config, SizePlan
from .profiling import Profiler
from .references import Converged, References, less_noise
from .scenes import scene
from .timing import Timing


@dataclass
class Bench:
    """One run: its configuration, the points measured so far, the paths skipped, the baseline times,
    and the reference images (`refs`)."""

    config: Config
    profiler: Profiler
    points: list[dict] = field(default_factory=list)
    skipped: list[dict] = field(default_factory=list)
    baseline: dict = field(default_factory=dict)  # (preset, size) -> numpy reference wall time
    models: list[dict] = field(default_factory=list)  # the reflection models' rows (models.plan_models)
    live: list[dict] = field(default_factory=list)  # a row per kind of edit (live.plan_live)
    command_line: list[dict] = field(default_factory=list)  # render.py and a sweep (live.plan_command_line)
    renderers: list[dict] = field(default_factory=list)  # Mitsuba against Cycles (renderers.plan_renderers)
    refs: References = field(default_factory=References)

    def desc(self, key: str, size: int):
        """The scene of the configuration's preset `key` ("local", "shadows", "whitted")."""
        return scene(self.config.presets[key], size)

    def base(self, preset: str, size: int) -> Callable:
        """The baseline run for a point of `preset` at `size`: the numpy reference of the same image."""
        desc = scene(preset, size)
        return lambda: render_reference(desc)

    def whitted(self, plan: SizePlan) -> Converged:
        """The numpy Whitted tracer's converged image at the plan's size."""
        return self.refs.whitted(self.config.presets["whitted"], plan.size, plan.converged["whitted"])

    def add(
        self, path, curve, preset, size, result: Result, timing: Timing, ref, ref_name, mask=None, noise=None, **extra
    ):
        """One measured point: its medians, its ratio to the baseline, its error against `ref`."""
        m = metrics.errors(result.rgba, ref, mask)
        rmse = less_noise(m["rmse"], noise)
        base = timing.baseline if timing.baseline is not None else self.baseline[(preset, size)]
        point = {
            "path": path,
            "curve": curve,
            "preset": preset,
            "size": f"{size}x{size}",
            "pixels": size * size,
            "runs": timing.runs,
            "build_s": timing.build,
            "render_s": timing.render,
            "wall_s": timing.wall,
            "wall_min_s": min(timing.wall_runs),
            "wall_max_s": max(timing.wall_runs),
            "baseline_s": base,  # the numpy reference, timed in turn with this point's runs
            "wall_ratio": timing.wall / base,
            "render_ratio": timing.render / base,
            "reference": ref_name,
            "ref_noise": noise,
            "rmse_raw": m["rmse"],
            "rmse": rmse,
            "max_abs": m["max_abs"],
            "psnr": m["psnr"] if math.isfinite(m["psnr"]) else None,
            "error_pixels": m["pixels"],
            "phases": timing.phases,
            **extra,
        }
        self.points.append(point)
        knobs = ", ".join(f"{k} {v}" for k, v in extra.items() if k in KNOBS and v not in (None, False))
        print(
            f"  {path:<20} {preset:<8} {size:>4}px {knobs:<38} build {timing.build:7.3f} s  render "
            f"{timing.render:7.3f} s  wall {timing.wall:7.3f} s ({point['wall_ratio']:6.2f}x ref)  "
            f"RMSE {rmse:.2e}",
            flush=True,
        )
        return point

    def local_error(self, point, rgba, preset, size, shadows, band, ref=None):
        """The point's error against the local model (or `ref`), `band` pixels away from every edge."""
        local, index = self.refs.local(preset, size, shadows)
        m = metrics.errors(rgba, local if ref is None else ref, metrics.away_from_edges(index, band=band))
        point["rmse_local"], point["max_abs_local"] = m["rmse"], m["max_abs"]
