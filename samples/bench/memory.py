"""The memory sweep: consecutive renders in a fresh process (this benchmark's entry point again, with
--memory-child), the RSS after each, and the data-blocks left behind."""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from illumination_lab.renderers.registry import RENDERERS

from .config import Config
from .cycles_plans import CYCLES_PATHS
from .scenes import scene, tessellated

SCRIPT = Path(__file__).resolve().parents[1] / "bench_render.py"  # what the child process runs
DATABLOCKS = ("objects", "meshes", "materials", "node_groups", "lights", "cameras", "collections", "images")


def rss_kib() -> dict[str, int]:
    """VmRSS and VmHWM (peak) of this process from /proc, in KiB; getrusage's peak where /proc is absent."""
    status = Path("/proc/self/status")
    if status.exists():
        fields = dict(line.split(":", 1) for line in status.read_text().splitlines() if ":" in line)
        return {k: int(fields[k].split()[0]) for k in ("VmRSS", "VmHWM")}
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // (1024 if sys.platform == "darwin" else 1)
    return {"VmRSS": peak, "VmHWM": peak}


def datablocks(bpy) -> dict[str, int]:
    return {k: len(getattr(bpy.data, k)) for k in DATABLOCKS}


def sweeps(size: int) -> dict[str, list[Callable]]:
    """The two sweeps' knobs, a render each: the node path over tessellations, Cycles over spp."""
    cycles = CYCLES_PATHS["cycles"]
    return {
        "nodes, segments 64/128/256": [
            lambda seg=seg: RENDERERS["nodes"].run(tessellated(scene("rgb", size), seg), spheres="tessellated")
            for seg in (64, 128, 256)
        ],
        "cycles, spp 1/2/4": [lambda spp=spp: cycles.render(scene("shadows", size), spp) for spp in (1, 2, 4)],
    }


def sweep(bpy, name: str, cycle: list[Callable], renders: int) -> dict:
    """`renders` consecutive renders going round `cycle`, with the RSS after each. Start once every knob
    has rendered once (one-time allocations done); end at the same knob."""
    first = min(len(cycle), renders) - 1
    last = first + (renders - 1 - first) // len(cycle) * len(cycle)
    before = rss_kib()["VmRSS"]
    rss, start = [], time.perf_counter()
    for k in range(renders):
        cycle[k % len(cycle)]()
        rss.append(rss_kib()["VmRSS"])
        if k == first:
            blocks0 = datablocks(bpy)
    peak = rss_kib()["VmHWM"]
    slope = float(np.polyfit(np.arange(len(rss)), rss, 1)[0]) if len(rss) > 1 else 0.0
    return {
        "sweep": name,
        "rss_before_kib": before,
        "start_render": first + 1,
        "end_render": last + 1,
        "rss_start_kib": rss[first],
        "rss_end_kib": rss[last],
        "rss_last_kib": rss[-1],
        "rss_max_kib": max(rss),
        "peak_hwm_kib": peak,
        "growth_pct": 100.0 * (rss[last] - rss[first]) / rss[first],
        "slope_kib_per_render": slope,
        "seconds": time.perf_counter() - start,
        "datablocks_start": blocks0,
        "datablocks_end": datablocks(bpy),
        "rss_kib": rss,
    }


def memory_child(renders: int, size: int) -> dict:
    """In a fresh process: `renders` consecutive renders of each of two sweeps, with the RSS after each."""
    import bpy

    out = {"renders": renders, "size": f"{size}x{size}", "sweeps": []}
    for name, cycle in sweeps(size).items():
        out["sweeps"].append(sweep(bpy, name, cycle, renders))
    return out


def memory(config: Config) -> dict:
    """Run memory_child in a fresh process and read its JSON line."""
    import bpy

    args = ["--memory-child", "--memory-renders", str(config.memory_renders), "--memory-size", str(config.memory_size)]
    if bpy.app.binary_path:  # inside Blender: run Blender itself, headless
        cmd = [bpy.app.binary_path, "--background", "--factory-startup", "--python", str(SCRIPT), "--", *args]
    else:
        cmd = [sys.executable, str(SCRIPT), *args]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=3600)
    line = next((x for x in done.stdout.splitlines() if x.startswith("MEMORY ")), None)
    if done.returncode != 0 or line is None:
        tail = " | ".join((done.stderr or done.stdout).strip().splitlines()[-5:])
        raise RuntimeError(f"the memory sweep failed (exit {done.returncode}): {tail}")
    return json.loads(line[len("MEMORY ") :])
