"""The report: its shape (bench.json), the machine it ran on, the issue's targets as measured, and every
output written from it (bench.json, points.csv, error_vs_time.png, bench.md)."""

from __future__ import annotations

import csv
import importlib.metadata
import json
import os
import platform
import subprocess
from pathlib import Path

import numpy as np

import lab

from . import markdown, plot, time_to_error
from .config import TARGETS, Config
from .live import TARGET_S
from .study import Bench

CSV_FIELDS = (
    "path", "curve", "preset", "size", "segments", "spheres", "spp", "settings", "denoise", "depth", "engine", "graphs",
    "runs",
    "build_s", "render_s", "wall_s", "wall_min_s", "wall_max_s", "baseline_s", "wall_ratio", "render_ratio",
    "reference", "ref_noise", "rmse_raw", "rmse", "max_abs", "psnr", "local_reference",
    "rmse_local", "max_abs_local",
)  # fmt: skip


def load_average() -> list[float] | None:
    return list(os.getloadavg()) if hasattr(os, "getloadavg") else None


def new(command: str, cfg: Config, b: Bench, load_start: list[float] | None) -> dict:
    """The report of a run about to start; its lists fill as the plans measure."""
    return {
        "command": command,
        "config": {
            "name": cfg.name,
            "runs": cfg.runs,
            "max_spp": cfg.max_spp,
            "max_point_seconds": cfg.max_point_seconds,
            "plans": [p.__dict__ for p in cfg.plans],
            "presets": cfg.presets,
        },
        "machine": machine(),
        "load_average_start": load_start,
        "points": b.points,
        "converged": b.refs.converged,
        "skipped": b.skipped,
        "models": b.models,
        "live": b.live,
        "command_line": b.command_line,
        "renderers": b.renderers,
        "memory": None,
    }


def versions() -> dict[str, str | None]:
    import bpy

    out = {"python": platform.python_version(), "blender": bpy.app.version_string, "numpy": np.__version__}
    for dist in ("OpenImageIO", "matplotlib"):
        try:
            out[dist] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            out[dist] = None
    return out


def machine() -> dict:
    cpu = platform.processor() or platform.machine()
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        names = [x.split(":", 1)[1].strip() for x in cpuinfo.read_text().splitlines() if x.startswith("model name")]
        cpu = names[0] if names else cpu
    commit = subprocess.run(
        ["git", "-C", str(lab.ROOT), "rev-parse", "--short", "HEAD"], capture_output=True, text=True
    )
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "os": f"{platform.system()} {platform.release()}",
        "load_average": load_average(),
        "versions": versions(),
        "commit": commit.stdout.strip() or None,
    }


def verdict(target: str, value: float | None, met: bool | None, text: str) -> dict:
    return {
        "target": target,
        "value": value,
        "verdict": "unmeasured" if met is None else ("met" if met else "missed"),
        "text": text,
    }


def speed_targets(report: dict) -> list[dict]:
    """The shipped `cycles` stopped by noise at RMSE 0.01 on `shadows`: unbiased against its converged image."""
    out = []
    for r in report["time_to_error"]:
        stopped = r.get("stopped_by_noise")
        if r["path"] == "cycles" and r["target_rmse"] == TARGETS[0] and stopped is not None:
            unbiased = abs(stopped["bias_se"]) < 4.0 and stopped["rmse"] <= 1.1 * TARGETS[0]
            text = (
                f"cycles on `{r['preset']}` {r['size']} as shipped, stopped by noise at RMSE 0.01: "
                f"{markdown.stopped_cell(r)} (target: within 10 % of 0.01, bias within 4 standard errors)"
            )
            target = "the shipped renderer (stopped by noise) reaches RMSE 0.01 unbiased"
            out.append(verdict(target, stopped["rmse"], unbiased, text))
    return out


def node_targets(report: dict) -> list[dict]:
    largest = max((p["pixels"] for p in report["points"] if p["path"] == "nodes"), default=None)
    out = []
    for p in report["points"]:
        if (
            p["path"] == "nodes"
            and p["pixels"] == largest
            and p.get("graphs") == "constant"
            and p.get("spheres") == "analytic"
        ):
            text = (
                f"node render / numpy reference on `{p['preset']}` {p['size']} = {p['render_ratio']:.2f} "
                f"({p['render_s']:.3f} s / {p['baseline_s']:.3f} s; with scene build and EXR read "
                f"{p['wall_ratio']:.2f}; target <= 2)"
            )
            target = "node path render <= 2x the numpy reference at the largest size (512x512)"
            out.append(verdict(target, p["render_ratio"], p["render_ratio"] <= 2.0, text))
    return out


def memory_targets(report: dict) -> list[dict]:
    out = []
    for s in (report.get("memory") or {}).get("sweeps", []):
        text = (
            f"{s['sweep']}: RSS {s['rss_start_kib'] / 1024:.0f} -> {s['rss_end_kib'] / 1024:.0f} MiB over "
            f"{report['memory']['renders']} renders, {s['growth_pct']:+.1f} % (target < 5 %)"
        )
        out.append(verdict("memory growth over the sweep under 5 %", s["growth_pct"], s["growth_pct"] < 5.0, text))
    return out


def live_targets(report: dict) -> list[dict]:
    out = []
    for r in report.get("live") or []:
        if r["size"] == "512x512":
            text = (
                f"live edit `{r['edit']}` on `{r['preset']}` {r['size']}: {r['latency_s']:.3f} s to the frame, "
                f"{r['ratio']:.2f} x the one-shot build + render ({r['one_shot_s']:.3f} s; target <= {TARGET_S} s)"
            )
            target = f"the frame after a live edit in at most {TARGET_S} s at 512x512"
            out.append(verdict(target, r["latency_s"], r["latency_s"] <= TARGET_S, text))
    return out


def targets(report: dict) -> list[dict]:
    """The issues' targets, as measured (reported, never asserted)."""
    return speed_targets(report) + node_targets(report) + memory_targets(report) + live_targets(report)


def write_csv(points, path: Path) -> None:
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, CSV_FIELDS, extrasaction="ignore")
        w.writeheader()
        w.writerows(points)


def finish(report: dict, out: Path) -> None:
    """Derive the time-to-error rows and the target verdicts from the points; write every output."""
    report["time_to_error"] = time_to_error.rows(report["points"])
    report["targets"] = targets(report)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench.json").write_text(json.dumps(report, indent=1))
    write_csv(report["points"], out / "points.csv")
    plot.plot(report["points"], out / "error_vs_time.png")
    (out / "bench.md").write_text(markdown.markdown(report))
    (out / "bench.partial.json").unlink(missing_ok=True)
    print("\n" + "\n".join(f"{t['verdict']}: {t['text']}" for t in report["targets"]))
    print(f"\nwrote {out}/bench.md, bench.json, points.csv, error_vs_time.png")
