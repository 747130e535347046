"""Time the node path against the numpy reference, and sphere tessellation against its error.

    python samples/bench_render.py [--preset rgb] [--runs 7] [--out out/bench_render.json]

All in one process, after a warm-up; each figure is the median of --runs runs. Times are reported
with their ratio to the reference measured in the same run, since absolute times drift on shared
machines. Prints two markdown tables (the README's) and writes every number to --out.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lab

SIZES = ((256, 256), (512, 512))
SEGMENTS = (64, 128, 256, 384, 512)


def median_time(fn, runs: int) -> tuple[float, object]:
    fn()  # warm-up
    times, out = [], None
    for _ in range(runs):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), out


def main(argv) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--preset", default="rgb")
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--out", type=Path, default=Path("out/bench_render.json"))
    args = parser.parse_args(argv)
    pkg = lab.load()
    import bpy

    from illumination_lab.addon import build, render
    from illumination_lab.core import metrics, presets, reference

    try:
        preset = presets.get(args.preset)
    except KeyError as err:
        parser.exit(2, f"bench_render.py: error: {err.args[0]}\n")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    pkg.register()
    scene = build.lab_scene()
    rows = []
    for size in SIZES:
        desc = preset.scene(size)
        t_build, _ = median_time(lambda desc=desc: build.build_scene(desc, scene), args.runs)
        render.configure_emission_path(scene)
        t_nodes, _ = median_time(lambda: render.render_passes(scene)[1], args.runs)
        t_ref, _ = median_time(lambda desc=desc: reference.render(desc), args.runs)
        rows.append({"size": size, "build": t_build, "nodes": t_nodes, "reference": t_ref, "ratio": t_nodes / t_ref})
        print(f"{size[0]}x{size[1]}: build {t_build:.3f} s, nodes {t_nodes:.3f} s, reference {t_ref:.3f} s", flush=True)
    sweep = []
    for seg in SEGMENTS:
        desc = preset.scene((512, 512))
        for ob in desc.objects:
            ob.segments, ob.rings = seg, seg // 2
        t_build, _ = median_time(lambda desc=desc: build.build_scene(desc, scene), max(3, args.runs // 2))
        render.configure_emission_path(scene)
        passes, t_render = render.render_passes(scene)
        ref = reference.render(desc)
        away = metrics.interior(passes["rgba"][..., 3] > 0) & metrics.interior(ref[..., 3] > 0)
        m = metrics.errors(passes["rgba"], ref, away)
        sweep.append({"segments": seg, "rings": seg // 2, "build": t_build, "render": t_render, **m})
        print(f"segments {seg}: build {t_build:.3f} s, max error {m['max_abs']:.2e}", flush=True)

    machine = f"{platform.processor() or platform.machine()}, {platform.system()}, Python {platform.python_version()}"
    print(f"\n{preset.slide} `{preset.name}`, Blender {bpy.app.version_string}, {machine}, median of {args.runs}\n")
    print("| size | scene build | node render (Cycles) | numpy reference | node / reference |")
    print("|---|---|---|---|---|")
    for r in rows:
        w, h = r["size"]
        print(f"| {w}x{h} | {r['build']:.3f} s | {r['nodes']:.3f} s | {r['reference']:.3f} s | {r['ratio']:.2f} |")
    print("\n| segments x rings | scene build | render 512x512 | max error, 1 px in from outlines | RMSE |")
    print("|---|---|---|---|---|")
    for s in sweep:
        print(
            f"| {s['segments']}x{s['rings']} | {s['build']:.3f} s | {s['render']:.3f} s | {s['max_abs']:.1e} "
            f"| {s['rmse']:.1e} |"
        )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(
        json.dumps(
            {
                "preset": preset.name,
                "blender": bpy.app.version_string,
                "machine": machine,
                "runs": args.runs,
                "timing": rows,
                "tessellation": sweep,
            },
            indent=1,
        )
    )
    return 0


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
    sys.exit(main(argv))
