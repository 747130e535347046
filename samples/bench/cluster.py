"""The benchmark's independent renders on a Dask cluster (--executor dask; docs/dask.md).

Most of the benchmark must stay in this one process: every point is a timing, interleaved with its
baseline on the same machine (timing.py), and the memory sweep is consecutive renders in one process on
purpose. What is independent of where it runs is the converged references (references.py): each Cycles
path's two seeded halves for both settings, and the numpy Whitted tracer's, at every size. Those go to
the cluster in one batch before the measuring starts; each comes back by its content key and is then
used where the plans would render it here. The pixels are the same (the renders are deterministic per
seed, whatever machine or thread count), so the report is the same, less the converged references' times.
"""

from __future__ import annotations

import hashlib
import json
import time

import numpy as np

from illumination_lab.core import whitted
from illumination_lab.renderers.result import Result
from illumination_lab.sheets import cells, executors

from .config import WHITTED_DEPTH, Config
from .cycles_plans import CYCLES_PATHS
from .scenes import scene
from .study import Bench

SEEDS = (1, 2)  # the converged images' halves (references.converge)


def halves(cfg: Config, paths: tuple[str, ...]) -> list[tuple]:
    """Every converged half the run will need: (path, settings, preset, size, spp, seed), as the plans ask for
    them (cycles_plans.Series.converge, References.whitted)."""
    out = []
    for plan in cfg.plans:
        here = [p for p in paths if plan.paths is None or p in plan.paths]
        for name in CYCLES_PATHS:
            if name in here and name in plan.converged:
                preset = cfg.presets[CYCLES_PATHS[name].preset_key]
                out += [(name, "derived", preset, plan.size, plan.converged[name], s) for s in SEEDS]
        if {"whitted", "cycles-whitted"} & set(here) and "whitted" in plan.converged:
            preset, spp = cfg.presets["whitted"], plan.converged["whitted"]
            out += [("whitted", "stratified", preset, plan.size, spp, s) for s in SEEDS]
    return out


def render_half(path: str, settings: str, preset: str, size: int, spp: int, seed: int) -> tuple[np.ndarray, float]:
    """On a worker: one converged half, rendered as the plans render it here; its pixels and seconds."""
    executors.log_work(f"bench reference {path} ({settings}) {preset} {size}x{size}, {spp} spp, seed {seed}")
    start = time.perf_counter()
    desc = scene(preset, size)
    if path == "whitted":
        rgba = whitted.render(desc, WHITTED_DEPTH, spp, "stratified", seed)[0]
    else:
        with cells.quiet():
            rgba = CYCLES_PATHS[path].render(desc, spp, seed).rgba
    return rgba, time.perf_counter() - start


def key(half: tuple) -> str:
    """The content key of a half: what it renders, and the add-on and Blender that render it."""
    text = json.dumps([*half, cells.code_version(), cells.blender_version()])
    return hashlib.sha256(text.encode()).hexdigest()


def prefetch(b: Bench, paths: tuple[str, ...], executor: executors.Dask) -> list[dict]:
    """Render every converged half on the cluster into b.refs.prefetched; the halves that were retried."""
    jobs = {key(h): h for h in halves(b.config, paths)}
    print(f"== converged references: {len(jobs)} renders on {executor.workers} Dask workers", flush=True)
    retried = []
    for k, value, retries in executor.map(render_half, jobs, "bench"):
        half = jobs[k]
        if isinstance(value, BaseException):
            raise RuntimeError(f"the converged half {half} failed on the cluster: {cells.one_line(value)}")
        rgba, seconds = value
        path, settings, _, size, spp, seed = half
        desc = scene(half[2], size)
        b.refs.prefetched[path, settings, size, spp, seed] = Result(rgba, desc, {"remote": seconds})
        if retries:
            retried.append({"half": list(half), "retries": retries})
        note = f" (retried: its worker died {retries}x)" if retries else ""
        print(f"  {path} ({settings}) {size}px {spp} spp seed {seed}: {seconds:.2f} s{note}", flush=True)
    return retried
