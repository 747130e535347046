"""bench.md: the run's tables, from the report alone (so that --replot writes it again)."""

from __future__ import annotations

import math
from collections.abc import Iterable

from .config import KNOBS
from .live import TARGET_S

PHASES = ["pre-sync", "sync", "scene update", "shaders", "kernels", "bvh", "sampling", "exr write"]
SETUP = ("pre-sync", "sync", "scene update", "shaders", "kernels", "bvh")  # a render's cost before sampling


def fmt(x, spec=".3g") -> str:
    if x is None:
        return "-"
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    return format(x, spec)


def line(cells: Iterable) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def table(header: list[str], rows: Iterable[Iterable]) -> list[str]:
    """A markdown table: the header, its rule, a line per row."""
    return [line(header), "|" + "---|" * len(header), *(line(r) for r in rows)]


def section(title: str, *intro: str) -> list[str]:
    """A section's heading and its introduction, each paragraph followed by a blank line."""
    return ["", f"## {title}", "", *(x for p in intro for x in (p, ""))]


def tte_cell(c: dict) -> str:
    if c["seconds"] is None:
        return f"not reached by {c['bracket'][-1] if c['bracket'] else '-'} spp"
    if c["extrapolated"]:
        return f"~{c['spp']:.0f} spp, ~{c['seconds']:.2f} s (extrapolated past {c['bracket'][-1]} spp)"
    return f"{c['spp']:.0f} spp, {c['seconds']:.2f} s"


def header(report: dict) -> list[str]:
    m, cfg = report["machine"], report["config"]
    v = m["versions"]
    load0, load1 = report["load_average_start"], report["load_average_end"]
    return [
        f"# Benchmark: run time against error ({cfg['name']} mode)",
        "",
        f"Command: `{report['command']}`; {report['wall_seconds']:.0f} s in all.",
        f"Machine: {m['cpu']}, {m['cores']} cores, {m['os']}; load average {fmt(load0 and load0[0], '.2f')} at the "
        f"start, {fmt(load1 and load1[0], '.2f')} at the end (other jobs share it: read ratios, not seconds).",
        f"Versions: Blender {v['blender']} (bpy), Python {v['python']}, numpy {v['numpy']}, "
        f"OpenImageIO {v['OpenImageIO']}, matplotlib {v['matplotlib']}; commit {m['commit']}.",
        f"Each point: the median of {cfg['runs']} runs after a warm-up, in one process. Ratios are against the "
        "numpy reference of the same preset and size, timed in the same run.",
        "",
        "## Targets",
        "",
        *(f"- {t['verdict']}: {t['text']}" for t in report["targets"]),
    ]


def node_row(p: dict) -> list:
    return [
        p["preset"],
        p["size"],
        f"{p['build_s']:.3f} s",
        f"{p['render_s']:.3f} s",
        f"{p['wall_s']:.3f} s",
        f"{p['baseline_s']:.3f} s",
        f"{p['render_ratio']:.2f}",
        f"{p['wall_ratio']:.2f}",
        fmt(p["rmse"], ".1e"),
        fmt(p["max_abs"], ".1e"),
    ]


def phases_row(p: dict) -> list:
    phases = [f"{p['phases'].get(k, 0.0):.3f}" for k in PHASES]
    return [p["preset"], p["size"], f"{p['build_s']:.3f}", *phases, f"{p['wall_s'] - p['build_s'] - p['render_s']:.3f}"]


def node_path(nodes: list[dict]) -> list[str]:
    """The node path as shipped (analytic spheres) against the numpy reference, and where its time goes."""
    shipped = [p for p in nodes if p.get("spheres") == "analytic"]
    header = ["preset", "size", "scene build", "node render", "wall (build + render + EXR read)", "numpy reference"]
    header += ["render / reference", "wall / reference", "RMSE", "max error"]
    lines = section("Node path against the numpy reference (analytic spheres, as shipped)") + table(
        header, map(node_row, shipped)
    )
    lines += ["", "Where the node path's time goes (median per run, from Cycles' own progress messages):", ""]
    return lines + table(["preset", "size", "scene build", *PHASES, "EXR read"], map(phases_row, shipped))


def tessellation_row(p: dict) -> list:
    return [
        p["size"],
        f"{p['segments']}x{p['segments'] // 2}",
        f"{p['build_s']:.3f} s",
        f"{p['render_s']:.3f} s",
        f"{p['render_ratio']:.2f}",
        f"{p['max_abs']:.1e}",
        f"{p['rmse']:.1e}",
    ]


