"""The benchmark harness (samples/bench_render.py and the package samples/bench/, docs/bench.md): every
render path has a plan, the time-to-error arithmetic, and the quick harness on a tiny configuration
writing outputs that parse."""

import csv
import json
import math
import struct
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from bench import config, markdown, plans, plot, profiling, renderers, time_to_error
from bench.study import Bench
from bench.timing import Timing
from illumination_lab.core import reflection
from illumination_lab.renderers.registry import RENDERERS

SCRIPT = Path(__file__).resolve().parents[1] / "samples" / "bench_render.py"


def test_every_registered_renderer_has_a_bench_plan():
    # A renderer added to the registry must join the benchmark (issue 9: "each new one joins"); the studies
    # beyond the renderers (the reflection models') have plans of their own.
    assert set(plans.PLANS) == set(RENDERERS) | set(config.STUDIES) == set(config.PATH_ORDER)


def power_law(spps):
    """Points whose RMSE falls as 0.1 / sqrt(spp) and whose time is 0.1 s per sample."""
    return [{"spp": s, "rmse": 0.1 / math.sqrt(s), "wall_s": 0.1 * s} for s in spps]


def test_time_to_error_interpolates_in_log_log_and_extrapolates_past_the_search():
    # RMSE 0.01 is reached at exactly 100 spp, 10 s, on these points.
    inside = time_to_error.crossing(power_law([16, 32, 64, 128, 256]), 0.01)
    assert inside["reached"] and not inside["extrapolated"] and inside["bracket"] == [64, 128]
    assert inside["spp"] == pytest.approx(100.0, rel=1e-9)
    assert inside["seconds"] == pytest.approx(10.0, rel=1e-9)
    beyond = time_to_error.crossing(power_law([16, 32, 64]), 0.01)
    assert not beyond["reached"] and beyond["extrapolated"]
    assert beyond["spp"] == pytest.approx(100.0, rel=1e-9)
    assert beyond["seconds"] == pytest.approx(10.0, rel=1e-9)
    first = time_to_error.crossing(power_law([1, 2]), 0.5)
    assert first["reached"] and first["seconds"] == pytest.approx(0.1)
    level = [{"spp": 1, "rmse": 0.1, "wall_s": 1.0}, {"spp": 2, "rmse": 0.1, "wall_s": 2.0}]
    flat = time_to_error.crossing(level, 0.01)
    assert flat["seconds"] is None and not flat["reached"]


def test_time_to_error_rows_read_each_cycles_series_and_its_stop_by_noise():
    series = [
        {**p, "path": "cycles", "preset": "shadows", "size": "64x64", "tte_series": True}
        for p in power_law([16, 64, 256])
    ]
    stopped = {"path": "cycles", "size": "64x64", "settings": "stopped by noise", "rmse_target": 0.01}
    stopped |= {"wall_s": 9.0, "rmse": 0.0098, "rmse_estimate": 0.0097, "spp": 95.0, "rounds": 2}
    stopped |= {"bias": 0.0}
    rows = time_to_error.rows([*series, {**stopped, "bias_se": 0.5}, {"path": "nodes", "size": "64x64"}])
    assert [(r["path"], r["preset"], r["size"], r["target_rmse"]) for r in rows] == [
        ("cycles", "shadows", "64x64", t) for t in config.TARGETS
    ]
    assert rows[0]["derived"]["spp"] == pytest.approx(100.0)  # 0.1 / sqrt(spp) = 0.01
    assert rows[1]["derived"]["spp"] == pytest.approx(400.0)  # = 0.005
    assert rows[0]["stopped_by_noise"]["spp"] == 95.0 and rows[1]["stopped_by_noise"] is None


class Sampled:
    """A render stopped by noise, as renderers/cycles.py records one: its samples and estimate."""

    def __init__(self, spp: float, estimate: float):
        sampling = {"samples_mean": spp, "rmse_estimate": estimate, "reached": estimate <= 0.01}
        sampling["rounds"] = [{}, {}]
        self.settings = {"engine": "test", "sampling": sampling}


def test_renderer_rows_give_each_time_and_samples_and_mitsuba_over_cycles():
    def took(wall: float):
        return Timing(runs=1, build=0.0, render=wall, wall=wall, wall_runs=[wall], phases={}, baseline=0.5)

    # Cycles: 80 samples in 4 s; Mitsuba: 160 samples in 2 s, so 0.5 the time, 2 the samples, 1/4 a sample
    sides = {"cycles": renderers.side(Sampled(80.0, 0.0098), took(4.0))}
    sides["mitsuba"] = renderers.side(Sampled(160.0, 0.0095), took(2.0))
    r = renderers.row("shadows", 64, 0.01, sides)
    assert (r["time_ratio"], r["spp_ratio"], r["per_sample_ratio"]) == (0.5, 2.0, 0.25)
    assert r["cycles"]["wall_ratio"] == 8.0 and r["cycles"]["rounds"] == 2 and r["size"] == "64x64"
    lines = markdown.renderers([r])
    cells = "| 4.00 s, 80 spp; it said 9.80e-03 | 2.00 s, 160 spp; it said 9.50e-03 |"
    assert f"| shadows | 64x64 | 0.01 {cells}" in "\n".join(lines)
    assert lines[-1].endswith("| 0.50 | 2.00 | 0.25 |") and markdown.renderers([]) == []


