"""The three Cycles paths, each with the settings the add-on derives and with Cycles' defaults: against a
converged render of the same path and settings, against the path as shipped (derived), and against the
local model; the spp search for the RMSE targets where the plan says so, fixed spp points elsewhere, and
the denoiser on top."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from illumination_lab.core import metrics
from illumination_lab.renderers.cycles_settings import WHITTED_CYCLES, cycles_defaults, derived_settings
from illumination_lab.renderers.registry import RENDERERS
from illumination_lab.renderers.result import Result

from .config import TARGETS, WHITTED_DEPTH, SizePlan
from .references import Converged, converge, less_noise
from .study import Bench
from .timing import timed_together

KINDS = ("derived", "defaults")  # the two settings every Cycles point is rendered with


@dataclass(frozen=True)
class CyclesPath:
    """One Cycles path as its renderer defines it: what the scene shows (depth, shadows, which rays see
    the ambient: nodes/bsdf.py Ambient) and the settings that define the path itself; "derived" adds
    renderers.cycles_settings.derived_settings and "defaults" Blender's defaults
    (renderers.cycles_settings.cycles_defaults) with only the total bounces set."""

    name: str
    preset_key: str
    depth: int  # bounces: the renderer's depth (cycles), 0 (matched), Whitted depth - 1 (cycles-whitted)
    shadows: bool
    ambient: str  # an Ambient value
    defines: dict = field(default_factory=dict)
    options: Callable[[int], dict] = lambda spp: {"spp": spp}

    def settings(self, desc, kind: str, spp: int, seed: int = 0, denoise: bool = False) -> dict:

        if kind == "derived":
            base = derived_settings(desc, self.depth, spp)
        else:
            base = {**cycles_defaults(spp), "max_bounces": self.depth}
        return {**base, **self.defines, "seed": seed, "use_denoising": denoise}

    def render(self, desc, kind: str, spp: int, seed: int = 0, denoise: bool = False) -> Result:
        from illumination_lab.renderers.cycles import Ambient, render_cycles  # imports bpy

        settings = self.settings(desc, kind, spp, seed, denoise)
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
    """One Cycles path at one plan's size: its converged images, its local reference, and its points,
    each timed in turn with the others of its round and the baseline."""

    def __init__(self, b: Bench, plan: SizePlan, name: str):
        self.b, self.plan, self.name, self.cp = b, plan, name, CYCLES_PATHS[name]
        self.preset = b.config.presets[self.cp.preset_key]
        self.desc = b.desc(self.cp.preset_key, plan.size)
        self.conv: dict[str, Converged] = {}

    def run(self, kind: str, spp: int, seed: int = 0, denoise: bool = False) -> Result:
        return self.cp.render(self.desc, kind, spp, seed, denoise)

    def check_settings(self) -> None:
        """Warm up with the registered renderer itself, and check that "derived" is exactly what it renders."""
        shipped = RENDERERS[self.name].run(self.desc, **self.cp.options(1))
        mine = self.cp.settings(self.desc, "derived", 1)
        drift = {k: (v, shipped.settings.get(k)) for k, v in mine.items() if shipped.settings.get(k) != v}
        if drift:
            raise RuntimeError(f"{self.name}: the bench's derived settings differ from the renderer's: {drift}")

    def converge(self) -> None:
        """Both kinds' converged images (and their difference, a bias), and the local reference."""
        spp, size = self.plan.converged[self.name], self.plan.size
        self.conv = {
            kind: converge(
                lambda seed, k=kind: self.b.refs.half(self.name, k, size, spp, seed) or self.run(k, spp, seed), spp
            )
            for kind in KINDS
        }
        bias = metrics.errors(self.conv["derived"].rgba, self.conv["defaults"].rgba)["rmse"]
        for kind, c in self.conv.items():
            self.b.refs.add(self.name, kind, self.plan.size, c, bias if kind == "defaults" else None)
        if self.name == "cycles-whitted":
            self.local_ref, self.local_name = self.b.whitted(self.plan).rgba, "numpy Whitted, converged"
        else:
            self.local_ref, self.local_name = None, "local model" + (" + shadow rays" if self.cp.shadows else "")
        self.base = self.b.base(self.preset, self.plan.size)

    def points(self, jobs: list[tuple[str, bool]], spp: int) -> list[dict]:
        """(settings kind, denoiser) jobs at `spp`, timed in turn with each other and the baseline."""
        fns = [lambda k=k, d=d: self.run(k, spp, 0, d) for k, d in jobs]
        timings = timed_together(fns, self.b.config.runs, self.b.profiler, self.base)
        return [self.point(*job, spp, res, t) for job, (res, t) in zip(jobs, timings, strict=True)]

    def point(self, kind: str, denoise: bool, spp: int, res: Result, t) -> dict:
        c, shipped = self.conv[kind], self.conv["derived"]
        curve = f"{self.name} ({kind}{', OIDN' if denoise else ''})"
        ref_name = f"{self.name} {kind}, 2 x {c.spp} spp (seeds 1, 2)"
        extra = {"spp": spp, "settings": kind, "denoise": denoise}
        p = self.b.add(self.name, curve, self.preset, self.plan.size, res, t, c.rgba, ref_name, None, c.noise, **extra)
        p["rmse_vs_shipped"] = less_noise(metrics.errors(res.rgba, shipped.rgba)["rmse"], shipped.noise)
        p["local_reference"] = self.local_name
        self.b.local_error(p, res.rgba, self.preset, self.plan.size, self.cp.shadows, band=2, ref=self.local_ref)
        return p

    def search(self) -> None:
        """Double the samples until each kind passes the smallest target, or the budget is spent."""
        searching, spp = list(KINDS), 1
        while searching and spp <= self.b.config.max_spp:
            done = self.points([(k, False) for k in searching], spp)
            for p in done:
                p["tte_series"] = True
                if p["rmse"] < min(TARGETS):
                    searching.remove(p["settings"])
            if any(2.0 * p["wall_s"] > self.b.config.max_point_seconds for p in done):
                break  # in lockstep: both kinds end on the same points, timed in the same rounds
            spp *= 2

    def stopped_by_noise(self, target: float) -> dict:
        """The renderer as it ships, stopped by noise at RMSE `target` (renderers/cycles.py until_noise),
        timed like the other points, against the derived converged image, with the bias of its mean over
        the covered pixels in standard errors (its own noise and the converged image's)."""
        options = {k: v for k, v in self.cp.options(1).items() if k != "spp"}
        run = lambda: RENDERERS[self.name].run(self.desc, rmse=target, **options)  # noqa: E731
        run()  # warm-up
        ((res, t),) = timed_together([run], self.b.config.runs, self.b.profiler, self.base)
        c, s = self.conv["derived"], res.settings["sampling"]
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
    for kind in KINDS:
        series.run(kind, 1)  # warm-up of this series
    if plan.tte:
        series.search()
        series.stopped_by_noise(TARGETS[0])
    else:
        for spp in plan.spp:
            series.points([(k, False) for k in KINDS], spp)
    for spp in plan.denoise_spp:
        series.points([(k, True) for k in KINDS], spp)