def tessellation(nodes: list[dict]) -> list[str]:
    header = ["size", "segments x rings", "scene build", "render", "render / reference", "max error", "RMSE"]
    rows = [tessellation_row(p) for p in nodes if p["curve"].endswith("tessellation)")]
    return section("Tessellation (node path, preset `rgb`, one pixel in from every outline)") + table(header, rows)


def stopped_cell(r: dict) -> str:
    s = r.get("stopped_by_noise")
    if s is None:
        return "-"
    rounds = f"{s['rounds']} round{'s' if s['rounds'] != 1 else ''}"
    return (
        f"{s['wall_s']:.2f} s, {s['spp']:.0f} spp ({rounds}); RMSE {s['rmse']:.2e} (it said {s['rmse_estimate']:.2e});"
        f" bias {s['bias_se']:+.1f} standard errors"
    )


def tte_row(r: dict) -> list:
    return [r["path"], r["preset"], r["size"], r["target_rmse"], tte_cell(r["derived"]), stopped_cell(r)]


def time_to_error(report: dict) -> list[str]:
    title = "Time to error (Cycles paths)"
    intro = (
        "Errors against a converged render of the same path, its own noise removed in quadrature; samples"
        " doubled until below 0.005 or a point would pass"
        f" {report['config']['max_point_seconds']:.0f} s; time interpolated in log-log.",
    )
    header = ["path", "preset", "size", "RMSE target", "spp, time"]
    header.append("as shipped, stopped by noise at the target: time, samples, RMSE, bias")
    return section(title, *intro) + table(header, map(tte_row, report["time_to_error"]))


def renderer_cell(c: dict) -> str:
    reached = "" if c["reached"] else " (not reached)"
    return f"{c['wall_s']:.2f} s, {c['spp']:.0f} spp; it said {c['rmse_estimate']:.2e}{reached}"


def renderers(rows: list[dict]) -> list[str]:
    """Cycles and Mitsuba, each stopped by noise at the target (samples/bench/renderers.py)."""
    if not rows:
        return []
    intro = (
        f"`cycles` and `mitsuba`, both path tracers at depth {rows[0]['depth']}, each stopped by noise at the"
        " target: where its own estimate of its RMSE against its own expectation (two independent halves) reaches"
        " it, so each is unbiased and neither is measured against the other (their images differ by design where"
        " a model's Cycles counterpart is not its BRDF: the renderers sheet). Both timed in the same rounds.",
    )
    header = ["preset", "size", "RMSE target", "cycles: time, samples", "mitsuba: time, samples"]
    header += ["mitsuba / cycles: time", "samples", "time a sample"]
    ratios = ("time_ratio", "spp_ratio", "per_sample_ratio")
    out = [
        [r["preset"], r["size"], r["target_rmse"], *(renderer_cell(r[n]) for n in ("cycles", "mitsuba"))]
        + [f"{r[k]:.2f}" for k in ratios]
        for r in rows
    ]
    return section("Time to error, renderer against renderer", *intro) + table(header, out)


def profile_row(p: dict) -> list:
    return [
        p["path"],
        p["size"],
        p["spp"],
        f"{p['render_s']:.3f} s",
        f"{sum(p['phases'].get(k, 0.0) for k in SETUP):.3f} s",
        f"{p['phases'].get('sampling', 0.0):.3f} s",
        f"{1000 * p['phases'].get('sampling', 0.0) / p['spp']:.1f} ms",
        fmt(p["rmse"], ".2e"),
    ]


def cycles_profile(points: list[dict]) -> list[str]:
    """Where each Cycles path's time goes at the most samples its search reached: the cost of a sample."""
    last = {}
    for p in points:
        if p.get("tte_series") and p["spp"] >= last.get((p["path"], p["size"]), {"spp": 0})["spp"]:
            last[p["path"], p["size"]] = p
    intro = (
        "Where the time goes at the most samples the search reached (median per run, from Cycles' progress"
        " messages; set-up is sync, scene update, shaders, kernels and BVH):"
    )
    header = ["path", "size", "spp", "render", "set-up", "sampling", "per sample", "RMSE"]
    return ["", intro, "", *table(header, map(profile_row, last.values()))]


def converged_row(c: dict) -> list:
    return [
        c["path"],
        c["settings"],
        c["size"],
        f"{c['halves']} x {c['spp']}",
        fmt(c["noise_rmse"], ".1e"),
        f"{c['seconds']:.1f} s",
    ]