def test_pareto_front_keeps_only_points_nothing_beats_on_time_and_error():
    pts = [{"wall_ratio": t, "rmse": e, "k": k} for k, (t, e) in enumerate([(1, 5), (2, 3), (3, 4), (4, 1), (5, 1)])]
    assert [p["k"] for p in plot.pareto(pts)] == [0, 1, 3]


def test_profiler_charges_each_progress_message_to_its_phase():
    # Cycles' own render_stats strings (bpy 5.0.1); a sample with a time estimate is still sampling.
    messages = [
        "<pre>",
        "Mem: 0M | Synchronizing object | Ground",
        "Mem: 1M | Updating Scene BVH | Building",
        "Mem: 18M | Sample 0/8",
        "Remaining: 00:00.10 | Mem: 18M | Sample 1/8",
        "Mem: 18M | Sample 8/8",
        "Mem: 18M | Finished",
        "<post>",
    ]
    profiler = object.__new__(profiling.Profiler)  # no handlers: the messages are fed by hand
    profiler.log, profiler.layers = [], set()  # no scene: no 4.x "<scene>, <view layer>" field
    for text in messages:
        profiler._stats(text)
    profiler.log = [(float(t), text) for t, (_, text) in enumerate(profiler.log)]  # one second each
    assert profiler.phases() == {"pre-sync": 1.0, "sync": 1.0, "bvh": 1.0, "sampling": 3.0, "exr write": 1.0}


def test_bad_arguments_exit_2_before_rendering(tmp_path):
    for args in (["--paths", "nodes,nope"], ["--runs", "0"]):
        done = subprocess.run(
            [sys.executable, str(SCRIPT), *args, "--out", str(tmp_path)], capture_output=True, text=True
        )
        assert done.returncode == 2, done.stderr
        assert "error:" in done.stderr
    assert not any(tmp_path.iterdir())


def finite(x) -> bool:
    return isinstance(x, int | float) and math.isfinite(x)


