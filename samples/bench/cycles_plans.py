"""The three Cycles paths with the settings the add-on derives (what the registered renderers render):
against a converged render of the same path and against the local model; the spp search for the RMSE
targets where the plan says so, fixed spp points elsewhere, the renderer stopped by noise, and the denoiser
on top."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from illumination_lab.renderers.cycles_settings import WHITTED_CYCLES, derived_settings
from illumination_lab.renderers.registry import RENDERERS
from illumination_lab.renderers.result import Result

from .config import TARGETS, WHITTED_DEPTH, SizePlan
from .references import Converged, converge
from .study import Bench
from .timing import timed_together


@dataclass(frozen=True)
class CyclesPath:
    """One Cycles path as its renderer defines it: what the scene shows (depth, shadows, which rays see
    the ambient: nodes/bsdf.py Ambient) and the settings that define the path itself, on top of
    renderers.cycles_settings.derived_settings."""

    name: str
    preset_key: str
    depth: int  # bounces: the renderer's depth (cycles), 0 (matched), Whitted depth - 1 (cycles-whitted)
    shadows: bool
    ambient: str  # an Ambient value
    defines: dict = field(default_factory=dict)
    options: Callable[[int], dict] = lambda spp: {"spp": spp}

    def settings(self, desc, spp: int, seed: int = 0, denoise: bool = False) -> dict:
        return {**derived_settings(desc, self.depth, spp), **self.defines, "seed": seed, "use_denoising": denoise}

    def render(self, desc, spp: int, seed: int = 0, denoise: bool = False) -> Result:
        from illumination_lab.renderers.cycles import Ambient, render_cycles  # imports bpy

        settings = self.settings(desc, spp, seed, denoise)
        return render_cycles(desc, spp, self.depth, self.shadows, Ambient(self.ambient), settings=settings)


CYCLES_PATHS = {
    "cycles": CyclesPath("cycles", "shadows", 4, True, "occluded", options=lambda spp: {"spp": spp, "depth": 4}),
    "cycles-matched": CyclesPath("cycles-matched", "shadows", 0, False, "local"),
    "cycles-whitted": CyclesPath(  # what render_cycles_whitted adds to derived_settings: S18 itself
        "cycles-whitted",
        "whitted",
        WHITTED_DEPTH - 1,
        True,
        "traced",
        WHITTED_CYCLES,
        options=lambda spp: {"spp": spp, "depth": WHITTED_DEPTH},
    ),
}


class Series:
    """One Cycles path at one plan's size: its converged image, its local reference, and its points, each
    timed in turn with the baseline."""

    def __init__(self, b: Bench, plan: SizePlan, name: str):
        self.b, self.plan, self.name, self.cp = b, plan, name, CYCLES_PATHS[name]
        self.preset = b.config.presets[self.cp.preset_key]
        self.desc = b.desc(self.cp.preset_key, plan.size)
        self.conv: Converged | None = None

    def run(self, spp: int, seed: int = 0, denoise: bool = False) -> Result:
        return self.cp.render(self.desc, spp, seed, denoise)

    def check_settings(self) -> None:
        """Warm up with the registered renderer itself, and check that the settings are exactly its own."""
        shipped = RENDERERS[self.name].run(self.desc, **self.cp.options(1))
        mine = self.cp.settings(self.desc, 1)
        drift = {k: (v, shipped.settings.get(k)) for k, v in mine.items() if shipped.settings.get(k) != v}
        if drift:
            raise RuntimeError(f"{self.name}: the bench's derived settings differ from the renderer's: {drift}")

    def converge(self) -> None:
        """The converged image and the local reference."""
        spp, size = self.plan.converged[self.name], self.plan.size

        def half(seed: int) -> Result:  # rendered here unless a cluster rendered it (cluster.prefetch)
            return self.b.refs.half(self.name, "derived", size, spp, seed) or self.run(spp, seed)

        self.conv = self.b.refs.add(self.name, "derived", size, converge(half, spp))
        if self.name == "cycles-whitted":
            self.local_ref, self.local_name = self.b.whitted(self.plan).rgba, "numpy Whitted, converged"
        else:
            self.local_ref, self.local_name = None, "local model" + (" + shadow rays" if self.cp.shadows else "")
        self.base = self.b.base(self.preset, self.plan.size)

    def point(self, spp: int, denoise: bool = False) -> dict:
        """The point at `spp` (with the denoiser on where asked), timed in turn with the baseline."""
        run = lambda: self.run(spp, 0, denoise)  # noqa: E731
        ((res, t),) = timed_together([run], self.b.config.runs, self.b.profiler, self.base)
        c = self.conv
        curve = f"{self.name} (derived{', OIDN' if denoise else ''})"
        ref_name = f"{self.name} derived, 2 x {c.spp} spp (seeds 1, 2)"
        extra = {"spp": spp, "settings": "derived", "denoise": denoise}
        p = self.b.add(self.name, curve, self.preset, self.plan.size, res, t, c.rgba, ref_name, None, c.noise, **extra)
        p["local_reference"] = self.local_name
        self.b.local_error(p, res.rgba, self.preset, self.plan.size, self.cp.shadows, band=2, ref=self.local_ref)
        return p

    def search(self) -> None:
        """Double the samples until the smallest target is passed, or the budget is spent."""
        spp = 1
        while spp <= self.b.config.max_spp:
            p = self.point(spp)
            p["tte_series"] = True
            if p["rmse"] < min(TARGETS) or 2.0 * p["wall_s"] > self.b.config.max_point_seconds:
                break
            spp *= 2

    def stopped_by_noise(self, target: float) -> dict:
        """The renderer as it ships, stopped by noise at RMSE `target` (renderers/cycles.py until_noise),
        timed like the other points, against the converged image, with the bias of its mean over
        the covered pixels in standard errors (its own noise and the converged image's)."""
        options = {k: v for k, v in self.cp.options(1).items() if k != "spp"}
        run = lambda: RENDERERS[self.name].run(self.desc, rmse=target, **options)  # noqa: E731
        run()  # warm-up
        ((res, t),) = timed_together([run], self.b.config.runs, self.b.profiler, self.base)
        c, s = self.conv, res.settings["sampling"]
        curve, ref_name = f"{self.name} (stopped by noise)", f"{self.name} derived, 2 x {c.spp} spp (seeds 1, 2)"
        extra = {"settings": "stopped by noise", "rmse_target": target, "spp": round(s["samples_mean"], 1)}
        p = self.b.add(self.name, curve, self.preset, self.plan.size, res, t, c.rgba, ref_name, None, c.noise, **extra)
        p["rmse_estimate"], p["rounds"] = s["rmse_estimate"], len(s["rounds"])
        covered = c.rgba[..., 3] > 0
        bias = float((res.rgba[..., :3] - c.rgba[..., :3]).mean(-1)[covered].mean())
        p["bias"], p["bias_se"] = bias, bias / (math.hypot(s["rmse_estimate"], c.noise) / math.sqrt(covered.sum()))
        p["local_reference"] = self.local_name
        self.b.local_error(p, res.rgba, self.preset, self.plan.size, self.cp.shadows, band=2, ref=self.local_ref)
        return p


def plan_cycles(b: Bench, plan: SizePlan, name: str) -> None:
    """The Cycles path `name` at the plan's size (this module's docstring says what is measured)."""
    series = Series(b, plan, name)
    series.check_settings()
    series.converge()
    series.run(1)  # warm-up of this series
    if plan.tte:
        series.search()
        series.stopped_by_noise(TARGETS[0])
    else:
        for spp in plan.spp:
            series.point(spp)
    for spp in plan.denoise_spp:
        series.point(spp, denoise=True)