def converged(rows: list[dict]) -> list[str]:
    header = ["path", "settings", "size", "samples", "noise of the reference (RMSE)"]
    return section("Converged references") + table([*header, "time"], map(converged_row, rows))


def memory_row(s: dict) -> list[str]:
    db = ", ".join(
        f"{k} {s['datablocks_start'][k]}->{s['datablocks_end'][k]}"
        for k in s["datablocks_end"]
        if s["datablocks_start"][k] != s["datablocks_end"][k]
    )
    return [
        s["sweep"],
        f"{s['rss_before_kib'] / 1024:.0f} MiB",
        f"{s['rss_start_kib'] / 1024:.0f} MiB (render {s['start_render']})",
        f"{s['rss_end_kib'] / 1024:.0f} MiB (render {s['end_render']})",
        f"{s['rss_last_kib'] / 1024:.0f} MiB",
        f"{s['peak_hwm_kib'] / 1024:.0f} MiB",
        f"{s['growth_pct']:+.1f} %",
        f"{s['slope_kib_per_render']:+.0f} KiB",
        db or "unchanged",
    ]


def memory(mem: dict | None) -> list[str]:
    if not mem:
        return []
    title = f"Memory: {mem['renders']} consecutive renders per sweep at {mem['size']}, one fresh process"
    intro = "Start: after the first round of the sweep's knobs; end: after the last render of the same knob."
    header = ["sweep", "RSS before", "start", "end", "after the last render", "peak (VmHWM)", "growth"]
    header += ["trend per render", "data-blocks start -> end"]
    return section(title, intro) + table(header, (memory_row(s) for s in mem["sweeps"]))


def model_row(r: dict) -> list:
    n, m = r["nodes"], r["cycles_matched"]
    row = [
        f"`{r['model']}`",
        r["term"],
        r["size"],
        f"{r['numpy_ratio']:.2f}",
        f"{n['render_ratio']:.2f}",
        f"{n['wall_ratio']:.2f}",
        n["graph_nodes"],
        f"{n['rmse']:.1e} / {n['max_abs']:.1e}; {n['own_max_abs']:.1e}",
    ]
    if m is None:
        return [*row, "no (closest lobe)", "-", "-"]
    return [*row, "yes", f"{m['wall_ratio']:.2f}", f"{m['rmse']:.1e} / {m['max_abs']:.1e}; {m['own_max_abs']:.1e}"]


def models(rows: list[dict]) -> list[str]:
    """A row per reflection model: its cost in numpy and in the node path, and its exact counterpart's in
    Cycles, as ratios to the baseline timed in the same rounds (samples/bench/models.py)."""
    if not rows:
        return []
    preset = rows[0]["preset"]
    intro = (
        f"Each model on its term of every material of `{preset}` (the other term as the preset has it), its"
        " parameters at their defaults. Times are medians over the rounds, as ratios to the baseline timed in"
        f" the same rounds: the numpy reference of `{preset}` itself (Lambert and Phong). Errors: RMSE / max"
        " against the numpy image of the same scene, one pixel in from every outline (tessellation included);"
        " then the max against the local model on the render's own points and normals (Blender's passes),"
        " where N.V >= 0.05 (below, Cycles' bump map correction lifts a glossy closure's normal)."
        " Where the counterpart is exact, `cycles-matched` renders the model's term alone at one sample, which"
        " sits at the pixel centre: it lands on the local model there too.",
    )
    header = ["model", "term", "size", "numpy / baseline", "node render / baseline", "node wall / baseline"]
    header += ["graph nodes", "nodes: error", "exact in Cycles", "cycles-matched 1 spp: wall / baseline"]
    header.append("cycles-matched: error")
    return section("Reflection models: cost and error by path", *intro) + table(header, map(model_row, rows))


LIVE_STEPS = ("edit", "cycles sync", "cycles sampling", "save", "read")  # where an edit's frame goes


def live_steps(phases: dict) -> dict[str, float]:
    """An edit's frame in steps: the property set, Cycles' sync and sampling (its render less sampling is
    its sync, depsgraph and driver evaluation included), the Render Result's save and read."""
    sampling = phases.get("cycles sampling", 0.0)
    return {
        "edit": phases["edit"],
        "cycles sync": phases["render"] - sampling,
        "cycles sampling": sampling,
        "save": phases["save"],
        "read": phases["read"],
    }