def test_quick_harness_on_a_tiny_configuration_writes_outputs_that_parse(bpy, tmp_path):
    cmd = [sys.executable, str(SCRIPT), "--quick", "--sizes", "32", "24", "--runs", "1", "--max-spp", "2"]
    cmd += ["--paths", "nodes,cycles,whitted,models,renderers", "--memory-renders", "3", "--out", str(tmp_path)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    report = json.loads((tmp_path / "bench.json").read_text())
    points = report["points"]
    assert {p["path"] for p in points} == {"reference", "nodes", "cycles", "whitted"}
    assert {p["size"] for p in points} == {"32x32", "24x24"}
    for p in points:
        for key in ("build_s", "render_s", "wall_s", "baseline_s", "wall_ratio", "rmse", "rmse_raw", "max_abs"):
            assert finite(p[key]) and p[key] >= 0.0, (p["curve"], key, p[key])
        assert p["wall_s"] > 0.0 and p["runs"] == 1
    for p in points:
        if p["path"] == "reference":
            assert p["rmse"] == 0.0  # itself
        elif p["path"] == "nodes":  # the tessellation's error, one pixel in from the outlines
            assert 0.0 < p["rmse"] < 5e-3 and p["reference"].startswith("numpy reference")
        else:  # noisy renders against a converged one: an error, and a converged image with its noise
            assert 0.0 < p["rmse"] < 0.5 and finite(p["ref_noise"]) and p["ref_noise"] > 0.0
    for c in report["converged"]:
        assert finite(c["noise_rmse"]) and c["noise_rmse"] > 0.0 and c["spp"] >= 1
    tte = report["time_to_error"]
    assert [(r["path"], r["target_rmse"]) for r in tte] == [("cycles", t) for t in config.TARGETS]
    for r in tte:
        assert r["derived"]["seconds"] is None or (finite(r["derived"]["seconds"]) and r["derived"]["seconds"] > 0.0)
        stopped = r["stopped_by_noise"]  # the shipped renderer, stopped by noise at the first target only
        assert finite(stopped["wall_s"]) if r["target_rmse"] == config.TARGETS[0] else stopped is None
    # A row per reflection model at the first size; Cycles beside the exact counterparts, on the model's own
    # points as exact as the node path (the float32 bound: about 1e-5 near the highlights' peaks).
    rows = {r["model"]: r for r in report["models"]}
    assert list(rows) == list(reflection.MODELS) and {r["size"] for r in rows.values()} == {"32x32"}
    on_5_0 = {"oren-nayar-cycles", "principled", "principled-ggx"}  # their closures are 5.0's
    exact = {"lambert", "beckmann", "ggx", "toon-diffuse", "toon-glossy"}
    exact |= on_5_0 if bpy.app.version[:2] == (5, 0) else set()
    assert {m for m, r in rows.items() if r["exact"]} == exact
    for name, r in rows.items():
        paths = [r["nodes"]] + ([r["cycles_matched"]] if r["exact"] else [])
        assert finite(r["numpy_ratio"]) and r["numpy_ratio"] > 0 and r["nodes"]["graph_nodes"] > 10, name
        for p in paths:
            assert finite(p["wall_ratio"]) and p["wall_ratio"] > 0 and p["own_max_abs"] < 3e-5, (name, p)
    assert "## Reflection models" in (tmp_path / "bench.md").read_text()
    sweeps = report["memory"]["sweeps"]
    assert len(sweeps) == 2
    for s in sweeps:
        assert s["rss_start_kib"] > 0 and s["peak_hwm_kib"] >= s["rss_end_kib"] > 0 and finite(s["growth_pct"])
    named = [t["target"] for t in report["targets"]]
    assert any(t.startswith("the shipped renderer") for t in named) and any(t.startswith("memory") for t in named)
    if "mitsuba" not in RENDERERS:  # the renderers study, one line where Mitsuba's path tracer is not there
        assert report["skipped"] == [{"path": "renderers", "size": "32x32", "reason": renderers.missing()}]
    with (tmp_path / "points.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(points)
    assert all(math.isfinite(float(r["wall_s"])) and math.isfinite(float(r["rmse"])) for r in rows)
    png = (tmp_path / "error_vs_time.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", png[16:24])
    assert width > 400 and height > 300 and len(png) > 10_000
    md = (tmp_path / "bench.md").read_text()
    assert "## Targets" in md and "| nodes |" in md and "Blender" in md


def test_cycles_variants_reports_each_setting_and_the_light_sampling_choice_changes_no_pixel(tmp_path):
    """samples/cycles_variants.py (docs/bench.md, Issue 15) on a tiny `shadows`: a line per variant and the
    cell stopped by noise. What docs/bench.md reports: MIS, next-event estimation only and forward tracing
    only give the same noise to the digit (Blender 5.0.1 leaves direct_light_sampling_type unused here)."""
    script = SCRIPT.parent / "cycles_variants.py"
    cmd = [sys.executable, str(script), "--size", "24", "--spp", "4", "--reference-spp", "16"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    lines = {line.split(" 4 spp:")[0].strip(): line for line in done.stdout.splitlines() if " 4 spp:" in line}
    assert len(lines) == 6, done.stdout
    noise = {name: line.split("noise ")[1].split(",")[0] for name, line in lines.items()}
    light_sampling = ("derived (MIS)", "next-event estimation only", "forward path tracing only")
    assert len({noise[name] for name in light_sampling}) == 1, noise
    assert noise["Cycles' defaults, depth 4"] != noise["derived (MIS)"]  # the comparison can tell settings apart
    assert "stopped by noise at 0.01" in done.stdout and "said 0.0" in done.stdout


def test_the_renderers_study_measures_at_the_time_to_error_size_only():
    # The full configuration's second plan (512 x 512, every path) has no search: a render at 0.01 there would
    # take many minutes, so the study leaves it alone, measured or not; here at 8 x 8, should it not.
    b = Bench(config.QUICK, None)
    renderers.plan_renderers(b, replace(config.FULL.plans[1], size=8))
    assert not config.FULL.plans[1].tte and b.renderers == [] and b.skipped == []


@pytest.mark.mitsuba
@pytest.mark.skipif(renderers.missing() is not None, reason="Mitsuba is not installed: `make test-mitsuba`")
def test_the_renderers_study_times_cycles_and_mitsuba_to_the_target_in_the_same_run(bpy, tmp_path):
    cmd = [sys.executable, str(SCRIPT), "--quick", "--sizes", "24", "16", "--paths", "renderers"]
    cmd += ["--memory-renders", "0", "--out", str(tmp_path)]
    done = subprocess.run(cmd, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    rows = json.loads((tmp_path / "bench.json").read_text())["renderers"]
    # at the time-to-error size only
    assert [(r["preset"], r["size"]) for r in rows] == [("shadows", "24x24"), ("whitted", "24x24")]
    for r in rows:
        sides = [r[name] for name in renderers.PAIR]
        for s in sides:  # each stopped where its own estimate reached the quick target
            assert s["reached"] and 0.0 < s["rmse_estimate"] <= config.QUICK.renderer_rmse and s["spp"] >= 8
            assert finite(s["wall_s"]) and s["wall_s"] > 0.0 and finite(s["wall_ratio"])
        assert r["time_ratio"] == sides[1]["wall_s"] / sides[0]["wall_s"]
        assert r["spp_ratio"] == sides[1]["spp"] / sides[0]["spp"]
    assert "## Time to error, renderer against renderer" in (tmp_path / "bench.md").read_text()