def live(rows: list[dict]) -> list[str]:
    """A row per kind of edit: edit-to-frame latency against the one-shot render (samples/bench/live.py)."""
    if not rows:
        return []
    intro = (
        f"Each kind of edit of `{rows[0]['preset']}`'s live groups: the wall time from the property set to the"
        " next frame's pixels in numpy (renderers/live.py: no rebuild, Cycles' session kept, the Combined"
        " pass alone read from the Render Result), the median over the rounds; in each round the one-shot"
        " build + render of the same scene (the `nodes` renderer) is timed too, and the ratio is to its median."
        " Shown: the same less the Render Result's save and read, which the UI, showing it, does not do."
        f" Target: at most {TARGET_S} s at 512 x 512 (issue 24).",
    )
    header = ["edit", "size", "latency", "shown", "one-shot build + render", "latency / one-shot"]
    rows_out = [
        [r["edit"], r["size"], f"{r['latency_s']:.3f} s", f"{r['shown_s']:.3f} s", f"{r['one_shot_s']:.3f} s"]
        + [f"{r['ratio']:.2f}"]
        + [f"{v:.3f}" for v in live_steps(r["phases"]).values()]
        for r in rows
    ]
    return section("Live edits: edit to frame", *intro) + table(header + [f"{s} (s)" for s in LIVE_STEPS], rows_out)


def command_line(rows: list[dict]) -> list[str]:
    """samples/render.py end to end against the render alone, and a sweep of N in one process."""
    if not rows:
        return []
    intro = (
        "`samples/render.py --preset rgb --renderer nodes` end to end in a fresh process (interpreter and bpy"
        " start-up, build, render, EXR write), against its render alone as its JSON records it; `python -c"
        " 'import bpy'` alone; and `samples/sheets.py sweep --jobs 1 --no-cache` of N renders in one process"
        " (the sheet's assembly included) against N runs of render.py; and each render more in the sweep,"
        " (sweep of N - sweep of 1) / (N - 1), against one in-process run of the `nodes` renderer here (build,"
        " render and its multilayer EXR read: what a cell renders).",
    )
    header = ["size", "end to end", "build", "render", "bpy start-up", "end to end / render"]
    header += ["sweep of 1", "sweep of N", "sweep / N render.py runs", "a render more"]
    header += ["a run here", "a render more / a run here"]
    out = [
        [
            r["size"],
            f"{r['end_to_end_s']:.2f} s",
            f"{r['build_s']:.3f} s",
            f"{r['render_s']:.3f} s",
            f"{r['bpy_start_s']:.2f} s",
            f"{r['end_to_end_ratio']:.1f}",
            f"{r['sweep_1_s']:.2f} s",
            f"{r['sweep_renders']}: {r['sweep_s']:.2f} s",
            f"{r['sweep_ratio']:.2f}",
            f"{r['sweep_marginal_s']:.3f} s",
            f"{r['run_s']:.3f} s",
            f"{r['sweep_marginal_ratio']:.2f}",
        ]
        for r in rows
    ]
    return section("The command line's fixed costs", *intro) + table(header, out)


def point_row(p: dict) -> list:
    return [
        p["path"],
        p["curve"],
        p["preset"],
        p["size"],
        ", ".join(f"{k} {p[k]}" for k in KNOBS if p.get(k) not in (None, False)),
        f"{p['build_s']:.3f}",
        f"{p['render_s']:.3f}",
        f"{p['wall_s']:.3f}",
        f"{p['wall_ratio']:.2f}",
        fmt(p["rmse"], ".2e"),
        p["reference"],
        fmt(p.get("rmse_local"), ".2e"),
    ]


def every_point(points: list[dict]) -> list[str]:
    header = ["path", "curve", "preset", "size", "knobs", "build", "render", "wall", "wall / ref", "RMSE"]
    return section("Every point") + table([*header, "reference", "RMSE vs local model"], map(point_row, points))


def markdown(report: dict) -> str:
    nodes = [p for p in report["points"] if p["path"] == "nodes" and p.get("graphs") != "live"]
    lines = header(report)
    lines += node_path(nodes) + tessellation(nodes) + time_to_error(report) + renderers(report.get("renderers") or [])
    lines += cycles_profile(report["points"]) + converged(report["converged"]) + memory(report.get("memory"))
    lines += models(report.get("models") or [])
    lines += live(report.get("live") or []) + command_line(report.get("command_line") or [])
    for s in report["skipped"]:
        lines += ["", f"Not measured: {s['path']} at {s['size']}: {s['reason']}"]
    return "\n".join(lines + every_point(report["points"])) + "\n"
